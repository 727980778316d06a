//! One entry point for "is configuration `q` feasible at stance `s` with support set `S`?"
//! (docs/model.md section 4), cheapest test first, reporting which test failed.

use crate::collision::{Collision, first_collision};
use crate::equilibrium::{EquilibriumError, EquilibriumLp, Strip, StripCache, SupportGeometry, fast, reference};
use crate::limits::{Joint, joint_limit_violation};
use clamber_model::{Config, HoldId, LimbSet, NUM_LIMBS, Pose, Robot, Stance, Terrain, Vector2};

/// How far a hand may be from its hold and still be on it (m).
pub const CONTACT_TOL: f64 = 1e-6;

/// Why a configuration is not feasible: the first test (in the order they run) that rejected it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Failure {
    /// A joint is outside its limits.
    JointLimit {
        /// The limb.
        limb: usize,
        /// The joint.
        joint: Joint,
        /// Its angle (rad).
        angle: f64,
    },
    /// A limb of the stance does not have its hand on its hold.
    Contact {
        /// The limb.
        limb: usize,
        /// Hand-to-hold distance (m).
        distance: f64,
    },
    /// The centre of mass is outside the support set's torque-free strip: no contact forces can balance
    /// gravity, whatever the torque limits.
    OutsideStrip {
        /// The centre of mass abscissa (m).
        com_x: f64,
        /// The strip.
        strip: Strip,
    },
    /// Two parts of the robot overlap.
    Collision(Collision),
    /// Contact forces could balance gravity, but not within the joints' torque limits.
    Torque,
    /// The equilibrium solvers could not decide; counted as infeasible to stay conservative.
    Undecided,
}

/// The tests of [`StanceChecker::check`], in the order they run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Test {
    /// Joint limits.
    JointLimit,
    /// Hands on their holds.
    Contact,
    /// Centre of mass within the torque-free support strip.
    Strip,
    /// Self-collision.
    Collision,
    /// Equilibrium within torque limits (the LP).
    Torque,
}

impl std::fmt::Display for Test {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Test::JointLimit => "joint limits",
            Test::Contact => "contact",
            Test::Strip => "support strip",
            Test::Collision => "collision",
            Test::Torque => "equilibrium within torque limits",
        })
    }
}

impl Failure {
    /// The test that produced this failure.
    pub fn test(&self) -> Test {
        match self {
            Failure::JointLimit { .. } => Test::JointLimit,
            Failure::Contact { .. } => Test::Contact,
            Failure::OutsideStrip { .. } => Test::Strip,
            Failure::Collision(_) => Test::Collision,
            Failure::Torque | Failure::Undecided => Test::Torque,
        }
    }
}

impl std::fmt::Display for Failure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Failure::JointLimit { limb, joint, angle } => {
                write!(f, "limb {limb}'s {joint} angle {:.2} deg is outside its limits", angle.to_degrees())
            }
            Failure::Contact { limb, distance } => {
                write!(f, "limb {limb}'s hand is {distance:.3e} m from its hold")
            }
            Failure::OutsideStrip { com_x, strip } => write!(
                f,
                "centre of mass x = {com_x:.4} m is outside the support strip [{:.4}, {:.4}]",
                strip.lo, strip.hi
            ),
            Failure::Collision(c) => write!(f, "collision: {c}"),
            Failure::Torque => write!(f, "no contact forces balance gravity within the joint torque limits"),
            Failure::Undecided => write!(f, "the equilibrium solvers could not decide (treated as infeasible)"),
        }
    }
}

/// Counts of checks and of which test rejected them; planners report these.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct FailureCounts {
    /// Configurations checked.
    pub checked: u64,
    /// Feasible ones.
    pub feasible: u64,
    /// Rejected by joint limits.
    pub joint_limit: u64,
    /// Rejected by contact.
    pub contact: u64,
    /// Rejected by the strip.
    pub strip: u64,
    /// Rejected by collision.
    pub collision: u64,
    /// Rejected by the torque LP (including undecided).
    pub torque: u64,
}

impl FailureCounts {
    /// Records one check's outcome.
    pub fn record(&mut self, outcome: &Result<(), Failure>) {
        self.checked += 1;
        match outcome {
            Ok(()) => self.feasible += 1,
            Err(f) => match f.test() {
                Test::JointLimit => self.joint_limit += 1,
                Test::Contact => self.contact += 1,
                Test::Strip => self.strip += 1,
                Test::Collision => self.collision += 1,
                Test::Torque => self.torque += 1,
            },
        }
    }

    /// Adds another set of counts.
    pub fn merge(&mut self, o: &FailureCounts) {
        self.checked += o.checked;
        self.feasible += o.feasible;
        self.joint_limit += o.joint_limit;
        self.contact += o.contact;
        self.strip += o.strip;
        self.collision += o.collision;
        self.torque += o.torque;
    }
}

/// Errors in setting up a feasibility check (bad stance or support set, solver failure on a strip).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StaticsError {
    /// The stance names a hold the terrain lacks.
    #[error("stance {stance}: no hold with id {hold} in the terrain")]
    UnknownHold {
        /// The stance.
        stance: Stance,
        /// The missing hold.
        hold: HoldId,
    },
    /// A supporting limb has no hold in the stance.
    #[error("stance {stance}: support limb {limb} has no hold")]
    SupportWithoutHold {
        /// The stance.
        stance: Stance,
        /// The limb.
        limb: usize,
    },
    /// Computing the support strip failed.
    #[error("support strip of stance {stance}: {source}")]
    Strip {
        /// The stance.
        stance: Stance,
        /// The solver error.
        source: EquilibriumError,
    },
}

/// Which solver decides the torque-limited equilibrium LP.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum EquilibriumSolver {
    /// The dedicated simplex ([`fast`]), falling back to clarabel if it does not converge. The default.
    #[default]
    Fast,
    /// Always clarabel ([`reference`](mod@reference)).
    Reference,
}

/// The robot and terrain, with the strip cache shared by every check on them. `Sync`: share one across
/// threads.
#[derive(Debug)]
pub struct Statics {
    robot: Robot,
    terrain: Terrain,
    strips: StripCache,
}

impl Statics {
    /// Statics for `robot` on `terrain`.
    pub fn new(robot: Robot, terrain: Terrain) -> Statics {
        Statics { robot, terrain, strips: StripCache::new() }
    }
    /// The robot.
    pub fn robot(&self) -> &Robot {
        &self.robot
    }
    /// The terrain.
    pub fn terrain(&self) -> &Terrain {
        &self.terrain
    }
    /// The strip cache.
    pub fn strips(&self) -> &StripCache {
        &self.strips
    }

    /// A checker for configurations at `stance` with support set `support` (limbs; each must have a hold
    /// in `stance`). Builds (or fetches) the support strip.
    pub fn checker(&self, stance: Stance, support: LimbSet) -> Result<StanceChecker<'_>, StaticsError> {
        let mut holds = [None; NUM_LIMBS];
        for (i, h) in stance.0.iter().enumerate() {
            if let Some(id) = h {
                holds[i] = Some(self.terrain.hold(*id).ok_or(StaticsError::UnknownHold { stance, hold: *id })?);
            }
        }
        if let Some(limb) = support.iter().find(|&l| holds[l].is_none()) {
            return Err(StaticsError::SupportWithoutHold { stance, limb });
        }
        let geometry = SupportGeometry::new(&self.robot, &self.terrain, support, &holds);
        let support_ids = std::array::from_fn(|i| if support.contains(i) { stance.0[i] } else { None });
        let strip = self.strips.get(support_ids, &geometry).map_err(|source| StaticsError::Strip { stance, source })?;
        Ok(StanceChecker {
            robot: &self.robot,
            stance,
            hold_pos: holds.map(|h| h.map(|h| h.pos)),
            geometry,
            strip,
            solver: EquilibriumSolver::Fast,
        })
    }

    /// Checks `q` at `stance` with its full support set (every limb on a hold carries load).
    pub fn check(&self, q: &Config, stance: Stance) -> Result<Result<(), Failure>, StaticsError> {
        Ok(self.checker(stance, stance.limbs())?.check(q))
    }
}

/// Checks configurations against one stance and support set. Cheap to clone; build one per stance and
/// reuse it for every sample.
#[derive(Debug, Clone)]
pub struct StanceChecker<'a> {
    robot: &'a Robot,
    stance: Stance,
    hold_pos: [Option<Vector2<f64>>; NUM_LIMBS],
    geometry: SupportGeometry,
    strip: Strip,
    solver: EquilibriumSolver,
}

impl<'a> StanceChecker<'a> {
    /// Chooses the equilibrium solver (default: [`EquilibriumSolver::Fast`]).
    pub fn with_solver(mut self, solver: EquilibriumSolver) -> Self {
        self.solver = solver;
        self
    }
    /// The stance.
    pub fn stance(&self) -> Stance {
        self.stance
    }
    /// The support set.
    pub fn support(&self) -> LimbSet {
        self.geometry.limbs
    }
    /// The support set's torque-free strip.
    pub fn strip(&self) -> Strip {
        self.strip
    }
    /// The support geometry.
    pub fn geometry(&self) -> &SupportGeometry {
        &self.geometry
    }
    /// The robot.
    pub fn robot(&self) -> &'a Robot {
        self.robot
    }
    /// Position of limb `i`'s hold in the stance, if it has one.
    pub fn hold_position(&self, limb: usize) -> Option<Vector2<f64>> {
        self.hold_pos[limb]
    }

    /// Whether `q` is feasible: joint limits, contact, support strip, collision, then the torque LP.
    /// `Ok(())` means feasible; `Err` names the first test that failed.
    pub fn check(&self, q: &Config) -> Result<(), Failure> {
        if let Some((limb, joint, angle)) = joint_limit_violation(self.robot, q) {
            return Err(Failure::JointLimit { limb, joint, angle });
        }
        let pose = self.robot.forward(q);
        self.check_pose(&pose)
    }

    /// [`check`](Self::check) for a pose whose joint angles are known to be within limits (e.g. built by
    /// IK and limit-checked already). Runs contact, strip, collision and torque tests.
    pub fn check_pose(&self, pose: &Pose) -> Result<(), Failure> {
        for (limb, p) in self.hold_pos.iter().enumerate() {
            if let Some(p) = p {
                let distance = (pose.limbs[limb].hand - p).norm();
                if distance > CONTACT_TOL {
                    return Err(Failure::Contact { limb, distance });
                }
            }
        }
        let com = self.robot.center_of_mass(pose);
        self.check_balance(pose, com)
    }

    /// The strip, collision and torque tests for a pose whose contacts are known to hold.
    pub fn check_balance(&self, pose: &Pose, com: Vector2<f64>) -> Result<(), Failure> {
        if !self.strip.contains(com.x) {
            return Err(Failure::OutsideStrip { com_x: com.x, strip: self.strip });
        }
        if let Some(c) = first_collision(self.robot, pose) {
            return Err(Failure::Collision(c));
        }
        if self.geometry.torque_limits.is_none() || self.geometry.weight <= 0.0 {
            // The strip is the exact test without torque limits; on a horizontal wall nothing is loaded.
            return Ok(());
        }
        match self.torque_feasible(pose, com) {
            Ok(true) => Ok(()),
            Ok(false) => Err(Failure::Torque),
            Err(_) => Err(Failure::Undecided),
        }
    }

    /// Whether the torque-limited equilibrium LP of `pose` is feasible, by the chosen solver.
    pub fn torque_feasible(&self, pose: &Pose, com: Vector2<f64>) -> Result<bool, EquilibriumError> {
        let lp = EquilibriumLp::new(&self.geometry, pose, com);
        match self.solver {
            EquilibriumSolver::Fast => match fast::feasible(&lp) {
                Some(v) => Ok(v),
                None => reference::feasible(&lp),
            },
            EquilibriumSolver::Reference => reference::feasible(&lp),
        }
    }
}
