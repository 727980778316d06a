//! # clamber-bench
//!
//! The experiment harness behind `clamber bench` (the criterion micro-benchmarks are the workspace's
//! `benches/` crate): every contender (a planner, with its classifier) on every
//! problem for several seeds, each plan re-checked by [`clamber::verify`], and the report the paper's
//! evaluation gives: per-run logs (JSON, CSV), summary tables with the paper's Tables I and II, and a chart in
//! the manner of its Fig. 2 (SVG).
//!
//! ```no_run
//! use clamber_bench::{Experiment, contenders, paper_problems};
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
//! report.write_to("bench-out").unwrap();
//! ```
//!
//! Timings are kept honest on a 2-core machine by running one planner run at a time by default (`jobs: 1`):
//! each run then has a core to itself while the other absorbs the operating system. Two jobs halve the wall
//! time at the cost of runs competing for memory bandwidth; the log records the setting. Every count of a run
//! depends only on problem, planner, settings and seed, whatever `jobs` is.

//!
//! | file | what |
//! |---|---|
//! | `contender.rs` | [`Contender`], and [`contenders`], the one parser of planner specs |
//! | `measure.rs` | one planner on one problem: the plan, its verification, its [`Oracle`] |
//! | `oracle.rs` | [`Oracle`]: the time a planner that knew its plan would still need |
//! | `experiment.rs` | [`Experiment`], [`Run`], [`Report`]: the paper's experiments and their tables and chart |
//! | `scaling.rs` | [`Scaling`], [`ScalingRun`], [`ScalingReport`]: time and memory against wall height |
//! | `replanning.rs` | [`Replanning`], [`ReplanRun`], [`ReplanReport`]: replanning after a hold ahead is gone |
//! | `sparse.rs` | [`Sparse`], [`SparseRun`], [`SparseReport`]: ladder-free walls, success and how failures end |

mod contender;
mod experiment;
mod measure;
mod oracle;
mod replanning;
mod scaling;
mod sparse;

pub use contender::{Contender, contenders};
pub use experiment::{Experiment, Report, Run};
pub use measure::{Measured, measure, measure_then};
pub use oracle::{Oracle, oracle};
pub use replanning::{AHEAD, ReplanReport, ReplanRun, Replanning};
pub use scaling::{Scaling, ScalingReport, ScalingRun, scaling_wall};
pub use sparse::{SPARSE_CELLS, Sparse, SparseReport, SparseRun, sparse_wall};

use std::path::PathBuf;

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
    Settings(#[from] clamber::search::PlanError),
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
    File(#[from] clamber::model::ModelError),
    /// A plan of the suite could not be started.
    #[error("{0}")]
    Plan(String),
    /// The output directory could not be made.
    #[error("{}: cannot make the output directory: {error}", path.display())]
    OutDir {
        /// The directory.
        path: PathBuf,
        /// The operating-system error (in the message, so not also a source).
        error: std::io::Error,
    },
}

/// The paper problems' files, `fixtures/problems/paper-1..4.ron`: under the working directory if they are
/// there, else in the source tree this crate was built from, so the defaults work from any directory of a
/// checkout.
pub fn paper_problem_paths() -> Vec<PathBuf> {
    (1..=4).map(|k| fixture(&format!("problems/paper-{k}.ron"))).collect()
}

/// The paper problems, loaded and checked ([`clamber::load_problem`]).
pub fn paper_problems() -> Result<Vec<clamber::model::Problem>, clamber::model::ModelError> {
    paper_problem_paths().iter().map(clamber::load_problem).collect()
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
