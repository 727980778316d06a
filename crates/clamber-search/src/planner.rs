//! The multi-step planners' public face: settings, classifier wrapper, statistics, results.

use crate::graph::TransitionKey;
use clamber_learn::{Classifier, Encoder, Model, ModelFile, Transition};
use clamber_model::{Config, Robot, Stance, Terrain};
use clamber_prm::{Exhausted, PrmSettings};
use serde::{Deserialize, Serialize};
use std::time::Duration;

/// What Pruned- and Fuzzy-MSP consult before they spend sampling time on a transition: the plug-in point for
/// a classifier of your own. [`TransitionClassifier`] implements it for clamber's model files; the example
/// `crates/clamber/examples/custom_predictor.rs` implements it by hand.
///
/// Fuzzy-MSP turns [`probability`](Self::probability) into `P(T)` with the accuracies below (the paper's
/// equations (1)-(2)) or, with the calibrated posterior, with the training prior. A predictor is never
/// trusted blindly by Fuzzy-MSP: a wrong answer costs time, not success.
pub trait TransitionPredictor: Sync {
    /// The name plan files record (e.g. `nn`).
    fn name(&self) -> &str;
    /// Probability that transition `t` is non-empty. `t.holds[i]` is limb `i`'s hold in the 4-hold stance
    /// as `[x, y, normal]` (metres, radians, wall frame); the support set is the three holds other than
    /// `t.free_limb`'s. Must be in `[0, 1]`.
    fn probability(&self, t: &Transition) -> f64;
    /// Accuracy on feasible transitions (`eps+`), as measured on held-out data.
    fn eps_plus(&self) -> f64;
    /// Accuracy on infeasible transitions (`eps-`).
    fn eps_minus(&self) -> f64;
    /// Fraction of feasible transitions in the training data, for the calibrated posterior (default 0.5).
    fn training_prior(&self) -> f64 {
        0.5
    }
    /// Probability at and above which a transition is predicted feasible (Pruned-MSP, the binary posterior).
    fn threshold(&self) -> f64 {
        0.5
    }
}

/// A trained transition classifier, ready for the planners: the model, the encoder, and the accuracies and
/// priors that turn its output into a probability of feasibility.
#[derive(Debug, Clone)]
pub struct TransitionClassifier {
    /// Name (e.g. `nn`, `svm`).
    pub name: String,
    model: Model,
    encoder: Encoder,
    /// Measured accuracy on feasible transitions.
    pub eps_plus: f64,
    /// Measured accuracy on infeasible transitions.
    pub eps_minus: f64,
    /// Fraction of feasible examples in the training labels (to correct calibrated probabilities for the
    /// planner's prior).
    pub training_prior: f64,
    threshold: f64,
}

impl TransitionPredictor for TransitionClassifier {
    fn name(&self) -> &str {
        &self.name
    }
    fn probability(&self, t: &Transition) -> f64 {
        self.model.probability(&self.encoder.encode(t))
    }
    fn eps_plus(&self) -> f64 {
        self.eps_plus
    }
    fn eps_minus(&self) -> f64 {
        self.eps_minus
    }
    fn training_prior(&self) -> f64 {
        self.training_prior
    }
    fn threshold(&self) -> f64 {
        self.threshold
    }
}

impl TransitionClassifier {
    /// Wraps a model file, taking `eps+`, `eps-` and the training prior from its cross-validation figures.
    pub fn from_file(file: &ModelFile, robot: &Robot) -> Result<TransitionClassifier, PlanError> {
        let ev = file.evaluation.as_ref().ok_or_else(|| PlanError::NoAccuracies { model: file.name.clone() })?;
        if &file.robot != robot.spec() {
            return Err(PlanError::WrongRobot {
                model: file.name.clone(),
                trained_for: file.robot.name.clone(),
                robot: robot.name().to_owned(),
            });
        }
        Ok(TransitionClassifier {
            name: file.name.clone(),
            model: file.model.clone(),
            encoder: Encoder::new(robot)?,
            eps_plus: ev.pooled.eps_plus,
            eps_minus: ev.pooled.eps_minus,
            training_prior: ev.prior_positive,
            threshold: 0.5,
        })
    }

    /// The same classifier with another decision threshold (default 0.5), in `[0, 1]`. A lower one trades
    /// `eps-` for `eps+` (fewer feasible transitions pruned, more infeasible ones sampled); the accuracies
    /// recorded in the model file were measured at 0.5.
    pub fn with_threshold(mut self, threshold: f64) -> Result<TransitionClassifier, PlanError> {
        if !(0.0..=1.0).contains(&threshold) {
            return Err(PlanError::Settings(format!("the classifier threshold must be in [0, 1], got {threshold}")));
        }
        self.threshold = threshold;
        Ok(self)
    }

    /// The transition of `key` on `terrain`.
    pub fn transition(terrain: &Terrain, key: &TransitionKey) -> Transition {
        Transition {
            holds: std::array::from_fn(|i| {
                let h = terrain.hold(key.stance.hold(i).expect("4-hold stance")).expect("hold exists");
                [h.pos.x, h.pos.y, h.normal_angle]
            }),
            free_limb: key.free_limb,
        }
    }

    /// The model's probability for `key` on `terrain`.
    pub fn probability_at(&self, terrain: &Terrain, key: &TransitionKey) -> f64 {
        TransitionPredictor::probability(self, &Self::transition(terrain, key))
    }
}

/// How Fuzzy-MSP turns the classifier's output into `P(T)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Posterior {
    /// The paper's equations (1)-(2): the binary label and the measured `eps+`, `eps-` with prior `P+`.
    Binary,
    /// The model's calibrated probability, corrected from the training prior to the planner's prior `P+`
    /// (Bayes' rule on the odds).
    Calibrated,
}

impl Posterior {
    /// `P(T)` given the model probability `p`, classifier accuracies and the prior `prior` (`P+`).
    pub fn probability(self, p: f64, c: &dyn TransitionPredictor, prior: f64) -> f64 {
        let pp = prior;
        let pm = 1.0 - prior;
        let q = match self {
            Posterior::Binary => {
                let (ep, em) = (c.eps_plus(), c.eps_minus());
                if p >= c.threshold() {
                    pp * ep / (pp * ep + pm * (1.0 - em))
                } else {
                    pp * (1.0 - ep) / (pm * em + pp * (1.0 - ep))
                }
            }
            Posterior::Calibrated => {
                let t = c.training_prior().clamp(1e-6, 1.0 - 1e-6);
                let odds = (p / (1.0 - p).max(1e-12)) * (pp / pm) / (t / (1.0 - t));
                odds / (1.0 + odds)
            }
        };
        // A predictor whose accuracies leave the posterior undefined gets the prior.
        if q.is_nan() { prior } else { q.clamp(1e-6, 1.0) }
    }
}

/// Which multi-step planner, with the predictor it consults.
#[derive(Clone, Copy)]
pub enum Planner<'a> {
    /// Basic-MSP: lazy breadth-first search, every transition met sampled with `explore_budget`.
    Basic,
    /// Pruned-MSP: breadth-first over transitions the predictor says are feasible.
    Pruned(&'a dyn TransitionPredictor),
    /// Fuzzy-MSP: uniform-cost search on `-sum ln P(T)`.
    Fuzzy(&'a dyn TransitionPredictor, Posterior),
}

/// The three multi-step planners by name, without their predictors: what plan files record and command
/// lines name. `basic-msp`, `pruned-msp` and `fuzzy-msp` parse (as do `basic`, `pruned`, `fuzzy`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PlannerKind {
    /// Basic-MSP.
    Basic,
    /// Pruned-MSP.
    Pruned,
    /// Fuzzy-MSP.
    Fuzzy,
}

impl PlannerKind {
    /// All three, in the paper's order.
    pub const ALL: [PlannerKind; 3] = [PlannerKind::Basic, PlannerKind::Pruned, PlannerKind::Fuzzy];
    /// The name plan files use.
    pub fn name(self) -> &'static str {
        match self {
            PlannerKind::Basic => "basic-msp",
            PlannerKind::Pruned => "pruned-msp",
            PlannerKind::Fuzzy => "fuzzy-msp",
        }
    }
    /// Whether the planner consults a predictor.
    pub fn uses_predictor(self) -> bool {
        self != PlannerKind::Basic
    }
}

impl std::fmt::Display for PlannerKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for PlannerKind {
    type Err = PlanError;
    fn from_str(s: &str) -> Result<PlannerKind, PlanError> {
        match s {
            "basic-msp" | "basic" => Ok(PlannerKind::Basic),
            "pruned-msp" | "pruned" => Ok(PlannerKind::Pruned),
            "fuzzy-msp" | "fuzzy" => Ok(PlannerKind::Fuzzy),
            other => {
                Err(PlanError::Settings(format!("`{other}` is not a planner (basic-msp, pruned-msp or fuzzy-msp)")))
            }
        }
    }
}

impl std::fmt::Display for Planner<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::fmt::Debug for Planner<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Planner::Basic => write!(f, "Basic"),
            Planner::Pruned(c) => write!(f, "Pruned({})", c.name()),
            Planner::Fuzzy(c, p) => write!(f, "Fuzzy({}, {p:?})", c.name()),
        }
    }
}

impl Planner<'_> {
    /// The name used in plan files: `basic-msp`, `pruned-msp`, `fuzzy-msp`.
    pub fn name(&self) -> &'static str {
        self.kind().name()
    }
    /// Which planner, without its predictor.
    pub fn kind(&self) -> PlannerKind {
        match self {
            Planner::Basic => PlannerKind::Basic,
            Planner::Pruned(_) => PlannerKind::Pruned,
            Planner::Fuzzy(..) => PlannerKind::Fuzzy,
        }
    }
    /// The classifier's name, if any.
    pub fn classifier(&self) -> Option<&str> {
        match self {
            Planner::Basic => None,
            Planner::Pruned(c) | Planner::Fuzzy(c, _) => Some(c.name()),
        }
    }
}

/// Budgets and parameters of the multi-step planners.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MspSettings {
    /// Basic-MSP: sampler budget per transition met (the paper's low "time limit").
    pub explore_budget: u64,
    /// Pruned- and Fuzzy-MSP: sampler budget per transition on a candidate path (high).
    pub path_budget: u64,
    /// Budget for sampling a start configuration when the problem gives none.
    pub start_budget: u64,
    /// Milestone attempts per one-step PRM query.
    pub prm_milestones: u64,
    /// Milestone attempts of a one-step query through a stance whose roadmap (kept from earlier queries) already
    /// has `prm_milestones` milestones.
    #[serde(default = "default_prm_requery_milestones")]
    pub prm_requery_milestones: u64,
    /// Sampler budget per PRM milestone.
    pub prm_samples_per_milestone: u64,
    /// Node expansions before giving up.
    pub max_expansions: u64,
    /// Cap on the search graph's size, in nodes plus edges; the search ends "not found within budget"
    /// ([`Exhausted::Memory`]) when it is reached. Bounds the memory of a
    /// run: the default of 10,000,000 measured 0.48 GB peak on the tall walls of `fixtures/problems/` and 1.24 GB on
    /// a wall of 10,000 dense holds (`docs/reliability.md`).
    #[serde(default = "default_max_graph")]
    pub max_graph: u64,
    /// Optional wall-clock cap (s); without it a run is a pure function of problem, settings and seed.
    pub wall_clock_s: Option<f64>,
    /// Prior `P+` of a feasible transition among those the planner meets (Fuzzy-MSP).
    pub prior: f64,
    /// Fuzzy-MSP only: weight of the goal-distance term that orders the frontier by
    /// `g + w * c * ceil(D / B)` (`D` the nearest current hold's distance to the goal, `B` the largest hand
    /// spacing, `c` the cost of a predicted-feasible transition). 0 is the paper's uniform-cost search.
    pub heuristic_weight: f64,
}

fn default_prm_requery_milestones() -> u64 {
    MspSettings::default().prm_requery_milestones
}

fn default_max_graph() -> u64 {
    10_000_000
}

impl Default for MspSettings {
    fn default() -> Self {
        MspSettings {
            explore_budget: 1000,
            path_budget: 30_000,
            start_budget: 200_000,
            prm_milestones: 300,
            prm_requery_milestones: 50,
            prm_samples_per_milestone: 200,
            max_expansions: 1_000_000,
            max_graph: default_max_graph(),
            wall_clock_s: None,
            prior: 0.1,
            heuristic_weight: 0.0,
        }
    }
}

impl MspSettings {
    /// Checks the settings.
    pub fn validate(&self) -> Result<(), PlanError> {
        let bad = |m: &str| Err(PlanError::Settings(m.into()));
        if self.explore_budget == 0 || self.path_budget == 0 || self.start_budget == 0 {
            return bad("sampler budgets must be positive");
        }
        if self.prm_milestones == 0
            || self.prm_requery_milestones == 0
            || self.prm_samples_per_milestone == 0
            || self.max_expansions == 0
            || self.max_graph == 0
        {
            return bad("PRM budgets, max_expansions and max_graph must be positive");
        }
        if !(self.prior > 0.0 && self.prior < 1.0) {
            return bad("prior must be in (0, 1)");
        }
        if !(self.heuristic_weight >= 0.0 && self.heuristic_weight.is_finite()) {
            return bad("heuristic_weight must be finite and non-negative");
        }
        if self.wall_clock_s.is_some_and(|t| !(t > 0.0 && t <= MAX_WALL_CLOCK_S)) {
            return bad("the time limit (wall_clock_s) must be positive and at most 10^7 s (about 115 days)");
        }
        Ok(())
    }

    pub(crate) fn prm(&self) -> PrmSettings {
        PrmSettings {
            budget: clamber_prm::Budget::count(self.prm_milestones),
            samples_per_milestone: self.prm_samples_per_milestone,
            ..PrmSettings::default()
        }
    }

    pub(crate) fn wall_clock(&self) -> Option<Duration> {
        // `validate` bounds the value; `try_from` keeps an unvalidated one from panicking.
        self.wall_clock_s.and_then(|s| Duration::try_from_secs_f64(s).ok())
    }
}

/// The longest time limit a run accepts (s).
pub const MAX_WALL_CLOCK_S: f64 = 1e7;

/// Seconds spent per phase (docs/formats.md `stats.time_s`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct PhaseTimes {
    /// Transition and start-configuration sampling.
    pub sampling: f64,
    /// Running the classifier.
    pub classifier: f64,
    /// One-step PRM planning.
    pub planning: f64,
    /// Everything else (graph operations, set-up).
    pub other: f64,
    /// Wall-clock total.
    pub total: f64,
}

/// Counters of a run (docs/formats.md `stats`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct MspStats {
    /// Time per phase (absent from plan files written without times, e.g. `clamber plan --no-times`).
    #[serde(default)]
    pub time_s: PhaseTimes,
    /// Transitions the sampler ran on.
    pub transitions_sampled: u64,
    /// Of which a witness was found.
    pub transitions_sampled_feasible: u64,
    /// Transitions the classifier ran on.
    pub transitions_classified: u64,
    /// Of which predicted feasible (probability at least 0.5).
    pub transitions_predicted_feasible: u64,
    /// Transitions sampled without finding a witness.
    pub sampling_failures: u64,
    /// One-step PRM queries.
    pub prm_queries: u64,
    /// Of which failed.
    pub prm_failures: u64,
    /// One-step motions in the plan.
    pub path_length: u64,
    /// Search nodes expanded.
    pub expansions: u64,
}

/// One one-step motion of a plan.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Motion {
    /// The stance the motion goes through.
    pub stance: Stance,
    /// Waypoints (docs/model.md section 6).
    pub waypoints: Vec<Config>,
}

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlanStatus {
    /// A plan was found.
    Found,
    /// No plan within the budgets (never a proof that none exists), or cancelled.
    NotFound(Exhausted),
}

/// A run's outcome.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanResult {
    /// How it ended.
    pub status: PlanStatus,
    /// The motions (empty unless found).
    pub motions: Vec<Motion>,
    /// The 4-hold stance reached by grasping the goal hold.
    pub goal_stance: Option<Stance>,
    /// Counters.
    pub stats: MspStats,
}

/// Why a run could not start (never why a plan was not found: that is a [`PlanStatus`]).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlanError {
    /// Invalid settings; the text names the setting and its allowed range.
    #[error("invalid planner settings: {0}")]
    Settings(String),
    /// The model file has no cross-validated accuracies, which Fuzzy-MSP's posterior needs.
    #[error("classifier: model `{model}` has no cross-validated accuracies (train it with --folds)")]
    NoAccuracies {
        /// The model's name.
        model: String,
    },
    /// The model was trained for another robot.
    #[error("classifier: model `{model}` was trained for robot `{trained_for}`")]
    WrongRobot {
        /// The model's name.
        model: String,
        /// The robot it was trained for.
        trained_for: String,
        /// The problem's robot.
        robot: String,
    },
    /// The robot has no canonical encoding (its hips are not evenly spaced).
    #[error("classifier: {0}")]
    Encoding(#[from] clamber_learn::EncodingError),
    /// The start stance does not have four holds.
    #[error("problem: the start stance must have 4 holds")]
    StartStance,
    /// The start stance's support could not be set up.
    #[error("problem: {0}")]
    Statics(#[from] clamber_statics::StaticsError),
    /// The problem's start configuration fails a feasibility test.
    #[error("problem: the start configuration is infeasible: {0}")]
    InfeasibleStart(clamber_statics::Failure),
}
