//! Robot sweeps: the robots (and walls) of a robot-conditioned training set.
//!
//! Robot `k` of the sweep is point `k` of Roberts' additive recurrence in 9 dimensions (`u_j = frac(0.5 + k
//! alpha_j)`, `alpha_j = phi^-(j+1)`, `phi` the positive root of `x^10 = x + 1`), which spreads a few dozen
//! points evenly where the Halton sequence's high bases would line them up. The 9 coordinates are scaled to
//! the [`ROBOT_RANGES`]: incline, friction, then the body. Point 0 is the middle
//! of every range: LEMUR IIb on a 60-degree wall with friction 0.65. Values are rounded (0.1 degree, 0.001, 1 mm, 10 g, 0.01 N m; ties to
//! even). The parts a robot-conditioned model holds fixed (hip angles, link radius, joint limits) are LEMUR
//! IIb's.

use crate::features::{Body, Wall};
use clamber_model::RobotSpec;

/// `(low, high, rounding scale)` of each coordinate: incline (degrees), friction, chassis radius (m),
/// `L1`, `L2` (m), chassis mass, link mass (kg), hip and elbow torque limits (N m). The body ranges are
/// LEMUR IIb's values -20% / +20%.
pub const ROBOT_RANGES: [(f64, f64, f64); 9] = [
    (30.0, 90.0, 10.0),
    (0.3, 1.0, 1000.0),
    (0.12, 0.18, 1000.0),
    (0.16, 0.24, 1000.0),
    (0.16, 0.24, 1000.0),
    (3.7, 5.5, 100.0),
    (0.24, 0.36, 100.0),
    (6.4, 9.6, 100.0),
    (6.4, 9.6, 100.0),
];

fn alphas() -> [f64; 9] {
    // Newton's method on x^10 - x - 1 (powers by multiplication only, so every platform agrees).
    let mut x = 2.0f64;
    for _ in 0..60 {
        let mut p = 1.0;
        for _ in 0..9 {
            p *= x;
        }
        x -= (p * x - x - 1.0) / (10.0 * p - 1.0);
    }
    let mut a = 1.0;
    std::array::from_fn(|_| {
        a /= x;
        a
    })
}

/// Point `k` of the sweep: the wall and the robot (named `sweep robot K`, LEMUR IIb's fixed parts).
pub fn robot(k: u64) -> (Wall, RobotSpec) {
    let a = alphas();
    let v: [f64; 9] = std::array::from_fn(|j| {
        let u = (0.5 + a[j] * k as f64) % 1.0;
        let (lo, hi, s) = ROBOT_RANGES[j];
        ((lo + (hi - lo) * u) * s).round_ties_even() / s
    });
    let mut spec = clamber_model::Robot::lemur2b().spec().clone();
    spec.name = format!("sweep robot {k}");
    spec.chassis_radius = v[2];
    spec.link_lengths = [v[3], v[4]];
    spec.chassis_mass = v[5];
    spec.link_mass = v[6];
    spec.torque_limits = Some([v[7], v[8]]);
    (Wall { incline_deg: v[0], friction: v[1] }, spec)
}

/// The body range the sweep spans (what a model trained on all of it is declared for).
pub fn body_range() -> crate::model::BodyRange {
    let r = |j: usize| [ROBOT_RANGES[j].0, ROBOT_RANGES[j].1];
    crate::model::BodyRange {
        chassis_radius: r(2),
        link_lengths: [r(3), r(4)],
        chassis_mass: r(5),
        link_mass: r(6),
        torque_limits: [r(7), r(8)],
    }
}

/// The body of robot `k`.
pub fn body(k: u64) -> Body {
    Body::of(&robot(k).1)
}
