//! The plan file of docs/formats.md (`clamber-plan/1`): what `clamber plan` writes and `clamber verify` and
//! `clamber render` read.

use crate::msp::MultiStepPlanner;
use crate::predictor::Posterior;
use crate::reachability::NoRoute;
use crate::result::{Motion, MspStats, PartialClimb, PlanResult, PlanStatus};
use crate::settings::MspSettings;
use clamber_model::{ProblemSpec, Stance};
use clamber_prm::Exhausted;
use serde::{Deserialize, Serialize};

/// The format tag.
pub const PLAN_FORMAT: &str = "clamber-plan/1";

/// Which planner made the plan.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlannerInfo {
    /// `basic-msp`, `pruned-msp` or `fuzzy-msp`.
    pub name: String,
    /// The classifier (`null` for basic-msp).
    pub classifier: Option<String>,
    /// The seed.
    pub seed: u64,
    /// The settings.
    pub settings: PlanSettingsRecord,
}

/// How a run ended, as a plan file records it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PlanFileStatus {
    /// A plan was found; the file has its motions.
    Found,
    /// A budget ran out (counts, time, memory, or the search space): no plan.
    NotFound,
    /// The run was cancelled: no plan.
    Cancelled,
}

impl From<PlanStatus> for PlanFileStatus {
    /// The one mapping of a run's status to its recorded name: `found`, `cancelled`, else `not_found`.
    fn from(status: PlanStatus) -> PlanFileStatus {
        match status {
            PlanStatus::Found => PlanFileStatus::Found,
            PlanStatus::NotFound(Exhausted::Cancelled) => PlanFileStatus::Cancelled,
            PlanStatus::NotFound(_) => PlanFileStatus::NotFound,
        }
    }
}

impl std::fmt::Display for PlanFileStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            PlanFileStatus::Found => "found",
            PlanFileStatus::NotFound => "not_found",
            PlanFileStatus::Cancelled => "cancelled",
        })
    }
}

/// Why a run found no plan, as a plan file records it (`reason`, of a plan `not_found`): the budget that ran
/// out ([`Exhausted`] less `Cancelled`, which is a status of its own). Never a proof that no plan exists.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum NotFoundReason {
    /// A sample, milestone or expansion count ran out.
    Count,
    /// The time limit ran out (the run depended on the machine's speed).
    WallClock,
    /// The node cap (the memory budget) ran out.
    Memory,
    /// Every transition the search could reach was tried within its budgets; with `no_route` beside it, the
    /// wall has no route from the start to the goal.
    SearchSpace,
}

impl NotFoundReason {
    /// The reason recorded for a run that ended `status`: `None` for a plan found or a run cancelled.
    pub fn of(status: PlanStatus) -> Option<NotFoundReason> {
        match status {
            PlanStatus::Found | PlanStatus::NotFound(Exhausted::Cancelled) => None,
            PlanStatus::NotFound(Exhausted::Count) => Some(NotFoundReason::Count),
            PlanStatus::NotFound(Exhausted::WallClock) => Some(NotFoundReason::WallClock),
            PlanStatus::NotFound(Exhausted::Memory) => Some(NotFoundReason::Memory),
            PlanStatus::NotFound(Exhausted::SearchSpace) => Some(NotFoundReason::SearchSpace),
        }
    }

    /// The budget it names, as the library reports it.
    pub fn exhausted(self) -> Exhausted {
        match self {
            NotFoundReason::Count => Exhausted::Count,
            NotFoundReason::WallClock => Exhausted::WallClock,
            NotFoundReason::Memory => Exhausted::Memory,
            NotFoundReason::SearchSpace => Exhausted::SearchSpace,
        }
    }
}

/// Fuzzy-MSP's posterior, as a plan file records it: the [`Posterior`] itself (`binary`, `calibrated`).
pub type PosteriorName = Posterior;

/// Settings as recorded in a plan file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlanSettingsRecord {
    /// The multi-step planner's settings.
    #[serde(flatten)]
    pub msp: MspSettings,
    /// Fuzzy-MSP's posterior (`binary` or `calibrated`), if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub posterior: Option<PosteriorName>,
}

impl PlannerInfo {
    /// The record of a run of `planner` with `settings` and `seed`: its file name, classifier and, for
    /// Fuzzy-MSP, its posterior.
    pub fn new(planner: &dyn MultiStepPlanner, seed: u64, settings: &MspSettings) -> PlannerInfo {
        let posterior = planner.posterior();
        PlannerInfo {
            name: planner.kind().name().into(),
            classifier: planner.classifier().map(str::to_owned),
            seed,
            settings: PlanSettingsRecord { msp: *settings, posterior },
        }
    }
}

/// A plan file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlanFile {
    /// `clamber-plan/1`.
    pub format: String,
    /// The problem, robot and terrain inline.
    pub problem: ProblemSpec,
    /// The planner.
    pub planner: PlannerInfo,
    /// `found`, `not_found` or `cancelled`.
    pub status: PlanFileStatus,
    /// The motions (empty unless found).
    pub motions: Vec<Motion>,
    /// The 4-hold stance that grasps the goal hold.
    pub goal_stance: Option<Stance>,
    /// Counters.
    pub stats: MspStats,
    /// Of a plan not found: the highest climb the run made, a valid prefix of a plan (docs/formats.md,
    /// "Partial climbs"); absent otherwise.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub partial: Option<PartialClimb>,
    /// Of a plan not found: why none can exist, when the wall has no route from the start to the goal; absent
    /// otherwise.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub no_route: Option<NoRoute>,
    /// Of a plan not found: which budget ran out (absent otherwise, and in files written before it was
    /// recorded).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reason: Option<NotFoundReason>,
}

impl PlanFile {
    /// The plan file of a result.
    pub fn new(problem: ProblemSpec, planner: PlannerInfo, result: &PlanResult) -> PlanFile {
        let status = PlanFileStatus::from(result.status);
        PlanFile {
            format: PLAN_FORMAT.into(),
            problem,
            planner,
            status,
            motions: result.motions.clone(),
            goal_stance: result.goal_stance,
            stats: result.stats,
            partial: result.partial.clone(),
            no_route: result.no_route.clone(),
            reason: NotFoundReason::of(result.status),
        }
    }

    /// Why the run found no plan, in the words of [`PlanResult::reason`]: the no-route diagnosis when the file
    /// has one, else the budget its `reason` records; `None` for a plan found, a run cancelled, or a file that
    /// records no reason.
    pub fn reason_message(&self) -> Option<String> {
        if self.status != PlanFileStatus::NotFound {
            return None;
        }
        match (&self.no_route, self.reason) {
            (Some(n), _) => Some(n.to_string()),
            (None, Some(r)) => Some(r.exhausted().to_string()),
            (None, None) => None,
        }
    }
}

/// Errors of reading and writing plan files.
#[derive(Debug, thiserror::Error)]
pub enum PlanFileError {
    /// The file could not be read or written, or is not JSON of the plan schema (names the file and line).
    #[error(transparent)]
    File(#[from] clamber_model::ModelError),
    /// The file has fields the `clamber-plan/1` schema does not define (strict reading only).
    #[error("{path}: unknown field{} {}", if fields.len() == 1 { "" } else { "s" }, fields.join(", "))]
    UnknownFields {
        /// The file.
        path: String,
        /// Dotted paths of the unknown fields, e.g. `stats.foo`, `motions[3].bar`.
        fields: Vec<String>,
    },
}

impl PlanFile {
    /// Reads a plan file (through the bounded reader of [`clamber_model::io`]). Fields the schema does not
    /// define are ignored, as docs/formats.md allows; [`PlanFile::load_strict`] refuses them.
    pub fn load(path: impl AsRef<std::path::Path>) -> Result<PlanFile, PlanFileError> {
        let path = path.as_ref();
        let text = clamber_model::io::read_text(path)?;
        let file: PlanFile = clamber_model::io::parse_str(&text, clamber_model::io::Format::Json, path)?;
        file.check_waypoints(path)?;
        Ok(file)
    }

    /// Every waypoint coordinate within +-10^4 (metres or radians), as for a problem's start
    /// configuration: larger values are a corrupted file, and would draw or check as nonsense.
    fn check_waypoints(&self, path: &std::path::Path) -> Result<(), PlanFileError> {
        for (k, m) in self.motions.iter().enumerate() {
            for (i, q) in m.waypoints.iter().enumerate() {
                clamber_model::Config::from_slice(
                    &q.0,
                    &path.display().to_string(),
                    &format!("motions[{k}].waypoints[{i}]"),
                )?;
            }
        }
        Ok(())
    }

    /// Reads a plan file and refuses any field the `clamber-plan/1` schema does not define, naming each.
    pub fn load_strict(path: impl AsRef<std::path::Path>) -> Result<PlanFile, PlanFileError> {
        let path = path.as_ref();
        let text = clamber_model::io::read_text(path)?;
        let file: PlanFile = clamber_model::io::parse_str(&text, clamber_model::io::Format::Json, path)?;
        file.check_waypoints(path)?;
        let value: serde_json::Value = clamber_model::io::parse_str(&text, clamber_model::io::Format::Json, path)?;
        let mut fields = Vec::new();
        unknown_fields(&value, &schema_reference(), "", &mut fields);
        if !fields.is_empty() {
            return Err(PlanFileError::UnknownFields { path: path.display().to_string(), fields });
        }
        Ok(file)
    }

    /// Writes the plan as JSON, atomically. With `times` false the measured times (`stats.time_s`) are
    /// left out, so that runs with the same problem, settings and seed give byte-identical files.
    pub fn save(&self, path: impl AsRef<std::path::Path>, times: bool) -> Result<(), PlanFileError> {
        let path = path.as_ref();
        let text = self.to_json(times);
        Ok(clamber_model::io::write_atomic(path, text.as_bytes())?)
    }

    /// The plan as one line of JSON; without `times`, no `stats.time_s`.
    pub fn to_json(&self, times: bool) -> String {
        let mut value = serde_json::to_value(self).unwrap_or(serde_json::Value::Null);
        if !times && let Some(stats) = value.get_mut("stats").and_then(|s| s.as_object_mut()) {
            stats.remove("time_s");
        }
        value.to_string()
    }
}

/// A plan file with every optional field present, serialised: the set of field names the schema defines.
fn schema_reference() -> serde_json::Value {
    let robot = clamber_model::Robot::lemur2b().spec().clone();
    let problem = ProblemSpec {
        name: String::new(),
        robot: clamber_model::Inline::Inline(robot),
        terrain: clamber_model::Inline::Inline(clamber_model::TerrainSpec {
            incline_deg: 60.0,
            friction: 0.5,
            holds: vec![clamber_model::HoldSpec { id: clamber_model::HoldId(0), x: 0.0, y: 0.0, normal_deg: 90.0 }],
        }),
        start: clamber_model::StartSpec { stance: Stance::new([Some(0); 4]), config: Some(vec![0.0; 11]) },
        goal_hold: clamber_model::HoldId(0),
    };
    let file = PlanFile {
        format: PLAN_FORMAT.into(),
        problem,
        planner: PlannerInfo {
            name: String::new(),
            classifier: Some(String::new()),
            seed: 0,
            settings: PlanSettingsRecord { msp: MspSettings::default(), posterior: Some(PosteriorName::Binary) },
        },
        status: PlanFileStatus::Found,
        motions: vec![Motion { stance: Stance::new([Some(0); 4]), waypoints: Vec::new() }],
        goal_stance: None,
        stats: MspStats::default(),
        partial: Some(PartialClimb {
            motions: vec![Motion { stance: Stance::new([Some(0); 4]), waypoints: Vec::new() }],
            stance: Stance::new([Some(0); 4]),
            highest: clamber_model::HoldId(0),
            height: 0.0,
        }),
        no_route: Some(NoRoute {
            span: 0.0,
            reached: Vec::new(),
            highest: clamber_model::HoldId(0),
            height: 0.0,
            goal: clamber_model::HoldId(0),
            goal_height: 0.0,
            gap: Some((0.0, 0.0)),
        }),
        reason: Some(NotFoundReason::Count),
    };
    let mut v = serde_json::to_value(&file).unwrap_or(serde_json::Value::Null);
    // Optional fields that serialise only when set.
    if let Some(t) = v.pointer_mut("/problem/robot").and_then(|r| r.as_object_mut()) {
        t.insert("torque_limits".into(), serde_json::Value::Null);
    }
    v
}

/// Appends to `out` the dotted paths of the keys of `value` that `reference` lacks, recursively. Arrays are
/// compared element by element with the reference's first element; a reference of any other kind (or
/// `null`) accepts everything below it.
fn unknown_fields(value: &serde_json::Value, reference: &serde_json::Value, at: &str, out: &mut Vec<String>) {
    use serde_json::Value;
    match (value, reference) {
        (Value::Object(v), Value::Object(r)) => {
            for (k, sub) in v {
                let path = if at.is_empty() { k.clone() } else { format!("{at}.{k}") };
                match r.get(k) {
                    Some(rs) => unknown_fields(sub, rs, &path, out),
                    None => out.push(path),
                }
            }
        }
        (Value::Array(v), Value::Array(r)) if !r.is_empty() => {
            for (i, sub) in v.iter().enumerate() {
                unknown_fields(sub, &r[0], &format!("{at}[{i}]"), out);
            }
        }
        _ => {}
    }
}
