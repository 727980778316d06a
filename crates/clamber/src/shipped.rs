//! The classifiers shipped with clamber, embedded in the library: `nn` (the default, 18-64-64-1 on 100,000
//! labels), `nn-large` (18-128-64-1 on 600,000 labels) and `svm`, all for LEMUR IIb on a 60-degree wall with
//! friction 0.5. `docs/learning.md` gives their accuracies and the commands that rebuild them.
//!
//! ```
//! let nn = clamber::shipped::load("nn").unwrap();
//! assert_eq!(nn.robot.name, "LEMUR IIb");
//! assert!(clamber::shipped::NAMES.contains(&"nn-large"));
//! ```

use crate::learn::{ModelFile, ModelFileError};

/// The shipped classifiers' names.
pub const NAMES: [&str; 3] = ["nn", "nn-large", "svm"];

const FILES: [(&str, &str); 3] = [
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
