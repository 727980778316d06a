//! The planner policies: what makes Basic-, Pruned- and Fuzzy-MSP different, and nothing else.
//!
//! The engine (`engine.rs`) runs one search for all three. A policy decides how a transition the search meets
//! for the first time enters the graph and what its nodes cost, what a witness found on a candidate path does
//! to that cost, how hard to look for another witness after a failed one-step query, and the frontier's
//! heuristic term:
//!
//! | policy | a transition met is... | node cost | once a witness is found on a path |
//! |---|---|---|---|
//! | [`Basic`] | sampled now (`explore_budget`); enters only if a witness is found | 1 | (all its nodes have one) |
//! | [`Pruned`] | classified; enters only if predicted feasible | 1 | 0 |
//! | [`Fuzzy`] | classified; always enters | `-ln P(T)` | 0 |
//!
//! So Basic- and Pruned-MSP search breadth-first (Pruned in the transitions not yet sampled, as a sampled one
//! costs nothing more), and Fuzzy-MSP searches uniform-cost on `-sum ln P(T)` over the unsampled ones. A
//! transition already sampled when it is met enters with the policy's "sampled" cost (Pruned: 1, Fuzzy: 0); one
//! known empty never enters (the engine checks that before it asks the policy). Fuzzy-MSP also surcharges the
//! edges of one-step motions predicted hard to plan (`connect.rs`) before it plans them.

use crate::connect::HARD_MOTION;
use crate::engine::{Goal, mean_route_distance};
use crate::motion_bound::{GoalBound, motions_to};
use crate::planner::MspSettings;
use crate::predictor::{Posterior, TransitionPredictor};
use crate::queries::{HashMap, Queries, Sample};
use crate::transition::{NodeKey, TransitionKey};
use clamber_model::{Config, HoldId, LimbSet, Problem, Stance};

/// How one multi-step planner treats transitions; see the [module documentation](self).
pub(crate) trait Policy {
    /// The cost of a node of `t`, met for the first time in some role, or `None` to keep it out of the graph;
    /// with the predictor's probability when this asked for it (NaN otherwise). `known` is the probability
    /// from an earlier meeting (NaN if none), `near` the configuration a motion to the node would start from and
    /// the limbs that keep their holds in it, `witnessed` whether `t` already has a witness.
    fn admit(
        &self,
        q: &mut Queries<'_>,
        t: TransitionKey,
        near: Option<(Config, LimbSet)>,
        known: f64,
        witnessed: bool,
    ) -> (Option<f64>, f64);

    /// The cost of a node once a witness of its transition is found on a candidate path (`None`: unchanged).
    fn witnessed_cost(&self) -> Option<f64>;

    /// Sampler budget for another witness of a transition after a one-step query into it failed.
    fn redraw_budget(&self, settings: &MspSettings) -> u64;

    /// The surcharge on the edge of a one-step motion predicted to succeed with probability `p`, or `None` to
    /// plan it without one (Basic and Pruned: the paper's breadth-first order stays as it is).
    fn motion_surcharge(&self, _p: f64) -> Option<f64> {
        None
    }

    /// Whether a one-step motion predicted hard is first offered another witness of its head's transition,
    /// one it is predicted to reach (`engine.rs`, components); Basic and Pruned keep the paper's order.
    fn links_components(&self) -> bool {
        false
    }

    /// The frontier's heuristic term for a node (0: uniform-cost or breadth-first).
    fn heuristic(&self, _problem: &Problem, _key: NodeKey) -> f64 {
        0.0
    }
}

/// Basic-MSP: every transition met is sampled with the low `explore_budget`.
pub(crate) struct Basic<'s> {
    pub(crate) settings: &'s MspSettings,
}

impl Policy for Basic<'_> {
    fn admit(
        &self,
        q: &mut Queries<'_>,
        t: TransitionKey,
        near: Option<(Config, LimbSet)>,
        known: f64,
        _witnessed: bool,
    ) -> (Option<f64>, f64) {
        match q.sample(t, self.settings.explore_budget, near) {
            Sample::Feasible(_) => (Some(1.0), known),
            Sample::Infeasible => (None, known),
        }
    }

    fn witnessed_cost(&self) -> Option<f64> {
        None
    }

    fn redraw_budget(&self, settings: &MspSettings) -> u64 {
        settings.explore_budget
    }
}

/// Pruned-MSP: transitions enter only when predicted feasible.
pub(crate) struct Pruned<'a> {
    pub(crate) predictor: &'a dyn TransitionPredictor,
}

impl Policy for Pruned<'_> {
    fn admit(
        &self,
        q: &mut Queries<'_>,
        t: TransitionKey,
        _near: Option<(Config, LimbSet)>,
        known: f64,
        witnessed: bool,
    ) -> (Option<f64>, f64) {
        if witnessed {
            return (Some(1.0), known);
        }
        let p = q.classify(self.predictor, t, known);
        ((p >= self.predictor.threshold()).then_some(1.0), p)
    }

    fn witnessed_cost(&self) -> Option<f64> {
        Some(0.0)
    }

    fn redraw_budget(&self, settings: &MspSettings) -> u64 {
        settings.path_budget
    }
}

/// Fuzzy-MSP: every transition enters, at the cost `-ln P(T)` of its posterior probability.
pub(crate) struct Fuzzy<'a> {
    predictor: &'a dyn TransitionPredictor,
    posterior: Posterior,
    prior: f64,
    /// The goal-distance term: weight, the motion bound, cost of a predicted-feasible step.
    heuristic: Option<(f64, GoalBound, f64)>,
    /// Whether motions predicted hard are surcharged ([`MspSettings::predict_connectability`]).
    connectability: bool,
    /// What every node costs beyond `-ln P(T)`, one motion's price: 0 in Fuzzy-MSP, which minimises
    /// `-sum ln P` alone; Route-MSP's segments and the shortening windows (`shorten.rs`) price motions too.
    motion_cost: f64,
    /// The shortening windows' 4-hold stance: the heuristic is `motion_cost` times a lower bound on the motions
    /// left to it ([`motions_to`]).
    target: Option<Stance>,
    /// Whether motions predicted hard are first offered an easier component ([`MspSettings::predict_connectability`],
    /// also in Route-MSP's segments).
    components: bool,
    /// A Route-MSP segment's holds' route distances, when its ties are broken towards the route's progress
    /// ([`RouteSettings::segment_tie_break`](crate::RouteSettings::segment_tie_break)).
    progress: Option<&'a HashMap<HoldId, f64>>,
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

impl<'a> Fuzzy<'a> {
    pub(crate) fn new(
        predictor: &'a dyn TransitionPredictor,
        posterior: Posterior,
        problem: &Problem,
        settings: &MspSettings,
        surcharges: bool,
        motion_cost: f64,
        goal: &Goal<'a>,
    ) -> Fuzzy<'a> {
        // A shortening window's search is ordered by the motions to its stance; the goal-distance term orders
        // searches for the goal hold (Fuzzy-MSP, Route-MSP's direct attempt), not Route-MSP's segments.
        let (target, goal_hold) = match *goal {
            Goal::Stance { stance, .. } => (Some(stance), None),
            Goal::Hold(h) => (None, Some(h)),
            Goal::Progress { .. } => (None, None),
        };
        let heuristic = goal_hold
            .filter(|_| settings.heuristic_weight != 0.0)
            .and_then(|h| GoalBound::new(problem, h))
            .map(|bound| {
                let step = -posterior.probability(1.0, predictor, settings.prior).ln();
                (settings.heuristic_weight, bound, step)
            });
        Fuzzy {
            predictor,
            posterior,
            prior: settings.prior,
            heuristic,
            motion_cost,
            target,
            connectability: settings.predict_connectability && surcharges,
            components: settings.predict_connectability && surcharges,
            progress: match *goal {
                Goal::Progress { dist, .. } if settings.route.segment_tie_break => Some(dist),
                _ => None,
            },
        }
    }
}

impl Policy for Fuzzy<'_> {
    fn admit(
        &self,
        q: &mut Queries<'_>,
        t: TransitionKey,
        _near: Option<(Config, LimbSet)>,
        known: f64,
        witnessed: bool,
    ) -> (Option<f64>, f64) {
        let motion = self.motion_cost;
        if witnessed {
            return (Some(motion), known);
        }
        let p = q.classify(self.predictor, t, known);
        (Some(motion - self.posterior.probability(p, self.predictor, self.prior).ln()), p)
    }

    fn witnessed_cost(&self) -> Option<f64> {
        Some(self.motion_cost)
    }

    fn redraw_budget(&self, settings: &MspSettings) -> u64 {
        settings.path_budget
    }

    fn links_components(&self) -> bool {
        self.components
    }

    /// `-ln p`, in the units of the transitions' `-ln P(T)`, for a motion less likely than 1/2 to be planned.
    fn motion_surcharge(&self, p: f64) -> Option<f64> {
        (self.connectability && p < HARD_MOTION).then(|| -p.max(1e-9).ln())
    }

    /// `w * c * m`: `m` a lower bound on the motions left to grasping the goal ([`GoalBound`]), each entering
    /// an unsampled transition of cost `c` or more. A shortening window's: the motion cost times the motions
    /// left to its stance. A Route-MSP segment's: the progress tie-break ([`TIE_WEIGHT`]).
    fn heuristic(&self, problem: &Problem, key: NodeKey) -> f64 {
        if let Some(target) = self.target {
            return self.motion_cost * f64::from(motions_to(target, problem.start_stance, key));
        }
        if let Some(dist) = self.progress {
            let NodeKey::At(t, _) = key else { return 0.0 };
            // Infinite (a hold off the route) clamps to the far end.
            return self.motion_cost * TIE_WEIGHT * mean_route_distance(&t.stance, dist).min(TIE_DISTANCE);
        }
        let Some((w, bound, step)) = &self.heuristic else { return 0.0 };
        (1.0 + GOAL_TIE) * w * step * f64::from(bound.motions(problem, key))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::predictor::TransitionClassifier;
    use crate::transition::successors;

    /// Route-MSP's progress tie-break on the 3 m wall, over every node within four motions of the start: at
    /// most a tenth of a motion's price, ordered as the stances' mean route distances are, consistent (no edge
    /// lowers it by more than the motion price its head costs at least), and absent when turned off or outside
    /// a segment.
    #[test]
    fn the_progress_tie_break_orders_by_route_distance_and_stays_below_a_motion() {
        let fixture = |p: &str| format!("{}/../../fixtures/{p}", env!("CARGO_MANIFEST_DIR"));
        let p = Problem::load(fixture("problems/wall-3m.ron")).unwrap();
        let file = clamber_learn::ModelFile::load(std::path::Path::new(&fixture("models/nn.json"))).unwrap();
        let c = TransitionClassifier::from_file(&file, &p.robot, &p.terrain).unwrap();
        let far = clamber_model::Vector2::repeat(100.0);
        let dist = crate::route::route_distances(
            &p.terrain,
            p.goal_hold,
            p.robot.max_reach(),
            (-far, far),
            &clamber_prm::Termination::never(),
        )
        .unwrap();
        let progress = Goal::Progress { dist: &dist, target: 0.5, goal: p.goal_hold };
        let settings = MspSettings::default();
        let motion = 1.0;
        let on = Fuzzy::new(&c, Posterior::Binary, &p, &settings, false, motion, &progress);
        let off_settings =
            MspSettings { route: crate::RouteSettings { segment_tie_break: false, ..settings.route }, ..settings };
        let off = Fuzzy::new(&c, Posterior::Binary, &p, &off_settings, false, motion, &progress);
        let whole = Fuzzy::new(&c, Posterior::Binary, &p, &settings, false, motion, &Goal::Hold(p.goal_hold));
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
