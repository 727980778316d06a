//! # clamber-search
//!
//! Layer 5 of clamber: multi-step planning (the paper's sections III and V). The search graph's nodes are
//! *transitions* between a 4-hold stance and one of its 3-hold sub-stances, indexed by a witness configuration
//! once sampled; its edges are one-step motions, planned by the PRM of `clamber-prm`.
//!
//! - [`Planner::Basic`]: lazy breadth-first search that samples every transition it meets with a low budget
//!   (Basic-MSP).
//! - [`Planner::Pruned`]: breadth-first search over transitions the predictor says are feasible; sampling
//!   (high budget) only along candidate paths (Pruned-MSP).
//! - [`Planner::Fuzzy`]: uniform-cost search on `-sum ln P(T)` with `P` from the predictor, sampling along
//!   candidate paths, lowest-cost predecessors repaired incrementally when nodes and edges fail (Fuzzy-MSP).
//! - [`Planner::Route`]: beyond the paper, for long climbs: a relay of short Fuzzy-MSP searches along a coarse
//!   route over the holds, with backtracking ([`route`]).
//!
//! [`plan`] runs any of them and returns a [`PlanResult`] with the motions, status and the counters of
//! docs/formats.md's plan file; [`plan_until`] also takes a [`Termination`](clamber_prm::Termination)
//! (deadline, cancel flag from another thread).
//!
//! Where each idea lives:
//!
//! | file | what |
//! |---|---|
//! | [`transition`] | transitions, node roles, the successor rules, the reach prefilter |
//! | [`graph`] | [`StanceGraph`]: flat storage, frontier, incremental shortest-path repair |
//! | [`predictor`] | [`TransitionPredictor`], the plug-in point for classifiers; clamber's own; the posterior |
//! | `policy.rs` | what Basic, Pruned and Fuzzy do differently (how a transition enters, what it costs) |
//! | `motion_bound.rs` | lower bounds on the motions left, to the goal hold or to a stance: the searches' heuristics |
//! | `queries.rs` | the sampler, predictor and PRM calls, cached, timed and bounded by the termination |
//! | [`connect`] | how likely a one-step motion is to be planned, before it is tried; the query log |
//! | `engine.rs` | the search loop and the validation of candidate paths |
//! | `search.rs` | [`plan`] and [`plan_until`] |
//! | [`route`] | Route-MSP: the relay of Fuzzy-MSP segments along a route over the holds |
//! | `shorten.rs` | shortening a finished plan window by window (Route-MSP's last step) |
//! | [`anytime`] | the first plan quickly, shorter ones with more time |
//! | [`planner`] | [`Planner`], settings, statistics, results, errors |
//! | [`planfile`] | the plan file |
//! | [`generate`] | problem generators |

pub mod anytime;
pub mod connect;
mod engine;
pub mod generate;
pub mod graph;
mod motion_bound;
pub mod planfile;
pub mod planner;
mod policy;
pub mod predictor;
mod queries;
pub mod route;
mod search;
mod shorten;
pub mod transition;

pub use anytime::plan_anytime;
pub use connect::{MotionEvidence, MotionQuery};
pub use graph::{NodeId, StanceGraph};
pub use planfile::{PLAN_FORMAT, PlanFile, PlanFileError, PlanFileStatus, PlannerInfo, PosteriorName};
pub use planner::{
    MAX_HEURISTIC_WEIGHT, MAX_WALL_CLOCK_S, Motion, MspSettings, MspStats, PhaseTimes, PlanError, PlanResult,
    PlanStatus, Planner, PlannerKind,
};
pub use predictor::{ClassifierError, Posterior, TransitionClassifier, TransitionPredictor};
pub use route::RouteSettings;
pub use search::{plan, plan_until};
pub use transition::{NodeKey, Role, TransitionKey};
