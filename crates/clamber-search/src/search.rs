//! One search: check the problem, find the start configuration, and run the engine (`engine.rs`) for a goal
//! (`goal.rs`) with a planner's policy (`policy.rs`). Every planner is made of such searches: Basic-, Pruned-
//! and Fuzzy-MSP of one for the goal hold, Route-MSP (`route/`) of many.

use crate::engine::{Engine, Task};
use crate::error::PlanError;
use crate::goal::SearchGoal;
use crate::oracles::OneStepOracles;
use crate::policy::Policy;
use crate::queries::{Queries, SharedVerdicts};
use crate::result::{MspStats, PlanResult, PlanStatus};
use crate::settings::MspSettings;
use clamber_model::{NUM_LIMBS, Problem};
use clamber_prm::{Budget, Exhausted, SampleOutcome, StanceSampler, Termination};
use clamber_statics::Statics;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::time::Instant;

/// Searches `problem` for `goal` with `policy`, the one-step questions answered by `oracles`, all randomness
/// from `seed`, until a plan is found, a budget of `settings` runs out or `stop` fires (the run's one deadline
/// and cancel flag; `settings.wall_clock_s` is not read here).
pub(crate) fn search<P: Policy>(
    problem: &Problem,
    goal: &dyn SearchGoal,
    policy: P,
    oracles: &dyn OneStepOracles,
    settings: &MspSettings,
    seed: u64,
    stop: &Termination,
) -> Result<PlanResult, PlanError> {
    search_sharing(problem, goal, policy, oracles, settings, seed, stop, None)
}

/// [`search`], sharing what earlier searches of the same problem found empty (`shared`): each transition that
/// enough of them took as empty ([`RECHECK_AFTER`](crate::queries::RECHECK_AFTER)) gets one stage of sampling
/// (the policy's first stage, or the explore budget) instead of the whole path budget; and if this search
/// empties its frontier ([`Exhausted::SearchSpace`]), every transition it took as empty is counted in. A search
/// that ends otherwise adds no verdicts, so a run whose searches never empty their frontiers samples exactly as
/// without sharing. The connectability estimate's per-class record is shared too: the search starts from the
/// one the last search left, and leaves its own, however it ends (`connect.rs`).
#[allow(clippy::too_many_arguments)]
pub(crate) fn search_sharing<P: Policy>(
    problem: &Problem,
    goal: &dyn SearchGoal,
    policy: P,
    oracles: &dyn OneStepOracles,
    settings: &MspSettings,
    seed: u64,
    stop: &Termination,
    mut shared: Option<&mut SharedVerdicts>,
) -> Result<PlanResult, PlanError> {
    let t_total = Instant::now();
    if problem.start_stance.num_holds() != NUM_LIMBS {
        return Err(PlanError::StartStance);
    }
    let statics = Statics::new(problem.robot.clone(), problem.terrain.clone());
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut stats = MspStats::default();
    let empty = |status, stats| Ok(PlanResult { status, stats, ..PlanResult::not_found(Exhausted::Count) });
    // The start configuration: given, or sampled in F_start.
    let start_config = match problem.start_config {
        Some(q) => {
            statics.check(&q, problem.start_stance)?.map_err(PlanError::InfeasibleStart)?;
            q
        }
        None => {
            let t = Instant::now();
            let checker = statics.checker(problem.start_stance, problem.start_stance.limbs())?;
            let out = StanceSampler::new(checker).sample_until(&mut rng, &Budget::count(settings.start_budget), stop);
            stats.time_s.sampling += t.elapsed().as_secs_f64();
            match out {
                SampleOutcome::Found { config, .. } => config,
                SampleOutcome::NotFound { reason, .. } => {
                    stats.time_s.total = t_total.elapsed().as_secs_f64();
                    return empty(PlanStatus::NotFound(reason), stats);
                }
            }
        }
    };
    if goal.reached_at_start(problem.start_stance) {
        // A hand is already on the goal hold: the empty plan.
        stats.time_s.total = t_total.elapsed().as_secs_f64();
        return Ok(PlanResult { goal_stance: Some(problem.start_stance), ..empty(PlanStatus::Found, stats)? });
    }
    let mut queries = Queries::new(problem, oracles, statics, settings, rng, stop.clone(), stats);
    if let Some(known) = shared.as_deref() {
        let recheck = policy.first_stage(settings).unwrap_or(settings.explore_budget);
        queries.recheck_only(known, settings.path_budget, recheck);
        queries.carry_on(known);
    }
    let task = Task { problem, settings, goal };
    let mut e = Engine::new(task, policy, queries, start_config);
    let outcome = e.search();
    // However the search ended, what its queries taught the estimate goes on to the relay's next search.
    if let Some(known) = shared.as_deref_mut() {
        e.queries.hand_on(known);
    }
    let mut result = match outcome {
        Ok(path) => {
            let motions = e.assemble(&path);
            let goal_stance = e.goal_stance(&path);
            let mut stats = e.queries.stats;
            stats.path_length = motions.len() as u64;
            PlanResult::found(motions, goal_stance, stats, e.queries.take_log())
        }
        Err(reason) => {
            if let (Exhausted::SearchSpace, Some(known)) = (reason, shared) {
                e.queries.collect_empty(known);
            }
            PlanResult { stats: e.queries.stats, queries: e.queries.take_log(), ..PlanResult::not_found(reason) }
        }
    };
    result.stats.time_s.close(t_total);
    Ok(result)
}
