//! Robot configurations `q = (x, y, theta, a_0, b_0, ..., a_3, b_3)`.

use crate::ModelError;
use crate::robot::NUM_LIMBS;
use serde::{Deserialize, Serialize};

/// Number of coordinates of a configuration.
pub const CONFIG_DIM: usize = 3 + 2 * NUM_LIMBS;

/// A configuration: chassis position `(x, y)` (m), chassis orientation `theta` (rad), then each limb's hip
/// angle `a_i` and elbow angle `b_i` (rad). Serialised as an array of 11 numbers.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(transparent)]
pub struct Config(pub [f64; CONFIG_DIM]);

impl<'de> Deserialize<'de> for Config {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Config, D::Error> {
        crate::serde_arrays::array(d).map(Config)
    }
}

impl Config {
    /// A configuration from chassis pose and joint angles `[[a_0, b_0], ..., [a_3, b_3]]`.
    pub fn new(x: f64, y: f64, theta: f64, joints: [[f64; 2]; NUM_LIMBS]) -> Config {
        let mut q = [0.0; CONFIG_DIM];
        q[0] = x;
        q[1] = y;
        q[2] = theta;
        for (i, j) in joints.iter().enumerate() {
            q[3 + 2 * i] = j[0];
            q[4 + 2 * i] = j[1];
        }
        Config(q)
    }

    /// Builds a configuration from a slice, checking its length and that every entry is finite.
    /// `context` and `field` name it in errors.
    pub fn from_slice(values: &[f64], context: &str, field: &str) -> Result<Config, ModelError> {
        if values.len() != CONFIG_DIM {
            return Err(ModelError::invalid(
                context,
                field,
                format!("a configuration has {CONFIG_DIM} numbers, got {}", values.len()),
            ));
        }
        if let Some(i) = values.iter().position(|v| !v.is_finite()) {
            return Err(ModelError::invalid(
                context,
                format!("{field}[{i}]"),
                format!("must be a finite number, got {}", values[i]),
            ));
        }
        // Positions within 10 km and angles within 10^4 rad: anything larger is a corrupted file, and would
        // lose all precision in the kinematics.
        if let Some(i) = values.iter().position(|v| v.abs() > 1e4) {
            return Err(ModelError::invalid(
                context,
                format!("{field}[{i}]"),
                format!("must be within +-10000 (m or rad), got {}", crate::error::show(values[i])),
            ));
        }
        let mut q = [0.0; CONFIG_DIM];
        q.copy_from_slice(values);
        Ok(Config(q))
    }

    /// Chassis x (m).
    pub fn x(&self) -> f64 {
        self.0[0]
    }
    /// Chassis y (m).
    pub fn y(&self) -> f64 {
        self.0[1]
    }
    /// Chassis orientation (rad).
    pub fn theta(&self) -> f64 {
        self.0[2]
    }
    /// Hip angle of limb `i` (rad).
    pub fn hip(&self, i: usize) -> f64 {
        self.0[3 + 2 * i]
    }
    /// Elbow angle of limb `i` (rad).
    pub fn elbow(&self, i: usize) -> f64 {
        self.0[4 + 2 * i]
    }
    /// Sets limb `i`'s joint angles.
    pub fn set_limb(&mut self, i: usize, hip: f64, elbow: f64) {
        self.0[3 + 2 * i] = hip;
        self.0[4 + 2 * i] = elbow;
    }
    /// Sets the chassis pose.
    pub fn set_chassis(&mut self, x: f64, y: f64, theta: f64) {
        self.0[0] = x;
        self.0[1] = y;
        self.0[2] = theta;
    }
    /// The coordinates as a slice.
    pub fn as_slice(&self) -> &[f64] {
        &self.0
    }
}
