//! The chassis headings at which a stance's contact hips can all reach their holds: a necessary condition
//! the transition sampler tests before anything else of a try, and a proof that a transition is empty when no
//! heading meets it.
//!
//! At heading `theta` the hip of limb `i` sits at `c + R u(theta + psi_i)` (docs/model.md section 2), so the
//! chassis centre `c` must lie in the disc of radius `r_max` (the limb's longest reach within its elbow limits)
//! around `c_i(theta) = p_i - R u(theta + psi_i)`, `p_i` the limb's hold. Two such discs meet only if their
//! centres are at most `2 r_max` apart, and
//!
//! ```text
//! c_i - c_j = (p_i - p_j) - m u(theta + phi),   m = 2 R sin((psi_i - psi_j) / 2),   phi = (psi_i + psi_j) / 2 + pi/2
//! |c_i - c_j|^2 = |v|^2 + m^2 - 2 m |v| cos(theta + phi - alpha)          (v = p_i - p_j at angle alpha)
//! ```
//!
//! so each pair of contact limbs admits one arc of headings (or all, or none). [`HeadingSet`] is the
//! intersection of those arcs over every pair. A heading outside it fails the sampler's reach tests whatever
//! the chassis centre, so rejecting it first changes no try's outcome, only what the try costs: on the 12 m
//! scaling walls, 42% of the transition sampler's tries had failed the bounding box of the discs and 42% the
//! reach annulus (docs/performance.md, "Headings before centres"). An empty set means no configuration of
//! the stance has all its contact hands on their holds: for a transition, it is empty, proved.
//!
//! Each arc is widened by [`MARGIN`] so that rounding never rejects a heading the sampler's own test would
//! accept.

use clamber_model::{NUM_LIMBS, Robot, Vector2, wrap_angle};
use std::f64::consts::{FRAC_PI_2, PI};

/// Radians each pair's arc is widened by, against rounding at its ends.
pub const MARGIN: f64 = 1e-9;

/// The most disjoint intervals of `[-pi, pi]` the intersection can have: one, plus at most one more per pair of
/// contact limbs (each pair's arc cuts at most one gap out of the set).
const CAPACITY: usize = 1 + NUM_LIMBS * (NUM_LIMBS - 1) / 2;

/// A set of chassis headings: a union of disjoint closed intervals of `[-pi, pi]`, sorted.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeadingSet {
    intervals: [(f64, f64); CAPACITY],
    len: usize,
}

impl HeadingSet {
    /// Every heading.
    pub fn full() -> HeadingSet {
        let mut intervals = [(0.0, 0.0); CAPACITY];
        intervals[0] = (-PI, PI);
        HeadingSet { intervals, len: 1 }
    }

    /// No heading.
    pub fn empty() -> HeadingSet {
        HeadingSet { intervals: [(0.0, 0.0); CAPACITY], len: 0 }
    }

    /// The headings at which every pair of `contacts` (limb and hold position) can reach its two holds
    /// together: the intersection over the pairs of the arcs of the [module documentation](self). With fewer
    /// than two contacts, every heading. A hold position that is not finite leaves its pairs unconstrained
    /// (the sampler's own tests reject what such holds give).
    pub fn of_contacts(robot: &Robot, contacts: &[(usize, Vector2<f64>)]) -> HeadingSet {
        let (_, r_max) = crate::reach::reach_annulus(robot);
        let reach = 2.0 * r_max;
        let radius = robot.chassis_radius();
        let psi = robot.hip_angles();
        let mut set = HeadingSet::full();
        for (k, &(i, pi)) in contacts.iter().enumerate() {
            for &(j, pj) in &contacts[k + 1..] {
                let arc = pair_arc(pi - pj, radius, psi[i], psi[j], reach);
                match arc {
                    Arc::All => {}
                    Arc::None => return HeadingSet::empty(),
                    Arc::Around { centre, half_width } => set.intersect_arc(centre, half_width),
                }
                if set.is_empty() {
                    return set;
                }
            }
        }
        set
    }

    /// Whether no heading is in the set.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Whether `theta` (rad, in `[-pi, pi]`; [`wrap_angle`] others first) is in the set.
    #[inline]
    pub fn contains(&self, theta: f64) -> bool {
        self.intervals[..self.len].iter().any(|&(lo, hi)| lo <= theta && theta <= hi)
    }

    /// The set's total angle (rad), at most `2 pi`.
    pub fn measure(&self) -> f64 {
        self.intervals[..self.len].iter().map(|&(lo, hi)| hi - lo).sum()
    }

    /// The disjoint intervals of `[-pi, pi]` that make up the set, sorted.
    pub fn intervals(&self) -> &[(f64, f64)] {
        &self.intervals[..self.len]
    }

    /// Intersects the set with the arc of headings within `half_width` of `centre` (`half_width < pi`).
    fn intersect_arc(&mut self, centre: f64, half_width: f64) {
        let c = wrap_angle(centre);
        let (lo, hi) = (c - half_width, c + half_width);
        // The arc as at most two intervals of [-pi, pi].
        let pieces: [(f64, f64); 2] = if lo < -PI {
            [(-PI, hi), (lo + 2.0 * PI, PI)]
        } else if hi > PI {
            [(-PI, hi - 2.0 * PI), (lo, PI)]
        } else {
            [(lo, hi), (f64::INFINITY, f64::NEG_INFINITY)]
        };
        let mut out = [(0.0, 0.0); CAPACITY];
        let mut n = 0;
        // Both lists are sorted and disjoint, so their intersections come out sorted too.
        for &(a, b) in &self.intervals[..self.len] {
            for &(c, d) in &pieces {
                let (l, h) = (a.max(c), b.min(d));
                if l <= h {
                    debug_assert!(n < CAPACITY, "at most one interval more per arc");
                    if n < CAPACITY {
                        out[n] = (l, h);
                        n += 1;
                    }
                }
            }
        }
        out[..n].sort_by(|x, y| x.0.total_cmp(&y.0));
        self.intervals = out;
        self.len = n;
    }
}

/// One pair's admissible headings.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Arc {
    All,
    None,
    Around { centre: f64, half_width: f64 },
}

/// The headings at which the reach discs of two contact limbs meet: `v` the first hold minus the second,
/// `psi_a`, `psi_b` their hip angles, `reach` twice the longest reach.
fn pair_arc(v: Vector2<f64>, radius: f64, psi_a: f64, psi_b: f64, reach: f64) -> Arc {
    if !(v.x.is_finite() && v.y.is_finite()) {
        return Arc::All;
    }
    let mut m = 2.0 * radius * ((psi_a - psi_b) / 2.0).sin();
    let mut phi = (psi_a + psi_b) / 2.0 + FRAC_PI_2;
    if m < 0.0 {
        m = -m;
        phi += PI;
    }
    let nv = v.norm();
    // |c_a - c_b|^2 = nv^2 + m^2 - a cos(theta + phi - alpha) must be at most reach^2.
    let a = 2.0 * m * nv;
    let excess = nv * nv + m * m - reach * reach;
    // A small slack in the distance, as MARGIN is in the angle: rounding must not prove a pair apart.
    let slack = 1e-12 * (nv * nv + m * m + reach * reach);
    if a <= slack {
        return if excess <= slack { Arc::All } else { Arc::None };
    }
    let k = excess / a;
    if k <= -1.0 {
        return Arc::All;
    }
    if k > 1.0 + slack / a {
        return Arc::None;
    }
    let half_width = k.min(1.0).acos() + MARGIN;
    if half_width >= PI {
        return Arc::All;
    }
    Arc::Around { centre: v.y.atan2(v.x) - phi, half_width }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clamber_model::unit;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// Whether some chassis centre puts every contact hip within reach at `theta`, by brute force over a grid
    /// fine enough for the test's purpose: used only to find headings the set must contain.
    fn discs_meet(robot: &Robot, contacts: &[(usize, Vector2<f64>)], theta: f64, c: Vector2<f64>) -> bool {
        let (_, r_max) = crate::reach::reach_annulus(robot);
        contacts.iter().all(|&(l, p)| {
            let hip = c + robot.chassis_radius() * unit(theta + robot.hip_angles()[l]);
            (hip - p).norm() <= r_max
        })
    }

    #[test]
    fn every_heading_with_a_centre_in_reach_is_in_the_set() {
        let robot = Robot::lemur2b();
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let mut checked = 0;
        for _ in 0..20_000 {
            // A configuration-like draw: a chassis pose, hands placed near each hip.
            let theta = rng.random_range(-PI..PI);
            let c = Vector2::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0));
            let n = rng.random_range(2..=4);
            let contacts: Vec<(usize, Vector2<f64>)> = (0..n)
                .map(|l| {
                    let hip = c + robot.chassis_radius() * unit(theta + robot.hip_angles()[l]);
                    let r = rng.random_range(0.0..0.45);
                    (l, hip + r * unit(rng.random_range(-PI..PI)))
                })
                .collect();
            let set = HeadingSet::of_contacts(&robot, &contacts);
            if discs_meet(&robot, &contacts, theta, c) {
                checked += 1;
                assert!(set.contains(theta), "{contacts:?} at {theta}: {set:?}");
            }
        }
        assert!(checked > 5_000, "{checked}");
    }

    #[test]
    fn holds_out_of_reach_of_each_other_admit_no_heading() {
        let robot = Robot::lemur2b();
        // Hands 2 m apart: no pose of a 0.15 m chassis with 0.4 m limbs holds both.
        let far = [(0, Vector2::new(0.0, 0.0)), (2, Vector2::new(2.0, 0.0))];
        assert!(HeadingSet::of_contacts(&robot, &far).is_empty());
        // Holds at the hands of a neutral pose admit an arc around its heading, not the whole circle.
        let q = clamber_model::Config::new(0.1, 0.2, 0.7, [[0.0, 0.0]; NUM_LIMBS]);
        let contacts: Vec<_> = (0..NUM_LIMBS).map(|l| (l, robot.hand_position(&q, l))).collect();
        let set = HeadingSet::of_contacts(&robot, &contacts);
        assert!(set.contains(0.7));
        assert!(set.measure() < 2.0 * PI && set.measure() > 0.0, "{set:?}");
        assert!(!set.contains(wrap_angle(0.7 + PI)), "{set:?}");
        // One contact, or none: every heading.
        assert_eq!(HeadingSet::of_contacts(&robot, &contacts[..1]), HeadingSet::full());
        assert_eq!(HeadingSet::of_contacts(&robot, &[]), HeadingSet::full());
    }

    #[test]
    fn arcs_across_the_seam_split_and_intersect() {
        let mut s = HeadingSet::full();
        s.intersect_arc(PI - 0.1, 0.3);
        assert_eq!(s.intervals().len(), 2);
        assert!(s.contains(PI) && s.contains(-PI) && s.contains(-PI + 0.15) && s.contains(PI - 0.35));
        assert!(!s.contains(0.0) && !s.contains(-PI + 0.25));
        s.intersect_arc(-PI + 0.05, 0.1);
        assert!(s.contains(-PI + 0.1) && s.contains(PI - 0.04) && !s.contains(PI - 0.3));
        assert!((s.measure() - 0.2).abs() < 1e-12, "{s:?}");
        s.intersect_arc(0.0, 0.5);
        assert!(s.is_empty());
    }

    #[test]
    fn the_sampler_s_reach_test_never_passes_outside_the_set() {
        // The sampler's own test on its own draws: the set never rejects a try that reaches the IK.
        let robot = Robot::lemur2b();
        let (r_min, r_max) = crate::reach::reach_annulus(&robot);
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let mut passed = 0;
        for _ in 0..2_000 {
            let contacts: Vec<(usize, Vector2<f64>)> = (0..NUM_LIMBS)
                .map(|l| (l, Vector2::new(rng.random_range(-0.6..0.6), rng.random_range(-0.6..0.6))))
                .collect();
            let set = HeadingSet::of_contacts(&robot, &contacts);
            for _ in 0..200 {
                let theta = rng.random_range(-PI..PI);
                let centres: Vec<_> = contacts
                    .iter()
                    .map(|&(l, p)| p - robot.chassis_radius() * unit(theta + robot.hip_angles()[l]))
                    .collect();
                let c = centres[0] + r_max * rng.random_range(0.0..1.0f64).sqrt() * unit(rng.random_range(-PI..PI));
                let ok = centres.iter().all(|&ci| {
                    let d = (c - ci).norm();
                    (r_min..=r_max).contains(&d)
                });
                if ok {
                    passed += 1;
                    assert!(set.contains(theta), "{contacts:?} at {theta}");
                }
            }
        }
        assert!(passed > 100, "{passed}");
    }
}
