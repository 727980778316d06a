//! Anytime planning: the first plan as soon as a planner finds one, then shorter ones while time is left.
//!
//! [`plan_anytime`] wraps any [`MultiStepPlanner`]: it runs the planner once; if it finds a plan, it keeps
//! planning the same problem with other seeds (and the planner's [`round_settings`](MultiStepPlanner::round_settings):
//! for Route-MSP, other segment lengths) until the [`Termination`] fires or `rounds` more runs are
//! done, and reports every plan shorter than the best so far. The result is the shortest plan found, with the
//! counters of every run summed and the wall-clock time of the whole.

use crate::error::PlanError;
use crate::msp::MultiStepPlanner;
use crate::result::{PlanResult, PlanStatus};
use crate::settings::MspSettings;
use clamber_model::Problem;
use clamber_prm::Termination;
use std::time::Instant;

/// Plans `problem` with `planner`, then looks for shorter plans for up to `rounds` more runs or until `stop`
/// fires, calling `on_plan` with every improvement (the first plan included). A run cut short by `stop` only
/// ends the search; the best plan found so far is the result, `Found`. Without any plan, the first run's
/// result is returned as it is.
pub fn plan_anytime(
    problem: &Problem,
    planner: &dyn MultiStepPlanner,
    settings: &MspSettings,
    seed: u64,
    stop: &Termination,
    rounds: usize,
    on_plan: &mut dyn FnMut(&PlanResult),
) -> Result<PlanResult, PlanError> {
    let t0 = Instant::now();
    settings.validate()?;
    let stop = settings.termination(stop, t0);
    let once = settings.untimed();
    let mut best = planner.plan(problem, &once, seed, &stop)?;
    if best.status != PlanStatus::Found {
        return Ok(best);
    }
    on_plan(&best);
    let mut total = best.stats;
    for round in 1..=rounds {
        if stop.reason().is_some() {
            break;
        }
        let s = planner.round_settings(&once, round);
        let r = planner.plan(problem, &s, seed.wrapping_add(round as u64), &stop)?;
        total.accumulate(&r.stats);
        if r.status == PlanStatus::Found && r.motions.len() < best.motions.len() {
            best = r;
            on_plan(&best);
        }
    }
    total.path_length = best.motions.len() as u64;
    total.time_s.close(t0);
    best.stats = total;
    Ok(best)
}
