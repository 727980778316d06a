//! A per-user registry of trained classifiers, keyed by the robot and the physics they were trained for, so
//! that planners find a classifier for any robot a user has trained one for.
//!
//! The registry is a directory of model files: `$CLAMBER_MODELS` when set, else
//! `$XDG_DATA_HOME/clamber/models`, else `~/.local/share/clamber/models`. [`register`] writes a model there
//! under a name derived from its robot and physics; [`find`] returns the registered model for a robot whose
//! physics (incline, friction) is closest to the wall's, where a wall-conditioned model is at distance 0 from
//! every wall of its range. `clamber learn` fills it; `clamber plan` reads it
//! when no classifier is named.

use crate::model::{ModelFile, ModelFileError};
use clamber_model::RobotSpec;
use std::path::{Path, PathBuf};

/// The registry directory (it may not exist yet), or `None` when no home directory is known.
pub fn dir() -> Option<PathBuf> {
    if let Some(d) = std::env::var_os("CLAMBER_MODELS").filter(|d| !d.is_empty()) {
        return Some(PathBuf::from(d));
    }
    if let Some(d) = std::env::var_os("XDG_DATA_HOME").filter(|d| !d.is_empty()) {
        return Some(PathBuf::from(d).join("clamber/models"));
    }
    std::env::var_os("HOME").filter(|d| !d.is_empty()).map(|h| PathBuf::from(h).join(".local/share/clamber/models"))
}

/// A stable 64-bit FNV-1a hash of the robot's file form: the key of its models in the registry.
pub fn robot_key(robot: &RobotSpec) -> String {
    let text = serde_json::to_string(robot).unwrap_or_default();
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h ^= b as u64;
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// The file name a model is registered under: robot name, robot key, incline and friction (for a
/// wall-conditioned model, their ranges).
pub fn file_name(model: &ModelFile) -> String {
    let slug: String = model
        .robot
        .name
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() { c.to_ascii_lowercase() } else { '-' })
        .collect();
    let physics = match &model.walls {
        Some(r) => {
            format!("{:.1}-{:.1}deg-mu{:.2}-{:.2}", r.incline_deg[0], r.incline_deg[1], r.friction[0], r.friction[1])
        }
        None => format!("{:.1}deg-mu{:.2}", model.incline_deg, model.friction),
    };
    format!("{}-{}-{physics}.json", slug.trim_matches('-'), robot_key(&model.robot))
}

/// How far the physics `model` was trained for is from a wall (degrees / 10 plus friction difference): for a
/// wall-conditioned model, the distance from its range, 0 inside it.
pub fn physics_distance(model: &ModelFile, incline_deg: f64, friction: f64) -> f64 {
    let gap = |v: f64, lo: f64, hi: f64| (lo - v).max(v - hi).max(0.0);
    match &model.walls {
        Some(r) => {
            gap(incline_deg, r.incline_deg[0], r.incline_deg[1]) / 10.0 + gap(friction, r.friction[0], r.friction[1])
        }
        None => (model.incline_deg - incline_deg).abs() / 10.0 + (model.friction - friction).abs(),
    }
}

/// Writes `model` into the registry directory `dir` (created if needed); returns its path.
pub fn register_in(dir: impl AsRef<Path>, model: &ModelFile) -> Result<PathBuf, ModelFileError> {
    let dir = dir.as_ref();
    std::fs::create_dir_all(dir).map_err(|error| clamber_model::ModelError::Io { path: dir.to_path_buf(), error })?;
    let path = dir.join(file_name(model));
    model.save(&path)?;
    Ok(path)
}

/// Writes `model` into the user's registry ([`dir`]).
pub fn register(model: &ModelFile) -> Result<PathBuf, ModelFileError> {
    let d = dir().ok_or_else(|| ModelFileError::Invalid {
        path: "registry".into(),
        message: "no registry directory: set CLAMBER_MODELS or HOME".into(),
    })?;
    register_in(&d, model)
}

/// The registered model in `dir` for `robot` whose incline and friction are closest to the given ones
/// ([`physics_distance`]), if any; of equally close ones, the first by file name. Files that do not load
/// are skipped.
pub fn find_in(
    dir: impl AsRef<Path>,
    robot: &RobotSpec,
    incline_deg: f64,
    friction: f64,
) -> Option<(PathBuf, ModelFile)> {
    let dir = dir.as_ref();
    let key = robot_key(robot);
    let mut paths: Vec<PathBuf> = std::fs::read_dir(dir).ok()?.flatten().map(|e| e.path()).collect();
    paths.sort();
    let mut best: Option<(f64, PathBuf, ModelFile)> = None;
    for path in paths {
        let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        if !name.contains(&key) || !name.ends_with(".json") {
            continue;
        }
        let Ok(m) = ModelFile::load(&path) else { continue };
        if &m.robot != robot || m.evaluation.is_none() {
            continue;
        }
        let d = physics_distance(&m, incline_deg, friction);
        if best.as_ref().is_none_or(|b| d < b.0) {
            best = Some((d, path, m));
        }
    }
    best.map(|(_, p, m)| (p, m))
}

/// [`find_in`] the user's registry.
pub fn find(robot: &RobotSpec, incline_deg: f64, friction: f64) -> Option<(PathBuf, ModelFile)> {
    find_in(&dir()?, robot, incline_deg, friction)
}
