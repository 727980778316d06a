//! What ships with clamber, embedded in the library so that no repository path is needed: the problems of
//! `fixtures/problems/` ([`problem`], [`PROBLEMS`]), LEMUR IIb ([`robot`]) and the classifiers, all for
//! LEMUR IIb ([`load`], [`NAMES`]):
//!
//! - `nn` (18-64-64-1 on 100,000 labels), `nn-large` (18-128-64-1 on 600,000 labels) and `svm`, each for a
//!   60-degree wall with friction 0.5, as in the paper; `nn` is the planner's default there;
//! - `nn-wall`, the planner's default on every other wall: wall-conditioned (incline and friction are
//!   inputs), trained on 96 walls spread over inclines of 30-90 degrees and frictions of 0.3-1.0;
//! - `nn-robot`, robot-conditioned: trained on 40 robots whose dimensions, masses and torque limits lie
//!   within 20% of LEMUR IIb's, each on its own wall, so it serves robots like LEMUR IIb that it never saw.
//!
//! `docs/learning.md` gives their accuracies and the commands that rebuild them.
//!
//! ```
//! let problem = clamber::shipped::problem("paper-1").unwrap();
//! assert_eq!(problem.robot.name(), "LEMUR IIb");
//! assert!(clamber::shipped::PROBLEMS.contains(&"wall-12m"));
//! let nn = clamber::shipped::load("nn").unwrap();
//! assert_eq!(nn.robot.name, "LEMUR IIb");
//! assert!(clamber::shipped::NAMES.contains(&"nn-large"));
//! let wall = clamber::shipped::load("nn-wall").unwrap();
//! assert_eq!(wall.walls.unwrap().incline_deg, [30.0, 90.0]);
//! let robots = clamber::shipped::load("nn-robot").unwrap();
//! assert_eq!(robots.robots.unwrap().link_lengths, [[0.16, 0.24], [0.16, 0.24]]);
//! ```

use crate::learn::{ModelFile, ModelFileError};
use crate::model::problem::{Inline, ProblemSpec};
use crate::model::{ModelError, Problem, Robot, RobotSpec, io};
use std::path::Path;

/// The shipped problems' names: the paper's four (`paper-1` .. `paper-4`), a demo, a problem that no plan
/// solves (`symmetric`), and walls of 3, 6 and 12 m.
pub const PROBLEMS: [&str; 9] =
    ["paper-1", "paper-2", "paper-3", "paper-4", "demo", "symmetric", "wall-3m", "wall-6m", "wall-12m"];

const PROBLEM_FILES: [(&str, &str); 9] = [
    ("paper-1", include_str!("../shipped/problems/paper-1.ron")),
    ("paper-2", include_str!("../shipped/problems/paper-2.ron")),
    ("paper-3", include_str!("../shipped/problems/paper-3.ron")),
    ("paper-4", include_str!("../shipped/problems/paper-4.ron")),
    ("demo", include_str!("../shipped/problems/demo.ron")),
    ("symmetric", include_str!("../shipped/problems/symmetric.ron")),
    ("wall-3m", include_str!("../shipped/problems/wall-3m.ron")),
    ("wall-6m", include_str!("../shipped/problems/wall-6m.ron")),
    ("wall-12m", include_str!("../shipped/problems/wall-12m.ron")),
];

/// LEMUR IIb's file, which the shipped problems name as `../robots/lemur2b.ron`.
const LEMUR: &str = include_str!("../shipped/robots/lemur2b.ron");

/// LEMUR IIb, the robot of the paper and of every shipped problem and classifier.
pub fn robot() -> Robot {
    let spec: RobotSpec = io::parse_str(LEMUR, io::Format::Ron, Path::new("shipped robot lemur2b.ron"))
        .expect("the shipped robot parses");
    Robot::from_spec(spec).expect("the shipped robot is valid")
}

/// The shipped problem's name that a command-line argument `path` stands for: `path` names no existing file,
/// and it has no extension or is a shipped problem's name. `None` means "read it as a file" (where a missing
/// file gets its own error). An extension-less name that is not shipped is returned too, so that
/// [`problem`] refuses it with the list of the shipped problems.
pub fn named(path: &Path) -> Option<&str> {
    if path.exists() {
        return None;
    }
    let name = path.to_str()?;
    (path.extension().is_none() || PROBLEMS.contains(&name)).then_some(name)
}

/// The shipped problem `name` (one of [`PROBLEMS`]), as `clamber::load_problem` would load its file from
/// `fixtures/problems/`; an error names the shipped problems for another name.
pub fn problem(name: &str) -> Result<Problem, ModelError> {
    let origin = format!("shipped problem `{name}`");
    let Some((_, text)) = PROBLEM_FILES.iter().find(|(n, _)| *n == name) else {
        return Err(ModelError::invalid(
            &origin,
            "name",
            format!("not a shipped problem (those are {})", PROBLEMS.join(", ")),
        ));
    };
    let mut spec: ProblemSpec = io::parse_str(text, io::Format::Ron, Path::new(&origin))?;
    if let Inline::Path(p) = &spec.robot {
        if !p.ends_with("lemur2b.ron") {
            return Err(ModelError::invalid(&origin, "robot", format!("`{p}` is not a shipped robot")));
        }
        spec.robot = Inline::Inline(robot().spec().clone());
    }
    let problem = Problem::from_spec(&spec, Path::new("."), &origin)?;
    crate::statics::validate_problem(&problem, &origin)?;
    Ok(problem)
}

/// The shipped classifiers' names.
pub const NAMES: [&str; 5] = ["nn", "nn-wall", "nn-robot", "nn-large", "svm"];

const FILES: [(&str, &str); 5] = [
    ("nn-wall", include_str!("../shipped/models/nn-wall.json")),
    ("nn-robot", include_str!("../shipped/models/nn-robot.json")),
    ("nn", include_str!("../shipped/models/nn.json")),
    ("nn-large", include_str!("../shipped/models/nn-large.json")),
    ("svm", include_str!("../shipped/models/svm.json")),
];

/// The shipped classifier `name` (one of [`NAMES`]), parsed and validated; `None` for another name.
pub fn get(name: &str) -> Option<Result<ModelFile, ModelFileError>> {
    FILES
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(n, text)| ModelFile::from_json(text, &format!("shipped classifier `{n}`")))
}

/// [`get`], with an error naming the shipped classifiers for an unknown name.
pub fn load(name: &str) -> Result<ModelFile, ModelFileError> {
    get(name).unwrap_or_else(|| {
        Err(ModelFileError::Invalid {
            path: name.to_owned(),
            message: format!("not a shipped classifier (those are {})", NAMES.join(", ")),
        })
    })
}

#[cfg(test)]
mod tests {
    /// Every shipped problem loads, equal to its file in `fixtures/problems/`.
    #[test]
    fn every_shipped_problem_equals_its_fixture() {
        for name in super::PROBLEMS {
            let shipped = super::problem(name).expect("loads");
            let file = format!("{}/../../fixtures/problems/{name}.ron", env!("CARGO_MANIFEST_DIR"));
            if std::path::Path::new(&file).exists() {
                assert_eq!(shipped.spec(), crate::load_problem(&file).unwrap().spec(), "{name}");
            }
        }
        let e = super::problem("paper-9").unwrap_err().to_string();
        assert!(e.contains("not a shipped problem") && e.contains("paper-1"), "{e}");
    }

    /// Every embedded model parses and passes validation, and is named as the list says.
    #[test]
    fn every_shipped_model_loads_under_its_name() {
        for name in super::NAMES {
            let m = super::load(name).expect("loads");
            assert_eq!(m.name, name);
        }
    }
}
