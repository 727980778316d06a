//! A multi-layer perceptron classifier trained by backpropagation (the paper's `Theta_NN`, and wider variants).
//!
//! Single-query inference runs in single precision over stack buffers (no allocation), vectorised for the best
//! instruction set the CPU has (see [`Mlp::logit`]); training runs mini-batch Adam on the binary cross-entropy
//! with a deterministic, seeded shuffle.

mod adam;
mod fast;
mod layer;
#[cfg(test)]
mod tests;

use crate::features::{Body, FeatureMap, Input, MAX_INPUTS, Preprocess, Wall};
use rand::SeedableRng;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use adam::Adam;
use fast::{Fast, Infer, LayerF32};
pub use layer::{Activation, Layer, MAX_WIDTH};
use layer::{act, sigmoid};

/// Hyper-parameters of [`Mlp::fit`]. Check them with [`MlpParams::check`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MlpParams {
    /// Input feature map.
    pub feature_map: FeatureMap,
    /// Hidden layer widths.
    pub hidden: Vec<usize>,
    /// Hidden nonlinearity.
    pub activation: Activation,
    /// Passes over the training data.
    pub epochs: usize,
    /// Examples per gradient step.
    pub batch_size: usize,
    /// Adam step size.
    pub learning_rate: f64,
    /// Step size multiplier applied after every epoch.
    pub decay: f64,
    /// L2 penalty on weights.
    pub weight_decay: f64,
    /// Loss weight of feasible examples relative to infeasible ones (trades eps+ against eps-).
    pub positive_weight: f64,
    /// Seed of initialisation and shuffling.
    pub seed: u64,
}

impl MlpParams {
    /// The paper's network: 9 inputs, 100 hidden tanh units, one output. A single tanh layer on raw inputs sits
    /// on a plateau at the default step size (measured: majority-class accuracy after 200 epochs at 2e-3), so it
    /// trains at 1e-2.
    pub fn paper() -> MlpParams {
        MlpParams {
            feature_map: FeatureMap::Raw,
            hidden: vec![100],
            activation: Activation::Tanh,
            learning_rate: 1e-2,
            ..MlpParams::default()
        }
    }
}

impl Default for MlpParams {
    /// clamber's default: geometric features (18 inputs), two ReLU layers of 64.
    fn default() -> Self {
        MlpParams {
            feature_map: FeatureMap::Geometric,
            hidden: vec![64, 64],
            activation: Activation::Relu,
            epochs: 60,
            batch_size: 64,
            learning_rate: 2e-3,
            decay: 0.96,
            weight_decay: 1e-5,
            positive_weight: 1.0,
            seed: 1,
        }
    }
}

/// An invalid hyper-parameter.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("invalid hyper-parameter `{name}`: {reason}")]
pub struct ParamError {
    /// Its name.
    pub name: &'static str,
    /// Why.
    pub reason: String,
}

impl MlpParams {
    /// Checks the hyper-parameters.
    pub fn check(&self) -> Result<(), ParamError> {
        let err = |name, reason: &str| Err(ParamError { name, reason: reason.into() });
        if self.hidden.is_empty() || self.hidden.iter().any(|&w| w == 0 || w > MAX_WIDTH) {
            return err("hidden", &format!("widths must be in 1..={MAX_WIDTH}, at least one layer"));
        }
        if self.epochs == 0 || self.batch_size == 0 {
            return err("epochs/batch_size", "must be positive");
        }
        if !(self.learning_rate > 0.0 && self.learning_rate.is_finite()) {
            return err("learning_rate", "must be positive");
        }
        if !(self.decay > 0.0 && self.decay <= 1.0) {
            return err("decay", "must be in (0, 1]");
        }
        if !(self.weight_decay >= 0.0 && self.positive_weight > 0.0) {
            return err("weight_decay/positive_weight", "must be >= 0 / > 0");
        }
        Ok(())
    }
}

/// A trained network.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Mlp {
    /// Input preprocessing.
    pub pre: Preprocess,
    /// Hidden layers then the output layer (one unit).
    pub layers: Vec<Layer>,
    /// Hidden nonlinearity.
    pub activation: Activation,
    /// Single-precision copy of the layers for inference, built on first use: the baseline x86-64 target has
    /// two f64 lanes but four f32 lanes, and classification does not need double precision.
    #[serde(skip)]
    fast: std::sync::OnceLock<Fast>,
}

impl PartialEq for Mlp {
    fn eq(&self, o: &Mlp) -> bool {
        self.pre == o.pre && self.layers == o.layers && self.activation == o.activation
    }
}

impl Mlp {
    /// Checks a deserialised network: preprocessing of the right size, at least one layer, each layer's
    /// inputs equal to the previous layer's outputs (the first to the preprocessing's), widths in
    /// `1..=MAX_WIDTH`, one output unit, `n_out x n_in` finite weights and `n_out` finite biases.
    /// Inference may index freely once this holds. `what` names the field in errors.
    pub fn validate(&self, what: &str) -> Result<(), String> {
        self.pre.validate(&format!("{what}.pre"))?;
        if self.layers.is_empty() {
            return Err(format!("{what}.layers: a network needs at least one layer"));
        }
        let mut n_in = self.pre.dim();
        for (k, l) in self.layers.iter().enumerate() {
            let at = format!("{what}.layers[{k}]");
            if l.n_in != n_in {
                return Err(format!("{at}.n_in: {} inputs, but the layer before gives {n_in}", l.n_in));
            }
            if l.n_out == 0 || l.n_out > MAX_WIDTH {
                return Err(format!("{at}.n_out: must be in 1..={MAX_WIDTH}, got {}", l.n_out));
            }
            // n_in <= MAX_WIDTH by induction, so the product cannot overflow.
            if l.w.len() != l.n_in * l.n_out {
                return Err(format!("{at}.w: {} weights, expected n_out x n_in = {}", l.w.len(), l.n_in * l.n_out));
            }
            if l.b.len() != l.n_out {
                return Err(format!("{at}.b: {} biases, expected n_out = {}", l.b.len(), l.n_out));
            }
            if let Some(i) = l.w.iter().position(|v| !v.is_finite()) {
                return Err(format!("{at}.w[{i}]: must be a finite number, got {}", l.w[i]));
            }
            if let Some(i) = l.b.iter().position(|v| !v.is_finite()) {
                return Err(format!("{at}.b[{i}]: must be a finite number, got {}", l.b[i]));
            }
            n_in = l.n_out;
        }
        if n_in != 1 {
            return Err(format!("{what}.layers: the last layer must have one output, got {n_in}"));
        }
        Ok(())
    }

    /// The network's output logit for `f`: single-precision inference, SIMD under the best instruction set of
    /// the machine (detected on first use). With AVX2 and FMA (x86-64) and on aarch64 multiply-adds are fused,
    /// and those machines agree to the bit; elsewhere they round twice, and the logit may differ in its last
    /// bits. Within 1e-4 of [`logit_f64`](Self::logit_f64) (relative) for the shipped widths.
    #[inline]
    pub fn logit(&self, f: &Input) -> f64 {
        let fast = self
            .fast
            .get_or_init(|| Fast { layers: self.layers.iter().map(LayerF32::from).collect(), arch: pulp::Arch::new() });
        let mut inp = [0.0; MAX_INPUTS];
        self.pre.apply(f, &mut inp);
        let mut a = [0.0f32; MAX_INPUTS];
        for (d, s) in a.iter_mut().zip(&inp[..self.pre.dim()]) {
            *d = *s as f32;
        }
        let (layers, activation) = (&fast.layers[..], self.activation);
        // Fused multiply-adds where the hardware has them (x86-64 with AVX2 and FMA, every aarch64), so that
        // those machines agree to the bit; elsewhere a fused multiply-add is a slow library call.
        #[cfg(target_arch = "x86_64")]
        if let pulp::Arch::V3(simd) = fast.arch {
            return pulp::Simd::vectorize(simd, Infer::<true> { layers, input: &a[..self.pre.dim()], activation });
        }
        #[cfg(target_arch = "aarch64")]
        return fast.arch.dispatch(Infer::<true> { layers, input: &a[..self.pre.dim()], activation });
        #[allow(unreachable_code)]
        fast.arch.dispatch(Infer::<false> { layers, input: &a[..self.pre.dim()], activation })
    }

    /// The logit in double precision (the reference for the single-precision path).
    pub fn logit_f64(&self, f: &Input) -> f64 {
        let mut a = [0.0; MAX_WIDTH];
        let mut b = [0.0; MAX_WIDTH];
        let mut inp = [0.0; MAX_INPUTS];
        self.pre.apply(f, &mut inp);
        a[..self.pre.dim()].copy_from_slice(&inp[..self.pre.dim()]);
        let last = self.layers.len() - 1;
        for (k, l) in self.layers.iter().enumerate() {
            l.forward(&a[..l.n_in], &mut b[..l.n_out]);
            if k < last {
                for v in &mut b[..l.n_out] {
                    *v = act(self.activation, *v);
                }
            }
            std::mem::swap(&mut a, &mut b);
        }
        a[0]
    }

    /// The same network for one wall and robot: a network whose feature map reads the wall (and the body)
    /// becomes one on [`FeatureMap::Geometric`] whose first layer has those (constant) inputs folded into its
    /// biases, so that a planner's query costs what a wall-free network's does. Any other network is
    /// returned as it is. The two give the same logits on every input at `wall` and `body`, to rounding.
    pub fn specialise(&self, wall: &Wall, body: &Body) -> Mlp {
        if !self.pre.map.reads_wall() && !self.pre.map.reads_body() {
            return self.clone();
        }
        let geo = FeatureMap::Geometric.dim();
        let d = self.pre.dim();
        let mut all = [0.0; MAX_INPUTS];
        let probe = Input { features: [0.0; crate::encoding::FEATURE_DIM], wall: *wall, body: *body };
        self.pre.apply(&probe, &mut all);
        let first = &self.layers[0];
        let mut w = Vec::with_capacity(first.n_out * geo);
        let mut b = first.b.clone();
        for j in 0..first.n_out {
            let row = &first.w[j * d..(j + 1) * d];
            w.extend_from_slice(&row[..geo]);
            b[j] += (geo..d).map(|i| row[i] * all[i]).sum::<f64>();
        }
        let mut layers = self.layers.clone();
        layers[0] = Layer { n_in: geo, n_out: first.n_out, w, b };
        let pre = Preprocess {
            map: FeatureMap::Geometric,
            mean: self.pre.mean[..geo].to_vec(),
            std: self.pre.std[..geo].to_vec(),
        };
        Mlp { pre, layers, activation: self.activation, fast: std::sync::OnceLock::new() }
    }

    /// Probability of feasibility.
    pub fn probability(&self, f: &Input) -> f64 {
        sigmoid(self.logit(f))
    }

    /// Trains a network on `data` (features, labels).
    pub fn fit(params: &MlpParams, data: &[Input], labels: &[bool]) -> Result<Mlp, ParamError> {
        params.check()?;
        if data.is_empty() || data.len() != labels.len() {
            return Err(ParamError { name: "data", reason: "needs as many labels as examples, at least one".into() });
        }
        let pre = Preprocess::fit(params.feature_map, data);
        let mut rng = ChaCha8Rng::seed_from_u64(params.seed);
        let mut widths = vec![pre.dim()];
        widths.extend(&params.hidden);
        widths.push(1);
        let mut layers: Vec<Layer> = widths
            .windows(2)
            .map(|w| {
                // Glorot-uniform initialisation.
                let limit = (6.0 / (w[0] + w[1]) as f64).sqrt();
                let weights = (0..w[0] * w[1]).map(|_| rand::RngExt::random_range(&mut rng, -limit..limit)).collect();
                Layer { n_in: w[0], n_out: w[1], w: weights, b: vec![0.0; w[1]] }
            })
            .collect();
        let inputs: Vec<Vec<f64>> = data
            .iter()
            .map(|f| {
                let mut v = vec![0.0; pre.dim()];
                pre.apply(f, &mut v);
                v
            })
            .collect();
        let mut adam = Adam::new(&layers);
        let mut order: Vec<usize> = (0..data.len()).collect();
        let mut lr = params.learning_rate;
        let mut grads: Vec<Layer> =
            layers.iter().map(|l| Layer { w: vec![0.0; l.w.len()], b: vec![0.0; l.b.len()], ..*l }).collect();
        let n_layers = layers.len();
        let mut acts: Vec<Vec<f64>> = widths.iter().map(|&w| vec![0.0; w]).collect();
        let mut pre_acts: Vec<Vec<f64>> = widths.iter().map(|&w| vec![0.0; w]).collect();
        let mut deltas: Vec<Vec<f64>> = widths.iter().map(|&w| vec![0.0; w]).collect();
        for _epoch in 0..params.epochs {
            order.shuffle(&mut rng);
            for batch in order.chunks(params.batch_size) {
                for g in &mut grads {
                    g.w.iter_mut().for_each(|v| *v = 0.0);
                    g.b.iter_mut().for_each(|v| *v = 0.0);
                }
                for &i in batch {
                    acts[0].copy_from_slice(&inputs[i]);
                    for k in 0..n_layers {
                        let (lo, hi) = acts.split_at_mut(k + 1);
                        layers[k].forward(&lo[k], &mut pre_acts[k + 1]);
                        for (o, &z) in hi[0].iter_mut().zip(&pre_acts[k + 1]) {
                            *o = if k + 1 < n_layers { act(params.activation, z) } else { z };
                        }
                    }
                    let z = acts[n_layers][0];
                    let y = if labels[i] { 1.0 } else { 0.0 };
                    let w = if labels[i] { params.positive_weight } else { 1.0 };
                    // d(BCE with logits)/dz = sigmoid(z) - y.
                    deltas[n_layers][0] = w * (sigmoid(z) - y);
                    for k in (0..n_layers).rev() {
                        let l = &layers[k];
                        let (dlo, dhi) = deltas.split_at_mut(k + 1);
                        let d_out = &dhi[0];
                        let g = &mut grads[k];
                        for j in 0..l.n_out {
                            let dj = d_out[j];
                            if dj == 0.0 {
                                continue;
                            }
                            g.b[j] += dj;
                            let row = &mut g.w[j * l.n_in..(j + 1) * l.n_in];
                            for (gw, a) in row.iter_mut().zip(&acts[k]) {
                                *gw += dj * a;
                            }
                        }
                        if k > 0 {
                            let d_in = &mut dlo[k];
                            d_in.iter_mut().for_each(|v| *v = 0.0);
                            for j in 0..l.n_out {
                                let dj = d_out[j];
                                if dj == 0.0 {
                                    continue;
                                }
                                let row = &l.w[j * l.n_in..(j + 1) * l.n_in];
                                for (d, w) in d_in.iter_mut().zip(row) {
                                    *d += dj * w;
                                }
                            }
                            for (d, (&z, &a)) in d_in.iter_mut().zip(pre_acts[k].iter().zip(&acts[k])) {
                                *d *= match params.activation {
                                    Activation::Tanh => 1.0 - a * a,
                                    Activation::Relu => {
                                        if z > 0.0 {
                                            1.0
                                        } else {
                                            0.0
                                        }
                                    }
                                };
                            }
                        }
                    }
                }
                let scale = 1.0 / batch.len() as f64;
                adam.step(&mut layers, &grads, scale, lr, params.weight_decay);
            }
            lr *= params.decay;
        }
        Ok(Mlp { pre, layers, activation: params.activation, fast: std::sync::OnceLock::new() })
    }
}
