//! `clamber bench`: the paper's experiments (Fig. 2, Tables I and II) on the shipped problems.
//!
//! Timings are kept honest on a 2-core machine by running one planner run at a time by default (`--jobs 1`):
//! each run then has a core to itself while the other absorbs the operating system. `--jobs 2` halves the wall
//! time at the cost of runs competing for memory bandwidth; the log records the setting.

use crate::CliError;
use crate::plan::load_classifier;
use clamber::model::Problem;
use clamber::search::{
    MspSettings, MspStats, PlanFile, PlanStatus, Planner, PlannerInfo, Posterior, TransitionClassifier, plan,
};
use clamber::statics::EquilibriumSolver;
use serde::Serialize;
use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;
use svg::Document;
use svg::node::element::{Line, Rectangle, Text};

/// Arguments of `clamber bench`.
#[derive(clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct Args {
    /// Problem files (default: fixtures/problems/paper-1..4.ron).
    #[arg(long, value_delimiter = ',')]
    problems: Option<Vec<PathBuf>>,
    /// Seeds per planner and problem (1..=N).
    #[arg(long, default_value_t = 10)]
    seeds: u64,
    /// Planners: basic, pruned, fuzzy, fuzzy-calibrated; `planner:classifier` restricts one to a classifier.
    #[arg(long, value_delimiter = ',', default_value = "basic,pruned:nn,fuzzy,fuzzy-calibrated:nn")]
    planners: Vec<String>,
    /// Classifiers for the classifier planners: shipped names or model files.
    #[arg(long, value_delimiter = ',', default_value = "nn,nn-large,svm")]
    classifiers: Vec<String>,
    /// Runs at a time (1 keeps timings honest).
    #[arg(long, default_value_t = 1)]
    jobs: usize,
    /// Output directory (runs.json, runs.csv, fig2.svg, tables.md).
    #[arg(long, default_value = "bench-out")]
    out_dir: PathBuf,
    /// A smoke run of about a minute: 2 seeds of Basic-MSP and Fuzzy-MSP with nn on the paper problems
    /// (overrides --seeds, --planners and --classifiers).
    #[arg(long)]
    quick: bool,
}

#[derive(Serialize, Clone)]
struct Run {
    planner: String,
    problem: String,
    seed: u64,
    found: bool,
    verified: bool,
    stats: MspStats,
}

fn median(v: &mut [f64]) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 { v[n / 2] } else { (v[n / 2 - 1] + v[n / 2]) / 2.0 }
}

/// A shipped problem: `fixtures/problems/NAME` under the working directory, else in the source tree this
/// binary was built from, so the bench's defaults work from any directory of a checkout.
fn default_problem(name: &str) -> PathBuf {
    let here = PathBuf::from("fixtures/problems").join(name);
    if here.is_file() {
        return here;
    }
    let built = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures/problems")).join(name);
    if built.is_file() { built } else { here }
}

/// Runs `clamber bench`.
pub fn run(mut a: Args) -> Result<ExitCode, CliError> {
    if a.quick {
        a.seeds = 2;
        a.planners = vec!["basic".into(), "fuzzy".into()];
        a.classifiers = vec!["nn".into()];
    }
    let paths =
        a.problems.clone().unwrap_or_else(|| (1..=4).map(|k| default_problem(&format!("paper-{k}.ron"))).collect());
    let problems: Vec<Problem> = paths.iter().map(clamber::load_problem).collect::<Result<_, _>>()?;
    let robot = &problems[0].robot;
    let classifiers: Vec<TransitionClassifier> = a
        .classifiers
        .iter()
        .map(|c| {
            TransitionClassifier::from_file(&load_classifier(c)?, robot).map_err(|e| CliError::Usage(e.to_string()))
        })
        .collect::<Result<_, _>>()?;
    let mut planners: Vec<(String, Planner)> = Vec::new();
    for p in &a.planners {
        // `name` runs with every classifier of --classifiers; `name:classifier` with that one only.
        let (kind, only) = match p.split_once(':') {
            Some((k, c)) => (k, Some(c)),
            None => (p.as_str(), None),
        };
        let chosen: Vec<&TransitionClassifier> =
            classifiers.iter().filter(|c| only.is_none_or(|o| o == c.name)).collect();
        if kind != "basic" && chosen.is_empty() {
            return Err(CliError::Usage(format!("--planners `{p}`: no such classifier among --classifiers")));
        }
        match kind {
            "basic" => planners.push(("basic-msp".into(), Planner::Basic)),
            "pruned" => {
                chosen.iter().for_each(|c| planners.push((format!("pruned-msp/{}", c.name), Planner::Pruned(*c))))
            }
            "fuzzy" => chosen
                .iter()
                .for_each(|c| planners.push((format!("fuzzy-msp/{}", c.name), Planner::Fuzzy(*c, Posterior::Binary)))),
            "fuzzy-calibrated" => chosen.iter().for_each(|c| {
                planners.push((format!("fuzzy-msp/{}-calibrated", c.name), Planner::Fuzzy(*c, Posterior::Calibrated)))
            }),
            other => return Err(CliError::Usage(format!("--planners: unknown planner `{other}`"))),
        }
    }
    if a.seeds == 0 || a.jobs == 0 {
        return Err(CliError::Usage("--seeds and --jobs must be positive".into()));
    }
    std::fs::create_dir_all(&a.out_dir).map_err(|e| CliError::Usage(format!("{}: {e}", a.out_dir.display())))?;
    let settings = MspSettings::default();
    let jobs: Vec<(usize, usize, u64)> = (0..planners.len())
        .flat_map(|p| (0..problems.len()).flat_map(move |q| (1..=a.seeds).map(move |s| (p, q, s))))
        .collect();
    let bar = crate::progress::bar(jobs.len() as u64, "benchmark runs");
    let one = |&(p, q, seed): &(usize, usize, u64)| -> Run {
        let (name, planner) = &planners[p];
        let problem = &problems[q];
        let r = plan(problem, *planner, &settings, seed).expect("settings validated");
        let found = r.status == PlanStatus::Found;
        let verified = found && {
            let info = PlannerInfo::new(planner, seed, &settings);
            clamber::verify::verify(&PlanFile::new(problem.spec(), info, &r), EquilibriumSolver::Fast).is_ok()
        };
        bar.inc(1);
        Run { planner: name.clone(), problem: problem.name.clone(), seed, found, verified, stats: r.stats }
    };
    let runs: Vec<Run> = if a.jobs == 1 {
        jobs.iter().map(one).collect()
    } else {
        let pool =
            rayon::ThreadPoolBuilder::new().num_threads(a.jobs).build().map_err(|e| CliError::Usage(e.to_string()))?;
        pool.install(|| {
            use rayon::prelude::*;
            jobs.par_iter().map(one).collect()
        })
    };
    bar.finish_and_clear();
    let write = |name: &str, text: String| -> Result<(), CliError> {
        let p = a.out_dir.join(name);
        std::fs::write(&p, text).map_err(|e| CliError::Usage(format!("{}: {e}", p.display())))
    };
    write(
        "runs.json",
        serde_json::to_string_pretty(&serde_json::json!({ "jobs": a.jobs, "settings": settings, "runs": runs }))
            .expect("json"),
    )?;
    let mut csv = String::from(
        "planner,problem,seed,found,verified,time_total,time_sampling,time_classifier,time_planning,time_other,transitions_sampled,transitions_sampled_feasible,transitions_classified,transitions_predicted_feasible,sampling_failures,prm_queries,prm_failures,path_length,expansions\n",
    );
    for r in &runs {
        let s = &r.stats;
        let _ = writeln!(
            csv,
            "{},{},{},{},{},{:.4},{:.4},{:.4},{:.4},{:.4},{},{},{},{},{},{},{},{},{}",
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
            s.expansions
        );
    }
    write("runs.csv", csv)?;
    // Summary table per planner and problem, Tables I and II for the first problem.
    let names: Vec<String> = planners.iter().map(|p| p.0.clone()).collect();
    let mut md = format!(
        "# clamber bench\n\n{} seeds per planner and problem, {} run(s) at a time, default settings.\n\n",
        a.seeds, a.jobs
    );
    md.push_str("| problem | planner | success | verified | median time (s) | min | max | mean sampling / classifier / planning / other (s) | median transitions sampled | median path length |\n|---|---|---|---|---|---|---|---|---|---|\n");
    let mut groups: Vec<(String, String, Vec<&Run>)> = Vec::new();
    for pr in &problems {
        for n in &names {
            let g: Vec<&Run> = runs.iter().filter(|r| &r.planner == n && r.problem == pr.name).collect();
            groups.push((pr.name.clone(), n.clone(), g));
        }
    }
    for (pr, n, g) in &groups {
        let ok: Vec<&&Run> = g.iter().filter(|r| r.found).collect();
        let mut t: Vec<f64> = g.iter().map(|r| r.stats.time_s.total).collect();
        let mean = |f: fn(&MspStats) -> f64| g.iter().map(|r| f(&r.stats)).sum::<f64>() / g.len().max(1) as f64;
        let mut sampled: Vec<f64> = g.iter().map(|r| r.stats.transitions_sampled as f64).collect();
        let mut len: Vec<f64> = ok.iter().map(|r| r.stats.path_length as f64).collect();
        let (mn, mx) = (t.iter().copied().fold(f64::INFINITY, f64::min), t.iter().copied().fold(0.0, f64::max));
        let _ = writeln!(
            md,
            "| {pr} | {n} | {}/{} | {}/{} | {:.3} | {mn:.3} | {mx:.3} | {:.3} / {:.3} / {:.3} / {:.3} | {:.0} | {:.1} |",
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
            median(&mut len)
        );
    }
    let first = &problems[0].name;
    let avg = |n: &str, f: fn(&MspStats) -> f64| {
        let g: Vec<&Run> = runs.iter().filter(|r| r.planner == n && &r.problem == first).collect();
        g.iter().map(|r| f(&r.stats)).sum::<f64>() / g.len().max(1) as f64
    };
    if names.iter().any(|n| n == "basic-msp") {
        let _ = write!(
            md,
            "\n## Table I: Basic-MSP on {first} (means over seeds)\n\n| | clamber | paper |\n|---|---|---|\n| transitions feasible / total sampled | {:.0} / {:.0} | 423 / 2865 |\n| PRM failures | {:.1} | 4.3 |\n| path length | {:.1} | 15.2 |\n",
            avg("basic-msp", |s| s.transitions_sampled_feasible as f64),
            avg("basic-msp", |s| s.transitions_sampled as f64),
            avg("basic-msp", |s| s.prm_failures as f64),
            avg("basic-msp", |s| s.path_length as f64)
        );
    }
    if let Some(n) = names.iter().find(|n| n.starts_with("fuzzy-msp/") && !n.ends_with("calibrated")) {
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
    write("tables.md", md.clone())?;
    write("fig2.svg", chart(&problems, &names, &runs))?;
    print!("{md}");
    crate::say!("\nwritten: {}/runs.json, runs.csv, tables.md, fig2.svg", a.out_dir.display());
    Ok(ExitCode::SUCCESS)
}

/// A chart in the spirit of the paper's Fig. 2: per problem, one bar per planner, the mean time split into
/// sampling / classifier / planning / other, with min-max whiskers of the total. Log scale.
/// Fig. 2: per problem and planner, the mean total time on a log axis with min-max whiskers (top), and
/// beneath it, on a linear 0-100% axis, how the mean time splits into phases. A log axis cannot show a sum
/// of parts truthfully, so the parts are shares of their own bar.
fn chart(problems: &[Problem], names: &[String], runs: &[Run]) -> String {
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
        doc = doc.add(label(pr.name.clone(), x0, top + h + 18.0, 12.0));
        for (ni, n) in names.iter().enumerate() {
            let g: Vec<&Run> = runs.iter().filter(|r| &r.planner == n && r.problem == pr.name).collect();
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
