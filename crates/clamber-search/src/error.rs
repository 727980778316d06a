//! [`PlanError`]: why a run could not start.
//!
//! Each variant's message includes its cause, and [`std::error::Error::source`] is `None`: a reporter that
//! walks the chain prints every cause once.

use crate::predictor::ClassifierError;
use crate::settings::SettingsError;

/// Why a run could not start (never why a plan was not found: that is a [`PlanStatus`](crate::PlanStatus)).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlanError {
    /// Invalid settings: the field, the rule and the value given.
    #[error("invalid planner settings: {0}")]
    Settings(SettingsError),
    /// The classifier cannot serve this problem.
    #[error("{0}")]
    Classifier(ClassifierError),
    /// The start stance does not have four holds.
    #[error("problem: the start stance must have 4 holds")]
    StartStance,
    /// The start stance's support could not be set up.
    #[error("problem: {0}")]
    Statics(clamber_statics::StaticsError),
    /// The problem's start configuration fails a feasibility test.
    #[error("problem: the start configuration is infeasible: {0}")]
    InfeasibleStart(clamber_statics::Failure),
}

impl From<SettingsError> for PlanError {
    fn from(e: SettingsError) -> PlanError {
        PlanError::Settings(e)
    }
}

impl From<ClassifierError> for PlanError {
    fn from(e: ClassifierError) -> PlanError {
        PlanError::Classifier(e)
    }
}

impl From<clamber_statics::StaticsError> for PlanError {
    fn from(e: clamber_statics::StaticsError) -> PlanError {
        PlanError::Statics(e)
    }
}
