//! Sampling feasible configurations at a stance, and witnesses of transitions (docs/model.md section 5).
//!
//! A sample draws the chassis orientation first, uniformly, and rejects it at once if it lies outside the
//! headings at which the contact hips can all reach their holds ([`HeadingSet`], computed once per sampler);
//! then it draws the chassis centre uniformly in the bounding box of the intersection of the contact limbs'
//! reach annuli (each hip must lie within reach of its hold), rejects it unless it lies in every annulus,
//! solves each contact limb's IK on both elbow branches (keeping those within joint limits), draws the free
//! limb's joints (if any) within limits, and checks every branch combination, cheapest test first, until one
//! is feasible. Every draw of an orientation counts as one sample, whether or not it survives the cheap
//! rejections: the heading test rejects only tries the reach tests would have, so a sample succeeds with the
//! same probability as without it, and a stance whose set is empty is answered "not found" without a draw.

use crate::budget::{Budget, Exhausted};
use crate::headings::HeadingSet;
pub use crate::reach::reach_annulus;
use clamber_model::{Branch, Config, LimbSet, NUM_LIMBS, Stance, Vector2, turn, unit, wrap_angle};
use clamber_statics::{FailureCounts, StanceChecker, Statics, StaticsError};
use rand::{Rng, RngExt};
use std::f64::consts::PI;

/// The result of a sampling query.
#[derive(Debug, Clone, PartialEq)]
pub enum SampleOutcome {
    /// A feasible configuration, after `samples` samples.
    Found {
        /// The configuration.
        config: Config,
        /// Samples used.
        samples: u64,
    },
    /// None found within the budget: says nothing about feasibility.
    NotFound {
        /// Samples used.
        samples: u64,
        /// What ran out.
        reason: Exhausted,
    },
}

impl SampleOutcome {
    /// The configuration, if found.
    pub fn config(&self) -> Option<&Config> {
        match self {
            SampleOutcome::Found { config, .. } => Some(config),
            SampleOutcome::NotFound { .. } => None,
        }
    }
    /// Samples used.
    pub fn samples(&self) -> u64 {
        match self {
            SampleOutcome::Found { samples, .. } | SampleOutcome::NotFound { samples, .. } => *samples,
        }
    }
}

/// Samples configurations feasible at one stance with one support set.
#[derive(Debug, Clone)]
pub struct StanceSampler<'a> {
    checker: StanceChecker<'a>,
    contacts: [usize; NUM_LIMBS],
    num_contacts: usize,
    free: Option<usize>,
    r_min: f64,
    r_max: f64,
    /// Outcome counts of every feasibility check made (for statistics).
    pub counts: FailureCounts,
    /// Elbow branches to try first, per limb (`None`: start from a random combination).
    preferred: Option<[Branch; NUM_LIMBS]>,
    /// Limbs held to their preferred branch (empty: preferences only order the combinations).
    strict: LimbSet,
    /// Limbs whose preferred branch is tried first; the others start from a random branch.
    prefer: LimbSet,
    /// The chassis heading most tries draw near ([`StanceSampler::prefer_heading`]).
    heading: Option<Heading>,
    /// The headings at which the contact hips can all reach their holds: a try outside them fails whatever
    /// its centre, and is told so before its trigonometry.
    headings: HeadingSet,
}

/// A preferred chassis heading: a share of the tries draw theirs uniformly within `half_width` of `centre`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Heading {
    centre: f64,
    half_width: f64,
    share: f64,
}

impl<'a> StanceSampler<'a> {
    /// A sampler for the checker's stance and support set. The stance must have 3 or 4 holds.
    pub fn new(checker: StanceChecker<'a>) -> StanceSampler<'a> {
        let stance = checker.stance();
        let (r_min, r_max) = reach_annulus(checker.robot());
        let mut contacts = [0; NUM_LIMBS];
        let mut n = 0;
        for l in stance.limbs().iter() {
            contacts[n] = l;
            n += 1;
        }
        let mut holds = [(0, Vector2::zeros()); NUM_LIMBS];
        for (h, &l) in holds.iter_mut().zip(&contacts[..n]) {
            *h = (l, checker.hold_position(l).expect("contact limbs have holds"));
        }
        let headings = HeadingSet::of_contacts(checker.robot(), &holds[..n]);
        StanceSampler {
            headings,
            free: stance.free_limb(),
            checker,
            contacts,
            num_contacts: n,
            r_min,
            r_max,
            counts: FailureCounts::default(),
            preferred: None,
            strict: LimbSet(0),
            prefer: LimbSet::ALL,
            heading: None,
        }
    }

    /// A sampler for the transition out of 4-hold `stance` that releases `free_limb`: configurations with all
    /// four hands on their holds, feasible with the other three holds as support.
    pub fn transition(statics: &'a Statics, stance: Stance, free_limb: usize) -> Result<Self, StaticsError> {
        Ok(StanceSampler::new(statics.checker(stance, stance.limbs().without(free_limb))?))
    }

    /// Tries the elbow branches of `q` first (for every contact limb), so that a witness is likely to lie on
    /// the same branches as the configuration a motion will start from; without it the first combination tried
    /// is random. Other combinations are still tried.
    pub fn prefer_branches_of(mut self, q: &Config) -> Self {
        self.preferred = Some(std::array::from_fn(|l| Branch::of(q.elbow(l))));
        self
    }

    /// Like [`StanceSampler::prefer_branches_of`], but the limbs in `limbs` must be on `q`'s branches:
    /// samples on other branches of those limbs are rejected. A one-step motion keeps its contact limbs on
    /// their branches unless one passes an exact stretch, so a witness on the branches of the configuration
    /// the motion starts from is far more likely to be reachable. [`StanceSampler::relax`] drops the
    /// requirement and keeps the preference.
    pub fn require_branches_of(self, q: &Config, limbs: LimbSet) -> Self {
        let mut s = self.prefer_branches_of(q);
        s.strict = limbs;
        s
    }

    /// Holds the limbs in `limbs` to `q`'s elbow branches and leaves the others' branches random, as
    /// [`StanceSampler::new`] does. The one-step PRM samples its milestones so: a path between two
    /// configurations keeps every limb on which they agree on its branch, and the limbs they disagree on must
    /// be sampled on both branches for a path to switch them.
    pub fn fix_branches_of(mut self, q: &Config, limbs: LimbSet) -> Self {
        self.preferred = Some(std::array::from_fn(|l| Branch::of(q.elbow(l))));
        self.strict = limbs;
        self.prefer = limbs;
        self
    }

    /// Draws the chassis heading of a share `share` of the tries uniformly within `half_width` (rad) of `theta`,
    /// and the others' uniformly over the circle, as without it. A witness whose heading is near that of the
    /// configuration a one-step motion will start from is more likely to be joined to it: on the 12 m scaling
    /// walls, motions on the same elbow branches through 3-hold stances were planned in 93% of the queries whose
    /// chassis turned under 0.1 rad and 44% of those that turned more than 0.8 rad (docs/performance.md, "Where
    /// the failed one-step queries go"). The samples found are no longer uniform in heading: for witnesses,
    /// not for the PRM's milestones. The feasible set is the same, and every try is still checked in full.
    /// A `share` outside `[0, 1]` is clamped; a `half_width` that is not positive and finite, or a `theta` that
    /// is not finite, leaves the heading uniform; a `half_width` beyond `pi` is `pi`.
    pub fn prefer_heading(mut self, theta: f64, half_width: f64, share: f64) -> Self {
        self.heading = (theta.is_finite() && half_width.is_finite() && half_width > 0.0 && share > 0.0)
            .then(|| Heading { centre: theta, half_width: half_width.min(PI), share: share.min(1.0) });
        self
    }

    /// Drops the branch requirement of [`StanceSampler::require_branches_of`] (the preference stays).
    pub fn relax(&mut self) {
        self.strict = LimbSet(0);
    }

    /// The chassis headings at which every pair of contact hips can reach its holds together (a necessary
    /// condition of every sample, [`HeadingSet`]). Empty: no configuration of the stance has its contact hands
    /// on their holds, and [`sample_until`](Self::sample_until) answers "not found" at once, its whole budget
    /// counted as spent.
    pub fn headings(&self) -> &HeadingSet {
        &self.headings
    }

    /// The checker used.
    pub fn checker(&self) -> &StanceChecker<'a> {
        &self.checker
    }

    /// Draws samples until one is feasible or the budget runs out.
    pub fn sample<R: Rng + ?Sized>(&mut self, rng: &mut R, budget: &Budget) -> SampleOutcome {
        self.sample_until(rng, budget, &crate::Termination::never())
    }

    /// [`sample`](Self::sample) that also stops when `stop` says so (checked every 64 samples), answering
    /// "not found" with its reason ([`Exhausted::WallClock`] or [`Exhausted::Cancelled`]).
    pub fn sample_until<R: Rng + ?Sized>(
        &mut self,
        rng: &mut R,
        budget: &Budget,
        stop: &crate::Termination,
    ) -> SampleOutcome {
        if self.headings.is_empty() {
            // Every try would fail the reach test: the whole budget is spent, and nothing was drawn.
            return SampleOutcome::NotFound { samples: budget.count, reason: Exhausted::Count };
        }
        let deadline = budget.deadline();
        let mut samples = 0;
        while samples < budget.count {
            if samples % 64 == 63 {
                if deadline.passed() {
                    return SampleOutcome::NotFound { samples, reason: Exhausted::WallClock };
                }
                if let Some(reason) = stop.reason() {
                    return SampleOutcome::NotFound { samples, reason };
                }
            }
            samples += 1;
            if let Some(config) = self.try_once(rng) {
                return SampleOutcome::Found { config, samples };
            }
        }
        SampleOutcome::NotFound { samples, reason: Exhausted::Count }
    }

    /// One sample of a configuration in which contact limb `limb` is exactly stretched (`b = 0`), the only
    /// place where it may switch elbow branch: the chassis orientation and the limb's hip angle are drawn,
    /// which fixes the chassis centre; the other contact limbs follow by IK. `None` if infeasible (or if the
    /// elbow limits exclude 0).
    pub fn try_stretched<R: Rng + ?Sized>(&mut self, rng: &mut R, limb: usize) -> Option<Config> {
        let robot = self.checker.robot();
        let [hlo, hhi] = robot.hip_limits();
        let [elo, ehi] = robot.elbow_limits();
        if !(elo..=ehi).contains(&0.0) {
            return None;
        }
        let p = self.checker.hold_position(limb)?;
        let theta = rng.random_range(-PI..PI);
        let a = rng.random_range(hlo..=hhi);
        let base = theta + robot.hip_angles()[limb];
        let c = p - robot.max_reach() * unit(base + a) - robot.chassis_radius() * unit(base);
        let mut q = Config::new(c.x, c.y, theta, [[0.0; 2]; NUM_LIMBS]);
        q.set_limb(limb, a, 0.0);
        if let Some(f) = self.free {
            q.set_limb(f, rng.random_range(hlo..=hhi), rng.random_range(elo..=ehi));
        }
        self.complete(rng, q, unit(theta), Some(limb))
    }

    /// The contact limbs of the stance.
    pub fn contact_limbs(&self) -> &[usize] {
        &self.contacts[..self.num_contacts]
    }

    /// One sample: `Some` if it produced a feasible configuration.
    pub fn try_once<R: Rng + ?Sized>(&mut self, rng: &mut R) -> Option<Config> {
        let robot = self.checker.robot();
        let theta = match self.heading {
            Some(h) if rng.random_bool(h.share) => wrap_angle(h.centre + rng.random_range(-h.half_width..h.half_width)),
            _ => rng.random_range(-PI..PI),
        };
        if !self.headings.contains(theta) {
            return None;
        }
        let ut = unit(theta);
        // Chassis centre: hip_i = c + R u(theta + psi_i) must lie within [r_min, r_max] of hold_i.
        let mut centers = [Vector2::zeros(); NUM_LIMBS];
        let (mut lo, mut hi) = (Vector2::repeat(f64::NEG_INFINITY), Vector2::repeat(f64::INFINITY));
        for (center, &l) in centers.iter_mut().zip(&self.contacts[..self.num_contacts]) {
            let p = self.checker.hold_position(l).expect("contact limbs have holds");
            // hip_i = c + R u(theta + psi_i), u(theta + psi_i) the hip's chassis-frame direction turned by theta:
            // one `sin_cos` for all contact limbs.
            let c = p - robot.chassis_radius() * turn(ut, robot.hip_direction(l));
            *center = c;
            lo = lo.sup(&(c - Vector2::repeat(self.r_max)));
            hi = hi.inf(&(c + Vector2::repeat(self.r_max)));
        }
        // `!(lo <= hi)` also rejects NaN; an unbounded box (no contacts) cannot be sampled uniformly.
        let finite = lo.x.is_finite() && lo.y.is_finite() && hi.x.is_finite() && hi.y.is_finite();
        if !(lo.x <= hi.x && lo.y <= hi.y && finite) {
            return None;
        }
        let c = Vector2::new(rng.random_range(lo.x..=hi.x), rng.random_range(lo.y..=hi.y));
        let (rmin2, rmax2) = (self.r_min * self.r_min, self.r_max * self.r_max);
        for center in &centers[..self.num_contacts] {
            let d2 = (c - center).norm_squared();
            if d2 < rmin2 || d2 > rmax2 {
                return None;
            }
        }
        let mut q = Config::new(c.x, c.y, theta, [[0.0; 2]; NUM_LIMBS]);
        if let Some(f) = self.free {
            let [hlo, hhi] = robot.hip_limits();
            let [elo, ehi] = robot.elbow_limits();
            q.set_limb(f, rng.random_range(hlo..=hhi), rng.random_range(elo..=ehi));
        }
        self.complete(rng, q, ut, None)
    }

    /// Completes `q` (chassis pose and free limb set) by IK for every contact limb except `fixed`, on both
    /// elbow branches within joint limits, and checks every branch combination, starting from a random one
    /// so that no branch is favoured. Returns the first feasible one. `ut` is `u(theta)` of `q`'s heading.
    fn complete<R: Rng + ?Sized>(
        &mut self,
        rng: &mut R,
        mut q: Config,
        ut: Vector2<f64>,
        fixed: Option<usize>,
    ) -> Option<Config> {
        let robot = self.checker.robot();
        let [hlo, hhi] = robot.hip_limits();
        let [elo, ehi] = robot.elbow_limits();
        let mut options = [[(0.0, 0.0); 2]; NUM_LIMBS];
        let mut n_opt = [0usize; NUM_LIMBS];
        let mut limbs = [0usize; NUM_LIMBS];
        let mut n = 0;
        for &l in &self.contacts[..self.num_contacts] {
            if Some(l) == fixed {
                continue;
            }
            let p = self.checker.hold_position(l).expect("contact limbs have holds");
            let required = self.preferred.filter(|_| self.strict.contains(l)).map(|pref| pref[l]);
            // Both branches' IK at once, unless one is required; none when the hip limits rule both out.
            let solutions = robot.limb_ik_in_hip_range_turned(q.x(), q.y(), ut, l, p, required);
            for (a, b) in solutions.into_iter().flatten() {
                if (hlo..=hhi).contains(&a) && (elo..=ehi).contains(&b) {
                    options[n][n_opt[n]] = (a, b);
                    n_opt[n] += 1;
                }
            }
            if n_opt[n] == 0 {
                return None;
            }
            limbs[n] = l;
            n += 1;
        }
        let total: usize = n_opt[..n].iter().product();
        let start = match self.preferred {
            // The combination whose branches match the preferred ones where available.
            Some(pref) => {
                // Keep the generator's stream identical to the random case; limbs without a preference take
                // their digit of the random start.
                let mut random = rng.random_range(0..total);
                let (mut code, mut radix) = (0, 1);
                for k in 0..n {
                    let digit = random % n_opt[k];
                    random /= n_opt[k];
                    let idx = if self.prefer.contains(limbs[k]) {
                        let want = pref[limbs[k]];
                        (0..n_opt[k]).find(|&o| Branch::of(options[k][o].1) == want).unwrap_or(0)
                    } else {
                        digit
                    };
                    code += idx * radix;
                    radix *= n_opt[k];
                }
                code
            }
            None => rng.random_range(0..total),
        };
        for idx in 0..total {
            let mut code = (start + idx) % total;
            for k in 0..n {
                let (a, b) = options[k][code % n_opt[k]];
                code /= n_opt[k];
                q.set_limb(limbs[k], a, b);
            }
            let outcome = self.checker.check(&q);
            self.counts.record(&outcome);
            if outcome.is_ok() {
                return Some(q);
            }
        }
        None
    }
}
