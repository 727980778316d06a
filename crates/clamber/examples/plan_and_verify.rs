//! Plan a problem with Fuzzy-MSP and the shipped classifier, verify the plan, and save it.
//!
//! Run: `cargo run --release -p clamber --example plan_and_verify -- fixtures/problems/paper-4.ron plan.json`

use clamber::learn::ModelFile;
use clamber::search::{MspSettings, PlanFile, PlanStatus, Planner, PlannerInfo, Posterior, TransitionClassifier, plan};
use clamber::statics::EquilibriumSolver;
use std::path::Path;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let problem_path = args.get(1).map(String::as_str).unwrap_or("fixtures/problems/paper-4.ron");
    let problem = clamber::load_problem(problem_path)?;
    let model = ModelFile::load(Path::new("fixtures/models/nn.json"))?;
    let classifier = TransitionClassifier::from_file(&model, &problem.robot)?;
    let planner = Planner::Fuzzy(&classifier, Posterior::Binary);
    let settings = MspSettings::default();
    let result = plan(&problem, planner, &settings, 1)?;
    println!("{:?} after {:.3} s: {} motions", result.status, result.stats.time_s.total, result.stats.path_length);
    if result.status != PlanStatus::Found {
        return Ok(());
    }
    let info = PlannerInfo::new(&planner, 1, &settings);
    let file = PlanFile::new(problem.spec(), info, &result);
    let report = clamber::verify::verify(&file, EquilibriumSolver::Fast)?;
    println!("verified: {} waypoints", report.waypoints);
    if let Some(out) = args.get(2) {
        std::fs::write(out, serde_json::to_string(&file)?)?;
    }
    Ok(())
}
