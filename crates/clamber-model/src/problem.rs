//! Multi-step planning problems (docs/model.md section 5, docs/formats.md "Robot, terrain, problem").

use crate::{Config, HoldId, ModelError, Robot, RobotSpec, Stance, Terrain, TerrainSpec, io};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// A part of a problem file that is either written inline or given as a path relative to the problem file.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum Inline<T> {
    /// The object itself.
    Inline(T),
    /// A path to a file holding it, relative to the problem file.
    Path(String),
}

impl<'de, T: Deserialize<'de>> Deserialize<'de> for Inline<T> {
    // Hand-written instead of `#[serde(untagged)]` so that a malformed inline object reports the real
    // error (field and position) rather than "data did not match any variant".
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V<T>(std::marker::PhantomData<T>);
        impl<'de, T: Deserialize<'de>> serde::de::Visitor<'de> for V<T> {
            type Value = Inline<T>;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                write!(f, "an inline object or a path string")
            }
            fn visit_str<E: serde::de::Error>(self, s: &str) -> Result<Self::Value, E> {
                Ok(Inline::Path(s.to_owned()))
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(self, map: A) -> Result<Self::Value, A::Error> {
                T::deserialize(serde::de::value::MapAccessDeserializer::new(map)).map(Inline::Inline)
            }
        }
        d.deserialize_any(V(std::marker::PhantomData))
    }
}

/// The start of a problem: a stance and, optionally, a configuration feasible there.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StartSpec {
    /// Limb 0..3's holds (`null` for none).
    pub stance: Stance,
    /// An optional start configuration (11 numbers).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub config: Option<Vec<f64>>,
}

/// A problem as written in a file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProblemSpec {
    /// Problem name.
    pub name: String,
    /// The robot, inline or as a path.
    pub robot: Inline<RobotSpec>,
    /// The terrain, inline or as a path.
    pub terrain: Inline<TerrainSpec>,
    /// Start stance and optional configuration.
    pub start: StartSpec,
    /// The hold a hand must grasp.
    pub goal_hold: HoldId,
}

/// A validated multi-step planning problem.
///
/// Loading checks everything the model layer can: numbers, ids, stances, configuration length. Whether the
/// start configuration is *feasible* is a statics question, checked by `clamber_statics::validate_problem`
/// (and by `clamber::load_problem`, which does both).
#[derive(Debug, Clone, PartialEq)]
pub struct Problem {
    /// Problem name.
    pub name: String,
    /// The robot.
    pub robot: Robot,
    /// The terrain.
    pub terrain: Terrain,
    /// The start 4-hold stance.
    pub start_stance: Stance,
    /// The start configuration, if given.
    pub start_config: Option<Config>,
    /// The goal hold.
    pub goal_hold: HoldId,
}

impl Problem {
    /// Validates a problem spec. `base` is the directory relative paths are resolved from; `context`
    /// names the problem in errors.
    pub fn from_spec(spec: &ProblemSpec, base: &Path, context: &str) -> Result<Problem, ModelError> {
        let relabel = |e: ModelError, prefix: &str| match e {
            ModelError::Invalid { field, reason, .. } => {
                ModelError::Invalid { context: context.to_owned(), field: format!("{prefix}.{field}"), reason }
            }
            other => other,
        };
        let robot = match &spec.robot {
            Inline::Inline(r) => Robot::from_spec(r.clone()).map_err(|e| relabel(e, "robot"))?,
            Inline::Path(p) => Robot::load(resolve(base, p))?,
        };
        let terrain = match &spec.terrain {
            Inline::Inline(t) => Terrain::from_spec(t).map_err(|e| relabel(e, "terrain"))?,
            Inline::Path(p) => Terrain::load(resolve(base, p))?,
        };
        spec.start.stance.validate(&terrain, context, "start.stance")?;
        if spec.start.stance.num_holds() != crate::NUM_LIMBS {
            return Err(ModelError::invalid(context, "start.stance", "the start stance must be a 4-hold stance"));
        }
        let start_config =
            spec.start.config.as_ref().map(|c| Config::from_slice(c, context, "start.config")).transpose()?;
        if !terrain.contains(spec.goal_hold) {
            return Err(ModelError::invalid(context, "goal_hold", format!("no hold with id {}", spec.goal_hold)));
        }
        Ok(Problem {
            name: spec.name.clone(),
            robot,
            terrain,
            start_stance: spec.start.stance,
            start_config,
            goal_hold: spec.goal_hold,
        })
    }

    /// Loads a problem file (`.ron` or `.json`), resolving robot and terrain paths relative to it.
    ///
    /// A plan file (`clamber-plan/1`, docs/formats.md) is read as the problem it records: the one it was
    /// planned on, which for a replanning's file is the changed wall from where the robot stood. Its errors
    /// then name the fields under `problem`.
    pub fn load(path: impl AsRef<Path>) -> Result<Problem, ModelError> {
        let path = path.as_ref();
        let format = io::Format::of_path(path)?;
        let text = io::read_text(path)?;
        let base = path.parent().unwrap_or(Path::new("."));
        match io::parse_str::<ProblemSpec>(&text, format, path) {
            Ok(spec) => Problem::from_spec(&spec, base, &path.display().to_string()),
            Err(not_a_problem) => match recorded_problem(&text, format, path) {
                Some(spec) => Problem::from_spec(&spec?, base, &format!("{} (the plan's problem)", path.display())),
                None => Err(not_a_problem),
            },
        }
    }

    /// The file representation with robot and terrain inline (as plan files embed it).
    pub fn spec(&self) -> ProblemSpec {
        ProblemSpec {
            name: self.name.clone(),
            robot: Inline::Inline(self.robot.spec().clone()),
            terrain: Inline::Inline(self.terrain.spec()),
            start: StartSpec { stance: self.start_stance, config: self.start_config.map(|c| c.0.to_vec()) },
            goal_hold: self.goal_hold,
        }
    }
}

/// The problem a plan file records, if `text` is a plan file (a JSON object whose `format` is
/// `clamber-plan/...`): `None` for anything else, so that the caller reports its own parse error.
fn recorded_problem(text: &str, format: io::Format, path: &Path) -> Option<Result<ProblemSpec, ModelError>> {
    #[derive(Deserialize)]
    struct Header {
        format: String,
    }
    #[derive(Deserialize)]
    struct Recorded {
        problem: ProblemSpec,
    }
    if format != io::Format::Json {
        return None;
    }
    let header: Header = serde_json::from_str(text).ok()?;
    if !header.format.starts_with("clamber-plan/") {
        return None;
    }
    Some(io::parse_str::<Recorded>(text, format, path).map(|r| r.problem))
}

fn resolve(base: &Path, p: &str) -> PathBuf {
    let p = Path::new(p);
    if p.is_absolute() { p.to_path_buf() } else { base.join(p) }
}
