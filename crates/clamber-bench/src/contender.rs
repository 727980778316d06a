//! Contenders: a planner (with its classifier) and its label in a report, from specs `KIND[-POSTERIOR][:CLASSIFIER]`
//! parsed by the planners' own parsers ([`PlannerKind`], [`Posterior`]).

use crate::BenchError;
use clamber::search::{Planner, PlannerKind, Posterior, TransitionClassifier};

/// One contender: a planner (with its classifier) and the label the report gives it (`basic-msp`,
/// `fuzzy-msp/nn`, `fuzzy-msp/nn-calibrated`, ...).
#[derive(Debug, Clone)]
pub struct Contender<'a> {
    /// The label in the report.
    pub label: String,
    /// The planner.
    pub planner: Planner<'a>,
}

/// The contenders a list of specs names. A spec is a planner (`basic`, `pruned`, `fuzzy`, `route`, or their
/// `-msp` names), optionally a posterior (`fuzzy-calibrated`; Fuzzy- and Route-MSP), optionally `:classifier`:
/// a classifier planner runs once per classifier of `classifiers`, or with the one named only.
pub fn contenders<'a, S: AsRef<str>>(
    specs: &[S],
    classifiers: &'a [TransitionClassifier],
) -> Result<Vec<Contender<'a>>, BenchError> {
    let mut out = Vec::new();
    for spec in specs {
        let spec = spec.as_ref();
        let unknown = || BenchError::UnknownPlanner(spec.to_owned());
        let (planner, only) = match spec.split_once(':') {
            Some((k, c)) => (k, Some(c)),
            None => (spec, None),
        };
        let (kind, posterior) = match planner.parse::<PlannerKind>() {
            Ok(kind) => (kind, None),
            Err(_) => {
                let (k, p) = planner.rsplit_once('-').ok_or_else(unknown)?;
                (k.parse::<PlannerKind>().map_err(|_| unknown())?, Some(p.parse::<Posterior>().map_err(|_| unknown())?))
            }
        };
        if posterior.is_some() && !matches!(kind, PlannerKind::Fuzzy | PlannerKind::Route) {
            return Err(unknown());
        }
        if kind == PlannerKind::Basic {
            out.push(Contender { label: kind.name().into(), planner: Planner::Basic });
            continue;
        }
        let chosen: Vec<&TransitionClassifier> =
            classifiers.iter().filter(|c| only.is_none_or(|o| o == c.name)).collect();
        if chosen.is_empty() {
            return Err(BenchError::NoClassifier(spec.to_owned()));
        }
        let p = posterior.unwrap_or(Posterior::Binary);
        for c in chosen {
            let suffix = if posterior.is_some() { format!("-{p}") } else { String::new() };
            let planner = match kind {
                PlannerKind::Pruned => Planner::Pruned(c),
                PlannerKind::Fuzzy => Planner::Fuzzy(c, p),
                _ => Planner::Route(c, p),
            };
            out.push(Contender { label: format!("{}/{}{suffix}", kind.name(), c.name), planner });
        }
    }
    Ok(out)
}
