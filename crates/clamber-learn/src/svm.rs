//! An RBF-kernel support vector machine (the paper's `Theta_SVM`): SMO training with second-order working-set
//! selection (Fan, Chen and Lin, 2005) and a kernel-row cache, per-class penalties to trade `eps+` against
//! `eps-`, Platt-scaled probabilities, and a pattern search over `(C, gamma)` (the paper's model selection).
//!
//! Written here rather than taken from linfa-svm, which keeps a dense `n x n` kernel matrix (20,000^2 f64
//! values, 3.2 GB, at the paper's 20,000 training points) and panics with shrinking enabled.

use crate::features::Input;
use crate::features::{FeatureMap, MAX_INPUTS, Preprocess};
use crate::metrics::Scores;
use crate::mlp::ParamError;
use rand::SeedableRng;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;

/// Hyper-parameters of [`Svm::fit`]. Check them with [`SvmParams::check`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SvmParams {
    /// Input feature map.
    pub feature_map: FeatureMap,
    /// Penalty `C` of infeasible examples.
    pub c: f64,
    /// Penalty multiplier of feasible examples (`C+ = c * positive_weight`).
    pub positive_weight: f64,
    /// RBF width: `k(x, y) = exp(-gamma |x - y|^2)` on standardised inputs.
    pub gamma: f64,
    /// SMO stopping tolerance on the maximal KKT violation.
    pub tolerance: f64,
    /// Cap on SMO iterations.
    pub max_iterations: usize,
    /// Kernel rows kept in the cache.
    pub cache_rows: usize,
    /// Fraction of the training data held out to fit the Platt sigmoid.
    pub platt_holdout: f64,
    /// Seed (Platt hold-out split).
    pub seed: u64,
}

impl Default for SvmParams {
    fn default() -> Self {
        SvmParams {
            feature_map: FeatureMap::Geometric,
            c: 8.0,
            positive_weight: 1.0,
            gamma: 0.125,
            tolerance: 1e-3,
            max_iterations: 2_000_000,
            cache_rows: 2000,
            platt_holdout: 0.2,
            seed: 1,
        }
    }
}

impl SvmParams {
    /// Checks the hyper-parameters.
    pub fn check(&self) -> Result<(), ParamError> {
        let bad = |name, reason: &str| Err(ParamError { name, reason: reason.into() });
        if !(self.c > 0.0 && self.c.is_finite()) {
            return bad("c", "must be positive");
        }
        if !(self.gamma > 0.0 && self.gamma.is_finite()) {
            return bad("gamma", "must be positive");
        }
        if !(self.positive_weight > 0.0) {
            return bad("positive_weight", "must be positive");
        }
        if !(self.tolerance > 0.0) || self.max_iterations == 0 || self.cache_rows < 2 {
            return bad("tolerance/max_iterations/cache_rows", "must be positive (cache at least 2 rows)");
        }
        if !(0.0..0.9).contains(&self.platt_holdout) {
            return bad("platt_holdout", "must be in [0, 0.9)");
        }
        Ok(())
    }
}

/// A trained SVM.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Svm {
    /// Input preprocessing.
    pub pre: Preprocess,
    /// RBF width.
    pub gamma: f64,
    /// Support vectors (preprocessed inputs), row-major.
    pub support: Vec<f64>,
    /// `alpha_i y_i` per support vector.
    pub coef: Vec<f64>,
    /// Bias: `f(x) = sum coef_i k(sv_i, x) - rho`.
    pub rho: f64,
    /// Platt sigmoid `P = 1 / (1 + exp(a f + b))`.
    pub platt: [f64; 2],
    /// SMO iterations used.
    pub iterations: usize,
}

impl Svm {
    /// Checks a deserialised SVM: preprocessing of the right size, `coef.len()` support vectors of
    /// `pre.dim()` inputs each, a finite positive `gamma`, and finite coefficients, bias and Platt sigmoid.
    /// `what` names the field in errors.
    pub fn validate(&self, what: &str) -> Result<(), String> {
        self.pre.validate(&format!("{what}.pre"))?;
        let d = self.pre.dim();
        if self.coef.is_empty() {
            return Err(format!("{what}.coef: an SVM needs at least one support vector"));
        }
        if self.support.len() != self.coef.len() * d {
            return Err(format!(
                "{what}.support: {} numbers, expected {} support vectors x {d} inputs = {}",
                self.support.len(),
                self.coef.len(),
                self.coef.len() * d
            ));
        }
        if !(self.gamma.is_finite() && self.gamma > 0.0) {
            return Err(format!("{what}.gamma: must be a finite positive number, got {}", self.gamma));
        }
        for (name, v) in [("support", &self.support), ("coef", &self.coef)] {
            if let Some(i) = v.iter().position(|x| !x.is_finite()) {
                return Err(format!("{what}.{name}[{i}]: must be a finite number, got {}", v[i]));
            }
        }
        if !self.rho.is_finite() || !self.platt.iter().all(|p| p.is_finite()) {
            return Err(format!("{what}.rho/platt: must be finite numbers"));
        }
        Ok(())
    }

    /// Number of support vectors.
    pub fn num_support(&self) -> usize {
        self.coef.len()
    }

    /// The decision value `f(x)`; positive means feasible.
    pub fn decision(&self, f: &Input) -> f64 {
        let d = self.pre.dim();
        let mut x = [0.0; MAX_INPUTS];
        self.pre.apply(f, &mut x);
        let x = &x[..d];
        let mut s = -self.rho;
        for (sv, c) in self.support.chunks_exact(d).zip(&self.coef) {
            let mut d2 = 0.0;
            for (a, b) in sv.iter().zip(x) {
                let t = a - b;
                d2 += t * t;
            }
            s += c * (-self.gamma * d2).exp();
        }
        s
    }

    /// Platt-scaled probability of feasibility.
    pub fn probability(&self, f: &Input) -> f64 {
        let v = self.platt[0] * self.decision(f) + self.platt[1];
        1.0 / (1.0 + v.exp())
    }

    /// Trains on `data`: SMO on all but a `platt_holdout` fraction, then the Platt sigmoid on the rest.
    pub fn fit(params: &SvmParams, data: &[Input], labels: &[bool]) -> Result<Svm, ParamError> {
        params.check()?;
        if data.len() < 10 || data.len() != labels.len() || labels.iter().all(|&l| l) || labels.iter().all(|&l| !l) {
            return Err(ParamError { name: "data", reason: "needs at least 10 examples of both classes".into() });
        }
        let mut idx: Vec<usize> = (0..data.len()).collect();
        idx.shuffle(&mut ChaCha8Rng::seed_from_u64(params.seed));
        let n_hold = (params.platt_holdout * data.len() as f64) as usize;
        let (hold, train) = idx.split_at(n_hold);
        let train_x: Vec<Input> = train.iter().map(|&i| data[i]).collect();
        let train_y: Vec<bool> = train.iter().map(|&i| labels[i]).collect();
        let mut svm = smo(params, &train_x, &train_y);
        if !hold.is_empty() {
            let dec: Vec<f64> = hold.iter().map(|&i| svm.decision(&data[i])).collect();
            let lab: Vec<bool> = hold.iter().map(|&i| labels[i]).collect();
            svm.platt = platt(&dec, &lab);
        }
        Ok(svm)
    }
}

struct KernelRows<'a> {
    x: &'a [f64],
    sq: Vec<f64>,
    d: usize,
    gamma: f64,
    rows: HashMap<usize, (Vec<f64>, u64)>,
    clock: u64,
    cap: usize,
}

impl<'a> KernelRows<'a> {
    fn row(&mut self, i: usize) -> &[f64] {
        self.clock += 1;
        let clock = self.clock;
        if self.rows.contains_key(&i) {
            let e = self.rows.get_mut(&i).expect("present");
            e.1 = clock;
            return &e.0;
        }
        if self.rows.len() >= self.cap {
            let oldest = *self.rows.iter().min_by_key(|(_, (_, t))| *t).expect("non-empty").0;
            self.rows.remove(&oldest);
        }
        let n = self.sq.len();
        let xi = &self.x[i * self.d..(i + 1) * self.d];
        let row: Vec<f64> = (0..n)
            .map(|j| {
                let xj = &self.x[j * self.d..(j + 1) * self.d];
                let dot: f64 = xi.iter().zip(xj).map(|(a, b)| a * b).sum();
                (-self.gamma * (self.sq[i] + self.sq[j] - 2.0 * dot).max(0.0)).exp()
            })
            .collect();
        &self.rows.entry(i).or_insert((row, clock)).0
    }
}

/// SMO for `min 1/2 a'Qa - e'a`, `0 <= a_i <= C_i`, `y'a = 0`, `Q_ij = y_i y_j k(x_i, x_j)`.
fn smo(params: &SvmParams, data: &[Input], labels: &[bool]) -> Svm {
    let pre = Preprocess::fit(params.feature_map, data);
    let d = pre.dim();
    let n = data.len();
    let mut x = vec![0.0; n * d];
    for (i, f) in data.iter().enumerate() {
        pre.apply(f, &mut x[i * d..(i + 1) * d]);
    }
    let sq: Vec<f64> = x.chunks_exact(d).map(|r| r.iter().map(|v| v * v).sum()).collect();
    let y: Vec<f64> = labels.iter().map(|&l| if l { 1.0 } else { -1.0 }).collect();
    let cap: Vec<f64> = labels.iter().map(|&l| if l { params.c * params.positive_weight } else { params.c }).collect();
    let mut k =
        KernelRows { x: &x, sq, d, gamma: params.gamma, rows: HashMap::new(), clock: 0, cap: params.cache_rows };
    let mut alpha = vec![0.0; n];
    let mut g = vec![-1.0; n];
    const TAU: f64 = 1e-12;
    let upper = |a: &[f64], t: usize| a[t] >= cap[t];
    let lower = |a: &[f64], t: usize| a[t] <= 0.0;
    let mut iterations = 0;
    while iterations < params.max_iterations {
        // Working set: i maximises -y_t g_t over I_up; j by the second-order gain over I_low.
        let (mut gmax, mut i) = (f64::NEG_INFINITY, usize::MAX);
        for t in 0..n {
            let v = -y[t] * g[t];
            let in_up = if y[t] > 0.0 { !upper(&alpha, t) } else { !lower(&alpha, t) };
            if in_up && v >= gmax {
                gmax = v;
                i = t;
            }
        }
        if i == usize::MAX {
            break;
        }
        let ki: Vec<f64> = k.row(i).to_vec();
        let (mut gmax2, mut j, mut best) = (f64::NEG_INFINITY, usize::MAX, f64::INFINITY);
        for t in 0..n {
            let in_low = if y[t] > 0.0 { !lower(&alpha, t) } else { !upper(&alpha, t) };
            if !in_low {
                continue;
            }
            let v = y[t] * g[t];
            gmax2 = gmax2.max(v);
            let diff = gmax + v;
            if diff > 0.0 {
                let quad = (2.0 - 2.0 * ki[t]).max(TAU); // k(x, x) = 1 for the RBF kernel
                let obj = -diff * diff / quad;
                if obj <= best {
                    best = obj;
                    j = t;
                }
            }
        }
        if gmax + gmax2 < params.tolerance || j == usize::MAX {
            break;
        }
        iterations += 1;
        let kj: Vec<f64> = k.row(j).to_vec();
        let (ci, cj) = (cap[i], cap[j]);
        let (ai_old, aj_old) = (alpha[i], alpha[j]);
        let qij = y[i] * y[j] * ki[j];
        if y[i] != y[j] {
            let quad = (2.0 + 2.0 * qij).max(TAU);
            let delta = (-g[i] - g[j]) / quad;
            let diff = alpha[i] - alpha[j];
            alpha[i] += delta;
            alpha[j] += delta;
            if diff > 0.0 {
                if alpha[j] < 0.0 {
                    alpha[j] = 0.0;
                    alpha[i] = diff;
                }
            } else if alpha[i] < 0.0 {
                alpha[i] = 0.0;
                alpha[j] = -diff;
            }
            if diff > ci - cj {
                if alpha[i] > ci {
                    alpha[i] = ci;
                    alpha[j] = ci - diff;
                }
            } else if alpha[j] > cj {
                alpha[j] = cj;
                alpha[i] = cj + diff;
            }
        } else {
            let quad = (2.0 - 2.0 * qij).max(TAU);
            let delta = (g[i] - g[j]) / quad;
            let sum = alpha[i] + alpha[j];
            alpha[i] -= delta;
            alpha[j] += delta;
            if sum > ci {
                if alpha[i] > ci {
                    alpha[i] = ci;
                    alpha[j] = sum - ci;
                }
            } else if alpha[j] < 0.0 {
                alpha[j] = 0.0;
                alpha[i] = sum;
            }
            if sum > cj {
                if alpha[j] > cj {
                    alpha[j] = cj;
                    alpha[i] = sum - cj;
                }
            } else if alpha[i] < 0.0 {
                alpha[i] = 0.0;
                alpha[j] = sum;
            }
        }
        let (dai, daj) = (alpha[i] - ai_old, alpha[j] - aj_old);
        for t in 0..n {
            // g_t += Q_ti dai + Q_tj daj
            g[t] += y[t] * (y[i] * ki[t] * dai + y[j] * kj[t] * daj);
        }
    }
    // rho: average of y_t g_t over free vectors, else the midpoint of the feasible interval.
    let (mut sum, mut nfree) = (0.0, 0);
    let (mut ub, mut lb) = (f64::INFINITY, f64::NEG_INFINITY);
    for t in 0..n {
        let yg = y[t] * g[t];
        if upper(&alpha, t) {
            if y[t] < 0.0 { ub = ub.min(yg) } else { lb = lb.max(yg) }
        } else if lower(&alpha, t) {
            if y[t] > 0.0 { ub = ub.min(yg) } else { lb = lb.max(yg) }
        } else {
            sum += yg;
            nfree += 1;
        }
    }
    let rho = if nfree > 0 { sum / nfree as f64 } else { (ub + lb) / 2.0 };
    let mut support = Vec::new();
    let mut coef = Vec::new();
    for t in 0..n {
        if alpha[t] > 0.0 {
            support.extend_from_slice(&x[t * d..(t + 1) * d]);
            coef.push(alpha[t] * y[t]);
        }
    }
    Svm { pre, gamma: params.gamma, support, coef, rho, platt: [-1.0, 0.0], iterations }
}

/// Fits Platt's sigmoid `P(y = 1 | f) = 1 / (1 + exp(a f + b))` by Newton's method with backtracking on the
/// regularised targets of Platt (1999), in the numerically careful form of Lin, Lin and Weng (2007).
pub fn platt(dec: &[f64], labels: &[bool]) -> [f64; 2] {
    let np = labels.iter().filter(|&&l| l).count() as f64;
    let nn = labels.len() as f64 - np;
    let (hi, lo) = ((np + 1.0) / (np + 2.0), 1.0 / (nn + 2.0));
    let t: Vec<f64> = labels.iter().map(|&l| if l { hi } else { lo }).collect();
    let (mut a, mut b) = (0.0, ((nn + 1.0) / (np + 1.0)).ln());
    let loss = |a: f64, b: f64| -> f64 {
        dec.iter()
            .zip(&t)
            .map(|(&f, &ti)| {
                let z = a * f + b;
                if z >= 0.0 { ti * z + (1.0 + (-z).exp()).ln() } else { (ti - 1.0) * z + (1.0 + z.exp()).ln() }
            })
            .sum()
    };
    let mut fval = loss(a, b);
    for _ in 0..100 {
        let (mut h11, mut h22, mut h21, mut g1, mut g2) = (1e-12, 1e-12, 0.0, 0.0, 0.0);
        for (&f, &ti) in dec.iter().zip(&t) {
            let z = a * f + b;
            let (p, q) = if z >= 0.0 {
                let e = (-z).exp();
                (e / (1.0 + e), 1.0 / (1.0 + e))
            } else {
                let e = z.exp();
                (1.0 / (1.0 + e), e / (1.0 + e))
            };
            let d2 = p * q;
            h11 += f * f * d2;
            h22 += d2;
            h21 += f * d2;
            let d1 = ti - p;
            g1 += f * d1;
            g2 += d1;
        }
        if g1.abs() < 1e-5 && g2.abs() < 1e-5 {
            break;
        }
        let det = h11 * h22 - h21 * h21;
        let (da, db) = (-(h22 * g1 - h21 * g2) / det, -(-h21 * g1 + h11 * g2) / det);
        let gd = g1 * da + g2 * db;
        let mut step = 1.0;
        while step >= 1e-10 {
            let (na, nb) = (a + step * da, b + step * db);
            let nf = loss(na, nb);
            if nf < fval + 1e-4 * step * gd {
                a = na;
                b = nb;
                fval = nf;
                break;
            }
            step /= 2.0;
        }
        if step < 1e-10 {
            break;
        }
    }
    [a, b]
}

/// Result of [`pattern_search`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SearchResult {
    /// Best `C`.
    pub c: f64,
    /// Best `gamma`.
    pub gamma: f64,
    /// Its cross-validated balanced accuracy `(eps+ + eps-) / 2`.
    pub score: f64,
    /// Every `(C, gamma, score)` evaluated, in order.
    pub trace: Vec<(f64, f64, f64)>,
}

/// Pattern search (compass search) over `(log2 C, log2 gamma)` maximising the `folds`-fold cross-validated
/// balanced accuracy on `data`: poll the four neighbours at the current step, move to the best improvement,
/// halve the step when none improves; stop below a step of 0.25 or after `max_evals` evaluations.
pub fn pattern_search(
    base: &SvmParams,
    data: &[Input],
    labels: &[bool],
    folds: usize,
    max_evals: usize,
) -> SearchResult {
    let eval = |lc: f64, lg: f64| -> f64 {
        let p = SvmParams { c: lc.exp2(), gamma: lg.exp2(), platt_holdout: 0.0, ..base.clone() };
        let fold_of: Vec<usize> = {
            let mut idx: Vec<usize> = (0..data.len()).collect();
            idx.shuffle(&mut ChaCha8Rng::seed_from_u64(base.seed ^ 0xF01D));
            let mut f = vec![0; data.len()];
            for (k, &i) in idx.iter().enumerate() {
                f[i] = k % folds;
            }
            f
        };
        let scores: Vec<Scores> = (0..folds)
            .into_par_iter()
            .map(|k| {
                let (tx, ty): (Vec<Input>, Vec<bool>) =
                    (0..data.len()).filter(|&i| fold_of[i] != k).map(|i| (data[i], labels[i])).unzip();
                let svm = smo(&p, &tx, &ty);
                let (dec, lab): (Vec<f64>, Vec<bool>) =
                    (0..data.len()).filter(|&i| fold_of[i] == k).map(|i| (svm.decision(&data[i]), labels[i])).unzip();
                Scores::compute(&dec, &lab, 0.0)
            })
            .collect();
        scores.iter().map(|s| (s.eps_plus + s.eps_minus) / 2.0).sum::<f64>() / folds as f64
    };
    let (mut lc, mut lg) = (base.c.log2(), base.gamma.log2());
    let mut trace = Vec::new();
    let mut best = eval(lc, lg);
    trace.push((lc.exp2(), lg.exp2(), best));
    let mut step = 2.0;
    while step >= 0.25 && trace.len() < max_evals {
        let mut moved = None;
        for (dc, dg) in [(step, 0.0), (-step, 0.0), (0.0, step), (0.0, -step)] {
            if trace.len() >= max_evals {
                break;
            }
            let s = eval(lc + dc, lg + dg);
            trace.push(((lc + dc).exp2(), (lg + dg).exp2(), s));
            if s > best + 1e-4 && moved.is_none_or(|(_, _, b)| s > b) {
                moved = Some((lc + dc, lg + dg, s));
            }
        }
        match moved {
            Some((c, g, s)) => {
                lc = c;
                lg = g;
                best = s;
            }
            None => step /= 2.0,
        }
    }
    SearchResult { c: lc.exp2(), gamma: lg.exp2(), score: best, trace }
}
