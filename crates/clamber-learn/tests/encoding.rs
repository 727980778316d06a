//! The canonical encoding: invariances, round trips, and a physical check of the cyclic symmetry.

use clamber_learn::{Encoder, Transition};
use clamber_model::{Config, Robot, Stance};
use clamber_prm::{Budget, StanceSampler};
use clamber_statics::Statics;
use proptest::prelude::*;
use rand::{RngExt, SeedableRng};
use std::f64::consts::PI;

fn transitions() -> impl Strategy<Value = Transition> {
    (proptest::collection::vec((-1.0f64..1.0, -1.0f64..1.0, -PI..PI), 4), 0usize..4)
        .prop_map(|(h, f)| Transition { holds: std::array::from_fn(|i| [h[i].0, h[i].1, h[i].2]), free_limb: f })
}

fn relabel(t: &Transition, k: usize) -> Transition {
    Transition { holds: std::array::from_fn(|i| t.holds[(i + k) % 4]), free_limb: (t.free_limb + 4 - k) % 4 }
}

const MIRROR: [usize; 4] = [1, 0, 3, 2];

fn mirror(t: &Transition) -> Transition {
    let mut holds = [[0.0; 3]; 4];
    for i in 0..4 {
        let h = t.holds[i];
        holds[MIRROR[i]] = [-h[0], h[1], PI - h[2]];
    }
    Transition { holds, free_limb: MIRROR[t.free_limb] }
}

fn close(a: &[f64; 9], b: &[f64; 9]) -> bool {
    a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-9)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(3000))]

    #[test]
    fn twins_encode_to_the_same_point(t in transitions(), k in 0usize..4, dx in -3.0f64..3.0, dy in -3.0f64..3.0, n in -PI..PI) {
        let e = Encoder::new(&Robot::lemur2b()).unwrap();
        let f = e.encode(&t);
        prop_assert!(close(&f, &e.encode(&relabel(&t, k))), "relabelled");
        prop_assert!(close(&f, &e.encode(&mirror(&t))), "mirrored");
        prop_assert!(close(&f, &e.encode(&mirror(&relabel(&t, k)))), "mirrored and relabelled");
        let mut moved = t;
        for h in &mut moved.holds { h[0] += dx; h[1] += dy; }
        prop_assert!(close(&f, &e.encode(&moved)), "translated");
        let mut other_free_normal = t;
        other_free_normal.holds[t.free_limb][2] = n;
        prop_assert!(close(&f, &e.encode(&other_free_normal)), "free normal ignored");
    }

    #[test]
    fn decode_then_encode_is_the_identity_on_canonical_points(t in transitions()) {
        let e = Encoder::new(&Robot::lemur2b()).unwrap();
        let f = e.encode(&t);
        prop_assert!(e.is_canonical(&f));
        prop_assert!(close(&f, &e.encode(&e.decode(&f))));
    }
}

/// Different transitions (not twins) generally encode differently: the encoding loses nothing else.
#[test]
fn distinct_transitions_encode_differently() {
    let e = Encoder::new(&Robot::lemur2b()).unwrap();
    let t = Transition { holds: [[0.0, 0.0, 1.0], [0.3, 0.1, 1.5], [0.2, -0.4, 2.0], [-0.3, -0.2, 1.2]], free_limb: 0 };
    let mut u = t;
    u.holds[2][0] += 0.01;
    assert!(!close(&e.encode(&t), &e.encode(&u)));
    let v = Transition { free_limb: 1, ..t };
    assert!(!close(&e.encode(&t), &e.encode(&v)));
}

/// The cyclic symmetry is physical: a witness of a transition, turned by k hip spacings with its joints
/// relabelled, is a witness of the relabelled transition.
#[test]
fn relabelled_witnesses_stay_feasible() {
    let robot = Robot::lemur2b();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(4);
    let statics_of = |t: &Transition| Statics::new(robot.clone(), t.terrain(60.0, 0.5).unwrap());
    let stance = Stance::new([Some(0), Some(1), Some(2), Some(3)]);
    let mut checked = 0;
    for _ in 0..3000 {
        let t = Transition {
            holds: std::array::from_fn(|_| {
                [rng.random_range(-0.5..0.5), rng.random_range(-0.5..0.5), rng.random_range(-PI..PI)]
            }),
            free_limb: rng.random_range(0..4),
        };
        let s = statics_of(&t);
        let mut sampler = StanceSampler::transition(&s, stance, t.free_limb).unwrap();
        let Some(q) = sampler.sample(&mut rng, &Budget::count(2000)).config().copied() else { continue };
        for k in 1..4 {
            let r = relabel(&t, k);
            // New limb j is old limb j + k; its hip sits where the old one did when theta grows by k * 90 deg.
            let mut q2 = Config::new(q.x(), q.y(), q.theta() + k as f64 * PI / 2.0, [[0.0; 2]; 4]);
            for j in 0..4 {
                q2.set_limb(j, q.hip((j + k) % 4), q.elbow((j + k) % 4));
            }
            let s2 = statics_of(&r);
            let v = s2.checker(stance, stance.limbs().without(r.free_limb)).unwrap().check(&q2);
            assert_eq!(v, Ok(()), "relabelling by {k}");
        }
        checked += 1;
    }
    assert!(checked > 20, "{checked} witnesses");
}
