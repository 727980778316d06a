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
    let (rows, cols) = (3 + lp.m_in, lp.n + lp.m_in);
    // The support sets the planners meet (three or four limbs, torque limits on) get a tableau of exactly
    // their size, so that every loop has a constant length; the arithmetic, and so the verdict, is the same.
    match (lp.n, lp.m_in) {
        (6, 12) => solve::<15, 18>(lp, 15, 18),
        (8, 16) => solve::<19, 24>(lp, 19, 24),
        _ => solve::<ROWS, COLS>(lp, rows, cols),
    }
}

/// The phase-I simplex on an `R x C` tableau of which the first `rows x cols` are used.
#[inline(always)]
fn solve<const R: usize, const C: usize>(lp: &EquilibriumLp, rows: usize, cols: usize) -> Option<bool> {
    let n = lp.n;
    let mut t = [[0.0f64; C]; R];
    let mut rhs = [0.0f64; R];
    let mut basis = [ARTIFICIAL; R];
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
    let mut z = [0.0f64; C];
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
#[inline(always)]
fn pivot<const R: usize, const C: usize>(
    t: &mut [[f64; C]; R],
    rhs: &mut [f64; R],
    z: &mut [f64; C],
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

#[cfg(test)]
mod tests {
    use super::*;

    /// Random LPs of three- and four-limb support sets, shaped like the planners' (cone edges about the
    /// normal, arms of a limb's length, torque limits near the loads): the tableau of the support set's exact
    /// size gives the same verdict as the general one, and both verdicts occur.
    #[test]
    fn exact_sizes_agree_with_the_general_tableau() {
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        let mut verdicts = [0usize; 2];
        for i in 0..4000 {
            let k = 3 + i % 2;
            let mut lp = EquilibriumLp {
                n: 2 * k,
                a_eq: [[0.0; MAX_VARS]; 3],
                b_eq: [0.0, 1.0, 0.0],
                m_in: 4 * k,
                a_in: [[0.0; MAX_VARS]; MAX_TORQUE_ROWS],
                b_in: [0.0; MAX_TORQUE_ROWS],
                unsupported_torques_ok: true,
            };
            for j in 0..k {
                let (nx, ny) = (0.6 * next(), 1.0 + 0.3 * next());
                let arm = (0.3 * next(), 0.3 * next());
                for (e, mu) in [0.5, -0.5].into_iter().enumerate() {
                    let (ex, ey) = (nx - mu * ny, ny + mu * nx);
                    let c = 2 * j + e;
                    lp.a_eq[0][c] = ex;
                    lp.a_eq[1][c] = ey;
                    lp.a_eq[2][c] = arm.0 * ey - arm.1 * ex;
                    for t in 0..2 {
                        let rx = 0.2 * next() * ey - 0.2 * next() * ex;
                        lp.a_in[4 * j + 2 * t][c] = -rx;
                        lp.a_in[4 * j + 2 * t + 1][c] = rx;
                    }
                }
                for row in 4 * j..4 * j + 4 {
                    lp.b_in[row] = 0.1 + 0.1 * next();
                }
            }
            let general = solve::<ROWS, COLS>(&lp, 3 + lp.m_in, lp.n + lp.m_in);
            assert_eq!(feasible(&lp), general, "instance {i}");
            if let Some(v) = general {
                verdicts[v as usize] += 1;
            }
        }
        assert!(verdicts[0] > 100 && verdicts[1] > 100, "verdicts (infeasible, feasible): {verdicts:?}");
    }
}
