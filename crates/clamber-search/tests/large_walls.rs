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
