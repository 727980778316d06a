//! Training a classifier from labels: the model's hyper-parameters from a [`TrainSpec`], cross-validation,
//! the final fit on every example, and the model file (its robot, its walls, its evaluation), checked before
//! it is returned.

use super::label_sets::LabelSets;
use super::sweeps::wall_ranges;
use super::{PipelineError, Report};
use crate::dataset::{robot_sweep, sweep};
use crate::metrics::Scores;
use crate::model::MODEL_FORMAT;
use crate::{
    Body, BodyRange, Evaluation, FeatureMap, Input, MlpParams, ModelFile, ModelParams, SvmParams, Wall, WallRange,
    cross_validate, pattern_search,
};
use rand::SeedableRng;
use rand::seq::SliceRandom;
use std::time::Instant;

/// Which model to fit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ModelKind {
    /// clamber's network: 18 geometric inputs, two ReLU layers of 64.
    Nn,
    /// clamber's network with the wall as input, for labels from many walls.
    NnWall,
    /// clamber's network with the wall and the robot's body as inputs, for labels from many robots.
    NnRobot,
    /// The paper's network: 9 raw inputs, 100 tanh units.
    NnPaper,
    /// RBF SVM (SMO), Platt-scaled.
    Svm,
}

impl ModelKind {
    /// Every kind, in the order of [`name`](Self::name)'s list.
    pub const ALL: [ModelKind; 5] =
        [ModelKind::Nn, ModelKind::NnWall, ModelKind::NnRobot, ModelKind::NnPaper, ModelKind::Svm];

    /// The name model files get by default: `nn`, `nn-wall`, `nn-robot`, `nn-paper`, `svm`.
    pub fn name(self) -> &'static str {
        match self {
            ModelKind::Nn => "nn",
            ModelKind::NnWall => "nn-wall",
            ModelKind::NnRobot => "nn-robot",
            ModelKind::NnPaper => "nn-paper",
            ModelKind::Svm => "svm",
        }
    }

    /// Whether the model takes the wall as input.
    pub fn reads_wall(self) -> bool {
        matches!(self, ModelKind::NnWall | ModelKind::NnRobot)
    }
}

/// What to train, and how.
#[derive(Debug, Clone, PartialEq)]
pub struct TrainSpec {
    /// The model.
    pub kind: ModelKind,
    /// Cross-validation folds (0 to skip).
    pub folds: usize,
    /// At most this many examples (a seeded random subset).
    pub max_examples: Option<usize>,
    /// Seed of the subset, the folds and the initialisation.
    pub seed: u64,
    /// MLP: training epochs.
    pub epochs: Option<usize>,
    /// MLP: hidden layer widths.
    pub hidden: Option<Vec<usize>>,
    /// MLP: Adam step size.
    pub learning_rate: Option<f64>,
    /// SVM: penalty C.
    pub c: Option<f64>,
    /// SVM: RBF width gamma.
    pub gamma: Option<f64>,
    /// Weight of feasible examples relative to infeasible ones.
    pub positive_weight: f64,
    /// SVM: pattern-search C and gamma first, on this many examples (3-fold), 0 to skip.
    pub search: usize,
    /// The model file's name (default: the kind's).
    pub name: Option<String>,
    /// A wall-conditioned model's declared walls, `(inclines, frictions)` as `LOW,HIGH` (default: the smallest
    /// range holding the labels' walls).
    pub walls: Option<(Vec<f64>, Vec<f64>)>,
    /// A robot-conditioned model declared for the whole ranges of a robot sweep.
    pub sweep_ranges: bool,
    /// The command that made the model, stored in its file.
    pub provenance: String,
}

impl TrainSpec {
    /// A spec for `kind` with seed `seed` and the defaults of `clamber train` otherwise.
    pub fn new(kind: ModelKind, seed: u64) -> TrainSpec {
        TrainSpec {
            kind,
            folds: 5,
            max_examples: None,
            seed,
            epochs: None,
            hidden: None,
            learning_rate: None,
            c: None,
            gamma: None,
            positive_weight: 1.0,
            search: 0,
            name: None,
            walls: None,
            sweep_ranges: false,
            provenance: String::new(),
        }
    }

    /// Checks the options that do not need the labels.
    pub fn check(&self) -> Result<(), PipelineError> {
        let bad = |m: String| Err(PipelineError::Options(m));
        if !(self.positive_weight > 0.0 && self.positive_weight <= 1e6) {
            return bad(format!("--positive-weight must be in (0, 1e6], got {}", self.positive_weight));
        }
        for (flag, v) in [("--learning-rate", self.learning_rate), ("--c", self.c), ("--gamma", self.gamma)] {
            if let Some(v) = v
                && !(v > 0.0 && v <= 1e6)
            {
                return bad(format!("{flag} must be in (0, 1e6], got {v}"));
            }
        }
        if self.sweep_ranges && (self.kind != ModelKind::NnRobot || self.walls.is_some()) {
            return bad("--sweep-ranges declares the ranges of a robot sweep: use it with --model nn-robot and \
                        without --incline-range / --friction-range"
                .into());
        }
        if self.walls.is_some() && !self.kind.reads_wall() {
            return bad("--incline-range and --friction-range declare the walls of a wall-conditioned model: use \
                        them with --model nn-wall"
                .into());
        }
        if let Some((i, f)) = &self.walls {
            wall_ranges(i, f)?;
        }
        Ok(())
    }

    /// The hyper-parameters, checked; an SVM's C and gamma pattern-searched on `x` first when asked.
    fn params(&self, x: &[Input], y: &[bool], report: &mut dyn Report) -> Result<ModelParams, PipelineError> {
        let invalid = |e: crate::ParamError| PipelineError::Options(e.to_string());
        Ok(match self.kind {
            ModelKind::Svm => {
                let mut p =
                    SvmParams { seed: self.seed, positive_weight: self.positive_weight, ..SvmParams::default() };
                p.c = self.c.unwrap_or(p.c);
                p.gamma = self.gamma.unwrap_or(p.gamma);
                p.check().map_err(invalid)?;
                if self.search > 0 {
                    let n = self.search.min(x.len());
                    let t0 = Instant::now();
                    let r = pattern_search(&p, &x[..n], &y[..n], 3, 30);
                    report.say(&format!(
                        "pattern search on {n} examples: C = {:.4}, gamma = {:.4}, balanced accuracy {:.2}% ({} evaluations, {:.1} s)",
                        r.c,
                        r.gamma,
                        100.0 * r.score,
                        r.trace.len(),
                        t0.elapsed().as_secs_f64()
                    ));
                    (p.c, p.gamma) = (r.c, r.gamma);
                }
                ModelParams::Svm(p)
            }
            kind => {
                let mut p = if kind == ModelKind::NnPaper { MlpParams::paper() } else { MlpParams::default() };
                match kind {
                    ModelKind::NnWall => p.feature_map = FeatureMap::GeometricWall,
                    ModelKind::NnRobot => p.feature_map = FeatureMap::GeometricWallBody,
                    _ => {}
                }
                p.seed = self.seed;
                p.positive_weight = self.positive_weight;
                p.epochs = self.epochs.unwrap_or(p.epochs);
                if let Some(h) = &self.hidden {
                    p.hidden = h.clone();
                }
                p.learning_rate = self.learning_rate.unwrap_or(p.learning_rate);
                p.check().map_err(invalid)?;
                ModelParams::Mlp(p)
            }
        })
    }

    /// Trains on `sets`: cross-validation (its table reported), then the final fit on every example.
    pub fn train(&self, sets: &LabelSets, report: &mut dyn Report) -> Result<Trained, PipelineError> {
        self.check()?;
        let walls = sets.walls();
        let declared_walls = match (self.sweep_ranges, &self.walls) {
            (true, _) => declared_range(&walls, Some((&sweep::DEFAULT_INCLINES[..], &sweep::DEFAULT_FRICTIONS[..])))?,
            (false, Some((i, f))) => declared_range(&walls, Some((i, f)))?,
            (false, None) => declared_range(&walls, None)?,
        };
        let declared_bodies = if self.sweep_ranges {
            let r = robot_sweep::body_range();
            if let Some((p, h, _)) = sets.files.iter().find(|(_, h, _)| !r.outside(&Body::of(&h.robot)).is_empty()) {
                return Err(PipelineError::Labels(format!(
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
        if walls.len() > 1 && !self.kind.reads_wall() {
            return Err(PipelineError::Labels(format!(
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
        if let Some(n) = self.max_examples {
            let mut idx: Vec<usize> = (0..x.len()).collect();
            idx.shuffle(&mut rand_chacha::ChaCha8Rng::seed_from_u64(self.seed));
            idx.truncate(n);
            (x, y) = idx.iter().map(|&i| (sets.x[i], sets.y[i])).unzip();
        }
        let positives = y.iter().filter(|&&l| l).count();
        if positives == 0 || positives == y.len() {
            return Err(PipelineError::Labels(format!(
                "{}: all {} examples are {}; a classifier needs feasible and infeasible examples",
                sets.describe(),
                y.len(),
                if positives == 0 { "infeasible" } else { "feasible" }
            )));
        }
        let params = self.params(&x, &y, report)?;
        report.say(&format!(
            "{} examples ({:.1}% feasible) from {}",
            x.len(),
            100.0 * positives as f64 / y.len() as f64,
            sets.describe()
        ));
        let evaluation = if self.folds > 0 { Some(self.cross_validate(&params, &x, &y, report)?) } else { None };
        let t0 = Instant::now();
        report.begin(&format!("final fit on {} examples", x.len()));
        let model = params.fit(&x, &y).map_err(|e| PipelineError::Options(e.to_string()));
        report.end();
        let model = model?;
        let secs = t0.elapsed().as_secs_f64();
        if let crate::Model::Svm(s) = &model {
            report.say(&format!("final SVM: {} support vectors, {} SMO iterations", s.num_support(), s.iterations));
        }
        let range = if self.kind.reads_wall() { declared_walls } else { None };
        let middle =
            range.map(|r| r.middle()).unwrap_or(Wall { incline_deg: header.incline_deg, friction: header.friction });
        let (robot, robots) = match self.kind {
            ModelKind::NnRobot => {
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
            name: self.name.clone().unwrap_or_else(|| self.kind.name().into()),
            robot,
            robots,
            incline_deg: middle.incline_deg,
            friction: middle.friction,
            walls: range,
            evaluation,
            provenance: self.provenance.clone(),
            model,
        };
        // Training on data that is finite can still diverge: never return a model that cannot be loaded.
        file.validate().map_err(|e| {
            PipelineError::Model(format!(
                "training produced an unusable model ({e}); try a smaller --learning-rate or --positive-weight"
            ))
        })?;
        Ok(Trained { file, examples: x.len(), fit_s: secs })
    }

    fn cross_validate(
        &self,
        params: &ModelParams,
        x: &[Input],
        y: &[bool],
        report: &mut dyn Report,
    ) -> Result<Evaluation, PipelineError> {
        let t0 = Instant::now();
        report.begin(&format!("{}-fold cross-validation on {} examples", self.folds, x.len()));
        let ev = cross_validate(params, x, y, self.folds, self.seed).map_err(|e| PipelineError::Options(e.to_string()));
        report.end();
        let ev = ev?;
        report.say(&format!("{}-fold cross-validation ({:.1} s):", self.folds, t0.elapsed().as_secs_f64()));
        report.say("| fold | eps+ | eps- | accuracy | AUC | time per query |");
        report.say("|---|---|---|---|---|---|");
        for (k, s) in ev.per_fold.iter().enumerate() {
            report.say(&score_row(&k.to_string(), s, ev.eval_ns));
        }
        report.say(&score_row("pooled", &ev.pooled, ev.eval_ns));
        Ok(ev)
    }
}

/// A trained model.
#[derive(Debug, Clone)]
pub struct Trained {
    /// The model file, validated.
    pub file: ModelFile,
    /// Examples it was fitted on.
    pub examples: usize,
    /// Seconds of the final fit.
    pub fit_s: f64,
}

/// A row of a scores table: `| label | eps+ | eps- | accuracy | AUC | time per query |`.
pub(crate) fn score_row(label: &str, s: &Scores, ns: f64) -> String {
    format!(
        "| {label} | {:.2}% | {:.2}% | {:.2}% | {:.4} | {:.3} us |",
        100.0 * s.eps_plus,
        100.0 * s.eps_minus,
        100.0 * s.accuracy,
        s.auc,
        ns / 1000.0
    )
}

/// The walls a wall-conditioned model is declared for: `declared` (checked to hold every wall of the labels)
/// or the smallest range holding them.
fn declared_range(walls: &[Wall], declared: Option<(&[f64], &[f64])>) -> Result<Option<WallRange>, PipelineError> {
    let covering = WallRange::covering(walls.iter().copied());
    let Some((inc, fr)) = declared else { return Ok(covering) };
    let (incline_deg, friction) = wall_ranges(inc, fr)?;
    let r = WallRange { incline_deg, friction };
    let inside = |w: &Wall| {
        (r.incline_deg[0]..=r.incline_deg[1]).contains(&w.incline_deg)
            && (r.friction[0]..=r.friction[1]).contains(&w.friction)
    };
    if let Some(w) = walls.iter().find(|w| !inside(w)) {
        return Err(PipelineError::Labels(format!(
            "--incline-range / --friction-range: the labels have a wall outside the declared range ({w})"
        )));
    }
    Ok(Some(r))
}
