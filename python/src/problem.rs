//! Problems from Python: the robot, the terrain and the problem as immutable, dataclass-like objects (keyword
//! constructors, `replace`, `to_dict`, equality), the shipped problems, and the terrain generators.

use crate::convert::{array, merged, rows_f64, to_py};
use crate::errors;
use clamber::model::problem::{Inline, ProblemSpec, StartSpec};
use clamber::model::{CONFIG_DIM, HoldId, HoldSpec, NUM_LIMBS, RobotSpec, Stance, TerrainSpec};
use clamber::search::generate::{self, StepsOutcome, TerrainParams, WallParams};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyType};
use std::path::PathBuf;

/// A robot: its dimensions, joint limits, masses and torque limits (docs/model.md section 1). Every keyword
/// defaults to LEMUR IIb's value, so `Robot(link_mass=0.5)` is LEMUR IIb with heavier links.
#[pyclass(module = "clamber", frozen, eq, from_py_object)]
#[derive(Clone, PartialEq)]
pub struct Robot {
    pub(crate) robot: clamber::model::Robot,
}

#[pymethods]
impl Robot {
    #[new]
    #[pyo3(signature = (**fields))]
    fn new(fields: Option<&Bound<'_, PyDict>>) -> PyResult<Robot> {
        let base = clamber::shipped::robot();
        match fields {
            None => Ok(Robot { robot: base }),
            Some(f) => Robot::from_spec(merged(base.spec(), f.as_any(), "", "robot")?),
        }
    }

    /// LEMUR IIb, the robot of the paper and of the shipped problems and classifiers.
    #[staticmethod]
    fn lemur2b() -> Robot {
        Robot { robot: clamber::shipped::robot() }
    }

    /// Reads a robot file (`.ron` or `.json`).
    #[staticmethod]
    fn load(path: PathBuf) -> PyResult<Robot> {
        Ok(Robot { robot: clamber::model::Robot::load(&path).map_err(errors::model)? })
    }

    /// Writes the robot file (`.ron` or `.json`, by extension).
    fn save(&self, path: PathBuf) -> PyResult<()> {
        clamber::model::io::write_file(&path, self.robot.spec()).map_err(errors::model)
    }

    /// A copy with the given fields changed (like `dataclasses.replace`), validated.
    #[pyo3(signature = (**changes))]
    fn replace(&self, changes: Option<&Bound<'_, PyDict>>) -> PyResult<Robot> {
        match changes {
            None => Ok(self.clone()),
            Some(c) => Robot::from_spec(merged(self.robot.spec(), c.as_any(), "", "robot")?),
        }
    }

    /// The robot file's fields as a dict.
    fn to_dict(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        to_py(py, self.robot.spec())
    }

    /// The name.
    #[getter]
    fn name(&self) -> &str {
        self.robot.name()
    }
    /// Chassis radius (m).
    #[getter]
    fn chassis_radius(&self) -> f64 {
        self.robot.spec().chassis_radius
    }
    /// Hip angles on the chassis (degrees), one per limb.
    #[getter]
    fn hip_angles_deg(&self) -> [f64; NUM_LIMBS] {
        self.robot.spec().hip_angles_deg
    }
    /// Upper and lower link lengths (m).
    #[getter]
    fn link_lengths(&self) -> [f64; 2] {
        self.robot.spec().link_lengths
    }
    /// Link radius (m).
    #[getter]
    fn link_radius(&self) -> f64 {
        self.robot.spec().link_radius
    }
    /// Hip joint limits (degrees).
    #[getter]
    fn hip_limits_deg(&self) -> [f64; 2] {
        self.robot.spec().hip_limits_deg
    }
    /// Elbow joint limits (degrees).
    #[getter]
    fn elbow_limits_deg(&self) -> [f64; 2] {
        self.robot.spec().elbow_limits_deg
    }
    /// Chassis mass (kg).
    #[getter]
    fn chassis_mass(&self) -> f64 {
        self.robot.spec().chassis_mass
    }
    /// Mass of one link (kg).
    #[getter]
    fn link_mass(&self) -> f64 {
        self.robot.spec().link_mass
    }
    /// Hip and elbow torque limits (N m), or None for none.
    #[getter]
    fn torque_limits(&self) -> Option<[f64; 2]> {
        self.robot.spec().torque_limits
    }
    /// Total mass (kg).
    #[getter]
    fn total_mass(&self) -> f64 {
        self.robot.total_mass()
    }
    /// Longest reach of a limb from its hip (m).
    #[getter]
    fn max_reach(&self) -> f64 {
        self.robot.max_reach()
    }

    fn __repr__(&self) -> String {
        let s = self.robot.spec();
        format!(
            "Robot(name={:?}, chassis_radius={}, link_lengths={:?}, chassis_mass={}, link_mass={}, torque_limits={})",
            s.name,
            s.chassis_radius,
            s.link_lengths,
            s.chassis_mass,
            s.link_mass,
            s.torque_limits.map_or("None".into(), |t| format!("{t:?}"))
        )
    }
}

impl Robot {
    fn from_spec(spec: RobotSpec) -> PyResult<Robot> {
        Ok(Robot { robot: clamber::model::Robot::from_spec(spec).map_err(errors::model)? })
    }
}

/// A wall: its incline from horizontal, its friction coefficient and its holds (docs/model.md section 2).
///
/// `holds` is an array of shape `(N, 3)`, one row `[x, y, normal_deg]` per hold (m, m, degrees from the
/// wall's x axis; 90 faces up); the holds are numbered 0..N-1 unless `ids` gives their numbers.
#[pyclass(module = "clamber", frozen, eq, from_py_object)]
#[derive(Clone, PartialEq)]
pub struct Terrain {
    pub(crate) spec: TerrainSpec,
}

#[pymethods]
impl Terrain {
    #[new]
    #[pyo3(signature = (holds, incline_deg = 60.0, friction = 0.5, ids = None))]
    fn new(holds: &Bound<'_, PyAny>, incline_deg: f64, friction: f64, ids: Option<Vec<i64>>) -> PyResult<Terrain> {
        let rows = rows_f64(holds, "holds")?;
        if let Some((k, r)) = rows.iter().enumerate().find(|(_, r)| r.len() != 3) {
            return Err(errors::argument(
                "holds",
                format!("row {k} has {} columns; each is [x, y, normal_deg]", r.len()),
            ));
        }
        let ids: Vec<i64> = match ids {
            Some(ids) if ids.len() != rows.len() => {
                return Err(errors::argument("ids", format!("{} ids for {} holds", ids.len(), rows.len())));
            }
            Some(ids) => ids,
            None => (0..rows.len() as i64).collect(),
        };
        let mut specs = Vec::with_capacity(rows.len());
        for (k, (r, id)) in rows.iter().zip(ids).enumerate() {
            let id = u32::try_from(id)
                .map_err(|_| errors::argument(&format!("ids[{k}]"), format!("{id} is not in 0..2^32")))?;
            specs.push(HoldSpec { id: HoldId(id), x: r[0], y: r[1], normal_deg: r[2] });
        }
        Terrain::from_spec(TerrainSpec { incline_deg, friction, holds: specs })
    }

    /// Reads a terrain file (`.ron` or `.json`).
    #[staticmethod]
    fn load(path: PathBuf) -> PyResult<Terrain> {
        Ok(Terrain { spec: clamber::model::Terrain::load(&path).map_err(errors::model)?.spec() })
    }

    /// Writes the terrain file (`.ron` or `.json`, by extension).
    fn save(&self, path: PathBuf) -> PyResult<()> {
        clamber::model::io::write_file(&path, &self.spec).map_err(errors::model)
    }

    /// A copy with `holds`, `incline_deg`, `friction` or `ids` changed, validated.
    #[pyo3(signature = (holds = None, incline_deg = None, friction = None, ids = None))]
    fn replace(
        &self,
        py: Python<'_>,
        holds: Option<&Bound<'_, PyAny>>,
        incline_deg: Option<f64>,
        friction: Option<f64>,
        ids: Option<Vec<i64>>,
    ) -> PyResult<Terrain> {
        let own = self.holds(py)?;
        let holds = holds.cloned().unwrap_or_else(|| own.bind(py).clone());
        let ids = ids.or_else(|| (holds.len().ok() == Some(self.spec.holds.len())).then(|| self.id_list()));
        Terrain::new(&holds, incline_deg.unwrap_or(self.spec.incline_deg), friction.unwrap_or(self.spec.friction), ids)
    }

    /// The terrain file's fields as a dict.
    fn to_dict(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        to_py(py, &self.spec)
    }

    /// The holds, shape `(N, 3)`: `[x, y, normal_deg]` per row, in the order of `ids`.
    #[getter]
    fn holds(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let values: Vec<f64> = self.spec.holds.iter().flat_map(|h| [h.x, h.y, h.normal_deg]).collect();
        array(py, &values, &[self.spec.holds.len(), 3])
    }
    /// The holds' numbers, shape `(N,)`.
    #[getter]
    fn ids(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        array(py, &self.id_list(), &[self.spec.holds.len()])
    }
    /// Incline from horizontal (degrees).
    #[getter]
    fn incline_deg(&self) -> f64 {
        self.spec.incline_deg
    }
    /// Friction coefficient.
    #[getter]
    fn friction(&self) -> f64 {
        self.spec.friction
    }

    fn __len__(&self) -> usize {
        self.spec.holds.len()
    }

    fn __repr__(&self) -> String {
        format!(
            "Terrain({} holds, incline_deg={}, friction={})",
            self.spec.holds.len(),
            self.spec.incline_deg,
            self.spec.friction
        )
    }
}

impl Terrain {
    fn from_spec(spec: TerrainSpec) -> PyResult<Terrain> {
        clamber::model::Terrain::from_spec(&spec).map_err(errors::model)?;
        Ok(Terrain { spec })
    }

    fn id_list(&self) -> Vec<i64> {
        self.spec.holds.iter().map(|h| i64::from(h.id.0)).collect()
    }
}

/// A stance from Python: four hold numbers, `None` for a free limb.
pub fn stance(value: &[Option<i64>], name: &str) -> PyResult<Stance> {
    if value.len() != NUM_LIMBS {
        return Err(errors::argument(
            name,
            format!("must have {NUM_LIMBS} entries (a hold or None per limb), got {}", value.len()),
        ));
    }
    let mut holds = [None; NUM_LIMBS];
    for (k, v) in value.iter().enumerate() {
        holds[k] = match v {
            None => None,
            Some(h) => Some(
                u32::try_from(*h)
                    .map_err(|_| errors::argument(&format!("{name}[{k}]"), format!("{h} is not a hold number")))?,
            ),
        };
    }
    Ok(Stance::new(holds))
}

/// A stance for Python: a tuple of four hold numbers, `None` for a free limb.
pub type StanceTuple = (Option<u32>, Option<u32>, Option<u32>, Option<u32>);

/// A stance as a [`StanceTuple`].
pub fn stance_tuple(s: &Stance) -> StanceTuple {
    let h = s.0.map(|h| h.map(|h| h.0));
    (h[0], h[1], h[2], h[3])
}

/// A planning problem: a robot on a terrain, its start stance (four holds) and configuration, and the hold
/// to reach (docs/model.md section 4). Built from values, from a file (`Problem.load`), a shipped name
/// (`Problem.shipped`) or a generator (`random_problem`, `wall_problem`); validated completely, the start
/// configuration's feasibility included.
#[pyclass(module = "clamber", frozen, from_py_object)]
#[derive(Clone)]
pub struct Problem {
    pub(crate) problem: clamber::model::Problem,
}

#[pymethods]
impl Problem {
    #[new]
    #[pyo3(signature = (robot, terrain, start_stance, goal_hold, start_config = None, name = "problem".to_owned()))]
    fn new(
        robot: Robot,
        terrain: Terrain,
        start_stance: Vec<Option<i64>>,
        goal_hold: i64,
        start_config: Option<Vec<f64>>,
        name: String,
    ) -> PyResult<Problem> {
        let goal = u32::try_from(goal_hold)
            .map_err(|_| errors::argument("goal_hold", format!("{goal_hold} is not a hold number")))?;
        let spec = ProblemSpec {
            name,
            robot: Inline::Inline(robot.robot.spec().clone()),
            terrain: Inline::Inline(terrain.spec),
            start: StartSpec { stance: stance(&start_stance, "start_stance")?, config: start_config },
            goal_hold: HoldId(goal),
        };
        Problem::from_spec(&spec, "problem")
    }

    /// Reads a problem file (`.ron` or `.json`; robot and terrain files it names are read relative to it) and
    /// checks it completely, as `clamber plan` does. A plan file (`clamber-plan/1`) gives the problem it records.
    #[staticmethod]
    fn load(path: PathBuf) -> PyResult<Problem> {
        Ok(Problem { problem: clamber::load_problem(&path).map_err(errors::model)? })
    }

    /// A shipped problem by name (see `shipped_problems()`).
    #[staticmethod]
    fn shipped(name: &str) -> PyResult<Problem> {
        Ok(Problem { problem: clamber::shipped::problem(name).map_err(errors::model)? })
    }

    /// A problem file's path (or a plan file's, for its problem), or a shipped problem's name (as `clamber plan
    /// PROBLEM` reads its argument).
    #[staticmethod]
    fn open(name_or_path: PathBuf) -> PyResult<Problem> {
        Ok(Problem { problem: clamber::open_problem(&name_or_path).map_err(errors::model)? })
    }

    /// Builds a problem from the dict of its file (`to_dict`'s form).
    #[classmethod]
    fn from_dict(_cls: &Bound<'_, PyType>, value: &Bound<'_, PyAny>) -> PyResult<Problem> {
        let json = crate::convert::to_json(value, "problem")?;
        let spec: ProblemSpec = serde_json::from_value(json).map_err(|e| errors::argument("problem", e))?;
        Problem::from_spec(&spec, "problem")
    }

    /// Writes the problem file (`.ron` or `.json`, by extension), robot and terrain inline.
    fn save(&self, path: PathBuf) -> PyResult<()> {
        clamber::model::io::write_file(&path, &self.problem.spec()).map_err(errors::model)
    }

    /// A copy with the given fields changed (`robot`, `terrain`, `start_stance`, `start_config`, `goal_hold`,
    /// `name`), validated.
    #[pyo3(signature = (robot = None, terrain = None, start_stance = None, goal_hold = None, start_config = None, name = None))]
    fn replace(
        &self,
        robot: Option<Robot>,
        terrain: Option<Terrain>,
        start_stance: Option<Vec<Option<i64>>>,
        goal_hold: Option<i64>,
        start_config: Option<Vec<f64>>,
        name: Option<String>,
    ) -> PyResult<Problem> {
        let p = &self.problem;
        Problem::new(
            robot.unwrap_or_else(|| Robot { robot: p.robot.clone() }),
            terrain.unwrap_or_else(|| Terrain { spec: p.terrain.spec() }),
            start_stance.unwrap_or_else(|| p.start_stance.0.iter().map(|h| h.map(|h| i64::from(h.0))).collect()),
            goal_hold.unwrap_or(i64::from(p.goal_hold.0)),
            start_config.or_else(|| p.start_config.map(|c| c.0.to_vec())),
            name.unwrap_or_else(|| p.name.clone()),
        )
    }

    /// The problem file's fields as a dict (robot and terrain inline).
    fn to_dict(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        to_py(py, &self.problem.spec())
    }

    /// The name.
    #[getter]
    fn name(&self) -> &str {
        &self.problem.name
    }
    /// The robot.
    #[getter]
    fn robot(&self) -> Robot {
        Robot { robot: self.problem.robot.clone() }
    }
    /// The terrain.
    #[getter]
    fn terrain(&self) -> Terrain {
        Terrain { spec: self.problem.terrain.spec() }
    }
    /// The start stance: a hold number per limb.
    #[getter]
    fn start_stance(&self) -> StanceTuple {
        stance_tuple(&self.problem.start_stance)
    }
    /// The start configuration, shape `(11,)`: chassis `x, y, theta`, then hip and elbow angle per limb
    /// (radians); None when the problem leaves it to the planner to sample.
    #[getter]
    fn start_config(&self, py: Python<'_>) -> PyResult<Option<Py<PyAny>>> {
        self.problem.start_config.map(|c| array(py, &c.0, &[CONFIG_DIM])).transpose()
    }
    /// The hold to reach.
    #[getter]
    fn goal_hold(&self) -> u32 {
        self.problem.goal_hold.0
    }

    /// An SVG picture of the terrain, the start stance and the goal.
    fn svg(&self) -> PyResult<String> {
        clamber::render::Scene::of_problem(&self.problem).svg().map_err(crate::planning::render_error)
    }

    fn _repr_svg_(&self) -> PyResult<String> {
        self.svg()
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other.extract::<Problem>().is_ok_and(|o| o.problem.spec() == self.problem.spec())
    }

    fn __repr__(&self) -> String {
        let p = &self.problem;
        format!(
            "Problem(name={:?}, robot={:?}, holds={}, goal_hold={})",
            p.name,
            p.robot.name(),
            p.terrain.holds().len(),
            p.goal_hold.0
        )
    }
}

impl Problem {
    fn from_spec(spec: &ProblemSpec, origin: &str) -> PyResult<Problem> {
        let problem =
            clamber::model::Problem::from_spec(spec, std::path::Path::new("."), origin).map_err(errors::model)?;
        clamber::statics::validate_problem(&problem, origin).map_err(errors::model)?;
        Ok(Problem { problem })
    }
}

/// The names of the shipped problems (`Problem.shipped(name)`).
#[pyfunction]
pub fn shipped_problems() -> Vec<&'static str> {
    clamber::shipped::PROBLEMS.to_vec()
}

/// A random problem (`clamber terrain`): `holds` holds over a `width` x `height` region above the start, at
/// least `min_spacing` apart (keywords of the generator's parameters: holds, width, height, min_spacing,
/// normal_spread_deg, incline_deg, friction, ladder_rung). With `steps`, the first seed from `seed` on (of
/// `tries`) whose terrain has a hold first graspable after exactly that many motions, that hold the goal;
/// `time_limit` caps that search in seconds (`Stopped` when it runs out).
#[pyfunction]
#[pyo3(signature = (seed = 1, robot = None, name = None, steps = None, tries = 20, budget = 2000, time_limit = None, **params))]
pub fn random_problem(
    py: Python<'_>,
    seed: u64,
    robot: Option<Robot>,
    name: Option<String>,
    steps: Option<u32>,
    tries: u64,
    budget: u64,
    time_limit: Option<f64>,
    params: Option<&Bound<'_, PyDict>>,
) -> PyResult<Problem> {
    let p: TerrainParams = match params {
        Some(d) => merged(&TerrainParams::default(), d.as_any(), "", "params")?,
        None => TerrainParams::default(),
    };
    if let Err((field, rule, value)) = p.check() {
        return Err(errors::argument(field, format!("must be {rule}, got {value}")));
    }
    let robot = robot.map_or_else(clamber::shipped::robot, |r| r.robot);
    let name = name.unwrap_or_else(|| format!("random-{seed}"));
    let problem = match steps {
        None => py.detach(|| generate::random_problem(&robot, &p, seed, &name)),
        Some(s) => {
            if !((2..=1000).contains(&s) && s % 2 == 0) {
                return Err(errors::argument("steps", format!("must be an even number in 2..=1000, got {s}")));
            }
            if !(1..=1_000_000_000).contains(&budget) {
                return Err(errors::argument("budget", format!("must be in 1..=1000000000 samples, got {budget}")));
            }
            let limit = crate::convert::seconds("time_limit", time_limit)?;
            let seeds = seed..seed.saturating_add(tries);
            let outcome = py.detach(|| {
                let deadline = limit.map(|t| std::time::Instant::now() + std::time::Duration::from_secs_f64(t));
                generate::problem_with_steps_until(&robot, &p, s, budget, seeds, &name, deadline, &mut |_, _| ())
            });
            match outcome {
                StepsOutcome::Found { problem, .. } => Some(*problem),
                StepsOutcome::NoSeed => None,
                StepsOutcome::TimedOut { seed: at } => {
                    return Err(errors::raise(
                        "Stopped",
                        format!(
                            "the time limit ({} s, time_limit) ran out while searching the step counts of seed {at}",
                            time_limit.unwrap_or_default()
                        ),
                        &[],
                    ));
                }
            }
        }
    };
    problem.map(|problem| Problem { problem }).ok_or_else(|| {
        errors::raise("GenerationError", "no problem could be made from these parameters and seeds", &[])
    })
}

/// A tall wall (`clamber terrain --wall`): random holds at `density` per square metre over a `width` x
/// `height` wall above the start, at least `min_spacing` apart, and with `route_rung` a guaranteed
/// two-column route; the goal is the highest hold (keywords: width, height, density, min_spacing,
/// normal_spread_deg, incline_deg, friction, route_rung, and gap: a (from, to) band of heights without holds).
#[pyfunction]
#[pyo3(signature = (seed = 1, robot = None, name = None, **params))]
pub fn wall_problem(
    seed: u64,
    robot: Option<Robot>,
    name: Option<String>,
    params: Option<&Bound<'_, PyDict>>,
) -> PyResult<Problem> {
    let p: WallParams = match params {
        Some(d) => merged(&WallParams::default(), d.as_any(), "", "params")?,
        None => WallParams::default(),
    };
    if let Err((field, rule, value)) = p.check() {
        return Err(errors::argument(field, format!("must be {rule}, got {value}")));
    }
    let robot = robot.map_or_else(clamber::shipped::robot, |r| r.robot);
    let name = name.unwrap_or_else(|| format!("wall-{}m-{seed}", p.height));
    clamber::search::generate::wall_problem(&robot, &p, seed, &name)
        .map(|problem| Problem { problem })
        .ok_or_else(|| errors::raise("GenerationError", "no wall could be made from these parameters", &[]))
}
