//! The oracle of a plan: the time a planner that knew its plan in advance would still need.

use clamber::model::Problem;
use clamber::search::MspSettings;
use serde::{Deserialize, Serialize};

/// The time a planner that knew its plan in advance would still need, measured by re-running just that
/// plan's work: sampling a witness of each of its transitions (with the planner's path budget, preferring
/// the branches of the previous configuration as the planners do; a check instead where the plan's witness
/// is where its motion starts, `clamber_search::start_witness`) and planning each of its motions, between
/// the plan's own configurations, on a fresh roadmap. A planner's time divided by it says how much of the
/// time went into the search rather than into the plan itself.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Oracle {
    /// Sampling the plan's transitions (s).
    pub sampling_s: f64,
    /// Planning the plan's motions (s).
    pub planning_s: f64,
    /// Transitions sampled.
    pub transitions: u64,
    /// Of them, those that found no witness within the budget (a witness exists: the plan has one).
    pub sampling_failures: u64,
    /// Motions planned.
    pub motions: u64,
    /// Of them, those that found no motion within the budget.
    pub planning_failures: u64,
}

impl Oracle {
    /// The oracle's total time (s).
    pub fn total_s(&self) -> f64 {
        self.sampling_s + self.planning_s
    }
}

/// Measures the [`Oracle`] of the plan `motions` (ending in 4-hold `goal_stance`) for `problem`, with the
/// sampler and PRM budgets of `settings` and a generator seeded by `seed`.
pub fn oracle(
    problem: &Problem,
    motions: &[clamber::search::Motion],
    goal_stance: clamber::model::Stance,
    settings: &MspSettings,
    seed: u64,
) -> Result<Oracle, clamber::statics::StaticsError> {
    use clamber::prm::{Budget, PrmSettings, PrmStatus, StanceSampler, prm};
    use rand::SeedableRng;
    let statics = clamber::statics::Statics::new(problem.robot.clone(), problem.terrain.clone());
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut o = Oracle {
        sampling_s: 0.0,
        planning_s: 0.0,
        transitions: 0,
        sampling_failures: 0,
        motions: 0,
        planning_failures: 0,
    };
    // Each motion ends on a witness of the transition between its stance and the next one's.
    let stances: Vec<_> = motions.iter().map(|m| m.stance).chain(std::iter::once(goal_stance)).collect();
    let mut previous = problem.start_config;
    for (w, m) in stances.windows(2).zip(motions) {
        let (four, three) = if w[0].num_holds() == 4 { (w[0], w[1]) } else { (w[1], w[0]) };
        let Some(free) = three.free_limb() else { continue };
        let t0 = std::time::Instant::now();
        // A witness where its motion starts is found by a check, as the planner finds it.
        let t = clamber::search::TransitionKey { stance: four, free_limb: free };
        let mut counts = clamber::statics::FailureCounts::default();
        let at_start = m.waypoints.first().and_then(|q| {
            clamber::search::start_witness::witness_at_start(&statics, t, q, m.stance.limbs(), &mut counts)
        });
        if at_start.is_some() && at_start.as_ref() == m.waypoints.last() {
            o.sampling_s += t0.elapsed().as_secs_f64();
            o.transitions += 1;
            previous = m.waypoints.last().copied();
            continue;
        }
        let sampler = StanceSampler::transition(&statics, four, free)?;
        let mut sampler = match previous {
            Some(q) => sampler.prefer_branches_of(&q),
            None => sampler,
        };
        let found = sampler.sample(&mut rng, &Budget::count(settings.path_budget)).config().is_some();
        o.sampling_s += t0.elapsed().as_secs_f64();
        o.transitions += 1;
        o.sampling_failures += u64::from(!found);
        previous = m.waypoints.last().copied();
    }
    let prm_settings = PrmSettings {
        budget: Budget::count(settings.prm_milestones),
        samples_per_milestone: settings.prm_samples_per_milestone,
        ..PrmSettings::default()
    };
    for m in motions {
        let (Some(a), Some(b)) = (m.waypoints.first(), m.waypoints.last()) else { continue };
        let t0 = std::time::Instant::now();
        let found = match prm::plan(&statics, m.stance, a, b, &prm_settings, &mut rng, None) {
            Ok(r) => r.status == PrmStatus::Found,
            Err(_) => false,
        };
        o.planning_s += t0.elapsed().as_secs_f64();
        o.motions += 1;
        o.planning_failures += u64::from(!found);
    }
    Ok(o)
}
