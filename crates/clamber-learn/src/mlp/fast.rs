//! Single-precision inference: the layers laid out for SIMD, and one forward pass compiled per instruction set.

use super::layer::{Activation, Layer, MAX_WIDTH};

/// A layer in single precision, laid out for inference without horizontal sums: for each input `i`, the
/// weights to all outputs form one row, `w[i * out_pad ..][.. out_pad]`, so a layer is `n_in` broadcasts of an
/// input multiplied into every output at once (outputs padded to a multiple of 8 with zero weights and biases,
/// so padded outputs stay 0).
#[derive(Debug, Clone)]
pub(super) struct LayerF32 {
    pub(super) n_in: usize,
    /// Output width padded to a multiple of 8.
    pub(super) out_pad: usize,
    pub(super) w: Vec<f32>,
    pub(super) b: Vec<f32>,
}

/// Outputs per block: under AVX2 a block's accumulators, eight 8-lane vectors, stay in registers across the
/// inputs.
pub(super) const BLOCK: usize = 64;

impl LayerF32 {
    pub(super) fn from(l: &Layer) -> LayerF32 {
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
    pub(super) fn forward<const FUSED: bool>(&self, x: &[f32], out: &mut [f32]) {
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
    pub(super) fn block<const N: usize, const FUSED: bool>(&self, x: &[f32], j: usize, out: &mut [f32]) {
        let mut acc: [f32; N] = self.b[j..j + N].try_into().expect("N outputs");
        // The weights of input `i` to every output are row `i` of `w`; rows come from `chunks_exact`, so the
        // loop carries no index arithmetic or bounds check per input.
        for (row, &xi) in self.w.chunks_exact(self.out_pad).zip(x) {
            let row: &[f32; N] = row[j..j + N].try_into().expect("N weights");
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
    pub(super) fn narrow_block<const FUSED: bool>(&self, x: &[f32], j: usize, out: &mut [f32]) {
        let (mut s0, mut s1, mut s2, mut s3) = ([0.0f32; 8], [0.0f32; 8], [0.0f32; 8], [0.0f32; 8]);
        let row = |i: usize| -> &[f32; 8] { self.w[i * self.out_pad + j..][..8].try_into().expect("8 weights") };
        let quads = x.len() / 4;
        let pad = self.out_pad;
        // Four rows of `w` at a time, from `chunks_exact`: no index arithmetic or bounds check per input.
        for (rows, xq) in self.w.chunks_exact(4 * pad).zip(x.chunks_exact(4)) {
            let at = |r: usize| -> &[f32; 8] { rows[r * pad + j..][..8].try_into().expect("8 weights") };
            let (r0, r1, r2, r3) = (at(0), at(1), at(2), at(3));
            for k in 0..8 {
                s0[k] = madd::<FUSED>(r0[k], xq[0], s0[k]);
                s1[k] = madd::<FUSED>(r1[k], xq[1], s1[k]);
                s2[k] = madd::<FUSED>(r2[k], xq[2], s2[k]);
                s3[k] = madd::<FUSED>(r3[k], xq[3], s3[k]);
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
pub(super) fn madd<const FUSED: bool>(w: f32, x: f32, a: f32) -> f32 {
    if FUSED { w.mul_add(x, a) } else { a + w * x }
}

/// The single-precision network: its layers and the instruction set found on this machine.
#[derive(Debug, Clone)]
pub(super) struct Fast {
    pub(super) layers: Vec<LayerF32>,
    /// The widest SIMD instruction set the CPU has, detected once (on x86-64, AVX2 with FMA on most machines
    /// since 2013). The inference loop is compiled for each set and runs under the best one.
    pub(super) arch: pulp::Arch,
}

/// One forward pass, as an operation [`pulp::Arch::dispatch`] compiles for each instruction set.
pub(super) struct Infer<'a, const FUSED: bool> {
    pub(super) layers: &'a [LayerF32],
    /// The first layer's inputs.
    pub(super) input: &'a [f32],
    pub(super) activation: Activation,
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
