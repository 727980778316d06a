//! Success rate of the transition sampler against its budget, on a fixed set of feasible transitions, and its
//! single-thread speed. The figures in docs/performance.md come from this program.
//!
//! Transitions are drawn as in docs/model.md section 7's calibration (free limb 0's hold at the origin, shared holds
//! uniform in [-0.6, 0.6]^2, normals uniform, 60-degree wall); those for which a 200,000-sample run finds a
//! witness form the fixed set. Each is then sampled with 10 fresh seeds per budget.
//!
//! Run: `cargo run --release -p clamber-prm --example sampler_budget -- [TRANSITIONS] [SEED]`

use clamber_model::{HoldId, HoldSpec, Robot, Stance, Terrain, TerrainSpec};
use clamber_prm::{Budget, StanceSampler};
use clamber_statics::Statics;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use std::time::Instant;

fn transition(seed: u64) -> Statics {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut holds = vec![HoldSpec { id: HoldId(0), x: 0.0, y: 0.0, normal_deg: rng.random_range(0.0..360.0) }];
    for id in 1..4 {
        holds.push(HoldSpec {
            id: HoldId(id),
            x: rng.random_range(-0.6..0.6),
            y: rng.random_range(-0.6..0.6),
            normal_deg: rng.random_range(0.0..360.0),
        });
    }
    Statics::new(
        Robot::lemur2b(),
        Terrain::from_spec(&TerrainSpec { incline_deg: 60.0, friction: 0.5, holds }).unwrap(),
    )
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let wanted: usize = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(100);
    let seed: u64 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(1);
    let stance = Stance::new([Some(0), Some(1), Some(2), Some(3)]);
    // The fixed set: feasible transitions, found with a long budget (in parallel; only the set matters).
    let mut set = Vec::new();
    let mut next = 0u64;
    while set.len() < wanted {
        let batch: Vec<u64> = (next..next + 512).collect();
        next += 512;
        let found: Vec<u64> = batch
            .into_par_iter()
            .filter(|&i| {
                let s = transition(seed * 1_000_003 + i);
                let mut sampler = StanceSampler::transition(&s, stance, 0).unwrap();
                sampler.sample(&mut ChaCha8Rng::seed_from_u64(i), &Budget::count(200_000)).config().is_some()
            })
            .collect();
        set.extend(found);
    }
    set.truncate(wanted);
    println!("fixed set: {} feasible transitions (of the first {next} drawn)", set.len());
    println!("| budget (samples) | success rate | mean samples to success | single-thread samples/s |");
    println!("|---|---|---|---|");
    let statics: Vec<Statics> = set.iter().map(|&i| transition(seed * 1_000_003 + i)).collect();
    for budget in [10u64, 30, 100, 300, 1_000, 3_000, 10_000, 30_000] {
        let (mut ok, mut runs, mut samples, mut to_success) = (0u64, 0u64, 0u64, 0u64);
        let t0 = Instant::now();
        for (k, s) in statics.iter().enumerate() {
            let mut sampler = StanceSampler::transition(s, stance, 0).unwrap();
            for r in 0..10u64 {
                let mut rng = ChaCha8Rng::seed_from_u64(0x5A3 ^ (k as u64 * 1000 + r));
                let out = sampler.sample(&mut rng, &Budget::count(budget));
                runs += 1;
                samples += out.samples();
                if out.config().is_some() {
                    ok += 1;
                    to_success += out.samples();
                }
            }
        }
        let secs = t0.elapsed().as_secs_f64();
        println!(
            "| {budget} | {:.1}% | {:.0} | {:.2e} |",
            100.0 * ok as f64 / runs as f64,
            if ok > 0 { to_success as f64 / ok as f64 } else { f64::NAN },
            samples as f64 / secs
        );
    }
}
