//! Plane geometry the model is built on: angles wrapped to `(-pi, pi]`, unit vectors, the 2-D cross product.

use nalgebra::Vector2;

/// Wraps an angle to `(-pi, pi]`.
pub fn wrap_angle(a: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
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

/// 2-D cross product `a x b = a_x b_y - a_y b_x`.
#[inline]
pub fn cross(a: Vector2<f64>, b: Vector2<f64>) -> f64 {
    a.x * b.y - a.y * b.x
}
