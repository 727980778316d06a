//! Labelled transitions: generation (uniform, then boundary-densifying), labelling, and the JSON Lines file
//! format of FORMATS.md ("Labelled transitions").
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
use std::io::{BufRead, Write};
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
    /// Canonical features.
    pub features: Vec<f64>,
    /// Whether a witness was found.
    pub label: bool,
    /// The witness configuration of a positive.
    pub witness: Option<Config>,
    /// Samples the sampler drew.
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

/// Labels one transition with the transition sampler.
pub fn label_transition(
    robot: &Robot,
    incline_deg: f64,
    friction: f64,
    t: &Transition,
    budget: u64,
    rng: &mut ChaCha8Rng,
) -> (bool, Option<Config>, u64) {
    let terrain = t.terrain(incline_deg, friction).expect("finite generated holds");
    let statics = Statics::new(robot.clone(), terrain);
    let stance = Stance::new([Some(0), Some(1), Some(2), Some(3)]);
    let mut sampler = StanceSampler::transition(&statics, stance, t.free_limb).expect("holds exist");
    let out = sampler.sample(rng, &Budget::count(budget));
    (out.config().is_some(), out.config().copied(), out.samples())
}

fn record(encoder: &Encoder, t: &Transition, label: (bool, Option<Config>, u64)) -> LabelRecord {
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
}

impl GenerationStats {
    fn merge(&mut self, o: &GenerationStats) {
        self.uniform_draws += o.uniform_draws;
        self.uniform_positives += o.uniform_positives;
        self.records += o.records;
        self.positives += o.positives;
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

/// Generates block `block` of `len` records (see the module docs).
pub fn generate_block(
    robot: &Robot,
    s: &DataSettings,
    seed: u64,
    block: u64,
    len: usize,
) -> (Vec<LabelRecord>, GenerationStats) {
    let encoder = Encoder::new(robot).expect("the robot's hips are evenly spaced");
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ block.wrapping_mul(0x9E37_79B9_7F4A_7C15).rotate_left(17));
    let mut out: Vec<LabelRecord> = Vec::with_capacity(len);
    let mut stats = GenerationStats::default();
    let mut positives: Vec<usize> = Vec::new();
    // 1. Uniform phase.
    while positives.len() < s.uniform_positives && (stats.uniform_draws as usize) < s.max_uniform && out.len() < len {
        let mut holds = [[0.0, 0.0, rng.random_range(-PI..PI)]; 4];
        for h in holds.iter_mut().skip(1) {
            *h = [
                rng.random_range(-s.domain..s.domain),
                rng.random_range(-s.domain..s.domain),
                rng.random_range(-PI..PI),
            ];
        }
        let t = Transition { holds, free_limb: 0 };
        let l = label_transition(robot, s.incline_deg, s.friction, &t, s.label_budget, &mut rng);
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
    while out.len() < len && !positives.is_empty() {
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
            let l = label_transition(robot, s.incline_deg, s.friction, &t, s.label_budget, &mut rng);
            if l.0 {
                positives.push(out.len());
            }
            out.push(record(&encoder, &t, l));
        }
    }
    stats.records = out.len() as u64;
    stats.positives = out.iter().filter(|r| r.label).count() as u64;
    (out, stats)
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
    if s.block_size == 0 || s.label_budget == 0 || s.domain.is_nan() || s.domain <= 0.0 {
        return Err(DataError::Invalid("block_size, label_budget and domain must be positive".into()));
    }
    Encoder::new(robot).map_err(|e| DataError::Invalid(e.to_string()))?;
    let bs = s.block_size as u64;
    let blocks = count.div_ceil(bs);
    let shard = shard.unwrap_or(Shard { index: 0, count: 1 });
    let (b0, b1) = (blocks * shard.index / shard.count, blocks * (shard.index + 1) / shard.count);
    let done = std::sync::atomic::AtomicU64::new(0);
    let parts: Vec<(Vec<LabelRecord>, GenerationStats)> = (b0..b1)
        .into_par_iter()
        .map(|b| {
            let len = bs.min(count - b * bs) as usize;
            let r = generate_block(robot, s, seed, b, len);
            progress(done.fetch_add(r.0.len() as u64, std::sync::atomic::Ordering::Relaxed) + r.0.len() as u64);
            r
        })
        .collect();
    let mut stats = GenerationStats::default();
    let mut records = Vec::new();
    for (r, st) in parts {
        stats.merge(&st);
        records.extend(r);
    }
    Ok((records, stats))
}

/// Writes a labels file: the header line, then one record per line.
pub fn write_labels(path: &Path, header: &LabelsHeader, records: &[LabelRecord]) -> Result<(), DataError> {
    let io = |source| DataError::Io { path: path.display().to_string(), source };
    let mut w = std::io::BufWriter::new(std::fs::File::create(path).map_err(io)?);
    let h = serde_json::to_string(&HeaderLine { header: header.clone() }).expect("serialisable");
    writeln!(w, "{h}").map_err(io)?;
    for r in records {
        writeln!(w, "{}", serde_json::to_string(r).expect("serialisable")).map_err(io)?;
    }
    w.flush().map_err(io)
}

/// Reads a labels file. Repeated header lines (from concatenated shards) must agree with the first, apart
/// from the shard they name.
pub fn read_labels(path: &Path) -> Result<(LabelsHeader, Vec<LabelRecord>), DataError> {
    let p = path.display().to_string();
    let file = std::fs::File::open(path).map_err(|source| DataError::Io { path: p.clone(), source })?;
    let mut header: Option<LabelsHeader> = None;
    let mut records = Vec::new();
    for (i, line) in std::io::BufReader::new(file).lines().enumerate() {
        let line = line.map_err(|source| DataError::Io { path: p.clone(), source })?;
        if line.trim().is_empty() {
            continue;
        }
        let perr = |message: String| DataError::Parse { path: p.clone(), line: i + 1, message };
        if line.trim_start().starts_with("{\"header\"") {
            let h: HeaderLine = serde_json::from_str(&line).map_err(|e| perr(e.to_string()))?;
            if h.header.format != LABELS_FORMAT {
                return Err(perr(format!("format `{}`, expected `{LABELS_FORMAT}`", h.header.format)));
            }
            match &header {
                None => header = Some(h.header),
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
        let r: LabelRecord = serde_json::from_str(&line).map_err(|e| perr(e.to_string()))?;
        if r.free_limb >= 4 {
            return Err(perr(format!("free_limb {} is not a limb (0..3)", r.free_limb)));
        }
        if r.holds.iter().flatten().any(|v| !v.is_finite()) {
            return Err(perr("holds must be finite numbers".into()));
        }
        records.push(r);
    }
    let header =
        header.ok_or_else(|| DataError::Parse { path: p, line: 1, message: "empty file: no header".into() })?;
    Ok((header, records))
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
            .0
        })
        .count();
    (negatives.len(), flipped)
}
