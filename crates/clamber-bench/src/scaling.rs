//! The scaling suite: contenders on generated walls of increasing height, each run's time, peak memory,
//! expansions and path length, every plan verified; tables and a chart ([`clamber::render::chart`]).

use crate::BenchError;
use crate::contender::Contender;
use crate::measure::measure_then;
use crate::measure::median_ratio;
use clamber::render::chart::{ScalingPoint, median, scaling_chart};
use clamber::search::{MspSettings, MspStats};
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::Path;

pub use clamber::search::generate::route_wall as scaling_wall;

/// The scaling suite: contenders on generated walls of increasing height (the recipe of
/// `fixtures/problems/wall-*.ron`: 1.2 m wide, 20 random holds per square metre at least 0.15 m apart with
/// normals within 45 degrees of up, and a guaranteed two-column route with rungs every 0.2 m), one wall per
/// height and seed. Each run records its time, the process's peak resident memory during the run (Linux), its
/// expansions and its path length; every plan is verified.
#[derive(Debug, Clone)]
pub struct Scaling<'a> {
    /// Wall heights above the start (m).
    pub heights: Vec<f64>,
    /// Walls (and planner seeds) per height: `1..=seeds`.
    pub seeds: u64,
    /// The contenders.
    pub contenders: Vec<Contender<'a>>,
    /// The planners' settings.
    pub settings: MspSettings,
}

/// One run of the scaling suite.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ScalingRun {
    /// The contender's label.
    pub planner: String,
    /// The wall's height (m).
    pub height: f64,
    /// The wall's seed (and the planner's).
    pub seed: u64,
    /// Holds on the wall.
    pub holds: usize,
    /// Whether a plan was found.
    pub found: bool,
    /// Whether it passed the independent verifier.
    pub verified: bool,
    /// Peak resident memory of the process during the run (MB), where the system tells it (Linux).
    pub peak_mb: Option<f64>,
    /// The run's counters and times.
    pub stats: MspStats,
    /// The oracle's time for the run's plan (s): sampling just its transitions and planning just its motions
    /// ([`Oracle`](crate::Oracle)); `None` without a plan (or in reports written before it existed).
    #[serde(default)]
    pub oracle_s: Option<f64>,
    /// The oracle's parts ([`Oracle`](crate::Oracle)): its sampling and its planning time, and how many
    /// transitions and motions it re-ran; `None` without a plan (or in reports written before it was kept).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub oracle: Option<crate::Oracle>,
}

/// What the scaling suite measured.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ScalingReport {
    /// The heights, in order.
    pub heights: Vec<f64>,
    /// Contender labels, in order.
    pub planners: Vec<String>,
    /// The settings.
    pub settings: MspSettings,
    /// Every run.
    pub runs: Vec<ScalingRun>,
}

/// Resets the process's peak-RSS mark (Linux: `/proc/self/clear_refs`); whether it could.
fn reset_peak_rss() -> bool {
    std::fs::write("/proc/self/clear_refs", "5").is_ok()
}

/// The process's peak RSS since the last reset (MB), from `/proc/self/status`.
fn peak_rss_mb() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb / 1024.0)
}

impl Scaling<'_> {
    /// Runs the suite one run at a time (so that each run's peak memory is its own), calling `on_run` after
    /// each.
    pub fn run(
        &self,
        robot: &clamber::model::Robot,
        on_run: &dyn Fn(&ScalingRun),
    ) -> Result<ScalingReport, BenchError> {
        if self.heights.is_empty() || self.seeds == 0 || self.contenders.is_empty() {
            return Err(BenchError::Empty);
        }
        self.settings.validate().map_err(clamber::search::PlanError::from)?;
        let mut runs = Vec::new();
        for &height in &self.heights {
            for seed in 1..=self.seeds {
                let Some(problem) = scaling_wall(robot, height, seed) else { continue };
                for c in &self.contenders {
                    let measured = reset_peak_rss();
                    let mut peak_mb = None;
                    let mut read_peak = || peak_mb = if measured { peak_rss_mb() } else { None };
                    let m = measure_then(&problem, c.planner, &self.settings, seed, true, &mut read_peak);
                    let (found, verified, stats) = (m.found, m.verified, m.stats);
                    let run = ScalingRun {
                        planner: c.label.clone(),
                        height,
                        seed,
                        holds: problem.terrain.holds().len(),
                        found,
                        verified,
                        peak_mb,
                        stats,
                        oracle_s: m.oracle.map(|o| o.total_s()),
                        oracle: m.oracle,
                    };
                    on_run(&run);
                    runs.push(run);
                }
            }
        }
        Ok(ScalingReport {
            heights: self.heights.clone(),
            planners: self.contenders.iter().map(|c| c.label.clone()).collect(),
            settings: self.settings,
            runs,
        })
    }
}

impl ScalingReport {
    fn group(&self, planner: &str, height: f64) -> Vec<&ScalingRun> {
        self.runs.iter().filter(|r| r.planner == planner && r.height == height).collect()
    }

    /// `scaling.json`.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("a report serialises")
    }

    /// `scaling.md`: per contender and height, successes, median / max time, median peak memory, median
    /// expansions and path length.
    pub fn tables(&self) -> String {
        let mut md = String::from(
            "# clamber bench --scaling\n\nWalls 1.2 m wide, 20 holds per m^2 and a two-column route (rungs 0.2 m), one per height and seed; one run at a time.\n\n| planner | height (m) | holds (median) | success | verified | median time (s) | max time (s) | median peak memory (MB) | max peak memory (MB) | median expansions | median path length | median time / oracle |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n",
        );
        for p in &self.planners {
            for &h in &self.heights {
                let g = self.group(p, h);
                if g.is_empty() {
                    continue;
                }
                let ok: Vec<&&ScalingRun> = g.iter().filter(|r| r.found).collect();
                let mut t: Vec<f64> = g.iter().map(|r| r.stats.time_s.total).collect();
                let mut mem: Vec<f64> = g.iter().filter_map(|r| r.peak_mb).collect();
                let mut exp: Vec<f64> = g.iter().map(|r| r.stats.expansions as f64).collect();
                let mut len: Vec<f64> = ok.iter().map(|r| r.stats.path_length as f64).collect();
                let mut holds: Vec<f64> = g.iter().map(|r| r.holds as f64).collect();
                let max = |v: &[f64]| v.iter().copied().fold(f64::NAN, f64::max);
                let ratio = median_ratio(ok.iter().map(|r| (r.stats.time_s.total, r.oracle_s)));
                let _ = writeln!(
                    md,
                    "| {p} | {h} | {:.0} | {}/{} | {}/{} | {:.2} | {:.2} | {:.0} | {:.0} | {:.0} | {:.0} | {ratio} |",
                    median(&mut holds),
                    ok.len(),
                    g.len(),
                    g.iter().filter(|r| r.verified).count(),
                    ok.len(),
                    median(&mut t),
                    max(&t),
                    median(&mut mem),
                    max(&mem),
                    median(&mut exp),
                    median(&mut len)
                );
            }
        }
        md
    }

    /// `scaling.svg`: median time (log scale) and median peak memory against wall height, one line per
    /// contender, min-max whiskers; a failed run counts at its time.
    pub fn svg(&self) -> String {
        let points: Vec<ScalingPoint> = (self.runs.iter())
            .map(|r| ScalingPoint {
                contender: r.planner.clone(),
                height: r.height,
                time_s: r.stats.time_s.total,
                peak_mb: r.peak_mb,
                found: r.found,
            })
            .collect();
        scaling_chart(&self.heights, &self.planners, &points)
    }

    /// Writes `scaling.json`, `scaling.md` and `scaling.svg` into `dir`.
    pub fn write_to(&self, dir: impl AsRef<Path>) -> Result<(), BenchError> {
        let dir = dir.as_ref();
        std::fs::create_dir_all(dir).map_err(|error| BenchError::OutDir { path: dir.to_path_buf(), error })?;
        for (name, text) in
            [("scaling.json", self.to_json()), ("scaling.md", self.tables()), ("scaling.svg", self.svg())]
        {
            clamber::model::io::write_atomic(dir.join(name), text.as_bytes())?;
        }
        Ok(())
    }
}
