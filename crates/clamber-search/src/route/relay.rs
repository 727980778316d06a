//! The relay: Fuzzy-MSP segments from the start along the route, each to a stance further along (or to the
//! goal), with backtracking when every leg of a segment fails; then the shortening of its plan.

use super::holds::lead_distance;
use super::race::{Checkpoint, Racer};
use super::seeds::segment_seed;
use super::shorten::shorten;
use crate::connect::MotionQuery;
use crate::error::PlanError;
use crate::goal::{GoalHold, RouteProgress, SearchGoal, mean_route_distance};
use crate::maps::HashMap;
use crate::msp::FuzzySearch;
use crate::policy::{Fuzzy, SEGMENT_FIRST_STAGE};
use crate::queries::SharedVerdicts;
use crate::result::{Motion, MspStats, PartialClimb, PlanStatus};
use crate::search::search_sharing;
use crate::settings::{MspSettings, RouteSettings};
use clamber_model::{Config, HoldId, NUM_LIMBS, Problem, Stance};
use clamber_prm::{Exhausted, Termination};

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

/// What one relay came to: its plan (shortened) and goal stance, or why none (a stop, or the last budget that ran
/// out; [`Exhausted::SearchSpace`] when every segment emptied its frontier), with its work.
pub(crate) struct Relay {
    pub(crate) outcome: Result<(Vec<Motion>, Stance), Exhausted>,
    pub(crate) stats: MspStats,
    pub(crate) log: Vec<MotionQuery>,
    /// The highest climb it made (none while it has not left the start).
    pub(crate) best: Option<PartialClimb>,
    /// The stances from which every leg failed, in the order they were given up.
    pub(crate) dead_ends: Vec<Stance>,
    /// Its work at each checkpoint, when it raced another relay (`race.rs`).
    pub(crate) checkpoints: Vec<Checkpoint>,
}

/// The relay's highest climb so far. While the relay's motions still begin with it, only its length is kept;
/// its motions are copied when a backtrack is about to cut them, or when the relay ends without a plan. A relay
/// that succeeds without backtracking below its highest climb copies nothing.
#[derive(Default)]
struct Highest {
    climb: Option<PartialClimb>,
    /// Its motions: the first `len` of the relay's, until `kept`.
    len: usize,
    kept: bool,
}

impl Highest {
    /// Records the climb of `motions` to `stance` if it is higher than the best so far (and than the start),
    /// and publishes it to `stop`'s progress.
    fn offer(&mut self, problem: &Problem, motions: &[Motion], stance: Stance, stop: &Termination) {
        let terrain = &problem.terrain;
        let holds = |s: Stance| (0..NUM_LIMBS).filter_map(move |i| s.hold(i)).filter_map(|h| terrain.hold(h));
        let Some((highest, height)) = holds(stance).map(|h| (h.id, h.pos.y)).max_by(|a, b| a.1.total_cmp(&b.1)) else {
            return;
        };
        let start = holds(problem.start_stance).map(|h| h.pos.y).fold(f64::NEG_INFINITY, f64::max);
        if height <= self.climb.as_ref().map_or(start, |b| b.height) {
            return;
        }
        if let Some(p) = stop.progress() {
            p.record(height, motions.len());
        }
        self.climb = Some(PartialClimb { motions: Vec::new(), stance, highest, height });
        (self.len, self.kept) = (motions.len(), false);
    }

    /// Called before the relay's motions are cut to `to`: keeps a copy of the climb's if the cut reaches them.
    fn before_cut(&mut self, motions: &[Motion], to: usize) {
        if let Some(c) = self.climb.as_mut().filter(|_| !self.kept && to < self.len) {
            c.motions = motions[..self.len].to_vec();
            self.kept = true;
        }
    }

    /// The climb, its motions copied from the relay's if they were not yet.
    fn take(mut self, motions: &[Motion]) -> Option<PartialClimb> {
        self.before_cut(motions, 0);
        self.climb
    }
}

/// Steps 3 and 4 of the [module documentation](super): the relay of segments of `rs.segment_length` from the
/// problem's start, with backtracking, then the shortening of its plan. With `race`, it records its work at
/// each segment and shortening window and stops there once it is out of the race (`race.rs`).
#[allow(clippy::too_many_arguments)]
pub(crate) fn relay(
    fuzzy: &FuzzySearch<'_>,
    problem: &Problem,
    base: &MspSettings,
    rs: &RouteSettings,
    dist: &HashMap<HoldId, f64>,
    seed: u64,
    stop: &Termination,
    race: Option<&Racer<'_>>,
) -> Result<Relay, PlanError> {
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
    let (mut best, mut dead_ends) = (Highest::default(), Vec::new());
    let mut checkpoints = Vec::new();
    // The transitions taken as empty by the relay's segments that emptied their frontiers: later segments
    // give those taken so often one stage of sampling, not the whole budget (`search_sharing`).
    let mut shared = SharedVerdicts::default();
    // Records a checkpoint; true when the relay is out of the race.
    let out = |stats: MspStats, log_len: usize, checkpoints: &mut Vec<Checkpoint>| {
        race.is_some_and(|race| {
            let at = Checkpoint { stats, log_len };
            checkpoints.push(at);
            race.out(&at)
        })
    };
    while let Some(depth) = stack.len().checked_sub(1) {
        let level = &mut stack[depth];
        if level.next >= level.legs.len() {
            dead_ends.push(level.stance);
            stack.pop();
            if let Some(parent) = stack.last() {
                best.before_cut(&motions, parent.motions);
                motions.truncate(parent.motions);
            }
            continue;
        }
        if let Some(r) = stop.reason() {
            return Ok(Relay { outcome: Err(r), stats, log, best: best.take(&motions), dead_ends, checkpoints });
        }
        if out(stats, log.len(), &mut checkpoints) {
            let best = best.take(&motions);
            return Ok(Relay { outcome: Err(Exhausted::Count), stats, log, best, dead_ends, checkpoints });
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
        let budget = rs.segment_expansions.min(base.max_expansions).min(rs.total_expansions - relay_expansions);
        let sub_settings =
            MspSettings { max_expansions: budget, max_prm_failures: Some(rs.segment_prm_failures), ..base };
        let (hold, progress);
        let goal: &dyn SearchGoal = match leg {
            Leg::Final => {
                let step = Fuzzy::step_cost(fuzzy.fuzzy.predictor, fuzzy.fuzzy.posterior, base.prior);
                hold = GoalHold::guided(&sub, problem.goal_hold, base.heuristic_weight, step);
                &hold
            }
            Leg::Advance(by) => {
                let tie_break = rs.segment_tie_break.then_some(rs.segment_motion_cost);
                let advance = rs.segment_grasp_advance;
                let estimate = (advance > 0.0).then_some((rs.segment_motion_cost, advance));
                progress = RouteProgress { dist, target: here - by, goal: problem.goal_hold, tie_break, estimate };
                &progress
            }
        };
        // Segments do not surcharge motions predicted hard (the prediction still sizes their PRM budgets): on
        // the 12 m walls of seeds 2, 9 and 10 the surcharges made segments try several times as many candidate
        // paths, and the runs 3-5 times slower (docs/results.md).
        let policy =
            Fuzzy::new(fuzzy.fuzzy.predictor, fuzzy.fuzzy.posterior, &sub_settings, false, rs.segment_motion_cost);
        let policy = if rs.staged_sampling { policy.staged(SEGMENT_FIRST_STAGE) } else { policy };
        let policy = policy.deferring().cheap_redraws().close_witnesses().split_queries();
        let policy = policy.starting_witnesses(rs.starting_witnesses);
        let seed = segment_seed(seed, depth, attempt);
        let mut r = search_sharing(&sub, goal, policy, fuzzy.oracles, &sub_settings, seed, stop, Some(&mut shared))?;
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
                    // A shortening cut short by the race leaves a plan whose effort is past the limit, which the
                    // race's settlement (`settle` in the module above) then does not count.
                    let (before, logged) = (stats, log.len());
                    let mut go_on = |s: &MspStats, log_len: usize| {
                        let mut at = before;
                        at.accumulate(s);
                        !out(at, logged + log_len, &mut checkpoints)
                    };
                    let span = (0, motions.len());
                    let mut short = shorten(fuzzy, problem, motions, goal_stance, span, &base, seed, stop, &mut go_on);
                    stats.accumulate(&short.stats);
                    log.append(&mut short.log);
                    if let Some(race) = race {
                        race.finished(stats.effort);
                    }
                    let outcome = Ok((short.motions, goal_stance));
                    return Ok(Relay { outcome, stats, log, best: None, dead_ends, checkpoints });
                }
                best.offer(problem, &motions, goal_stance, stop);
                let legs = legs(&goal_stance, dist, &rs);
                stack.push(Level { stance: goal_stance, config: end, motions: motions.len(), legs, next: 0 });
            }
            PlanStatus::NotFound(r @ (Exhausted::Cancelled | Exhausted::WallClock)) => {
                let best = best.take(&motions);
                return Ok(Relay { outcome: Err(r), stats, log, best, dead_ends, checkpoints });
            }
            PlanStatus::NotFound(Exhausted::SearchSpace) => {}
            PlanStatus::NotFound(r) => reason = r,
        }
    }
    Ok(Relay { outcome: Err(reason), stats, log, best: best.take(&motions), dead_ends, checkpoints })
}
