//! The fast equilibrium simplex agrees with the clarabel reference on 100,000 random configurations over
//! random 3- and 4-hold support sets (the figure in docs/performance.md comes from this test, run with
//! `cargo test --release -p clamber-statics --test equilibrium_agreement -- --nocapture`).

mod common;

use clamber_model::Stance;
use clamber_statics::Statics;
use clamber_statics::equilibrium::{EquilibriumLp, SupportGeometry, fast, reference};
use rayon::prelude::*;

const N: u64 = 100_000;

/// A disagreement is "within tolerance" when scaling the torque limits by 1 +- 1e-6 makes the two solvers
/// agree, i.e. the instance sits on the boundary of the feasible set to within that relative margin.
fn near_boundary(g: &SupportGeometry, lp_of: impl Fn(&SupportGeometry) -> EquilibriumLp) -> bool {
    let scaled = |f: f64| {
        let mut g2 = g.clone();
        g2.torque_limits = g.torque_limits.map(|[a, b]| [a * f, b * f]);
        g2
    };
    let loose = lp_of(&scaled(1.0 + 1e-6));
    let tight = lp_of(&scaled(1.0 - 1e-6));
    let f_loose = fast::feasible(&loose).unwrap_or(false);
    let f_tight = fast::feasible(&tight).unwrap_or(false);
    let r_loose = reference::feasible(&loose).unwrap_or(false);
    let r_tight = reference::feasible(&tight).unwrap_or(false);
    f_loose && r_loose && !f_tight && !r_tight
}

#[test]
fn fast_simplex_agrees_with_clarabel_on_100k_random_configurations() {
    let results: Vec<(bool, bool, bool, bool)> = (0..N)
        .into_par_iter()
        .map(|i| {
            let mut rng = common::rng(0xC1A5 + i);
            let inst = common::random_instance(&mut rng);
            let holds = std::array::from_fn(|l| inst.terrain.hold(clamber_model::HoldId(l as u32)));
            let g = SupportGeometry::new(&inst.robot, &inst.terrain, inst.support, &holds);
            let pose = inst.robot.forward(&inst.q);
            let com = inst.robot.center_of_mass(&pose);
            let lp_of = |g: &SupportGeometry| EquilibriumLp::new(g, &pose, com);
            let lp = lp_of(&g);
            let fast_v = fast::feasible(&lp);
            let ref_v = reference::feasible(&lp).expect("clarabel gives a verdict");
            let converged = fast_v.is_some();
            let fast_v = fast_v.unwrap_or(ref_v);
            let tolerated = fast_v != ref_v && near_boundary(&g, lp_of);
            (fast_v, ref_v, converged, tolerated)
        })
        .collect();
    let feasible = results.iter().filter(|r| r.1).count();
    let disagree = results.iter().filter(|r| r.0 != r.1).count();
    let tolerated = results.iter().filter(|r| r.3).count();
    let unconverged = results.iter().filter(|r| !r.2).count();
    println!(
        "equilibrium agreement: {N} configurations, {feasible} feasible per clarabel, {disagree} disagreements \
         ({tolerated} within the 1e-6 relative torque-limit tolerance), {unconverged} simplex fallbacks"
    );
    // Both verdicts are common, so agreement is meaningful.
    assert!(feasible as u64 > N / 10 && (feasible as u64) < N * 9 / 10, "feasible fraction {feasible}/{N}");
    assert_eq!(disagree - tolerated, 0, "disagreements beyond tolerance");
    assert_eq!(unconverged, 0);
}

/// The full checker (strip in front of the LP) gives the same verdict as the reference LP alone: the strip
/// never rejects what the LP accepts.
#[test]
fn strip_never_rejects_what_the_lp_accepts() {
    let mut accepted = 0;
    for i in 0..5_000u64 {
        let mut rng = common::rng(0x5781 + i);
        let inst = common::random_instance(&mut rng);
        let statics = Statics::new(inst.robot.clone(), inst.terrain.clone());
        let stance = Stance::new([Some(0), Some(1), Some(2), Some(3)]);
        let checker = statics.checker(stance, inst.support).unwrap();
        let pose = inst.robot.forward(&inst.q);
        let com = inst.robot.center_of_mass(&pose);
        let lp = EquilibriumLp::new(checker.geometry(), &pose, com);
        if reference::feasible(&lp).unwrap() {
            accepted += 1;
            assert!(
                checker.strip().contains(com.x),
                "instance {i}: LP feasible but c_x {} outside {:?}",
                com.x,
                checker.strip()
            );
        }
    }
    assert!(accepted > 500, "only {accepted} feasible instances");
}

/// Instances placed on purpose just inside and just outside the feasible set: bisect (with clarabel) the
/// torque-limit scale at which each instance becomes feasible, then compare both solvers at 1 +- 1e-5 of it.
#[test]
fn fast_simplex_agrees_with_clarabel_near_the_boundary() {
    let (mut tested, mut skipped, mut compared) = (0, 0, 0);
    let mut reference_stalls = [0; 2];
    for i in 0..3_000u64 {
        let mut rng = common::rng(0xB0DE + i);
        let inst = common::random_instance(&mut rng);
        let holds = std::array::from_fn(|l| inst.terrain.hold(clamber_model::HoldId(l as u32)));
        let g = SupportGeometry::new(&inst.robot, &inst.terrain, inst.support, &holds);
        let pose = inst.robot.forward(&inst.q);
        let com = inst.robot.center_of_mass(&pose);
        let lp_at = |s: f64| {
            let mut g2 = g.clone();
            g2.torque_limits = g.torque_limits.map(|[a, b]| [a * s, b * s]);
            EquilibriumLp::new(&g2, &pose, com)
        };
        // Only instances feasible with generous limits and infeasible with tiny ones have a boundary.
        if !reference::feasible(&lp_at(100.0)).unwrap() || reference::feasible(&lp_at(1e-3)).unwrap() {
            continue;
        }
        // Interior-point methods may stall on LPs within ~1e-9 of the boundary: such bisection points are
        // skipped (and counted); every verdict compared below is a certified one.
        let (mut lo, mut hi) = (1e-3f64, 100.0f64);
        let mut stalled = false;
        for _ in 0..25 {
            let mid = (lo * hi).sqrt();
            match reference::feasible(&lp_at(mid)) {
                Ok(true) => hi = mid,
                Ok(false) => lo = mid,
                Err(_) => {
                    stalled = true;
                    break;
                }
            }
        }
        if stalled {
            skipped += 1;
            continue;
        }
        for (s, expect) in [(hi * (1.0 + 1e-5), true), (lo * (1.0 - 1e-5), false)] {
            let lp = lp_at(s);
            match reference::feasible(&lp) {
                Ok(v) => assert_eq!(v, expect, "instance {i} reference at scale {s}"),
                Err(_) => {
                    reference_stalls[expect as usize] += 1;
                    continue;
                }
            }
            assert_eq!(fast::feasible(&lp), Some(expect), "instance {i} fast at scale {s}");
            compared += 1;
        }
        tested += 1;
    }
    println!(
        "near-boundary agreement: {tested} instances, {compared} verdicts compared at 1 +- 1e-5 of the boundary; \
         clarabel stalled on {skipped} bisections and on {} infeasible / {} feasible test points",
        reference_stalls[0], reference_stalls[1]
    );
    assert!(compared > 1000);
    assert!(tested > 500, "only {tested} instances had a torque boundary");
}

/// The strip read off the LP's vertices and rays (`Strip::compute`) agrees with the one clarabel solves
/// (`Strip::compute_reference`) on random support sets of one to four holds, normals anywhere in the upper
/// 200 degrees, friction 0 to 1.2: the same bounds to 1e-6 m (relative beyond 1 m), the same infinite bounds and the same empty
/// strips. Printed: how many were bounded, unbounded on a side and empty.
#[test]
fn the_exact_strip_agrees_with_clarabel() {
    use clamber_model::{HoldId, HoldSpec, LimbSet, Robot, Terrain, TerrainSpec};
    use clamber_statics::equilibrium::Strip;
    use rand::{RngExt, SeedableRng};
    let robot = Robot::lemur2b();
    let (mut bounded, mut unbounded, mut empty, mut stalled) = (0, 0, 0, 0);
    for i in 0..20_000u64 {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0x57_1234 + i);
        let frictionless = rng.random_range(0..10) == 0;
        let friction = if frictionless { 0.0 } else { rng.random_range(0.05..1.2) };
        // A tenth of the normals on the axes, where opposite holds pinch exactly.
        let normal = |rng: &mut rand_chacha::ChaCha8Rng| {
            if rng.random_range(0..10) == 0 {
                [90.0, 270.0, 0.0, 180.0][rng.random_range(0..4)]
            } else {
                90.0 + rng.random_range(-100.0..100.0)
            }
        };
        let holds = (0..4)
            .map(|k| HoldSpec {
                id: HoldId(k),
                x: rng.random_range(-0.5..0.5),
                y: rng.random_range(-0.5..0.5),
                normal_deg: normal(&mut rng),
            })
            .collect();
        let incline_deg = [90.0, 60.0, 30.0][rng.random_range(0..3)];
        let terrain = Terrain::from_spec(&TerrainSpec { incline_deg, friction, holds }).unwrap();
        let support = LimbSet(rng.random_range(1..16u8));
        let hs = std::array::from_fn(|l| terrain.hold(HoldId(l as u32)));
        let g = SupportGeometry::new(&robot, &terrain, support, &hs);
        let exact = Strip::compute(&g).unwrap();
        let Ok(reference) = Strip::compute_reference(&g) else {
            stalled += 1;
            continue;
        };
        assert_eq!(exact.is_empty(), reference.is_empty(), "instance {i}: {exact:?} against {reference:?}");
        if exact.is_empty() {
            empty += 1;
            continue;
        }
        for (a, b) in [(exact.lo, reference.lo), (exact.hi, reference.hi)] {
            if a.is_infinite() || b.is_infinite() {
                assert_eq!(a, b, "instance {i}: {exact:?} against {reference:?}");
            } else {
                assert!((a - b).abs() <= 1e-6 * b.abs().max(1.0), "instance {i}: {exact:?} against {reference:?}");
            }
        }
        if exact.lo.is_infinite() || exact.hi.is_infinite() {
            unbounded += 1;
        } else {
            bounded += 1;
        }
    }
    println!(
        "strip agreement: {bounded} bounded, {unbounded} unbounded on a side, {empty} empty, {stalled} clarabel stalls"
    );
    assert!(
        bounded > 2_000 && unbounded > 500 && empty > 500,
        "{bounded} bounded, {unbounded} unbounded, {empty} empty"
    );
    assert!(stalled < 100, "{stalled} clarabel stalls");
}
