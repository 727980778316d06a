//! # clamber-learn
//!
//! Layer 4 of clamber: predicting, in microseconds, whether the transition between a 3-hold stance and an
//! adjacent 4-hold stance is non-empty (the paper's classifier `Theta`).
//!
//! - [`encoding`]: the canonical 9-D encoding with the cyclic and mirror symmetries folded in.
//! - [`dataset`]: labelled training data: uniform then boundary-densifying generation, labels files.
//! - [`mlp`], [`svm`]: the classifiers, behind the [`Classifier`] trait ([`model`]), with checked
//!   hyper-parameters, files, and cross-validation; [`metrics`]: `eps+`, `eps-`, ROC, AUC.

// Numeric kernels index several parallel arrays at once; explicit indices read best there.
#![allow(clippy::needless_range_loop)]

pub mod dataset;
pub mod encoding;
pub mod features;
pub mod metrics;
pub mod mlp;
pub mod model;
pub mod pipeline;
pub mod registry;
pub mod svm;

pub use encoding::{Encoder, EncodingError, FEATURE_DIM, Features, Transition};
pub use features::{Body, FeatureMap, Input, Wall};
pub use metrics::Scores;
pub use mlp::{Mlp, MlpParams, ParamError};
pub use model::{
    BodyRange, Classifier, Evaluation, Model, ModelFile, ModelFileError, ModelParams, WallRange, cross_validate,
};
pub use svm::{Svm, SvmParams, pattern_search};
