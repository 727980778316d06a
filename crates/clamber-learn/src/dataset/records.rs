//! The labels file's parts: its header and records, the labelling settings, and [`DataError`].

use crate::encoding::Transition;
use clamber_model::{Config, Robot, RobotSpec};
use serde::{Deserialize, Serialize};

/// The format tag of labels files.
pub const LABELS_FORMAT: &str = "clamber-labels/1";

/// Settings of data generation. `DataSettings::default()` gives the documented defaults.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DataSettings {
    /// Wall incline (degrees).
    pub incline_deg: f64,
    /// Friction coefficient.
    pub friction: f64,
    /// Samples the transition sampler may draw per label.
    pub label_budget: u64,
    /// Half-width of the square of shared-hold offsets (m).
    pub domain: f64,
    /// Records per block.
    pub block_size: usize,
    /// Positives to find in a block's uniform phase before densifying.
    pub uniform_positives: usize,
    /// Cap on a block's uniform draws.
    pub max_uniform: usize,
    /// Probability of keeping a uniform negative.
    pub keep_uniform_negatives: f64,
    /// Perturbation of positions (m, standard deviation).
    pub sigma_position: f64,
    /// Perturbation of normals (rad, standard deviation).
    pub sigma_normal: f64,
    /// Radius of the density estimate, in scaled feature space (normals scaled by `NORMAL_SCALE`).
    pub density_radius: f64,
}

/// Metres per radian when normals and positions share a distance (density estimates, nearest neighbours).
pub const NORMAL_SCALE: f64 = 0.1;

/// The most records one run of [`generate`](crate::dataset::generate()) may be asked for (ten billion).
pub const MAX_COUNT: u64 = 10_000_000_000;

impl DataSettings {
    /// Checks every field: incline in `[0, 90]` degrees, friction in `[0, 10]`, a positive label budget of at
    /// most 10^9 samples, a domain in `(0, 10]` m, block size in `1..=1,000,000`, finite non-negative
    /// perturbations (at most 10 m and 100 rad), a positive density radius, a keep probability in `[0, 1]`.
    pub fn validate(&self) -> Result<(), DataError> {
        let bad = |field: &str, why: &str, v: f64| Err(DataError::Invalid(format!("{field}: {why}, got {v}")));
        if !(0.0..=90.0).contains(&self.incline_deg) {
            return bad("incline", "must be in [0, 90] degrees", self.incline_deg);
        }
        if !(0.0..=clamber_model::terrain::MAX_FRICTION).contains(&self.friction) {
            return bad("friction", "must be in [0, 10]", self.friction);
        }
        if !(1..=1_000_000_000).contains(&self.label_budget) {
            return bad("budget", "must be in 1..=1000000000 samples", self.label_budget as f64);
        }
        if !(self.domain > 0.0 && self.domain <= 10.0) {
            return bad("domain", "must be in (0, 10] m", self.domain);
        }
        if !(1..=1_000_000).contains(&self.block_size) {
            return bad("block_size", "must be in 1..=1000000", self.block_size as f64);
        }
        if !(0.0..=10.0).contains(&self.sigma_position) {
            return bad("sigma-position", "must be in [0, 10] m", self.sigma_position);
        }
        if !(0.0..=100.0).contains(&self.sigma_normal) {
            return bad("sigma-normal", "must be in [0, 100] rad", self.sigma_normal);
        }
        if !(self.density_radius > 0.0 && self.density_radius.is_finite()) {
            return bad("density_radius", "must be a finite positive number", self.density_radius);
        }
        if !(0.0..=1.0).contains(&self.keep_uniform_negatives) {
            return bad("keep_uniform_negatives", "must be in [0, 1]", self.keep_uniform_negatives);
        }
        if self.uniform_positives == 0 {
            return bad("uniform_positives", "must be positive", 0.0);
        }
        if self.max_uniform == 0 {
            return bad("max_uniform", "must be positive", 0.0);
        }
        Ok(())
    }
}

impl Default for DataSettings {
    fn default() -> Self {
        DataSettings {
            incline_deg: 60.0,
            friction: 0.5,
            label_budget: 50_000,
            domain: 0.8,
            block_size: 1000,
            uniform_positives: 20,
            max_uniform: 20_000,
            keep_uniform_negatives: 0.1,
            sigma_position: 0.10,
            sigma_normal: 0.6,
            density_radius: 0.1,
        }
    }
}

/// The header line of a labels file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LabelsHeader {
    /// `clamber-labels/1`.
    pub format: String,
    /// The robot, inline.
    pub robot: RobotSpec,
    /// Wall incline (degrees).
    pub incline_deg: f64,
    /// Friction coefficient.
    pub friction: f64,
    /// Seed of the run.
    pub seed: u64,
    /// Label budget (samples).
    pub budget: u64,
    /// The generation settings, when the file was made by `clamber data`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub settings: Option<DataSettings>,
    /// Records of the whole run (all shards), when made by `clamber data`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub count: Option<u64>,
    /// The shard this part of the file holds (`K/N`), when made by `clamber data --shard`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shard: Option<String>,
    /// Records that follow this header line (until the next header or the end of the file). A reader
    /// refuses a file with fewer or more: it was cut short, or lines were lost or added.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub records: Option<u64>,
}

impl LabelsHeader {
    /// The header `clamber data` writes for shard `shard` (or the whole) of the run of `count` records with
    /// `seed` and settings `s`: the physics and budget from `s`, and the number of records that shard's
    /// blocks hold.
    pub fn for_run(robot: &Robot, s: &DataSettings, seed: u64, count: u64, shard: Option<Shard>) -> LabelsHeader {
        let bs = s.block_size as u64;
        let records = shard_blocks(count, bs, shard).map(|b| block_len(count, bs, b)).sum();
        LabelsHeader {
            format: LABELS_FORMAT.into(),
            robot: robot.spec().clone(),
            incline_deg: s.incline_deg,
            friction: s.friction,
            seed,
            budget: s.label_budget,
            settings: Some(*s),
            count: Some(count),
            shard: shard.map(|s| s.to_string()),
            records: Some(records),
        }
    }

    /// Whether `self` and `other` describe the same run and part of it, so that a partial file written
    /// under `other` can be resumed under `self`.
    pub fn same_run(&self, other: &LabelsHeader) -> bool {
        self == other
    }
}

#[derive(Serialize, Deserialize)]
pub(super) struct HeaderLine {
    pub(super) header: LabelsHeader,
}

/// One labelled transition (a line of a labels file).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LabelRecord {
    /// `holds[i] = [x, y, normal_deg]` of limb `i`'s hold in the 4-hold stance.
    pub holds: [[f64; 3]; 4],
    /// The free limb.
    pub free_limb: usize,
    /// Canonical features (optional on input: derived from `holds` and `free_limb` when absent).
    #[serde(default)]
    pub features: Vec<f64>,
    /// Whether a witness was found.
    pub label: bool,
    /// The witness configuration of a positive.
    #[serde(default)]
    pub witness: Option<Config>,
    /// Samples the sampler drew (optional on input).
    #[serde(default)]
    pub samples_used: u64,
}

impl LabelRecord {
    /// The transition (normals in radians).
    pub fn transition(&self) -> Transition {
        Transition { holds: self.holds.map(|h| [h[0], h[1], h[2].to_radians()]), free_limb: self.free_limb }
    }
}

/// Errors of reading or writing labels.
#[derive(Debug, thiserror::Error)]
pub enum DataError {
    /// I/O on a file.
    #[error("{path}: {error}")]
    Io {
        /// The file.
        path: String,
        /// The error (in the message, so not also a [`source`](std::error::Error::source)).
        error: std::io::Error,
    },
    /// A malformed line.
    #[error("{path}:{line}: {message}")]
    Parse {
        /// The file.
        path: String,
        /// 1-based line number.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// Invalid settings or arguments.
    #[error("{0}")]
    Invalid(String),
}

/// The outcome of labelling one transition: found (with its witness), or not within budget, and the
/// samples drawn.
pub type Label = (bool, Option<Config>, u64);

/// Which part of a run to generate: shard `index` of `count` (contiguous ranges of blocks).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// 0-based shard index.
    pub index: u64,
    /// Number of shards.
    pub count: u64,
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl std::str::FromStr for Shard {
    type Err = DataError;
    /// Parses `K/N` with `0 <= K < N`.
    fn from_str(s: &str) -> Result<Shard, DataError> {
        let bad = || DataError::Invalid(format!("--shard `{s}`: expected K/N with 0 <= K < N, e.g. 0/4"));
        let (k, n) = s.split_once('/').ok_or_else(bad)?;
        let (index, count): (u64, u64) = (k.trim().parse().map_err(|_| bad())?, n.trim().parse().map_err(|_| bad())?);
        if count == 0 || index >= count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }
}

/// The blocks `[b0, b1)` of shard `shard` of a run of `count` records in blocks of `block_size`.
pub fn shard_blocks(count: u64, block_size: u64, shard: Option<Shard>) -> std::ops::Range<u64> {
    let blocks = count.div_ceil(block_size.max(1));
    let shard = shard.unwrap_or(Shard { index: 0, count: 1 });
    // u128: blocks * index cannot overflow.
    let at = |k: u64| (blocks as u128 * k as u128 / shard.count as u128) as u64;
    at(shard.index)..at(shard.index + 1)
}

/// Records in block `b` of a run of `count` records in blocks of `block_size`.
pub fn block_len(count: u64, block_size: u64, b: u64) -> u64 {
    block_size.min(count.saturating_sub(b * block_size))
}
