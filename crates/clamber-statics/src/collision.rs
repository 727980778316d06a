//! Self-collision (docs/model.md section 4, condition 3).
//!
//! Links are capsules of radius `r` around their segments; the chassis is a disc of radius `R`. Two capsules
//! overlap when their segments are closer than `2r`; a distal link overlaps the chassis when its segment is
//! closer than `R + r` to the chassis centre. Touching (distance exactly equal) is not an overlap.
//!
//! The distance is computed in closed form on world-frame segments rather than through parry2d's generic
//! GJK: `cargo bench -p clamber-benches --bench statics -- collision` measures both (see
//! `docs/performance.md`), and a test checks that they agree.

use clamber_model::{NUM_LIMBS, Pose, Robot, Vector2};

/// A pair of robot parts that overlap.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Collision {
    /// Link `link_a` (0 = hip-elbow, 1 = elbow-hand) of limb `limb_a` overlaps link `link_b` of limb `limb_b`.
    Links {
        /// First limb.
        limb_a: usize,
        /// Its link (0 or 1).
        link_a: usize,
        /// Second limb (`> limb_a`).
        limb_b: usize,
        /// Its link (0 or 1).
        link_b: usize,
    },
    /// The distal link of `limb` overlaps the chassis disc.
    Chassis {
        /// The limb.
        limb: usize,
    },
}

impl std::fmt::Display for Collision {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Collision::Links { limb_a, link_a, limb_b, link_b } => {
                write!(f, "link {link_a} of limb {limb_a} overlaps link {link_b} of limb {limb_b}")
            }
            Collision::Chassis { limb } => {
                write!(f, "the distal link of limb {limb} overlaps the chassis")
            }
        }
    }
}

/// Squared distance from point `p` to segment `[a, b]`.
#[inline]
pub fn point_segment_distance_sq(p: Vector2<f64>, a: Vector2<f64>, b: Vector2<f64>) -> f64 {
    let ab = b - a;
    let len2 = ab.norm_squared();
    let t = if len2 > 0.0 { ((p - a).dot(&ab) / len2).clamp(0.0, 1.0) } else { 0.0 };
    (a + ab * t - p).norm_squared()
}

/// Squared distance between segments `[p1, q1]` and `[p2, q2]` (closed form; handles degenerate segments).
#[inline]
pub fn segment_distance_sq(p1: Vector2<f64>, q1: Vector2<f64>, p2: Vector2<f64>, q2: Vector2<f64>) -> f64 {
    let d1 = q1 - p1;
    let d2 = q2 - p2;
    let r = p1 - p2;
    let a = d1.norm_squared();
    let e = d2.norm_squared();
    let f = d2.dot(&r);
    const EPS: f64 = 1e-18;
    let (s, t);
    if a <= EPS && e <= EPS {
        return r.norm_squared();
    }
    if a <= EPS {
        s = 0.0;
        t = (f / e).clamp(0.0, 1.0);
    } else {
        let c = d1.dot(&r);
        if e <= EPS {
            t = 0.0;
            s = (-c / a).clamp(0.0, 1.0);
        } else {
            let b = d1.dot(&d2);
            let denom = a * e - b * b;
            let mut s0 = if denom > EPS * a * e { ((b * f - c * e) / denom).clamp(0.0, 1.0) } else { 0.0 };
            let mut t0 = (b * s0 + f) / e;
            if t0 < 0.0 {
                t0 = 0.0;
                s0 = (-c / a).clamp(0.0, 1.0);
            } else if t0 > 1.0 {
                t0 = 1.0;
                s0 = ((b - c) / a).clamp(0.0, 1.0);
            }
            s = s0;
            t = t0;
        }
    }
    ((p1 + d1 * s) - (p2 + d2 * t)).norm_squared()
}

/// Slack (m) added to `2r` before two links' bounding boxes are taken as too far apart to overlap.
const BOX_MARGIN: f64 = 1e-9;

/// The first overlap found, or `None` when the pose is collision-free.
///
/// Checks (a) every link of one limb against every link of every other limb, and (b) every distal link
/// against the chassis disc. Link 1 touches the chassis at its hip and is exempt from (b).
pub fn first_collision(robot: &Robot, pose: &Pose) -> Option<Collision> {
    let r = robot.link_radius();
    let links_min2 = (2.0 * r) * (2.0 * r);
    let chassis_min2 = (robot.chassis_radius() + r).powi(2);
    let seg = |limb: usize, link: usize| {
        let l = &pose.limbs[limb];
        if link == 0 { (l.hip, l.elbow) } else { (l.elbow, l.hand) }
    };
    for limb in 0..NUM_LIMBS {
        let l = &pose.limbs[limb];
        if point_segment_distance_sq(pose.chassis, l.elbow, l.hand) < chassis_min2 {
            return Some(Collision::Chassis { limb });
        }
    }
    // Each link's bounding box. Links whose boxes lie more than 2r apart along x or y cannot overlap, and the
    // pairs that remain get the exact test in the same order, so the answer is the same; the margin keeps the
    // skip clear of round-off in the distance.
    let skip = 2.0 * r + BOX_MARGIN;
    let boxes: [[[f64; 4]; 2]; NUM_LIMBS] = std::array::from_fn(|limb| {
        std::array::from_fn(|link| {
            let (p, q) = seg(limb, link);
            [p.x.min(q.x), p.x.max(q.x), p.y.min(q.y), p.y.max(q.y)]
        })
    });
    for limb_a in 0..NUM_LIMBS {
        for limb_b in limb_a + 1..NUM_LIMBS {
            for link_a in 0..2 {
                let (pa, qa) = seg(limb_a, link_a);
                let ba = &boxes[limb_a][link_a];
                for (link_b, bb) in boxes[limb_b].iter().enumerate() {
                    if bb[0] - ba[1] > skip || ba[0] - bb[1] > skip || bb[2] - ba[3] > skip || ba[2] - bb[3] > skip {
                        continue;
                    }
                    let (pb, qb) = seg(limb_b, link_b);
                    if segment_distance_sq(pa, qa, pb, qb) < links_min2 {
                        return Some(Collision::Links { limb_a, link_a, limb_b, link_b });
                    }
                }
            }
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: f64, y: f64) -> Vector2<f64> {
        Vector2::new(x, y)
    }

    #[test]
    fn segment_distance_cases() {
        // Crossing segments.
        assert_eq!(segment_distance_sq(v(-1., 0.), v(1., 0.), v(0., -1.), v(0., 1.)), 0.0);
        // Parallel, offset by 2.
        assert!((segment_distance_sq(v(0., 0.), v(1., 0.), v(0., 2.), v(1., 2.)) - 4.0).abs() < 1e-15);
        // Collinear, gap of 1.
        assert!((segment_distance_sq(v(0., 0.), v(1., 0.), v(2., 0.), v(3., 0.)) - 1.0).abs() < 1e-15);
        // Endpoint to interior: (0,1) above segment on x axis.
        assert!((segment_distance_sq(v(-1., 0.), v(1., 0.), v(0., 1.), v(0., 3.)) - 1.0).abs() < 1e-15);
        // Degenerate point vs segment.
        assert!((segment_distance_sq(v(0.5, 0.5), v(0.5, 0.5), v(0., 0.), v(1., 0.)) - 0.25).abs() < 1e-15);
        // Both degenerate.
        assert!((segment_distance_sq(v(0., 0.), v(0., 0.), v(3., 4.), v(3., 4.)) - 25.0).abs() < 1e-12);
    }

    #[test]
    fn spread_pose_is_free_and_folded_pose_collides() {
        let robot = Robot::lemur2b();
        let q = clamber_model::Config::new(0.0, 0.0, 0.0, [[0.0, 0.0]; 4]);
        assert_eq!(first_collision(&robot, &robot.forward(&q)), None);
        // Hip swung 90 degrees and elbow folded by 150: the hand comes back over the chassis.
        let mut q2 = q;
        q2.set_limb(0, 90f64.to_radians(), 150f64.to_radians());
        assert_eq!(first_collision(&robot, &robot.forward(&q2)), Some(Collision::Chassis { limb: 0 }));
        // Limb 0 swung towards limb 1 and bent: its hand comes 0.023 m from limb 1's link (2r = 0.04).
        let mut q3 = q;
        q3.set_limb(0, 90f64.to_radians(), 60f64.to_radians());
        assert!(matches!(
            first_collision(&robot, &robot.forward(&q3)),
            Some(Collision::Links { limb_a: 0, limb_b: 1, .. })
        ));
    }
}
