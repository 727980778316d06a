//! Route-MSP: long climbs as a relay of short Fuzzy-MSP searches along a coarse route over the holds.
//!
//! Uniform-cost search on `-sum ln P` expands every transition cheaper than the goal, and their number grows
//! exponentially with the climb's length and the wall's hold density. Route-MSP keeps every search short:
//!
//! 1. **Direct.** A goal within [`RouteSettings::direct_distance`] of the start stance is planned by Fuzzy-MSP
//!    itself, ordered by the goal-distance bound ([`RouteSettings::goal_heuristic_weight`]), with at most
//!    [`RouteSettings::direct_expansions`] expansions and a graph of [`RouteSettings::direct_max_graph`]. The
//!    paper's problems end here.
//! 2. **The route.** Each hold's distance to the goal along a graph of the holds (edges between holds at most
//!    the robot's reach apart; Dijkstra from the goal) measures progress, so dead ends and gaps cost what they
//!    cost and "up" needs no definition.
//! 3. **The relay.** From the current stance, Fuzzy-MSP plans until a grasp brings the stance's holds, on
//!    average, [`RouteSettings::segment_length`] further along the route (the mean keeps the lagging hands
//!    coming: a lead hand far ahead is no progress), or grasps the goal, which ends the plan; once the lead hand
//!    is within two segment lengths of the goal, grasping the goal is tried first. Each segment has at most
//!    [`RouteSettings::segment_expansions`] expansions and [`RouteSettings::segment_prm_failures`] failed
//!    one-step queries and starts from the configuration where the previous one ended. A segment's nodes cost
//!    [`RouteSettings::segment_motion_cost`] on top of their `-ln P(T)`: the paper's cost leaves transitions
//!    already witnessed free, and segments used to wander through them (on the 3 m walls of seeds 1-10 the
//!    median plan had 45 motions at cost 0 and 41 at 1, docs/results.md). Paths of equal cost are many; among
//!    them a segment's search prefers those whose stances lie further along the route
//!    ([`RouteSettings::segment_tie_break`]). A segment that fails
//!    tries half and a quarter of the advance; when all of its [`RouteSettings::candidates`] legs fail, the relay
//!    backtracks to the previous segment's next leg.
//! 4. **Shortening.** The relay's plan is shortened window by window (`shorten.rs`): each window of at most
//!    [`RouteSettings::shorten_window`] motions between two grasps is planned again for fewer motions.
//!    Steps 3 and 4 run twice, beside each other, for segments of [`RouteSettings::segment_length`] and
//!    [`RouteSettings::second_segment_length`], and the shorter plan is kept (the first's, of two as long).
//! 5. **Fallback.** If the relay runs out of legs, Fuzzy-MSP plans the whole problem with the run's full
//!    budgets, so that the relay never turns a problem Fuzzy-MSP solves into a failure.
//!
//! Every segment is Fuzzy-MSP, so a classifier mistake costs time, never success; a segment's "not found" is
//! only ever "not found within its budget", and the run's [`Termination`] (deadline, cancel flag) reaches
//! every sampler and PRM call of every segment. Memory is one segment's graph at a time per relay. Seeds of the segments
//! derive from the run's seed, so a run is a pure function of problem, settings and seed.

use crate::MotionQuery;
use crate::engine::{Goal, mean_route_distance};
use crate::planner::{MAX_HEURISTIC_WEIGHT, Motion, MspSettings, MspStats, PlanError, PlanResult, PlanStatus, Planner};
use crate::predictor::{Posterior, TransitionPredictor};
use crate::queries::HashMap;
use crate::search::{plan_to, plan_until};
use crate::shorten::shorten;
use clamber_model::{Config, HoldId, NUM_LIMBS, Problem, Stance, Terrain, Vector2};
use clamber_prm::{Exhausted, Termination};
use serde::{Deserialize, Serialize};
use std::cmp::Reverse;
use std::collections::BinaryHeap;
use std::time::Instant;

/// Route-MSP's parameters (see the [module documentation](self)).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct RouteSettings {
    /// A goal at most this far (m) from the start stance's nearest hold is first planned directly.
    pub direct_distance: f64,
    /// Expansions of the direct attempt.
    pub direct_expansions: u64,
    /// Cap on the direct attempt's graph, in nodes plus edges (within [`MspSettings::max_graph`]): a goal whose
    /// search outgrows it is planned by the relay. At goal-distance weight 1 no run of the paper problems
    /// reaches the default of 1,000,000 (seeds 1-10 with nn, nn-large and nn-wall), while a search of a dense
    /// 1.5 m wall reaches it in about 0.4 s (docs/results.md).
    pub direct_max_graph: u64,
    /// The goal-distance weight ([`MspSettings::heuristic_weight`]) of the searches for the goal hold itself:
    /// the direct attempt and the fallback. 1 by default: A* on a motion bound that never overestimates
    /// (`motion_bound.rs`), under which the paper problems plan up to three times faster than under Fuzzy-MSP's
    /// own weight, 0 (docs/results.md, "A goal-distance bound"). It goes with
    /// [`direct_max_graph`](Self::direct_max_graph): without that cap, a dense wall's direct attempt spends
    /// its time repairing a graph of a million transitions.
    pub goal_heuristic_weight: f64,
    /// How far along the route (m) each segment advances the mean of the stance's holds.
    pub segment_length: f64,
    /// Expansions per segment.
    pub segment_expansions: u64,
    /// Failed one-step queries per segment before the segment gives up, each counted as its share of a full
    /// query budget ([`MspSettings::max_prm_failures`]).
    pub segment_prm_failures: u64,
    /// Legs tried per segment before backtracking (the goal, when near, then advances of one, a half and a
    /// quarter segment length).
    pub candidates: usize,
    /// Expansions over the whole relay (all segments, failed ones included).
    pub total_expansions: u64,
    /// What each node of a segment's search costs beyond its `-ln P(T)`: the price of one motion, so that
    /// segments prefer fewer motions (0: the paper's Fuzzy-MSP cost, which leaves witnessed transitions free
    /// and lets segments wander through them).
    pub segment_motion_cost: f64,
    /// The relay's plan is shortened window by window, each window at most this many motions (`shorten.rs`);
    /// 0 turns shortening off.
    pub shorten_window: usize,
    /// Expansions per shortening window.
    pub shorten_expansions: u64,
    /// Whether a segment's search breaks ties between paths of equal cost towards the route's progress: a
    /// heuristic of a thousandth of a motion's price per metre of the stance's mean route distance to the goal
    /// (at most a tenth of a motion), so that among the many paths that cost the same the search takes one
    /// that ends further along the route. On the 3 m walls of seeds 1-30 it shortened the median plan of one
    /// relay by about a tenth (docs/results.md, "Path length"). Without it (`false`), ties go first-in,
    /// first-out.
    pub segment_tie_break: bool,
    /// The segment length (m) of a second relay, run beside the first (in parallel where a second thread is
    /// free; the plan does not depend on it), whose plan is kept when it is shorter; 0: one relay. Relays of
    /// different lengths wander in different places: on the 3 m walls of seeds 1-30 the shorter of two plans,
    /// of 0.35 m and 0.3 m, was within 1.3 times the shortest plan known on every wall, the 0.35 m relay alone
    /// on 27 and the 0.3 m one on 24 (docs/results.md, "Path length"). It doubles the relay's work and, when
    /// both run at once, its memory.
    pub second_segment_length: f64,
}

impl Default for RouteSettings {
    fn default() -> Self {
        RouteSettings {
            direct_distance: 2.5,
            direct_expansions: 250_000,
            direct_max_graph: 1_000_000,
            goal_heuristic_weight: 1.0,
            segment_length: 0.35,
            segment_expansions: 50_000,
            segment_prm_failures: 30,
            candidates: 4,
            total_expansions: 20_000_000,
            segment_motion_cost: 1.0,
            shorten_window: 12,
            shorten_expansions: 20_000,
            segment_tie_break: true,
            second_segment_length: 0.3,
        }
    }
}

impl RouteSettings {
    /// Checks the settings; an error names the field (`route: FIELD`), the rule and the value given.
    pub fn validate(&self) -> Result<(), PlanError> {
        let bad = |m: String| Err(PlanError::Settings(format!("route: {m}")));
        if !(self.direct_distance >= 0.0 && self.direct_distance.is_finite()) {
            return bad(format!("direct_distance must be finite and non-negative, got {}", self.direct_distance));
        }
        if !(self.goal_heuristic_weight >= 0.0 && self.goal_heuristic_weight <= MAX_HEURISTIC_WEIGHT) {
            return bad(format!(
                "goal_heuristic_weight must be in [0, {MAX_HEURISTIC_WEIGHT}], got {}",
                clamber_model::error::show(self.goal_heuristic_weight)
            ));
        }
        if !(self.segment_length > 0.0 && self.segment_length.is_finite()) {
            return bad(format!("segment_length must be positive and finite, got {}", self.segment_length));
        }
        if !(self.second_segment_length >= 0.0 && self.second_segment_length.is_finite()) {
            return bad(format!(
                "second_segment_length must be finite and non-negative (0: one relay), got {}",
                self.second_segment_length
            ));
        }
        let positive = [
            ("direct_expansions", self.direct_expansions),
            ("direct_max_graph", self.direct_max_graph),
            ("segment_expansions", self.segment_expansions),
            ("total_expansions", self.total_expansions),
            ("segment_prm_failures", self.segment_prm_failures),
            ("shorten_expansions", self.shorten_expansions),
        ];
        if let Some(field) = crate::planner::first_zero(&positive) {
            return bad(format!("{field} must be positive, got 0"));
        }
        if self.candidates == 0 || self.candidates > 64 {
            return bad(format!("candidates must be in 1..=64, got {}", self.candidates));
        }
        if !(self.segment_motion_cost >= 0.0 && self.segment_motion_cost <= 1000.0) {
            return bad(format!("segment_motion_cost must be in [0, 1000], got {}", self.segment_motion_cost));
        }
        if self.shorten_window > 1000 {
            return bad(format!("shorten_window must be in 0..=1000, got {}", self.shorten_window));
        }
        Ok(())
    }
}

/// Each hold's distance to `goal` along the hold graph (edges between holds at most `reach` apart), over the
/// holds in `region`; holds the graph does not connect to the goal are absent. On a dense wall this is the
/// run's largest single piece of work (a hold of a wall of 28,000 holds per m^2 has 14,000 neighbours), so it
/// asks `stop` before each hold it settles and ends with the reason when it must.
pub(crate) fn route_distances(
    terrain: &Terrain,
    goal: HoldId,
    reach: f64,
    region: (Vector2<f64>, Vector2<f64>),
    stop: &Termination,
) -> Result<HashMap<HoldId, f64>, Exhausted> {
    let mut dist: HashMap<HoldId, f64> = HashMap::default();
    if terrain.hold(goal).is_none() {
        return Ok(dist);
    }
    let inside = |p: Vector2<f64>| p.x >= region.0.x && p.y >= region.0.y && p.x <= region.1.x && p.y <= region.1.y;
    let mut heap = BinaryHeap::new();
    dist.insert(goal, 0.0);
    heap.push(Reverse((0u64, goal)));
    while let Some(Reverse((bits, h))) = heap.pop() {
        let d = f64::from_bits(bits);
        if dist.get(&h).is_some_and(|&e| e < d) {
            continue;
        }
        if let Some(why) = stop.reason() {
            return Err(why);
        }
        let p = terrain.hold(h).expect("a hold of the terrain").pos;
        let r = Vector2::repeat(reach);
        for n in terrain.holds_in_box(p - r, p + r) {
            if n.id == h || !inside(n.pos) {
                continue;
            }
            let step = (n.pos - p).norm();
            if step > reach {
                continue;
            }
            let nd = d + step;
            if dist.get(&n.id).is_none_or(|&e| nd < e) {
                dist.insert(n.id, nd);
                heap.push(Reverse((nd.to_bits(), n.id)));
            }
        }
    }
    Ok(dist)
}

/// How far along the route a stance's lead hand is: its nearest hold's route distance to the goal.
fn lead_distance(stance: &Stance, dist: &HashMap<HoldId, f64>) -> f64 {
    (0..NUM_LIMBS).filter_map(|i| stance.hold(i)).filter_map(|h| dist.get(&h)).copied().fold(f64::INFINITY, f64::min)
}

/// What one segment of the relay plans to.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Leg {
    /// Grasping the problem's goal hold.
    Final,
    /// A stance whose holds' mean route distance is this much shorter than the segment's start's.
    Advance(f64),
}

/// One level of the relay: where a segment starts, and the legs it may try, in order.
struct Level {
    stance: Stance,
    config: Option<Config>,
    /// Motions of the plan before this level.
    motions: usize,
    legs: Vec<Leg>,
    next: usize,
}

/// A seed per segment attempt, mixed from the run's seed (splitmix64), so attempts draw independent streams.
fn segment_seed(seed: u64, level: usize, attempt: usize) -> u64 {
    splitmix64(
        seed ^ (level as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15)
            ^ (attempt as u64).wrapping_mul(0xD1B5_4A32_D192_ED03),
    )
}

/// splitmix64's output mix: turns nearby inputs into unrelated seeds (Route-MSP's segments, the shortening's
/// windows).
pub(crate) fn splitmix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The legs a segment from `stance` tries: the goal itself once the lead hand is within two segment lengths of
/// it, then advances of one, a half and a quarter segment length.
fn legs(stance: &Stance, dist: &HashMap<HoldId, f64>, s: &RouteSettings) -> Vec<Leg> {
    let d = s.segment_length;
    let mut legs = Vec::with_capacity(4);
    if lead_distance(stance, dist) <= 2.0 * d {
        legs.push(Leg::Final);
    }
    legs.extend([Leg::Advance(d), Leg::Advance(d / 2.0), Leg::Advance(d / 4.0)]);
    legs.truncate(s.candidates);
    legs
}

/// Plans `problem` with Route-MSP and the predictor `c`; see the [module documentation](self).
pub(crate) fn plan_route(
    problem: &Problem,
    c: &dyn TransitionPredictor,
    posterior: Posterior,
    settings: &MspSettings,
    seed: u64,
    stop: &Termination,
) -> Result<PlanResult, PlanError> {
    let t_total = Instant::now();
    let rs = settings.route;
    let fuzzy = Planner::Fuzzy(c, posterior);
    let stop = settings.termination(stop, t_total);
    // Segments run without their own wall clock: the run's deadline is in `stop`.
    let base = MspSettings { wall_clock_s: None, ..*settings };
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
    let near = |s: &Stance| {
        (0..NUM_LIMBS)
            .filter_map(|i| s.hold(i).and_then(|h| terrain.hold(h)))
            .map(|h| goal.map_or(f64::INFINITY, |g| (h.pos - g).norm()))
            .fold(f64::INFINITY, f64::min)
    };
    // Why no plan, if none: a budget that ran out in any search says so; the search space only if every
    // search emptied its frontier.
    let mut reason = Exhausted::SearchSpace;
    // 1. Direct.
    let mut tried_direct_fully = false;
    if near(&problem.start_stance) <= rs.direct_distance {
        let budget = rs.direct_expansions.min(settings.max_expansions);
        let graph = rs.direct_max_graph.min(settings.max_graph);
        tried_direct_fully = budget == settings.max_expansions && graph == settings.max_graph;
        let direct = MspSettings {
            max_expansions: budget,
            max_graph: graph,
            heuristic_weight: rs.goal_heuristic_weight,
            ..base
        };
        let mut r = plan_until(problem, fuzzy, &direct, seed, &stop)?;
        stats.accumulate(&r.stats);
        log.append(&mut r.queries);
        match r.status {
            PlanStatus::Found => return finish(r, stats, log),
            PlanStatus::NotFound(reason @ (Exhausted::Cancelled | Exhausted::WallClock)) => {
                return finish(PlanResult { status: PlanStatus::NotFound(reason), ..r }, stats, log);
            }
            PlanStatus::NotFound(r) => reason = r,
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
    let dist = match route_distances(terrain, problem.goal_hold, reach, (lo - margin, hi + margin), &stop) {
        Ok(dist) => dist,
        Err(why) => {
            return finish(not_found(why), stats, log);
        }
    };
    // 3. The relay, and 4. its shortening: one per segment length, side by side where a second thread is free.
    let run = |segment_length: f64, seed: u64| {
        let rs = RouteSettings { segment_length, ..rs };
        relay(problem, c, posterior, &base, &rs, &dist, seed, &stop)
    };
    let relays = if rs.second_segment_length > 0.0 {
        let (a, b) = rayon::join(|| run(rs.segment_length, seed), || run(rs.second_segment_length, seed));
        vec![a?, b?]
    } else {
        vec![run(rs.segment_length, seed)?]
    };
    let mut best: Option<(Vec<Motion>, Stance)> = None;
    let mut stopped = None;
    for mut r in relays {
        stats.accumulate(&r.stats);
        log.append(&mut r.log);
        match r.outcome {
            // The shorter plan; the first relay's of two as long.
            Ok(plan) => {
                if best.as_ref().is_none_or(|b| plan.0.len() < b.0.len()) {
                    best = Some(plan);
                }
            }
            Err(why @ (Exhausted::Cancelled | Exhausted::WallClock)) => stopped = stopped.or(Some(why)),
            Err(Exhausted::SearchSpace) => {}
            Err(why) => reason = why,
        }
    }
    if let Some((motions, goal_stance)) = best {
        let plan = PlanResult {
            status: PlanStatus::Found,
            motions,
            goal_stance: Some(goal_stance),
            stats: MspStats::default(),
            queries: Vec::new(),
        };
        return finish(plan, stats, log);
    }
    if let Some(why) = stopped {
        return finish(not_found(why), stats, log);
    }
    // 5. Fallback: the whole problem at full budgets (unless the direct attempt already had them).
    if tried_direct_fully {
        return finish(not_found(reason), stats, log);
    }
    let whole = MspSettings { heuristic_weight: rs.goal_heuristic_weight, ..base };
    let mut r = plan_until(problem, fuzzy, &whole, seed, &stop)?;
    stats.accumulate(&r.stats);
    log.append(&mut r.queries);
    finish(r, stats, log)
}

/// A result without a plan, for `why`.
fn not_found(why: Exhausted) -> PlanResult {
    PlanResult {
        status: PlanStatus::NotFound(why),
        motions: Vec::new(),
        goal_stance: None,
        stats: MspStats::default(),
        queries: Vec::new(),
    }
}

/// What one relay came to: its plan (shortened) and goal stance, or why none (a stop, or the last budget that ran
/// out; [`Exhausted::SearchSpace`] when every segment emptied its frontier), with its work.
struct Relay {
    outcome: Result<(Vec<Motion>, Stance), Exhausted>,
    stats: MspStats,
    log: Vec<MotionQuery>,
}

/// Steps 3 and 4 of the [module documentation](self): the relay of segments of `rs.segment_length` from the
/// problem's start, with backtracking, then the shortening of its plan.
#[allow(clippy::too_many_arguments)]
fn relay(
    problem: &Problem,
    c: &dyn TransitionPredictor,
    posterior: Posterior,
    base: &MspSettings,
    rs: &RouteSettings,
    dist: &HashMap<HoldId, f64>,
    seed: u64,
    stop: &Termination,
) -> Result<Relay, PlanError> {
    let fuzzy = Planner::Fuzzy(c, posterior);
    let base = *base;
    let rs = *rs;
    let mut stats = MspStats::default();
    let mut log = Vec::new();
    let mut reason = Exhausted::SearchSpace;
    let mut motions = Vec::new();
    let mut stack = vec![Level {
        stance: problem.start_stance,
        config: problem.start_config,
        motions: 0,
        legs: legs(&problem.start_stance, dist, &rs),
        next: 0,
    }];
    let mut relay_expansions = 0u64;
    while let Some(depth) = stack.len().checked_sub(1) {
        let level = &mut stack[depth];
        if level.next >= level.legs.len() {
            stack.pop();
            if let Some(parent) = stack.last() {
                motions.truncate(parent.motions);
            }
            continue;
        }
        if let Some(r) = stop.reason() {
            return Ok(Relay { outcome: Err(r), stats, log });
        }
        if relay_expansions >= rs.total_expansions {
            reason = Exhausted::Count;
            break;
        }
        let (attempt, leg) = (level.next, level.legs[level.next]);
        level.next += 1;
        let here = mean_route_distance(&level.stance, dist);
        if leg != Leg::Final && !here.is_finite() {
            // A hold of this stance is off the route (not joined to the goal by steps within reach): no
            // advance can be measured from it.
            continue;
        }
        let sub = Problem { start_stance: level.stance, start_config: level.config, ..problem.clone() };
        let goal = match leg {
            Leg::Final => Goal::Hold(problem.goal_hold),
            Leg::Advance(by) => Goal::Progress { dist, target: here - by, goal: problem.goal_hold },
        };
        let budget = rs.segment_expansions.min(base.max_expansions).min(rs.total_expansions - relay_expansions);
        let sub_settings =
            MspSettings { max_expansions: budget, max_prm_failures: Some(rs.segment_prm_failures), ..base };
        // Segments do not surcharge motions predicted hard (the prediction still sizes their PRM budgets): on
        // the 12 m walls of seeds 2, 9 and 10 the surcharges made segments try several times as many candidate
        // paths, and the runs 3-5 times slower (docs/results.md).
        let seed = segment_seed(seed, depth, attempt);
        let mut r = plan_to(&sub, goal, fuzzy, &sub_settings, seed, stop, false, rs.segment_motion_cost)?;
        stats.accumulate(&r.stats);
        log.append(&mut r.queries);
        relay_expansions += r.stats.expansions;
        match r.status {
            PlanStatus::Found => {
                let Some(goal_stance) = r.goal_stance else { continue };
                let end = r.motions.last().and_then(|m| m.waypoints.last()).copied().or(level.config);
                // The hold the last motion's free limb took: the goal ends the plan, whichever leg took it.
                let took = r.motions.last().and_then(|m| m.stance.free_limb()).and_then(|l| goal_stance.hold(l));
                motions.extend(r.motions);
                if leg == Leg::Final || took == Some(problem.goal_hold) {
                    let mut short = shorten(problem, motions, goal_stance, c, posterior, &base, seed, stop);
                    stats.accumulate(&short.stats);
                    log.append(&mut short.log);
                    return Ok(Relay { outcome: Ok((short.motions, goal_stance)), stats, log });
                }
                let legs = legs(&goal_stance, dist, &rs);
                stack.push(Level { stance: goal_stance, config: end, motions: motions.len(), legs, next: 0 });
            }
            PlanStatus::NotFound(r @ (Exhausted::Cancelled | Exhausted::WallClock)) => {
                return Ok(Relay { outcome: Err(r), stats, log });
            }
            PlanStatus::NotFound(Exhausted::SearchSpace) => {}
            PlanStatus::NotFound(r) => reason = r,
        }
    }
    Ok(Relay { outcome: Err(reason), stats, log })
}
