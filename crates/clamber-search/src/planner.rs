//! [`Planner`]: any of the four multi-step planners chosen by name, with the predictor it consults, and the
//! entry points [`plan`] and [`plan_until`].

use crate::error::PlanError;
use crate::msp::{BasicMsp, FuzzyMsp, MultiStepPlanner, PlannerKind, PrunedMsp};
use crate::oracles::OneStepOracles;
use crate::predictor::{Posterior, TransitionPredictor};
use crate::result::PlanResult;
use crate::route::RouteMsp;
use crate::settings::MspSettings;
use clamber_model::Problem;
use clamber_prm::Termination;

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

impl MultiStepPlanner for Planner<'_> {
    fn kind(&self) -> PlannerKind {
        Planner::kind(self)
    }

    fn classifier(&self) -> Option<&str> {
        Planner::classifier(self)
    }

    fn posterior(&self) -> Option<Posterior> {
        match *self {
            Planner::Fuzzy(_, p) | Planner::Route(_, p) => Some(p),
            Planner::Basic | Planner::Pruned(_) => None,
        }
    }

    fn plan_with(
        &self,
        problem: &Problem,
        s: &MspSettings,
        seed: u64,
        stop: &Termination,
        o: &dyn OneStepOracles,
    ) -> Result<PlanResult, PlanError> {
        match *self {
            Planner::Basic => BasicMsp.plan_with(problem, s, seed, stop, o),
            Planner::Pruned(predictor) => PrunedMsp { predictor }.plan_with(problem, s, seed, stop, o),
            Planner::Fuzzy(predictor, posterior) => {
                FuzzyMsp { predictor, posterior }.plan_with(problem, s, seed, stop, o)
            }
            Planner::Route(predictor, posterior) => {
                RouteMsp { predictor, posterior }.plan_with(problem, s, seed, stop, o)
            }
        }
    }

    fn round_settings(&self, settings: &MspSettings, round: usize) -> MspSettings {
        match *self {
            Planner::Route(predictor, posterior) => RouteMsp { predictor, posterior }.round_settings(settings, round),
            _ => *settings,
        }
    }
}

/// Plans `problem` with `planner`, all randomness from `seed`.
pub fn plan(
    problem: &Problem,
    planner: Planner<'_>,
    settings: &MspSettings,
    seed: u64,
) -> Result<PlanResult, PlanError> {
    plan_until(problem, planner, settings, seed, &Termination::never())
}

/// [`plan`] that also stops when `stop` says so: a deadline or a cancel flag raised from another thread.
/// `stop` reaches the search loop, every transition sample and every one-step PRM query, so a cancelled run
/// ends promptly with [`PlanStatus::NotFound`](crate::PlanStatus::NotFound)`(`[`Exhausted::Cancelled`](clamber_prm::Exhausted::Cancelled)`)`
/// (`cancelled` in a plan file), and one past its deadline with
/// [`Exhausted::WallClock`](clamber_prm::Exhausted::WallClock). Nothing an interrupted query did not finish is
/// taken as infeasible.
pub fn plan_until(
    problem: &Problem,
    planner: Planner<'_>,
    settings: &MspSettings,
    seed: u64,
    stop: &Termination,
) -> Result<PlanResult, PlanError> {
    planner.plan(problem, settings, seed, stop)
}
