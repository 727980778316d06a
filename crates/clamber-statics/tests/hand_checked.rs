//! Equilibrium cases whose answers are derived on paper.

use clamber_model::{Config, HoldId, HoldSpec, LimbSet, Robot, RobotSpec, Stance, Terrain, TerrainSpec, Vector2};
use clamber_statics::equilibrium::{Strip, SupportGeometry, joint_torques};
use clamber_statics::{Failure, Statics};

fn terrain(incline_deg: f64, friction: f64, holds: &[(f64, f64, f64)]) -> Terrain {
    let holds = holds
        .iter()
        .enumerate()
        .map(|(i, &(x, y, n))| HoldSpec { id: HoldId(i as u32), x, y, normal_deg: n })
        .collect();
    Terrain::from_spec(&TerrainSpec { incline_deg, friction, holds }).unwrap()
}

fn strip_of(t: &Terrain, limbs: LimbSet) -> Strip {
    let robot = Robot::lemur2b();
    let holds = std::array::from_fn(|i| t.hold(HoldId(i as u32)));
    Strip::compute(&SupportGeometry::new(&robot, t, limbs, &holds)).unwrap()
}

/// Three holds on one horizontal line, ledges facing up. Taking moments about the line, tangential forces
/// have no lever arm (all `y_j` equal, and they sum to zero), so `c_x W = sum x_j f_jy` with `f_jy >= 0`
/// summing to `W`: `c_x` ranges over exactly `[min x_j, max x_j] = [-0.4, 0.4]`, whatever the friction.
#[test]
fn collinear_upward_holds_give_the_hull_of_their_abscissae() {
    for mu in [0.0, 0.3, 1.0] {
        let t = terrain(90.0, mu, &[(-0.4, 0.0, 90.0), (0.1, 0.0, 90.0), (0.4, 0.0, 90.0), (9.0, 9.0, 90.0)]);
        let s = strip_of(&t, LimbSet(0b0111));
        assert!((s.lo + 0.4).abs() < 1e-6 && (s.hi - 0.4).abs() < 1e-6, "mu {mu}: {s:?}");
    }
}

/// Frictionless holds push along their normals only. Holds at x = -0.3 and x = 0.5 face up and push
/// `(0, f1)`, `(0, f2)`; a hold at (0, 1) faces down and pushes `(0, -k)`. Force balance: `f1 + f2 = W + k`;
/// moments: `c_x W = -0.3 f1 + 0.5 f2` (the downward push acts at x = 0). With `f1 = 0`,
/// `c_x = 0.5 (W + k) / W`, and with `f2 = 0`, `c_x = -0.3 (W + k) / W`: squeezing harder (k -> inf) moves the
/// balance point without bound either way, so the strip is the whole line.
#[test]
fn an_opposing_hold_makes_the_strip_unbounded() {
    let t = terrain(90.0, 0.0, &[(-0.3, 0.0, 90.0), (0.5, 0.0, 90.0), (0.0, 1.0, 270.0), (9.0, 9.0, 90.0)]);
    let s = strip_of(&t, LimbSet(0b0111));
    assert_eq!((s.lo, s.hi), (f64::NEG_INFINITY, f64::INFINITY), "{s:?}");
}

/// All ledges facing down and no friction: nothing can push the robot up, so the strip is empty.
#[test]
fn downward_holds_cannot_carry_the_robot() {
    let t = terrain(60.0, 0.0, &[(-0.3, 0.0, 270.0), (0.3, 0.0, 270.0), (0.0, 0.5, 270.0), (0.0, 0.0, 270.0)]);
    assert!(strip_of(&t, LimbSet::ALL).is_empty());
}

/// Two symmetric up-facing holds and friction 0, at the same height: each carries exactly half the weight
/// when the centre of mass is on the axis. For LEMUR IIb on a vertical wall W = 7 x 9.81 = 68.67 N, so
/// f = (0, 34.335) N. A stretched limb along its hip direction at 45 degrees puts the hand at
/// hip + 0.4 (cos 45, sin 45); the hip torque is -[(hand - hip) x f + weights]. For limb 0 on the right,
/// (hand - hip) x f = 0.4 cos45 * 34.335 = 9.711 N m, and the link weights 0.3 x 9.81 = 2.943 N at lever
/// arms 0.1 cos45 and 0.3 cos45 give (m - hip) x w = -2.943 x 0.4 cos45 = -0.8324 N m, so
/// tau_hip = -(9.711 - 0.832) = -8.879 N m: beyond the 8 N m limit. The joint_torques report agrees.
#[test]
fn hip_torque_of_a_stretched_limb_by_hand() {
    let robot = Robot::lemur2b();
    let q = Config::new(0.0, 0.0, 0.0, [[0.0, 0.0]; 4]);
    let pose = robot.forward(&q);
    let t = terrain(90.0, 0.0, &[]);
    let half = 7.0 * 9.81 / 2.0;
    let mut forces = [Vector2::zeros(); 4];
    forces[0] = Vector2::new(0.0, half);
    let tau = joint_torques(&robot, &t, &pose, &forces);
    let c45 = std::f64::consts::FRAC_1_SQRT_2;
    let expect_hip = -(0.4 * c45 * half - 0.3 * 9.81 * 0.4 * c45);
    assert!((tau[0][0] - expect_hip).abs() < 1e-9, "{} vs {expect_hip}", tau[0][0]);
    assert!((expect_hip + 8.879).abs() < 1e-3);
    // Elbow: (hand - elbow) x f = 0.2 cos45 * half; weight of link 2 at 0.1 cos45.
    let expect_elbow = -(0.2 * c45 * half - 0.3 * 9.81 * 0.1 * c45);
    assert!((tau[0][1] - expect_elbow).abs() < 1e-9);
}

/// Every limb stretched sideways (limbs 0 and 3 along +x, limbs 1 and 2 along -x), hands on up-facing
/// holds, on a vertical wall. Every lever arm is horizontal, so a hip torque sees only the vertical force:
/// `tau_hip = -(+-0.4 f_y - (+-0.4) w)`, i.e. `|tau_hip| = 0.4 f_y - 0.4 w` with `w = 0.3 g` the link weight
/// (midpoints at 0.1 and 0.3 m). The four `f_y` sum to `W = 7 g`, and the even split `W / 4` balances the
/// moment too, so the stance is feasible exactly when `0.4 W / 4 - 0.4 w <= T`, i.e.
/// `T >= T* = 0.1 W - 0.4 w = 6.867 - 1.1772 = 5.6898 N m` (elbows need only `0.2 W/4 - 0.1 w = 3.14`).
#[test]
fn torque_limits_decide_a_sideways_stretch() {
    let g: f64 = 9.81;
    let t_star = 0.1 * 7.0 * g - 0.4 * 0.3 * g;
    assert!((t_star - 5.6898).abs() < 1e-4);
    let spec = |limit: f64| RobotSpec { torque_limits: Some([limit, limit]), ..Robot::lemur2b().spec().clone() };
    let d = 45f64.to_radians();
    let q = Config::new(0.0, 0.0, 0.0, [[-d, 0.0], [d, 0.0], [-d, 0.0], [d, 0.0]]);
    for (limit, feasible) in [(t_star - 1e-3, false), (t_star + 1e-3, true), (8.0, true), (2.0, false)] {
        let robot = Robot::from_spec(spec(limit)).unwrap();
        let holds: Vec<_> = (0..4).map(|i| robot.hand_position(&q, i)).map(|h| (h.x, h.y, 90.0)).collect();
        let t = terrain(90.0, 0.5, &holds);
        let statics = Statics::new(robot, t);
        let v = statics.check(&q, Stance::new([Some(0), Some(1), Some(2), Some(3)])).unwrap();
        assert_eq!(v.is_ok(), feasible, "limit {limit}: {v:?}");
        if !feasible {
            assert_eq!(v, Err(Failure::Torque));
        }
    }
}

/// The LP's formulation against docs/model.md section 4 written out independently: for every instance the
/// reference accepts, rebuild the contact forces from its cone multipliers and check, in newtons and
/// newton-metres, force balance, moment balance, the friction cones and every joint torque (via
/// `joint_torques`, which implements the section's torque formulas directly).
#[test]
fn accepted_lp_solutions_satisfy_model_section_4() {
    use clamber_statics::equilibrium::{EquilibriumLp, reference};
    #[path = "common/mod.rs"]
    mod common;
    let mut checked = 0;
    for i in 0..3000u64 {
        let mut rng = common::rng(0xF0CE + i);
        let inst = common::random_instance(&mut rng);
        let holds = std::array::from_fn(|l| inst.terrain.hold(HoldId(l as u32)));
        let g = SupportGeometry::new(&inst.robot, &inst.terrain, inst.support, &holds);
        let pose = inst.robot.forward(&inst.q);
        let com = inst.robot.center_of_mass(&pose);
        let lp = EquilibriumLp::new(&g, &pose, com);
        let Some(l) = reference::solve(&lp).unwrap() else { continue };
        let w = g.weight;
        let mu = inst.terrain.friction();
        let mut forces = [Vector2::zeros(); 4];
        for k in 0..g.count {
            let limb = g.limb_of[k];
            let h = holds[limb].unwrap();
            let f = w * (l[2 * k] * g.edges[k][0] + l[2 * k + 1] * g.edges[k][1]);
            // Friction cone |f.t| <= mu f.n (within solver tolerance).
            assert!(f.dot(&h.tangent).abs() <= mu * f.dot(&h.normal) + 1e-6 * w, "instance {i}: cone");
            forces[limb] = f;
        }
        let total: Vector2<f64> = forces.iter().sum();
        let gravity = Vector2::new(0.0, -inst.robot.total_mass() * inst.terrain.gravity_in_plane());
        assert!((total + gravity).norm() < 1e-6 * w, "instance {i}: force balance {:?}", total + gravity);
        let moment: f64 = (0..4)
            .filter(|&l| inst.support.contains(l))
            .map(|l| clamber_model::cross(holds[l].unwrap().pos - com, forces[l]))
            .sum();
        assert!(moment.abs() < 1e-6 * w, "instance {i}: moment {moment}");
        let tau = joint_torques(&inst.robot, &inst.terrain, &pose, &forces);
        let [th, te] = inst.robot.torque_limits().unwrap();
        for (limb, t) in tau.iter().enumerate() {
            assert!(t[0].abs() <= th * (1.0 + 1e-6) + 1e-6, "instance {i} limb {limb}: hip torque {}", t[0]);
            assert!(t[1].abs() <= te * (1.0 + 1e-6) + 1e-6, "instance {i} limb {limb}: elbow torque {}", t[1]);
        }
        checked += 1;
    }
    assert!(checked > 1000, "{checked}");
}
