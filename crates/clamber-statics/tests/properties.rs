//! Property tests of the statics layer: mirror symmetry of feasibility, agreement of the closed-form
//! collision distance with parry2d, and of the collision test's bounding-box skip with every pair tested.

#![allow(clippy::needless_range_loop)]

mod common;

use clamber_model::{Config, HoldId, HoldSpec, LimbSet, Stance, Terrain, TerrainSpec, Vector2};
use clamber_statics::collision::{Collision, first_collision, point_segment_distance_sq, segment_distance_sq};
use clamber_statics::{Statics, StaticsError};
use proptest::prelude::*;

/// Mirror `x -> -x` of a LEMUR IIb configuration. Hip angles 45/135/225/315 map to 135/45/315/225, i.e.
/// limb `i` becomes limb `MIRROR[i]`; the chassis angle, hip and elbow angles change sign.
const MIRROR: [usize; 4] = [1, 0, 3, 2];

fn mirror_config(q: &Config) -> Config {
    let mut m = Config::new(-q.x(), q.y(), -q.theta(), [[0.0; 2]; 4]);
    for i in 0..4 {
        m.set_limb(MIRROR[i], -q.hip(i), -q.elbow(i));
    }
    m
}

fn mirror_terrain(t: &Terrain) -> Terrain {
    let mut spec: TerrainSpec = t.spec();
    for h in &mut spec.holds {
        h.x = -h.x;
        h.normal_deg = 180.0 - h.normal_deg;
    }
    Terrain::from_spec(&spec).unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(3000))]

    /// Mirroring the stance, terrain and configuration gives the same verdict (same failing test too).
    #[test]
    fn feasibility_is_mirror_symmetric(seed in any::<u64>()) {
        let mut rng = common::rng(seed);
        let inst = common::random_instance(&mut rng);
        let stance = Stance::new([Some(0), Some(1), Some(2), Some(3)]);
        let statics = Statics::new(inst.robot.clone(), inst.terrain.clone());
        // A support region the LP solver cannot settle (degenerate geometry, `InsufficientProgress`) has no
        // verdict to compare: such instances are set aside, any other error fails the test.
        let checker = statics.checker(stance, inst.support);
        prop_assume!(!matches!(checker, Err(StaticsError::Strip { .. })));
        let verdict = checker.unwrap().check(&inst.q);

        // Limb MIRROR[i] now stands on hold i (the mirrored hold i).
        let mut m_stance = [None; 4];
        for i in 0..4 { m_stance[MIRROR[i]] = Some(HoldId(i as u32)); }
        let m_support = LimbSet::from_fn(|j| inst.support.contains(MIRROR[j]));
        let m_statics = Statics::new(inst.robot.clone(), mirror_terrain(&inst.terrain));
        let mq = mirror_config(&inst.q);
        let m_checker = m_statics.checker(Stance(m_stance), m_support);
        prop_assume!(!matches!(m_checker, Err(StaticsError::Strip { .. })));
        let m_verdict = m_checker.unwrap().check(&mq);
        prop_assert_eq!(verdict.is_ok(), m_verdict.is_ok(), "{:?} vs mirrored {:?}", verdict, m_verdict);
        if let (Err(a), Err(b)) = (verdict, m_verdict) {
            prop_assert_eq!(a.test(), b.test());
        }
    }

    /// `first_collision` (which skips link pairs whose bounding boxes are apart) reports what testing every
    /// pair in the same order reports, on poses drawn over the whole joint range, most of them colliding.
    #[test]
    fn collision_skip_changes_no_answer(c in proptest::collection::vec(-3.2f64..3.2, 9)) {
        let robot = clamber_model::Robot::lemur2b();
        let q = Config::new(0.0, 0.0, c[0], [[c[1], c[2]], [c[3], c[4]], [c[5], c[6]], [c[7], c[8]]]);
        let pose = robot.forward(&q);
        prop_assert_eq!(first_collision(&robot, &pose), every_pair(&robot, &pose));
    }

    /// The closed-form segment distance agrees with parry2d's.
    #[test]
    fn segment_distance_agrees_with_parry(c in proptest::collection::vec(-1.0f64..1.0, 8)) {
        let v = |i: usize| Vector2::new(c[i], c[i + 1]);
        let ours = segment_distance_sq(v(0), v(2), v(4), v(6)).sqrt();
        let seg = |i: usize| parry2d_f64::shape::Segment::new(
            parry2d_f64::math::Vector::new(c[i], c[i + 1]),
            parry2d_f64::math::Vector::new(c[i + 2], c[i + 3]),
        );
        let id = parry2d_f64::math::Pose::identity();
        let theirs = parry2d_f64::query::distance(&id, &seg(0), &id, &seg(4)).unwrap().distance;
        prop_assert!((ours - theirs).abs() < 1e-9, "ours {} parry {}", ours, theirs);
    }
}

/// The collision test without the bounding-box skip: every part pair, in `first_collision`'s order.
fn every_pair(robot: &clamber_model::Robot, pose: &clamber_model::Pose) -> Option<Collision> {
    let r = robot.link_radius();
    let chassis_min2 = (robot.chassis_radius() + r).powi(2);
    for limb in 0..4 {
        let l = &pose.limbs[limb];
        if point_segment_distance_sq(pose.chassis, l.elbow, l.hand) < chassis_min2 {
            return Some(Collision::Chassis { limb });
        }
    }
    let seg = |limb: usize, link: usize| {
        let l = &pose.limbs[limb];
        if link == 0 { (l.hip, l.elbow) } else { (l.elbow, l.hand) }
    };
    for limb_a in 0..4 {
        for limb_b in limb_a + 1..4 {
            for link_a in 0..2 {
                for link_b in 0..2 {
                    let ((pa, qa), (pb, qb)) = (seg(limb_a, link_a), seg(limb_b, link_b));
                    if segment_distance_sq(pa, qa, pb, qb) < (2.0 * r) * (2.0 * r) {
                        return Some(Collision::Links { limb_a, link_a, limb_b, link_b });
                    }
                }
            }
        }
    }
    None
}

/// A terrain helper is exercised by the mirror test; make sure mirroring twice is the identity.
#[test]
fn mirror_is_an_involution() {
    let t = Terrain::from_spec(&TerrainSpec {
        incline_deg: 60.0,
        friction: 0.5,
        holds: vec![HoldSpec { id: HoldId(3), x: 0.2, y: 0.1, normal_deg: 30.0 }],
    })
    .unwrap();
    let tt = mirror_terrain(&mirror_terrain(&t));
    assert!((tt.holds()[0].pos - t.holds()[0].pos).norm() < 1e-12);
    let q = Config::new(0.1, 0.2, 0.3, [[0.1, 0.2], [0.3, 0.4], [0.5, 0.6], [0.7, 0.8]]);
    assert_eq!(mirror_config(&mirror_config(&q)), q);
}
