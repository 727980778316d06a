//! `clamber terrain --robot`: problems generated for a robot other than LEMUR IIb, which carry that robot,
//! start where it stands and plan to valid plans; a bad robot file exits 2 naming it.

mod common;
use common::clamber;

#[test]
fn terrain_generates_for_the_robot_it_is_given() {
    let dir = common::scratch("robots");
    let robot = "benches/robots/long-limbed.ron";
    let links = |path: &std::path::Path| -> serde_json::Value {
        let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
        v["robot"]["link_lengths"].clone()
    };
    let wall = dir.join("wall.json");
    let args = ["terrain", "--wall", "--height", "1.5", "--density", "15", "--robot", robot, "--seed", "1"];
    let (code, out, err) = clamber(&[&args[..], &["--out", wall.to_str().unwrap()]].concat());
    assert_eq!(code, 0, "{out}{err}");
    assert_eq!(links(&wall), serde_json::json!([0.235, 0.23]));
    // The start is feasible for the robot the problem carries: the plan and its verification use that robot.
    let plan = dir.join("plan.json");
    let (code, out, err) = clamber(&["plan", wall.to_str().unwrap(), "--out", plan.to_str().unwrap()]);
    assert_eq!(code, 0, "{out}{err}");
    let (code, out, err) = clamber(&["verify", plan.to_str().unwrap(), "--reference"]);
    assert_eq!(code, 0, "{out}{err}");
    let steps = dir.join("steps.json");
    let args = ["terrain", "--holds", "12", "--steps", "4", "--robot", "benches/robots/heavy.ron", "--budget", "5000"];
    let (code, out, err) = clamber(&[&args[..], &["--out", steps.to_str().unwrap()]].concat());
    assert_eq!(code, 0, "{out}{err}");
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&steps).unwrap()).unwrap();
    assert_eq!(v["robot"]["name"], "heavy", "{}", v["robot"]);
    let (code, out, err) = clamber(&["steps", steps.to_str().unwrap(), "--budget", "5000"]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("first graspable after 4 motions"), "{out}");
    let missing = dir.join("no-such-robot.ron");
    let out = dir.join("x.ron");
    let (code, _, err) =
        clamber(&["terrain", "--wall", "--robot", missing.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(err.contains("no-such-robot.ron") && err.contains("cannot read file"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}
