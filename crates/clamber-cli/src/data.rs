//! `clamber data` and `clamber merge`: labelled training transitions (docs/formats.md "Labelled
//! transitions"), made by the library's [`LabelRun`] and [`Sweep`].

use crate::CliError;
use clamber::learn::dataset::{DataSettings, Shard, sweep};
use clamber::learn::pipeline::{LabelOutcome, LabelRun, PipelineError, Sweep, SweepKind, default_block_size};
use clamber::model::Robot;
use std::path::PathBuf;
use std::process::ExitCode;

/// Arguments of `clamber data`.
#[derive(clap::Args, Clone)]
#[command(allow_negative_numbers = true)]
pub struct Args {
    /// Number of labelled transitions (of the whole run; a shard writes its part).
    #[arg(long)]
    count: u64,
    /// Seed of the run.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Output file (JSON Lines, `.jsonl`). Written as `FILE.partial` while the run goes on and renamed when
    /// it is complete.
    #[arg(long)]
    out: PathBuf,
    /// Stop after this many seconds as Ctrl-C would: finished blocks stay in `FILE.partial` for `--resume`.
    #[arg(long)]
    time_limit: Option<f64>,
    /// Continue an interrupted run from its `FILE.partial`: the blocks it holds are kept, the rest labelled.
    /// The command line must be the one that started the run.
    #[arg(long)]
    resume: bool,
    /// Generate only shard K of N (0-based), e.g. `--shard 2/8`; shards concatenate to the whole run.
    #[arg(long)]
    shard: Option<Shard>,
    /// Robot file (default: the built-in LEMUR IIb).
    #[arg(long)]
    robot: Option<PathBuf>,
    /// Samples the transition sampler may draw per label.
    #[arg(long, default_value_t = DataSettings::default().label_budget)]
    budget: u64,
    /// Half-width of the square of shared-hold offsets (m).
    #[arg(long, default_value_t = DataSettings::default().domain)]
    domain: f64,
    /// Wall incline (degrees).
    #[arg(long, default_value_t = DataSettings::default().incline_deg)]
    incline: f64,
    /// Friction coefficient.
    #[arg(long, default_value_t = DataSettings::default().friction)]
    friction: f64,
    /// Perturbation of positions in the densifying phase (m, standard deviation).
    #[arg(long, default_value_t = DataSettings::default().sigma_position)]
    sigma_position: f64,
    /// Perturbation of normals in the densifying phase (rad, standard deviation).
    #[arg(long, default_value_t = DataSettings::default().sigma_normal)]
    sigma_normal: f64,
    /// Records per block: the unit of parallel work, of sharding and of resumption (each block has its own
    /// seeded generator, so the block size is part of what a seed means). Default: `count / 64` rounded up,
    /// at most 1000, so that a run splits into up to 64 shards of nearly equal size whatever its count.
    #[arg(long)]
    block_size: Option<usize>,
    /// Afterwards, relabel this many negatives with a 10x budget and report how many flip.
    #[arg(long, default_value_t = 0)]
    noise_check: usize,
    /// A wall sweep, for a wall-conditioned classifier: label `--count` transitions on each of N walls spread
    /// over --incline-range x --friction-range (a Halton sequence, docs/learning.md), wall k with seed
    /// `--seed + k`. `--out` is then a directory, which gets one file per wall, `wall-KK.jsonl`.
    #[arg(long, value_name = "N", conflicts_with_all = ["incline", "friction"])]
    walls: Option<u64>,
    /// A robot sweep, for a robot-conditioned classifier: label `--count` transitions for each of N robots
    /// like LEMUR IIb (dimensions, masses and torque limits within 20% of its own), each on its own wall
    /// (docs/learning.md), robot k with seed `--seed + k`. `--out` is then a directory, which gets
    /// `robot-KK.ron` and `robot-KK.jsonl` per robot.
    #[arg(long, value_name = "N", conflicts_with_all = ["incline", "friction", "walls", "robot"])]
    robots: Option<u64>,
    /// With --walls or --robots: label only item K (0-based) of the sweep, e.g. as one task of a Slurm job
    /// array or a Kubernetes Indexed Job.
    #[arg(long, value_name = "K")]
    index: Option<u64>,
    /// With --walls: the inclines of the sweep, `LOW,HIGH` in degrees.
    #[arg(long, value_delimiter = ',', default_values_t = sweep::DEFAULT_INCLINES, requires = "walls")]
    incline_range: Vec<f64>,
    /// With --walls: the frictions of the sweep, `LOW,HIGH`.
    #[arg(long, value_delimiter = ',', default_values_t = sweep::DEFAULT_FRICTIONS, requires = "walls")]
    friction_range: Vec<f64>,
}

/// A pipeline error in the words of the command line.
pub fn usage(e: PipelineError) -> CliError {
    CliError::Usage(e.to_string())
}

/// The labelling run the arguments describe.
fn label_run(a: &Args) -> Result<LabelRun, CliError> {
    let robot = match &a.robot {
        Some(p) => Robot::load(p)?,
        None => Robot::lemur2b(),
    };
    let settings = DataSettings {
        label_budget: a.budget,
        domain: a.domain,
        incline_deg: a.incline,
        friction: a.friction,
        sigma_position: a.sigma_position,
        sigma_normal: a.sigma_normal,
        block_size: a.block_size.unwrap_or_else(|| default_block_size(a.count)),
        ..DataSettings::default()
    };
    let mut run = LabelRun::new(robot, settings, a.seed, a.count, a.out.clone());
    (run.shard, run.resume, run.noise_check) = (a.shard, a.resume, a.noise_check);
    run.time_limit = crate::time_limit(a.time_limit)?;
    run.on_existing = crate::output::on_existing();
    Ok(run)
}

/// Runs `clamber data`.
pub fn run(a: Args) -> Result<ExitCode, CliError> {
    let run = label_run(&a)?;
    let kind = match (a.walls, a.robots) {
        (Some(n), _) => {
            let (inclines, frictions) =
                clamber::learn::pipeline::wall_ranges(&a.incline_range, &a.friction_range).map_err(usage)?;
            Some((n, SweepKind::Walls { inclines, frictions }))
        }
        (None, Some(n)) => {
            if a.incline_range != sweep::DEFAULT_INCLINES || a.friction_range != sweep::DEFAULT_FRICTIONS {
                return Err(CliError::Usage(
                    "--incline-range and --friction-range shape a wall sweep (--walls); a robot sweep has its \
                     ranges fixed (docs/learning.md)"
                        .into(),
                ));
            }
            Some((n, SweepKind::Robots))
        }
        (None, None) => None,
    };
    if kind.is_none() {
        if a.index.is_some() {
            return Err(CliError::Usage("--index picks an item of a sweep: give --walls N or --robots N".into()));
        }
        run.check().map_err(usage)?;
        if crate::output::is_stdout(&a.out) {
            return Err(CliError::Usage("--out -: labels are written to a file (it can be resumed)".into()));
        }
        let inputs: Vec<&std::path::Path> = a.robot.iter().map(PathBuf::as_path).collect();
        crate::output::prepare("--out", &a.out, &inputs, &["jsonl"])?;
    }
    // Ctrl-C stops the run after the blocks in progress are abandoned; the finished ones stay in the
    // partial file (a second Ctrl-C ends the program at once, and they stay too).
    let cancel = crate::interrupt::arm();
    let bar = crate::progress::labelling();
    let progress = |done: u64, of: u64| {
        bar.set_length(of);
        bar.set_position(done);
    };
    let mut lines = crate::progress::Lines::default();
    let outcome = match kind {
        Some((n, kind)) => Sweep { kind, n, index: a.index, run }.run(&cancel, &progress, &mut lines),
        None => run.run(&cancel, &progress, &mut lines),
    };
    crate::interrupt::disarm();
    bar.finish_and_clear();
    Ok(match outcome.map_err(usage)? {
        LabelOutcome::Complete { .. } => ExitCode::SUCCESS,
        // Exit 1 for a budget that ran out, 130 (the shell's code for SIGINT) for an interruption.
        LabelOutcome::Stopped { timed_out } => ExitCode::from(if timed_out { 1 } else { 130 }),
    })
}

/// Arguments of `clamber merge`.
#[derive(clap::Args)]
pub struct MergeArgs {
    /// The shard files of one `clamber data --shard K/N` run, in any order.
    #[arg(required = true)]
    shards: Vec<PathBuf>,
    /// The merged labels file (JSON Lines, `.jsonl`).
    #[arg(long)]
    out: PathBuf,
}

/// Runs `clamber merge`.
pub fn merge(a: MergeArgs) -> Result<ExitCode, CliError> {
    let inputs: Vec<&std::path::Path> = a.shards.iter().map(PathBuf::as_path).collect();
    crate::output::prepare("--out", &a.out, &inputs, &["jsonl"])?;
    let r = clamber::learn::dataset::merge_shards_to(&inputs, &a.out, crate::output::on_existing())
        .map_err(|e| CliError::Usage(e.to_string()))?;
    let (shards, blocks, records, out) = (r.shards, r.blocks, r.records, a.out.display());
    crate::say!("{shards} shards, {blocks} blocks, {records} records: checked and merged -> {out}");
    Ok(ExitCode::SUCCESS)
}
