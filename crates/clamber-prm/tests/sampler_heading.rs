//! The sampler's preferred heading: within its window when it is every try's, and no change at all when it
//! cannot be used.

use clamber_model::{Problem, Stance, wrap_angle};
use clamber_prm::{Budget, StanceSampler};
use clamber_statics::Statics;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

fn demo() -> Statics {
    let p = Problem::load(concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures/problems/symmetric.ron")).unwrap();
    Statics::new(p.robot, p.terrain)
}

const FOUR: Stance = Stance::new_const([Some(0), Some(1), Some(2), Some(3)]);

#[test]
fn every_sample_lies_in_the_window_when_every_try_draws_from_it() {
    let statics = demo();
    let sampler = || StanceSampler::new(statics.checker(FOUR, FOUR.limbs()).unwrap());
    let centre = sampler().sample(&mut ChaCha8Rng::seed_from_u64(1), &Budget::count(100_000)).config().unwrap().theta();
    // The centre given a turn away: the window is taken modulo 2 pi.
    for (c, seed) in [(centre, 10), (centre + std::f64::consts::TAU, 20)] {
        let mut s = sampler().prefer_heading(c, 0.05, 1.0);
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        for _ in 0..20 {
            let q = *s.sample(&mut rng, &Budget::count(200_000)).config().expect("the window holds feasible headings");
            assert!(wrap_angle(q.theta() - centre).abs() <= 0.05 + 1e-12, "heading {} far from {centre}", q.theta());
            assert_eq!(statics.checker(FOUR, FOUR.limbs()).unwrap().check(&q), Ok(()));
        }
    }
}

#[test]
fn a_preference_that_cannot_be_used_changes_nothing() {
    let statics = demo();
    let draw = |s: StanceSampler<'_>| {
        let mut s = s;
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        (0..5).map(|_| *s.sample(&mut rng, &Budget::count(100_000)).config().unwrap()).collect::<Vec<_>>()
    };
    let plain = draw(StanceSampler::new(statics.checker(FOUR, FOUR.limbs()).unwrap()));
    for (theta, half_width, share) in [
        (f64::NAN, 0.2, 0.8),
        (0.0, 0.0, 0.8),
        (0.0, -1.0, 0.8),
        (0.0, f64::INFINITY, 0.8),
        (0.0, 0.2, 0.0),
        (0.0, 0.2, f64::NAN),
    ] {
        let s =
            StanceSampler::new(statics.checker(FOUR, FOUR.limbs()).unwrap()).prefer_heading(theta, half_width, share);
        assert_eq!(draw(s), plain, "prefer_heading({theta}, {half_width}, {share})");
    }
}
