//! Feature maps: from the canonical 9 features to a model's inputs, with standardisation.

use crate::encoding::{FEATURE_DIM, Features};
use serde::{Deserialize, Serialize};

/// How canonical features become model inputs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum FeatureMap {
    /// The 9 canonical features as they are (the paper's parameterisation).
    Raw,
    /// Per shared hold: `dx, dy, cos n, sin n` (no wrap-around at downward normals), plus the distance of
    /// each shared hold from the free hold and the three distances between shared holds (what reach
    /// depends on): 18 inputs.
    Geometric,
}

impl FeatureMap {
    /// Number of inputs the map produces.
    pub fn dim(self) -> usize {
        match self {
            FeatureMap::Raw => FEATURE_DIM,
            FeatureMap::Geometric => 18,
        }
    }

    /// Writes the inputs of `f` into `out` (length [`dim`](Self::dim)).
    #[inline]
    pub fn apply(self, f: &Features, out: &mut [f64]) {
        match self {
            FeatureMap::Raw => out[..FEATURE_DIM].copy_from_slice(f),
            FeatureMap::Geometric => {
                let p = |k: usize| (f[3 * k], f[3 * k + 1]);
                for k in 0..3 {
                    let (x, y) = p(k);
                    let (s, c) = f[3 * k + 2].sin_cos();
                    out[4 * k] = x;
                    out[4 * k + 1] = y;
                    out[4 * k + 2] = c;
                    out[4 * k + 3] = s;
                    out[12 + k] = (x * x + y * y).sqrt();
                }
                for (i, (a, b)) in [(0, 1), (1, 2), (0, 2)].into_iter().enumerate() {
                    let (pa, pb) = (p(a), p(b));
                    out[15 + i] = ((pa.0 - pb.0).powi(2) + (pa.1 - pb.1).powi(2)).sqrt();
                }
            }
        }
    }
}

/// A feature map followed by per-input standardisation `(v - mean) / std`, fitted on training data.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Preprocess {
    /// The map.
    pub map: FeatureMap,
    /// Per-input mean.
    pub mean: Vec<f64>,
    /// Per-input standard deviation (never 0).
    pub std: Vec<f64>,
}

/// The largest input dimension of any feature map (stack buffers).
pub const MAX_INPUTS: usize = 18;

impl Preprocess {
    /// Fits the standardisation of `map` on `data`.
    pub fn fit(map: FeatureMap, data: &[Features]) -> Preprocess {
        let d = map.dim();
        let mut mean = vec![0.0; d];
        let mut sq = vec![0.0; d];
        let mut buf = [0.0; MAX_INPUTS];
        for f in data {
            map.apply(f, &mut buf);
            for i in 0..d {
                mean[i] += buf[i];
                sq[i] += buf[i] * buf[i];
            }
        }
        let n = data.len().max(1) as f64;
        let std = (0..d)
            .map(|i| {
                let m = mean[i] / n;
                let v = (sq[i] / n - m * m).max(0.0).sqrt();
                if v > 1e-12 { v } else { 1.0 }
            })
            .collect();
        for m in &mut mean {
            *m /= n;
        }
        Preprocess { map, mean, std }
    }

    /// Checks a deserialised preprocessing: one finite mean and one finite positive standard deviation per
    /// input of the map. `what` names the field in the error (e.g. `model.Mlp.pre`).
    pub fn validate(&self, what: &str) -> Result<(), String> {
        let d = self.dim();
        for (name, v) in [("mean", &self.mean), ("std", &self.std)] {
            if v.len() != d {
                return Err(format!(
                    "{what}.{name}: {} values, but the {:?} feature map has {d} inputs",
                    v.len(),
                    self.map
                ));
            }
        }
        if let Some(i) = self.mean.iter().position(|m| !m.is_finite()) {
            return Err(format!("{what}.mean[{i}]: must be a finite number, got {}", self.mean[i]));
        }
        if let Some(i) = self.std.iter().position(|s| !(s.is_finite() && *s > 0.0)) {
            return Err(format!("{what}.std[{i}]: must be a finite positive number, got {}", self.std[i]));
        }
        Ok(())
    }

    /// Input dimension.
    pub fn dim(&self) -> usize {
        self.map.dim()
    }

    /// Standardised inputs of `f` into `out`.
    #[inline]
    pub fn apply(&self, f: &Features, out: &mut [f64]) {
        self.map.apply(f, out);
        for i in 0..self.dim() {
            out[i] = (out[i] - self.mean[i]) / self.std[i];
        }
    }
}
