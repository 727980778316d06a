//! Every planner's settings in one record, as plan files store them ([`MspSettings`], with Route-MSP's own in
//! [`RouteSettings`]), their checks, and [`SettingsError`], which names the field, the rule and the value.
//!
//! A run's time limit and cancellation are not settings of the search: they travel in a
//! [`Termination`](clamber_prm::Termination) ([`MspSettings::wall_clock_s`] is only turned into one, once, where a
//! run starts). Which planner reads which field is [`PlannerKind::reads`](crate::PlannerKind::reads).

use clamber_model::error::show;
use clamber_prm::PrmSettings;
use serde::{Deserialize, Serialize};
use std::time::{Duration, Instant};

/// Why settings were refused: the field (`route.` before Route-MSP's own), the rule it breaks, and the value
/// given. Front ends name the field in their own words (the CLI: by its flag).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{field} must be {rule}, got {value}")]
pub struct SettingsError {
    /// The field's path in [`MspSettings`]: `max_graph`, `route.segment_length`.
    pub field: &'static str,
    /// The rule: `positive`, `in (0, 1)`.
    pub rule: String,
    /// The value given, as text.
    pub value: String,
}

impl SettingsError {
    fn new(field: &'static str, rule: impl Into<String>, value: impl std::fmt::Display) -> SettingsError {
        SettingsError { field, rule: rule.into(), value: value.to_string() }
    }

    /// The field's name without its section (`segment_length` for `route.segment_length`).
    pub fn name(&self) -> &'static str {
        self.field.rsplit('.').next().unwrap_or(self.field)
    }
}

/// The first of `fields` whose value is 0 (budgets and caps that must be positive), as an error.
fn positive(fields: &[(&'static str, u64)]) -> Result<(), SettingsError> {
    match fields.iter().find(|(_, v)| *v == 0) {
        Some(&(field, _)) => Err(SettingsError::new(field, "positive", 0)),
        None => Ok(()),
    }
}

/// `value` in `[0, max]` (NaN refused).
fn within(field: &'static str, value: f64, max: f64) -> Result<(), SettingsError> {
    if value >= 0.0 && value <= max {
        Ok(())
    } else {
        Err(SettingsError::new(field, format!("in [0, {max}]"), show(value)))
    }
}

/// Budgets and parameters of the multi-step planners.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MspSettings {
    /// Basic-MSP: sampler budget per transition met (the paper's low "time limit"). Also the budget of the
    /// further witnesses (components) Fuzzy-MSP looks for before planning a motion predicted hard, and of every
    /// further witness Route-MSP's searches look for, the one after a failed one-step query included.
    pub explore_budget: u64,
    /// Pruned- and Fuzzy-MSP: sampler budget per transition on a candidate path (high).
    pub path_budget: u64,
    /// Budget for sampling a start configuration when the problem gives none.
    pub start_budget: u64,
    /// Milestone attempts per one-step PRM query.
    pub prm_milestones: u64,
    /// Milestone attempts of a one-step query through a stance whose roadmap (kept from earlier queries) already
    /// has `prm_milestones` milestones, or (with [`predict_connectability`](Self::predict_connectability)) that
    /// is predicted hard. In Route-MSP's searches, such a query through a stance where all of the run's
    /// `f >= 2` queries failed has this budget divided by `f`, at least 5 attempts.
    #[serde(default = "default_prm_requery_milestones")]
    pub prm_requery_milestones: u64,
    /// Sampler budget per PRM milestone.
    pub prm_samples_per_milestone: u64,
    /// Node expansions before giving up.
    pub max_expansions: u64,
    /// Cap on the search graph's size, in nodes plus edges; the search ends "not found within budget"
    /// ([`Exhausted::Memory`](clamber_prm::Exhausted::Memory)) when it is reached. Bounds the memory of a
    /// run: the default of 10,000,000 measured 0.48 GB peak on the tall walls of `fixtures/problems/` and 1.24 GB on
    /// a wall of 10,000 dense holds (`docs/reliability.md`).
    #[serde(default = "default_max_graph")]
    pub max_graph: u64,
    /// Optional wall-clock cap (s); without it a run is a pure function of problem, settings and seed.
    pub wall_clock_s: Option<f64>,
    /// Prior `P+` of a feasible transition among those the planner meets (Fuzzy-MSP).
    pub prior: f64,
    /// Failed one-step PRM queries before giving up ("not found within budget", [`Exhausted::Count`](clamber_prm::Exhausted::Count)); none by
    /// default. A failure counts its share of a full query's budget: one that had the short re-query budget
    /// (`prm_requery_milestones`, given to roadmaps already built and to motions predicted hard) counts 50/300.
    /// Route-MSP's segments use [`RouteSettings::segment_prm_failures`].
    #[serde(default)]
    pub max_prm_failures: Option<u64>,
    /// Route-MSP's parameters.
    #[serde(default)]
    pub route: RouteSettings,
    /// Fuzzy-MSP only: weight of the goal-distance term that orders the frontier by `g + w * c * m` (`m` a
    /// lower bound on the motions left to grasping the goal from reach geometry, over all four limbs; `c` the
    /// cost of a predicted-feasible transition). 0 is the paper's uniform-cost search; 1 is A* on a bound that
    /// never overestimates while the transitions ahead are unsampled; above 1 the search is focused and no
    /// longer least-cost.
    pub heuristic_weight: f64,
    /// Fuzzy-MSP: before a candidate path's one-step motions are planned, a motion whose predicted
    /// connectability `P` is below 1/2 (its ends put a contact limb on different elbow branches, or the chassis
    /// moves far; `connect.rs` of this crate) adds `-ln P` to its edge's cost, so that the search looks for a
    /// cheaper path first, and gets the short re-query budget (`prm_requery_milestones`) when it is tried.
    /// Route-MSP's segments use only the budget part. `false` plans every motion of a candidate path as it
    /// comes, with the full budget, as the paper does.
    #[serde(default = "default_true")]
    pub predict_connectability: bool,
    /// Record every one-step query in [`PlanResult::queries`](crate::PlanResult::queries): what predicted it and how it went.
    #[serde(default)]
    pub log_queries: bool,
}

fn default_true() -> bool {
    true
}

fn default_prm_requery_milestones() -> u64 {
    MspSettings::default().prm_requery_milestones
}

fn default_max_graph() -> u64 {
    10_000_000
}

impl Default for MspSettings {
    fn default() -> Self {
        MspSettings {
            explore_budget: 1000,
            path_budget: 30_000,
            start_budget: 200_000,
            prm_milestones: 300,
            prm_requery_milestones: 50,
            prm_samples_per_milestone: 200,
            max_expansions: 1_000_000,
            max_graph: default_max_graph(),
            wall_clock_s: None,
            prior: 0.1,
            heuristic_weight: 0.0,
            max_prm_failures: None,
            route: RouteSettings::default(),
            predict_connectability: true,
            log_queries: false,
        }
    }
}

impl MspSettings {
    /// Checks the settings; an error names the field, the rule and the value given.
    pub fn validate(&self) -> Result<(), SettingsError> {
        positive(&[
            ("explore_budget", self.explore_budget),
            ("path_budget", self.path_budget),
            ("start_budget", self.start_budget),
            ("prm_milestones", self.prm_milestones),
            ("prm_requery_milestones", self.prm_requery_milestones),
            ("prm_samples_per_milestone", self.prm_samples_per_milestone),
            ("max_expansions", self.max_expansions),
            ("max_graph", self.max_graph),
            ("max_prm_failures", self.max_prm_failures.unwrap_or(1)),
        ])?;
        if !(self.prior > 0.0 && self.prior < 1.0) {
            return Err(SettingsError::new("prior", "in (0, 1)", show(self.prior)));
        }
        within("heuristic_weight", self.heuristic_weight, MAX_HEURISTIC_WEIGHT)?;
        if let Some(t) = self.wall_clock_s.filter(|&t| !(t > 0.0 && t <= MAX_WALL_CLOCK_S)) {
            return Err(SettingsError::new("wall_clock_s", "in (0, 10000000] s (about 115 days)", show(t)));
        }
        self.route.validate()
    }

    pub(crate) fn prm(&self) -> PrmSettings {
        PrmSettings {
            budget: clamber_prm::Budget::count(self.prm_milestones),
            samples_per_milestone: self.prm_samples_per_milestone,
            ..PrmSettings::default()
        }
    }

    /// `stop`, and also this run's wall clock counted from `start`, if the settings have one: the one
    /// termination a run hands down to its searches, samplers and PRM queries.
    pub(crate) fn termination(&self, stop: &clamber_prm::Termination, start: Instant) -> clamber_prm::Termination {
        match self.wall_clock().and_then(|d| start.checked_add(d)) {
            Some(deadline) => stop.clone().or_at(deadline),
            None => stop.clone(),
        }
    }

    fn wall_clock(&self) -> Option<Duration> {
        // `validate` bounds the value; `try_from` keeps an unvalidated one from panicking.
        self.wall_clock_s.and_then(|s| Duration::try_from_secs_f64(s).ok())
    }

    /// These settings for the searches inside a run, which get their deadline from the run's termination.
    pub(crate) fn untimed(&self) -> MspSettings {
        MspSettings { wall_clock_s: None, ..*self }
    }
}

/// The longest time limit a run accepts (s).
pub const MAX_WALL_CLOCK_S: f64 = 1e7;

/// The largest goal-distance weight ([`MspSettings::heuristic_weight`], [`RouteSettings::goal_heuristic_weight`])
/// a run accepts. At 1000 a motion left costs a thousand times a predicted-feasible transition, so the search
/// is already greedy on the bound; larger weights change nothing but the risk of overflowing the costs
/// (`1e308` times a distance is infinite).
pub const MAX_HEURISTIC_WEIGHT: f64 = 1000.0;

/// Route-MSP's parameters (see [`crate::route`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct RouteSettings {
    /// A goal at most this far (m) from the start stance's nearest hold is first planned directly.
    pub direct_distance: f64,
    /// Expansions of the direct attempt.
    pub direct_expansions: u64,
    /// Cap on the direct attempt's graph, in nodes plus edges (within [`MspSettings::max_graph`]): a goal whose
    /// search outgrows it is planned by the relay. At goal-distance weight 1 no run of the paper problems
    /// reaches the default of 1,000,000 (seeds 1-10 with nn, nn-large and nn-wall), while a search of a dense
    /// 1.5 m wall reaches it in about 0.4 s (docs/results.md).
    pub direct_max_graph: u64,
    /// Milestone attempts of the direct attempt's first one-step query through a stance (at most
    /// [`MspSettings::prm_milestones`]; later queries on the same roadmap add
    /// [`MspSettings::prm_requery_milestones`], as in every search). A query that succeeds hardly needs the
    /// PRM: in the query logs of docs/performance.md 99.4% of the successes came within 50 attempts, so a
    /// first query of 300 mostly buys a slower failure. On the paper problems (seeds 1-10, nn, nn-large and
    /// nn-wall), 50 instead of 300 cut the twelve median efforts ([`MspStats::effort`](crate::MspStats::effort))
    /// from 1,090 ms to 845 ms in all, and the bench's median time over oracle with nn from 3.06-3.12x to
    /// 2.23-2.27x on paper-2 and from 4.00-4.26x to 2.61-3.02x on paper-4 (docs/performance.md, "The direct
    /// attempt's first queries"). The fallback keeps the full budget.
    pub direct_prm_milestones: u64,
    /// Cap on the direct attempt's effort ([`MspStats::effort`](crate::MspStats::effort), in seconds of the
    /// effort model, so that the cap ends the attempt at the same point on every machine): a goal whose direct
    /// attempt spends more is planned by the relay (and, failing that, by the uncapped fallback). A direct
    /// attempt whose candidate paths fail near the start again and again repairs the shortest paths below each
    /// failure through most of its graph: the slowest 1.5 m scaling wall took 5.9 s so, and 1.0 s with the cap
    /// of 1 s. No run of the paper problems or of 20 others
    /// made with their recipes (seeds 1-10 and 1-5, nn, nn-large and nn-wall) reaches it (docs/performance.md,
    /// "Repairs in the effort, and a cap on the direct attempt").
    pub direct_max_effort_s: f64,
    /// The goal-distance weight ([`MspSettings::heuristic_weight`]) of the searches for the goal hold itself:
    /// the direct attempt and the fallback. 1 by default: A* on a motion bound that never overestimates
    /// (`motion_bound.rs`), under which the paper problems plan up to three times faster than under Fuzzy-MSP's
    /// own weight, 0 (docs/results.md, "A goal-distance bound"). It goes with
    /// [`direct_max_graph`](Self::direct_max_graph): without that cap, a dense wall's direct attempt spends
    /// its time repairing a graph of a million transitions.
    pub goal_heuristic_weight: f64,
    /// Expansions after which a search for the goal hold that has found no candidate path yet dives: its
    /// goal-distance term is weighted [`goal_dive_weight`](Self::goal_dive_weight) times more, until its first
    /// failed one-step query puts it back (`policy.rs`, `Dive`). A search that finds a candidate path first
    /// never dives: paper-1, paper-2 and paper-4, whose whole searches take at most 758 expansions (seeds 1-10,
    /// nn, nn-large and nn-wall), plan exactly as before, while paper-3's, 14,699 expansions (median, nn),
    /// takes 2,417 (docs/performance.md, "A dive after a long search").
    pub goal_dive_after: u64,
    /// The dive's factor on the goal-distance term (1: no dive).
    pub goal_dive_weight: f64,
    /// How far along the route (m) each segment advances the mean of the stance's holds.
    pub segment_length: f64,
    /// Expansions per segment.
    pub segment_expansions: u64,
    /// Failed one-step queries per segment before the segment gives up, each counted as its share of a full
    /// query budget ([`MspSettings::max_prm_failures`]).
    pub segment_prm_failures: u64,
    /// Legs tried per segment before backtracking (the goal, when near, then advances of one, a half and a
    /// quarter segment length).
    pub candidates: usize,
    /// Expansions over the whole relay (all segments, failed ones included).
    pub total_expansions: u64,
    /// What each node of a segment's search costs beyond its `-ln P(T)`: the price of one motion, so that
    /// segments prefer fewer motions (0: the paper's Fuzzy-MSP cost, which leaves witnessed transitions free
    /// and lets segments wander through them).
    pub segment_motion_cost: f64,
    /// The relay's plan is shortened window by window, each window at most this many motions (`shorten.rs`);
    /// 0 turns shortening off. Longer windows find more to cut, at a price: on the 12 m and 24 m scaling walls
    /// (20 runs each, paired) windows of 12 left plans 1.2% and 1.5% shorter than the default 10, and the runs
    /// took 1.29 and 1.21 times as long; without shortening the plans are about 2.4% longer than with 12
    /// (docs/performance.md, "Shortening windows that cannot pay").
    pub shorten_window: usize,
    /// Expansions per shortening window.
    pub shorten_expansions: u64,
    /// Whether a segment's search breaks ties between paths of equal cost towards the route's progress: a
    /// heuristic of a thousandth of a motion's price per metre of the stance's mean route distance to the goal
    /// (at most a tenth of a motion), so that among the many paths that cost the same the search takes one
    /// that ends further along the route. On the 3 m walls of seeds 1-30 it shortened the median plan of one
    /// relay by about a tenth (docs/results.md, "Path length"). Without it (`false`), ties go first-in,
    /// first-out.
    pub segment_tie_break: bool,
    /// The segment length (m) of a second relay, run beside the first (in parallel where a second thread is
    /// free; the plan does not depend on it), whose plan is kept when it is shorter and counts in the
    /// relays' race ([`relay_effort_ratio`](Self::relay_effort_ratio)); 0: one relay. Relays of
    /// different lengths wander in different places: on the 3 m walls of seeds 1-30 the shorter of two plans,
    /// of 0.35 m and 0.3 m, was within 1.3 times the shortest plan known on every wall, the 0.35 m relay alone
    /// on 27 and the 0.3 m one on 24 (docs/results.md, "Path length"). It doubles the relay's work and, when
    /// both run at once, its memory.
    pub second_segment_length: f64,
    /// With two relays, the second relay's race (`route/race.rs`): once one relay has found its plan with
    /// effort `E` ([`MspStats::effort`](crate::MspStats::effort)), the other's plan is kept only if it is found
    /// within this many times `E`, and past that it stops. At 1 the pair takes about as long as the faster
    /// relay instead of the slower, with the plan of the cheaper one (the shorter of the two when their efforts
    /// tie); larger ratios wait longer for a shorter plan. The plan does not depend on the threads' timing.
    /// On the scaling suite's 12 m walls, 1 took 0.8 of the time with plans 0.6% longer (docs/performance.md,
    /// "The relays' race"). 0: no race, both relays run to their ends and the shorter plan is kept.
    pub relay_effort_ratio: f64,
    /// Whether Route-MSP's searches (its segments, its direct attempt and its fallback) sample each transition
    /// of a candidate path in two stages, a share of [`MspSettings::path_budget`] first (a twentieth in the
    /// segments, a fifth in the whole-problem searches) and the rest only when the search comes back to it
    /// (`policy.rs`, `Fuzzy::staged`, and `SEGMENT_FIRST_STAGE` and `DIRECT_FIRST_STAGE` there for how the shares
    /// were chosen). A transition is still taken as empty only
    /// once the whole budget found nothing; in between, a first stage without a witness makes it less likely,
    /// and the search tries other paths first. On the scaling suite's 12 m and 24 m walls it cut the mean
    /// sampling time from 4.37 s to 1.91 s and from 8.97 s to 3.51 s, and the median run by a fifth and a third
    /// (docs/performance.md, "Staged sampling"); in the direct attempt it cut the paper problems' medians summed
    /// over nn, nn-large and nn-wall by 15% (docs/performance.md, "Cheaper physics, deferred classification").
    /// `false`: the whole budget at once, as Fuzzy-MSP does.
    pub staged_sampling: bool,
    /// Whether Route-MSP's searches (segments, direct attempt, fallback, shortening windows, replanning's
    /// detours) take a transition's witness where the motion to it starts, when the robot stands in the
    /// transition there already (a motion through a 4-hold stance then holds still) or does but for the free
    /// limb's swing (a motion through a 3-hold stance is then the swing alone), before sampling one
    /// (`start_witness.rs`). On the paper problems it cut the summed effort of seeds 1-10 with nn, nn-large and
    /// nn-wall by 16% (docs/performance.md, "A witness where the motion starts"). `false`: every witness
    /// sampled, as Fuzzy-MSP does.
    pub starting_witnesses: bool,
    /// How far (m) one grasp is taken to move a hold along the route in a segment's estimate of the motions
    /// left: the mean route distance a stance has still to cover to the segment's target, times `8 /
    /// segment_grasp_advance`, at [`segment_motion_cost`](Self::segment_motion_cost) each, orders the segment's
    /// search (`goal.rs`, `RouteProgress`). It is an estimate, not a bound: at 0.35 m the 12 m walls of seeds
    /// 3-6 planned in 1.8-2.7 s against 4.7-5.7 s without it, with plans as long (docs/performance.md, "A
    /// segment's estimate of the motions left"). 0: no estimate, uniform-cost segments (with the tie-break).
    pub segment_grasp_advance: f64,
    /// Cap on the effort ([`MspStats::effort`](crate::MspStats::effort), in seconds of the effort model, so that
    /// it ends the repair at the same point on every machine) of a replanning's detour to the old plan's rest
    /// (`replan/mod.rs`), its searches and its following together: past it the whole rest of the climb is
    /// planned again. A detour whose target lies near the goal, or behind a stretch its short searches cannot
    /// cross, wanders through its whole expansion budget: on the replanning suite's walls (seeds 1-20, 200
    /// replannings) the cap of 0.3 s cut the slowest replanning from 2.9 s to 0.57 s on the 3 m walls and from
    /// 15.2 s to 0.97 s on the 12 m walls, and their summed time by 53% and 59%, the medians about as they were
    /// (docs/performance.md, "A cap on a replanning's detour").
    pub repair_max_effort_s: f64,
}

impl Default for RouteSettings {
    fn default() -> Self {
        RouteSettings {
            direct_distance: 2.5,
            direct_expansions: 250_000,
            direct_max_graph: 1_000_000,
            direct_prm_milestones: 50,
            direct_max_effort_s: 1.0,
            goal_heuristic_weight: 1.0,
            goal_dive_after: 2000,
            goal_dive_weight: 2.0,
            segment_length: 0.35,
            segment_expansions: 50_000,
            segment_prm_failures: 30,
            candidates: 4,
            total_expansions: 20_000_000,
            segment_motion_cost: 1.0,
            shorten_window: 10,
            shorten_expansions: 20_000,
            segment_tie_break: true,
            second_segment_length: 0.3,
            relay_effort_ratio: 1.0,
            staged_sampling: true,
            starting_witnesses: true,
            segment_grasp_advance: 0.35,
            repair_max_effort_s: 0.3,
        }
    }
}

impl RouteSettings {
    /// Checks the settings; an error names the field (`route.FIELD`), the rule and the value given.
    pub fn validate(&self) -> Result<(), SettingsError> {
        let bad = |field, rule: &str, value: f64| Err(SettingsError::new(field, rule, show(value)));
        if !(self.direct_distance >= 0.0 && self.direct_distance.is_finite()) {
            return bad("route.direct_distance", "finite and non-negative", self.direct_distance);
        }
        if !(self.direct_max_effort_s > 0.0 && self.direct_max_effort_s <= MAX_WALL_CLOCK_S) {
            return bad("route.direct_max_effort_s", "in (0, 10000000] s", self.direct_max_effort_s);
        }
        if !(self.repair_max_effort_s > 0.0 && self.repair_max_effort_s <= MAX_WALL_CLOCK_S) {
            return bad("route.repair_max_effort_s", "in (0, 10000000] s", self.repair_max_effort_s);
        }
        within("route.goal_heuristic_weight", self.goal_heuristic_weight, MAX_HEURISTIC_WEIGHT)?;
        if !(1.0..=MAX_HEURISTIC_WEIGHT).contains(&self.goal_dive_weight) {
            return bad("route.goal_dive_weight", "in [1, 1000] (1: no dive)", self.goal_dive_weight);
        }
        if !(self.segment_length > 0.0 && self.segment_length.is_finite()) {
            return bad("route.segment_length", "positive and finite", self.segment_length);
        }
        if !(self.second_segment_length >= 0.0 && self.second_segment_length.is_finite()) {
            return bad(
                "route.second_segment_length",
                "finite and non-negative (0: one relay)",
                self.second_segment_length,
            );
        }
        if !(self.relay_effort_ratio == 0.0 || self.relay_effort_ratio >= 1.0 && self.relay_effort_ratio <= 1e6) {
            return bad("route.relay_effort_ratio", "0 (no race) or in [1, 1e6]", self.relay_effort_ratio);
        }
        positive(&[
            ("route.direct_expansions", self.direct_expansions),
            ("route.direct_max_graph", self.direct_max_graph),
            ("route.direct_prm_milestones", self.direct_prm_milestones),
            ("route.segment_expansions", self.segment_expansions),
            ("route.total_expansions", self.total_expansions),
            ("route.segment_prm_failures", self.segment_prm_failures),
            ("route.shorten_expansions", self.shorten_expansions),
        ])?;
        if self.candidates == 0 || self.candidates > 64 {
            return Err(SettingsError::new("route.candidates", "in 1..=64", self.candidates));
        }
        within("route.segment_motion_cost", self.segment_motion_cost, 1000.0)?;
        let advance = self.segment_grasp_advance;
        if !(advance == 0.0 || (0.01..=100.0).contains(&advance)) {
            return bad("route.segment_grasp_advance", "0 (no estimate) or in [0.01, 100] m", advance);
        }
        if self.shorten_window > 1000 {
            return Err(SettingsError::new("route.shorten_window", "in 0..=1000", self.shorten_window));
        }
        Ok(())
    }
}
