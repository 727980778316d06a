//! Plane geometry the model is built on: angles wrapped to `(-pi, pi]`, unit vectors, the 2-D cross product.

use nalgebra::Vector2;

/// Wraps an angle to `(-pi, pi]`. An angle already there is returned as it is (exactly, where the remainder
/// would round a small negative angle through `2 pi`), and one within a turn of it takes one addition; only
/// the rest pay for a floating-point remainder.
#[inline]
pub fn wrap_angle(a: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    if a > -PI && a <= PI {
        return a;
    }
    if a > PI && a <= 3.0 * PI {
        let r = a - TAU;
        if r > -PI && r <= PI {
            return r;
        }
    } else if a <= -PI && a > -3.0 * PI {
        let r = a + TAU;
        if r > -PI && r <= PI {
            return r;
        }
    }
    let r = a.rem_euclid(TAU);
    if r > PI { r - TAU } else { r }
}

/// `(sin t, cos t)` from the pure-Rust `libm` crate rather than the platform's C library. It is about a third
/// faster than glibc's `sincos` (9.6 against 14.5 ns per call over arguments in [-4, 4]; glibc also saves and
/// restores the rounding mode on every call), and it computes the same bits on every machine, where glibc
/// chooses its code by CPU feature. It may differ from glibc in the last bit; the kinematics and the
/// transition sampler, which call it millions of times a run, use it (docs/performance.md, "Trigonometry").
#[inline]
pub fn sin_cos(t: f64) -> (f64, f64) {
    libm::sincos(t)
}

/// The unit vector `u(t) = (cos t, sin t)`.
#[inline]
pub fn unit(t: f64) -> Vector2<f64> {
    let (s, c) = sin_cos(t);
    Vector2::new(c, s)
}

/// `v` turned by the angle of the unit vector `u`: the complex product `u v`, so that `turn(u(a), u(b)) = u(a + b)`
/// up to rounding, with four products where `unit(a + b)` takes a `sin_cos`.
#[inline]
pub fn turn(u: Vector2<f64>, v: Vector2<f64>) -> Vector2<f64> {
    Vector2::new(u.x * v.x - u.y * v.y, u.x * v.y + u.y * v.x)
}

/// `v` turned back by the angle of the unit vector `u`: the product of `u`'s conjugate and `v`, so that
/// `turn_back(u(a), u(b)) = u(b - a)` up to rounding and `turn_back(u, turn(u, v)) = v` for a unit `u`.
#[inline]
pub(crate) fn turn_back(u: Vector2<f64>, v: Vector2<f64>) -> Vector2<f64> {
    Vector2::new(u.x * v.x + u.y * v.y, u.x * v.y - u.y * v.x)
}

/// 2-D cross product `a x b = a_x b_y - a_y b_x`.
#[inline]
pub fn cross(a: Vector2<f64>, b: Vector2<f64>) -> f64 {
    a.x * b.y - a.y * b.x
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{PI, TAU};

    /// The remainder alone, as `wrap_angle` was before its fast paths.
    fn by_remainder(a: f64) -> f64 {
        let r = a.rem_euclid(TAU);
        if r > PI { r - TAU } else { r }
    }

    #[test]
    fn wrapped_angles_lie_in_the_half_open_interval_and_differ_by_whole_turns() {
        let mut x = 0x9E37_79B9_7F4A_7C15u64;
        let mut samples =
            vec![PI, -PI, 3.0 * PI, -3.0 * PI, 0.0, -0.0, -1e-300, 1e-300, TAU, -TAU, 5.0 * PI, -5.0 * PI];
        for _ in 0..200_000 {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            let u = (x >> 11) as f64 / (1u64 << 53) as f64;
            // Mostly within a few turns, where the fast paths are, and some far out.
            let scale = if x & 7 == 0 { 1e4 } else { 4.0 * PI };
            samples.push((2.0 * u - 1.0) * scale);
        }
        for a in samples {
            let w = wrap_angle(a);
            assert!(w > -PI && w <= PI, "{a} wrapped to {w}");
            let turns = (a - w) / TAU;
            assert!((turns - turns.round()).abs() < 1e-9, "{a} wrapped to {w}: {turns} turns");
            // Within an ulp of a turn of the remainder's answer (which rounds small negative angles through 2 pi).
            let r = by_remainder(a);
            let diff = (w - r).abs().min((w - r + TAU).abs()).min((w - r - TAU).abs());
            assert!(diff <= 4.0 * f64::EPSILON * a.abs().max(TAU), "{a}: {w} against {r}");
            if a > -PI && a <= PI {
                assert_eq!(w.to_bits(), a.to_bits(), "{a} is in range and must come back as it is");
            }
        }
        assert_eq!(wrap_angle(-PI), PI);
        assert!(wrap_angle(f64::NAN).is_nan() && wrap_angle(f64::INFINITY).is_nan());
    }
}
