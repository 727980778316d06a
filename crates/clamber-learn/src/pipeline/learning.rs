//! From a robot to a registered classifier in one call: labels (made once, resumed when a run was
//! interrupted, reused when complete), clamber's network cross-validated and fitted, the model registered
//! (`crate::registry`), which `clamber plan` then uses for that robot.

use super::label_sets::LabelSets;
use super::labelling::{LabelOutcome, LabelRun, partial_path};
use super::sweeps::{Sweep, SweepKind, wall_file, wall_ranges};
use super::training::{ModelKind, TrainSpec};
use super::{PipelineError, Report};
use crate::dataset::{DataSettings, sweep};
use crate::{Encoder, ModelFile};
use clamber_model::Robot;
use clamber_model::io::OnExisting;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

/// What `clamber learn` does.
#[derive(Debug, Clone, PartialEq)]
pub struct LearnSpec {
    /// The robot.
    pub robot: Robot,
    /// Labels to make (over all walls of a sweep).
    pub count: u64,
    /// Seed of the labelling run and of training.
    pub seed: u64,
    /// The wall's incline (degrees), without `walls`.
    pub incline: f64,
    /// The wall's friction, without `walls`.
    pub friction: f64,
    /// A wall-conditioned classifier over this many walls of `incline_range x friction_range`.
    pub walls: Option<u64>,
    /// With `walls`: the inclines, `LOW,HIGH` (degrees).
    pub incline_range: Vec<f64>,
    /// With `walls`: the frictions, `LOW,HIGH`.
    pub friction_range: Vec<f64>,
    /// Samples per label.
    pub budget: u64,
    /// Cross-validation folds (at least 2: the accuracies Fuzzy-MSP's posterior uses).
    pub folds: usize,
    /// Stop labelling after this long; the same spec resumes.
    pub time_limit: Option<Duration>,
    /// Where the labels are kept.
    pub work_dir: PathBuf,
    /// The command that made the model, stored in its file.
    pub provenance: String,
}

/// How a learning run ended.
#[derive(Debug, Clone)]
pub enum Learned {
    /// The model, trained and checked (not yet written or registered).
    Model(Box<ModelFile>),
    /// Labelling stopped before the end (cancelled or out of time); the same spec resumes it.
    Stopped {
        /// Out of time (not cancelled).
        timed_out: bool,
    },
}

impl LearnSpec {
    /// A spec with `clamber learn`'s defaults for `robot`, keeping its labels in `work_dir`.
    pub fn new(robot: Robot, work_dir: PathBuf) -> LearnSpec {
        LearnSpec {
            robot,
            count: 100_000,
            seed: 1,
            incline: 60.0,
            friction: 0.5,
            walls: None,
            incline_range: sweep::DEFAULT_INCLINES.to_vec(),
            friction_range: sweep::DEFAULT_FRICTIONS.to_vec(),
            budget: DataSettings::default().label_budget,
            folds: 3,
            time_limit: None,
            work_dir,
            provenance: String::new(),
        }
    }

    /// The labels file (or, with `walls`, directory) of this spec in the work directory.
    pub fn labels_path(&self) -> PathBuf {
        let key = crate::registry::robot_key(self.robot.spec());
        let (n, s, b) = (self.count, self.seed, self.budget);
        self.work_dir.join(match self.walls {
            None => format!("labels-{key}-n{n}-s{s}-{:.1}deg-mu{:.2}-b{b}.jsonl", self.incline, self.friction),
            Some(w) => format!(
                "labels-{key}-n{n}-s{s}-walls{w}-{}-{}deg-mu{}-{}-b{b}",
                self.incline_range[0], self.incline_range[1], self.friction_range[0], self.friction_range[1]
            ),
        })
    }

    fn labels_complete(&self) -> bool {
        let labels = self.labels_path();
        match self.walls {
            None => labels.is_file(),
            Some(n) => (0..n).all(|k| {
                let f = wall_file(&labels, k);
                f.is_file() && !partial_path(&f).exists()
            }),
        }
    }

    /// Labels (resumably), then trains: the model, or where labelling stopped.
    pub fn run(
        &self,
        cancel: &Arc<AtomicBool>,
        progress: &(dyn Fn(u64, u64) + Sync),
        report: &mut dyn Report,
    ) -> Result<Learned, PipelineError> {
        let t0 = Instant::now();
        Encoder::new(&self.robot).map_err(|e| PipelineError::Options(e.to_string()))?;
        if let Some(n) = self.walls
            && !(1..=10_000).contains(&n)
        {
            return Err(PipelineError::Options(format!("--walls must be in 1..=10000, got {n}")));
        }
        if self.folds < 2 {
            return Err(PipelineError::Options(format!("--folds must be at least 2, got {}", self.folds)));
        }
        let (inclines, frictions) = wall_ranges(&self.incline_range, &self.friction_range)?;
        std::fs::create_dir_all(&self.work_dir)
            .map_err(|e| PipelineError::Options(format!("{}: {e}", self.work_dir.display())))?;
        let labels = self.labels_path();
        // 1. Labels: made once, resumed when a run was interrupted, reused when complete.
        let t_label = Instant::now();
        if self.labels_complete() {
            report.say(&format!("1/3 labels: reusing {}", labels.display()));
        } else {
            report.say(&format!("1/3 labels: {} transitions -> {}", self.count, labels.display()));
            let settings = DataSettings {
                label_budget: self.budget,
                incline_deg: self.incline,
                friction: self.friction,
                ..DataSettings::default()
            };
            let mut run = LabelRun::new(self.robot.clone(), settings, self.seed, self.count, labels.clone());
            run.time_limit = self.time_limit;
            run.on_existing = OnExisting::Keep;
            let outcome = match self.walls {
                None => {
                    run.settings.block_size = super::labelling::default_block_size(self.count);
                    run.resume = partial_path(&labels).is_file();
                    run.run(cancel, progress, report)?
                }
                Some(n) => {
                    // The count is the whole budget: spread over the walls.
                    run.count = self.count.div_ceil(n);
                    run.settings.block_size = super::labelling::default_block_size(run.count);
                    run.resume = labels.is_dir();
                    let kind = SweepKind::Walls { inclines, frictions };
                    Sweep { kind, n, index: None, run }.run(cancel, progress, report)?
                }
            };
            if let LabelOutcome::Stopped { timed_out } = outcome
                && !self.labels_complete()
            {
                report.say("labelling stopped before the end; run the same `clamber learn` command to resume it");
                return Ok(Learned::Stopped { timed_out });
            }
        }
        let label_s = t_label.elapsed().as_secs_f64();
        // 2. Train: clamber's network, cross-validated, then fitted on everything.
        let sets = LabelSets::load(std::slice::from_ref(&labels), false)?;
        let slug: String = (self.robot.name().chars())
            .map(|c| if c.is_ascii_alphanumeric() { c.to_ascii_lowercase() } else { '-' })
            .collect();
        let wall = self.walls.is_some();
        let spec = TrainSpec {
            folds: self.folds,
            name: Some(format!("nn-{}{}", if wall { "wall-" } else { "" }, slug.trim_matches('-'))),
            walls: wall.then(|| (self.incline_range.clone(), self.friction_range.clone())),
            provenance: self.provenance.clone(),
            ..TrainSpec::new(if wall { ModelKind::NnWall } else { ModelKind::Nn }, self.seed)
        };
        let t_train = Instant::now();
        report.say(&format!(
            "2/3 training: {}-fold cross-validation, then the final fit, on {} examples",
            self.folds,
            sets.x.len()
        ));
        let trained = spec.train(&sets, &mut Quieter(report))?;
        let train_s = t_train.elapsed().as_secs_f64();
        let file = trained.file;
        let ev = file.evaluation.clone().expect("cross-validated");
        report.say(&format!(
            "3/3 model `{}`: eps+ {:.2}%, eps- {:.2}%, accuracy {:.2}%, AUC {:.4} ({}-fold), {:.2} us per query",
            file.name,
            100.0 * ev.pooled.eps_plus,
            100.0 * ev.pooled.eps_minus,
            100.0 * ev.pooled.accuracy,
            ev.pooled.auc,
            self.folds,
            ev.eval_ns / 1000.0
        ));
        report.say(&format!(
            "trained in {:.1} s so far (labelling {label_s:.1} s, training {train_s:.1} s)",
            t0.elapsed().as_secs_f64()
        ));
        Ok(Learned::Model(Box::new(file)))
    }
}

/// A report that passes on the long steps but not the lines (the cross-validation table of `clamber train`
/// is not `clamber learn`'s).
struct Quieter<'a>(&'a mut dyn Report);

impl Report for Quieter<'_> {
    fn begin(&mut self, what: &str) {
        self.0.begin(what);
    }
    fn end(&mut self) {
        self.0.end();
    }
}
