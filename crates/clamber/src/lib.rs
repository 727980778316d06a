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
//! | 5 | [`search`] | the stance graph and the Basic, Pruned, Fuzzy and Route multi-step planners |
//! | 6 | this crate | the library's face: [`plan_default`], [`classifier`], [`render`], [`verify`], [`shipped`] |
//! | 7 | `clamber-bench`, `clamber-cli` | the experiment harness; the `clamber` binary |
//!
//! Plan a shipped problem the way `clamber plan` does ([`plan_default`]: Route-MSP with the classifier chosen
//! for the robot and wall), verify the plan with every check `clamber verify` makes, and save it (this is
//! `examples/quickstart.rs`, and the README's program):
//!
//! ```no_run
//! pub fn main() -> Result<(), Box<dyn std::error::Error>> {
//!     let problem = clamber::shipped::problem("paper-1")?;
//!     let planned = clamber::plan_default(&problem)?;
//!     assert!(planned.found(), "{:?}", planned.result.status);
//!     let report = clamber::verify::verify_plan(&planned.file)?;
//!     println!("{} motions, {} waypoints verified", report.motions, report.waypoints);
//!     planned.save("plan.json")?;
//!     Ok(())
//! }
//! ```
//!
//! The parts, to plan otherwise: [`PlanJob`] and [`PlanOptions`] (every option of `clamber plan`),
//! [`classifier`] (which classifier serves a problem), [`search`] (the planners themselves, and
//! [`search::MultiStepPlanner`] for one of your own), [`render`] (pictures and the HTML player),
//! [`learn::pipeline`] (label, train, evaluate, register), [`shipped`] (problems, robot, classifiers).
//!
//! **Build profiles.** The planners are numerics-heavy: a dependent crate's debug build runs them many times
//! slower than release (`docs/performance.md`, "Debug builds"). Optimise the dependencies in debug builds, in the dependent's `Cargo.toml`:
//!
//! ```toml
//! [profile.dev.package."*"]
//! opt-level = 3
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
pub mod replan;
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

/// A problem file ([`load_problem`]; a plan file stands for the problem it records), or, where no file of
/// that name exists, a shipped problem by name ([`shipped::problem`]: `paper-1`, `wall-12m`). A name without
/// an extension that is neither is refused with the list of the shipped problems.
pub fn open_problem(name_or_path: impl AsRef<Path>) -> Result<model::Problem, model::ModelError> {
    let path = name_or_path.as_ref();
    match shipped::named(path) {
        Some(name) => shipped::problem(name),
        None => load_problem(path),
    }
}

/// The types most programs need.
pub mod prelude {
    pub use clamber_model::{
        Branch, Config, Hold, HoldId, LimbSet, ModelError, Problem, Robot, Stance, Terrain, Vector2,
    };
    pub use clamber_statics::{Failure, FailureCounts, StanceChecker, Statics, StaticsError};
}
