//! Coordinates of a stance's configuration manifold and the discretised straight-line local planner.
//!
//! A 4-hold stance is parameterised by the chassis pose `(x, y, theta)`; a 3-hold stance adds the free limb's
//! `(a, b)`. Contact limbs follow by IK on a fixed elbow branch each. A path may change a contact limb's branch
//! only through the stretched singularity `b = 0`. A straight line in these coordinates meets it only at an
//! endpoint placed there on purpose, so the local planner keeps each limb's branch fixed along a segment, and
//! a point whose limb is exactly stretched (a *stretch* point, `b = 0`) is compatible with both branches of
//! that limb: the PRM samples such points ([`crate::StanceSampler::try_stretched`]) to cross between branches.

use clamber_model::{Branch, Config, NUM_LIMBS, unit, wrap_angle};
use clamber_statics::{FailureCounts, StanceChecker};

/// Largest chassis displacement between consecutive waypoints (m). docs/model.md section 6 allows 0.01;
/// the margin absorbs rounding.
pub const MAX_STEP_XY: f64 = 0.0095;
/// Largest change of any angle between consecutive waypoints (rad). docs/model.md section 6 allows 1 degree.
pub const MAX_STEP_ANGLE: f64 = 0.95 * std::f64::consts::PI / 180.0;

/// How far the local planner may subdivide a segment whose IK angles change too fast.
/// Near a stretched limb the elbow angle grows like the square root of the chassis displacement, so the last
/// step before a stretch point needs about 1e-5 m: about ten halvings of a 1 cm step.
const MAX_REFINE_DEPTH: u32 = 16;

/// The contact limbs' elbow branches, one bit per limb (bit set = negative branch).
pub type BranchKey = u8;

/// Configuration-space coordinates of a stance.
#[derive(Debug, Clone)]
pub struct StanceSpace<'a> {
    pub(crate) checker: StanceChecker<'a>,
    free: Option<usize>,
}

/// A point of a stance's manifold: coordinates, branches and the full configuration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Point {
    /// `(x, y, theta, a_free, b_free)`; the last two are 0 for a 4-hold stance.
    pub coords: [f64; 5],
    /// Contact limbs' branches.
    pub key: BranchKey,
    /// Contact limbs that are exactly stretched (`b = 0`), compatible with either branch.
    pub stretched: BranchKey,
    /// The configuration.
    pub config: Config,
}

impl<'a> StanceSpace<'a> {
    /// The space of the checker's stance (3 or 4 holds).
    pub fn new(checker: StanceChecker<'a>) -> StanceSpace<'a> {
        let free = checker.stance().free_limb();
        StanceSpace { checker, free }
    }

    /// The checker (stance and support set).
    pub fn checker(&self) -> &StanceChecker<'a> {
        &self.checker
    }

    /// The point of configuration `q` (which should satisfy the stance's contacts).
    pub fn point(&self, q: &Config) -> Point {
        let mut coords = [q.x(), q.y(), q.theta(), 0.0, 0.0];
        if let Some(f) = self.free {
            coords[3] = q.hip(f);
            coords[4] = q.elbow(f);
        }
        let (mut key, mut stretched) = (0, 0);
        for l in self.checker.stance().limbs().iter() {
            if q.elbow(l) == 0.0 {
                stretched |= 1 << l;
            } else if Branch::of(q.elbow(l)) == Branch::Negative {
                key |= 1 << l;
            }
        }
        Point { coords, key, stretched, config: *q }
    }

    /// Whether a straight segment between `a` and `b` can keep every contact limb on one branch, and the
    /// branches to use along it.
    pub fn segment_key(a: &Point, b: &Point) -> Option<BranchKey> {
        let wild = a.stretched | b.stretched;
        if (a.key ^ b.key) & !wild != 0 {
            return None;
        }
        // A limb stretched at one end takes the other end's branch.
        Some((a.key & !a.stretched) | (b.key & a.stretched & !b.stretched))
    }

    /// The contact limbs (bits, as in [`BranchKey`]) that are on different elbow branches at `a` and `b` and
    /// stretched at neither: a path between them must pass a stretch point of each. Empty exactly when
    /// [`Self::segment_key`] is `Some`.
    pub fn switching_limbs(a: &Point, b: &Point) -> BranchKey {
        (a.key ^ b.key) & !(a.stretched | b.stretched)
    }

    /// The contact limbs of `stance` that are on different elbow branches at `a` and `b` and stretched at
    /// neither (the configurations' own [`Point::key`]s need no checker): a one-step motion between them
    /// must pass a stretch point of each, which makes it far less likely to be found.
    pub fn branch_switches(stance: clamber_model::Stance, a: &Config, b: &Config) -> clamber_model::LimbSet {
        clamber_model::LimbSet::from_fn(|l| {
            stance.limbs().contains(l)
                && a.elbow(l) != 0.0
                && b.elbow(l) != 0.0
                && Branch::of(a.elbow(l)) != Branch::of(b.elbow(l))
        })
    }

    /// The configuration at `coords` on branches `key`, if every contact limb reaches its hold within its
    /// joint limits.
    pub fn config_at(&self, coords: &[f64; 5], key: BranchKey) -> Option<Config> {
        let robot = self.checker.robot();
        let [hlo, hhi] = robot.hip_limits();
        let [elo, ehi] = robot.elbow_limits();
        let mut q = Config::new(coords[0], coords[1], coords[2], [[0.0; 2]; NUM_LIMBS]);
        if let Some(f) = self.free {
            q.set_limb(f, coords[3], coords[4]);
        }
        let ut = unit(coords[2]);
        for l in self.checker.stance().limbs().iter() {
            let branch = if key & (1 << l) != 0 { Branch::Negative } else { Branch::Positive };
            let p = self.checker.hold_position(l)?;
            let (a, b) = robot.limb_ik_turned(coords[0], coords[1], ut, l, p, branch).ok()?;
            if !(hlo..=hhi).contains(&a) || !(elo..=ehi).contains(&b) {
                return None;
            }
            q.set_limb(l, a, b);
        }
        Some(q)
    }

    /// Distance used for nearest neighbours: chassis position (m), chassis angle weighted by the chassis
    /// radius plus a link length, free-limb joints weighted by a link length.
    pub fn embed(&self, p: &Point) -> [f64; 5] {
        let robot = self.checker.robot();
        let wt = robot.chassis_radius() + robot.link_lengths()[0];
        let wj = robot.link_lengths()[0];
        [p.coords[0], p.coords[1], wt * p.coords[2], wj * p.coords[3], wj * p.coords[4]]
    }

    fn interpolate(a: &[f64; 5], b: &[f64; 5], t: f64) -> [f64; 5] {
        std::array::from_fn(|i| a[i] + (b[i] - a[i]) * t)
    }

    /// Whether consecutive waypoints satisfy docs/model.md section 6's step bounds.
    pub fn step_ok(p: &Config, q: &Config) -> bool {
        let dxy = ((q.x() - p.x()).powi(2) + (q.y() - p.y()).powi(2)).sqrt();
        dxy <= MAX_STEP_XY && (2..p.0.len()).all(|i| wrap_angle(q.0[i] - p.0[i]).abs() <= MAX_STEP_ANGLE)
    }

    /// The straight-line local path from `a` to `b` (compatible branches, see [`Self::segment_key`]), discretised so that every step meets
    /// the step bounds, every waypoint feasible. Returns the waypoints after `a`, ending with `b`'s
    /// configuration, or `None` if some waypoint is infeasible or the bounds cannot be met.
    ///
    /// The segment is always computed in one canonical direction (from the lexicographically smaller
    /// endpoint) and reversed if needed, so `local_path(a, b)` and `local_path(b, a)` visit exactly the same
    /// waypoints: an edge validated one way never fails when replayed the other way.
    pub fn local_path(&self, a: &Point, b: &Point, counts: &mut FailureCounts) -> Option<Vec<Config>> {
        let ordered = a.coords.iter().zip(&b.coords).map(|(x, y)| x.total_cmp(y)).find(|o| o.is_ne());
        if ordered != Some(std::cmp::Ordering::Greater) {
            return self.directed_path(a, b, counts);
        }
        // Computed from b to a: [after b, ..., a]. Reverse to [after a, ..., b].
        let mut path = self.directed_path(b, a, counts)?;
        path.pop();
        path.reverse();
        path.push(b.config);
        Some(path)
    }

    fn directed_path(&self, a: &Point, b: &Point, counts: &mut FailureCounts) -> Option<Vec<Config>> {
        let key = Self::segment_key(a, b)?;
        let d = &a.coords;
        let e = &b.coords;
        let dxy = ((e[0] - d[0]).powi(2) + (e[1] - d[1]).powi(2)).sqrt();
        let dang = (2..5).map(|i| (e[i] - d[i]).abs()).fold(0.0, f64::max);
        let n = ((dxy / MAX_STEP_XY).max(dang / MAX_STEP_ANGLE).ceil() as usize).max(1);
        // The interior points are checked in bisection order (the middle, then the quarters, ...): an edge that
        // fails is mostly told after a few checks, not after every point up to its first infeasible one. The
        // points, and so the path or its absence, are the same in any order.
        let mut points = vec![b.config; n + 1];
        points[0] = a.config;
        let mut stride = 1;
        while 2 * stride < n {
            stride *= 2;
        }
        while stride >= 1 {
            for k in (stride..n).step_by(2 * stride) {
                points[k] = self.feasible_at(a, b, key, k as f64 / n as f64, counts)?;
            }
            stride /= 2;
        }
        let mut out = Vec::with_capacity(n);
        for k in 1..=n {
            let from = ((k - 1) as f64 / n as f64, points[k - 1]);
            self.refine(a, b, key, from, (k as f64 / n as f64, points[k]), 0, &mut out, counts)?;
        }
        Some(out)
    }

    fn feasible_at(&self, a: &Point, b: &Point, key: BranchKey, t: f64, counts: &mut FailureCounts) -> Option<Config> {
        let q = self.config_at(&Self::interpolate(&a.coords, &b.coords, t), key)?;
        let v = self.checker.check(&q);
        counts.record(&v);
        v.ok().map(|_| q)
    }

    /// Pushes `to` (after any needed intermediate waypoints) onto `out`.
    #[allow(clippy::too_many_arguments)]
    fn refine(
        &self,
        a: &Point,
        b: &Point,
        key: BranchKey,
        from: (f64, Config),
        to: (f64, Config),
        depth: u32,
        out: &mut Vec<Config>,
        counts: &mut FailureCounts,
    ) -> Option<()> {
        if Self::step_ok(&from.1, &to.1) {
            out.push(to.1);
            return Some(());
        }
        if depth >= MAX_REFINE_DEPTH {
            return None;
        }
        let tm = 0.5 * (from.0 + to.0);
        let qm = self.feasible_at(a, b, key, tm, counts)?;
        self.refine(a, b, key, from, (tm, qm), depth + 1, out, counts)?;
        self.refine(a, b, key, (tm, qm), to, depth + 1, out, counts)
    }
}
