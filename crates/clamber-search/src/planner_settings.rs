//! Each planner's own settings, composed from the parts they share: [`Limits`] (every planner's budgets and
//! caps) and [`OneStepBudgets`] (the one-step PRM's), plus what only that planner reads. [`BasicSettings`],
//! [`PrunedSettings`], [`FuzzySettings`] and [`RouteMspSettings`] hold exactly the fields of the record
//! ([`MspSettings`], which plan files store) that their planner reads, under the record's names, so that:
//!
//! - a program sets only what its planner uses, and [`PlannerSettings::check`] turns it, once, into a
//!   [`Checked`] record or a [`SettingsError`] naming the field;
//! - which planner reads which field is the types' own fields ([`PlannerKind::reads`]): front ends warn about
//!   options a planner ignores from that, not from a table of their own.
//!
//! ```
//! use clamber_search::{FuzzySettings, PlannerKind, PlannerSettings};
//!
//! let s = FuzzySettings { prior: 0.2, ..FuzzySettings::default() };
//! let checked = s.check().unwrap();
//! assert_eq!(checked.record().prior, 0.2);
//! assert!(PlannerKind::Fuzzy.reads("prior") && !PlannerKind::Basic.reads("prior"));
//! assert!(PlannerKind::Route.reads("route.segment_length") && !PlannerKind::Fuzzy.reads("route.segment_length"));
//! let e = FuzzySettings { prior: 2.0, ..FuzzySettings::default() }.check().unwrap_err();
//! assert_eq!((e.field, e.value.as_str()), ("prior", "2"));
//! ```

use crate::msp::PlannerKind;
use crate::settings::{MspSettings, RouteSettings, SettingsError};
use serde::{Deserialize, Serialize};

/// The budgets and caps every planner has.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Limits {
    /// [`MspSettings::start_budget`].
    pub start_budget: u64,
    /// [`MspSettings::max_expansions`].
    pub max_expansions: u64,
    /// [`MspSettings::max_graph`].
    pub max_graph: u64,
    /// [`MspSettings::max_prm_failures`].
    pub max_prm_failures: Option<u64>,
    /// [`MspSettings::wall_clock_s`]: a deadline from the run's start (the run turns it into its
    /// [`Termination`](clamber_prm::Termination)).
    pub wall_clock_s: Option<f64>,
    /// [`MspSettings::log_queries`].
    pub log_queries: bool,
}

/// The one-step PRM's budgets, which every planner's motions use.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct OneStepBudgets {
    /// [`MspSettings::prm_milestones`].
    pub prm_milestones: u64,
    /// [`MspSettings::prm_requery_milestones`].
    pub prm_requery_milestones: u64,
    /// [`MspSettings::prm_samples_per_milestone`].
    pub prm_samples_per_milestone: u64,
    /// [`MspSettings::predict_connectability`]: a motion predicted hard gets the short re-query budget (and,
    /// in Fuzzy-MSP, its edge a surcharge).
    pub predict_connectability: bool,
}

/// Basic-MSP's settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BasicSettings {
    /// Shared budgets and caps.
    #[serde(flatten)]
    pub limits: Limits,
    /// The one-step PRM's budgets.
    #[serde(flatten)]
    pub prm: OneStepBudgets,
    /// [`MspSettings::explore_budget`].
    pub explore_budget: u64,
}

/// Pruned-MSP's settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PrunedSettings {
    /// Shared budgets and caps.
    #[serde(flatten)]
    pub limits: Limits,
    /// The one-step PRM's budgets.
    #[serde(flatten)]
    pub prm: OneStepBudgets,
    /// [`MspSettings::path_budget`].
    pub path_budget: u64,
}

/// Fuzzy-MSP's settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FuzzySettings {
    /// Shared budgets and caps.
    #[serde(flatten)]
    pub limits: Limits,
    /// The one-step PRM's budgets.
    #[serde(flatten)]
    pub prm: OneStepBudgets,
    /// [`MspSettings::path_budget`].
    pub path_budget: u64,
    /// [`MspSettings::explore_budget`]: the low budget of the further witnesses of a motion predicted hard.
    pub explore_budget: u64,
    /// [`MspSettings::prior`].
    pub prior: f64,
    /// [`MspSettings::heuristic_weight`].
    pub heuristic_weight: f64,
}

/// Route-MSP's settings: its Fuzzy-MSP searches', and its own.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RouteMspSettings {
    /// The settings of its searches (their goal-distance weight is [`RouteSettings::goal_heuristic_weight`]).
    #[serde(flatten)]
    pub fuzzy: FuzzySettings,
    /// Route-MSP's own.
    pub route: RouteSettings,
}

/// Settings that have passed their checks: the record a planner runs with.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Checked(MspSettings);

impl Checked {
    /// The record (every field; those the planner does not read at their defaults).
    pub fn record(&self) -> &MspSettings {
        &self.0
    }
}

impl TryFrom<MspSettings> for Checked {
    type Error = SettingsError;
    fn try_from(s: MspSettings) -> Result<Checked, SettingsError> {
        s.validate()?;
        Ok(Checked(s))
    }
}

/// A planner's settings type.
pub trait PlannerSettings: Copy + Serialize {
    /// The planner whose settings these are.
    const KIND: PlannerKind;
    /// These settings from a record (the fields the planner does not read are dropped).
    fn from_record(s: &MspSettings) -> Self;
    /// The record of these settings, the fields the planner does not read at their defaults.
    fn record(&self) -> MspSettings;
    /// Checks the settings once: a [`Checked`] record, or the first field that breaks its rule.
    fn check(&self) -> Result<Checked, SettingsError> {
        Checked::try_from(self.record())
    }
}

fn limits(s: &MspSettings) -> Limits {
    Limits {
        start_budget: s.start_budget,
        max_expansions: s.max_expansions,
        max_graph: s.max_graph,
        max_prm_failures: s.max_prm_failures,
        wall_clock_s: s.wall_clock_s,
        log_queries: s.log_queries,
    }
}

fn one_step(s: &MspSettings) -> OneStepBudgets {
    OneStepBudgets {
        prm_milestones: s.prm_milestones,
        prm_requery_milestones: s.prm_requery_milestones,
        prm_samples_per_milestone: s.prm_samples_per_milestone,
        predict_connectability: s.predict_connectability,
    }
}

/// The default record with `l` and `p` in it.
fn with_shared(l: &Limits, p: &OneStepBudgets) -> MspSettings {
    MspSettings {
        start_budget: l.start_budget,
        max_expansions: l.max_expansions,
        max_graph: l.max_graph,
        max_prm_failures: l.max_prm_failures,
        wall_clock_s: l.wall_clock_s,
        log_queries: l.log_queries,
        prm_milestones: p.prm_milestones,
        prm_requery_milestones: p.prm_requery_milestones,
        prm_samples_per_milestone: p.prm_samples_per_milestone,
        predict_connectability: p.predict_connectability,
        ..MspSettings::default()
    }
}

impl PlannerSettings for BasicSettings {
    const KIND: PlannerKind = PlannerKind::Basic;
    fn from_record(s: &MspSettings) -> Self {
        BasicSettings { limits: limits(s), prm: one_step(s), explore_budget: s.explore_budget }
    }
    fn record(&self) -> MspSettings {
        MspSettings { explore_budget: self.explore_budget, ..with_shared(&self.limits, &self.prm) }
    }
}

impl PlannerSettings for PrunedSettings {
    const KIND: PlannerKind = PlannerKind::Pruned;
    fn from_record(s: &MspSettings) -> Self {
        PrunedSettings { limits: limits(s), prm: one_step(s), path_budget: s.path_budget }
    }
    fn record(&self) -> MspSettings {
        MspSettings { path_budget: self.path_budget, ..with_shared(&self.limits, &self.prm) }
    }
}

impl PlannerSettings for FuzzySettings {
    const KIND: PlannerKind = PlannerKind::Fuzzy;
    fn from_record(s: &MspSettings) -> Self {
        FuzzySettings {
            limits: limits(s),
            prm: one_step(s),
            path_budget: s.path_budget,
            explore_budget: s.explore_budget,
            prior: s.prior,
            heuristic_weight: s.heuristic_weight,
        }
    }
    fn record(&self) -> MspSettings {
        MspSettings {
            path_budget: self.path_budget,
            explore_budget: self.explore_budget,
            prior: self.prior,
            heuristic_weight: self.heuristic_weight,
            ..with_shared(&self.limits, &self.prm)
        }
    }
}

impl PlannerSettings for RouteMspSettings {
    const KIND: PlannerKind = PlannerKind::Route;
    fn from_record(s: &MspSettings) -> Self {
        RouteMspSettings { fuzzy: FuzzySettings::from_record(s), route: s.route }
    }
    fn record(&self) -> MspSettings {
        MspSettings { route: self.route, ..self.fuzzy.record() }
    }
}

macro_rules! defaults {
    ($($t:ty),*) => {$(
        impl Default for $t {
            fn default() -> Self {
                <$t>::from_record(&MspSettings::default())
            }
        }
    )*};
}
defaults!(BasicSettings, PrunedSettings, FuzzySettings, RouteMspSettings);

/// The field paths of a serialised settings value (`prior`, `route.segment_length`).
fn field_paths(value: &serde_json::Value, prefix: &str, out: &mut Vec<String>) {
    if let serde_json::Value::Object(map) = value {
        for (k, v) in map {
            let path = if prefix.is_empty() { k.clone() } else { format!("{prefix}.{k}") };
            match v {
                serde_json::Value::Object(_) => field_paths(v, &path, out),
                _ => out.push(path),
            }
        }
    }
}

fn fields_of<S: PlannerSettings + Default>() -> Vec<String> {
    let mut out = Vec::new();
    field_paths(&serde_json::to_value(S::default()).expect("settings serialise"), "", &mut out);
    out
}

/// The record's fields that replanning (`replan/mod.rs`) reads from the plan of any planner with a classifier,
/// beyond its planner's own: its detour's cap. (Basic-MSP's replanning plans the rest again at once.)
const REPLANNING_FIELDS: [&str; 1] = ["route.repair_max_effort_s"];

impl PlannerKind {
    /// The record's fields this planner reads (`prior`, `route.segment_length`): those of its settings type.
    pub fn settings_fields(self) -> Vec<String> {
        match self {
            PlannerKind::Basic => fields_of::<BasicSettings>(),
            PlannerKind::Pruned => fields_of::<PrunedSettings>(),
            PlannerKind::Fuzzy => fields_of::<FuzzySettings>(),
            PlannerKind::Route => fields_of::<RouteMspSettings>(),
        }
    }

    /// Whether this planner reads the record's field `field` (a path: `route.segment_length`): a field of its
    /// settings type, or, for a planner with a classifier, one that replanning its plans reads
    /// (`route.repair_max_effort_s`, the cap on a replanning's detour).
    pub fn reads(self, field: &str) -> bool {
        self.settings_fields().iter().any(|f| f == field)
            || (self != PlannerKind::Basic && REPLANNING_FIELDS.contains(&field))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every field of the record is read by some planner, and each settings type round-trips the fields it
    /// holds.
    #[test]
    fn the_settings_types_cover_the_record() {
        let mut all = Vec::new();
        field_paths(&serde_json::to_value(MspSettings::default()).unwrap(), "", &mut all);
        for f in &all {
            assert!(PlannerKind::ALL.iter().any(|k| k.reads(f)), "no planner reads {f}");
        }
        let odd = MspSettings { prior: 0.3, explore_budget: 7, path_budget: 9, ..MspSettings::default() };
        assert_eq!(RouteMspSettings::from_record(&odd).record(), odd);
        assert_eq!(BasicSettings::from_record(&odd).record().explore_budget, 7);
        assert_eq!(BasicSettings::from_record(&odd).record().prior, MspSettings::default().prior);
        assert!(PlannerKind::Basic.reads("explore_budget") && !PlannerKind::Basic.reads("path_budget"));
        assert!(!PlannerKind::Pruned.reads("explore_budget") && PlannerKind::Fuzzy.reads("explore_budget"));
        assert!(PlannerKind::Fuzzy.reads("route.repair_max_effort_s"));
        assert!(!PlannerKind::Basic.reads("route.repair_max_effort_s"));
    }
}
