//! The `clamber` binary's contract: exit codes 0 / 1 / 2 and errors that name what and where.

mod common;

use common::*;

#[test]
fn check_reports_a_feasible_start() {
    let (code, out, _) = clamber(&["check", "fixtures/problems/demo.ron"]);
    assert_eq!(code, 0, "{out}");
    assert!(out.contains("FEASIBLE"));
    assert!(out.contains("reference (clarabel): equilibrium LP feasible"));
    // Every command that reads a problem takes a shipped problem's name too, as `clamber plan` does.
    let (code, by_name, err) = clamber(&["check", "demo", "--json"]);
    let (_, by_file, _) = clamber(&["check", "fixtures/problems/demo.ron", "--json"]);
    assert_eq!((code, by_name.as_str()), (0, by_file.as_str()), "{err}");
    let (code, out, err) = clamber(&["steps", "demo", "--budget", "2000"]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("first graspable after 8 motions"), "{out}");
    let (code, _, err) = clamber(&["check", "paper-9"]);
    assert_eq!(code, 2);
    assert!(err.contains("not a shipped problem"), "{err}");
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
    // No hold within the robot's span bridges the 18 m to the goal: diagnosed, not searched for.
    assert!(stdout.contains("not found: no route: the goal (hold 99, at height 20.00 m)"), "{stdout}");
    let plan: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(plan["status"], "not_found");
    assert_eq!(plan["motions"].as_array().unwrap().len(), 0);
    assert_eq!(plan["no_route"]["goal"], 99);
    assert_eq!(plan["reason"], "search_space");
    std::fs::remove_dir_all(&dir).ok();
}

/// A plan file of a run that found nothing says which budget ran out, so that files of batch runs tell a
/// time limit or a count from a search that emptied; a found plan records none.
#[test]
fn a_plan_file_records_why_nothing_was_found() {
    let dir = scratch("reason");
    let out = dir.join("plan.json");
    let read = || -> serde_json::Value { serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap() };
    let o = out.to_str().unwrap();
    let (code, stdout, stderr) = clamber(&["plan", "fixtures/problems/broken-ladder.ron", "--out", o, "--force"]);
    assert_eq!(code, 1, "{stdout}{stderr}");
    let plan = read();
    assert_eq!((plan["status"].as_str(), plan["reason"].as_str()), (Some("not_found"), Some("search_space")));
    assert!(plan.get("no_route").is_none(), "the ladder's goal passes the reachability diagnosis");
    let (code, stdout, _) = clamber(&["verify", o]);
    assert_eq!(code, 1);
    assert!(
        stdout.contains("there is no plan to verify; the run recorded: the search space was exhausted"),
        "{stdout}"
    );
    let args = ["plan", "fixtures/problems/paper-3.ron", "--max-expansions", "5", "--out", o, "--force"];
    let (code, stdout, stderr) = clamber(&args);
    assert_eq!(code, 1, "{stdout}{stderr}");
    assert_eq!(read()["reason"], "count", "{stdout}");
    let (code, stdout, stderr) = clamber(&["plan", "fixtures/problems/paper-1.ron", "--out", o, "--force"]);
    assert_eq!(code, 0, "{stdout}{stderr}");
    assert!(read().get("reason").is_none());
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

/// `clamber terrain --steps --time-limit` caps the exhaustive search for a seed; wall mode takes no time limit.
#[test]
fn terrain_stops_its_step_count_search_at_the_time_limit() {
    let d = std::env::temp_dir().join(format!("clamber-cli-steps-limit-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    let x = d.join("x.ron");
    let (code, _, err) = clamber(&["terrain", "--wall", "--time-limit", "5", "--out", x.to_str().unwrap()]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("cannot be used with"), "{err}");
    // A step count's search that would take minutes (a recipe of tools/sweep.py) stops at --time-limit, says
    // so, and writes nothing.
    let slow = ["--holds", "21", "--steps", "8", "--width", "0.85", "--height", "0.96", "--min-spacing", "0.16"];
    let args = [&["terrain"], &slow[..], &["--normal-spread", "23", "--seed", "3127", "--time-limit", "0.3"]].concat();
    let t = std::time::Instant::now();
    let (code, out, err) = clamber(&[&args[..], &["--out", x.to_str().unwrap()]].concat());
    assert_eq!(code, 1, "{out}{err}");
    assert!(out.contains("the time limit (0.3 s, --time-limit) ran out while searching"), "{out}");
    assert!(out.contains("seed 3127: no problem written"), "{out}");
    assert!(t.elapsed() < std::time::Duration::from_secs(10), "took {:?}", t.elapsed());
    assert!(!x.exists());
    let (code, _, err) = clamber(&["terrain", "--steps", "4", "--time-limit", "-1", "--out", x.to_str().unwrap()]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--time-limit must be in (0, 10000000] seconds, got -1"), "{err}");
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
