//! The planner settings `clamber plan` takes as flags. Each flag is named after the settings field it sets
//! (`--segment-length` sets `route.segment_length`); which planner reads which field comes from the planners'
//! settings types (`PlannerKind::reads`), so the warning about options a planner ignores needs no table here.

use crate::flags::flag_of;
pub use crate::flags::settings_message;
use clamber::search::{MspSettings, PlannerKind, RouteSettings};

/// Budgets and parameters of the multi-step planners.
#[derive(clap::Args)]
pub struct SearchArgs {
    /// Cap on the search graph (nodes plus edges): bounds the run's memory (the default peaked at 0.5-1.3 GB).
    #[arg(long, default_value_t = MspSettings::default().max_graph)]
    max_graph: u64,
    /// Sampler budget per transition of Basic-MSP, of the further witnesses Fuzzy-MSP looks for before planning a
    /// hard motion, and of every further witness Route-MSP looks for (after a failed motion too).
    #[arg(long, default_value_t = MspSettings::default().explore_budget)]
    explore_budget: u64,
    /// Pruned/Fuzzy-MSP's sampler budget per transition on a candidate path.
    #[arg(long, default_value_t = MspSettings::default().path_budget)]
    path_budget: u64,
    /// Node expansions before giving up.
    #[arg(long, default_value_t = MspSettings::default().max_expansions)]
    max_expansions: u64,
    /// Fuzzy-MSP's prior P+ of a feasible transition.
    #[arg(long, default_value_t = MspSettings::default().prior)]
    prior: f64,
    /// Weight of the goal-distance term in searches for the goal hold: Fuzzy-MSP's (default 0, the paper's
    /// uniform-cost search) or Route-MSP's direct attempt and fallback (default 1, A* on a motion bound).
    #[arg(long)]
    heuristic_weight: Option<f64>,
    /// Milestone attempts per one-step PRM query.
    #[arg(long, default_value_t = MspSettings::default().prm_milestones)]
    prm_milestones: u64,
    /// Milestone attempts per one-step query through a stance whose kept roadmap already has --prm-milestones.
    #[arg(long, default_value_t = MspSettings::default().prm_requery_milestones)]
    prm_requery_milestones: u64,
    /// Route-MSP: milestone attempts of the direct attempt's first one-step query through a stance (at most
    /// --prm-milestones).
    #[arg(long, default_value_t = RouteSettings::default().direct_prm_milestones)]
    direct_prm_milestones: u64,
    /// Route-MSP: cap on the direct attempt's effort (seconds of the deterministic work model); past it the
    /// relay plans.
    #[arg(long, default_value_t = RouteSettings::default().direct_max_effort_s)]
    direct_max_effort_s: f64,
    /// Replanning: cap on a detour's effort (seconds of the work model); past it the rest is planned again.
    #[arg(long, default_value_t = RouteSettings::default().repair_max_effort_s)]
    repair_max_effort_s: f64,
    /// Route-MSP: expansions after which a search for the goal hold (the direct attempt, the fallback) that has
    /// found no candidate path yet dives, its goal-distance term weighted --goal-dive-weight times until its
    /// first failed one-step query.
    #[arg(long, default_value_t = RouteSettings::default().goal_dive_after)]
    goal_dive_after: u64,
    /// Route-MSP: the dive's factor on the goal-distance term (1: no dive).
    #[arg(long, default_value_t = RouteSettings::default().goal_dive_weight)]
    goal_dive_weight: f64,
    /// Route-MSP: how far along the route (m) each segment advances the stance's mean hold.
    #[arg(long, default_value_t = RouteSettings::default().segment_length)]
    segment_length: f64,
    /// Route-MSP: the segment length (m) of a second relay run beside the first, whose plan is kept when
    /// shorter (0: one relay).
    #[arg(long, default_value_t = RouteSettings::default().second_segment_length)]
    second_segment_length: f64,
    /// Route-MSP with two relays: once one has found its plan, the other's is kept only if found within this
    /// many times the first one's effort, and past that it stops (0: both run to their ends; the plan never
    /// depends on the threads' timing).
    #[arg(long, default_value_t = RouteSettings::default().relay_effort_ratio)]
    relay_effort_ratio: f64,
    /// Route-MSP: node expansions per segment.
    #[arg(long, default_value_t = RouteSettings::default().segment_expansions)]
    segment_expansions: u64,
    /// Route-MSP: what each node of a segment's search costs beyond its -ln P(T), one motion's price (0: the
    /// paper's Fuzzy-MSP cost).
    #[arg(long, default_value_t = RouteSettings::default().segment_motion_cost)]
    segment_motion_cost: f64,
    /// Route-MSP: how far (m) one grasp is taken to move a hold along the route, in a segment's estimate of
    /// the motions left (0: no estimate).
    #[arg(long, default_value_t = RouteSettings::default().segment_grasp_advance)]
    segment_grasp_advance: f64,
    /// Route-MSP: shorten the relay's plan in windows of at most this many motions (0: do not shorten).
    #[arg(long, default_value_t = RouteSettings::default().shorten_window)]
    shorten_window: usize,
    /// Route-MSP: node expansions per shortening window.
    #[arg(long, default_value_t = RouteSettings::default().shorten_expansions)]
    shorten_expansions: u64,
    /// Route-MSP: break ties between a segment's paths of equal cost first-in, first-out, instead of towards
    /// the route's progress.
    #[arg(long)]
    no_segment_tie_break: bool,
    /// Route-MSP: sample each transition of a candidate path (segments, direct attempt, fallback) with the
    /// whole --path-budget at once, instead of a share first (a twentieth in segments, a fifth in the direct
    /// attempt and fallback) and the rest only if the search comes back to it.
    #[arg(long)]
    no_staged_sampling: bool,
    /// Route-MSP: sample every witness of a candidate path, as the paper does, instead of first taking the
    /// configuration the motion to it starts from where the robot stands in the transition already (or does
    /// but for the free limb's swing).
    #[arg(long)]
    no_starting_witnesses: bool,
    /// Plan every motion of a candidate path as it comes, with the full budget, as the paper does, instead of
    /// giving motions predicted hard (elbow-branch switches, long chassis moves) the short re-query budget
    /// (every planner) and first weighing them against other paths (Fuzzy-MSP).
    #[arg(long)]
    no_connectability: bool,
}

impl SearchArgs {
    /// `--heuristic-weight`, if given.
    pub fn heuristic_weight_flag(&self) -> Option<f64> {
        self.heuristic_weight
    }

    /// The settings of a run of `planner`: one `--heuristic-weight` for whichever goal search it runs.
    pub fn settings(&self, planner: PlannerKind, time_limit: Option<f64>, log_queries: bool) -> MspSettings {
        let d = MspSettings::default();
        let (fuzzy_weight, route_weight) = match planner {
            PlannerKind::Route => (d.heuristic_weight, self.heuristic_weight.unwrap_or(d.route.goal_heuristic_weight)),
            _ => (self.heuristic_weight.unwrap_or(d.heuristic_weight), d.route.goal_heuristic_weight),
        };
        MspSettings {
            explore_budget: self.explore_budget,
            path_budget: self.path_budget,
            max_expansions: self.max_expansions,
            prior: self.prior,
            heuristic_weight: fuzzy_weight,
            prm_milestones: self.prm_milestones,
            prm_requery_milestones: self.prm_requery_milestones,
            max_graph: self.max_graph,
            wall_clock_s: time_limit,
            predict_connectability: !self.no_connectability,
            log_queries,
            route: RouteSettings {
                direct_prm_milestones: self.direct_prm_milestones,
                direct_max_effort_s: self.direct_max_effort_s,
                repair_max_effort_s: self.repair_max_effort_s,
                goal_dive_after: self.goal_dive_after,
                goal_dive_weight: self.goal_dive_weight,
                segment_length: self.segment_length,
                second_segment_length: self.second_segment_length,
                relay_effort_ratio: self.relay_effort_ratio,
                segment_expansions: self.segment_expansions,
                segment_motion_cost: self.segment_motion_cost,
                segment_grasp_advance: self.segment_grasp_advance,
                shorten_window: self.shorten_window,
                shorten_expansions: self.shorten_expansions,
                segment_tie_break: !self.no_segment_tie_break,
                staged_sampling: !self.no_staged_sampling,
                starting_witnesses: !self.no_starting_witnesses,
                goal_heuristic_weight: route_weight,
                ..d.route
            },
            ..d
        }
    }

    /// The flags given (set away from their defaults) that `planner` does not read.
    pub fn ignored(&self, planner: PlannerKind) -> Vec<String> {
        let d = MspSettings::default();
        let s = self.settings(planner, None, false);
        // Each field the flags set, and whether it was set away from its default; the goal-distance weight
        // counts when given at all.
        let weight_field =
            if planner == PlannerKind::Route { "route.goal_heuristic_weight" } else { "heuristic_weight" };
        let set = [
            ("max_graph", s.max_graph != d.max_graph),
            ("explore_budget", s.explore_budget != d.explore_budget),
            ("path_budget", s.path_budget != d.path_budget),
            ("max_expansions", s.max_expansions != d.max_expansions),
            ("prior", s.prior != d.prior),
            (weight_field, self.heuristic_weight.is_some()),
            ("prm_milestones", s.prm_milestones != d.prm_milestones),
            ("prm_requery_milestones", s.prm_requery_milestones != d.prm_requery_milestones),
            ("route.direct_prm_milestones", s.route.direct_prm_milestones != d.route.direct_prm_milestones),
            ("route.direct_max_effort_s", s.route.direct_max_effort_s != d.route.direct_max_effort_s),
            ("route.repair_max_effort_s", s.route.repair_max_effort_s != d.route.repair_max_effort_s),
            ("route.goal_dive_after", s.route.goal_dive_after != d.route.goal_dive_after),
            ("route.goal_dive_weight", s.route.goal_dive_weight != d.route.goal_dive_weight),
            ("route.segment_length", s.route.segment_length != d.route.segment_length),
            ("route.second_segment_length", s.route.second_segment_length != d.route.second_segment_length),
            ("route.relay_effort_ratio", s.route.relay_effort_ratio != d.route.relay_effort_ratio),
            ("route.segment_expansions", s.route.segment_expansions != d.route.segment_expansions),
            ("route.segment_motion_cost", s.route.segment_motion_cost != d.route.segment_motion_cost),
            ("route.segment_grasp_advance", s.route.segment_grasp_advance != d.route.segment_grasp_advance),
            ("route.shorten_window", s.route.shorten_window != d.route.shorten_window),
            ("route.shorten_expansions", s.route.shorten_expansions != d.route.shorten_expansions),
            ("route.segment_tie_break", s.route.segment_tie_break != d.route.segment_tie_break),
            ("route.staged_sampling", s.route.staged_sampling != d.route.staged_sampling),
            ("route.starting_witnesses", s.route.starting_witnesses != d.route.starting_witnesses),
            ("predict_connectability", s.predict_connectability != d.predict_connectability),
        ];
        set.iter().filter(|(f, changed)| *changed && !planner.reads(f)).map(|(f, _)| flag_of(f)).collect()
    }
}

#[cfg(test)]
mod tests;
