//! The hot-path equilibrium test: a dedicated dense phase-I simplex for the tiny contact LP.
//!
//! The LP has at most 8 variables (cone multipliers), 3 equality rows and 16 torque rows. In standard form
//! every torque row gets a slack; rows whose slack cannot start basic (negative right-hand side, and the
//! three equalities) start on an *implicit* artificial variable. Phase I minimises the sum of the
//! artificials; the LP is feasible when that sum reaches zero (within [`FEASIBILITY_TOL`], in units of the
//! robot's weight). Artificial columns are never stored: once an artificial leaves the basis it may not
//! return, which is the textbook rule and keeps the tableau at `rows x (vars + slacks)`.
//!
//! The torque rows come in pairs, `-g.l <= T - tau0` and `g.l <= T + tau0` for each joint, so the hot path
//! keeps one row per joint with its slack bounded by `[0, 2T]` (a bounded-variable simplex: 9 x 12 for a
//! three-limb support set instead of 15 x 18, 11 x 16 for four instead of 19 x 24), on tableaux of exactly
//! that size. [`general`] is the unbounded form on the largest tableau, for any other LP and as the
//! reference in the tests; on the planners' LPs both give the same verdicts (docs/performance.md).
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
    // The support sets the planners meet (three or four limbs, torque limits on) are solved on the bounded
    // tableau of exactly their size, so that every loop has a constant length; any other shape, or torque
    // rows that are not `-g, +g` pairs, on the general tableau.
    let bounded = match (lp.n, lp.m_in) {
        (6, 12) => solve_bounded::<9, 12>(lp),
        (8, 16) => solve_bounded::<11, 16>(lp),
        _ => None,
    };
    bounded.unwrap_or_else(|| solve::<ROWS, COLS>(lp, 3 + lp.m_in, lp.n + lp.m_in))
}

/// [`feasible`] on the general tableau: one row and one slack per torque row. The reference for the
/// bounded tableau in the tests.
pub fn general(lp: &EquilibriumLp) -> Option<bool> {
    if !lp.unsupported_torques_ok {
        return Some(false);
    }
    solve::<ROWS, COLS>(lp, 3 + lp.m_in, lp.n + lp.m_in)
}

/// The phase-I simplex with each torque's two rows as one: `-g.l + s = T - tau0` with the slack bounded,
/// `0 <= s <= 2T` (the `+g` row's slack is `2T - s`). Half the rows and columns of the general tableau; a
/// nonbasic slack sits at either bound, and the ratio test also stops a basic slack at its upper bound or
/// the entering one at its own (a bound flip, no pivot). `None` when the torque rows are not in pairs (the
/// caller then uses the general tableau); otherwise the verdict as [`feasible`] gives it. `R = 3 + p` and
/// `C = n + p` for `p` torques.
#[inline(always)]
fn solve_bounded<const R: usize, const C: usize>(lp: &EquilibriumLp) -> Option<Option<bool>> {
    let n = lp.n;
    let mut t = [[0.0f64; C]; R];
    // Values of the basic variables, each column's upper bound, and which nonbasic columns sit at it.
    let mut beta = [0.0f64; R];
    let mut basis = [ARTIFICIAL; R];
    let mut upper = [f64::INFINITY; C];
    let mut at_upper = [false; C];
    equality_rows(lp, &mut t, &mut beta);
    for i in 0..R - 3 {
        let (neg, pos) = (&lp.a_in[2 * i], &lp.a_in[2 * i + 1]);
        if (0..n).any(|c| pos[c] != -neg[c]) {
            return None;
        }
        let (b, u) = (lp.b_in[2 * i], lp.b_in[2 * i] + lp.b_in[2 * i + 1]);
        if u.is_nan() {
            return None;
        }
        if u < 0.0 {
            // -g.l <= b and g.l <= u - b cannot both hold.
            return Some(Some(false));
        }
        let (r, s) = (3 + i, n + i);
        upper[s] = u;
        // The slack starts basic when `b` is within its bounds; otherwise at the bound `b` lies beyond, with
        // the row on an artificial (the row negated when `b < 0`, so the artificial's value is positive).
        let sign = if b < 0.0 { -1.0 } else { 1.0 };
        for c in 0..n {
            t[r][c] = sign * neg[c];
        }
        t[r][s] = sign;
        if b < 0.0 {
            beta[r] = -b;
        } else if b > u {
            at_upper[s] = true;
            beta[r] = b - u;
        } else {
            basis[r] = s;
            beta[r] = b;
        }
    }
    let mut z = [0.0f64; C];
    for r in 0..R {
        if basis[r] == ARTIFICIAL {
            for c in 0..C {
                z[c] += t[r][c];
            }
        }
    }
    let sum_artificials = |beta: &[f64; R], basis: &[usize; R]| -> f64 {
        (0..R).filter(|&r| basis[r] == ARTIFICIAL).map(|r| beta[r]).sum()
    };
    let mut w = sum_artificials(&beta, &basis);
    for iter in 0..MAX_ITERATIONS {
        if w <= FEASIBILITY_TOL {
            return Some(Some(true));
        }
        // Entering column: moving it off its bound lowers w (up from 0, down from its upper bound).
        let enter = entering(C, iter, |c| if at_upper[c] { -z[c] } else { z[c] });
        if enter == usize::MAX {
            return Some(Some(false));
        }
        let dir = if at_upper[enter] { -1.0 } else { 1.0 };
        // Ratio test: a basic variable reaching 0, a basic slack reaching its upper bound, or the entering
        // column reaching its other bound (taken on ties). Ties among rows as in the general tableau.
        let mut leave = usize::MAX;
        let mut leave_to_upper = false;
        let mut best_ratio = upper[enter];
        for r in 0..R {
            let a = t[r][enter] * dir;
            let (ratio, to_upper) = if a > PIVOT_TOL {
                (beta[r] / a, false)
            } else if a < -PIVOT_TOL && basis[r] != ARTIFICIAL && upper[basis[r]].is_finite() {
                (((upper[basis[r]] - beta[r]) / -a).max(0.0), true)
            } else {
                continue;
            };
            if replaces(ratio, best_ratio, leave, r, &basis) {
                best_ratio = ratio;
                leave = r;
                leave_to_upper = to_upper;
            }
        }
        if !best_ratio.is_finite() {
            // w is bounded below by 0, so this can only be round-off.
            return Some(None);
        }
        let step = dir * best_ratio;
        for r in 0..R {
            if r != leave {
                beta[r] -= t[r][enter] * step;
                if beta[r] < 0.0 && beta[r] > -1e-13 {
                    beta[r] = 0.0;
                }
            }
        }
        if leave == usize::MAX {
            at_upper[enter] = !at_upper[enter];
        } else {
            let from = if at_upper[enter] { upper[enter] } else { 0.0 };
            let old = basis[leave];
            if old != ARTIFICIAL {
                at_upper[old] = leave_to_upper;
            }
            at_upper[enter] = false;
            beta[leave] = from + step;
            pivot(&mut t, None, &mut z, R, C, leave, enter);
            basis[leave] = enter;
        }
        w = sum_artificials(&beta, &basis);
    }
    Some(None)
}

/// The phase-I simplex on an `R x C` tableau of which the first `rows x cols` are used.
#[inline(always)]
fn solve<const R: usize, const C: usize>(lp: &EquilibriumLp, rows: usize, cols: usize) -> Option<bool> {
    let n = lp.n;
    let mut t = [[0.0f64; C]; R];
    let mut rhs = [0.0f64; R];
    let mut basis = [ARTIFICIAL; R];
    equality_rows(lp, &mut t, &mut rhs);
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
        let enter = entering(cols, iter, |c| z[c]);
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
                if replaces(ratio, best_ratio, leave, r, &basis) {
                    best_ratio = ratio;
                    leave = r;
                }
            }
        }
        if leave == usize::MAX {
            // z is bounded below by 0, so this can only be round-off.
            return None;
        }
        pivot(&mut t, Some((&mut rhs, &mut z_rhs)), &mut z, rows, cols, leave, enter);
        basis[leave] = enter;
    }
    None
}

/// Writes the three equality rows (force balance and moment), each negated where its right-hand side is
/// negative, so that their artificials start at non-negative values.
#[inline(always)]
fn equality_rows<const R: usize, const C: usize>(lp: &EquilibriumLp, t: &mut [[f64; C]; R], values: &mut [f64; R]) {
    for r in 0..3 {
        let sign = if lp.b_eq[r] < 0.0 { -1.0 } else { 1.0 };
        for c in 0..lp.n {
            t[r][c] = sign * lp.a_eq[r][c];
        }
        values[r] = sign * lp.b_eq[r];
    }
}

/// The entering column among `0..cols` by its `score` (how fast moving it lowers the sum of artificials):
/// the largest above [`COST_TOL`] (Dantzig's rule), or from pivot [`DANTZIG_ITERATIONS`] on the first
/// (Bland's rule); `usize::MAX` when none lowers it.
#[inline(always)]
fn entering(cols: usize, iter: usize, score: impl Fn(usize) -> f64) -> usize {
    let bland = iter >= DANTZIG_ITERATIONS;
    let mut enter = usize::MAX;
    let mut best = COST_TOL;
    for c in 0..cols {
        let v = score(c);
        if v > best {
            enter = c;
            if bland {
                break;
            }
            best = v;
        }
    }
    enter
}

/// Whether row `r`, whose ratio is `ratio`, replaces the ratio test's choice so far (`leave`, at
/// `best_ratio`): a smaller ratio, or on a tie one that drives out an artificial, then the lower basis index
/// (Bland).
#[inline(always)]
fn replaces(ratio: f64, best_ratio: f64, leave: usize, r: usize, basis: &[usize]) -> bool {
    if ratio < best_ratio - 1e-15 {
        true
    } else if ratio <= best_ratio + 1e-15 && leave != usize::MAX {
        let (cur, new) = (basis[leave], basis[r]);
        cur != ARTIFICIAL && (new == ARTIFICIAL || new < cur)
    } else {
        false
    }
}

/// Pivots the tableau `t` and the objective row `z` on `(pr, pc)`; `rhs`, the right-hand sides and the
/// objective's value, where the tableau keeps them (the bounded form keeps the basic values itself).
#[inline(always)]
fn pivot<const R: usize, const C: usize>(
    t: &mut [[f64; C]; R],
    mut rhs: Option<(&mut [f64; R], &mut f64)>,
    z: &mut [f64; C],
    rows: usize,
    cols: usize,
    pr: usize,
    pc: usize,
) {
    let inv = 1.0 / t[pr][pc];
    for c in 0..cols {
        t[pr][c] *= inv;
    }
    let prhs = match &mut rhs {
        Some((rhs, _)) => {
            rhs[pr] *= inv;
            rhs[pr]
        }
        None => 0.0,
    };
    t[pr][pc] = 1.0;
    let prow = t[pr];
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
            if let Some((rhs, _)) = &mut rhs {
                rhs[r] -= f * prhs;
                if rhs[r] < 0.0 && rhs[r] > -1e-13 {
                    rhs[r] = 0.0;
                }
            }
        }
    }
    let f = z[pc];
    for c in 0..cols {
        z[c] -= f * prow[c];
    }
    z[pc] = 0.0;
    if let Some((_, z_rhs)) = rhs {
        *z_rhs -= f * prhs;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Random LPs of three- and four-limb support sets, shaped like the planners' (cone edges about the
    /// normal, arms of a limb's length, torque limits near the loads, weight torques that sometimes exceed
    /// the limit on their own): the bounded tableau gives the general tableau's verdict, and both verdicts
    /// occur, as do torque rows that start on an artificial.
    #[test]
    fn bounded_tableau_agrees_with_the_general_one() {
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        let (mut verdicts, mut beyond_limit) = ([0usize; 2], 0);
        for i in 0..20_000 {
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
                let lever: [(f64, f64); 2] = std::array::from_fn(|_| (0.2 * next(), 0.2 * next()));
                for (e, mu) in [0.5, -0.5].into_iter().enumerate() {
                    let (ex, ey) = (nx - mu * ny, ny + mu * nx);
                    let c = 2 * j + e;
                    lp.a_eq[0][c] = ex;
                    lp.a_eq[1][c] = ey;
                    lp.a_eq[2][c] = arm.0 * ey - arm.1 * ex;
                    for (t, (lx, ly)) in lever.iter().enumerate() {
                        let rx = lx * ey - ly * ex;
                        lp.a_in[4 * j + 2 * t][c] = -rx;
                        lp.a_in[4 * j + 2 * t + 1][c] = rx;
                    }
                }
                for t in 0..2 {
                    let (limit, tau0) = (0.12 + 0.08 * next(), 0.15 * next());
                    lp.b_in[4 * j + 2 * t] = limit - tau0;
                    lp.b_in[4 * j + 2 * t + 1] = limit + tau0;
                    beyond_limit += usize::from(tau0.abs() > limit);
                }
            }
            let general = general(&lp);
            assert_eq!(feasible(&lp), general, "instance {i}");
            if let Some(v) = general {
                verdicts[v as usize] += 1;
            }
        }
        assert!(verdicts[0] > 1000 && verdicts[1] > 1000, "verdicts (infeasible, feasible): {verdicts:?}");
        assert!(beyond_limit > 1000, "weight torques beyond the limit: {beyond_limit}");
    }

    /// Torque rows that are not `-g, +g` pairs are solved on the general tableau.
    #[test]
    fn unpaired_rows_use_the_general_tableau() {
        let mut lp = EquilibriumLp {
            n: 6,
            a_eq: [[1.0, -1.0, 1.0, -1.0, 1.0, -1.0, 0.0, 0.0], [1.0; MAX_VARS], [0.0; MAX_VARS]],
            b_eq: [0.0, 1.0, 0.0],
            m_in: 12,
            a_in: [[0.0; MAX_VARS]; MAX_TORQUE_ROWS],
            b_in: [1.0; MAX_TORQUE_ROWS],
            unsupported_torques_ok: true,
        };
        assert_eq!(solve_bounded::<9, 12>(&lp), Some(Some(true)));
        lp.a_in[1][0] = 5.0;
        assert_eq!(solve_bounded::<9, 12>(&lp), None);
        assert_eq!(feasible(&lp), general(&lp));
    }
}
