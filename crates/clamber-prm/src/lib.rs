//! # clamber-prm
//!
//! Layer 3 of clamber: sampling configurations in a stance's feasible space and in the transitions between
//! adjacent stances, and the one-step PRM planner that connects two configurations inside one stance.
//!
//! Not yet implemented: this crate exists so that the layering of the workspace is fixed. It has no API yet.
