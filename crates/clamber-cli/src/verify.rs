//! `clamber verify`: an independent check of a plan file against the model (docs/model.md, sections 5-6).

use crate::CliError;
use clamber::search::{PlanFile, PlanFileError};
use clamber::statics::EquilibriumSolver;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Arguments of `clamber verify`.
#[derive(clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct Args {
    /// Plan file (JSON).
    plan: PathBuf,
    /// The original problem file (or a shipped problem's name): check the plan against it rather than against
    /// the problem the plan file embeds (which anyone can edit), and warn when the two differ.
    #[arg(long)]
    problem: Option<PathBuf>,
    /// The classifier the plan records, when it is neither shipped nor registered on this machine: its model
    /// file, or its name (a predictor of your own, not a model file); repeat for several. Without it such a
    /// plan is refused as an unknown classifier.
    #[arg(long, value_name = "MODEL|NAME")]
    classifier: Vec<String>,
    /// Decide equilibrium with the clarabel reference instead of the fast simplex.
    #[arg(long)]
    reference: bool,
    /// Print one JSON object (`valid`, `violation`, counts, warnings) instead of a sentence.
    #[arg(long)]
    json: bool,
}

/// A broken rule as `report` prints it: the sentence, the rule's one-word kind, and the motion, if one.
struct Broken {
    text: String,
    kind: &'static str,
    motion: Option<usize>,
}

fn report(
    a: &Args,
    valid: bool,
    violation: Option<Broken>,
    counts: (usize, usize, bool),
    warnings: &[String],
) -> ExitCode {
    if a.json {
        let out = serde_json::json!({
            "plan": a.plan, "valid": valid,
            "violation": violation.as_ref().map(|v| &v.text),
            "rule": violation.as_ref().map(|v| v.kind),
            "motion": violation.as_ref().and_then(|v| v.motion),
            "motions": counts.0, "waypoints": counts.1, "partial": counts.2, "warnings": warnings,
        });
        crate::say!("{out}");
    } else if valid && counts.2 {
        crate::say!(
            "{}: valid partial climb ({} motions, {} waypoints checked; no plan to the goal)",
            a.plan.display(),
            counts.0,
            counts.1
        );
    } else if valid {
        crate::say!("{}: valid ({} motions, {} waypoints checked)", a.plan.display(), counts.0, counts.1);
    } else {
        crate::say!("{}: INVALID: {}", a.plan.display(), violation.map(|v| v.text).unwrap_or_default());
    }
    if valid { ExitCode::SUCCESS } else { ExitCode::from(1) }
}

/// Reads a plan file (lenient about unknown fields, as `render` needs).
pub fn read_plan(path: &Path) -> Result<PlanFile, CliError> {
    PlanFile::load(path).map_err(|e| CliError::Usage(format!("not a plan file: {e}")))
}

/// Runs `clamber verify`.
pub fn run(a: Args) -> Result<ExitCode, CliError> {
    let original = a.problem.as_ref().map(clamber::open_problem).transpose()?;
    // A path that exists is a model file, which must load; anything else is a name.
    let known = a
        .classifier
        .iter()
        .map(|c| match Path::new(c).exists() {
            true => clamber::learn::ModelFile::load(Path::new(c))
                .map(|m| m.name)
                .map_err(|e| CliError::Usage(format!("--classifier {c}: {e}"))),
            false => Ok(c.clone()),
        })
        .collect::<Result<Vec<_>, _>>()?;
    let file = match PlanFile::load_strict(&a.plan) {
        Ok(f) => f,
        Err(PlanFileError::UnknownFields { fields, .. }) => {
            let text = format!("fields the clamber-plan/1 format does not define: {}", fields.join(", "));
            return Ok(report(
                &a,
                false,
                Some(Broken { text, kind: "unknown_fields", motion: None }),
                (0, 0, false),
                &[],
            ));
        }
        Err(e) => return Err(CliError::Usage(format!("not a plan file: {e}"))),
    };
    let solver = if a.reference { EquilibriumSolver::Reference } else { EquilibriumSolver::Fast };
    let mut warnings = Vec::new();
    let result = match &original {
        Some(problem) => {
            if problem.spec() != file.problem {
                let shown = a.problem.as_ref().map(|p| p.display().to_string()).unwrap_or_default();
                let w = format!(
                    "the problem embedded in {} differs from {shown}; checking against {shown}",
                    a.plan.display()
                );
                crate::tell!("warning: {w}");
                warnings.push(w);
            }
            clamber::verify::verify_against(&file, problem, solver)
        }
        None => clamber::verify::verify(&file, solver),
    }
    .and_then(|r| clamber::verify::check_classifier(&file, &known).map(|()| r));
    Ok(match result {
        Ok(r) => report(&a, true, None, (r.motions, r.waypoints, r.partial), &warnings),
        Err(v) => {
            let mut text = v.to_string();
            // A run that found nothing: say why, as its file records it.
            if let (clamber::verify::Violation::NoPlan(_), Some(why)) = (&v, file.reason_message()) {
                text = format!("{text}; the run recorded: {why}");
            }
            let broken = Broken { text, kind: v.kind(), motion: v.motion() };
            report(&a, false, Some(broken), (file.motions.len(), 0, false), &warnings)
        }
    })
}
