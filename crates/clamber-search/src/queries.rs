//! The three expensive questions the search asks about the physics, each answered once, timed, counted and
//! bounded by the run's [`Termination`]:
//!
//! - *is this transition non-empty?* The sampler looks for a witness ([`Queries::sample`]); a witness found
//!   proves it, a budget spent without one proves nothing but is remembered as "infeasible" for this run;
//! - *what does the predictor say?* ([`Queries::classify`]);
//! - *can these two witnesses be joined?* A one-step PRM query through the stance they share
//!   ([`Queries::plan_motion`]), on a roadmap kept per stance and reused by later queries.
//!
//! A question cut short by the termination (deadline, cancel flag) records nothing and sets
//! [`Queries::stopped`], so that an interrupted "not found" is never taken for infeasibility.

use crate::connect::{ClassRecord, Connectability, HARD_MOTION, MotionEvidence, MotionQuery};
use crate::maps::HashMap;
use crate::oracles::{OneStepOracles, Witness};
use crate::predictor::{TransitionClassifier, TransitionPredictor};
use crate::result::MspStats;
use crate::settings::MspSettings;
use crate::start_witness::witness_at_start;
use crate::transition::TransitionKey;
use clamber_model::{Config, LimbSet, Problem, Stance};
use clamber_prm::{Budget, Exhausted, PrmSettings, PrmStatus, Roadmap, Termination};
use clamber_statics::Statics;
use rand_chacha::ChaCha8Rng;
use std::time::Instant;

/// The fewest milestone attempts a query through a stance that keeps failing gets
/// ([`Queries::plan_motion`]).
pub(crate) const SPLIT_MIN_MILESTONES: u64 = 5;

/// How many of a relay's searches that emptied their frontiers must have taken a transition as empty before its
/// later searches give it one stage of sampling instead of the whole budget ([`SharedVerdicts`]). Until then
/// each search samples it afresh: on the sweep's ladder of seed 1068 (docs/results.md) a transition two
/// searches had taken as empty had a witness found by the third, and the plan went through it.
pub(crate) const RECHECK_AFTER: u32 = 3;

/// What a relay's searches learned, for its later searches (`search::search_sharing`, `route/relay.rs`): per
/// transition, how many of the searches that emptied their frontiers took it as empty; and the per-class record
/// of the connectability estimate (`connect.rs`) as the last search left it, which the next one starts from.
#[derive(Debug, Default)]
pub(crate) struct SharedVerdicts {
    empty: HashMap<TransitionKey, u32>,
    classes: ClassRecord,
}

impl SharedVerdicts {
    /// The transitions at least [`RECHECK_AFTER`] searches took as empty.
    fn settled(&self) -> impl Iterator<Item = TransitionKey> + '_ {
        self.empty.iter().filter(|&(_, &n)| n >= RECHECK_AFTER).map(|(t, _)| *t)
    }

    /// Counts one more search that took each of `empty` as empty.
    fn record(&mut self, empty: impl Iterator<Item = TransitionKey>) {
        for t in empty {
            *self.empty.entry(t).or_insert(0) += 1;
        }
    }
}

/// What sampling a transition found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Sample {
    /// A witness: a configuration in the transition.
    Feasible(Config),
    /// None within the budget (for this run, the transition is taken as empty).
    Infeasible,
}

/// What one stage of a transition's sampling found ([`Queries::sample_stage`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Staged {
    /// A witness.
    Feasible(Config),
    /// None within this stage, with budget left: less likely now, not taken as empty.
    Doubtful,
    /// None within the whole budget (for this run, the transition is taken as empty).
    Infeasible,
}

/// The outcome of a one-step query.
#[derive(Debug)]
pub(crate) enum MotionOutcome {
    /// The waypoints of a motion from the first configuration to the second.
    Found(Vec<Config>),
    /// No motion within the PRM's budget.
    Failed,
    /// The run's termination fired during the query.
    Stopped(Exhausted),
}

/// The oracles of one run, with their caches and the run's random stream, counters and termination.
pub(crate) struct Queries<'a> {
    problem: &'a Problem,
    /// Who answers the one-step questions (`oracles.rs`).
    oracles: &'a dyn OneStepOracles,
    statics: Statics,
    settings: &'a MspSettings,
    /// The run's one random stream: sampler and PRM draw from it in the order the search asks.
    rng: ChaCha8Rng,
    samples: HashMap<TransitionKey, Sample>,
    /// Samples spent without a witness on transitions sampled in stages and not yet decided.
    spent: HashMap<TransitionKey, u64>,
    /// One-step roadmaps per stance, with the milestone attempts spent on them.
    roadmaps: HashMap<Stance, (Roadmap, u64)>,
    /// How likely a one-step query is to succeed, learned from this run's queries.
    connect: Connectability,
    /// Every one-step query, when the settings ask for the log.
    log: Vec<MotionQuery>,
    /// Milestone attempts spent on failed one-step queries, in full query budgets (`prm_milestones`): what
    /// [`MspSettings::max_prm_failures`] bounds.
    pub(crate) failed_budgets: f64,
    /// The run's deadline and cancel flag; seen by the search loop, the sampler and the PRM.
    stop: Termination,
    /// Set once `stop` has fired inside a sampler call.
    pub(crate) stopped: Option<Exhausted>,
    /// The run's counters and phase times.
    pub(crate) stats: MspStats,
    /// Whether witnesses drawn for a motion's end ask for a heading close to its start
    /// ([`OneStepOracles::witness_close`]; set from the policy).
    pub(crate) close_witnesses: bool,
    /// Whether a query through a stance that keeps failing gets a share of the re-query budget
    /// ([`Queries::plan_motion`]; set from the policy).
    pub(crate) split_queries: bool,
    /// Whether a witness drawn for a motion's end is first looked for where the motion starts
    /// (`start_witness.rs`; set from the policy).
    pub(crate) starting_witnesses: bool,
}

impl<'a> Queries<'a> {
    pub(crate) fn new(
        problem: &'a Problem,
        oracles: &'a dyn OneStepOracles,
        statics: Statics,
        settings: &'a MspSettings,
        rng: ChaCha8Rng,
        stop: Termination,
        stats: MspStats,
    ) -> Queries<'a> {
        Queries {
            problem,
            oracles,
            statics,
            settings,
            rng,
            samples: HashMap::default(),
            spent: HashMap::default(),
            roadmaps: HashMap::default(),
            connect: Connectability::new(),
            log: Vec::new(),
            failed_budgets: 0.0,
            stop,
            stopped: None,
            stats,
            close_witnesses: false,
            split_queries: false,
            starting_witnesses: false,
        }
    }

    /// The log of one-step queries (empty unless the settings ask for it), leaving it empty.
    pub(crate) fn take_log(&mut self) -> Vec<MotionQuery> {
        std::mem::take(&mut self.log)
    }

    /// Why the run must stop now (deadline or cancellation), if it must.
    pub(crate) fn stop_reason(&self) -> Option<Exhausted> {
        self.stopped.or_else(|| self.stop.reason())
    }

    /// What sampling `t` found, if it has been sampled.
    pub(crate) fn sampled(&self, t: &TransitionKey) -> Option<Sample> {
        self.samples.get(t).copied()
    }

    /// Leaves only `recheck` samples of `budget` to each transition `shared` has settled as empty and this run
    /// has not sampled: the next stage [`sample_stage`](Self::sample_stage) gives one of them is its last, and
    /// decides. The earlier verdicts came from witnesses drawn near other motions' starts (their elbow
    /// branches, their headings), so each is checked again from this search's, with a stage, not the budget.
    pub(crate) fn recheck_only(&mut self, shared: &SharedVerdicts, budget: u64, recheck: u64) {
        let spent = budget.saturating_sub(recheck.max(1));
        for t in shared.settled() {
            if !self.samples.contains_key(&t) {
                self.spent.insert(t, spent);
            }
        }
    }

    /// Starts the connectability estimate from the per-class record the relay's last search left in `shared`
    /// (none yet: the empty record, as a search's own starts).
    pub(crate) fn carry_on(&mut self, shared: &SharedVerdicts) {
        self.connect.carry_on(shared.classes);
    }

    /// Leaves the connectability estimate's per-class record in `shared`, for the relay's next search.
    pub(crate) fn hand_on(&self, shared: &mut SharedVerdicts) {
        shared.classes = self.connect.classes();
    }

    /// Records in `shared` every transition this run has taken as empty.
    pub(crate) fn collect_empty(&self, shared: &mut SharedVerdicts) {
        shared.record(self.samples.iter().filter(|(_, s)| matches!(s, Sample::Infeasible)).map(|(t, _)| *t));
    }

    /// The witness of `t`, if one has been found.
    pub(crate) fn witness(&self, t: &TransitionKey) -> Option<Config> {
        match self.samples.get(t) {
            Some(Sample::Feasible(q)) => Some(*q),
            _ => None,
        }
    }

    /// Samples transition `t` with `budget` (cached). With `near` (the configuration a motion to the witness
    /// would start from, and the limbs that keep their holds in that motion), the first half of the budget
    /// requires those limbs on `near`'s elbow branches and the second half only prefers them. Contact limbs
    /// switch branch only through an exact stretch, so a witness on other branches is often unreachable.
    pub(crate) fn sample(&mut self, t: TransitionKey, budget: u64, near: Option<(Config, LimbSet)>) -> Sample {
        if let Some(s) = self.samples.get(&t) {
            return *s;
        }
        let s = match self.draw(t, budget, near) {
            Some(Some(q)) => Sample::Feasible(q),
            Some(None) => Sample::Infeasible,
            // Stopped: nothing is recorded.
            None => return Sample::Infeasible,
        };
        self.samples.insert(t, s);
        s
    }

    /// Samples transition `t` in stages: at most `stage` more samples now, `budget` in all over its stages. A
    /// stage that finds no witness while budget is left is [`Staged::Doubtful`] and records nothing but the
    /// samples spent; the stage that spends the rest decides, as [`sample`](Self::sample) does with the whole
    /// budget at once. Each stage is one sampler run in the statistics.
    pub(crate) fn sample_stage(
        &mut self,
        t: TransitionKey,
        stage: u64,
        budget: u64,
        near: Option<(Config, LimbSet)>,
    ) -> Staged {
        let spent = self.spent.get(&t).copied().unwrap_or(0);
        let left = budget.saturating_sub(spent).max(1);
        if stage >= left || self.samples.contains_key(&t) {
            // The last stage (or the only one) decides, and is cached.
            self.spent.remove(&t);
            return match self.sample(t, left, near) {
                Sample::Feasible(q) => Staged::Feasible(q),
                Sample::Infeasible => Staged::Infeasible,
            };
        }
        match self.draw(t, stage, near) {
            Some(Some(q)) => {
                self.spent.remove(&t);
                self.samples.insert(t, Sample::Feasible(q));
                Staged::Feasible(q)
            }
            Some(None) => {
                self.spent.insert(t, spent + stage);
                Staged::Doubtful
            }
            None => Staged::Infeasible,
        }
    }

    /// One sampler run on `t` with `budget`, timed and counted: the witness found, if any, or `None` when the
    /// run has been stopped (then [`stopped`](Self::stopped) says why, and the run is not counted). A stopped run
    /// samples nothing more; its callers see `stopped` and end. With
    /// [`starting_witnesses`](Self::starting_witnesses) and `near`, a witness where the motion from `near`
    /// starts (`start_witness.rs`) is taken first, and the sampler does not run.
    fn draw(&mut self, t: TransitionKey, budget: u64, near: Option<(Config, LimbSet)>) -> Option<Option<Config>> {
        if self.stopped.is_some() {
            return None;
        }
        let t0 = Instant::now();
        if self.starting_witnesses
            && let Some((q, kept)) = near
        {
            let mut counts = clamber_statics::FailureCounts::default();
            let at_start = witness_at_start(&self.statics, t, &q, kept, &mut counts);
            self.stats.count_checks(counts.checked);
            if at_start.is_some() {
                self.stats.witnesses_at_start += 1;
                self.stats.time_s.sampling += t0.elapsed().as_secs_f64();
                return Some(at_start);
            }
            // Otherwise the checks' time goes in with the sampler run's, below, from the same `t0`.
        }
        let found = match near {
            Some(near) if self.close_witnesses => {
                self.oracles.witness_close(&self.statics, t, budget, near, &mut self.rng, &self.stop)
            }
            _ => self.oracles.witness(&self.statics, t, budget, near, &mut self.rng, &self.stop),
        };
        self.stats.time_s.sampling += t0.elapsed().as_secs_f64();
        let found = match found {
            Witness::Found(q) => Some(q),
            Witness::NotFound => None,
            Witness::Stopped(reason) => {
                self.stopped = Some(reason);
                return None;
            }
        };
        self.stats.transitions_sampled += 1;
        self.stats.count_draw(budget, found.is_some());
        match found {
            Some(_) => self.stats.transitions_sampled_feasible += 1,
            None => self.stats.sampling_failures += 1,
        }
        Some(found)
    }

    /// Looks for another witness of `t` (not cached: the transition's first witness stays) from which a
    /// one-step motion through a stance keeping limbs `kept` could start or end at `near`: the kept limbs on
    /// `near`'s elbow branches for the whole `budget`. `None` when there is none within the budget or the run
    /// has been stopped (then [`stopped`](Self::stopped) says so).
    pub(crate) fn sample_component(
        &mut self,
        t: TransitionKey,
        budget: u64,
        near: &Config,
        kept: LimbSet,
    ) -> Option<Config> {
        if self.stopped.is_some() {
            return None;
        }
        let t0 = Instant::now();
        let found = match self.oracles.component(&self.statics, t, budget, near, kept, &mut self.rng, &self.stop) {
            Witness::Found(q) => Some(q),
            Witness::NotFound => None,
            Witness::Stopped(reason) => {
                self.stopped = Some(reason);
                None
            }
        };
        self.stats.time_s.sampling += t0.elapsed().as_secs_f64();
        if self.stopped.is_none() {
            self.stats.transitions_sampled += 1;
            self.stats.count_draw(budget, found.is_some());
            match found {
                Some(_) => {
                    self.stats.transitions_sampled_feasible += 1;
                    self.stats.components += 1;
                }
                None => self.stats.sampling_failures += 1,
            }
        }
        found
    }

    /// The predictor's probability for `t`: `known` if it was classified before (the caller keeps the answers).
    pub(crate) fn classify(&mut self, c: &dyn TransitionPredictor, t: TransitionKey, known: Option<f64>) -> f64 {
        if let Some(p) = known {
            return p;
        }
        let t0 = Instant::now();
        // A user's predictor may answer outside [0, 1] or NaN: clamp, and treat NaN as "no information".
        let p = c.probability(&TransitionClassifier::transition(&self.problem.terrain, &t));
        let p = if p.is_nan() { 0.5 } else { p.clamp(0.0, 1.0) };
        self.stats.time_s.classifier += t0.elapsed().as_secs_f64();
        self.stats.transitions_classified += 1;
        if p >= c.threshold() {
            self.stats.transitions_predicted_feasible += 1;
        }
        p
    }

    /// The probability that a one-step query from `qa` to `qb` through `stance` succeeds (`connect.rs`).
    pub(crate) fn connectability(&self, stance: Stance, qa: &Config, qb: &Config) -> f64 {
        self.connect.probability(stance, &MotionEvidence::of(stance, qa, qb))
    }

    /// Plans a one-step motion from `qa` to `qb` through `stance`. One roadmap per stance is kept across
    /// queries: a query on a roadmap that has had its full budget only adds `prm_requery_milestones` attempts
    /// (its milestones already cover the stance), and so does a query predicted unlikely to succeed
    /// (`connect.rs`), unless the settings turn the prediction off. With the prediction on and a policy that
    /// asks for it (Route-MSP's searches), such a query through a stance where all of the run's `f >= 2`
    /// queries failed adds `prm_requery_milestones / f` (at least [`SPLIT_MIN_MILESTONES`]).
    pub(crate) fn plan_motion(&mut self, stance: Stance, qa: &Config, qb: &Config) -> MotionOutcome {
        let prm_settings = self.settings.prm();
        let requery = self.settings.prm_requery_milestones;
        let t0 = Instant::now();
        self.stats.prm_queries += 1;
        let (rm, attempts) = self.roadmaps.entry(stance).or_insert_with(|| (Roadmap::new(stance), 0));
        let evidence = MotionEvidence::of(stance, qa, qb);
        let predicted = self.connect.probability(stance, &evidence);
        let hard = self.settings.predict_connectability && predicted < HARD_MOTION;
        let budget = if *attempts >= prm_settings.budget.count || hard {
            // A stance whose every query failed (two or more) looks split; a query that succeeds there joins
            // the roadmap it already has at once, or nearly (docs/performance.md, "Queries through stances
            // that keep failing"), so it gets a share of the re-query budget.
            match self.connect.failures_only(stance) {
                f if self.split_queries && self.settings.predict_connectability && f >= 2 => {
                    Budget::count((requery / u64::from(f)).max(SPLIT_MIN_MILESTONES))
                }
                _ => Budget::count(requery),
            }
        } else {
            prm_settings.budget
        };
        let settings = &PrmSettings { budget, ..prm_settings };
        let r = self.oracles.motion(&self.statics, rm, qa, qb, settings, &mut self.rng, &self.stop);
        if let Ok(r) = &r {
            *attempts += r.stats.attempts;
            self.stats.count_query(&r.stats);
        }
        self.stats.time_s.planning += t0.elapsed().as_secs_f64();
        // A failure's share of a full query budget; a query that could not run (an endpoint infeasible at the
        // stance) counts as a full one.
        let spent = r.as_ref().map_or(1.0, |r| r.stats.attempts as f64 / self.settings.prm_milestones as f64);
        let attempts = r.as_ref().map_or(0, |r| r.stats.attempts);
        let outcome = match r {
            Ok(r) if r.status == PrmStatus::Found => MotionOutcome::Found(r.path),
            Ok(r) if matches!(r.status, PrmStatus::NotFound(Exhausted::Cancelled | Exhausted::WallClock)) => {
                match self.stop_reason() {
                    Some(reason) => MotionOutcome::Stopped(reason),
                    None => MotionOutcome::Failed,
                }
            }
            _ => MotionOutcome::Failed,
        };
        // An interrupted query says nothing about connectability: it is neither learned from nor logged.
        if !matches!(outcome, MotionOutcome::Stopped(_)) {
            let found = matches!(outcome, MotionOutcome::Found(_));
            self.connect.record(stance, &evidence, found);
            if self.settings.log_queries {
                let time_s = t0.elapsed().as_secs_f64();
                self.log.push(MotionQuery { stance, evidence, predicted, found, attempts, time_s });
            }
        }
        if matches!(outcome, MotionOutcome::Failed) {
            self.stats.prm_failures += 1;
            self.failed_budgets += spent;
        }
        outcome
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_transition_is_settled_once_enough_emptied_searches_took_it_as_empty() {
        let stance = Stance::new([Some(0), Some(1), Some(2), Some(3)]);
        let (a, b) = (TransitionKey { stance, free_limb: 0 }, TransitionKey { stance, free_limb: 1 });
        let mut shared = SharedVerdicts::default();
        for n in 1..=RECHECK_AFTER {
            assert_eq!(shared.settled().count(), 0, "settled after {} searches", n - 1);
            shared.record([a].into_iter());
        }
        shared.record([b].into_iter());
        assert_eq!(shared.settled().collect::<Vec<_>>(), vec![a]);
    }
}
