//! Another one-step planner plugs in through `OneStepOracles`: a wrapper around clamber's own oracles that
//! counts the questions sees every one a run asks (as many as its counters say) and changes no plan; an
//! oracle that finds no motion leaves every planner without a plan, "not found within budget".

use clamber_learn::ModelFile;
use clamber_model::{Config, LimbSet, Problem};
use clamber_prm::{PrmError, PrmResult, PrmSettings, PrmStats, PrmStatus, Roadmap, Termination};
use clamber_search::oracles::{OneStepOracles, PrmOracles, Witness};
use clamber_search::{
    MspSettings, MultiStepPlanner, PlanStatus, Planner, Posterior, RouteSettings, TransitionClassifier, TransitionKey,
};
use clamber_statics::Statics;
use rand_chacha::ChaCha8Rng;
use std::sync::atomic::{AtomicU64, Ordering};

fn fixture(p: &str) -> String {
    format!("{}/../../fixtures/{p}", env!("CARGO_MANIFEST_DIR"))
}

/// The shipped `nn` classifier for `p`'s robot and terrain.
fn nn(p: &Problem) -> TransitionClassifier {
    let file = ModelFile::load(fixture("models/nn.json")).unwrap();
    TransitionClassifier::from_file(&file, &p.robot, &p.terrain).unwrap()
}

/// clamber's oracles, counted; with `no_motions`, every motion query fails instead.
#[derive(Default)]
struct Counting {
    witnesses: AtomicU64,
    /// Witnesses asked for with a heading close to the motion's start.
    close: AtomicU64,
    components: AtomicU64,
    motions: AtomicU64,
    no_motions: bool,
}

impl OneStepOracles for Counting {
    fn witness(
        &self,
        statics: &Statics,
        t: TransitionKey,
        budget: u64,
        near: Option<(Config, LimbSet)>,
        rng: &mut ChaCha8Rng,
        stop: &Termination,
    ) -> Witness {
        self.witnesses.fetch_add(1, Ordering::Relaxed);
        PrmOracles.witness(statics, t, budget, near, rng, stop)
    }

    fn witness_close(
        &self,
        statics: &Statics,
        t: TransitionKey,
        budget: u64,
        near: (Config, LimbSet),
        rng: &mut ChaCha8Rng,
        stop: &Termination,
    ) -> Witness {
        self.close.fetch_add(1, Ordering::Relaxed);
        PrmOracles.witness_close(statics, t, budget, near, rng, stop)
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
        self.components.fetch_add(1, Ordering::Relaxed);
        PrmOracles.component(statics, t, budget, near, kept, rng, stop)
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
        self.motions.fetch_add(1, Ordering::Relaxed);
        if self.no_motions {
            let stats = PrmStats { attempts: settings.budget.count, ..PrmStats::default() };
            return Ok(PrmResult {
                status: PrmStatus::NotFound(clamber_prm::Exhausted::Count),
                path: Vec::new(),
                stats,
            });
        }
        PrmOracles.motion(statics, roadmap, qa, qb, settings, rng, stop)
    }
}

#[test]
fn a_counting_oracle_sees_every_question_and_changes_no_plan() {
    let p = Problem::load(fixture("problems/paper-4.ron")).unwrap();
    let c = nn(&p);
    let never = Termination::never();
    let settings = MspSettings::default();
    for planner in [
        Planner::Basic,
        Planner::Pruned(&c),
        Planner::Fuzzy(&c, Posterior::Binary),
        Planner::Route(&c, Posterior::Binary),
    ] {
        let counting = Counting::default();
        let own = planner.plan(&p, &settings, 3, &never).unwrap();
        let plugged = planner.plan_with(&p, &settings, 3, &never, &counting).unwrap();
        assert_eq!(own.status, PlanStatus::Found, "{planner}");
        assert_eq!(own.motions, plugged.motions, "{planner}: the same plan through the plugged-in oracles");
        let s = plugged.stats;
        let close = counting.close.load(Ordering::Relaxed);
        let asked = counting.witnesses.load(Ordering::Relaxed) + close + counting.components.load(Ordering::Relaxed);
        assert_eq!(asked, s.transitions_sampled, "{planner}: every witness question is counted once");
        // The paper's planners, and Route-MSP's direct attempt (which plans paper-4), sample headings uniformly.
        assert_eq!(close, 0, "{planner}: witnesses asked close to the motion's start");
        let route = planner.kind() == clamber_search::PlannerKind::Route;
        assert!(counting.motions.load(Ordering::Relaxed) > 0, "{planner}");
        // Route-MSP joins shortened windows on a fresh roadmap of its own, outside the oracles.
        if !route {
            assert_eq!(counting.motions.load(Ordering::Relaxed), s.prm_queries, "{planner}");
        }
        let failing = Counting { no_motions: true, ..Counting::default() };
        let r = planner.plan_with(&p, &MspSettings { max_expansions: 2_000, ..settings }, 3, &never, &failing).unwrap();
        assert!(matches!(r.status, PlanStatus::NotFound(_)) && r.motions.is_empty(), "{planner}: {:?}", r.status);
    }
}

#[test]
fn route_msp_segments_ask_for_witnesses_close_to_the_motion_start() {
    let p = Problem::load(fixture("problems/wall-3m.ron")).unwrap();
    let c = nn(&p);
    let planner = Planner::Route(&c, Posterior::Binary);
    let never = Termination::never();
    let raced = MspSettings::default();
    // Without the relays' race every question is counted: with it, a relay that does not count reports its
    // work only up to its cut (route/race.rs), while it may have gone on asking until it noticed.
    let settings = MspSettings { route: RouteSettings { relay_effort_ratio: 0.0, ..raced.route }, ..raced };
    for (settings, exact) in [(settings, true), (raced, false)] {
        let counting = Counting::default();
        let own = planner.plan(&p, &settings, 3, &never).unwrap();
        let plugged = planner.plan_with(&p, &settings, 3, &never, &counting).unwrap();
        assert_eq!(own.status, PlanStatus::Found);
        assert_eq!(own.motions, plugged.motions, "the same plan through the plugged-in oracles");
        assert_eq!(own.stats.effort, plugged.stats.effort, "the same work reported");
        let close = counting.close.load(Ordering::Relaxed);
        let asked = counting.witnesses.load(Ordering::Relaxed) + close + counting.components.load(Ordering::Relaxed);
        if exact {
            assert_eq!(asked, plugged.stats.transitions_sampled);
        } else {
            assert!(
                asked >= plugged.stats.transitions_sampled,
                "{asked} questions, {}",
                plugged.stats.transitions_sampled
            );
        }
        assert!(close > 0, "the relay's searches draw their witnesses close to the motion's start");
    }
}

/// An oracle of the three required questions only, counted by the wrapped [`Counting`]: its `witness_close` is
/// the trait's default.
#[derive(Default)]
struct Plain(Counting);

impl OneStepOracles for Plain {
    fn witness(
        &self,
        statics: &Statics,
        t: TransitionKey,
        budget: u64,
        near: Option<(Config, LimbSet)>,
        rng: &mut ChaCha8Rng,
        stop: &Termination,
    ) -> Witness {
        self.0.witness(statics, t, budget, near, rng, stop)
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
        self.0.component(statics, t, budget, near, kept, rng, stop)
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
        self.0.motion(statics, roadmap, qa, qb, settings, rng, stop)
    }
}

#[test]
fn an_oracle_without_close_witnesses_is_asked_witness_instead() {
    let p = Problem::load(fixture("problems/wall-3m.ron")).unwrap();
    let c = nn(&p);
    let planner = Planner::Route(&c, Posterior::Binary);
    let plain = Plain::default();
    // Without the relays' race, so that every question is counted (as above).
    let raced = MspSettings::default();
    let settings = MspSettings { route: RouteSettings { relay_effort_ratio: 0.0, ..raced.route }, ..raced };
    let r = planner.plan_with(&p, &settings, 3, &Termination::never(), &plain).unwrap();
    assert_eq!(r.status, PlanStatus::Found);
    // Every witness question, the segments' close ones included, reached `witness` or `component`.
    let counted = &plain.0;
    assert_eq!(counted.close.load(Ordering::Relaxed), 0);
    let asked = counted.witnesses.load(Ordering::Relaxed) + counted.components.load(Ordering::Relaxed);
    assert_eq!(asked, r.stats.transitions_sampled);
}
