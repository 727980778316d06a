//! Frictional static equilibrium within joint torque limits (docs/model.md section 4, condition 4).
//!
//! The contact force at support hold `j` is written `f_j = l_j1 e_j1 + l_j2 e_j2` with `l >= 0` and
//! `e = n_j +- mu t_j` the edges of its friction cone, so the cone constraint is `l >= 0`. Forces are
//! normalised by the robot's in-plane weight `W = M g sin(alpha)`, which makes every number O(1). The
//! equilibrium LP is then
//!
//! ```text
//! find l >= 0   with   sum_j f_j = (0, 1)                      (2 rows: force balance)
//!                      sum_j (p_j - c) x f_j = 0                (1 row: moment balance)
//!                      |tau| <= T / W  for both joints of each supporting limb   (4 rows per limb)
//! ```
//!
//! Limbs that carry no force (free, or on a hold outside the support set) have torques from their link
//! weights alone; those are checked directly ([`EquilibriumLp::unsupported_torques_ok`]).
//!
//! Three tests live here:
//! - [`Strip`]: the torque-free feasible centre-of-mass set of a support set, `lo <= c_x <= hi` (the moment
//!   row depends on `c` only through `c_x` because gravity is vertical). Built once per support set from the
//!   vertices and rays of its LP and cached ([`StripCache`]); a necessary test, and the exact one for a robot
//!   without torque limits.
//! - [`reference`](mod@reference): the LP solved with clarabel, the reference implementation.
//! - [`fast`]: a dedicated dense phase-I simplex for this tiny LP, the hot path; it agrees with the
//!   reference (see the `equilibrium_agreement` test) and falls back to it if it ever fails to converge.

pub mod fast;
pub mod reference;
mod strip;

pub use strip::{Strip, StripCache};

use clamber_model::{LimbSet, NUM_LIMBS, Pose, Robot, Terrain, Vector2, cross};

/// Maximum number of LP variables: two cone multipliers per support hold.
pub const MAX_VARS: usize = 2 * NUM_LIMBS;
/// Maximum number of torque rows: four per supporting limb.
pub const MAX_TORQUE_ROWS: usize = 4 * NUM_LIMBS;

/// Why an equilibrium computation could not give an answer (not the same as "infeasible").
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EquilibriumError {
    /// The reference solver stopped without a verdict.
    #[error("the LP solver stopped without a verdict: {status}")]
    Solver {
        /// The solver's status, e.g. `MaxIterations` or `NumericalError`.
        status: String,
    },
    /// The LP could not be set up (e.g. the solver rejected its data).
    #[error("the LP could not be set up: {0}")]
    Setup(String),
}

/// The static geometry of a support set, independent of the configuration: hold positions and friction-cone
/// edges, weights and limits normalised by the robot's weight.
#[derive(Debug, Clone, PartialEq)]
pub struct SupportGeometry {
    /// Supporting limbs.
    pub limbs: LimbSet,
    /// Number of supporting limbs.
    pub count: usize,
    /// Limb of each support slot.
    pub limb_of: [usize; NUM_LIMBS],
    /// Hold position of each support slot.
    pub pos: [Vector2<f64>; NUM_LIMBS],
    /// Friction-cone edges `n + mu t`, `n - mu t` of each support slot.
    pub edges: [[Vector2<f64>; 2]; NUM_LIMBS],
    /// In-plane weight of the robot `W = M g sin(alpha)` (N).
    pub weight: f64,
    /// In-plane weight of one link, divided by `W`.
    pub link_weight: f64,
    /// Torque limits divided by `W` (m), if any.
    pub torque_limits: Option<[f64; 2]>,
}

impl SupportGeometry {
    /// The support geometry of `holds[i]` for each limb `i` in `limbs` (holds of other limbs are ignored).
    pub fn new(
        robot: &Robot,
        terrain: &Terrain,
        limbs: LimbSet,
        holds: &[Option<&clamber_model::Hold>; NUM_LIMBS],
    ) -> SupportGeometry {
        let mu = terrain.friction();
        let weight = robot.total_mass() * terrain.gravity_in_plane();
        let scale = if weight > 0.0 { 1.0 / weight } else { 0.0 };
        let mut g = SupportGeometry {
            limbs,
            count: 0,
            limb_of: [0; NUM_LIMBS],
            pos: [Vector2::zeros(); NUM_LIMBS],
            edges: [[Vector2::zeros(); 2]; NUM_LIMBS],
            weight,
            link_weight: robot.link_mass() * terrain.gravity_in_plane() * scale,
            torque_limits: robot.torque_limits().map(|[h, e]| [h * scale, e * scale]),
        };
        for limb in limbs.iter() {
            let h = holds[limb].expect("every supporting limb has a hold");
            let k = g.count;
            g.limb_of[k] = limb;
            g.pos[k] = h.pos;
            g.edges[k] = [h.normal + mu * h.tangent, h.normal - mu * h.tangent];
            g.count += 1;
        }
        g
    }

    /// Number of LP variables.
    pub fn num_vars(&self) -> usize {
        2 * self.count
    }
}

/// The equilibrium LP of one configuration, in dense form (see the module docs).
#[derive(Debug, Clone)]
pub struct EquilibriumLp {
    /// Number of variables (`2 x` support holds).
    pub n: usize,
    /// Equality rows: force x, force y, moment.
    pub a_eq: [[f64; MAX_VARS]; 3],
    /// Right-hand side of the equality rows: `(0, 1, 0)`.
    pub b_eq: [f64; 3],
    /// Number of torque rows.
    pub m_in: usize,
    /// Torque rows `a_in l <= b_in`.
    pub a_in: [[f64; MAX_VARS]; MAX_TORQUE_ROWS],
    /// Right-hand sides of the torque rows.
    pub b_in: [f64; MAX_TORQUE_ROWS],
    /// Whether every limb outside the support set has its (weight-only) torques within limits.
    pub unsupported_torques_ok: bool,
}

/// Static joint torques `(hip, elbow)` from the link weights alone, divided by `W`, for one limb's points.
#[inline]
fn weight_torques(l: &clamber_model::LimbPoints, w: f64) -> (f64, f64) {
    // a x (0, -w) = -w a_x
    let k_hip = -w * ((l.mid1() - l.hip).x + (l.mid2() - l.hip).x);
    let k_elbow = -w * (l.mid2() - l.elbow).x;
    // tau = -[r x f + K]; with f = 0 the torque is -K.
    (-k_hip, -k_elbow)
}

impl EquilibriumLp {
    /// Builds the LP for a pose with centre of mass `com` on the support geometry `g`.
    pub fn new(g: &SupportGeometry, pose: &Pose, com: Vector2<f64>) -> EquilibriumLp {
        let mut lp = EquilibriumLp {
            n: g.num_vars(),
            a_eq: [[0.0; MAX_VARS]; 3],
            b_eq: [0.0, 1.0, 0.0],
            m_in: 0,
            a_in: [[0.0; MAX_VARS]; MAX_TORQUE_ROWS],
            b_in: [0.0; MAX_TORQUE_ROWS],
            unsupported_torques_ok: true,
        };
        for k in 0..g.count {
            let arm = g.pos[k] - com;
            for (e, edge) in g.edges[k].iter().enumerate() {
                let c = 2 * k + e;
                lp.a_eq[0][c] = edge.x;
                lp.a_eq[1][c] = edge.y;
                lp.a_eq[2][c] = cross(arm, *edge);
            }
        }
        let Some([t_hip, t_elbow]) = g.torque_limits else {
            return lp;
        };
        let w = g.link_weight;
        for limb in 0..NUM_LIMBS {
            let l = &pose.limbs[limb];
            let (tau_hip0, tau_elbow0) = weight_torques(l, w);
            if !g.limbs.contains(limb) {
                if tau_hip0.abs() > t_hip || tau_elbow0.abs() > t_elbow {
                    lp.unsupported_torques_ok = false;
                }
                continue;
            }
        }
        for k in 0..g.count {
            let l = &pose.limbs[g.limb_of[k]];
            let (tau_hip0, tau_elbow0) = weight_torques(l, w);
            // tau = tau0 - r x f; require -T <= tau <= T:
            //   -(r x f) <= T - tau0   and   (r x f) <= T + tau0.
            for (r, tau0, t) in [(l.hand - l.hip, tau_hip0, t_hip), (l.hand - l.elbow, tau_elbow0, t_elbow)] {
                let row_neg = lp.m_in;
                let row_pos = lp.m_in + 1;
                for (e, edge) in g.edges[k].iter().enumerate() {
                    let c = 2 * k + e;
                    let rx = cross(r, *edge);
                    lp.a_in[row_neg][c] = -rx;
                    lp.a_in[row_pos][c] = rx;
                }
                lp.b_in[row_neg] = t - tau0;
                lp.b_in[row_pos] = t + tau0;
                lp.m_in += 2;
            }
        }
        lp
    }
}

/// Static joint torques `[hip, elbow]` (N m) of every limb for hand forces `forces[i]` (N, the hold's force
/// on limb `i`'s hand; zero for a limb that carries none), per docs/model.md section 4. For reports and tests.
pub fn joint_torques(
    robot: &Robot,
    terrain: &Terrain,
    pose: &Pose,
    forces: &[Vector2<f64>; NUM_LIMBS],
) -> [[f64; 2]; NUM_LIMBS] {
    let w = Vector2::new(0.0, -robot.link_mass() * terrain.gravity_in_plane());
    let mut out = [[0.0; 2]; NUM_LIMBS];
    for (i, l) in pose.limbs.iter().enumerate() {
        let f = forces[i];
        out[i][0] = -(cross(l.hand - l.hip, f) + cross(l.mid1() - l.hip, w) + cross(l.mid2() - l.hip, w));
        out[i][1] = -(cross(l.hand - l.elbow, f) + cross(l.mid2() - l.elbow, w));
    }
    out
}
