//! Replanning a plan of the 3 m wall: every new plan passes the independent verifier against the changed wall,
//! starts where the robot stands, keeps the old plan's motions it says it reused, and bad requests are
//! refused with what is wrong.

use clamber::model::{HoldId, Vector2};
use clamber::replan::{ReplanFileError, ReplanOptions, replan_file};
use clamber::search::{PlanFile, Repair, ReplanError, WallChange};
use std::sync::OnceLock;

fn plan() -> &'static PlanFile {
    static PLAN: OnceLock<PlanFile> = OnceLock::new();
    PLAN.get_or_init(|| {
        let problem = clamber::shipped::problem("wall-3m").unwrap();
        let planned = clamber::plan_default(&problem).unwrap();
        assert!(planned.found());
        planned.file
    })
}

/// The first hold the next five motions grasp that the robot does not hold at motion `at`.
fn next_hold(file: &PlanFile, at: usize) -> HoldId {
    let m = &file.motions;
    let held = |h: HoldId| m[at.saturating_sub(1)].stance.uses(h) || m[at].stance.uses(h);
    m[at..at + 5].iter().flat_map(|m| m.stance.0).flatten().find(|&h| !held(h)).expect("a hold ahead")
}

fn replan(at: usize, change: WallChange) -> Result<clamber::replan::Replanned, ReplanFileError> {
    replan_file(plan(), &ReplanOptions { at, change, ..Default::default() })
}

#[test]
fn a_hold_ahead_removed_gives_a_valid_plan_from_where_the_robot_stands() {
    let file = plan();
    // Even and odd motions: the robot has just grasped, or stands where it is about to release.
    for at in [4, 9, 16, 23] {
        let hold = next_hold(file, at);
        let r = replan(at, WallChange { removed: vec![hold], moved: vec![] }).unwrap();
        assert!(r.planned.found(), "at {at}: {:?}", r.planned.result.status);
        let report = clamber::verify::verify_plan(&r.planned.file).unwrap_or_else(|v| panic!("at {at}: {v}"));
        assert_eq!(report.motions, r.planned.file.motions.len());
        // The new problem is the changed wall, starting where motion at-1 ended.
        let problem = &r.planned.file.problem;
        let start = problem.start.config.clone().unwrap();
        assert_eq!(start, file.motions[at - 1].waypoints.last().unwrap().0.to_vec(), "at {at}");
        let terrain = clamber::model::Terrain::from_spec(match &problem.terrain {
            clamber::model::problem::Inline::Inline(t) => t,
            _ => unreachable!(),
        })
        .unwrap();
        assert!(!terrain.contains(hold), "at {at}: hold {} is gone", hold.0);
        assert!(r.planned.file.motions.iter().all(|m| !m.stance.uses(hold)), "at {at}");
        // What it says it reused is the old plan's end, as it was.
        let (new, old) = (&r.planned.file.motions, &file.motions);
        assert_eq!(new[new.len() - r.reused..], old[old.len() - r.reused..], "at {at}");
        assert_ne!(r.how, Repair::NotFound);
    }
}

#[test]
fn a_change_behind_the_robot_keeps_the_plan() {
    let file = plan();
    // A hold of the first stances, never used again after motion 20.
    let early = (0..4)
        .filter_map(|l| file.motions[0].stance.hold(l))
        .find(|&h| file.motions[20..].iter().all(|m| !m.stance.uses(h)) && !file.goal_stance.unwrap().uses(h))
        .expect("a start hold left behind");
    for at in [20, 21] {
        let r = replan(at, WallChange { removed: vec![early], moved: vec![] }).unwrap();
        assert_eq!(r.how, Repair::Unchanged);
        assert_eq!(r.reused, file.motions.len() - at);
        clamber::verify::verify_plan(&r.planned.file).unwrap();
    }
}

#[test]
fn a_moved_hold_is_replanned_for_its_new_place() {
    let file = plan();
    let hold = next_hold(file, 12);
    let problem = clamber::shipped::problem("wall-3m").unwrap();
    let p = problem.terrain.hold(hold).unwrap().pos;
    let change = WallChange { removed: vec![], moved: vec![(hold, p + Vector2::new(0.04, -0.03))] };
    let r = replan(12, change).unwrap();
    assert!(r.planned.found());
    clamber::verify::verify_plan(&r.planned.file).unwrap();
}

#[test]
fn the_same_request_gives_the_same_plan() {
    let file = plan();
    let change = WallChange { removed: vec![next_hold(file, 16)], moved: vec![] };
    let a = replan(16, change.clone()).unwrap().planned.file.to_json(false);
    assert_eq!(a, replan(16, change).unwrap().planned.file.to_json(false));
}

#[test]
fn bad_requests_say_what_is_wrong() {
    let file = plan();
    let n = file.motions.len();
    let err = |at, change| replan(at, change).unwrap_err().to_string();
    assert!(err(n, WallChange::default()).contains("past the plan's end"));
    assert!(err(3, WallChange { removed: vec![HoldId(9999)], moved: vec![] }).contains("hold 9999 is not on the wall"));
    let held = file.motions[10].stance.hold(0).unwrap();
    let e = err(10, WallChange { removed: vec![held], moved: vec![] });
    assert!(e.contains("the robot holds hold"), "{e}");
    let goal = file.problem.goal_hold;
    assert!(err(3, WallChange { removed: vec![goal], moved: vec![] }).contains("removes the goal hold"));
    // A change that says two things of one hold is refused, whatever the order of its parts.
    let ahead = next_hold(file, 4);
    let (here, there) = (Vector2::new(0.5, 0.5), Vector2::new(0.4, 0.6));
    let e = err(4, WallChange { removed: vec![ahead], moved: vec![(ahead, here)] });
    assert!(e.contains(&format!("hold {} is both removed and moved", ahead.0)), "{e}");
    let e = err(4, WallChange { removed: vec![], moved: vec![(ahead, here), (ahead, there)] });
    assert!(e.contains(&format!("hold {} is moved to two places", ahead.0)), "{e}");
    assert!(replan(4, WallChange { removed: vec![], moved: vec![(ahead, here), (ahead, here)] }).is_ok());
    let mut not_found = file.clone();
    not_found.status = clamber::search::PlanFileStatus::NotFound;
    not_found.motions.clear();
    let e = replan_file(&not_found, &ReplanOptions::default()).unwrap_err();
    assert!(matches!(e, ReplanFileError::NotFound(_)), "{e}");
    assert!(matches!(
        replan(n + 3, WallChange::default()).unwrap_err(),
        ReplanFileError::Replan(ReplanError::PastTheEnd { .. })
    ));
}

/// The time limit is a deadline for the whole replanning, every repair tried and the fallback, not only for
/// the fallback.
#[test]
fn the_time_limit_bounds_the_whole_replanning() {
    let file = plan();
    for at in [4, 9, 16, 23] {
        let change = WallChange { removed: vec![next_hold(file, at)], moved: vec![] };
        let t0 = std::time::Instant::now();
        let options = ReplanOptions { at, change, time_limit: Some(0.01), ..Default::default() };
        let r = replan_file(file, &options).unwrap();
        let secs = t0.elapsed().as_secs_f64();
        // Before the limit bounded the repairs too, at 4 took 0.13 s; now each takes 11 ms.
        assert!(secs < 0.08, "at {at}: {secs} s for a 10 ms limit");
        match r.planned.result.status {
            clamber::search::PlanStatus::Found => clamber::verify::verify_plan(&r.planned.file).map(|_| ()).unwrap(),
            clamber::search::PlanStatus::NotFound(why) => assert_eq!(why, clamber::prm::Exhausted::WallClock),
        }
    }
}

#[test]
fn a_detour_past_its_effort_cap_gives_way_to_planning_the_rest_again() {
    let file = plan();
    let removing = |at: usize| WallChange { removed: vec![next_hold(file, at)], moved: vec![] };
    let at = [4, 9, 16, 23]
        .into_iter()
        .find(|&at| matches!(replan(at, removing(at)).unwrap().how, Repair::Rejoined { .. }))
        .expect("a replanning that rejoins the old plan");
    // A microsecond of effort: the detour's first search stops at its first expansion.
    let mut capped = file.clone();
    capped.planner.settings.msp.route.repair_max_effort_s = 1e-6;
    let r = replan_file(&capped, &ReplanOptions { at, change: removing(at), ..Default::default() }).unwrap();
    assert_eq!(r.how, Repair::Replanned, "at {at}");
    assert_eq!(r.reused, 0);
    clamber::verify::verify_plan(&r.planned.file).unwrap_or_else(|v| panic!("at {at}: {v}"));
}

/// A detour longer than the old motions it replaces by `SHORTEN_EXCESS` or more is shortened: on the 3 m wall,
/// at motion 2, the same detour with shortening off (`route.shorten_window` 0) is longer. Both verify, rejoin
/// the old plan at the same motion and end with its motions.
#[test]
fn a_long_detour_is_shortened_before_the_old_plan_resumes() {
    let file = plan();
    let at = 2;
    let change = WallChange { removed: vec![next_hold(file, at)], moved: vec![] };
    let options = ReplanOptions { at, change, ..Default::default() };
    let short = replan_file(file, &options).unwrap();
    let mut off = file.clone();
    off.planner.settings.msp.route.shorten_window = 0;
    let long = replan_file(&off, &options).unwrap();
    let old = &file.motions;
    for r in [&short, &long] {
        assert!(matches!(r.how, Repair::Rejoined { .. }), "{:?}", r.how);
        clamber::verify::verify_plan(&r.planned.file).unwrap_or_else(|v| panic!("{v}"));
        let new = &r.planned.file.motions;
        assert_eq!(new[new.len() - r.reused..], old[old.len() - r.reused..]);
    }
    assert_eq!(short.how, long.how, "the same detour, rejoining at the same motion");
    let (n, m) = (short.planned.file.motions.len(), long.planned.file.motions.len());
    let replaced = old.len() - at - long.reused;
    assert!(m - long.reused >= replaced + clamber::search::replan::SHORTEN_EXCESS, "{m} motions, {replaced} replaced");
    assert!(n < m, "shortened {n} against {m}");
}

/// On the 12 m wall, where a detour finds nothing near the change and most of the old plan lies ahead, the
/// planner plans past the change to a hold the old plan grasps further on, and a detour from there rejoins
/// the old plan's rest: the new plan verifies and ends with the old plan's motions, as many as it says.
#[test]
fn a_bridge_past_the_change_rejoins_the_rest_of_a_tall_climb() {
    let problem = clamber::shipped::problem("wall-12m").unwrap();
    let planned = clamber::plan_default(&problem).unwrap();
    assert!(planned.found());
    let file = &planned.file;
    let old = &file.motions;
    let mut bridged = 0;
    for at in [46, 70, 100] {
        let hold = next_hold(file, at);
        let options =
            ReplanOptions { at, change: WallChange { removed: vec![hold], moved: vec![] }, ..Default::default() };
        let r = replan_file(file, &options).unwrap();
        assert!(r.planned.found(), "at {at}: {:?}", r.planned.result.status);
        clamber::verify::verify_plan(&r.planned.file).unwrap_or_else(|v| panic!("at {at}: {v}"));
        let new = &r.planned.file.motions;
        assert!(new.iter().all(|m| !m.stance.uses(hold)), "at {at}");
        assert_eq!(new[new.len() - r.reused..], old[old.len() - r.reused..], "at {at}");
        if let Repair::Bridged { at_motion } = r.how {
            bridged += 1;
            assert!(at_motion > at, "at {at}: rejoined at {at_motion}");
            assert_eq!(r.reused, old.len() - at_motion - 1, "at {at}");
        }
    }
    assert!(bridged > 0, "no replanning of the three bridged");
    // Near the top, with the detour cut at once, the rest (26 motions, the goal within Route-MSP's direct
    // distance) is planned again by the relay alone (`FALLBACK_DIRECT_MOTIONS`), and verifies.
    let at = old.len() - 26;
    assert!(old.len() - at > clamber::search::replan::FALLBACK_DIRECT_MOTIONS);
    let mut capped = file.clone();
    capped.planner.settings.msp.route.repair_max_effort_s = 1e-6;
    let change = WallChange { removed: vec![next_hold(file, at)], moved: vec![] };
    let r = replan_file(&capped, &ReplanOptions { at, change, ..Default::default() }).unwrap();
    assert_eq!(r.how, Repair::Replanned, "at {at}");
    clamber::verify::verify_plan(&r.planned.file).unwrap_or_else(|v| panic!("at {at}: {v}"));
}
