//! `clamber data`: labelled training transitions (docs/formats.md "Labelled transitions").

use crate::CliError;
use clamber::learn::dataset::{
    DataSettings, LabelRecord, LabelsHeader, LabelsWriter, Shard, block_len, generate_blocks, label_noise, shard_blocks,
};
use clamber::model::Robot;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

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
    #[arg(long, value_delimiter = ',', default_values_t = clamber::learn::dataset::sweep::DEFAULT_INCLINES, requires = "walls")]
    incline_range: Vec<f64>,
    /// With --walls: the frictions of the sweep, `LOW,HIGH`.
    #[arg(long, value_delimiter = ',', default_values_t = clamber::learn::dataset::sweep::DEFAULT_FRICTIONS, requires = "walls")]
    friction_range: Vec<f64>,
}

impl Args {
    /// The arguments of a plain labelling run (the defaults of `clamber data` otherwise), for `clamber learn`.
    pub fn new(
        robot: Option<PathBuf>,
        count: u64,
        seed: u64,
        budget: u64,
        incline: f64,
        friction: f64,
        out: PathBuf,
    ) -> Args {
        let d = DataSettings::default();
        Args {
            count,
            seed,
            out,
            time_limit: None,
            resume: false,
            shard: None,
            robot,
            budget,
            domain: d.domain,
            incline,
            friction,
            sigma_position: d.sigma_position,
            sigma_normal: d.sigma_normal,
            block_size: None,
            noise_check: 0,
            walls: None,
            robots: None,
            index: None,
            incline_range: clamber::learn::dataset::sweep::DEFAULT_INCLINES.to_vec(),
            friction_range: clamber::learn::dataset::sweep::DEFAULT_FRICTIONS.to_vec(),
        }
    }

    /// A wall sweep of `walls` walls with `count` labels each (into the directory `out`).
    pub fn sweep(mut self, walls: u64, count: u64, inclines: &[f64], frictions: &[f64]) -> Args {
        self.walls = Some(walls);
        self.count = count;
        self.incline_range = inclines.to_vec();
        self.friction_range = frictions.to_vec();
        self
    }

    /// Continue from the partial file, and stop after `limit` seconds.
    pub fn resuming(mut self, resume: bool, limit: Option<f64>) -> Args {
        self.resume = resume;
        self.time_limit = limit;
        self
    }
}

/// The default block size of a run of `count` records: `ceil(count / 64)`, between 1 and 1000. Runs of
/// 64,000 records or more use blocks of 1000 (the size the shipped training sets were made with); smaller
/// runs still have 64 blocks to share among shards. It depends on the count only, never on the shard, so
/// the shards of a run concatenate to the unsharded run.
pub fn default_block_size(count: u64) -> usize {
    count.div_ceil(64).clamp(1, DataSettings::default().block_size as u64) as usize
}

/// The partial file of a run writing `out`.
pub fn partial_path(out: &std::path::Path) -> PathBuf {
    let mut name = out.as_os_str().to_owned();
    name.push(".partial");
    PathBuf::from(name)
}

/// Checks `--incline-range` and `--friction-range`: two values each, `LOW <= HIGH`, within `[0, 90]` degrees
/// and `[0, 10]`.
pub fn wall_ranges(inclines: &[f64], frictions: &[f64]) -> Result<([f64; 2], [f64; 2]), CliError> {
    let range = |flag: &str, v: &[f64], lo: f64, hi: f64| -> Result<[f64; 2], CliError> {
        match v {
            [a, b] if lo <= *a && a <= b && *b <= hi => Ok([*a, *b]),
            _ => Err(CliError::Usage(format!("{flag}: expected LOW,HIGH with {lo} <= LOW <= HIGH <= {hi}, got {v:?}"))),
        }
    };
    Ok((
        range("--incline-range", inclines, 0.0, 90.0)?,
        range("--friction-range", frictions, 0.0, clamber::model::terrain::MAX_FRICTION)?,
    ))
}

/// The file of wall `k` in a sweep's directory.
pub fn wall_file(dir: &std::path::Path, k: u64) -> PathBuf {
    dir.join(format!("wall-{k:02}.jsonl"))
}

/// The labels file of robot `k` in a robot sweep's directory (its robot is the same name with `.ron`).
pub fn robot_file(dir: &std::path::Path, k: u64) -> PathBuf {
    dir.join(format!("robot-{k:02}.jsonl"))
}

/// What a sweep labels: walls for one robot, or robots (each on its own wall).
#[derive(Clone, Copy, PartialEq, Eq)]
enum SweepKind {
    Walls,
    Robots,
}

/// Runs a wall sweep (`--walls N`): one ordinary run per wall, each into its own file in the `--out`
/// directory. Finished walls are kept: with `--resume`, a wall whose file exists is skipped, and the wall
/// that was interrupted continues from its partial file.
fn sweep(args: Args, n: u64, kind: SweepKind) -> Result<ExitCode, CliError> {
    use clamber::learn::dataset::{robot_sweep, sweep};
    let (inclines, frictions) = wall_ranges(&args.incline_range, &args.friction_range)?;
    let flag = if kind == SweepKind::Walls { "--walls" } else { "--robots" };
    if !(1..=10_000).contains(&n) {
        return Err(CliError::Usage(format!("{flag} must be in 1..=10000, got {n}")));
    }
    if kind == SweepKind::Robots
        && (args.incline_range != sweep::DEFAULT_INCLINES || args.friction_range != sweep::DEFAULT_FRICTIONS)
    {
        return Err(CliError::Usage(
            "--incline-range and --friction-range shape a wall sweep (--walls); a robot sweep has its ranges \
             fixed (docs/learning.md)"
                .into(),
        ));
    }
    if let Some(k) = args.index
        && k >= n
    {
        return Err(CliError::Usage(format!("--index {k}: the sweep has items 0..{n}")));
    }
    if args.out.exists() && !args.out.is_dir() {
        return Err(CliError::Usage(format!(
            "--out {}: with --walls, the output is a directory (one file per wall), and this is a file",
            args.out.display()
        )));
    }
    std::fs::create_dir_all(&args.out).map_err(|e| CliError::Usage(format!("--out {}: {e}", args.out.display())))?;
    let deadline = crate::time_limit(args.time_limit)?.map(|l| Instant::now() + l);
    let ks: Vec<u64> = match args.index {
        Some(k) => vec![k],
        None => (0..n).collect(),
    };
    let what = if kind == SweepKind::Walls { "wall" } else { "robot" };
    for k in ks {
        let (wall, out, robot) = match kind {
            SweepKind::Walls => (sweep::wall(k, inclines, frictions), wall_file(&args.out, k), args.robot.clone()),
            SweepKind::Robots => {
                let (wall, spec) = robot_sweep::robot(k);
                let out = robot_file(&args.out, k);
                let ron = out.with_extension("ron");
                // The robot's file, beside its labels: written once (a resumed run finds it).
                if !ron.is_file() {
                    clamber::model::io::write_file(&ron, &spec).map_err(|e| CliError::Usage(e.to_string()))?;
                }
                (wall, out, Some(ron))
            }
        };
        let seed = args.seed.checked_add(k).ok_or_else(|| CliError::Usage("--seed + wall overflows".into()))?;
        let one = Args {
            walls: None,
            robots: None,
            index: None,
            robot,
            seed,
            incline: wall.incline_deg,
            friction: wall.friction,
            out: out.clone(),
            resume: args.resume && partial_path(&out).is_file(),
            ..args.clone()
        };
        if args.resume && out.is_file() && !partial_path(&out).exists() {
            // Kept only if it is this item's run: the same robot, wall, seed, count and settings.
            let (r, s) = robot_and_settings(&one)?;
            let want = LabelsHeader::for_run(&r, &s, seed, one.count, one.shard);
            let (have, _) = clamber::learn::dataset::read_labels(&out).map_err(|e| CliError::Usage(e.to_string()))?;
            if have != want {
                return Err(CliError::Usage(format!(
                    "{}: this file belongs to another run (its header differs from this sweep's item {k}: seed, count, \
                     shard, robot, wall or settings); remove it or run the command that made it",
                    out.display()
                )));
            }
            crate::say!("{what} {k}/{n} ({wall}): {} is complete, kept", out.display());
            continue;
        }
        let left = match deadline {
            Some(d) => match d.checked_duration_since(Instant::now()) {
                Some(l) if !l.is_zero() => Some(l.as_secs_f64()),
                _ => {
                    crate::say!("time limit reached before wall {k}; run the same command with --resume to finish");
                    return Ok(ExitCode::from(1));
                }
            },
            None => None,
        };
        crate::say!("{what} {k}/{n}: {wall}, seed {seed} -> {}", out.display());
        let code = run(Args { time_limit: left, ..one })?;
        if code != ExitCode::SUCCESS {
            return Ok(code);
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// The robot and generation settings a run's arguments give.
fn robot_and_settings(args: &Args) -> Result<(Robot, DataSettings), CliError> {
    let robot = match &args.robot {
        Some(p) => Robot::load(p)?,
        None => Robot::lemur2b(),
    };
    let settings = DataSettings {
        label_budget: args.budget,
        domain: args.domain,
        incline_deg: args.incline,
        friction: args.friction,
        sigma_position: args.sigma_position,
        sigma_normal: args.sigma_normal,
        block_size: args.block_size.unwrap_or_else(|| default_block_size(args.count)),
        ..DataSettings::default()
    };
    Ok((robot, settings))
}

/// Runs `clamber data`.
pub fn run(args: Args) -> Result<ExitCode, CliError> {
    if let Some(n) = args.walls {
        return sweep(args, n, SweepKind::Walls);
    }
    if let Some(n) = args.robots {
        return sweep(args, n, SweepKind::Robots);
    }
    if args.index.is_some() {
        return Err(CliError::Usage("--index picks an item of a sweep: give --walls N or --robots N".into()));
    }
    let (robot, settings) = robot_and_settings(&args)?;
    settings.validate().map_err(|e| CliError::Usage(format!("--{e}")))?;
    if !(1..=clamber::learn::dataset::MAX_COUNT).contains(&args.count) {
        return Err(CliError::Usage(format!(
            "--count must be in 1..={}, got {}",
            clamber::learn::dataset::MAX_COUNT,
            args.count
        )));
    }
    let limit = crate::time_limit(args.time_limit)?;
    if crate::output::is_stdout(&args.out) {
        return Err(CliError::Usage("--out -: labels are written to a file (it can be resumed)".into()));
    }
    let partial = partial_path(&args.out);
    let inputs: Vec<&std::path::Path> = args.robot.iter().map(PathBuf::as_path).collect();
    crate::output::prepare("--out", &args.out, &inputs, &["jsonl"])?;
    let bs = settings.block_size as u64;
    let blocks = shard_blocks(args.count, bs, args.shard);
    let expected: u64 = blocks.clone().map(|b| block_len(args.count, bs, b)).sum();
    if expected == 0 {
        crate::say!(
            "note: shard {} of a {}-record run gets no block of {bs} records; the file will hold only its header \
             (a smaller --block-size spreads the records over the shards)",
            args.shard.map(|s| s.to_string()).unwrap_or_default(),
            args.count
        );
    }
    let header = LabelsHeader::for_run(&robot, &settings, args.seed, args.count, args.shard);
    let (mut writer, first) = if args.resume {
        if !partial.is_file() {
            return Err(CliError::Usage(format!("--resume: there is no {} to resume", partial.display())));
        }
        let (w, first) = LabelsWriter::resume(&partial, &header, args.count, bs, blocks.clone())
            .map_err(|e| CliError::Usage(e.to_string()))?;
        crate::say!("resuming {}: {} records in {} blocks kept", partial.display(), w.written(), first - blocks.start);
        (w, first)
    } else {
        if partial.exists() {
            return Err(CliError::Usage(format!(
                "{} exists: an earlier run was interrupted; pass --resume to continue it, or remove the file",
                partial.display()
            )));
        }
        (LabelsWriter::create(&partial, &header).map_err(|e| CliError::Usage(e.to_string()))?, blocks.start)
    };
    // Ctrl-C stops the run after the blocks in progress are abandoned; the finished ones stay in the
    // partial file (a second Ctrl-C ends the program at once, and they stay too).
    let cancel = crate::interrupt::arm();
    if let Some(limit) = limit {
        let cancel = cancel.clone();
        std::thread::spawn(move || {
            std::thread::sleep(limit);
            cancel.store(true, std::sync::atomic::Ordering::Relaxed);
        });
    }
    let kept = writer.written();
    let bar = crate::progress::bar(expected, "labelling");
    bar.set_position(kept);
    let t0 = Instant::now();
    let mut positives = 0u64;
    let mut noise_pool: Vec<LabelRecord> = Vec::new();
    let stats_next = generate_blocks(
        &robot,
        &settings,
        args.seed,
        args.count,
        first..blocks.end,
        &cancel,
        &|n| bar.set_position(kept + n),
        &mut |_, records| {
            positives += records.iter().filter(|r| r.label).count() as u64;
            if noise_pool.len() < args.noise_check {
                noise_pool
                    .extend(records.iter().filter(|r| !r.label).take(args.noise_check - noise_pool.len()).cloned());
            }
            writer.append(records)
        },
    )
    .map_err(|e| CliError::Usage(e.to_string()));
    crate::interrupt::disarm();
    bar.finish_and_clear();
    let (stats, next) = stats_next?;
    let secs = t0.elapsed().as_secs_f64();
    let written = writer.written();
    if next < blocks.end {
        let timed_out = limit.is_some_and(|l| t0.elapsed() >= l);
        crate::say!(
            "{}: {written} of {expected} records ({} of {} blocks) are kept in {}; run the same command \
             with --resume to finish",
            if timed_out { "time limit reached" } else { "interrupted" },
            next - blocks.start,
            blocks.end - blocks.start,
            partial.display()
        );
        // Exit 1 for a budget that ran out, 130 (the shell's code for SIGINT) for an interruption.
        return Ok(ExitCode::from(if timed_out { 1 } else { 130 }));
    }
    writer.finish_to(&args.out, crate::output::on_existing()).map_err(|e| CliError::Usage(e.to_string()))?;
    crate::say!(
        "{written} labelled transitions{} in {secs:.1} s ({:.0}/s this run) -> {}",
        args.shard.map(|s| format!(" (shard {s})")).unwrap_or_default(),
        (written - kept) as f64 / secs.max(1e-9),
        args.out.display()
    );
    crate::say!(
        "uniform phase: {}/{} feasible = {:.2}% (offsets in [-{d}, {d}]^2, budget {}{})",
        stats.uniform_positives,
        stats.uniform_draws,
        100.0 * stats.uniform_positives as f64 / stats.uniform_draws.max(1) as f64,
        settings.label_budget,
        if kept > 0 { "; blocks labelled this run only" } else { "" },
        d = settings.domain
    );
    crate::say!(
        "this run: {}/{} positive = {:.1}%; label failures (skipped and redrawn): {}",
        positives,
        written - kept,
        100.0 * positives as f64 / (written - kept).max(1) as f64,
        stats.label_failures
    );
    if args.noise_check > 0 {
        let (checked, flipped) = label_noise(&robot, &header, &noise_pool, args.noise_check, 10, args.seed ^ 0xA015E);
        crate::say!(
            "label noise: {flipped}/{checked} negatives = {:.2}% turn positive with a 10x budget ({} samples)",
            100.0 * flipped as f64 / checked.max(1) as f64,
            10 * settings.label_budget
        );
    }
    Ok(ExitCode::SUCCESS)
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
    crate::say!(
        "{} shards, {} blocks, {} records: checked and merged -> {}",
        r.shards,
        r.blocks,
        r.records,
        a.out.display()
    );
    Ok(ExitCode::SUCCESS)
}
