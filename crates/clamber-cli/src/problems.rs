//! `clamber terrain` (random problems) and `clamber steps` (exhaustive step counts).

use crate::CliError;
use clamber::model::{Inline, Problem, Robot};
use clamber::search::generate::{
    TerrainParams, WallParams, choose_goal, min_steps, min_steps_until, random_problem, wall_problem,
};
use std::path::PathBuf;
use std::process::ExitCode;

/// Arguments of `clamber terrain`.
#[derive(clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct TerrainArgs {
    /// Number of holds.
    #[arg(long, default_value_t = 20)]
    holds: usize,
    /// Wanted step count m of the problem (its shortest plan's motions); the goal is a hold first graspable
    /// after exactly m motions. Seeds are tried from --seed on until one has such a hold.
    #[arg(long, required_unless_present = "wall")]
    steps: Option<u32>,
    /// A tall wall instead: random holds at --density per m^2 over --width x --height, the goal the highest
    /// hold, no step count prescribed (nor searched for).
    #[arg(long, conflicts_with_all = ["steps", "ladder_rung"])]
    wall: bool,
    /// --wall: random holds per square metre (the paper's problems have about 20).
    #[arg(long, default_value_t = WallParams::default().density, requires = "wall")]
    density: f64,
    /// --wall: also a guaranteed route, two columns of up-facing holds at x = +-0.3 m every this many metres.
    #[arg(long, requires = "wall")]
    route_rung: Option<f64>,
    /// First seed to try.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Seeds to try.
    #[arg(long, default_value_t = 50)]
    tries: u64,
    /// Region of extra holds: width (m).
    #[arg(long, default_value_t = TerrainParams::default().width)]
    width: f64,
    /// Region of extra holds: height above the start (m).
    #[arg(long, default_value_t = TerrainParams::default().height)]
    height: f64,
    /// Smallest hold spacing (m).
    #[arg(long, default_value_t = TerrainParams::default().min_spacing)]
    min_spacing: f64,
    /// Ladder layout: extra holds alternate sides, this many metres apart in height (default: uniform).
    #[arg(long)]
    ladder_rung: Option<f64>,
    /// Normals are 90 +- this (degrees).
    #[arg(long, default_value_t = TerrainParams::default().normal_spread_deg)]
    normal_spread: f64,
    /// Sampler budget of the exhaustive search per transition.
    #[arg(long, default_value_t = 50_000)]
    budget: u64,
    /// Problem name.
    #[arg(long, default_value = "random")]
    name: String,
    /// Write the robot as this path (relative to the problem file) instead of inline.
    #[arg(long)]
    robot_ref: Option<String>,
    /// Output problem file (.ron or .json).
    #[arg(long)]
    out: PathBuf,
}

/// Runs `clamber terrain`.
pub fn terrain(a: TerrainArgs) -> Result<ExitCode, CliError> {
    let finite_in = |v: f64, lo: f64, hi: f64| v.is_finite() && v >= lo && v <= hi;
    if a.wall {
        return wall(&a, &finite_in);
    }
    let steps = a.steps.unwrap_or(0);
    let show = clamber::model::error::show;
    let checks: [(bool, &str, &str, String); 8] = [
        ((5..=100_000).contains(&a.holds), "--holds", "in 5..=100000", a.holds.to_string()),
        (finite_in(a.width, 1e-3, 1000.0), "--width", "in [0.001, 1000] m", show(a.width)),
        (finite_in(a.height, 1e-3, 1000.0), "--height", "in [0.001, 1000] m", show(a.height)),
        (finite_in(a.min_spacing, 0.0, 100.0), "--min-spacing", "in [0, 100] m", show(a.min_spacing)),
        (finite_in(a.normal_spread, 0.0, 360.0), "--normal-spread", "in [0, 360] degrees", show(a.normal_spread)),
        (
            a.ladder_rung.is_none_or(|r| finite_in(r, 1e-3, 100.0)),
            "--ladder-rung",
            "in [0.001, 100] m",
            a.ladder_rung.map(show).unwrap_or_default(),
        ),
        (
            (2..=1000).contains(&steps) && steps.is_multiple_of(2),
            "--steps",
            "an even number in 2..=1000",
            a.steps.map(|s| s.to_string()).unwrap_or_else(|| "none".into()),
        ),
        ((1..=1_000_000_000).contains(&a.budget), "--budget", "in 1..=1000000000 samples", a.budget.to_string()),
    ];
    if let Some((_, flag, rule, value)) = checks.iter().find(|c| !c.0) {
        return Err(CliError::Usage(format!("{flag} must be {rule}, got {value}")));
    }
    crate::output::prepare("--out", &a.out, &[], &["ron", "json"])?;
    let robot = Robot::lemur2b();
    let params = TerrainParams {
        holds: a.holds,
        width: a.width,
        height: a.height,
        min_spacing: a.min_spacing,
        ladder_rung: a.ladder_rung,
        normal_spread_deg: a.normal_spread,
        ..TerrainParams::default()
    };
    let spin = crate::progress::spinner("generating terrains and searching their step counts");
    for seed in a.seed..a.seed.saturating_add(a.tries) {
        spin.set_message(format!("seed {seed}: generating a terrain and searching its step count"));
        let Some(mut problem) = random_problem(&robot, &params, seed, &a.name) else { continue };
        let depths = min_steps(&problem, a.budget, steps, 200_000, seed);
        let Some(goal) = choose_goal(&problem, &depths, steps) else {
            let mut hist = std::collections::BTreeMap::new();
            for d in depths.values() {
                *hist.entry(*d).or_insert(0) += 1;
            }
            let counts: Vec<String> = hist.iter().map(|(d, n)| format!("{n} after {d}")).collect();
            spin.suspend(|| {
                crate::tell!(
                    "seed {seed}: no hold is first graspable after exactly {} motions (holds first graspable: {})",
                    steps,
                    if counts.is_empty() { "none".to_string() } else { counts.join(", ") }
                )
            });
            continue;
        };
        problem.goal_hold = goal;
        let mut spec = problem.spec();
        if let Some(r) = &a.robot_ref {
            spec.robot = Inline::Path(r.clone());
        }
        let text = match a.out.extension().and_then(|e| e.to_str()) {
            Some("json") => serde_json::to_string_pretty(&spec).expect("serialisable"),
            _ => ron::ser::to_string_pretty(&spec, ron::ser::PrettyConfig::default()).expect("serialisable"),
        };
        let header = format!(
            "// Generated by `clamber terrain --holds {} --steps {} --seed {seed} --tries 1 --width {} --height {} --min-spacing {} --normal-spread {}{} --budget {}`:\n// {} holds, shortest plan {} motions (exhaustive search, `clamber steps`).\n",
            a.holds,
            steps,
            a.width,
            a.height,
            a.min_spacing,
            a.normal_spread,
            a.ladder_rung.map(|r| format!(" --ladder-rung {r}")).unwrap_or_default(),
            a.budget,
            a.holds,
            steps
        );
        let text = if a.out.extension().and_then(|e| e.to_str()) == Some("json") { text } else { header + &text };
        crate::output::write(&a.out, text.as_bytes())?;
        crate::say!(
            "seed {seed}: {} holds, goal hold {goal} first graspable after {} motions -> {}",
            a.holds,
            steps,
            a.out.display()
        );
        return Ok(ExitCode::SUCCESS);
    }
    crate::say!("no seed in {}..{} gives a {}-step problem", a.seed, a.seed + a.tries, steps);
    Ok(ExitCode::from(1))
}

/// `clamber terrain --wall`: a tall wall at a hold density, its goal at the top.
fn wall(a: &TerrainArgs, finite_in: &dyn Fn(f64, f64, f64) -> bool) -> Result<ExitCode, CliError> {
    let valid = finite_in(a.width, 0.5, 100.0)
        && finite_in(a.height, 0.1, 200.0)
        && finite_in(a.density, 0.0, 400.0)
        && finite_in(a.min_spacing, 0.0, 10.0)
        && finite_in(a.normal_spread, 0.0, 360.0)
        && a.route_rung.is_none_or(|r| finite_in(r, 0.05, 0.5));
    if !valid {
        return Err(CliError::Usage(
            "--wall needs --width in [0.5, 100] m, --height in [0.1, 200] m, --density in [0, 400] holds per m^2, \
             --min-spacing in [0, 10] m, --normal-spread in [0, 360] degrees and --route-rung in [0.05, 0.5] m"
                .into(),
        ));
    }
    crate::output::prepare("--out", &a.out, &[], &["ron", "json"])?;
    let params = WallParams {
        width: a.width,
        height: a.height,
        density: a.density,
        min_spacing: a.min_spacing,
        normal_spread_deg: a.normal_spread,
        route_rung: a.route_rung,
        ..WallParams::default()
    };
    let robot = Robot::lemur2b();
    let Some(problem) = wall_problem(&robot, &params, a.seed, &a.name) else {
        crate::say!("seed {}: no wall with a feasible start for these parameters", a.seed);
        return Ok(ExitCode::from(1));
    };
    let mut spec = problem.spec();
    if let Some(r) = &a.robot_ref {
        spec.robot = Inline::Path(r.clone());
    }
    let n = problem.terrain.holds().len();
    let text = match a.out.extension().and_then(|e| e.to_str()) {
        Some("json") => serde_json::to_string_pretty(&spec).map_err(|e| CliError::Usage(e.to_string()))?,
        _ => {
            let body = ron::ser::to_string_pretty(&spec, ron::ser::PrettyConfig::default())
                .map_err(|e| CliError::Usage(e.to_string()))?;
            format!(
                "// Generated by `clamber terrain --wall --width {} --height {} --density {} --min-spacing {} \
                 --normal-spread {}{} --seed {}`:\n// {n} holds, goal hold {} at the top; no step count prescribed.\n{body}",
                a.width,
                a.height,
                a.density,
                a.min_spacing,
                a.normal_spread,
                a.route_rung.map(|r| format!(" --route-rung {r}")).unwrap_or_default(),
                a.seed,
                problem.goal_hold
            )
        }
    };
    crate::output::write(&a.out, text.as_bytes())?;
    let goal_y = problem.terrain.hold(problem.goal_hold).map(|h| h.pos.y).unwrap_or(0.0);
    crate::output::note(
        &a.out,
        format_args!(
            "seed {}: {n} holds, goal hold {} at y = {goal_y:.2} m -> {}",
            a.seed,
            problem.goal_hold,
            a.out.display()
        ),
    );
    Ok(ExitCode::SUCCESS)
}

/// Arguments of `clamber steps`.
#[derive(clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct StepsArgs {
    /// Problem file.
    problem: PathBuf,
    /// Sampler budget per transition.
    #[arg(long, default_value_t = 50_000)]
    budget: u64,
    /// Deepest search (motions).
    #[arg(long, default_value_t = 40)]
    max_steps: u32,
    /// Seed.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Wall-clock cap in seconds; the answer is then a lower bound at most.
    #[arg(long)]
    time_limit: Option<f64>,
}

/// Runs `clamber steps`.
pub fn steps(a: StepsArgs) -> Result<ExitCode, CliError> {
    if !(1..=1_000_000_000).contains(&a.budget) {
        return Err(CliError::Usage(format!("--budget must be in 1..=1000000000 samples, got {}", a.budget)));
    }
    if !(1..=1000).contains(&a.max_steps) {
        return Err(CliError::Usage(format!("--max-steps must be in 1..=1000, got {}", a.max_steps)));
    }
    let limit = crate::time_limit(a.time_limit)?;
    let problem: Problem = clamber::load_problem(&a.problem)?;
    let deadline = limit.map(|d| std::time::Instant::now() + d);
    let stop = deadline.map_or_else(clamber::prm::Termination::never, clamber::prm::Termination::at);
    let start = clamber::search::generate::start_feasible(&problem, a.budget, a.seed, &stop);
    if start.is_none() {
        crate::say!(
            "{}: the time limit ran out while sampling the start stance {}: unknown",
            problem.name,
            problem.start_stance
        );
        return Ok(ExitCode::from(1));
    }
    if start == Some(false) {
        crate::say!(
            "{}: no feasible configuration of the start stance {} was found in {} samples (--budget), so no \
             motion can start from it: unknown (give the problem a feasible start config, or check the stance \
             with `clamber check`)",
            problem.name,
            problem.start_stance,
            a.budget
        );
        return Ok(ExitCode::from(1));
    }
    if problem.start_stance.uses(problem.goal_hold) {
        crate::say!(
            "{}: goal hold {} is held at the start: 0 motions (0-step problem)",
            problem.name,
            problem.goal_hold
        );
        return Ok(ExitCode::SUCCESS);
    }
    let spin = crate::progress::spinner(&format!("exhaustive search over stances, up to {} motions", a.max_steps));
    let (depths, finished) = min_steps_until(&problem, a.budget, a.max_steps, 2_000_000, a.seed, deadline);
    spin.finish_and_clear();
    if !finished && !depths.contains_key(&problem.goal_hold) {
        crate::say!(
            "{}: goal hold {} not reached before the search stopped (time limit or transition cap): unknown",
            problem.name,
            problem.goal_hold
        );
        return Ok(ExitCode::from(1));
    }
    match depths.get(&problem.goal_hold) {
        Some(m) => {
            crate::say!(
                "{}: goal hold {} first graspable after {m} motions ({}-step problem; budget {} per transition)",
                problem.name,
                problem.goal_hold,
                m,
                a.budget
            );
            Ok(ExitCode::SUCCESS)
        }
        None => {
            crate::say!(
                "{}: goal hold {} not reached within {} motions (budget {})",
                problem.name,
                problem.goal_hold,
                a.max_steps,
                a.budget
            );
            Ok(ExitCode::from(1))
        }
    }
}
