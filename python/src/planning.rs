//! Planning from Python: `plan` (what `clamber plan` does, with every planner and the same default choice),
//! and its result, `Plan`: status, counters, motions as NumPy arrays, files, verification and rendering.

use crate::convert::{array, merged, to_py};
use crate::errors;
use crate::learning::ClassifierArg;
use crate::problem::{Problem, StanceTuple, stance_tuple};
use clamber::model::{CONFIG_DIM, NUM_LIMBS};
use clamber::prm::Termination;
use clamber::search::{MspSettings, PlanFile, PlanFileStatus, PlanResult, PlannerKind, Posterior};
use clamber::{PlanJob, PlanOptions};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

/// How often a progress callback hears of a run at the least.
const PROGRESS_EVERY: Duration = Duration::from_millis(200);

/// The problem argument: a `Problem`, or a file path or shipped name (as `clamber plan` reads it).
fn problem_of(obj: &Bound<'_, PyAny>) -> PyResult<clamber::model::Problem> {
    if let Ok(p) = obj.cast::<Problem>() {
        return Ok(p.get().problem.clone());
    }
    match obj.extract::<PathBuf>() {
        Ok(path) => clamber::open_problem(&path).map_err(errors::model),
        Err(_) => {
            Err(errors::argument("problem", "must be a Problem, a problem file's path or a shipped problem's name"))
        }
    }
}

/// Plans `problem` as `clamber plan` does, and returns the `Plan` (found or not: see its `status`).
///
/// `planner` is `route-msp` (the default), `fuzzy-msp`, `pruned-msp` or `basic-msp`; `classifier` is None
/// (the default choice for the robot and wall), a shipped classifier's name, a model file's path or a
/// `Classifier`; `posterior` is `binary` or `calibrated`; `time_limit` caps the run in seconds; `anytime`
/// plans again with other seeds up to that many times, keeping the shortest plan; `settings` changes
/// planner budgets by name (the keys of `default_settings()`). The interpreter is free while the plan runs;
/// `progress`, if given, is called about every 0.2 s and at every anytime improvement with a dict
/// (`elapsed_s`, `plans`, `best_motions`, and `height_m` and `climb_motions` of the best partial climb so far,
/// None before there is one), and cancels the run by returning False. Ctrl-C cancels it too,
/// and raises `Cancelled` (a KeyboardInterrupt) whose `plan` is the cancelled run's.
#[pyfunction]
#[pyo3(signature = (problem, planner = "route-msp", classifier = None, posterior = "binary", seed = 1, time_limit = None, anytime = None, settings = None, progress = None))]
pub fn plan(
    py: Python<'_>,
    problem: &Bound<'_, PyAny>,
    planner: &str,
    classifier: Option<ClassifierArg>,
    posterior: &str,
    seed: u64,
    time_limit: Option<f64>,
    anytime: Option<usize>,
    settings: Option<&Bound<'_, PyDict>>,
    progress: Option<Py<PyAny>>,
) -> PyResult<Plan> {
    let problem = problem_of(problem)?;
    let kind: PlannerKind = planner.parse().map_err(|_| {
        let names: Vec<&str> = PlannerKind::ALL.iter().map(|k| k.name()).collect();
        errors::argument("planner", format!("`{planner}` is none of {}", names.join(", ")))
    })?;
    let posterior: Posterior = posterior.parse().map_err(|_| {
        let names: Vec<&str> = Posterior::ALL.iter().map(|p| p.name()).collect();
        errors::argument("posterior", format!("`{posterior}` is none of {}", names.join(", ")))
    })?;
    let mut msp = match settings {
        Some(d) => merged(&MspSettings::default(), d.as_any(), "", "settings")?,
        None => MspSettings::default(),
    };
    if let Some(t) = crate::convert::seconds("time_limit", time_limit)? {
        msp.wall_clock_s = Some(t);
    }
    msp.validate().map_err(|e| errors::settings(&e))?;
    if let Some(n) = anytime.filter(|&n| n == 0 || n > 100_000) {
        return Err(errors::argument("anytime", format!("must be in 1..=100000 runs, got {n}")));
    }
    let mut options = PlanOptions { planner: kind, classifier: None, posterior, seed, settings: msp, anytime };
    let mut known = Vec::new();
    let job = match classifier {
        None => PlanJob::new(&problem, &options),
        Some(ClassifierArg::Model(model)) => {
            known.push(model.name.clone());
            PlanJob::with_model(&problem, &options, &model, &model.name)
        }
        Some(ClassifierArg::Named(name)) => {
            options.classifier = Some(name);
            PlanJob::new(&problem, &options)
        }
    }
    .map_err(errors::run)?;
    run_job(py, job, problem, progress, known)
}

/// Why a run has no plan, as `Plan.reason` says it: the library's reason (a budget, or `no route: ...`), and
/// `cancelled` for a cancelled run.
fn reason_of(r: &PlanResult) -> Option<String> {
    match r.status {
        clamber::search::PlanStatus::NotFound(clamber::prm::Exhausted::Cancelled) => Some("cancelled".into()),
        _ => r.reason(),
    }
}

/// Runs `job` off the interpreter, with Ctrl-C and the progress callback watched.
fn run_job(
    py: Python<'_>,
    job: PlanJob,
    problem: clamber::model::Problem,
    progress: Option<Py<PyAny>>,
    known: Vec<String>,
) -> PyResult<Plan> {
    let cancel = Arc::new(AtomicBool::new(false));
    let climbed = Arc::new(clamber::prm::ClimbProgress::default());
    let stop = Termination::never().or_cancel(cancel.clone()).with_progress(climbed.clone());
    let (improved, improvements) = std::sync::mpsc::channel::<usize>();
    let t0 = Instant::now();
    let (mut plans, mut best, mut last) = (0usize, None::<usize>, Instant::now());
    let mut tick = move |py: Python<'_>| -> PyResult<bool> {
        let mut news = false;
        while let Ok(n) = improvements.try_recv() {
            plans += 1;
            best = Some(best.map_or(n, |b: usize| b.min(n)));
            news = true;
        }
        let Some(callback) = &progress else { return Ok(true) };
        if !news && last.elapsed() < PROGRESS_EVERY {
            return Ok(true);
        }
        last = Instant::now();
        let event = PyDict::new(py);
        event.set_item("elapsed_s", t0.elapsed().as_secs_f64())?;
        event.set_item("plans", plans)?;
        event.set_item("best_motions", best)?;
        event.set_item("height_m", climbed.height())?;
        event.set_item("climb_motions", climbed.height().map(|_| climbed.motions()))?;
        let answer = callback.call1(py, (event,))?;
        Ok(!crate::interrupt::declined(py, &answer))
    };
    let notes = job.notes.clone();
    let work = move || {
        let mut on_plan = |r: &PlanResult| {
            let _ = improved.send(r.motions.len());
        };
        job.run(&problem, &stop, Some(&mut on_plan))
    };
    let (planned, interruption) = crate::interrupt::run(py, &cancel, work, &mut tick)?;
    let planned = planned.map_err(errors::plan)?;
    let reason = reason_of(&planned.result);
    let plan = Plan { file: planned.file, reason, notes, known };
    if crate::interrupt::ctrl_c(py, interruption)? {
        let plan = Py::new(py, plan)?.into_any();
        return Err(errors::raise_with("Cancelled", "planning cancelled by KeyboardInterrupt", "plan", plan));
    }
    Ok(plan)
}

/// One one-step motion of a plan: the stance it goes through and its waypoints.
#[pyclass(module = "clamber", frozen)]
pub struct Motion {
    motion: clamber::search::Motion,
}

#[pymethods]
impl Motion {
    /// The stance the motion goes through: a hold number per limb, None for the free limb.
    #[getter]
    fn stance(&self) -> StanceTuple {
        stance_tuple(&self.motion.stance)
    }
    /// The waypoints, shape `(k, 11)`: chassis `x, y, theta`, then hip and elbow angle per limb (radians).
    #[getter]
    fn waypoints(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let values: Vec<f64> = self.motion.waypoints.iter().flat_map(|c| c.0).collect();
        array(py, &values, &[self.motion.waypoints.len(), CONFIG_DIM])
    }
    fn __len__(&self) -> usize {
        self.motion.waypoints.len()
    }
    fn __repr__(&self) -> String {
        format!("Motion(stance={:?}, {} waypoints)", self.stance(), self.motion.waypoints.len())
    }
}

/// A planning run's result, as its plan file (`clamber-plan/1`) records it: the problem, the planner, the
/// status, the motions and the counters.
#[pyclass(module = "clamber", frozen)]
pub struct Plan {
    pub(crate) file: PlanFile,
    reason: Option<String>,
    notes: Vec<String>,
    known: Vec<String>,
}

#[pymethods]
impl Plan {
    /// Reads a plan file (strictly: a field the format does not define is an error).
    #[staticmethod]
    fn load(path: PathBuf) -> PyResult<Plan> {
        let file = PlanFile::load_strict(&path).map_err(errors::plan_file)?;
        let reason = match file.status {
            PlanFileStatus::Cancelled => Some("cancelled".into()),
            _ => file.reason_message(),
        };
        Ok(Plan { file, reason, notes: Vec::new(), known: Vec::new() })
    }

    /// Writes the plan file (JSON), atomically; `times=False` leaves the measured times out, so that the same
    /// problem, settings and seed give the same file byte for byte.
    #[pyo3(signature = (path, times = true))]
    fn save(&self, path: PathBuf, times: bool) -> PyResult<()> {
        self.file.save(&path, times).map_err(errors::plan_file)
    }

    /// The plan file's text (JSON).
    #[pyo3(signature = (times = true))]
    fn to_json(&self, times: bool) -> String {
        self.file.to_json(times)
    }

    /// The plan file as a dict.
    fn to_dict(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        to_py(py, &self.file)
    }

    /// `found`, `not_found` or `cancelled`.
    #[getter]
    fn status(&self) -> String {
        self.file.status.to_string()
    }
    /// Whether a plan was found.
    #[getter]
    fn found(&self) -> bool {
        self.file.status == PlanFileStatus::Found
    }
    /// Why no plan was found (a budget that ran out, never a proof that none exists), `cancelled` for a
    /// cancelled run; None for a found plan, or a file written before plan files recorded their reason.
    #[getter]
    fn reason(&self) -> Option<String> {
        self.reason.clone()
    }
    /// Of a plan not found: the highest climb the run made, as a dict (`motions`, `stance`, `highest`,
    /// `height`), a valid prefix of a plan that `verify` checks; else None.
    #[getter]
    fn partial(&self, py: Python<'_>) -> PyResult<Option<Py<PyAny>>> {
        self.file.partial.as_ref().map(|p| to_py(py, p)).transpose()
    }
    /// Of a plan not found on a wall without a route from the start to the goal: the diagnosis, as a dict
    /// (`span`, `reached`, `highest`, `height`, `goal`, `goal_height`, `gap`); else None.
    #[getter]
    fn no_route(&self, py: Python<'_>) -> PyResult<Option<Py<PyAny>>> {
        self.file.no_route.as_ref().map(|n| to_py(py, n)).transpose()
    }
    /// What the run's choices were (the classifier for other physics, Basic-MSP for want of a classifier).
    #[getter]
    fn notes(&self) -> Vec<String> {
        self.notes.clone()
    }
    /// The planner's name.
    #[getter]
    fn planner(&self) -> &str {
        &self.file.planner.name
    }
    /// The classifier's name, or None (Basic-MSP).
    #[getter]
    fn classifier(&self) -> Option<String> {
        self.file.planner.classifier.clone()
    }
    /// The seed.
    #[getter]
    fn seed(&self) -> u64 {
        self.file.planner.seed
    }
    /// The planner's settings as recorded (`default_settings()`'s keys).
    #[getter]
    fn settings(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        to_py(py, &self.file.planner.settings.msp)
    }
    /// The counters and phase times (docs/formats.md, `stats`).
    #[getter]
    fn stats(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        to_py(py, &self.file.stats)
    }
    /// The problem the plan solves.
    #[getter]
    fn problem(&self) -> PyResult<Problem> {
        let problem = clamber::model::Problem::from_spec(&self.file.problem, std::path::Path::new("."), "plan.problem")
            .map_err(errors::model)?;
        Ok(Problem { problem })
    }
    /// The motions.
    #[getter]
    fn motions(&self) -> Vec<Motion> {
        self.file.motions.iter().map(|m| Motion { motion: m.clone() }).collect()
    }
    /// The stance of each motion, shape `(motions, 4)`: hold numbers, -1 for the free limb.
    #[getter]
    fn stances(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let motions = &self.file.motions;
        let values: Vec<i64> =
            motions.iter().flat_map(|m| m.stance.0.map(|h| h.map_or(-1, |h| i64::from(h.0)))).collect();
        array(py, &values, &[motions.len(), NUM_LIMBS])
    }
    /// Every waypoint of the plan in order, shape `(waypoints, 11)` (consecutive motions share their junction
    /// configuration, which appears at the end of one and the start of the next).
    #[getter]
    fn configurations(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let values: Vec<f64> = self.file.motions.iter().flat_map(|m| m.waypoints.iter().flat_map(|c| c.0)).collect();
        array(py, &values, &[values.len() / CONFIG_DIM, CONFIG_DIM])
    }
    /// The configuration at the end of each motion, shape `(motions, 11)`: where the robot stands after it.
    #[getter]
    fn ends(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let values: Vec<f64> = self.file.motions.iter().filter_map(|m| m.waypoints.last()).flat_map(|c| c.0).collect();
        array(py, &values, &[values.len() / CONFIG_DIM, CONFIG_DIM])
    }
    /// The 4-hold stance reached by grasping the goal hold, or None.
    #[getter]
    fn goal_stance(&self) -> Option<StanceTuple> {
        self.file.goal_stance.as_ref().map(stance_tuple)
    }

    /// Checks the plan against every rule of the model, as `clamber verify` does: against the problem it
    /// embeds, or against `problem`. Returns `{"motions": n, "waypoints": k}`; raises `VerificationError`
    /// (its `rule` names the broken rule in a word, `motion` the motion) for an invalid plan. `classifiers`
    /// names classifiers (names or files) that this machine should know besides the shipped and registered
    /// ones; `reference=True` decides equilibrium with the reference solver.
    #[pyo3(signature = (problem = None, classifiers = Vec::new(), reference = false))]
    fn verify(
        &self,
        py: Python<'_>,
        problem: Option<&Bound<'_, Problem>>,
        classifiers: Vec<PathBuf>,
        reference: bool,
    ) -> PyResult<Py<PyAny>> {
        use clamber::statics::EquilibriumSolver;
        let solver = if reference { EquilibriumSolver::Reference } else { EquilibriumSolver::Fast };
        let mut known = self.known.clone();
        for c in classifiers {
            known.push(match c.is_file() {
                true => clamber::learn::ModelFile::load(&c).map_err(errors::model_file)?.name,
                false => c.to_string_lossy().into_owned(),
            });
        }
        let original = problem.map(|p| p.get().problem.clone());
        let file = &self.file;
        let result = py.detach(|| {
            match &original {
                Some(p) => {
                    clamber::verify::check_record(file).and_then(|()| clamber::verify::verify_against(file, p, solver))
                }
                None => clamber::verify::verify(file, solver),
            }
            .and_then(|r| clamber::verify::check_classifier(file, &known).map(|()| r))
        });
        match result {
            Ok(r) => {
                let d = PyDict::new(py);
                d.set_item("motions", r.motions)?;
                d.set_item("waypoints", r.waypoints)?;
                d.set_item("partial", r.partial)?;
                Ok(d.into_any().unbind())
            }
            Err(v) => Err(errors::violation(&v)),
        }
    }

    /// Replans from motion `at` (motions `0..at` done) on the wall with the holds of `without` gone and those
    /// of `moved` (`{hold: (x, y)}`) at their true positions, as `clamber replan` does: with this plan's
    /// planner, classifier and settings, reusing its motions that are still valid. The new plan's problem is
    /// the changed wall starting where the robot stands; its `notes` say how it was made. `classifier` (a
    /// `Classifier`, a shipped name or a model file) replaces the one the plan records, which is needed for a
    /// plan made with a classifier that is neither shipped nor registered. `repair_max_effort_s` replaces the
    /// plan's cap on a detour's effort (seconds of the work model), past which the planner plans past the change
    /// and rejoins the plan from there (a long climb) or plans the rest again. Ctrl-C raises `Cancelled`.
    #[pyo3(signature = (at, without = Vec::new(), moved = None, seed = None, time_limit = None, classifier = None, repair_max_effort_s = None))]
    fn replan(
        &self,
        py: Python<'_>,
        at: usize,
        without: Vec<u32>,
        moved: Option<std::collections::BTreeMap<u32, (f64, f64)>>,
        seed: Option<u64>,
        time_limit: Option<f64>,
        classifier: Option<ClassifierArg>,
        repair_max_effort_s: Option<f64>,
    ) -> PyResult<Plan> {
        use clamber::replan::{ReplanFileError, ReplanOptions};
        use clamber::search::{ReplanError, WallChange};
        let time_limit = crate::convert::seconds("time_limit", time_limit)?;
        let repair_max_effort_s = crate::convert::seconds("repair_max_effort_s", repair_max_effort_s)?;
        let moved: Vec<_> = moved
            .unwrap_or_default()
            .into_iter()
            .map(|(h, (x, y))| (clamber::model::HoldId(h), clamber::model::Vector2::new(x, y)))
            .collect();
        if let Some((h, _)) = moved.iter().find(|(_, p)| !(p.x.is_finite() && p.y.is_finite())) {
            return Err(errors::argument("moved", format!("hold {}: the position must be finite", h.0)));
        }
        let change = WallChange { removed: without.into_iter().map(clamber::model::HoldId).collect(), moved };
        let cancel = Arc::new(AtomicBool::new(false));
        let stop = Termination::never().or_cancel(cancel.clone());
        let (by_name, model) = match classifier {
            None => (None, None),
            Some(ClassifierArg::Named(name)) => (Some(name), None),
            Some(ClassifierArg::Model(model)) => {
                let name = model.name.clone();
                (None, Some((*model, name)))
            }
        };
        let mut known = self.known.clone();
        known.extend(model.as_ref().map(|(_, name)| name.clone()));
        let options =
            ReplanOptions { at, change, seed, time_limit, repair_max_effort_s, classifier: by_name, model, stop };
        let file = self.file.clone();
        let work = move || clamber::replan::replan_file(&file, &options);
        let (replanned, interruption) = crate::interrupt::run(py, &cancel, work, &mut |_| Ok(true))?;
        let r = replanned.map_err(|e| match e {
            ReplanFileError::Problem(m) => errors::model(m),
            ReplanFileError::Run(r) => errors::run(r),
            ReplanFileError::Replan(ReplanError::Plan(p)) => errors::plan(p),
            ReplanFileError::Replan(ReplanError::Terrain(m)) => errors::model(m),
            e @ ReplanFileError::NotFound(_) => errors::argument("plan", e),
            ReplanFileError::Replan(e) => {
                let field = match e {
                    ReplanError::PastTheEnd { .. } | ReplanError::NoPlan => "at",
                    ReplanError::Contradictory { .. } => "moved",
                    _ => "without",
                };
                errors::argument(field, e)
            }
        })?;
        let reason = reason_of(&r.planned.result);
        let rejoining =
            r.how.rejoined_at().map(|m| format!(" (joining the plan at its motion {m})")).unwrap_or_default();
        let note = format!("replanned from motion {at}: {}{rejoining}, {} motions reused", r.how.name(), r.reused);
        let plan = Plan { file: r.planned.file, reason, notes: vec![note], known };
        if crate::interrupt::ctrl_c(py, interruption)? {
            let plan = Py::new(py, plan)?.into_any();
            return Err(errors::raise_with("Cancelled", "replanning cancelled by KeyboardInterrupt", "plan", plan));
        }
        Ok(plan)
    }

    /// An SVG picture of the plan: the terrain, holds, goal and the robot at each stance.
    fn svg(&self) -> PyResult<String> {
        self.scene()?.svg().map_err(render_error)
    }
    /// An animated SVG of the motion, `seconds` long.
    #[pyo3(signature = (seconds = 20.0))]
    fn animation(&self, seconds: f64) -> PyResult<String> {
        Ok(self.scene()?.animation(seconds).map_err(render_error)?.0)
    }
    /// The interactive player: one self-contained HTML page that works offline.
    fn html(&self) -> PyResult<String> {
        Ok(self.scene()?.html())
    }
    /// Writes the picture (`.svg`) or the player (`.html`) to `path`, by its extension.
    fn render(&self, path: PathBuf) -> PyResult<()> {
        let text = match path.extension().and_then(|e| e.to_str()) {
            Some("svg") => self.svg()?,
            Some("html") | Some("htm") => self.html()?,
            _ => return Err(errors::argument("path", format!("{}: give a .svg or .html file", path.display()))),
        };
        clamber::model::io::write_atomic(&path, text.as_bytes()).map_err(errors::model)
    }
    /// The player inside a notebook (Jupyter shows this for a plan): the page in an iframe.
    fn _repr_html_(&self) -> PyResult<String> {
        let page = self.html()?;
        let escaped = page.replace('&', "&amp;").replace('"', "&quot;");
        Ok(format!(
            "<iframe srcdoc=\"{escaped}\" style=\"width: 100%; height: 640px; border: 0\" \
             title=\"clamber plan player\"></iframe>"
        ))
    }

    fn __len__(&self) -> usize {
        self.file.motions.len()
    }

    fn __repr__(&self) -> String {
        format!(
            "Plan(status={:?}, planner={:?}, classifier={}, motions={})",
            self.status(),
            self.file.planner.name,
            self.file.planner.classifier.as_ref().map_or("None".into(), |c| format!("{c:?}")),
            self.file.motions.len()
        )
    }
}

impl Plan {
    fn scene(&self) -> PyResult<clamber::render::Scene> {
        clamber::render::Scene::of_plan(&self.file, "plan").map_err(errors::model)
    }
}

/// A picture that cannot be drawn.
pub fn render_error(e: clamber::render::RenderError) -> PyErr {
    errors::raise("RenderError", e.to_string(), &[])
}

/// The planner settings `plan` uses unless told otherwise, by name (its `settings` keys).
#[pyfunction]
pub fn default_settings(py: Python<'_>) -> PyResult<Py<PyAny>> {
    to_py(py, &MspSettings::default())
}

/// The planners' names (`plan`'s `planner`).
#[pyfunction]
pub fn planners() -> Vec<&'static str> {
    PlannerKind::ALL.iter().map(|k| k.name()).collect()
}
