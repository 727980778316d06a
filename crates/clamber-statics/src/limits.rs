//! Joint limits (docs/model.md section 4, condition 2).

use clamber_model::{Config, NUM_LIMBS, Robot};

/// A joint of a limb.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Joint {
    /// The hip (link 1 relative to the chassis radial direction).
    Hip,
    /// The elbow (link 2 relative to link 1).
    Elbow,
}

impl std::fmt::Display for Joint {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Joint::Hip => "hip",
            Joint::Elbow => "elbow",
        })
    }
}

/// The first joint (in limb order, hip before elbow) outside its limits, with its angle (rad).
/// Limits are inclusive.
#[inline]
pub fn joint_limit_violation(robot: &Robot, q: &Config) -> Option<(usize, Joint, f64)> {
    let [hlo, hhi] = robot.hip_limits();
    let [elo, ehi] = robot.elbow_limits();
    for i in 0..NUM_LIMBS {
        let a = q.hip(i);
        if !(hlo..=hhi).contains(&a) {
            return Some((i, Joint::Hip, a));
        }
        let b = q.elbow(i);
        if !(elo..=ehi).contains(&b) {
            return Some((i, Joint::Elbow, b));
        }
    }
    None
}
