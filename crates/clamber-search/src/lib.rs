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
//! Where each idea lives, in import order (a file imports only those above it):
//!
//! | file | what |
//! |---|---|
//! | `maps.rs` | the search's hash maps |
//! | [`transition`] | transitions, node roles, the successor rules, the reach prefilter |
//! | [`graph`] | [`StanceGraph`]: flat storage, frontier, incremental shortest-path repair; [`NodeId`] |
//! | [`settings`] | [`MspSettings`], [`RouteSettings`], their checks and [`SettingsError`] |
//! | [`predictor`] | [`TransitionPredictor`], the plug-in point for classifiers; clamber's own; the posterior |
//! | `error.rs`, [`result`] | [`PlanError`]; [`PlanResult`], [`PlanStatus`], [`MspStats`] |
//! | [`connect`] | how likely a one-step motion is to be planned, before it is tried; the query log |
//! | `motion_bound.rs` | lower bounds on the motions left, to the goal hold or to a stance |
//! | `goal.rs` | what ends a search and its heuristic: the goal hold, a route segment's progress, a shortening window |
//! | [`oracles`] | [`OneStepOracles`](oracles::OneStepOracles): the one-step questions behind a trait; clamber's [`PrmOracles`](oracles::PrmOracles) |
//! | `queries.rs` | the oracles' and the predictor's answers, cached, timed, counted and bounded by the termination |
//! | [`start_witness`] | [`witness_at_start`](start_witness::witness_at_start): a transition the robot stands in at a motion's start |
//! | `policy.rs` | what Basic, Pruned and Fuzzy do differently (how a transition enters, what it costs) |
//! | `nodes.rs`, `components.rs`, `successors.rs` | the engine's parts: node table, witness components, successor cache |
//! | `engine.rs` | the engine: the search loop and path validation |
//! | `expand.rs`, `linking.rs` | the engine's expansion, and its linking of further witnesses |
//! | `search.rs` | one search: start configuration, engine, result |
//! | [`planner_settings`] | each planner's settings type, composed of [`Limits`] and [`OneStepBudgets`]; [`Checked`] |
//! | [`msp`] | [`MultiStepPlanner`], [`PlannerKind`]; the paper's [`BasicMsp`], [`PrunedMsp`], [`FuzzyMsp`] |
//! | [`route`] | [`RouteMsp`]: the route over the holds, the relay of Fuzzy-MSP segments, the shortening |
//! | [`planner`] | [`Planner`], any of the four by name; [`plan`], [`plan_until`] |
//! | [`anytime`] | the first plan quickly, shorter ones with more time, over any planner |
//! | [`planfile`] | the plan file |
//! | [`generate`] | problem generators |

pub mod anytime;
mod components;
pub mod connect;
pub mod effort;
mod engine;
mod error;
mod expand;
pub mod generate;
mod goal;
pub mod graph;
mod linking;
mod maps;
mod motion_bound;
pub mod msp;
mod nodes;
pub mod oracles;
pub mod planfile;
pub mod planner;
pub mod planner_settings;
mod policy;
pub mod predictor;
mod queries;
pub mod reachability;
pub mod replan;
pub mod result;
pub mod route;
mod search;
pub mod settings;
pub mod start_witness;
mod successors;
pub mod transition;

pub use anytime::plan_anytime;
pub use connect::{MotionEvidence, MotionQuery};
pub use error::PlanError;
pub use graph::{NodeId, StanceGraph};
pub use msp::{BasicMsp, FuzzyMsp, MultiStepPlanner, PlannerKind, PrunedMsp};
pub use planfile::{NotFoundReason, PLAN_FORMAT, PlanFile, PlanFileError, PlanFileStatus, PlannerInfo, PosteriorName};
pub use planner::{Planner, plan, plan_until};
pub use planner_settings::{
    BasicSettings, Checked, FuzzySettings, Limits, OneStepBudgets, PlannerSettings, PrunedSettings, RouteMspSettings,
};
pub use predictor::{ClassifierError, Posterior, TransitionClassifier, TransitionPredictor};
pub use reachability::{NoRoute, diagnose};
pub use replan::{Repair, ReplanError, Replanned, WallChange, replan};
pub use result::{Motion, MspStats, PartialClimb, PhaseTimes, PlanResult, PlanStatus};
pub use route::RouteMsp;
pub use settings::{MAX_HEURISTIC_WEIGHT, MAX_WALL_CLOCK_S, MspSettings, RouteSettings, SettingsError};
pub use transition::{NodeKey, Role, TransitionKey};
