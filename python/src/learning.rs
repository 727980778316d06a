//! Classifiers from Python: the shipped ones and model files, their scores on labels, and the learning
//! pipeline (label, train, learn for a new robot, register).

use crate::convert::to_py;
use crate::errors;
use crate::interrupt::Interruption;
use crate::problem::Robot;
use clamber::learn::ModelFile;
use clamber::learn::dataset::DataSettings;
use clamber::learn::pipeline::{LabelOutcome, LabelRun, LabelSets, LearnSpec, Learned, ModelKind, Report, TrainSpec};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

/// A transition-feasibility classifier (docs/learning.md): a model file, shipped or trained, with the robot
/// and walls it serves.
#[pyclass(module = "clamber", frozen)]
pub struct Classifier {
    pub(crate) file: ModelFile,
}

#[pymethods]
impl Classifier {
    /// A shipped classifier by name (`shipped_classifiers()`), or a model file by path.
    #[staticmethod]
    fn load(name_or_path: PathBuf) -> PyResult<Classifier> {
        let name = name_or_path.to_string_lossy();
        let file = clamber::classifier::load_model(&name).map_err(errors::classifier)?;
        Ok(Classifier { file })
    }

    /// The classifier `plan` uses for `problem` when none is named, or None (Basic-MSP plans then).
    #[staticmethod]
    fn default_for(problem: &Bound<'_, crate::problem::Problem>) -> PyResult<Option<Classifier>> {
        let choice = clamber::classifier::default_for(&problem.get().problem).map_err(errors::classifier)?;
        choice
            .map(|c| clamber::classifier::load_model(&c.source).map(|file| Classifier { file }))
            .transpose()
            .map_err(errors::classifier)
    }

    /// Writes the model file (`.json` or `.ron`, by extension).
    fn save(&self, path: PathBuf) -> PyResult<()> {
        self.file.save(&path).map_err(errors::model_file)
    }

    /// Registers the model for its robot in the user's registry (`CLAMBER_MODELS`, else `~/.clamber/models`),
    /// where `plan` finds it by default; returns the path written.
    fn register(&self) -> PyResult<PathBuf> {
        clamber::learn::registry::register(&self.file).map_err(errors::model_file)
    }

    /// Scores the classifier on labels files (or directories of them): a dict of the pooled scores
    /// (`eps_plus`, `eps_minus`, `accuracy`, `auc`, counts), one entry per file, the time per query and the
    /// ROC curve, as `clamber eval` reports them.
    fn evaluate(&self, py: Python<'_>, labels: LabelPaths) -> PyResult<Py<PyAny>> {
        let paths = labels.0;
        let file = &self.file;
        let report = py.detach(|| -> Result<_, clamber::learn::pipeline::PipelineError> {
            let sets = LabelSets::load(&paths, true)?;
            Ok(clamber::learn::pipeline::evaluate(file, &sets))
        });
        let report = report.map_err(errors::pipeline)?;
        let d = PyDict::new(py);
        d.set_item("pooled", to_py(py, &report.pooled)?)?;
        d.set_item("per_file", to_py(py, &report.per_file)?)?;
        d.set_item("eval_ns", report.eval_ns)?;
        d.set_item("roc", to_py(py, &report.roc)?)?;
        d.set_item("warnings", report.warnings)?;
        Ok(d.into_any().unbind())
    }

    /// The name plan files record.
    #[getter]
    fn name(&self) -> &str {
        &self.file.name
    }
    /// The robot it was trained for.
    #[getter]
    fn robot(&self) -> PyResult<Robot> {
        Ok(Robot { robot: clamber::model::Robot::from_spec(self.file.robot.clone()).map_err(errors::model)? })
    }
    /// The incline it was trained on (degrees).
    #[getter]
    fn incline_deg(&self) -> f64 {
        self.file.incline_deg
    }
    /// The friction it was trained on.
    #[getter]
    fn friction(&self) -> f64 {
        self.file.friction
    }
    /// A wall-conditioned model's incline and friction ranges, or None.
    #[getter]
    fn walls(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        to_py(py, &self.file.walls)
    }
    /// A robot-conditioned model's ranges of dimensions, masses and torques, or None.
    #[getter]
    fn robots(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        to_py(py, &self.file.robots)
    }
    /// The cross-validated scores recorded at training, or None.
    #[getter]
    fn evaluation(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        to_py(py, &self.file.evaluation)
    }
    /// The command that made it.
    #[getter]
    fn provenance(&self) -> &str {
        &self.file.provenance
    }

    fn __repr__(&self) -> String {
        format!("Classifier(name={:?}, robot={:?})", self.file.name, self.file.robot.name)
    }
}

/// A `classifier` argument: a `Classifier` (its model), or a shipped classifier's name or a model file's
/// path.
pub enum ClassifierArg {
    /// A classifier in memory.
    Model(Box<ModelFile>),
    /// A name or a path.
    Named(String),
}

impl<'py> FromPyObject<'_, 'py> for ClassifierArg {
    type Error = PyErr;
    fn extract(obj: pyo3::Borrowed<'_, 'py, PyAny>) -> PyResult<ClassifierArg> {
        if let Ok(c) = obj.cast::<Classifier>() {
            return Ok(ClassifierArg::Model(Box::new(c.get().file.clone())));
        }
        match obj.extract::<PathBuf>() {
            Ok(p) => Ok(ClassifierArg::Named(p.to_string_lossy().into_owned())),
            Err(_) => Err(errors::argument("classifier", "must be a Classifier, a shipped name or a model file")),
        }
    }
}

/// One labels path or a list of them.
pub struct LabelPaths(Vec<PathBuf>);

impl<'py> FromPyObject<'_, 'py> for LabelPaths {
    type Error = PyErr;
    fn extract(obj: pyo3::Borrowed<'_, 'py, PyAny>) -> PyResult<LabelPaths> {
        if let Ok(p) = obj.extract::<PathBuf>() {
            return Ok(LabelPaths(vec![p]));
        }
        let paths: Vec<PathBuf> = obj
            .extract()
            .map_err(|_| errors::argument("labels", "must be a path or a list of paths of labels files"))?;
        if paths.is_empty() {
            return Err(errors::argument("labels", "no labels files given"));
        }
        Ok(LabelPaths(paths))
    }
}

/// The names of the shipped classifiers.
#[pyfunction]
pub fn shipped_classifiers() -> Vec<&'static str> {
    clamber::shipped::NAMES.to_vec()
}

/// The pipeline's lines, to a Python callable (or nowhere).
struct Lines(Option<Py<PyAny>>);

impl Report for Lines {
    fn say(&mut self, line: &str) {
        if let Some(cb) = &self.0 {
            // A callback that raises loses its line, not the work.
            Python::attach(|py| {
                if let Err(e) = cb.call1(py, (line,)) {
                    e.write_unraisable(py, None);
                }
            });
        }
    }
}

/// Progress of a labelling run, shared between its threads and the callback: records done, records expected.
#[derive(Default)]
struct Counts(AtomicU64, AtomicU64);

/// A tick that reports `counts` to `progress` (a callable taking `(done, expected)`) when they change.
fn count_tick(progress: Option<Py<PyAny>>, counts: Arc<Counts>) -> impl FnMut(Python<'_>) -> PyResult<bool> + Send {
    let mut last = (u64::MAX, u64::MAX);
    move |py| {
        let now = (counts.0.load(Ordering::Relaxed), counts.1.load(Ordering::Relaxed));
        match &progress {
            Some(cb) if now != last => {
                last = now;
                let answer = cb.call1(py, now)?;
                Ok(!crate::interrupt::declined(py, &answer))
            }
            _ => Ok(true),
        }
    }
}

/// `Cancelled` for a labelling that Ctrl-C interrupted.
fn stopped(interruption: Option<Interruption>, py: Python<'_>) -> PyResult<()> {
    if crate::interrupt::ctrl_c(py, interruption)? {
        return Err(errors::raise("Cancelled", "cancelled by KeyboardInterrupt; the finished blocks are kept", &[]));
    }
    Ok(())
}

/// Labels `count` random transitions of `robot` on a wall of `incline_deg` and `friction` into the JSON
/// Lines file `out` (`clamber data`): sampled with `budget` samples each. Interrupted (Ctrl-C, `time_limit`
/// seconds, `progress` returning False), the finished blocks stay in `out`'s partial file, and
/// `resume=True` continues it. `progress(done, expected)` hears of the records labelled. Returns a dict:
/// `complete`, and `written`, `positives` when complete, `timed_out` when not.
#[pyfunction]
#[pyo3(signature = (robot, count, out, seed = 1, incline_deg = 60.0, friction = 0.5, budget = None, resume = false, time_limit = None, progress = None))]
pub fn label(
    py: Python<'_>,
    robot: Robot,
    count: u64,
    out: PathBuf,
    seed: u64,
    incline_deg: f64,
    friction: f64,
    budget: Option<u64>,
    resume: bool,
    time_limit: Option<f64>,
    progress: Option<Py<PyAny>>,
) -> PyResult<Py<PyAny>> {
    let defaults = DataSettings::default();
    let settings =
        DataSettings { label_budget: budget.unwrap_or(defaults.label_budget), incline_deg, friction, ..defaults };
    let mut run = LabelRun::new(robot.robot, settings, seed, count, out);
    run.resume = resume;
    run.time_limit = seconds("time_limit", time_limit)?;
    run.check().map_err(errors::pipeline)?;
    let counts = Arc::new(Counts::default());
    let cancel = Arc::new(AtomicBool::new(false));
    let (seen, flag) = (counts.clone(), cancel.clone());
    let work = move || {
        let report = |done: u64, of: u64| {
            seen.0.store(done, Ordering::Relaxed);
            seen.1.store(of, Ordering::Relaxed);
        };
        run.run(&flag, &report, &mut Lines(None))
    };
    let (outcome, interruption) = crate::interrupt::run(py, &cancel, work, &mut count_tick(progress, counts))?;
    let outcome = outcome.map_err(errors::pipeline)?;
    stopped(interruption, py)?;
    let d = PyDict::new(py);
    match outcome {
        LabelOutcome::Complete { written, positives, .. } => {
            d.set_item("complete", true)?;
            d.set_item("written", written)?;
            d.set_item("positives", positives)?;
        }
        LabelOutcome::Stopped { timed_out } => {
            d.set_item("complete", false)?;
            d.set_item("timed_out", timed_out)?;
        }
    }
    Ok(d.into_any().unbind())
}

fn seconds(name: &str, s: Option<f64>) -> PyResult<Option<std::time::Duration>> {
    let s = crate::convert::seconds(name, s)?;
    s.map(|s| {
        std::time::Duration::try_from_secs_f64(s)
            .map_err(|_| errors::argument(name, format!("must be a positive number of seconds, got {s}")))
    })
    .transpose()
}

/// Trains a classifier on labels files (`clamber train`), k-fold cross-validated (`folds`), and returns it
/// (not saved: `save` or `register` it). `model` is `nn`, `nn-wall`, `nn-robot`, `nn-paper` or `svm`; the
/// other keywords are the training options of `clamber train`; `report` (a callable taking a line) hears
/// of the cross-validation. The interpreter is free while it trains; Ctrl-C is taken when training ends.
#[pyfunction]
#[pyo3(signature = (labels, model = "nn", seed = 1, folds = 5, max_examples = None, epochs = None, hidden = None, learning_rate = None, c = None, gamma = None, positive_weight = 1.0, search = 0, name = None, report = None))]
pub fn train(
    py: Python<'_>,
    labels: LabelPaths,
    model: &str,
    seed: u64,
    folds: usize,
    max_examples: Option<usize>,
    epochs: Option<usize>,
    hidden: Option<Vec<usize>>,
    learning_rate: Option<f64>,
    c: Option<f64>,
    gamma: Option<f64>,
    positive_weight: f64,
    search: usize,
    name: Option<String>,
    report: Option<Py<PyAny>>,
) -> PyResult<Classifier> {
    let kind = ModelKind::ALL.into_iter().find(|k| k.name() == model).ok_or_else(|| {
        let names: Vec<&str> = ModelKind::ALL.iter().map(|k| k.name()).collect();
        errors::argument("model", format!("`{model}` is none of {}", names.join(", ")))
    })?;
    if folds < 2 {
        return Err(errors::argument("folds", format!("must be at least 2, got {folds}")));
    }
    let spec = TrainSpec {
        folds,
        max_examples,
        epochs,
        hidden,
        learning_rate,
        c,
        gamma,
        positive_weight,
        search,
        name,
        provenance: "clamber (Python): train".into(),
        ..TrainSpec::new(kind, seed)
    };
    spec.check().map_err(errors::pipeline)?;
    let paths = labels.0;
    let mut lines = Lines(report);
    let trained = py.detach(|| -> Result<_, clamber::learn::pipeline::PipelineError> {
        let sets = LabelSets::load(&paths, kind == ModelKind::NnRobot)?;
        spec.train(&sets, &mut lines)
    });
    Ok(Classifier { file: trained.map_err(errors::pipeline)?.file })
}

/// From a robot to a classifier for it in one call (`clamber learn`): labels `count` transitions (resumably,
/// in `work_dir`), trains, evaluates. With `walls`, labels that many walls spread over `incline_range` and
/// `friction_range` and trains a wall-conditioned model. `register=True` registers it, so that `plan` uses
/// it for this robot by default. Ctrl-C raises `Cancelled` (the labels made so far are kept and resumed by
/// the same call); `time_limit` raises `Stopped`.
#[pyfunction]
#[pyo3(signature = (robot, work_dir, count = 100_000, seed = 1, incline_deg = 60.0, friction = 0.5, walls = None, incline_range = None, friction_range = None, budget = None, folds = 3, time_limit = None, register = false, report = None, progress = None))]
pub fn learn(
    py: Python<'_>,
    robot: Robot,
    work_dir: PathBuf,
    count: u64,
    seed: u64,
    incline_deg: f64,
    friction: f64,
    walls: Option<u64>,
    incline_range: Option<Vec<f64>>,
    friction_range: Option<Vec<f64>>,
    budget: Option<u64>,
    folds: usize,
    time_limit: Option<f64>,
    register: bool,
    report: Option<Py<PyAny>>,
    progress: Option<Py<PyAny>>,
) -> PyResult<Classifier> {
    let base = LearnSpec::new(robot.robot, work_dir);
    let spec = LearnSpec {
        count,
        seed,
        incline: incline_deg,
        friction,
        walls,
        incline_range: incline_range.unwrap_or(base.incline_range.clone()),
        friction_range: friction_range.unwrap_or(base.friction_range.clone()),
        budget: budget.unwrap_or(base.budget),
        folds,
        time_limit: seconds("time_limit", time_limit)?,
        provenance: "clamber (Python): learn".into(),
        ..base
    };
    let counts = Arc::new(Counts::default());
    let cancel = Arc::new(AtomicBool::new(false));
    let (seen, flag) = (counts.clone(), cancel.clone());
    let mut lines = Lines(report);
    let work = move || {
        let on_count = |done: u64, of: u64| {
            seen.0.store(done, Ordering::Relaxed);
            seen.1.store(of, Ordering::Relaxed);
        };
        spec.run(&flag, &on_count, &mut lines)
    };
    let (learned, interruption) = crate::interrupt::run(py, &cancel, work, &mut count_tick(progress, counts))?;
    let learned = learned.map_err(errors::pipeline)?;
    stopped(interruption, py)?;
    match learned {
        Learned::Model(file) => {
            let classifier = Classifier { file: *file };
            if register {
                classifier.register()?;
            }
            Ok(classifier)
        }
        Learned::Stopped { .. } => Err(errors::raise(
            "Stopped",
            "labelling stopped before the end (time limit or progress callback); the labels made so far are kept \
             in work_dir, and the same call resumes them",
            &[],
        )),
    }
}
