//! The plug-in point for classifiers: what Pruned- and Fuzzy-MSP ask before they spend sampling time on a
//! transition, clamber's own models behind it, and Fuzzy-MSP's posterior that turns an answer into `P(T)`.

use crate::transition::TransitionKey;
use clamber_learn::{Body, Classifier, Encoder, Input, Model, ModelFile, Transition, Wall};
use clamber_model::{Robot, Terrain};
use serde::{Deserialize, Serialize};

/// What Pruned- and Fuzzy-MSP consult before they spend sampling time on a transition: the plug-in point for
/// a classifier of your own. [`TransitionClassifier`] implements it for clamber's model files; the example
/// `crates/clamber/examples/custom_predictor.rs` implements it by hand.
///
/// Fuzzy-MSP turns [`probability`](Self::probability) into `P(T)` with the accuracies below (the paper's
/// equations (1)-(2)) or, with the calibrated posterior, with the training prior. A predictor is never
/// trusted blindly by Fuzzy-MSP: a wrong answer costs time, not success.
pub trait TransitionPredictor: Sync {
    /// The name plan files record (e.g. `nn`).
    fn name(&self) -> &str;
    /// Probability that transition `t` is non-empty. `t.holds[i]` is limb `i`'s hold in the 4-hold stance
    /// as `[x, y, normal]` (metres, radians, wall frame); the support set is the three holds other than
    /// `t.free_limb`'s. Must be in `[0, 1]`.
    fn probability(&self, t: &Transition) -> f64;
    /// Accuracy on feasible transitions (`eps+`), as measured on held-out data.
    fn eps_plus(&self) -> f64;
    /// Accuracy on infeasible transitions (`eps-`).
    fn eps_minus(&self) -> f64;
    /// Fraction of feasible transitions in the training data, for the calibrated posterior (default 0.5).
    fn training_prior(&self) -> f64 {
        0.5
    }
    /// Probability at and above which a transition is predicted feasible (Pruned-MSP, the binary posterior).
    fn threshold(&self) -> f64 {
        0.5
    }
}

/// A trained transition classifier, ready for the planners on one wall: the model (specialised to the wall
/// when it is wall-conditioned), the encoder, and the accuracies and priors that turn its output into a
/// probability of feasibility.
#[derive(Debug, Clone)]
pub struct TransitionClassifier {
    /// Name (e.g. `nn`, `svm`).
    pub name: String,
    model: Model,
    encoder: Encoder,
    wall: Wall,
    body: Body,
    /// Measured accuracy on feasible transitions.
    pub eps_plus: f64,
    /// Measured accuracy on infeasible transitions.
    pub eps_minus: f64,
    /// Fraction of feasible examples in the training labels (to correct calibrated probabilities for the
    /// planner's prior).
    pub training_prior: f64,
    threshold: f64,
}

impl TransitionPredictor for TransitionClassifier {
    fn name(&self) -> &str {
        &self.name
    }
    fn probability(&self, t: &Transition) -> f64 {
        self.model.probability(&Input { features: self.encoder.encode(t), wall: self.wall, body: self.body })
    }
    fn eps_plus(&self) -> f64 {
        self.eps_plus
    }
    fn eps_minus(&self) -> f64 {
        self.eps_minus
    }
    fn training_prior(&self) -> f64 {
        self.training_prior
    }
    fn threshold(&self) -> f64 {
        self.threshold
    }
}

impl TransitionClassifier {
    /// Wraps a model file for planning on `terrain`'s wall with `robot`, taking `eps+`, `eps-` and the
    /// training prior from its cross-validation figures. A wall- or robot-conditioned model
    /// ([`ModelFile::walls`](clamber_learn::ModelFile::walls), [`ModelFile::robots`](clamber_learn::ModelFile::robots))
    /// is specialised to the wall and robot here, so that each query costs what an unconditioned network's
    /// does; a model of one wall ignores `terrain` (check
    /// [`ModelFile::physics_mismatch`](clamber_learn::ModelFile::physics_mismatch) and
    /// [`ModelFile::robot_mismatch`](clamber_learn::ModelFile::robot_mismatch) to warn about what differs).
    pub fn from_file(
        file: &ModelFile,
        robot: &Robot,
        terrain: &Terrain,
    ) -> Result<TransitionClassifier, ClassifierError> {
        let ev = file.evaluation.as_ref().ok_or_else(|| ClassifierError::NoAccuracies { model: file.name.clone() })?;
        if file.robots.is_none() && &file.robot != robot.spec() {
            let differences = file
                .robot
                .differences(robot.spec())
                .into_iter()
                .map(|(field, model, problem)| format!("{field} ({model} in the model, {problem} in the problem)"))
                .collect::<Vec<_>>()
                .join(", ");
            return Err(ClassifierError::WrongRobot {
                model: file.name.clone(),
                trained_for: file.robot.name.clone(),
                robot: robot.name().to_owned(),
                differences,
            });
        }
        file.serves(robot.spec()).map_err(ClassifierError::RobotOutsideModel)?;
        let (wall, body) = (Wall::of(terrain), Body::of(robot.spec()));
        Ok(TransitionClassifier {
            name: file.name.clone(),
            model: file.model.specialise(&wall, &body),
            encoder: Encoder::new(robot)?,
            wall,
            body,
            eps_plus: ev.pooled.eps_plus,
            eps_minus: ev.pooled.eps_minus,
            training_prior: ev.prior_positive,
            threshold: 0.5,
        })
    }

    /// The same classifier with another decision threshold (default 0.5), in `[0, 1]`. A lower one trades
    /// `eps-` for `eps+` (fewer feasible transitions pruned, more infeasible ones sampled); the accuracies
    /// recorded in the model file were measured at 0.5.
    pub fn with_threshold(mut self, threshold: f64) -> Result<TransitionClassifier, ClassifierError> {
        if !(0.0..=1.0).contains(&threshold) {
            return Err(ClassifierError::Threshold(threshold));
        }
        self.threshold = threshold;
        Ok(self)
    }

    /// The transition of `key` on `terrain`.
    pub fn transition(terrain: &Terrain, key: &TransitionKey) -> Transition {
        Transition {
            holds: std::array::from_fn(|i| {
                let h = terrain.hold(key.stance.hold(i).expect("4-hold stance")).expect("hold exists");
                [h.pos.x, h.pos.y, h.normal_angle]
            }),
            free_limb: key.free_limb,
        }
    }

    /// The model's probability for `key` on `terrain`.
    pub fn probability_at(&self, terrain: &Terrain, key: &TransitionKey) -> f64 {
        TransitionPredictor::probability(self, &Self::transition(terrain, key))
    }
}

/// How Fuzzy-MSP turns the classifier's output into `P(T)`. Files spell it `binary` or `calibrated`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Posterior {
    /// The paper's equations (1)-(2): the binary label and the measured `eps+`, `eps-` with prior `P+`.
    Binary,
    /// The model's calibrated probability, corrected from the training prior to the planner's prior `P+`
    /// (Bayes' rule on the odds).
    Calibrated,
}

impl Posterior {
    /// Both, in order.
    pub const ALL: [Posterior; 2] = [Posterior::Binary, Posterior::Calibrated];

    /// The name plan files and command lines use: `binary`, `calibrated`.
    pub fn name(self) -> &'static str {
        match self {
            Posterior::Binary => "binary",
            Posterior::Calibrated => "calibrated",
        }
    }

    /// `P(T)` given the model probability `p`, classifier accuracies and the prior `prior` (`P+`).
    pub fn probability(self, p: f64, c: &dyn TransitionPredictor, prior: f64) -> f64 {
        let pp = prior;
        let pm = 1.0 - prior;
        let q = match self {
            Posterior::Binary => {
                let (ep, em) = (c.eps_plus(), c.eps_minus());
                if p >= c.threshold() {
                    pp * ep / (pp * ep + pm * (1.0 - em))
                } else {
                    pp * (1.0 - ep) / (pm * em + pp * (1.0 - ep))
                }
            }
            Posterior::Calibrated => {
                let t = c.training_prior().clamp(1e-6, 1.0 - 1e-6);
                let odds = (p / (1.0 - p).max(1e-12)) * (pp / pm) / (t / (1.0 - t));
                odds / (1.0 + odds)
            }
        };
        // A predictor whose accuracies leave the posterior undefined gets the prior.
        if q.is_nan() { prior } else { q.clamp(1e-6, 1.0) }
    }
}

impl std::fmt::Display for Posterior {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Posterior {
    type Err = String;
    /// `binary` or `calibrated`: the one parser of posterior names (command lines, bench specs).
    fn from_str(s: &str) -> Result<Posterior, String> {
        Posterior::ALL
            .into_iter()
            .find(|p| p.name() == s)
            .ok_or_else(|| format!("`{s}` is not a posterior (binary or calibrated)"))
    }
}

/// Why a model file cannot serve as a [`TransitionClassifier`] for a problem.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ClassifierError {
    /// The model file has no cross-validated accuracies, which Fuzzy-MSP's posterior needs.
    #[error("classifier: model `{model}` has no cross-validated accuracies (train it with --folds)")]
    NoAccuracies {
        /// The model's name.
        model: String,
    },
    /// The model was trained for another robot.
    #[error(
        "classifier: model `{model}` was trained for robot `{trained_for}`, and the problem's robot `{robot}` \
         differs from it in {differences}"
    )]
    WrongRobot {
        /// The model's name.
        model: String,
        /// The robot it was trained for.
        trained_for: String,
        /// The problem's robot.
        robot: String,
        /// The fields that differ, with both values.
        differences: String,
    },
    /// A robot-conditioned model does not serve the robot: it differs in a part the model holds fixed.
    #[error("classifier: {0}")]
    RobotOutsideModel(String),
    /// The robot has no canonical encoding (its hips are not evenly spaced).
    #[error("classifier: {0}")]
    Encoding(#[from] clamber_learn::EncodingError),
    /// A decision threshold outside `[0, 1]`.
    #[error("classifier: the decision threshold must be in [0, 1], got {0}")]
    Threshold(f64),
}
