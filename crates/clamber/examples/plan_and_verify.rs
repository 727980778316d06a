//! Plan a problem with Fuzzy-MSP and the shipped classifier, verify the plan, and save it.
//!
//! Run from any directory: `cargo run --release -p clamber --example plan_and_verify -- [PROBLEM] [PLAN.json]`
//! (default problem: the repository's `fixtures/problems/paper-4.ron`).

use clamber::search::{MspSettings, PlanFile, PlanStatus, Planner, PlannerInfo, Posterior, TransitionClassifier, plan};
use clamber::statics::EquilibriumSolver;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let default = concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures/problems/paper-4.ron");
    let problem = clamber::load_problem(args.get(1).map(String::as_str).unwrap_or(default))?;
    // The shipped classifier is embedded in the library: no path to get wrong.
    let model = clamber::shipped::load("nn")?;
    let classifier = TransitionClassifier::from_file(&model, &problem.robot, &problem.terrain)?;
    let planner = Planner::Fuzzy(&classifier, Posterior::Binary);
    let settings = MspSettings::default();
    let result = plan(&problem, planner, &settings, 1)?;
    let status = match result.status {
        PlanStatus::Found => "found".to_string(),
        PlanStatus::NotFound(why) => format!("not found within budget: {why}"),
    };
    println!(
        "{planner} on {}: {status} in {:.3} s, {} motions",
        problem.name, result.stats.time_s.total, result.stats.path_length
    );
    if result.status != PlanStatus::Found {
        return Ok(());
    }
    let info = PlannerInfo::new(&planner, 1, &settings);
    let file = PlanFile::new(problem.spec(), info, &result);
    let report = clamber::verify::verify(&file, EquilibriumSolver::Fast)?;
    println!("verified: {} waypoints", report.waypoints);
    if let Some(out) = args.get(2) {
        // Atomically, without the machine-dependent times.
        file.save(std::path::Path::new(out), false)?;
        println!("written to {out}");
    }
    Ok(())
}
