//! Forward and inverse kinematics, and the centre of mass (docs/model.md section 2).

use crate::geometry::turn_back;
pub use crate::geometry::{cross, sin_cos, turn, unit, wrap_angle};
use crate::robot::NUM_LIMBS;
use crate::{Config, Robot};
use nalgebra::Vector2;

/// Positions of one limb's joints and hand in the wall frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LimbPoints {
    /// Hip (on the chassis circle).
    pub hip: Vector2<f64>,
    /// Elbow.
    pub elbow: Vector2<f64>,
    /// Hand (limb tip).
    pub hand: Vector2<f64>,
}

impl LimbPoints {
    /// Midpoint of link 1 (hip to elbow), where its mass sits.
    pub fn mid1(&self) -> Vector2<f64> {
        (self.hip + self.elbow) * 0.5
    }
    /// Midpoint of link 2 (elbow to hand), where its mass sits.
    pub fn mid2(&self) -> Vector2<f64> {
        (self.elbow + self.hand) * 0.5
    }
}

/// The robot's geometry at one configuration: chassis centre and every limb's points.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Pose {
    /// Chassis centre.
    pub chassis: Vector2<f64>,
    /// Per-limb points.
    pub limbs: [LimbPoints; NUM_LIMBS],
}

/// Which of the two inverse-kinematics solutions of a limb: elbow angle `b >= 0` or `b <= 0`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Branch {
    /// `b >= 0`.
    Positive,
    /// `b <= 0`.
    Negative,
}

impl Branch {
    /// Both branches, positive first.
    pub const BOTH: [Branch; 2] = [Branch::Positive, Branch::Negative];
    /// The branch an elbow angle lies on (`b = 0` counts as positive).
    pub fn of(elbow: f64) -> Branch {
        if elbow >= 0.0 { Branch::Positive } else { Branch::Negative }
    }
    /// The sign, `+1` or `-1`.
    pub fn sign(self) -> f64 {
        match self {
            Branch::Positive => 1.0,
            Branch::Negative => -1.0,
        }
    }
}

/// Why inverse kinematics has no solution.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum IkError {
    /// The target is farther from the hip than `L1 + L2`.
    #[error("target is {distance:.4} m from the hip, beyond the reach {reach:.4} m")]
    TooFar {
        /// Hip-to-target distance (m).
        distance: f64,
        /// `L1 + L2` (m).
        reach: f64,
    },
    /// The target is closer to the hip than `|L1 - L2|`.
    #[error("target is {distance:.4} m from the hip, inside the minimum reach {reach:.4} m")]
    TooClose {
        /// Hip-to-target distance (m).
        distance: f64,
        /// `|L1 - L2|` (m).
        reach: f64,
    },
}

impl Robot {
    /// Position of limb `i`'s hip for chassis pose `(x, y, theta)`.
    #[inline]
    pub fn hip_position(&self, x: f64, y: f64, theta: f64, i: usize) -> Vector2<f64> {
        Vector2::new(x, y) + self.chassis_radius() * self.hip_unit(unit(theta), i)
    }

    /// `u(theta + psi_i)`, limb `i`'s hip direction in the wall frame, from `ut = u(theta)`: the chassis-frame
    /// direction [`Robot::hip_direction`] turned by the heading, so that the limbs of one pose share one
    /// `sin_cos` (docs/performance.md, "Trigonometry").
    #[inline]
    fn hip_unit(&self, ut: Vector2<f64>, i: usize) -> Vector2<f64> {
        turn(ut, self.hip_direction(i))
    }

    /// Forward kinematics of limb `i`.
    #[inline]
    pub fn limb_points(&self, q: &Config, i: usize) -> LimbPoints {
        self.limb_points_turned(q, unit(q.theta()), i)
    }

    /// [`limb_points`](Self::limb_points) with `ut = u(theta)` given: each link's direction is the one before
    /// turned by its joint angle, two `sin_cos` per limb instead of three.
    #[inline]
    fn limb_points_turned(&self, q: &Config, ut: Vector2<f64>, i: usize) -> LimbPoints {
        let [l1, l2] = self.link_lengths();
        let ub = self.hip_unit(ut, i);
        let u1 = turn(ub, unit(q.hip(i)));
        let u2 = turn(u1, unit(q.elbow(i)));
        let hip = Vector2::new(q.x(), q.y()) + self.chassis_radius() * ub;
        let elbow = hip + l1 * u1;
        let hand = elbow + l2 * u2;
        LimbPoints { hip, elbow, hand }
    }

    /// Forward kinematics of the whole robot (the same points as [`limb_points`](Self::limb_points), bit for
    /// bit, with one `sin_cos` of the heading for all four limbs).
    pub fn forward(&self, q: &Config) -> Pose {
        let ut = unit(q.theta());
        let mut limbs = [LimbPoints::default(); NUM_LIMBS];
        for (i, l) in limbs.iter_mut().enumerate() {
            *l = self.limb_points_turned(q, ut, i);
        }
        Pose { chassis: Vector2::new(q.x(), q.y()), limbs }
    }

    /// Position of limb `i`'s hand.
    pub fn hand_position(&self, q: &Config, i: usize) -> Vector2<f64> {
        self.limb_points(q, i).hand
    }

    /// Centre of mass of a pose: the mass-weighted mean of the chassis centre and the link midpoints.
    pub fn center_of_mass(&self, pose: &Pose) -> Vector2<f64> {
        let mut links = Vector2::zeros();
        for l in &pose.limbs {
            links += l.mid1() + l.mid2();
        }
        (self.chassis_mass() * pose.chassis + self.link_mass() * links) / self.total_mass()
    }

    /// Closed-form inverse kinematics of limb `i`: joint angles `(a, b)` that put its hand at `target` for
    /// chassis pose `(x, y, theta)`, on the given elbow branch. `a` is wrapped to `(-pi, pi]`; joint limits
    /// are not checked here.
    pub fn limb_ik(
        &self,
        x: f64,
        y: f64,
        theta: f64,
        i: usize,
        target: Vector2<f64>,
        branch: Branch,
    ) -> Result<(f64, f64), IkError> {
        self.limb_ik_turned(x, y, unit(theta), i, target, branch)
    }

    /// [`limb_ik`](Self::limb_ik) with the chassis heading given as its unit vector `ut = u(theta)`, bit for
    /// bit, so that a caller solving every contact limb of one pose (the one-step planner's waypoints) takes
    /// the heading's sine and cosine once.
    pub fn limb_ik_turned(
        &self,
        x: f64,
        y: f64,
        ut: Vector2<f64>,
        i: usize,
        target: Vector2<f64>,
        branch: Branch,
    ) -> Result<(f64, f64), IkError> {
        let ik = self.limb_ik_parts(x, y, ut, i, target)?;
        Ok(ik.solution(self, branch.sign()))
    }

    /// [`limb_ik`](Self::limb_ik) on both elbow branches, `[Positive, Negative]`, at the cost of about one:
    /// the hip, the hand's direction and the elbow angle are shared. The answers are bit for bit those of
    /// two `limb_ik` calls (the sampler's completion of a configuration asks for both of every contact limb).
    pub fn limb_ik_both(
        &self,
        x: f64,
        y: f64,
        theta: f64,
        i: usize,
        target: Vector2<f64>,
    ) -> Result<[(f64, f64); 2], IkError> {
        let ik = self.limb_ik_parts(x, y, unit(theta), i, target)?;
        Ok([ik.solution(self, 1.0), ik.solution(self, -1.0)])
    }

    /// The IK solutions of limb `i` whose hip angle its limits may admit: [`limb_ik_both`](Self::limb_ik_both)'s
    /// two (or, with `branch`, [`limb_ik`](Self::limb_ik)'s one, in the first slot), bit for bit, except that
    /// both are `None` when the target is out of reach or when no hip angle within the limits can point link
    /// 1 at an elbow that reaches it. That test costs a few products and a square root where the IK costs
    /// an `acos` and one or two `atan2`, and the transition sampler, whose tries mostly fail
    /// here, asks it of every contact limb (docs/performance.md, "Hip limits before the IK"). A `Some` is not a
    /// promise: the caller checks both joints' limits as before.
    pub fn limb_ik_in_hip_range(
        &self,
        x: f64,
        y: f64,
        theta: f64,
        i: usize,
        target: Vector2<f64>,
        branch: Option<Branch>,
    ) -> [Option<(f64, f64)>; 2] {
        self.limb_ik_in_hip_range_turned(x, y, unit(theta), i, target, branch)
    }

    /// [`limb_ik_in_hip_range`](Self::limb_ik_in_hip_range) with the chassis heading given as its unit vector
    /// `ut = u(theta) = (cos theta, sin theta)` (e.g. from [`sin_cos`]), bit for bit, so that a caller solving
    /// every contact limb of one pose takes the heading's sine and cosine once (the transition sampler).
    pub fn limb_ik_in_hip_range_turned(
        &self,
        x: f64,
        y: f64,
        ut: Vector2<f64>,
        i: usize,
        target: Vector2<f64>,
        branch: Option<Branch>,
    ) -> [Option<(f64, f64)>; 2] {
        let ub = self.hip_unit(ut, i);
        let Ok(reach) = self.limb_reach(x, y, ub, target) else { return [None, None] };
        if self.hip_limits_exclude(&reach, ub) {
            return [None, None];
        }
        let ik = self.limb_ik_rest(reach, ub);
        match branch {
            None => [Some(ik.solution(self, 1.0)), Some(ik.solution(self, -1.0))],
            Some(b) => [Some(ik.solution(self, b.sign())), None],
        }
    }

    /// Whether no hip angle within the limits admits an elbow that reaches the target: the hand's direction
    /// from the hip must be within `w + g` of the limits' middle `m` (`w` their half-width, `g` the angle
    /// between link 1 and the hip-to-hand line, from the triangle's sides), since both branches' hip angles lie
    /// `g` from that direction. In cosines, so that nothing transcendental is taken; a margin of 1e-9 keeps
    /// rounding from excluding a solution the limits admit.
    #[inline]
    fn hip_limits_exclude(&self, r: &Reach, ub: Vector2<f64>) -> bool {
        let [l1, l2] = self.link_lengths();
        let [cm, sm, cw, sw] = self.hip_window();
        let cos_g = (l1 * l1 + r.dist2 - l2 * l2) / (2.0 * l1 * r.dist);
        if !(cos_g > -cw) {
            // w + g reaches pi (or the triangle is degenerate): every direction may do.
            return false;
        }
        let sin_g = (1.0 - cos_g * cos_g).max(0.0).sqrt();
        let cos_sum = cw * cos_g - sw * sin_g;
        // u(base + m): the middle of the hip's range, turned with the chassis.
        let um = turn(ub, Vector2::new(cm, sm));
        r.d.dot(&um) < r.dist * (cos_sum - 1e-9)
    }

    /// What both elbow branches' IK share, or why the target is out of reach.
    #[inline]
    fn limb_ik_parts(
        &self,
        x: f64,
        y: f64,
        ut: Vector2<f64>,
        i: usize,
        target: Vector2<f64>,
    ) -> Result<IkParts, IkError> {
        let ub = self.hip_unit(ut, i);
        let reach = self.limb_reach(x, y, ub, target)?;
        Ok(self.limb_ik_rest(reach, ub))
    }

    /// The hip-to-hand vector and its length, or why the target is out of reach.
    #[inline]
    fn limb_reach(&self, x: f64, y: f64, ub: Vector2<f64>, target: Vector2<f64>) -> Result<Reach, IkError> {
        let [l1, l2] = self.link_lengths();
        let hip = Vector2::new(x, y) + self.chassis_radius() * ub;
        let d = target - hip;
        let dist2 = d.norm_squared();
        let dist = dist2.sqrt();
        // Tolerate rounding at the workspace boundary (a stretched or folded limb).
        const TOL: f64 = 1e-12;
        if dist > l1 + l2 + TOL {
            return Err(IkError::TooFar { distance: dist, reach: l1 + l2 });
        }
        if dist < (l1 - l2).abs() - TOL {
            return Err(IkError::TooClose { distance: dist, reach: (l1 - l2).abs() });
        }
        Ok(Reach { d, dist2, dist })
    }

    /// The IK's elbow angle and the hand's direction in the hip's frame, from a reachable target and the hip's
    /// direction `ub = u(theta + psi_i)`. `sin b` comes from `cos b` (`sqrt((1 - c)(1 + c))`, which keeps its
    /// precision near a stretched or folded elbow) and the hand's direction is `d` turned back by `ub`: one
    /// `acos` and no `sin_cos` or `atan2` here.
    #[inline]
    fn limb_ik_rest(&self, r: Reach, ub: Vector2<f64>) -> IkParts {
        let [l1, l2] = self.link_lengths();
        let cb = ((r.dist2 - l1 * l1 - l2 * l2) / (2.0 * l1 * l2)).clamp(-1.0, 1.0);
        let b = cb.acos();
        let sb = ((1.0 - cb) * (1.0 + cb)).sqrt();
        IkParts { dir: turn_back(ub, r.d), b, sb, cb }
    }
}

/// A target within a limb's reach: the hip-to-hand vector, its squared length and its length.
#[derive(Debug, Clone, Copy)]
struct Reach {
    d: Vector2<f64>,
    dist2: f64,
    dist: f64,
}

/// The parts of a limb's closed-form IK that its two elbow branches share ([`Robot::limb_ik_both`]).
#[derive(Debug, Clone, Copy)]
struct IkParts {
    /// The hip-to-hand vector in the hip's frame (turned back by the hip's direction on the chassis).
    dir: Vector2<f64>,
    /// The elbow angle's magnitude, with its sine and cosine.
    b: f64,
    sb: f64,
    cb: f64,
}

impl IkParts {
    /// The joint angles on the branch of `sign` (+1 or -1).
    #[inline]
    fn solution(&self, robot: &Robot, sign: f64) -> (f64, f64) {
        let [l1, l2] = robot.link_lengths();
        let (b, sb) = (sign * self.b, sign * self.sb);
        // Link 1 points `atan2(l2 sin b, l1 + l2 cos b)` short of the hand's direction: the angle of `dir`
        // turned back by `w = (l1 + l2 cos b, l2 sin b)`, in (-pi, pi] (atan2's -pi is pi's other name).
        let link1 = turn_back(Vector2::new(l1 + l2 * self.cb, l2 * sb), self.dir);
        let a = link1.y.atan2(link1.x);
        (if a == -std::f64::consts::PI { std::f64::consts::PI } else { a }, b)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn stretched_limb_reaches_radially() {
        let r = Robot::lemur2b();
        let q = Config::new(1.0, 2.0, 0.0, [[0.0, 0.0]; 4]);
        let p = r.limb_points(&q, 0);
        let expect = Vector2::new(1.0, 2.0) + 0.55 * unit(PI / 4.0);
        assert!((p.hand - expect).norm() < 1e-12);
    }

    #[test]
    fn center_of_mass_of_symmetric_pose_is_chassis_centre() {
        let r = Robot::lemur2b();
        let q = Config::new(0.3, -0.2, 0.7, [[0.2, -0.5]; 4]);
        let c = r.center_of_mass(&r.forward(&q));
        // Every limb bent the same way: the pose has 4-fold rotational symmetry about the chassis centre.
        assert!((c - Vector2::new(0.3, -0.2)).norm() < 1e-12);
    }

    #[test]
    fn center_of_mass_by_hand() {
        // Limb 0 stretched along +x from a hip at (0.15, 0) (hip angle 0), others folded onto themselves
        // would be awkward; instead compare with the explicit weighted sum.
        let r = Robot::lemur2b();
        let q = Config::new(0.0, 0.0, -PI / 4.0, [[0.0, 0.0], [0.0, 0.0], [0.0, 0.0], [0.0, 0.0]]);
        let pose = r.forward(&q);
        // Limb 0 lies along +x: link midpoints at 0.25 and 0.45.
        assert!((pose.limbs[0].mid1() - Vector2::new(0.25, 0.0)).norm() < 1e-12);
        assert!((pose.limbs[0].mid2() - Vector2::new(0.45, 0.0)).norm() < 1e-12);
        assert!(r.center_of_mass(&pose).norm() < 1e-12);
    }

    #[test]
    fn ik_rejects_unreachable_targets() {
        let r = Robot::lemur2b();
        let hip = r.hip_position(0.0, 0.0, 0.0, 0);
        let far = hip + Vector2::new(0.41, 0.0);
        assert!(matches!(r.limb_ik(0.0, 0.0, 0.0, 0, far, Branch::Positive), Err(IkError::TooFar { .. })));
    }

    #[test]
    fn wrap_angle_range() {
        for k in -20..20 {
            let a = k as f64 * 0.7;
            let w = wrap_angle(a);
            assert!(w > -PI - 1e-15 && w <= PI + 1e-15);
            assert!(((a - w) / std::f64::consts::TAU).round() * std::f64::consts::TAU - (a - w) < 1e-9);
        }
    }
}
