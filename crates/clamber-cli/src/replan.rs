//! `clamber replan`: a new plan from where the robot stands after part of a plan, on a wall that turned out
//! other than the map said, through [`clamber::replan::replan_file`]; this file reads the flags and reports.

use crate::CliError;
use clamber::model::{HoldId, Vector2};
use clamber::replan::{ReplanFileError, ReplanOptions};
use clamber::search::{PlanError, PlanFile, PlanStatus, Repair, ReplanError, WallChange};
use std::path::PathBuf;
use std::process::ExitCode;

/// Arguments of `clamber replan`.
#[derive(clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct Args {
    /// The plan being executed (a `clamber plan --out` file).
    plan: PathBuf,
    /// The motion the robot has reached: motions 0..MOTION are done, and it stands where motion MOTION-1
    /// ended (0: at the start).
    #[arg(long, value_name = "MOTION")]
    at: usize,
    /// A hold that is gone (repeat the flag for more).
    #[arg(long, value_name = "HOLD")]
    without: Vec<u32>,
    /// A hold that is elsewhere: its id and its true position in metres (repeat for more).
    #[arg(long, value_name = "HOLD=X,Y", value_parser = moved)]
    moved: Vec<(HoldId, Vector2<f64>)>,
    /// The classifier: a shipped one or a model file (default: the one the plan records).
    #[arg(long)]
    classifier: Option<String>,
    /// Seed (default: the plan's own).
    #[arg(long)]
    seed: Option<u64>,
    /// Wall-clock cap in seconds.
    #[arg(long)]
    time_limit: Option<f64>,
    /// Cap on a detour's effort, in seconds of the work model (default: the plan's own setting); past it the
    /// rest of the climb is planned again.
    #[arg(long, value_name = "S")]
    repair_max_effort_s: Option<f64>,
    /// Write the new plan here (JSON, `clamber-plan/1`; its problem is the changed wall, starting where the
    /// robot stands; `-` for standard output).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Print one JSON object on standard output instead of the summary.
    #[arg(long)]
    json: bool,
    /// Leave the measured times out of the plan file.
    #[arg(long)]
    no_times: bool,
}

/// `HOLD=X,Y`.
fn moved(s: &str) -> Result<(HoldId, Vector2<f64>), String> {
    let bad = || format!("`{s}` is not HOLD=X,Y (a hold id and a position in metres, e.g. 17=0.25,1.40)");
    let (hold, at) = s.split_once('=').ok_or_else(bad)?;
    let hold = hold.trim().parse::<u32>().map_err(|_| bad())?;
    let (x, y) = crate::flags::pair(at).map_err(|_| bad())?;
    Ok((HoldId(hold), Vector2::new(x, y)))
}

/// Runs `clamber replan`.
pub fn run(a: Args) -> Result<ExitCode, CliError> {
    if a.json && a.out.as_deref().is_some_and(crate::output::is_stdout) {
        return Err(CliError::Usage("--json and --out - both want standard output; give --out a file".into()));
    }
    if let Some(out) = &a.out {
        crate::output::prepare("--out", out, &[a.plan.as_path()], &["json"])?;
    }
    crate::time_limit(a.time_limit)?;
    let file = PlanFile::load_strict(&a.plan).map_err(|e| CliError::Usage(format!("not a plan file: {e}")))?;
    let change = WallChange { removed: a.without.iter().map(|&h| HoldId(h)).collect(), moved: a.moved.clone() };
    let stop = clamber::prm::Termination::never().or_cancel(crate::interrupt::arm());
    let options = ReplanOptions {
        at: a.at,
        change,
        seed: a.seed,
        time_limit: a.time_limit,
        repair_max_effort_s: a.repair_max_effort_s,
        classifier: a.classifier.clone(),
        model: None,
        stop,
    };
    let t0 = std::time::Instant::now();
    let replanned = clamber::replan::replan_file(&file, &options);
    crate::interrupt::disarm();
    let replanned = replanned.map_err(|e| match e {
        ReplanFileError::Run(clamber::RunError::Classifier(c)) => crate::classifier_error(&c),
        // The cap given here out of range, named by its flag (a setting the plan file records, by its field).
        ReplanFileError::Run(clamber::RunError::Plan(PlanError::Settings(s)))
        | ReplanFileError::Replan(ReplanError::Plan(PlanError::Settings(s)))
            if a.repair_max_effort_s.is_some() && s.field == "route.repair_max_effort_s" =>
        {
            CliError::Usage(crate::flags::settings_message(&s))
        }
        e => CliError::Usage(format!("{}: {e}", a.plan.display())),
    })?;
    let secs = t0.elapsed().as_secs_f64();
    let planned = &replanned.planned;
    let how = match replanned.how {
        Repair::Unchanged => "the change touches nothing ahead: the plan's rest, unchanged".to_string(),
        Repair::Substituted { hold, rejoined } => {
            format!("the plan's stances with hold {} in place, rejoining it at its motion {rejoined}", hold.0)
        }
        Repair::Rejoined { at_motion } => format!("a detour rejoining the plan at its motion {at_motion}"),
        Repair::Bridged { at_motion } => {
            format!("a plan past the change and a detour from there, rejoining the plan at its motion {at_motion}")
        }
        Repair::Replanned => "the rest of the climb planned again".to_string(),
        Repair::NotFound => "nothing found within budget".to_string(),
    };
    let sink = if a.json || a.out.as_deref().is_some_and(crate::output::is_stdout) { "-" } else { "" };
    crate::output::note(
        std::path::Path::new(sink),
        format_args!(
            "replanned from motion {} in {secs:.3} s: {how}; {} motions, {} of them the plan's",
            a.at,
            planned.file.motions.len(),
            replanned.reused
        ),
    );
    let outputs = crate::plan_report::Outputs {
        out: a.out.as_deref(),
        log_queries: None,
        json: a.json,
        no_times: a.no_times,
        seed: planned.file.planner.seed,
        replan: Some(serde_json::json!({
            "from_motion": a.at, "how": replanned.how.name(), "rejoined_at": replanned.how.rejoined_at(),
            "reused": replanned.reused,
        })),
    };
    let problem = clamber::model::Problem::from_spec(&planned.file.problem, std::path::Path::new("."), "replan")?;
    crate::plan_report::write_and_report(&outputs, &problem, planned)?;
    Ok(match planned.result.status {
        PlanStatus::Found => ExitCode::SUCCESS,
        PlanStatus::NotFound(clamber::prm::Exhausted::Cancelled) => ExitCode::from(130),
        PlanStatus::NotFound(_) => ExitCode::from(1),
    })
}
