//! The replanning suite: on walls with a route, a plan is made, then at several motions of it one hold of the
//! next five motions is taken away and the plan replanned from there ([`clamber::replan`]); each replanning's
//! time, how it was made and whether the new plan passes the independent verifier.

use crate::BenchError;
use clamber::render::chart::median;
use clamber::replan::{ReplanOptions, replan_file};
use clamber::search::WallChange;
use clamber::{PlanJob, PlanOptions};
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

/// Motions ahead among whose holds the one taken away is chosen.
pub const AHEAD: usize = 5;

/// The replanning suite: walls of the scaling suite's recipe ([`crate::scaling_wall`]) of each height, seeds
/// `1..=seeds`, each planned with `clamber plan`'s defaults, then replanned at `points` motions spread over
/// the plan (at `k / (points + 1)` of it), each time without the first hold the next [`AHEAD`] motions grasp
/// that the robot does not hold (never the goal hold).
#[derive(Debug, Clone)]
pub struct Replanning {
    /// Wall heights above the start (m).
    pub heights: Vec<f64>,
    /// Walls per height.
    pub seeds: u64,
    /// Replannings per plan.
    pub points: usize,
}

/// One replanning.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReplanRun {
    /// The wall's height (m).
    pub height: f64,
    /// The wall's seed (and the plan's).
    pub seed: u64,
    /// Motions of the first plan.
    pub plan_motions: usize,
    /// The motion replanned from.
    pub at: usize,
    /// The hold taken away.
    pub removed: u32,
    /// How the new plan was made (`unchanged`, `substituted`, `rejoined`, `bridged`, `replanned`, `not_found`).
    pub how: String,
    /// Whether a new plan was found.
    pub found: bool,
    /// Whether it passed the independent verifier.
    pub verified: bool,
    /// Its motions, and how many of them are the first plan's.
    pub motions: usize,
    /// Of which the first plan's.
    pub reused: usize,
    /// The replanning's time (s), verification excluded.
    pub time_s: f64,
    /// Its effort (`stats.effort`, in seconds of the deterministic effort model): the same at any thread
    /// count and machine load, so builds compare run for run without the noise of timing.
    #[serde(default)]
    pub effort_s: f64,
}

/// What the replanning suite measured.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReplanReport {
    /// The heights, in order.
    pub heights: Vec<f64>,
    /// Every replanning.
    pub runs: Vec<ReplanRun>,
}

impl Replanning {
    /// Runs the suite; `progress` hears of every replanning.
    pub fn run(
        &self,
        robot: &clamber::model::Robot,
        progress: &dyn Fn(&ReplanRun),
    ) -> Result<ReplanReport, BenchError> {
        if self.heights.is_empty() || self.seeds == 0 || self.points == 0 {
            return Err(BenchError::Empty);
        }
        let mut runs = Vec::new();
        for &height in &self.heights {
            for seed in 1..=self.seeds {
                let Some(wall) = crate::scaling_wall(robot, height, seed) else { continue };
                let options = PlanOptions { seed, ..PlanOptions::default() };
                let job = PlanJob::new(&wall, &options).map_err(|e| BenchError::Plan(e.to_string()))?;
                let planned = job
                    .run(&wall, &clamber::prm::Termination::never(), None)
                    .map_err(|e| BenchError::Plan(e.to_string()))?;
                let motions = &planned.file.motions;
                if !planned.found() {
                    continue;
                }
                for k in 1..=self.points {
                    let at = k * motions.len() / (self.points + 1);
                    let here = motions[at.saturating_sub(1)].stance;
                    let held = |h| here.uses(h) || motions.get(at).is_some_and(|m| m.stance.uses(h));
                    let ahead = motions[at..(at + AHEAD).min(motions.len())].iter().flat_map(|m| m.stance.0);
                    let Some(hold) = ahead.flatten().find(|&h| !held(h) && h != wall.goal_hold) else { continue };
                    let change = WallChange { removed: vec![hold], moved: vec![] };
                    let t0 = Instant::now();
                    let replanned = replan_file(&planned.file, &ReplanOptions { at, change, ..Default::default() });
                    let time_s = t0.elapsed().as_secs_f64();
                    let run = match replanned {
                        Ok(r) => ReplanRun {
                            height,
                            seed,
                            plan_motions: motions.len(),
                            at,
                            removed: hold.0,
                            how: r.how.name().into(),
                            found: r.planned.found(),
                            verified: r.planned.found() && clamber::verify::verify_plan(&r.planned.file).is_ok(),
                            motions: r.planned.file.motions.len(),
                            reused: r.reused,
                            time_s,
                            effort_s: r.planned.result.stats.effort as f64 * 1e-9,
                        },
                        Err(e) => return Err(BenchError::Plan(e.to_string())),
                    };
                    progress(&run);
                    runs.push(run);
                }
            }
        }
        Ok(ReplanReport { heights: self.heights.clone(), runs })
    }
}

impl ReplanReport {
    /// The report as JSON.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("a report serialises")
    }

    /// One row per height: replannings, found and verified, the median and largest time, how they were made.
    pub fn tables(&self) -> String {
        let mut out = String::from(
            "| wall (m) | replannings | found | verified | median time (s) | 90th percentile (s) | largest (s) | unchanged / substituted / rejoined / bridged / replanned / not found |\n|---|---|---|---|---|---|---|---|\n",
        );
        for &h in &self.heights {
            let runs: Vec<&ReplanRun> = self.runs.iter().filter(|r| r.height == h).collect();
            if runs.is_empty() {
                continue;
            }
            let mut times: Vec<f64> = runs.iter().map(|r| r.time_s).collect();
            let med = median(&mut times.clone());
            times.sort_by(f64::total_cmp);
            let p90 = times[((times.len() as f64 * 0.9).ceil() as usize).clamp(1, times.len()) - 1];
            let count = |w: &str| runs.iter().filter(|r| r.how == w).count();
            let _ = writeln!(
                out,
                "| {h} | {} | {} | {} | {med:.3} | {p90:.3} | {:.3} | {} / {} / {} / {} / {} / {} |",
                runs.len(),
                runs.iter().filter(|r| r.found).count(),
                runs.iter().filter(|r| r.verified).count(),
                times.last().copied().unwrap_or(0.0),
                count("unchanged"),
                count("substituted"),
                count("rejoined"),
                count("bridged"),
                count("replanned"),
                count("not_found"),
            );
        }
        out
    }

    /// Writes `replan.json` and `replan.md` into `dir`.
    pub fn write_to(&self, dir: impl AsRef<Path>) -> Result<(), BenchError> {
        let dir = dir.as_ref();
        std::fs::create_dir_all(dir).map_err(|error| BenchError::OutDir { path: dir.to_path_buf(), error })?;
        clamber::model::io::write_atomic(dir.join("replan.json"), self.to_json().as_bytes())?;
        clamber::model::io::write_atomic(dir.join("replan.md"), self.tables().as_bytes())?;
        Ok(())
    }
}
