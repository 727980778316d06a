//! What ends a search, and how far each node is from it: the [`SearchGoal`] trait and its three goals.
//!
//! | goal | accepts | heuristic | cost bound |
//! |---|---|---|---|
//! | [`GoalHold`] | a Grasp node taking the hold | none, or a weighted lower bound on the motions left (`motion_bound.rs`) | none |
//! | [`RouteProgress`] | a Grasp into a stance far enough along the route, or the goal hold | a progress tie-break (at most a tenth of a motion) | none |
//! | [`StanceWindow`] | a Grasp into one 4-hold stance (and hold, when the window ends the plan) | the motions left to that stance, at the window's motion price | the window's cost; nodes whose every path reaches it are never made |
//! | [`AnyStance`] | a Grasp into any of several 4-hold stances | the motions left to the nearest, at a motion price | none |
//!
//! The multi-step planners search for a [`GoalHold`]; Route-MSP's relay (`route/relay.rs`) for a
//! [`RouteProgress`] per segment, and its shortening (`route/shorten.rs`) for a [`StanceWindow`] per window;
//! a replanning (`replan/mod.rs`) for an [`AnyStance`] of the plan it repairs.

use crate::maps::HashMap;
use crate::motion_bound::{GoalBound, motions_from, motions_to};
use crate::transition::{NodeKey, Role};
use clamber_model::{HoldId, NUM_LIMBS, Problem, Stance};

/// What a search is for.
pub(crate) trait SearchGoal: Sync {
    /// Whether reaching `key` ends the search (its path is then validated).
    fn accepts(&self, key: NodeKey) -> bool;

    /// The frontier's heuristic term for a node of `key` (0: uniform-cost or breadth-first).
    fn heuristic(&self, _problem: &Problem, _key: NodeKey) -> f64 {
        0.0
    }

    /// The cost a path must stay under: the search ends once the frontier's best `g + h` reaches it.
    fn cost_bound(&self) -> Option<f64> {
        None
    }

    /// Whether the start stance is already a goal (the empty plan).
    fn reached_at_start(&self, _start: Stance) -> bool {
        false
    }

    /// Whether every path through a node of `key` costs at least the [`cost_bound`](SearchGoal::cost_bound), by
    /// a lower bound that does not depend on the path: the search never makes such a node. It could never come
    /// off the frontier before the search ends, nor lie on a path the goal accepts, so leaving it out changes
    /// no result and saves its bookkeeping. Without a cost bound, never.
    fn excludes(&self, _problem: &Problem, _key: NodeKey) -> bool {
        false
    }
}

/// The goal-distance term's tie-break: the term is scaled by `1 + GOAL_TIE`, so that among frontier nodes of
/// equal `g + h` the one with the smaller `h`, nearer the goal, comes first (the usual A* tie-break; first-in,
/// first-out had the search widen across every path of the same cost). The search stays within a factor
/// `1 + GOAL_TIE` of optimal in its costs, and can only reorder paths whose costs differ by less than a
/// thousandth of the term. On paper-1..4 (seed 1, weight 1) it cut the expansions from 1,257 to 270, 649 to
/// 550, 45,869 to 23,230 and 1,269 to 318 (docs/results.md, "Ties in the searches for the goal").
const GOAL_TIE: f64 = 1e-3;

/// The progress tie-break of Route-MSP's segments: `motion_cost * TIE_WEIGHT` per metre of a stance's mean
/// route distance to the goal, so that among paths of equal cost the search takes first the one whose stances
/// lie further along the route, accepted stances included (the segment ends at the furthest of its cheapest).
const TIE_WEIGHT: f64 = 1e-3;

/// The route distance (m) up to which the tie-break counts; a stance with a hold off the route counts as this
/// far. So the term is at most a tenth of one motion's price, and within a segment, whose stances' distances
/// differ by a metre or two, a few thousandths: it never trades a motion for progress. It orders paths whose
/// costs differ by less than that, which under the Binary posterior means paths of equal cost.
const TIE_DISTANCE: f64 = 100.0;

/// Grasping the problem's goal hold.
pub(crate) struct GoalHold {
    hold: HoldId,
    /// The goal-distance term: weight, the motion bound, the cost of a predicted-feasible step.
    guide: Option<(f64, GoalBound, f64)>,
}

impl GoalHold {
    /// Grasping `hold`, searched without a heuristic (breadth-first, uniform-cost).
    pub(crate) fn plain(hold: HoldId) -> GoalHold {
        GoalHold { hold, guide: None }
    }

    /// Grasping `hold`, the frontier ordered by `g + w * c * m`: `m` a lower bound on the motions left from
    /// reach geometry, `c` (`step`) the cost of a predicted-feasible transition. Weight 0 is [`plain`](Self::plain).
    pub(crate) fn guided(problem: &Problem, hold: HoldId, weight: f64, step: f64) -> GoalHold {
        let guide = (weight != 0.0).then(|| GoalBound::new(problem, hold)).flatten().map(|b| (weight, b, step));
        GoalHold { hold, guide }
    }
}

impl SearchGoal for GoalHold {
    fn accepts(&self, key: NodeKey) -> bool {
        key.grasps(self.hold)
    }

    /// `(1 + GOAL_TIE) * w * c * m`; each motion left enters an unsampled transition of cost `c` or more.
    fn heuristic(&self, problem: &Problem, key: NodeKey) -> f64 {
        let Some((w, bound, step)) = &self.guide else { return 0.0 };
        (1.0 + GOAL_TIE) * w * step * f64::from(bound.motions(problem, key))
    }

    fn reached_at_start(&self, start: Stance) -> bool {
        start.uses(self.hold)
    }
}

/// A stance whose holds' mean route distance (`dist`, holds absent: infinitely far) is at most `target`, or
/// grasping the problem's goal hold `goal` on the way (a plan ends when a hand takes the goal).
pub(crate) struct RouteProgress<'a> {
    /// Each hold's distance to the goal along the route.
    pub(crate) dist: &'a HashMap<HoldId, f64>,
    /// The mean distance to reach.
    pub(crate) target: f64,
    /// The problem's goal hold.
    pub(crate) goal: HoldId,
    /// With the progress tie-break, one motion's price (`RouteSettings::segment_tie_break`).
    pub(crate) tie_break: Option<f64>,
    /// With the progress estimate, one motion's price and how far one grasp moves a hold along the route (m;
    /// `RouteSettings::segment_grasp_advance`).
    pub(crate) estimate: Option<(f64, f64)>,
}

/// How far past its target (m) a stance's mean route distance counts in the progress estimate: a stance with
/// a hold off the route (infinitely far) counts as this far, so that every estimate stays finite.
const ESTIMATE_DISTANCE: f64 = 10.0;

impl SearchGoal for RouteProgress<'_> {
    fn accepts(&self, key: NodeKey) -> bool {
        match key {
            NodeKey::At(t, Role::Grasp) => {
                key.grasps(self.goal) || mean_route_distance(&t.stance, self.dist) <= self.target
            }
            _ => false,
        }
    }

    /// The progress estimate plus the tie-break. The estimate prices the mean route distance left to the
    /// target as motions: each grasp moves one of four holds `advance` along the route, so the mean falls by
    /// `advance / 4` per grasp, two motions. It is an estimate, not a bound, calibrated on the scaling suite's
    /// walls (`RouteSettings::segment_grasp_advance`). The tie-break is `motion_cost * TIE_WEIGHT` per metre
    /// of the stance's mean route distance, clamped at [`TIE_DISTANCE`].
    fn heuristic(&self, _problem: &Problem, key: NodeKey) -> f64 {
        let NodeKey::At(t, _) = key else { return 0.0 };
        let mean = mean_route_distance(&t.stance, self.dist);
        // Infinite (a hold off the route) clamps to the far end.
        let tie = self.tie_break.map_or(0.0, |motion_cost| motion_cost * TIE_WEIGHT * mean.min(TIE_DISTANCE));
        let estimate = self.estimate.map_or(0.0, |(motion_cost, advance)| {
            let left = (mean - self.target).clamp(0.0, ESTIMATE_DISTANCE);
            motion_cost * 2.0 * 4.0 * left / advance
        });
        tie + estimate
    }
}

/// Grasping into exactly this 4-hold stance (a window of a plan being shortened) along a path cheaper than
/// `cost_below`.
pub(crate) struct StanceWindow {
    /// The stance to grasp into.
    pub(crate) stance: Stance,
    /// The hold the last grasp must take, if any (the plan's goal hold, when the window ends the plan: a plan
    /// ends where a hand takes the goal).
    pub(crate) grasping: Option<HoldId>,
    /// The cost a path must stay under.
    pub(crate) cost_below: f64,
    /// What each motion costs in the window's search: the heuristic's unit, and the least any of its nodes costs
    /// (the policy's motion price), on which [`SearchGoal::excludes`] relies.
    pub(crate) motion_cost: f64,
}

impl SearchGoal for StanceWindow {
    fn accepts(&self, key: NodeKey) -> bool {
        match key {
            NodeKey::At(t, Role::Grasp) => t.stance == self.stance && self.grasping.is_none_or(|h| key.grasps(h)),
            _ => false,
        }
    }

    /// The motion cost times a lower bound on the motions left to the window's stance ([`motions_to`]).
    fn heuristic(&self, problem: &Problem, key: NodeKey) -> f64 {
        self.motion_cost * f64::from(motions_to(self.stance, problem.start_stance, key))
    }

    fn cost_bound(&self) -> Option<f64> {
        Some(self.cost_below)
    }

    /// Each node costs at least one motion, so a path through `key` costs at least the motion price times the
    /// motions from the start to it ([`motions_from`]) and on to the window's stance ([`motions_to`]): in a
    /// window of 12 motions whose four limbs all move, nodes with two limbs on holds of neither end; in one of
    /// 10, nodes with any.
    fn excludes(&self, problem: &Problem, key: NodeKey) -> bool {
        let start = problem.start_stance;
        let least = motions_from(start, key) + motions_to(self.stance, start, key);
        self.motion_cost * f64::from(least) >= self.cost_below
    }
}

/// A grasp into any of several 4-hold stances (each with the hold its grasp must take, if any): a
/// replanning's detour back to the plan being executed (`replan/mod.rs`), to whichever of its next stances is
/// reached first.
pub(crate) struct AnyStance {
    /// The stances, and the hold a grasp into each must take (the goal hold, for the plan's goal stance).
    pub(crate) targets: Vec<(Stance, Option<HoldId>)>,
    /// What each motion costs in the search, times the weight of the heuristic (above 1: focused, no longer
    /// least-cost).
    pub(crate) motion_cost: f64,
}

impl SearchGoal for AnyStance {
    fn accepts(&self, key: NodeKey) -> bool {
        match key {
            NodeKey::At(t, Role::Grasp) => {
                self.targets.iter().any(|(s, h)| t.stance == *s && h.is_none_or(|h| key.grasps(h)))
            }
            _ => false,
        }
    }

    /// The motion cost times a lower bound on the motions left to the nearest target ([`motions_to`]).
    fn heuristic(&self, problem: &Problem, key: NodeKey) -> f64 {
        let left = self.targets.iter().map(|(s, _)| motions_to(*s, problem.start_stance, key)).min().unwrap_or(0);
        self.motion_cost * f64::from(left)
    }
}

/// The mean route distance of a stance's holds (infinite when one is off the route).
pub(crate) fn mean_route_distance(stance: &Stance, dist: &HashMap<HoldId, f64>) -> f64 {
    let mut sum = 0.0;
    let mut n = 0;
    for h in (0..NUM_LIMBS).filter_map(|i| stance.hold(i)) {
        match dist.get(&h) {
            Some(d) => sum += d,
            None => return f64::INFINITY,
        }
        n += 1;
    }
    if n == 0 { f64::INFINITY } else { sum / n as f64 }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::transition::successors;

    /// Route-MSP's progress tie-break on the 3 m wall, over every node within four motions of the start: at
    /// most a tenth of a motion's price, ordered as the stances' mean route distances are, consistent (no edge
    /// lowers it by more than the motion price its head costs at least), and absent when turned off or outside
    /// a segment.
    #[test]
    fn the_progress_tie_break_orders_by_route_distance_and_stays_below_a_motion() {
        let fixture = |p: &str| format!("{}/../../fixtures/{p}", env!("CARGO_MANIFEST_DIR"));
        let p = Problem::load(fixture("problems/wall-3m.ron")).unwrap();
        let far = clamber_model::Vector2::repeat(100.0);
        let dist = crate::route::holds::route_distances(
            &p.terrain,
            p.goal_hold,
            crate::route::holds::RouteSteps::of(&p.robot),
            (-far, far),
            &Default::default(),
            &clamber_prm::Termination::never(),
        )
        .unwrap();
        let motion = 1.0;
        let on = RouteProgress { dist: &dist, target: 0.5, goal: p.goal_hold, tie_break: Some(motion), estimate: None };
        let off = RouteProgress { tie_break: None, ..on };
        let whole = GoalHold::guided(&p, p.goal_hold, 0.0, 1.0);
        let (mut layer, mut seen, mut edges) =
            (vec![NodeKey::Start], std::collections::HashSet::from([NodeKey::Start]), 0);
        for _ in 0..4 {
            let mut next = Vec::new();
            for &u in &layer {
                let mut out = Vec::new();
                successors(&p, u, &mut out);
                for &v in &out {
                    let drop = on.heuristic(&p, u) - on.heuristic(&p, v);
                    assert!(drop <= motion, "{u:?} -> {v:?} lowers the term by {drop}");
                    edges += 1;
                    if seen.insert(v) {
                        next.push(v);
                    }
                }
            }
            layer = next;
        }
        assert!(seen.len() > 100 && edges > seen.len(), "{} nodes, {edges} edges", seen.len());
        let distance = |k: NodeKey| match k {
            NodeKey::At(t, _) => mean_route_distance(&t.stance, &dist),
            NodeKey::Start => f64::NAN,
        };
        let mut ranked = Vec::new();
        for &a in &seen {
            let h = on.heuristic(&p, a);
            assert!((0.0..=0.1 * motion).contains(&h), "{a:?}: {h}");
            assert_eq!(off.heuristic(&p, a), 0.0);
            assert_eq!(whole.heuristic(&p, a), 0.0, "not a segment: Fuzzy-MSP's weight 0");
            if distance(a).is_finite() {
                ranked.push((distance(a), h));
            }
        }
        assert!(ranked.len() > 100, "{} nodes on the route", ranked.len());
        ranked.sort_by(|x, y| x.0.total_cmp(&y.0));
        for w in ranked.windows(2) {
            if w[0].0 < w[1].0 {
                assert!(w[0].1 < w[1].1, "further along the route, a lower term: {w:?}");
            }
        }
    }
}
