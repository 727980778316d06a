//! The `clamber` binary's learning commands: labelling (interrupted, resumed, sharded), sweeps of walls and
//! robots, training, and the classifier `learn` registers.

mod common;

use common::*;
use std::process::Command;

#[test]
fn an_interrupted_labelling_run_keeps_its_blocks_and_resumes_to_the_same_file() {
    let d = scratch("data");
    let whole = d.join("whole.jsonl");
    let part = d.join("part.jsonl");
    // About 2.5 s of labelling on 2 cores, in 30 blocks of 40.
    let common = ["--count", "1200", "--block-size", "40", "--budget", "5000", "--seed", "4"];
    let mut args = vec!["data", "--out", whole.to_str().unwrap()];
    args.extend(common);
    let (code, out, err) = clamber(&args);
    assert_eq!(code, 0, "{out}{err}");
    // Interrupt a second run with SIGINT, as Ctrl-C does, once its partial file holds a block.
    let child = Command::new(env!("CARGO_BIN_EXE_clamber"))
        .args(["data", "--out", part.to_str().unwrap()])
        .args(common)
        .current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let partial = d.join("part.jsonl.partial");
    let t0 = std::time::Instant::now();
    while std::fs::read_to_string(&partial).map(|t| t.lines().count()).unwrap_or(0) < 41 && t0.elapsed().as_secs() < 60
    {
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let status = Command::new("kill").args(["-INT", &child.id().to_string()]).status().unwrap();
    assert!(status.success());
    let out = child.wait_with_output().unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    if out.status.code() == Some(0) {
        // The run finished before the signal arrived: nothing to resume (a very fast machine).
        assert_eq!(std::fs::read_to_string(&part).unwrap(), std::fs::read_to_string(&whole).unwrap());
        return;
    }
    assert_eq!(out.status.code(), Some(130), "{stdout}");
    assert!(stdout.contains("interrupted") && stdout.contains("--resume"), "{stdout}");
    assert!(!part.exists() && partial.exists());
    // Without --resume the partial file is not silently replaced.
    let mut args = vec!["data", "--out", part.to_str().unwrap()];
    args.extend(common);
    let (code, _, err) = clamber(&args);
    assert_eq!(code, 2);
    assert!(err.contains("pass --resume"), "{err}");
    args.push("--resume");
    let (code, out, err) = clamber(&args);
    assert_eq!(code, 0, "{out}{err}");
    assert!(out.contains("resuming"), "{out}");
    assert_eq!(std::fs::read_to_string(&part).unwrap(), std::fs::read_to_string(&whole).unwrap());
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn small_runs_split_evenly_into_shards_that_concatenate_to_the_whole_run() {
    let d = scratch("shards");
    let mut parts = String::new();
    for k in 0..2 {
        let p = d.join(format!("s{k}.jsonl"));
        let shard = format!("{k}/2");
        let (code, out, err) =
            clamber(&["data", "--count", "20", "--budget", "2000", "--shard", &shard, "--out", p.to_str().unwrap()]);
        assert_eq!(code, 0, "{err}");
        assert!(out.starts_with("10 labelled transitions"), "{out}");
        parts.push_str(&std::fs::read_to_string(&p).unwrap());
    }
    let whole = d.join("all.jsonl");
    let (code, _, err) = clamber(&["data", "--count", "20", "--budget", "2000", "--out", whole.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let records = |t: &str| t.lines().filter(|l| !l.starts_with("{\"header\"")).map(str::to_owned).collect::<Vec<_>>();
    assert_eq!(records(&parts), records(&std::fs::read_to_string(&whole).unwrap()));
    // `clamber merge` checks the shards and gives back the unsharded run, byte for byte.
    let (s0, s1, merged) = (d.join("s0.jsonl"), d.join("s1.jsonl"), d.join("merged.jsonl"));
    let (code, out, err) =
        clamber(&["merge", s1.to_str().unwrap(), s0.to_str().unwrap(), "--out", merged.to_str().unwrap()]);
    assert_eq!(code, 0, "{out}{err}");
    assert_eq!(std::fs::read(&merged).unwrap(), std::fs::read(&whole).unwrap());
    let (code, _, err) = clamber(&["merge", s0.to_str().unwrap(), "--out", d.join("m1.jsonl").to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(err.contains("shard 1/2 is missing"), "{err}");
    let (code, _, err) = clamber(&[
        "merge",
        s0.to_str().unwrap(),
        s0.to_str().unwrap(),
        s1.to_str().unwrap(),
        "--out",
        d.join("m2.jsonl").to_str().unwrap(),
    ]);
    assert_eq!(code, 2);
    assert!(err.contains("given more than once"), "{err}");
    // The concatenated shards are one valid labels file.
    let joined = d.join("joined.jsonl");
    std::fs::write(&joined, &parts).unwrap();
    let (code, out, err) = clamber(&["eval", "--model", "nn", "--labels", joined.to_str().unwrap()]);
    assert_eq!(code, 0, "{out}{err}");
    assert!(out.contains("20 examples"), "{out}");
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn another_robot_plans_without_a_classifier_then_with_the_one_learn_registers() {
    let d = scratch("learn");
    let registry = d.join("models");
    let robot = d.join("long-arm.ron");
    std::fs::write(
        &robot,
        r#"(name: "Long-arm", chassis_radius: 0.17, hip_angles_deg: [45, 135, 225, 315], link_lengths: [0.22, 0.20],
            link_radius: 0.02, hip_limits_deg: [-90, 90], elbow_limits_deg: [-150, 150], chassis_mass: 5.0,
            link_mass: 0.35, torque_limits: [10.0, 10.0])"#,
    )
    .unwrap();
    // The demo's wall with this robot, and no start configuration (the planner samples one).
    let mut problem = demo_problem(&d);
    problem["robot"] = serde_json::json!(robot.to_str().unwrap());
    problem["start"].as_object_mut().unwrap().remove("config");
    let p = d.join("long-arm-demo.json");
    std::fs::write(&p, problem.to_string()).unwrap();
    let run = |args: &[&str]| clamber_with(args, &[("CLAMBER_MODELS", registry.as_os_str())]);
    // No classifier for this robot: the default plan falls back to Basic-MSP and says how to make one.
    let (code, out, err) = run(&["plan", p.to_str().unwrap()]);
    assert_eq!(code, 0, "{out}{err}");
    assert!(err.contains("no classifier for robot `Long-arm`") && err.contains("clamber learn"), "{err}");
    assert!(out.contains("basic-msp on"), "{out}");
    // One command makes and registers one (small here: 600 labels, 2 folds).
    let (code, out, err) =
        run(&["learn", robot.to_str().unwrap(), "--count", "600", "--budget", "3000", "--folds", "2"]);
    assert_eq!(code, 0, "{out}{err}");
    assert!(out.contains("registered:"), "{out}");
    // Now the default plan uses it.
    let (code, out, err) = run(&["plan", p.to_str().unwrap()]);
    assert_eq!(code, 0, "{out}{err}");
    assert!(err.contains("using the classifier registered for robot `Long-arm`"), "{err}");
    assert!(out.contains("route-msp on"), "{out}");
    // A second learn reuses the labels.
    let (code, out, _) = run(&["learn", robot.to_str().unwrap(), "--count", "600", "--budget", "3000", "--folds", "2"]);
    assert_eq!(code, 0);
    assert!(out.contains("reusing"), "{out}");
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn a_wall_sweep_trains_one_classifier_for_many_walls() {
    let d = scratch("sweep");
    let dir = d.join("walls");
    let sweep = |extra: &[&str]| {
        let mut args =
            vec!["data", "--walls", "2", "--count", "60", "--budget", "2000", "--out", dir.to_str().unwrap()];
        args.extend_from_slice(extra);
        clamber(&args)
    };
    let (code, out, err) = sweep(&[]);
    assert_eq!(code, 0, "{out}{err}");
    assert!(out.contains("wall 0/2: incline 60 degrees, friction 0.533, seed 1"), "{out}");
    assert!(out.contains("wall 1/2: incline 45 degrees, friction 0.767, seed 2"), "{out}");
    let first = std::fs::read_to_string(dir.join("wall-00.jsonl")).unwrap();
    assert!(first.starts_with(r#"{"header":{"format":"clamber-labels/1""#) && first.contains(r#""incline_deg":60.0"#));
    // Resuming keeps finished walls; a wall outside the sweep and a bad range are usage errors.
    let (code, out, _) = sweep(&["--resume"]);
    assert_eq!(code, 0);
    assert!(out.contains("is complete, kept"), "{out}");
    assert_eq!(std::fs::read_to_string(dir.join("wall-00.jsonl")).unwrap(), first);
    // A finished file of another run (here another seed) is never taken for this one.
    let (code, _, err) = sweep(&["--resume", "--seed", "5"]);
    assert_eq!(code, 2);
    assert!(err.contains("belongs to another run"), "{err}");
    assert_eq!(sweep(&["--index", "2"]).0, 2);
    let (code, _, err) = sweep(&["--incline-range", "80,40"]);
    assert_eq!(code, 2);
    assert!(err.contains("--incline-range"), "{err}");
    let (code, _, err) = sweep(&["--incline", "50"]);
    assert_eq!(code, 2, "{err}");
    // Labels of two walls: a model of one wall refuses them, nn-wall learns from both.
    let model = d.join("m.json");
    let train = |extra: &[&str]| {
        let mut args = vec![
            "train",
            "--labels",
            dir.to_str().unwrap(),
            "--folds",
            "2",
            "--out",
            model.to_str().unwrap(),
            "--force",
        ];
        args.extend_from_slice(extra);
        clamber(&args)
    };
    let (code, _, err) = train(&["--model", "nn"]);
    assert_eq!(code, 2);
    assert!(err.contains("from 2 walls") && err.contains("--model nn-wall"), "{err}");
    let (code, _, err) = train(&["--model", "nn-wall", "--incline-range", "50,90", "--friction-range", "0.3,1.0"]);
    assert_eq!(code, 2);
    assert!(err.contains("outside the declared range") && err.contains("incline 45"), "{err}");
    let (code, out, err) = train(&["--model", "nn-wall", "--incline-range", "30,90", "--friction-range", "0.3,1.0"]);
    assert_eq!(code, 0, "{out}{err}");
    let m: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&model).unwrap()).unwrap();
    assert_eq!(m["walls"], serde_json::json!({"incline_deg": [30.0, 90.0], "friction": [0.3, 1.0]}));
    assert_eq!(m["model"]["Mlp"]["pre"]["map"], "GeometricWall");
    // Scored file by file, each on its own wall.
    let (code, out, err) = clamber(&["eval", "--model", model.to_str().unwrap(), "--labels", dir.to_str().unwrap()]);
    assert_eq!(code, 0, "{out}{err}");
    assert!(
        out.contains("| wall-00.jsonl | LEMUR IIb | 60 | 0.533 | 60 |")
            && out.contains("| wall-01.jsonl | LEMUR IIb | 45 | 0.767 | 60 |"),
        "{out}"
    );
    assert!(!err.contains("warning"), "{err}");
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn a_robot_sweep_trains_one_classifier_for_robots_like_lemur() {
    let d = scratch("robots");
    let dir = d.join("robots");
    let (code, out, err) =
        clamber(&["data", "--robots", "2", "--count", "60", "--budget", "2000", "--out", dir.to_str().unwrap()]);
    assert_eq!(code, 0, "{out}{err}");
    assert!(out.contains("robot 1/2: incline 55.8 degrees, friction 0.555, seed 2"), "{out}");
    let robot1 = std::fs::read_to_string(dir.join("robot-01.ron")).unwrap();
    assert!(robot1.contains("sweep robot 1") && robot1.contains("0.138"), "{robot1}");
    let model = d.join("m.json");
    let train = |extra: &[&str]| {
        let mut args =
            vec!["train", "--labels", dir.to_str().unwrap(), "--folds", "2", "--out", model.to_str().unwrap()];
        args.extend_from_slice(extra);
        args.push("--force");
        clamber(&args)
    };
    let (code, _, err) = train(&["--model", "nn-wall"]);
    assert_eq!(code, 2);
    assert!(err.contains("--model nn-robot"), "{err}");
    let (code, out, err) = train(&["--model", "nn-robot", "--sweep-ranges"]);
    assert_eq!(code, 0, "{out}{err}");
    let m: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&model).unwrap()).unwrap();
    assert_eq!(m["robots"]["link_lengths"], serde_json::json!([[0.16, 0.24], [0.16, 0.24]]));
    assert_eq!(m["walls"]["incline_deg"], serde_json::json!([30.0, 90.0]));
    assert_eq!(m["model"]["Mlp"]["pre"]["map"], "GeometricWallBody");
    // It plans for a robot it never saw, in its range, and refuses one that differs in a fixed part.
    let mut problem = demo_problem(&d);
    problem["robot"]["name"] = serde_json::json!("Short-arm");
    problem["robot"]["link_lengths"] = serde_json::json!([0.19, 0.19]);
    problem["start"].as_object_mut().unwrap().remove("config");
    let p = d.join("short-arm.json");
    std::fs::write(&p, problem.to_string()).unwrap();
    let (code, out, err) =
        clamber(&["plan", p.to_str().unwrap(), "--classifier", model.to_str().unwrap(), "--max-expansions", "3000"]);
    assert!(code == 0 || code == 1, "{out}{err}");
    assert!(!err.contains("warning"), "{err}");
    problem["robot"]["link_radius"] = serde_json::json!(0.025);
    std::fs::write(&p, problem.to_string()).unwrap();
    let (code, _, err) = clamber(&["plan", p.to_str().unwrap(), "--classifier", model.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(err.contains("differs in link radius"), "{err}");
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn a_robot_like_lemur_gets_the_shipped_robot_conditioned_classifier_by_default() {
    let d = scratch("midarm");
    let mut problem = demo_problem(&d);
    problem["robot"]["name"] = serde_json::json!("Mid-arm");
    problem["robot"]["link_lengths"] = serde_json::json!([0.21, 0.19]);
    problem["robot"]["chassis_mass"] = serde_json::json!(4.2);
    problem["start"].as_object_mut().unwrap().remove("config");
    let p = d.join("mid-arm.json");
    std::fs::write(&p, problem.to_string()).unwrap();
    let registry = d.join("empty-registry");
    let run = |args: &[&str]| clamber_with(args, &[("CLAMBER_MODELS", registry.as_os_str())]);
    let (code, out, err) = run(&["plan", p.to_str().unwrap(), "--max-expansions", "20000"]);
    assert_eq!(code, 0, "{out}{err}");
    assert!(err.contains("using the shipped robot-conditioned classifier `nn-robot` for robot `Mid-arm`"), "{err}");
    assert!(!err.contains("warning"), "{err}");
    let plan = d.join("plan.json");
    let (code, _, err) = run(&["plan", p.to_str().unwrap(), "--out", plan.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert!(std::fs::read_to_string(&plan).unwrap().contains("\"classifier\":\"nn-robot\""));
    assert_eq!(run(&["verify", plan.to_str().unwrap()]).0, 0);
    // Outside the range (torque limits 20% above its highest): no default classifier, Basic-MSP.
    problem["robot"]["torque_limits"] = serde_json::json!([12.0, 12.0]);
    std::fs::write(&p, problem.to_string()).unwrap();
    let (code, out, err) = run(&["plan", p.to_str().unwrap()]);
    assert_eq!(code, 0, "{out}{err}");
    assert!(err.contains("no classifier for robot `Mid-arm`") && out.contains("basic-msp on"), "{out}{err}");
    // Named explicitly, it is used, with a warning that names what lies outside.
    let (_, _, err) = run(&["plan", p.to_str().unwrap(), "--classifier", "nn-robot", "--max-expansions", "20000"]);
    assert!(err.contains("torque_limits[0] 12"), "{err}");
    std::fs::remove_dir_all(&d).ok();
}
