//! The plan file of FORMATS.md (`clamber-plan/1`): what `clamber plan` writes and `clamber verify` and
//! `clamber render` read.

use crate::planner::{Motion, MspSettings, MspStats, PlanResult, PlanStatus, Planner, Posterior};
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

/// Settings as recorded in a plan file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlanSettingsRecord {
    /// The multi-step planner's settings.
    #[serde(flatten)]
    pub msp: MspSettings,
    /// Fuzzy-MSP's posterior (`binary` or `calibrated`), if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub posterior: Option<String>,
}

impl PlannerInfo {
    /// The record of a run of `planner` with `settings` and `seed`: its file name, classifier and, for
    /// Fuzzy-MSP, its posterior.
    pub fn new(planner: &Planner<'_>, seed: u64, settings: &MspSettings) -> PlannerInfo {
        let posterior = match planner {
            Planner::Fuzzy(_, Posterior::Binary) => Some("binary".to_owned()),
            Planner::Fuzzy(_, Posterior::Calibrated) => Some("calibrated".to_owned()),
            _ => None,
        };
        PlannerInfo {
            name: planner.name().into(),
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
    pub status: String,
    /// The motions (empty unless found).
    pub motions: Vec<Motion>,
    /// The 4-hold stance that grasps the goal hold.
    pub goal_stance: Option<Stance>,
    /// Counters.
    pub stats: MspStats,
}

impl PlanFile {
    /// The plan file of a result.
    pub fn new(problem: ProblemSpec, planner: PlannerInfo, result: &PlanResult) -> PlanFile {
        let status = match result.status {
            PlanStatus::Found => "found",
            PlanStatus::NotFound(Exhausted::Cancelled) => "cancelled",
            PlanStatus::NotFound(_) => "not_found",
        };
        PlanFile {
            format: PLAN_FORMAT.into(),
            problem,
            planner,
            status: status.into(),
            motions: result.motions.clone(),
            goal_stance: result.goal_stance,
            stats: result.stats,
        }
    }
}
