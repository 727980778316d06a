//! Independent plan verification: every rule of docs/model.md sections 5 and 6, from the plan file alone.
//!
//! Uses only the model and statics layers (not the planner's bookkeeping): the problem embedded in the plan is
//! re-validated, and every waypoint, step and junction is re-checked.

use clamber_model::{Config, LimbSet, NUM_LIMBS, Problem, Stance, wrap_angle};
use clamber_search::{PLAN_FORMAT, PlanFile, PlanFileStatus};
use clamber_statics::{EquilibriumSolver, Statics};
use std::path::Path;

/// The first rule a plan breaks.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{rule}")]
pub struct Violation {
    /// What is wrong, with the motion and waypoint where it is.
    pub rule: String,
}

fn fail<T>(rule: impl Into<String>) -> Result<T, Violation> {
    Err(Violation { rule: rule.into() })
}

/// What [`verify`] checked.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Report {
    /// Motions.
    pub motions: usize,
    /// Waypoints checked.
    pub waypoints: usize,
}

/// Chassis step bound (m) and angle step bound (rad) of docs/model.md section 6.
pub const MAX_STEP: (f64, f64) = (0.01, std::f64::consts::PI / 180.0);

/// Checks a plan file's plan against docs/model.md sections 5 and 6. `solver` decides equilibrium (the reference
/// is slower but shares nothing with the planners' hot path).
pub fn verify(file: &PlanFile, solver: EquilibriumSolver) -> Result<Report, Violation> {
    let problem = Problem::from_spec(&file.problem, Path::new("."), "plan.problem")
        .map_err(|e| Violation { rule: e.to_string() })?;
    verify_against(file, &problem, solver)
}

/// The plan file's own record: the format tag, a planner name docs/formats.md knows, a classifier exactly when
/// the planner uses one (the status is one of three by its type), motions only when found, a goal stance when found, and
/// `stats.path_length` equal to the number of motions.
pub fn check_record(file: &PlanFile) -> Result<(), Violation> {
    if file.format != PLAN_FORMAT {
        return fail(format!("format is `{}`, not `{PLAN_FORMAT}`", file.format));
    }
    let name = file.planner.name.as_str();
    // Exactly the names plan files are written with (not the short aliases FromStr also takes).
    let Some(kind) = clamber_search::PlannerKind::ALL.into_iter().find(|k| k.name() == name) else {
        return fail(format!("planner.name `{name}` is not basic-msp, pruned-msp or fuzzy-msp"));
    };
    match (kind.uses_predictor(), &file.planner.classifier) {
        (false, None) | (true, Some(_)) => {}
        (false, Some(c)) => return fail(format!("planner.classifier is `{c}`, but {name} uses none")),
        (true, None) => return fail(format!("planner.classifier is null, but {name} uses one")),
    }
    let found = file.status == PlanFileStatus::Found;
    if !found && !file.motions.is_empty() {
        return fail(format!("status is `{}`, but the file has motions", file.status));
    }
    if found && file.goal_stance.is_none() {
        return fail("status is `found`, but goal_stance is null");
    }
    if file.stats.path_length != file.motions.len() as u64 {
        return fail(format!(
            "stats.path_length is {}, but the file has {} motions",
            file.stats.path_length,
            file.motions.len()
        ));
    }
    Ok(())
}

/// Checks a plan file's plan against `problem` (the original problem file, say) rather than the problem
/// the plan embeds: the same rules as [`verify`], on `problem`'s robot, terrain, start and goal.
pub fn verify_against(file: &PlanFile, problem: &Problem, solver: EquilibriumSolver) -> Result<Report, Violation> {
    check_record(file)?;
    let problem = problem.clone();
    if file.status != PlanFileStatus::Found {
        return fail(format!("status is `{}`: there is no plan to verify", file.status));
    }
    let statics = Statics::new(problem.robot.clone(), problem.terrain.clone());
    let motions = &file.motions;
    if motions.is_empty() {
        return if problem.start_stance.uses(problem.goal_hold) {
            Ok(Report::default())
        } else {
            fail("no motions, and the start stance does not hold the goal")
        };
    }
    if motions[0].stance != problem.start_stance {
        return fail(format!(
            "motion 0 goes through {}, not the start stance {}",
            motions[0].stance, problem.start_stance
        ));
    }
    if let Some(q0) = problem.start_config
        && motions[0].waypoints.first() != Some(&q0)
    {
        return fail("motion 0 does not start at the problem's start configuration");
    }
    released_limbs_grasp_other_holds(file)?;
    let mut report = Report { motions: motions.len(), waypoints: 0 };
    for (k, m) in motions.iter().enumerate() {
        let want = if k % 2 == 0 { NUM_LIMBS } else { NUM_LIMBS - 1 };
        if m.stance.num_holds() != want {
            return fail(format!(
                "motion {k} goes through a {}-hold stance; motions alternate 4-hold, 3-hold, ...",
                m.stance.num_holds()
            ));
        }
        m.stance
            .validate(&problem.terrain, "plan", &format!("motions[{k}].stance"))
            .map_err(|e| Violation { rule: e.to_string() })?;
        if m.waypoints.is_empty() {
            return fail(format!("motion {k} has no waypoints"));
        }
        if k > 0 {
            let prev = &motions[k - 1];
            adjacent(prev.stance, m.stance)
                .map_err(|r| Violation { rule: format!("motions {} -> {k}: {r}", k - 1) })?;
            if prev.waypoints.last() != m.waypoints.first() {
                return fail(format!("motion {k} does not start exactly where motion {} ends", k - 1));
            }
        }
        let checker = statics
            .checker(m.stance, m.stance.limbs())
            .map_err(|e| Violation { rule: e.to_string() })?
            .with_solver(solver);
        for (i, q) in m.waypoints.iter().enumerate() {
            if let Err(f) = checker.check(q) {
                return fail(format!("motion {k}, waypoint {i}: infeasible at stance {}: {f}", m.stance));
            }
            if i > 0 {
                step_ok(&m.waypoints[i - 1], q)
                    .map_err(|r| Violation { rule: format!("motion {k}, step {} -> {i}: {r}", i - 1) })?;
            }
            report.waypoints += 1;
        }
    }
    // Junctions lie in the transition between consecutive stances: in C of the 4-hold one, feasible with the
    // 3-hold one's holds as support.
    let junction = |q: &Config, four: Stance, three: Stance, what: &str| -> Result<(), Violation> {
        let support = LimbSet::from_fn(|i| three.hold(i).is_some());
        let c = statics.checker(four, support).map_err(|e| Violation { rule: e.to_string() })?.with_solver(solver);
        c.check(q)
            .map_err(|f| Violation { rule: format!("{what}: not in the transition between {four} and {three}: {f}") })
    };
    for k in 1..motions.len() {
        let (a, b) = (&motions[k - 1], &motions[k]);
        let q = b.waypoints.first().expect("non-empty");
        let (four, three) = if a.stance.num_holds() == NUM_LIMBS { (a.stance, b.stance) } else { (b.stance, a.stance) };
        junction(q, four, three, &format!("junction of motions {} and {k}", k - 1))?;
    }
    // The plan ends when a hand grasps the goal hold: the last motion goes through a 3-hold stance and ends in
    // the transition into the goal stance.
    let last = motions.last().expect("non-empty");
    if last.stance.num_holds() != NUM_LIMBS - 1 {
        return fail("the last motion must go through a 3-hold stance (ending when a hand grasps the goal)");
    }
    let Some(goal) = file.goal_stance else { return fail("goal_stance is missing") };
    adjacent(last.stance, goal).map_err(|r| Violation { rule: format!("last motion -> goal stance: {r}") })?;
    let free = last.stance.free_limb().expect("3-hold");
    if goal.hold(free) != Some(problem.goal_hold) {
        return fail(format!("the goal stance {goal} does not put the free limb on goal hold {}", problem.goal_hold));
    }
    junction(last.waypoints.last().expect("non-empty"), goal, last.stance, "end of the plan")?;
    Ok(report)
}

/// docs/model.md section 5: a 4-hold and a 3-hold stance are adjacent when the 4-hold one is the 3-hold one plus a
/// hold for its free limb; a limb only releases its own hold, and a released limb grasps a different hold.
fn adjacent(a: Stance, b: Stance) -> Result<(), String> {
    let diff: Vec<usize> = (0..NUM_LIMBS).filter(|&i| a.hold(i) != b.hold(i)).collect();
    if diff.len() != 1 {
        return Err(format!("{a} and {b} differ in {} limbs, not one", diff.len()));
    }
    let i = diff[0];
    match (a.hold(i), b.hold(i)) {
        (Some(_), None) | (None, Some(_)) => Ok(()),
        _ => Err(format!("limb {i} moves from hold to hold without letting go ({a} -> {b})")),
    }
}

fn step_ok(p: &Config, q: &Config) -> Result<(), String> {
    let d = ((q.x() - p.x()).powi(2) + (q.y() - p.y()).powi(2)).sqrt();
    if d > MAX_STEP.0 {
        return Err(format!("the chassis moves {d:.5} m (at most {})", MAX_STEP.0));
    }
    for k in 2..p.0.len() {
        let da = wrap_angle(q.0[k] - p.0[k]).abs();
        if da > MAX_STEP.1 + 1e-12 {
            return Err(format!("coordinate {k} changes by {:.4} deg (at most 1)", da.to_degrees()));
        }
    }
    Ok(())
}

/// Checks that each grasp takes a different hold from the one the limb released (docs/model.md section 5).
pub fn released_limbs_grasp_other_holds(file: &PlanFile) -> Result<(), Violation> {
    let mut last_released: [Option<clamber_model::HoldId>; NUM_LIMBS] = [None; NUM_LIMBS];
    let mut stances: Vec<Stance> = file.motions.iter().map(|m| m.stance).collect();
    stances.extend(file.goal_stance);
    for w in stances.windows(2) {
        for (i, released) in last_released.iter_mut().enumerate() {
            match (w[0].hold(i), w[1].hold(i)) {
                (Some(h), None) => *released = Some(h),
                (None, Some(h)) if *released == Some(h) => {
                    return fail(format!("limb {i} grasps hold {h} again right after releasing it"));
                }
                _ => {}
            }
        }
    }
    Ok(())
}
