//! Inference against the double-precision reference, and the fused and plain passes.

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

/// The fused pass of a fixed 18-64-64-1 network on fixed inputs, bit for bit: the order of the multiply-adds is
/// part of what a seed means (plans choose among transitions by these probabilities), so a change to the
/// inference loops that reorders them fails here rather than in a plan. The dispatched pass agrees to the bit
/// wherever it runs fused (x86-64 with AVX2 and FMA, aarch64).
#[test]
fn fused_inference_is_bit_stable() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let m = network(&[64, 64], Activation::Relu, &mut rng);
    let layers: Vec<LayerF32> = m.layers.iter().map(LayerF32::from).collect();
    let wall = Wall { incline_deg: 60.0, friction: 0.5 };
    let body = Body::of(clamber_model::Robot::lemur2b().spec());
    let mut bits = Vec::new();
    for _ in 0..4 {
        let features = std::array::from_fn(|_| rng.random_range(-1.0..1.0));
        let input: Vec<f32> = features.iter().map(|&v| v as f32).collect();
        let fused =
            Infer::<true> { layers: &layers, input: &input, activation: Activation::Relu }.with_simd(pulp::Scalar);
        let dispatched = m.logit(&Input { features, wall, body });
        let runs_fused = cfg!(target_arch = "aarch64") || matches!(pulp::Arch::new(), pulp::Arch::V3(_));
        if runs_fused {
            assert_eq!(dispatched.to_bits(), fused.to_bits(), "dispatched {dispatched} against fused {fused}");
        }
        bits.push((fused as f32).to_bits());
    }
    assert_eq!(bits, [1098531020, 1090447324, 1099092674, 1099781857], "logits {bits:?}");
}
