//! Expanding a node: its successors by the stance rules (`transition.rs`), each resolved to a node already
//! made or admitted by the planner's policy, with a cache for the successors Release nodes share.
//!
//! Release nodes of different 4-hold stances share their 3-hold stance, and so their successors (most Release
//! expansions on paper-3 repeat one): those are resolved to node ids once, for the 3-hold stance, and each
//! Release node skips the one that re-grasps the hold it releases.

//!
//! This file holds the cache; expansion itself is in `expand.rs`.

use crate::graph::NodeId;
use crate::maps::HashMap;
use crate::transition::NodeKey;
use clamber_model::Stance;

/// Buffers reused by every expansion, and the successors of Release nodes per 3-hold stance.
#[derive(Default)]
pub(crate) struct SuccessorCache {
    pub(crate) keys: Vec<NodeKey>,
    pub(crate) ids: Vec<NodeId>,
    /// The successors of Release nodes per 3-hold stance: `shared[start .. start + len]`.
    pub(crate) release: HashMap<Stance, (u32, u32)>,
    pub(crate) shared: Vec<NodeId>,
}
