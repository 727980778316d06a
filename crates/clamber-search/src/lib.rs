//! # clamber-search
//!
//! Layer 5 of clamber: the stance graph (nodes are transitions, edges one-step motions) and the Basic,
//! Pruned and Fuzzy multi-step planners.
//!
//! Not yet implemented: this crate exists so that the layering of the workspace is fixed. It has no API yet.
