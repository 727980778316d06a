//! Wall sweeps: the walls of a wall-conditioned training set.
//!
//! A wall-conditioned classifier ([`crate::FeatureMap::GeometricWall`]) learns from labels of many walls.
//! Each wall's labels are an ordinary run of [`generate`](crate::dataset::generate()) with that wall's incline and friction, in a file of
//! its own (so every labels file keeps one physics, as its header says). Wall `k` of a sweep over the
//! rectangle `incline x friction` is point `k + 1` of the Halton sequence in bases 2 and 3, scaled to the
//! rectangle, with the incline rounded to 0.1 degree and the friction to 0.001 (ties to even): every prefix of
//! the sweep spreads evenly over the rectangle, so a sweep can be extended without relabelling, and the
//! walls are never a grid that a classifier could learn by heart.

use crate::features::Wall;

/// The inclines (degrees) and frictions the shipped wall-conditioned classifier was trained over.
pub const DEFAULT_INCLINES: [f64; 2] = [30.0, 90.0];
/// See [`DEFAULT_INCLINES`].
pub const DEFAULT_FRICTIONS: [f64; 2] = [0.3, 1.0];

/// The radical inverse of `i` in base `b` (the Halton sequence's coordinate).
pub fn radical_inverse(mut i: u64, b: u64) -> f64 {
    let (mut f, mut r) = (1.0, 0.0);
    while i > 0 {
        f /= b as f64;
        r += f * (i % b) as f64;
        i /= b;
    }
    r
}

/// Wall `k` (0-based) of the sweep over `inclines` (degrees) and `frictions`.
pub fn wall(k: u64, inclines: [f64; 2], frictions: [f64; 2]) -> Wall {
    let round = |v: f64, scale: f64| (v * scale).round_ties_even() / scale;
    Wall {
        incline_deg: round(inclines[0] + (inclines[1] - inclines[0]) * radical_inverse(k + 1, 2), 10.0),
        friction: round(frictions[0] + (frictions[1] - frictions[0]) * radical_inverse(k + 1, 3), 1000.0),
    }
}
