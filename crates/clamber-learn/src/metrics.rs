//! Classifier metrics: accuracy on feasible (`eps+`) and infeasible (`eps-`) examples, ROC and AUC.

use serde::{Deserialize, Serialize};

/// Scores of a classifier on labelled examples.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Scores {
    /// Feasible examples.
    pub positives: u64,
    /// Infeasible examples.
    pub negatives: u64,
    /// Feasible examples predicted feasible.
    pub true_positives: u64,
    /// Infeasible examples predicted infeasible.
    pub true_negatives: u64,
    /// `eps+`: accuracy on feasible examples.
    pub eps_plus: f64,
    /// `eps-`: accuracy on infeasible examples.
    pub eps_minus: f64,
    /// Overall accuracy.
    pub accuracy: f64,
    /// Area under the ROC curve.
    pub auc: f64,
}

impl Scores {
    /// Scores predictions `prob >= threshold` against `labels`; AUC from the probabilities.
    pub fn compute(probs: &[f64], labels: &[bool], threshold: f64) -> Scores {
        let mut s = Scores::default();
        for (&p, &l) in probs.iter().zip(labels) {
            let pred = p >= threshold;
            if l {
                s.positives += 1;
                s.true_positives += pred as u64;
            } else {
                s.negatives += 1;
                s.true_negatives += (!pred) as u64;
            }
        }
        s.eps_plus = s.true_positives as f64 / s.positives.max(1) as f64;
        s.eps_minus = s.true_negatives as f64 / s.negatives.max(1) as f64;
        s.accuracy = (s.true_positives + s.true_negatives) as f64 / (s.positives + s.negatives).max(1) as f64;
        s.auc = auc(probs, labels);
        s
    }
}

/// Area under the ROC curve: the probability that a random positive scores above a random negative (ties
/// count half), by ranking.
pub fn auc(probs: &[f64], labels: &[bool]) -> f64 {
    let mut idx: Vec<usize> = (0..probs.len()).collect();
    idx.sort_by(|&a, &b| probs[a].total_cmp(&probs[b]));
    let (mut rank_sum, mut n_pos) = (0.0, 0.0);
    let mut i = 0;
    while i < idx.len() {
        let mut j = i;
        while j + 1 < idx.len() && probs[idx[j + 1]] == probs[idx[i]] {
            j += 1;
        }
        let avg_rank = (i + j) as f64 / 2.0 + 1.0;
        for &k in &idx[i..=j] {
            if labels[k] {
                rank_sum += avg_rank;
                n_pos += 1.0;
            }
        }
        i = j + 1;
    }
    let n_neg = probs.len() as f64 - n_pos;
    if n_pos == 0.0 || n_neg == 0.0 {
        return f64::NAN;
    }
    (rank_sum - n_pos * (n_pos + 1.0) / 2.0) / (n_pos * n_neg)
}

/// Points of the ROC curve `(false positive rate, true positive rate)` at `steps + 1` thresholds in [0, 1].
pub fn roc(probs: &[f64], labels: &[bool], steps: usize) -> Vec<(f64, f64)> {
    (0..=steps)
        .map(|k| {
            let t = k as f64 / steps as f64;
            let s = Scores::compute(probs, labels, t);
            (1.0 - s.eps_minus, s.eps_plus)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn auc_of_perfect_random_and_inverted_rankings() {
        let labels = [false, false, true, true];
        assert_eq!(auc(&[0.1, 0.2, 0.8, 0.9], &labels), 1.0);
        assert_eq!(auc(&[0.9, 0.8, 0.2, 0.1], &labels), 0.0);
        assert_eq!(auc(&[0.5, 0.5, 0.5, 0.5], &labels), 0.5);
        // One inversion out of four pairs.
        assert_eq!(auc(&[0.1, 0.85, 0.8, 0.9], &labels), 0.75);
    }

    #[test]
    fn eps_counts() {
        let s = Scores::compute(&[0.9, 0.4, 0.6, 0.1], &[true, true, false, false], 0.5);
        assert_eq!((s.true_positives, s.true_negatives), (1, 1));
        assert_eq!((s.eps_plus, s.eps_minus), (0.5, 0.5));
    }
}
