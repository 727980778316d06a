//! # clamber-model
//!
//! The robot and the world it climbs, as fixed by clamber's docs/model.md: a planar four-limbed free-climbing
//! robot (LEMUR IIb by default) on an inclined wall of point holds. This crate is layer 1 of clamber; it
//! knows geometry and files, not physics (feasibility lives in `clamber-statics`).
//!
//! - [`Robot`]: chassis, limbs, masses, joint and torque limits ([`robot`]).
//! - [`Terrain`], [`Hold`]: incline, friction and holds ([`terrain`]).
//! - [`Stance`], [`LimbSet`]: which limb is on which hold; support sets ([`stance`]).
//! - [`Config`]: the 11 coordinates `(x, y, theta, a_0, b_0, ..., a_3, b_3)` ([`config`]).
//! - Forward and closed-form inverse kinematics, centre of mass ([`kinematics`]).
//! - [`Problem`]: a terrain, a robot, a start stance and a goal hold ([`problem`]).
//!
//! Files are RON or JSON, chosen by extension; every loader validates and returns a [`ModelError`] that
//! names the file, the field and the reason.
//!
//! ```
//! use clamber_model::{Branch, Config, Robot};
//!
//! let robot = Robot::lemur2b();
//! let q = Config::new(0.0, 0.0, 0.0, [[0.3, -0.8]; 4]);
//! // Put limb 2's hand back where forward kinematics says it is, on the other elbow branch.
//! let hand = robot.hand_position(&q, 2);
//! let (a, b) = robot.limb_ik(0.0, 0.0, 0.0, 2, hand, Branch::Positive).unwrap();
//! let mut q2 = q;
//! q2.set_limb(2, a, b);
//! assert!((robot.hand_position(&q2, 2) - hand).norm() < 1e-12);
//! assert!(b > 0.0);
//! ```

pub mod config;
pub mod error;
pub mod geometry;
pub mod io;
pub mod kinematics;
pub mod problem;
pub mod robot;
mod serde_arrays;
pub mod stance;
pub mod terrain;

pub use config::{CONFIG_DIM, Config};
pub use error::ModelError;
pub use kinematics::{Branch, IkError, LimbPoints, Pose, cross, sin_cos, turn, unit, wrap_angle};
pub use nalgebra::Vector2;
pub use problem::{Inline, Problem, ProblemSpec, StartSpec};
pub use robot::{GRAVITY, NUM_LIMBS, Robot, RobotSpec};
pub use stance::{LimbSet, Stance, first_regrasp};
pub use terrain::{Hold, HoldId, HoldSpec, Terrain, TerrainSpec};
