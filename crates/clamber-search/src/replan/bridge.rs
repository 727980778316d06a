//! The bridge, which a replanning tries when the detour of the [module documentation](super)'s step 2 found
//! nothing and the old plan's rest is long: instead of planning the whole rest of the climb again, the
//! planner plans only past the change, to grasping a hold the old plan grasps further on, and a detour from
//! there rejoins the old plan's rest, which follows. The bridge's plan ends grasping that hold, often with
//! another hand than the old plan's and the other hands elsewhere, and the detour then moves them to the old
//! plan's holds; so the new motions from a window before the bridge's end to the old plan's rest are
//! shortened window by window (`tidy.rs`). On the replanning suite's 12 m walls that took the 13 bridged plans
//! from 1,266 to 1,238 motions for 3% more effort (docs/performance.md, "Shortening a replanning's new
//! motions").
//!
//! On a tall wall a change near the robot leaves most of the old plan valid, and planning the whole rest
//! again costs as much as planning that much wall. On the replanning suite's 12 m walls (seeds 1-20) 13
//! replannings bridged instead, 12 of them with less effort (0.49-1.14 s of the effort model against
//! 0.85-1.84 s), their plans, before the shortening above, from 2 motions shorter to 26 longer than a fresh
//! plan of the rest (docs/performance.md, "A bridge past the change").

use super::tidy::Shortening;
use super::{REJOIN_CANDIDATES, grasp_points, rejoin};
use crate::connect::MotionQuery;
use crate::msp::MultiStepPlanner;
use crate::result::{Motion, MspStats, PlanStatus};
use crate::route::distance_from;
use crate::route::seeds::splitmix64;
use crate::settings::MspSettings;
use crate::{Planner, Posterior, TransitionPredictor};
use clamber_model::{HoldId, Problem, Stance};
use clamber_prm::Termination;

/// Grasp points of the old plan's rest a bridge leaves after the one it plans to: fewer, and the rest is
/// short enough to plan whole.
pub const BRIDGE_MIN_LEFT: usize = 6;

/// What a bridge made.
pub(super) struct Bridged {
    /// The new motions, from where the robot stands to the goal.
    pub(super) motions: Vec<Motion>,
    /// Their goal stance.
    pub(super) goal_stance: Stance,
    /// The index in the old plan's rest of the motion rejoined, whose rest follows; `None` when the bridge's
    /// detour found nothing and the rest of the climb was planned from where the bridge ends.
    pub(super) rejoined: Option<usize>,
}

/// The hold limb grasps at grasp point `p` of `rest` (the 3-hold motion `p - 1` ends grasping it).
fn grasped(rest: &[Motion], p: usize, goal_stance: Stance) -> Option<HoldId> {
    let free = rest[p - 1].stance.free_limb()?;
    let after = if p < rest.len() { rest[p].stance } else { goal_stance };
    after.hold(free)
}

/// Plans from `here`'s start to grasping the hold the old plan grasps at a grasp point of `rest` (a 3-hold
/// motion followed by a 4-hold one) past the ones the detour tried: the first after the
/// [`REJOIN_CANDIDATES`] at or after `clean` whose hold lies further than
/// [`RouteSettings::direct_distance`](crate::RouteSettings::direct_distance) from every hold the robot holds,
/// so that Route-MSP plans it as a relay (its direct attempt, a single goal-directed search, costs more per
/// motion on dense walls). `planner` plans it with the run's budgets; then a detour ([`rejoin`], with its
/// effort cap) from where that plan ends to the old plan's rest after the grasp point, or, where that finds
/// nothing and the goal is further than the direct distance from there, `planner` again for the rest of the
/// climb. `None`, and the caller plans the whole rest, when fewer than [`BRIDGE_MIN_LEFT`] grasp points would
/// be left after the bridge's, or nothing is found.
#[allow(clippy::too_many_arguments)]
pub(super) fn bridge(
    planner: &Planner<'_>,
    here: &Problem,
    rest: &[Motion],
    goal_stance: Stance,
    clean: usize,
    (predictor, posterior): (&dyn TransitionPredictor, Posterior),
    settings: &MspSettings,
    seed: u64,
    stop: &Termination,
    stats: &mut MspStats,
    log: &mut Vec<MotionQuery>,
) -> Option<Bridged> {
    let points: Vec<usize> = grasp_points(rest, clean).filter(|&p| p < rest.len()).collect();
    let terrain = &here.terrain;
    // Beyond the direct distance as Route-MSP measures it, from a stance's nearest hold.
    let far = settings.route.direct_distance;
    let beyond = |from: &Stance, h: HoldId| terrain.hold(h).is_none_or(|x| distance_from(terrain, from, x.pos) > far);
    let (k, p, hold) = points.iter().enumerate().skip(REJOIN_CANDIDATES).find_map(|(k, &p)| {
        let h = grasped(rest, p, goal_stance)?;
        (beyond(&here.start_stance, h) && !here.start_stance.uses(h)).then_some((k, p, h))
    })?;
    if points.len() < k + 1 + BRIDGE_MIN_LEFT || hold == here.goal_hold {
        return None;
    }
    // A plan by `planner`, its work counted in; `None` unless found.
    let plan = |problem: &Problem, seed: u64, stats: &mut MspStats, log: &mut Vec<MotionQuery>| {
        let mut r = planner.plan(problem, settings, seed, stop).ok()?;
        stats.accumulate(&r.stats);
        log.append(&mut r.queries);
        (r.status == PlanStatus::Found).then_some(r)
    };
    let to_hold = Problem { goal_hold: hold, ..here.clone() };
    let r = plan(&to_hold, splitmix64(seed ^ 0x4252_4944), stats, log)?;
    let (end, q) = (r.goal_stance?, *r.motions.last()?.waypoints.last()?);
    let mut motions = r.motions;
    let there = Problem { start_stance: end, start_config: Some(q), ..here.clone() };
    let after = &rest[p..];
    let seed = splitmix64(seed ^ 0x4252_4944_4745);
    if let Some((mut tail, index)) =
        rejoin(&there, after, goal_stance, 0, predictor, posterior, settings, seed, stop, stats, log)
    {
        let planned = motions.len();
        motions.append(&mut tail);
        // The bridge's plan was shortened for its own goal and the detour not at all, and where they meet the
        // detour moves the other hands to the old plan's holds: shorten from a window before the bridge's end
        // to where the old plan's motions resume, which stay as they are.
        let (from, reused) = (planned.saturating_sub(settings.route.shorten_window), rest.len() - (p + index) - 1);
        let tidy = Shortening { here, goal_stance, predictor: (predictor, posterior), settings, seed, stop };
        let motions = tidy.new_motions(motions, from, reused, stats, log);
        return Some(Bridged { motions, goal_stance, rejoined: Some(p + index) });
    }
    // No detour from there: the rest of the climb from where the bridge ends, if Route-MSP plans it as a relay
    // too; nearer the goal its direct attempt would plan it, and the whole rest from the robot is the cheaper
    // relay (on a 6 m wall of 25 holds per m^2, 1.4 s of effort against 0.7 s).
    terrain.hold(here.goal_hold)?;
    if !beyond(&end, here.goal_hold) || stop.reason().is_some() {
        return None;
    }
    let mut r = plan(&there, splitmix64(seed ^ 0x5245_5354), stats, log)?;
    motions.append(&mut r.motions);
    Some(Bridged { motions, goal_stance: r.goal_stance?, rejoined: None })
}
