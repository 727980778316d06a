//! Feasibility checks on a loaded problem.

use crate::Statics;
use clamber_model::{ModelError, Problem};

/// Checks what the model layer cannot: that the problem's start configuration, if given, is feasible at
/// the start stance (docs/model.md section 4, full support). The error names `start.config` and the failed test,
/// and says how to let the planner sample a start instead.
pub fn validate_problem(problem: &Problem, context: &str) -> Result<(), ModelError> {
    let Some(q) = &problem.start_config else {
        return Ok(());
    };
    let statics = Statics::new(problem.robot.clone(), problem.terrain.clone());
    let verdict = statics
        .check(q, problem.start_stance)
        .map_err(|e| ModelError::invalid(context, "start.stance", e.to_string()))?;
    verdict.map_err(|f| {
        ModelError::invalid(
            context,
            "start.config",
            format!(
                "not feasible at the start stance: {f} (a configuration made for another robot or wall may not fit \
                 after a change to either; leave `config` out and the planner samples a feasible start)"
            ),
        )
    })
}
