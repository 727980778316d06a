//! Which classifier serves a problem: the choice `clamber plan` makes when none is named, and loading one by
//! name or file.
//!
//! When none is named ([`default_for`]): for LEMUR IIb, the shipped `nn` on the wall it was trained for (60
//! degrees, friction 0.5: the paper's problems), else the wall-conditioned `nn-wall`; for another robot, the
//! classifier registered for it (`clamber learn`; the closest physics), else the shipped robot-conditioned
//! `nn-robot` when the robot lies in its range, else none (plan with Basic-MSP).
//!
//! ```
//! let problem = clamber::shipped::problem("wall-3m").unwrap();
//! let choice = clamber::classifier::default_for(&problem).unwrap().expect("LEMUR IIb has one");
//! assert_eq!(choice.source, "nn");
//! ```

use crate::learn::{ModelFile, ModelFileError};
use crate::model::Problem;
use crate::search::{ClassifierError, TransitionClassifier};
use std::path::Path;

/// The shipped classifier used when none is named, for LEMUR IIb on the wall it was trained for.
pub const DEFAULT_CLASSIFIER: &str = "nn";

/// The shipped classifier used when none is named, for LEMUR IIb on any other wall: the wall-conditioned
/// `nn-wall` (inclines 30-90 degrees, frictions 0.3-1.0).
pub const WALL_CLASSIFIER: &str = "nn-wall";

/// The shipped robot-conditioned classifier, for robots like LEMUR IIb with other dimensions, masses and
/// torque limits.
pub const ROBOT_CLASSIFIER: &str = "nn-robot";

/// Why no classifier could be had.
#[derive(Debug, thiserror::Error)]
pub enum ChoiceError {
    /// A name that is neither a shipped classifier nor a file.
    #[error("classifier `{0}`: neither a shipped classifier ({names}) nor a file", names = crate::shipped::NAMES.join(", "))]
    Unknown(String),
    /// The model file could not be read.
    #[error("{0}")]
    Model(ModelFileError),
    /// A classifier named for a robot it cannot serve.
    #[error(
        "{error}; for robot `{robot}`, make a classifier with `clamber learn ROBOT.ron`, or plan without one \
         (the basic-msp planner)"
    )]
    OtherRobot {
        /// Why it cannot serve the robot.
        error: ClassifierError,
        /// The problem's robot.
        robot: String,
    },
    /// The classifier cannot serve the problem.
    #[error("{0}")]
    Classifier(ClassifierError),
}

/// A classifier chosen for a problem.
#[derive(Debug)]
pub struct Choice {
    /// The classifier, wrapped for the problem's robot and wall.
    pub classifier: TransitionClassifier,
    /// Where it came from: a shipped name, a model file's path, or a registered model's path.
    pub source: String,
    /// What the user should know: a classifier trained for other physics, the registered one used.
    pub notes: Vec<String>,
}

/// Loads a shipped classifier by name, or a model file.
pub fn load_model(name_or_path: &str) -> Result<ModelFile, ChoiceError> {
    if let Some(file) = crate::shipped::get(name_or_path) {
        return file.map_err(ChoiceError::Model);
    }
    let p = Path::new(name_or_path);
    if !p.exists() {
        return Err(ChoiceError::Unknown(name_or_path.to_owned()));
    }
    ModelFile::load(p).map_err(ChoiceError::Model)
}

/// Wraps model `file` for `problem`, with a note when it was trained for other physics. `named`: the user
/// asked for this model, so one for another robot is an error that says what to do.
pub fn wrap(file: &ModelFile, problem: &Problem, named: bool, source: &str) -> Result<Choice, ChoiceError> {
    let mut notes = Vec::new();
    if let Some(m) = file.robot_mismatch(problem.robot.spec()) {
        notes.push(format!(
            "warning: {m}; its predictions describe other robots. Make a classifier for this robot with \
             `clamber learn ROBOT.ron`"
        ));
    }
    if let Some(m) = file.physics_mismatch(&problem.terrain) {
        notes.push(format!(
            "warning: {m}; its predictions describe other physics. Make a classifier for this wall with \
             `clamber learn ROBOT.ron --incline {:.1} --friction {}` (the robot's file; LEMUR IIb's is \
             fixtures/robots/lemur2b.ron)",
            problem.terrain.incline().to_degrees(),
            problem.terrain.friction()
        ));
    }
    let classifier = TransitionClassifier::from_file(file, &problem.robot, &problem.terrain).map_err(|error| {
        if named {
            ChoiceError::OtherRobot { error, robot: problem.robot.name().to_owned() }
        } else {
            ChoiceError::Classifier(error)
        }
    })?;
    Ok(Choice { classifier, source: source.to_owned(), notes })
}

/// The classifier named `name_or_path` (shipped, or a model file), for `problem`.
pub fn named(name_or_path: &str, problem: &Problem) -> Result<Choice, ChoiceError> {
    wrap(&load_model(name_or_path)?, problem, true, name_or_path)
}

/// The classifier used when none is named (see the [module documentation](self)), or `None` for a robot that
/// no shipped or registered classifier serves.
pub fn default_for(problem: &Problem) -> Result<Option<Choice>, ChoiceError> {
    let exact = load_model(DEFAULT_CLASSIFIER)?;
    if &exact.robot == problem.robot.spec() {
        if exact.physics_mismatch(&problem.terrain).is_none() {
            return wrap(&exact, problem, false, DEFAULT_CLASSIFIER).map(Some);
        }
        return wrap(&load_model(WALL_CLASSIFIER)?, problem, false, WALL_CLASSIFIER).map(Some);
    }
    let incline = problem.terrain.incline().to_degrees();
    if let Some((path, file)) = crate::learn::registry::find(problem.robot.spec(), incline, problem.terrain.friction())
    {
        let mut choice = wrap(&file, problem, false, &path.display().to_string())?;
        let note = format!("using the classifier registered for robot `{}`: {}", problem.robot.name(), path.display());
        choice.notes.insert(0, note);
        return Ok(Some(choice));
    }
    let file = load_model(ROBOT_CLASSIFIER)?;
    if file.serves(problem.robot.spec()).is_ok() && file.robot_mismatch(problem.robot.spec()).is_none() {
        let mut choice = wrap(&file, problem, false, ROBOT_CLASSIFIER)?;
        choice.notes.insert(
            0,
            format!(
                "using the shipped robot-conditioned classifier `{ROBOT_CLASSIFIER}` for robot `{}` (it lies in the \
                 range of robots that classifier was trained on)",
                problem.robot.name()
            ),
        );
        return Ok(Some(choice));
    }
    Ok(None)
}

/// What to tell a user whose robot no classifier serves.
pub fn none_note(problem: &Problem) -> String {
    format!(
        "warning: no classifier for robot `{}` (the shipped ones serve LEMUR IIb, and robots with its hip angles, \
         link radius and joint limits whose dimensions, masses and torque limits lie within 20% of its own): \
         planning with basic-msp; `clamber learn ROBOT.ron` makes and registers one",
        problem.robot.name()
    )
}
