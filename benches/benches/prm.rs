//! One-step PRM and transition-sampler benchmarks on the demo problem's stances.
//! Run: `cargo bench -p clamber-benches --bench prm` (or `just bench`). Medians go to docs/performance.md.

use clamber_model::{Config, Problem, Stance};
use clamber_prm::{Budget, PrmSettings, StanceSampler, prm};
use clamber_statics::Statics;
use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// The symmetric start of `fixtures/problems/symmetric.ron`.
fn demo() -> Statics {
    let p = Problem::load(concat!(env!("CARGO_MANIFEST_DIR"), "/../fixtures/problems/symmetric.ron")).unwrap();
    Statics::new(p.robot, p.terrain)
}

/// Query endpoints: pairs of feasible configurations on the same branch combination (seeded).
fn endpoints(statics: &Statics, stance: Stance, n: usize) -> Vec<(Config, Config)> {
    let mut s = StanceSampler::new(statics.checker(stance, stance.limbs()).unwrap());
    let mut rng = ChaCha8Rng::seed_from_u64(42);
    let space = clamber_prm::StanceSpace::new(statics.checker(stance, stance.limbs()).unwrap());
    let mut out = Vec::new();
    while out.len() < n {
        let a = *s.sample(&mut rng, &Budget::count(100_000)).config().unwrap();
        let b = *s.sample(&mut rng, &Budget::count(100_000)).config().unwrap();
        if space.point(&a).key == space.point(&b).key {
            out.push((a, b));
        }
    }
    out
}

fn one_step(c: &mut Criterion) {
    let statics = demo();
    let four = Stance::new([Some(0), Some(1), Some(2), Some(3)]);
    let mut group = c.benchmark_group("prm/query");
    group.sample_size(20);
    for (name, stance) in [("4hold", four), ("3hold", four.release(0))] {
        let queries = endpoints(&statics, stance, 16);
        for budget in [50u64, 200, 800] {
            let settings = PrmSettings { budget: Budget::count(budget), ..Default::default() };
            let mut k = 0;
            group.bench_with_input(BenchmarkId::new(name, budget), &settings, |b, settings| {
                b.iter(|| {
                    k = (k + 1) % queries.len();
                    let (a, g) = &queries[k];
                    let mut rng = ChaCha8Rng::seed_from_u64(k as u64);
                    prm::plan(&statics, stance, a, g, settings, &mut rng, None).unwrap()
                })
            });
        }
    }
    group.finish();
    let mut sampler = StanceSampler::transition(&statics, four, 0).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    c.bench_function("prm/transition_sampler/witness_demo_limb0", |b| {
        b.iter(|| sampler.sample(&mut rng, &Budget::count(100_000)))
    });
    // One try, feasible or not: what a draw that finds nothing (most of a tall wall's sampling) costs per
    // sample. Most tries fail the reach test before any IK.
    c.bench_function("prm/transition_sampler/try_once_demo_limb0", |b| b.iter(|| sampler.try_once(&mut rng)));
}

criterion_group!(benches, one_step);
criterion_main!(benches);
