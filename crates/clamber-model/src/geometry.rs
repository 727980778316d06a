//! Plane geometry the model is built on: angles wrapped to `(-pi, pi]`, unit vectors, the 2-D cross product.

use nalgebra::Vector2;

/// Wraps an angle to `(-pi, pi]`.
pub fn wrap_angle(a: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    let r = a.rem_euclid(TAU);
    if r > PI { r - TAU } else { r }
}

/// The unit vector `u(t) = (cos t, sin t)`.
#[inline]
pub fn unit(t: f64) -> Vector2<f64> {
    let (s, c) = t.sin_cos();
    Vector2::new(c, s)
}

/// 2-D cross product `a x b = a_x b_y - a_y b_x`.
#[inline]
pub fn cross(a: Vector2<f64>, b: Vector2<f64>) -> f64 {
    a.x * b.y - a.y * b.x
}
