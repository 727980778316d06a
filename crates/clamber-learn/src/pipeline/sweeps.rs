//! Sweeps: one labelling run per wall of a wall sweep (for a wall-conditioned classifier) or per robot of a
//! robot sweep (each robot on its own wall), each into its own file of one directory. Finished items are
//! kept: resumed, an item whose file is complete (and is this sweep's) is skipped, and the item that was
//! interrupted continues from its partial file.

use super::labelling::{LabelOutcome, LabelRun, partial_path};
use super::{PipelineError, Report};
use crate::dataset::{LabelsHeader, read_labels, robot_sweep, sweep};
use clamber_model::Robot;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

/// Checks wall ranges: two values each, `LOW <= HIGH`, within `[0, 90]` degrees and `[0, 10]`.
pub fn wall_ranges(inclines: &[f64], frictions: &[f64]) -> Result<([f64; 2], [f64; 2]), PipelineError> {
    let range = |flag: &str, v: &[f64], lo: f64, hi: f64| -> Result<[f64; 2], PipelineError> {
        match v {
            [a, b] if lo <= *a && a <= b && *b <= hi => Ok([*a, *b]),
            _ => Err(PipelineError::Options(format!(
                "{flag}: expected LOW,HIGH with {lo} <= LOW <= HIGH <= {hi}, got {v:?}"
            ))),
        }
    };
    Ok((
        range("--incline-range", inclines, 0.0, 90.0)?,
        range("--friction-range", frictions, 0.0, clamber_model::terrain::MAX_FRICTION)?,
    ))
}

/// The file of wall `k` in a sweep's directory.
pub fn wall_file(dir: &Path, k: u64) -> PathBuf {
    dir.join(format!("wall-{k:02}.jsonl"))
}

/// The labels file of robot `k` in a robot sweep's directory (its robot is the same name with `.ron`).
pub fn robot_file(dir: &Path, k: u64) -> PathBuf {
    dir.join(format!("robot-{k:02}.jsonl"))
}

/// What a sweep labels: walls for one robot, or robots (each on its own wall).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SweepKind {
    /// Walls of `inclines x frictions`.
    Walls {
        /// The inclines' range (degrees).
        inclines: [f64; 2],
        /// The frictions' range.
        frictions: [f64; 2],
    },
    /// Robots like LEMUR IIb, each on its own wall.
    Robots,
}

/// A sweep of `n` items: item `k` is `run` with seed `run.seed + k`, on its wall (and robot), into its file
/// in the directory `run.out`.
#[derive(Debug, Clone)]
pub struct Sweep {
    /// What is swept.
    pub kind: SweepKind,
    /// Items in the sweep.
    pub n: u64,
    /// Only this item (e.g. one task of a Slurm job array or a Kubernetes Indexed Job).
    pub index: Option<u64>,
    /// Every item's run, but for its seed, wall, robot and file; `out` is the sweep's directory.
    pub run: LabelRun,
}

impl Sweep {
    /// Labels the sweep's items in order; stops at the first item that does not complete.
    pub fn run(
        &self,
        cancel: &Arc<AtomicBool>,
        progress: &(dyn Fn(u64, u64) + Sync),
        report: &mut dyn Report,
    ) -> Result<LabelOutcome, PipelineError> {
        let (n, dir) = (self.n, &self.run.out);
        let flag = if self.kind == SweepKind::Robots { "--robots" } else { "--walls" };
        if !(1..=10_000).contains(&n) {
            return Err(PipelineError::Options(format!("{flag} must be in 1..=10000, got {n}")));
        }
        if let Some(k) = self.index
            && k >= n
        {
            return Err(PipelineError::Options(format!("--index {k}: the sweep has items 0..{n}")));
        }
        if dir.exists() && !dir.is_dir() {
            return Err(PipelineError::Options(format!(
                "--out {}: with --walls, the output is a directory (one file per wall), and this is a file",
                dir.display()
            )));
        }
        std::fs::create_dir_all(dir).map_err(|e| PipelineError::Options(format!("--out {}: {e}", dir.display())))?;
        let deadline = self.run.time_limit.map(|l| Instant::now() + l);
        let ks: Vec<u64> = match self.index {
            Some(k) => vec![k],
            None => (0..n).collect(),
        };
        let what = if self.kind == SweepKind::Robots { "robot" } else { "wall" };
        let mut last = None;
        for k in ks {
            let (wall, out, robot) = match self.kind {
                SweepKind::Walls { inclines, frictions } => {
                    (sweep::wall(k, inclines, frictions), wall_file(dir, k), self.run.robot.clone())
                }
                SweepKind::Robots => {
                    let (wall, spec) = robot_sweep::robot(k);
                    let out = robot_file(dir, k);
                    let ron = out.with_extension("ron");
                    // The robot's file, beside its labels: written once (a resumed run finds it).
                    if !ron.is_file() {
                        clamber_model::io::write_file(&ron, &spec).map_err(PipelineError::Robot)?;
                    }
                    (wall, out, Robot::load(&ron)?)
                }
            };
            let seed =
                self.run.seed.checked_add(k).ok_or_else(|| PipelineError::Options("--seed + wall overflows".into()))?;
            let settings = crate::dataset::DataSettings {
                incline_deg: wall.incline_deg,
                friction: wall.friction,
                ..self.run.settings
            };
            let mut one = LabelRun {
                robot,
                settings,
                seed,
                out: out.clone(),
                resume: self.run.resume && partial_path(&out).is_file(),
                ..self.run.clone()
            };
            if self.run.resume && out.is_file() && !partial_path(&out).exists() {
                // Kept only if it is this item's run: the same robot, wall, seed, count and settings.
                let want: LabelsHeader = one.header();
                let (have, _) = read_labels(&out)?;
                if have != want {
                    return Err(PipelineError::Labels(format!(
                        "{}: this file belongs to another run (its header differs from this sweep's item {k}: seed, \
                         count, shard, robot, wall or settings); remove it or run the command that made it",
                        out.display()
                    )));
                }
                report.say(&format!("{what} {k}/{n} ({wall}): {} is complete, kept", out.display()));
                continue;
            }
            one.time_limit = match deadline {
                Some(d) => match d.checked_duration_since(Instant::now()) {
                    Some(l) if !l.is_zero() => Some(l),
                    _ => {
                        report.say(&format!(
                            "time limit reached before wall {k}; run the same command with --resume to finish"
                        ));
                        return Ok(LabelOutcome::Stopped { timed_out: true });
                    }
                },
                None => None,
            };
            report.say(&format!("{what} {k}/{n}: {wall}, seed {seed} -> {}", out.display()));
            let outcome = one.run(cancel, progress, report)?;
            if matches!(outcome, LabelOutcome::Stopped { .. }) {
                return Ok(outcome);
            }
            last = Some(outcome);
        }
        Ok(last.unwrap_or(LabelOutcome::Complete {
            written: 0,
            kept: 0,
            positives: 0,
            stats: Default::default(),
            noise: None,
        }))
    }
}
