//! Generating labelled transitions block by block: labelling, the uniform and densifying phases, shards, and
//! label noise (the [module documentation](super) describes the method).

use super::records::*;
use crate::encoding::{Encoder, FEATURE_DIM, Features, Transition};
use clamber_model::{Robot, Stance};
use clamber_prm::{Budget, StanceSampler};
use clamber_statics::Statics;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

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
