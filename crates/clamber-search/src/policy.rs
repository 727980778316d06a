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
use crate::planner::MspSettings;
use crate::predictor::{Posterior, TransitionPredictor};
use crate::queries::{Queries, Sample};
use crate::transition::{NodeKey, Role, TransitionKey, hand_distance_bound};
use clamber_model::{Config, HoldId, LimbSet, NUM_LIMBS, Problem};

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
    /// The goal-distance term: weight, goal position, largest hand spacing, cost of a predicted-feasible step.
    heuristic: Option<(f64, clamber_model::Vector2<f64>, f64, f64)>,
    /// Whether motions predicted hard are surcharged ([`MspSettings::predict_connectability`]).
    connectability: bool,
    /// Whether motions predicted hard are first offered an easier component ([`MspSettings::predict_connectability`],
    /// also in Route-MSP's segments).
    components: bool,
}

impl<'a> Fuzzy<'a> {
    pub(crate) fn new(
        predictor: &'a dyn TransitionPredictor,
        posterior: Posterior,
        problem: &Problem,
        settings: &MspSettings,
        surcharges: bool,
    ) -> Fuzzy<'a> {
        let goal = problem.terrain.hold(problem.goal_hold).map(|h| h.pos);
        let heuristic = goal.filter(|_| settings.heuristic_weight != 0.0).map(|goal| {
            let b = (0..NUM_LIMBS).map(|k| hand_distance_bound(&problem.robot, 0, k)).fold(0.0, f64::max);
            let step = -posterior.probability(1.0, predictor, settings.prior).ln();
            (settings.heuristic_weight, goal, b, step)
        });
        Fuzzy {
            predictor,
            posterior,
            prior: settings.prior,
            heuristic,
            connectability: settings.predict_connectability && surcharges,
            components: settings.predict_connectability && surcharges,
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
        if witnessed {
            return (Some(0.0), known);
        }
        let p = q.classify(self.predictor, t, known);
        (Some(-self.posterior.probability(p, self.predictor, self.prior).ln()), p)
    }

    fn witnessed_cost(&self) -> Option<f64> {
        Some(0.0)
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

    /// `w * c * ceil(D / B)`: at least `ceil(D / B)` more grasps (`D` the nearest current hold's distance to the
    /// goal, `B` the largest hand spacing), each entering at least one unsampled transition of cost `c` or more.
    fn heuristic(&self, problem: &Problem, key: NodeKey) -> f64 {
        let Some((w, goal, b, step)) = self.heuristic else { return 0.0 };
        let (stance, skip) = match key {
            NodeKey::Start => (problem.start_stance, None),
            NodeKey::At(t, Role::Release) => (t.stance, Some(t.free_limb)),
            NodeKey::At(t, Role::Grasp) => (t.stance, None),
        };
        let d = (0..NUM_LIMBS)
            .filter(|&i| Some(i) != skip)
            .filter_map(|i| stance.hold(i).and_then(|h: HoldId| problem.terrain.hold(h)))
            .map(|h| (h.pos - goal).norm())
            .fold(f64::INFINITY, f64::min);
        let grasps = (d / b).ceil().max(0.0);
        w * step * grasps
    }
}
