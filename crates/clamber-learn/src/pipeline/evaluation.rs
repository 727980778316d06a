//! Scoring a classifier on labels: pooled scores, scores per labels file (with its robot and wall), the time
//! per query, and the ROC curve; with a warning for each file whose robot or wall the model was not trained
//! for.

use super::label_sets::LabelSets;
use super::training::score_row;
use crate::metrics::{Scores, roc};
use crate::model::time_per_query;
use crate::{Classifier, Input, ModelFile, Wall};
use serde::Serialize;
use std::path::PathBuf;

/// One labels file's scores.
#[derive(Debug, Clone, Serialize)]
pub struct FileScores {
    /// The file.
    pub labels: PathBuf,
    /// Its robot's name.
    #[serde(skip)]
    pub robot: String,
    /// Its wall's incline (degrees).
    pub incline_deg: f64,
    /// Its wall's friction.
    pub friction: f64,
    /// Its examples.
    #[serde(skip)]
    pub examples: usize,
    /// The model's scores on it.
    pub scores: Scores,
}

/// A model's scores on labels.
#[derive(Debug, Clone)]
pub struct EvalReport {
    /// Over every example.
    pub pooled: Scores,
    /// Per file, when there is more than one.
    pub per_file: Vec<FileScores>,
    /// Nanoseconds per query (the model specialised to the first example's wall and body, as planners use it).
    pub eval_ns: f64,
    /// The ROC curve, 50 points.
    pub roc: serde_json::Value,
    /// Files the model was not made for: another robot, another wall.
    pub warnings: Vec<String>,
}

impl EvalReport {
    /// The report as tables: one row per file (with more than one), then the pooled row.
    pub fn tables(&self, model: &ModelFile, heading: &str, sets: &LabelSets) -> Vec<String> {
        let mut out = vec![format!(
            "model {heading} ({}) on {} ({} examples, {:.1}% feasible)",
            model.name,
            sets.describe(),
            sets.x.len(),
            100.0 * (self.pooled.positives as f64) / sets.x.len() as f64
        )];
        if !self.per_file.is_empty() {
            out.push("| labels | robot | incline (deg) | friction | examples | eps+ | eps- | accuracy | AUC |".into());
            out.push("|---|---|---|---|---|---|---|---|---|".into());
            for f in &self.per_file {
                let s = &f.scores;
                out.push(format!(
                    "| {} | {} | {} | {} | {} | {:.2}% | {:.2}% | {:.2}% | {:.4} |",
                    f.labels.file_name().map(|n| n.to_string_lossy()).unwrap_or_default(),
                    f.robot,
                    f.incline_deg,
                    f.friction,
                    f.examples,
                    100.0 * s.eps_plus,
                    100.0 * s.eps_minus,
                    100.0 * s.accuracy,
                    s.auc
                ));
            }
            out.push(String::new());
        }
        out.push("| model | eps+ | eps- | accuracy | AUC | time per query |".into());
        out.push("|---|---|---|---|---|---|".into());
        out.push(score_row(&model.name, &self.pooled, self.eval_ns));
        out
    }
}

/// Scores `model` on `sets` (features recomputed from the holds).
pub fn evaluate(model: &ModelFile, sets: &LabelSets) -> EvalReport {
    let mut warnings = Vec::new();
    for (p, h, _) in &sets.files {
        if let Err(e) = model.serves(&h.robot) {
            warnings.push(format!("{}: {e}", p.display()));
        } else if let Some(m) = model.robot_mismatch(&h.robot) {
            warnings.push(format!("{}: {m}", p.display()));
        }
    }
    for (p, h, _) in &sets.files {
        let wall = Wall { incline_deg: h.incline_deg, friction: h.friction };
        let outside = match &model.walls {
            Some(r) => !r.contains(&wall),
            None => wall != Wall { incline_deg: model.incline_deg, friction: model.friction },
        };
        if outside {
            warnings.push(format!("{}: its wall ({wall}) is not one the model was trained for", p.display()));
        }
    }
    let (x, y) = (&sets.x, &sets.y);
    let probs: Vec<f64> = x.iter().map(|f| model.model.probability(f)).collect();
    let pooled = Scores::compute(&probs, y, 0.5);
    let sample: Vec<Input> = x.iter().take(5000).copied().collect();
    let eval_ns = time_per_query(&model.model.specialise(&sample[0].wall, &sample[0].body), &sample);
    let mut per_file = Vec::new();
    if sets.files.len() > 1 {
        for (p, h, r) in &sets.files {
            per_file.push(FileScores {
                labels: p.clone(),
                robot: h.robot.name.clone(),
                incline_deg: h.incline_deg,
                friction: h.friction,
                examples: r.len(),
                scores: Scores::compute(&probs[r.clone()], &y[r.clone()], 0.5),
            });
        }
    }
    let roc = serde_json::to_value(roc(&probs, y, 50)).unwrap_or_default();
    EvalReport { pooled, per_file, eval_ns, roc, warnings }
}
