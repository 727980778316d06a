//! `clamber data`: labelled training transitions (FORMATS.md "Labelled transitions").

use crate::CliError;
use clamber::learn::dataset::{DataSettings, LABELS_FORMAT, LabelsHeader, Shard, generate, label_noise, write_labels};
use clamber::model::Robot;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

/// Arguments of `clamber data`.
#[derive(clap::Args)]
pub struct Args {
    /// Number of labelled transitions (of the whole run; a shard writes its part).
    #[arg(long)]
    count: u64,
    /// Seed of the run.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Output file (JSON Lines).
    #[arg(long)]
    out: PathBuf,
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
    /// Afterwards, relabel this many negatives with a 10x budget and report how many flip.
    #[arg(long, default_value_t = 0)]
    noise_check: usize,
}

/// Runs `clamber data`.
pub fn run(args: Args) -> Result<ExitCode, CliError> {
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
        ..DataSettings::default()
    };
    if !(0.0..=90.0).contains(&settings.incline_deg) || settings.friction < 0.0 || !settings.friction.is_finite() {
        return Err(CliError::Usage("--incline must be in [0, 90] and --friction non-negative".into()));
    }
    if !(settings.sigma_position >= 0.0 && settings.sigma_normal >= 0.0) {
        return Err(CliError::Usage("--sigma-position and --sigma-normal must be non-negative".into()));
    }
    if !(settings.domain > 0.0 && settings.domain.is_finite()) || settings.label_budget == 0 || args.count == 0 {
        return Err(CliError::Usage("--count, --budget and --domain must be positive".into()));
    }
    let bar = crate::progress::bar(args.count, "labelling");
    let t0 = Instant::now();
    let (records, stats) = generate(&robot, &settings, args.seed, args.count, args.shard, &|n| bar.set_position(n))
        .map_err(|e| CliError::Usage(e.to_string()))?;
    bar.finish_and_clear();
    let secs = t0.elapsed().as_secs_f64();
    let header = LabelsHeader {
        format: LABELS_FORMAT.into(),
        robot: robot.spec().clone(),
        incline_deg: settings.incline_deg,
        friction: settings.friction,
        seed: args.seed,
        budget: settings.label_budget,
        settings: Some(settings),
    };
    write_labels(&args.out, &header, &records).map_err(|e| CliError::Usage(e.to_string()))?;
    println!(
        "{} labelled transitions{} in {secs:.1} s ({:.0}/s) -> {}",
        records.len(),
        args.shard.map(|s| format!(" (shard {s})")).unwrap_or_default(),
        records.len() as f64 / secs,
        args.out.display()
    );
    println!(
        "uniform phase: {}/{} feasible = {:.2}% (offsets in [-{d}, {d}]^2, budget {})",
        stats.uniform_positives,
        stats.uniform_draws,
        100.0 * stats.uniform_positives as f64 / stats.uniform_draws.max(1) as f64,
        settings.label_budget,
        d = settings.domain
    );
    println!(
        "data set: {}/{} positive = {:.1}%",
        stats.positives,
        stats.records,
        100.0 * stats.positives as f64 / stats.records.max(1) as f64
    );
    if args.noise_check > 0 {
        let (checked, flipped) = label_noise(&robot, &header, &records, args.noise_check, 10, args.seed ^ 0xA015E);
        println!(
            "label noise: {flipped}/{checked} negatives = {:.2}% turn positive with a 10x budget ({} samples)",
            100.0 * flipped as f64 / checked.max(1) as f64,
            10 * settings.label_budget
        );
    }
    Ok(ExitCode::SUCCESS)
}
