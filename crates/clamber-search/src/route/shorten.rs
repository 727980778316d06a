//! Shortening a finished plan, window by window.
//!
//! Route-MSP's relay plans each segment for its own goal (advance the stance along the route), so the joined
//! plan can take detours the climb does not need: a hand placed for one segment and moved again in the next.
//! This pass slides a window of at most [`RouteSettings::shorten_window`](crate::RouteSettings::shorten_window)
//! motions along the plan, from one grasp to a later one, and asks for fewer motions between the two stances:
//!
//! - a search from the window's first configuration to grasping into the window's last 4-hold stance, in which
//!   every node costs one motion plus its `-ln P(T)` (so fewer motions come first, and a transition predicted
//!   infeasible costs a few more), ordered by a lower bound on the motions left (each limb whose hold differs
//!   from the last stance's takes two), with at most
//!   [`RouteSettings::shorten_expansions`](crate::RouteSettings::shorten_expansions) expansions;
//! - if it finds fewer motions than the window has, the plan's next motion (through the window's last stance)
//!   is planned again from where the new motions end, and the window is replaced. A window whose last stance
//!   ends the plan needs no such joint; its new motions must end, as the plan did, with a hand taking the goal.
//!
//! Every replacement is made of witnesses and one-step motions planned as any other, so the plan stays
//! checked; a window that finds nothing shorter, or whose joint fails, is left as it was. Seeds derive from the
//! run's seed, and the run's termination reaches every search and query.

use super::seeds::window_seed;
use crate::connect::{self, MotionQuery};
use crate::goal::StanceWindow;
use crate::msp::FuzzySearch;
use crate::policy::Fuzzy;
use crate::result::{Motion, MspStats, PlanStatus};
use crate::search::search;
use crate::settings::MspSettings;
use clamber_model::{Config, NUM_LIMBS, Problem, Stance};
use clamber_prm::{PrmStatus, Termination, prm};
use clamber_statics::Statics;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// A motion's price in a window's search, in units of `-ln P(T)`: fewer motions come first, and a path two
/// motions shorter is taken unless its transitions are less likely than e^-10 together.
const MOTION: f64 = 10.0;

/// Failed one-step queries (in full query budgets) a window may spend: a window is an optional improvement,
/// and one whose motions keep failing is left as it was. For the same reason its transitions are sampled
/// with a tenth of the path budget.
const WINDOW_PRM_FAILURES: u64 = 3;

/// The motion indices after which the robot has just grasped (or stands at the start): where a window may
/// begin or end. A plan alternates 4-hold and 3-hold motions and ends with a grasp, so these are 0, 2, 4, ...
fn grasp_points(motions: &[Motion]) -> Vec<usize> {
    (0..=motions.len()).filter(|&p| p == 0 || motions[p - 1].stance.num_holds() < NUM_LIMBS).collect()
}

/// The 4-hold stance and configuration at grasp point `p`.
fn state_at(problem: &Problem, motions: &[Motion], goal_stance: Stance, p: usize) -> Option<(Stance, Config)> {
    let config = match p {
        0 => problem.start_config.or_else(|| motions.first().and_then(|m| m.waypoints.first().copied()))?,
        _ => *motions[p - 1].waypoints.last()?,
    };
    let stance = if p < motions.len() { motions[p].stance } else { goal_stance };
    Some((stance, config))
}

/// What the shortening pass did: the plan, and the work it took (counted into the run's statistics).
pub(crate) struct Shortened {
    pub(crate) motions: Vec<Motion>,
    pub(crate) stats: MspStats,
    pub(crate) log: Vec<MotionQuery>,
    /// Windows replaced by fewer motions.
    pub(crate) replaced: usize,
}

/// Shortens `motions` (a plan of `problem` ending at `goal_stance`) with Route-MSP's predictor; see the
/// [module documentation](self). Returns the plan unchanged when the window setting is 0. Before each window
/// `go_on` is told the work so far (statistics and query-log length) and may end the pass there (the relays'
/// race, `race.rs`): the plan is returned as far as it was shortened.
///
/// Windows begin at grasp points from `span.0` on and end at grasp points at most `span.1`: `(0,
/// motions.len())` shortens the whole plan. The motions after `span.1` are kept as they are (a window ending
/// there joins the motion after it, as every window before the plan's end does); a replanning shortens only
/// what it planned (`replan/bridge.rs`).
#[allow(clippy::too_many_arguments)]
pub(crate) fn shorten(
    fuzzy: &FuzzySearch<'_>,
    problem: &Problem,
    mut motions: Vec<Motion>,
    goal_stance: Stance,
    span: (usize, usize),
    settings: &MspSettings,
    seed: u64,
    stop: &Termination,
    go_on: &mut dyn FnMut(&MspStats, usize) -> bool,
) -> Shortened {
    let rs = settings.route;
    let mut out = Shortened { motions: Vec::new(), stats: MspStats::default(), log: Vec::new(), replaced: 0 };
    let window = rs.shorten_window;
    if window == 0 {
        out.motions = motions;
        return out;
    }
    let statics = Statics::new(problem.robot.clone(), problem.terrain.clone());
    let sub_settings = MspSettings {
        max_expansions: rs.shorten_expansions.min(settings.max_expansions),
        max_prm_failures: Some(WINDOW_PRM_FAILURES),
        path_budget: (settings.path_budget / 10).max(1),
        wall_clock_s: None,
        ..*settings
    };
    let mut from = span.0;
    // The motions kept as they are after the span's end (a replacement before it moves that end).
    let kept = motions.len().saturating_sub(span.1);
    let mut attempt = 0;
    while stop.reason().is_none() && go_on(&out.stats, out.log.len()) {
        let points = grasp_points(&motions);
        let until = motions.len() - kept;
        let Some(&a) = points.iter().find(|&&p| p >= from) else { break };
        let Some(&b) = points.iter().rev().find(|&&p| p > a && p - a <= window && p <= until) else { break };
        attempt += 1;
        // The window's next start: half a window on, or right after a replacement.
        from = a + (window / 2).max(2);
        let (Some((sa, qa)), Some((sb, _))) =
            (state_at(problem, &motions, goal_stance, a), state_at(problem, &motions, goal_stance, b))
        else {
            break;
        };
        // Each limb whose hold differs takes two motions: a window that short cannot shrink.
        let bound = 2 * (0..NUM_LIMBS).filter(|&l| sa.hold(l) != sb.hold(l)).count();
        if b - a <= bound {
            continue;
        }
        let sub = Problem { start_stance: sa, start_config: Some(qa), ..problem.clone() };
        // At least two motions fewer (a grasp is two), with up to MOTION of `-ln P` to spare.
        let grasping = (b == motions.len()).then_some(problem.goal_hold);
        let goal = StanceWindow { stance: sb, grasping, cost_below: MOTION * (b - a - 1) as f64, motion_cost: MOTION };
        let policy = Fuzzy::new(fuzzy.fuzzy.predictor, fuzzy.fuzzy.posterior, &sub_settings, true, MOTION)
            .deferring()
            .cheap_redraws()
            .close_witnesses()
            .split_queries()
            .starting_witnesses(settings.route.starting_witnesses);
        let Ok(mut r) = search(&sub, &goal, policy, fuzzy.oracles, &sub_settings, window_seed(seed, attempt), stop)
        else {
            continue;
        };
        out.stats.accumulate(&r.stats);
        out.log.append(&mut r.queries);
        if r.status != PlanStatus::Found || r.motions.len() >= b - a {
            continue;
        }
        let mut replacement = r.motions;
        if b < motions.len() {
            // The plan's motion through sb now starts where the new motions end.
            let (Some(&start), Some(&end)) =
                (replacement.last().and_then(|m| m.waypoints.last()), motions[b].waypoints.last())
            else {
                continue;
            };
            let joined = join(
                &statics,
                sb,
                &start,
                &end,
                settings,
                window_seed(seed, attempt),
                stop,
                &mut out.stats,
                &mut out.log,
            );
            let Some(joint) = joined else {
                continue;
            };
            replacement.push(Motion { stance: sb, waypoints: joint });
            motions.splice(a..=b, replacement.iter().cloned());
            from = a + replacement.len() - 1;
        } else {
            motions.splice(a..b, replacement.iter().cloned());
            from = a + replacement.len();
        }
        out.replaced += 1;
    }
    out.motions = motions;
    out
}

/// A one-step motion through `stance` from `start` to `end` on a fresh roadmap, within the run's termination;
/// the query counted into `stats` (and `log`, when the settings log queries).
#[allow(clippy::too_many_arguments)]
pub(crate) fn join(
    statics: &Statics,
    stance: Stance,
    start: &Config,
    end: &Config,
    settings: &MspSettings,
    seed: u64,
    stop: &Termination,
    stats: &mut MspStats,
    log: &mut Vec<MotionQuery>,
) -> Option<Vec<Config>> {
    let t0 = std::time::Instant::now();
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x4A4F_494E);
    let mut watch = |_: &clamber_prm::Progress| stop.reason().is_none();
    let r = prm::plan(statics, stance, start, end, &settings.prm(), &mut rng, Some(&mut watch));
    stats.time_s.planning += t0.elapsed().as_secs_f64();
    stats.prm_queries += 1;
    if let Ok(r) = &r {
        stats.count_query(&r.stats);
    }
    let found = matches!(&r, Ok(r) if r.status == PrmStatus::Found);
    if !found {
        stats.prm_failures += 1;
    }
    if settings.log_queries {
        let (attempts, time_s) = (r.as_ref().map_or(0, |r| r.stats.attempts), t0.elapsed().as_secs_f64());
        let evidence = connect::MotionEvidence::of(stance, start, end);
        let predicted = connect::prior_probability(&evidence);
        log.push(MotionQuery { stance, evidence, predicted, found, attempts, time_s });
    }
    r.ok().filter(|r| r.status == PrmStatus::Found).map(|r| r.path)
}
