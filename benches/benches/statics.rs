//! Micro-benchmarks of layers 1-2: kinematics, collision, strips, equilibrium LPs, the full check.
//! Run: `cargo bench -p clamber-benches --bench statics` (or `just bench`). Medians go to docs/performance.md.

use clamber_benches::{feasible_instance, instances};
use clamber_model::{Branch, HoldId, Stance};
use clamber_statics::Statics;
use clamber_statics::collision::{first_collision, segment_distance_sq};
use clamber_statics::equilibrium::{EquilibriumLp, Strip, SupportGeometry, fast, reference};
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

const STANCE: Stance = Stance([Some(HoldId(0)), Some(HoldId(1)), Some(HoldId(2)), Some(HoldId(3))]);

fn kinematics(c: &mut Criterion) {
    let inst = feasible_instance();
    let hand = inst.robot.hand_position(&inst.q, 1);
    c.bench_function("model/limb_ik", |b| {
        b.iter(|| inst.robot.limb_ik(black_box(0.0), 0.0, 0.0, 1, black_box(hand), Branch::Negative))
    });
    // The kinematics' sine and cosine (clamber_model::sin_cos, the libm crate) against the platform's, over
    // 1024 arguments in [-4, 4] per iteration.
    let args: Vec<f64> = (0..1024).map(|i| -4.0 + 8.0 * (i as f64 * 0.618_034).fract()).collect();
    c.bench_function("model/sin_cos/1024/libm", |b| {
        b.iter(|| {
            black_box(&args)
                .iter()
                .map(|&t| {
                    let (s, c) = clamber_model::sin_cos(t);
                    s + c
                })
                .sum::<f64>()
        })
    });
    c.bench_function("model/sin_cos/1024/std", |b| {
        b.iter(|| {
            black_box(&args)
                .iter()
                .map(|&t| {
                    let (s, c) = t.sin_cos();
                    s + c
                })
                .sum::<f64>()
        })
    });
    c.bench_function("model/forward_kinematics+com", |b| {
        b.iter(|| {
            let p = inst.robot.forward(black_box(&inst.q));
            inst.robot.center_of_mass(&p)
        })
    });
}

fn collision(c: &mut Criterion) {
    let inst = feasible_instance();
    let pose = inst.robot.forward(&inst.q);
    c.bench_function("statics/collision/full_check_closed_form", |b| {
        b.iter(|| first_collision(&inst.robot, black_box(&pose)))
    });
    let l = pose.limbs;
    c.bench_function("statics/collision/segment_pair_closed_form", |b| {
        b.iter(|| segment_distance_sq(black_box(l[0].elbow), l[0].hand, black_box(l[1].elbow), l[1].hand) < 0.0016)
    });
    use parry2d_f64::math::{Pose, Vector};
    let cap = |p: clamber_model::Vector2<f64>, q: clamber_model::Vector2<f64>| {
        parry2d_f64::shape::Capsule::new(Vector::new(p.x, p.y), Vector::new(q.x, q.y), 0.02)
    };
    let (c0, c1) = (cap(l[0].elbow, l[0].hand), cap(l[1].elbow, l[1].hand));
    let id = Pose::identity();
    c.bench_function("statics/collision/segment_pair_parry2d_capsules", |b| {
        b.iter(|| parry2d_f64::query::intersection_test(&id, black_box(&c0), &id, black_box(&c1)).unwrap())
    });
}

fn equilibrium(c: &mut Criterion) {
    let insts = instances(7, 256);
    let lps: Vec<(SupportGeometry, EquilibriumLp)> = insts
        .iter()
        .map(|i| {
            let holds = std::array::from_fn(|l| i.terrain.hold(HoldId(l as u32)));
            let g = SupportGeometry::new(&i.robot, &i.terrain, i.support, &holds);
            let pose = i.robot.forward(&i.q);
            let lp = EquilibriumLp::new(&g, &pose, i.robot.center_of_mass(&pose));
            (g, lp)
        })
        .collect();
    let mut k = 0;
    c.bench_function("statics/strip/build_two_lps_clarabel", |b| {
        b.iter(|| {
            k = (k + 1) % lps.len();
            Strip::compute_reference(black_box(&lps[k].0)).unwrap()
        })
    });
    c.bench_function("statics/strip/build_vertices_and_rays", |b| {
        b.iter(|| {
            k = (k + 1) % lps.len();
            Strip::compute(black_box(&lps[k].0)).unwrap()
        })
    });
    let strip = Strip::compute(&lps[0].0).unwrap();
    c.bench_function("statics/strip/test", |b| b.iter(|| black_box(strip).contains(black_box(0.01))));
    c.bench_function("statics/equilibrium/lp_build", |b| {
        let i = &insts[0];
        let pose = i.robot.forward(&i.q);
        let com = i.robot.center_of_mass(&pose);
        b.iter(|| EquilibriumLp::new(black_box(&lps[0].0), black_box(&pose), com))
    });
    c.bench_function("statics/equilibrium/reference_clarabel", |b| {
        b.iter(|| {
            k = (k + 1) % lps.len();
            reference::feasible(black_box(&lps[k].1)).unwrap()
        })
    });
    c.bench_function("statics/equilibrium/fast_simplex", |b| {
        b.iter(|| {
            k = (k + 1) % lps.len();
            fast::feasible(black_box(&lps[k].1))
        })
    });
    c.bench_function("statics/equilibrium/general_tableau", |b| {
        b.iter(|| {
            k = (k + 1) % lps.len();
            fast::general(black_box(&lps[k].1))
        })
    });
}

fn full_check(c: &mut Criterion) {
    let inst = feasible_instance();
    let statics = Statics::new(inst.robot.clone(), inst.terrain.clone());
    let checker = statics.checker(STANCE, inst.support).unwrap();
    assert!(checker.check(&inst.q).is_ok());
    c.bench_function("statics/check/feasible_4hold", |b| b.iter(|| checker.check(black_box(&inst.q))));
    let three = statics.checker(STANCE, inst.support.without(0)).unwrap();
    c.bench_function("statics/check/3hold_support", |b| b.iter(|| three.check(black_box(&inst.q))));
    c.bench_function("statics/checker/build_cached_strip", |b| {
        b.iter(|| statics.checker(black_box(STANCE), inst.support).unwrap())
    });
}

criterion_group!(benches, kinematics, collision, equilibrium, full_check);
criterion_main!(benches);
