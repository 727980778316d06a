//! # clamber-learn
//!
//! Layer 4 of clamber: predicting, in microseconds, whether the transition between a 3-hold stance and an
//! adjacent 4-hold stance is non-empty (the paper's classifier `Theta`).
//!
//! - [`encoding`]: the canonical 9-D encoding with the cyclic and mirror symmetries folded in.

pub mod encoding;

pub use encoding::{Encoder, EncodingError, FEATURE_DIM, Features, Transition};
