//! The multi-step planners' public face: which planner, its settings, statistics, results and errors.

use crate::connect::MotionQuery;
use crate::predictor::{ClassifierError, Posterior, TransitionPredictor};
use crate::route::RouteSettings;
use clamber_model::error::show;
use clamber_model::{Config, Stance};
use clamber_prm::{Exhausted, PrmSettings};
use serde::{Deserialize, Serialize};
use std::time::{Duration, Instant};

/// Which multi-step planner, with the predictor it consults.
#[derive(Clone, Copy)]
pub enum Planner<'a> {
    /// Basic-MSP: lazy breadth-first search, every transition met sampled with `explore_budget`.
    Basic,
    /// Pruned-MSP: breadth-first over transitions the predictor says are feasible.
    Pruned(&'a dyn TransitionPredictor),
    /// Fuzzy-MSP: uniform-cost search on `-sum ln P(T)`.
    Fuzzy(&'a dyn TransitionPredictor, Posterior),
    /// Route-MSP: long climbs as a relay of short Fuzzy-MSP searches along a coarse route over the holds
    /// ([`crate::route`]); a goal near the start is planned by Fuzzy-MSP directly.
    Route(&'a dyn TransitionPredictor, Posterior),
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
    /// Route-MSP.
    Route,
}

impl PlannerKind {
    /// All of them: the paper's three in its order, then Route-MSP.
    pub const ALL: [PlannerKind; 4] = [PlannerKind::Basic, PlannerKind::Pruned, PlannerKind::Fuzzy, PlannerKind::Route];
    /// The name plan files use.
    pub fn name(self) -> &'static str {
        match self {
            PlannerKind::Basic => "basic-msp",
            PlannerKind::Pruned => "pruned-msp",
            PlannerKind::Fuzzy => "fuzzy-msp",
            PlannerKind::Route => "route-msp",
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
            "route-msp" | "route" => Ok(PlannerKind::Route),
            other => Err(PlanError::Settings(format!(
                "`{other}` is not a planner (basic-msp, pruned-msp, fuzzy-msp or route-msp)"
            ))),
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
            Planner::Route(c, p) => write!(f, "Route({}, {p:?})", c.name()),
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
            Planner::Route(..) => PlannerKind::Route,
        }
    }
    /// The classifier's name, if any.
    pub fn classifier(&self) -> Option<&str> {
        match self {
            Planner::Basic => None,
            Planner::Pruned(c) | Planner::Fuzzy(c, _) | Planner::Route(c, _) => Some(c.name()),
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
    /// Failed one-step PRM queries before giving up ("not found within budget", [`Exhausted::Count`]); none by
    /// default. A failure counts its share of a full query's budget: one that had the short re-query budget
    /// (`prm_requery_milestones`, given to roadmaps already built and to motions predicted hard) counts 50/300.
    /// Route-MSP's segments use [`RouteSettings::segment_prm_failures`].
    #[serde(default)]
    pub max_prm_failures: Option<u64>,
    /// Route-MSP's parameters.
    #[serde(default)]
    pub route: RouteSettings,
    /// Fuzzy-MSP only: weight of the goal-distance term that orders the frontier by `g + w * c * m` (`m` a
    /// lower bound on the motions left to grasping the goal from reach geometry, over all four limbs; `c` the
    /// cost of a predicted-feasible transition). 0 is the paper's uniform-cost search; 1 is A* on a bound that
    /// never overestimates while the transitions ahead are unsampled; above 1 the search is focused and no
    /// longer least-cost.
    pub heuristic_weight: f64,
    /// Fuzzy-MSP: before a candidate path's one-step motions are planned, a motion whose predicted
    /// connectability `P` is below 1/2 (its ends put a contact limb on different elbow branches, or the chassis
    /// moves far; `connect.rs` of this crate) adds `-ln P` to its edge's cost, so that the search looks for a
    /// cheaper path first, and gets the short re-query budget (`prm_requery_milestones`) when it is tried.
    /// Route-MSP's segments use only the budget part. `false` plans every motion of a candidate path as it
    /// comes, with the full budget, as the paper does.
    #[serde(default = "default_true")]
    pub predict_connectability: bool,
    /// Record every one-step query in [`PlanResult::queries`]: what predicted it and how it went.
    #[serde(default)]
    pub log_queries: bool,
}

fn default_true() -> bool {
    true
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
            max_prm_failures: None,
            route: RouteSettings::default(),
            predict_connectability: true,
            log_queries: false,
        }
    }
}

impl MspSettings {
    /// Checks the settings; an error names the field, the rule and the value given.
    pub fn validate(&self) -> Result<(), PlanError> {
        let bad = |m: String| Err(PlanError::Settings(m));
        let positive = [
            ("explore_budget", self.explore_budget),
            ("path_budget", self.path_budget),
            ("start_budget", self.start_budget),
            ("prm_milestones", self.prm_milestones),
            ("prm_requery_milestones", self.prm_requery_milestones),
            ("prm_samples_per_milestone", self.prm_samples_per_milestone),
            ("max_expansions", self.max_expansions),
            ("max_graph", self.max_graph),
            ("max_prm_failures", self.max_prm_failures.unwrap_or(1)),
        ];
        if let Some(field) = first_zero(&positive) {
            return bad(format!("{field} must be positive, got 0"));
        }
        if !(self.prior > 0.0 && self.prior < 1.0) {
            return bad(format!("prior must be in (0, 1), got {}", show(self.prior)));
        }
        if !(self.heuristic_weight >= 0.0 && self.heuristic_weight <= MAX_HEURISTIC_WEIGHT) {
            return bad(format!(
                "heuristic_weight must be in [0, {MAX_HEURISTIC_WEIGHT}], got {}",
                show(self.heuristic_weight)
            ));
        }
        if let Some(t) = self.wall_clock_s.filter(|&t| !(t > 0.0 && t <= MAX_WALL_CLOCK_S)) {
            return bad(format!("wall_clock_s must be in (0, 10000000] s (about 115 days), got {}", show(t)));
        }
        self.route.validate()
    }

    pub(crate) fn prm(&self) -> PrmSettings {
        PrmSettings {
            budget: clamber_prm::Budget::count(self.prm_milestones),
            samples_per_milestone: self.prm_samples_per_milestone,
            ..PrmSettings::default()
        }
    }

    /// `stop`, and also this run's wall clock counted from `start`, if the settings have one: the one
    /// termination a run hands down to its searches, samplers and PRM queries.
    pub(crate) fn termination(&self, stop: &clamber_prm::Termination, start: Instant) -> clamber_prm::Termination {
        match self.wall_clock().and_then(|d| start.checked_add(d)) {
            Some(deadline) => stop.clone().or_at(deadline),
            None => stop.clone(),
        }
    }

    pub(crate) fn wall_clock(&self) -> Option<Duration> {
        // `validate` bounds the value; `try_from` keeps an unvalidated one from panicking.
        self.wall_clock_s.and_then(|s| Duration::try_from_secs_f64(s).ok())
    }
}

/// The name of the first of `fields` whose value is 0 (budgets and caps that must be positive).
pub(crate) fn first_zero(fields: &[(&'static str, u64)]) -> Option<&'static str> {
    fields.iter().find(|(_, v)| *v == 0).map(|(f, _)| *f)
}

/// The longest time limit a run accepts (s).
pub const MAX_WALL_CLOCK_S: f64 = 1e7;

/// The largest goal-distance weight ([`MspSettings::heuristic_weight`], [`RouteSettings::goal_heuristic_weight`])
/// a run accepts. At 1000 a motion left costs a thousand times a predicted-feasible transition, so the search
/// is already greedy on the bound; larger weights change nothing but the risk of overflowing the costs
/// (`1e308` times a distance is infinite).
pub const MAX_HEURISTIC_WEIGHT: f64 = 1000.0;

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

impl PhaseTimes {
    /// Sets the total to the time since `start` and `other` to what the phases do not account for.
    pub(crate) fn close(&mut self, start: Instant) {
        self.total = start.elapsed().as_secs_f64();
        self.other = (self.total - self.sampling - self.classifier - self.planning).max(0.0);
    }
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
    /// Witnesses found beyond a transition's first, each kept with nodes of its own: another component
    /// (elbow-branch combination or connected region) of a transition, reachable from a predecessor that its
    /// first witness is not (absent from plan files written before it existed).
    #[serde(default)]
    pub components: u64,
}

impl MspStats {
    /// Adds `other`'s counters and phase times to these (not the total time, which is wall-clock, nor the path
    /// length): how a run made of several searches (Route-MSP's segments, anytime rounds) counts its work.
    pub fn accumulate(&mut self, other: &MspStats) {
        self.transitions_sampled += other.transitions_sampled;
        self.transitions_sampled_feasible += other.transitions_sampled_feasible;
        self.transitions_classified += other.transitions_classified;
        self.transitions_predicted_feasible += other.transitions_predicted_feasible;
        self.sampling_failures += other.sampling_failures;
        self.prm_queries += other.prm_queries;
        self.prm_failures += other.prm_failures;
        self.expansions += other.expansions;
        self.components += other.components;
        self.time_s.sampling += other.time_s.sampling;
        self.time_s.classifier += other.time_s.classifier;
        self.time_s.planning += other.time_s.planning;
    }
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
    /// Every one-step query the run made, in order, when [`MspSettings::log_queries`] asked for them (empty
    /// otherwise).
    pub queries: Vec<MotionQuery>,
}

/// Why a run could not start (never why a plan was not found: that is a [`PlanStatus`]).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlanError {
    /// Invalid settings; the text names the setting and its allowed range.
    #[error("invalid planner settings: {0}")]
    Settings(String),
    /// The classifier cannot serve this problem.
    #[error(transparent)]
    Classifier(#[from] ClassifierError),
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
