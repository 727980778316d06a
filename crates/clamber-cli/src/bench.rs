//! `clamber bench`: the paper's experiments (Fig. 2, Tables I and II) on the shipped problems. A thin shell over
//! [`clamber::bench`], which runs the experiment and renders the report.

use crate::CliError;
use clamber::model::Problem;
use clamber::search::{MspSettings, TransitionClassifier};
use clamber_bench::{Experiment, SPARSE_CELLS, contenders, paper_problem_paths};
use std::path::PathBuf;
use std::process::ExitCode;

/// `--classifiers` when not given: the paper's experiments run each; the scaling suite the first.
const CLASSIFIERS: &str = "nn,nn-large,svm,nn-wall";
/// Arguments of `clamber bench`.
#[derive(clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct Args {
    /// Problem files or shipped problem names (default: fixtures/problems/paper-1..4.ron).
    #[arg(long, value_delimiter = ',')]
    problems: Option<Vec<PathBuf>>,
    /// Seeds per planner and problem (1..=N).
    #[arg(long, default_value_t = 10)]
    seeds: u64,
    /// Planners: basic, pruned, fuzzy, fuzzy-calibrated, route; `planner:classifier` restricts one to a classifier.
    #[arg(long, value_delimiter = ',', default_value = "basic,pruned:nn,fuzzy,fuzzy-calibrated:nn")]
    planners: Vec<String>,
    /// Classifiers for the classifier planners: shipped names or model files.
    #[arg(long, value_delimiter = ',', default_value = CLASSIFIERS)]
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
    /// The scaling suite instead: generated walls of the --heights (1.2 m wide, 20 holds per m^2, a two-column
    /// route), --seeds walls per height, with --planners (default here: route, fuzzy) and the first classifier
    /// (every one given, with --classifiers); writes scaling.json, scaling.md and scaling.svg.
    #[arg(long)]
    scaling: bool,
    /// The replanning suite instead: walls of the --heights with a route, --seeds per height, each planned, then
    /// replanned at 5 of its motions without a hold of the next five motions; writes replan.json and replan.md.
    #[arg(long, conflicts_with = "scaling")]
    replan: bool,
    /// With --scaling: the sparse suite instead, ladder-free walls (no route) of the --densities at each height
    /// (default: 10-30 per m^2 at 3 and 6 m, and the 12 m walls at 20), --planners' first (default route);
    /// writes sparse.json and sparse.md. Its targets are set for --time-limit 120.
    #[arg(long, requires = "scaling")]
    sparse: bool,
    /// Hold densities of the sparse suite (per m^2).
    #[arg(long, value_delimiter = ',', requires = "sparse")]
    densities: Option<Vec<f64>>,
    /// Wall heights of the scaling and replanning suites (m).
    #[arg(long, value_delimiter = ',', default_value = "1.5,3,6,12,24", value_parser = crate::flags::wall_height)]
    heights: Vec<f64>,
    /// Wall-clock cap of each run (s); a run that reaches it counts as not found ("wall clock" in runs.json).
    /// Without it every run is a pure function of problem, planner, settings and seed.
    #[arg(long)]
    time_limit: Option<f64>,
    /// Weight of the goal-distance term of the searches for the goal hold, Fuzzy-MSP's and Route-MSP's direct
    /// attempt and fallback alike (defaults: 0 for Fuzzy-MSP, the paper's uniform-cost search; 1 for Route-MSP).
    #[arg(long)]
    heuristic_weight: Option<f64>,
}

/// The settings of every run: the defaults, with the run cap and the goal-distance weight asked for.
fn settings(a: &Args) -> Result<MspSettings, CliError> {
    let w = crate::heuristic_weight(a.heuristic_weight)?;
    let d = MspSettings::default();
    let settings = MspSettings {
        wall_clock_s: a.time_limit,
        heuristic_weight: w.unwrap_or(d.heuristic_weight),
        route: clamber::search::RouteSettings {
            goal_heuristic_weight: w.unwrap_or(d.route.goal_heuristic_weight),
            ..d.route
        },
        ..d
    };
    settings.validate().map_err(|e| CliError::Usage(format!("--time-limit: {e}")))?;
    Ok(settings)
}

/// Runs `clamber bench`.
pub fn run(mut a: Args) -> Result<ExitCode, CliError> {
    if a.quick {
        a.seeds = 2;
        a.planners = vec!["basic".into(), "fuzzy".into()];
        a.classifiers = vec![clamber::classifier::DEFAULT_CLASSIFIER.into()];
    }
    if a.seeds == 0 {
        return Err(CliError::Usage("--seeds must be positive, got 0".into()));
    }
    // Each job is a thread of its own: 4294967296 of them never started (found by fault injection).
    if !(1..=1024).contains(&a.jobs) {
        return Err(CliError::Usage(format!("--jobs must be in 1..=1024, got {}", a.jobs)));
    }
    let settings = settings(&a)?;
    if a.sparse {
        let default =
            (a.densities.is_none() && a.heights == [1.5, 3.0, 6.0, 12.0, 24.0]).then(|| SPARSE_CELLS.to_vec());
        let (densities, heights) = (a.densities.clone().unwrap_or(vec![10.0, 15.0, 20.0, 25.0, 30.0]), &a.heights);
        let cells =
            default.unwrap_or_else(|| heights.iter().flat_map(|&h| densities.iter().map(move |&d| (d, h))).collect());
        let planners = if a.planners == ["basic", "pruned:nn", "fuzzy", "fuzzy-calibrated:nn"] {
            vec!["route".into()]
        } else {
            a.planners
        };
        return crate::bench_sparse::sparse(cells, a.seeds, &planners, &a.classifiers, settings, &a.out_dir);
    }
    if a.scaling {
        return scaling(a, settings);
    }
    if a.replan {
        let robot = clamber::model::Robot::load(clamber_bench::fixture("robots/lemur2b.ron"))?;
        let suite = clamber_bench::Replanning { heights: a.heights.clone(), seeds: a.seeds, points: 5 };
        let bar = crate::progress::bar(a.heights.len() as u64 * a.seeds * 5, "replannings");
        let report = suite.run(&robot, &|_| bar.inc(1)).map_err(|e| CliError::Usage(e.to_string()))?;
        bar.finish_and_clear();
        report.write_to(&a.out_dir).map_err(|e| CliError::Usage(e.to_string()))?;
        print!("{}", report.tables());
        crate::say!("\nwritten: {}/replan.json, replan.md", a.out_dir.display());
        return Ok(ExitCode::SUCCESS);
    }
    let paths = a.problems.clone().unwrap_or_else(paper_problem_paths);
    let problems: Vec<Problem> = paths.iter().map(clamber::open_problem).collect::<Result<_, _>>()?;
    let (robot, terrain) = (&problems[0].robot, &problems[0].terrain);
    let classifiers: Vec<TransitionClassifier> = a
        .classifiers
        .iter()
        .map(|c| {
            let file = crate::load_classifier(c)?;
            // A wall-conditioned model is specialised to one wall; the experiment shares it across problems.
            let w0 = clamber::learn::Wall::of(terrain);
            let same = |w: clamber::learn::Wall| {
                (w.incline_deg - w0.incline_deg).abs() < 1e-9 && (w.friction - w0.friction).abs() < 1e-12
            };
            if let Some(other) =
                problems.iter().find(|p| file.walls.is_some() && !same(clamber::learn::Wall::of(&p.terrain)))
            {
                return Err(CliError::Usage(format!(
                    "--classifiers {c}: a wall-conditioned model is benchmarked on problems of one wall, and `{}` \
                     has another wall than `{}`; bench them separately",
                    other.name, problems[0].name
                )));
            }
            TransitionClassifier::from_file(&file, robot, terrain).map_err(|e| CliError::Usage(e.to_string()))
        })
        .collect::<Result<_, _>>()?;
    let contenders = contenders(&a.planners, &classifiers).map_err(|e| CliError::Usage(format!("--planners: {e}")))?;
    // The output directory is checked before hours of work.
    std::fs::create_dir_all(&a.out_dir).map_err(|e| CliError::Usage(format!("{}: {e}", a.out_dir.display())))?;
    let experiment = Experiment { problems, contenders, seeds: a.seeds, jobs: a.jobs, settings };
    let bar = crate::progress::bar(experiment.len() as u64, "benchmark runs");
    let report = experiment.run(&|_| bar.inc(1)).map_err(|e| CliError::Usage(e.to_string()))?;
    bar.finish_and_clear();
    report.write_to(&a.out_dir).map_err(|e| CliError::Usage(e.to_string()))?;
    print!("{}", report.tables());
    crate::say!("\nwritten: {}/runs.json, runs.csv, tables.md, fig2.svg", a.out_dir.display());
    Ok(ExitCode::SUCCESS)
}

/// `clamber bench --scaling`.
fn scaling(mut a: Args, settings: MspSettings) -> Result<ExitCode, CliError> {
    if a.planners == ["basic", "pruned:nn", "fuzzy", "fuzzy-calibrated:nn"] {
        a.planners = vec!["route".into(), "fuzzy".into()];
    }
    if a.classifiers.join(",") == CLASSIFIERS {
        a.classifiers.truncate(1);
    }
    let robot = clamber::model::Robot::load(clamber_bench::fixture("robots/lemur2b.ron"))?;
    // Every wall of the suite has the generator's default physics; the first one stands for all.
    let wall = clamber_bench::scaling_wall(&robot, a.heights.first().copied().unwrap_or(1.5), 1)
        .ok_or_else(|| CliError::Usage("the scaling suite's wall generator found no wall".into()))?;
    let classifiers: Vec<TransitionClassifier> = a
        .classifiers
        .iter()
        .map(|c| {
            TransitionClassifier::from_file(&crate::load_classifier(c)?, &robot, &wall.terrain)
                .map_err(|e| CliError::Usage(e.to_string()))
        })
        .collect::<Result<_, _>>()?;
    let contenders = contenders(&a.planners, &classifiers).map_err(|e| CliError::Usage(format!("--planners: {e}")))?;
    std::fs::create_dir_all(&a.out_dir).map_err(|e| CliError::Usage(format!("{}: {e}", a.out_dir.display())))?;
    let suite = clamber_bench::Scaling { heights: a.heights.clone(), seeds: a.seeds, contenders, settings };
    let bar =
        crate::progress::bar(suite.heights.len() as u64 * suite.seeds * suite.contenders.len() as u64, "scaling runs");
    let report = suite.run(&robot, &|_| bar.inc(1)).map_err(|e| CliError::Usage(e.to_string()))?;
    bar.finish_and_clear();
    report.write_to(&a.out_dir).map_err(|e| CliError::Usage(e.to_string()))?;
    print!("{}", report.tables());
    crate::say!("\nwritten: {}/scaling.json, scaling.md, scaling.svg", a.out_dir.display());
    Ok(ExitCode::SUCCESS)
}
