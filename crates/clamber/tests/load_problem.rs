//! `clamber::load_problem` checks the start configuration's feasibility, naming `start.config`.

use std::path::Path;

#[test]
fn demo_problem_loads_and_its_start_is_feasible() {
    let p = clamber::load_problem(concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures/problems/demo.ron")).unwrap();
    assert_eq!(p.name, "demo");
    assert_eq!(p.terrain.holds().len(), 18);
    assert!(p.start_config.is_some());
}

#[test]
fn an_infeasible_start_configuration_is_rejected_with_its_reason() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures");
    let text = std::fs::read_to_string(root.join("problems/demo.ron")).unwrap();
    let robot = root.join("robots/lemur2b.ron").canonicalize().unwrap();
    // Move the chassis 5 cm: the hands leave their holds.
    let bad = text.replace("\"../robots/lemur2b.ron\"", &format!("{:?}", robot.display().to_string())).replacen(
        "config: Some([\n            0.0,",
        "config: Some([\n            0.05,",
        1,
    );
    assert_ne!(bad, text);
    let path = std::env::temp_dir().join(format!("clamber-bad-start-{}.ron", std::process::id()));
    std::fs::write(&path, bad).unwrap();
    let err = clamber::load_problem(&path).unwrap_err();
    std::fs::remove_file(&path).ok();
    let msg = err.to_string();
    assert!(msg.contains("start.config") && msg.contains("not feasible at the start stance"), "{msg}");
    assert!(msg.contains("hand is"), "names the failed test: {msg}");
}

/// `open_problem` takes a file or a shipped problem's name; a name that is neither lists the shipped ones,
/// and a missing file with an extension is a missing file.
#[test]
fn open_problem_takes_a_file_or_a_shipped_name() {
    let by_name = clamber::open_problem("wall-3m").unwrap();
    let file = concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures/problems/wall-3m.ron");
    assert_eq!(by_name.spec(), clamber::open_problem(file).unwrap().spec());
    let e = clamber::open_problem("paper-9").unwrap_err().to_string();
    assert!(e.contains("not a shipped problem") && e.contains("paper-1"), "{e}");
    let e = clamber::open_problem("/nonexistent/p.ron").unwrap_err().to_string();
    assert!(e.contains("cannot read file"), "{e}");
}

/// A plan file stands for the problem it records (a replanning's file: the changed wall from where the robot
/// stood); a plan file whose problem is malformed is refused naming the field under `problem`, and any other
/// JSON keeps the problem parser's own error.
#[test]
fn a_plan_file_stands_for_the_problem_it_records() {
    let problem = clamber::open_problem("paper-4").unwrap();
    let planned = clamber::plan_default(&problem).unwrap();
    assert!(planned.found());
    let dir = std::env::temp_dir().join(format!("clamber-plan-as-problem-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("plan.json");
    planned.save(&path).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    let read = clamber::open_problem(&path).unwrap();
    assert_eq!(read.spec(), problem.spec());
    let broken = dir.join("broken.json");
    std::fs::write(&broken, text.replacen("\"goal_hold\":", "\"goal_hole\":", 1)).unwrap();
    let e = clamber::open_problem(&broken).unwrap_err().to_string();
    assert!(e.contains("field `problem.goal_hole`"), "{e}");
    let other = dir.join("other.json");
    std::fs::write(&other, r#"{"format": "something-else/1", "problem": {}}"#).unwrap();
    let e = clamber::open_problem(&other).unwrap_err().to_string();
    assert!(e.contains("field `format`: unknown field"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}
