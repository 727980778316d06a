//! A witness where the motion starts: the robot often stands in the next transition already.
//!
//! A candidate path alternates 4-hold and 3-hold stances, and each one-step motion joins the witness of one
//! transition to the witness of the next. The paper samples every witness afresh and plans a motion to it.
//! But the configuration a motion starts from is often in the next transition itself, or nearly:
//!
//! - **Through a 4-hold stance**, the motion starts where a hand has just grasped. If the robot is in
//!   equilibrium there with the next limb to release let go too, that configuration is a witness of the
//!   release. The motion is then a single waypoint held: nothing moves.
//! - **Through a 3-hold stance**, the motion starts where a hand has just let go. If that hand can reach its
//!   next hold with the chassis where it is, the configuration with the limb on the hold is a witness of the
//!   grasp. The motion is then the limb's swing alone, checked here as the straight line in the stance's
//!   coordinates (`StanceSpace::local_path`).
//!
//! [`witness_at_start`] tries both before any sampling, at the cost of one or two feasibility checks and, for a
//! swing, one local path. It draws no random numbers. Route-MSP's searches ask for it through their policy
//! (`Fuzzy::starting_witnesses`); the paper's planners sample every witness.
//!
//! Why it pays: on the paper problems most failed one-step queries through 4-hold stances went between two
//! witnesses the stance did not connect. The robot stood in the release transition at the motion's start all
//! along. Re-running each such query with 60 times the milestone budget still failed almost all of them, so
//! the PRM was not the problem; the sampled witness was (docs/performance.md, "A witness where the motion
//! starts", has the counts).

use crate::transition::TransitionKey;
use clamber_model::{Branch, Config, LimbSet, unit};
use clamber_prm::StanceSpace;
use clamber_statics::{FailureCounts, Statics};

/// A witness of `t` where a one-step motion from `q` through the stance of the limbs `kept` starts: `q`
/// itself when the motion goes through `t`'s 4-hold stance, or `q` with `t`'s free limb on its hold (the
/// chassis and the other limbs still, the swing collision-free and in equilibrium) when it goes through the
/// 3-hold stance that limb grasps from. `None` when neither is feasible or `kept` is neither stance's limbs.
/// The feasibility checks made are added to `counts`.
pub fn witness_at_start(
    statics: &Statics,
    t: TransitionKey,
    q: &Config,
    kept: LimbSet,
    counts: &mut FailureCounts,
) -> Option<Config> {
    let free = t.free_limb;
    let checker = statics.checker(t.stance, t.stance.limbs().without(free)).ok()?;
    if kept == t.stance.limbs() {
        let v = checker.check(q);
        counts.record(&v);
        return v.is_ok().then_some(*q);
    }
    if kept != t.stance.limbs().without(free) {
        return None;
    }
    let robot = checker.robot();
    let hold = checker.hold_position(free)?;
    // The swing's space is made only for a placement that is a witness: most are out of reach.
    let swing = t.stance.release(free);
    let mut space = None;
    // The free limb's own elbow branch first: the swing bends its elbow least.
    let own = Branch::of(q.elbow(free));
    let other = match own {
        Branch::Positive => Branch::Negative,
        Branch::Negative => Branch::Positive,
    };
    for branch in [own, other] {
        let Ok((hip, elbow)) = robot.limb_ik_turned(q.x(), q.y(), unit(q.theta()), free, hold, branch) else {
            continue;
        };
        let mut w = *q;
        w.set_limb(free, hip, elbow);
        let v = checker.check(&w);
        counts.record(&v);
        if v.is_err() {
            continue;
        }
        if space.is_none() {
            space = Some(StanceSpace::new(statics.checker(swing, swing.limbs()).ok()?));
        }
        let space = space.as_ref()?;
        if space.local_path(&space.point(q), &space.point(&w), counts).is_some() {
            return Some(w);
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use clamber_model::{Problem, Stance};

    fn paper(name: &str) -> Problem {
        Problem::load(format!("{}/../../fixtures/problems/{name}.ron", env!("CARGO_MANIFEST_DIR"))).unwrap()
    }

    /// A witness of the release of `free` from `stance`, drawn by the transition sampler.
    fn sampled(statics: &Statics, stance: Stance, free: usize, seed: u64) -> Config {
        use rand::SeedableRng;
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let mut s = clamber_prm::StanceSampler::transition(statics, stance, free).unwrap();
        *s.sample(&mut rng, &clamber_prm::Budget::count(200_000)).config().expect("a witness")
    }

    #[test]
    fn a_configuration_in_the_release_transition_is_its_own_witness() {
        let problem = paper("paper-1");
        let statics = Statics::new(problem.robot.clone(), problem.terrain.clone());
        let stance = problem.start_stance;
        let mut counts = FailureCounts::default();
        // Every limb of the start stance: where the start configuration is in equilibrium with that limb let
        // go, it is the witness, unchanged; where it is not, there is none at the start.
        let q = problem.start_config.expect("paper-1 gives its start configuration");
        let mut found = 0;
        for free in 0..4 {
            let t = TransitionKey { stance, free_limb: free };
            let support = statics.checker(stance, stance.limbs().without(free)).unwrap();
            let w = witness_at_start(&statics, t, &q, stance.limbs(), &mut counts);
            assert_eq!(w.is_some(), support.check(&q).is_ok(), "limb {free}");
            if let Some(w) = w {
                assert_eq!(w, q, "the motion holds still");
                found += 1;
            }
        }
        assert!(found > 0, "the start of paper-1 can let go of some limb where it stands");
        assert_eq!(counts.checked, 4);
    }

    #[test]
    fn a_free_limb_that_reaches_its_next_hold_from_where_the_chassis_stands_is_placed_there() {
        let problem = paper("paper-1");
        let statics = Statics::new(problem.robot.clone(), problem.terrain.clone());
        let four = problem.start_stance;
        let (mut placed, mut refused) = (0, 0);
        for free in 0..4 {
            // A configuration that has just let go of `free`, then a grasp of each other hold of the wall.
            let q = sampled(&statics, four, free, 7 + free as u64);
            let kept = four.limbs().without(free);
            for hold in problem.terrain.holds() {
                if four.uses(hold.id) {
                    continue;
                }
                let next = four.release(free).grasp(free, hold.id);
                let t = TransitionKey { stance: next, free_limb: free };
                let mut counts = FailureCounts::default();
                let Some(w) = witness_at_start(&statics, t, &q, kept, &mut counts) else {
                    refused += 1;
                    continue;
                };
                assert_eq!((w.x(), w.y(), w.theta()), (q.x(), q.y(), q.theta()), "the chassis stays");
                for l in kept.iter() {
                    assert_eq!((w.hip(l), w.elbow(l)), (q.hip(l), q.elbow(l)), "limb {l} stays");
                }
                let grasp = statics.checker(next, next.limbs().without(free)).unwrap();
                assert!(grasp.check(&w).is_ok(), "a witness of the grasp of hold {}", hold.id);
                placed += 1;
            }
        }
        // Most holds are out of reach from where the chassis stands, some are not.
        assert!(placed > 0 && refused > placed, "{placed} placed, {refused} refused");
    }

    #[test]
    fn a_motion_through_another_stance_gets_nothing() {
        let problem = paper("paper-1");
        let statics = Statics::new(problem.robot.clone(), problem.terrain.clone());
        let four = problem.start_stance;
        let q = sampled(&statics, four, 0, 3);
        let t = TransitionKey { stance: four, free_limb: 0 };
        let mut counts = FailureCounts::default();
        // Two limbs off their holds is no stance of `t`.
        let kept = four.limbs().without(0).without(1);
        assert_eq!(witness_at_start(&statics, t, &q, kept, &mut counts), None);
        assert_eq!(counts.checked, 0, "nothing is checked");
    }
}
