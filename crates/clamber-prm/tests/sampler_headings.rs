//! The headings a stance admits (`HeadingSet`): every configuration that has its hands on the holds has its
//! heading in the set, and a transition whose set is empty is answered at once.

use clamber_model::{Config, HoldId, HoldSpec, NUM_LIMBS, Problem, Robot, Stance, Terrain, TerrainSpec, Vector2, unit};
use clamber_prm::{Budget, Exhausted, HeadingSet, SampleOutcome, StanceSampler};
use clamber_statics::Statics;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::PI;

const FOUR: Stance = Stance::new_const([Some(0), Some(1), Some(2), Some(3)]);

/// A wall with one hold under each hand of `q`.
fn holds_at_hands(robot: &Robot, q: &Config) -> Statics {
    let holds = (0..NUM_LIMBS)
        .map(|l| {
            let h = robot.hand_position(q, l);
            HoldSpec { id: HoldId(l as u32), x: h.x, y: h.y, normal_deg: 90.0 }
        })
        .collect();
    let terrain = Terrain::from_spec(&TerrainSpec { incline_deg: 60.0, friction: 0.5, holds }).unwrap();
    Statics::new(robot.clone(), terrain)
}

#[test]
fn every_configuration_with_its_hands_on_the_holds_has_its_heading_in_the_set() {
    // Configurations drawn over the joint limits, feasible or not: the set is a condition on reach alone.
    let robot = Robot::lemur2b();
    let [hlo, hhi] = robot.hip_limits();
    let [elo, ehi] = robot.elbow_limits();
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for _ in 0..2_000 {
        let joints = std::array::from_fn(|_| [rng.random_range(hlo..=hhi), rng.random_range(elo..=ehi)]);
        let q =
            Config::new(rng.random_range(-2.0..2.0), rng.random_range(-2.0..2.0), rng.random_range(-PI..PI), joints);
        let statics = holds_at_hands(&robot, &q);
        for free in 0..NUM_LIMBS {
            let sampler = StanceSampler::transition(&statics, FOUR, free).unwrap();
            assert!(sampler.headings().contains(q.theta()), "{q:?}: {:?}", sampler.headings());
        }
        let three = FOUR.release(0);
        let sampler = StanceSampler::new(statics.checker(three, three.limbs()).unwrap());
        assert!(sampler.headings().contains(q.theta()), "{q:?}: {:?}", sampler.headings());
    }
}

#[test]
fn the_shipped_problems_start_inside_their_sets() {
    for name in ["paper-1", "paper-2", "paper-3", "paper-4", "wall-3m", "symmetric"] {
        let path = format!("{}/../../fixtures/problems/{name}.ron", env!("CARGO_MANIFEST_DIR"));
        let p = Problem::load(&path).unwrap();
        let Some(q) = p.start_config else { continue };
        let statics = Statics::new(p.robot, p.terrain);
        let sampler = StanceSampler::new(statics.checker(p.start_stance, p.start_stance.limbs()).unwrap());
        assert!(sampler.headings().contains(q.theta()), "{name}: {} not in {:?}", q.theta(), sampler.headings());
        assert!(sampler.headings().measure() < 2.0 * PI, "{name}: a stance's holds constrain its heading");
    }
}

#[test]
fn a_transition_without_headings_is_answered_at_once_with_its_whole_budget() {
    let robot = Robot::lemur2b();
    // Every pair of these holds can be held at some heading, but no heading lets all four hips reach.
    let holds = [(0.0, 0.0), (-0.4, 0.3), (0.45, 0.5), (-0.1, -0.3)];
    let spec = TerrainSpec {
        incline_deg: 60.0,
        friction: 0.5,
        holds: holds
            .iter()
            .enumerate()
            .map(|(i, &(x, y))| HoldSpec { id: HoldId(i as u32), x, y, normal_deg: 90.0 })
            .collect(),
    };
    let statics = Statics::new(robot.clone(), Terrain::from_spec(&spec).unwrap());
    let contacts: Vec<_> = holds.iter().enumerate().map(|(l, &(x, y))| (l, Vector2::new(x, y))).collect();
    for i in 0..NUM_LIMBS {
        for j in i + 1..NUM_LIMBS {
            assert!(!HeadingSet::of_contacts(&robot, &[contacts[i], contacts[j]]).is_empty(), "{i} {j}");
        }
    }
    assert!(HeadingSet::of_contacts(&robot, &contacts).is_empty());
    // By brute force: no chassis pose on a 0.01 rad x 5 mm grid has every hip within reach of its hold.
    let (_, r_max) = clamber_prm::reach_annulus(&robot);
    for k in 0..629 {
        let theta = -PI + 0.01 * k as f64;
        for (ix, iy) in (0..=300).flat_map(|ix| (0..=300).map(move |iy| (ix, iy))) {
            let c = Vector2::new(-0.75 + 0.005 * ix as f64, -0.6 + 0.005 * iy as f64);
            let reach = contacts
                .iter()
                .all(|&(l, p)| (c + robot.chassis_radius() * unit(theta + robot.hip_angles()[l]) - p).norm() <= r_max);
            assert!(!reach, "heading {theta} at {c:?} reaches every hold");
        }
    }
    let mut sampler = StanceSampler::transition(&statics, FOUR, 0).unwrap();
    assert!(sampler.headings().is_empty());
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let before = rng.clone();
    let outcome = sampler.sample(&mut rng, &Budget::count(30_000));
    assert_eq!(outcome, SampleOutcome::NotFound { samples: 30_000, reason: Exhausted::Count });
    assert_eq!(rng, before, "nothing was drawn");
}
