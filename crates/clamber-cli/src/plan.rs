//! `clamber plan`: multi-step planning of a problem file, through [`clamber::PlanJob`] (the library's choice of
//! classifier and planner); this file reads the flags, checks the outputs and writes them.

use crate::CliError;
use crate::search_args::{SearchArgs, settings_message};
use clamber::search::{PlanStatus, PlannerKind, Posterior};
use clamber::{PlanJob, PlanOptions};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// `--planner`: the planners' names, parsed by [`PlannerKind`]'s own parser.
fn planner_names() -> impl clap::builder::TypedValueParser<Value = PlannerKind> {
    let names = PlannerKind::ALL.map(PlannerKind::name);
    clap::builder::TypedValueParser::map(clap::builder::PossibleValuesParser::new(names), |s: String| {
        s.parse::<PlannerKind>().expect("a listed name")
    })
}

/// `--posterior`: the posteriors' names, parsed by [`Posterior`]'s own parser.
fn posterior_names() -> impl clap::builder::TypedValueParser<Value = Posterior> {
    let names = Posterior::ALL.map(Posterior::name);
    clap::builder::TypedValueParser::map(clap::builder::PossibleValuesParser::new(names), |s: String| {
        s.parse::<Posterior>().expect("a listed name")
    })
}

/// Arguments of `clamber plan`.
#[derive(clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct Args {
    /// Problem file (.ron or .json; a plan file stands for the problem it records), or the name of a shipped
    /// problem (paper-1 .. paper-4, demo, wall-3m, ...).
    problem: PathBuf,
    /// Planner: route-msp (long climbs as a relay of short Fuzzy-MSP searches along a route over the holds),
    /// fuzzy-msp, pruned-msp or basic-msp (no classifier).
    #[arg(long, value_parser = planner_names(), default_value = "route-msp")]
    planner: PlannerKind,
    /// Classifier: a shipped one (`nn`, `nn-wall`, `nn-robot`, `nn-large`, `svm`) or a model file path.
    /// Default for LEMUR IIb: `nn` on its training wall (60 degrees, friction 0.5), `nn-wall` on any other
    /// (trained over inclines 30-90 degrees and frictions 0.3-1.0). For another robot: the classifier
    /// registered for it (`clamber learn`), else `nn-robot` if the robot lies in its range, else none
    /// (Basic-MSP).
    #[arg(long)]
    classifier: Option<String>,
    /// Fuzzy-MSP's posterior: binary (the paper's equations (1)-(2)) or calibrated (the calibrated
    /// probability, corrected to the planner's prior).
    #[arg(long, value_parser = posterior_names(), default_value = "binary")]
    posterior: Posterior,
    /// Seed.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Write the plan here (JSON, format `clamber-plan/1`; `-` for standard output).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Print one JSON object on standard output (status, reason, path length, every counter) instead of the
    /// summary.
    #[arg(long)]
    json: bool,
    /// Leave the measured times out of the plan file, so that the same problem, settings and seed give a
    /// byte-identical file at any thread count.
    #[arg(long)]
    no_times: bool,
    #[command(flatten)]
    search: SearchArgs,
    /// Wall-clock cap in seconds (makes the run depend on machine speed).
    #[arg(long)]
    time_limit: Option<f64>,
    /// Anytime: after the first plan, plan again with other seeds (and segment lengths) for up to N more runs
    /// or until --time-limit, keeping the shortest plan; each improvement is reported as it is found.
    #[arg(long, value_name = "N")]
    anytime: Option<usize>,
    /// Write every one-step query of the run to this file, one JSON object per line: its evidence (branch
    /// switches, chassis distance), the predicted probability, whether it found a motion, attempts and time.
    #[arg(long, value_name = "FILE")]
    log_queries: Option<PathBuf>,
}

/// Checks the output options before any work.
fn prepare_outputs(a: &Args) -> Result<(), CliError> {
    use crate::output::{is_stdout, prepare};
    if a.json && a.out.as_deref().is_some_and(is_stdout) {
        return Err(CliError::Usage("--json and --out - both want standard output; give --out a file".into()));
    }
    let classifier_file = Path::new(a.classifier.as_deref().unwrap_or(""));
    let inputs = [a.problem.as_path(), classifier_file];
    if let Some(out) = &a.out {
        prepare("--out", out, &inputs, &["json"])?;
    }
    if let Some(log) = &a.log_queries {
        if is_stdout(log) && (a.json || a.out.as_deref().is_some_and(is_stdout)) {
            return Err(CliError::Usage("--log-queries - and --json or --out - all want standard output".into()));
        }
        if a.out.as_deref() == Some(log.as_path()) && !is_stdout(log) {
            return Err(CliError::Usage(format!("--log-queries {}: the same file as --out", log.display())));
        }
        prepare("--log-queries", log, &inputs, &["jsonl"])?;
    }
    Ok(())
}

/// Runs `clamber plan`.
pub fn run(a: Args) -> Result<ExitCode, CliError> {
    prepare_outputs(&a)?;
    let problem = clamber::open_problem(&a.problem)?;
    crate::heuristic_weight(a.search.heuristic_weight_flag())?;
    let kind = a.planner;
    let settings = a.search.settings(kind, a.time_limit, a.log_queries.is_some());
    settings.validate().map_err(|e| CliError::Usage(settings_message(&e)))?;
    if let Some(n) = a.anytime.filter(|&n| n == 0 || n > 100_000) {
        return Err(CliError::Usage(format!("--anytime must be in 1..=100000 runs, got {n}")));
    }
    // Options the chosen planner does not read (its settings type has no such field): say so rather than
    // ignore them silently.
    let mut unused = a.search.ignored(kind);
    if a.posterior != Posterior::Binary && !matches!(kind, PlannerKind::Fuzzy | PlannerKind::Route) {
        unused.insert(0, "--posterior".into());
    }
    if !unused.is_empty() {
        let verb = if unused.len() == 1 { "is" } else { "are" };
        crate::tell!("warning: {} {verb} not used by {kind}", unused.join(", "));
    }
    let posterior = a.posterior;
    let mut classifier = a.classifier.clone();
    if kind == PlannerKind::Basic
        && let Some(c) = classifier.take()
    {
        crate::tell!("warning: --classifier {c} is ignored: basic-msp uses no classifier");
    }
    let options = PlanOptions { planner: kind, classifier, posterior, seed: a.seed, settings, anytime: a.anytime };
    let job = PlanJob::new(&problem, &options).map_err(|e| match e {
        clamber::RunError::Classifier(e) => crate::classifier_error(&e),
        e => CliError::Usage(e.to_string()),
    })?;
    for note in &job.notes {
        crate::tell!("{note}");
    }
    let planner = job.planner();
    let what = format!("{} on {}", planner.name(), problem.name);
    let spin = crate::progress::spinner(&what);
    // Ctrl-C (or SIGTERM) cancels the run: it ends promptly with status `cancelled`.
    let climbed = std::sync::Arc::new(clamber::prm::ClimbProgress::default());
    let stop = clamber::prm::Termination::never().or_cancel(crate::interrupt::arm()).with_progress(climbed.clone());
    let t0 = std::time::Instant::now();
    let mut report = |r: &clamber::search::PlanResult| {
        let secs = t0.elapsed().as_secs_f64();
        spin.suspend(|| crate::tell!("anytime: a plan of {} motions after {secs:.2} s", r.motions.len()))
    };
    let planned = crate::progress::watch_climb(&spin, &what, &climbed, || {
        job.run(&problem, &stop, Some(&mut report)).map_err(|e| CliError::Usage(e.to_string()))
    });
    crate::interrupt::disarm();
    spin.finish_and_clear();
    let planned = planned?;
    let outputs = crate::plan_report::Outputs {
        out: a.out.as_deref(),
        log_queries: a.log_queries.as_deref(),
        json: a.json,
        no_times: a.no_times,
        seed: a.seed,
        replan: None,
    };
    crate::plan_report::write_and_report(&outputs, &problem, &planned)?;
    Ok(match planned.result.status {
        PlanStatus::Found => ExitCode::SUCCESS,
        PlanStatus::NotFound(clamber::prm::Exhausted::Cancelled) => ExitCode::from(130),
        PlanStatus::NotFound(_) => ExitCode::from(1),
    })
}
