//! The experiment harness: a small experiment's report has every run, verified, in a fixed order whatever the
//! number of jobs, and its renderings hold what they claim.

use clamber::search::TransitionClassifier;
use clamber_bench::{BenchError, Experiment, contenders, fixture};

fn setup() -> (Vec<clamber::model::Problem>, Vec<TransitionClassifier>) {
    let demo = clamber::load_problem(fixture("problems/demo.ron")).unwrap();
    let nn =
        TransitionClassifier::from_file(&clamber::shipped::load("nn").unwrap(), &demo.robot, &demo.terrain).unwrap();
    (vec![demo], vec![nn])
}

#[test]
fn a_small_experiment_reports_every_run_in_order_at_any_job_count() {
    let (problems, classifiers) = setup();
    let specs = ["basic", "pruned", "fuzzy", "fuzzy-calibrated:nn"];
    let c = contenders(&specs, &classifiers).unwrap();
    let labels: Vec<&str> = c.iter().map(|c| c.label.as_str()).collect();
    assert_eq!(labels, ["basic-msp", "pruned-msp/nn", "fuzzy-msp/nn", "fuzzy-msp/nn-calibrated"]);
    let experiment = Experiment { contenders: c, ..Experiment::new(problems, 2) };
    assert_eq!(experiment.len(), 8);
    let seen = std::sync::atomic::AtomicUsize::new(0);
    let one = experiment.run(&|_| _ = seen.fetch_add(1, std::sync::atomic::Ordering::Relaxed)).unwrap();
    assert_eq!(seen.into_inner(), 8, "on_run sees every run");
    let order: Vec<(&str, u64)> = one.runs.iter().map(|r| (r.planner.as_str(), r.seed)).collect();
    assert_eq!(order[..3], [("basic-msp", 1), ("basic-msp", 2), ("pruned-msp/nn", 1)]);
    assert!(one.runs.iter().all(|r| r.found && r.verified), "the demo is solved and every plan verifies");
    let two = Experiment { jobs: 2, ..experiment }.run(&|_| ()).unwrap();
    for (a, b) in one.runs.iter().zip(&two.runs) {
        let counts = |r: &clamber_bench::Run| {
            let mut s = r.stats;
            s.time_s = Default::default();
            (r.planner.clone(), r.seed, r.found, s)
        };
        assert_eq!(counts(a), counts(b), "the same counts with two jobs");
    }
    // Renderings.
    let csv = one.to_csv();
    assert_eq!(csv.lines().count(), 9, "a header and a line per run");
    assert!(csv.lines().nth(1).unwrap().starts_with("basic-msp,demo,1,true,true,"));
    let tables = one.tables();
    assert!(tables.contains("| demo | fuzzy-msp/nn | 2/2 | 2/2 |"), "{tables}");
    assert!(tables.contains("## Table I: Basic-MSP on demo") && tables.contains("## Table II: fuzzy-msp/nn on demo"));
    let svg = one.fig2_svg();
    assert!(svg.starts_with("<svg") && svg.contains("fuzzy-msp/nn-calibrated"));
    let json: serde_json::Value = serde_json::from_str(&one.to_json()).unwrap();
    assert_eq!(json["runs"].as_array().unwrap().len(), 8);
    let dir = std::env::temp_dir().join(format!("clamber-bench-test-{}", std::process::id()));
    one.write_to(&dir).unwrap();
    for f in ["runs.json", "runs.csv", "tables.md", "fig2.svg"] {
        assert!(dir.join(f).is_file(), "{f} written");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn contender_specs_are_checked() {
    let (problems, classifiers) = setup();
    assert!(matches!(contenders(&["astar"], &classifiers), Err(BenchError::UnknownPlanner(s)) if s == "astar"));
    assert!(matches!(contenders(&["fuzzy:svm"], &classifiers), Err(BenchError::NoClassifier(s)) if s == "fuzzy:svm"));
    assert!(matches!(contenders(&["pruned"], &[]), Err(BenchError::NoClassifier(_))));
    let empty = Experiment { seeds: 0, ..Experiment::new(problems.clone(), 1) };
    assert!(matches!(empty.run(&|_| ()), Err(BenchError::Empty)));
    let no_jobs = Experiment { jobs: 0, ..Experiment::new(problems, 1) };
    assert!(matches!(no_jobs.run(&|_| ()), Err(BenchError::Empty)));
}

/// The oracle re-runs just a plan's work: one sampling per transition and one PRM query per motion, all of
/// which exist (the plan has them), so at most a rare budget miss; the bench reports each run's time against it.
#[test]
fn the_oracle_reruns_a_plans_transitions_and_motions() {
    let (problems, classifiers) = setup();
    let p = &problems[0];
    let settings = clamber::search::MspSettings::default();
    let r = clamber::search::plan(
        p,
        clamber::search::Planner::Fuzzy(&classifiers[0], clamber::search::Posterior::Binary),
        &settings,
        2,
    )
    .unwrap();
    let o = clamber_bench::oracle(p, &r.motions, r.goal_stance.unwrap(), &settings, 2).unwrap();
    assert_eq!(o.motions, r.motions.len() as u64);
    assert_eq!(o.transitions, r.motions.len() as u64, "each motion ends on a transition's witness");
    assert!(o.sampling_failures + o.planning_failures <= 1, "{o:?}");
    assert!(o.total_s() > 0.0 && o.total_s() == o.sampling_s + o.planning_s);
    let experiment =
        Experiment { contenders: contenders(&["fuzzy"], &classifiers).unwrap(), ..Experiment::new(problems, 1) };
    let report = experiment.run(&|_| ()).unwrap();
    assert!(report.runs.iter().all(|r| r.oracle_s.is_some_and(|o| o > 0.0)), "every found run has an oracle");
    for r in &report.runs {
        // The parts are kept beside the total, and add up to it; the oracle re-ran the plan's own motions.
        let o = r.oracle.expect("a found run keeps its oracle's parts");
        assert_eq!(Some(o.total_s()), r.oracle_s);
        assert_eq!(o.motions, r.stats.path_length);
        let json = serde_json::to_value(r).unwrap();
        assert_eq!(json["oracle"]["motions"], serde_json::json!(o.motions), "runs.json records the parts");
    }
    let csv = report.to_csv();
    let header = csv.lines().next().unwrap();
    assert!(header.ends_with(",oracle_s"));
    assert_eq!(header.split(',').count(), csv.lines().nth(1).unwrap().split(',').count());
    assert!(report.tables().contains("median time / oracle"));
}

/// The scaling suite on one short wall: every run verified, every found plan with its oracle, and the
/// median ratio of time to oracle in the tables.
#[test]
fn the_scaling_suite_reports_each_plans_oracle() {
    let robot = clamber::shipped::robot();
    let wall = clamber_bench::scaling_wall(&robot, 1.5, 1).unwrap();
    let nn = TransitionClassifier::from_file(&clamber::shipped::load("nn").unwrap(), &robot, &wall.terrain).unwrap();
    let classifiers = [nn];
    let suite = clamber_bench::Scaling {
        heights: vec![1.5],
        seeds: 1,
        contenders: contenders(&["route"], &classifiers).unwrap(),
        settings: clamber::search::MspSettings::default(),
    };
    let report = suite.run(&robot, &|_| ()).unwrap();
    assert_eq!(report.runs.len(), 1);
    let run = &report.runs[0];
    assert!(run.found && run.verified, "{run:?}");
    let oracle = run.oracle_s.expect("a found plan has its oracle");
    let parts = run.oracle.expect("and its parts");
    assert_eq!(parts.total_s(), oracle);
    assert_eq!(parts.motions, run.stats.path_length);
    assert!(oracle > 0.0 && oracle < run.stats.time_s.total * 10.0, "oracle {oracle} s");
    let tables = report.tables();
    assert!(tables.contains("median time / oracle"), "{tables}");
    let row = tables.lines().find(|l| l.starts_with("| route-msp/nn | 1.5 |")).expect("a row");
    assert!(!row.trim_end().ends_with("| - |"), "the ratio is shown: {row}");
}
