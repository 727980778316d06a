//! What `clamber plan` writes and prints after a run: the plan file, the query log, the summary or the JSON
//! object.

use crate::CliError;
use clamber::Planned;
use clamber::model::Problem;
use clamber::search::PlanStatus;
use std::path::{Path, PathBuf};

/// What `clamber plan` writes, from its flags.
pub struct Outputs<'a> {
    /// `--out`.
    pub out: Option<&'a Path>,
    /// `--log-queries`.
    pub log_queries: Option<&'a Path>,
    /// `--json`.
    pub json: bool,
    /// `--no-times`.
    pub no_times: bool,
    /// `--seed`, for the JSON object.
    pub seed: u64,
    /// `clamber replan`'s account of how the plan was made, for the JSON object's `replan`.
    pub replan: Option<serde_json::Value>,
}

/// Writes the files `a` asks for, then the summary (to standard error when the plan or `--json` is on
/// standard output).
pub fn write_and_report(a: &Outputs<'_>, problem: &Problem, planned: &Planned) -> Result<(), CliError> {
    let (result, file) = (&planned.result, &planned.file);
    let s = &result.stats;
    let planner = &file.planner.name;
    let status = match result.status {
        PlanStatus::Found => "found".to_string(),
        PlanStatus::NotFound(clamber::prm::Exhausted::Cancelled) => "cancelled (Ctrl-C or SIGTERM)".to_string(),
        PlanStatus::NotFound(r) => match &result.no_route {
            Some(no_route) => format!("not found: {no_route}"),
            None => format!("not found within budget: {r}"),
        },
    };
    // Files first: a summary line to a reader that has gone (`clamber plan ... | head -1`) ends the program,
    // and must not cost the user the plan or the query log.
    if let Some(out) = &a.out {
        let mut text = file.to_json(!a.no_times);
        text.push('\n');
        crate::output::write(out, text.as_bytes())?;
    }
    if let Some(log) = &a.log_queries {
        let mut text = String::new();
        for q in &result.queries {
            text.push_str(&serde_json::to_string(q).expect("a query record serialises"));
            text.push('\n');
        }
        crate::output::write(log, text.as_bytes())?;
    }
    let dash = PathBuf::from("-");
    let sink = if a.json || a.out.is_some_and(crate::output::is_stdout) { dash.as_path() } else { Path::new("") };
    crate::output::note(sink, format_args!("{planner} on {}: {status}", problem.name));
    crate::output::note(
        sink,
        format_args!(
            "  path length {} motions; time {:.3} s (sampling {:.3}, classifier {:.3}, planning {:.3}, other {:.3})",
            s.path_length, s.time_s.total, s.time_s.sampling, s.time_s.classifier, s.time_s.planning, s.time_s.other
        ),
    );
    crate::output::note(
        sink,
        format_args!(
            "  transitions sampled {} ({} feasible), classified {} ({} predicted feasible); PRM queries {} ({} failed); {} expansions; extra witnesses {}; witnesses where the motion started {}",
            s.transitions_sampled,
            s.transitions_sampled_feasible,
            s.transitions_classified,
            s.transitions_predicted_feasible,
            s.prm_queries,
            s.prm_failures,
            s.expansions,
            s.components,
            s.witnesses_at_start
        ),
    );
    if let Some(p) = &result.partial {
        crate::output::note(
            sink,
            format_args!(
                "  best partial climb: {} motions, to hold {} at height {:.2} m (in the plan file as `partial`)",
                p.motions.len(),
                p.highest.0,
                p.height
            ),
        );
    }
    if let Some(out) = &a.out {
        let to = if a.json { dash.as_path() } else { out };
        crate::output::note(to, format_args!("  plan written to {}", out.display()));
    }
    if let Some(log) = &a.log_queries {
        let to = if a.json { dash.as_path() } else { log };
        crate::output::note(
            to,
            format_args!("  {} one-step queries logged to {}", result.queries.len(), log.display()),
        );
    }
    if a.json {
        let status = clamber::search::PlanFileStatus::from(result.status).to_string();
        let partial = result.partial.as_ref().map(
            |p| serde_json::json!({ "motions": p.motions.len(), "height_m": p.height, "highest_hold": p.highest }),
        );
        let out = serde_json::json!({
            "problem": problem.name, "planner": planner, "classifier": file.planner.classifier,
            "seed": a.seed, "status": status, "reason": result.reason(), "path_length": s.path_length,
            "plan_file": a.out, "stats": s, "partial": partial, "no_route": result.no_route,
        });
        let mut out = out;
        if let Some(replan) = &a.replan {
            out["replan"] = replan.clone();
        }
        crate::say!("{out}");
    }
    Ok(())
}
