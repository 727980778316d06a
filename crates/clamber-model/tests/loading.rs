//! Loader and validation tests: every rejected input gets an error naming file, field and reason.

use clamber_model::{ModelError, Problem, Robot, Terrain};
use std::path::{Path, PathBuf};

fn fixture(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures").join(rel)
}

fn write(dir: &tempdir::Dir, name: &str, text: &str) -> PathBuf {
    let p = dir.0.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

mod tempdir {
    use std::path::PathBuf;
    /// A per-test scratch directory under the target dir, removed on drop.
    pub struct Dir(pub PathBuf);
    impl Dir {
        pub fn new(tag: &str) -> Dir {
            let p = std::env::temp_dir().join(format!("clamber-model-test-{}-{tag}", std::process::id()));
            let _ = std::fs::remove_dir_all(&p);
            std::fs::create_dir_all(&p).unwrap();
            Dir(p)
        }
    }
    impl Drop for Dir {
        fn drop(&mut self) {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }
}

const ROBOT_JSON: &str = r#"{ "name": "LEMUR IIb", "chassis_radius": 0.15, "hip_angles_deg": [45, 135, 225, 315],
  "link_lengths": [0.2, 0.2], "link_radius": 0.02, "hip_limits_deg": [-90, 90], "elbow_limits_deg": [-150, 150],
  "chassis_mass": 4.6, "link_mass": 0.3, "torque_limits": [8, 8] }"#;

fn robot_with(field: &str, value: &str) -> String {
    let mut v: serde_json::Value = serde_json::from_str(ROBOT_JSON).unwrap();
    v[field] = serde_json::from_str(value).unwrap();
    v.to_string()
}

fn expect_invalid(err: ModelError, field: &str, reason_part: &str) {
    match &err {
        ModelError::Invalid { field: f, reason, .. } => {
            assert_eq!(f, field, "wrong field in {err}");
            assert!(reason.contains(reason_part), "reason `{reason}` lacks `{reason_part}`");
        }
        other => panic!("expected an Invalid error on `{field}`, got {other:?}"),
    }
}

#[test]
fn shipped_lemur2b_matches_builtin() {
    let loaded = Robot::load(fixture("robots/lemur2b.ron")).unwrap();
    assert_eq!(loaded, Robot::lemur2b());
    assert!(loaded.is_cyclically_symmetric());
    assert!(loaded.is_mirror_symmetric());
}

#[test]
fn json_robot_loads_and_equals_ron() {
    let d = tempdir::Dir::new("json");
    let p = write(&d, "r.json", ROBOT_JSON);
    assert_eq!(Robot::load(&p).unwrap(), Robot::lemur2b());
}

#[test]
fn ron_arrays_may_use_brackets_and_torque_limits_may_be_omitted() {
    let d = tempdir::Dir::new("ronbr");
    let text = r#"(name: "x", chassis_radius: 0.15, hip_angles_deg: [45, 135, 225, 315], link_lengths: [0.2, 0.2],
        link_radius: 0.02, hip_limits_deg: [-90, 90], elbow_limits_deg: [-150, 150], chassis_mass: 4.6, link_mass: 0.3)"#;
    let r = Robot::load(write(&d, "r.ron", text)).unwrap();
    assert_eq!(r.torque_limits(), None);
}

#[test]
fn robot_rejects_bad_numbers() {
    let d = tempdir::Dir::new("badnum");
    let cases: &[(&str, &str, &str, &str)] = &[
        ("link_lengths", "[-0.2, 0.2]", "link_lengths[0]", "positive"),
        ("link_lengths", "[0.2, 0.0]", "link_lengths[1]", "positive"),
        ("chassis_radius", "0", "chassis_radius", "positive"),
        ("link_radius", "-1", "link_radius", "positive"),
        ("chassis_mass", "-4.6", "chassis_mass", "positive"),
        ("link_mass", "-0.3", "link_mass", "must be in [0"),
        ("link_lengths", "[1e308, 0.2]", "link_lengths[0]", "at most 100 m"),
        ("chassis_mass", "1e300", "chassis_mass", "at most"),
        ("hip_angles_deg", "[45, 135, 225, 1e9]", "hip_angles_deg[3]", "within"),
        ("torque_limits", "[1e20, 8]", "torque_limits[0]", "at most"),
        ("torque_limits", "[8, 0]", "torque_limits[1]", "positive"),
        ("hip_limits_deg", "[90, -90]", "hip_limits_deg", "greater than max"),
        ("elbow_limits_deg", "[10, -10]", "elbow_limits_deg", "greater than max"),
    ];
    for (field, value, path, reason) in cases {
        let p = write(&d, "r.json", &robot_with(field, value));
        let err = Robot::load(&p).unwrap_err();
        assert!(err.to_string().contains("r.json"), "error names the file: {err}");
        expect_invalid(err, path, reason);
    }
}

#[test]
fn robot_rejects_nan_and_infinity() {
    // JSON has no NaN; RON does.
    let d = tempdir::Dir::new("nan");
    let base = r#"(name: "x", chassis_radius: 0.15, hip_angles_deg: (45, 135, 225, 315), link_lengths: (0.2, 0.2),
        link_radius: 0.02, hip_limits_deg: (-90, 90), elbow_limits_deg: (-150, 150), chassis_mass: 4.6, link_mass: 0.3)"#;
    for (from, to, field) in [
        ("chassis_radius: 0.15", "chassis_radius: NaN", "chassis_radius"),
        ("chassis_radius: 0.15", "chassis_radius: inf", "chassis_radius"),
        ("link_mass: 0.3", "link_mass: NaN", "link_mass"),
        ("(45, 135", "(45, -inf", "hip_angles_deg[1]"),
        ("(-90, 90)", "(-90, NaN)", "hip_limits_deg[1]"),
    ] {
        let err = Robot::load(write(&d, "r.ron", &base.replace(from, to))).unwrap_err();
        expect_invalid(err, field, "finite");
    }
}

#[test]
fn wrong_array_lengths_are_named() {
    let d = tempdir::Dir::new("len");
    let err = Robot::load(write(&d, "r.json", &robot_with("link_lengths", "[0.2, 0.2, 0.2]"))).unwrap_err();
    assert!(err.to_string().contains("expected a list of 2 values"), "{err}");
}

#[test]
fn unreadable_and_unknown_files() {
    let err = Robot::load("/nonexistent/robot.ron").unwrap_err();
    assert!(matches!(err, ModelError::Io { .. }), "{err:?}");
    assert!(err.to_string().contains("/nonexistent/robot.ron"));
    // The cause is in the message once: a reporter that walks the chain does not print it again.
    assert!(err.to_string().contains("No such file"), "{err}");
    assert!(std::error::Error::source(&err).is_none(), "the cause would print twice");
    let err = Robot::load("robot.yaml").unwrap_err();
    assert!(matches!(err, ModelError::UnknownFormat { .. }));
    let d = tempdir::Dir::new("garbage");
    let err = Robot::load(write(&d, "r.json", "{ \"name\": ")).unwrap_err();
    match err {
        ModelError::Parse { path, message } => {
            assert!(path.ends_with("r.json"));
            assert!(message.contains("line"), "parser position in `{message}`");
        }
        other => panic!("{other:?}"),
    }
    // A missing field is a parse error naming it.
    let err = Robot::load(write(&d, "r2.json", r#"{ "name": "x" }"#)).unwrap_err();
    assert!(err.to_string().contains("chassis_radius"), "{err}");
}

fn terrain_json(holds: &str) -> String {
    format!(r#"{{ "incline_deg": 60, "friction": 0.5, "holds": [{holds}] }}"#)
}

#[test]
fn terrain_rejects_duplicates_and_bad_values() {
    let d = tempdir::Dir::new("terrain");
    let dup =
        terrain_json(r#"{"id": 1, "x": 0, "y": 0, "normal_deg": 90}, {"id": 1, "x": 1, "y": 0, "normal_deg": 90}"#);
    expect_invalid(Terrain::load(write(&d, "t.json", &dup)).unwrap_err(), "holds[1].id", "duplicate hold id 1");
    let neg = terrain_json(r#"{"id": -1, "x": 0, "y": 0, "normal_deg": 90}"#);
    assert!(matches!(Terrain::load(write(&d, "t.json", &neg)).unwrap_err(), ModelError::Parse { .. }));
    let steep = r#"{ "incline_deg": 120, "holds": [] }"#;
    expect_invalid(Terrain::load(write(&d, "t.json", steep)).unwrap_err(), "incline_deg", "between 0 and 90");
    let fr = r#"{ "friction": -0.1, "holds": [] }"#;
    expect_invalid(Terrain::load(write(&d, "t.json", fr)).unwrap_err(), "friction", "must be in [0, 10]");
    let fr = r#"{ "friction": 1000, "holds": [] }"#;
    expect_invalid(Terrain::load(write(&d, "t.json", fr)).unwrap_err(), "friction", "must be in [0, 10]");
    let far = r#"{ "holds": [{ "id": 0, "x": 1e308, "y": 0, "normal_deg": 90 }] }"#;
    expect_invalid(Terrain::load(write(&d, "t.json", far)).unwrap_err(), "holds[0].x", "within +-1000 m");
    let nan = "(holds: [(id: 0, x: NaN, y: 0, normal_deg: 90)])";
    expect_invalid(Terrain::load(write(&d, "t.ron", nan)).unwrap_err(), "holds[0].x", "finite");
    let defaults = Terrain::load(write(&d, "t.json", r#"{ "holds": [] }"#)).unwrap();
    assert!((defaults.incline().to_degrees() - 60.0).abs() < 1e-12);
    assert_eq!(defaults.friction(), 0.5);
}

fn problem_json(stance: &str, config: &str, goal: u32) -> String {
    let holds = (0..6)
        .map(|i| format!(r#"{{"id": {i}, "x": {}, "y": 0, "normal_deg": 90}}"#, i as f64 * 0.3))
        .collect::<Vec<_>>()
        .join(",");
    format!(
        r#"{{ "name": "t", "robot": {ROBOT_JSON}, "terrain": {}, "start": {{ "stance": {stance} {config} }}, "goal_hold": {goal} }}"#,
        terrain_json(&holds)
    )
}

#[test]
fn problem_validation() {
    let d = tempdir::Dir::new("problem");
    let ok = Problem::load(write(&d, "p.json", &problem_json("[0, 1, 2, 3]", "", 5))).unwrap();
    assert_eq!(ok.start_config, None);
    let cases = [
        (problem_json("[0, 1, 2, 9]", "", 5), "start.stance[3]", "no hold with id 9"),
        (problem_json("[0, 1, 1, 3]", "", 5), "start.stance[2]", "already used by limb 1"),
        (problem_json("[0, 1, 2, null]", "", 5), "start.stance", "4-hold"),
        (problem_json("[0, null, 2, null]", "", 5), "start.stance", "3 or 4 holds"),
        (problem_json("[0, 1, 2, 3]", ", \"config\": [0, 0, 0]", 5), "start.config", "11 numbers, got 3"),
        (problem_json("[0, 1, 2, 3]", "", 42), "goal_hold", "no hold with id 42"),
    ];
    for (text, field, reason) in cases {
        let err = Problem::load(write(&d, "p.json", &text)).unwrap_err();
        assert!(err.to_string().contains("p.json"), "{err}");
        expect_invalid(err, field, reason);
    }
    // Errors inside an inline robot carry the prefix.
    let bad_robot = problem_json("[0, 1, 2, 3]", "", 5).replace("\"link_radius\": 0.02", "\"link_radius\": -0.02");
    expect_invalid(Problem::load(write(&d, "p.json", &bad_robot)).unwrap_err(), "robot.link_radius", "positive");
}

#[test]
fn problem_paths_resolve_relative_to_the_problem_file() {
    let d = tempdir::Dir::new("paths");
    std::fs::create_dir_all(d.0.join("robots")).unwrap();
    std::fs::copy(fixture("robots/lemur2b.ron"), d.0.join("robots/lemur2b.ron")).unwrap();
    write(
        &d,
        "wall.json",
        &terrain_json(
            r#"{"id": 0, "x": 0, "y": 0, "normal_deg": 90},{"id": 1, "x": 1, "y": 0, "normal_deg": 90},{"id": 2, "x": 2, "y": 0, "normal_deg": 90},{"id": 3, "x": 3, "y": 0, "normal_deg": 90}"#,
        ),
    );
    std::fs::create_dir_all(d.0.join("problems")).unwrap();
    let text = r#"(name: "rel", robot: "../robots/lemur2b.ron", terrain: "../wall.json", start: (stance: [0, 1, 2, 3]), goal_hold: 3)"#;
    let p = Problem::load(write(&d, "problems/p.ron", text)).unwrap();
    assert_eq!(p.robot, Robot::lemur2b());
    assert_eq!(p.terrain.holds().len(), 4);
    // A missing referenced file is an I/O error naming that file.
    let text = r#"(name: "rel", robot: "../robots/nope.ron", terrain: "../wall.json", start: (stance: [0, 1, 2, 3]), goal_hold: 3)"#;
    let err = Problem::load(write(&d, "problems/p.ron", text)).unwrap_err();
    assert!(err.to_string().contains("nope.ron"), "{err}");
}

#[test]
fn problem_round_trips_through_its_inline_spec() {
    let d = tempdir::Dir::new("roundtrip");
    let p = Problem::load(write(&d, "p.json", &problem_json("[0, 1, 2, 3]", "", 5))).unwrap();
    let text = serde_json::to_string(&p.spec()).unwrap();
    let q = Problem::load(write(&d, "q.json", &text)).unwrap();
    assert_eq!(p.robot, q.robot);
    assert_eq!(p.terrain, q.terrain);
    assert_eq!(p.start_stance, q.start_stance);
}
