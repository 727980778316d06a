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
use crate::engine::Goal;
use crate::motion_bound::{GoalBound, motions_to};
use crate::planner::MspSettings;
use crate::predictor::{Posterior, TransitionPredictor};
use crate::queries::{Queries, Sample};
use crate::transition::{NodeKey, TransitionKey};
use clamber_model::{Config, LimbSet, Problem, Stance};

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
}

impl<'a> Fuzzy<'a> {
    pub(crate) fn new(
        predictor: &'a dyn TransitionPredictor,
        posterior: Posterior,
        problem: &Problem,
        settings: &MspSettings,
        surcharges: bool,
        motion_cost: f64,
        goal: &Goal<'_>,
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
    /// an unsampled transition of cost `c` or more.
    fn heuristic(&self, problem: &Problem, key: NodeKey) -> f64 {
        if let Some(target) = self.target {
            return self.motion_cost * f64::from(motions_to(target, problem.start_stance, key));
        }
        let Some((w, bound, step)) = &self.heuristic else { return 0.0 };
        w * step * f64::from(bound.motions(problem, key))
    }
}
