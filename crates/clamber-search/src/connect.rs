//! Connectability: how likely a one-step query between two witnesses is to succeed, told before any PRM time
//! is spent on it.
//!
//! The classifier says whether a transition is non-empty, not whether its witness can be joined to the
//! previous one by a one-step motion, and a failed query is the most expensive thing a Fuzzy-MSP run does: it
//! spends the PRM's whole budget (300 milestone attempts, 10-40 ms on the paper's problems) to learn nothing.
//! Most failures can be read off the two configurations. A contact limb keeps its elbow branch along a motion
//! except through an exact stretch, so a motion whose ends put a contact limb on different branches must pass
//! a stretch point of that limb, a thin set that the PRM rarely finds a way through. Long motions fail more
//! often too: the chassis must cross more of a stance's feasible space, which is not always connected. On
//! Fuzzy-MSP's one-step queries over paper-1..4 (seeds 1-6, `nn` and `nn-large`), logged by `clamber plan
//! --log-queries` (docs/results.md has the commands), before the transitions' components (`engine.rs`) made
//! branch-switching queries rarer (docs/results.md has today's log):
//!
//! | class | ends | queries | succeeded | prior |
//! |---|---|---|---|---|
//! | 0 | same branches, chassis moves under 0.4 m | 1104 | 94% | 98% |
//! | 1 | same branches, 0.4 m or more | 32 | 56% | 38% |
//! | 2 | a limb switches branch, under 0.2 m | 104 | 34% | 50% |
//! | 3 | a limb switches branch, 0.2 m or more | 113 | 11% | 11% |
//!
//! The priors are the rates of the same runs' queries under an earlier build of this prediction (classes by
//! branch switches alone, PRM edges checked as they were made), counted with temporary instrumentation. Any
//! such log is biased by the prediction in use: it decides which hard motions are tried at all. Setting the
//! priors to the logged rates made Fuzzy-MSP with `nn-large` on paper-3 fail 30.9 one-step queries per run
//! instead of 20.3 (docs/results.md), so they stay.
//!
//! The run's estimate turns this into a probability: a Beta estimate per class whose prior is those rates
//! and which is updated by every query the search makes, so that a robot or wall where switches are easy (or
//! where even short motions fail) is learned while planning. Route-MSP's relay carries the per-class record
//! from each segment's search to the next (`search::search_sharing`): started afresh, every segment's first
//! branch-switching motion had the prior again, and on the 3 m walls of seeds 1-5 the 26 such queries of class 2
//! that got the full budget (the prior, 0.5, is not below 1/2) failed 25 times, 0.142 s of the runs' 0.829 s of
//! one-step queries (docs/performance.md, "A relay's segments learn together"). Failures also cluster by
//! stance: a stance whose feasible space is split (by torque limits, collisions or joint limits) fails query
//! after query whatever the evidence, so the class's estimate is discounted by the search's record at the
//! motion's stance (times `(s + 1) / (s + f + 1)` for its `s` successes and `f` failures; this record is the
//! search's own). Fuzzy-MSP adds `-ln P` of a motion predicted below 1/2 to its edge's cost, in the same
//! units as its transitions' `-ln P(T)`: the search then prefers paths whose motions keep their branches, and
//! comes back to a hard motion only when nothing cheaper is left (Route-MSP's segments skip this part). Such a
//! query then gets the PRM's short re-query budget instead of its full one: of the queries of classes 2 and 3
//! that succeeded in the log, 45 of 47 did so within 50 milestone attempts (and all 39 in the same log under
//! today's build, docs/results.md). Through a stance whose `f >= 2` queries all failed it gets `1 / f` of that
//! budget (`queries.rs`; docs/performance.md, "Queries through stances that keep failing"). The prediction orders
//! the search and sizes the budget; it never removes an edge.
//!
//! The evidence also records the chassis rotation between the two ends, for the query log. It tells failures
//! apart: on the 12 m walls of seeds 1-4, class 0 motions through 3-hold stances succeeded in 93% of the
//! queries under 0.1 rad and 44% beyond 0.8 rad (docs/performance.md, "Where the failed one-step queries go",
//! and `tools/queries.py`). A class of its own for class 0's turning motions (0.5 rad or more) did not make the
//! runs faster, on those walls or on the paper problems, so [`MotionEvidence::class`] does not read it; Route-MSP
//! acts on it before the query instead, drawing witnesses whose heading is close to the motion's start
//! (`Fuzzy::close_witnesses`, docs/performance.md, "Witnesses that turn little").

use crate::maps::HashMap;
use clamber_model::{Config, Stance, wrap_angle};
use clamber_prm::StanceSpace;
use serde::{Deserialize, Serialize};

/// What the two ends of a one-step motion tell before it is planned.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MotionEvidence {
    /// Contact limbs on different elbow branches at the two ends (stretched at neither).
    pub branch_switches: u32,
    /// Chassis displacement between the two ends (m).
    pub chassis_distance_m: f64,
    /// Chassis rotation between the two ends (rad, in `[0, pi]`). Recorded for the query log, not used by
    /// [`class`](Self::class) (the module documentation says why); 0 in logs written before it was recorded.
    #[serde(default)]
    pub chassis_rotation_rad: f64,
}

impl MotionEvidence {
    /// The evidence of a motion through `stance` from `a` to `b`.
    pub fn of(stance: Stance, a: &Config, b: &Config) -> MotionEvidence {
        MotionEvidence {
            branch_switches: StanceSpace::branch_switches(stance, a, b).len() as u32,
            chassis_distance_m: ((a.x() - b.x()).powi(2) + (a.y() - b.y()).powi(2)).sqrt(),
            chassis_rotation_rad: wrap_angle(b.theta() - a.theta()).abs(),
        }
    }

    /// The evidence class of the [module documentation](self)'s table: 0 no switch and under 0.4 m, 1 no
    /// switch and 0.4 m or more, 2 a switch and under 0.2 m, 3 a switch and 0.2 m or more.
    pub fn class(&self) -> usize {
        match (self.branch_switches, self.chassis_distance_m) {
            (0, d) if d < 0.4 => 0,
            (0, _) => 1,
            (_, d) if d < 0.2 => 2,
            _ => 3,
        }
    }
}

/// One one-step query of a run, as [`MspSettings::log_queries`](crate::MspSettings::log_queries) records
/// it: what predicted it and how it went, for checking the prediction or fitting one's own.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MotionQuery {
    /// The stance the motion went through.
    pub stance: Stance,
    /// What the ends told.
    pub evidence: MotionEvidence,
    /// The probability the run's estimate gave it before it ran.
    pub predicted: f64,
    /// Whether a motion was found.
    pub found: bool,
    /// Milestone attempts it made.
    pub attempts: u64,
    /// Its time (s).
    pub time_s: f64,
}

/// Motions predicted less likely than this to be planned are surcharged (Fuzzy-MSP) and get the short
/// re-query budget.
pub(crate) const HARD_MOTION: f64 = 0.5;

/// The prior probability that a one-step query with evidence `e` succeeds, before any query of a run.
pub(crate) fn prior_probability(e: &MotionEvidence) -> f64 {
    let (ok, n) = PRIOR[e.class()];
    ok / n
}

/// Evidence classes ([`MotionEvidence::class`]).
const CLASSES: usize = 4;

/// Prior successes and queries per class: the module documentation's priors (1016 of 1033, 20 of 52, 22 of
/// 44 and 12 of 105 queries succeeded), each worth ten queries of evidence.
const PRIOR: [(f64, f64); CLASSES] = [(9.8, 10.0), (3.8, 10.0), (5.0, 10.0), (1.1, 10.0)];

/// Successes and queries seen per evidence class: what a search's estimate has learned, which a relay's next
/// segment search starts from ([`Connectability::carry_on`]).
pub(crate) type ClassRecord = [(f64, f64); CLASSES];

/// The run's estimate of one-step connectability; see the [module documentation](self).
#[derive(Debug, Clone)]
pub(crate) struct Connectability {
    /// Successes and queries seen in this run, per class.
    seen: ClassRecord,
    /// Successes and failures seen in this run, per stance the motions went through.
    stances: HashMap<Stance, (u32, u32)>,
}

impl Connectability {
    pub(crate) fn new() -> Connectability {
        Connectability { seen: [(0.0, 0.0); CLASSES], stances: HashMap::default() }
    }

    /// The per-class record so far.
    pub(crate) fn classes(&self) -> ClassRecord {
        self.seen
    }

    /// Starts from an earlier search's per-class record (a relay's previous segments): the robot and the wall,
    /// not the segment, make branch switches and long moves easy or hard. The per-stance record starts empty.
    pub(crate) fn carry_on(&mut self, seen: ClassRecord) {
        self.seen = seen;
    }

    /// The probability that a one-step query through `stance` with evidence `e` succeeds: its class's
    /// estimate, times `(s + 1) / (s + f + 1)` for the `s` successes and `f` failures of the run's queries
    /// through the same stance. A stance whose feasible space is split (by torque limits, collisions or
    /// joint limits) fails query after query whatever the evidence; each failure there halves, then thirds,
    /// the odds of the next, and the search turns to other stances.
    pub(crate) fn probability(&self, stance: Stance, e: &MotionEvidence) -> f64 {
        let c = e.class();
        let (ok, n) = self.seen[c];
        let (prior_ok, prior_n) = PRIOR[c];
        let (s, f) = self.stances.get(&stance).copied().unwrap_or((0, 0));
        (ok + prior_ok) / (n + prior_n) * f64::from(s + 1) / f64::from(s + f + 1)
    }

    /// The failures of the run's queries through `stance` when none of them succeeded (0 otherwise).
    pub(crate) fn failures_only(&self, stance: Stance) -> u32 {
        match self.stances.get(&stance) {
            Some(&(0, f)) => f,
            _ => 0,
        }
    }

    /// Records the outcome of a query through `stance` with evidence `e`.
    pub(crate) fn record(&mut self, stance: Stance, e: &MotionEvidence, found: bool) {
        let r = self.stances.entry(stance).or_default();
        if found {
            r.0 += 1;
        } else {
            r.1 += 1;
        }
        let s = &mut self.seen[e.class()];
        s.1 += 1.0;
        if found {
            s.0 += 1.0;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn evidence(branch_switches: u32, chassis_distance_m: f64) -> MotionEvidence {
        MotionEvidence { branch_switches, chassis_distance_m, chassis_rotation_rad: 0.0 }
    }

    #[test]
    fn the_estimate_starts_at_the_prior_and_follows_the_run() {
        let mut c = Connectability::new();
        // Queries through `here`; the class estimates are read at a stance without queries of its own.
        let (here, elsewhere) =
            (Stance::new([Some(0), Some(1), Some(2), Some(3)]), Stance::new([Some(4), Some(5), Some(6), Some(7)]));
        let (short, long, switch, far_switch) =
            (evidence(0, 0.1), evidence(0, 0.5), evidence(1, 0.1), evidence(2, 0.3));
        assert_eq!([short, long, switch, far_switch].map(|e| e.class()), [0, 1, 2, 3]);
        assert!((c.probability(elsewhere, &short) - 0.98).abs() < 1e-12);
        assert!(c.probability(elsewhere, &far_switch) < 0.2 && c.probability(elsewhere, &long) < 0.5);
        // A wall where far branch switches are easy: after 40 successes in 40 tries, they look likely.
        for _ in 0..40 {
            c.record(here, &far_switch, true);
        }
        assert!(c.probability(elsewhere, &far_switch) > 0.8, "{}", c.probability(elsewhere, &far_switch));
        for _ in 0..40 {
            c.record(here, &short, false);
        }
        assert!(c.probability(elsewhere, &short) < 0.3, "{}", c.probability(elsewhere, &short));
        // Other classes keep their own estimates.
        assert!((c.probability(elsewhere, &switch) - 0.5).abs() < 1e-12);
    }

    #[test]
    fn failures_through_a_stance_lower_the_odds_of_its_next_motions() {
        let mut c = Connectability::new();
        let (split, other) =
            (Stance::new([Some(0), Some(1), Some(2), None]), Stance::new([Some(0), Some(1), Some(3), None]));
        let short = evidence(0, 0.1);
        let base = c.probability(split, &short);
        c.record(split, &short, false);
        // The class estimate moves a little for every stance; the stance's own factor halves.
        let class = c.probability(other, &short);
        assert!(class < base && class > 0.85, "{class}");
        assert!((c.probability(split, &short) - class / 2.0).abs() < 1e-12);
        assert!(c.probability(split, &short) < HARD_MOTION, "one failure there makes a short motion hard");
        c.record(split, &short, false);
        assert!((c.probability(split, &short) - c.probability(other, &short) / 3.0).abs() < 1e-12);
        // A success there counts for it again.
        c.record(split, &short, true);
        assert!((c.probability(split, &short) - c.probability(other, &short) / 2.0).abs() < 1e-12);
    }

    #[test]
    fn evidence_counts_contact_limbs_on_other_branches_and_the_chassis_displacement() {
        let a = Config::new(0.0, 0.0, 0.0, [[0.3, -0.6], [-0.3, 0.6], [0.3, -0.6], [-0.3, 0.6]]);
        let mut b = a;
        b.set_limb(0, 0.3, 0.6);
        b.set_limb(1, -0.3, 0.0);
        b.set_limb(3, -0.3, -0.6);
        let three = Stance::new([Some(0), Some(1), Some(2), None]);
        // Limb 0 switches; limb 1 is stretched at b; limb 3 is free.
        assert_eq!(MotionEvidence::of(three, &a, &b).branch_switches, 1);
        let four = Stance::new([Some(0), Some(1), Some(2), Some(3)]);
        assert_eq!(MotionEvidence::of(four, &a, &b).branch_switches, 2);
        assert_eq!(MotionEvidence::of(four, &a, &a), evidence(0, 0.0));
        let far = Config::new(0.3, -0.4, 0.0, [[0.3, -0.6], [-0.3, 0.6], [0.3, -0.6], [-0.3, 0.6]]);
        assert!((MotionEvidence::of(four, &a, &far).chassis_distance_m - 0.5).abs() < 1e-12);
    }

    #[test]
    fn evidence_records_the_chassis_rotation_the_short_way_round() {
        let limbs = [[0.3, -0.6], [-0.3, 0.6], [0.3, -0.6], [-0.3, 0.6]];
        let four = Stance::new([Some(0), Some(1), Some(2), Some(3)]);
        let at = |theta: f64| Config::new(0.0, 0.0, theta, limbs);
        let rotation = |a: f64, b: f64| MotionEvidence::of(four, &at(a), &at(b)).chassis_rotation_rad;
        assert!((rotation(0.2, -0.3) - 0.5).abs() < 1e-12);
        // Across the cut at +-pi: 0.2 rad, not 2 pi - 0.2.
        assert!((rotation(3.04, -3.04) - (2.0 * std::f64::consts::PI - 6.08)).abs() < 1e-12);
        assert_eq!(rotation(1.0, 1.0), 0.0);
        // The rotation does not change the class.
        let turned = MotionEvidence::of(four, &at(0.0), &at(1.5));
        assert_eq!(turned.class(), 0);
        // A log line written before the field existed still reads.
        let old: MotionEvidence = serde_json::from_str(r#"{"branch_switches":1,"chassis_distance_m":0.27}"#).unwrap();
        assert_eq!(old, MotionEvidence { branch_switches: 1, chassis_distance_m: 0.27, chassis_rotation_rad: 0.0 });
    }
}
