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
//! Plan a shipped problem with Fuzzy-MSP and the shipped classifier, then verify the plan independently:
//!
//! ```
//! use clamber::prelude::*;
//! use clamber::search::{plan, MspSettings, PlanFile, PlanStatus, Planner, Posterior, TransitionClassifier};
//!
//! let fixtures = concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures");
//! let problem = clamber::load_problem(format!("{fixtures}/problems/paper-4.ron")).unwrap();
//! let model = clamber::learn::ModelFile::load(format!("{fixtures}/models/nn.json").as_ref()).unwrap();
//! let classifier = TransitionClassifier::from_file(&model, &problem.robot, &problem.terrain).unwrap();
//! let planner = Planner::Fuzzy(&classifier, Posterior::Binary);
//! let result = plan(&problem, planner, &MspSettings::default(), 1).unwrap();
//! assert_eq!(result.status, PlanStatus::Found);
//! let info = clamber::search::PlannerInfo::new(&planner, 1, &MspSettings::default());
//! let file = PlanFile::new(problem.spec(), info, &result);
//! clamber::verify::verify(&file, clamber::statics::EquilibriumSolver::Fast).unwrap();
//! ```

#[doc(inline)]
pub use clamber_learn as learn;
#[doc(inline)]
pub use clamber_model as model;
#[doc(inline)]
pub use clamber_prm as prm;
#[doc(inline)]
pub use clamber_search as search;
#[doc(inline)]
pub use clamber_statics as statics;

pub mod classifier;
pub mod render;
pub mod run;
pub mod shipped;
pub mod verify;

pub use run::{PlanJob, PlanOptions, Planned, RunError, plan_default};

use std::path::Path;

/// Loads a problem file and checks it completely: everything `Problem::load` validates, plus the
/// feasibility of the start configuration at the start stance.
pub fn load_problem(path: impl AsRef<Path>) -> Result<model::Problem, model::ModelError> {
    let path = path.as_ref();
    let problem = model::Problem::load(path)?;
    statics::validate_problem(&problem, &path.display().to_string())?;
    Ok(problem)
}

/// A problem file ([`load_problem`]), or, where no file of that name exists, a shipped problem by name
/// ([`shipped::problem`]: `paper-1`, `wall-12m`).
pub fn open_problem(name_or_path: impl AsRef<Path>) -> Result<model::Problem, model::ModelError> {
    let path = name_or_path.as_ref();
    match path.to_str() {
        Some(name) if !path.exists() && shipped::PROBLEMS.contains(&name) => shipped::problem(name),
        _ => load_problem(path),
    }
}

/// The types most programs need.
pub mod prelude {
    pub use clamber_model::{
        Branch, Config, Hold, HoldId, LimbSet, ModelError, Problem, Robot, Stance, Terrain, Vector2,
    };
    pub use clamber_statics::{Failure, FailureCounts, StanceChecker, Statics, StaticsError};
}
