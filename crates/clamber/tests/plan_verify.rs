//! Planning the shipped problems end to end, and the independent verifier catching broken plans.

use clamber::learn::ModelFile;
use clamber::model::{HoldId, HoldSpec, Problem, Terrain};
use clamber::search::{MspSettings, PlanFile, PlanStatus, Planner, PlannerInfo, Posterior, TransitionClassifier, plan};
use clamber::statics::EquilibriumSolver;
use clamber::verify::{StepViolation, Violation, verify};

fn fixture(rel: &str) -> String {
    format!("{}/../../fixtures/{rel}", env!("CARGO_MANIFEST_DIR"))
}

fn classifier(p: &Problem) -> TransitionClassifier {
    let file = ModelFile::load(std::path::Path::new(&fixture("models/nn.json"))).unwrap();
    TransitionClassifier::from_file(&file, &p.robot, &p.terrain).unwrap()
}

fn to_file(p: &Problem, planner: &Planner, seed: u64, r: &clamber::search::PlanResult) -> PlanFile {
    let info = PlannerInfo::new(planner, seed, &MspSettings::default());
    PlanFile::new(p.spec(), info, r)
}

#[test]
fn fuzzy_and_basic_plans_of_paper_4_verify() {
    let p = clamber::load_problem(fixture("problems/paper-4.ron")).unwrap();
    let c = classifier(&p);
    for planner in [Planner::Fuzzy(&c, Posterior::Binary), Planner::Fuzzy(&c, Posterior::Calibrated), Planner::Basic] {
        let r = plan(&p, planner, &MspSettings::default(), 1).unwrap();
        assert_eq!(r.status, PlanStatus::Found, "{}", planner.name());
        assert!(r.stats.path_length >= 10, "the problem needs at least 10 motions");
        let file = to_file(&p, &planner, 1, &r);
        let want = match planner {
            Planner::Fuzzy(_, Posterior::Binary) => Some("binary"),
            Planner::Fuzzy(_, Posterior::Calibrated) => Some("calibrated"),
            _ => None,
        };
        let json = serde_json::to_value(&file).unwrap();
        assert_eq!(json["planner"]["settings"]["posterior"].as_str(), want, "the file spells the posterior");
        let report = verify(&file, EquilibriumSolver::Fast).unwrap_or_else(|v| panic!("{}: {v}", planner.name()));
        assert_eq!(report.motions as u64, r.stats.path_length);
        // A JSON round trip keeps the plan valid (what `clamber verify` reads).
        let back: PlanFile = serde_json::from_str(&serde_json::to_string(&file).unwrap()).unwrap();
        assert_eq!(back, file);
    }
}

/// paper-2's ladder makes Fuzzy-MSP look for other witnesses of transitions (failed queries, motions predicted
/// hard, elbow branches switched while a limb is free); plans routed through them verify like any other and
/// repeat with their seed.
#[test]
fn plans_through_other_witnesses_of_a_transition_verify() {
    let p = clamber::load_problem(fixture("problems/paper-2.ron")).unwrap();
    let c = classifier(&p);
    let planner = Planner::Fuzzy(&c, Posterior::Binary);
    let mut components = 0;
    for seed in [1, 2] {
        let r = plan(&p, planner, &MspSettings::default(), seed).unwrap();
        assert_eq!(r.status, PlanStatus::Found, "seed {seed}");
        components += r.stats.components;
        assert!(r.stats.transitions_sampled_feasible >= r.stats.components, "their samples are counted");
        let report = verify(&to_file(&p, &planner, seed, &r), EquilibriumSolver::Fast)
            .unwrap_or_else(|v| panic!("seed {seed}: {v}"));
        assert_eq!(report.motions as u64, r.stats.path_length);
        let again = plan(&p, planner, &MspSettings::default(), seed).unwrap();
        assert_eq!((again.motions, again.stats.components), (r.motions, r.stats.components), "seed {seed}");
    }
    assert!(components > 0, "the runs found other witnesses");
    // Without connectability prediction, only failed queries look for another witness.
    let settings = MspSettings { predict_connectability: false, ..MspSettings::default() };
    let r = plan(&p, planner, &settings, 2).unwrap();
    assert_eq!(r.status, PlanStatus::Found);
    verify(&to_file(&p, &planner, 2, &r), EquilibriumSolver::Fast).unwrap();
}

#[test]
fn same_seed_same_plan() {
    let p = clamber::load_problem(fixture("problems/paper-4.ron")).unwrap();
    let c = classifier(&p);
    let run = || plan(&p, Planner::Fuzzy(&c, Posterior::Binary), &MspSettings::default(), 5).unwrap().motions;
    let a = run();
    let b = std::thread::scope(|s| s.spawn(run).join().unwrap());
    assert_eq!(a, b);
}

#[test]
fn an_unreachable_goal_ends_not_found() {
    let mut p = clamber::load_problem(fixture("problems/paper-4.ron")).unwrap();
    let mut spec = p.terrain.spec();
    spec.holds.push(HoldSpec { id: HoldId(999), x: 0.0, y: 30.0, normal_deg: 90.0 });
    p.terrain = Terrain::from_spec(&spec).unwrap();
    p.goal_hold = HoldId(999);
    let c = classifier(&p);
    let r = plan(&p, Planner::Fuzzy(&c, Posterior::Binary), &MspSettings::default(), 1).unwrap();
    assert!(matches!(r.status, PlanStatus::NotFound(_)));
    assert!(r.motions.is_empty());
}

#[test]
fn the_verifier_catches_broken_plans() {
    let p = clamber::load_problem(fixture("problems/paper-4.ron")).unwrap();
    let c = classifier(&p);
    let planner = Planner::Fuzzy(&c, Posterior::Binary);
    let r = plan(&p, planner, &MspSettings::default(), 1).unwrap();
    let good = to_file(&p, &planner, 1, &r);
    verify(&good, EquilibriumSolver::Reference).unwrap();
    // A waypoint moved off its hold.
    let mut bad = good.clone();
    bad.motions[1].waypoints[3].0[0] += 0.005;
    let e = verify(&bad, EquilibriumSolver::Fast).unwrap_err();
    assert_eq!((e.kind(), e.motion()), ("infeasible", Some(1)), "{e}");
    assert!(e.to_string().contains("motion 1"), "{e}");
    // A step too long: drop waypoints from a motion.
    let mut bad = good.clone();
    let w = &mut bad.motions[2].waypoints;
    let keep = vec![w[0], *w.last().unwrap()];
    *w = keep;
    let e = verify(&bad, EquilibriumSolver::Fast).unwrap_err();
    assert!(
        matches!(e, Violation::Step { motion: 2, waypoint: 1, step: StepViolation::Chassis { metres } } if metres > 0.01),
        "{e}"
    );
    // A junction that does not match.
    let mut bad = good.clone();
    bad.motions[1].waypoints.remove(0);
    let e = verify(&bad, EquilibriumSolver::Fast).unwrap_err();
    assert!(matches!(e, Violation::Gap(1)), "{e}");
    assert!(e.to_string().contains("motion 1 does not start exactly where motion 0 ends"), "{e}");
    // A wrong goal stance.
    let mut bad = good.clone();
    bad.goal_stance = Some(p.start_stance);
    assert!(verify(&bad, EquilibriumSolver::Fast).is_err());
    // A plan that is not found, but has motions.
    let mut bad = good.clone();
    bad.status = clamber::search::PlanFileStatus::NotFound;
    let e = verify(&bad, EquilibriumSolver::Fast).unwrap_err();
    assert!(matches!(e, Violation::MotionsWithoutPlan(clamber::search::PlanFileStatus::NotFound)), "{e}");
    assert!(e.to_string().contains("but the file has motions"));
    // The plan's record: planner name, classifier, status, path length.
    type Break = fn(&mut clamber::search::PlanFile);
    let record_breaks: [(&str, Break); 4] = [
        ("is not basic-msp", |f| f.planner.name = "bogus-msp".into()),
        ("classifier is null", |f| f.planner.classifier = None),
        ("path_length", |f| f.stats.path_length += 1),
        ("goal_stance is null", |f| f.goal_stance = None),
    ];
    for (want, breaks) in record_breaks {
        let mut bad = good.clone();
        breaks(&mut bad);
        let e = verify(&bad, EquilibriumSolver::Fast).unwrap_err().to_string();
        assert!(e.contains(want), "`{e}` lacks `{want}`");
    }
    // Everything shifted by 10 m is a consistent plan of another problem: only the original catches it.
    let mut shifted = good.clone();
    if let clamber::model::Inline::Inline(t) = &mut shifted.problem.terrain {
        t.holds.iter_mut().for_each(|h| h.x += 10.0);
    }
    for m in &mut shifted.motions {
        m.waypoints.iter_mut().for_each(|q| q.0[0] += 10.0);
    }
    if let Some(c) = &mut shifted.problem.start.config {
        c[0] += 10.0;
    }
    verify(&shifted, EquilibriumSolver::Fast).unwrap();
    let e = clamber::verify::verify_against(&shifted, &p, EquilibriumSolver::Fast).unwrap_err();
    assert!(e.to_string().contains("motion 0"), "{e}");
    assert_eq!(e.motion(), Some(0));
    clamber::verify::verify_against(&good, &p, EquilibriumSolver::Fast).unwrap();
}

/// A predictor that knows nothing (always 0.5) must not cost Fuzzy-MSP its success: its answers only
/// order the search. Plans found with it verify.
#[test]
fn fuzzy_msp_with_an_uninformative_predictor_still_plans() {
    struct Coin;
    impl clamber::search::TransitionPredictor for Coin {
        fn name(&self) -> &str {
            "coin"
        }
        fn probability(&self, _: &clamber::learn::Transition) -> f64 {
            0.5
        }
        fn eps_plus(&self) -> f64 {
            0.5
        }
        fn eps_minus(&self) -> f64 {
            0.5
        }
    }
    let p = clamber::load_problem(fixture("problems/demo.ron")).unwrap();
    let planner = Planner::Fuzzy(&Coin, Posterior::Binary);
    let r = plan(&p, planner, &MspSettings::default(), 2).unwrap();
    assert_eq!(r.status, PlanStatus::Found);
    let file = to_file(&p, &planner, 2, &r);
    assert_eq!(file.planner.classifier.as_deref(), Some("coin"));
    verify(&file, EquilibriumSolver::Fast).unwrap();
}

#[test]
fn route_msp_plans_of_generated_walls_verify() {
    // Wall 1.5 m, seed 7 of `clamber bench --scaling`: a segment once grasped the goal on its way to a stance
    // further along, and the plan went on past it; a plan ends where a hand takes the goal.
    let robot = clamber::model::Robot::load(fixture("robots/lemur2b.ron")).unwrap();
    let c = classifier(&clamber::search::generate::route_wall(&robot, 1.5, 7).unwrap());
    for (height, seed) in [(1.5, 7), (3.0, 2)] {
        let p = clamber::search::generate::route_wall(&robot, height, seed).unwrap();
        let planner = Planner::Route(&c, Posterior::Binary);
        let r = plan(&p, planner, &MspSettings::default(), seed).unwrap();
        assert_eq!(r.status, PlanStatus::Found, "wall {height} m, seed {seed}");
        let file = to_file(&p, &planner, seed, &r);
        if let Err(e) = verify(&file, EquilibriumSolver::Fast) {
            panic!("route-msp on the {height} m wall of seed {seed}: {e}");
        }
    }
}

#[test]
fn shortening_a_relay_plan_never_lengthens_it_and_keeps_it_valid() {
    // The 3 m walls of seeds 7 and 11 of `clamber bench --scaling --seeds 20`, where the windows find shorter
    // ways (the relay's plans of 38 and 44 motions become 36 and 40 since windows of at most 10 motions;
    // which walls they shorten changes with the searches' random draws and the window: 3 and 4 with windows
    // of 12 since the first stage of a twentieth, 9 and 10 from the sampler's heading test, 4 and 6 from
    // `f91f66a`, 7 and 10 from `32fd29a`, 16 and 18 before; since the split stances' shorter queries the
    // relay plans 38 motions on both, and seed 7's becomes 36). Since witnesses are taken where the motions
    // start, no window pays on those two, and the walls are those of seeds 5 and 6, whose relays plan 38 and
    // 34 motions and their windows 34 and 32 (`clamber plan WALL --seed S --shorten-window 0`, then without).
    let robot = clamber::model::Robot::load(fixture("robots/lemur2b.ron")).unwrap();
    let mut shorter = 0;
    for seed in [5, 6] {
        let p = clamber::search::generate::route_wall(&robot, 3.0, seed).unwrap();
        let c = classifier(&p);
        let planner = Planner::Route(&c, Posterior::Binary);
        let mut off = MspSettings::default();
        off.route.shorten_window = 0;
        let long = plan(&p, planner, &off, seed).unwrap();
        let short = plan(&p, planner, &MspSettings::default(), seed).unwrap();
        assert_eq!((long.status, short.status), (PlanStatus::Found, PlanStatus::Found), "seed {seed}");
        assert!(short.motions.len() <= long.motions.len(), "seed {seed}");
        shorter += usize::from(short.motions.len() < long.motions.len());
        assert_eq!(short.stats.path_length, short.motions.len() as u64);
        // The shortening's queries are counted (its searches and joints run after the relay's): a window
        // replaced by fewer motions planned them. (A wall where no window can pay makes no query.)
        assert!(short.stats.prm_queries >= long.stats.prm_queries, "seed {seed}");
        if short.motions.len() < long.motions.len() {
            assert!(short.stats.prm_queries > long.stats.prm_queries, "seed {seed}");
        }
        if let Err(e) = verify(&to_file(&p, &planner, seed, &short), EquilibriumSolver::Fast) {
            panic!("the shortened plan of seed {seed}: {e}");
        }
    }
    assert!(shorter > 0, "a window was replaced by fewer motions");
}
