//! Replanning a plan file on the wall (`clamber replan`): the robot has executed a plan up to a motion, and the
//! wall turned out other than the map said; a new plan from there, on the changed wall, with the planner and
//! classifier the plan was made with. The search and what it reuses are
//! [`clamber_search::replan`](mod@crate::search::replan).
//!
//! ```
//! use clamber::search::WallChange;
//! let problem = clamber::shipped::problem("wall-3m").unwrap();
//! let planned = clamber::plan_default(&problem).unwrap();
//! // The hold the robot is to grasp at its 11th motion broke.
//! let next = planned.file.motions[12].stance;
//! let broken = (0..4).filter_map(|l| next.hold(l)).find(|h| !planned.file.motions[10].stance.uses(*h)).unwrap();
//! let change = WallChange { removed: vec![broken], moved: vec![] };
//! let options = clamber::replan::ReplanOptions { at: 10, change, ..Default::default() };
//! let replanned = clamber::replan::replan_file(&planned.file, &options).unwrap();
//! assert!(replanned.planned.found());
//! clamber::verify::verify_plan(&replanned.planned.file).unwrap();
//! ```

use crate::classifier::ChoiceError;
use crate::model::Problem;
use crate::prm::Termination;
use crate::search::{MspSettings, PlanFile, PlanFileStatus, PlannerInfo, PlannerKind, Repair, ReplanError, WallChange};
use crate::{PlanJob, PlanOptions, Planned, RunError};
use std::path::Path;

/// What to replan.
#[derive(Debug, Clone, Default)]
pub struct ReplanOptions {
    /// The motion the robot has reached: motions `0..at` are done.
    pub at: usize,
    /// What is different on the wall.
    pub change: WallChange,
    /// The seed; `None`: the plan's own.
    pub seed: Option<u64>,
    /// A wall-clock cap (s) for the replanning; `None`: the plan's own setting.
    pub time_limit: Option<f64>,
    /// The cap on a detour's effort (s of the effort model,
    /// [`RouteSettings::repair_max_effort_s`](crate::search::RouteSettings::repair_max_effort_s)), past which
    /// the rest is planned again; `None`: the plan's own setting.
    pub repair_max_effort_s: Option<f64>,
    /// The classifier to plan with, a shipped name or a model file; `None`: the one the plan records (by its
    /// name: shipped, or the one the default choice gives, e.g. a registered model).
    pub classifier: Option<String>,
    /// A classifier in memory to plan with instead (e.g. one trained and not saved), and the name plan files
    /// record for it.
    pub model: Option<(crate::learn::ModelFile, String)>,
    /// Stops the run from outside (a cancel flag, a deadline).
    pub stop: Termination,
}

/// A replanning's result.
#[derive(Debug, Clone)]
pub struct Replanned {
    /// The new plan and its plan file, whose problem is the changed wall starting where the robot stands.
    pub planned: Planned,
    /// How many of its motions are the old plan's.
    pub reused: usize,
    /// How it was made: the old plan's rest, its stances with a hold in place, a detour rejoining it, a bridge
    /// past the change and a detour from there, or the rest planned again ([`Repair`]).
    pub how: Repair,
}

/// Why a replanning could not start.
#[derive(Debug, thiserror::Error)]
pub enum ReplanFileError {
    /// The plan file's problem does not load.
    #[error("the plan's problem: {0}")]
    Problem(crate::model::ModelError),
    /// The plan has no plan to continue (its status is not `found`).
    #[error("the plan's status is `{0}`: there is no plan to continue")]
    NotFound(PlanFileStatus),
    /// The planner or classifier the plan records cannot be had again.
    #[error("{0}")]
    Run(RunError),
    /// The change or the motion cannot be replanned from.
    #[error("{0}")]
    Replan(ReplanError),
}

/// Replans `file` as `options` say, with the planner, classifier, posterior and settings it records.
pub fn replan_file(file: &PlanFile, options: &ReplanOptions) -> Result<Replanned, ReplanFileError> {
    if file.status != PlanFileStatus::Found {
        return Err(ReplanFileError::NotFound(file.status));
    }
    let problem =
        Problem::from_spec(&file.problem, Path::new("."), "plan.problem").map_err(ReplanFileError::Problem)?;
    let recorded = &file.planner;
    let planner: PlannerKind = recorded
        .name
        .parse()
        .map_err(|e: crate::search::SettingsError| ReplanFileError::Run(RunError::Plan(e.into())))?;
    let mut settings: MspSettings = recorded.settings.msp;
    if options.time_limit.is_some() {
        settings.wall_clock_s = options.time_limit;
    }
    if let Some(cap) = options.repair_max_effort_s {
        settings.route.repair_max_effort_s = cap;
    }
    let seed = options.seed.unwrap_or(recorded.seed);
    let posterior = recorded.settings.posterior.unwrap_or(crate::search::Posterior::Binary);
    let plan_options = PlanOptions { planner, classifier: None, posterior, seed, settings, anytime: None };
    let named =
        |name: &str| PlanJob::new(&problem, &PlanOptions { classifier: Some(name.to_owned()), ..plan_options.clone() });
    // The classifier given, else the one the plan records: by its name when that is a shipped classifier or a
    // file, else the default choice when that is the one recorded (a registered model is recorded by its
    // model's name, not by a file). Each loads the classifier once.
    let job = match (&options.model, &options.classifier, &recorded.classifier) {
        (Some((model, name)), _, _) => PlanJob::with_model(&problem, &plan_options, model, name),
        (None, Some(given), _) => named(given),
        (None, None, Some(name)) if crate::shipped::NAMES.contains(&name.as_str()) || Path::new(name).is_file() => {
            named(name)
        }
        (None, None, name) => {
            PlanJob::new(&problem, &plan_options).and_then(|job| match (name, job.planner().classifier()) {
                (Some(name), chosen) if chosen != Some(name.as_str()) => {
                    Err(RunError::Classifier(ChoiceError::Unknown(name.clone())))
                }
                _ => Ok(job),
            })
        }
    }
    .map_err(ReplanFileError::Run)?;
    let planner = job.planner();
    let goal_stance = file.goal_stance.ok_or(ReplanFileError::NotFound(file.status))?;
    let (at, change) = (options.at, &options.change);
    let (stop, motions) = (&options.stop, &file.motions);
    let r = crate::search::replan(&planner, &problem, motions, goal_stance, at, change, &settings, seed, stop)
        .map_err(ReplanFileError::Replan)?;
    let info = PlannerInfo::new(&planner, seed, &settings);
    let new_file = PlanFile::new(r.problem.spec(), info, &r.result);
    Ok(Replanned { planned: Planned { result: r.result, file: new_file }, reused: r.reused, how: r.how })
}
