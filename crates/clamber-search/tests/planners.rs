//! Every multi-step planner must pass the same test: on the demo problem it finds a plan whose motions
//! alternate 4-hold and 3-hold stances that are adjacent, join at shared waypoints, start at the start and
//! end grasping the goal; the same seed gives the same plan; and every budget ends a run with its own
//! reason, never with a wrong plan. Pruned-MSP is among them. (The independent check of every waypoint
//! against the physics is `clamber::verify`, in the umbrella crate's tests.)

use clamber_learn::ModelFile;
use clamber_model::{NUM_LIMBS, Problem};
use clamber_prm::Exhausted;
use clamber_search::{
    MspSettings, PlanResult, PlanStatus, Planner, Posterior, RouteSettings, TransitionClassifier, plan,
};

fn fixture(p: &str) -> String {
    format!("{}/../../fixtures/{p}", env!("CARGO_MANIFEST_DIR"))
}

fn demo() -> Problem {
    Problem::load(fixture("problems/demo.ron")).unwrap()
}

fn classifier(p: &Problem) -> TransitionClassifier {
    let file = ModelFile::load(std::path::Path::new(&fixture("models/nn.json"))).unwrap();
    TransitionClassifier::from_file(&file, &p.robot, &p.terrain).unwrap()
}

/// The structural rules of a plan (docs/model.md section 5), from the result alone.
fn assert_is_a_plan(p: &Problem, r: &PlanResult, name: &str) {
    assert_eq!(r.status, PlanStatus::Found, "{name}");
    let m = &r.motions;
    assert!(!m.is_empty(), "{name}: the demo's start does not hold the goal");
    assert_eq!(r.stats.path_length, m.len() as u64, "{name}");
    assert_eq!(m[0].stance, p.start_stance, "{name}: starts at the start stance");
    assert_eq!(m[0].waypoints.first(), p.start_config.as_ref(), "{name}: starts at the start configuration");
    for (k, w) in m.windows(2).enumerate() {
        let (a, b) = (w[0].stance, w[1].stance);
        let holds = |s: clamber_model::Stance| (0..NUM_LIMBS).filter(|&l| s.hold(l).is_some()).count();
        assert_eq!(holds(a) + holds(b), 2 * NUM_LIMBS - 1, "{name}: motions {k}, {} alternate 4 and 3 holds", k + 1);
        let differ = (0..NUM_LIMBS).filter(|&l| a.hold(l) != b.hold(l)).count();
        assert_eq!(differ, 1, "{name}: stances {a} and {b} are adjacent");
        assert_eq!(
            w[0].waypoints.last(),
            w[1].waypoints.first(),
            "{name}: motions {k}, {} share their junction",
            k + 1
        );
    }
    let last = m.last().unwrap();
    let free = last.stance.free_limb().expect("the last motion goes through a 3-hold stance");
    let goal = r.goal_stance.expect("a goal stance");
    assert_eq!(goal.hold(free), Some(p.goal_hold), "{name}: the free limb grasps the goal hold");
}

#[test]
fn every_planner_plans_the_demo_and_is_deterministic() {
    let p = demo();
    let c = classifier(&p);
    let settings = MspSettings::default();
    let planners = [
        Planner::Basic,
        Planner::Pruned(&c),
        Planner::Fuzzy(&c, Posterior::Binary),
        Planner::Fuzzy(&c, Posterior::Calibrated),
        Planner::Route(&c, Posterior::Binary),
    ];
    for (i, planner) in planners.into_iter().enumerate() {
        let name = format!("{} (#{i})", planner.name());
        let r = plan(&p, planner, &settings, 3).unwrap();
        assert_is_a_plan(&p, &r, &name);
        let again = plan(&p, planner, &settings, 3).unwrap();
        assert_eq!(again.motions, r.motions, "{name}: the same seed gives the same plan");
        assert_eq!(
            (again.stats.expansions, again.stats.transitions_sampled),
            (r.stats.expansions, r.stats.transitions_sampled)
        );
    }
}

#[test]
fn each_budget_ends_a_run_with_its_own_reason() {
    let p = demo();
    let c = classifier(&p);
    for planner in [
        Planner::Basic,
        Planner::Pruned(&c),
        Planner::Fuzzy(&c, Posterior::Binary),
        Planner::Route(&c, Posterior::Binary),
    ] {
        let name = planner.name();
        let r = plan(&p, planner, &MspSettings { max_expansions: 2, ..MspSettings::default() }, 1).unwrap();
        assert_eq!(r.status, PlanStatus::NotFound(Exhausted::Count), "{name}");
        assert!(r.motions.is_empty() && r.goal_stance.is_none(), "{name}: no plan without success");
        let r = plan(&p, planner, &MspSettings { max_graph: 10, ..MspSettings::default() }, 1).unwrap();
        assert_eq!(r.status, PlanStatus::NotFound(Exhausted::Memory), "{name}");
        let r = plan(&p, planner, &MspSettings { wall_clock_s: Some(1e-9), ..MspSettings::default() }, 1).unwrap();
        assert_eq!(r.status, PlanStatus::NotFound(Exhausted::WallClock), "{name}");
    }
    // Route-MSP's direct attempt past its effort cap leaves the goal to the relay and the fallback, at the same
    // point on every machine; a cap that is not a positive time is refused.
    let d = MspSettings::default();
    let capped = |s: f64| MspSettings { route: RouteSettings { direct_max_effort_s: s, ..d.route }, ..d };
    let route = Planner::Route(&c, Posterior::Binary);
    let (r, again) = (plan(&p, route, &capped(1e-4), 1).unwrap(), plan(&p, route, &capped(1e-4), 1).unwrap());
    assert_eq!(r.status, PlanStatus::Found, "the demo is planned past a capped direct attempt");
    assert_eq!((again.motions, again.stats.effort), (r.motions.clone(), r.stats.effort));
    assert_ne!(r.motions, plan(&p, route, &d, 1).unwrap().motions, "the relay's plan, not the direct attempt's");
    for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert!(plan(&p, route, &capped(bad), 1).is_err(), "{bad}");
    }
    // A problem whose goal no plan reaches: the frontier empties, a reason of its own.
    let sym = Problem::load(fixture("problems/symmetric.ron")).unwrap();
    let r = plan(&sym, Planner::Basic, &MspSettings::default(), 1).unwrap();
    assert_eq!(r.status, PlanStatus::NotFound(Exhausted::SearchSpace));
    // Bad settings are refused, not run.
    assert!(plan(&p, Planner::Basic, &MspSettings { max_graph: 0, ..MspSettings::default() }, 1).is_err());
    assert!(
        plan(&p, Planner::Basic, &MspSettings { wall_clock_s: Some(f64::INFINITY), ..MspSettings::default() }, 1)
            .is_err()
    );
}

#[test]
fn a_search_space_emptied_at_full_budgets_ends_route_msp_with_or_without_a_deadline() {
    // A ladder whose rung broke (the fixture's header): its goal passes the reachability diagnosis, and every
    // search empties its frontier without a plan.
    let p = Problem::load(fixture("problems/broken-ladder.ron")).unwrap();
    let c = classifier(&p);
    let d = MspSettings::default();
    let fuzzy = plan(&p, Planner::Fuzzy(&c, Posterior::Binary), &d, 1).unwrap();
    assert_eq!(fuzzy.status, PlanStatus::NotFound(Exhausted::SearchSpace));
    let route = Planner::Route(&c, Posterior::Binary);
    let free = plan(&p, route, &d, 1).unwrap();
    assert_eq!(free.status, PlanStatus::NotFound(Exhausted::SearchSpace));
    assert!(free.no_route.is_none(), "found by search, not by the diagnosis");
    // Under a deadline the rounds used to go on until it (sampling again what failed at full budgets). Now the
    // run ends where the fallback emptied its frontier, with the same work as the run without a deadline.
    let capped = plan(&p, route, &MspSettings { wall_clock_s: Some(300.0), ..d }, 1).unwrap();
    assert_eq!(capped.status, PlanStatus::NotFound(Exhausted::SearchSpace));
    assert_eq!(capped.stats.effort, free.stats.effort);
    assert!(capped.motions.is_empty() && capped.goal_stance.is_none());
    // The direct attempt empties its frontier without a failed one-step query, so the fallback (the same search
    // without its caps, the same seed) would repeat it draw for draw, and is not run: the run does the same work
    // as one whose direct attempt had the run's full budgets (which never had a fallback).
    let whole = RouteSettings {
        direct_prm_milestones: d.prm_milestones,
        direct_expansions: d.max_expansions,
        direct_max_graph: d.max_graph,
        direct_max_effort_s: 1e6,
        ..d.route
    };
    let full = plan(&p, route, &MspSettings { route: whole, ..d }, 1).unwrap();
    assert_eq!(full.status, PlanStatus::NotFound(Exhausted::SearchSpace));
    assert_eq!(
        (full.stats.effort, full.stats.transitions_sampled),
        (free.stats.effort, free.stats.transitions_sampled)
    );
}

#[test]
fn a_relay_rechecks_cheaply_what_its_emptied_segments_found_empty() {
    // A ladder with a gap no relay gets past (the fixture's header): backtracking, the relays start segment
    // after segment below it, and each such segment empties its search space after about 5,400 sampler runs
    // (stages of 1,500 samples), 95% of them in vain. Once three of a relay's emptied searches have taken a
    // transition as empty, its later segments give it one stage instead of the whole budget: the run's two
    // emptied rounds (`EXHAUSTED_ROUNDS`) made about 140,000 sampler runs, where its first round alone made
    // 340,000 when each segment sampled afresh. Its direct attempt empties its frontier without a failed query,
    // so one emptied round ends it now (`EXHAUSTED_ROUNDS_AFTER_EMPTY_DIRECT`): about 55,000.
    let p = Problem::load(fixture("problems/stuck-ladder.ron")).unwrap();
    let c = classifier(&p);
    let r = plan(&p, Planner::Route(&c, Posterior::Binary), &MspSettings::default(), 1).unwrap();
    assert_eq!(r.status, PlanStatus::NotFound(Exhausted::SearchSpace));
    assert!(r.no_route.is_none(), "found by search, not by the diagnosis");
    let sampled = r.stats.transitions_sampled;
    assert_eq!(clamber_search::route::EXHAUSTED_ROUNDS_AFTER_EMPTY_DIRECT, 1);
    assert!(sampled < 80_000, "{sampled} sampler runs");
}

#[test]
fn a_round_that_empties_every_search_is_not_yet_the_end() {
    // A narrow ladder (the fixture's header) that Route-MSP with seed 1 used to give up on: every search of its
    // first round emptied its frontier, and so did the whole-problem fallback. The next round, with new seeds
    // and doubled budgets, plans it (`EXHAUSTED_ROUNDS` is 2; `clamber verify --reference` passes its plan).
    assert_eq!(clamber_search::route::EXHAUSTED_ROUNDS, 2);
    let p = Problem::load(fixture("problems/narrow-ladder.ron")).unwrap();
    let c = classifier(&p);
    let r = plan(&p, Planner::Route(&c, Posterior::Binary), &MspSettings::default(), 1).unwrap();
    assert_eq!(r.status, PlanStatus::Found, "{:?}", r.status);
    assert_is_a_plan(&p, &r, "narrow-ladder");
    let motions = r.motions.len();
    assert!((16..=40).contains(&motions), "{motions} motions");
}

#[test]
fn a_relays_segments_carry_the_connectability_estimate_on() {
    // One relay over the whole 3 m wall (no direct attempt, no second relay, no shortening), its queries logged.
    // Each query's prediction is its class's estimate times a stance factor of at most 1; the estimate counts
    // every earlier query of the relay, in all its segments. Started afresh at each segment, as it was, a
    // segment's first query of a class went back to the prior, above what the relay had learned.
    let p = Problem::load(fixture("problems/wall-3m.ron")).unwrap();
    let c = classifier(&p);
    let route = RouteSettings {
        direct_distance: 0.0,
        second_segment_length: 0.0,
        shorten_window: 0,
        ..RouteSettings::default()
    };
    let settings = MspSettings { log_queries: true, route, ..MspSettings::default() };
    let r = plan(&p, Planner::Route(&c, Posterior::Binary), &settings, 1).unwrap();
    assert_eq!(r.status, PlanStatus::Found, "{:?}", r.status);
    // The priors of `connect.rs`: successes and queries per class, worth ten queries.
    let mut seen = [(9.8, 10.0), (3.8, 10.0), (5.0, 10.0), (1.1, 10.0)];
    let mut below_prior = 0;
    for (k, q) in r.queries.iter().enumerate() {
        let c = q.evidence.class();
        let estimate = seen[c].0 / seen[c].1;
        assert!(q.predicted <= estimate + 1e-12, "query {k} (class {c}): predicted {} > {estimate}", q.predicted);
        below_prior += usize::from(estimate < [0.98, 0.38, 0.5, 0.11][c] - 1e-9);
        seen[c].1 += 1.0;
        seen[c].0 += f64::from(u8::from(q.found));
    }
    assert!(r.queries.len() > 50 && below_prior > 10, "{} queries, {below_prior} below the prior", r.queries.len());
}

#[test]
fn a_run_cancelled_from_another_thread_stops_promptly() {
    use std::sync::{
        Arc,
        atomic::{AtomicBool, Ordering},
    };
    // A 3 m wall that Fuzzy-MSP does not solve: it would search for seconds, up to its node cap.
    let p = Problem::load(fixture("problems/wall-3m.ron")).unwrap();
    let c = classifier(&p);
    // Route-MSP plans the 3 m wall in about 0.3 s, too close to the flag under a loaded test run; the 12 m wall
    // takes it 1.4-1.8 s: cancelled at 0.15 s, it stops well before.
    let tall = Problem::load(fixture("problems/wall-12m.ron")).unwrap();
    let ct = classifier(&tall);
    let runs = [
        (Planner::Basic, &p),
        (Planner::Fuzzy(&c, Posterior::Binary), &p),
        (Planner::Route(&ct, Posterior::Binary), &tall),
    ];
    for (planner, p) in runs {
        let flag = Arc::new(AtomicBool::new(false));
        let stop = clamber_prm::Termination::never().or_cancel(flag.clone());
        let raiser = {
            let flag = flag.clone();
            std::thread::spawn(move || {
                std::thread::sleep(std::time::Duration::from_millis(150));
                flag.store(true, Ordering::Relaxed);
            })
        };
        let t0 = std::time::Instant::now();
        let r = clamber_search::plan_until(p, planner, &MspSettings::default(), 1, &stop).unwrap();
        let secs = t0.elapsed().as_secs_f64();
        raiser.join().unwrap();
        assert_eq!(r.status, PlanStatus::NotFound(Exhausted::Cancelled), "{}", planner.name());
        assert!(r.motions.is_empty());
        // Promptly: well before the search would have ended by itself (seconds), with slack for slow CI.
        assert!(secs < 1.5, "{}: stopped {secs:.3} s after the start, the flag was raised at 0.15 s", planner.name());
    }
    // A deadline through the same value.
    let stop = clamber_prm::Termination::after(std::time::Duration::from_millis(100));
    let r = clamber_search::plan_until(&p, Planner::Basic, &MspSettings::default(), 1, &stop).unwrap();
    assert_eq!(r.status, PlanStatus::NotFound(Exhausted::WallClock));
}

#[test]
fn route_msp_is_fuzzy_msp_near_the_start_and_climbs_a_tall_wall() {
    let p = demo();
    let c = classifier(&p);
    // The demo's goal is within the direct distance: Route-MSP's plan is Fuzzy-MSP's at Route-MSP's
    // goal-distance weight, and the paper's Fuzzy-MSP's when that weight is 0, once its searches sample every
    // witness as the paper's do (the next test has what taking them where the motions start changes).
    let d = MspSettings::default();
    let settings = MspSettings { route: RouteSettings { starting_witnesses: false, ..d.route }, ..d };
    let route = plan(&p, Planner::Route(&c, Posterior::Binary), &settings, 2).unwrap();
    let weighted = MspSettings { heuristic_weight: settings.route.goal_heuristic_weight, ..settings };
    let fuzzy = plan(&p, Planner::Fuzzy(&c, Posterior::Binary), &weighted, 2).unwrap();
    assert_eq!(route.motions, fuzzy.motions);
    let uniform = MspSettings { route: RouteSettings { goal_heuristic_weight: 0.0, ..settings.route }, ..settings };
    let route = plan(&p, Planner::Route(&c, Posterior::Binary), &uniform, 2).unwrap();
    let fuzzy = plan(&p, Planner::Fuzzy(&c, Posterior::Binary), &settings, 2).unwrap();
    assert_eq!(route.motions, fuzzy.motions);
    // A 3 m wall of 120 holds, which Fuzzy-MSP does not solve within its budgets: a relay of segments.
    let settings = d;
    let wall = Problem::load(fixture("problems/wall-3m.ron")).unwrap();
    let r = plan(&wall, Planner::Route(&c, Posterior::Binary), &settings, 1).unwrap();
    assert_is_a_plan(&wall, &r, "route-msp on wall-3m");
    assert!(r.motions.len() > 20, "a 3 m climb takes more than 20 motions, got {}", r.motions.len());
    let again = plan(&wall, Planner::Route(&c, Posterior::Binary), &settings, 1).unwrap();
    assert_eq!(again.motions, r.motions, "the same seed gives the same plan");
    // Two relays, of the segment length and the second one: each alone is a relay of one length. Without the
    // race both run to their ends and the shorter plan is kept; with it, a relay's plan counts only within
    // the ratio of the other's effort (route/race.rs), which each relay alone counts the same.
    let one = |length: f64| {
        let rs = RouteSettings { segment_length: length, second_segment_length: 0.0, ..settings.route };
        plan(&wall, Planner::Route(&c, Posterior::Binary), &MspSettings { route: rs, ..settings }, 1).unwrap()
    };
    let (first, second) = (one(settings.route.segment_length), one(settings.route.second_segment_length));
    assert_is_a_plan(&wall, &first, "the first relay alone");
    assert_is_a_plan(&wall, &second, "the second relay alone");
    let shorter = if second.motions.len() < first.motions.len() { &second } else { &first };
    let no_race = MspSettings { route: RouteSettings { relay_effort_ratio: 0.0, ..settings.route }, ..settings };
    let both = plan(&wall, Planner::Route(&c, Posterior::Binary), &no_race, 1).unwrap();
    assert_eq!(
        both.motions,
        shorter.motions,
        "without the race, the shorter of the relays' plans ({} and {} motions)",
        first.motions.len(),
        second.motions.len()
    );
    assert!(both.stats.expansions >= first.stats.expansions + second.stats.expansions, "both relays' work counts");
    assert_eq!(both.stats.effort, first.stats.effort + second.stats.effort, "the efforts add up");
    let ratio = settings.route.relay_effort_ratio;
    assert!(ratio >= 1.0, "the default races the relays");
    let (ea, eb) = (first.stats.effort as f64, second.stats.effort as f64);
    let (winner, loser) = if eb > ratio * ea {
        (&first, &second)
    } else if ea > ratio * eb {
        (&second, &first)
    } else {
        (shorter, if std::ptr::eq(shorter, &first) { &second } else { &first })
    };
    assert_eq!(r.motions, winner.motions, "the race's plan (efforts {ea} and {eb})");
    assert!(
        r.stats.effort >= winner.stats.effort && r.stats.effort <= winner.stats.effort + loser.stats.effort,
        "the winner's work and the loser's up to its cut: {} against {} + {}",
        r.stats.effort,
        winner.stats.effort,
        loser.stats.effort
    );
    // Two runs at once (four relays on two cores): the same plan as the run alone.
    let (x, y) = std::thread::scope(|scope| {
        let x = scope.spawn(|| plan(&wall, Planner::Route(&c, Posterior::Binary), &settings, 1).unwrap());
        let y = plan(&wall, Planner::Route(&c, Posterior::Binary), &settings, 1).unwrap();
        (x.join().unwrap(), y)
    });
    assert_eq!((&x.motions, &y.motions), (&r.motions, &r.motions), "runs side by side, the same plan");
    let work = |s: &clamber_search::MspStats| (s.effort, s.expansions, s.prm_queries, s.transitions_sampled);
    assert_eq!((work(&x.stats), work(&y.stats)), (work(&r.stats), work(&r.stats)), "and the same work reported");
}

#[test]
fn anytime_reports_ever_shorter_plans_and_returns_the_shortest() {
    let p = demo();
    let c = classifier(&p);
    let settings = MspSettings::default();
    let never = clamber_prm::Termination::never();
    for planner in [Planner::Fuzzy(&c, Posterior::Binary), Planner::Route(&c, Posterior::Binary)] {
        let first = plan(&p, planner, &settings, 5).unwrap();
        let mut seen = Vec::new();
        let best =
            clamber_search::plan_anytime(&p, &planner, &settings, 5, &never, 6, &mut |r| seen.push(r.motions.len()))
                .unwrap();
        assert_is_a_plan(&p, &best, "anytime");
        assert_eq!(seen.first(), Some(&first.motions.len()), "the first report is the planner's own plan");
        assert!(seen.windows(2).all(|w| w[1] < w[0]), "each report is shorter than the last: {seen:?}");
        assert_eq!(Some(&best.motions.len()), seen.last());
        assert_eq!(best.stats.path_length, best.motions.len() as u64);
        assert!(best.stats.expansions >= first.stats.expansions, "the counters of every round are summed");
        let again = clamber_search::plan_anytime(&p, &planner, &settings, 5, &never, 6, &mut |_| ()).unwrap();
        assert_eq!(again.motions, best.motions, "deterministic for a seed");
    }
    // Cancelled before it starts: no plan, and the reason.
    let flag = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(true));
    let stop = clamber_prm::Termination::never().or_cancel(flag);
    let r =
        clamber_search::plan_anytime(&p, &Planner::Fuzzy(&c, Posterior::Binary), &settings, 5, &stop, 6, &mut |_| ())
            .unwrap();
    assert_eq!(r.status, PlanStatus::NotFound(Exhausted::Cancelled));
}

/// The query log holds every one-step query of a run, Route-MSP's segments included, with its evidence and a
/// prediction in (0, 1); turning the prediction off still plans, and the log's outcomes add up to the counters.
#[test]
fn the_query_log_records_every_one_step_query_and_the_prediction_can_be_turned_off() {
    let p = demo();
    let c = classifier(&p);
    for planner in [Planner::Fuzzy(&c, Posterior::Binary), Planner::Route(&c, Posterior::Binary), Planner::Basic] {
        for predict in [true, false] {
            let settings = MspSettings { log_queries: true, predict_connectability: predict, ..Default::default() };
            let r = plan(&p, planner, &settings, 3).unwrap();
            assert_is_a_plan(&p, &r, planner.name());
            assert_eq!(r.queries.len() as u64, r.stats.prm_queries, "{}: one record per query", planner.name());
            let failed = r.queries.iter().filter(|q| !q.found).count() as u64;
            assert_eq!(failed, r.stats.prm_failures, "{}", planner.name());
            for q in &r.queries {
                assert!(q.predicted > 0.0 && q.predicted < 1.0 && q.time_s >= 0.0, "{q:?}");
                assert!(q.evidence.chassis_distance_m >= 0.0 && q.evidence.branch_switches <= 4, "{q:?}");
            }
            // The log is off by default and costs nothing then.
            let quiet = plan(&p, planner, &MspSettings { predict_connectability: predict, ..Default::default() }, 3);
            let quiet = quiet.unwrap();
            assert!(quiet.queries.is_empty());
            assert_eq!(quiet.motions, r.motions, "{}: logging does not change the plan", planner.name());
        }
    }
}

/// Route-MSP takes a transition's witness where the motion to it starts when the robot stands in the transition
/// there (`start_witness.rs`): on paper-2 most motions through 4-hold stances then hold still, the plans are
/// valid, and the work falls; the paper's Fuzzy-MSP samples every witness.
#[test]
fn route_msp_takes_witnesses_where_the_motions_start() {
    let p = Problem::load(fixture("problems/paper-2.ron")).unwrap();
    let c = classifier(&p);
    let on = MspSettings::default();
    let off = MspSettings { route: RouteSettings { starting_witnesses: false, ..on.route }, ..on };
    let (mut held, mut through_four, mut effort_on, mut effort_off) = (0, 0, 0, 0);
    for seed in 1..=3 {
        let r = plan(&p, Planner::Route(&c, Posterior::Binary), &on, seed).unwrap();
        assert_is_a_plan(&p, &r, "route-msp taking witnesses where the motions start");
        assert!(r.stats.witnesses_at_start > 0, "seed {seed}");
        // The physics of every waypoint and junction, as `clamber verify` checks them (docs/model.md).
        let statics = clamber_statics::Statics::new(p.robot.clone(), p.terrain.clone());
        for (k, m) in r.motions.iter().enumerate() {
            let checker = statics.checker(m.stance, m.stance.limbs()).unwrap();
            assert!(m.waypoints.iter().all(|q| checker.check(q).is_ok()), "seed {seed}, motion {k}");
            if let Some(next) = r.motions.get(k + 1).map(|n| n.stance).or(r.goal_stance) {
                let (four, three) = if m.stance.num_holds() == 4 { (m.stance, next) } else { (next, m.stance) };
                let junction = statics.checker(four, three.limbs()).unwrap();
                assert!(junction.check(m.waypoints.last().unwrap()).is_ok(), "seed {seed}, junction {k}");
            }
        }
        for m in r.motions.iter().filter(|m| m.stance.num_holds() == 4) {
            through_four += 1;
            held += usize::from(m.waypoints.windows(2).all(|w| w[0] == w[1]));
        }
        effort_on += r.stats.effort;
        let r = plan(&p, Planner::Route(&c, Posterior::Binary), &off, seed).unwrap();
        assert_is_a_plan(&p, &r, "route-msp sampling every witness");
        assert_eq!(r.stats.witnesses_at_start, 0, "seed {seed}");
        effort_off += r.stats.effort;
        let r = plan(&p, Planner::Fuzzy(&c, Posterior::Binary), &on, seed).unwrap();
        assert_eq!(r.stats.witnesses_at_start, 0, "the paper's Fuzzy-MSP samples every witness");
    }
    assert!(2 * held > through_four, "{held} of {through_four} motions through 4-hold stances hold still");
    assert!(effort_on < effort_off, "effort {effort_on} against {effort_off}");
}

/// A stance whose every query failed looks split: with the prediction on, its next query gets the re-query
/// budget divided by its failures (at least 5 milestone attempts), and the first failure there still gets the
/// whole re-query budget. Replayed from the query log of a run that keeps failing in one stance (paper-3 with
/// nn-large, planned by Route-MSP's direct attempt, one search and one record of stances).
#[test]
fn queries_through_a_stance_that_keeps_failing_get_a_shrinking_budget() {
    let p = Problem::load(fixture("problems/paper-3.ron")).unwrap();
    let file = ModelFile::load(std::path::Path::new(&fixture("models/nn-large.json"))).unwrap();
    let c = TransitionClassifier::from_file(&file, &p.robot, &p.terrain).unwrap();
    // Without the dive (the next test's) and with every witness sampled, so that the direct attempt's search
    // meets the stance that keeps failing (a 4-hold one, whose motions now mostly hold still): a log of such
    // queries is what this test reads.
    let route =
        clamber_search::RouteSettings { goal_dive_weight: 1.0, starting_witnesses: false, ..Default::default() };
    let settings = MspSettings { log_queries: true, route, ..Default::default() };
    let r = plan(&p, Planner::Route(&c, Posterior::Binary), &settings, 1).unwrap();
    assert_eq!(r.status, PlanStatus::Found);
    let requery = settings.prm_requery_milestones;
    let mut record: std::collections::HashMap<clamber_model::Stance, (u64, u64)> = Default::default();
    let (mut shrunk, mut first_failures) = (0, 0);
    for q in &r.queries {
        let (s, f) = record.get(&q.stance).copied().unwrap_or((0, 0));
        if s == 0 && f >= 2 {
            assert!(q.attempts <= (requery / f).max(5), "{q:?} after {f} failures");
            shrunk += 1;
        } else if s == 0 && f == 1 && !q.found {
            assert_eq!(q.attempts, requery, "{q:?}: a stance's second failure has the whole re-query budget");
            first_failures += 1;
        }
        let e = record.entry(q.stance).or_default();
        if q.found { e.0 += 1 } else { e.1 += 1 }
    }
    assert!(shrunk >= 3 && first_failures >= 1, "{shrunk} shrunk queries, {first_failures} second failures");
}

/// Route-MSP's direct attempt dives (`RouteSettings::goal_dive_after`) when its search goes long without a
/// candidate path, and only then: paper-3's search, 14,699 expansions at weight 1, takes a fraction of them
/// and still plans; paper-1's, which reaches a candidate path within a few hundred expansions, plans exactly
/// as without the dive.
#[test]
fn a_long_goal_search_dives_and_a_short_one_does_not() {
    let file = ModelFile::load(std::path::Path::new(&fixture("models/nn.json"))).unwrap();
    let without = MspSettings {
        route: clamber_search::RouteSettings { goal_dive_weight: 1.0, ..Default::default() },
        ..Default::default()
    };
    let run = |name: &str, s: &MspSettings| {
        let p = Problem::load(fixture(&format!("problems/{name}.ron"))).unwrap();
        let c = TransitionClassifier::from_file(&file, &p.robot, &p.terrain).unwrap();
        let r = plan(&p, Planner::Route(&c, Posterior::Binary), s, 1).unwrap();
        assert_is_a_plan(&p, &r, name);
        r
    };
    let (long, long_without) = (run("paper-3", &MspSettings::default()), run("paper-3", &without));
    let after = MspSettings::default().route.goal_dive_after;
    assert!(long_without.stats.expansions > 5 * after, "{} expansions without", long_without.stats.expansions);
    assert!(
        long.stats.expansions < long_without.stats.expansions / 3,
        "{} expansions with the dive, {} without",
        long.stats.expansions,
        long_without.stats.expansions
    );
    let (short, short_without) = (run("paper-1", &MspSettings::default()), run("paper-1", &without));
    assert!(short_without.stats.expansions < after, "{} expansions", short_without.stats.expansions);
    assert_eq!(short.motions, short_without.motions);
    assert_eq!(short.stats.expansions, short_without.stats.expansions);
}
