//! The sparse suite: the default planner on ladder-free walls (random holds only, no guaranteed route) of a
//! range of hold densities and heights, each run's success, time, and for a failure the height of its best
//! partial climb, how it ended, and how much of its time limit it left unused (issue 28's targets).

use crate::BenchError;
use crate::contender::Contender;
use crate::measure::measure;
use clamber::model::{Problem, Robot};
use clamber::render::chart::median;
use clamber::search::MspSettings;
use clamber::search::generate::{WallParams, wall_problem};
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::Path;

/// The walls of the sparse suite, per (holds per m^2, height in m): 10-30 holds per m^2 at 3 and 6 m, and the
/// 12 m walls at 20.
pub const SPARSE_CELLS: [(f64, f64); 11] = [
    (10.0, 3.0),
    (15.0, 3.0),
    (20.0, 3.0),
    (25.0, 3.0),
    (30.0, 3.0),
    (10.0, 6.0),
    (15.0, 6.0),
    (20.0, 6.0),
    (25.0, 6.0),
    (30.0, 6.0),
    (20.0, 12.0),
];

/// A ladder-free wall: 1.2 m wide, random holds at `density` per m^2 at least 0.12 m apart with normals within
/// 45 degrees of up, LEMUR IIb's start, 60 degrees, friction 0.5, its goal the highest hold; the same wall as
/// `clamber terrain --wall --density D --height H --min-spacing 0.12 --seed S`.
pub fn sparse_wall(robot: &Robot, density: f64, height: f64, seed: u64) -> Option<Problem> {
    let params = WallParams { height, density, min_spacing: 0.12, ..WallParams::default() };
    wall_problem(robot, &params, seed, &format!("sparse-{density}-{height}m-{seed}"))
}

/// The sparse suite: one contender (the default planner, say) on the walls of `cells`, seeds `1..=seeds` each.
#[derive(Debug, Clone)]
pub struct Sparse<'a> {
    /// The (density, height) cells.
    pub cells: Vec<(f64, f64)>,
    /// Walls (and planner seeds) per cell.
    pub seeds: u64,
    /// The contender.
    pub contender: Contender<'a>,
    /// The planner's settings (the suite's targets are set for a time limit of 120 s).
    pub settings: MspSettings,
}

/// One run of the sparse suite.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SparseRun {
    /// Holds per m^2.
    pub density: f64,
    /// Wall height (m).
    pub height: f64,
    /// The wall's seed (and the planner's).
    pub seed: u64,
    /// Holds on the wall.
    pub holds: usize,
    /// Whether a plan was found.
    pub found: bool,
    /// Whether it passed the independent verifier.
    pub verified: bool,
    /// The run's time (s).
    pub time_s: f64,
    /// Motions of the plan.
    pub path_length: u64,
    /// Why no plan, if none.
    pub reason: Option<String>,
    /// Whether the run diagnosed the wall as having no route.
    pub no_route: bool,
    /// A failure's best partial climb: its height (m).
    pub partial_height: Option<f64>,
    /// A failure's unused share of the time limit (0..1), when there is one.
    pub unused: Option<f64>,
}

/// What the sparse suite measured.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SparseReport {
    /// The contender.
    pub planner: String,
    /// The settings.
    pub settings: MspSettings,
    /// Every run.
    pub runs: Vec<SparseRun>,
}

impl Sparse<'_> {
    /// Runs the suite one run at a time, calling `on_run` after each.
    pub fn run(&self, robot: &Robot, on_run: &dyn Fn(&SparseRun)) -> Result<SparseReport, BenchError> {
        if self.cells.is_empty() || self.seeds == 0 {
            return Err(BenchError::Empty);
        }
        self.settings.validate().map_err(clamber::search::PlanError::from)?;
        let mut runs = Vec::new();
        for &(density, height) in &self.cells {
            for seed in 1..=self.seeds {
                let Some(problem) = sparse_wall(robot, density, height, seed) else { continue };
                let m = measure(&problem, self.contender.planner, &self.settings, seed, false);
                let time_s = m.stats.time_s.total;
                let limit = self.settings.wall_clock_s;
                let run = SparseRun {
                    density,
                    height,
                    seed,
                    holds: problem.terrain.holds().len(),
                    found: m.found,
                    verified: m.verified,
                    time_s,
                    path_length: m.stats.path_length,
                    reason: m.reason,
                    no_route: m.no_route,
                    partial_height: m.partial_height,
                    unused: limit.filter(|_| !m.found).map(|l| ((l - time_s) / l).clamp(0.0, 1.0)),
                };
                on_run(&run);
                runs.push(run);
            }
        }
        Ok(SparseReport { planner: self.contender.label.clone(), settings: self.settings, runs })
    }
}

impl SparseReport {
    /// `sparse.json`.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("a report serialises")
    }

    /// `sparse.md`: per cell, successes, verified plans, median and max time of the successes, the failures'
    /// best heights, and the failures that ended with more than 10% of their time limit unused without a
    /// no-route diagnosis; then every failure.
    pub fn tables(&self) -> String {
        let limit = self.settings.wall_clock_s.map_or("none".to_string(), |l| format!("{l} s"));
        let mut md = format!(
            "# clamber bench --scaling --sparse\n\nLadder-free walls (1.2 m wide, random holds at least 0.12 m apart, no route), \
             {}, time limit {limit}; one run at a time.\n\n| holds per m^2 | height (m) | holds (median) | success | verified | \
             median time (s) | max time (s) | median path length | no route | early failures |\n|---|---|---|---|---|---|---|---|---|---|\n",
            self.planner
        );
        let mut cells: Vec<(f64, f64)> = Vec::new();
        for r in &self.runs {
            if !cells.contains(&(r.density, r.height)) {
                cells.push((r.density, r.height));
            }
        }
        for (d, h) in cells {
            let g: Vec<&SparseRun> = self.runs.iter().filter(|r| r.density == d && r.height == h).collect();
            let ok: Vec<&&SparseRun> = g.iter().filter(|r| r.found).collect();
            let mut t: Vec<f64> = ok.iter().map(|r| r.time_s).collect();
            let mut len: Vec<f64> = ok.iter().map(|r| r.path_length as f64).collect();
            let mut holds: Vec<f64> = g.iter().map(|r| r.holds as f64).collect();
            let max = t.iter().copied().fold(f64::NAN, f64::max);
            let early = g.iter().filter(|r| !r.no_route && r.unused.is_some_and(|u| u > 0.1)).count();
            let _ = writeln!(
                md,
                "| {d} | {h} | {:.0} | {}/{} | {}/{} | {:.2} | {max:.2} | {:.0} | {} | {early} |",
                median(&mut holds),
                ok.len(),
                g.len(),
                g.iter().filter(|r| r.verified).count(),
                ok.len(),
                median(&mut t),
                median(&mut len),
                g.iter().filter(|r| r.no_route).count(),
            );
        }
        let failures: Vec<&SparseRun> = self.runs.iter().filter(|r| !r.found).collect();
        if !failures.is_empty() {
            md.push_str("\n| failure: holds per m^2 | height (m) | seed | time (s) | best height (m) | unused | reason |\n|---|---|---|---|---|---|---|\n");
            for r in failures {
                let _ = writeln!(
                    md,
                    "| {} | {} | {} | {:.1} | {} | {} | {} |",
                    r.density,
                    r.height,
                    r.seed,
                    r.time_s,
                    r.partial_height.map_or("-".into(), |h| format!("{h:.2}")),
                    r.unused.map_or("-".into(), |u| format!("{:.0}%", 100.0 * u)),
                    r.reason.as_deref().unwrap_or("-")
                );
            }
        }
        md
    }

    /// Writes `sparse.json` and `sparse.md` into `dir`.
    pub fn write_to(&self, dir: impl AsRef<Path>) -> Result<(), BenchError> {
        let dir = dir.as_ref();
        std::fs::create_dir_all(dir).map_err(|error| BenchError::OutDir { path: dir.to_path_buf(), error })?;
        for (name, text) in [("sparse.json", self.to_json()), ("sparse.md", self.tables())] {
            clamber::model::io::write_atomic(dir.join(name), text.as_bytes())?;
        }
        Ok(())
    }
}
