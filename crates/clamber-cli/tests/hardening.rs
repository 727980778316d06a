//! The second hardening pass: each case here was found by fault injection against an earlier build, and each
//! test fails on that build.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

fn root() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
}

fn clamber(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_clamber")).args(args).current_dir(root()).output().expect("runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into(),
        String::from_utf8_lossy(&out.stderr).into(),
    )
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("clamber-hardening-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A plan file of paper-1 (no times), as JSON.
fn paper_1_plan(dir: &Path) -> (PathBuf, serde_json::Value) {
    let p = dir.join("p1.json");
    let (code, _, err) =
        clamber(&["plan", "fixtures/problems/paper-1.ron", "--out", p.to_str().unwrap(), "--no-times"]);
    assert_eq!(code, 0, "{err}");
    let v = serde_json::from_str(&std::fs::read_to_string(&p).unwrap()).unwrap();
    (p, v)
}

#[test]
fn a_huge_goal_distance_weight_is_refused_not_a_panic() {
    for args in [
        &["plan", "fixtures/problems/paper-1.ron", "--heuristic-weight", "1e308"][..],
        &["plan", "fixtures/problems/paper-1.ron", "--heuristic-weight", "1e308", "--planner", "fuzzy-msp"],
        &["bench", "--quick", "--heuristic-weight", "1e308", "--out-dir", "/nonexistent-clamber"],
    ] {
        let (code, _, err) = clamber(args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains("--heuristic-weight must be in [0, 1000], got 1e308"), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{err}");
    }
}

/// Starts `args`, creates `out` after `after_ms` (as another program might), waits, and returns the exit
/// code and standard error.
fn race(args: &[&str], out: &Path, after_ms: u64) -> (i32, String) {
    let child = Command::new(env!("CARGO_BIN_EXE_clamber"))
        .args(args)
        .current_dir(root())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(after_ms));
    assert!(!out.exists(), "the run wrote {} before the race began", out.display());
    std::fs::write(out, "someone else's file").unwrap();
    let o = child.wait_with_output().unwrap();
    (o.status.code().unwrap_or(-1), String::from_utf8_lossy(&o.stderr).into())
}

/// The path an `Exists` error says the output was kept at.
fn kept_path(err: &str) -> PathBuf {
    let at = err.find("the finished output is in ").expect("names where the output went") + 26;
    PathBuf::from(err[at..].trim())
}

#[test]
fn a_file_created_during_the_run_is_never_replaced() {
    let dir = scratch("race");
    let out = dir.join("plan.json");
    let args = [
        "plan",
        "fixtures/problems/wall-12m.ron",
        "--planner",
        "basic-msp",
        "--time-limit",
        "1.5",
        "--out",
        out.to_str().unwrap(),
    ];
    let (code, err) = race(&args, &out, 400);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("a file appeared there while the work went on"), "{err}");
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "someone else's file");
    let kept = kept_path(&err);
    assert_eq!(kept.extension().unwrap(), "json");
    let plan: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&kept).unwrap()).unwrap();
    assert_eq!(plan["format"], "clamber-plan/1");
    // With --force the file is replaced, as documented.
    let out2 = dir.join("plan2.json");
    let mut forced = args.to_vec();
    forced[7] = out2.to_str().unwrap();
    forced.push("--force");
    let (code, err) = race(&forced, &out2, 400);
    assert_eq!(code, 1, "not found within 1.5 s: {err}");
    assert!(std::fs::read_to_string(&out2).unwrap().contains("clamber-plan/1"));

    // clamber data's final rename of FILE.partial.
    let labels = dir.join("labels.jsonl");
    let args = ["data", "--count", "2000", "--budget", "2000", "--seed", "3", "--out", labels.to_str().unwrap()];
    let (code, err) = race(&args, &labels, 300);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("a file appeared there"), "{err}");
    assert_eq!(std::fs::read_to_string(&labels).unwrap(), "someone else's file");
    let kept = kept_path(&err);
    let (code, _, err) = clamber(&["eval", "--model", "nn", "--labels", kept.to_str().unwrap()]);
    assert_eq!(code, 0, "the kept labels are a whole labels file: {err}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn steps_does_not_count_from_a_start_it_cannot_stand_in() {
    let dir = scratch("steps");
    let (_, plan) = paper_1_plan(&dir);
    let mut problem = plan["problem"].clone();
    // Holds 0, 1, 2 and the goal 27: no feasible configuration, though the goal is held.
    problem["start"] = serde_json::json!({ "stance": [0, 1, 2, 27], "config": null });
    let p = dir.join("bad-start.json");
    std::fs::write(&p, problem.to_string()).unwrap();
    let (code, out, err) = clamber(&["steps", p.to_str().unwrap(), "--budget", "5000"]);
    assert_eq!(code, 1, "{out}{err}");
    assert!(out.contains("no feasible configuration of the start stance"), "{out}");
    assert!(!out.contains("0 motions"), "{out}");
    let (code, _, _) = clamber(&["plan", p.to_str().unwrap()]);
    assert_eq!(code, 1, "plan agrees");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn values_that_start_with_a_hyphen_reach_their_parsers() {
    let (code, out, err) = clamber(&["check", "fixtures/problems/paper-1.ron", "--stance", "-,1,2,3"]);
    assert_eq!(code, 0, "`-` for a free limb, as documented: {out}{err}");
    assert!(out.contains("FEASIBLE"), "{out}");
    let cases: &[(&[&str], &str)] = &[
        (&["plan", "fixtures/problems/paper-1.ron", "--seed", "-inf"], "invalid value '-inf' for '--seed"),
        (&["data", "--count", "10", "--out", "/tmp/x.jsonl", "--shard", "-1/2"], "--shard `-1/2`"),
        (&["plan", "fixtures/problems/paper-1.ron", "--time-limit", "-inf"], "--time-limit must be in"),
        (&["plan", "fixtures/problems/paper-1.ron", "--prior", "-1"], "--prior must be in (0, 1), got -1"),
        // Found by fault injection: a thread per job, 2^32 of them.
        (&["bench", "--seeds", "1", "--jobs", "4294967296"], "--jobs must be in 1..=1024, got 4294967296"),
        // The replanning suite skipped walls it could not make and wrote an empty table, with exit code 0.
        (&["bench", "--replan", "--seeds", "1", "--heights", "-3"], "must be in (0, 1000] m, got -3"),
        (&["bench", "--replan", "--seeds", "1", "--heights", "3,0"], "must be in (0, 1000] m, got 0"),
        (&["bench", "--scaling", "--seeds", "1", "--heights", "1e6"], "must be in (0, 1000] m, got 1000000"),
        (&["bench", "--replan", "--seeds", "1", "--heights", "nan"], "must be in (0, 1000] m, got NaN"),
        // A wall of the start's holds alone has no goal: it exited 1, "no wall with a feasible start".
        (&["terrain", "--wall", "--density", "0", "--out", "/tmp/x.ron"], "--density above 0 without a route"),
        (&["terrain", "--wall", "--gap", "3,2", "--out", "/tmp/x.ron"], "--gap FROM,TO with finite FROM < TO, got 3,2"),
    ];
    for (args, want) in cases {
        let (code, _, err) = clamber(args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains(want), "{args:?}: `{err}` lacks `{want}`");
    }
    // Path options keep their meaning: a flag after --out is no file name.
    let (code, _, err) = clamber(&["plan", "fixtures/problems/paper-1.ron", "--out", "--force"]);
    assert_eq!(code, 2);
    assert!(err.contains("a value is required for '--out"), "{err}");
}

#[test]
fn verify_refuses_records_no_run_could_write() {
    let dir = scratch("verify");
    let (_, plan) = paper_1_plan(&dir);
    type Edit = fn(&mut serde_json::Value);
    let cases: [(&str, Edit, &str); 7] = [
        ("prior", |p| p["planner"]["settings"]["prior"] = 7.into(), "planner.settings: prior must be in (0, 1), got 7"),
        ("graph", |p| p["planner"]["settings"]["max_graph"] = 0.into(), "max_graph must be positive, got 0"),
        ("milestones", |p| p["planner"]["settings"]["prm_milestones"] = 0.into(), "prm_milestones must be positive"),
        (
            "classifier",
            |p| p["planner"]["classifier"] = "no-such-model".into(),
            "`no-such-model` is no shipped classifier",
        ),
        (
            "time",
            |p| {
                p["stats"]["time_s"] = serde_json::json!({"total": -1.0, "sampling": 0.0, "classifier": 0.0, "planning": 0.0, "other": 0.0})
            },
            "stats.time_s.total is -1",
        ),
        (
            "weight",
            |p| p["planner"]["settings"]["heuristic_weight"] = 1e308.into(),
            "heuristic_weight must be in [0, 1000]",
        ),
        // Only a run that found nothing records why.
        ("reason", |p| p["reason"] = "wall_clock".into(), "a plan whose status is `found` records no reason"),
    ];
    for (name, edit, want) in cases {
        let mut p = plan.clone();
        edit(&mut p);
        let f = dir.join(format!("{name}.json"));
        std::fs::write(&f, p.to_string()).unwrap();
        let (code, out, err) = clamber(&["verify", f.to_str().unwrap()]);
        assert_eq!(code, 1, "{name}: {out}{err}");
        assert!(out.contains(want), "{name}: `{out}` lacks `{want}`");
    }
    // A classifier of one's own is accepted when its model file is given.
    let mut p = plan.clone();
    p["planner"]["classifier"] = "my-model".into();
    let f = dir.join("mine.json");
    std::fs::write(&f, p.to_string()).unwrap();
    let mut model: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(root().join("fixtures/models/nn.json")).unwrap()).unwrap();
    model["name"] = "my-model".into();
    let m = dir.join("my-model.json");
    std::fs::write(&m, model.to_string()).unwrap();
    let (code, out, _) = clamber(&["verify", f.to_str().unwrap()]);
    assert_eq!(code, 1, "{out}");
    let (code, out, err) = clamber(&["verify", f.to_str().unwrap(), "--classifier", m.to_str().unwrap()]);
    assert_eq!(code, 0, "{out}{err}");
    // Or its name alone, as for a predictor of one's own that has no model file.
    let (code, out, err) = clamber(&["verify", f.to_str().unwrap(), "--classifier", "my-model"]);
    assert_eq!(code, 0, "{out}{err}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn messages_name_the_field_the_value_and_what_differs() {
    let dir = scratch("messages");
    let (plan_path, plan) = paper_1_plan(&dir);
    let write = |name: &str, v: &serde_json::Value| {
        let f = dir.join(name);
        std::fs::write(&f, v.to_string()).unwrap();
        f
    };
    let mut p = plan["problem"].clone();
    p["robot"]["hip_angles_deg"] = serde_json::json!([45.0, 135.0]);
    let hips = write("hips.json", &p);
    let mut p = plan["problem"].clone();
    p["terrain"]["holds"][3]["x"] = "abc".into();
    let holds = write("holds.json", &p);
    let bom = dir.join("bom.json");
    let mut bytes = b"\xef\xbb\xbf".to_vec();
    bytes.extend(std::fs::read(&plan_path).unwrap());
    std::fs::write(&bom, bytes).unwrap();
    let mut p = plan["problem"].clone();
    p["robot"]["chassis_mass"] = 5.0.into();
    let heavy = write("heavy.json", &p);
    let mut p = plan["problem"].clone();
    p["robot"]["link_lengths"] = serde_json::json!([0.15, 0.15]);
    let short = write("short.json", &p);
    let s = |p: &PathBuf| p.to_str().unwrap().to_owned();
    let cases: Vec<(Vec<String>, &str)> = vec![
        (vec!["check".into(), s(&hips)], "field `robot.hip_angles_deg`: expected a list of 4 values, got 2"),
        (vec!["check".into(), s(&holds)], "field `terrain.holds[3].x`: invalid type: string \"abc\""),
        (vec!["check".into(), s(&bom)], "byte-order mark (BOM)"),
        (vec!["verify".into(), s(&bom)], "byte-order mark (BOM)"),
        (
            vec!["plan".into(), s(&heavy), "--classifier".into(), "nn".into()],
            "differs from it in chassis_mass (4.6 in the model, 5.0 in the problem)",
        ),
        (vec!["plan".into(), s(&short)], "leave `config` out and the planner samples a feasible start"),
        (vec!["plan".into(), "fixtures/problems/paper-1.ron".into(), "--anytime".into(), "0".into()], "got 0"),
        (vec!["steps".into(), "fixtures/problems/paper-1.ron".into(), "--max-steps".into(), "5000".into()], "got 5000"),
    ];
    for (args, want) in cases {
        let a: Vec<&str> = args.iter().map(String::as_str).collect();
        let (code, _, err) = clamber(&a);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains(want), "{args:?}: `{err}` lacks `{want}`");
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_labelling_time_limit_stops_inside_a_label() {
    let dir = scratch("label-limit");
    let out = dir.join("big.jsonl");
    // Offsets of up to 1 m: most transitions are empty, and the ones whose holds some heading could still
    // reach (the others are answered at once) sample their whole budget of 10^9, minutes of work, unless the
    // time limit reaches into the sampler.
    let t = std::time::Instant::now();
    let (code, stdout, err) = clamber(&[
        "data",
        "--count",
        "40",
        "--budget",
        "1000000000",
        "--domain",
        "1",
        "--time-limit",
        "1",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 1, "{stdout}{err}");
    assert!(stdout.contains("time limit reached"), "{stdout}");
    assert!(t.elapsed() < std::time::Duration::from_secs(10), "took {:?}", t.elapsed());
    std::fs::remove_dir_all(&dir).ok();
}
