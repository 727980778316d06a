//! The `clamber` binary's contract: exit codes 0 / 1 / 2 and errors that name what and where.

use std::process::Command;

fn clamber(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_clamber"))
        .args(args)
        .current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
        .output()
        .expect("runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into(),
        String::from_utf8_lossy(&out.stderr).into(),
    )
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
    assert!(out.contains("fuzzy-msp on paper-4: found"), "{out}");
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
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");
    let text = std::fs::read_to_string(format!("{root}/fixtures/problems/demo.ron")).unwrap();
    let robot = std::path::Path::new(root).join("fixtures/robots/lemur2b.ron").canonicalize().unwrap();
    let text = text
        .replace("\"../robots/lemur2b.ron\"", &format!("{:?}", robot.display().to_string()))
        .replace("goal_hold: 7,", "goal_hold: 99,")
        .replace("        (id: 7,", "        (id: 99, x: 0.0, y: 20.0, normal_deg: 90.0),\n        (id: 7,");
    let dir = std::env::temp_dir().join(format!("clamber-unreachable-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("far.ron");
    std::fs::write(&p, text).unwrap();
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
    for name in ["nn", "nn-large"] {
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
