//! Sparse walls without a route (issue 28): the default planner climbs a wall whose holds are few, says
//! "no route" for a wall with a band wider than the robot's span, and keeps its best partial climb, which
//! `clamber verify` accepts as a valid prefix and `clamber render` draws.

mod common;
use common::clamber;

fn json(text: &str) -> serde_json::Value {
    serde_json::from_str(text).unwrap_or_else(|e| panic!("{e}: {text}"))
}

/// A route-free wall of 15 holds per m^2 whose start holds have no neighbour within one limb's reach: before
/// the route graph had stance steps, Route-MSP gave up on it after 2.6 s ("the node cap ran out").
#[test]
fn a_sparse_wall_without_a_route_is_climbed_and_verifies() {
    let dir = common::scratch("sparse");
    let (wall, plan) = (dir.join("wall.json"), dir.join("plan.json"));
    let args = ["terrain", "--wall", "--density", "15", "--height", "3", "--min-spacing", "0.12", "--seed", "3"];
    let (code, _, err) = clamber(&[&args[..], &["--out", wall.to_str().unwrap()]].concat());
    assert_eq!(code, 0, "{err}");
    let (code, out, err) = clamber(&["plan", wall.to_str().unwrap(), "--json", "--out", plan.to_str().unwrap()]);
    assert_eq!(code, 0, "{out}{err}");
    let run = json(out.lines().last().unwrap());
    assert_eq!(run["status"], "found", "{run}");
    assert!(run["partial"].is_null() && run["no_route"].is_null(), "{run}");
    let (code, out, err) = clamber(&["verify", plan.to_str().unwrap()]);
    assert_eq!(code, 0, "{out}{err}");
    assert!(out.contains(": valid ("), "{out}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_band_wider_than_the_span_is_no_route_and_is_drawn() {
    let dir = common::scratch("gap");
    let plan = dir.join("plan.json");
    let (code, out, err) =
        clamber(&["plan", "fixtures/problems/gap-6m.ron", "--json", "--out", plan.to_str().unwrap()]);
    assert_eq!(code, 1, "{out}{err}");
    let run = json(out.lines().last().unwrap());
    assert_eq!(run["status"], "not_found");
    let reason = run["reason"].as_str().unwrap();
    assert!(reason.starts_with("no route: "), "{reason}");
    assert!(reason.contains("the next hold above is at 3.51 m (a gap from 1.99 m)"), "{reason}");
    assert_eq!(run["stats"]["expansions"], 0, "diagnosed before any search");
    let no_route = &run["no_route"];
    assert!((no_route["span"].as_f64().unwrap() - 1.1).abs() < 1e-9, "{no_route}");
    assert!(no_route["height"].as_f64().unwrap() < 2.0, "{no_route}");
    // The plan file keeps the diagnosis; verify has no plan to check; render draws the gap and the reached part.
    let file = json(&std::fs::read_to_string(&plan).unwrap());
    assert_eq!(file["no_route"], *no_route);
    let (code, out, _) = clamber(&["verify", plan.to_str().unwrap(), "--json"]);
    assert_eq!(code, 1);
    assert_eq!(json(&out)["rule"], "no_plan");
    let (svg, html) = (dir.join("gap.svg"), dir.join("gap.html"));
    let (code, _, err) =
        clamber(&["render", plan.to_str().unwrap(), "--out", svg.to_str().unwrap(), "--html", html.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let svg = std::fs::read_to_string(svg).unwrap();
    assert!(svg.contains("no route: no hold above 1.99 m can be grasped (the next is at 3.51 m)"), "the gap's label");
    assert!(svg.matches("stroke=\"#2ca02c\"").count() >= 70, "the 71 reached holds ringed");
    let html = std::fs::read_to_string(html).unwrap();
    assert!(html.contains("\"no_route\":{\"reached\":["), "the player's data carry the diagnosis");
    std::fs::remove_dir_all(&dir).ok();
}

/// A wall of 7 holds per m^2 the planner does not climb within its expansion budget: the run ends with the
/// budget (not "no route": the wall has one at the model's resolution) and keeps its best partial climb.
#[test]
fn a_run_that_fails_keeps_its_best_partial_climb_and_verify_accepts_it() {
    let dir = common::scratch("partial");
    let (wall, plan) = (dir.join("wall.json"), dir.join("plan.json"));
    let args = ["terrain", "--wall", "--density", "7", "--height", "3", "--min-spacing", "0.12", "--seed", "5"];
    let (code, _, err) = clamber(&[&args[..], &["--out", wall.to_str().unwrap()]].concat());
    assert_eq!(code, 0, "{err}");
    let (code, out, err) = clamber(&[
        "plan",
        wall.to_str().unwrap(),
        "--max-expansions",
        "50000",
        "--json",
        "--out",
        plan.to_str().unwrap(),
    ]);
    assert_eq!(code, 1, "{out}{err}");
    let run = json(out.lines().last().unwrap());
    assert_eq!(run["status"], "not_found");
    assert!(run["no_route"].is_null(), "{run}");
    assert!(!run["reason"].as_str().unwrap().starts_with("no route"), "{run}");
    let partial = &run["partial"];
    assert!(partial["motions"].as_u64().unwrap() >= 2, "{partial}");
    let file = json(&std::fs::read_to_string(&plan).unwrap());
    assert_eq!(file["status"], "not_found");
    assert_eq!(file["motions"].as_array().unwrap().len(), 0, "docs/formats.md: no motions unless found");
    assert_eq!(file["partial"]["height"], partial["height_m"]);
    let (code, out, err) = clamber(&["verify", plan.to_str().unwrap(), "--json"]);
    assert_eq!(code, 0, "{out}{err}");
    let report = json(&out);
    assert_eq!(report["valid"], true);
    assert_eq!(report["partial"], true);
    assert_eq!(report["motions"], partial["motions"]);
    // A partial climb that is tampered with is caught: its last motion moved off its junction.
    let mut bad = file.clone();
    let last = bad["partial"]["motions"].as_array_mut().unwrap().last_mut().unwrap();
    let end = last["waypoints"].as_array_mut().unwrap().last_mut().unwrap();
    end[0] = serde_json::json!(end[0].as_f64().unwrap() + 0.3);
    let tampered = dir.join("tampered.json");
    std::fs::write(&tampered, bad.to_string()).unwrap();
    let (code, out, _) = clamber(&["verify", tampered.to_str().unwrap(), "--json"]);
    assert_eq!(code, 1, "{out}");
    assert_eq!(json(&out)["valid"], false);
    let svg = dir.join("partial.svg");
    let (code, _, err) = clamber(&["render", plan.to_str().unwrap(), "--out", svg.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert!(std::fs::read_to_string(svg).unwrap().contains("partial climb of"), "the caption says so");
    std::fs::remove_dir_all(&dir).ok();
}
