//! A wall of 300,000 holds (paper-1 with 300,000 random holds in a 6 m square around it: 8,300 holds per
//! m^2): every planner, and the exhaustive step count, must stop when its termination says so, in whichever
//! phase the signal finds it (the route over the holds, the hold index, a segment's set-up, the step
//! search). Before the route's construction asked the termination, Route-MSP spent minutes there, deaf to
//! time limits and to Ctrl-C.

use clamber_learn::ModelFile;
use clamber_model::{HoldId, HoldSpec, Problem};
use clamber_prm::{Exhausted, Termination};
use clamber_search::{MspSettings, PlanStatus, Planner, Posterior, TransitionClassifier, plan_until};
use rand::{RngExt, SeedableRng};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

fn fixture(p: &str) -> String {
    format!("{}/../../fixtures/{p}", env!("CARGO_MANIFEST_DIR"))
}

fn crowded_paper_1(extra: usize) -> Problem {
    let p = Problem::load(fixture("problems/paper-1.ron")).unwrap();
    let mut spec = p.terrain.spec();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(300);
    let top = spec.holds.iter().map(|h| h.id.0).max().unwrap();
    for i in 0..extra {
        spec.holds.push(HoldSpec {
            id: HoldId(top + 1 + i as u32),
            x: rng.random_range(-3.0..3.0),
            y: rng.random_range(-2.0..4.0),
            normal_deg: rng.random_range(0.0..180.0),
        });
    }
    Problem { terrain: clamber_model::Terrain::from_spec(&spec).unwrap(), ..p }
}

/// Raises a cancel flag after `after`, as a signal handler would.
fn cancel_after(after: Duration) -> Arc<AtomicBool> {
    let flag = Arc::new(AtomicBool::new(false));
    let f = flag.clone();
    std::thread::spawn(move || {
        std::thread::sleep(after);
        f.store(true, Ordering::Relaxed);
    });
    flag
}

#[test]
fn every_planner_stops_on_a_300_000_hold_wall() {
    let p = crowded_paper_1(300_000);
    let file = ModelFile::load(std::path::Path::new(&fixture("models/nn.json"))).unwrap();
    let c = TransitionClassifier::from_file(&file, &p.robot, &p.terrain).unwrap();
    let planners = [
        Planner::Route(&c, Posterior::Binary),
        Planner::Fuzzy(&c, Posterior::Binary),
        Planner::Pruned(&c),
        Planner::Basic,
    ];
    // Generous bounds, so that a loaded machine passes: without the termination in every phase, Route-MSP took
    // minutes on this wall.
    let slack = Duration::from_secs(5);
    for planner in planners {
        for (stop, want) in [
            (Termination::after(Duration::from_millis(300)), Exhausted::WallClock),
            (Termination::never().or_cancel(cancel_after(Duration::from_millis(300))), Exhausted::Cancelled),
        ] {
            let t = Instant::now();
            let r = plan_until(&p, planner, &MspSettings::default(), 1, &stop).unwrap();
            let took = t.elapsed();
            assert_eq!(r.status, PlanStatus::NotFound(want), "{}", planner.name());
            assert!(took < Duration::from_millis(300) + slack, "{} took {took:?}", planner.name());
        }
    }
    // Route-MSP without its direct attempt: the signal finds it building the route over the holds.
    let relay = MspSettings {
        route: clamber_search::RouteSettings { direct_distance: 0.0, ..Default::default() },
        ..MspSettings::default()
    };
    let t = Instant::now();
    let stop = Termination::never().or_cancel(cancel_after(Duration::from_millis(300)));
    let r = plan_until(&p, Planner::Route(&c, Posterior::Binary), &relay, 1, &stop).unwrap();
    assert_eq!(r.status, PlanStatus::NotFound(Exhausted::Cancelled));
    assert!(t.elapsed() < Duration::from_millis(300) + slack, "the relay took {:?}", t.elapsed());
    // The settings' own wall clock is the same termination.
    let settings = MspSettings { wall_clock_s: Some(0.3), ..relay };
    let t = Instant::now();
    let r = plan_until(&p, Planner::Route(&c, Posterior::Binary), &settings, 1, &Termination::never()).unwrap();
    assert_eq!(r.status, PlanStatus::NotFound(Exhausted::WallClock));
    assert!(t.elapsed() < Duration::from_millis(300) + slack, "took {:?}", t.elapsed());
}

#[test]
fn the_step_count_stops_at_its_deadline_on_a_300_000_hold_wall() {
    let p = crowded_paper_1(300_000);
    let t = Instant::now();
    let deadline = t + Duration::from_millis(300);
    let (_, finished) = clamber_search::generate::min_steps_until(&p, 2000, 12, 2_000_000, 1, Some(deadline));
    assert!(!finished, "a search of this wall cannot finish in 0.3 s");
    assert!(t.elapsed() < Duration::from_secs(5), "took {:?}", t.elapsed());
}

/// The step-count generator of `clamber terrain --steps` stops at its deadline: these parameters (a random
/// recipe of `tools/sweep.py`, seed 3127) kept its exhaustive search busy for over 300 s before it had one.
/// A deadline far off changes nothing: the same seed and goal as without one.
#[test]
fn the_step_count_generator_stops_at_its_deadline() {
    use clamber_search::generate::{StepsOutcome, TerrainParams, problem_with_steps, problem_with_steps_until};
    let robot = clamber_model::Robot::lemur2b();
    let slow = TerrainParams {
        holds: 21,
        width: 0.85,
        height: 0.96,
        min_spacing: 0.16,
        normal_spread_deg: 23.0,
        ..TerrainParams::default()
    };
    let t = Instant::now();
    let deadline = Some(t + Duration::from_millis(300));
    let outcome = problem_with_steps_until(&robot, &slow, 8, 50_000, 3127..3137, "slow", deadline, &mut |_, _| ());
    assert!(matches!(outcome, StepsOutcome::TimedOut { seed: 3127 }), "{outcome:?}");
    assert!(t.elapsed() < Duration::from_secs(5), "took {:?}", t.elapsed());
    let quick = TerrainParams { holds: 12, ..TerrainParams::default() };
    let mut missed = Vec::new();
    let found = problem_with_steps(&robot, &quick, 4, 2000, 1..20, "quick", &mut |s, _| missed.push(s));
    let (seed, problem) = found.expect("a 4-step problem among 19 seeds");
    let far = Some(Instant::now() + Duration::from_secs(3600));
    let mut missed_until = Vec::new();
    match problem_with_steps_until(&robot, &quick, 4, 2000, 1..20, "quick", far, &mut |s, _| missed_until.push(s)) {
        StepsOutcome::Found { seed: s, problem: p } => {
            assert_eq!((s, p.goal_hold), (seed, problem.goal_hold));
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(missed, missed_until);
}
