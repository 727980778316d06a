//! Labelled transitions: generation (uniform, then boundary-densifying), labelling, and the JSON Lines file
//! format of docs/formats.md ("Labelled transitions").
//!
//! ## Generation
//!
//! The data set is a sequence of independent **blocks** of `block_size` records, block `b` generated from its
//! own generator seeded by `(seed, b)`. Blocks run in parallel, and a shard is a contiguous range of blocks, so
//! the output is the same for any thread count, and shards concatenate to the output of one run. Each block:
//!
//! 1. **Uniform phase.** Transitions are drawn uniformly in the domain: the free limb's hold at the origin, the
//!    three shared holds at offsets uniform in `[-domain, domain]^2`, all normals uniform. Every draw is
//!    labelled. Positives are kept; negatives are kept with probability `keep_uniform_negatives`, so the set
//!    still holds far-away infeasible transitions; drawing stops after `uniform_positives` positives (or
//!    `max_uniform` draws).
//! 2. **Densifying phase** (the paper's section IV-C). Repeatedly choose a positive with probability inversely
//!    proportional to the number of records around it (radius `density_radius` in scaled feature space),
//!    perturb it (Gaussian, `sigma_position` metres and `sigma_normal` radians), label the child and add it.
//!    Children near the decision boundary come out both ways, which makes the set dense there.
//!
//! ## Labels
//!
//! A transition is labelled positive when the transition sampler ([`clamber_prm::StanceSampler::transition`])
//! finds a witness within `label_budget` samples, which is recorded with the label. A negative means "none found
//! within budget"; [`label_noise`] measures how often a longer budget overturns one.

//!
//! ## Where each part lives
//!
//! | file | what |
//! |---|---|
//! | `records.rs` | the header, the records, [`DataSettings`], [`DataError`] |
//! | `generate.rs` | labelling, the two phases, blocks and shards, [`label_noise`] |
//! | `files.rs` | [`LabelsWriter`] (resumable, with block digests), [`read_labels`], [`merge_shards`] |
//! | [`sweep`], [`robot_sweep`] | the walls and robots of conditioned training sets |

mod files;
mod generate;
mod records;
pub mod robot_sweep;
pub mod sweep;

pub use files::*;
pub use generate::*;
pub use records::*;
