//! The multi-step planners' entry points: [`plan`] and [`plan_until`] check the problem, find the start
//! configuration, and run the engine (`engine.rs`) with the policy (`policy.rs`) of the planner asked for.

use crate::engine::{Engine, Goal};
use crate::planner::{MspSettings, MspStats, PlanError, PlanResult, PlanStatus, Planner};
use crate::policy::{Basic, Fuzzy, Policy, Pruned};
use crate::queries::Queries;
use clamber_model::{Config, NUM_LIMBS, Problem};
use clamber_prm::{Budget, StanceSampler, Termination};
use clamber_statics::Statics;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::time::Instant;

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
/// ends promptly with [`PlanStatus::NotFound`]`(`[`Exhausted::Cancelled`](clamber_prm::Exhausted::Cancelled)`)` (`cancelled` in a plan file),
/// and one past its deadline with [`Exhausted::WallClock`](clamber_prm::Exhausted::WallClock). Nothing an interrupted query did not finish is
/// taken as infeasible.
pub fn plan_until(
    problem: &Problem,
    planner: Planner<'_>,
    settings: &MspSettings,
    seed: u64,
    stop: &Termination,
) -> Result<PlanResult, PlanError> {
    settings.validate()?;
    if let Planner::Route(predictor, posterior) = planner {
        return crate::route::plan_route(problem, predictor, posterior, settings, seed, stop);
    }
    plan_to(problem, Goal::Hold(problem.goal_hold), planner, settings, seed, stop, true, 0.0)
}

/// [`plan_until`] to `goal` (settings validated by the caller). `surcharges`: whether Fuzzy-MSP surcharges
/// motions predicted hard (with [`MspSettings::predict_connectability`]); Route-MSP's segments do not.
/// `motion_cost`: what Fuzzy-MSP's nodes cost beyond `-ln P(T)` (0 for the paper's Fuzzy-MSP).
#[allow(clippy::too_many_arguments)]
pub(crate) fn plan_to(
    problem: &Problem,
    goal: Goal<'_>,
    planner: Planner<'_>,
    settings: &MspSettings,
    seed: u64,
    stop: &Termination,
    surcharges: bool,
    motion_cost: f64,
) -> Result<PlanResult, PlanError> {
    let t_total = Instant::now();
    if problem.start_stance.num_holds() != NUM_LIMBS {
        return Err(PlanError::StartStance);
    }
    let statics = Statics::new(problem.robot.clone(), problem.terrain.clone());
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut stats = MspStats::default();
    let stop = settings.termination(stop, t_total);
    let empty =
        |status, stats| Ok(PlanResult { status, motions: Vec::new(), goal_stance: None, stats, queries: Vec::new() });
    // The start configuration: given, or sampled in F_start.
    let start_config = match problem.start_config {
        Some(q) => {
            statics.check(&q, problem.start_stance)?.map_err(PlanError::InfeasibleStart)?;
            q
        }
        None => {
            let t = Instant::now();
            let checker = statics.checker(problem.start_stance, problem.start_stance.limbs())?;
            let out = StanceSampler::new(checker).sample_until(&mut rng, &Budget::count(settings.start_budget), &stop);
            stats.time_s.sampling += t.elapsed().as_secs_f64();
            match out {
                clamber_prm::SampleOutcome::Found { config, .. } => config,
                clamber_prm::SampleOutcome::NotFound { reason, .. } => {
                    stats.time_s.total = t_total.elapsed().as_secs_f64();
                    return empty(PlanStatus::NotFound(reason), stats);
                }
            }
        }
    };
    if matches!(goal, Goal::Hold(h) if problem.start_stance.uses(h)) {
        // A hand is already on the goal hold: the empty plan.
        stats.time_s.total = t_total.elapsed().as_secs_f64();
        return Ok(PlanResult {
            status: PlanStatus::Found,
            motions: Vec::new(),
            goal_stance: Some(problem.start_stance),
            stats,
            queries: Vec::new(),
        });
    }
    let queries = Queries::new(problem, statics, settings, rng, stop, stats);
    let mut result = match planner {
        Planner::Basic => run(problem, goal, Basic { settings }, settings, queries, start_config),
        Planner::Pruned(predictor) => run(problem, goal, Pruned { predictor }, settings, queries, start_config),
        Planner::Fuzzy(predictor, posterior) => {
            let policy = Fuzzy::new(predictor, posterior, problem, settings, surcharges, motion_cost, &goal);
            run(problem, goal, policy, settings, queries, start_config)
        }
        Planner::Route(..) => unreachable!("Route-MSP runs Fuzzy-MSP segments"),
    };
    result.stats.time_s.close(t_total);
    Ok(result)
}

/// One search with `policy`, from `start_config`.
fn run<P: Policy>(
    problem: &Problem,
    goal: Goal<'_>,
    policy: P,
    settings: &MspSettings,
    queries: Queries<'_>,
    start_config: Config,
) -> PlanResult {
    let mut e = Engine::new(problem, goal, policy, settings, queries, start_config);
    let outcome = e.search();
    match outcome {
        Ok(path) => {
            let motions = e.assemble(&path);
            let goal_stance = e.goal_stance(&path);
            let mut stats = e.queries.stats;
            stats.path_length = motions.len() as u64;
            PlanResult { status: PlanStatus::Found, motions, goal_stance, stats, queries: e.queries.take_log() }
        }
        Err(reason) => PlanResult {
            status: PlanStatus::NotFound(reason),
            motions: Vec::new(),
            goal_stance: None,
            stats: e.queries.stats,
            queries: e.queries.take_log(),
        },
    }
}
