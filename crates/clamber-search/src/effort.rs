//! A run's work, counted so that the same seed always counts the same ([`MspStats::effort`]).
//!
//! Time cannot decide anything in a run that must give the same plan on every machine and at any load. Route-MSP's
//! two relays still need to compare how much work each has taken (`route/race.rs`), so the run also counts its
//! work in deterministic units: each of its costly operations adds a fixed price, in nanoseconds of the machine
//! on which the prices were fitted (a 2-core AMD EPYC; docs/performance.md, "The relays' race", gives the fit).
//! The prices are a model, not a clock: over 40 single-relay runs of the scaling suite's 12 m walls they
//! explained 82% of the variance of the run's time, and picked the faster of two relays in 19 of 20 pairs.

use crate::result::MspStats;
use clamber_prm::PrmStats;

/// Per sample of a transition sampler run that found nothing (it drew its whole budget; most tries stop at
/// the heading or reach tests).
pub const FAILED_DRAW_SAMPLE_NS: u64 = 60;
/// Per sample of the budget of a sampler run that found a witness: how many it drew is not reported, and most
/// find theirs early.
pub const FOUND_DRAW_BUDGET_NS: u64 = 30;
/// Per sample the one-step PRM's milestone sampler drew.
pub const PRM_SAMPLE_NS: u64 = 330;
/// Per feasibility check the one-step PRM made (its milestones and its local paths' waypoints, each with the
/// contact limbs' IK).
pub const PRM_CHECK_NS: u64 = 3_200;
/// Per node expansion: successors, their classification and the graph's bookkeeping.
pub const EXPANSION_NS: u64 = 6_200;
/// Per unit of the stance graph's repair work ([`StanceGraph::take_work`](crate::StanceGraph::take_work): a
/// node of a repaired subtree, a node a propagation popped or set aside, a frontier entry a compaction sorted
/// through). Fitted with the expansion's price held free, over 58 runs of 1.5 m, 3 m and ladder-free 2 m
/// walls, the paper problems and five problems of paper-3's recipe (two seeds each, the direct attempt
/// uncapped; `tools/effort_fit.py`): the search's time outside sampling and planning was 8.9 us per expansion
/// and 87 ns per unit (84.7 ns in a later round), and with the repairs counted the prices explain 87% of its
/// variance instead of 32% (docs/performance.md, "Repairs in the effort, and a cap on the direct attempt").
pub const GRAPH_WORK_NS: u64 = 87;

impl MspStats {
    /// Counts one transition sampler run with `budget` samples, which found a witness or not.
    pub(crate) fn count_draw(&mut self, budget: u64, found: bool) {
        let price = if found { FOUND_DRAW_BUDGET_NS } else { FAILED_DRAW_SAMPLE_NS };
        self.effort = self.effort.saturating_add(budget.saturating_mul(price));
    }

    /// Counts one one-step PRM query's work.
    pub(crate) fn count_query(&mut self, prm: &PrmStats) {
        let work =
            prm.samples.saturating_mul(PRM_SAMPLE_NS).saturating_add(prm.checks.checked.saturating_mul(PRM_CHECK_NS));
        self.effort = self.effort.saturating_add(work);
    }

    /// Counts the feasibility checks of a witness taken where its motion starts (`start_witness.rs`), priced as
    /// the PRM's.
    pub(crate) fn count_checks(&mut self, checks: u64) {
        self.effort = self.effort.saturating_add(checks.saturating_mul(PRM_CHECK_NS));
    }

    /// Counts `units` of the stance graph's repair work.
    pub(crate) fn count_graph_work(&mut self, units: u64) {
        self.graph_work = self.graph_work.saturating_add(units);
        self.effort = self.effort.saturating_add(units.saturating_mul(GRAPH_WORK_NS));
    }

    /// Counts one node expansion.
    pub(crate) fn count_expansion(&mut self) {
        self.expansions += 1;
        self.effort = self.effort.saturating_add(EXPANSION_NS);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_operation_adds_its_price() {
        let mut s = MspStats::default();
        s.count_draw(1_000, false);
        assert_eq!(s.effort, 60_000);
        s.count_draw(1_000, true);
        assert_eq!(s.effort, 90_000);
        s.count_expansion();
        assert_eq!((s.effort, s.expansions), (96_200, 1));
        let mut prm = PrmStats { samples: 10, ..PrmStats::default() };
        prm.checks.checked = 2;
        s.count_query(&prm);
        assert_eq!(s.effort, 96_200 + 3_300 + 6_400);
        s.count_graph_work(1_000);
        assert_eq!((s.effort, s.graph_work), (105_900 + 87_000, 1_000));
        let mut t = MspStats::default();
        t.accumulate(&s);
        t.accumulate(&s);
        assert_eq!(t.effort, 2 * s.effort, "runs of several searches add their efforts");
    }
}
