//! One-step PRM queries, re-checked waypoint by waypoint and step by step against docs/model.md sections 4 and 6.

use clamber_model::{Branch, Config, Problem, Stance, wrap_angle};
use clamber_prm::{Budget, Exhausted, PrmError, PrmSettings, PrmStatus, StanceSampler, prm};
use clamber_statics::{EquilibriumSolver, Statics};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// The symmetric start of `fixtures/problems/symmetric.ron`.
fn demo() -> Statics {
    let p = Problem::load(concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures/problems/symmetric.ron")).unwrap();
    Statics::new(p.robot, p.terrain)
}

const FOUR: Stance = Stance::new_const([Some(0), Some(1), Some(2), Some(3)]);

/// docs/model.md section 6 with its exact bounds, and section 4 with the clarabel reference solver.
fn assert_valid_motion(statics: &Statics, stance: Stance, path: &[Config], start: &Config, goal: &Config) {
    assert_eq!(path.first(), Some(start), "starts at the start");
    assert_eq!(path.last(), Some(goal), "ends at the goal");
    let checker = statics.checker(stance, stance.limbs()).unwrap().with_solver(EquilibriumSolver::Reference);
    for (i, q) in path.iter().enumerate() {
        assert_eq!(checker.check(q), Ok(()), "waypoint {i} infeasible");
    }
    for (i, w) in path.windows(2).enumerate() {
        let (p, q) = (&w[0], &w[1]);
        let dxy = ((q.x() - p.x()).powi(2) + (q.y() - p.y()).powi(2)).sqrt();
        assert!(dxy <= 0.01, "step {i}: chassis moves {dxy} m");
        for k in 2..11 {
            let d = (q.0[k] - p.0[k]).abs();
            assert!(d <= 1f64.to_radians(), "step {i}: coordinate {k} changes {} deg", d.to_degrees());
            assert!(wrap_angle(q.0[k] - p.0[k]).abs() <= 1f64.to_radians());
        }
        // Contact limbs keep their branch unless passing through b = 0.
        for l in stance.limbs().iter() {
            assert!(
                Branch::of(p.elbow(l)) == Branch::of(q.elbow(l)) || p.elbow(l) == 0.0 || q.elbow(l) == 0.0,
                "step {i}: limb {l} jumps branch"
            );
        }
    }
}

fn sample(statics: &Statics, stance: Stance, rng: &mut ChaCha8Rng) -> Config {
    let mut s = StanceSampler::new(statics.checker(stance, stance.limbs()).unwrap());
    *s.sample(rng, &Budget::count(100_000)).config().expect("F_s is non-empty")
}

#[test]
fn random_queries_give_valid_motions_on_4_and_3_hold_stances() {
    let statics = demo();
    let stances = [FOUR, FOUR.release(0), FOUR.release(1), FOUR.release(2), FOUR.release(3)];
    let settings = PrmSettings { budget: Budget::count(300), ..Default::default() };
    let (mut found, mut total) = (0, 0);
    for (si, &stance) in stances.iter().enumerate() {
        for seed in 0..8u64 {
            let mut rng = ChaCha8Rng::seed_from_u64(100 * si as u64 + seed);
            let a = sample(&statics, stance, &mut rng);
            let b = sample(&statics, stance, &mut rng);
            let r = prm::plan(&statics, stance, &a, &b, &settings, &mut rng, None).unwrap();
            total += 1;
            match r.status {
                PrmStatus::Found => {
                    found += 1;
                    assert_valid_motion(&statics, stance, &r.path, &a, &b);
                }
                PrmStatus::NotFound(reason) => {
                    assert_eq!(reason, Exhausted::Count);
                    assert!(r.path.is_empty());
                    assert_eq!(r.stats.attempts, 300);
                }
            }
        }
    }
    println!("random queries: {found}/{total} found a path within 300 milestone attempts");
    // Random endpoints usually sit on different elbow-branch combinations, which only stretch points connect.
    assert!(found * 10 >= total * 9, "only {found}/{total} queries found a path");
}

/// A stance that pins the chassis: limbs 1-3 reach their holds at 0.399 m of their 0.4 m reach, so the
/// chassis can move only millimetres, while limb 0's hold is 0.3 m from its hip. Limb 0 would have to
/// stretch to 0.4 m to switch elbow branch, which is out of reach, so a query between its two branches has
/// no solution and the budget must end it.
fn pinned() -> (Statics, Config, Config) {
    use clamber_model::{HoldId, HoldSpec, Robot, Terrain, TerrainSpec, unit};
    let robot = Robot::lemur2b();
    let reach = |i: usize| if i == 0 { 0.3 } else { 0.399 };
    let holds = (0..4)
        .map(|i| {
            let psi = robot.hip_angles()[i];
            let h = (robot.chassis_radius() + reach(i)) * unit(psi);
            HoldSpec { id: HoldId(i as u32), x: h.x, y: h.y, normal_deg: 90.0 }
        })
        .collect();
    let terrain = Terrain::from_spec(&TerrainSpec { incline_deg: 60.0, friction: 0.5, holds }).unwrap();
    let mut q = [Config::new(0.0, 0.0, 0.0, [[0.0; 2]; 4]); 2];
    for (k, q) in q.iter_mut().enumerate() {
        for i in 0..4 {
            let branch = if i == 0 && k == 1 { Branch::Negative } else { Branch::Positive };
            let p = terrain.hold(clamber_model::HoldId(i as u32)).unwrap().pos;
            let (a, b) = robot.limb_ik(0.0, 0.0, 0.0, i, p, branch).unwrap();
            q.set_limb(i, a, b);
        }
    }
    (Statics::new(robot, terrain), q[0], q[1])
}

#[test]
fn different_ik_branches_without_a_reachable_stretch_cannot_connect_and_the_budget_ends_the_query() {
    let (statics, a, b) = pinned();
    assert_eq!(statics.check(&a, FOUR).unwrap(), Ok(()));
    assert_eq!(statics.check(&b, FOUR).unwrap(), Ok(()));
    assert!(a.elbow(0) > 0.0 && b.elbow(0) < 0.0);
    // Support for the premise: no feasible configuration of this stance brings limb 0 near full stretch.
    let mut rng = ChaCha8Rng::seed_from_u64(21);
    let mut s = StanceSampler::new(statics.checker(FOUR, FOUR.limbs()).unwrap());
    let hold0 = statics.terrain().hold(FOUR.hold(0).unwrap()).unwrap().pos;
    let mut seen = 0;
    for _ in 0..200_000 {
        if let Some(q) = s.try_once(&mut rng) {
            seen += 1;
            let hip = statics.robot().hip_position(q.x(), q.y(), q.theta(), 0);
            assert!((hold0 - hip).norm() < 0.35, "limb 0 reaches {}", (hold0 - hip).norm());
        }
    }
    assert!(seen > 0, "the pinned stance still has feasible configurations to sample");
    for _ in 0..10_000 {
        assert!(s.try_stretched(&mut rng, 0).is_none());
    }
    let settings = PrmSettings { budget: Budget::count(100), ..Default::default() };
    let r = prm::plan(&statics, FOUR, &a, &b, &settings, &mut rng, None).unwrap();
    assert_eq!(r.status, PrmStatus::NotFound(Exhausted::Count));
    assert_eq!(r.stats.attempts, 100);
    assert!(r.path.is_empty());
}

/// Where a stretch is reachable, the PRM switches a limb's branch through it.
#[test]
fn branches_are_crossed_through_a_stretched_limb() {
    let statics = demo();
    let robot = statics.robot();
    let checker = statics.checker(FOUR, FOUR.limbs()).unwrap();
    let hold0 = statics.terrain().hold(FOUR.hold(0).unwrap()).unwrap().pos;
    let mut rng = ChaCha8Rng::seed_from_u64(8);
    let (mut crossed, mut tried) = (0, 0);
    for _ in 0..400 {
        let a = sample(&statics, FOUR, &mut rng);
        let other = if a.elbow(0) >= 0.0 { Branch::Negative } else { Branch::Positive };
        let (h, e) = robot.limb_ik(a.x(), a.y(), a.theta(), 0, hold0, other).unwrap();
        let mut b = a;
        b.set_limb(0, h, e);
        if checker.check(&b).is_err() {
            continue;
        }
        tried += 1;
        let settings = PrmSettings { budget: Budget::count(300), ..Default::default() };
        let r = prm::plan(&statics, FOUR, &a, &b, &settings, &mut rng, None).unwrap();
        if r.status == PrmStatus::Found {
            crossed += 1;
            assert_valid_motion(&statics, FOUR, &r.path, &a, &b);
            assert!(r.path.iter().any(|q| q.elbow(0) == 0.0), "the path passes through b = 0");
        }
        if tried == 6 {
            break;
        }
    }
    assert!(tried > 0, "no configuration feasible on both branches of limb 0");
    assert!(crossed > 0, "no branch switch found in {tried} queries");
}

#[test]
fn same_seed_same_path_on_any_thread() {
    let statics = demo();
    let stance = FOUR.release(2);
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let a = sample(&statics, stance, &mut rng);
    let b = sample(&statics, stance, &mut rng);
    let run = || {
        let mut rng = ChaCha8Rng::seed_from_u64(99);
        prm::plan(&statics, stance, &a, &b, &PrmSettings::default(), &mut rng, None).unwrap()
    };
    let here = run();
    let there: Vec<_> = std::thread::scope(|s| {
        (0..2).map(|_| s.spawn(run)).collect::<Vec<_>>().into_iter().map(|h| h.join().unwrap()).collect()
    });
    for t in there {
        assert_eq!(t, here);
    }
}

#[test]
fn a_callback_can_cancel() {
    // Ends that no motion joins (limb 0 switches branch and cannot stretch): the query runs until the callback
    // stops it after its fifth milestone attempt.
    let (pinned, a, b) = pinned();
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let mut calls = 0;
    let mut cb = |p: &clamber_prm::Progress| {
        calls += 1;
        p.attempts < 5
    };
    let r = prm::plan(&pinned, FOUR, &a, &b, &PrmSettings::default(), &mut rng, Some(&mut cb)).unwrap();
    assert_eq!(r.status, PrmStatus::NotFound(Exhausted::Cancelled));
    assert_eq!((calls, r.stats.attempts), (5, 5));
}

#[test]
fn infeasible_endpoints_and_bad_settings_are_errors() {
    let statics = demo();
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let a = sample(&statics, FOUR, &mut rng);
    let bad = Config::new(5.0, 5.0, 0.0, [[0.0; 2]; 4]);
    let err = prm::plan(&statics, FOUR, &a, &bad, &PrmSettings::default(), &mut rng, None).unwrap_err();
    assert!(matches!(err, PrmError::Endpoint { which: "goal", .. }), "{err}");
    let s = PrmSettings { neighbours: 0, ..Default::default() };
    assert!(matches!(prm::plan(&statics, FOUR, &a, &a, &s, &mut rng, None), Err(PrmError::Settings(_))));
}

/// A local path and its reverse visit the same waypoints, so replaying a validated edge cannot fail.
#[test]
fn local_paths_are_symmetric() {
    let statics = demo();
    let stance = FOUR.release(1);
    let space = clamber_prm::StanceSpace::new(statics.checker(stance, stance.limbs()).unwrap());
    let mut rng = ChaCha8Rng::seed_from_u64(17);
    let mut counts = clamber_statics::FailureCounts::default();
    let mut compared = 0;
    for _ in 0..200 {
        let (a, b) =
            (space.point(&sample(&statics, stance, &mut rng)), space.point(&sample(&statics, stance, &mut rng)));
        let (fwd, back) = (space.local_path(&a, &b, &mut counts), space.local_path(&b, &a, &mut counts));
        assert_eq!(fwd.is_some(), back.is_some());
        if let (Some(f), Some(mut r)) = (fwd, back) {
            // back = [after b, ..., a]; reversed and re-ended it must equal fwd = [after a, ..., b].
            r.pop();
            r.reverse();
            r.push(b.config);
            assert_eq!(f, r);
            compared += 1;
        }
    }
    assert!(compared > 0);
}

/// A kept roadmap serves later queries at its stance: milestones accumulate, a repeated query is answered
/// from the roadmap without new milestones, every answer is a valid motion, and a failed query leaves the
/// roadmap usable (the pinned stance's impossible query fails again on it, within its own budget).
#[test]
fn a_kept_roadmap_answers_later_queries_at_its_stance() {
    let statics = demo();
    let stance = FOUR.release(2);
    let settings = PrmSettings { budget: Budget::count(300), ..Default::default() };
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let configs: Vec<Config> = (0..6).map(|_| sample(&statics, stance, &mut rng)).collect();
    let mut rm = prm::Roadmap::new(stance);
    assert!(rm.is_empty());
    let mut found = 0;
    let mut sizes = Vec::new();
    for w in configs.windows(2) {
        let r = prm::plan_on(&statics, &mut rm, &w[0], &w[1], &settings, &mut rng, None).unwrap();
        if r.status == PrmStatus::Found {
            found += 1;
            assert_valid_motion(&statics, stance, &r.path, &w[0], &w[1]);
        }
        sizes.push(rm.len());
    }
    assert!(found >= 4, "{found}/5 queries found");
    assert!(sizes.windows(2).all(|w| w[1] >= w[0]), "the roadmap only grows: {sizes:?}");
    // The same query again: the endpoints are already milestones in one component.
    let before = rm.len();
    let r = prm::plan_on(&statics, &mut rm, &configs[0], &configs[1], &settings, &mut rng, None).unwrap();
    if r.status == PrmStatus::Found {
        assert_eq!(r.stats.attempts, 0, "answered from the roadmap");
        assert_eq!(rm.len(), before, "no new endpoints or milestones");
        assert_valid_motion(&statics, stance, &r.path, &configs[0], &configs[1]);
    }
    // An identical start and goal is the trivial motion.
    let r = prm::plan_on(&statics, &mut rm, &configs[2], &configs[2], &settings, &mut rng, None).unwrap();
    assert_eq!(r.status, PrmStatus::Found);
    assert_eq!(r.path, vec![configs[2], configs[2]]);

    let (pinned, a, b) = pinned();
    let mut rm = prm::Roadmap::new(FOUR);
    let settings = PrmSettings { budget: Budget::count(60), ..Default::default() };
    let mut milestones = 0;
    for _ in 0..2 {
        let r = prm::plan_on(&pinned, &mut rm, &a, &b, &settings, &mut rng, None).unwrap();
        assert_eq!(r.status, PrmStatus::NotFound(Exhausted::Count));
        assert_eq!(r.stats.attempts, 60, "each query has its own budget");
        milestones += r.stats.milestones;
    }
    // The endpoints stay in the roadmap, once each, with the milestones both queries added.
    assert_eq!(rm.len() as u64, 2 + milestones, "the endpoints are kept once each");
}

/// `require_branches_of` only returns witnesses on the required branches of the chosen limbs; `relax` keeps the
/// preference but lets other branches through again.
#[test]
fn required_branches_are_kept_and_relax_lifts_the_requirement() {
    use clamber_model::LimbSet;
    let statics = demo();
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    // Witnesses of the transition releasing limb 0, on various branches.
    let witnesses: Vec<Config> = (0..40)
        .filter_map(|_| {
            let mut s = StanceSampler::transition(&statics, FOUR, 0).unwrap();
            s.sample(&mut rng, &Budget::count(100_000)).config().copied()
        })
        .collect();
    assert!(witnesses.len() >= 30);
    let kept = FOUR.release(0).limbs();
    let mut strict_found = 0;
    for near in &witnesses {
        let mut s = StanceSampler::transition(&statics, FOUR, 0).unwrap().require_branches_of(near, kept);
        for _ in 0..20 {
            if let Some(q) = s.sample(&mut rng, &Budget::count(2_000)).config() {
                strict_found += 1;
                for l in kept.iter() {
                    assert_eq!(Branch::of(q.elbow(l)), Branch::of(near.elbow(l)), "limb {l} left its required branch");
                }
            }
        }
    }
    assert!(strict_found > 0, "some required combinations are feasible");
    // Relaxed, a sampler asked for an impossible combination still finds witnesses on other branches.
    let near = witnesses[0];
    let mut flipped = near;
    for l in kept.iter() {
        flipped.set_limb(l, near.hip(l), -near.elbow(l));
    }
    let mut s = StanceSampler::transition(&statics, FOUR, 0).unwrap().require_branches_of(&flipped, LimbSet(0b1110));
    for _ in 0..5 {
        if let Some(q) = s.sample(&mut rng, &Budget::count(2_000)).config() {
            assert!(kept.iter().all(|l| Branch::of(q.elbow(l)) == Branch::of(flipped.elbow(l))));
        }
    }
    s.relax();
    let relaxed = (0..5).filter(|_| s.sample(&mut rng, &Budget::count(2_000)).config().is_some()).count();
    assert!(relaxed >= 4, "relaxed, {relaxed}/5 draws found a witness");
}
