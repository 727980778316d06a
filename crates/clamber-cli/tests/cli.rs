//! The `clamber` binary's contract: exit codes 0 / 1 / 2 and errors that name what and where.

use std::process::Command;

fn clamber(args: &[&str]) -> (i32, String, String) {
    clamber_with(args, &[])
}

/// The binary run from the repository's root with `args` and extra environment variables: exit code,
/// standard output, standard error.
fn clamber_with(args: &[&str], env: &[(&str, &std::ffi::OsStr)]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_clamber"))
        .args(args)
        .envs(env.iter().copied())
        .current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
        .output()
        .expect("runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into(),
        String::from_utf8_lossy(&out.stderr).into(),
    )
}

/// The binary started from the repository's root with `args` and the given standard output and error.
fn spawn(args: &[&str], stdout: std::process::Stdio, stderr: std::process::Stdio) -> std::process::Child {
    Command::new(env!("CARGO_BIN_EXE_clamber"))
        .args(args)
        .current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
        .stdout(stdout)
        .stderr(stderr)
        .spawn()
        .expect("runs")
}

/// The demo problem with robot and terrain inline, as a plan of it embeds it (made in `dir`).
fn demo_problem(dir: &std::path::Path) -> serde_json::Value {
    let plan = dir.join("demo-plan.json");
    let (code, _, err) = clamber(&["plan", "fixtures/problems/demo.ron", "--out", plan.to_str().unwrap(), "--force"]);
    assert_eq!(code, 0, "{err}");
    let file: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&plan).unwrap()).unwrap();
    file["problem"].clone()
}

#[test]
fn check_reports_a_feasible_start() {
    let (code, out, _) = clamber(&["check", "fixtures/problems/demo.ron"]);
    assert_eq!(code, 0, "{out}");
    assert!(out.contains("FEASIBLE"));
    assert!(out.contains("reference (clarabel): equilibrium LP feasible"));
}

#[test]
fn check_exits_1_on_an_infeasible_configuration() {
    // Every limb stretched: the hands are no longer on their holds (the contact test fails).
    let (code, out, _) = clamber(&["check", "fixtures/problems/demo.ron", "--config", "0,0,0,0,0,0,0,0,0,0,0"]);
    assert_eq!(code, 1, "{out}");
    assert!(out.contains("INFEASIBLE"), "{out}");
}

#[test]
fn bad_input_exits_2_with_a_clear_message() {
    let cases: &[(&[&str], &str)] = &[
        (&["check", "fixtures/problems/missing.ron"], "missing.ron: cannot read file"),
        (&["check", "fixtures/problems/demo.ron", "--config", "1,2"], "11 numbers, got 2"),
        (&["check", "fixtures/problems/demo.ron", "--stance", "0,1,2,99"], "no hold with id 99"),
        (&["check", "fixtures/problems/demo.ron", "--stance", "0,1,2"], "4 entries"),
        (&["check", "fixtures/problems/demo.ron", "--support", "9"], "limb 9 does not exist"),
        (&["check", "README.md"], "unknown file format"),
        (&["frobnicate"], "unrecognized subcommand"),
    ];
    for (args, msg) in cases {
        let (code, _, err) = clamber(args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains(msg), "{args:?}: `{err}` lacks `{msg}`");
        assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
    }
}

#[test]
fn plan_verify_render_round_trip() {
    let dir = std::env::temp_dir().join(format!("clamber-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let plan = dir.join("p.json");
    let (code, out, err) = clamber(&["plan", "fixtures/problems/paper-4.ron", "--out", plan.to_str().unwrap()]);
    assert_eq!(code, 0, "{out}{err}");
    assert!(out.contains("route-msp on paper-4: found"), "the default planner: {out}");
    let (code, out, _) = clamber(&["verify", plan.to_str().unwrap()]);
    assert_eq!(code, 0, "{out}");
    assert!(out.contains("valid"));
    let svg = dir.join("p.svg");
    let anim = dir.join("a.svg");
    let (code, _, err) = clamber(&[
        "render",
        plan.to_str().unwrap(),
        "--out",
        svg.to_str().unwrap(),
        "--animate",
        anim.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(std::fs::read_to_string(&svg).unwrap().contains("<svg"));
    assert!(std::fs::read_to_string(&anim).unwrap().contains("<animate"));
    // A tampered plan is invalid: exit 1.
    let text = std::fs::read_to_string(&plan).unwrap().replacen("\"goal_stance\":[", "\"goal_stance\":[null,", 1);
    let bad = dir.join("bad.json");
    std::fs::write(&bad, text).unwrap();
    let (code, _, _) = clamber(&["verify", bad.to_str().unwrap()]);
    assert!(code == 1 || code == 2, "tampered plan: exit {code}");
    let (code, _, err) = clamber(&["verify", "README.md"]);
    assert_eq!(code, 2, "{err}");
    let (code, _, err) = clamber(&["plan", "fixtures/problems/paper-4.ron", "--classifier", "nope"]);
    assert_eq!(code, 2);
    assert!(err.contains("neither a shipped classifier"));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn an_unreachable_goal_exits_1_with_not_found() {
    let dir = std::env::temp_dir().join(format!("clamber-unreachable-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // The demo problem, with the goal moved to a hold 20 m up the wall.
    let mut problem = demo_problem(&dir);
    problem["terrain"]["holds"]
        .as_array_mut()
        .unwrap()
        .push(serde_json::json!({ "id": 99, "x": 0.0, "y": 20.0, "normal_deg": 90.0 }));
    problem["goal_hold"] = serde_json::json!(99);
    let p = dir.join("far.json");
    std::fs::write(&p, problem.to_string()).unwrap();
    let out = dir.join("plan.json");
    let (code, stdout, stderr) = clamber(&["plan", p.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert_eq!(code, 1, "{stdout}{stderr}");
    assert!(stdout.contains("not found within budget"), "{stdout}");
    let plan: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(plan["status"], "not_found");
    assert_eq!(plan["motions"].as_array().unwrap().len(), 0);
    std::fs::remove_dir_all(&dir).ok();
}

/// Every shipped network plans a verifiable plan, and the plan file names the classifier it used.
#[test]
fn every_shipped_network_plans_and_is_named_in_the_plan() {
    let dir = std::env::temp_dir().join(format!("clamber-cli-nets-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for name in ["nn-wall", "nn", "nn-large"] {
        let plan = dir.join(format!("{name}.json"));
        let (code, out, err) =
            clamber(&["plan", "fixtures/problems/paper-4.ron", "--classifier", name, "--out", plan.to_str().unwrap()]);
        assert_eq!(code, 0, "{name}: {out}{err}");
        let text = std::fs::read_to_string(&plan).unwrap();
        assert!(text.contains(&format!("\"classifier\":\"{name}\"")), "{name} not named in the plan file");
        let (code, out, _) = clamber(&["verify", plan.to_str().unwrap()]);
        assert_eq!(code, 0, "{name}: {out}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

fn scratch(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("clamber-cli-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn outputs_are_checked_before_the_work_and_never_replace_an_input() {
    let d = scratch("out");
    let problem = d.join("self.json");
    // A JSON copy of paper-1: the problem a plan file embeds.
    let plan = d.join("p.json");
    let (code, _, err) = clamber(&["plan", "fixtures/problems/paper-1.ron", "--out", plan.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let text = std::fs::read_to_string(&plan).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    std::fs::write(&problem, v["problem"].to_string()).unwrap();
    let before = std::fs::read_to_string(&problem).unwrap();
    let p = problem.to_str().unwrap();
    let (txt, ttxt) = (d.join("p.txt"), d.join("t.txt"));
    let cases: &[(&[&str], &str)] = &[
        (&["plan", p, "--out", p], "refusing to overwrite"),
        (&["plan", p, "--out", p, "--force"], "refusing to overwrite"),
        (&["plan", p, "--out", plan.to_str().unwrap()], "file exists (pass --force"),
        (&["plan", p, "--out", "/nonexistent-dir/p.json"], "does not exist"),
        (&["plan", p, "--out", txt.to_str().unwrap()], "must end in .json"),
        (&["terrain", "--steps", "4", "--out", ttxt.to_str().unwrap()], "must end in .ron or .json"),
        (&["render", plan.to_str().unwrap(), "--out", plan.to_str().unwrap()], "must end in .svg"),
    ];
    for (args, msg) in cases {
        let (code, out, err) = clamber(args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains(msg), "{args:?}: `{err}` lacks `{msg}`");
        // Refused before planning: no summary was printed.
        assert!(!out.contains("found"), "{args:?}: {out}");
    }
    assert_eq!(std::fs::read_to_string(&problem).unwrap(), before, "the input is untouched");
    assert_eq!(std::fs::read_to_string(&plan).unwrap(), text, "the existing output is untouched");
    // --force replaces an existing output; no temporary file is left behind.
    let (code, _, err) = clamber(&["plan", p, "--out", plan.to_str().unwrap(), "--force"]);
    assert_eq!(code, 0, "{err}");
    let leftovers: Vec<_> = std::fs::read_dir(&d)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().ends_with(".tmp"))
        .collect();
    assert!(leftovers.is_empty());
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn plans_go_to_standard_output_and_are_byte_identical_without_times() {
    // `-` is standard output: the plan there, the summary on standard error.
    let (code, out, err) = clamber(&["plan", "fixtures/problems/paper-2.ron", "--out", "-", "--no-times"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).expect("stdout holds exactly the plan");
    assert_eq!(v["status"], "found");
    assert!(v["stats"].get("time_s").is_none(), "--no-times leaves the times out");
    assert!(err.contains("route-msp on paper-2: found"), "{err}");
    // The same seed at another thread count: the same bytes.
    let one = std::ffi::OsStr::new("1");
    let (_, again, _) = clamber_with(
        &["plan", "fixtures/problems/paper-2.ron", "--out", "-", "--no-times"],
        &[("RAYON_NUM_THREADS", one)],
    );
    assert_eq!(again, out);
}

#[test]
fn negative_numbers_are_values_and_nonsense_limits_are_refused() {
    let (code, _, err) = clamber(&["plan", "fixtures/problems/paper-1.ron", "--prior", "-1"]);
    assert_eq!(code, 2);
    assert!(err.contains("prior must be in (0, 1)"), "{err}");
    for limit in ["inf", "1e20", "NaN", "0"] {
        let (code, _, err) = clamber(&["plan", "fixtures/problems/paper-1.ron", "--time-limit", limit]);
        assert_eq!(code, 2, "{limit}: {err}");
        assert!(err.contains("--time-limit must be in (0, 10000000]"), "{limit}: {err}");
    }
    for (planner, weight) in [("route-msp", "-1"), ("fuzzy-msp", "NaN"), ("route-msp", "inf")] {
        let args = ["plan", "fixtures/problems/paper-1.ron", "--planner", planner, "--heuristic-weight", weight];
        let (code, _, err) = clamber(&args);
        assert_eq!(code, 2, "{planner} {weight}: {err}");
        assert!(err.contains("--heuristic-weight must be in [0, 1000]"), "{planner} {weight}: {err}");
    }
}

#[test]
fn a_classifier_for_other_physics_is_used_with_a_warning() {
    let d = scratch("phys");
    let plan = d.join("p.json");
    let (code, _, err) = clamber(&["plan", "fixtures/problems/paper-1.ron", "--out", plan.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let mut v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&plan).unwrap()).unwrap();
    v["problem"]["terrain"]["incline_deg"] = serde_json::json!(75.0);
    let problem = d.join("steep.json");
    std::fs::write(&problem, v["problem"].to_string()).unwrap();
    // The default, wall-conditioned classifier serves this wall: no warning.
    let (_, _, err) = clamber(&["plan", problem.to_str().unwrap(), "--max-expansions", "2000", "--time-limit", "30"]);
    assert!(!err.contains("warning"), "{err}");
    // A classifier of one wall warns and says what to run.
    let (_, _, err) = clamber(&[
        "plan",
        problem.to_str().unwrap(),
        "--classifier",
        "nn",
        "--max-expansions",
        "2000",
        "--time-limit",
        "30",
    ]);
    assert!(err.contains("warning: model `nn` was trained for incline 60"), "{err}");
    assert!(err.contains("clamber learn ROBOT.ron --incline 75.0"), "{err}");
    // So does the default outside the range it was trained on.
    v["problem"]["terrain"]["incline_deg"] = serde_json::json!(20.0);
    std::fs::write(&problem, v["problem"].to_string()).unwrap();
    let (_, _, err) = clamber(&["plan", problem.to_str().unwrap(), "--max-expansions", "2000", "--time-limit", "30"]);
    assert!(err.contains("warning: model `nn-wall` was trained on inclines 30-90 degrees"), "{err}");
    assert!(err.contains("outside that range") && err.contains("--incline 20.0"), "{err}");
    let (_, _, err) = clamber(&[
        "plan",
        problem.to_str().unwrap(),
        "--planner",
        "basic-msp",
        "--classifier",
        "svm",
        "--max-expansions",
        "50",
    ]);
    assert!(err.contains("--classifier svm is ignored"), "{err}");
    std::fs::remove_dir_all(&d).ok();
}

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
fn plan_verify_and_check_speak_json() {
    let d = scratch("json");
    let plan = d.join("p.json");
    let (code, out, err) = clamber(&["plan", "fixtures/problems/demo.ron", "--json", "--out", plan.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).expect("stdout is one JSON object");
    assert_eq!((v["status"].as_str(), v["planner"].as_str()), (Some("found"), Some("route-msp")));
    assert_eq!(v["path_length"], v["stats"]["path_length"]);
    let (code, out, _) = clamber(&["verify", plan.to_str().unwrap(), "--json"]);
    assert_eq!(code, 0);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["valid"], true);
    assert!(v["waypoints"].as_u64().unwrap() > 100);
    assert_eq!((&v["rule"], &v["motion"]), (&serde_json::Value::Null, &serde_json::Value::Null));
    // A waypoint pushed off its hold: the rule and the motion, in words for people and a word for scripts.
    let mut file: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&plan).unwrap()).unwrap();
    let x = &mut file["motions"][2]["waypoints"][1][0];
    *x = serde_json::json!(x.as_f64().unwrap() + 0.01);
    let bad = d.join("bad.json");
    std::fs::write(&bad, file.to_string()).unwrap();
    let (code, out, _) = clamber(&["verify", bad.to_str().unwrap(), "--json"]);
    assert_eq!(code, 1, "{out}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(
        (v["valid"].as_bool(), v["rule"].as_str(), v["motion"].as_u64()),
        (Some(false), Some("infeasible"), Some(2))
    );
    assert!(v["violation"].as_str().unwrap().starts_with("motion 2, waypoint 1: infeasible"), "{v}");
    let (code, out, _) =
        clamber(&["check", "fixtures/problems/demo.ron", "--json", "--config", "0,0,0,0,0,0,0,0,0,0,0"]);
    assert_eq!(code, 1);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!((v["feasible"].as_bool(), v["failed_test"].as_str()), (Some(false), Some("contact")));
    // --json and a plan on standard output cannot share it.
    let (code, _, err) = clamber(&["plan", "fixtures/problems/demo.ron", "--json", "--out", "-"]);
    assert_eq!(code, 2, "{err}");
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn messages_are_worded_for_people() {
    // Options a planner does not read are named, not silently ignored.
    let (code, _, err) = clamber(&["plan", "fixtures/problems/demo.ron", "--planner", "basic-msp", "--prior", "0.3"]);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("warning: --prior is not used by basic-msp"), "{err}");
    let (code, _, err) =
        clamber(&["plan", "fixtures/problems/demo.ron", "--planner", "fuzzy-msp", "--no-segment-tie-break"]);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("warning: --no-segment-tie-break is not used by fuzzy-msp"), "{err}");
    // No Rust debug names in reports.
    let (_, out, _) = clamber(&["check", "fixtures/problems/demo.ron", "--config", "0,0,0,0,0,0,0,0,0,0,0"]);
    assert!(out.contains("failed test: contact") && out.contains("hip 8 N m, elbow 8 N m"), "{out}");
    assert!(!out.contains("Some(") && !out.contains("[test:"), "{out}");
    // Shell completions.
    let (code, out, _) = clamber(&["completions", "bash"]);
    assert_eq!(code, 0);
    assert!(out.contains("_clamber()") && out.contains("verify"), "a bash completion script");
}

#[test]
fn render_writes_a_player_and_pictures_that_degrade_without_smil() {
    let d = scratch("render");
    let plan = d.join("p.json");
    let (code, _, err) = clamber(&["plan", "fixtures/problems/demo.ron", "--out", plan.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let (html, svg, anim) = (d.join("p.html"), d.join("p.svg"), d.join("a.svg"));
    let (code, _, err) = clamber(&[
        "render",
        plan.to_str().unwrap(),
        "--html",
        html.to_str().unwrap(),
        "--out",
        svg.to_str().unwrap(),
        "--animate",
        anim.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let page = std::fs::read_to_string(&html).unwrap();
    // Self-contained: no script, style or image from anywhere else.
    for remote in ["src=\"http", "href=\"http", "src=\"//", "@import"] {
        assert!(!page.contains(remote), "the player loads nothing from the network ({remote})");
    }
    assert!(page.contains("id=\"scrubber\"") && page.contains("\"motions\":[{"), "controls and data");
    let picture = std::fs::read_to_string(&svg).unwrap();
    for part in ["Legend", "0.5 m", "down-slope", "goal"] {
        assert!(picture.contains(part), "the picture has {part}");
    }
    // Without SMIL, every animated element still has the start pose's coordinates.
    let animation = std::fs::read_to_string(&anim).unwrap();
    let animated: Vec<&str> =
        animation.split("<line").skip(1).filter(|e| e.split("</line>").next().unwrap().contains("<animate")).collect();
    assert_eq!(animated.len(), 8, "four limbs of two links are animated");
    for e in &animated {
        let start_tag = e.split('>').next().unwrap();
        assert!(["x1=", "y1=", "x2=", "y2="].iter().all(|a| start_tag.contains(a)), "static coordinates: {start_tag}");
    }
    let chassis = animation.split("<circle").skip(1).find(|e| e.contains("<animate")).expect("an animated chassis");
    assert!(chassis.split('>').next().unwrap().contains("cx="), "the chassis has static coordinates");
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
fn terrain_makes_tall_walls_at_a_density_with_the_goal_at_the_top() {
    let d = scratch("wall");
    let out = d.join("wall.json");
    let wall = |out: &std::path::Path| {
        clamber(&[
            "terrain",
            "--wall",
            "--width",
            "1.2",
            "--height",
            "2",
            "--density",
            "20",
            "--route-rung",
            "0.2",
            "--seed",
            "3",
            "--out",
            out.to_str().unwrap(),
        ])
    };
    let (code, msg, err) = wall(&out);
    assert_eq!(code, 0, "{msg}{err}");
    let p: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let holds = p["terrain"]["holds"].as_array().unwrap();
    // 4 start holds, 2 x 10 route holds up to 2.3 m, 20 per m^2 over 1.2 m x 2.6 m.
    assert_eq!(holds.len(), 4 + 20 + 62, "{}", holds.len());
    let top = holds.iter().map(|h| h["y"].as_f64().unwrap()).fold(f64::MIN, f64::max);
    let goal = holds.iter().find(|h| h["id"] == p["goal_hold"]).unwrap();
    assert_eq!(goal["y"].as_f64().unwrap(), top, "the goal is the highest hold");
    // It loads, with a feasible start, and the same seed gives the same wall.
    let (code, _, err) = clamber(&["check", out.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let again = d.join("again.json");
    let (code, _, _) = wall(&again);
    assert_eq!(code, 0);
    assert_eq!(std::fs::read(&out).unwrap(), std::fs::read(&again).unwrap());
    // Wall mode takes no step count.
    let (code, _, err) = clamber(&["terrain", "--wall", "--steps", "4", "--out", d.join("x.ron").to_str().unwrap()]);
    assert_eq!(code, 2, "{err}");
    std::fs::remove_dir_all(&d).ok();
}

/// `--log-queries` writes one JSON line per one-step query; a wrong extension, the plan's own file, and
/// `--no-connectability` with a planner that has no prediction are usage errors (exit 2).
#[test]
fn plan_logs_its_one_step_queries() {
    let dir = std::env::temp_dir().join(format!("clamber-cli-log-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let log = dir.join("queries.jsonl");
    let args = ["plan", "fixtures/problems/paper-1.ron", "--planner", "fuzzy-msp", "--json", "--log-queries"];
    let (code, out, err) = clamber(&[&args[..], &[log.to_str().unwrap()]].concat());
    assert_eq!(code, 0, "{err}");
    let summary: serde_json::Value = serde_json::from_str(&out).unwrap();
    let text = std::fs::read_to_string(&log).unwrap();
    assert_eq!(text.lines().count() as u64, summary["stats"]["prm_queries"].as_u64().unwrap());
    for line in text.lines() {
        let q: serde_json::Value = serde_json::from_str(line).unwrap();
        assert!(
            q["evidence"]["branch_switches"].is_u64() && q["found"].is_boolean() && q["predicted"].is_f64(),
            "{line}"
        );
    }
    let bad = dir.join("queries.txt");
    let (code, _, err) = clamber(&["plan", "fixtures/problems/paper-1.ron", "--log-queries", bad.to_str().unwrap()]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--log-queries") && err.contains(".jsonl"), "{err}");
    let same = dir.join("same.json");
    let s = same.to_str().unwrap();
    let (code, _, err) = clamber(&["plan", "fixtures/problems/paper-1.ron", "--out", s, "--log-queries", s]);
    assert_eq!(code, 2, "{err}");
    let (code, _, err) =
        clamber(&["plan", "fixtures/problems/paper-1.ron", "--planner", "basic-msp", "--prior", "0.2"]);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("--prior is not used by basic-msp"), "an unused flag is named: {err}");
    // Every planner gives motions predicted hard the short re-query budget: not an unused flag.
    let (code, _, err) =
        clamber(&["plan", "fixtures/problems/paper-1.ron", "--planner", "basic-msp", "--no-connectability"]);
    assert_eq!(code, 0, "{err}");
    assert!(!err.contains("not used"), "{err}");
    for bad in [["--second-segment-length", "-0.3"], ["--segment-length", "nan"]] {
        let (code, _, err) = clamber(&["plan", "fixtures/problems/paper-1.ron", bad[0], bad[1]]);
        assert_eq!(code, 2, "{err}");
        assert!(err.contains(&format!("{} must be", bad[0])), "a bad value names its flag: {err}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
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

/// A reader of standard error that has gone (`clamber ... 2>&1 | head -1`, a closed terminal) is no reason to
/// panic: messages to it are dropped, and the command ends as it would have.
#[test]
fn a_closed_standard_error_is_no_reason_to_panic() {
    use std::io::Read as _;
    use std::process::Stdio;
    let run = |args: &[&str]| {
        let mut child = spawn(args, Stdio::piped(), Stdio::piped());
        // Close the reading end of standard error before the program writes to it.
        drop(child.stderr.take());
        let mut out = String::new();
        child.stdout.take().expect("piped").read_to_string(&mut out).expect("reads");
        (child.wait().expect("ends").code(), out)
    };
    // The plan goes to standard output and the run's summary to the closed standard error.
    let (code, out) = run(&["plan", "fixtures/problems/paper-1.ron", "--out", "-", "--no-times"]);
    assert_eq!(code, Some(0));
    assert!(out.starts_with("{\"format\":\"clamber-plan/1\""), "the plan on standard output");
    // An error message to the closed standard error: still exit code 2.
    let (code, _) = run(&["plan", "fixtures/problems/no-such-problem.ron"]);
    assert_eq!(code, Some(2));
}

/// A reader of standard output that has gone (`clamber plan ... | head -1`) ends the program at its first
/// summary line, as SIGPIPE would; the plan file and the query log are written before it.
#[test]
fn a_closed_standard_output_costs_no_output_file() {
    use std::process::Stdio;
    let d = scratch("closed-stdout");
    let (plan, log) = (d.join("p.json"), d.join("q.jsonl"));
    let args = ["plan", "fixtures/problems/paper-1.ron", "--out", plan.to_str().unwrap(), "--log-queries"];
    let mut child = spawn(&[&args[..], &[log.to_str().unwrap()]].concat(), Stdio::piped(), Stdio::null());
    // Close the reading end of standard output before the program writes to it.
    drop(child.stdout.take());
    let code = child.wait().expect("ends").code();
    assert_eq!(code, Some(141), "ended at its first summary line");
    assert!(std::fs::read_to_string(&plan).unwrap().starts_with("{\"format\":\"clamber-plan/1\""));
    assert_eq!(std::fs::read_to_string(&log).unwrap().lines().count(), 10, "paper-1's ten one-step queries");
    std::fs::remove_dir_all(&d).ok();
}

/// `clamber bench` takes a wall-clock cap per run and the goal-distance weight; bad values are usage errors
/// that name the flag, and the report records the settings its runs had.
#[test]
fn bench_takes_a_run_cap_and_a_goal_distance_weight() {
    let d = scratch("bench-flags");
    let dir = d.to_str().unwrap();
    for (flag, value) in
        [("--time-limit", "0"), ("--time-limit", "nan"), ("--heuristic-weight", "-1"), ("--heuristic-weight", "inf")]
    {
        let (code, _, err) = clamber(&["bench", "--quick", "--out-dir", dir, flag, value]);
        assert_eq!(code, 2, "{flag} {value}: {err}");
        assert!(err.contains(flag), "{flag} {value}: {err}");
    }
    let (code, _, err) = clamber(&[
        "bench",
        "--problems",
        "fixtures/problems/paper-1.ron",
        "--planners",
        "fuzzy:nn,route:nn",
        "--classifiers",
        "nn",
        "--seeds",
        "1",
        "--time-limit",
        "60",
        "--heuristic-weight",
        "1",
        "--out-dir",
        dir,
        "--force",
    ]);
    assert_eq!(code, 0, "{err}");
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("runs.json")).unwrap()).unwrap();
    assert_eq!(report["settings"]["wall_clock_s"], 60.0);
    assert_eq!(report["settings"]["heuristic_weight"], 1.0);
    assert_eq!(report["settings"]["route"]["goal_heuristic_weight"], 1.0);
    let runs = report["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 2);
    assert!(runs.iter().all(|r| r["found"] == true && r["verified"] == true), "{runs:?}");
    std::fs::remove_dir_all(&d).ok();
}
