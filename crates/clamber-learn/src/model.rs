//! Trained models behind one [`Classifier`] trait, their files, and cross-validation.

use crate::encoding::{Encoder, Transition};
use crate::features::{Body, Input, Wall};
use crate::metrics::Scores;
use crate::mlp::{Mlp, MlpParams, ParamError};
use crate::svm::{Svm, SvmParams};
use clamber_model::RobotSpec;
use rand::SeedableRng;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::path::Path;
use std::time::Instant;

/// Predicts whether a transition is non-empty.
pub trait Classifier {
    /// Probability that the transition with canonical features `x.features`, on the wall `x.wall`, is
    /// non-empty.
    fn probability(&self, x: &Input) -> f64;
    /// The label: probability at least 0.5.
    fn predict(&self, f: &Input) -> bool {
        self.probability(f) >= 0.5
    }
}

/// A trained model of either kind.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Model {
    /// A neural network.
    Mlp(Mlp),
    /// A support vector machine.
    Svm(Svm),
}

impl Classifier for Model {
    #[inline]
    fn probability(&self, f: &Input) -> f64 {
        match self {
            Model::Mlp(m) => m.probability(f),
            Model::Svm(m) => m.probability(f),
        }
    }
}

/// Hyper-parameters of either kind of model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum ModelParams {
    /// Train an MLP.
    Mlp(MlpParams),
    /// Train an SVM.
    Svm(SvmParams),
}

impl Model {
    /// Whether the model reads the wall (trained over a range of walls, [`crate::FeatureMap::GeometricWall`]).
    pub fn reads_wall(&self) -> bool {
        match self {
            Model::Mlp(m) => m.pre.map.reads_wall(),
            Model::Svm(m) => m.pre.map.reads_wall(),
        }
    }

    /// Whether the model reads the robot's body (trained over a range of robots,
    /// [`crate::FeatureMap::GeometricWallBody`]).
    pub fn reads_body(&self) -> bool {
        match self {
            Model::Mlp(m) => m.pre.map.reads_body(),
            Model::Svm(m) => m.pre.map.reads_body(),
        }
    }

    /// The model specialised to one wall and robot, for a planner: a conditioned network has them folded
    /// into its first layer ([`Mlp::specialise`]), so it answers as fast as one of a single wall. Other models
    /// are returned as they are.
    pub fn specialise(&self, wall: &Wall, body: &Body) -> Model {
        match self {
            Model::Mlp(m) => Model::Mlp(m.specialise(wall, body)),
            Model::Svm(_) => self.clone(),
        }
    }
}

impl ModelParams {
    /// Trains a model on `data`.
    pub fn fit(&self, data: &[Input], labels: &[bool]) -> Result<Model, ParamError> {
        Ok(match self {
            ModelParams::Mlp(p) => Model::Mlp(Mlp::fit(p, data, labels)?),
            ModelParams::Svm(p) => Model::Svm(Svm::fit(p, data, labels)?),
        })
    }
}

/// The format tag of model files.
pub const MODEL_FORMAT: &str = "clamber-model/1";

/// A model with what planners need to use it: the conditions it was trained for and its measured accuracies.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModelFile {
    /// `clamber-model/1`.
    pub format: String,
    /// A short name, e.g. `nn` or `svm`.
    pub name: String,
    /// The robot it was trained for.
    pub robot: RobotSpec,
    /// Wall incline (degrees) of the training labels.
    pub incline_deg: f64,
    /// Friction of the training labels.
    pub friction: f64,
    /// For a wall-conditioned model (trained on labels from many walls, with the wall as an input): the range
    /// of walls its labels covered. `incline_deg` and `friction` are then the middle of the range. Absent
    /// for a model of one wall.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub walls: Option<WallRange>,
    /// For a robot-conditioned model (trained on labels of many robots, with the body as an input): the
    /// range of bodies its labels covered. `robot` then gives the parts every robot it serves shares (hip
    /// angles, link radius, joint limits) and the middle of the ranges. Absent for a model of one robot.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub robots: Option<BodyRange>,
    /// Cross-validated figures, when measured.
    pub evaluation: Option<Evaluation>,
    /// How it was made (the command line), for rebuilding it.
    pub provenance: String,
    /// The model.
    pub model: Model,
}

/// The walls a wall-conditioned model was trained on: closed ranges of incline and friction.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct WallRange {
    /// Lowest and highest incline (degrees).
    pub incline_deg: [f64; 2],
    /// Lowest and highest friction coefficient.
    pub friction: [f64; 2],
}

impl WallRange {
    /// The smallest range holding every wall of `walls` (`None` when there are none).
    pub fn covering(walls: impl IntoIterator<Item = Wall>) -> Option<WallRange> {
        walls.into_iter().fold(None, |r: Option<WallRange>, w| {
            Some(match r {
                None => WallRange { incline_deg: [w.incline_deg; 2], friction: [w.friction; 2] },
                Some(r) => WallRange {
                    incline_deg: [r.incline_deg[0].min(w.incline_deg), r.incline_deg[1].max(w.incline_deg)],
                    friction: [r.friction[0].min(w.friction), r.friction[1].max(w.friction)],
                },
            })
        })
    }

    /// Whether `wall` lies in the range, with a margin of 0.5 degrees and 0.01.
    pub fn contains(&self, wall: &Wall) -> bool {
        (self.incline_deg[0] - 0.5..=self.incline_deg[1] + 0.5).contains(&wall.incline_deg)
            && (self.friction[0] - 0.01..=self.friction[1] + 0.01).contains(&wall.friction)
    }

    /// The middle of the range.
    pub fn middle(&self) -> Wall {
        Wall {
            incline_deg: 0.5 * (self.incline_deg[0] + self.incline_deg[1]),
            friction: 0.5 * (self.friction[0] + self.friction[1]),
        }
    }
}

/// The robots a robot-conditioned model was trained on: closed ranges of each body parameter.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BodyRange {
    /// Chassis radius (m).
    pub chassis_radius: [f64; 2],
    /// `L1` and `L2` (m).
    pub link_lengths: [[f64; 2]; 2],
    /// Chassis mass (kg).
    pub chassis_mass: [f64; 2],
    /// Mass of each link (kg).
    pub link_mass: [f64; 2],
    /// Hip and elbow torque limits (N m).
    pub torque_limits: [[f64; 2]; 2],
}

impl BodyRange {
    fn ranges(&self) -> [(&'static str, [f64; 2]); 7] {
        [
            ("chassis_radius", self.chassis_radius),
            ("link_lengths[0]", self.link_lengths[0]),
            ("link_lengths[1]", self.link_lengths[1]),
            ("chassis_mass", self.chassis_mass),
            ("link_mass", self.link_mass),
            ("torque_limits[0]", self.torque_limits[0]),
            ("torque_limits[1]", self.torque_limits[1]),
        ]
    }

    fn values(b: &Body) -> [f64; 7] {
        [
            b.chassis_radius,
            b.link_lengths[0],
            b.link_lengths[1],
            b.chassis_mass,
            b.link_mass,
            b.torque_limits[0],
            b.torque_limits[1],
        ]
    }

    /// The smallest range holding every body of `bodies` (`None` when there are none).
    pub fn covering(bodies: impl IntoIterator<Item = Body>) -> Option<BodyRange> {
        let mut lo = [f64::INFINITY; 7];
        let mut hi = [f64::NEG_INFINITY; 7];
        let mut any = false;
        for b in bodies {
            any = true;
            for (i, v) in Self::values(&b).into_iter().enumerate() {
                lo[i] = lo[i].min(v);
                hi[i] = hi[i].max(v);
            }
        }
        any.then(|| BodyRange {
            chassis_radius: [lo[0], hi[0]],
            link_lengths: [[lo[1], hi[1]], [lo[2], hi[2]]],
            chassis_mass: [lo[3], hi[3]],
            link_mass: [lo[4], hi[4]],
            torque_limits: [[lo[5], hi[5]], [lo[6], hi[6]]],
        })
    }

    /// The body parameters of `body` outside the range (by more than 1% of the range's upper end), each as
    /// `name value (range lo-hi)`.
    pub fn outside(&self, body: &Body) -> Vec<String> {
        self.ranges()
            .into_iter()
            .zip(Self::values(body))
            .filter(|((_, r), v)| *v < r[0] - 0.01 * r[1].abs() || *v > r[1] + 0.01 * r[1].abs())
            .map(|((name, r), v)| format!("{name} {v} (range {}-{})", r[0], r[1]))
            .collect()
    }

    /// The middle of every range.
    pub fn middle(&self) -> Body {
        let m = |r: [f64; 2]| 0.5 * (r[0] + r[1]);
        Body {
            chassis_radius: m(self.chassis_radius),
            link_lengths: [m(self.link_lengths[0]), m(self.link_lengths[1])],
            chassis_mass: m(self.chassis_mass),
            link_mass: m(self.link_mass),
            torque_limits: [m(self.torque_limits[0]), m(self.torque_limits[1])],
        }
    }

    fn validate(&self) -> Result<(), String> {
        for (name, r) in self.ranges() {
            if !(r[0].is_finite() && r[1].is_finite() && 0.0 < r[0] && r[0] <= r[1]) {
                return Err(format!("robots.{name}: must be [low, high] with 0 < low <= high, got {r:?}"));
            }
        }
        Ok(())
    }
}

/// The parts a robot-conditioned model holds fixed in which robots `a` and `b` differ: hip angles, link
/// radius, joint limits, and torque limits (which either lacking counts as). Empty when one model can serve
/// both.
pub fn fixed_parts_differ(a: &RobotSpec, b: &RobotSpec) -> Vec<&'static str> {
    let mut differs = Vec::new();
    if a.hip_angles_deg != b.hip_angles_deg {
        differs.push("hip angles");
    }
    if a.link_radius != b.link_radius {
        differs.push("link radius");
    }
    if a.hip_limits_deg != b.hip_limits_deg || a.elbow_limits_deg != b.elbow_limits_deg {
        differs.push("joint limits");
    }
    if a.torque_limits.is_none() || b.torque_limits.is_none() {
        differs.push("torque limits (a robot-conditioned model needs them)");
    }
    differs
}

/// Errors of reading and writing model files.
#[derive(Debug, thiserror::Error)]
pub enum ModelFileError {
    /// The file could not be read, parsed or written (it names the file and, for parse errors, the line).
    #[error(transparent)]
    File(#[from] clamber_model::ModelError),
    /// The file parsed, but is not a usable model: a wrong format tag, shapes that do not match, numbers that
    /// are not finite, physics outside the model's range.
    #[error("{path}: {message}")]
    Invalid {
        /// The file (or `<shipped name>` for a built-in model).
        path: String,
        /// The field and what is wrong with it.
        message: String,
    },
}

impl ModelFile {
    /// Writes the file as JSON or RON (by extension), atomically, replacing a file there.
    pub fn save(&self, path: impl AsRef<Path>) -> Result<(), ModelFileError> {
        let path = path.as_ref();
        self.save_to(path, clamber_model::io::OnExisting::Replace)
    }

    /// [`save`](Self::save), doing `on_existing` when `path` exists ([`clamber_model::io::write_atomic_to`]).
    pub fn save_to(
        &self,
        path: impl AsRef<Path>,
        on_existing: clamber_model::io::OnExisting,
    ) -> Result<(), ModelFileError> {
        let path = path.as_ref();
        Ok(clamber_model::io::write_file_to(path, self, on_existing)?)
    }

    /// Reads a JSON or RON model file and [validates](Self::validate) it.
    pub fn load(path: impl AsRef<Path>) -> Result<ModelFile, ModelFileError> {
        let path = path.as_ref();
        let f: ModelFile = clamber_model::io::read_file(path)?;
        f.validate().map_err(|message| ModelFileError::Invalid { path: path.display().to_string(), message })?;
        Ok(f)
    }

    /// Parses and [validates](Self::validate) a model file's JSON text; `origin` names it in errors.
    pub fn from_json(text: &str, origin: &str) -> Result<ModelFile, ModelFileError> {
        let f: ModelFile = clamber_model::io::parse_str(text, clamber_model::io::Format::Json, Path::new(origin))?;
        f.validate().map_err(|message| ModelFileError::Invalid { path: origin.to_owned(), message })?;
        Ok(f)
    }

    /// Checks everything a planner relies on, so that a model that loads can be evaluated without a panic
    /// and gives finite probabilities: the format tag, a valid robot, an incline in `[0, 90]` degrees and a
    /// friction in `[0, 10]`, the model's shapes and numbers ([`Mlp::validate`], [`Svm::validate`]), and
    /// accuracies and prior in `[0, 1]`. Returns the offending field and the reason.
    pub fn validate(&self) -> Result<(), String> {
        if self.format != MODEL_FORMAT {
            return Err(format!("format `{}`, expected `{MODEL_FORMAT}`", self.format));
        }
        if self.name.is_empty() || self.name.len() > 200 {
            return Err("name: must be 1 to 200 bytes".into());
        }
        clamber_model::Robot::from_spec(self.robot.clone()).map_err(|e| e.to_string())?;
        if !(0.0..=90.0).contains(&self.incline_deg) {
            return Err(format!("incline_deg: must be in [0, 90] degrees, got {}", self.incline_deg));
        }
        if !(0.0..=clamber_model::terrain::MAX_FRICTION).contains(&self.friction) {
            return Err(format!("friction: must be in [0, 10], got {}", self.friction));
        }
        if let Some(r) = &self.walls {
            let ok = |v: [f64; 2], hi: f64| v[0] <= v[1] && v[0] >= 0.0 && v[1] <= hi;
            if !ok(r.incline_deg, 90.0) {
                return Err(format!("walls.incline_deg: must be [low, high] within [0, 90], got {:?}", r.incline_deg));
            }
            if !ok(r.friction, clamber_model::terrain::MAX_FRICTION) {
                return Err(format!("walls.friction: must be [low, high] within [0, 10], got {:?}", r.friction));
            }
        }
        if let Some(r) = &self.robots {
            r.validate()?;
        }
        // A range is given exactly when the model reads what it ranges over.
        let consistent = |field: &str, what: &str, map: &str, reads: bool, given: bool| match (reads, given) {
            (false, true) => {
                Err(format!("{field}: given, but the model does not read the {what} (its feature map is not {map})"))
            }
            (true, false) => Err(format!(
                "{field}: missing, but the model reads the {what} (feature map {map}): give the range of {field} it \
                 was trained on"
            )),
            _ => Ok(()),
        };
        consistent("robots", "robot", "GeometricWallBody", self.model.reads_body(), self.robots.is_some())?;
        let wall_map = if self.model.reads_body() { "GeometricWallBody" } else { "GeometricWall" };
        consistent("walls", "wall", wall_map, self.model.reads_wall(), self.walls.is_some())?;
        match &self.model {
            Model::Mlp(m) => m.validate("model.Mlp")?,
            Model::Svm(m) => m.validate("model.Svm")?,
        }
        if let Some(ev) = &self.evaluation {
            let unit = |name: &str, v: f64| {
                if (0.0..=1.0).contains(&v) {
                    Ok(())
                } else {
                    Err(format!("evaluation.{name}: must be in [0, 1], got {v}"))
                }
            };
            unit("pooled.eps_plus", ev.pooled.eps_plus)?;
            unit("pooled.eps_minus", ev.pooled.eps_minus)?;
            unit("prior_positive", ev.prior_positive)?;
            // The posterior of equations (1)-(2) divides by these; both zero only for a classifier that is
            // always wrong on one class and always right on the other.
            if ev.pooled.eps_plus + (1.0 - ev.pooled.eps_minus) <= 0.0
                || ev.pooled.eps_minus + (1.0 - ev.pooled.eps_plus) <= 0.0
            {
                return Err("evaluation.pooled: eps_plus and eps_minus leave the posterior undefined".into());
            }
        }
        Ok(())
    }

    /// How the physics the model was trained for differs from `terrain`'s, if it does: a sentence naming
    /// both inclines or frictions, for a warning. `None` when incline and friction agree to 0.5 degrees and
    /// 0.01, or, for a wall-conditioned model, when the terrain's wall lies in its range ([`WallRange::contains`]).
    pub fn physics_mismatch(&self, terrain: &clamber_model::Terrain) -> Option<String> {
        let incline = terrain.incline().to_degrees();
        if let Some(r) = &self.walls {
            let wall = Wall::of(terrain);
            if r.contains(&wall) {
                return None;
            }
            return Some(format!(
                "model `{}` was trained on inclines {}-{} degrees and frictions {}-{}, and the problem's wall \
                 (incline {incline:.1} degrees, friction {}) is outside that range",
                self.name,
                r.incline_deg[0],
                r.incline_deg[1],
                r.friction[0],
                r.friction[1],
                terrain.friction()
            ));
        }
        let mut parts = Vec::new();
        if (incline - self.incline_deg).abs() > 0.5 {
            parts.push(format!("incline {} degrees (the problem's is {incline:.1})", self.incline_deg));
        }
        if (terrain.friction() - self.friction).abs() > 0.01 {
            parts.push(format!("friction {} (the problem's is {})", self.friction, terrain.friction()));
        }
        if parts.is_empty() {
            None
        } else {
            Some(format!("model `{}` was trained for {}", self.name, parts.join(" and ")))
        }
    }

    /// Whether the model serves `robot`. A model of one robot serves that robot exactly. A robot-conditioned
    /// model serves every robot that shares its robot's fixed parts (hip angles, link radius, joint limits)
    /// and has torque limits; `Err` says what differs. A body outside the trained range is served, with
    /// [`robot_mismatch`](Self::robot_mismatch) to warn about it.
    pub fn serves(&self, robot: &clamber_model::RobotSpec) -> Result<(), String> {
        if self.robots.is_none() {
            return if &self.robot == robot {
                Ok(())
            } else {
                let differs: Vec<String> = self
                    .robot
                    .differences(robot)
                    .into_iter()
                    .map(|(field, model, other)| format!("{field} ({model} in the model, {other} in the robot)"))
                    .collect();
                Err(format!(
                    "model `{}` was trained for robot `{}`, and robot `{}` differs from it in {}",
                    self.name,
                    self.robot.name,
                    robot.name,
                    differs.join(", ")
                ))
            };
        }
        let differs = fixed_parts_differ(&self.robot, robot);
        if differs.is_empty() {
            Ok(())
        } else {
            Err(format!(
                "model `{}` serves robots with the hip angles, link radius, joint limits and torque limits of its \
                 training robots, and robot `{}` differs in {}",
                self.name,
                robot.name,
                differs.join(", ")
            ))
        }
    }

    /// For a robot-conditioned model, how `robot`'s body lies outside the trained range, if it does: a
    /// sentence for a warning.
    pub fn robot_mismatch(&self, robot: &clamber_model::RobotSpec) -> Option<String> {
        let out = self.robots.as_ref()?.outside(&Body::of(robot));
        (!out.is_empty()).then(|| {
            format!("model `{}` was trained on other robots than `{}`: {}", self.name, robot.name, out.join(", "))
        })
    }

    /// Probability that transition `t` on `wall`, by a robot of body `body`, is non-empty (encoded with
    /// `encoder`).
    pub fn probability(&self, encoder: &Encoder, t: &Transition, wall: &Wall, body: &Body) -> f64 {
        self.model.probability(&Input { features: encoder.encode(t), wall: *wall, body: *body })
    }
}

/// Cross-validated figures of a kind of model on a labels set.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Evaluation {
    /// Folds.
    pub folds: usize,
    /// Examples.
    pub examples: usize,
    /// Per-fold scores.
    pub per_fold: Vec<Scores>,
    /// Pooled scores over all held-out predictions.
    pub pooled: Scores,
    /// Fraction of feasible examples (the prior `P+` of the labels set).
    pub prior_positive: f64,
    /// Single-query evaluation time (ns), measured on one thread ([`time_per_query`]).
    pub eval_ns: f64,
    /// Mean training time per fold (s).
    pub train_s: f64,
}

/// Single-query evaluation time of `model` over `data` (ns), on the calling thread: the mean over at least
/// 40,000 queries, taken in five rounds, of which the fastest counts (the others absorb interruptions from the
/// rest of the machine, which only ever add time).
pub fn time_per_query(model: &Model, data: &[Input]) -> f64 {
    if data.is_empty() {
        return 0.0;
    }
    let reps = (40_000 / data.len()).clamp(1, 50);
    let mut best = f64::INFINITY;
    let mut acc = 0.0;
    for _ in 0..5 {
        let t0 = Instant::now();
        for _ in 0..reps {
            for f in data {
                acc += model.probability(std::hint::black_box(f));
            }
        }
        best = best.min(t0.elapsed().as_secs_f64() * 1e9 / (reps * data.len()) as f64);
    }
    std::hint::black_box(acc);
    best
}

/// `k`-fold cross-validation of `params` on `data` (folds trained in parallel; the split is seeded).
pub fn cross_validate(
    params: &ModelParams,
    data: &[Input],
    labels: &[bool],
    k: usize,
    seed: u64,
) -> Result<Evaluation, ParamError> {
    if k < 2 || data.len() < k {
        return Err(ParamError { name: "folds", reason: format!("need 2 <= folds <= examples, got {k}") });
    }
    let mut idx: Vec<usize> = (0..data.len()).collect();
    idx.shuffle(&mut ChaCha8Rng::seed_from_u64(seed));
    let mut fold_of = vec![0; data.len()];
    for (r, &i) in idx.iter().enumerate() {
        fold_of[i] = r % k;
    }
    type FoldOut = (Vec<(usize, f64)>, Scores, f64, f64);
    let per: Vec<Result<FoldOut, ParamError>> = (0..k)
        .into_par_iter()
        .map(|fold| {
            let (tx, ty): (Vec<Input>, Vec<bool>) =
                (0..data.len()).filter(|&i| fold_of[i] != fold).map(|i| (data[i], labels[i])).unzip();
            let t0 = Instant::now();
            let model = params.fit(&tx, &ty)?;
            let train_s = t0.elapsed().as_secs_f64();
            let test: Vec<usize> = (0..data.len()).filter(|&i| fold_of[i] == fold).collect();
            let probs: Vec<(usize, f64)> = test.iter().map(|&i| (i, model.probability(&data[i]))).collect();
            let p: Vec<f64> = probs.iter().map(|x| x.1).collect();
            let l: Vec<bool> = test.iter().map(|&i| labels[i]).collect();
            let sample: Vec<Input> = test.iter().take(2000).map(|&i| data[i]).collect();
            Ok((probs, Scores::compute(&p, &l, 0.5), train_s, time_per_query(&model, &sample)))
        })
        .collect();
    let mut all = vec![0.0; data.len()];
    let (mut per_fold, mut train, mut ns) = (Vec::new(), 0.0, 0.0);
    for r in per {
        let (probs, s, t, e) = r?;
        for (i, p) in probs {
            all[i] = p;
        }
        per_fold.push(s);
        train += t;
        ns += e;
    }
    let pooled = Scores::compute(&all, labels, 0.5);
    Ok(Evaluation {
        folds: k,
        examples: data.len(),
        per_fold,
        pooled,
        prior_positive: labels.iter().filter(|&&l| l).count() as f64 / labels.len() as f64,
        eval_ns: ns / k as f64,
        train_s: train / k as f64,
    })
}
