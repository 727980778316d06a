//! # clamber
//!
//! Learning-assisted multi-step motion planning for legged climbing robots, after Hauser, Bretl and
//! Latombe, *Learning-Assisted Multi-Step Planning* (ICRA 2005). This umbrella crate re-exports clamber's
//! stable API; depend on it rather than on the layer crates.
//!
//! | layer | crate | what it does |
//! |---|---|---|
//! | 1 | [`model`] | robot, terrain, holds, stances, configurations, kinematics, file loading |
//! | 2 | [`statics`] | joint limits, collision, frictional equilibrium within torque limits |
//! | 3 | [`prm`] | transition sampling and the one-step PRM planner |
//! | 4 | [`learn`] | the transition encoding, training data, classifiers |
//! | 5 | [`search`] | the stance graph and the Basic, Pruned and Fuzzy multi-step planners |
//!
//! ```
//! use clamber::prelude::*;
//!
//! let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures/problems/demo.ron");
//! let problem = clamber::load_problem(path).unwrap();
//! let statics = Statics::new(problem.robot.clone(), problem.terrain.clone());
//! let q = problem.start_config.unwrap();
//! let checker = statics.checker(problem.start_stance, problem.start_stance.limbs()).unwrap();
//! assert_eq!(checker.check(&q), Ok(()));
//! // Release limb 0: can the other three hold the robot in this configuration?
//! let three = statics.checker(problem.start_stance, problem.start_stance.limbs().without(0)).unwrap();
//! println!("3-hold support: {:?}", three.check(&q));
//! ```

pub use clamber_learn as learn;
pub use clamber_model as model;
pub use clamber_prm as prm;
pub use clamber_search as search;
pub use clamber_statics as statics;

pub mod verify;

use std::path::Path;

/// Loads a problem file and checks it completely: everything `Problem::load` validates, plus the
/// feasibility of the start configuration at the start stance.
pub fn load_problem(path: impl AsRef<Path>) -> Result<model::Problem, model::ModelError> {
    let path = path.as_ref();
    let problem = model::Problem::load(path)?;
    statics::validate_problem(&problem, &path.display().to_string())?;
    Ok(problem)
}

/// The types most programs need.
pub mod prelude {
    pub use clamber_model::{
        Branch, Config, Hold, HoldId, LimbSet, ModelError, Problem, Robot, Stance, Terrain, Vector2,
    };
    pub use clamber_statics::{Failure, FailureCounts, StanceChecker, Statics, StaticsError};
}
