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

/// The first stage of a Route-MSP segment's staged sampling, as a share of the path budget (1,500 of the
/// default 30,000 samples). A first stage that finds nothing costs all of its samples, and on the tall walls
/// those were most of the sampler's time: on the 12 m walls of seeds 1-4, 54% of it went to first-stage draws
/// of 3,000 samples (half a stage of 6,000) that found nothing, while 84% of the witnesses found within such a
/// draw took at most 500 samples. Paired against 0.2 on the scaling walls (docs/performance.md, "A smaller
/// first stage"), 0.05 took 0.848 and 0.839 of the time at 12 m (two rounds, 50 runs), 0.905 at 3 m and 0.809
/// at 24 m, with plans as long; 0.1 took 0.903 and 0.892 at 12 m, 0.025 0.843 with plans 2.3% longer.
pub(crate) const SEGMENT_FIRST_STAGE: f64 = 0.05;

/// The first stage of the staged sampling of Route-MSP's direct attempt and fallback, whole-problem searches.
/// A first stage without a witness raises the costs of the shortest-path subtree below it
/// (`StanceGraph::raise_costs`), and there that subtree can hold most of a large graph: on the 1.5 m scaling
/// wall of seed 4, whose direct attempt doubted hundreds of transitions near the start, a twentieth took
/// 14.7 s against 6.0 s, the repairs most of it. On the paper problems a twentieth was mixed (docs/performance.md,
/// "A smaller first stage"); the whole-problem searches keep a fifth.
pub(crate) const DIRECT_FIRST_STAGE: f64 = 0.2;

/// The factor by which a first stage without a witness lowers a transition's odds of being feasible: one minus
/// the share of feasible transitions a first stage finds, of those the whole budget finds. The sampler finds
/// 67.0% of its fixed set of feasible transitions at 1,000 samples, 77.0% at 3,000 and 89.9% at 30,000
/// (docs/performance.md, "Transition sampler: success rate against budget"), about 0.8 of them at 1,500.
/// Paired on the 12 m walls with the first stage at 0.05, 0.8 took 1.090 of the time of 0.9 (30 runs), which
/// stays: a transition doubted less after its short first stage is sampled again sooner, and most of those
/// are empty.
pub(crate) const STAGE_SUCCESS: f64 = 0.9;

/// How a transition met for the first time enters the graph.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Admission {
    /// The cost of its node, or `None` to keep it out of the graph.
    pub(crate) cost: Option<f64>,
    /// The predictor's probability, when the policy has one (asked now, or known from an earlier meeting).
    pub(crate) probability: Option<f64>,
    /// Whether `cost` is only a lower bound, the predictor not asked yet: it is asked when a node of the
    /// transition first comes off the frontier ([`Policy::settle`]).
    pub(crate) deferred: bool,
}

impl Admission {
    /// An admission at `cost` (or none), with the probability if known.
    pub(crate) fn at(cost: Option<f64>, probability: Option<f64>) -> Admission {
        Admission { cost, probability, deferred: false }
    }
}

/// A dive: once a search has made `after` expansions without reaching a candidate path, its goal-distance
/// term is weighted `weight` times more, and at its first failed one-step query it goes back to its own
/// weight for good. A search that reaches a candidate path first never dives.
///
/// At weight 1 the goal search is A* on a bound that never overestimates, so before its first candidate path
/// it expands every node whose `g + h` is below the cheapest path's cost; where the bound is loose (paper-3:
/// 10 motions at the start against 20 in the plan) that band is wide, 14,699 expansions with nn. A weighted
/// term reaches a candidate path in a fraction of them, but a search weighted from the start fails more
/// one-step queries on the problems that were quick anyway (paper-4 with nn at weight 1.5: 12.9 failed
/// queries per run against 4.2), its greedy paths taking harder motions. So the dive waits until the search
/// has shown it is long, and a failed query, the sign that the greedy path has met its hard part, hands the
/// rest of the search back to A*'s order; the graph keeps its exact distances throughout, and only the
/// frontier's order changes (docs/performance.md, "A dive after a long search").
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Dive {
    /// Expansions without a candidate path before the dive.
    pub(crate) after: u64,
    /// The factor on the goal-distance term while diving.
    pub(crate) weight: f64,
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

    /// The search's dive ([`Dive`]), if any.
    fn dive(&self) -> Option<Dive> {
        None
    }

    /// The surcharge on the edge of a one-step motion predicted to succeed with probability `p`, or `None` to
    /// plan it without one (Basic and Pruned: the paper's breadth-first order stays as it is).
    fn motion_surcharge(&self, _p: f64) -> Option<f64> {
        None
    }

    /// The samples of a transition's first stage on a candidate path, or `None` to spend the whole path budget
    /// at once, as the paper's planners do ([`Queries::sample_stage`]).
    fn first_stage(&self, _settings: &MspSettings) -> Option<u64> {
        None
    }

    /// The cost of a node whose transition's first stage found no witness, from its cost `cost` now.
    fn doubtful_cost(&self, cost: f64) -> f64 {
        cost
    }

    /// The predictor's probability of `t`, admitted deferred, and its nodes' cost by it. Only a policy that
    /// defers is asked.
    fn settle(&self, _q: &mut Queries<'_>, _t: TransitionKey) -> (f64, f64) {
        unreachable!("only a deferring policy admits transitions deferred")
    }

    /// Whether a one-step motion predicted hard is first offered another witness of its head's transition,
    /// one it is predicted to reach (`components.rs`); Basic and Pruned keep the paper's order.
    fn links_components(&self) -> bool {
        false
    }

    /// The effort ([`MspStats::effort`](crate::MspStats::effort), ns of the effort model) at which the search
    /// ends "not found within budget", if any: Route-MSP's direct attempt's cap
    /// ([`RouteSettings::direct_max_effort_s`](crate::RouteSettings::direct_max_effort_s)).
    fn max_effort(&self) -> Option<u64> {
        None
    }

    /// Whether a witness sampled for a motion's end is drawn with its chassis heading close to the motion's
    /// start ([`OneStepOracles::witness_close`](crate::oracles::OneStepOracles::witness_close)); the paper's
    /// planners draw headings uniformly.
    fn close_witnesses(&self) -> bool {
        false
    }

    /// Whether a one-step query through a stance whose every query failed gets a share of the re-query budget
    /// (`Queries::plan_motion`); the paper's planners give every query its budget.
    fn shrinks_split_queries(&self) -> bool {
        false
    }

    /// Whether a transition's witness is first looked for where the motion to it starts (`start_witness.rs`);
    /// the paper's planners sample every witness.
    fn starting_witnesses(&self) -> bool {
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
        Admission::at(cost, known)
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
            return Admission::at(Some(1.0), known);
        }
        let p = q.classify(self.predictor, t, known);
        Admission::at((p >= self.predictor.threshold()).then_some(1.0), Some(p))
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
    /// The share of the path budget of a transition's first stage on a candidate path, when sampled in stages
    /// ([`Fuzzy::staged`]).
    staged: Option<f64>,
    /// When the predictor is asked about a transition only as its node comes off the frontier
    /// ([`Fuzzy::deferring`]): the least cost a node can have until then, worked out once.
    deferred: Option<f64>,
    /// Whether a failed motion's other witness is drawn with the explore budget ([`Fuzzy::cheap_redraws`]).
    cheap_redraws: bool,
    /// Whether witnesses are drawn with headings close to the motion's start ([`Fuzzy::close_witnesses`]).
    close_witnesses: bool,
    /// Whether queries through stances that keep failing get a share of the budget ([`Fuzzy::split_queries`]).
    split_queries: bool,
    /// Whether witnesses are first looked for where their motions start ([`Fuzzy::starting_witnesses`]).
    starting_witnesses: bool,
    /// The effort at which the search ends ([`Fuzzy::capped`]).
    max_effort: Option<u64>,
    /// The dive ([`Fuzzy::diving`]).
    dive: Option<Dive>,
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
        Fuzzy {
            predictor,
            posterior,
            prior: settings.prior,
            motion_cost,
            connectability: on,
            components: on,
            staged: None,
            deferred: None,
            cheap_redraws: false,
            close_witnesses: false,
            split_queries: false,
            starting_witnesses: false,
            max_effort: None,
            dive: None,
        }
    }

    /// The policy asking the predictor about a transition only when one of its nodes first comes off the
    /// frontier, not when the transition is met: until then its nodes cost the least any probability could
    /// give ([`Fuzzy::least_cost`]), a lower bound, so the search expands the same nodes in the same order of
    /// cost (ties among transitions predicted infeasible aside), and most of the transitions met, never taken
    /// off the frontier, are never classified. Route-MSP's searches use it (docs/architecture.md, "Deferred
    /// classification"); Fuzzy-MSP stays the paper's, which classifies every transition it meets.
    pub(crate) fn deferring(self) -> Fuzzy<'a> {
        Fuzzy { deferred: Some(self.least_cost()), ..self }
    }

    /// The least cost a node can have before a witness: one motion plus `-ln` of the highest posterior any
    /// probability gives. Both posteriors are highest at one end: the binary one takes one value on each
    /// side of the threshold, the calibrated one rises with `p`.
    fn least_cost(&self) -> f64 {
        let best = [0.0, 1.0].map(|p| self.posterior.probability(p, self.predictor, self.prior));
        self.motion_cost - best[0].max(best[1]).ln()
    }

    /// The policy sampling each transition of a candidate path in two stages: a share `first` of the path
    /// budget first ([`SEGMENT_FIRST_STAGE`] in Route-MSP's segments, [`DIRECT_FIRST_STAGE`] in its direct
    /// attempt and fallback), the rest only if the search comes back to it. A transition whose first stage
    /// finds nothing is not removed but made less likely by Bayes' rule ([`STAGE_SUCCESS`]), so that the search
    /// weighs other paths first; it is removed only once the whole budget found nothing, as before. Route-MSP's
    /// searches use it (docs/architecture.md, "Staged sampling"); Fuzzy-MSP stays the paper's.
    pub(crate) fn staged(self, first: f64) -> Fuzzy<'a> {
        Fuzzy { staged: Some(first), ..self }
    }

    /// The policy drawing a failed motion's other witness (`Engine::link_component`, on the elbow branches of
    /// the motion's start) with [`MspSettings::explore_budget`] instead of the whole path budget, the budget it
    /// already gives the easier components it looks for before planning. Of 236 redraws at the path budget on
    /// a 12 m wall, 129 found nothing and spent the whole budget, 61 of the other 107 found their witness within
    /// 1,000 samples, and the one-step query after a found one failed 75 times in 107. Route-MSP's searches use
    /// it (docs/performance.md, "Cheaper redraws", has the measurements); Fuzzy-MSP keeps the path budget.
    pub(crate) fn cheap_redraws(self) -> Fuzzy<'a> {
        Fuzzy { cheap_redraws: true, ..self }
    }

    /// The policy asking for witnesses whose chassis heading is close to that of the configuration the motion
    /// to them starts from (most tries within 0.2 rad of it, `oracles.rs`): the motion turns less, and motions
    /// that turn are the ones that fail. Paired against uniform headings on the 12 m scaling walls, Route-MSP
    /// failed about a fifth fewer one-step queries, with plans about 1% shorter, in 0.937 and 0.900 of the time
    /// (two rounds of 50 runs). Route-MSP's segments and shortening windows and replanning's detours use it
    /// (docs/performance.md, "Witnesses that turn little"); the direct attempt and the fallback, where it was
    /// mixed on the paper problems, and Fuzzy-MSP draw headings uniformly, as the paper's sampler does.
    pub(crate) fn close_witnesses(self) -> Fuzzy<'a> {
        Fuzzy { close_witnesses: true, ..self }
    }

    /// The policy giving a one-step query through a stance where all of the run's `f >= 2` queries failed
    /// `1 / f` of the re-query budget (`Queries::plan_motion`; docs/performance.md, "Queries through stances
    /// that keep failing"). Route-MSP's searches use it, and come back to such a motion through its other
    /// witnesses; Basic-MSP, which drops a failed motion's edge for good, found no plan of paper-2 with it, and
    /// Fuzzy-MSP keeps the paper's budgets.
    pub(crate) fn split_queries(self) -> Fuzzy<'a> {
        Fuzzy { split_queries: true, ..self }
    }

    /// The policy taking a transition's witness where the motion to it starts, if `on`, when the robot is in
    /// the transition there already, or is but for the free limb's swing (`start_witness.rs`), before sampling
    /// one. On the paper problems most motions through 4-hold stances then hold still (970 of 1,147 over
    /// paper-1..4, three classifiers, seeds 1-10), and a motion that holds still cannot fail
    /// (docs/performance.md, "A witness where the motion starts"). Every Route-MSP search uses it
    /// ([`RouteSettings::starting_witnesses`](crate::RouteSettings::starting_witnesses)); Fuzzy-MSP samples
    /// every witness, as the paper does.
    pub(crate) fn starting_witnesses(self, on: bool) -> Fuzzy<'a> {
        Fuzzy { starting_witnesses: on, ..self }
    }

    /// The policy diving ([`Dive`]) when a search for the goal hold goes long without a candidate path, if
    /// `dive` is given: Route-MSP's direct attempt and fallback
    /// ([`RouteSettings::goal_dive_after`](crate::RouteSettings::goal_dive_after)).
    pub(crate) fn diving(self, dive: Option<Dive>) -> Fuzzy<'a> {
        Fuzzy { dive, ..self }
    }

    /// The policy ending the search "not found within budget" once its effort reaches `cap` (ns of the effort
    /// model), if one is given: Route-MSP's direct attempt
    /// ([`RouteSettings::direct_max_effort_s`](crate::RouteSettings::direct_max_effort_s)).
    pub(crate) fn capped(self, cap: Option<u64>) -> Fuzzy<'a> {
        Fuzzy { max_effort: cap, ..self }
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
            return Admission::at(Some(motion), known);
        }
        if let (Some(least), None) = (self.deferred, known) {
            return Admission { cost: Some(least), probability: None, deferred: true };
        }
        let p = q.classify(self.predictor, t, known);
        Admission::at(Some(motion - self.posterior.probability(p, self.predictor, self.prior).ln()), Some(p))
    }

    fn settle(&self, q: &mut Queries<'_>, t: TransitionKey) -> (f64, f64) {
        let p = q.classify(self.predictor, t, None);
        (p, self.motion_cost - self.posterior.probability(p, self.predictor, self.prior).ln())
    }

    fn witnessed_cost(&self) -> Option<f64> {
        Some(self.motion_cost)
    }

    fn redraw_budget(&self, settings: &MspSettings) -> u64 {
        if self.cheap_redraws { settings.explore_budget } else { settings.path_budget }
    }

    fn links_components(&self) -> bool {
        self.components
    }

    fn close_witnesses(&self) -> bool {
        self.close_witnesses
    }

    fn shrinks_split_queries(&self) -> bool {
        self.split_queries
    }

    fn starting_witnesses(&self) -> bool {
        self.starting_witnesses
    }

    fn dive(&self) -> Option<Dive> {
        self.dive
    }

    fn max_effort(&self) -> Option<u64> {
        self.max_effort
    }

    fn first_stage(&self, settings: &MspSettings) -> Option<u64> {
        self.staged.map(|share| (settings.path_budget as f64 * share).ceil() as u64)
    }

    /// `P` from the cost (`motion - ln P`), updated by a first stage without a witness:
    /// `P' = P (1 - s) / (P (1 - s) + 1 - P)` for the stage's success rate `s` on feasible transitions.
    fn doubtful_cost(&self, cost: f64) -> f64 {
        let p = (-(cost - self.motion_cost)).exp().clamp(1e-9, 1.0);
        let miss = 1.0 - STAGE_SUCCESS;
        let updated = p * miss / (p * miss + 1.0 - p);
        self.motion_cost - updated.max(1e-9).ln()
    }

    /// `-ln p`, in the units of the transitions' `-ln P(T)`, for a motion less likely than 1/2 to be planned.
    fn motion_surcharge(&self, p: f64) -> Option<f64> {
        (self.connectability && p < HARD_MOTION).then(|| -p.max(1e-9).ln())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clamber_learn::Transition;

    /// A predictor that says "feasible" with 90% accuracy on both classes.
    struct Fixed;

    impl TransitionPredictor for Fixed {
        fn name(&self) -> &str {
            "fixed"
        }
        fn probability(&self, _: &Transition) -> f64 {
            1.0
        }
        fn eps_plus(&self) -> f64 {
            0.9
        }
        fn eps_minus(&self) -> f64 {
            0.9
        }
    }

    #[test]
    fn a_first_stage_without_a_witness_makes_a_transition_less_likely_by_bayes_rule() {
        let settings = MspSettings::default();
        let plain = Fuzzy::new(&Fixed, Posterior::Binary, &settings, false, 1.0);
        assert_eq!(plain.first_stage(&settings), None, "Fuzzy-MSP spends the whole budget at once");
        let segment = Fuzzy::new(&Fixed, Posterior::Binary, &settings, false, 1.0).staged(SEGMENT_FIRST_STAGE);
        assert_eq!(segment.first_stage(&settings), Some(1_500), "a twentieth of the path budget");
        let staged = plain.staged(DIRECT_FIRST_STAGE);
        assert_eq!(staged.first_stage(&settings), Some(6_000), "a fifth of the path budget");
        for p in [0.95, 0.87, 0.5, 0.1] {
            let cost = 1.0 - f64::ln(p);
            let raised = staged.doubtful_cost(cost);
            let expected = p * 0.1 / (p * 0.1 + 1.0 - p);
            assert!((raised - (1.0 - expected.ln())).abs() < 1e-12, "p = {p}");
            assert!(raised > cost, "a doubt never makes a transition cheaper");
            // A second doubt lowers it again, and costs stay finite.
            assert!(staged.doubtful_cost(raised) > raised && staged.doubtful_cost(raised).is_finite());
        }
        // A node already at the motion's price (probability 1) stays finite too.
        assert!(staged.doubtful_cost(1.0).is_finite());
    }

    /// Fuzzy-MSP redraws a failed motion's witness with the whole path budget; the policy of Route-MSP's
    /// searches with the explore budget, whatever the other settings.
    #[test]
    fn cheap_redraws_use_the_explore_budget() {
        let settings = MspSettings { explore_budget: 700, path_budget: 9_000, ..MspSettings::default() };
        let plain = Fuzzy::new(&Fixed, Posterior::Binary, &settings, true, 0.0);
        assert_eq!(plain.redraw_budget(&settings), 9_000, "Fuzzy-MSP keeps the path budget");
        let route = Fuzzy::new(&Fixed, Posterior::Binary, &settings, false, 1.0)
            .staged(SEGMENT_FIRST_STAGE)
            .deferring()
            .cheap_redraws();
        assert_eq!(route.redraw_budget(&settings), 700);
        assert_eq!(route.first_stage(&settings), Some(450), "the other parts of the policy stay");
    }

    /// Deferring the predictor to the frontier changes what the search finds on none of the paper problems
    /// (their costs are a lower bound until then) and classifies fewer transitions: on paper-3, most of those
    /// met never come off the frontier.
    #[test]
    fn deferred_classification_finds_the_same_plans_with_fewer_classifications() {
        use crate::goal::GoalHold;
        use crate::oracles::PrmOracles;
        use crate::predictor::TransitionClassifier;
        use crate::search::search;
        use clamber_learn::ModelFile;
        use clamber_model::Problem;
        use clamber_prm::Termination;

        let fixture = |p: &str| format!("{}/../../fixtures/{p}", env!("CARGO_MANIFEST_DIR"));
        let file = ModelFile::load(std::path::Path::new(&fixture("models/nn.json"))).unwrap();
        let settings = MspSettings::default();
        for name in ["paper-1", "paper-3", "paper-4"] {
            let problem = Problem::load(fixture(&format!("problems/{name}.ron"))).unwrap();
            let nn = TransitionClassifier::from_file(&file, &problem.robot, &problem.terrain).unwrap();
            let step = Fuzzy::step_cost(&nn, Posterior::Binary, settings.prior);
            let goal = GoalHold::guided(&problem, problem.goal_hold, 1.0, step);
            let run = |deferred: bool| {
                let policy = Fuzzy::new(&nn, Posterior::Binary, &settings, true, 0.0);
                let policy = if deferred { policy.deferring() } else { policy };
                search(&problem, &goal, policy, &PrmOracles, &settings, 1, &Termination::never()).unwrap()
            };
            let (eager, deferred) = (run(false), run(true));
            assert_eq!(deferred.status, eager.status, "{name}");
            assert_eq!(deferred.motions, eager.motions, "{name}: the same plan");
            assert_eq!(deferred.stats.expansions, eager.stats.expansions, "{name}: the same nodes expanded");
            let (d, e) = (deferred.stats.transitions_classified, eager.stats.transitions_classified);
            assert!(d < e, "{name}: {d} classified deferred, {e} eager");
            if name == "paper-3" {
                assert!(10 * d < 7 * e, "paper-3: {d} classified deferred, {e} eager");
            }
        }
    }
}
