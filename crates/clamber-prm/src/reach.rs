//! How far a limb reaches: the annulus of hip-to-hand distances its elbow limits allow, which the sampler's
//! cheap rejections ([`crate::sampler`]) and the headings a stance admits ([`crate::headings`]) both use.

use clamber_model::Robot;
use std::f64::consts::PI;

/// Smallest and largest hip-to-hand distance a limb reaches within its elbow limits.
pub fn reach_annulus(robot: &Robot) -> (f64, f64) {
    let [l1, l2] = robot.link_lengths();
    let [lo, hi] = robot.elbow_limits();
    let r = |b: f64| (l1 * l1 + l2 * l2 + 2.0 * l1 * l2 * b.cos()).max(0.0).sqrt();
    // r(b) decreases in |b| on [0, pi].
    let nearest_zero = if lo <= 0.0 && hi >= 0.0 { 0.0 } else { lo.abs().min(hi.abs()) };
    let farthest = lo.abs().max(hi.abs()).min(PI);
    (r(farthest), r(nearest_zero))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lemur_reach_annulus() {
        let (lo, hi) = reach_annulus(&Robot::lemur2b());
        // r(150 deg) = sqrt(0.08 + 0.08 cos 150) = 0.10353
        assert!((lo - 0.103527).abs() < 1e-5, "{lo}");
        assert!((hi - 0.4).abs() < 1e-12);
    }
}
