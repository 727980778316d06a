//! One labelling run: the blocks of a run (or of its shard) labelled in parallel into `FILE.partial`, which
//! keeps every finished block when the run is cancelled or runs out of time and is renamed to `FILE` when
//! the run is complete; a resumed run keeps the partial file's blocks (checked against their digests) and
//! labels the rest.

use super::{PipelineError, Report};
use crate::dataset::{
    DataSettings, GenerationStats, LabelRecord, LabelsHeader, LabelsWriter, MAX_COUNT, Shard, block_len,
    generate_blocks, label_noise, shard_blocks,
};
use clamber_model::Robot;
use clamber_model::io::OnExisting;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// The default block size of a run of `count` records: `ceil(count / 64)`, between 1 and 1000. Runs of
/// 64,000 records or more use blocks of 1000 (the size the shipped training sets were made with); smaller
/// runs still have 64 blocks to share among shards. It depends on the count only, never on the shard, so
/// the shards of a run concatenate to the unsharded run.
pub fn default_block_size(count: u64) -> usize {
    count.div_ceil(64).clamp(1, DataSettings::default().block_size as u64) as usize
}

/// The partial file of a run writing `out`.
pub fn partial_path(out: &Path) -> PathBuf {
    let mut name = out.as_os_str().to_owned();
    name.push(".partial");
    PathBuf::from(name)
}

/// One labelling run (or one shard of it).
#[derive(Debug, Clone)]
pub struct LabelRun {
    /// The robot.
    pub robot: Robot,
    /// The wall and the generation's parameters.
    pub settings: DataSettings,
    /// The run's seed.
    pub seed: u64,
    /// Records of the whole run (a shard labels its part).
    pub count: u64,
    /// The shard to label, if not all.
    pub shard: Option<Shard>,
    /// The labels file; `FILE.partial` while the run goes on.
    pub out: PathBuf,
    /// Continue from `FILE.partial`.
    pub resume: bool,
    /// Stop after this long, as a cancellation would: finished blocks stay in the partial file.
    pub time_limit: Option<Duration>,
    /// Afterwards, relabel this many negatives with a 10x budget and count how many flip.
    pub noise_check: usize,
    /// Whether the finished file may replace an existing one.
    pub on_existing: OnExisting,
}

/// How a labelling run ended.
#[derive(Debug, Clone, PartialEq)]
pub enum LabelOutcome {
    /// Every block is labelled and the file written.
    Complete {
        /// Records in the file.
        written: u64,
        /// Of which kept from the partial file of an earlier run.
        kept: u64,
        /// Positives among those labelled this run.
        positives: u64,
        /// The generation's counters (this run's blocks).
        stats: GenerationStats,
        /// `(checked, flipped)` of the noise check, if asked for.
        noise: Option<(usize, usize)>,
    },
    /// Stopped before the end: cancelled, or out of time; the finished blocks are in the partial file.
    Stopped {
        /// Out of time (not cancelled).
        timed_out: bool,
    },
}

impl LabelRun {
    /// A run of `count` records with seed `seed` into `out`, the defaults otherwise (LEMUR IIb's wall of the
    /// paper, the default block size for the count).
    pub fn new(robot: Robot, settings: DataSettings, seed: u64, count: u64, out: PathBuf) -> LabelRun {
        LabelRun {
            robot,
            settings,
            seed,
            count,
            shard: None,
            out,
            resume: false,
            time_limit: None,
            noise_check: 0,
            on_existing: OnExisting::Keep,
        }
    }

    /// The header this run writes.
    pub fn header(&self) -> LabelsHeader {
        LabelsHeader::for_run(&self.robot, &self.settings, self.seed, self.count, self.shard)
    }

    /// Checks the run's options: the settings, the count, the partial file.
    pub fn check(&self) -> Result<(), PipelineError> {
        self.settings.validate().map_err(|e| PipelineError::Options(format!("--{e}")))?;
        if !(1..=MAX_COUNT).contains(&self.count) {
            return Err(PipelineError::Options(format!("--count must be in 1..={MAX_COUNT}, got {}", self.count)));
        }
        let partial = partial_path(&self.out);
        if self.resume && !partial.is_file() {
            return Err(PipelineError::Options(format!("--resume: there is no {} to resume", partial.display())));
        }
        if !self.resume && partial.exists() {
            return Err(PipelineError::Options(format!(
                "{} exists: an earlier run was interrupted; pass --resume to continue it, or remove the file",
                partial.display()
            )));
        }
        Ok(())
    }

    /// Labels the run's blocks until done, `cancel` is raised or the time limit passes; `progress` hears
    /// of the records labelled (with those kept) and the records expected.
    pub fn run(
        &self,
        cancel: &Arc<AtomicBool>,
        progress: &(dyn Fn(u64, u64) + Sync),
        report: &mut dyn Report,
    ) -> Result<LabelOutcome, PipelineError> {
        self.check()?;
        let (settings, partial) = (&self.settings, partial_path(&self.out));
        let bs = settings.block_size as u64;
        let blocks = shard_blocks(self.count, bs, self.shard);
        let expected: u64 = blocks.clone().map(|b| block_len(self.count, bs, b)).sum();
        if expected == 0 {
            report.say(&format!(
                "note: shard {} of a {}-record run gets no block of {bs} records; the file will hold only its header \
                 (a smaller --block-size spreads the records over the shards)",
                self.shard.map(|s| s.to_string()).unwrap_or_default(),
                self.count
            ));
        }
        let header = self.header();
        let (mut writer, first) = if self.resume {
            let (w, first) = LabelsWriter::resume(&partial, &header, self.count, bs, blocks.clone())?;
            report.say(&format!(
                "resuming {}: {} records in {} blocks kept",
                partial.display(),
                w.written(),
                first - blocks.start
            ));
            (w, first)
        } else {
            (LabelsWriter::create(&partial, &header)?, blocks.start)
        };
        if let Some(limit) = self.time_limit {
            let cancel = cancel.clone();
            std::thread::spawn(move || {
                std::thread::sleep(limit);
                cancel.store(true, Ordering::Relaxed);
            });
        }
        let kept = writer.written();
        progress(kept, expected);
        let t0 = Instant::now();
        let mut positives = 0u64;
        let mut noise_pool: Vec<LabelRecord> = Vec::new();
        let (stats, next) = generate_blocks(
            &self.robot,
            settings,
            self.seed,
            self.count,
            first..blocks.end,
            cancel,
            &|n| progress(kept + n, expected),
            &mut |_, records| {
                positives += records.iter().filter(|r| r.label).count() as u64;
                if noise_pool.len() < self.noise_check {
                    let more = records.iter().filter(|r| !r.label).take(self.noise_check - noise_pool.len());
                    noise_pool.extend(more.cloned());
                }
                writer.append(records)
            },
        )?;
        let secs = t0.elapsed().as_secs_f64();
        let written = writer.written();
        if next < blocks.end {
            let timed_out = self.time_limit.is_some_and(|l| t0.elapsed() >= l);
            report.say(&format!(
                "{}: {written} of {expected} records ({} of {} blocks) are kept in {}; run the same command \
                 with --resume to finish",
                if timed_out { "time limit reached" } else { "interrupted" },
                next - blocks.start,
                blocks.end - blocks.start,
                partial.display()
            ));
            return Ok(LabelOutcome::Stopped { timed_out });
        }
        writer.finish_to(&self.out, self.on_existing)?;
        report.say(&format!(
            "{written} labelled transitions{} in {secs:.1} s ({:.0}/s this run) -> {}",
            self.shard.map(|s| format!(" (shard {s})")).unwrap_or_default(),
            (written - kept) as f64 / secs.max(1e-9),
            self.out.display()
        ));
        report.say(&format!(
            "uniform phase: {}/{} feasible = {:.2}% (offsets in [-{d}, {d}]^2, budget {}{})",
            stats.uniform_positives,
            stats.uniform_draws,
            100.0 * stats.uniform_positives as f64 / stats.uniform_draws.max(1) as f64,
            settings.label_budget,
            if kept > 0 { "; blocks labelled this run only" } else { "" },
            d = settings.domain
        ));
        report.say(&format!(
            "this run: {}/{} positive = {:.1}%; label failures (skipped and redrawn): {}",
            positives,
            written - kept,
            100.0 * positives as f64 / (written - kept).max(1) as f64,
            stats.label_failures
        ));
        let noise = (self.noise_check > 0).then(|| {
            let n = self.noise_check;
            let (checked, flipped) = label_noise(&self.robot, &header, &noise_pool, n, 10, self.seed ^ 0xA015E);
            report.say(&format!(
                "label noise: {flipped}/{checked} negatives = {:.2}% turn positive with a 10x budget ({} samples)",
                100.0 * flipped as f64 / checked.max(1) as f64,
                10 * settings.label_budget
            ));
            (checked, flipped)
        });
        Ok(LabelOutcome::Complete { written, kept, positives, stats, noise })
    }
}
