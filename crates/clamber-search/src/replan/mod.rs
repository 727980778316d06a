//! Replanning on the wall: a new plan from where the robot stands, after the wall turned out other than the
//! map said (a hold that broke, one that is not where it was drawn).
//!
//! [`replan`] takes the plan being executed, the motion the robot has reached and a [`WallChange`]; it
//! returns a plan from the stance and configuration reached there to the goal, on the changed wall:
//!
//! 1. **What is still valid.** Holds are points of the wall, and a motion touches only the holds of its
//!    stance (its first and last configurations are transitions into the stances before and after it). So
//!    the old plan's motions from the first index after which no stance (the goal stance included) uses a
//!    changed hold are valid as they are on the changed wall; when that is every motion left, the new plan is
//!    the old one's rest, and nothing is planned.
//! 2. **Repair.** Otherwise a Fuzzy-MSP search, as a shortening window searches (`route/shorten.rs`: each
//!    motion priced, ordered by a lower bound on the motions left to a stance), plans from the robot's stance
//!    to grasping into the first 4-hold stance of the valid rest, and one one-step motion through that stance
//!    joins where the search ends to where the old plan's motion through it ended; the rest follows
//!    unchanged. The search's goal is any of the first [`REJOIN_CANDIDATES`] 4-hold stances of the valid
//!    rest (whichever it reaches first), with
//!    [`RouteSettings::shorten_expansions`](crate::RouteSettings::shorten_expansions) expansions; where the
//!    joining motion fails, the search runs again for the others. The detour's searches and following stop
//!    together at an effort of
//!    [`RouteSettings::repair_max_effort_s`](crate::RouteSettings::repair_max_effort_s): a detour that costs
//!    more than planning the rest again is not worth waiting for. A detour at least [`SHORTEN_EXCESS`]
//!    motions longer than the old motions it replaces is shortened as Route-MSP shortens a plan (`tidy.rs`).
//! 3. **Bridge.** (`bridge.rs`) If the detour found nothing and much of the valid rest lies ahead, the
//!    planner plans, with the run's full budgets, only past the change: to grasping a hold the old plan grasps
//!    further on (past the stances the detour tried, beyond Route-MSP's direct distance from the robot), and
//!    a detour as in step 2 rejoins the old plan's rest from there; where the two meet, the new motions are
//!    shortened as Route-MSP shortens its plans, up to the old plan's motions, which stay as they were.
//! 4. **Fallback.** If no repair is found, the planner plans the whole rest of the climb from where the robot
//!    stands, with the run's full budgets (Route-MSP by its relay alone when the old plan's rest is longer
//!    than [`FALLBACK_DIRECT_MOTIONS`]).
//!
//! What the first run learned and is still valid is thus reused as the old plan's motions, which are
//! witnesses and one-step motions the first run sampled and planned. The result starts where the robot
//! stands, on the changed wall: [`Replanned::problem`] is that problem, and the new motions verify against it.

use crate::connect::MotionQuery;
use crate::error::PlanError;
use crate::goal::AnyStance;
use crate::msp::{FuzzyMsp, MultiStepPlanner};
use crate::oracles::PrmOracles;
use crate::policy::Fuzzy;
use crate::result::{Motion, MspStats, PlanResult, PlanStatus};
use crate::route::seeds::splitmix64;
use crate::route::shorten::join;
use crate::search::search;
use crate::settings::{MspSettings, RouteSettings};
use crate::{Planner, Posterior, TransitionPredictor};
use clamber_model::{Config, HoldId, HoldSpec, NUM_LIMBS, Problem, Stance, Terrain, Vector2};
use clamber_prm::Termination;
use clamber_statics::Statics;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::time::Instant;

mod bridge;
mod substitute;
mod tidy;
pub use bridge::BRIDGE_MIN_LEFT;
use bridge::Bridged;
use substitute::substitute;
pub use tidy::SHORTEN_EXCESS;
use tidy::Shortening;

/// Stances of the valid rest of the plan that a repair tries to rejoin, nearest first.
pub const REJOIN_CANDIDATES: usize = 6;

/// Holds tried in place of one that is gone, nearest first.
pub const SUBSTITUTES: usize = 4;

/// How far from a hold that is gone the holds tried in its place may be (m).
pub const SUBSTITUTE_RADIUS: f64 = 0.3;

/// The most motions the old plan's rest may have for the fallback to let Route-MSP try its direct attempt
/// ([`RouteSettings::direct_distance`]); a longer rest is planned by the relay alone. On the replanning
/// suite's walls (seeds 1-20) the relay alone planned the 14 fallbacks with longer rests whose goal lay within
/// the direct distance for 8.6 s of effort against 13.0 s (8 of them cheaper), and would have planned the 16
/// with shorter rests for 3.7 s against 2.1 s (docs/performance.md, "The fallback's direct attempt").
pub const FALLBACK_DIRECT_MOTIONS: usize = 16;

/// Old motions a repair follows at most, from the stance it rejoins, before it gives up joining them.
pub const FOLLOW_MOTIONS: usize = 12;

/// The weight of a repair search's heuristic: a detour need not be the shortest, and a focused search finds
/// one in fewer expansions.
const REPAIR_WEIGHT: f64 = 4.0;

/// A motion's price in a repair's search, in units of `-ln P(T)`. At 1, a transition predicted empty (about 2.2
/// with the shipped `nn`) costs as much as two motions, so the detour goes round it where a short way round
/// exists. At 10, a shortening window's price, the classifier hardly counted: on the 12 m walls of the
/// replanning suite 57% of a slow detour's sampled transitions were empty, and the median detour took 0.31 s
/// against 0.14 s at 1 (docs/performance.md, "Replanning").
const MOTION: f64 = 1.0;

/// What turned out different on the wall.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct WallChange {
    /// Holds that are gone (broke, or were never there).
    pub removed: Vec<HoldId>,
    /// Holds that are elsewhere: the hold and its true position (m).
    pub moved: Vec<(HoldId, Vector2<f64>)>,
}

impl WallChange {
    /// Whether the change touches `hold`.
    pub fn touches(&self, hold: HoldId) -> bool {
        self.removed.contains(&hold) || self.moved.iter().any(|(h, _)| *h == hold)
    }

    /// Whether the change touches a hold of `stance`.
    pub fn touches_stance(&self, stance: &Stance) -> bool {
        (0..NUM_LIMBS).filter_map(|l| stance.hold(l)).any(|h| self.touches(h))
    }

    /// `terrain` with the change made: removed holds gone, moved holds at their new positions (their ids and
    /// normals kept). An error names a hold the terrain does not have, a hold the change both removes and
    /// moves or moves to two places, or a change that breaks the terrain's rules (two holds at one place).
    pub fn apply(&self, terrain: &Terrain) -> Result<Terrain, ReplanError> {
        for h in self.removed.iter().chain(self.moved.iter().map(|(h, _)| h)) {
            if !terrain.contains(*h) {
                return Err(ReplanError::UnknownHold(*h));
            }
        }
        for (k, &(h, p)) in self.moved.iter().enumerate() {
            if self.removed.contains(&h) {
                return Err(ReplanError::Contradictory { hold: h, why: "both removed and moved" });
            }
            if self.moved[..k].iter().any(|&(g, q)| g == h && q != p) {
                return Err(ReplanError::Contradictory { hold: h, why: "moved to two places" });
            }
        }
        let mut spec = terrain.spec();
        spec.holds.retain(|h| !self.removed.contains(&h.id));
        for hold in &mut spec.holds {
            if let Some((_, p)) = self.moved.iter().find(|(h, _)| *h == hold.id) {
                *hold = HoldSpec { x: p.x, y: p.y, ..*hold };
            }
        }
        Terrain::from_spec(&spec).map_err(ReplanError::Terrain)
    }
}

/// Why a replanning could not start.
#[derive(Debug, thiserror::Error)]
pub enum ReplanError {
    /// The plan has no motions to continue (it was not found, or is empty).
    #[error("the plan has no motions to continue from")]
    NoPlan,
    /// The motion to continue from is past the plan's end.
    #[error("motion {at} is past the plan's end: it has {motions} motions (continue from 0..={last})", last = motions.saturating_sub(1))]
    PastTheEnd {
        /// The motion asked for.
        at: usize,
        /// The plan's motions.
        motions: usize,
    },
    /// The change names a hold the wall does not have.
    #[error("hold {} is not on the wall", .0.0)]
    UnknownHold(HoldId),
    /// The robot stands on a hold the change touches: it cannot plan from there.
    #[error("at motion {at} the robot holds hold {}, which the change removes or moves: replan from an earlier motion", hold.0)]
    StandsOn {
        /// The motion.
        at: usize,
        /// The hold.
        hold: HoldId,
    },
    /// The change says two things of one hold: it removes and moves it, or moves it to two places.
    #[error("hold {} is {why}: say one thing of each hold", hold.0)]
    Contradictory {
        /// The hold.
        hold: HoldId,
        /// What the change says of it.
        why: &'static str,
    },
    /// The change removes the goal hold.
    #[error("the change removes the goal hold {}", .0.0)]
    GoalRemoved(HoldId),
    /// The changed terrain breaks a rule of the model.
    #[error("the changed wall: {0}")]
    Terrain(clamber_model::ModelError),
    /// The planner refused the problem or the settings.
    #[error("{0}")]
    Plan(PlanError),
}

/// A replanning's result.
#[derive(Debug, Clone)]
pub struct Replanned {
    /// The problem the new plan solves: the changed wall, starting where the robot stands.
    pub problem: Problem,
    /// The new plan, from where the robot stands to the goal.
    pub result: PlanResult,
    /// How many of its motions are the old plan's, kept as they were.
    pub reused: usize,
    /// How it was made.
    pub how: Repair,
}

/// How a replanning made its plan.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Repair {
    /// The change touches nothing ahead: the old plan's rest.
    Unchanged,
    /// The old plan's stances with another hold in place of the one that changed (the same hold where it
    /// moved), new configurations through them, then the old plan's rest.
    Substituted {
        /// The hold put in place of the changed one.
        hold: HoldId,
        /// The index in the old plan of the motion joined.
        rejoined: usize,
    },
    /// A detour to a stance of the old plan's rest, which follows.
    Rejoined {
        /// The index in the old plan of the motion through the stance rejoined.
        at_motion: usize,
    },
    /// A plan past the change to a hold the old plan grasps further on, then a detour from there to a
    /// stance of the old plan's rest, which follows (`bridge.rs`).
    Bridged {
        /// The index in the old plan of the motion through the stance rejoined.
        at_motion: usize,
    },
    /// The whole rest planned again.
    Replanned,
    /// Nothing found within the budgets (see the result's status).
    NotFound,
}

impl Repair {
    /// Its name in reports and JSON: `unchanged`, `substituted`, `rejoined`, `bridged`, `replanned` or
    /// `not_found`.
    pub fn name(&self) -> &'static str {
        match self {
            Repair::Unchanged => "unchanged",
            Repair::Substituted { .. } => "substituted",
            Repair::Rejoined { .. } => "rejoined",
            Repair::Bridged { .. } => "bridged",
            Repair::Replanned => "replanned",
            Repair::NotFound => "not_found",
        }
    }

    /// The index in the old plan of the motion where the new plan joins the old plan's rest, which follows
    /// unchanged, if it does.
    pub fn rejoined_at(&self) -> Option<usize> {
        match *self {
            Repair::Substituted { rejoined, .. } => Some(rejoined),
            Repair::Rejoined { at_motion } | Repair::Bridged { at_motion } => Some(at_motion),
            Repair::Unchanged | Repair::Replanned | Repair::NotFound => None,
        }
    }
}

/// The grasp points of `rest` at or after `from`, in order: each index `p` whose motion `p - 1` goes through a
/// 3-hold stance and grasps into the 4-hold stance of motion `p`, or into the goal stance at the plan's end
/// (`p == rest.len()`).
fn grasp_points(rest: &[Motion], from: usize) -> impl Iterator<Item = usize> + '_ {
    (from.max(1)..=rest.len()).filter(|&p| {
        rest[p - 1].stance.num_holds() < NUM_LIMBS && (p == rest.len() || rest[p].stance.num_holds() == NUM_LIMBS)
    })
}

/// The stance the robot stands in and its configuration after motions `0..at` of `motions`: the 4-hold stance
/// of the junction (the robot has not released yet, or has just grasped).
fn state_after(problem: &Problem, motions: &[Motion], at: usize) -> Option<(Stance, Config)> {
    let config = match at {
        0 => problem.start_config.or_else(|| motions.first()?.waypoints.first().copied())?,
        _ => *motions[at - 1].waypoints.last()?,
    };
    let stance = match (at.checked_sub(1).map(|k| motions[k].stance), motions.get(at).map(|m| m.stance)) {
        (_, Some(s)) if s.num_holds() == NUM_LIMBS => s,
        (Some(s), _) if s.num_holds() == NUM_LIMBS => s,
        (None, _) => problem.start_stance,
        _ => return None,
    };
    Some((stance, config))
}

/// Replans the plan `motions` of `problem` (ending at `goal_stance`) after motions `0..at` were executed, on
/// the wall as `change` says it is; see the [module documentation](self). `planner` plans the fallback, and
/// its predictor (Basic-MSP has none, and then goes straight to the fallback) the repair.
#[allow(clippy::too_many_arguments)]
pub fn replan(
    planner: &Planner<'_>,
    problem: &Problem,
    motions: &[Motion],
    goal_stance: Stance,
    at: usize,
    change: &WallChange,
    settings: &MspSettings,
    seed: u64,
    stop: &Termination,
) -> Result<Replanned, ReplanError> {
    let t0 = Instant::now();
    // The wall clock, if any, bounds the whole replanning (every repair and the fallback), from now.
    let (untimed, stop) = crate::msp::begin(settings, stop).map_err(ReplanError::Plan)?;
    let (settings, stop) = (&untimed, &stop);
    if motions.is_empty() {
        return Err(ReplanError::NoPlan);
    }
    if at >= motions.len() {
        return Err(ReplanError::PastTheEnd { at, motions: motions.len() });
    }
    if change.removed.contains(&problem.goal_hold) {
        return Err(ReplanError::GoalRemoved(problem.goal_hold));
    }
    let terrain = change.apply(&problem.terrain)?;
    let (stance, config) = state_after(problem, motions, at).ok_or(ReplanError::NoPlan)?;
    if let Some(hold) = (0..NUM_LIMBS).filter_map(|l| stance.hold(l)).find(|h| change.touches(*h)) {
        return Err(ReplanError::StandsOn { at, hold });
    }
    let here = Problem { terrain, start_stance: stance, start_config: Some(config), ..problem.clone() };
    let rest = &motions[at..];
    // The first index of the rest from which no stance, the goal stance included, touches a changed hold.
    let clean = match change.touches_stance(&goal_stance) {
        true => None,
        false => Some(rest.iter().rposition(|m| change.touches_stance(&m.stance)).map_or(0, |k| k + 1)),
    };
    let mut stats = MspStats::default();
    let mut log = Vec::new();
    let done = |motions: Vec<Motion>, goal: Stance, mut stats: MspStats, log, reused, how| {
        stats.path_length = motions.len() as u64;
        stats.time_s.close(t0);
        let result = PlanResult::found(motions, Some(goal), stats, log);
        Replanned { problem: here.clone(), result, reused, how }
    };
    if clean == Some(0) {
        // A plan starts with a motion through its start stance: where the robot stands at a release (the rest
        // begins in a 3-hold stance), the first motion is staying there.
        let mut kept = rest.to_vec();
        if kept[0].stance != stance {
            kept.insert(0, Motion { stance, waypoints: vec![config] });
        }
        return Ok(done(kept, goal_stance, stats, log, rest.len(), Repair::Unchanged));
    }
    if let Some(clean) = clean
        && let Some((motions, joined, hold)) = substitute(
            &here,
            &problem.terrain,
            rest,
            goal_stance,
            clean,
            change,
            settings,
            seed,
            stop,
            &mut stats,
            &mut log,
        )
    {
        let reused = rest.len() - joined - 1;
        return Ok(done(motions, goal_stance, stats, log, reused, Repair::Substituted { hold, rejoined: at + joined }));
    }
    let predictor = match *planner {
        Planner::Basic => None,
        Planner::Pruned(p) => Some((p, Posterior::Binary)),
        Planner::Fuzzy(p, post) | Planner::Route(p, post) => Some((p, post)),
    };
    if let (Some(clean), Some((predictor, posterior))) = (clean, predictor) {
        let repaired =
            rejoin(&here, rest, goal_stance, clean, predictor, posterior, settings, seed, stop, &mut stats, &mut log);
        if let Some((motions, index)) = repaired {
            let reused = rest.len() - index - 1;
            let tidy = Shortening { here: &here, goal_stance, predictor: (predictor, posterior), settings, seed, stop };
            let motions = tidy.detour(motions, index, reused, &mut stats, &mut log);
            return Ok(done(motions, goal_stance, stats, log, reused, Repair::Rejoined { at_motion: at + index }));
        }
        let pred = (predictor, posterior);
        let bridged =
            bridge::bridge(planner, &here, rest, goal_stance, clean, pred, settings, seed, stop, &mut stats, &mut log);
        match bridged {
            Some(Bridged { motions, goal_stance: goal, rejoined: Some(index) }) => {
                let (reused, how) = (rest.len() - index - 1, Repair::Bridged { at_motion: at + index });
                return Ok(done(motions, goal, stats, log, reused, how));
            }
            Some(Bridged { motions, goal_stance: goal, rejoined: None }) => {
                return Ok(done(motions, goal, stats, log, 0, Repair::Replanned));
            }
            None => {}
        }
    }
    if let Some(reason) = stop.reason() {
        let mut result = PlanResult::not_found(reason);
        result.stats = stats;
        result.stats.time_s.close(t0);
        return Ok(Replanned { problem: here, result, reused: 0, how: Repair::NotFound });
    }
    // A long rest near the goal is planned by the relay alone: Route-MSP's direct attempt, one goal-directed
    // search, is what the paper's problems need, but on a dense wall it costs more than the relay.
    let relay_only = MspSettings { route: RouteSettings { direct_distance: 0.0, ..settings.route }, ..*settings };
    let settings = if rest.len() > FALLBACK_DIRECT_MOTIONS { &relay_only } else { settings };
    let mut result = planner.plan(&here, settings, splitmix64(seed ^ 0x5245_504C), stop).map_err(ReplanError::Plan)?;
    result.stats.accumulate(&stats);
    result.stats.time_s.close(t0);
    let how = if result.status == PlanStatus::Found { Repair::Replanned } else { Repair::NotFound };
    Ok(Replanned { problem: here, result, reused: 0, how })
}

/// The repair: a detour from `here`'s start to a grasp into one of the first 4-hold stances of
/// `rest[clean..]`, joined to the rest. The new motions, and the index in `rest` of the motion through the
/// stance rejoined.
#[allow(clippy::too_many_arguments)]
fn rejoin(
    here: &Problem,
    rest: &[Motion],
    goal_stance: Stance,
    clean: usize,
    predictor: &dyn TransitionPredictor,
    posterior: Posterior,
    settings: &MspSettings,
    seed: u64,
    stop: &Termination,
    stats: &mut MspStats,
    log: &mut Vec<MotionQuery>,
) -> Option<(Vec<Motion>, usize)> {
    let rs = settings.route;
    // A repair is a short detour, and its transitions are sampled with a tenth of the path budget, as a
    // shortening window's are: a transition that is empty costs a tenth as much, and the fallback has the
    // full budgets.
    let sub = MspSettings {
        max_expansions: rs.shorten_expansions.min(settings.max_expansions),
        path_budget: (settings.path_budget / 10).max(1),
        wall_clock_s: None,
        ..*settings
    };
    let fuzzy = FuzzyMsp { predictor, posterior };
    let oracles = PrmOracles;
    let statics = Statics::new(here.robot.clone(), here.terrain.clone());
    let mut points: Vec<usize> = grasp_points(rest, clean).take(REJOIN_CANDIDATES).collect();
    let stance_at = |p: usize| if p < rest.len() { rest[p].stance } else { goal_stance };
    // The detour's effort, its searches and its following together, stops at the cap: past it the fallback
    // plans the rest.
    let (cap, spent) = ((rs.repair_max_effort_s * 1e9) as u64, stats.effort);
    for attempt in 0..REJOIN_CANDIDATES {
        let left = cap.saturating_sub(stats.effort - spent);
        if points.is_empty() || left == 0 || stop.reason().is_some() {
            return None;
        }
        let targets = points.iter().map(|&p| (stance_at(p), (p == rest.len()).then_some(here.goal_hold))).collect();
        let goal = AnyStance { targets, motion_cost: MOTION * REPAIR_WEIGHT };
        let policy = Fuzzy::new(fuzzy.predictor, fuzzy.posterior, &sub, true, MOTION)
            .deferring()
            .cheap_redraws()
            .close_witnesses()
            .split_queries()
            .starting_witnesses(rs.starting_witnesses)
            .capped(Some(left));
        let seed = splitmix64(seed ^ (attempt as u64 + 1).wrapping_mul(0x9E37_79B9_7F4A_7C15));
        let Ok(mut r) = search(here, &goal, policy, &oracles, &sub, seed, stop) else { return None };
        stats.accumulate(&r.stats);
        log.append(&mut r.queries);
        if r.status != PlanStatus::Found {
            return None;
        }
        let reached = r.goal_stance?;
        let k = points.iter().position(|&p| stance_at(p) == reached)?;
        let p = points.remove(k);
        let mut motions = r.motions;
        if p == rest.len() {
            return Some((motions, p - 1));
        }
        let start = *motions.last()?.waypoints.last()?;
        let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x464F_4C4C);
        let path = Path {
            rest,
            stances: rest.iter().map(|m| m.stance).collect(),
            goal: goal_stance,
            rest_goal: goal_stance,
            join_from: clean,
        };
        let budget = settings.path_budget;
        let Some((mut tail, joined)) = follow(&statics, &path, p, start, budget, settings, &mut rng, stop, stats, log)
        else {
            continue;
        };
        motions.append(&mut tail);
        return Some((motions, joined));
    }
    None
}

/// A sequence of stances to follow: the old plan's (`rest`, and its goal stance), or the old plan's with a
/// hold put in place of one that is gone.
struct Path<'a> {
    /// The old plan's motions.
    rest: &'a [Motion],
    /// The stance of each motion to make (the old plan's where they agree).
    stances: Vec<Stance>,
    /// The goal stance.
    goal: Stance,
    /// The old plan's goal stance.
    rest_goal: Stance,
    /// The first index from which the old motions may be joined: no stance from there on touches the change.
    join_from: usize,
}

/// Follows the stances of `path` from its `p`-th on, from `q` (a configuration of that stance) until one of
/// the old motions can be joined (where the path's stance is the old plan's): a one-step motion through stance `k` from
/// where the following has come to the old motion `k`'s first waypoint, after which the old plan's motions
/// follow as they were. Where that join is impossible (contact limbs on other elbow branches than the old
/// plan's, which a one-step motion crosses only at a stretch), the following moves through stance `k` to a
/// new witness of the next transition, the limb that grasps there on the old plan's branch: each grasp brings
/// one more limb onto the old branches. The motions from `q` on, and the index in `rest` of the motion joined
/// (the last, when the following grasps the goal itself).
#[allow(clippy::too_many_arguments)]
fn follow(
    statics: &Statics,
    path: &Path<'_>,
    p: usize,
    mut q: Config,
    budget: u64,
    settings: &MspSettings,
    rng: &mut ChaCha8Rng,
    stop: &Termination,
    stats: &mut MspStats,
    log: &mut Vec<MotionQuery>,
) -> Option<(Vec<Motion>, usize)> {
    let (rest, goal_stance) = (path.rest, path.goal);
    let mut out = Vec::new();
    for k in p..rest.len().min(p.max(path.join_from) + FOLLOW_MOTIONS) {
        let stance = path.stances[k];
        let old = &rest[k].waypoints;
        let first = old.first()?;
        if k >= path.join_from
            && clamber_prm::StanceSpace::branch_switches(stance, &q, first).is_empty()
            && let Some(mut path) = join(statics, stance, &q, first, settings, rng.next_u64(), stop, stats, log)
        {
            path.extend_from_slice(&old[1..]);
            out.push(Motion { stance, waypoints: path });
            out.extend_from_slice(&rest[k + 1..]);
            return Some((out, k));
        }
        // The next transition, and the configuration the old plan had in it.
        let next = if k + 1 < rest.len() { path.stances[k + 1] } else { goal_stance };
        let old_end = old.last()?;
        let old_next = if k + 1 < rest.len() { rest[k + 1].stance } else { path.rest_goal };
        // A transition the old plan had, between stances the change leaves alone: its witness holds still.
        if stance == rest[k].stance
            && next == old_next
            && clamber_prm::StanceSpace::branch_switches(stance, &q, old_end).is_empty()
            && let Some(motion) = join(statics, stance, &q, old_end, settings, rng.next_u64(), stop, stats, log)
        {
            out.push(Motion { stance, waypoints: motion });
            q = *old_end;
            if k + 1 == rest.len() {
                return Some((out, k));
            }
            continue;
        }
        let (four, free) = match stance.free_limb() {
            Some(l) => (next, l),
            None => (stance, next.free_limb()?),
        };
        let mut near = q;
        if stance.free_limb().is_some() {
            // The grasping limb on the old plan's branch, the others on their own.
            near.set_limb(free, old_end.hip(free), old_end.elbow(free));
        }
        // First with every limb on the branches wanted (the grasping one on the old plan's), then with only
        // the limbs that keep their holds on theirs, as the search samples.
        let mut witness = clamber_prm::SampleOutcome::NotFound { reason: clamber_prm::Exhausted::Count, samples: 0 };
        let t0 = Instant::now();
        for limbs in [four.limbs(), four.limbs().without(free)] {
            let sampler = clamber_prm::StanceSampler::transition(statics, four, free).ok()?;
            let mut sampler = sampler.require_branches_of(&near, limbs);
            witness = sampler.sample_until(rng, &clamber_prm::Budget::count(budget / 2), stop);
            if matches!(witness, clamber_prm::SampleOutcome::Found { .. }) {
                break;
            }
        }
        stats.time_s.sampling += t0.elapsed().as_secs_f64();
        stats.transitions_sampled += 1;
        stats.count_draw(budget, matches!(witness, clamber_prm::SampleOutcome::Found { .. }));
        let clamber_prm::SampleOutcome::Found { config: witness, .. } = witness else {
            stats.sampling_failures += 1;
            return None;
        };
        stats.transitions_sampled_feasible += 1;
        let path = join(statics, stance, &q, &witness, settings, rng.next_u64(), stop, stats, log)?;
        out.push(Motion { stance, waypoints: path });
        q = witness;
        if k + 1 == rest.len() {
            // The following itself grasped the goal.
            return Some((out, k));
        }
    }
    None
}
