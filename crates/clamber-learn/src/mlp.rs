//! A multi-layer perceptron classifier trained by backpropagation (the paper's `Theta_NN`, and wider variants).
//!
//! Single-query inference runs in single precision over stack buffers (no allocation), vectorised for the best
//! instruction set the CPU has (see [`Mlp::logit`]); training runs mini-batch Adam on the binary cross-entropy
//! with a deterministic, seeded shuffle.

use crate::features::{Body, FeatureMap, Input, MAX_INPUTS, Preprocess, Wall};
use rand::SeedableRng;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// Largest hidden layer width (stack buffers).
pub const MAX_WIDTH: usize = 256;

const _: () = assert!(MAX_WIDTH.is_multiple_of(8) && crate::features::MAX_INPUTS <= MAX_WIDTH);

/// Hidden-layer nonlinearity.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Activation {
    /// `tanh` (the classic backpropagation network).
    Tanh,
    /// `max(0, x)`.
    Relu,
}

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

/// Dot product with four independent accumulators, so the compiler can vectorise it (a single accumulator
/// forbids reassociation).
#[inline]
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let mut acc = [0.0f64; 4];
    let (ca, cb) = (a.chunks_exact(4), b.chunks_exact(4));
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        acc[0] += x[0] * y[0];
        acc[1] += x[1] * y[1];
        acc[2] += x[2] * y[2];
        acc[3] += x[3] * y[3];
    }
    let mut s = (acc[0] + acc[1]) + (acc[2] + acc[3]);
    for (x, y) in ra.iter().zip(rb) {
        s += x * y;
    }
    s
}

/// One dense layer: `out = W in + b`, `W` row-major `n_out x n_in`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Layer {
    /// Inputs.
    pub n_in: usize,
    /// Outputs.
    pub n_out: usize,
    /// Weights.
    pub w: Vec<f64>,
    /// Biases.
    pub b: Vec<f64>,
}

impl Layer {
    #[inline]
    fn forward(&self, x: &[f64], out: &mut [f64]) {
        for j in 0..self.n_out {
            out[j] = self.b[j] + dot(&self.w[j * self.n_in..(j + 1) * self.n_in], x);
        }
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

/// A layer in single precision, laid out for inference without horizontal sums: for each input `i`, the
/// weights to all outputs form one row, `w[i * out_pad ..][.. out_pad]`, so a layer is `n_in` broadcasts of an
/// input multiplied into every output at once (outputs padded to a multiple of 8 with zero weights and biases,
/// so padded outputs stay 0).
#[derive(Debug, Clone)]
struct LayerF32 {
    n_in: usize,
    /// Output width padded to a multiple of 8.
    out_pad: usize,
    w: Vec<f32>,
    b: Vec<f32>,
}

/// Outputs per block: under AVX2 a block's accumulators, eight 8-lane vectors, stay in registers across the
/// inputs.
const BLOCK: usize = 64;

impl LayerF32 {
    fn from(l: &Layer) -> LayerF32 {
        let out_pad = l.n_out.div_ceil(8) * 8;
        let mut w = vec![0.0f32; l.n_in * out_pad];
        for i in 0..l.n_in {
            for j in 0..l.n_out {
                w[i * out_pad + j] = l.w[j * l.n_in + i] as f32;
            }
        }
        let mut b = vec![0.0f32; out_pad];
        for (d, s) in b.iter_mut().zip(&l.b) {
            *d = *s as f32;
        }
        LayerF32 { n_in: l.n_in, out_pad, w, b }
    }

    /// Reads `n_in` inputs from `x`; writes `out_pad` outputs to `out`: each output's bias plus its products
    /// `w * x`, in a fixed order. `FUSED`: multiply-adds round once (the fused instruction), else twice.
    #[inline(always)]
    fn forward<const FUSED: bool>(&self, x: &[f32], out: &mut [f32]) {
        let x = &x[..self.n_in];
        let mut j = 0;
        while j + BLOCK <= self.out_pad {
            self.block::<BLOCK, FUSED>(x, j, out);
            j += BLOCK;
        }
        while j + 8 <= self.out_pad {
            self.narrow_block::<FUSED>(x, j, out);
            j += 8;
        }
    }

    /// Outputs `j .. j + N`, the inputs added in order (a block's `N` independent sums hide the latency of
    /// each addition).
    #[inline(always)]
    fn block<const N: usize, const FUSED: bool>(&self, x: &[f32], j: usize, out: &mut [f32]) {
        let mut acc: [f32; N] = self.b[j..j + N].try_into().expect("N outputs");
        for (i, &xi) in x.iter().enumerate() {
            let row: &[f32; N] = self.w[i * self.out_pad + j..][..N].try_into().expect("N weights");
            for k in 0..N {
                acc[k] = madd::<FUSED>(row[k], xi, acc[k]);
            }
        }
        out[j..j + N].copy_from_slice(&acc);
    }

    /// Outputs `j .. j + 8` (the output layer's one unit, padded): with one vector of sums, each addition
    /// would wait for the one before, so the inputs go into four partial sums, by input index modulo 4,
    /// added as `(bias + s0 + s1) + (s2 + s3)`.
    #[inline(always)]
    fn narrow_block<const FUSED: bool>(&self, x: &[f32], j: usize, out: &mut [f32]) {
        let (mut s0, mut s1, mut s2, mut s3) = ([0.0f32; 8], [0.0f32; 8], [0.0f32; 8], [0.0f32; 8]);
        let row = |i: usize| -> &[f32; 8] { self.w[i * self.out_pad + j..][..8].try_into().expect("8 weights") };
        let quads = x.len() / 4;
        for q in 0..quads {
            let i = 4 * q;
            let (r0, r1, r2, r3) = (row(i), row(i + 1), row(i + 2), row(i + 3));
            for k in 0..8 {
                s0[k] = madd::<FUSED>(r0[k], x[i], s0[k]);
                s1[k] = madd::<FUSED>(r1[k], x[i + 1], s1[k]);
                s2[k] = madd::<FUSED>(r2[k], x[i + 2], s2[k]);
                s3[k] = madd::<FUSED>(r3[k], x[i + 3], s3[k]);
            }
        }
        for (i, &xi) in x.iter().enumerate().skip(4 * quads) {
            let r = row(i);
            let acc = match i % 4 {
                0 => &mut s0,
                1 => &mut s1,
                _ => &mut s2,
            };
            for k in 0..8 {
                acc[k] = madd::<FUSED>(r[k], xi, acc[k]);
            }
        }
        let acc = [s0, s1, s2, s3];
        for k in 0..8 {
            out[j + k] = (self.b[j + k] + acc[0][k] + acc[1][k]) + (acc[2][k] + acc[3][k]);
        }
    }
}

/// `w * x + a`, rounded once (`FUSED`) or twice.
#[inline(always)]
fn madd<const FUSED: bool>(w: f32, x: f32, a: f32) -> f32 {
    if FUSED { w.mul_add(x, a) } else { a + w * x }
}

/// The single-precision network: its layers and the instruction set found on this machine.
#[derive(Debug, Clone)]
struct Fast {
    layers: Vec<LayerF32>,
    /// The widest SIMD instruction set the CPU has, detected once (on x86-64, AVX2 with FMA on most machines
    /// since 2013). The inference loop is compiled for each set and runs under the best one.
    arch: pulp::Arch,
}

/// One forward pass, as an operation [`pulp::Arch::dispatch`] compiles for each instruction set.
struct Infer<'a, const FUSED: bool> {
    layers: &'a [LayerF32],
    /// The first layer's inputs.
    input: &'a [f32],
    activation: Activation,
}

impl<const FUSED: bool> pulp::WithSimd for Infer<'_, FUSED> {
    type Output = f64;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _: S) -> f64 {
        let (mut a, mut b) = ([0.0f32; MAX_WIDTH], [0.0f32; MAX_WIDTH]);
        a[..self.input.len()].copy_from_slice(self.input);
        let (mut from, mut to) = (&mut a, &mut b);
        let last = self.layers.len() - 1;
        for (k, l) in self.layers.iter().enumerate() {
            l.forward::<FUSED>(&from[..], &mut to[..]);
            if k < last {
                let out = &mut to[..l.out_pad];
                match self.activation {
                    Activation::Relu => out.iter_mut().for_each(|v| *v = v.max(0.0)),
                    Activation::Tanh => out.iter_mut().for_each(|v| *v = v.tanh()),
                }
            }
            std::mem::swap(&mut from, &mut to);
        }
        from[0] as f64
    }
}

#[inline]
fn act(a: Activation, v: f64) -> f64 {
    match a {
        Activation::Tanh => v.tanh(),
        Activation::Relu => v.max(0.0),
    }
}

#[inline]
fn sigmoid(v: f64) -> f64 {
    1.0 / (1.0 + (-v).exp())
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

struct Adam {
    m: Vec<(Vec<f64>, Vec<f64>)>,
    v: Vec<(Vec<f64>, Vec<f64>)>,
    t: i32,
}

impl Adam {
    fn new(layers: &[Layer]) -> Adam {
        let zeros = || layers.iter().map(|l| (vec![0.0; l.w.len()], vec![0.0; l.b.len()])).collect();
        Adam { m: zeros(), v: zeros(), t: 0 }
    }

    fn step(&mut self, layers: &mut [Layer], grads: &[Layer], scale: f64, lr: f64, wd: f64) {
        const B1: f64 = 0.9;
        const B2: f64 = 0.999;
        const EPS: f64 = 1e-8;
        self.t += 1;
        let c1 = 1.0 - B1.powi(self.t);
        let c2 = 1.0 - B2.powi(self.t);
        for (k, l) in layers.iter_mut().enumerate() {
            let upd = |p: &mut [f64], g: &[f64], m: &mut [f64], v: &mut [f64], decay: f64| {
                for i in 0..p.len() {
                    let gi = g[i] * scale + decay * p[i];
                    m[i] = B1 * m[i] + (1.0 - B1) * gi;
                    v[i] = B2 * v[i] + (1.0 - B2) * gi * gi;
                    p[i] -= lr * (m[i] / c1) / ((v[i] / c2).sqrt() + EPS);
                }
            };
            let (mw, mb) = &mut self.m[k];
            let (vw, vb) = &mut self.v[k];
            upd(&mut l.w, &grads[k].w, mw, vw, wd);
            upd(&mut l.b, &grads[k].b, mb, vb, 0.0);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::features::{Body, Input, Preprocess, Wall};
    use pulp::WithSimd;
    use rand::RngExt;

    fn network(widths: &[usize], activation: Activation, rng: &mut ChaCha8Rng) -> Mlp {
        let dim = FeatureMap::Raw.dim();
        let mut layers = Vec::new();
        let mut n_in = dim;
        for &n_out in widths.iter().chain([&1]) {
            let w = (0..n_in * n_out).map(|_| rng.random_range(-1.0..1.0)).collect();
            let b = (0..n_out).map(|_| rng.random_range(-1.0..1.0)).collect();
            layers.push(Layer { n_in, n_out, w, b });
            n_in = n_out;
        }
        let pre = Preprocess { map: FeatureMap::Raw, mean: vec![0.0; dim], std: vec![1.0; dim] };
        Mlp { pre, layers, activation, fast: std::sync::OnceLock::new() }
    }

    /// Both multiply-add variants of the single-precision pass agree with each other and with the double-precision
    /// reference, for widths that fill whole blocks, narrow blocks and padded lanes.
    #[test]
    fn fused_and_unfused_inference_agree_with_the_reference() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let wall = Wall { incline_deg: 60.0, friction: 0.5 };
        let body = Body::of(clamber_model::Robot::lemur2b().spec());
        for widths in [&[5][..], &[8, 13], &[64, 64], &[72, 3], &[128, 64], &[256, 130]] {
            for activation in [Activation::Relu, Activation::Tanh] {
                let m = network(widths, activation, &mut rng);
                let layers: Vec<LayerF32> = m.layers.iter().map(LayerF32::from).collect();
                for _ in 0..50 {
                    let features = std::array::from_fn(|_| rng.random_range(-1.0..1.0));
                    let f = Input { features, wall, body };
                    let input: Vec<f32> = features.iter().map(|&v| v as f32).collect();
                    let fused = Infer::<true> { layers: &layers, input: &input, activation }.with_simd(pulp::Scalar);
                    let plain = Infer::<false> { layers: &layers, input: &input, activation }.with_simd(pulp::Scalar);
                    let (reference, dispatched) = (m.logit_f64(&f), m.logit(&f));
                    let tol = 1e-4 * (1.0 + reference.abs()) * widths.iter().sum::<usize>() as f64 / 64.0;
                    for v in [fused, plain, dispatched] {
                        assert!((v - reference).abs() < tol, "{widths:?} {activation:?}: {v} vs {reference}");
                    }
                }
            }
        }
    }
}
