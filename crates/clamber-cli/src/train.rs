//! `clamber train` and `clamber eval`: classifiers of transition feasibility, trained and scored by the
//! library's pipeline ([`TrainSpec`], [`evaluate`]).

use crate::CliError;
use crate::data::usage;
use clamber::learn::pipeline::{LabelSets, ModelKind, TrainSpec, evaluate, expand_labels};
use std::path::PathBuf;
use std::process::ExitCode;

/// Which model `clamber train` fits.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Kind {
    /// clamber's network: 18 geometric inputs, two ReLU layers of 64.
    Nn,
    /// clamber's network with the wall as input (18 geometric inputs, `sin(incline)`, friction), for labels
    /// from many walls: one model serves every wall of their range.
    NnWall,
    /// clamber's network with the wall and the robot's body as inputs (29 inputs), for labels from many
    /// robots (that share hip angles, link radius and joint limits) and walls.
    NnRobot,
    /// The paper's network: 9 raw inputs, 100 tanh units.
    NnPaper,
    /// RBF SVM (SMO), Platt-scaled.
    Svm,
}

impl From<Kind> for ModelKind {
    fn from(k: Kind) -> ModelKind {
        match k {
            Kind::Nn => ModelKind::Nn,
            Kind::NnWall => ModelKind::NnWall,
            Kind::NnRobot => ModelKind::NnRobot,
            Kind::NnPaper => ModelKind::NnPaper,
            Kind::Svm => ModelKind::Svm,
        }
    }
}

/// Arguments of `clamber train`.
#[derive(clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct TrainArgs {
    /// Labels files (JSON Lines, from `clamber data`), or directories of them (every `.jsonl` file inside):
    /// `--labels A.jsonl B.jsonl` or `--labels DIR`. All must be for one robot; labels from more than one wall
    /// need `--model nn-wall`.
    #[arg(long, num_args = 1.., required = true)]
    labels: Vec<PathBuf>,
    /// Model kind.
    #[arg(long, value_enum, default_value_t = Kind::Nn)]
    model: Kind,
    /// Output model file (.json or .ron).
    #[arg(long)]
    out: PathBuf,
    /// Cross-validation folds (0 to skip).
    #[arg(long, default_value_t = 5)]
    folds: usize,
    /// Use at most this many examples (a seeded random subset).
    #[arg(long)]
    max_examples: Option<usize>,
    /// Seed (subset, folds, initialisation).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// MLP: training epochs.
    #[arg(long)]
    epochs: Option<usize>,
    /// MLP: hidden layer widths, comma-separated (e.g. `64,64`).
    #[arg(long, value_delimiter = ',')]
    hidden: Option<Vec<usize>>,
    /// MLP: Adam step size.
    #[arg(long)]
    learning_rate: Option<f64>,
    /// SVM: penalty C.
    #[arg(long)]
    c: Option<f64>,
    /// SVM: RBF width gamma.
    #[arg(long)]
    gamma: Option<f64>,
    /// Weight of feasible examples relative to infeasible ones (trades eps+ against eps-).
    #[arg(long, default_value_t = 1.0)]
    positive_weight: f64,
    /// SVM: pattern-search C and gamma first, on this many examples (3-fold), 0 to skip.
    #[arg(long, default_value_t = 0)]
    search: usize,
    /// Write the cross-validation report here (JSON).
    #[arg(long)]
    report: Option<PathBuf>,
    /// Name stored in the model file and shown in plan files and benchmarks (default: the model kind).
    #[arg(long)]
    name: Option<String>,
    /// nn-wall: the inclines the model is declared for, `LOW,HIGH` in degrees (default: the smallest range
    /// holding the labels' walls). Must hold every labels file's incline: a `clamber data --walls` sweep over
    /// 30-90 degrees has walls from 30.5 to 89.1 degrees and is declared for 30-90.
    #[arg(long, value_delimiter = ',', requires = "friction_range")]
    incline_range: Option<Vec<f64>>,
    /// nn-wall: the frictions the model is declared for, `LOW,HIGH` (as --incline-range).
    #[arg(long, value_delimiter = ',', requires = "incline_range")]
    friction_range: Option<Vec<f64>>,
    /// nn-robot: declare the model for the whole ranges of a `clamber data --robots` sweep (bodies within 20%
    /// of LEMUR IIb's, inclines 30-90 degrees, frictions 0.3-1.0) instead of the smallest ranges holding its
    /// labels; refused if a label's robot or wall lies outside them.
    #[arg(long)]
    sweep_ranges: bool,
}

/// Runs `clamber train`.
pub fn train(a: TrainArgs) -> Result<ExitCode, CliError> {
    let inputs = expand_labels(&a.labels).map_err(usage)?;
    let inputs: Vec<&std::path::Path> = inputs.iter().map(PathBuf::as_path).collect();
    crate::output::prepare("--out", &a.out, &inputs, &["json", "ron"])?;
    if let Some(r) = &a.report {
        let mut not = inputs.clone();
        not.push(a.out.as_path());
        crate::output::prepare("--report", r, &not, &["json"])?;
    }
    let spec = TrainSpec {
        folds: a.folds,
        max_examples: a.max_examples,
        epochs: a.epochs,
        hidden: a.hidden.clone(),
        learning_rate: a.learning_rate,
        c: a.c,
        gamma: a.gamma,
        positive_weight: a.positive_weight,
        search: a.search,
        name: a.name.clone(),
        walls: a.incline_range.clone().zip(a.friction_range.clone()),
        sweep_ranges: a.sweep_ranges,
        provenance: std::env::args().collect::<Vec<_>>().join(" "),
        ..TrainSpec::new(a.model.into(), a.seed)
    };
    // Checked before hours of training.
    spec.check().map_err(usage)?;
    let sets = LabelSets::load(&a.labels, a.model == Kind::NnRobot).map_err(usage)?;
    let trained = spec.train(&sets, &mut crate::progress::Lines::default()).map_err(usage)?;
    if let (Some(p), Some(ev)) = (&a.report, &trained.file.evaluation) {
        let text = serde_json::to_string_pretty(ev).map_err(|e| CliError::Usage(e.to_string()))?;
        crate::output::write(p, text.as_bytes())?;
    }
    trained.file.save_to(&a.out, crate::output::on_existing()).map_err(|e| CliError::Usage(e.to_string()))?;
    crate::say!("trained on {} examples in {:.1} s -> {}", trained.examples, trained.fit_s, a.out.display());
    Ok(ExitCode::SUCCESS)
}

/// Arguments of `clamber eval`.
#[derive(clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct EvalArgs {
    /// A shipped classifier (`nn-wall`, `nn`, `nn-large`, `svm`) or a model file (.json or .ron).
    #[arg(long)]
    model: PathBuf,
    /// Labels files or directories of them (JSON Lines); features are recomputed from the holds. With more
    /// than one file, each file gets a row of its own (with its wall), then the pooled scores.
    #[arg(long, num_args = 1.., required = true)]
    labels: Vec<PathBuf>,
    /// Write the scores and ROC curve here (JSON).
    #[arg(long)]
    json: Option<PathBuf>,
}

/// Runs `clamber eval`.
pub fn eval(a: EvalArgs) -> Result<ExitCode, CliError> {
    if let Some(p) = &a.json {
        let inputs = expand_labels(&a.labels).map_err(usage)?;
        let mut not: Vec<&std::path::Path> = inputs.iter().map(PathBuf::as_path).collect();
        not.push(a.model.as_path());
        crate::output::prepare("--json", p, &not, &["json"])?;
    }
    // A shipped name (`nn-wall`, `nn`, `nn-large`, `svm`) or a model file.
    let file = crate::load_classifier(&a.model.to_string_lossy())?;
    let sets = LabelSets::load(&a.labels, true).map_err(usage)?;
    let report = evaluate(&file, &sets);
    for w in &report.warnings {
        crate::tell!("warning: {w}");
    }
    for line in report.tables(&file, &a.model.display().to_string(), &sets) {
        crate::say!("{line}");
    }
    if let Some(p) = &a.json {
        let out = serde_json::json!({ "model": file.name, "labels": a.labels, "scores": report.pooled,
            "eval_ns": report.eval_ns, "per_file": report.per_file, "roc": report.roc });
        let text = serde_json::to_string_pretty(&out).map_err(|e| CliError::Usage(e.to_string()))?;
        crate::output::write(p, text.as_bytes())?;
    }
    Ok(ExitCode::SUCCESS)
}
