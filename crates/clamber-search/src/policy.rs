//! The planner policies: what makes Basic-, Pruned- and Fuzzy-MSP different, and nothing else.
//!
//! The engine (`engine.rs`) runs one search for all three. A policy decides how a transition the search meets
//! for the first time enters the graph and what its nodes cost, what a witness found on a candidate path does
//! to that cost, and how hard to look for another witness after a failed one-step query (the frontier's
//! heuristic belongs to the goal, `goal.rs`):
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
use crate::predictor::{Posterior, TransitionPredictor};
use crate::queries::{Queries, Sample};
use crate::settings::MspSettings;
use crate::transition::TransitionKey;
use clamber_model::{Config, LimbSet};

/// How a transition met for the first time enters the graph.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Admission {
    /// The cost of its node, or `None` to keep it out of the graph.
    pub(crate) cost: Option<f64>,
    /// The predictor's probability, when the policy has one (asked now, or known from an earlier meeting).
    pub(crate) probability: Option<f64>,
}

/// How one multi-step planner treats transitions; see the [module documentation](self).
pub(crate) trait Policy {
    /// How `t`, met for the first time in some role, enters the graph. `known` is the probability from an
    /// earlier meeting, `near` the configuration a motion to the node would start from and the limbs that keep
    /// their holds in it, `witnessed` whether `t` already has a witness.
    fn admit(
        &self,
        q: &mut Queries<'_>,
        t: TransitionKey,
        near: Option<(Config, LimbSet)>,
        known: Option<f64>,
        witnessed: bool,
    ) -> Admission;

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
    /// one it is predicted to reach (`components.rs`); Basic and Pruned keep the paper's order.
    fn links_components(&self) -> bool {
        false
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
        known: Option<f64>,
        _witnessed: bool,
    ) -> Admission {
        let cost = match q.sample(t, self.settings.explore_budget, near) {
            Sample::Feasible(_) => Some(1.0),
            Sample::Infeasible => None,
        };
        Admission { cost, probability: known }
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
        known: Option<f64>,
        witnessed: bool,
    ) -> Admission {
        if witnessed {
            return Admission { cost: Some(1.0), probability: known };
        }
        let p = q.classify(self.predictor, t, known);
        Admission { cost: (p >= self.predictor.threshold()).then_some(1.0), probability: Some(p) }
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
    /// Whether motions predicted hard are surcharged ([`MspSettings::predict_connectability`]).
    connectability: bool,
    /// What every node costs beyond `-ln P(T)`, one motion's price: 0 in Fuzzy-MSP, which minimises
    /// `-sum ln P` alone; Route-MSP's segments and the shortening windows price motions too.
    motion_cost: f64,
    /// Whether motions predicted hard are first offered an easier component ([`MspSettings::predict_connectability`]).
    components: bool,
}

impl<'a> Fuzzy<'a> {
    /// Fuzzy-MSP's policy; `surcharges`: whether motions predicted hard are surcharged and first offered an
    /// easier component (with [`MspSettings::predict_connectability`]; Route-MSP's segments do neither).
    pub(crate) fn new(
        predictor: &'a dyn TransitionPredictor,
        posterior: Posterior,
        settings: &MspSettings,
        surcharges: bool,
        motion_cost: f64,
    ) -> Fuzzy<'a> {
        let on = settings.predict_connectability && surcharges;
        Fuzzy { predictor, posterior, prior: settings.prior, motion_cost, connectability: on, components: on }
    }

    /// The cost of a predicted-feasible transition, `-ln P(T)` at probability 1: the goal-distance term's unit.
    pub(crate) fn step_cost(predictor: &dyn TransitionPredictor, posterior: Posterior, prior: f64) -> f64 {
        -posterior.probability(1.0, predictor, prior).ln()
    }
}

impl Policy for Fuzzy<'_> {
    fn admit(
        &self,
        q: &mut Queries<'_>,
        t: TransitionKey,
        _near: Option<(Config, LimbSet)>,
        known: Option<f64>,
        witnessed: bool,
    ) -> Admission {
        let motion = self.motion_cost;
        if witnessed {
            return Admission { cost: Some(motion), probability: known };
        }
        let p = q.classify(self.predictor, t, known);
        Admission {
            cost: Some(motion - self.posterior.probability(p, self.predictor, self.prior).ln()),
            probability: Some(p),
        }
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
}
