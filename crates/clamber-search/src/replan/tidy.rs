//! Shortening what a replanning planned: the new motions before the old plan's rest, window by window as
//! Route-MSP shortens a plan (`route/shorten.rs`), the old plan's motions after them kept as they were.
//!
//! A detour is a focused search (its heuristic weighted, `REPAIR_WEIGHT`), and a bridge is planned for
//! grasping one hold, often with another hand than the old plan's; both can take more motions than the old
//! plan's stretch they replace. On the replanning suite (`clamber bench --replan --heights 3,12 --seeds 20`)
//! shortening took the 13 bridged plans from 1,266 to 1,238 motions, and the 116 rejoined ones (the detours
//! at least [`SHORTEN_EXCESS`] motions longer than what they replace shortened) from 6,506 to 6,452
//! (docs/performance.md, "Shortening a replanning's new motions").

use crate::connect::MotionQuery;
use crate::msp::{FuzzyMsp, FuzzySearch};
use crate::oracles::PrmOracles;
use crate::result::{Motion, MspStats};
use crate::route::seeds::splitmix64;
use crate::route::shorten::shorten;
use crate::settings::MspSettings;
use crate::{Posterior, TransitionPredictor};
use clamber_model::{Problem, Stance};
use clamber_prm::Termination;

/// A detour is shortened when its new motions are at least this many more than the old motions it replaces
/// (two grasps): shortening every detour saved a few more motions for twice the effort, and most detours
/// are as short as the old plan's stretch or nearly.
pub const SHORTEN_EXCESS: usize = 4;

/// What shortening a replanning's new motions needs besides them: the problem from where the robot stands, its
/// goal stance, the predictor, the run's settings and termination, and a seed.
pub(super) struct Shortening<'a> {
    pub(super) here: &'a Problem,
    pub(super) goal_stance: Stance,
    pub(super) predictor: (&'a dyn TransitionPredictor, Posterior),
    pub(super) settings: &'a MspSettings,
    pub(super) seed: u64,
    pub(super) stop: &'a Termination,
}

impl Shortening<'_> {
    /// `motions` (a plan of `here` ending at `goal_stance`, its last `reused` motions the old plan's) with the
    /// new motions from grasp point `from` on shortened; its work counted into `stats` and `log`.
    pub(super) fn new_motions(
        &self,
        motions: Vec<Motion>,
        from: usize,
        reused: usize,
        stats: &mut MspStats,
        log: &mut Vec<MotionQuery>,
    ) -> Vec<Motion> {
        let span = (from, motions.len() - reused);
        let (predictor, posterior) = self.predictor;
        let fuzzy = FuzzySearch { fuzzy: FuzzyMsp { predictor, posterior }, oracles: &PrmOracles };
        let seed = splitmix64(self.seed ^ 0x5348_4F52);
        let (here, settings, stop) = (self.here, self.settings, self.stop);
        let short = shorten(&fuzzy, here, motions, self.goal_stance, span, settings, seed, stop, &mut |_, _| true);
        stats.accumulate(&short.stats);
        log.extend(short.log);
        short.motions
    }

    /// A detour's plan `motions` (its last `reused` motions the old plan's, the one before them the joint
    /// through the old plan's motion `index`), its new motions shortened from the start when they are at
    /// least [`SHORTEN_EXCESS`] more than the `index + 1` old ones they replace.
    pub(super) fn detour(
        &self,
        motions: Vec<Motion>,
        index: usize,
        reused: usize,
        stats: &mut MspStats,
        log: &mut Vec<MotionQuery>,
    ) -> Vec<Motion> {
        if motions.len() - reused < index + 1 + SHORTEN_EXCESS {
            return motions;
        }
        self.new_motions(motions, 0, reused, stats, log)
    }
}
