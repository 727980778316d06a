//! What a run returns: the motions, how it ended, and its counters ([`PlanResult`], [`PlanStatus`],
//! [`MspStats`], [`PhaseTimes`]).

use crate::connect::MotionQuery;
use crate::reachability::NoRoute;
use clamber_model::{Config, HoldId, Stance};
use clamber_prm::Exhausted;
use serde::{Deserialize, Serialize};
use std::time::Instant;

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
    /// The run's work in deterministic units: each sampler run, one-step query, expansion and unit of
    /// [`graph_work`](Self::graph_work) adds a fixed price, in nanoseconds of the machine the prices were fitted
    /// on (`effort.rs`). The same seed counts the same effort on every machine; Route-MSP's relays compare
    /// theirs, and its direct attempt is capped by it (absent from plan files written before it existed).
    #[serde(default)]
    pub effort: u64,
    /// The stance graph's repair work, in nodes and frontier entries visited (`StanceGraph::take_work`): what a
    /// run that fails near its start spends its time on (absent from plan files written before it existed).
    #[serde(default)]
    pub graph_work: u64,
    /// Transitions whose witness was where the motion to it starts, no sampler run (`start_witness.rs`): the
    /// configuration itself, or it with the free limb on its next hold (absent from plan files written before
    /// it existed).
    #[serde(default)]
    pub witnesses_at_start: u64,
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
        self.witnesses_at_start += other.witnesses_at_start;
        self.graph_work = self.graph_work.saturating_add(other.graph_work);
        self.effort = self.effort.saturating_add(other.effort);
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
    /// Every one-step query the run made, in order, when [`MspSettings::log_queries`](crate::MspSettings::log_queries) asked for them (empty
    /// otherwise).
    pub queries: Vec<MotionQuery>,
    /// Of a run without a plan: the best climb it made, from the start to the highest stance it reached (Route-MSP
    /// only; `None` when it did not leave the start, and always when a plan was found).
    pub partial: Option<PartialClimb>,
    /// Of a run without a plan: why no plan can exist at the model's resolution, when the wall has no route from
    /// the start to the goal ([`crate::reachability`]; Route-MSP only).
    pub no_route: Option<NoRoute>,
}

/// A climb that did not reach the goal: motions from the problem's start to a 4-hold stance, each valid, as a
/// plan's first motions are. `clamber verify` checks it as a prefix of a plan.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PartialClimb {
    /// The motions, from the start.
    pub motions: Vec<Motion>,
    /// The 4-hold stance they end in.
    pub stance: Stance,
    /// The highest hold of that stance.
    pub highest: HoldId,
    /// Its height along the wall (its `y`, m).
    pub height: f64,
}

impl PlanResult {
    /// A found plan.
    pub(crate) fn found(
        motions: Vec<Motion>,
        goal_stance: Option<Stance>,
        stats: MspStats,
        queries: Vec<MotionQuery>,
    ) -> PlanResult {
        PlanResult { status: PlanStatus::Found, motions, goal_stance, stats, queries, partial: None, no_route: None }
    }

    /// Why there is no plan, in words: the [`NoRoute`] diagnosis (`no route: ...`) when there is one, else
    /// the budget that ran out; `None` when a plan was found or the run was cancelled.
    pub fn reason(&self) -> Option<String> {
        match self.status {
            PlanStatus::Found | PlanStatus::NotFound(Exhausted::Cancelled) => None,
            PlanStatus::NotFound(why) => {
                Some(self.no_route.as_ref().map_or_else(|| why.to_string(), |n| n.to_string()))
            }
        }
    }

    /// A result without a plan, for `why`, with no work counted.
    pub(crate) fn not_found(why: Exhausted) -> PlanResult {
        PlanResult {
            status: PlanStatus::NotFound(why),
            motions: Vec::new(),
            goal_stance: None,
            stats: MspStats::default(),
            queries: Vec::new(),
            partial: None,
            no_route: None,
        }
    }
}
