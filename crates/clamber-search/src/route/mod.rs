//! Route-MSP: long climbs as a relay of short Fuzzy-MSP searches along a coarse route over the holds.
//!
//! Uniform-cost search on `-sum ln P` expands every transition cheaper than the goal, and their number grows
//! exponentially with the climb's length and the wall's hold density. Route-MSP keeps every search short:
//!
//! 1. **Direct.** A goal within [`RouteSettings::direct_distance`] of the start stance is planned by Fuzzy-MSP
//!    itself, ordered by the goal-distance bound ([`RouteSettings::goal_heuristic_weight`]), with at most
//!    [`RouteSettings::direct_expansions`] expansions, a graph of [`RouteSettings::direct_max_graph`] and an
//!    effort of [`RouteSettings::direct_max_effort_s`], each stance's first one-step query with
//!    [`RouteSettings::direct_prm_milestones`] milestone attempts; a search that goes
//!    [`RouteSettings::goal_dive_after`] expansions without a candidate path dives. The paper's problems end
//!    here.
//! 2. **The route.** ([`holds`]) Each hold's distance to the goal along a graph of the holds (Dijkstra from the
//!    goal) measures progress, so dead ends and gaps cost what they cost and "up" needs no definition. Its edges
//!    are limb steps (holds at most one limb's reach apart) and, where those leave a hold unconnected, stance
//!    steps (at most a stance's span apart, at twice the cost per metre).
//! 3. **The relay.** (`relay.rs`) From the current stance, Fuzzy-MSP plans until a grasp brings the stance's holds, on
//!    average, [`RouteSettings::segment_length`] further along the route (the mean keeps the lagging hands
//!    coming: a lead hand far ahead is no progress), or grasps the goal, which ends the plan; once the lead hand
//!    is within two segment lengths of the goal, grasping the goal is tried first. Each segment has at most
//!    [`RouteSettings::segment_expansions`] expansions and [`RouteSettings::segment_prm_failures`] failed
//!    one-step queries and starts from the configuration where the previous one ended. A segment's nodes cost
//!    [`RouteSettings::segment_motion_cost`] on top of their `-ln P(T)`: the paper's cost leaves transitions
//!    already witnessed free, and segments used to wander through them (on the 3 m walls of seeds 1-10 the
//!    median plan had 45 motions at cost 0 and 41 at 1, docs/results.md). A segment's search is ordered by an
//!    estimate of the motions left to its target, each grasp taken to move one hold
//!    [`RouteSettings::segment_grasp_advance`] along the route. Paths of equal cost are many; among
//!    them a segment's search prefers those whose stances lie further along the route
//!    ([`RouteSettings::segment_tie_break`]). Each transition of a candidate path is sampled in two stages
//!    ([`RouteSettings::staged_sampling`], as in the direct attempt and the fallback), and after a failed one-step
//!    query the head transition's other witness is drawn with [`MspSettings::explore_budget`], not the path budget,
//!    in every search of the run (docs/performance.md, "Cheaper redraws"). A witness for a motion's end is drawn
//!    with most of the sampler's tries turning the chassis little from the motion's start (segments and
//!    shortening windows; docs/performance.md, "Witnesses that turn little"). A segment that fails
//!    tries half and a quarter of the advance; when all of its [`RouteSettings::candidates`] legs fail, the relay
//!    backtracks to the previous segment's next leg.
//! 4. **Shortening.** The relay's plan is shortened window by window (`shorten.rs`): each window of at most
//!    [`RouteSettings::shorten_window`] motions between two grasps is planned again for fewer motions.
//!    Steps 3 and 4 run twice, beside each other (the second on a thread of its own), for segments of [`RouteSettings::segment_length`] and
//!    [`RouteSettings::second_segment_length`], racing (`race.rs`): once one has found its plan, the other's
//!    counts only within [`RouteSettings::relay_effort_ratio`] times its effort, and it stops past that; of
//!    the plans that count the shorter is kept (the first's, of two as long).
//! 5. **Fallback.** If the relay runs out of legs, Fuzzy-MSP plans the whole problem with the run's full
//!    budgets, so that the relay never turns a problem Fuzzy-MSP solves into a failure (once; under a deadline
//!    with a quarter of the time left). Not after a direct attempt that emptied its frontier without a failed
//!    one-step query: the fallback would repeat it draw for draw (docs/performance.md, "Exhausted sooner when
//!    the direct attempt proved it").
//! 6. **Rounds.** Then steps 2-4 again, each round with the holds of stances where the relay gave up costing
//!    [`DEAD_END_PENALTY`] more on the route, twice the segment budgets, and new seeds. Without a
//!    deadline the rounds end once a segment had [`MspSettings::max_expansions`]; with one they go on until it.
//!    Either way they end, not found, after the [`EXHAUSTED_ROUNDS`]th round whose every relay emptied its
//!    search space once a search of the whole problem at the run's full budgets (the fallback) has emptied its
//!    own: bigger budgets would not change such a round, but new seeds sometimes do, once. After the first
//!    such round where the direct attempt emptied its frontier without a failed one-step query
//!    ([`EXHAUSTED_ROUNDS_AFTER_EMPTY_DIRECT`]): that round's relays were the new seeds.
//!
//! Before all of it, a wall whose goal cannot be grasped from any hold a climb from the start reaches ends the
//! run with [`PlanResult::no_route`] ([`crate::reachability`]). A run without a plan returns its highest climb
//! as [`PlanResult::partial`], and publishes it while it runs to the [`Termination`]'s
//! [`ClimbProgress`](clamber_prm::ClimbProgress), if it has one (docs/architecture.md, "Sparse walls").
//!
//! Every segment is Fuzzy-MSP, so a classifier mistake costs time, never success; a segment's "not found" is
//! only ever "not found within its budget", and the run's [`Termination`] (deadline, cancel flag) reaches
//! every sampler and PRM call of every segment. Memory is one segment's graph at a time per relay. Seeds of the segments
//! derive from the run's seed, so a run is a pure function of problem, settings and seed.

//!
//! The parts: [`RouteMsp`] and the run's steps here, the route over the holds in [`holds`], the relay in
//! `relay.rs`, the shortening in `shorten.rs`, the two relays' race in `race.rs`. Each search is one of Fuzzy-MSP (`search.rs` with the
//! Fuzzy policy), for a goal of `goal.rs`: the goal hold, a segment's progress, a window's stance.

pub mod holds;
pub(crate) mod race;
pub(crate) mod relay;
pub(crate) mod seeds;
pub(crate) mod shorten;

use crate::error::PlanError;
use crate::maps::HashMap;
use crate::msp::{FuzzyMsp, FuzzySearch, MultiStepPlanner, PlannerKind, begin};
use crate::oracles::OneStepOracles;
use crate::predictor::{Posterior, TransitionPredictor};
use crate::result::{Motion, MspStats, PartialClimb, PlanResult, PlanStatus};
use crate::settings::{MspSettings, RouteSettings};
use clamber_model::{HoldId, NUM_LIMBS, Problem, Stance, Terrain, Vector2};
use clamber_prm::{Exhausted, Termination};
use holds::{RouteSteps, route_distances};
use relay::{Relay, relay};
use std::time::Instant;

/// Route-MSP segment lengths tried by later rounds of an anytime run, around the default (m).
const SEGMENT_LENGTHS: [f64; 6] = [0.35, 0.5, 0.25, 0.45, 0.3, 0.6];

/// Route-MSP: long climbs as a relay of short Fuzzy-MSP searches along a coarse route over the holds; a goal
/// near the start is planned by Fuzzy-MSP directly. See the [module documentation](self).
#[derive(Clone, Copy)]
pub struct RouteMsp<'a> {
    /// The predictor every search consults.
    pub predictor: &'a dyn TransitionPredictor,
    /// How probabilities become costs.
    pub posterior: Posterior,
}

impl RouteMsp<'_> {
    /// The Fuzzy-MSP of every search of the run.
    fn fuzzy(&self) -> FuzzyMsp<'_> {
        FuzzyMsp { predictor: self.predictor, posterior: self.posterior }
    }
}

impl MultiStepPlanner for RouteMsp<'_> {
    fn kind(&self) -> PlannerKind {
        PlannerKind::Route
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
        let t_total = Instant::now();
        let (base, stop) = begin(s, stop)?;
        plan_route(&self.fuzzy().with(oracles), problem, &base, seed, &stop, t_total)
    }

    /// Another segment length per round.
    fn round_settings(&self, settings: &MspSettings, round: usize) -> MspSettings {
        let mut s = *settings;
        s.route.segment_length = SEGMENT_LENGTHS[round % SEGMENT_LENGTHS.len()];
        s
    }
}

/// Plans `problem` with Route-MSP (settings checked, without a wall clock: the run's deadline is in `stop`);
/// see the [module documentation](self).
fn plan_route(
    fuzzy: &FuzzySearch<'_>,
    problem: &Problem,
    base: &MspSettings,
    seed: u64,
    stop: &Termination,
    t_total: Instant,
) -> Result<PlanResult, PlanError> {
    let (base, rs) = (*base, base.route);
    let mut stats = MspStats::default();
    // The one-step queries of every search, in order (when the settings log them).
    let mut log = Vec::new();
    let finish = |mut r: PlanResult, stats: MspStats, log: Vec<_>| {
        r.stats = MspStats { path_length: r.motions.len() as u64, ..stats };
        r.stats.time_s.close(t_total);
        r.queries = log;
        Ok(r)
    };
    let terrain = &problem.terrain;
    let goal = terrain.hold(problem.goal_hold).map(|h| h.pos);
    let near = |s: &Stance| goal.map_or(f64::INFINITY, |g| distance_from(terrain, s, g));
    // Why no plan, if none: a budget that ran out in any search says so; the search space only if every
    // search emptied its frontier.
    let mut reason = Exhausted::SearchSpace;
    // 0. A wall without a route from the start to the goal ends here, whatever the budgets.
    match crate::reachability::diagnose(problem, stop) {
        Ok(None) => {}
        Ok(Some(no_route)) => {
            let r = PlanResult { no_route: Some(no_route), ..PlanResult::not_found(Exhausted::SearchSpace) };
            return finish(r, stats, log);
        }
        Err(why) => return finish(PlanResult::not_found(why), stats, log),
    }
    // Whether a search of the whole problem at the run's full budgets (the fallback, or a direct attempt that had
    // them) has emptied its frontier.
    let mut whole_exhausted = false;
    // Whether the direct attempt emptied its frontier without a failed one-step query: the transitions it could
    // sample from the start never reach the goal, and no motion was in the way.
    let mut direct_emptied = false;
    // 1. Direct.
    let mut tried_direct_fully = false;
    if near(&problem.start_stance) <= rs.direct_distance {
        let budget = rs.direct_expansions.min(base.max_expansions);
        let graph = rs.direct_max_graph.min(base.max_graph);
        let milestones = rs.direct_prm_milestones.min(base.prm_milestones);
        let cap = (rs.direct_max_effort_s * 1e9) as u64;
        let direct = MspSettings {
            max_expansions: budget,
            max_graph: graph,
            prm_milestones: milestones,
            heuristic_weight: rs.goal_heuristic_weight,
            ..base
        };
        let mut r =
            fuzzy.search_goal(problem, &direct, rs.goal_heuristic_weight, Some((&rs, Some(cap))), seed, stop)?;
        // The fallback is the same search without the caps: it would repeat one that stopped short of all of them.
        // It would also repeat, draw for draw, one that emptied its frontier without a failed one-step query: then
        // no cap bound (expansions, graph and effort end a search only while its frontier holds nodes, and its last
        // expansions may carry the effort past the cap; the milestone budget changes only a query that fails),
        // and the fallback has the same seed.
        direct_emptied = matches!(r.status, PlanStatus::NotFound(Exhausted::SearchSpace)) && r.stats.prm_failures == 0;
        tried_direct_fully = direct_emptied
            || (budget == base.max_expansions
                && graph == base.max_graph
                && milestones == base.prm_milestones
                && r.stats.effort < cap);
        stats.accumulate(&r.stats);
        log.append(&mut r.queries);
        match r.status {
            PlanStatus::Found => return finish(r, stats, log),
            PlanStatus::NotFound(reason @ (Exhausted::Cancelled | Exhausted::WallClock)) => {
                return finish(PlanResult { status: PlanStatus::NotFound(reason), ..r }, stats, log);
            }
            PlanStatus::NotFound(r) => {
                whole_exhausted = tried_direct_fully && r == Exhausted::SearchSpace;
                reason = r;
            }
        }
    }
    // 2. The route, over the holds in a box around the start and the goal (a wall of a million holds costs its
    // neighbourhood).
    let reach = problem.robot.max_reach();
    let mut lo = goal.unwrap_or_default();
    let mut hi = lo;
    for h in (0..NUM_LIMBS).filter_map(|i| problem.start_stance.hold(i).and_then(|h| terrain.hold(h))) {
        lo = lo.inf(&h.pos);
        hi = hi.sup(&h.pos);
    }
    let margin = Vector2::repeat(2.0 * rs.segment_length.max(rs.second_segment_length) + 4.0 * reach);
    let region = (lo - margin, hi + margin);
    let steps = RouteSteps::of(&problem.robot);
    let mut penalty: HashMap<HoldId, f64> = HashMap::default();
    let mut best: Option<PartialClimb> = None;
    let mut fallback_tried = tried_direct_fully;
    // The route, made again only after a round met new dead ends (on a dense wall it is the largest single
    // piece of a round's work).
    let mut kept = None;
    let mut exhausted_rounds = 0;
    for round in 0u32.. {
        if let Some(p) = stop.progress() {
            p.set_round(u64::from(round));
        }
        let dist = match kept.take() {
            Some(dist) => dist,
            None => match route_distances(terrain, problem.goal_hold, steps, region, &penalty, stop) {
                Ok(dist) => dist,
                Err(why) => return finish(not_found(why, best), stats, log),
            },
        };
        // 3. The relay, and 4. its shortening: one per segment length, side by side where a second thread is
        // free; each round after the first with twice the budgets of the one before and other seeds.
        let round_rs = grown(&rs, &base, round);
        let round_seed = if round == 0 { seed } else { seeds::splitmix64(seed ^ u64::from(round) << 32) };
        let run = |segment_length: f64, racer: Option<&race::Racer<'_>>| {
            let rs = RouteSettings { segment_length, ..round_rs };
            relay(fuzzy, problem, &base, &rs, &dist, round_seed, stop, racer)
        };
        let relays = if rs.second_segment_length > 0.0 {
            let racing = rs.relay_effort_ratio > 0.0;
            let race = race::Race::new(rs.relay_effort_ratio.max(1.0));
            let (ra, rb) = (race.racer(0), race.racer(1));
            // The second relay on a thread of its own, not on rayon's shared pool: a join there waits for a free
            // pool thread, and while other work holds both (another run's relays, in the same process) a
            // cancelled run could not even start to notice (seen as a 1.9 s stop under parallel tests).
            let (a, b) = std::thread::scope(|scope| {
                let second = scope.spawn(|| run(rs.second_segment_length, racing.then_some(&rb)));
                let a = run(rs.segment_length, racing.then_some(&ra));
                (a, second.join().unwrap_or_else(|panic| std::panic::resume_unwind(panic)))
            });
            let mut relays = [a?, b?];
            if racing {
                settle(&mut relays, [&ra, &rb]);
            }
            relays.into()
        } else {
            vec![run(rs.segment_length, None)?]
        };
        let mut found: Option<(Vec<Motion>, Stance)> = None;
        let mut stopped = None;
        let mut dead_ends = false;
        // Every relay of the round emptied its search space: bigger budgets would not have helped it.
        let relays_exhausted = relays.iter().all(|r| matches!(r.outcome, Err(Exhausted::SearchSpace)));
        for mut r in relays {
            stats.accumulate(&r.stats);
            log.append(&mut r.log);
            if let Some(b) = r.best.take().filter(|b| best.as_ref().is_none_or(|x| b.height > x.height)) {
                best = Some(b);
            }
            // Where every leg failed, the route costs more next round: it goes round the holds of those stances.
            for stance in &r.dead_ends {
                dead_ends = true;
                for h in (0..NUM_LIMBS).filter_map(|i| stance.hold(i)) {
                    *penalty.entry(h).or_default() += DEAD_END_PENALTY;
                }
            }
            match r.outcome {
                // The shorter plan; the first relay's of two as long.
                Ok(plan) => {
                    if found.as_ref().is_none_or(|b| plan.0.len() < b.0.len()) {
                        found = Some(plan);
                    }
                }
                Err(why @ (Exhausted::Cancelled | Exhausted::WallClock)) => stopped = stopped.or(Some(why)),
                Err(Exhausted::SearchSpace) => {}
                Err(why) => reason = why,
            }
        }
        if let Some((motions, goal_stance)) = found {
            return finish(PlanResult::found(motions, Some(goal_stance), MspStats::default(), Vec::new()), stats, log);
        }
        if let Some(why) = stopped {
            return finish(not_found(why, best), stats, log);
        }
        // 5. Fallback, once: the whole problem at full budgets (unless the direct attempt already had them).
        // Under a deadline it has a quarter of the time left, so that the rounds after it still run.
        if !fallback_tried {
            fallback_tried = true;
            let whole = MspSettings { heuristic_weight: rs.goal_heuristic_weight, ..base };
            let quarter = stop.deadline().map(|d| {
                let now = Instant::now();
                stop.clone().or_at(now + d.saturating_duration_since(now) / 4)
            });
            let mut r = fuzzy.search_goal(
                problem,
                &whole,
                rs.goal_heuristic_weight,
                Some((&rs, None)),
                seed,
                quarter.as_ref().unwrap_or(stop),
            )?;
            stats.accumulate(&r.stats);
            log.append(&mut r.queries);
            match r.status {
                PlanStatus::Found => return finish(r, stats, log),
                PlanStatus::NotFound(Exhausted::Cancelled) => {
                    return finish(not_found(Exhausted::Cancelled, best), stats, log);
                }
                PlanStatus::NotFound(Exhausted::WallClock) if stop.reason().is_some() => {
                    return finish(not_found(Exhausted::WallClock, best), stats, log);
                }
                PlanStatus::NotFound(Exhausted::SearchSpace) => whole_exhausted = true,
                PlanStatus::NotFound(Exhausted::WallClock) => {}
                PlanStatus::NotFound(why) => reason = why,
            }
        }
        // 6. The end of an exhausted run: every search of the round emptied its frontier, and so did a search of
        // the whole problem at the run's full budgets. One more such round, with new seeds and doubled budgets,
        // is tried (a narrow ladder's runs end there half the time, and the next round plans them); after it
        // the run ends, under a deadline too (docs/architecture.md, "What bounds a run").
        if whole_exhausted && relays_exhausted {
            exhausted_rounds += 1;
            // After a direct attempt that emptied its frontier without a failed query, this round's relays were
            // the new seeds' try: the next round's bigger budgets are for motions, and none failed there.
            let rounds = if direct_emptied { EXHAUSTED_ROUNDS_AFTER_EMPTY_DIRECT } else { EXHAUSTED_ROUNDS };
            if exhausted_rounds >= rounds {
                return finish(not_found(Exhausted::SearchSpace, best), stats, log);
            }
        }
        // 7. Revisit: without a deadline the rounds end once a segment had the run's whole expansion budget
        // ([`MspSettings::max_expansions`]); under one, they go on (at that budget, with new seeds and the route
        // going round more dead ends) until it passes.
        if round_rs.segment_expansions >= base.max_expansions && stop.deadline().is_none() {
            break;
        }
        if !dead_ends {
            kept = Some(dist);
        }
    }
    finish(not_found(reason, best), stats, log)
}

/// Applies the race to the two relays' results: a relay that does not count (its plan, if any, past the limit of
/// the other's, or none while the other found one) loses its plan and reports its work up to its first
/// checkpoint past the limit, so that what the run returns is the same however the threads ran.
fn settle(relays: &mut [Relay; 2], racers: [&race::Racer<'_>; 2]) {
    let found = |r: &Relay| r.outcome.is_ok().then_some(r.stats.effort);
    let efforts = [found(&relays[0]), found(&relays[1])];
    for (i, r) in relays.iter_mut().enumerate() {
        let (mine, other) = (efforts[i], efforts[1 - i]);
        let Some(other) = other.filter(|_| !racers[i].counts(mine, other)) else { continue };
        if let Some(at) = racers[i].reported(&r.checkpoints, other) {
            r.stats = at.stats;
            r.log.truncate(at.log_len);
        }
        r.outcome = Err(Exhausted::Count);
    }
}

/// Rounds whose every relay emptied its search space (once the whole-problem fallback has emptied its own)
/// after which a run ends, not found. The first such round is not the end: on the narrow ladder of
/// `fixtures/problems/narrow-ladder.ron` five of ten seeds ended there, and with a second round all five found
/// a plan; on walls that cannot be climbed the second round doubles the time to say so (docs/performance.md,
/// "A narrow ladder declared exhausted").
pub const EXHAUSTED_ROUNDS: u32 = 2;

/// [`EXHAUSTED_ROUNDS`] for a run whose direct attempt emptied its frontier without a failed one-step query.
/// Such a search found no chain of transitions from the start to the goal, with every motion on its way
/// planned: what stands between is transitions its sampler found empty at the full path budget. A second
/// round gives the relays bigger expansion and failure budgets and the same path budget, so only new seeds
/// could change it, and the first round's relays were new seeds already. On the 48 ladders of `tools/ladders.py`
/// (seeds 1-5) no direct attempt ended so; on the stuck ladder of `fixtures/problems/stuck-ladder.ron` the
/// second round was 10.4 s of the run's 17.7 s of effort (docs/performance.md, "Exhausted sooner when the
/// direct attempt proved it").
pub const EXHAUSTED_ROUNDS_AFTER_EMPTY_DIRECT: u32 = 1;

/// Where a relay gave a stance up (every leg from it failed), the route graph's edges into each of its holds
/// cost this much more (m) in the rounds after: about one segment, so the next route prefers other holds
/// where there are any.
pub const DEAD_END_PENALTY: f64 = 0.35;

/// The route settings of round `round` (0: `rs` itself): segment expansions and PRM failures doubled per round,
/// the segment budget at most the run's [`MspSettings::max_expansions`]. The relay's total stays
/// [`RouteSettings::total_expansions`], so that a run without a deadline is bounded by its rounds times that.
fn grown(rs: &RouteSettings, base: &MspSettings, round: u32) -> RouteSettings {
    let grow = 1u64 << round.min(30);
    RouteSettings {
        segment_expansions: rs
            .segment_expansions
            .saturating_mul(grow)
            .min(base.max_expansions.max(rs.segment_expansions)),
        segment_prm_failures: rs.segment_prm_failures.saturating_mul(grow).min(1 << 20),
        ..*rs
    }
}

/// The distance from the nearest hold of `stance` to `point` (infinite for a stance without holds on
/// `terrain`): Route-MSP plans a goal within [`RouteSettings::direct_distance`] of its start stance by the
/// direct attempt.
pub(crate) fn distance_from(terrain: &Terrain, stance: &Stance, point: Vector2<f64>) -> f64 {
    (0..NUM_LIMBS)
        .filter_map(|i| stance.hold(i).and_then(|h| terrain.hold(h)))
        .map(|h| (h.pos - point).norm())
        .fold(f64::INFINITY, f64::min)
}

/// No plan, for `why`, with the best partial climb.
fn not_found(why: Exhausted, partial: Option<PartialClimb>) -> PlanResult {
    PlanResult { partial, ..PlanResult::not_found(why) }
}
