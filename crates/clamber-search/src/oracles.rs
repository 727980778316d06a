//! The one-step oracles a multi-step search asks of the physics, behind a trait so that another one-step
//! planner plugs in: a witness of a transition (a configuration in it), another witness on given elbow
//! branches, and a one-step motion between two configurations of a stance. [`PrmOracles`] is clamber's: the
//! transition sampler and the one-step PRM of `clamber-prm`. The third question, what the classifier says, is
//! [`TransitionPredictor`](crate::TransitionPredictor).
//!
//! The search (`queries.rs`) keeps the caches, counters and times around these calls; an oracle only answers.
//! Every random draw comes from the generator passed in, and every answer cut short by `stop` says so
//! ([`Witness::Stopped`], or the PRM's `NotFound(Cancelled | WallClock)`), so that it is never taken for "none".
//!
//! ```
//! use clamber_search::oracles::{OneStepOracles, PrmOracles};
//! let oracles: &dyn OneStepOracles = &PrmOracles;
//! # let _ = oracles;
//! ```

use crate::transition::TransitionKey;
use clamber_model::{Config, LimbSet};
use clamber_prm::{
    Budget, Exhausted, PrmError, PrmResult, PrmSettings, Roadmap, SampleOutcome, StanceSampler, Termination, prm,
};
use clamber_statics::Statics;
use rand_chacha::ChaCha8Rng;

/// What an oracle found for a witness.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Witness {
    /// A configuration in the transition.
    Found(Config),
    /// None within the budget (or the transition cannot be set up): for the run, the transition is empty.
    NotFound,
    /// The termination fired first: nothing is known.
    Stopped(Exhausted),
}

/// The one-step questions of a multi-step search; see the [module documentation](self).
pub trait OneStepOracles: Sync {
    /// A witness of transition `t` within `budget` samples. With `near` (the configuration a motion to the
    /// witness would start from, and the limbs that keep their holds in that motion), those limbs should be on
    /// `near`'s elbow branches: contact limbs switch branch only through an exact stretch.
    fn witness(
        &self,
        statics: &Statics,
        t: TransitionKey,
        budget: u64,
        near: Option<(Config, LimbSet)>,
        rng: &mut ChaCha8Rng,
        stop: &Termination,
    ) -> Witness;

    /// [`witness`](Self::witness) with `near` for a search that also wants the witness's chassis heading close
    /// to `near`'s, so that the motion from `near` turns little (Route-MSP's searches ask for it, through their
    /// policy). The default answers as [`witness`](Self::witness) does; [`PrmOracles`] draws most of its tries'
    /// headings near `near`'s ([`StanceSampler::prefer_heading`]).
    fn witness_close(
        &self,
        statics: &Statics,
        t: TransitionKey,
        budget: u64,
        near: (Config, LimbSet),
        rng: &mut ChaCha8Rng,
        stop: &Termination,
    ) -> Witness {
        self.witness(statics, t, budget, Some(near), rng, stop)
    }

    /// Another witness of `t` with the limbs `kept` on `near`'s elbow branches, within `budget` samples.
    #[allow(clippy::too_many_arguments)]
    fn component(
        &self,
        statics: &Statics,
        t: TransitionKey,
        budget: u64,
        near: &Config,
        kept: LimbSet,
        rng: &mut ChaCha8Rng,
        stop: &Termination,
    ) -> Witness;

    /// A one-step motion from `qa` to `qb` through the stance of `roadmap`, which the oracle may grow and keep
    /// for later queries of the stance, within `settings`' budget.
    #[allow(clippy::too_many_arguments)]
    fn motion(
        &self,
        statics: &Statics,
        roadmap: &mut Roadmap,
        qa: &Config,
        qb: &Config,
        settings: &PrmSettings,
        rng: &mut ChaCha8Rng,
        stop: &Termination,
    ) -> Result<PrmResult, PrmError>;
}

/// clamber's oracles: the transition sampler (half the budget on `near`'s branches, the other half preferring
/// them) and the one-step PRM on the stance's kept roadmap.
#[derive(Debug, Clone, Copy, Default)]
pub struct PrmOracles;

/// `n` samples: `Ok(Some)` a witness, `Ok(None)` none within the count, `Err` stopped.
fn draw(
    s: &mut StanceSampler<'_>,
    rng: &mut ChaCha8Rng,
    n: u64,
    stop: &Termination,
) -> Result<Option<Config>, Exhausted> {
    match s.sample_until(rng, &Budget::count(n), stop) {
        SampleOutcome::Found { config, .. } => Ok(Some(config)),
        SampleOutcome::NotFound { reason: Exhausted::Count, .. } => Ok(None),
        SampleOutcome::NotFound { reason, .. } => Err(reason),
    }
}

/// The half-width (rad) of the heading window of [`OneStepOracles::witness_close`]'s tries in [`PrmOracles`].
const CLOSE_HEADING: f64 = 0.2;

/// The share of [`PrmOracles`]' tries in [`OneStepOracles::witness_close`] whose heading is drawn in the window;
/// the others draw theirs over the whole circle, so that a transition whose witnesses all turn far is still
/// found. With 0.8 and 0.2 rad, paired against uniform headings on the 12 m scaling walls, Route-MSP failed
/// about a fifth fewer one-step queries and planned in 0.937 and 0.900 of the time (two rounds of 50 runs;
/// docs/performance.md, "Witnesses that turn little").
const CLOSE_SHARE: f64 = 0.8;

/// Half the budget on `near`'s branches (the kept limbs), the rest preferring them.
fn near_draw(
    s: StanceSampler<'_>,
    q: &Config,
    kept: LimbSet,
    rng: &mut ChaCha8Rng,
    budget: u64,
    stop: &Termination,
) -> Result<Option<Config>, Exhausted> {
    let mut s = s.require_branches_of(q, kept);
    match draw(&mut s, rng, budget / 2, stop) {
        Ok(None) => {
            s.relax();
            draw(&mut s, rng, budget - budget / 2, stop)
        }
        other => other,
    }
}

fn witness_of(found: Result<Option<Config>, Exhausted>) -> Witness {
    match found {
        Ok(Some(q)) => Witness::Found(q),
        Ok(None) => Witness::NotFound,
        Err(reason) => Witness::Stopped(reason),
    }
}

impl OneStepOracles for PrmOracles {
    fn witness(
        &self,
        statics: &Statics,
        t: TransitionKey,
        budget: u64,
        near: Option<(Config, LimbSet)>,
        rng: &mut ChaCha8Rng,
        stop: &Termination,
    ) -> Witness {
        let Ok(s) = StanceSampler::transition(statics, t.stance, t.free_limb) else { return Witness::NotFound };
        witness_of(match near {
            Some((q, kept)) => near_draw(s, &q, kept, rng, budget, stop),
            None => {
                let mut s = s;
                draw(&mut s, rng, budget, stop)
            }
        })
    }

    fn witness_close(
        &self,
        statics: &Statics,
        t: TransitionKey,
        budget: u64,
        (q, kept): (Config, LimbSet),
        rng: &mut ChaCha8Rng,
        stop: &Termination,
    ) -> Witness {
        let Ok(s) = StanceSampler::transition(statics, t.stance, t.free_limb) else { return Witness::NotFound };
        let s = s.prefer_heading(q.theta(), CLOSE_HEADING, CLOSE_SHARE);
        witness_of(near_draw(s, &q, kept, rng, budget, stop))
    }

    fn component(
        &self,
        statics: &Statics,
        t: TransitionKey,
        budget: u64,
        near: &Config,
        kept: LimbSet,
        rng: &mut ChaCha8Rng,
        stop: &Termination,
    ) -> Witness {
        let Ok(s) = StanceSampler::transition(statics, t.stance, t.free_limb) else { return Witness::NotFound };
        let mut s = s.require_branches_of(near, kept);
        witness_of(draw(&mut s, rng, budget, stop))
    }

    fn motion(
        &self,
        statics: &Statics,
        roadmap: &mut Roadmap,
        qa: &Config,
        qb: &Config,
        settings: &PrmSettings,
        rng: &mut ChaCha8Rng,
        stop: &Termination,
    ) -> Result<PrmResult, PrmError> {
        let mut watch = |_: &clamber_prm::Progress| stop.reason().is_none();
        let progress: Option<&mut dyn FnMut(&clamber_prm::Progress) -> bool> =
            if stop.is_never() { None } else { Some(&mut watch) };
        prm::plan_on(statics, roadmap, qa, qb, settings, rng, progress)
    }
}
