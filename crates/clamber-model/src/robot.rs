//! The robot: a circular chassis with four identical two-link planar limbs (docs/model.md section 2).

use crate::error::{bounded, finite, positive_at_most};
use crate::{ModelError, io};
use nalgebra::Vector2;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Number of limbs of every robot clamber models.
pub const NUM_LIMBS: usize = 4;

/// Plausibility bounds of a robot file, so that every later computation stays finite: a length is at most
/// 100 m, a mass at most 1e6 kg, a torque limit at most 1e9 N m, an angle within +-720 degrees.
pub mod bounds {
    /// Largest chassis radius, link length or link radius (m).
    pub const MAX_LENGTH_M: f64 = 100.0;
    /// Largest chassis or link mass (kg).
    pub const MAX_MASS_KG: f64 = 1e6;
    /// Largest torque limit (N m).
    pub const MAX_TORQUE_NM: f64 = 1e9;
    /// Largest magnitude of a hip angle or joint limit (degrees).
    pub const MAX_ANGLE_DEG: f64 = 720.0;
}

/// Standard gravity, m/s^2.
pub const GRAVITY: f64 = 9.81;

/// A robot as written in a file: the fields of docs/model.md section 2, angles in degrees.
///
/// Convert to a validated [`Robot`] with [`Robot::from_spec`] (or `Robot::try_from`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotSpec {
    /// Display name, e.g. `"LEMUR IIb"`.
    pub name: String,
    /// Chassis radius (m): the hips lie on this circle, which is also the chassis collision disc.
    pub chassis_radius: f64,
    /// Where each limb's hip sits on the chassis, in the chassis frame (degrees).
    #[serde(deserialize_with = "crate::serde_arrays::array")]
    pub hip_angles_deg: [f64; NUM_LIMBS],
    /// `[L1, L2]`: hip-to-elbow and elbow-to-hand lengths (m).
    #[serde(deserialize_with = "crate::serde_arrays::array")]
    pub link_lengths: [f64; 2],
    /// Radius of the link capsules (m).
    pub link_radius: f64,
    /// `[min, max]` hip angle, measured from the radial direction of the hip (degrees).
    #[serde(deserialize_with = "crate::serde_arrays::array")]
    pub hip_limits_deg: [f64; 2],
    /// `[min, max]` elbow angle relative to link 1; 0 is a stretched limb (degrees).
    #[serde(deserialize_with = "crate::serde_arrays::array")]
    pub elbow_limits_deg: [f64; 2],
    /// Chassis mass (kg), at the chassis centre.
    pub chassis_mass: f64,
    /// Mass of each link (kg), at the link's midpoint.
    pub link_mass: f64,
    /// `[hip, elbow]` largest torque each joint can exert (N m); absent means unlimited.
    #[serde(default, skip_serializing_if = "Option::is_none", deserialize_with = "crate::serde_arrays::option_array")]
    pub torque_limits: Option<[f64; 2]>,
}

impl RobotSpec {
    /// The fields in which `other` differs from this robot, alphabetically, each as `(field, this robot's
    /// value, other's value)` in the file syntax: what a message about "another robot" should say, when the two
    /// may even share a name.
    pub fn differences(&self, other: &RobotSpec) -> Vec<(String, String, String)> {
        let (a, b) = (serde_json::to_value(self), serde_json::to_value(other));
        let (Ok(serde_json::Value::Object(a)), Ok(serde_json::Value::Object(b))) = (a, b) else { return Vec::new() };
        a.iter()
            .filter(|(k, v)| b.get(*k) != Some(*v))
            .map(|(k, v)| (k.clone(), v.to_string(), b.get(k).unwrap_or(&serde_json::Value::Null).to_string()))
            .collect()
    }
}

/// A validated robot model, angles in radians.
///
/// ```
/// let robot = clamber_model::Robot::lemur2b();
/// assert_eq!(robot.name(), "LEMUR IIb");
/// assert!((robot.total_mass() - 7.0).abs() < 1e-12);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Robot {
    spec: RobotSpec,
    hip_angles: [f64; NUM_LIMBS],
    hip_limits: [f64; 2],
    elbow_limits: [f64; 2],
    /// `hip_chords[a][b]`: the distance between the hips of limbs `a` and `b` (see [`Robot::hip_chord`]).
    hip_chords: [[f64; NUM_LIMBS]; NUM_LIMBS],
    /// The hip limits' middle `m` and half-width `w` as `[cos m, sin m, cos w, sin w]` (see
    /// [`Robot::limb_ik_in_hip_range`]).
    hip_window: [f64; 4],
    /// `u(psi_i)`: each hip's direction in the chassis frame (see [`Robot::hip_direction`]).
    hip_dirs: [Vector2<f64>; NUM_LIMBS],
}

impl Robot {
    /// The LEMUR IIb robot of docs/model.md section 2 (the same values as `fixtures/robots/lemur2b.ron`).
    pub fn lemur2b() -> Robot {
        Robot::from_spec(RobotSpec {
            name: "LEMUR IIb".into(),
            chassis_radius: 0.15,
            hip_angles_deg: [45.0, 135.0, 225.0, 315.0],
            link_lengths: [0.20, 0.20],
            link_radius: 0.02,
            hip_limits_deg: [-90.0, 90.0],
            elbow_limits_deg: [-150.0, 150.0],
            chassis_mass: 4.6,
            link_mass: 0.3,
            torque_limits: Some([8.0, 8.0]),
        })
        .expect("the built-in LEMUR IIb model is valid")
    }

    /// Validates a [`RobotSpec`].
    ///
    /// Rejects non-finite numbers, non-positive lengths, radii, masses and torque limits, limits with
    /// `min > max`, and values beyond the plausibility [`bounds`]. The error names the field.
    pub fn from_spec(spec: RobotSpec) -> Result<Robot, ModelError> {
        use bounds::*;
        const CTX: &str = "robot";
        if spec.name.len() > 1000 {
            return Err(ModelError::invalid(CTX, "name", "must be at most 1000 bytes"));
        }
        positive_at_most(CTX, "chassis_radius", spec.chassis_radius, MAX_LENGTH_M, "m")?;
        for (i, &l) in spec.link_lengths.iter().enumerate() {
            positive_at_most(CTX, &format!("link_lengths[{i}]"), l, MAX_LENGTH_M, "m")?;
        }
        positive_at_most(CTX, "link_radius", spec.link_radius, MAX_LENGTH_M, "m")?;
        positive_at_most(CTX, "chassis_mass", spec.chassis_mass, MAX_MASS_KG, "kg")?;
        // A massless link is physically meaningful (and handy in tests); a negative one is not.
        finite(CTX, "link_mass", spec.link_mass)?;
        if !(0.0..=MAX_MASS_KG).contains(&spec.link_mass) {
            return Err(ModelError::invalid(
                CTX,
                "link_mass",
                format!("must be in [0, {MAX_MASS_KG}] kg, got {}", crate::error::show(spec.link_mass)),
            ));
        }
        for (i, &h) in spec.hip_angles_deg.iter().enumerate() {
            bounded(CTX, &format!("hip_angles_deg[{i}]"), h, MAX_ANGLE_DEG, "degrees")?;
        }
        for (name, lim) in [("hip_limits_deg", spec.hip_limits_deg), ("elbow_limits_deg", spec.elbow_limits_deg)] {
            bounded(CTX, &format!("{name}[0]"), lim[0], MAX_ANGLE_DEG, "degrees")?;
            bounded(CTX, &format!("{name}[1]"), lim[1], MAX_ANGLE_DEG, "degrees")?;
            if lim[0] > lim[1] {
                return Err(ModelError::invalid(CTX, name, format!("min {} is greater than max {}", lim[0], lim[1])));
            }
        }
        if let Some(t) = spec.torque_limits {
            positive_at_most(CTX, "torque_limits[0]", t[0], MAX_TORQUE_NM, "N m")?;
            positive_at_most(CTX, "torque_limits[1]", t[1], MAX_TORQUE_NM, "N m")?;
        }
        let rad = |d: [f64; 2]| [d[0].to_radians(), d[1].to_radians()];
        let hip_angles = spec.hip_angles_deg.map(f64::to_radians);
        let hip_chords = std::array::from_fn(|a| {
            std::array::from_fn(|b| 2.0 * spec.chassis_radius * ((hip_angles[a] - hip_angles[b]) / 2.0).sin().abs())
        });
        let [hlo, hhi] = rad(spec.hip_limits_deg);
        let (m, w) = ((hlo + hhi) / 2.0, (hhi - hlo) / 2.0);
        Ok(Robot {
            hip_dirs: hip_angles.map(crate::geometry::unit),
            hip_angles,
            hip_chords,
            hip_window: [m.cos(), m.sin(), w.cos(), w.sin()],
            hip_limits: rad(spec.hip_limits_deg),
            elbow_limits: rad(spec.elbow_limits_deg),
            spec,
        })
    }

    /// Loads and validates a robot file (`.ron` or `.json`).
    pub fn load(path: impl AsRef<Path>) -> Result<Robot, ModelError> {
        let path = path.as_ref();
        let spec: RobotSpec = io::read_file(path)?;
        Robot::from_spec(spec).map_err(|e| e.in_file(path, ""))
    }

    /// The file representation (degrees), e.g. to write the robot inline into a plan.
    pub fn spec(&self) -> &RobotSpec {
        &self.spec
    }
    /// Display name.
    pub fn name(&self) -> &str {
        &self.spec.name
    }
    /// Chassis radius `R` (m).
    pub fn chassis_radius(&self) -> f64 {
        self.spec.chassis_radius
    }
    /// Hip angle `psi_i` of each limb in the chassis frame (rad).
    pub fn hip_angles(&self) -> &[f64; NUM_LIMBS] {
        &self.hip_angles
    }
    /// The distance between the hips of limbs `a` and `b` (m), `2 R |sin((psi_a - psi_b) / 2)|`, whatever the
    /// chassis pose; computed once with the robot, for the planners' reach tests that ask it per candidate hold.
    /// Panics if a limb index is not below [`NUM_LIMBS`].
    pub fn hip_chord(&self, a: usize, b: usize) -> f64 {
        self.hip_chords[a][b]
    }
    /// Limb `i`'s hip direction in the chassis frame, `u(psi_i) = (cos psi_i, sin psi_i)`, computed once with
    /// the robot: the kinematics turn it by the chassis heading instead of taking a sine and cosine of
    /// `theta + psi_i` per limb. Panics if `i` is not below [`NUM_LIMBS`].
    pub fn hip_direction(&self, i: usize) -> Vector2<f64> {
        self.hip_dirs[i]
    }
    /// `[cos m, sin m, cos w, sin w]` of the hip limits' middle `m` and half-width `w`.
    pub(crate) fn hip_window(&self) -> [f64; 4] {
        self.hip_window
    }
    /// Link lengths `[L1, L2]` (m).
    pub fn link_lengths(&self) -> [f64; 2] {
        self.spec.link_lengths
    }
    /// Link capsule radius (m).
    pub fn link_radius(&self) -> f64 {
        self.spec.link_radius
    }
    /// `[min, max]` hip angle (rad).
    pub fn hip_limits(&self) -> [f64; 2] {
        self.hip_limits
    }
    /// `[min, max]` elbow angle (rad).
    pub fn elbow_limits(&self) -> [f64; 2] {
        self.elbow_limits
    }
    /// Chassis mass (kg).
    pub fn chassis_mass(&self) -> f64 {
        self.spec.chassis_mass
    }
    /// Mass of one link (kg).
    pub fn link_mass(&self) -> f64 {
        self.spec.link_mass
    }
    /// Total mass: chassis plus eight links (kg).
    pub fn total_mass(&self) -> f64 {
        self.spec.chassis_mass + 2.0 * NUM_LIMBS as f64 * self.spec.link_mass
    }
    /// `[hip, elbow]` torque limits (N m), if the robot has any.
    pub fn torque_limits(&self) -> Option<[f64; 2]> {
        self.spec.torque_limits
    }
    /// Longest reach from a hip, `L1 + L2`.
    pub fn max_reach(&self) -> f64 {
        self.spec.link_lengths[0] + self.spec.link_lengths[1]
    }
    /// Shortest reach from a hip, `|L1 - L2|`, ignoring elbow limits.
    pub fn min_reach(&self) -> f64 {
        (self.spec.link_lengths[0] - self.spec.link_lengths[1]).abs()
    }

    /// Whether the limbs are identical and evenly spaced, so that cyclic relabelling is a symmetry.
    pub fn is_cyclically_symmetric(&self) -> bool {
        let step = std::f64::consts::TAU / NUM_LIMBS as f64;
        (1..NUM_LIMBS).all(|i| {
            let d = crate::geometry::wrap_angle(self.hip_angles[i] - self.hip_angles[0] - step * i as f64);
            d.abs() < 1e-9
        })
    }

    /// Whether the left-right mirror `x -> -x` maps the robot onto itself (hip angles symmetric about the
    /// vertical axis and symmetric joint limits), so that mirroring a stance preserves feasibility.
    pub fn is_mirror_symmetric(&self) -> bool {
        let sym = |l: [f64; 2]| (l[0] + l[1]).abs() < 1e-12;
        let hips_ok = self.hip_angles.iter().all(|&h| {
            let m = std::f64::consts::PI - h;
            self.hip_angles.iter().any(|&o| crate::geometry::wrap_angle(o - m).abs() < 1e-9)
        });
        hips_ok && sym(self.hip_limits) && sym(self.elbow_limits)
    }
}

impl TryFrom<RobotSpec> for Robot {
    type Error = ModelError;
    fn try_from(spec: RobotSpec) -> Result<Robot, ModelError> {
        Robot::from_spec(spec)
    }
}

impl Serialize for Robot {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        self.spec.serialize(s)
    }
}

impl<'de> Deserialize<'de> for Robot {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Robot, D::Error> {
        Robot::from_spec(RobotSpec::deserialize(d)?).map_err(serde::de::Error::custom)
    }
}
