//! The experiment harness behind `clamber bench`: every contender (a planner, with its classifier) on every
//! problem for several seeds, each plan re-checked by [`crate::verify`], and the report the paper's
//! evaluation gives: per-run logs (JSON, CSV), summary tables with the paper's Tables I and II, and a chart in
//! the manner of its Fig. 2 (SVG).
//!
//! ```no_run
//! use clamber::bench::{Experiment, contenders, paper_problems};
//! use clamber::search::TransitionClassifier;
//!
//! let problems = paper_problems().unwrap();
//! let nn = TransitionClassifier::from_file(&clamber::shipped::load("nn").unwrap(), &problems[0].robot, &problems[0].terrain).unwrap();
//! let classifiers = [nn];
//! let experiment = Experiment {
//!     contenders: contenders(&["basic", "fuzzy"], &classifiers).unwrap(),
//!     ..Experiment::new(problems, 2)
//! };
//! let report = experiment.run(&|run| eprintln!("{} {} seed {}: {}", run.planner, run.problem, run.seed, run.found)).unwrap();
//! println!("{}", report.tables());
//! report.write_to("bench-out".as_ref()).unwrap();
//! ```
//!
//! Timings are kept honest on a 2-core machine by running one planner run at a time by default (`jobs: 1`):
//! each run then has a core to itself while the other absorbs the operating system. Two jobs halve the wall
//! time at the cost of runs competing for memory bandwidth; the log records the setting. Every count of a run
//! depends only on problem, planner, settings and seed, whatever `jobs` is.

use crate::model::{ModelError, Problem};
use crate::search::{
    MspSettings, MspStats, PlanFile, PlanStatus, Planner, PlannerInfo, Posterior, TransitionClassifier, plan,
};
use crate::statics::EquilibriumSolver;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use svg::Document;
use svg::node::element::{Line, Rectangle, Text};

/// Why an experiment could not be set up or its report not written.
#[derive(Debug, thiserror::Error)]
pub enum BenchError {
    /// A contender spec names no planner clamber knows.
    #[error("unknown planner `{0}` (basic, pruned, fuzzy, fuzzy-calibrated or route, optionally `:classifier`)")]
    UnknownPlanner(String),
    /// A contender spec needs a classifier, and none of those given matches.
    #[error("`{0}`: no such classifier among those given")]
    NoClassifier(String),
    /// No problems, no contenders, no seeds or no jobs.
    #[error("an experiment needs at least one problem, contender, seed and job")]
    Empty,
    /// The planners' settings are invalid.
    #[error(transparent)]
    Settings(#[from] crate::search::PlanError),
    /// The worker threads could not be started.
    #[error("cannot start {jobs} worker threads: {message}")]
    Threads {
        /// The number asked for.
        jobs: usize,
        /// What the thread pool said.
        message: String,
    },
    /// A problem or a report file could not be read or written.
    #[error(transparent)]
    File(#[from] ModelError),
    /// The output directory could not be made.
    #[error("{}: cannot make the output directory: {source}", path.display())]
    OutDir {
        /// The directory.
        path: PathBuf,
        /// The operating-system error.
        source: std::io::Error,
    },
}

/// One contender: a planner (with its classifier) and the label the report gives it (`basic-msp`,
/// `fuzzy-msp/nn`, `fuzzy-msp/nn-calibrated`, ...).
#[derive(Debug, Clone)]
pub struct Contender<'a> {
    /// The label in the report.
    pub label: String,
    /// The planner.
    pub planner: Planner<'a>,
}

/// The contenders a list of specs names: `basic`; `pruned`, `fuzzy`, `fuzzy-calibrated` (Fuzzy-MSP with the
/// calibrated posterior) and `route` (Route-MSP) once per classifier of `classifiers`, or `name:classifier` with that one only.
pub fn contenders<'a, S: AsRef<str>>(
    specs: &[S],
    classifiers: &'a [TransitionClassifier],
) -> Result<Vec<Contender<'a>>, BenchError> {
    let mut out = Vec::new();
    for spec in specs {
        let spec = spec.as_ref();
        let (kind, only) = match spec.split_once(':') {
            Some((k, c)) => (k, Some(c)),
            None => (spec, None),
        };
        let chosen: Vec<&TransitionClassifier> =
            classifiers.iter().filter(|c| only.is_none_or(|o| o == c.name)).collect();
        let make: fn(&'a TransitionClassifier) -> (String, Planner<'a>) = match kind {
            "basic" => {
                out.push(Contender { label: "basic-msp".into(), planner: Planner::Basic });
                continue;
            }
            "pruned" => |c| (format!("pruned-msp/{}", c.name), Planner::Pruned(c)),
            "fuzzy" => |c| (format!("fuzzy-msp/{}", c.name), Planner::Fuzzy(c, Posterior::Binary)),
            "fuzzy-calibrated" => {
                |c| (format!("fuzzy-msp/{}-calibrated", c.name), Planner::Fuzzy(c, Posterior::Calibrated))
            }
            "route" => |c| (format!("route-msp/{}", c.name), Planner::Route(c, Posterior::Binary)),
            _ => return Err(BenchError::UnknownPlanner(spec.to_owned())),
        };
        if chosen.is_empty() {
            return Err(BenchError::NoClassifier(spec.to_owned()));
        }
        out.extend(chosen.into_iter().map(|c| {
            let (label, planner) = make(c);
            Contender { label, planner }
        }));
    }
    Ok(out)
}

/// The paper problems' files, `fixtures/problems/paper-1..4.ron`: under the working directory if they are
/// there, else in the source tree this crate was built from, so the defaults work from any directory of a
/// checkout.
pub fn paper_problem_paths() -> Vec<PathBuf> {
    (1..=4).map(|k| fixture(&format!("problems/paper-{k}.ron"))).collect()
}

/// The paper problems, loaded and checked ([`crate::load_problem`]).
pub fn paper_problems() -> Result<Vec<Problem>, ModelError> {
    paper_problem_paths().iter().map(crate::load_problem).collect()
}

/// `fixtures/NAME` under the working directory, else in the source tree this crate was built from.
pub fn fixture(name: &str) -> PathBuf {
    let here = PathBuf::from("fixtures").join(name);
    if here.is_file() {
        return here;
    }
    let built = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures")).join(name);
    if built.is_file() { built } else { here }
}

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
    /// Whether the plan passed the independent verifier ([`crate::verify::verify`]).
    pub verified: bool,
    /// The run's counters and times.
    pub stats: MspStats,
    /// The run's lower-bound reference ([`oracle`]): the time to sample just its plan's transitions and plan
    /// just its motions (s); `None` without a plan.
    #[serde(default)]
    pub oracle_s: Option<f64>,
}

/// The time a planner that knew its plan in advance would still need, measured by re-running just that
/// plan's work: sampling a witness of each of its transitions (with the planner's path budget, preferring
/// the branches of the previous configuration as the planners do) and planning each of its motions, between
/// the plan's own configurations, on a fresh roadmap. A planner's time divided by it says how much of the
/// time went into the search rather than into the plan itself.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Oracle {
    /// Sampling the plan's transitions (s).
    pub sampling_s: f64,
    /// Planning the plan's motions (s).
    pub planning_s: f64,
    /// Transitions sampled.
    pub transitions: u64,
    /// Of them, those that found no witness within the budget (a witness exists: the plan has one).
    pub sampling_failures: u64,
    /// Motions planned.
    pub motions: u64,
    /// Of them, those that found no motion within the budget.
    pub planning_failures: u64,
}

impl Oracle {
    /// The oracle's total time (s).
    pub fn total_s(&self) -> f64 {
        self.sampling_s + self.planning_s
    }
}

/// Measures the [`Oracle`] of the plan `motions` (ending in 4-hold `goal_stance`) for `problem`, with the
/// sampler and PRM budgets of `settings` and a generator seeded by `seed`.
pub fn oracle(
    problem: &Problem,
    motions: &[crate::search::Motion],
    goal_stance: crate::model::Stance,
    settings: &MspSettings,
    seed: u64,
) -> Result<Oracle, crate::statics::StaticsError> {
    use crate::prm::{Budget, PrmSettings, PrmStatus, StanceSampler, prm};
    use rand::SeedableRng;
    let statics = crate::statics::Statics::new(problem.robot.clone(), problem.terrain.clone());
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut o = Oracle {
        sampling_s: 0.0,
        planning_s: 0.0,
        transitions: 0,
        sampling_failures: 0,
        motions: 0,
        planning_failures: 0,
    };
    // Each motion ends on a witness of the transition between its stance and the next one's.
    let stances: Vec<_> = motions.iter().map(|m| m.stance).chain(std::iter::once(goal_stance)).collect();
    let mut previous = problem.start_config;
    for (w, m) in stances.windows(2).zip(motions) {
        let (four, three) = if w[0].num_holds() == 4 { (w[0], w[1]) } else { (w[1], w[0]) };
        let Some(free) = three.free_limb() else { continue };
        let t0 = std::time::Instant::now();
        let sampler = StanceSampler::transition(&statics, four, free)?;
        let mut sampler = match previous {
            Some(q) => sampler.prefer_branches_of(&q),
            None => sampler,
        };
        let found = sampler.sample(&mut rng, &Budget::count(settings.path_budget)).config().is_some();
        o.sampling_s += t0.elapsed().as_secs_f64();
        o.transitions += 1;
        o.sampling_failures += u64::from(!found);
        previous = m.waypoints.last().copied();
    }
    let prm_settings = PrmSettings {
        budget: Budget::count(settings.prm_milestones),
        samples_per_milestone: settings.prm_samples_per_milestone,
        ..PrmSettings::default()
    };
    for m in motions {
        let (Some(a), Some(b)) = (m.waypoints.first(), m.waypoints.last()) else { continue };
        let t0 = std::time::Instant::now();
        let found = match prm::plan(&statics, m.stance, a, b, &prm_settings, &mut rng, None) {
            Ok(r) => r.status == PrmStatus::Found,
            Err(_) => false,
        };
        o.planning_s += t0.elapsed().as_secs_f64();
        o.motions += 1;
        o.planning_failures += u64::from(!found);
    }
    Ok(o)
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
        self.settings.validate().map_err(clamber_search::PlanError::from)?;
        let jobs: Vec<(usize, usize, u64)> = (0..self.contenders.len())
            .flat_map(|p| (0..self.problems.len()).flat_map(move |q| (1..=self.seeds).map(move |s| (p, q, s))))
            .collect();
        let one = |&(p, q, seed): &(usize, usize, u64)| -> Run {
            let contender = &self.contenders[p];
            let problem = &self.problems[q];
            let settings = &self.settings;
            let (found, verified, stats, oracle_s) = match plan(problem, contender.planner, settings, seed) {
                Ok(r) => {
                    let found = r.status == PlanStatus::Found;
                    let verified = found && {
                        let info = PlannerInfo::new(&contender.planner, seed, settings);
                        crate::verify::verify(&PlanFile::new(problem.spec(), info, &r), EquilibriumSolver::Fast).is_ok()
                    };
                    let oracle_s = r
                        .goal_stance
                        .filter(|_| found)
                        .and_then(|g| oracle(problem, &r.motions, g, settings, seed).ok())
                        .map(|o| o.total_s());
                    (found, verified, r.stats, oracle_s)
                }
                // A problem the planner cannot start on (a start stance of three holds, say): a failed run.
                Err(_) => (false, false, MspStats::default(), None),
            };
            let run = Run {
                planner: contender.label.clone(),
                problem: problem.name.clone(),
                seed,
                found,
                verified,
                stats,
                oracle_s,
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

fn median(v: &mut [f64]) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 { v[n / 2] } else { (v[n / 2 - 1] + v[n / 2]) / 2.0 }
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
                let mut ratio: Vec<f64> = ok
                    .iter()
                    .filter_map(|r| r.oracle_s.filter(|&o| o > 0.0).map(|o| r.stats.time_s.total / o))
                    .collect();
                let ratio = if ratio.is_empty() { "-".to_string() } else { format!("{:.2}", median(&mut ratio)) };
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
        chart(&self.problems, &self.planners, &self.runs)
    }

    /// Writes `runs.json`, `runs.csv`, `tables.md` and `fig2.svg` into `dir` (made if missing), each atomically.
    pub fn write_to(&self, dir: &Path) -> Result<(), BenchError> {
        std::fs::create_dir_all(dir).map_err(|source| BenchError::OutDir { path: dir.to_path_buf(), source })?;
        for (name, text) in [
            ("runs.json", self.to_json()),
            ("runs.csv", self.to_csv()),
            ("tables.md", self.tables()),
            ("fig2.svg", self.fig2_svg()),
        ] {
            crate::model::io::write_atomic(&dir.join(name), text.as_bytes())?;
        }
        Ok(())
    }
}

/// Fig. 2: per problem and planner, the mean total time on a log axis with min-max whiskers (top), and
/// beneath it, on a linear 0-100% axis, how the mean time splits into phases. A log axis cannot show a sum
/// of parts truthfully, so the parts are shares of their own bar.
fn chart(problems: &[String], names: &[String], runs: &[Run]) -> String {
    let colours = ["#4e79a7", "#f28e2b", "#59a14f", "#bab0ac"];
    let (bar_w, gap, left, top, h, share_h) = (22.0, 30.0, 70.0, 40.0, 260.0, 110.0);
    let share_top = top + h + 70.0;
    let height = share_top + share_h + 60.0;
    let group_w = names.len() as f64 * bar_w + gap;
    let width = left + problems.len() as f64 * group_w + 180.0;
    let all: Vec<f64> = runs.iter().map(|r| r.stats.time_s.total.max(1e-3)).collect();
    let (lo, hi) =
        (1e-2f64.min(all.iter().copied().fold(f64::INFINITY, f64::min)), all.iter().copied().fold(1.0, f64::max) * 1.5);
    let y = |t: f64| top + h * (1.0 - (t.max(lo).ln() - lo.ln()) / (hi.ln() - lo.ln()));
    let ys = |f: f64| share_top + share_h * (1.0 - f);
    let label = |s: String, x: f64, y: f64, size: f64| {
        Text::new(s).set("x", x).set("y", y).set("font-size", size).set("font-family", "sans-serif")
    };
    let mut doc = Document::new().set("viewBox", (0, 0, width, height)).set("width", width).set("height", height);
    doc = doc.add(Rectangle::new().set("width", width).set("height", height).set("fill", "white"));
    doc = doc.add(label(
        "mean total planning time (s, log scale); whiskers: min and max over seeds".into(),
        10.0,
        20.0,
        13.0,
    ));
    doc = doc.add(label("share of the mean time per phase (linear, 0-100%)".into(), 10.0, share_top - 12.0, 13.0));
    let mut t = lo;
    while t <= hi {
        doc = doc.add(
            Line::new().set("x1", left).set("x2", width - 170.0).set("y1", y(t)).set("y2", y(t)).set("stroke", "#ddd"),
        );
        doc = doc.add(label(format!("{t}"), 5.0, y(t) + 4.0, 10.0));
        t *= 10.0;
    }
    for f in [0.0, 0.5, 1.0] {
        doc = doc.add(
            Line::new()
                .set("x1", left)
                .set("x2", width - 170.0)
                .set("y1", ys(f))
                .set("y2", ys(f))
                .set("stroke", "#ddd"),
        );
        doc = doc.add(label(format!("{:.0}%", 100.0 * f), 5.0, ys(f) + 4.0, 10.0));
    }
    for (pi, pr) in problems.iter().enumerate() {
        let x0 = left + pi as f64 * group_w;
        doc = doc.add(label(pr.clone(), x0, top + h + 18.0, 12.0));
        for (ni, n) in names.iter().enumerate() {
            let g: Vec<&Run> = runs.iter().filter(|r| &r.planner == n && &r.problem == pr).collect();
            if g.is_empty() {
                continue;
            }
            let k = g.len() as f64;
            let phases = [
                g.iter().map(|r| r.stats.time_s.sampling).sum::<f64>() / k,
                g.iter().map(|r| r.stats.time_s.classifier).sum::<f64>() / k,
                g.iter().map(|r| r.stats.time_s.planning).sum::<f64>() / k,
                g.iter().map(|r| r.stats.time_s.other).sum::<f64>() / k,
            ];
            let total: f64 = phases.iter().sum();
            let x = x0 + ni as f64 * bar_w;
            doc = doc.add(
                Rectangle::new()
                    .set("x", x)
                    .set("y", y(total.max(lo)))
                    .set("width", bar_w - 3.0)
                    .set("height", (y(lo) - y(total.max(lo))).max(0.5))
                    .set("fill", "#6b8fb5"),
            );
            // Phase shares on their own linear axis.
            let mut acc = 0.0;
            for (c, v) in phases.iter().enumerate() {
                let f = if total > 0.0 { v / total } else { 0.0 };
                doc = doc.add(
                    Rectangle::new()
                        .set("x", x)
                        .set("y", ys(acc + f))
                        .set("width", bar_w - 3.0)
                        .set("height", (ys(acc) - ys(acc + f)).max(0.0))
                        .set("fill", colours[c]),
                );
                acc += f;
            }
            let (mn, mx) = (
                g.iter().map(|r| r.stats.time_s.total).fold(f64::INFINITY, f64::min),
                g.iter().map(|r| r.stats.time_s.total).fold(0.0, f64::max),
            );
            let cx = x + (bar_w - 3.0) / 2.0;
            doc = doc
                .add(Line::new().set("x1", cx).set("x2", cx).set("y1", y(mn)).set("y2", y(mx)).set("stroke", "black"));
            doc = doc.add(label(format!("{}", ni + 1), cx - 3.0, top + h + 32.0, 9.0));
            doc = doc.add(label(format!("{}", ni + 1), cx - 3.0, share_top + share_h + 14.0, 9.0));
        }
    }
    for (ni, n) in names.iter().enumerate() {
        doc = doc.add(label(format!("{}: {n}", ni + 1), width - 165.0, top + 14.0 * ni as f64, 10.0));
    }
    for (c, name) in ["sampling", "classifier", "planning", "other"].iter().enumerate() {
        let yy = share_top + 14.0 * c as f64;
        doc = doc.add(
            Rectangle::new()
                .set("x", width - 165.0)
                .set("y", yy - 9.0)
                .set("width", 10)
                .set("height", 10)
                .set("fill", colours[c]),
        );
        doc = doc.add(label(name.to_string(), width - 150.0, yy, 10.0));
    }
    doc.to_string()
}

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

/// A wall of the scaling suite: `height` m above the start, seed `seed`.
pub fn scaling_wall(robot: &crate::model::Robot, height: f64, seed: u64) -> Option<Problem> {
    let params =
        crate::search::generate::WallParams { height, min_spacing: 0.15, route_rung: Some(0.2), ..Default::default() };
    crate::search::generate::wall_problem(robot, &params, seed, &format!("wall-{height}m-{seed}"))
}

impl Scaling<'_> {
    /// Runs the suite one run at a time (so that each run's peak memory is its own), calling `on_run` after
    /// each.
    pub fn run(&self, robot: &crate::model::Robot, on_run: &dyn Fn(&ScalingRun)) -> Result<ScalingReport, BenchError> {
        if self.heights.is_empty() || self.seeds == 0 || self.contenders.is_empty() {
            return Err(BenchError::Empty);
        }
        self.settings.validate().map_err(clamber_search::PlanError::from)?;
        let mut runs = Vec::new();
        for &height in &self.heights {
            for seed in 1..=self.seeds {
                let Some(problem) = scaling_wall(robot, height, seed) else { continue };
                for c in &self.contenders {
                    let measured = reset_peak_rss();
                    let r = plan(&problem, c.planner, &self.settings, seed);
                    let peak_mb = if measured { peak_rss_mb() } else { None };
                    let (found, verified, stats) = match r {
                        Ok(r) => {
                            let found = r.status == PlanStatus::Found;
                            let verified = found && {
                                let info = PlannerInfo::new(&c.planner, seed, &self.settings);
                                let file = PlanFile::new(problem.spec(), info, &r);
                                crate::verify::verify(&file, EquilibriumSolver::Fast).is_ok()
                            };
                            (found, verified, r.stats)
                        }
                        Err(_) => (false, false, MspStats::default()),
                    };
                    let run = ScalingRun {
                        planner: c.label.clone(),
                        height,
                        seed,
                        holds: problem.terrain.holds().len(),
                        found,
                        verified,
                        peak_mb,
                        stats,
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
            "# clamber bench --scaling\n\nWalls 1.2 m wide, 20 holds per m^2 and a two-column route (rungs 0.2 m), one per height and seed; one run at a time.\n\n| planner | height (m) | holds (median) | success | verified | median time (s) | max time (s) | median peak memory (MB) | max peak memory (MB) | median expansions | median path length |\n|---|---|---|---|---|---|---|---|---|---|---|\n",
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
                let _ = writeln!(
                    md,
                    "| {p} | {h} | {:.0} | {}/{} | {}/{} | {:.2} | {:.2} | {:.0} | {:.0} | {:.0} | {:.0} |",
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
        let colours = ["#4e79a7", "#e15759", "#59a14f", "#f28e2b", "#76b7b2", "#af7aa1"];
        let (left, top, w, h, gap) = (70.0, 40.0, 420.0, 240.0, 90.0);
        let width = left + 2.0 * w + gap + 200.0;
        let height = top + h + 70.0;
        let hmax = self.heights.iter().copied().fold(1.0, f64::max) * 1.05;
        let x = |panel: usize, v: f64| left + panel as f64 * (w + gap) + w * v / hmax;
        let times: Vec<f64> = self.runs.iter().map(|r| r.stats.time_s.total.max(1e-3)).collect();
        let (tlo, thi) = (
            10f64.powf(times.iter().copied().fold(1.0, f64::min).log10().floor()),
            10f64.powf(times.iter().copied().fold(1.0, f64::max).log10().ceil()),
        );
        let ty = |t: f64| top + h * (1.0 - (t.max(tlo).ln() - tlo.ln()) / (thi.ln() - tlo.ln()));
        let mmax = self.runs.iter().filter_map(|r| r.peak_mb).fold(100.0, f64::max) * 1.1;
        let my = |m: f64| top + h * (1.0 - m / mmax);
        let label = |s: String, x: f64, y: f64, size: f64| {
            Text::new(s).set("x", x).set("y", y).set("font-size", size).set("font-family", "sans-serif")
        };
        let line = |x1: f64, y1: f64, x2: f64, y2: f64, colour: &str| {
            Line::new().set("x1", x1).set("y1", y1).set("x2", x2).set("y2", y2).set("stroke", colour.to_owned())
        };
        let mut doc = Document::new().set("viewBox", (0, 0, width, height)).set("width", width).set("height", height);
        doc = doc.add(Rectangle::new().set("width", width).set("height", height).set("fill", "white"));
        doc = doc.add(label("median time (s, log scale), min-max whiskers".into(), left, 20.0, 13.0));
        doc = doc.add(label("median peak memory (MB)".into(), left + w + gap, 20.0, 13.0));
        let mut t = tlo;
        while t <= thi * 1.0001 {
            doc = doc.add(line(left, ty(t), left + w, ty(t), "#ddd"));
            doc = doc.add(label(format!("{t}"), 10.0, ty(t) + 4.0, 10.0));
            t *= 10.0;
        }
        for k in 0..=4 {
            let m = mmax * k as f64 / 4.0;
            doc = doc.add(line(left + w + gap, my(m), left + 2.0 * w + gap, my(m), "#ddd"));
            doc = doc.add(label(format!("{m:.0}"), left + w + gap - 40.0, my(m) + 4.0, 10.0));
        }
        for panel in 0..2 {
            doc = doc.add(line(x(panel, 0.0), top + h, x(panel, hmax), top + h, "black"));
            for &hh in &self.heights {
                doc = doc.add(label(format!("{hh}"), x(panel, hh) - 8.0, top + h + 16.0, 10.0));
            }
            doc = doc.add(label("wall height (m)".into(), x(panel, hmax / 2.0) - 40.0, top + h + 34.0, 11.0));
        }
        for (pi, p) in self.planners.iter().enumerate() {
            let colour = colours[pi % colours.len()];
            let mut prev: [Option<(f64, f64)>; 2] = [None, None];
            for &hh in &self.heights {
                let g = self.group(p, hh);
                if g.is_empty() {
                    continue;
                }
                let mut t: Vec<f64> = g.iter().map(|r| r.stats.time_s.total.max(1e-3)).collect();
                let (tmin, tmax) =
                    (t.iter().copied().fold(f64::INFINITY, f64::min), t.iter().copied().fold(0.0, f64::max));
                let tm = median(&mut t);
                let mut m: Vec<f64> = g.iter().filter_map(|r| r.peak_mb).collect();
                let mm = median(&mut m);
                let ok = g.iter().filter(|r| r.found).count();
                let points = [(x(0, hh), ty(tm)), (x(1, hh), if mm.is_nan() { f64::NAN } else { my(mm) })];
                doc = doc.add(line(points[0].0, ty(tmin), points[0].0, ty(tmax), colour));
                for (k, &(px, py)) in points.iter().enumerate() {
                    if py.is_nan() {
                        continue;
                    }
                    if let Some((qx, qy)) = prev[k] {
                        doc = doc.add(line(qx, qy, px, py, colour).set("stroke-width", 2));
                    }
                    prev[k] = Some((px, py));
                    // A filled dot: every run found a plan; a hollow one: some did not.
                    let fill = if ok == g.len() { colour } else { "white" };
                    doc = doc.add(
                        svg::node::element::Circle::new()
                            .set("cx", px)
                            .set("cy", py)
                            .set("r", 4)
                            .set("fill", fill)
                            .set("stroke", colour),
                    );
                }
            }
            let ly = top + 14.0 * pi as f64;
            let lx = left + 2.0 * w + gap + 20.0;
            doc = doc.add(line(lx, ly - 4.0, lx + 20.0, ly - 4.0, colour).set("stroke-width", 2));
            doc = doc.add(label(p.clone(), lx + 26.0, ly, 11.0));
        }
        let ly = top + 14.0 * self.planners.len() as f64 + 10.0;
        doc = doc.add(label("hollow dot: not every run found a plan".into(), left + 2.0 * w + gap + 20.0, ly, 10.0));
        doc.to_string()
    }

    /// Writes `scaling.json`, `scaling.md` and `scaling.svg` into `dir`.
    pub fn write_to(&self, dir: &Path) -> Result<(), BenchError> {
        std::fs::create_dir_all(dir).map_err(|source| BenchError::OutDir { path: dir.to_path_buf(), source })?;
        for (name, text) in
            [("scaling.json", self.to_json()), ("scaling.md", self.tables()), ("scaling.svg", self.svg())]
        {
            crate::model::io::write_atomic(&dir.join(name), text.as_bytes())?;
        }
        Ok(())
    }
}
