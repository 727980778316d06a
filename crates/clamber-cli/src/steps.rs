//! `clamber steps`: a problem's step count, by exhaustive search over stances.

use crate::CliError;
use clamber::model::Problem;
use clamber::search::generate::min_steps_until;
use std::path::PathBuf;
use std::process::ExitCode;

/// Arguments of `clamber steps`.
#[derive(clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct StepsArgs {
    /// Problem file (.ron or .json; a plan file stands for the problem it records), or the name of a shipped
    /// problem.
    problem: PathBuf,
    /// Sampler budget per transition.
    #[arg(long, default_value_t = 50_000)]
    budget: u64,
    /// Deepest search (motions).
    #[arg(long, default_value_t = 40)]
    max_steps: u32,
    /// Seed.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Wall-clock cap in seconds; the answer is then a lower bound at most.
    #[arg(long)]
    time_limit: Option<f64>,
}

/// Runs `clamber steps`.
pub fn steps(a: StepsArgs) -> Result<ExitCode, CliError> {
    if !(1..=1_000_000_000).contains(&a.budget) {
        return Err(CliError::Usage(format!("--budget must be in 1..=1000000000 samples, got {}", a.budget)));
    }
    if !(1..=1000).contains(&a.max_steps) {
        return Err(CliError::Usage(format!("--max-steps must be in 1..=1000, got {}", a.max_steps)));
    }
    let limit = crate::time_limit(a.time_limit)?;
    let problem: Problem = clamber::open_problem(&a.problem)?;
    let deadline = limit.map(|d| std::time::Instant::now() + d);
    let stop = deadline.map_or_else(clamber::prm::Termination::never, clamber::prm::Termination::at);
    let start = clamber::search::generate::start_feasible(&problem, a.budget, a.seed, &stop);
    if start.is_none() {
        crate::say!(
            "{}: the time limit ran out while sampling the start stance {}: unknown",
            problem.name,
            problem.start_stance
        );
        return Ok(ExitCode::from(1));
    }
    if start == Some(false) {
        crate::say!(
            "{}: no feasible configuration of the start stance {} was found in {} samples (--budget), so no \
             motion can start from it: unknown (give the problem a feasible start config, or check the stance \
             with `clamber check`)",
            problem.name,
            problem.start_stance,
            a.budget
        );
        return Ok(ExitCode::from(1));
    }
    if problem.start_stance.uses(problem.goal_hold) {
        crate::say!(
            "{}: goal hold {} is held at the start: 0 motions (0-step problem)",
            problem.name,
            problem.goal_hold
        );
        return Ok(ExitCode::SUCCESS);
    }
    let spin = crate::progress::spinner(&format!("exhaustive search over stances, up to {} motions", a.max_steps));
    let (depths, finished) = min_steps_until(&problem, a.budget, a.max_steps, 2_000_000, a.seed, deadline);
    spin.finish_and_clear();
    if !finished && !depths.contains_key(&problem.goal_hold) {
        crate::say!(
            "{}: goal hold {} not reached before the search stopped (time limit or transition cap): unknown",
            problem.name,
            problem.goal_hold
        );
        return Ok(ExitCode::from(1));
    }
    match depths.get(&problem.goal_hold) {
        Some(m) => {
            crate::say!(
                "{}: goal hold {} first graspable after {m} motions ({}-step problem; budget {} per transition)",
                problem.name,
                problem.goal_hold,
                m,
                a.budget
            );
            Ok(ExitCode::SUCCESS)
        }
        None => {
            crate::say!(
                "{}: goal hold {} not reached within {} motions (budget {})",
                problem.name,
                problem.goal_hold,
                a.max_steps,
                a.budget
            );
            Ok(ExitCode::from(1))
        }
    }
}
