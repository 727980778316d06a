//! `clamber train`, `clamber eval` and `clamber learn`: classifiers of transition feasibility.

use crate::CliError;
use clamber::learn::dataset::{LabelRecord, LabelsHeader, read_labels};
use clamber::learn::metrics::{Scores, roc};
use clamber::learn::model::{MODEL_FORMAT, time_per_query};
use clamber::learn::{
    Classifier, Encoder, Evaluation, Features, MlpParams, ModelFile, ModelParams, SvmParams, cross_validate,
    pattern_search,
};
use clamber::model::Robot;
use rand::SeedableRng;
use rand::seq::SliceRandom;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

/// Which model `clamber train` fits.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Kind {
    /// clamber's network: 18 geometric inputs, two ReLU layers of 64.
    Nn,
    /// The paper's network: 9 raw inputs, 100 tanh units.
    NnPaper,
    /// RBF SVM (SMO), Platt-scaled.
    Svm,
}

/// Arguments of `clamber train`.
#[derive(clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct TrainArgs {
    /// Labels file (JSON Lines, from `clamber data`).
    #[arg(long)]
    labels: PathBuf,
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
}

fn features_of(records: &[LabelRecord], robot: &Robot) -> Result<(Vec<Features>, Vec<bool>), CliError> {
    let enc = Encoder::new(robot).map_err(|e| CliError::Usage(e.to_string()))?;
    // Features are recomputed from the holds, so labels made elsewhere are scored on clamber's encoding.
    Ok(records.iter().map(|r| (enc.encode(&r.transition()), r.label)).unzip())
}

fn load(path: &std::path::Path) -> Result<(LabelsHeader, Robot, Vec<LabelRecord>), CliError> {
    let (h, r) = read_labels(path).map_err(|e| CliError::Usage(e.to_string()))?;
    let robot = Robot::from_spec(h.robot.clone())?;
    if r.is_empty() {
        return Err(CliError::Usage(format!("{}: no labelled transitions", path.display())));
    }
    Ok((h, robot, r))
}

fn print_scores(label: &str, s: &Scores, ns: f64) {
    crate::say!(
        "| {label} | {:.2}% | {:.2}% | {:.2}% | {:.4} | {:.3} us |",
        100.0 * s.eps_plus,
        100.0 * s.eps_minus,
        100.0 * s.accuracy,
        s.auc,
        ns / 1000.0
    );
}

/// Runs `clamber train`.
pub fn train(a: TrainArgs) -> Result<ExitCode, CliError> {
    crate::output::prepare("--out", &a.out, &[a.labels.as_path()], &["json", "ron"])?;
    if let Some(r) = &a.report {
        crate::output::prepare("--report", r, &[a.labels.as_path(), a.out.as_path()], &["json"])?;
    }
    if !(a.positive_weight > 0.0 && a.positive_weight <= 1e6) {
        return Err(CliError::Usage(format!("--positive-weight must be in (0, 1e6], got {}", a.positive_weight)));
    }
    for (flag, v) in [("--learning-rate", a.learning_rate), ("--c", a.c), ("--gamma", a.gamma)] {
        if let Some(v) = v
            && !(v > 0.0 && v <= 1e6)
        {
            return Err(CliError::Usage(format!("{flag} must be in (0, 1e6], got {v}")));
        }
    }
    let (header, robot, mut records) = load(&a.labels)?;
    if let Some(n) = a.max_examples {
        records.shuffle(&mut rand_chacha::ChaCha8Rng::seed_from_u64(a.seed));
        records.truncate(n);
    }
    let (x, y) = features_of(&records, &robot)?;
    let positives = y.iter().filter(|&&l| l).count();
    if positives == 0 || positives == y.len() {
        return Err(CliError::Usage(format!(
            "{}: all {} examples are {}; a classifier needs feasible and infeasible examples",
            a.labels.display(),
            y.len(),
            if positives == 0 { "infeasible" } else { "feasible" }
        )));
    }
    let mut params = match a.model {
        Kind::Nn | Kind::NnPaper => {
            let mut p = if a.model == Kind::Nn { MlpParams::default() } else { MlpParams::paper() };
            p.seed = a.seed;
            p.positive_weight = a.positive_weight;
            if let Some(e) = a.epochs {
                p.epochs = e;
            }
            if let Some(h) = &a.hidden {
                p.hidden = h.clone();
            }
            if let Some(lr) = a.learning_rate {
                p.learning_rate = lr;
            }
            p.check().map_err(|e| CliError::Usage(e.to_string()))?;
            ModelParams::Mlp(p)
        }
        Kind::Svm => {
            let mut p = SvmParams { seed: a.seed, positive_weight: a.positive_weight, ..SvmParams::default() };
            if let Some(c) = a.c {
                p.c = c;
            }
            if let Some(g) = a.gamma {
                p.gamma = g;
            }
            p.check().map_err(|e| CliError::Usage(e.to_string()))?;
            if a.search > 0 {
                let n = a.search.min(x.len());
                let t0 = Instant::now();
                let r = pattern_search(&p, &x[..n], &y[..n], 3, 30);
                crate::say!(
                    "pattern search on {n} examples: C = {:.4}, gamma = {:.4}, balanced accuracy {:.2}% ({} evaluations, {:.1} s)",
                    r.c,
                    r.gamma,
                    100.0 * r.score,
                    r.trace.len(),
                    t0.elapsed().as_secs_f64()
                );
                p.c = r.c;
                p.gamma = r.gamma;
            }
            ModelParams::Svm(p)
        }
    };
    crate::say!(
        "{} examples ({:.1}% feasible) from {}",
        x.len(),
        100.0 * y.iter().filter(|&&l| l).count() as f64 / y.len() as f64,
        a.labels.display()
    );
    let evaluation: Option<Evaluation> = if a.folds > 0 {
        let t0 = Instant::now();
        let spin = crate::progress::spinner(&format!("{}-fold cross-validation on {} examples", a.folds, x.len()));
        let ev = cross_validate(&params, &x, &y, a.folds, a.seed).map_err(|e| CliError::Usage(e.to_string()))?;
        spin.finish_and_clear();
        crate::say!("{}-fold cross-validation ({:.1} s):", a.folds, t0.elapsed().as_secs_f64());
        crate::say!("| fold | eps+ | eps- | accuracy | AUC | time per query |");
        crate::say!("|---|---|---|---|---|---|");
        for (k, s) in ev.per_fold.iter().enumerate() {
            print_scores(&k.to_string(), s, ev.eval_ns);
        }
        print_scores("pooled", &ev.pooled, ev.eval_ns);
        if let Some(p) = &a.report {
            let text = serde_json::to_string_pretty(&ev).map_err(|e| CliError::Usage(e.to_string()))?;
            crate::output::write(p, text.as_bytes())?;
        }
        Some(ev)
    } else {
        None
    };
    let t0 = Instant::now();
    let spin = crate::progress::spinner(&format!("final fit on {} examples", x.len()));
    let model = params.fit(&x, &y).map_err(|e| CliError::Usage(e.to_string()))?;
    spin.finish_and_clear();
    let secs = t0.elapsed().as_secs_f64();
    if let (ModelParams::Svm(_), clamber::learn::Model::Svm(s)) = (&mut params, &model) {
        crate::say!("final SVM: {} support vectors, {} SMO iterations", s.num_support(), s.iterations);
    }
    let kind = match a.model {
        Kind::Nn => "nn",
        Kind::NnPaper => "nn-paper",
        Kind::Svm => "svm",
    };
    let name = a.name.as_deref().unwrap_or(kind);
    let file = ModelFile {
        format: MODEL_FORMAT.into(),
        name: name.into(),
        robot: header.robot.clone(),
        incline_deg: header.incline_deg,
        friction: header.friction,
        evaluation,
        provenance: std::env::args().collect::<Vec<_>>().join(" "),
        model,
    };
    // Training on data that is finite can still diverge: never write a model that cannot be loaded.
    file.validate().map_err(|e| {
        CliError::Usage(format!(
            "training produced an unusable model ({e}); try a smaller --learning-rate or --positive-weight"
        ))
    })?;
    file.save(&a.out).map_err(|e| CliError::Usage(e.to_string()))?;
    crate::say!("trained on {} examples in {secs:.1} s -> {}", x.len(), a.out.display());
    Ok(ExitCode::SUCCESS)
}

/// Arguments of `clamber eval`.
#[derive(clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct EvalArgs {
    /// A shipped classifier (`nn`, `nn-large`, `svm`) or a model file (.json or .ron).
    #[arg(long)]
    model: PathBuf,
    /// Labels file (JSON Lines); features are recomputed from the holds.
    #[arg(long)]
    labels: PathBuf,
    /// Write the scores and ROC curve here (JSON).
    #[arg(long)]
    json: Option<PathBuf>,
}

/// Runs `clamber eval`.
pub fn eval(a: EvalArgs) -> Result<ExitCode, CliError> {
    if let Some(p) = &a.json {
        crate::output::prepare("--json", p, &[a.model.as_path(), a.labels.as_path()], &["json"])?;
    }
    // A shipped name (`nn`, `nn-large`, `svm`) or a model file.
    let file = crate::plan::load_classifier(&a.model.to_string_lossy())?;
    let (header, robot, records) = load(&a.labels)?;
    if header.robot != file.robot || header.incline_deg != file.incline_deg || header.friction != file.friction {
        eprintln!("warning: the labels were made for another robot, incline or friction than the model");
    }
    let (x, y) = features_of(&records, &robot)?;
    let probs: Vec<f64> = x.iter().map(|f| file.model.probability(f)).collect();
    let s = Scores::compute(&probs, &y, 0.5);
    let sample: Vec<Features> = x.iter().take(5000).copied().collect();
    let ns = time_per_query(&file.model, &sample);
    crate::say!(
        "model {} ({}) on {} ({} examples, {:.1}% feasible)",
        a.model.display(),
        file.name,
        a.labels.display(),
        x.len(),
        100.0 * (s.positives as f64) / x.len() as f64
    );
    crate::say!("| model | eps+ | eps- | accuracy | AUC | time per query |");
    crate::say!("|---|---|---|---|---|---|");
    print_scores(&file.name, &s, ns);
    if let Some(p) = &a.json {
        let out = serde_json::json!({ "model": file.name, "labels": a.labels, "scores": s, "eval_ns": ns,
            "roc": roc(&probs, &y, 50) });
        let text = serde_json::to_string_pretty(&out).map_err(|e| CliError::Usage(e.to_string()))?;
        crate::output::write(p, text.as_bytes())?;
    }
    Ok(ExitCode::SUCCESS)
}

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
    Encoder::new(&robot).map_err(|e| CliError::Usage(format!("{}: {e}", a.robot.display())))?;
    if a.no_register && a.out.is_none() {
        return Err(CliError::Usage("--no-register needs --out: the model would go nowhere".into()));
    }
    if let Some(out) = &a.out {
        crate::output::prepare("--out", out, &[a.robot.as_path()], &["json"])?;
    }
    let registry = clamber::learn::registry::dir();
    let work = match (&a.work_dir, &registry) {
        (Some(w), _) => w.clone(),
        (None, Some(r)) => r.join("work"),
        (None, None) => return Err(CliError::Usage("no home directory: give --work-dir".into())),
    };
    std::fs::create_dir_all(&work).map_err(|e| CliError::Usage(format!("{}: {e}", work.display())))?;
    let key = clamber::learn::registry::robot_key(robot.spec());
    let labels = work.join(format!(
        "labels-{key}-n{}-s{}-{:.1}deg-mu{:.2}-b{}.jsonl",
        a.count, a.seed, a.incline, a.friction, a.budget
    ));
    // 1. Labels: made once, resumed when a run was interrupted, reused when complete.
    let t_label = Instant::now();
    if labels.is_file() {
        crate::say!("1/3 labels: reusing {}", labels.display());
    } else {
        let partial = crate::data::partial_path(&labels);
        crate::say!("1/3 labels: {} transitions -> {}", a.count, labels.display());
        let args = crate::data::Args::new(
            Some(a.robot.clone()),
            a.count,
            a.seed,
            a.budget,
            a.incline,
            a.friction,
            labels.clone(),
        )
        .resuming(partial.is_file(), a.time_limit);
        let code = crate::data::run(args)?;
        if !labels.is_file() {
            crate::say!("labelling stopped before the end; run the same `clamber learn` command to resume it");
            return Ok(code);
        }
    }
    let label_s = t_label.elapsed().as_secs_f64();
    // 2. Train: clamber's network, cross-validated, then fitted on everything.
    let (header, robot, records) = load(&labels)?;
    let (x, y) = features_of(&records, &robot)?;
    let positives = y.iter().filter(|&&l| l).count();
    if positives == 0 || positives == y.len() {
        return Err(CliError::Usage(format!(
            "the {} labels are all {}: this robot and physics give no classifier to learn",
            y.len(),
            if positives == 0 { "infeasible" } else { "feasible" }
        )));
    }
    let params = ModelParams::Mlp(MlpParams { seed: a.seed, ..MlpParams::default() });
    let t_train = Instant::now();
    crate::say!("2/3 training: {}-fold cross-validation, then the final fit, on {} examples", a.folds, x.len());
    let spin = crate::progress::spinner("cross-validation");
    let ev = cross_validate(&params, &x, &y, a.folds, a.seed).map_err(|e| CliError::Usage(e.to_string()));
    spin.finish_and_clear();
    let ev = ev?;
    let spin = crate::progress::spinner("final fit");
    let model = params.fit(&x, &y).map_err(|e| CliError::Usage(e.to_string()));
    spin.finish_and_clear();
    let model = model?;
    let train_s = t_train.elapsed().as_secs_f64();
    let slug: String =
        robot.name().chars().map(|c| if c.is_ascii_alphanumeric() { c.to_ascii_lowercase() } else { '-' }).collect();
    let file = ModelFile {
        format: MODEL_FORMAT.into(),
        name: format!("nn-{}", slug.trim_matches('-')),
        robot: header.robot.clone(),
        incline_deg: header.incline_deg,
        friction: header.friction,
        evaluation: Some(ev.clone()),
        provenance: std::env::args().collect::<Vec<_>>().join(" "),
        model,
    };
    file.validate().map_err(|e| CliError::Usage(format!("training produced an unusable model ({e})")))?;
    // 3. Register (and write).
    crate::say!(
        "3/3 model `{}`: eps+ {:.2}%, eps- {:.2}%, accuracy {:.2}%, AUC {:.4} ({}-fold), {:.2} us per query",
        file.name,
        100.0 * ev.pooled.eps_plus,
        100.0 * ev.pooled.eps_minus,
        100.0 * ev.pooled.accuracy,
        ev.pooled.auc,
        a.folds,
        ev.eval_ns / 1000.0
    );
    if let Some(out) = &a.out {
        file.save(out).map_err(|e| CliError::Usage(e.to_string()))?;
        crate::say!("written to {}", out.display());
    }
    if !a.no_register {
        let path = clamber::learn::registry::register(&file).map_err(|e| CliError::Usage(e.to_string()))?;
        crate::say!("registered: {} (clamber plan uses it for robot `{}`)", path.display(), robot.name());
    }
    crate::say!("done in {:.1} s (labelling {label_s:.1} s, training {train_s:.1} s)", t0.elapsed().as_secs_f64());
    Ok(ExitCode::SUCCESS)
}
