//! `clamber terrain`: random problems of a step count, and tall walls at a hold density (the generators of
//! `clamber::search::generate`).

use crate::CliError;
use clamber::model::{Inline, Robot};
use clamber::search::generate::{StepsOutcome, TerrainParams, WallParams, problem_with_steps_until};
use std::path::PathBuf;
use std::process::ExitCode;

/// Arguments of `clamber terrain`.
#[derive(clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct TerrainArgs {
    /// Number of holds.
    #[arg(long, default_value_t = 20)]
    pub(crate) holds: usize,
    /// Wanted step count m of the problem (its shortest plan's motions); the goal is a hold first graspable
    /// after exactly m motions. Seeds are tried from --seed on until one has such a hold.
    #[arg(long, required_unless_present = "wall")]
    pub(crate) steps: Option<u32>,
    /// A tall wall instead: random holds at --density per m^2 over --width x --height, the goal the highest
    /// hold, no step count prescribed (nor searched for).
    #[arg(long, conflicts_with_all = ["steps", "ladder_rung"])]
    pub(crate) wall: bool,
    /// --wall: random holds per square metre (the paper's problems have about 20).
    #[arg(long, default_value_t = WallParams::default().density, requires = "wall")]
    pub(crate) density: f64,
    /// --wall: also a guaranteed route, two columns of up-facing holds at x = +-0.3 m every this many metres.
    #[arg(long, requires = "wall")]
    pub(crate) route_rung: Option<f64>,
    /// --wall: no holds at heights in (FROM, TO) metres: a band without holds, which the planner diagnoses as
    /// "no route" when it is wider than the robot's span.
    #[arg(long, requires = "wall", value_name = "FROM,TO", value_parser = crate::flags::pair)]
    pub(crate) gap: Option<(f64, f64)>,
    /// First seed to try.
    #[arg(long, default_value_t = 1)]
    pub(crate) seed: u64,
    /// Seeds to try.
    #[arg(long, default_value_t = 50)]
    pub(crate) tries: u64,
    /// Region of extra holds: width (m).
    #[arg(long, default_value_t = TerrainParams::default().width)]
    pub(crate) width: f64,
    /// Region of extra holds: height above the start (m).
    #[arg(long, default_value_t = TerrainParams::default().height)]
    pub(crate) height: f64,
    /// Smallest hold spacing (m).
    #[arg(long, default_value_t = TerrainParams::default().min_spacing)]
    pub(crate) min_spacing: f64,
    /// Ladder layout: extra holds alternate sides, this many metres apart in height (default: uniform).
    #[arg(long)]
    pub(crate) ladder_rung: Option<f64>,
    /// Normals are 90 +- this (degrees).
    #[arg(long, default_value_t = TerrainParams::default().normal_spread_deg)]
    pub(crate) normal_spread: f64,
    /// Sampler budget of the exhaustive search per transition.
    #[arg(long, default_value_t = 50_000)]
    pub(crate) budget: u64,
    /// Wall-clock cap in seconds on the search for a seed: the exhaustive search of a terrain of many holds
    /// and a long step count can take minutes. When it runs out, no problem is written (exit 1).
    #[arg(long, conflicts_with = "wall")]
    pub(crate) time_limit: Option<f64>,
    /// Problem name.
    #[arg(long, default_value = "random")]
    pub(crate) name: String,
    /// The robot to generate for: a robot file (.ron or .json; default LEMUR IIb). The start configuration,
    /// the wall's feasible start and the step count are this robot's; the problem holds it inline.
    #[arg(long)]
    pub(crate) robot: Option<PathBuf>,
    /// Write the robot as this path (relative to the problem file) instead of inline.
    #[arg(long)]
    pub(crate) robot_ref: Option<String>,
    /// Output problem file (.ron or .json).
    #[arg(long)]
    pub(crate) out: PathBuf,
}

impl TerrainArgs {
    /// The robot to generate for: `--robot`'s file, or LEMUR IIb.
    pub(crate) fn robot(&self) -> Result<Robot, CliError> {
        Ok(match &self.robot {
            Some(path) => Robot::load(path)?,
            None => Robot::lemur2b(),
        })
    }

    /// ` --robot PATH` for a generated file's header comment, or nothing.
    pub(crate) fn robot_flag(&self) -> String {
        self.robot.as_ref().map(|p| format!(" --robot {}", p.display())).unwrap_or_default()
    }
}

/// Runs `clamber terrain` (without `--wall`, which `wall.rs` runs).
pub fn terrain(a: TerrainArgs) -> Result<ExitCode, CliError> {
    let steps = a.steps.unwrap_or(0);
    let params = TerrainParams {
        holds: a.holds,
        width: a.width,
        height: a.height,
        min_spacing: a.min_spacing,
        ladder_rung: a.ladder_rung,
        normal_spread_deg: a.normal_spread,
        ..TerrainParams::default()
    };
    if let Err((field, rule, value)) = params.check() {
        return Err(CliError::Usage(format!("{} must be {rule}, got {value}", crate::flags::flag_of(field))));
    }
    if !((2..=1000).contains(&steps) && steps.is_multiple_of(2)) {
        let value = a.steps.map(|s| s.to_string()).unwrap_or_else(|| "none".into());
        return Err(CliError::Usage(format!("--steps must be an even number in 2..=1000, got {value}")));
    }
    if !(1..=1_000_000_000).contains(&a.budget) {
        return Err(CliError::Usage(format!("--budget must be in 1..=1000000000 samples, got {}", a.budget)));
    }
    let deadline = crate::time_limit(a.time_limit)?.map(|d| std::time::Instant::now() + d);
    crate::output::prepare("--out", &a.out, &[], &["ron", "json"])?;
    let robot = a.robot()?;
    let spin = crate::progress::spinner("generating terrains and searching their step counts");
    let seeds = a.seed..a.seed.saturating_add(a.tries);
    let mut missed = |seed: u64, counts: &clamber::search::generate::StepCounts| {
        let counts: Vec<String> = counts.iter().map(|(d, n)| format!("{n} after {d}")).collect();
        let counts = if counts.is_empty() { "none".to_string() } else { counts.join(", ") };
        spin.suspend(|| {
            crate::tell!(
                "seed {seed}: no hold is first graspable after exactly {steps} motions (holds first graspable: {counts})"
            )
        });
    };
    let found = problem_with_steps_until(&robot, &params, steps, a.budget, seeds, &a.name, deadline, &mut missed);
    spin.finish_and_clear();
    let (seed, problem) = match found {
        StepsOutcome::Found { seed, problem } => (seed, *problem),
        StepsOutcome::NoSeed => {
            crate::say!("no seed in {}..{} gives a {}-step problem", a.seed, a.seed + a.tries, steps);
            return Ok(ExitCode::from(1));
        }
        StepsOutcome::TimedOut { seed } => {
            let limit = clamber::model::error::show(a.time_limit.unwrap_or_default());
            let before = match seed - a.seed {
                0 => String::new(),
                1 => format!(" (seed {} gives no {steps}-step problem)", a.seed),
                _ => format!(" (seeds {} to {} give no {steps}-step problem)", a.seed, seed - 1),
            };
            crate::say!(
                "the time limit ({limit} s, --time-limit) ran out while searching the step counts of seed \
                 {seed}{before}: no problem written"
            );
            return Ok(ExitCode::from(1));
        }
    };
    let goal = problem.goal_hold;
    let mut spec = problem.spec();
    if let Some(r) = &a.robot_ref {
        spec.robot = Inline::Path(r.clone());
    }
    let json = a.out.extension().and_then(|e| e.to_str()) == Some("json");
    let text = match json {
        true => serde_json::to_string_pretty(&spec).expect("serialisable"),
        false => ron::ser::to_string_pretty(&spec, ron::ser::PrettyConfig::default()).expect("serialisable"),
    };
    let header = format!(
        "// Generated by `clamber terrain --holds {} --steps {steps} --seed {seed} --tries 1 --width {} --height {} --min-spacing {} --normal-spread {}{}{} --budget {}`:\n// {} holds, shortest plan {steps} motions (exhaustive search, `clamber steps`).\n",
        a.holds,
        a.width,
        a.height,
        a.min_spacing,
        a.normal_spread,
        a.ladder_rung.map(|r| format!(" --ladder-rung {r}")).unwrap_or_default(),
        a.robot_flag(),
        a.budget,
        a.holds,
    );
    let text = if json { text } else { header + &text };
    crate::output::write(&a.out, text.as_bytes())?;
    let (holds, out) = (a.holds, a.out.display());
    crate::say!("seed {seed}: {holds} holds, goal hold {goal} first graspable after {steps} motions -> {out}");
    Ok(ExitCode::SUCCESS)
}
