//! `clamber plan`: multi-step planning of a problem file.

use crate::CliError;
use clamber::learn::ModelFile;
use clamber::model::Problem;
use clamber::search::{MspSettings, PlanFile, PlanStatus, Planner, PlannerInfo, Posterior, TransitionClassifier};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Which planner.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
// The variants spell the command-line values docs/formats.md fixes: basic-msp, pruned-msp, fuzzy-msp.
#[allow(clippy::enum_variant_names)]
pub enum Which {
    /// Basic-MSP (no classifier).
    BasicMsp,
    /// Pruned-MSP.
    PrunedMsp,
    /// Fuzzy-MSP.
    FuzzyMsp,
    /// Route-MSP: long climbs as a relay of short Fuzzy-MSP searches along a route over the holds.
    RouteMsp,
}

impl From<Which> for clamber::search::PlannerKind {
    fn from(w: Which) -> Self {
        match w {
            Which::BasicMsp => clamber::search::PlannerKind::Basic,
            Which::PrunedMsp => clamber::search::PlannerKind::Pruned,
            Which::FuzzyMsp => clamber::search::PlannerKind::Fuzzy,
            Which::RouteMsp => clamber::search::PlannerKind::Route,
        }
    }
}

/// Fuzzy-MSP's posterior.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum PosteriorArg {
    /// The paper's equations (1)-(2).
    Binary,
    /// The calibrated probability, corrected to the planner's prior.
    Calibrated,
}

/// Arguments of `clamber plan`.
#[derive(clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct Args {
    /// Problem file (.ron or .json).
    problem: PathBuf,
    /// Planner.
    #[arg(long, value_enum, default_value_t = Which::RouteMsp)]
    planner: Which,
    /// Classifier: a shipped one (`nn`, `nn-wall`, `nn-robot`, `nn-large`, `svm`) or a model file path.
    /// Default for LEMUR IIb: `nn` on its training wall (60 degrees, friction 0.5), `nn-wall` on any other
    /// (trained over inclines 30-90 degrees and frictions 0.3-1.0). For another robot: the classifier
    /// registered for it (`clamber learn`), else `nn-robot` if the robot lies in its range, else none
    /// (Basic-MSP).
    #[arg(long)]
    classifier: Option<String>,
    /// Fuzzy-MSP's posterior.
    #[arg(long, value_enum, default_value_t = PosteriorArg::Binary)]
    posterior: PosteriorArg,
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
    /// Cap on the search graph (nodes plus edges): bounds the run's memory (the default peaked at 0.5-1.3 GB).
    #[arg(long, default_value_t = MspSettings::default().max_graph)]
    max_graph: u64,
    /// Basic-MSP's sampler budget per transition.
    #[arg(long, default_value_t = MspSettings::default().explore_budget)]
    explore_budget: u64,
    /// Pruned/Fuzzy-MSP's sampler budget per transition on a candidate path.
    #[arg(long, default_value_t = MspSettings::default().path_budget)]
    path_budget: u64,
    /// Node expansions before giving up.
    #[arg(long, default_value_t = MspSettings::default().max_expansions)]
    max_expansions: u64,
    /// Fuzzy-MSP's prior P+ of a feasible transition.
    #[arg(long, default_value_t = MspSettings::default().prior)]
    prior: f64,
    /// Weight of the goal-distance term in searches for the goal hold: Fuzzy-MSP's (default 0, the paper's
    /// uniform-cost search) or Route-MSP's direct attempt and fallback (default 1, A* on a motion bound).
    #[arg(long)]
    heuristic_weight: Option<f64>,
    /// Milestone attempts per one-step PRM query.
    #[arg(long, default_value_t = MspSettings::default().prm_milestones)]
    prm_milestones: u64,
    /// Milestone attempts per one-step query through a stance whose kept roadmap already has --prm-milestones.
    #[arg(long, default_value_t = MspSettings::default().prm_requery_milestones)]
    prm_requery_milestones: u64,
    /// Route-MSP: how far along the route (m) each segment advances the stance's mean hold.
    #[arg(long, default_value_t = MspSettings::default().route.segment_length)]
    segment_length: f64,
    /// Route-MSP: the segment length (m) of a second relay run beside the first, whose plan is kept when
    /// shorter (0: one relay).
    #[arg(long, default_value_t = MspSettings::default().route.second_segment_length)]
    second_segment_length: f64,
    /// Route-MSP: node expansions per segment.
    #[arg(long, default_value_t = MspSettings::default().route.segment_expansions)]
    segment_expansions: u64,
    /// Route-MSP: what each node of a segment's search costs beyond its -ln P(T), one motion's price (0: the
    /// paper's Fuzzy-MSP cost).
    #[arg(long, default_value_t = MspSettings::default().route.segment_motion_cost)]
    segment_motion_cost: f64,
    /// Route-MSP: shorten the relay's plan in windows of at most this many motions (0: do not shorten).
    #[arg(long, default_value_t = MspSettings::default().route.shorten_window)]
    shorten_window: usize,
    /// Route-MSP: node expansions per shortening window.
    #[arg(long, default_value_t = MspSettings::default().route.shorten_expansions)]
    shorten_expansions: u64,
    /// Route-MSP: break ties between a segment's paths of equal cost first-in, first-out, instead of towards
    /// the route's progress.
    #[arg(long)]
    no_segment_tie_break: bool,
    /// Wall-clock cap in seconds (makes the run depend on machine speed).
    #[arg(long)]
    time_limit: Option<f64>,
    /// Anytime: after the first plan, plan again with other seeds (and segment lengths) for up to N more runs
    /// or until --time-limit, keeping the shortest plan; each improvement is reported as it is found.
    #[arg(long, value_name = "N")]
    anytime: Option<usize>,
    /// Fuzzy- and Route-MSP: plan every motion of a candidate path as it comes, with the full budget, as the
    /// paper does, instead of first weighing motions predicted hard (elbow-branch switches, long chassis moves)
    /// against other paths (Fuzzy-MSP) and giving them the short re-query budget (both).
    #[arg(long)]
    no_connectability: bool,
    /// Write every one-step query of the run to this file, one JSON object per line: its evidence (branch
    /// switches, chassis distance), the predicted probability, whether it found a motion, attempts and time.
    #[arg(long, value_name = "FILE")]
    log_queries: Option<PathBuf>,
}

/// Wraps a model file for `problem`, warning when it was trained for other physics. An explicitly named
/// model for another robot is an error that says what to do.
fn classifier_for(file: &ModelFile, problem: &Problem, named: bool) -> Result<TransitionClassifier, CliError> {
    if let Some(m) = file.robot_mismatch(problem.robot.spec()) {
        crate::tell!(
            "warning: {m}; its predictions describe other robots. Make a classifier for this robot with \
             `clamber learn ROBOT.ron`"
        );
    }
    if let Some(m) = file.physics_mismatch(&problem.terrain) {
        crate::tell!(
            "warning: {m}; its predictions describe other physics. Make a classifier for this wall with \
             `clamber learn ROBOT.ron --incline {:.1} --friction {}` (the robot's file; LEMUR IIb's is \
             fixtures/robots/lemur2b.ron)",
            problem.terrain.incline().to_degrees(),
            problem.terrain.friction()
        );
    }
    TransitionClassifier::from_file(file, &problem.robot, &problem.terrain).map_err(|e| {
        CliError::Usage(if named {
            format!(
                "{e}; for robot `{}`, make a classifier with `clamber learn ROBOT.ron`, or plan without one \
                 (--planner basic-msp)",
                problem.robot.name()
            )
        } else {
            e.to_string()
        })
    })
}

/// The shipped classifier `clamber plan` uses when none is named for LEMUR IIb on the wall it was trained for
/// (60 degrees, friction 0.5: the paper's problems).
pub const DEFAULT_CLASSIFIER: &str = "nn";

/// The shipped classifier `clamber plan` uses when none is named for LEMUR IIb on any other wall: the
/// wall-conditioned `nn-wall` (inclines 30-90 degrees, frictions 0.3-1.0).
pub const WALL_CLASSIFIER: &str = "nn-wall";

/// The shipped robot-conditioned classifier, for robots like LEMUR IIb with other dimensions, masses and
/// torque limits.
pub const ROBOT_CLASSIFIER: &str = "nn-robot";

/// The classifier used when none is named. For LEMUR IIb, the shipped model trained for the problem's exact
/// wall (`nn` at 60 degrees and friction 0.5), else the wall-conditioned `nn-wall`. For another robot, the
/// one registered for it (closest physics), else the shipped robot-conditioned `nn-robot` when the robot lies
/// in its range, else none.
fn default_classifier(problem: &Problem) -> Result<Option<TransitionClassifier>, CliError> {
    let exact = load_classifier(DEFAULT_CLASSIFIER)?;
    if &exact.robot == problem.robot.spec() {
        if exact.physics_mismatch(&problem.terrain).is_none() {
            return classifier_for(&exact, problem, false).map(Some);
        }
        return classifier_for(&load_classifier(WALL_CLASSIFIER)?, problem, false).map(Some);
    }
    let incline = problem.terrain.incline().to_degrees();
    if let Some((path, file)) =
        clamber::learn::registry::find(problem.robot.spec(), incline, problem.terrain.friction())
    {
        crate::tell!("using the classifier registered for robot `{}`: {}", problem.robot.name(), path.display());
        return classifier_for(&file, problem, false).map(Some);
    }
    if let Some(file) = clamber::shipped::get(ROBOT_CLASSIFIER) {
        let file = file.map_err(|e| CliError::Usage(e.to_string()))?;
        if file.serves(problem.robot.spec()).is_ok() && file.robot_mismatch(problem.robot.spec()).is_none() {
            crate::tell!(
                "using the shipped robot-conditioned classifier `{ROBOT_CLASSIFIER}` for robot `{}` (it lies in the \
                 range of robots that classifier was trained on)",
                problem.robot.name()
            );
            return classifier_for(&file, problem, false).map(Some);
        }
    }
    Ok(None)
}

/// Loads a shipped classifier by name, or a model file.
pub fn load_classifier(name: &str) -> Result<ModelFile, CliError> {
    if let Some(file) = clamber::shipped::get(name) {
        return file.map_err(|e| CliError::Usage(e.to_string()));
    }
    let p = Path::new(name);
    if !p.exists() {
        let names = clamber::shipped::NAMES;
        return Err(CliError::Usage(format!(
            "--classifier `{name}`: neither a shipped classifier ({}) nor a file",
            names.join(", ")
        )));
    }
    ModelFile::load(p).map_err(|e| CliError::Usage(e.to_string()))
}

/// Runs `clamber plan`.
pub fn run(a: Args) -> Result<ExitCode, CliError> {
    if a.json && a.out.as_deref().is_some_and(crate::output::is_stdout) {
        return Err(CliError::Usage("--json and --out - both want standard output; give --out a file".into()));
    }
    let classifier_file = Path::new(a.classifier.as_deref().unwrap_or(""));
    if let Some(out) = &a.out {
        crate::output::prepare("--out", out, &[a.problem.as_path(), classifier_file], &["json"])?;
    }
    if let Some(log) = &a.log_queries {
        if crate::output::is_stdout(log) && (a.json || a.out.as_deref().is_some_and(crate::output::is_stdout)) {
            return Err(CliError::Usage("--log-queries - and --json or --out - all want standard output".into()));
        }
        if a.out.as_deref() == Some(log.as_path()) && !crate::output::is_stdout(log) {
            return Err(CliError::Usage(format!("--log-queries {}: the same file as --out", log.display())));
        }
        crate::output::prepare("--log-queries", log, &[a.problem.as_path(), classifier_file], &["jsonl"])?;
    }
    let problem: Problem = clamber::load_problem(&a.problem)?;
    crate::heuristic_weight(a.heuristic_weight)?;
    let defaults = MspSettings::default();
    // One flag, the weight of whichever goal search the chosen planner runs.
    let (fuzzy_weight, route_weight) = match a.planner {
        Which::RouteMsp => {
            (defaults.heuristic_weight, a.heuristic_weight.unwrap_or(defaults.route.goal_heuristic_weight))
        }
        _ => (a.heuristic_weight.unwrap_or(defaults.heuristic_weight), defaults.route.goal_heuristic_weight),
    };
    let settings = MspSettings {
        explore_budget: a.explore_budget,
        path_budget: a.path_budget,
        max_expansions: a.max_expansions,
        prior: a.prior,
        heuristic_weight: fuzzy_weight,
        prm_milestones: a.prm_milestones,
        prm_requery_milestones: a.prm_requery_milestones,
        max_graph: a.max_graph,
        wall_clock_s: a.time_limit,
        predict_connectability: !a.no_connectability,
        log_queries: a.log_queries.is_some(),
        route: clamber::search::RouteSettings {
            segment_length: a.segment_length,
            second_segment_length: a.second_segment_length,
            segment_expansions: a.segment_expansions,
            segment_motion_cost: a.segment_motion_cost,
            shorten_window: a.shorten_window,
            shorten_expansions: a.shorten_expansions,
            segment_tie_break: !a.no_segment_tie_break,
            goal_heuristic_weight: route_weight,
            ..Default::default()
        },
        ..MspSettings::default()
    };
    settings.validate().map_err(|e| CliError::Usage(settings_message(&e)))?;
    if let Some(n) = a.anytime.filter(|&n| n == 0 || n > 100_000) {
        return Err(CliError::Usage(format!("--anytime must be in 1..=100000 runs, got {n}")));
    }
    // Options the chosen planner does not read: say so rather than ignore them silently.
    let d = MspSettings::default();
    let fuzzy = matches!(a.planner, Which::FuzzyMsp | Which::RouteMsp);
    let unused: Vec<&str> = [
        (!fuzzy && a.posterior != PosteriorArg::Binary, "--posterior"),
        (!fuzzy && a.prior != d.prior, "--prior"),
        (!fuzzy && a.heuristic_weight.is_some(), "--heuristic-weight"),
        (a.planner != Which::RouteMsp && a.segment_length != d.route.segment_length, "--segment-length"),
        (
            a.planner != Which::RouteMsp && a.second_segment_length != d.route.second_segment_length,
            "--second-segment-length",
        ),
        (a.planner != Which::RouteMsp && a.segment_expansions != d.route.segment_expansions, "--segment-expansions"),
        (a.planner != Which::RouteMsp && a.shorten_window != d.route.shorten_window, "--shorten-window"),
        (a.planner != Which::RouteMsp && a.segment_motion_cost != d.route.segment_motion_cost, "--segment-motion-cost"),
        (a.planner != Which::RouteMsp && a.shorten_expansions != d.route.shorten_expansions, "--shorten-expansions"),
        (a.planner != Which::RouteMsp && a.no_segment_tie_break, "--no-segment-tie-break"),
        (a.planner != Which::BasicMsp && a.explore_budget != d.explore_budget, "--explore-budget"),
        (a.planner == Which::BasicMsp && a.path_budget != d.path_budget, "--path-budget"),
        (!fuzzy && a.no_connectability, "--no-connectability"),
    ]
    .into_iter()
    .filter_map(|(unused, flag)| unused.then_some(flag))
    .collect();
    if !unused.is_empty() {
        let name = clamber::search::PlannerKind::from(a.planner);
        crate::tell!(
            "warning: {} {} not used by {name}",
            unused.join(", "),
            if unused.len() == 1 { "is" } else { "are" }
        );
    }
    let (classifier, which) = match (a.planner, &a.classifier) {
        (Which::BasicMsp, given) => {
            if let Some(c) = given {
                crate::tell!("warning: --classifier {c} is ignored: basic-msp uses no classifier");
            }
            (None, Which::BasicMsp)
        }
        (which, Some(name)) => (Some(classifier_for(&load_classifier(name)?, &problem, true)?), which),
        (which, None) => match default_classifier(&problem)? {
            Some(c) => (Some(c), which),
            None => {
                crate::tell!(
                    "warning: no classifier for robot `{}` (the shipped ones serve LEMUR IIb, and robots with its \
                     hip angles, link radius and joint limits whose dimensions, masses and torque limits lie within \
                     20% of its own): planning with basic-msp; `clamber learn ROBOT.ron` makes and registers one",
                    problem.robot.name()
                );
                (None, Which::BasicMsp)
            }
        },
    };
    let posterior = match a.posterior {
        PosteriorArg::Binary => Posterior::Binary,
        PosteriorArg::Calibrated => Posterior::Calibrated,
    };
    let planner = match (which, &classifier) {
        (Which::BasicMsp, _) => Planner::Basic,
        (Which::PrunedMsp, Some(c)) => Planner::Pruned(c),
        (Which::FuzzyMsp, Some(c)) => Planner::Fuzzy(c, posterior),
        (Which::RouteMsp, Some(c)) => Planner::Route(c, posterior),
        _ => unreachable!("classifier loaded for classifier planners"),
    };
    let spin = crate::progress::spinner(&format!("{} on {}", planner.name(), problem.name));
    // Ctrl-C (or SIGTERM) cancels the run: it ends promptly with status `cancelled`.
    let stop = clamber::prm::Termination::never().or_cancel(crate::interrupt::arm());
    let result = match a.anytime {
        None => clamber::search::plan_until(&problem, planner, &settings, a.seed, &stop),
        Some(rounds) => {
            let t0 = std::time::Instant::now();
            let mut report = |r: &clamber::search::PlanResult| {
                spin.suspend(|| {
                    crate::tell!(
                        "anytime: a plan of {} motions after {:.2} s",
                        r.motions.len(),
                        t0.elapsed().as_secs_f64()
                    )
                })
            };
            clamber::search::plan_anytime(&problem, &planner, &settings, a.seed, &stop, rounds, &mut report)
        }
    }
    .map_err(|e| CliError::Usage(e.to_string()));
    crate::interrupt::disarm();
    spin.finish_and_clear();
    let result = result?;
    let s = &result.stats;
    let status = match result.status {
        PlanStatus::Found => "found".to_string(),
        PlanStatus::NotFound(clamber::prm::Exhausted::Cancelled) => "cancelled (Ctrl-C or SIGTERM)".to_string(),
        PlanStatus::NotFound(r) => format!("not found within budget: {r}"),
    };
    // Files first: a summary line to a reader that has gone (`clamber plan ... | head -1`) ends the program,
    // and must not cost the user the plan or the query log.
    if let Some(out) = &a.out {
        let info = PlannerInfo::new(&planner, a.seed, &settings);
        let file = PlanFile::new(problem.spec(), info, &result);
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
    // With the plan (or --json) on standard output, the summary goes to standard error.
    let dash = PathBuf::from("-");
    let sink =
        if a.json || a.out.as_deref().is_some_and(crate::output::is_stdout) { dash.as_path() } else { Path::new("") };
    crate::output::note(sink, format_args!("{} on {}: {status}", planner.name(), problem.name));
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
            "  transitions sampled {} ({} feasible), classified {} ({} predicted feasible); PRM queries {} ({} failed); {} expansions; extra witnesses {}",
            s.transitions_sampled,
            s.transitions_sampled_feasible,
            s.transitions_classified,
            s.transitions_predicted_feasible,
            s.prm_queries,
            s.prm_failures,
            s.expansions,
            s.components
        ),
    );
    if let Some(out) = &a.out {
        crate::output::note(
            if a.json { dash.as_path() } else { out },
            format_args!("  plan written to {}", out.display()),
        );
    }
    if let Some(log) = &a.log_queries {
        crate::output::note(
            if a.json { dash.as_path() } else { log },
            format_args!("  {} one-step queries logged to {}", result.queries.len(), log.display()),
        );
    }
    if a.json {
        let (status, reason) = match result.status {
            PlanStatus::Found => ("found", None),
            PlanStatus::NotFound(clamber::prm::Exhausted::Cancelled) => ("cancelled", None),
            PlanStatus::NotFound(r) => ("not_found", Some(r.to_string())),
        };
        let out = serde_json::json!({
            "problem": problem.name, "planner": planner.name(), "classifier": planner.classifier(),
            "seed": a.seed, "status": status, "reason": reason, "path_length": s.path_length,
            "plan_file": a.out, "stats": s,
        });
        crate::say!("{out}");
    }
    Ok(match result.status {
        PlanStatus::Found => ExitCode::SUCCESS,
        PlanStatus::NotFound(clamber::prm::Exhausted::Cancelled) => ExitCode::from(130),
        PlanStatus::NotFound(_) => ExitCode::from(1),
    })
}

/// A settings error in the words of the command line: the field is named by the flag that sets it
/// (`route.segment_length` by `--segment-length`, `wall_clock_s` by `--time-limit`).
pub fn settings_message(e: &clamber::search::SettingsError) -> String {
    let flag = match e.name() {
        "wall_clock_s" => "--time-limit".to_string(),
        "goal_heuristic_weight" => "--heuristic-weight".to_string(),
        name => format!("--{}", name.replace('_', "-")),
    };
    format!("invalid settings: {flag} must be {}, got {}", e.rule, e.value)
}

#[cfg(test)]
mod tests {
    use clamber::search::{MspSettings, RouteSettings};

    #[test]
    fn settings_errors_name_the_flags() {
        let message = |s: MspSettings| super::settings_message(&s.validate().unwrap_err());
        let d = MspSettings::default();
        let route = |r: RouteSettings| MspSettings { route: r, ..d };
        assert_eq!(
            message(route(RouteSettings { second_segment_length: -1.0, ..d.route })),
            "invalid settings: --second-segment-length must be finite and non-negative (0: one relay), got -1"
        );
        assert_eq!(
            message(route(RouteSettings { segment_length: 0.0, ..d.route })),
            "invalid settings: --segment-length must be positive and finite, got 0"
        );
        assert_eq!(message(MspSettings { max_graph: 0, ..d }), "invalid settings: --max-graph must be positive, got 0");
        assert_eq!(message(MspSettings { prior: 7.0, ..d }), "invalid settings: --prior must be in (0, 1), got 7");
        assert_eq!(
            message(MspSettings { wall_clock_s: Some(-1.0), ..d }),
            "invalid settings: --time-limit must be in (0, 10000000] s (about 115 days), got -1"
        );
    }
}
