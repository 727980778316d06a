//! `clamber learn`: from a robot to a registered classifier in one command, through the library's
//! [`LearnSpec`].

use crate::CliError;
use crate::data::usage;
use clamber::learn::pipeline::{LearnSpec, Learned};
use clamber::model::Robot;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

/// Arguments of `clamber learn`.
#[derive(clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct LearnArgs {
    /// Robot file (.ron or .json).
    robot: PathBuf,
    /// Labels to make (the size budget).
    #[arg(long, default_value_t = 100_000)]
    count: u64,
    /// Seed of the labelling run and of training.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Wall incline of the training transitions (degrees).
    #[arg(long, default_value_t = 60.0)]
    incline: f64,
    /// Friction of the training transitions.
    #[arg(long, default_value_t = 0.5)]
    friction: f64,
    /// A wall-conditioned classifier instead: label `--count` transitions spread over N walls of
    /// --incline-range x --friction-range (`clamber data --walls`), and train one network that serves every
    /// wall of that range.
    #[arg(long, value_name = "N", conflicts_with_all = ["incline", "friction"])]
    walls: Option<u64>,
    /// With --walls: the inclines, `LOW,HIGH` in degrees.
    #[arg(long, value_delimiter = ',', default_values_t = clamber::learn::dataset::sweep::DEFAULT_INCLINES, requires = "walls")]
    incline_range: Vec<f64>,
    /// With --walls: the frictions, `LOW,HIGH`.
    #[arg(long, value_delimiter = ',', default_values_t = clamber::learn::dataset::sweep::DEFAULT_FRICTIONS, requires = "walls")]
    friction_range: Vec<f64>,
    /// Samples the transition sampler may draw per label.
    #[arg(long, default_value_t = clamber::learn::dataset::DataSettings::default().label_budget)]
    budget: u64,
    /// Cross-validation folds (the accuracies Fuzzy-MSP's posterior uses).
    #[arg(long, default_value_t = 3)]
    folds: usize,
    /// Stop labelling after this many seconds (the time budget); run the same command again to resume.
    #[arg(long)]
    time_limit: Option<f64>,
    /// Where the labels are kept (default: `work/` in the model registry).
    #[arg(long)]
    work_dir: Option<PathBuf>,
    /// Also write the model here.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Do not register the model (with --out).
    #[arg(long)]
    no_register: bool,
}

/// Runs `clamber learn`: labels (resumably), trains with cross-validation, and registers a classifier for
/// the robot, which `clamber plan` then uses by default for problems with that robot.
pub fn learn(a: LearnArgs) -> Result<ExitCode, CliError> {
    let t0 = Instant::now();
    let robot = Robot::load(&a.robot)?;
    clamber::learn::Encoder::new(&robot).map_err(|e| CliError::Usage(format!("{}: {e}", a.robot.display())))?;
    if a.no_register && a.out.is_none() {
        return Err(CliError::Usage("--no-register needs --out: the model would go nowhere".into()));
    }
    if let Some(out) = &a.out {
        crate::output::prepare("--out", out, &[a.robot.as_path()], &["json"])?;
    }
    let work = match (&a.work_dir, clamber::learn::registry::dir()) {
        (Some(w), _) => w.clone(),
        (None, Some(r)) => r.join("work"),
        (None, None) => return Err(CliError::Usage("no home directory: give --work-dir".into())),
    };
    let spec = LearnSpec {
        count: a.count,
        seed: a.seed,
        incline: a.incline,
        friction: a.friction,
        walls: a.walls,
        incline_range: a.incline_range.clone(),
        friction_range: a.friction_range.clone(),
        budget: a.budget,
        folds: a.folds,
        time_limit: crate::time_limit(a.time_limit)?,
        provenance: std::env::args().collect::<Vec<_>>().join(" "),
        ..LearnSpec::new(robot.clone(), work)
    };
    let cancel = crate::interrupt::arm();
    let bar = crate::progress::labelling();
    let progress = |done: u64, of: u64| {
        bar.set_length(of);
        bar.set_position(done);
    };
    let learned = spec.run(&cancel, &progress, &mut crate::progress::Lines::default());
    crate::interrupt::disarm();
    bar.finish_and_clear();
    let file = match learned.map_err(usage)? {
        Learned::Model(file) => file,
        Learned::Stopped { timed_out } => return Ok(ExitCode::from(if timed_out { 1 } else { 130 })),
    };
    if let Some(out) = &a.out {
        file.save_to(out, crate::output::on_existing()).map_err(|e| CliError::Usage(e.to_string()))?;
        crate::say!("written to {}", out.display());
    }
    if !a.no_register {
        let path = clamber::learn::registry::register(&file).map_err(|e| CliError::Usage(e.to_string()))?;
        crate::say!("registered: {} (clamber plan uses it for robot `{}`)", path.display(), robot.name());
    }
    crate::say!("done in {:.1} s", t0.elapsed().as_secs_f64());
    Ok(ExitCode::SUCCESS)
}
