//! # clamber-statics
//!
//! Is this configuration physically possible? Layer 2 of clamber answers docs/model.md section 4 for a
//! configuration at a stance with a support set: joint limits, hands on holds, no self-collision, and
//! frictional static equilibrium within the joints' torque limits.
//!
//! - [`Statics`]: a robot on a terrain, with a thread-safe cache of support strips; [`Statics::checker`]
//!   gives a [`StanceChecker`] for one stance and support set, whose [`check`](StanceChecker::check) runs
//!   the tests cheapest first and reports the first that failed ([`Failure`]; count them with
//!   [`FailureCounts`]).
//! - [`limits`], [`collision`]: the geometric tests.
//! - [`equilibrium`]: the contact LP; the torque-free [`Strip`](equilibrium::Strip) (exact without torque
//!   limits, a cheap necessary test with them); the clarabel [`reference`](equilibrium::reference); and the
//!   dedicated simplex [`fast`](equilibrium::fast) used on the hot path.
//!
//! ```
//! use clamber_model::{Config, HoldSpec, HoldId, Robot, Stance, Terrain, TerrainSpec};
//! use clamber_statics::Statics;
//!
//! let robot = Robot::lemur2b();
//! // Put a hold under each hand of a symmetric pose, all ledges facing up the slope.
//! let q = Config::new(0.0, 0.0, 0.0, [[0.3, -0.6]; 4]);
//! let holds = (0..4)
//!     .map(|i| {
//!         let h = robot.hand_position(&q, i);
//!         HoldSpec { id: HoldId(i as u32), x: h.x, y: h.y, normal_deg: 90.0 }
//!     })
//!     .collect();
//! let terrain = Terrain::from_spec(&TerrainSpec { incline_deg: 60.0, friction: 0.5, holds }).unwrap();
//! let statics = Statics::new(robot, terrain);
//! let stance = Stance::new([Some(0), Some(1), Some(2), Some(3)]);
//! assert_eq!(statics.check(&q, stance).unwrap(), Ok(()));
//! ```

pub mod collision;
pub mod equilibrium;
pub mod feasibility;
pub mod limits;
mod problem;

pub use collision::Collision;
pub use feasibility::{
    CONTACT_TOL, EquilibriumSolver, Failure, FailureCounts, StanceChecker, Statics, StaticsError, Test,
};
pub use limits::Joint;
pub use problem::validate_problem;
