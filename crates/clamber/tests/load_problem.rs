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
