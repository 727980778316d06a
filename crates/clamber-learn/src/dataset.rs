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

use crate::encoding::{Encoder, FEATURE_DIM, Features, Transition};
use clamber_model::{Config, Robot, RobotSpec, Stance};
use clamber_prm::{Budget, StanceSampler};
use clamber_statics::Statics;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;
use std::io::{BufRead, Read, Write};
use std::path::Path;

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

/// The most records one run of [`generate`] may be asked for (ten billion).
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
struct HeaderLine {
    header: LabelsHeader,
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
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The error.
        source: std::io::Error,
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

/// Labels one transition with the transition sampler.
///
/// Errors when the transition's support set cannot be set up, e.g. when its support-region LP ends without
/// an answer on degenerate geometry; generation skips such a transition and counts it
/// ([`GenerationStats::label_failures`]).
pub fn label_transition(
    robot: &Robot,
    incline_deg: f64,
    friction: f64,
    t: &Transition,
    budget: u64,
    rng: &mut ChaCha8Rng,
) -> Result<Label, String> {
    label_transition_until(robot, incline_deg, friction, t, budget, rng, &clamber_prm::Termination::never())
}

/// [`label_transition`] that stops sampling when `stop` says so (a label's budget may be 10^9 samples, minutes
/// of work). A label cut short reads as "none found", so a caller that stops must drop it, as generation drops
/// the block it belongs to.
pub fn label_transition_until(
    robot: &Robot,
    incline_deg: f64,
    friction: f64,
    t: &Transition,
    budget: u64,
    rng: &mut ChaCha8Rng,
    stop: &clamber_prm::Termination,
) -> Result<Label, String> {
    let terrain = t.terrain(incline_deg, friction).map_err(|e| e.to_string())?;
    let statics = Statics::new(robot.clone(), terrain);
    let stance = Stance::new([Some(0), Some(1), Some(2), Some(3)]);
    let mut sampler = StanceSampler::transition(&statics, stance, t.free_limb).map_err(|e| e.to_string())?;
    let out = sampler.sample_until(rng, &Budget::count(budget), stop);
    Ok((out.config().is_some(), out.config().copied(), out.samples()))
}

fn record(encoder: &Encoder, t: &Transition, label: Label) -> LabelRecord {
    LabelRecord {
        holds: t.holds.map(|h| [h[0], h[1], h[2].to_degrees()]),
        free_limb: t.free_limb,
        features: encoder.encode(t).to_vec(),
        label: label.0,
        witness: label.1,
        samples_used: label.2,
    }
}

/// Counts from generation, for reports.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct GenerationStats {
    /// Uniform draws labelled.
    pub uniform_draws: u64,
    /// Of which positive.
    pub uniform_positives: u64,
    /// Records written.
    pub records: u64,
    /// Of which positive.
    pub positives: u64,
    /// Transitions drawn but not labelled because their support set could not be set up (a numeric failure
    /// on degenerate geometry); each was skipped and another drawn in its place.
    #[serde(default)]
    pub label_failures: u64,
}

impl GenerationStats {
    fn merge(&mut self, o: &GenerationStats) {
        self.uniform_draws += o.uniform_draws;
        self.uniform_positives += o.uniform_positives;
        self.records += o.records;
        self.positives += o.positives;
        self.label_failures += o.label_failures;
    }
}

fn gaussian(rng: &mut ChaCha8Rng) -> f64 {
    // Box-Muller; one of the pair is enough here.
    let u1: f64 = rng.random_range(f64::MIN_POSITIVE..1.0);
    let u2: f64 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (2.0 * PI * u2).cos()
}

fn scaled_dist2(a: &Features, b: &[f64]) -> f64 {
    (0..FEATURE_DIM)
        .map(|i| {
            let s = if i % 3 == 2 { NORMAL_SCALE } else { 1.0 };
            let d = if i % 3 == 2 { clamber_model::wrap_angle(a[i] - b[i]) } else { a[i] - b[i] };
            (s * d).powi(2)
        })
        .sum()
}

/// A uniform draw: the free limb's hold at the origin, the others at offsets in `[-domain, domain]^2`, all
/// normals uniform.
fn uniform_holds(rng: &mut ChaCha8Rng, domain: f64) -> [[f64; 3]; 4] {
    let mut holds = [[0.0, 0.0, rng.random_range(-PI..PI)]; 4];
    for h in holds.iter_mut().skip(1) {
        *h = [rng.random_range(-domain..domain), rng.random_range(-domain..domain), rng.random_range(-PI..PI)];
    }
    holds
}

/// Generates block `block` of `len` records (see the module docs).
pub fn generate_block(
    robot: &Robot,
    s: &DataSettings,
    seed: u64,
    block: u64,
    len: usize,
) -> (Vec<LabelRecord>, GenerationStats) {
    let never = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    generate_block_cancellable(robot, s, seed, block, len, &never).unwrap_or_default()
}

/// [`generate_block`], abandoned (`None`) as soon as `cancel` is true.
fn generate_block_cancellable(
    robot: &Robot,
    s: &DataSettings,
    seed: u64,
    block: u64,
    len: usize,
    cancel: &std::sync::Arc<std::sync::atomic::AtomicBool>,
) -> Option<(Vec<LabelRecord>, GenerationStats)> {
    let cancelled = || cancel.load(std::sync::atomic::Ordering::Relaxed);
    // The flag also stops a label's sampling; a block with a label cut short is dropped below.
    let stop = clamber_prm::Termination::never().or_cancel(cancel.clone());
    let label = |t: &Transition, rng: &mut ChaCha8Rng| {
        label_transition_until(robot, s.incline_deg, s.friction, t, s.label_budget, rng, &stop)
    };
    // Robots without evenly spaced hips have no canonical encoding; `generate` refuses them up front.
    let Ok(encoder) = Encoder::new(robot) else { return Some(Default::default()) };
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ block.wrapping_mul(0x9E37_79B9_7F4A_7C15).rotate_left(17));
    let mut out: Vec<LabelRecord> = Vec::with_capacity(len);
    let mut stats = GenerationStats::default();
    let mut positives: Vec<usize> = Vec::new();
    // 1. Uniform phase.
    // Failures count against the draw cap, so that a robot whose every transition fails still ends.
    while positives.len() < s.uniform_positives
        && ((stats.uniform_draws + stats.label_failures) as usize) < s.max_uniform
        && out.len() < len
    {
        if cancelled() {
            return None;
        }
        let t = Transition { holds: uniform_holds(&mut rng, s.domain), free_limb: 0 };
        let Ok(l) = label(&t, &mut rng) else {
            stats.label_failures += 1;
            continue;
        };
        stats.uniform_draws += 1;
        if l.0 {
            stats.uniform_positives += 1;
            positives.push(out.len());
            out.push(record(&encoder, &t, l));
        } else if rng.random::<f64>() < s.keep_uniform_negatives {
            out.push(record(&encoder, &t, l));
        }
    }
    // 2. Densifying phase: parents chosen with probability inversely proportional to local density.
    const BATCH: usize = 32;
    let r2 = s.density_radius * s.density_radius;
    let failure_cap = s.max_uniform as u64 + 10 * len as u64;
    while out.len() < len && !positives.is_empty() && stats.label_failures < failure_cap {
        if cancelled() {
            return None;
        }
        let weights: Vec<f64> = positives
            .iter()
            .map(|&i| {
                let f: Features = out[i].features.as_slice().try_into().expect("9 features");
                let n = out.iter().filter(|r| scaled_dist2(&f, &r.features) < r2).count();
                1.0 / n as f64
            })
            .collect();
        let total: f64 = weights.iter().sum();
        for _ in 0..BATCH.min(len - out.len()) {
            let mut pick = rng.random_range(0.0..total);
            let mut parent = positives[positives.len() - 1];
            for (k, w) in weights.iter().enumerate() {
                if pick < *w {
                    parent = positives[k];
                    break;
                }
                pick -= w;
            }
            let p: Features = out[parent].features.as_slice().try_into().expect("9 features");
            let mut child = [0.0; FEATURE_DIM];
            for i in 0..FEATURE_DIM {
                let sigma = if i % 3 == 2 { s.sigma_normal } else { s.sigma_position };
                child[i] = p[i] + sigma * gaussian(&mut rng);
                if i % 3 == 2 {
                    child[i] = clamber_model::wrap_angle(child[i]);
                }
            }
            let t = encoder.decode(&child);
            let Ok(l) = label(&t, &mut rng) else {
                stats.label_failures += 1;
                continue;
            };
            if l.0 {
                positives.push(out.len());
            }
            out.push(record(&encoder, &t, l));
        }
    }
    // 3. A block whose uniform phase found no positive (a robot or physics where feasible transitions are
    //    very rare) is filled with further uniform draws, all kept, so that every block has exactly `len`
    //    records: a file's record count then tells whether it is complete.
    while out.len() < len && stats.label_failures < failure_cap {
        if cancelled() {
            return None;
        }
        let t = Transition { holds: uniform_holds(&mut rng, s.domain), free_limb: 0 };
        match label(&t, &mut rng) {
            Ok(l) => out.push(record(&encoder, &t, l)),
            Err(_) => stats.label_failures += 1,
        }
    }
    // The last label may have been cut short by the flag: such a block is never handed over.
    if cancelled() {
        return None;
    }
    stats.records = out.len() as u64;
    stats.positives = out.iter().filter(|r| r.label).count() as u64;
    Some((out, stats))
}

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

fn check_run(robot: &Robot, s: &DataSettings, count: u64) -> Result<(), DataError> {
    s.validate()?;
    if count == 0 || count > MAX_COUNT {
        return Err(DataError::Invalid(format!("count: must be in 1..={MAX_COUNT}, got {count}")));
    }
    Encoder::new(robot).map_err(|e| DataError::Invalid(e.to_string()))?;
    Ok(())
}

/// Generates records `[0, count)` of the run with `seed` (or shard `shard` of them), blocks in parallel.
/// `progress` is called with the number of records finished so far (from any thread).
pub fn generate(
    robot: &Robot,
    s: &DataSettings,
    seed: u64,
    count: u64,
    shard: Option<Shard>,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<(Vec<LabelRecord>, GenerationStats), DataError> {
    let mut records = Vec::new();
    let blocks = shard_blocks(count, s.block_size as u64, shard);
    let never = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let (stats, _) = generate_blocks(robot, s, seed, count, blocks, &never, progress, &mut |_, r| {
        records.extend_from_slice(r);
        Ok(())
    })?;
    Ok((records, stats))
}

/// Receives each finished block (its index and records) in block order; an error ends the run.
pub type BlockSink<'a> = dyn FnMut(u64, &[LabelRecord]) -> Result<(), DataError> + 'a;

/// Generates blocks `blocks` of the run of `count` records with `seed`, in parallel, handing each finished
/// block to `sink` in block order (so a file written by `sink` is always a prefix of the whole run).
///
/// Stops early, cleanly, when `cancel` becomes true: blocks in progress are abandoned, the finished ones
/// before them have been handed over. Returns the statistics of the blocks handed over and the first block
/// not handed over (`blocks.end` when all were).
#[allow(clippy::too_many_arguments)]
pub fn generate_blocks(
    robot: &Robot,
    s: &DataSettings,
    seed: u64,
    count: u64,
    blocks: std::ops::Range<u64>,
    cancel: &std::sync::Arc<std::sync::atomic::AtomicBool>,
    progress: &(dyn Fn(u64) + Sync),
    sink: &mut BlockSink<'_>,
) -> Result<(GenerationStats, u64), DataError> {
    use std::sync::atomic::Ordering;
    check_run(robot, s, count)?;
    let bs = s.block_size as u64;
    let done = std::sync::atomic::AtomicU64::new(0);
    let mut stats = GenerationStats::default();
    // A few blocks per thread at a time: enough to keep every core busy, few enough that memory stays
    // bounded and an interruption loses little.
    let chunk = (2 * rayon::current_num_threads()).max(2) as u64;
    let mut next = blocks.start;
    while next < blocks.end {
        if cancel.load(Ordering::Relaxed) {
            return Ok((stats, next));
        }
        let hi = (next + chunk).min(blocks.end);
        let parts: Vec<Option<(Vec<LabelRecord>, GenerationStats)>> = (next..hi)
            .into_par_iter()
            .map(|b| {
                let len = block_len(count, bs, b) as usize;
                let r = generate_block_cancellable(robot, s, seed, b, len, cancel)?;
                progress(done.fetch_add(r.0.len() as u64, Ordering::Relaxed) + r.0.len() as u64);
                Some(r)
            })
            .collect();
        for (b, part) in (next..hi).zip(parts) {
            let Some((records, st)) = part else { return Ok((stats, b)) };
            let len = block_len(count, bs, b);
            if records.len() as u64 != len {
                return Err(DataError::Invalid(format!(
                    "block {b}: only {} of {len} transitions could be labelled ({} label failures): the support \
                     LP fails on almost every transition of this robot and physics",
                    records.len(),
                    st.label_failures
                )));
            }
            sink(b, &records)?;
            stats.merge(&st);
        }
        next = hi;
    }
    Ok((stats, blocks.end))
}

/// Writes a labels file: the header line, then one record per line (atomically: into a temporary file
/// that is renamed over `path`).
pub fn write_labels(path: &Path, header: &LabelsHeader, records: &[LabelRecord]) -> Result<(), DataError> {
    write_labels_to(path, header, records, clamber_model::io::OnExisting::Replace)
}

/// [`write_labels`], doing `on_existing` when `path` exists ([`clamber_model::io::publish`]).
pub fn write_labels_to(
    path: &Path,
    header: &LabelsHeader,
    records: &[LabelRecord],
    on_existing: clamber_model::io::OnExisting,
) -> Result<(), DataError> {
    let mut w = LabelsWriter::create(&clamber_model::io::temporary_path(path), header)?;
    w.append(records)?;
    w.finish_to(path, on_existing)
}

/// A labels file being written block by block: after each [`append`](Self::append) the file on disk ends
/// with complete lines, so an interrupted run leaves a file that [`LabelsWriter::resume`] can continue.
///
/// Beside the file, `FILE.digests` ([`digests_path`]) records a digest of the header line and then one line
/// per block appended, `{"records":N,"digest":"HEX"}`: 64-bit FNV-1a of the block's lines exactly as written.
/// A resume checks every block it keeps against its digest, so a block that was repeated, cut, reordered or
/// edited (one label flipped) is refused instead of joining the finished file. The digest guards against
/// accidents (a copy gone wrong, an editor, a second writer), not an adversary, who could rewrite both files.
pub struct LabelsWriter {
    path: std::path::PathBuf,
    w: std::io::BufWriter<std::fs::File>,
    digests: std::io::BufWriter<std::fs::File>,
    written: u64,
}

/// One JSON line parsed as a `T`; the error names the field where parsing failed (`field \`holds[2]\`: ...`).
fn json_line<T: serde::de::DeserializeOwned>(line: &str) -> Result<T, String> {
    let mut de = serde_json::Deserializer::from_str(line);
    let v = serde_path_to_error::deserialize(&mut de).map_err(|e| {
        let at = e.path().to_string();
        let e = e.into_inner();
        if at.is_empty() || at == "." { e.to_string() } else { format!("field `{at}`: {e}") }
    })?;
    de.end().map_err(|e| e.to_string())?;
    Ok(v)
}

fn line_of<T: Serialize>(v: &T) -> Result<String, DataError> {
    serde_json::to_string(v).map_err(|e| DataError::Invalid(format!("cannot serialise a record: {e}")))
}

/// The file of block digests beside the partial labels file `path`: `PATH.digests`.
pub fn digests_path(path: &Path) -> std::path::PathBuf {
    let mut name = path.as_os_str().to_owned();
    name.push(".digests");
    std::path::PathBuf::from(name)
}

fn remove_digests(path: &Path) {
    let _ = std::fs::remove_file(digests_path(path));
}

/// 64-bit FNV-1a, continued from `h` over `bytes`.
fn fnv1a(mut h: u64, bytes: &[u8]) -> u64 {
    for &b in bytes {
        h = (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01B3);
    }
    h
}

const FNV_OFFSET: u64 = 0xCBF2_9CE4_8422_2325;

/// One line of the digests file.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct DigestLine {
    /// Records of the block (absent on the header's line).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    records: Option<u64>,
    /// 16 hexadecimal digits.
    digest: String,
}

fn digest_line(records: Option<u64>, digest: u64) -> Result<String, DataError> {
    line_of(&DigestLine { records, digest: format!("{digest:016x}") })
}

impl LabelsWriter {
    /// Creates (or replaces) `path` and writes the header line, and its digests file.
    pub fn create(path: &Path, header: &LabelsHeader) -> Result<LabelsWriter, DataError> {
        let io = |source| DataError::Io { path: path.display().to_string(), source };
        let header_line = format!("{}\n", line_of(&HeaderLine { header: header.clone() })?);
        let mut w = std::io::BufWriter::new(std::fs::File::create(path).map_err(io)?);
        w.write_all(header_line.as_bytes()).map_err(io)?;
        w.flush().map_err(io)?;
        let dpath = digests_path(path);
        let dio = |source| DataError::Io { path: dpath.display().to_string(), source };
        let mut digests = std::io::BufWriter::new(std::fs::File::create(&dpath).map_err(dio)?);
        writeln!(digests, "{}", digest_line(None, fnv1a(FNV_OFFSET, header_line.as_bytes()))?).map_err(dio)?;
        digests.flush().map_err(dio)?;
        Ok(LabelsWriter { path: path.to_path_buf(), w, digests, written: 0 })
    }

    /// Opens the partial file `path` of an interrupted run to continue it. Its header must be `header`
    /// exactly (the same robot, physics, seed, settings, count and shard). Keeps the whole blocks of
    /// `blocks` that the file holds and whose digests its digests file records, cuts off anything after them
    /// (a block cut short or without its digest, a torn last line), and returns the writer and the first
    /// block still to generate. A kept block that does not match its digest, a digests file that is missing
    /// or belongs to another file, is an error: the partial file was changed after it was written.
    pub fn resume(
        path: &Path,
        header: &LabelsHeader,
        count: u64,
        block_size: u64,
        blocks: std::ops::Range<u64>,
    ) -> Result<(LabelsWriter, u64), DataError> {
        let p = path.display().to_string();
        let io = |source| DataError::Io { path: p.clone(), source };
        let text = clamber_model::io::read_text(path).map_err(|e| DataError::Invalid(e.to_string()))?;
        let mut lines = text.split_inclusive('\n');
        let first = lines.next().unwrap_or("");
        let found: HeaderLine = serde_json::from_str(first.trim_end()).map_err(|e| DataError::Parse {
            path: p.clone(),
            line: 1,
            message: format!("not a labels header: {e}"),
        })?;
        if !found.header.same_run(header) {
            return Err(DataError::Invalid(format!(
                "{p}: this partial file belongs to another run (its header differs from this command's: seed, \
                 count, shard, robot or settings); remove it or run the command that made it"
            )));
        }
        let dpath = digests_path(path);
        let dp = dpath.display().to_string();
        let start_over = format!("remove {p} and {dp} to label the run from the start");
        let dtext = match clamber_model::io::read_text(&dpath) {
            Ok(t) => t,
            Err(e) => {
                return Err(DataError::Invalid(format!(
                    "{p}: its block digests cannot be read ({e}), so its blocks cannot be checked; {start_over}"
                )));
            }
        };
        // Whole digest lines; a torn last one is dropped.
        let mut dlines = dtext.split_inclusive('\n').filter(|l| l.ends_with('\n'));
        let parse = |n: usize, l: &str| -> Result<(Option<u64>, u64), DataError> {
            let d: DigestLine = serde_json::from_str(l.trim_end()).map_err(|e| DataError::Parse {
                path: dp.clone(),
                line: n,
                message: format!("not a block digest: {e}; {start_over}"),
            })?;
            let v = u64::from_str_radix(&d.digest, 16).ok().filter(|_| d.digest.len() == 16).ok_or_else(|| {
                DataError::Parse {
                    path: dp.clone(),
                    line: n,
                    message: format!("not a 16-digit hex digest; {start_over}"),
                }
            })?;
            Ok((d.records, v))
        };
        let header_digest = dlines.next().map(|l| parse(1, l)).transpose()?;
        if header_digest != Some((None, fnv1a(FNV_OFFSET, first.as_bytes()))) {
            return Err(DataError::Invalid(format!(
                "{dp}: these digests are not those of {p} (its header's digest differs); {start_over}"
            )));
        }
        // Whole blocks, each checked against its digest; the first block without its lines or its digest ends
        // what is kept.
        let rest = &text[first.len()..];
        let mut record_lines = rest.split_inclusive('\n').filter(|l| l.ends_with('\n'));
        let (mut kept, mut next, mut keep_bytes, mut digest_bytes) =
            (0u64, blocks.start, first.len(), dtext.split_inclusive('\n').next().map_or(0, str::len));
        let mut line_no = 2usize;
        while next < blocks.end {
            let len = block_len(count, block_size, next);
            let Some(dl) = dlines.next() else { break };
            let (records, want) = parse(next as usize - blocks.start as usize + 2, dl)?;
            let block: Vec<&str> = record_lines.by_ref().take(len as usize).collect();
            if (block.len() as u64) < len {
                break;
            }
            let bytes: usize = block.iter().map(|l| l.len()).sum();
            let got = block.iter().fold(FNV_OFFSET, |h, l| fnv1a(h, l.as_bytes()));
            if records != Some(len) || got != want {
                return Err(DataError::Invalid(format!(
                    "{p}: block {next} (lines {line_no}-{}) does not match the digest written with it: the file \
                     was changed after it was written (a block repeated, cut, reordered or edited); {start_over}",
                    line_no + len as usize - 1
                )));
            }
            line_no += len as usize;
            keep_bytes += bytes;
            digest_bytes += dl.len();
            kept += len;
            next += 1;
        }
        let file = std::fs::OpenOptions::new().write(true).open(path).map_err(io)?;
        file.set_len(keep_bytes as u64).map_err(io)?;
        let file = std::fs::OpenOptions::new().append(true).open(path).map_err(io)?;
        let dio = |source| DataError::Io { path: dp.clone(), source };
        let dfile = std::fs::OpenOptions::new().write(true).open(&dpath).map_err(dio)?;
        dfile.set_len(digest_bytes as u64).map_err(dio)?;
        let dfile = std::fs::OpenOptions::new().append(true).open(&dpath).map_err(dio)?;
        let writer = LabelsWriter {
            path: path.to_path_buf(),
            w: std::io::BufWriter::new(file),
            digests: std::io::BufWriter::new(dfile),
            written: kept,
        };
        Ok((writer, next))
    }

    /// Appends one block of records, flushes them to the file, then records the block's digest.
    pub fn append(&mut self, records: &[LabelRecord]) -> Result<(), DataError> {
        let io = |source| DataError::Io { path: self.path.display().to_string(), source };
        let mut digest = FNV_OFFSET;
        for r in records {
            let line = format!("{}\n", line_of(r)?);
            digest = fnv1a(digest, line.as_bytes());
            self.w.write_all(line.as_bytes()).map_err(io)?;
        }
        self.w.flush().map_err(io)?;
        let dio = |source| DataError::Io { path: digests_path(&self.path).display().to_string(), source };
        writeln!(self.digests, "{}", digest_line(Some(records.len() as u64), digest)?).map_err(dio)?;
        self.digests.flush().map_err(dio)?;
        self.written += records.len() as u64;
        Ok(())
    }

    /// Records written so far (including those kept by [`resume`](Self::resume)).
    pub fn written(&self) -> u64 {
        self.written
    }

    /// Flushes the file to disk and renames it to `path` (replacing a file there).
    pub fn finish(self, path: &Path) -> Result<(), DataError> {
        self.finish_to(path, clamber_model::io::OnExisting::Replace)
    }

    /// [`finish`](Self::finish), doing `on_existing` when `path` exists ([`clamber_model::io::publish`]).
    pub fn finish_to(self, path: &Path, on_existing: clamber_model::io::OnExisting) -> Result<(), DataError> {
        let io = |source| DataError::Io { path: path.display().to_string(), source };
        let file = self.w.into_inner().map_err(|e| io(e.into_error()))?;
        file.sync_all().map_err(io)?;
        drop(file);
        let published = clamber_model::io::publish(&self.path, path, on_existing);
        // The labels are whole once published, here or beside it: their digests have done their job.
        if matches!(published, Ok(()) | Err(clamber_model::ModelError::Exists { .. })) {
            remove_digests(&self.path);
        }
        published.map_err(|e| DataError::Invalid(e.to_string()))
    }
}

/// Reads a labels file. Repeated header lines (from concatenated shards) must agree with the first, apart
/// from the shard they name. Refuses special files and lines longer than 1 MiB, records with holds that
/// are not finite or farther than 1 km, a `free_limb` that is not a limb, a witness that is not finite, and
/// given `features` that disagree with the ones derived from `holds` (absent ones are derived). Where a
/// header says how many records follow it (`records`, written by `clamber data`), a section with more or
/// fewer is refused: the file was cut short or spliced.
pub fn read_labels(path: &Path) -> Result<(LabelsHeader, Vec<LabelRecord>), DataError> {
    const MAX_LINE: usize = 1 << 20;
    let p = path.display().to_string();
    let file = clamber_model::io::open_regular(path).map_err(|e| DataError::Invalid(e.to_string()))?;
    let mut header: Option<LabelsHeader> = None;
    let mut encoder: Option<Encoder> = None;
    let mut records = Vec::new();
    // (line of the header, records it announces, records seen since).
    let mut section: Option<(usize, Option<u64>, u64)> = None;
    let close = |section: Option<(usize, Option<u64>, u64)>| -> Result<(), DataError> {
        if let Some((line, Some(want), got)) = section
            && want != got
        {
            let what = if got < want { "the file was cut short" } else { "lines were added" };
            return Err(DataError::Parse {
                path: p.clone(),
                line,
                message: format!("this header announces {want} records, {got} follow it: {what}"),
            });
        }
        Ok(())
    };
    let mut reader = std::io::BufReader::new(file);
    let mut line = String::new();
    let mut i = 0;
    loop {
        line.clear();
        let n = (&mut reader)
            .take(MAX_LINE as u64 + 1)
            .read_line(&mut line)
            .map_err(|source| DataError::Io { path: p.clone(), source })?;
        if n == 0 {
            break;
        }
        i += 1;
        let perr = |message: String| DataError::Parse { path: p.clone(), line: i, message };
        if n > MAX_LINE {
            return Err(perr(format!("line longer than {MAX_LINE} bytes")));
        }
        if line.trim().is_empty() {
            continue;
        }
        if line.trim_start().starts_with("{\"header\"") {
            let h: HeaderLine = json_line(&line).map_err(perr)?;
            if h.header.format != LABELS_FORMAT {
                return Err(perr(format!("format `{}`, expected `{LABELS_FORMAT}`", h.header.format)));
            }
            let robot = Robot::from_spec(h.header.robot.clone()).map_err(|e| perr(format!("header: {e}")))?;
            if !(0.0..=90.0).contains(&h.header.incline_deg)
                || !(0.0..=clamber_model::terrain::MAX_FRICTION).contains(&h.header.friction)
            {
                return Err(perr(format!(
                    "header: incline must be in [0, 90] degrees and friction in [0, 10], got {} and {}",
                    h.header.incline_deg, h.header.friction
                )));
            }
            close(section.take())?;
            section = Some((i, h.header.records, 0));
            match &header {
                None => {
                    encoder = Encoder::new(&robot).ok();
                    header = Some(h.header);
                }
                Some(first)
                    if first.robot != h.header.robot
                        || first.incline_deg != h.header.incline_deg
                        || first.friction != h.header.friction =>
                {
                    return Err(perr(
                        "this header disagrees with the file's first header (robot, incline or friction)".into(),
                    ));
                }
                Some(_) => {}
            }
            continue;
        }
        if header.is_none() {
            return Err(perr("the first line must be the header".into()));
        }
        let mut r: LabelRecord = json_line(&line).map_err(perr)?;
        if r.free_limb >= 4 {
            return Err(perr(format!("free_limb {} is not a limb (0..3)", r.free_limb)));
        }
        if r.holds.iter().flatten().any(|v| !(v.is_finite() && v.abs() <= 1000.0)) {
            return Err(perr("holds must be finite numbers within +-1000".into()));
        }
        if let Some(w) = &r.witness
            && w.0.iter().any(|v| !v.is_finite())
        {
            return Err(perr("witness must be finite numbers".into()));
        }
        if let Some(enc) = &encoder {
            let derived = enc.encode(&r.transition());
            if r.features.is_empty() {
                r.features = derived.to_vec();
            } else if r.features.len() != FEATURE_DIM
                || r.features.iter().zip(&derived).enumerate().any(|(k, (a, b))| {
                    let d = if k % 3 == 2 { clamber_model::wrap_angle(a - b) } else { a - b };
                    !(d.abs() <= 1e-6)
                })
            {
                return Err(perr("features disagree with the ones derived from holds and free_limb".into()));
            }
        } else if r.features.len() != FEATURE_DIM {
            return Err(perr(format!("features: expected {FEATURE_DIM} numbers, got {}", r.features.len())));
        }
        if let Some(s) = section.as_mut() {
            s.2 += 1;
        }
        records.push(r);
    }
    close(section)?;
    let header =
        header.ok_or_else(|| DataError::Parse { path: p, line: 1, message: "empty file: no header".into() })?;
    Ok((header, records))
}

/// What [`merge_shards`] checked and wrote.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct MergeReport {
    /// Shards merged (`N` of `K/N`).
    pub shards: u64,
    /// Blocks of the whole run.
    pub blocks: u64,
    /// Records written.
    pub records: u64,
}

/// Merges the shard files of one `clamber data` run into one labels file, in shard order, after checking
/// that they belong together: every file has one header, all headers agree on robot, incline, friction,
/// seed, budget, settings and count, their shards are `0/N .. N-1/N` each exactly once (so no block is
/// missing or repeated), and each file holds exactly the records its shard's blocks have. The output is
/// written atomically, with one header for the whole run, replacing a file there.
pub fn merge_shards(inputs: &[&Path], out: &Path) -> Result<MergeReport, DataError> {
    merge_shards_to(inputs, out, clamber_model::io::OnExisting::Replace)
}

/// [`merge_shards`], doing `on_existing` when `out` exists ([`clamber_model::io::publish`]).
pub fn merge_shards_to(
    inputs: &[&Path],
    out: &Path,
    on_existing: clamber_model::io::OnExisting,
) -> Result<MergeReport, DataError> {
    let bad = |m: String| Err(DataError::Invalid(m));
    if inputs.is_empty() {
        return bad("no shard files to merge".into());
    }
    let mut parts: Vec<(Shard, LabelsHeader, Vec<LabelRecord>, String)> = Vec::new();
    for p in inputs {
        let name = p.display().to_string();
        let (h, records) = read_labels(p)?;
        let Some(shard) = h.shard.as_deref() else {
            return bad(format!("{name}: its header names no shard (was it made with --shard K/N?)"));
        };
        let shard: Shard = shard.parse().map_err(|e: DataError| DataError::Invalid(format!("{name}: {e}")))?;
        if h.count.is_none() || h.settings.is_none() {
            return bad(format!("{name}: its header lacks the run's count or settings (not made by clamber data)"));
        }
        parts.push((shard, h, records, name));
    }
    let (first, first_name) = (parts[0].1.clone(), parts[0].3.clone());
    let n = parts[0].0.count;
    for (shard, h, _, name) in &parts {
        let same = LabelsHeader { shard: first.shard.clone(), records: first.records, ..h.clone() };
        if same != first {
            return bad(format!(
                "{name}: its header differs from {first_name}'s (robot, physics, seed, budget, settings or count): \
                 the shards come from different runs"
            ));
        }
        if shard.count != n {
            return bad(format!("{name}: shard {shard}, but {first_name} is one of {n}"));
        }
    }
    parts.sort_by_key(|p| p.0.index);
    for k in 0..n {
        let with: Vec<&String> = parts.iter().filter(|p| p.0.index == k).map(|p| &p.3).collect();
        match with.len() {
            0 => return bad(format!("shard {k}/{n} is missing: its blocks would be missing from the run")),
            1 => {}
            _ => {
                return bad(format!("shard {k}/{n} is given more than once ({}): its blocks would repeat", with.len()));
            }
        }
    }
    let count = first.count.unwrap_or(0);
    let bs = first.settings.map(|s| s.block_size as u64).unwrap_or(1);
    let mut total = 0;
    for (shard, _, records, name) in &parts {
        let want: u64 = shard_blocks(count, bs, Some(*shard)).map(|b| block_len(count, bs, b)).sum();
        if records.len() as u64 != want {
            return bad(format!("{name}: shard {shard} holds {} records, its blocks have {want}", records.len()));
        }
        total += want;
    }
    let header = LabelsHeader { shard: None, records: Some(total), ..first };
    let all: Vec<LabelRecord> = parts.into_iter().flat_map(|p| p.2).collect();
    write_labels_to(out, &header, &all, on_existing)?;
    Ok(MergeReport { shards: n, blocks: count.div_ceil(bs), records: total })
}

/// Label noise: of `n` negatives (the first `n` in `records`), how many a `factor` times longer budget
/// turns positive. Returns `(checked, flipped)`.
pub fn label_noise(
    robot: &Robot,
    header: &LabelsHeader,
    records: &[LabelRecord],
    n: usize,
    factor: u64,
    seed: u64,
) -> (usize, usize) {
    let negatives: Vec<&LabelRecord> = records.iter().filter(|r| !r.label).take(n).collect();
    let flipped = negatives
        .par_iter()
        .enumerate()
        .filter(|(i, r)| {
            let mut rng = ChaCha8Rng::seed_from_u64(seed.wrapping_add(*i as u64));
            label_transition(
                robot,
                header.incline_deg,
                header.friction,
                &r.transition(),
                header.budget * factor,
                &mut rng,
            )
            .is_ok_and(|l| l.0)
        })
        .count();
    (negatives.len(), flipped)
}

/// Wall sweeps: the walls of a wall-conditioned training set.
///
/// A wall-conditioned classifier ([`crate::FeatureMap::GeometricWall`]) learns from labels of many walls.
/// Each wall's labels are an ordinary run of [`generate`] with that wall's incline and friction, in a file of
/// its own (so every labels file keeps one physics, as its header says). Wall `k` of a sweep over the
/// rectangle `incline x friction` is point `k + 1` of the Halton sequence in bases 2 and 3, scaled to the
/// rectangle, with the incline rounded to 0.1 degree and the friction to 0.001 (ties to even): every prefix of
/// the sweep spreads evenly over the rectangle, so a sweep can be extended without relabelling, and the
/// walls are never a grid that a classifier could learn by heart.
pub mod sweep {
    use crate::features::Wall;

    /// The inclines (degrees) and frictions the shipped wall-conditioned classifier was trained over.
    pub const DEFAULT_INCLINES: [f64; 2] = [30.0, 90.0];
    /// See [`DEFAULT_INCLINES`].
    pub const DEFAULT_FRICTIONS: [f64; 2] = [0.3, 1.0];

    /// The radical inverse of `i` in base `b` (the Halton sequence's coordinate).
    pub fn radical_inverse(mut i: u64, b: u64) -> f64 {
        let (mut f, mut r) = (1.0, 0.0);
        while i > 0 {
            f /= b as f64;
            r += f * (i % b) as f64;
            i /= b;
        }
        r
    }

    /// Wall `k` (0-based) of the sweep over `inclines` (degrees) and `frictions`.
    pub fn wall(k: u64, inclines: [f64; 2], frictions: [f64; 2]) -> Wall {
        let round = |v: f64, scale: f64| (v * scale).round_ties_even() / scale;
        Wall {
            incline_deg: round(inclines[0] + (inclines[1] - inclines[0]) * radical_inverse(k + 1, 2), 10.0),
            friction: round(frictions[0] + (frictions[1] - frictions[0]) * radical_inverse(k + 1, 3), 1000.0),
        }
    }
}

/// Robot sweeps: the robots (and walls) of a robot-conditioned training set.
///
/// Robot `k` of the sweep is point `k` of Roberts' additive recurrence in 9 dimensions (`u_j = frac(0.5 + k
/// alpha_j)`, `alpha_j = phi^-(j+1)`, `phi` the positive root of `x^10 = x + 1`), which spreads a few dozen
/// points evenly where the Halton sequence's high bases would line them up. The 9 coordinates are scaled to
/// the [`ROBOT_RANGES`](robot_sweep::ROBOT_RANGES): incline, friction, then the body. Point 0 is the middle
/// of every range: LEMUR IIb on a 60-degree wall with friction 0.65. Values are rounded (0.1 degree, 0.001, 1 mm, 10 g, 0.01 N m; ties to
/// even). The parts a robot-conditioned model holds fixed (hip angles, link radius, joint limits) are LEMUR
/// IIb's.
pub mod robot_sweep {
    use crate::features::{Body, Wall};
    use clamber_model::RobotSpec;

    /// `(low, high, rounding scale)` of each coordinate: incline (degrees), friction, chassis radius (m),
    /// `L1`, `L2` (m), chassis mass, link mass (kg), hip and elbow torque limits (N m). The body ranges are
    /// LEMUR IIb's values -20% / +20%.
    pub const ROBOT_RANGES: [(f64, f64, f64); 9] = [
        (30.0, 90.0, 10.0),
        (0.3, 1.0, 1000.0),
        (0.12, 0.18, 1000.0),
        (0.16, 0.24, 1000.0),
        (0.16, 0.24, 1000.0),
        (3.7, 5.5, 100.0),
        (0.24, 0.36, 100.0),
        (6.4, 9.6, 100.0),
        (6.4, 9.6, 100.0),
    ];

    fn alphas() -> [f64; 9] {
        // Newton's method on x^10 - x - 1 (powers by multiplication only, so every platform agrees).
        let mut x = 2.0f64;
        for _ in 0..60 {
            let mut p = 1.0;
            for _ in 0..9 {
                p *= x;
            }
            x -= (p * x - x - 1.0) / (10.0 * p - 1.0);
        }
        let mut a = 1.0;
        std::array::from_fn(|_| {
            a /= x;
            a
        })
    }

    /// Point `k` of the sweep: the wall and the robot (named `sweep robot K`, LEMUR IIb's fixed parts).
    pub fn robot(k: u64) -> (Wall, RobotSpec) {
        let a = alphas();
        let v: [f64; 9] = std::array::from_fn(|j| {
            let u = (0.5 + a[j] * k as f64) % 1.0;
            let (lo, hi, s) = ROBOT_RANGES[j];
            ((lo + (hi - lo) * u) * s).round_ties_even() / s
        });
        let mut spec = clamber_model::Robot::lemur2b().spec().clone();
        spec.name = format!("sweep robot {k}");
        spec.chassis_radius = v[2];
        spec.link_lengths = [v[3], v[4]];
        spec.chassis_mass = v[5];
        spec.link_mass = v[6];
        spec.torque_limits = Some([v[7], v[8]]);
        (Wall { incline_deg: v[0], friction: v[1] }, spec)
    }

    /// The body range the sweep spans (what a model trained on all of it is declared for).
    pub fn body_range() -> crate::model::BodyRange {
        let r = |j: usize| [ROBOT_RANGES[j].0, ROBOT_RANGES[j].1];
        crate::model::BodyRange {
            chassis_radius: r(2),
            link_lengths: [r(3), r(4)],
            chassis_mass: r(5),
            link_mass: r(6),
            torque_limits: [r(7), r(8)],
        }
    }

    /// The body of robot `k`.
    pub fn body(k: u64) -> Body {
        Body::of(&robot(k).1)
    }
}
