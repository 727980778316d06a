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
    /// I/O.
    #[error("{path}: {message}")]
    Io {
        /// The file.
        path: String,
        /// What failed.
        message: String,
    },
    /// Not a model file.
    #[error("{path}: {message}")]
    Format {
        /// The file.
        path: String,
        /// What is wrong.
        message: String,
    },
}

impl ModelFile {
    /// Writes the file as JSON or RON (by extension).
    pub fn save(&self, path: &Path) -> Result<(), ModelFileError> {
        let p = path.display().to_string();
        let text = match path.extension().and_then(|e| e.to_str()) {
            Some("ron") => ron::ser::to_string(self)
                .map_err(|e| ModelFileError::Format { path: p.clone(), message: e.to_string() })?,
            Some("json") => serde_json::to_string(self)
                .map_err(|e| ModelFileError::Format { path: p.clone(), message: e.to_string() })?,
            _ => {
                return Err(ModelFileError::Format {
                    path: p,
                    message: "unknown extension (expected .json or .ron)".into(),
                });
            }
        };
        std::fs::write(path, text).map_err(|e| ModelFileError::Io { path: p, message: e.to_string() })
    }

    /// Reads a JSON or RON model file.
    pub fn load(path: &Path) -> Result<ModelFile, ModelFileError> {
        let p = path.display().to_string();
        let text = std::fs::read_to_string(path)
            .map_err(|e| ModelFileError::Io { path: p.clone(), message: e.to_string() })?;
        let f: ModelFile = match path.extension().and_then(|e| e.to_str()) {
            Some("ron") => {
                ron::from_str(&text).map_err(|e| ModelFileError::Format { path: p.clone(), message: e.to_string() })?
            }
            Some("json") => serde_json::from_str(&text)
                .map_err(|e| ModelFileError::Format { path: p.clone(), message: e.to_string() })?,
            _ => {
                return Err(ModelFileError::Format {
                    path: p,
                    message: "unknown extension (expected .json or .ron)".into(),
                });
            }
        };
        if f.format != MODEL_FORMAT {
            return Err(ModelFileError::Format {
                path: p,
                message: format!("format `{}`, expected `{MODEL_FORMAT}`", f.format),
            });
        }
        Ok(f)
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
