//! Property tests: forward/inverse kinematics round trips on both elbow branches.

use clamber_model::{Branch, Config, Robot, RobotSpec, Vector2, turn, unit, wrap_angle};
use proptest::prelude::*;
use std::f64::consts::PI;

fn robots() -> impl Strategy<Value = Robot> {
    // LEMUR IIb and arbitrary (valid) variants with unequal links.
    (0.05f64..0.3, 0.05f64..0.4, 0.05f64..0.4).prop_map(|(r, l1, l2)| variant(r, l1, l2, [-120.0, 120.0]))
}

fn variant(r: f64, l1: f64, l2: f64, hip_limits_deg: [f64; 2]) -> Robot {
    {
        Robot::from_spec(RobotSpec {
            name: "variant".into(),
            chassis_radius: r,
            hip_angles_deg: [30.0, 150.0, 210.0, 330.0],
            link_lengths: [l1, l2],
            link_radius: 0.01,
            hip_limits_deg,
            elbow_limits_deg: [-170.0, 170.0],
            chassis_mass: 3.0,
            link_mass: 0.2,
            torque_limits: None,
        })
        .unwrap()
    }
}

/// Robots with hip limits of every width, centred anywhere: the hip-range test must hold for each.
fn robots_with_hip_limits() -> impl Strategy<Value = Robot> {
    (0.05f64..0.3, 0.05f64..0.4, 0.05f64..0.4, -170.0f64..170.0, 0.0f64..340.0)
        .prop_map(|(r, l1, l2, lo, width)| variant(r, l1, l2, [lo, (lo + width).min(180.0)]))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    /// IK of the hand that FK produced gives back the joint angles, on the branch the elbow was on.
    #[test]
    fn fk_then_ik_recovers_joints(
        robot in robots(),
        x in -2.0f64..2.0, y in -2.0f64..2.0, theta in -4.0f64..4.0,
        limb in 0usize..4, a in -3.1f64..3.1, b in 0.01f64..3.1, neg in any::<bool>(),
    ) {
        let b = if neg { -b } else { b };
        let mut q = Config::new(x, y, theta, [[0.0; 2]; 4]);
        q.set_limb(limb, a, b);
        let hand = robot.hand_position(&q, limb);
        let (a2, b2) = robot.limb_ik(x, y, theta, limb, hand, Branch::of(b)).unwrap();
        prop_assert!(wrap_angle(a2 - a).abs() < 1e-7, "hip {a} -> {a2}");
        prop_assert!((b2 - b).abs() < 1e-7, "elbow {b} -> {b2}");
    }

    /// The forward kinematics turn each link's direction from the one before; the points are the textbook
    /// sums of `u(theta + psi + ...)` to rounding, and the whole pose's are each limb's bit for bit.
    #[test]
    fn forward_matches_the_textbook_sums(
        robot in robots(),
        x in -2.0f64..2.0, y in -2.0f64..2.0, theta in -4.0f64..4.0,
        joints in proptest::array::uniform4((-3.1f64..3.1, -3.1f64..3.1)),
    ) {
        let q = Config::new(x, y, theta, joints.map(|(a, b)| [a, b]));
        let pose = robot.forward(&q);
        let [l1, l2] = robot.link_lengths();
        for (i, &(a, b)) in joints.iter().enumerate() {
            let p = robot.limb_points(&q, i);
            prop_assert_eq!(p, pose.limbs[i]);
            let base = theta + robot.hip_angles()[i];
            let hip = Vector2::new(x, y) + robot.chassis_radius() * unit(base);
            let elbow = hip + l1 * unit(base + a);
            let hand = elbow + l2 * unit(base + a + b);
            prop_assert!((p.hip - hip).norm() < 1e-12 && (p.elbow - elbow).norm() < 1e-12);
            prop_assert!((p.hand - hand).norm() < 1e-12, "hand {:?} against {:?}", p.hand, hand);
            prop_assert_eq!(robot.hip_position(x, y, theta, i), p.hip);
        }
    }

    /// Both IK branches put the hand on the target, with elbow signs as named.
    #[test]
    fn ik_then_fk_reaches_target(
        robot in robots(),
        x in -1.0f64..1.0, y in -1.0f64..1.0, theta in -4.0f64..4.0,
        limb in 0usize..4, ang in -4.0f64..4.0, frac in 0.0f64..1.0,
    ) {
        let [l1, l2] = robot.link_lengths();
        let (lo, hi) = ((l1 - l2).abs(), l1 + l2);
        let dist = lo + frac * (hi - lo);
        let hip = robot.hip_position(x, y, theta, limb);
        let target = hip + dist * Vector2::new(ang.cos(), ang.sin());
        for branch in Branch::BOTH {
            let (a, b) = robot.limb_ik(x, y, theta, limb, target, branch).unwrap();
            prop_assert!(b * branch.sign() >= 0.0);
            let mut q = Config::new(x, y, theta, [[0.0; 2]; 4]);
            q.set_limb(limb, a, b);
            prop_assert!((robot.hand_position(&q, limb) - target).norm() < 1e-9);
        }
    }

    /// Both branches at once are bit for bit the direct closed form on each branch, so that the sampler's
    /// faster completion changes no plan; and that closed form (no `sin_cos` or `atan2` of the hip's
    /// direction) is the textbook one, `a = atan2(d) - (theta + psi) - atan2(l2 sin b, l1 + l2 cos b)` with
    /// the sine and cosine of the signed elbow angle, to rounding.
    #[test]
    fn both_branches_at_once_match_the_closed_form_bit_for_bit(
        robot in robots(),
        x in -1.0f64..1.0, y in -1.0f64..1.0, theta in -4.0f64..4.0,
        limb in 0usize..4, ang in -4.0f64..4.0, frac in -0.1f64..1.1,
    ) {
        let [l1, l2] = robot.link_lengths();
        let (lo, hi) = ((l1 - l2).abs(), l1 + l2);
        let hip = robot.hip_position(x, y, theta, limb);
        let target = hip + (lo + frac * (hi - lo)) * Vector2::new(ang.cos(), ang.sin());
        let both = robot.limb_ik_both(x, y, theta, limb, target);
        for (k, branch) in Branch::BOTH.into_iter().enumerate() {
            let one = robot.limb_ik(x, y, theta, limb, target, branch);
            prop_assert_eq!(one.is_ok(), both.is_ok());
            let (Ok(one), Ok(both)) = (one, &both) else { continue };
            prop_assert_eq!(one, both[k]);
            // The closed form on one branch: the hand's direction in the hip's frame, turned back by link 1's
            // angle from it.
            let d = target - hip;
            let dist2 = d.norm_squared();
            let cos_b = ((dist2 - l1 * l1 - l2 * l2) / (2.0 * l1 * l2)).clamp(-1.0, 1.0);
            let b = branch.sign() * cos_b.acos();
            let sb = branch.sign() * ((1.0 - cos_b) * (1.0 + cos_b)).sqrt();
            let ub = turn(unit(theta), robot.hip_direction(limb));
            let dir = Vector2::new(ub.x * d.x + ub.y * d.y, ub.x * d.y - ub.y * d.x);
            let (wx, wy) = (l1 + l2 * cos_b, l2 * sb);
            let a = (dir.y * wx - dir.x * wy).atan2(dir.x * wx + dir.y * wy);
            let a = if a == -PI { PI } else { a };
            prop_assert_eq!(one.0.to_bits(), a.to_bits());
            prop_assert_eq!(one.1.to_bits(), b.to_bits());
            // The textbook form, with sin_cos of the signed elbow angle, to rounding.
            let (sb, cb) = clamber_model::sin_cos(b);
            let base = theta + robot.hip_angles()[limb];
            let textbook = wrap_angle(d.y.atan2(d.x) - base - (l2 * sb).atan2(l1 + l2 * cb));
            prop_assert!(wrap_angle(textbook - one.0).abs() < 1e-9, "hip {} against {textbook}", one.0);
        }
    }

    /// The hip-range IK gives limb_ik_both's (or limb_ik's) bits, and answers none only where both branches'
    /// hip angles lie outside the limits (or the target is out of reach).
    #[test]
    fn the_hip_range_ik_drops_only_solutions_the_hip_limits_reject(
        robot in robots_with_hip_limits(),
        x in -1.0f64..1.0, y in -1.0f64..1.0, theta in -4.0f64..4.0,
        limb in 0usize..4, ang in -4.0f64..4.0, frac in -0.1f64..1.1,
        one in proptest::option::of(any::<bool>()),
    ) {
        let [l1, l2] = robot.link_lengths();
        let (lo, hi) = ((l1 - l2).abs(), l1 + l2);
        let hip = robot.hip_position(x, y, theta, limb);
        let target = hip + (lo + frac * (hi - lo)) * Vector2::new(ang.cos(), ang.sin());
        let branch = one.map(|pos| if pos { Branch::Positive } else { Branch::Negative });
        let got = robot.limb_ik_in_hip_range(x, y, theta, limb, target, branch);
        let want: Vec<(f64, f64)> = match branch {
            None => robot.limb_ik_both(x, y, theta, limb, target).map(|s| s.to_vec()).unwrap_or_default(),
            Some(b) => robot.limb_ik(x, y, theta, limb, target, b).map(|s| vec![s]).unwrap_or_default(),
        };
        let [hlo, hhi] = robot.hip_limits();
        if got.iter().all(Option::is_none) {
            for (a, _) in &want {
                prop_assert!(!(hlo..=hhi).contains(a), "dropped a hip angle {a} within [{hlo}, {hhi}]");
            }
        } else {
            let got: Vec<(f64, f64)> = got.into_iter().flatten().collect();
            prop_assert_eq!(got.len(), want.len());
            for (g, w) in got.iter().zip(&want) {
                prop_assert_eq!((g.0.to_bits(), g.1.to_bits()), (w.0.to_bits(), w.1.to_bits()));
            }
        }
    }
}

/// On LEMUR IIb (hips within 90 degrees) the test rules out a good share of reachable targets around the
/// hip, and never one whose IK has a hip angle within the limits.
#[test]
fn the_hip_range_test_rules_out_targets_behind_the_hip() {
    use rand::{RngExt, SeedableRng};
    let robot = Robot::lemur2b();
    let [hlo, hhi] = robot.hip_limits();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2);
    let (mut reachable, mut ruled_out) = (0, 0);
    for _ in 0..20_000 {
        let theta = rng.random_range(-4.0..4.0);
        let hip = robot.hip_position(0.0, 0.0, theta, 1);
        let target = hip + rng.random_range(0.05..0.4) * clamber_model::unit(rng.random_range(-4.0..4.0));
        let Ok(both) = robot.limb_ik_both(0.0, 0.0, theta, 1, target) else { continue };
        reachable += 1;
        if robot.limb_ik_in_hip_range(0.0, 0.0, theta, 1, target, None) == [None, None] {
            ruled_out += 1;
            assert!(both.iter().all(|(a, _)| !(hlo..=hhi).contains(a)), "{both:?}");
        }
    }
    assert!(reachable > 15_000 && ruled_out > reachable / 10, "{ruled_out} of {reachable}");
}
