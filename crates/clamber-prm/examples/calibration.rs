//! docs/model.md section 7's calibration: the fraction of random transitions a 1000-sample sampler finds feasible.
//!
//! The new hold (the free limb's, limb 0) is at the origin; the three shared holds are at offsets uniform in
//! `[-h, h]^2`; all normals are uniform. docs/model.md reports about 3% for h = 0.6 and 1.9% for h = 0.8.
//!
//! Run: `cargo run --release -p clamber-prm --example calibration -- [COUNT] [SEED] [BUDGET]`

use clamber_model::{HoldId, HoldSpec, Robot, Stance, Terrain, TerrainSpec};
use clamber_prm::{Budget, StanceSampler};
use clamber_statics::Statics;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let count: u64 = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(4000);
    let seed: u64 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(1);
    let budget: u64 = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(1000);
    for half in [0.6, 0.8] {
        let t0 = std::time::Instant::now();
        let (feasible, samples): (u64, u64) = (0..count)
            .into_par_iter()
            .map(|i| {
                let mut rng = ChaCha8Rng::seed_from_u64(seed.wrapping_mul(1_000_003).wrapping_add(i));
                let mut holds =
                    vec![HoldSpec { id: HoldId(0), x: 0.0, y: 0.0, normal_deg: rng.random_range(0.0..360.0) }];
                for id in 1..4 {
                    holds.push(HoldSpec {
                        id: HoldId(id),
                        x: rng.random_range(-half..half),
                        y: rng.random_range(-half..half),
                        normal_deg: rng.random_range(0.0..360.0),
                    });
                }
                let terrain = Terrain::from_spec(&TerrainSpec { incline_deg: 60.0, friction: 0.5, holds }).unwrap();
                let statics = Statics::new(Robot::lemur2b(), terrain);
                let stance = Stance::new([Some(0), Some(1), Some(2), Some(3)]);
                let mut sampler = StanceSampler::transition(&statics, stance, 0).unwrap();
                let out = sampler.sample(&mut rng, &Budget::count(budget));
                (out.config().is_some() as u64, out.samples())
            })
            .reduce(|| (0, 0), |a, b| (a.0 + b.0, a.1 + b.1));
        let secs = t0.elapsed().as_secs_f64();
        println!(
            "offsets in [-{half}, {half}]^2: {feasible}/{count} feasible = {:.2}% ({samples} samples, {:.0} samples/s on all cores, {secs:.1} s)",
            100.0 * feasible as f64 / count as f64,
            samples as f64 / secs
        );
    }
}
