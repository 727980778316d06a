//! One planner on one problem, as every suite runs it: the plan, the plan file's independent verification
//! ([`clamber::verify`]), and, when asked, the plan's [`Oracle`](crate::Oracle).

use crate::oracle::oracle;
use clamber::model::Problem;
use clamber::search::{MspSettings, MspStats, PlanFile, PlanStatus, Planner, PlannerInfo, plan};
use clamber::statics::EquilibriumSolver;

/// What one run measured.
#[derive(Debug, Clone, PartialEq)]
pub struct Measured {
    /// Whether a plan was found.
    pub found: bool,
    /// Whether the plan passed the independent verifier.
    pub verified: bool,
    /// The run's counters and times.
    pub stats: MspStats,
    /// The plan's oracle (its total is [`Oracle::total_s`](crate::Oracle::total_s)), when asked for and a plan
    /// was found.
    pub oracle: Option<crate::Oracle>,
    /// Why no plan, when none ([`PlanResult::reason`](clamber::search::PlanResult::reason): a budget, or the
    /// no-route diagnosis).
    pub reason: Option<String>,
    /// Whether the run diagnosed the wall as having no route.
    pub no_route: bool,
    /// The height (m) of the run's best partial climb, when it found no plan.
    pub partial_height: Option<f64>,
}

/// Plans `problem` with `planner`, verifies the plan file, and with `with_oracle` measures the plan's oracle
/// (seeded by `seed` too). A problem the planner cannot start on (a start stance of three holds, say) is a
/// failed run.
pub fn measure(
    problem: &Problem,
    planner: Planner<'_>,
    settings: &MspSettings,
    seed: u64,
    with_oracle: bool,
) -> Measured {
    measure_then(problem, planner, settings, seed, with_oracle, &mut || ())
}

/// [`measure`], calling `after_plan` as soon as the planner returns, before the verification and the oracle
/// run (the scaling suite reads the run's peak memory there, so that theirs does not count).
pub fn measure_then(
    problem: &Problem,
    planner: Planner<'_>,
    settings: &MspSettings,
    seed: u64,
    with_oracle: bool,
    after_plan: &mut dyn FnMut(),
) -> Measured {
    let planned = plan(problem, planner, settings, seed);
    after_plan();
    match planned {
        Ok(r) => {
            let found = r.status == PlanStatus::Found;
            let verified = found && {
                let info = PlannerInfo::new(&planner, seed, settings);
                clamber::verify::verify(&PlanFile::new(problem.spec(), info, &r), EquilibriumSolver::Fast).is_ok()
            };
            let oracle = r
                .goal_stance
                .filter(|_| found && with_oracle)
                .and_then(|g| oracle(problem, &r.motions, g, settings, seed).ok());
            let (reason, no_route, partial_height) =
                (r.reason(), r.no_route.is_some(), r.partial.as_ref().map(|p| p.height));
            Measured { found, verified, stats: r.stats, oracle, reason, no_route, partial_height }
        }
        Err(e) => Measured {
            found: false,
            verified: false,
            stats: MspStats::default(),
            oracle: None,
            reason: Some(e.to_string()),
            no_route: false,
            partial_height: None,
        },
    }
}

/// The median of `time / oracle` over runs of `(time, oracle)` with an oracle, as a table shows it (two
/// decimals; `-` when no run has one).
pub(crate) fn median_ratio(runs: impl Iterator<Item = (f64, Option<f64>)>) -> String {
    let mut ratio: Vec<f64> = runs.filter_map(|(t, o)| o.filter(|&o| o > 0.0).map(|o| t / o)).collect();
    if ratio.is_empty() { "-".to_string() } else { format!("{:.2}", clamber::render::chart::median(&mut ratio)) }
}
