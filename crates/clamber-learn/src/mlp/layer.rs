//! The network's parts in double precision: layers, activations, the width bound.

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
    pub(super) fn forward(&self, x: &[f64], out: &mut [f64]) {
        for j in 0..self.n_out {
            out[j] = self.b[j] + dot(&self.w[j * self.n_in..(j + 1) * self.n_in], x);
        }
    }
}

#[inline]
pub(super) fn act(a: Activation, v: f64) -> f64 {
    match a {
        Activation::Tanh => v.tanh(),
        Activation::Relu => v.max(0.0),
    }
}

#[inline]
pub(super) fn sigmoid(v: f64) -> f64 {
    1.0 / (1.0 + (-v).exp())
}
