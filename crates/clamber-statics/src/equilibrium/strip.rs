//! The torque-free feasible centre-of-mass strip of a support set, and its thread-safe cache.

use super::reference::{LpOutcome, solve_lp};
use super::{EquilibriumError, SupportGeometry};
use clamber_model::{HoldId, NUM_LIMBS, cross};
use std::collections::HashMap;
use std::sync::RwLock;

/// The set `lo <= c_x <= hi` of centre-of-mass abscissae at which the support set can hold the robot in
/// frictional equilibrium, ignoring torque limits. Empty when `lo > hi`; a bound may be infinite when the
/// holds can squeeze against each other without limit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Strip {
    /// Lower bound on `c_x` (m).
    pub lo: f64,
    /// Upper bound on `c_x` (m).
    pub hi: f64,
}

/// Inward margin applied to strip bounds (m), so that the strip stays conservative despite the LP
/// solver's finite accuracy: it never accepts a centre of mass the exact model rejects.
pub const STRIP_MARGIN: f64 = 1e-8;

impl Strip {
    /// The empty strip.
    pub const EMPTY: Strip = Strip { lo: f64::INFINITY, hi: f64::NEG_INFINITY };

    /// Computes the strip with two LPs (min and max of `c_x`) solved by clarabel.
    pub fn compute(g: &SupportGeometry) -> Result<Strip, EquilibriumError> {
        if g.count == 0 {
            return Ok(if g.weight > 0.0 { Strip::EMPTY } else { Strip { lo: f64::NEG_INFINITY, hi: f64::INFINITY } });
        }
        if g.weight <= 0.0 {
            // A horizontal wall: no in-plane load, zero forces balance any centre of mass.
            return Ok(Strip { lo: f64::NEG_INFINITY, hi: f64::INFINITY });
        }
        // With forces normalised by W: sum f = (0, 1) and c_x = sum p_j x f_j.
        let n = g.num_vars();
        let mut a_eq = vec![vec![0.0; n]; 2];
        let mut moment = vec![0.0; n];
        for k in 0..g.count {
            for (e, edge) in g.edges[k].iter().enumerate() {
                a_eq[0][2 * k + e] = edge.x;
                a_eq[1][2 * k + e] = edge.y;
                moment[2 * k + e] = cross(g.pos[k], *edge);
            }
        }
        let b_eq = [0.0, 1.0];
        let eval = |x: &[f64]| moment.iter().zip(x).map(|(m, v)| m * v).sum::<f64>();
        let lo = match solve_lp(&moment, &a_eq, &b_eq, &[], &[])? {
            LpOutcome::Solved(x) => eval(&x) + STRIP_MARGIN,
            LpOutcome::Infeasible => return Ok(Strip::EMPTY),
            LpOutcome::Unbounded => f64::NEG_INFINITY,
        };
        let neg: Vec<f64> = moment.iter().map(|m| -m).collect();
        let hi = match solve_lp(&neg, &a_eq, &b_eq, &[], &[])? {
            LpOutcome::Solved(x) => eval(&x) - STRIP_MARGIN,
            LpOutcome::Infeasible => return Ok(Strip::EMPTY),
            LpOutcome::Unbounded => f64::INFINITY,
        };
        Ok(Strip { lo, hi })
    }

    /// Whether `c_x` lies in the strip.
    #[inline]
    pub fn contains(&self, cx: f64) -> bool {
        self.lo <= cx && cx <= self.hi
    }

    /// Whether no centre of mass is feasible.
    pub fn is_empty(&self) -> bool {
        // Bounds are never NaN (they come from LP values or infinities).
        self.lo > self.hi
    }
}

/// A thread-safe cache of strips keyed by the (unordered) set of support holds.
///
/// A strip depends only on the support holds and the terrain's friction, so one cache serves one terrain.
#[derive(Debug, Default)]
pub struct StripCache {
    map: RwLock<HashMap<[Option<HoldId>; NUM_LIMBS], Strip>>,
}

impl StripCache {
    /// An empty cache.
    pub fn new() -> StripCache {
        StripCache::default()
    }

    /// The strip of `g`, whose support holds are `holds` (any order), computed on first use.
    pub fn get(&self, holds: [Option<HoldId>; NUM_LIMBS], g: &SupportGeometry) -> Result<Strip, EquilibriumError> {
        let mut key = holds;
        key.sort();
        if let Some(s) = self.map.read().unwrap_or_else(|p| p.into_inner()).get(&key) {
            return Ok(*s);
        }
        let s = Strip::compute(g)?;
        self.map.write().unwrap_or_else(|p| p.into_inner()).insert(key, s);
        Ok(s)
    }

    /// Number of cached strips.
    pub fn len(&self) -> usize {
        self.map.read().unwrap_or_else(|p| p.into_inner()).len()
    }

    /// Whether the cache is empty.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}
