//! Labels files as training examples: files or directories of them, one robot (or, for a robot-conditioned
//! model, robots that share the parts it holds fixed), each file with its wall.

use super::PipelineError;
use crate::dataset::{LabelRecord, LabelsHeader, read_labels};
use crate::model::fixed_parts_differ;
use crate::{Body, Encoder, Input, Wall};
use clamber_model::Robot;
use std::path::PathBuf;

/// The examples of `records`: features recomputed from the holds, so labels made elsewhere are scored on
/// clamber's encoding.
fn features_of(records: &[LabelRecord], robot: &Robot, wall: Wall) -> Result<(Vec<Input>, Vec<bool>), PipelineError> {
    let enc = Encoder::new(robot).map_err(|e| PipelineError::Labels(e.to_string()))?;
    let body = Body::of(robot.spec());
    // Features are recomputed from the holds, so labels made elsewhere are scored on clamber's encoding.
    Ok(records.iter().map(|r| (Input { features: enc.encode(&r.transition()), wall, body }, r.label)).unzip())
}

/// One labels file, with its robot; refused when it has no records.
fn load(path: &std::path::Path) -> Result<(LabelsHeader, Robot, Vec<LabelRecord>), PipelineError> {
    let (h, r) = read_labels(path)?;
    let robot = Robot::from_spec(h.robot.clone()).map_err(PipelineError::Robot)?;
    if r.is_empty() {
        return Err(PipelineError::Labels(format!("{}: no labelled transitions", path.display())));
    }
    Ok((h, robot, r))
}

/// The labels files that `--labels` names: files as given, directories expanded to their `.jsonl` files
/// (sorted by name, so the order, and with it a seeded subset, does not depend on the file system).
pub fn expand_labels(paths: &[PathBuf]) -> Result<Vec<PathBuf>, PipelineError> {
    let mut out = Vec::new();
    for p in paths {
        if p.is_dir() {
            let rd =
                std::fs::read_dir(p).map_err(|e| PipelineError::Labels(format!("--labels {}: {e}", p.display())))?;
            let mut files: Vec<PathBuf> = rd
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|f| f.is_file() && f.extension().is_some_and(|x| x == "jsonl"))
                .collect();
            if files.is_empty() {
                return Err(PipelineError::Labels(format!(
                    "--labels {}: a directory with no .jsonl file",
                    p.display()
                )));
            }
            files.sort();
            out.extend(files);
        } else {
            out.push(p.clone());
        }
    }
    Ok(out)
}

/// Labels from one or more files: each file's records with its wall.
pub struct LabelSets {
    /// The files, each with its header and its examples' range in `x`.
    pub files: Vec<(PathBuf, LabelsHeader, std::ops::Range<usize>)>,
    /// The examples, file after file.
    pub x: Vec<Input>,
    /// Their labels.
    pub y: Vec<bool>,
}

impl LabelSets {
    /// Reads every file; all must be for one robot, or, with `many_robots`, for robots that share the parts a
    /// robot-conditioned model holds fixed.
    pub fn load(paths: &[PathBuf], many_robots: bool) -> Result<LabelSets, PipelineError> {
        let paths = expand_labels(paths)?;
        let (mut files, mut x, mut y) = (Vec::new(), Vec::new(), Vec::new());
        let mut robot: Option<(Robot, PathBuf)> = None;
        for p in &paths {
            let (h, r, records) = load(p)?;
            if let Some((first, at)) = &robot {
                if !many_robots && first.spec() != r.spec() {
                    return Err(PipelineError::Labels(format!(
                        "--labels: {} is for robot `{}`, {} for `{}`; a classifier of one robot needs labels of \
                         one robot (a robot-conditioned one is --model nn-robot)",
                        p.display(),
                        r.name(),
                        at.display(),
                        first.name()
                    )));
                }
                if many_robots && let Some(what) = fixed_parts_differ(first.spec(), r.spec()).first() {
                    return Err(PipelineError::Labels(format!(
                        "--labels: robot `{}` ({}) differs from `{}` ({}) in its {what}, which a robot-conditioned \
                         model holds fixed",
                        r.name(),
                        p.display(),
                        first.name(),
                        at.display()
                    )));
                }
            }
            let wall = Wall { incline_deg: h.incline_deg, friction: h.friction };
            let (fx, fy) = features_of(&records, &r, wall)?;
            let at = x.len();
            x.extend(fx);
            y.extend(fy);
            files.push((p.clone(), h, at..x.len()));
            if robot.is_none() {
                robot = Some((r, p.clone()));
            }
        }
        if robot.is_none() {
            return Err(PipelineError::Labels("--labels: no labels files".into()));
        }
        Ok(LabelSets { files, x, y })
    }

    /// The walls of the files, each once, in file order.
    pub fn walls(&self) -> Vec<Wall> {
        let mut w: Vec<Wall> = Vec::new();
        for (_, h, _) in &self.files {
            let wall = Wall { incline_deg: h.incline_deg, friction: h.friction };
            if !w.contains(&wall) {
                w.push(wall);
            }
        }
        w
    }

    /// The robots' bodies, each once, in file order.
    pub fn bodies(&self) -> Vec<Body> {
        let mut out: Vec<Body> = Vec::new();
        for (_, h, _) in &self.files {
            let b = Body::of(&h.robot);
            if !out.contains(&b) {
                out.push(b);
            }
        }
        out
    }

    /// What to call the files in messages.
    pub fn describe(&self) -> String {
        match self.files.len() {
            1 => self.files[0].0.display().to_string(),
            n => format!("{n} labels files ({} walls, {} robots)", self.walls().len(), self.bodies().len()),
        }
    }
}
