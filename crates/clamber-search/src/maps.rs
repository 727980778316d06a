//! The hash maps of the search, hashed with foldhash's fixed-seed hasher: std's SipHash, built against hash
//! flooding, was about 9% of a Fuzzy-MSP run on paper-3, and these keys are the planner's own. A fixed seed also
//! keeps every run a pure function of its inputs.

/// A map with the search's hasher.
pub(crate) type HashMap<K, V> = std::collections::HashMap<K, V, foldhash::fast::FixedState>;

/// A set with the search's hasher.
pub(crate) type HashSet<K> = std::collections::HashSet<K, foldhash::fast::FixedState>;
