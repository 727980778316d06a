//! The multi-step planner trait and the paper's three planners: [`MultiStepPlanner`], [`PlannerKind`],
//! [`BasicMsp`], [`PrunedMsp`], [`FuzzyMsp`]. Each is one search (`search.rs`) for the goal hold with its
//! policy (`policy.rs`); Route-MSP, made of many, is [`RouteMsp`](crate::route::RouteMsp).

use crate::error::PlanError;
use crate::goal::GoalHold;
use crate::oracles::{OneStepOracles, PrmOracles};
use crate::policy::{Basic, DIRECT_FIRST_STAGE, Dive, Fuzzy, Pruned};
use crate::predictor::{Posterior, TransitionPredictor};
use crate::result::PlanResult;
use crate::search::search;
use crate::settings::{MspSettings, RouteSettings, SettingsError};
use clamber_model::Problem;
use clamber_prm::Termination;
use std::time::Instant;

/// A multi-step planner: plans a problem from its start stance to grasping its goal hold.
///
/// Implemented by the paper's three planners, by Route-MSP and by [`Planner`](crate::Planner), which names any of them; a
/// planner of one's own plugs into [`plan_anytime`](crate::plan_anytime) and the plan file's record the same
/// way.
pub trait MultiStepPlanner: Sync {
    /// Which planner, by name.
    fn kind(&self) -> PlannerKind;

    /// The classifier's name, if the planner consults one.
    fn classifier(&self) -> Option<&str> {
        None
    }

    /// The posterior, if the planner turns probabilities into costs.
    fn posterior(&self) -> Option<Posterior> {
        None
    }

    /// Plans `problem`, all randomness from `seed`, until a plan is found, a budget of `settings` runs out or
    /// `stop` fires (with `settings.wall_clock_s`, if given, as a further deadline from now); the one-step
    /// questions (witnesses, motions) answered by `oracles` ([`crate::oracles`]).
    fn plan_with(
        &self,
        problem: &Problem,
        settings: &MspSettings,
        seed: u64,
        stop: &Termination,
        oracles: &dyn OneStepOracles,
    ) -> Result<PlanResult, PlanError>;

    /// [`plan_with`](Self::plan_with) clamber's own oracles, the transition sampler and the one-step PRM.
    fn plan(
        &self,
        problem: &Problem,
        settings: &MspSettings,
        seed: u64,
        stop: &Termination,
    ) -> Result<PlanResult, PlanError> {
        self.plan_with(problem, settings, seed, stop, &PrmOracles)
    }

    /// The settings of round `round` (1, 2, ...) of an anytime run, which plans again for a shorter plan with
    /// another seed: by default the same settings.
    fn round_settings(&self, settings: &MspSettings, _round: usize) -> MspSettings {
        *settings
    }
}

/// Checks `settings` and turns their wall clock, counted from now, into a deadline of `stop`: what every
/// planner does first. Returns the settings without a wall clock, for the searches inside the run.
pub(crate) fn begin(settings: &MspSettings, stop: &Termination) -> Result<(MspSettings, Termination), PlanError> {
    settings.validate()?;
    Ok((settings.untimed(), settings.termination(stop, Instant::now())))
}

/// Basic-MSP: lazy breadth-first search, every transition met sampled with `explore_budget`.
#[derive(Debug, Clone, Copy, Default)]
pub struct BasicMsp;

impl MultiStepPlanner for BasicMsp {
    fn kind(&self) -> PlannerKind {
        PlannerKind::Basic
    }

    fn plan_with(
        &self,
        problem: &Problem,
        s: &MspSettings,
        seed: u64,
        stop: &Termination,
        oracles: &dyn OneStepOracles,
    ) -> Result<PlanResult, PlanError> {
        let (s, stop) = begin(s, stop)?;
        search(problem, &GoalHold::plain(problem.goal_hold), Basic { settings: &s }, oracles, &s, seed, &stop)
    }
}

/// Pruned-MSP: breadth-first over the transitions the predictor says are feasible.
#[derive(Clone, Copy)]
pub struct PrunedMsp<'a> {
    /// The predictor consulted.
    pub predictor: &'a dyn TransitionPredictor,
}

impl MultiStepPlanner for PrunedMsp<'_> {
    fn kind(&self) -> PlannerKind {
        PlannerKind::Pruned
    }

    fn classifier(&self) -> Option<&str> {
        Some(self.predictor.name())
    }

    fn plan_with(
        &self,
        problem: &Problem,
        s: &MspSettings,
        seed: u64,
        stop: &Termination,
        oracles: &dyn OneStepOracles,
    ) -> Result<PlanResult, PlanError> {
        let (s, stop) = begin(s, stop)?;
        let policy = Pruned { predictor: self.predictor };
        search(problem, &GoalHold::plain(problem.goal_hold), policy, oracles, &s, seed, &stop)
    }
}

/// Fuzzy-MSP: uniform-cost search on `-sum ln P(T)` (with [`MspSettings::heuristic_weight`] above 0, ordered
/// by a goal-distance bound too).
#[derive(Clone, Copy)]
pub struct FuzzyMsp<'a> {
    /// The predictor consulted.
    pub predictor: &'a dyn TransitionPredictor,
    /// How probabilities become costs.
    pub posterior: Posterior,
}

impl FuzzyMsp<'_> {
    /// Fuzzy-MSP searches answered by `oracles`: what Route-MSP's parts run.
    pub(crate) fn with<'o>(&'o self, oracles: &'o dyn OneStepOracles) -> FuzzySearch<'o> {
        FuzzySearch { fuzzy: *self, oracles }
    }
}

/// Fuzzy-MSP searches with given oracles (Route-MSP's direct attempt, segments, windows and fallback).
#[derive(Clone, Copy)]
pub(crate) struct FuzzySearch<'a> {
    /// The predictor and posterior.
    pub(crate) fuzzy: FuzzyMsp<'a>,
    /// Who answers the one-step questions.
    pub(crate) oracles: &'a dyn OneStepOracles,
}

impl FuzzySearch<'_> {
    /// One Fuzzy-MSP search for the goal hold with goal-distance weight `weight` (settings checked, untimed).
    /// With `route` (Route-MSP's direct attempt and fallback), the predictor is asked only about transitions
    /// taken off the frontier ([`Fuzzy::deferring`]) and, with [`RouteSettings::staged_sampling`], a candidate
    /// path's transitions are sampled in two stages ([`Fuzzy::staged`]); without it (Fuzzy-MSP, the paper's),
    /// every transition met is classified and sampled with the whole budget at once. With Route-MSP's effort
    /// cap (its direct attempt's), the search ends "not found within budget" once its effort reaches it. With
    /// `route` and a goal-distance term, a search that finds no candidate path within
    /// [`RouteSettings::goal_dive_after`] expansions dives ([`Dive`]).
    pub(crate) fn search_goal(
        &self,
        problem: &Problem,
        s: &MspSettings,
        weight: f64,
        route: Option<(&RouteSettings, Option<u64>)>,
        seed: u64,
        stop: &Termination,
    ) -> Result<PlanResult, PlanError> {
        let (predictor, posterior) = (self.fuzzy.predictor, self.fuzzy.posterior);
        let step = Fuzzy::step_cost(predictor, posterior, s.prior);
        let goal = GoalHold::guided(problem, problem.goal_hold, weight, step);
        let policy = Fuzzy::new(predictor, posterior, s, true, 0.0);
        let policy = match route {
            Some((rs, cap)) => {
                let policy = policy.deferring().cheap_redraws().split_queries().capped(cap);
                let policy = policy.starting_witnesses(rs.starting_witnesses);
                let dive = (weight > 0.0 && rs.goal_dive_weight > 1.0)
                    .then_some(Dive { after: rs.goal_dive_after, weight: rs.goal_dive_weight });
                let policy = policy.diving(dive);
                if rs.staged_sampling { policy.staged(DIRECT_FIRST_STAGE) } else { policy }
            }
            None => policy,
        };
        search(problem, &goal, policy, self.oracles, s, seed, stop)
    }
}

impl MultiStepPlanner for FuzzyMsp<'_> {
    fn kind(&self) -> PlannerKind {
        PlannerKind::Fuzzy
    }

    fn classifier(&self) -> Option<&str> {
        Some(self.predictor.name())
    }

    fn posterior(&self) -> Option<Posterior> {
        Some(self.posterior)
    }

    fn plan_with(
        &self,
        problem: &Problem,
        s: &MspSettings,
        seed: u64,
        stop: &Termination,
        oracles: &dyn OneStepOracles,
    ) -> Result<PlanResult, PlanError> {
        let (s, stop) = begin(s, stop)?;
        self.with(oracles).search_goal(problem, &s, s.heuristic_weight, None, seed, &stop)
    }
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
    type Err = SettingsError;
    fn from_str(s: &str) -> Result<PlannerKind, SettingsError> {
        match s {
            "basic-msp" | "basic" => Ok(PlannerKind::Basic),
            "pruned-msp" | "pruned" => Ok(PlannerKind::Pruned),
            "fuzzy-msp" | "fuzzy" => Ok(PlannerKind::Fuzzy),
            "route-msp" | "route" => Ok(PlannerKind::Route),
            other => Err(SettingsError {
                field: "planner",
                rule: "basic-msp, pruned-msp, fuzzy-msp or route-msp".into(),
                value: format!("`{other}`"),
            }),
        }
    }
}
