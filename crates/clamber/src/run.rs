//! Planning the way `clamber plan` does: the planner and classifier chosen for the problem, the run, and its
//! plan file. [`plan_default`] is `clamber plan PROBLEM` with no options; [`PlanJob`] takes every option.
//!
//! ```
//! let problem = clamber::shipped::problem("paper-4").unwrap();
//! let planned = clamber::plan_default(&problem).unwrap();
//! assert!(planned.found());
//! clamber::verify::verify_plan(&planned.file).unwrap();
//! ```

use crate::classifier::{Choice, ChoiceError};
use crate::model::Problem;
use crate::prm::Termination;
use crate::search::{
    MspSettings, PlanError, PlanFile, PlanResult, PlanStatus, Planner, PlannerInfo, PlannerKind, Posterior,
};

/// What to plan with. The default is `clamber plan`'s: Route-MSP, the default classifier, the Binary
/// posterior, seed 1, the default settings, no anytime rounds.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanOptions {
    /// The planner asked for (Basic-MSP is used instead when no classifier serves the robot).
    pub planner: PlannerKind,
    /// A shipped classifier's name or a model file; `None`: the default choice ([`crate::classifier`]).
    pub classifier: Option<String>,
    /// How Fuzzy- and Route-MSP turn probabilities into costs.
    pub posterior: Posterior,
    /// The seed of every random choice.
    pub seed: u64,
    /// Budgets and parameters.
    pub settings: MspSettings,
    /// Anytime: after the first plan, up to this many more runs with other seeds, the shortest plan kept.
    pub anytime: Option<usize>,
}

impl Default for PlanOptions {
    fn default() -> Self {
        PlanOptions {
            planner: PlannerKind::Route,
            classifier: None,
            posterior: Posterior::Binary,
            seed: 1,
            settings: MspSettings::default(),
            anytime: None,
        }
    }
}

/// Why a plan could not be started.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// No classifier could be had.
    #[error("{0}")]
    Classifier(ChoiceError),
    /// The planner refused the problem or the settings.
    #[error("{0}")]
    Plan(PlanError),
}

impl From<ChoiceError> for RunError {
    fn from(e: ChoiceError) -> RunError {
        RunError::Classifier(e)
    }
}

impl From<PlanError> for RunError {
    fn from(e: PlanError) -> RunError {
        RunError::Plan(e)
    }
}

/// A planner ready to run on one problem: its classifier chosen and wrapped, its settings checked.
#[derive(Debug)]
pub struct PlanJob {
    options: PlanOptions,
    kind: PlannerKind,
    choice: Option<Choice>,
    /// What the user should know about the choices made (a classifier for other physics, the registered one
    /// used, Basic-MSP for want of a classifier), one message each.
    pub notes: Vec<String>,
}

/// A finished run: the result and its plan file.
#[derive(Debug, Clone)]
pub struct Planned {
    /// The run's result.
    pub result: PlanResult,
    /// The plan file: the problem, the planner's record, the motions and counters.
    pub file: PlanFile,
}

impl Planned {
    /// Whether a plan was found.
    pub fn found(&self) -> bool {
        self.result.status == PlanStatus::Found
    }

    /// Writes the plan file (JSON, with the measured times), atomically.
    pub fn save(&self, path: impl AsRef<std::path::Path>) -> Result<(), crate::model::ModelError> {
        let mut text = self.file.to_json(true);
        text.push('\n');
        crate::model::io::write_atomic(path.as_ref(), text.as_bytes())
    }
}

impl PlanJob {
    /// Chooses the classifier for `problem` as `options` ask and checks the settings.
    pub fn new(problem: &Problem, options: &PlanOptions) -> Result<PlanJob, RunError> {
        PlanJob::build(problem, options, None)
    }

    /// A job that plans with `model`, a classifier already in memory (trained by
    /// [`TrainSpec`](crate::learn::pipeline::TrainSpec), loaded from anywhere), instead of the one
    /// `options.classifier` names; `source` is the name plan files record for it. Basic-MSP ignores it.
    ///
    /// ```
    /// let problem = clamber::shipped::problem("paper-4").unwrap();
    /// let model = clamber::shipped::load("nn-large").unwrap();
    /// let job = clamber::PlanJob::with_model(&problem, &Default::default(), &model, "nn-large").unwrap();
    /// let planned = job.run(&problem, &clamber::prm::Termination::never(), None).unwrap();
    /// assert!(planned.found());
    /// assert_eq!(planned.file.planner.classifier.as_deref(), Some("nn-large"));
    /// ```
    pub fn with_model(
        problem: &Problem,
        options: &PlanOptions,
        model: &crate::learn::ModelFile,
        source: &str,
    ) -> Result<PlanJob, RunError> {
        let choice = crate::classifier::wrap(model, problem, true, source)?;
        PlanJob::build(problem, &PlanOptions { classifier: Some(source.to_owned()), ..options.clone() }, Some(choice))
    }

    fn build(problem: &Problem, options: &PlanOptions, given: Option<Choice>) -> Result<PlanJob, RunError> {
        options.settings.validate().map_err(PlanError::from)?;
        let mut notes = Vec::new();
        let (choice, kind) = match (options.planner, &options.classifier) {
            (PlannerKind::Basic, given) => {
                if let Some(c) = given {
                    notes.push(format!("warning: the classifier {c} is ignored: basic-msp uses no classifier"));
                }
                (None, PlannerKind::Basic)
            }
            (kind, Some(name)) => match given {
                Some(choice) => (Some(choice), kind),
                None => (Some(crate::classifier::named(name, problem)?), kind),
            },
            (kind, None) => match crate::classifier::default_for(problem)? {
                Some(choice) => (Some(choice), kind),
                None => {
                    notes.push(crate::classifier::none_note(problem));
                    (None, PlannerKind::Basic)
                }
            },
        };
        if let Some(c) = &choice {
            notes.splice(0..0, c.notes.iter().cloned());
        }
        Ok(PlanJob { options: options.clone(), kind, choice, notes })
    }

    /// The planner that runs: the one asked for, with its classifier (Basic-MSP without one).
    pub fn planner(&self) -> Planner<'_> {
        let posterior = self.options.posterior;
        match (self.kind, &self.choice) {
            (PlannerKind::Pruned, Some(c)) => Planner::Pruned(&c.classifier),
            (PlannerKind::Fuzzy, Some(c)) => Planner::Fuzzy(&c.classifier, posterior),
            (PlannerKind::Route, Some(c)) => Planner::Route(&c.classifier, posterior),
            _ => Planner::Basic,
        }
    }

    /// The options it runs with.
    pub fn options(&self) -> &PlanOptions {
        &self.options
    }

    /// Plans `problem` (the one the job was made for) until a plan is found, a budget runs out or `stop` fires;
    /// `on_plan` hears of every plan an anytime run improves on.
    pub fn run(
        &self,
        problem: &Problem,
        stop: &Termination,
        on_plan: Option<&mut dyn FnMut(&PlanResult)>,
    ) -> Result<Planned, PlanError> {
        let planner = self.planner();
        let o = &self.options;
        let result = match (o.anytime, on_plan) {
            (None, _) => crate::search::plan_until(problem, planner, &o.settings, o.seed, stop)?,
            (Some(rounds), Some(report)) => {
                crate::search::plan_anytime(problem, &planner, &o.settings, o.seed, stop, rounds, report)?
            }
            (Some(rounds), None) => {
                crate::search::plan_anytime(problem, &planner, &o.settings, o.seed, stop, rounds, &mut |_| ())?
            }
        };
        let info = PlannerInfo::new(&planner, o.seed, &o.settings);
        let file = PlanFile::new(problem.spec(), info, &result);
        Ok(Planned { result, file })
    }
}

/// Plans `problem` as `clamber plan PROBLEM` does with no options: Route-MSP with the classifier chosen for
/// the problem's robot and wall, seed 1, the default settings, no time limit.
pub fn plan_default(problem: &Problem) -> Result<Planned, RunError> {
    Ok(PlanJob::new(problem, &PlanOptions::default())?.run(problem, &Termination::never(), None)?)
}
