//! The sparse suite: its walls are those `clamber terrain --wall` makes, a small suite reports every run,
//! verified, and its table counts early failures (not found with time left and no diagnosis) apart from
//! diagnosed walls and runs that used their limit.

use clamber::search::{MspSettings, TransitionClassifier};
use clamber_bench::{Sparse, SparseReport, SparseRun, contenders, sparse_wall};

#[test]
fn a_small_sparse_suite_climbs_and_reports_every_wall() {
    let robot = clamber::shipped::robot();
    let wall = sparse_wall(&robot, 15.0, 1.5, 1).expect("a wall");
    // Random holds only, at least 0.12 m apart, the goal the highest.
    let holds = wall.terrain.holds();
    for (i, a) in holds.iter().enumerate().skip(4) {
        for b in &holds[i + 1..] {
            assert!((a.pos - b.pos).norm() >= 0.12 - 1e-12, "holds {} and {}", a.id, b.id);
        }
    }
    let top = holds.iter().map(|h| h.pos.y).fold(f64::NEG_INFINITY, f64::max);
    assert_eq!(wall.terrain.hold(wall.goal_hold).unwrap().pos.y, top);
    let nn = TransitionClassifier::from_file(&clamber::shipped::load("nn").unwrap(), &robot, &wall.terrain).unwrap();
    let classifiers = [nn];
    let mut c = contenders(&["route"], &classifiers).unwrap();
    let suite = Sparse {
        cells: vec![(15.0, 1.5), (20.0, 1.5)],
        seeds: 2,
        contender: c.remove(0),
        settings: MspSettings::default(),
    };
    let seen = std::sync::atomic::AtomicUsize::new(0);
    let report = suite.run(&robot, &|_| _ = seen.fetch_add(1, std::sync::atomic::Ordering::Relaxed)).unwrap();
    assert_eq!(seen.into_inner(), 4);
    assert!(report.runs.iter().all(|r| r.found && r.verified && r.unused.is_none()), "{:?}", report.runs);
    let md = report.tables();
    assert!(md.contains("| 15 | 1.5 |") && md.contains("| 20 | 1.5 |"), "{md}");
    assert!(md.contains("| 2/2 | 2/2 |"), "{md}");
    let back: SparseReport = serde_json::from_str(&report.to_json()).unwrap();
    assert_eq!(back, report);
}

#[test]
fn the_table_tells_early_failures_from_diagnosed_walls_and_spent_limits() {
    let run = |seed, found, no_route, unused: Option<f64>| SparseRun {
        density: 10.0,
        height: 3.0,
        seed,
        holds: 40,
        found,
        verified: found,
        time_s: if found { 1.0 } else { 120.0 * (1.0 - unused.unwrap_or(0.0)) },
        path_length: if found { 40 } else { 0 },
        reason: (!found).then(|| if no_route { "no route: ...".into() } else { "the time limit ran out".into() }),
        no_route,
        partial_height: (!found).then_some(1.25),
        unused,
    };
    let report = SparseReport {
        planner: "route-msp/nn".into(),
        settings: MspSettings { wall_clock_s: Some(120.0), ..MspSettings::default() },
        runs: vec![
            run(1, true, false, None),
            run(2, false, true, Some(1.0)),
            run(3, false, false, Some(0.5)),
            run(4, false, false, Some(0.0)),
        ],
    };
    let md = report.tables();
    let row = md.lines().find(|l| l.starts_with("| 10 | 3 |")).expect("the cell's row");
    assert!(row.ends_with("| 1 | 1 |"), "one diagnosed, one early failure: {row}");
    assert!(row.contains("| 1/4 | 1/1 |"), "{row}");
    assert_eq!(md.matches("| 10 | 3 | ").count(), 1 + 3, "the cell's row and a row per failure:\n{md}");
    assert!(md.contains("| 1.25 | 50% | the time limit ran out |"), "{md}");
}
