//! The hot-path equilibrium test: a dedicated dense phase-I simplex for the tiny contact LP.
//!
//! The LP has at most 8 variables (cone multipliers), 3 equality rows and 16 torque rows. In standard form
//! every torque row gets a slack; rows whose slack cannot start basic (negative right-hand side, and the
//! three equalities) start on an *implicit* artificial variable. Phase I minimises the sum of the
//! artificials; the LP is feasible when that sum reaches zero (within [`FEASIBILITY_TOL`], in units of the
//! robot's weight). Artificial columns are never stored: once an artificial leaves the basis it may not
//! return, which is the textbook rule and keeps the tableau at `rows x (vars + slacks)`.
//!
//! Pivoting uses Dantzig's rule and switches to Bland's rule (which cannot cycle) after
//! [`DANTZIG_ITERATIONS`] pivots. Everything lives on the stack: no allocation per test.
//! If the iteration cap is ever reached the test returns `None` and the caller falls back to the
//! clarabel reference.

// Dense tableau kernels read most clearly with explicit row/column indices.
#![allow(clippy::needless_range_loop)]

use super::{EquilibriumLp, MAX_TORQUE_ROWS, MAX_VARS};

/// Phase-I objective (sum of artificials, normalised forces) below which the LP counts as feasible.
pub const FEASIBILITY_TOL: f64 = 1e-9;
/// Pivots under Dantzig's rule before switching to Bland's rule.
pub const DANTZIG_ITERATIONS: usize = 50;
/// Hard cap on pivots.
pub const MAX_ITERATIONS: usize = 500;

const ROWS: usize = 3 + MAX_TORQUE_ROWS;
const COLS: usize = MAX_VARS + MAX_TORQUE_ROWS;
const PIVOT_TOL: f64 = 1e-12;
const COST_TOL: f64 = 1e-12;
const ARTIFICIAL: usize = usize::MAX;

/// Whether the equilibrium LP is feasible; `None` if the simplex did not converge (never observed; the
/// caller then asks the reference solver).
pub fn feasible(lp: &EquilibriumLp) -> Option<bool> {
    if !lp.unsupported_torques_ok {
        return Some(false);
    }
    let n = lp.n;
    let rows = 3 + lp.m_in;
    let cols = n + lp.m_in;
    let mut t = [[0.0f64; COLS]; ROWS];
    let mut rhs = [0.0f64; ROWS];
    let mut basis = [ARTIFICIAL; ROWS];
    for r in 0..3 {
        let sign = if lp.b_eq[r] < 0.0 { -1.0 } else { 1.0 };
        for c in 0..n {
            t[r][c] = sign * lp.a_eq[r][c];
        }
        rhs[r] = sign * lp.b_eq[r];
    }
    for i in 0..lp.m_in {
        let r = 3 + i;
        let sign = if lp.b_in[i] < 0.0 { -1.0 } else { 1.0 };
        for c in 0..n {
            t[r][c] = sign * lp.a_in[i][c];
        }
        t[r][n + i] = sign;
        rhs[r] = sign * lp.b_in[i];
        if sign > 0.0 {
            basis[r] = n + i;
        }
    }
    // Phase-I objective row: z = sum of artificials = z_rhs - z . x_nonbasic.
    let mut z = [0.0f64; COLS];
    let mut z_rhs = 0.0;
    for r in 0..rows {
        if basis[r] == ARTIFICIAL {
            for c in 0..cols {
                z[c] += t[r][c];
            }
            z_rhs += rhs[r];
        }
    }
    for iter in 0..MAX_ITERATIONS {
        if z_rhs <= FEASIBILITY_TOL {
            return Some(true);
        }
        // Entering column: increasing it lowers z.
        let bland = iter >= DANTZIG_ITERATIONS;
        let mut enter = usize::MAX;
        let mut best = COST_TOL;
        for c in 0..cols {
            if z[c] > best {
                enter = c;
                if bland {
                    break;
                }
                best = z[c];
            }
        }
        if enter == usize::MAX {
            return Some(false);
        }
        // Ratio test; ties prefer driving out an artificial, then the lowest basis index (Bland).
        let mut leave = usize::MAX;
        let mut best_ratio = f64::INFINITY;
        for r in 0..rows {
            let a = t[r][enter];
            if a > PIVOT_TOL {
                let ratio = rhs[r] / a;
                let better = if ratio < best_ratio - 1e-15 {
                    true
                } else if ratio <= best_ratio + 1e-15 && leave != usize::MAX {
                    let (cur, new) = (basis[leave], basis[r]);
                    cur != ARTIFICIAL && (new == ARTIFICIAL || new < cur)
                } else {
                    false
                };
                if better {
                    best_ratio = ratio;
                    leave = r;
                }
            }
        }
        if leave == usize::MAX {
            // z is bounded below by 0, so this can only be round-off.
            return None;
        }
        pivot(&mut t, &mut rhs, &mut z, &mut z_rhs, rows, cols, leave, enter);
        basis[leave] = enter;
    }
    None
}

#[allow(clippy::too_many_arguments)]
#[inline]
fn pivot(
    t: &mut [[f64; COLS]; ROWS],
    rhs: &mut [f64; ROWS],
    z: &mut [f64; COLS],
    z_rhs: &mut f64,
    rows: usize,
    cols: usize,
    pr: usize,
    pc: usize,
) {
    let inv = 1.0 / t[pr][pc];
    for c in 0..cols {
        t[pr][c] *= inv;
    }
    rhs[pr] *= inv;
    t[pr][pc] = 1.0;
    let prow = t[pr];
    let prhs = rhs[pr];
    for r in 0..rows {
        if r == pr {
            continue;
        }
        let f = t[r][pc];
        if f != 0.0 {
            for c in 0..cols {
                t[r][c] -= f * prow[c];
            }
            t[r][pc] = 0.0;
            rhs[r] -= f * prhs;
            if rhs[r] < 0.0 && rhs[r] > -1e-13 {
                rhs[r] = 0.0;
            }
        }
    }
    let f = z[pc];
    for c in 0..cols {
        z[c] -= f * prow[c];
    }
    z[pc] = 0.0;
    *z_rhs -= f * prhs;
}
