//! `clamber replan`: a new plan from a motion of a plan file on a changed wall, which `clamber verify`
//! accepts; bad requests exit 2 naming what is wrong. (On a wall of few holds, such as the demo's, a hold
//! taken away can leave no plan: that ends "not found", exit 1.)

mod common;
use common::clamber;

#[test]
fn replan_after_a_hold_is_gone_verifies() {
    let dir = common::scratch("replan");
    let plan = dir.join("wall-3m.json");
    let new = dir.join("new.json");
    let (code, _, err) = clamber(&["plan", "wall-3m", "--out", plan.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let file: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&plan).unwrap()).unwrap();
    let motions = file["motions"].as_array().unwrap();
    let at = 10;
    let held: Vec<u64> = [at - 1, at]
        .iter()
        .flat_map(|&k| motions[k]["stance"].as_array().unwrap().iter().filter_map(|h| h.as_u64()))
        .collect();
    let goal = file["problem"]["goal_hold"].as_u64().unwrap();
    let hold = motions[at..]
        .iter()
        .flat_map(|m| m["stance"].as_array().unwrap().iter().filter_map(|h| h.as_u64()))
        .find(|h| !held.contains(h) && *h != goal)
        .expect("a hold ahead");
    let (at_s, hold_s) = (at.to_string(), hold.to_string());
    let replan = |extra: &[&str], out: &std::path::Path| {
        let mut args = vec!["replan", plan.to_str().unwrap(), "--at", &at_s, "--without", &hold_s];
        args.extend_from_slice(extra);
        args.extend(["--out", out.to_str().unwrap()]);
        clamber(&args)
    };
    let (code, out, err) = replan(&[], &new);
    assert_eq!(code, 0, "{out}{err}");
    assert!(out.contains("replanned from motion 10"), "{out}");
    // A microsecond of effort for the detour: the rest is planned again, and the new plan verifies too.
    let capped = dir.join("capped.json");
    let (code, out, err) = replan(&["--repair-max-effort-s", "1e-6"], &capped);
    assert_eq!(code, 0, "{out}{err}");
    assert!(!out.contains("a detour rejoining"), "{out}");
    let (code, out, err) = clamber(&["verify", capped.to_str().unwrap()]);
    assert_eq!(code, 0, "{out}{err}");
    let (code, out, err) = clamber(&["verify", new.to_str().unwrap()]);
    assert_eq!(code, 0, "{out}{err}");
    // The new plan file stands for the changed wall from where the robot stood: `clamber check` reads it.
    let (code, out, err) = clamber(&["check", new.to_str().unwrap(), "--json"]);
    assert_eq!(code, 0, "{out}{err}");
    let v: serde_json::Value = serde_json::from_str(out.lines().last().unwrap()).unwrap();
    let changed: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&new).unwrap()).unwrap();
    let start: Vec<u64> =
        changed["problem"]["start"]["stance"].as_array().unwrap().iter().map(|h| h.as_u64().unwrap()).collect();
    assert_eq!((v["stance"].as_str(), v["feasible"].as_bool()), (Some(format!("{start:?}").as_str()), Some(true)));
    assert_eq!(
        start,
        motions[at]["stance"].as_array().unwrap().iter().map(|h| h.as_u64().unwrap()).collect::<Vec<_>>()
    );
    let (code, out, _) = clamber(&["replan", plan.to_str().unwrap(), "--at", "0", "--json"]);
    assert_eq!(code, 0);
    let v: serde_json::Value = serde_json::from_str(out.lines().last().unwrap()).unwrap();
    assert_eq!(v["status"], "found");
    // How it was made: at motion 0 nothing ahead is changed, and the whole plan is reused.
    assert_eq!(v["replan"]["from_motion"], 0);
    assert_eq!(v["replan"]["how"], "unchanged");
    assert_eq!(v["replan"]["rejoined_at"], serde_json::Value::Null);
    assert_eq!(v["replan"]["reused"], v["path_length"]);
    let (code, out, err) = replan(&["--json"], &dir.join("new2.json"));
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(out.lines().last().unwrap()).unwrap();
    let how = v["replan"]["how"].as_str().unwrap();
    assert!(["substituted", "rejoined", "bridged", "replanned"].contains(&how), "{v}");
    assert_eq!(v["replan"]["rejoined_at"].is_null(), how == "replanned", "{v}");
    let (code, out, err) =
        clamber(&["replan", plan.to_str().unwrap(), "--at", "0", "--classifier", "nn-large", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(out.lines().last().unwrap()).unwrap();
    assert_eq!(v["classifier"], "nn-large");
    for (args, want) in [
        (vec!["--at", "1", "--classifier", "nn-huge"], "nn-huge"),
        (vec!["--at", "999"], "past the plan's end"),
        (vec!["--at", "1", "--without", "99999"], "hold 99999 is not on the wall"),
        (vec!["--at", "1", "--moved", "5=0.1"], "is not HOLD=X,Y"),
        (vec!["--at", "1", "--moved", "5=nan,1"], "is not HOLD=X,Y"),
        (vec!["--at", "1", "--without", &goal.to_string()], "removes the goal hold"),
        (vec!["--at", "-1"], "--at"),
        (vec!["--at", "1", "--time-limit", "-3"], "--time-limit"),
        (vec!["--at", "1", "--repair-max-effort-s", "0"], "--repair-max-effort-s"),
        (vec!["--at", "1", "--repair-max-effort-s", "nan"], "--repair-max-effort-s"),
    ] {
        let mut all = vec!["replan", plan.to_str().unwrap()];
        all.extend(args.iter().copied());
        let (code, _, err) = clamber(&all);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains(want), "{args:?}: {err}");
    }
    let (code, _, err) = clamber(&["replan", "Cargo.toml", "--at", "1"]);
    assert_eq!(code, 2);
    assert!(err.contains("not a plan file"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}
