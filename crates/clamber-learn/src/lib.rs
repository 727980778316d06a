//! # clamber-learn
//!
//! Layer 4 of clamber: the canonical 9-D encoding of a transition, training-data generation, and the
//! classifiers (SVM, neural network) that predict whether a transition is non-empty.
//!
//! Not yet implemented: this crate exists so that the layering of the workspace is fixed. It has no API yet.
