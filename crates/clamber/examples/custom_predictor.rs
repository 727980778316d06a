//! Plug a predictor of your own into Fuzzy-MSP: here a hand-written rule of thumb instead of a trained
//! network. Run from anywhere: `cargo run --release -p clamber --example custom_predictor`.
//!
//! The rule: a transition is likelier feasible the closer its new hold is to the three it keeps, relative to
//! the robot's reach. Fuzzy-MSP never trusts a predictor blindly, so even a crude one gives valid plans; a
//! better one gives them faster.

use clamber::learn::Transition;
use clamber::search::{MspSettings, PlanStatus, Planner, Posterior, TransitionPredictor, plan};

struct ReachRule {
    /// How far, at most, a hand can be from the other hands' holds (m).
    reach: f64,
}

impl TransitionPredictor for ReachRule {
    fn name(&self) -> &str {
        "reach-rule"
    }
    fn probability(&self, t: &Transition) -> f64 {
        let new = t.holds[t.free_limb];
        let far = (0..4)
            .filter(|&i| i != t.free_limb)
            .map(|i| (t.holds[i][0] - new[0]).hypot(t.holds[i][1] - new[1]))
            .fold(0.0, f64::max);
        // A logistic step around 80% of the reach.
        1.0 / (1.0 + ((far - 0.8 * self.reach) / (0.05 * self.reach)).exp())
    }
    // Rough guesses; measure them on labels (`clamber eval`) for a real predictor.
    fn eps_plus(&self) -> f64 {
        0.8
    }
    fn eps_minus(&self) -> f64 {
        0.7
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");
    let problem = clamber::load_problem(format!("{root}/fixtures/problems/demo.ron"))?;
    let r = problem.robot.chassis_radius();
    let rule = ReachRule { reach: 2.0 * r + 2.0 * problem.robot.max_reach() };
    let planner = Planner::Fuzzy(&rule, Posterior::Binary);
    let result = plan(&problem, planner, &MspSettings::default(), 1)?;
    assert_eq!(result.status, PlanStatus::Found);
    // Check the plan independently, as `clamber verify` would.
    let info = clamber::search::PlannerInfo::new(&planner, 1, &MspSettings::default());
    let file = clamber::search::PlanFile::new(problem.spec(), info, &result);
    let report = clamber::verify::verify(&file, clamber::statics::EquilibriumSolver::Fast)?;
    println!(
        "{} with `{}`: {} motions, {} waypoints verified; {} transitions classified, {} sampled",
        planner.name(),
        rule.name(),
        report.motions,
        report.waypoints,
        result.stats.transitions_classified,
        result.stats.transitions_sampled
    );
    Ok(())
}
