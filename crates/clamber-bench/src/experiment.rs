//! The paper's experiments: every contender on every problem for several seeds, each plan verified, and the
//! report the paper's evaluation gives: per-run logs (JSON, CSV), summary tables with its Tables I and II,
//! and a chart in the manner of its Fig. 2 (SVG, [`clamber::render::chart`]).

use crate::BenchError;
use crate::contender::Contender;
use crate::measure::measure;
use crate::measure::median_ratio;
use clamber::model::Problem;
use clamber::render::chart::{ChartRun, median, phase_chart};
use clamber::search::{MspSettings, MspStats, Planner};
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::Path;

/// An experiment: every contender on every problem for seeds `1..=seeds`.
#[derive(Debug, Clone)]
pub struct Experiment<'a> {
    /// The problems, in report order.
    pub problems: Vec<Problem>,
    /// The contenders, in report order.
    pub contenders: Vec<Contender<'a>>,
    /// Seeds per contender and problem.
    pub seeds: u64,
    /// Runs at a time.
    pub jobs: usize,
    /// The planners' settings.
    pub settings: MspSettings,
}

/// One run of an experiment.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Run {
    /// The contender's label.
    pub planner: String,
    /// The problem's name.
    pub problem: String,
    /// The seed.
    pub seed: u64,
    /// Whether a plan was found.
    pub found: bool,
    /// Whether the plan passed the independent verifier ([`clamber::verify::verify`]).
    pub verified: bool,
    /// The run's counters and times.
    pub stats: MspStats,
    /// The run's lower-bound reference ([`oracle`](crate::oracle())): the time to sample just its plan's transitions and plan
    /// just its motions (s); `None` without a plan.
    #[serde(default)]
    pub oracle_s: Option<f64>,
    /// The oracle's parts ([`Oracle`](crate::Oracle)): its sampling and its planning time, and how many
    /// transitions and motions it re-ran; `None` without a plan (or in reports written before it was kept).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub oracle: Option<crate::Oracle>,
}

impl<'a> Experiment<'a> {
    /// Basic-MSP alone on `problems` for seeds `1..=seeds`, one run at a time, default settings (set the
    /// contenders with struct update syntax).
    pub fn new(problems: Vec<Problem>, seeds: u64) -> Experiment<'a> {
        Experiment {
            problems,
            contenders: vec![Contender { label: "basic-msp".into(), planner: Planner::Basic }],
            seeds,
            jobs: 1,
            settings: MspSettings::default(),
        }
    }

    /// The number of runs.
    pub fn len(&self) -> usize {
        self.contenders.len() * self.problems.len() * self.seeds as usize
    }

    /// Whether there are no runs.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Runs the experiment, calling `on_run` after each run (from the worker threads, in completion order).
    /// The report's runs are in contender, problem, seed order whatever `jobs` is.
    pub fn run(&self, on_run: &(dyn Fn(&Run) + Sync)) -> Result<Report, BenchError> {
        if self.is_empty() || self.jobs == 0 {
            return Err(BenchError::Empty);
        }
        self.settings.validate().map_err(clamber::search::PlanError::from)?;
        let jobs: Vec<(usize, usize, u64)> = (0..self.contenders.len())
            .flat_map(|p| (0..self.problems.len()).flat_map(move |q| (1..=self.seeds).map(move |s| (p, q, s))))
            .collect();
        let one = |&(p, q, seed): &(usize, usize, u64)| -> Run {
            let contender = &self.contenders[p];
            let problem = &self.problems[q];
            let m = measure(problem, contender.planner, &self.settings, seed, true);
            let run = Run {
                planner: contender.label.clone(),
                problem: problem.name.clone(),
                seed,
                found: m.found,
                verified: m.verified,
                stats: m.stats,
                oracle_s: m.oracle.map(|o| o.total_s()),
                oracle: m.oracle,
            };
            on_run(&run);
            run
        };
        let runs: Vec<Run> = if self.jobs == 1 {
            jobs.iter().map(one).collect()
        } else {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(self.jobs)
                .build()
                .map_err(|e| BenchError::Threads { jobs: self.jobs, message: e.to_string() })?;
            pool.install(|| {
                use rayon::prelude::*;
                jobs.par_iter().map(one).collect()
            })
        };
        Ok(Report {
            jobs: self.jobs,
            seeds: self.seeds,
            settings: self.settings,
            problems: self.problems.iter().map(|p| p.name.clone()).collect(),
            planners: self.contenders.iter().map(|c| c.label.clone()).collect(),
            runs,
        })
    }
}

/// What an experiment measured, and its renderings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Report {
    /// Runs at a time.
    pub jobs: usize,
    /// Seeds per contender and problem.
    pub seeds: u64,
    /// The planners' settings.
    pub settings: MspSettings,
    /// Problem names, in report order.
    pub problems: Vec<String>,
    /// Contender labels, in report order.
    pub planners: Vec<String>,
    /// Every run.
    pub runs: Vec<Run>,
}

impl Report {
    /// The runs of one contender on one problem.
    pub fn group(&self, planner: &str, problem: &str) -> Vec<&Run> {
        self.runs.iter().filter(|r| r.planner == planner && r.problem == problem).collect()
    }

    /// `runs.json`: the settings and every run.
    pub fn to_json(&self) -> String {
        let value = serde_json::json!({ "jobs": self.jobs, "settings": self.settings, "runs": self.runs });
        serde_json::to_string_pretty(&value).expect("a report serialises")
    }

    /// `runs.csv`: one line per run.
    pub fn to_csv(&self) -> String {
        let mut csv = String::from(
            "planner,problem,seed,found,verified,time_total,time_sampling,time_classifier,time_planning,time_other,transitions_sampled,transitions_sampled_feasible,transitions_classified,transitions_predicted_feasible,sampling_failures,prm_queries,prm_failures,path_length,expansions,components,oracle_s\n",
        );
        for r in &self.runs {
            let s = &r.stats;
            let _ = writeln!(
                csv,
                "{},{},{},{},{},{:.4},{:.4},{:.4},{:.4},{:.4},{},{},{},{},{},{},{},{},{},{},{}",
                r.planner,
                r.problem,
                r.seed,
                r.found,
                r.verified,
                s.time_s.total,
                s.time_s.sampling,
                s.time_s.classifier,
                s.time_s.planning,
                s.time_s.other,
                s.transitions_sampled,
                s.transitions_sampled_feasible,
                s.transitions_classified,
                s.transitions_predicted_feasible,
                s.sampling_failures,
                s.prm_queries,
                s.prm_failures,
                s.path_length,
                s.expansions,
                s.components,
                r.oracle_s.map_or(String::new(), |o| format!("{o:.4}"))
            );
        }
        csv
    }

    /// `tables.md`: a summary per contender and problem, and the paper's Tables I (Basic-MSP) and II (the first
    /// Fuzzy-MSP contender) on the first problem.
    pub fn tables(&self) -> String {
        let mut md = format!(
            "# clamber bench\n\n{} seeds per planner and problem, {} run(s) at a time, default settings.\n\n",
            self.seeds, self.jobs
        );
        md.push_str("| problem | planner | success | verified | median time (s) | min | max | mean sampling / classifier / planning / other (s) | median transitions sampled | median path length | mean failed one-step queries | median time / oracle |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n");
        for pr in &self.problems {
            for n in &self.planners {
                let g = self.group(n, pr);
                let ok: Vec<&&Run> = g.iter().filter(|r| r.found).collect();
                let mut t: Vec<f64> = g.iter().map(|r| r.stats.time_s.total).collect();
                let mean = |f: fn(&MspStats) -> f64| g.iter().map(|r| f(&r.stats)).sum::<f64>() / g.len().max(1) as f64;
                let mut sampled: Vec<f64> = g.iter().map(|r| r.stats.transitions_sampled as f64).collect();
                let mut len: Vec<f64> = ok.iter().map(|r| r.stats.path_length as f64).collect();
                let (mn, mx) = (t.iter().copied().fold(f64::INFINITY, f64::min), t.iter().copied().fold(0.0, f64::max));
                let ratio = median_ratio(ok.iter().map(|r| (r.stats.time_s.total, r.oracle_s)));
                let _ = writeln!(
                    md,
                    "| {pr} | {n} | {}/{} | {}/{} | {:.3} | {mn:.3} | {mx:.3} | {:.3} / {:.3} / {:.3} / {:.3} | {:.0} | {:.1} | {:.1} | {ratio} |",
                    ok.len(),
                    g.len(),
                    g.iter().filter(|r| r.verified).count(),
                    ok.len(),
                    median(&mut t),
                    mean(|s| s.time_s.sampling),
                    mean(|s| s.time_s.classifier),
                    mean(|s| s.time_s.planning),
                    mean(|s| s.time_s.other),
                    median(&mut sampled),
                    median(&mut len),
                    mean(|s| s.prm_failures as f64)
                );
            }
        }
        let Some(first) = self.problems.first() else { return md };
        let avg = |n: &str, f: fn(&MspStats) -> f64| {
            let g = self.group(n, first);
            g.iter().map(|r| f(&r.stats)).sum::<f64>() / g.len().max(1) as f64
        };
        if self.planners.iter().any(|n| n == "basic-msp") {
            let _ = write!(
                md,
                "\n## Table I: Basic-MSP on {first} (means over seeds)\n\n| | clamber | paper |\n|---|---|---|\n| transitions feasible / total sampled | {:.0} / {:.0} | 423 / 2865 |\n| PRM failures | {:.1} | 4.3 |\n| path length | {:.1} | 15.2 |\n",
                avg("basic-msp", |s| s.transitions_sampled_feasible as f64),
                avg("basic-msp", |s| s.transitions_sampled as f64),
                avg("basic-msp", |s| s.prm_failures as f64),
                avg("basic-msp", |s| s.path_length as f64)
            );
        }
        if let Some(n) = self.planners.iter().find(|n| n.starts_with("fuzzy-msp/") && !n.ends_with("calibrated")) {
            let _ = write!(
                md,
                "\n## Table II: {n} on {first} (means over seeds)\n\n| | clamber | paper (SVM) |\n|---|---|---|\n| transitions predicted feasible / total classified | {:.0} / {:.0} | 1353 / 5892 |\n| sampling failures / total | {:.1} / {:.1} | 219 / 316 |\n| PRM failures | {:.1} | 3.7 |\n| path length | {:.1} | 26.0 |\n",
                avg(n, |s| s.transitions_predicted_feasible as f64),
                avg(n, |s| s.transitions_classified as f64),
                avg(n, |s| s.sampling_failures as f64),
                avg(n, |s| s.transitions_sampled as f64),
                avg(n, |s| s.prm_failures as f64),
                avg(n, |s| s.path_length as f64)
            );
        }
        md
    }

    /// `fig2.svg`: per problem and contender, the mean total time on a log axis with min-max whiskers, and the
    /// shares of the phases beneath it.
    pub fn fig2_svg(&self) -> String {
        let runs: Vec<ChartRun> = (self.runs.iter())
            .map(|r| ChartRun { group: r.problem.clone(), contender: r.planner.clone(), time_s: r.stats.time_s })
            .collect();
        phase_chart(&self.problems, &self.planners, &runs)
    }

    /// Writes `runs.json`, `runs.csv`, `tables.md` and `fig2.svg` into `dir` (made if missing), each atomically.
    pub fn write_to(&self, dir: impl AsRef<Path>) -> Result<(), BenchError> {
        let dir = dir.as_ref();
        std::fs::create_dir_all(dir).map_err(|error| BenchError::OutDir { path: dir.to_path_buf(), error })?;
        for (name, text) in [
            ("runs.json", self.to_json()),
            ("runs.csv", self.to_csv()),
            ("tables.md", self.tables()),
            ("fig2.svg", self.fig2_svg()),
        ] {
            clamber::model::io::write_atomic(dir.join(name), text.as_bytes())?;
        }
        Ok(())
    }
}
