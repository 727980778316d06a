//! # clamber-search
//!
//! Layer 5 of clamber: multi-step planning (the paper's sections III and V). The search graph's nodes are
//! *transitions* between a 4-hold stance and one of its 3-hold sub-stances, indexed by a witness configuration
//! once sampled; its edges are one-step motions, planned by the PRM of `clamber-prm`.
//!
//! - [`Planner::Basic`]: lazy breadth-first search that samples every transition it meets with a low budget
//!   (Basic-MSP).
//! - [`Planner::Pruned`]: breadth-first search over transitions the classifier predicts feasible; sampling
//!   (high budget) only along candidate paths (Pruned-MSP).
//! - [`Planner::Fuzzy`]: uniform-cost search on `-sum ln P(T)` with `P` from the classifier, sampling along
//!   candidate paths, lowest-cost predecessors repaired incrementally when nodes and edges fail (Fuzzy-MSP).
//!
//! [`plan`] runs any of them and returns a [`PlanResult`] with the motions, status and the counters of
//! docs/formats.md's plan file.

pub mod generate;
pub mod graph;
pub mod planfile;
pub mod planner;
mod search;

pub use graph::{NodeKey, Role, TransitionKey};
pub use planfile::{PLAN_FORMAT, PlanFile, PlanFileError, PlanFileStatus, PlannerInfo, PosteriorName};
pub use planner::{
    Motion, MspSettings, MspStats, PhaseTimes, PlanError, PlanResult, PlanStatus, Planner, PlannerKind, Posterior,
    TransitionClassifier, TransitionPredictor,
};
pub use search::{plan, plan_until};
