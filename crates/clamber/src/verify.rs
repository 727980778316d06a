//! Independent plan verification: every rule of docs/model.md sections 5 and 6, from the plan file alone.
//!
//! Uses only the model and statics layers (not the planner's bookkeeping): the problem embedded in the plan is
//! re-validated, and every waypoint, step and junction is re-checked.

use clamber_model::{Config, HoldId, LimbSet, ModelError, NUM_LIMBS, Problem, Stance, wrap_angle};
use clamber_search::{PLAN_FORMAT, PlanFile, PlanFileError, PlanFileStatus};
use clamber_statics::{EquilibriumSolver, Failure, Statics, StaticsError};
use std::path::Path;

/// The first rule a plan breaks, with where it breaks it. [`kind`](Violation::kind) names the rule in a word
/// (what `clamber verify --json` reports), [`motion`](Violation::motion) the motion, and `Display` says it all
/// in a sentence.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Violation {
    /// The problem the plan embeds does not load.
    #[error("the embedded problem: {0}")]
    Problem(#[source] ModelError),
    /// The format tag is not `clamber-plan/1`.
    #[error("format is `{0}`, not `{PLAN_FORMAT}`")]
    Format(String),
    /// The planner's name is not one plan files are written with.
    #[error("planner.name `{0}` is not basic-msp, pruned-msp or fuzzy-msp")]
    PlannerName(String),
    /// A classifier is recorded for Basic-MSP, or none for a planner that uses one.
    #[error("{}", match classifier {
        Some(c) => format!("planner.classifier is `{c}`, but {planner} uses none"),
        None => format!("planner.classifier is null, but {planner} uses one"),
    })]
    Classifier {
        /// The planner's name.
        planner: String,
        /// The classifier recorded.
        classifier: Option<String>,
    },
    /// The recorded settings are not ones a run accepts (`prior: 7`, `max_graph: 0`, ...).
    #[error("planner.settings: {0}")]
    Settings(String),
    /// A recorded time is negative or not a number.
    #[error("stats.time_s.{field} is {value}: times are finite and non-negative")]
    Time {
        /// The phase (`total`, `sampling`, ...).
        field: &'static str,
        /// The value recorded.
        value: f64,
    },
    /// The recorded classifier is none that this machine knows: not shipped, not registered, not a model
    /// file given to the check.
    #[error(
        "planner.classifier `{0}` is no shipped classifier ({names}), no model registered on this machine \
         (`clamber learn`) and none of those given (`clamber verify --classifier MODEL.json|NAME`)",
        names = crate::shipped::NAMES.join(", ")
    )]
    UnknownClassifier(String),
    /// A file whose status is not `found` has motions.
    #[error("status is `{0}`, but the file has motions")]
    MotionsWithoutPlan(PlanFileStatus),
    /// A found plan has no goal stance.
    #[error("status is `found`, but goal_stance is null")]
    NoGoalStance,
    /// `stats.path_length` is not the number of motions.
    #[error("stats.path_length is {recorded}, but the file has {motions} motions")]
    PathLength {
        /// The recorded length.
        recorded: u64,
        /// The motions in the file.
        motions: usize,
    },
    /// There is no plan to verify (the run did not find one).
    #[error("status is `{0}`: there is no plan to verify")]
    NoPlan(PlanFileStatus),
    /// The file's partial climb or no-route record breaks a rule of its own (present with a found plan, a
    /// height or highest hold that is not its end stance's).
    #[error("partial: {0}")]
    Partial(String),
    /// A `reason` recorded with a status other than `not_found` (only a run that found nothing has one).
    #[error("reason: a plan whose status is `{0}` records no reason (only a `not_found` one does)")]
    Reason(PlanFileStatus),
    /// An empty plan, though the start stance does not hold the goal.
    #[error("no motions, and the start stance does not hold the goal")]
    EmptyPlan,
    /// The first motion is not through the start stance.
    #[error("motion 0 goes through {stance}, not the start stance {start}")]
    NotAtStartStance {
        /// The first motion's stance.
        stance: Stance,
        /// The problem's start stance.
        start: Stance,
    },
    /// The first motion does not start at the problem's start configuration.
    #[error("motion 0 does not start at the problem's start configuration")]
    NotAtStartConfig,
    /// A limb grasps the hold it just released.
    #[error("limb {limb} grasps hold {hold} again right after releasing it")]
    Regrasp {
        /// The limb.
        limb: usize,
        /// The hold.
        hold: HoldId,
    },
    /// Motions do not alternate 4-hold and 3-hold stances.
    #[error("motion {motion} goes through a {holds}-hold stance; motions alternate 4-hold, 3-hold, ...")]
    Alternation {
        /// The motion.
        motion: usize,
        /// Its stance's number of holds.
        holds: usize,
    },
    /// A motion's stance names holds the terrain lacks (or is otherwise invalid).
    #[error("{source}")]
    Stance {
        /// The motion.
        motion: usize,
        /// What is wrong with it.
        source: ModelError,
    },
    /// A motion has no waypoints.
    #[error("motion {0} has no waypoints")]
    NoWaypoints(usize),
    /// Consecutive stances (or the last one and the goal stance) are not adjacent.
    #[error("{}: {reason}", match motion {
        Some(k) => format!("motions {} -> {k}", k - 1),
        None => "last motion -> goal stance".to_owned(),
    })]
    NotAdjacent {
        /// The later motion (`None`: the goal stance).
        motion: Option<usize>,
        /// Why not.
        reason: Adjacency,
    },
    /// A motion does not start exactly where the one before it ends.
    #[error("motion {0} does not start exactly where motion {prev} ends", prev = .0 - 1)]
    Gap(usize),
    /// The feasibility check of a stance could not be set up.
    #[error(transparent)]
    Statics(#[from] StaticsError),
    /// A waypoint fails a feasibility test at its motion's stance.
    #[error("motion {motion}, waypoint {waypoint}: infeasible at stance {stance}: {failure}")]
    Infeasible {
        /// The motion.
        motion: usize,
        /// The waypoint.
        waypoint: usize,
        /// The motion's stance.
        stance: Stance,
        /// The test it fails.
        failure: Failure,
    },
    /// A step between consecutive waypoints exceeds the step bounds.
    #[error("motion {motion}, step {} -> {waypoint}: {step}", waypoint - 1)]
    Step {
        /// The motion.
        motion: usize,
        /// The waypoint the step ends at.
        waypoint: usize,
        /// Which bound it breaks.
        step: StepViolation,
    },
    /// A junction (or the plan's end) does not lie in the transition between its two stances.
    #[error("{}: not in the transition between {four} and {three}: {failure}", match motion {
        Some(k) => format!("junction of motions {} and {k}", k - 1),
        None => "end of the plan".to_owned(),
    })]
    Junction {
        /// The later motion of the junction (`None`: the end of the plan).
        motion: Option<usize>,
        /// The 4-hold stance.
        four: Stance,
        /// The 3-hold stance.
        three: Stance,
        /// The test the junction fails.
        failure: Failure,
    },
    /// The last motion goes through a 4-hold stance.
    #[error("the last motion must go through a 3-hold stance (ending when a hand grasps the goal)")]
    LastMotion,
    /// The goal stance does not put the last motion's free limb on the goal hold.
    #[error("the goal stance {goal_stance} does not put the free limb on goal hold {goal_hold}")]
    GoalNotGrasped {
        /// The goal stance recorded.
        goal_stance: Stance,
        /// The problem's goal hold.
        goal_hold: HoldId,
    },
}

/// Why two stances are not adjacent (docs/model.md section 5).
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum Adjacency {
    /// They differ in a number of limbs other than one.
    #[error("{a} and {b} differ in {limbs} limbs, not one")]
    Differ {
        /// The first stance.
        a: Stance,
        /// The second stance.
        b: Stance,
        /// Limbs whose holds differ.
        limbs: usize,
    },
    /// The one limb that differs moves from hold to hold without letting go.
    #[error("limb {limb} moves from hold to hold without letting go ({a} -> {b})")]
    HoldToHold {
        /// The first stance.
        a: Stance,
        /// The second stance.
        b: Stance,
        /// The limb.
        limb: usize,
    },
}

/// Which step bound of docs/model.md section 6 a step breaks.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum StepViolation {
    /// The chassis moves too far.
    #[error("the chassis moves {metres:.5} m (at most {})", MAX_STEP.0)]
    Chassis {
        /// How far (m).
        metres: f64,
    },
    /// An angle changes too much.
    #[error("coordinate {coordinate} changes by {degrees:.4} deg (at most 1)")]
    Angle {
        /// The configuration coordinate.
        coordinate: usize,
        /// By how much (degrees).
        degrees: f64,
    },
}

impl Violation {
    /// The rule in a word, stable across versions: `problem`, `format`, `planner_name`, `classifier`,
    /// `settings`, `time`, `unknown_classifier`, `motions_without_plan`, `no_goal_stance`, `path_length`,
    /// `no_plan`, `partial`, `reason`, `empty_plan`, `start_stance`,
    /// `start_config`, `regrasp`, `alternation`, `stance`, `no_waypoints`, `not_adjacent`, `gap`, `statics`,
    /// `infeasible`, `step`, `junction`, `last_motion`, `goal_not_grasped`.
    pub fn kind(&self) -> &'static str {
        match self {
            Violation::Problem(_) => "problem",
            Violation::Format(_) => "format",
            Violation::PlannerName(_) => "planner_name",
            Violation::Classifier { .. } => "classifier",
            Violation::Settings(_) => "settings",
            Violation::Time { .. } => "time",
            Violation::UnknownClassifier(_) => "unknown_classifier",
            Violation::MotionsWithoutPlan(_) => "motions_without_plan",
            Violation::NoGoalStance => "no_goal_stance",
            Violation::PathLength { .. } => "path_length",
            Violation::NoPlan(_) => "no_plan",
            Violation::Partial(_) => "partial",
            Violation::Reason(_) => "reason",
            Violation::EmptyPlan => "empty_plan",
            Violation::NotAtStartStance { .. } => "start_stance",
            Violation::NotAtStartConfig => "start_config",
            Violation::Regrasp { .. } => "regrasp",
            Violation::Alternation { .. } => "alternation",
            Violation::Stance { .. } => "stance",
            Violation::NoWaypoints(_) => "no_waypoints",
            Violation::NotAdjacent { .. } => "not_adjacent",
            Violation::Gap(_) => "gap",
            Violation::Statics(_) => "statics",
            Violation::Infeasible { .. } => "infeasible",
            Violation::Step { .. } => "step",
            Violation::Junction { .. } => "junction",
            Violation::LastMotion => "last_motion",
            Violation::GoalNotGrasped { .. } => "goal_not_grasped",
        }
    }

    /// The motion where the rule breaks, when it is one motion's (the later one of a junction or an
    /// adjacency).
    pub fn motion(&self) -> Option<usize> {
        match self {
            Violation::NotAtStartStance { .. } | Violation::NotAtStartConfig => Some(0),
            Violation::Alternation { motion, .. }
            | Violation::Stance { motion, .. }
            | Violation::Infeasible { motion, .. }
            | Violation::Step { motion, .. } => Some(*motion),
            Violation::NoWaypoints(k) | Violation::Gap(k) => Some(*k),
            Violation::NotAdjacent { motion, .. } | Violation::Junction { motion, .. } => *motion,
            _ => None,
        }
    }
}

/// What [`verify`] checked.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Report {
    /// Motions.
    pub motions: usize,
    /// Waypoints checked.
    pub waypoints: usize,
    /// Whether what was checked is the file's partial climb (a plan not found): a valid prefix of a plan, from
    /// the start to its end stance, not to the goal.
    pub partial: bool,
}

/// Chassis step bound (m) and angle step bound (rad) of docs/model.md section 6.
pub const MAX_STEP: (f64, f64) = (0.01, std::f64::consts::PI / 180.0);

/// Checks a plan file's plan against docs/model.md sections 5 and 6. `solver` decides equilibrium (the reference
/// is slower but shares nothing with the planners' hot path).
pub fn verify(file: &PlanFile, solver: EquilibriumSolver) -> Result<Report, Violation> {
    let problem = Problem::from_spec(&file.problem, Path::new("."), "plan.problem").map_err(Violation::Problem)?;
    verify_against(file, &problem, solver)
}

/// Every check `clamber verify PLAN.json` makes, in one call: the plan file's record, its plan against the
/// problem it embeds (the fast equilibrium solver), and that its classifier is one this machine knows.
pub fn verify_plan(file: &PlanFile) -> Result<Report, Violation> {
    let report = verify(file, EquilibriumSolver::Fast)?;
    check_classifier(file, &[])?;
    Ok(report)
}

/// Why a plan file on disk did not verify.
#[derive(Debug, thiserror::Error)]
pub enum VerifyFileError {
    /// It could not be read as a plan file (strictly: unknown fields are refused).
    #[error("{0}")]
    Read(PlanFileError),
    /// It was read, and broke a rule.
    #[error("invalid plan: {0}")]
    Invalid(Violation),
}

/// [`verify_plan`] of the plan file at `path`, read strictly.
pub fn verify_file(path: impl AsRef<Path>) -> Result<Report, VerifyFileError> {
    let file = PlanFile::load_strict(path.as_ref()).map_err(VerifyFileError::Read)?;
    verify_plan(&file).map_err(VerifyFileError::Invalid)
}

/// The plan file's own record: the format tag, a planner name docs/formats.md knows, a classifier exactly when
/// the planner uses one (the status is one of three by its type), motions only when found, a goal stance when found, and
/// `stats.path_length` equal to the number of motions.
pub fn check_record(file: &PlanFile) -> Result<(), Violation> {
    if file.format != PLAN_FORMAT {
        return Err(Violation::Format(file.format.clone()));
    }
    let name = file.planner.name.as_str();
    // Exactly the names plan files are written with (not the short aliases FromStr also takes).
    let Some(kind) = clamber_search::PlannerKind::ALL.into_iter().find(|k| k.name() == name) else {
        return Err(Violation::PlannerName(name.to_owned()));
    };
    match (kind.uses_predictor(), &file.planner.classifier) {
        (false, None) | (true, Some(_)) => {}
        (_, classifier) => {
            return Err(Violation::Classifier { planner: name.to_owned(), classifier: classifier.clone() });
        }
    }
    if let Some(c) = &file.planner.classifier
        && (c.trim().is_empty() || c.chars().any(char::is_control) || c.len() > 1000)
    {
        return Err(Violation::UnknownClassifier(c.clone()));
    }
    file.planner.settings.msp.validate().map_err(|e| {
        let text = e.to_string();
        Violation::Settings(text.strip_prefix("invalid planner settings: ").unwrap_or(&text).to_owned())
    })?;
    let t = &file.stats.time_s;
    for (field, value) in [
        ("total", t.total),
        ("sampling", t.sampling),
        ("classifier", t.classifier),
        ("planning", t.planning),
        ("other", t.other),
    ] {
        if !(value >= 0.0 && value.is_finite()) {
            return Err(Violation::Time { field, value });
        }
    }
    let found = file.status == PlanFileStatus::Found;
    if !found && !file.motions.is_empty() {
        return Err(Violation::MotionsWithoutPlan(file.status));
    }
    if found && file.goal_stance.is_none() {
        return Err(Violation::NoGoalStance);
    }
    if found && (file.partial.is_some() || file.no_route.is_some()) {
        return Err(Violation::Partial("a found plan has no partial climb nor no-route diagnosis".into()));
    }
    if file.reason.is_some() && file.status != PlanFileStatus::NotFound {
        return Err(Violation::Reason(file.status));
    }
    if file.stats.path_length != file.motions.len() as u64 {
        return Err(Violation::PathLength { recorded: file.stats.path_length, motions: file.motions.len() });
    }
    Ok(())
}

/// Checks that the classifier a plan file records is one this machine knows: a shipped classifier, a model in
/// the registry ([`crate::learn::registry`]), or one of `known` (names the caller vouches for: those of model
/// files it was given, or of a [`TransitionPredictor`](crate::search::TransitionPredictor) of its own). Plan
/// files record a classifier by its name; a name that no classifier here has is a record no run on this
/// machine could have written, or one whose classifier the check was not told of.
pub fn check_classifier(file: &PlanFile, known: &[String]) -> Result<(), Violation> {
    let Some(name) = &file.planner.classifier else { return Ok(()) };
    if crate::shipped::NAMES.contains(&name.as_str()) || known.contains(name) {
        return Ok(());
    }
    let registered = crate::learn::registry::dir()
        .and_then(|d| std::fs::read_dir(d).ok())
        .into_iter()
        .flatten()
        .flatten()
        .filter(|e| e.path().extension().is_some_and(|x| x == "json"))
        .any(|e| crate::learn::ModelFile::load(e.path()).is_ok_and(|m| &m.name == name));
    if registered { Ok(()) } else { Err(Violation::UnknownClassifier(name.clone())) }
}

/// Checks a plan file's plan against `problem` (the original problem file, say) rather than the problem
/// the plan embeds: the same rules as [`verify`], on `problem`'s robot, terrain, start and goal.
pub fn verify_against(file: &PlanFile, problem: &Problem, solver: EquilibriumSolver) -> Result<Report, Violation> {
    check_record(file)?;
    let problem = problem.clone();
    if file.status != PlanFileStatus::Found {
        return match &file.partial {
            Some(partial) => verify_partial(file, partial, &problem, solver),
            None => Err(Violation::NoPlan(file.status)),
        };
    }
    let statics = Statics::new(problem.robot.clone(), problem.terrain.clone());
    let motions = &file.motions;
    if motions.is_empty() {
        return if problem.start_stance.uses(problem.goal_hold) {
            Ok(Report::default())
        } else {
            Err(Violation::EmptyPlan)
        };
    }
    if motions[0].stance != problem.start_stance {
        return Err(Violation::NotAtStartStance { stance: motions[0].stance, start: problem.start_stance });
    }
    if let Some(q0) = problem.start_config
        && motions[0].waypoints.first() != Some(&q0)
    {
        return Err(Violation::NotAtStartConfig);
    }
    released_limbs_grasp_other_holds(file)?;
    let mut report = Report { motions: motions.len(), waypoints: 0, partial: false };
    for (k, m) in motions.iter().enumerate() {
        let want = if k % 2 == 0 { NUM_LIMBS } else { NUM_LIMBS - 1 };
        if m.stance.num_holds() != want {
            return Err(Violation::Alternation { motion: k, holds: m.stance.num_holds() });
        }
        m.stance
            .validate(&problem.terrain, "plan", &format!("motions[{k}].stance"))
            .map_err(|source| Violation::Stance { motion: k, source })?;
        if m.waypoints.is_empty() {
            return Err(Violation::NoWaypoints(k));
        }
        if k > 0 {
            let prev = &motions[k - 1];
            adjacent(prev.stance, m.stance).map_err(|reason| Violation::NotAdjacent { motion: Some(k), reason })?;
            if prev.waypoints.last() != m.waypoints.first() {
                return Err(Violation::Gap(k));
            }
        }
        let checker = statics.checker(m.stance, m.stance.limbs())?.with_solver(solver);
        for (i, q) in m.waypoints.iter().enumerate() {
            if let Err(failure) = checker.check(q) {
                return Err(Violation::Infeasible { motion: k, waypoint: i, stance: m.stance, failure });
            }
            if i > 0 {
                step_ok(&m.waypoints[i - 1], q).map_err(|step| Violation::Step { motion: k, waypoint: i, step })?;
            }
            report.waypoints += 1;
        }
    }
    // Junctions lie in the transition between consecutive stances: in C of the 4-hold one, feasible with the
    // 3-hold one's holds as support.
    let junction = |q: &Config, four: Stance, three: Stance, motion: Option<usize>| -> Result<(), Violation> {
        let support = LimbSet::from_fn(|i| three.hold(i).is_some());
        let c = statics.checker(four, support)?.with_solver(solver);
        c.check(q).map_err(|failure| Violation::Junction { motion, four, three, failure })
    };
    for k in 1..motions.len() {
        let (a, b) = (&motions[k - 1], &motions[k]);
        let q = b.waypoints.first().expect("non-empty");
        let (four, three) = if a.stance.num_holds() == NUM_LIMBS { (a.stance, b.stance) } else { (b.stance, a.stance) };
        junction(q, four, three, Some(k))?;
    }
    // The plan ends when a hand grasps the goal hold: the last motion goes through a 3-hold stance and ends in
    // the transition into the goal stance.
    let last = motions.last().expect("non-empty");
    if last.stance.num_holds() != NUM_LIMBS - 1 {
        return Err(Violation::LastMotion);
    }
    let Some(goal) = file.goal_stance else { return Err(Violation::NoGoalStance) };
    adjacent(last.stance, goal).map_err(|reason| Violation::NotAdjacent { motion: None, reason })?;
    let free = last.stance.free_limb().expect("3-hold");
    if goal.hold(free) != Some(problem.goal_hold) {
        return Err(Violation::GoalNotGrasped { goal_stance: goal, goal_hold: problem.goal_hold });
    }
    junction(last.waypoints.last().expect("non-empty"), goal, last.stance, None)?;
    Ok(report)
}

/// A partial climb checked as a plan is: its motions, from the start, each valid and joined as a plan's are,
/// the last one ending in the transition into its end stance (whose new hold stands in for the goal).
fn verify_partial(
    file: &PlanFile,
    partial: &clamber_search::PartialClimb,
    problem: &Problem,
    solver: EquilibriumSolver,
) -> Result<Report, Violation> {
    let bad = |why: String| Err(Violation::Partial(why));
    let Some(last) = partial.motions.last() else { return bad("a partial climb without motions".into()) };
    let Some(took) = last.stance.free_limb().and_then(|l| partial.stance.hold(l)) else {
        return bad(format!(
            "the last motion's stance {} is not a 3-hold stance that its end stance completes",
            last.stance
        ));
    };
    let highest = (0..NUM_LIMBS).filter_map(|i| partial.stance.hold(i)).filter_map(|h| problem.terrain.hold(h));
    match highest.max_by(|a, b| a.pos.y.total_cmp(&b.pos.y)) {
        Some(h) if h.id == partial.highest && (h.pos.y - partial.height).abs() <= 1e-9 => {}
        _ => {
            return bad(format!(
                "highest hold {} at height {} is not the highest hold of the end stance {}",
                partial.highest.0, partial.height, partial.stance
            ));
        }
    }
    let prefix = PlanFile {
        status: PlanFileStatus::Found,
        motions: partial.motions.clone(),
        goal_stance: Some(partial.stance),
        stats: clamber_search::MspStats { path_length: partial.motions.len() as u64, ..file.stats },
        partial: None,
        no_route: None,
        reason: None,
        ..file.clone()
    };
    let to = Problem { goal_hold: took, ..problem.clone() };
    let report = verify_against(&prefix, &to, solver)?;
    Ok(Report { partial: true, ..report })
}

/// docs/model.md section 5: a 4-hold and a 3-hold stance are adjacent when the 4-hold one is the 3-hold one plus a
/// hold for its free limb; a limb only releases its own hold, and a released limb grasps a different hold.
fn adjacent(a: Stance, b: Stance) -> Result<(), Adjacency> {
    let diff: Vec<usize> = (0..NUM_LIMBS).filter(|&i| a.hold(i) != b.hold(i)).collect();
    if diff.len() != 1 {
        return Err(Adjacency::Differ { a, b, limbs: diff.len() });
    }
    let limb = diff[0];
    match (a.hold(limb), b.hold(limb)) {
        (Some(_), None) | (None, Some(_)) => Ok(()),
        _ => Err(Adjacency::HoldToHold { a, b, limb }),
    }
}

fn step_ok(p: &Config, q: &Config) -> Result<(), StepViolation> {
    let metres = ((q.x() - p.x()).powi(2) + (q.y() - p.y()).powi(2)).sqrt();
    if metres > MAX_STEP.0 {
        return Err(StepViolation::Chassis { metres });
    }
    for coordinate in 2..p.0.len() {
        let da = wrap_angle(q.0[coordinate] - p.0[coordinate]).abs();
        if da > MAX_STEP.1 + 1e-12 {
            return Err(StepViolation::Angle { coordinate, degrees: da.to_degrees() });
        }
    }
    Ok(())
}

/// Checks that each grasp takes a different hold from the one the limb released (docs/model.md section 5).
pub fn released_limbs_grasp_other_holds(file: &PlanFile) -> Result<(), Violation> {
    let stances = file.motions.iter().map(|m| m.stance).chain(file.goal_stance);
    match clamber_model::first_regrasp(stances) {
        Some((limb, hold)) => Err(Violation::Regrasp { limb, hold }),
        None => Ok(()),
    }
}
