//! Trained models behind one [`Classifier`] trait, their files, and cross-validation.

use crate::encoding::{Encoder, Features, Transition};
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
    /// Probability that the transition with canonical features `f` is non-empty.
    fn probability(&self, f: &Features) -> f64;
    /// The label: probability at least `threshold` (0.5 unless the model was trained with another).
    fn predict(&self, f: &Features) -> bool {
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
    fn probability(&self, f: &Features) -> f64 {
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

impl ModelParams {
    /// Trains a model on `data`.
    pub fn fit(&self, data: &[Features], labels: &[bool]) -> Result<Model, ParamError> {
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
    /// Cross-validated figures, when measured.
    pub evaluation: Option<Evaluation>,
    /// How it was made (the command line), for rebuilding it.
    pub provenance: String,
    /// The model.
    pub model: Model,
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
    /// Writes the file as JSON or RON (by extension), atomically.
    pub fn save(&self, path: &Path) -> Result<(), ModelFileError> {
        Ok(clamber_model::io::write_file(path, self)?)
    }

    /// Reads a JSON or RON model file and [validates](Self::validate) it.
    pub fn load(path: &Path) -> Result<ModelFile, ModelFileError> {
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
    /// 0.01.
    pub fn physics_mismatch(&self, terrain: &clamber_model::Terrain) -> Option<String> {
        let incline = terrain.incline().to_degrees();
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

    /// Probability that transition `t` is non-empty (encoded with `encoder`).
    pub fn probability(&self, encoder: &Encoder, t: &Transition) -> f64 {
        self.model.probability(&encoder.encode(t))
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
pub fn time_per_query(model: &Model, data: &[Features]) -> f64 {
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
    data: &[Features],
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
            let (tx, ty): (Vec<Features>, Vec<bool>) =
                (0..data.len()).filter(|&i| fold_of[i] != fold).map(|i| (data[i], labels[i])).unzip();
            let t0 = Instant::now();
            let model = params.fit(&tx, &ty)?;
            let train_s = t0.elapsed().as_secs_f64();
            let test: Vec<usize> = (0..data.len()).filter(|&i| fold_of[i] == fold).collect();
            let probs: Vec<(usize, f64)> = test.iter().map(|&i| (i, model.probability(&data[i]))).collect();
            let p: Vec<f64> = probs.iter().map(|x| x.1).collect();
            let l: Vec<bool> = test.iter().map(|&i| labels[i]).collect();
            let sample: Vec<Features> = test.iter().take(2000).map(|&i| data[i]).collect();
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
