//! `clamber train`, `clamber eval` and `clamber learn`: classifiers of transition feasibility.

use crate::CliError;
use clamber::learn::dataset::{LabelRecord, LabelsHeader, read_labels};
use clamber::learn::metrics::{Scores, roc};
use clamber::learn::model::{MODEL_FORMAT, fixed_parts_differ, time_per_query};
use clamber::learn::{
    Body, BodyRange, Classifier, Encoder, Evaluation, FeatureMap, Input, MlpParams, ModelFile, ModelParams, SvmParams,
    Wall, WallRange, cross_validate, pattern_search,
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

/// The walls a wall-conditioned model is declared for: `declared` (checked to hold every wall of the labels)
/// or the smallest range holding them.
fn declared_range(walls: &[Wall], declared: Option<(&[f64], &[f64])>) -> Result<Option<WallRange>, CliError> {
    let covering = WallRange::covering(walls.iter().copied());
    let Some((inc, fr)) = declared else { return Ok(covering) };
    let (incline_deg, friction) = crate::data::wall_ranges(inc, fr)?;
    let r = WallRange { incline_deg, friction };
    let inside = |w: &Wall| {
        (r.incline_deg[0]..=r.incline_deg[1]).contains(&w.incline_deg)
            && (r.friction[0]..=r.friction[1]).contains(&w.friction)
    };
    if let Some(w) = walls.iter().find(|w| !inside(w)) {
        return Err(CliError::Usage(format!(
            "--incline-range / --friction-range: the labels have a wall outside the declared range ({w})"
        )));
    }
    Ok(Some(r))
}

fn features_of(records: &[LabelRecord], robot: &Robot, wall: Wall) -> Result<(Vec<Input>, Vec<bool>), CliError> {
    let enc = Encoder::new(robot).map_err(|e| CliError::Usage(e.to_string()))?;
    let body = Body::of(robot.spec());
    // Features are recomputed from the holds, so labels made elsewhere are scored on clamber's encoding.
    Ok(records.iter().map(|r| (Input { features: enc.encode(&r.transition()), wall, body }, r.label)).unzip())
}

fn load(path: &std::path::Path) -> Result<(LabelsHeader, Robot, Vec<LabelRecord>), CliError> {
    let (h, r) = read_labels(path).map_err(|e| CliError::Usage(e.to_string()))?;
    let robot = Robot::from_spec(h.robot.clone())?;
    if r.is_empty() {
        return Err(CliError::Usage(format!("{}: no labelled transitions", path.display())));
    }
    Ok((h, robot, r))
}

/// The labels files that `--labels` names: files as given, directories expanded to their `.jsonl` files
/// (sorted by name, so the order, and with it a seeded subset, does not depend on the file system).
fn expand_labels(paths: &[PathBuf]) -> Result<Vec<PathBuf>, CliError> {
    let mut out = Vec::new();
    for p in paths {
        if p.is_dir() {
            let rd = std::fs::read_dir(p).map_err(|e| CliError::Usage(format!("--labels {}: {e}", p.display())))?;
            let mut files: Vec<PathBuf> = rd
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|f| f.is_file() && f.extension().is_some_and(|x| x == "jsonl"))
                .collect();
            if files.is_empty() {
                return Err(CliError::Usage(format!("--labels {}: a directory with no .jsonl file", p.display())));
            }
            files.sort();
            out.extend(files);
        } else {
            out.push(p.clone());
        }
    }
    Ok(out)
}

/// Labels from one or more files: each file's records with its wall.
struct LabelSets {
    /// The files, each with its header and its examples' range in `x`.
    files: Vec<(PathBuf, LabelsHeader, std::ops::Range<usize>)>,
    x: Vec<Input>,
    y: Vec<bool>,
}

impl LabelSets {
    /// Reads every file; all must be for one robot, or, with `many_robots`, for robots that share the parts a
    /// robot-conditioned model holds fixed.
    fn load(paths: &[PathBuf], many_robots: bool) -> Result<LabelSets, CliError> {
        let paths = expand_labels(paths)?;
        let (mut files, mut x, mut y) = (Vec::new(), Vec::new(), Vec::new());
        let mut robot: Option<(Robot, PathBuf)> = None;
        for p in &paths {
            let (h, r, records) = load(p)?;
            if let Some((first, at)) = &robot {
                if !many_robots && first.spec() != r.spec() {
                    return Err(CliError::Usage(format!(
                        "--labels: {} is for robot `{}`, {} for `{}`; a classifier of one robot needs labels of \
                         one robot (a robot-conditioned one is --model nn-robot)",
                        p.display(),
                        r.name(),
                        at.display(),
                        first.name()
                    )));
                }
                if many_robots && let Some(what) = fixed_parts_differ(first.spec(), r.spec()).first() {
                    return Err(CliError::Usage(format!(
                        "--labels: robot `{}` ({}) differs from `{}` ({}) in its {what}, which a robot-conditioned \
                         model holds fixed",
                        r.name(),
                        p.display(),
                        first.name(),
                        at.display()
                    )));
                }
            }
            let wall = Wall { incline_deg: h.incline_deg, friction: h.friction };
            let (fx, fy) = features_of(&records, &r, wall)?;
            let at = x.len();
            x.extend(fx);
            y.extend(fy);
            files.push((p.clone(), h, at..x.len()));
            if robot.is_none() {
                robot = Some((r, p.clone()));
            }
        }
        if robot.is_none() {
            return Err(CliError::Usage("--labels: no labels files".into()));
        }
        Ok(LabelSets { files, x, y })
    }

    /// The walls of the files, each once, in file order.
    fn walls(&self) -> Vec<Wall> {
        let mut w: Vec<Wall> = Vec::new();
        for (_, h, _) in &self.files {
            let wall = Wall { incline_deg: h.incline_deg, friction: h.friction };
            if !w.contains(&wall) {
                w.push(wall);
            }
        }
        w
    }

    /// The robots' bodies, each once, in file order.
    fn bodies(&self) -> Vec<Body> {
        let mut out: Vec<Body> = Vec::new();
        for (_, h, _) in &self.files {
            let b = Body::of(&h.robot);
            if !out.contains(&b) {
                out.push(b);
            }
        }
        out
    }

    /// What to call the files in messages.
    fn describe(&self) -> String {
        match self.files.len() {
            1 => self.files[0].0.display().to_string(),
            n => format!("{n} labels files ({} walls, {} robots)", self.walls().len(), self.bodies().len()),
        }
    }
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
    let inputs = expand_labels(&a.labels)?;
    let inputs: Vec<&std::path::Path> = inputs.iter().map(PathBuf::as_path).collect();
    crate::output::prepare("--out", &a.out, &inputs, &["json", "ron"])?;
    if let Some(r) = &a.report {
        let mut not = inputs.clone();
        not.push(a.out.as_path());
        crate::output::prepare("--report", r, &not, &["json"])?;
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
    if a.sweep_ranges && (a.model != Kind::NnRobot || a.incline_range.is_some()) {
        return Err(CliError::Usage(
            "--sweep-ranges declares the ranges of a robot sweep: use it with --model nn-robot and without \
             --incline-range / --friction-range"
                .into(),
        ));
    }
    if a.incline_range.is_some() && !matches!(a.model, Kind::NnWall | Kind::NnRobot) {
        return Err(CliError::Usage(
            "--incline-range and --friction-range declare the walls of a wall-conditioned model: use them with \
             --model nn-wall"
                .into(),
        ));
    }
    if let (Some(i), Some(f)) = (&a.incline_range, &a.friction_range) {
        crate::data::wall_ranges(i, f)?;
    }
    let sets = LabelSets::load(&a.labels, a.model == Kind::NnRobot)?;
    let walls = sets.walls();
    // Checked before hours of training.
    let sweep_walls =
        (clamber::learn::dataset::sweep::DEFAULT_INCLINES, clamber::learn::dataset::sweep::DEFAULT_FRICTIONS);
    let declared = match a.sweep_ranges {
        true => declared_range(&walls, Some((&sweep_walls.0[..], &sweep_walls.1[..])))?,
        false => declared_range(&walls, a.incline_range.as_deref().zip(a.friction_range.as_deref()))?,
    };
    let declared_bodies = if a.sweep_ranges {
        let r = clamber::learn::dataset::robot_sweep::body_range();
        if let Some((p, h, _)) = sets.files.iter().find(|(_, h, _)| !r.outside(&Body::of(&h.robot)).is_empty()) {
            return Err(CliError::Usage(format!(
                "--sweep-ranges: {}: robot `{}` lies outside the sweep's ranges ({})",
                p.display(),
                h.robot.name,
                r.outside(&Body::of(&h.robot)).join(", ")
            )));
        }
        Some(r)
    } else {
        None
    };
    if walls.len() > 1 && !matches!(a.model, Kind::NnWall | Kind::NnRobot) {
        return Err(CliError::Usage(format!(
            "--labels: {} come from {} walls (e.g. {} and {}); a model of one wall cannot use them: train a \
             wall-conditioned model with --model nn-wall, or give labels of one wall",
            sets.describe(),
            walls.len(),
            walls[0],
            walls[1]
        )));
    }
    let header = sets.files[0].1.clone();
    let (mut x, mut y) = (sets.x.clone(), sets.y.clone());
    if let Some(n) = a.max_examples {
        let mut idx: Vec<usize> = (0..x.len()).collect();
        idx.shuffle(&mut rand_chacha::ChaCha8Rng::seed_from_u64(a.seed));
        idx.truncate(n);
        (x, y) = idx.iter().map(|&i| (sets.x[i], sets.y[i])).unzip();
    }
    let positives = y.iter().filter(|&&l| l).count();
    if positives == 0 || positives == y.len() {
        return Err(CliError::Usage(format!(
            "{}: all {} examples are {}; a classifier needs feasible and infeasible examples",
            sets.describe(),
            y.len(),
            if positives == 0 { "infeasible" } else { "feasible" }
        )));
    }
    let mut params = match a.model {
        Kind::Nn | Kind::NnWall | Kind::NnRobot | Kind::NnPaper => {
            let mut p = if a.model == Kind::NnPaper { MlpParams::paper() } else { MlpParams::default() };
            match a.model {
                Kind::NnWall => p.feature_map = FeatureMap::GeometricWall,
                Kind::NnRobot => p.feature_map = FeatureMap::GeometricWallBody,
                _ => {}
            }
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
        sets.describe()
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
        Kind::NnWall => "nn-wall",
        Kind::NnRobot => "nn-robot",
        Kind::NnPaper => "nn-paper",
        Kind::Svm => "svm",
    };
    let name = a.name.as_deref().unwrap_or(kind);
    let range = match a.model {
        Kind::NnWall | Kind::NnRobot => declared,
        _ => None,
    };
    let middle =
        range.map(|r| r.middle()).unwrap_or(Wall { incline_deg: header.incline_deg, friction: header.friction });
    let (robot, robots) = match a.model {
        Kind::NnRobot => {
            let bodies = sets.bodies();
            let r = declared_bodies.or_else(|| BodyRange::covering(bodies.iter().copied()));
            // The robot template: the fixed parts every robot shares, and the middle of the body ranges.
            let mut robot = header.robot.clone();
            if let Some(r) = &r {
                let m = r.middle();
                robot.name = format!("{} robots", bodies.len());
                robot.chassis_radius = m.chassis_radius;
                robot.link_lengths = m.link_lengths;
                robot.chassis_mass = m.chassis_mass;
                robot.link_mass = m.link_mass;
                robot.torque_limits = Some(m.torque_limits);
            }
            (robot, r)
        }
        _ => (header.robot.clone(), None),
    };
    let file = ModelFile {
        format: MODEL_FORMAT.into(),
        name: name.into(),
        robot,
        robots,
        incline_deg: middle.incline_deg,
        friction: middle.friction,
        walls: range,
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
    file.save_to(&a.out, crate::output::on_existing()).map_err(|e| CliError::Usage(e.to_string()))?;
    crate::say!("trained on {} examples in {secs:.1} s -> {}", x.len(), a.out.display());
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
        let inputs = expand_labels(&a.labels)?;
        let mut not: Vec<&std::path::Path> = inputs.iter().map(PathBuf::as_path).collect();
        not.push(a.model.as_path());
        crate::output::prepare("--json", p, &not, &["json"])?;
    }
    // A shipped name (`nn-wall`, `nn`, `nn-large`, `svm`) or a model file.
    let file = crate::load_classifier(&a.model.to_string_lossy())?;
    let sets = LabelSets::load(&a.labels, true)?;
    for (p, h, _) in &sets.files {
        if let Err(e) = file.serves(&h.robot) {
            crate::tell!("warning: {}: {e}", p.display());
        } else if let Some(m) = file.robot_mismatch(&h.robot) {
            crate::tell!("warning: {}: {m}", p.display());
        }
    }
    for (p, h, _) in &sets.files {
        let wall = Wall { incline_deg: h.incline_deg, friction: h.friction };
        let outside = match &file.walls {
            Some(r) => !r.contains(&wall),
            None => wall != Wall { incline_deg: file.incline_deg, friction: file.friction },
        };
        if outside {
            crate::tell!("warning: {}: its wall ({wall}) is not one the model was trained for", p.display());
        }
    }
    let (x, y) = (&sets.x, &sets.y);
    // A wall-conditioned model is timed as planners use it: specialised to a wall.
    let probs: Vec<f64> = x.iter().map(|f| file.model.probability(f)).collect();
    let s = Scores::compute(&probs, y, 0.5);
    let sample: Vec<Input> = x.iter().take(5000).copied().collect();
    let ns = time_per_query(&file.model.specialise(&sample[0].wall, &sample[0].body), &sample);
    crate::say!(
        "model {} ({}) on {} ({} examples, {:.1}% feasible)",
        a.model.display(),
        file.name,
        sets.describe(),
        x.len(),
        100.0 * (s.positives as f64) / x.len() as f64
    );
    let mut per_file = Vec::new();
    if sets.files.len() > 1 {
        crate::say!("| labels | robot | incline (deg) | friction | examples | eps+ | eps- | accuracy | AUC |");
        crate::say!("|---|---|---|---|---|---|---|---|---|");
        for (p, h, r) in &sets.files {
            let fs = Scores::compute(&probs[r.clone()], &y[r.clone()], 0.5);
            crate::say!(
                "| {} | {} | {} | {} | {} | {:.2}% | {:.2}% | {:.2}% | {:.4} |",
                p.file_name().map(|n| n.to_string_lossy()).unwrap_or_default(),
                h.robot.name,
                h.incline_deg,
                h.friction,
                r.len(),
                100.0 * fs.eps_plus,
                100.0 * fs.eps_minus,
                100.0 * fs.accuracy,
                fs.auc
            );
            per_file.push(serde_json::json!({ "labels": p, "incline_deg": h.incline_deg, "friction": h.friction,
                "scores": fs }));
        }
        crate::say!("");
    }
    crate::say!("| model | eps+ | eps- | accuracy | AUC | time per query |");
    crate::say!("|---|---|---|---|---|---|");
    print_scores(&file.name, &s, ns);
    if let Some(p) = &a.json {
        let out = serde_json::json!({ "model": file.name, "labels": a.labels, "scores": s, "eval_ns": ns,
            "per_file": per_file, "roc": roc(&probs, y, 50) });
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
    if let Some(n) = a.walls
        && !(1..=10_000).contains(&n)
    {
        return Err(CliError::Usage(format!("--walls must be in 1..=10000, got {n}")));
    }
    crate::data::wall_ranges(&a.incline_range, &a.friction_range)?;
    let labels = match a.walls {
        None => work.join(format!(
            "labels-{key}-n{}-s{}-{:.1}deg-mu{:.2}-b{}.jsonl",
            a.count, a.seed, a.incline, a.friction, a.budget
        )),
        Some(n) => work.join(format!(
            "labels-{key}-n{}-s{}-walls{n}-{}-{}deg-mu{}-{}-b{}",
            a.count, a.seed, a.incline_range[0], a.incline_range[1], a.friction_range[0], a.friction_range[1], a.budget
        )),
    };
    // 1. Labels: made once, resumed when a run was interrupted, reused when complete.
    let t_label = Instant::now();
    let complete = |labels: &std::path::Path| match a.walls {
        None => labels.is_file(),
        Some(n) => (0..n).all(|k| {
            let f = crate::data::wall_file(labels, k);
            f.is_file() && !crate::data::partial_path(&f).exists()
        }),
    };
    if complete(&labels) {
        crate::say!("1/3 labels: reusing {}", labels.display());
    } else {
        crate::say!("1/3 labels: {} transitions -> {}", a.count, labels.display());
        let mut args = crate::data::Args::new(
            Some(a.robot.clone()),
            a.count,
            a.seed,
            a.budget,
            a.incline,
            a.friction,
            labels.clone(),
        );
        let resume = match a.walls {
            None => crate::data::partial_path(&labels).is_file(),
            Some(n) => {
                // `--count` is the whole budget: spread over the walls.
                args = args.sweep(n, a.count.div_ceil(n), &a.incline_range, &a.friction_range);
                labels.is_dir()
            }
        };
        let code = crate::data::run(args.resuming(resume, a.time_limit))?;
        if !complete(&labels) {
            crate::say!("labelling stopped before the end; run the same `clamber learn` command to resume it");
            return Ok(code);
        }
    }
    let label_s = t_label.elapsed().as_secs_f64();
    // 2. Train: clamber's network, cross-validated, then fitted on everything.
    let sets = LabelSets::load(std::slice::from_ref(&labels), false)?;
    let header = sets.files[0].1.clone();
    let (x, y) = (&sets.x, &sets.y);
    let positives = y.iter().filter(|&&l| l).count();
    if positives == 0 || positives == y.len() {
        return Err(CliError::Usage(format!(
            "the {} labels are all {}: this robot and physics give no classifier to learn",
            y.len(),
            if positives == 0 { "infeasible" } else { "feasible" }
        )));
    }
    let mut mlp = MlpParams { seed: a.seed, ..MlpParams::default() };
    if a.walls.is_some() {
        mlp.feature_map = FeatureMap::GeometricWall;
    }
    let params = ModelParams::Mlp(mlp);
    let t_train = Instant::now();
    crate::say!("2/3 training: {}-fold cross-validation, then the final fit, on {} examples", a.folds, x.len());
    let spin = crate::progress::spinner("cross-validation");
    let ev = cross_validate(&params, x, y, a.folds, a.seed).map_err(|e| CliError::Usage(e.to_string()));
    spin.finish_and_clear();
    let ev = ev?;
    let spin = crate::progress::spinner("final fit");
    let model = params.fit(x, y).map_err(|e| CliError::Usage(e.to_string()));
    spin.finish_and_clear();
    let model = model?;
    let train_s = t_train.elapsed().as_secs_f64();
    let slug: String =
        robot.name().chars().map(|c| if c.is_ascii_alphanumeric() { c.to_ascii_lowercase() } else { '-' }).collect();
    let walls = match a.walls {
        Some(_) => declared_range(&sets.walls(), Some((&a.incline_range, &a.friction_range)))?,
        None => None,
    };
    let middle =
        walls.map(|r| r.middle()).unwrap_or(Wall { incline_deg: header.incline_deg, friction: header.friction });
    let file = ModelFile {
        format: MODEL_FORMAT.into(),
        name: format!("nn-{}{}", if walls.is_some() { "wall-" } else { "" }, slug.trim_matches('-')),
        robot: header.robot.clone(),
        incline_deg: middle.incline_deg,
        friction: middle.friction,
        walls,
        robots: None,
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
        file.save_to(out, crate::output::on_existing()).map_err(|e| CliError::Usage(e.to_string()))?;
        crate::say!("written to {}", out.display());
    }
    if !a.no_register {
        let path = clamber::learn::registry::register(&file).map_err(|e| CliError::Usage(e.to_string()))?;
        crate::say!("registered: {} (clamber plan uses it for robot `{}`)", path.display(), robot.name());
    }
    crate::say!("done in {:.1} s (labelling {label_s:.1} s, training {train_s:.1} s)", t0.elapsed().as_secs_f64());
    Ok(ExitCode::SUCCESS)
}
