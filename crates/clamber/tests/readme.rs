//! The README's library example, run as written, from the repository's root: the test reads the example
//! out of README.md and fails if it no longer matches the code below, so the two cannot drift apart.

use clamber::prelude::*;
use clamber::search::{MspSettings, PlanStatus, Planner, Posterior, TransitionClassifier, plan};

/// The example's body, as in README.md (between its `use` lines and the closing fence).
const BODY: &str = r#"let problem = clamber::load_problem("fixtures/problems/demo.ron")?;
let statics = Statics::new(problem.robot.clone(), problem.terrain.clone());
let checker = statics.checker(problem.start_stance, problem.start_stance.limbs())?;
assert_eq!(checker.check(&problem.start_config.unwrap()), Ok(()));

let model = clamber::learn::ModelFile::load("fixtures/models/nn.json".as_ref())?;
let classifier = TransitionClassifier::from_file(&model, &problem.robot, &problem.terrain)?;
let planner = Planner::Fuzzy(&classifier, Posterior::Binary);
let result = plan(&problem, planner, &MspSettings::default(), 1)?;
assert_eq!(result.status, PlanStatus::Found);
println!("{} motions", result.motions.len());"#;

fn example() -> Result<usize, Box<dyn std::error::Error>> {
    let problem = clamber::load_problem("fixtures/problems/demo.ron")?;
    let statics = Statics::new(problem.robot.clone(), problem.terrain.clone());
    let checker = statics.checker(problem.start_stance, problem.start_stance.limbs())?;
    assert_eq!(checker.check(&problem.start_config.unwrap()), Ok(()));

    let model = clamber::learn::ModelFile::load("fixtures/models/nn.json".as_ref())?;
    let classifier = TransitionClassifier::from_file(&model, &problem.robot, &problem.terrain)?;
    let planner = Planner::Fuzzy(&classifier, Posterior::Binary);
    let result = plan(&problem, planner, &MspSettings::default(), 1)?;
    assert_eq!(result.status, PlanStatus::Found);
    println!("{} motions", result.motions.len());
    Ok(result.motions.len())
}

#[test]
fn the_readme_example_runs_on_the_demo_problem() {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");
    let readme = std::fs::read_to_string(format!("{root}/README.md")).unwrap();
    assert!(readme.contains(BODY), "README.md's library example differs from crates/clamber/tests/readme.rs");
    std::env::set_current_dir(root).unwrap();
    let t0 = std::time::Instant::now();
    let motions = example().unwrap();
    assert!(motions >= 8, "the demo is an 8-step problem, got {motions} motions");
    // "Well under a second" in an optimised test build (timing is reported, not asserted).
    eprintln!("README example: {motions} motions in {:.3} s", t0.elapsed().as_secs_f64());
}
