//! The classifiers shipped with clamber, embedded in the library, all for LEMUR IIb:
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
//! let nn = clamber::shipped::load("nn").unwrap();
//! assert_eq!(nn.robot.name, "LEMUR IIb");
//! assert!(clamber::shipped::NAMES.contains(&"nn-large"));
//! let wall = clamber::shipped::load("nn-wall").unwrap();
//! assert_eq!(wall.walls.unwrap().incline_deg, [30.0, 90.0]);
//! let robots = clamber::shipped::load("nn-robot").unwrap();
//! assert_eq!(robots.robots.unwrap().link_lengths, [[0.16, 0.24], [0.16, 0.24]]);
//! ```

use crate::learn::{ModelFile, ModelFileError};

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
    /// Every embedded model parses and passes validation, and is named as the list says.
    #[test]
    fn every_shipped_model_loads_under_its_name() {
        for name in super::NAMES {
            let m = super::load(name).expect("loads");
            assert_eq!(m.name, name);
        }
    }
}
