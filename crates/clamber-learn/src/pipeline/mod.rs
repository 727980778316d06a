//! The learning pipeline, from a robot to a registered classifier, as `clamber data`, `clamber train`,
//! `clamber eval` and `clamber learn` run it:
//!
//! | step | file | what |
//! |---|---|---|
//! | label | `labelling.rs` | [`LabelRun`]: one labelling run into a resumable partial file, cancellable, sharded |
//! | sweep | `sweeps.rs` | [`Sweep`]: one run per wall (or robot) of a sweep, each in its own file, resumable |
//! | read | `label_sets.rs` | [`LabelSets`]: labels files (or directories of them) as training examples |
//! | train | `training.rs` | [`TrainSpec`]: cross-validate, fit and assemble a [`ModelFile`](crate::ModelFile) |
//! | evaluate | `evaluation.rs` | [`evaluate`]: a model's scores on labels, file by file, and its ROC curve |
//! | learn | `learning.rs` | [`LearnSpec`]: label (resumably), train, evaluate and register, in one call |
//!
//! Long steps report through a [`Report`]; every random choice comes from the seeds given; output files are
//! written atomically, replacing an existing file only as [`OnExisting`](clamber_model::io::OnExisting) says.

mod evaluation;
mod label_sets;
mod labelling;
mod learning;
mod sweeps;
mod training;

pub use evaluation::{EvalReport, FileScores, evaluate};
pub use label_sets::{LabelSets, expand_labels};
pub use labelling::{LabelOutcome, LabelRun, default_block_size, partial_path};
pub use learning::{LearnSpec, Learned};
pub use sweeps::{Sweep, SweepKind, robot_file, wall_file, wall_ranges};
pub use training::{ModelKind, TrainSpec, Trained};

/// Why a step of the pipeline could not be done.
#[derive(Debug, thiserror::Error)]
pub enum PipelineError {
    /// An option out of its range, or options that do not go together: the option, and why.
    #[error("{0}")]
    Options(String),
    /// Labels files that cannot be used as given.
    #[error("{0}")]
    Labels(String),
    /// A labels file could not be read or written.
    #[error("{0}")]
    Data(crate::dataset::DataError),
    /// A model could not be trained, written or registered.
    #[error("{0}")]
    Model(String),
    /// A robot file could not be read.
    #[error("{0}")]
    Robot(clamber_model::ModelError),
}

impl From<crate::dataset::DataError> for PipelineError {
    fn from(e: crate::dataset::DataError) -> PipelineError {
        PipelineError::Data(e)
    }
}

impl From<clamber_model::ModelError> for PipelineError {
    fn from(e: clamber_model::ModelError) -> PipelineError {
        PipelineError::Robot(e)
    }
}

/// Where the pipeline tells of its progress: lines for the user, and the start and end of long steps (a
/// command line shows a spinner). Every method does nothing by default.
pub trait Report {
    /// A line for the user.
    fn say(&mut self, _line: &str) {}
    /// A long step begins.
    fn begin(&mut self, _what: &str) {}
    /// The long step ended.
    fn end(&mut self) {}
}

/// A [`Report`] that drops everything.
pub struct Quiet;

impl Report for Quiet {}
