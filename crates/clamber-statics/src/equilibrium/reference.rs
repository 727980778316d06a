//! The reference equilibrium test: the per-configuration LP solved with clarabel.
//!
//! Slow (tens of microseconds, measured in `docs/performance.md`) but an independent, general-purpose
//! interior-point solver. Used to validate [`super::fast`], as its fallback, and to check the strips
//! ([`Strip::compute_reference`](super::Strip::compute_reference)).

use super::{EquilibriumError, EquilibriumLp};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};

/// The outcome of an LP solved by clarabel.
pub(crate) enum LpOutcome {
    /// Solved; the primal solution.
    Solved(Vec<f64>),
    /// Certified infeasible.
    Infeasible,
    /// Certified unbounded (dual infeasible).
    Unbounded,
}

/// Solves `min q.x  s.t.  a_eq x = b_eq,  x >= 0,  a_in x <= b_in` with clarabel.
pub(crate) fn solve_lp(
    q: &[f64],
    a_eq: &[Vec<f64>],
    b_eq: &[f64],
    a_in: &[Vec<f64>],
    b_in: &[f64],
) -> Result<LpOutcome, EquilibriumError> {
    let n = q.len();
    // Rows: equalities (zero cone), then -x <= 0 and a_in x <= b_in (non-negative cone).
    let mut rows: Vec<Vec<f64>> = Vec::with_capacity(a_eq.len() + n + a_in.len());
    let mut b = Vec::with_capacity(rows.capacity());
    rows.extend(a_eq.iter().cloned());
    b.extend_from_slice(b_eq);
    for i in 0..n {
        let mut r = vec![0.0; n];
        r[i] = -1.0;
        rows.push(r);
        b.push(0.0);
    }
    rows.extend(a_in.iter().cloned());
    b.extend_from_slice(b_in);
    let a = CscMatrix::from(rows.iter().map(|r| r.iter()));
    let p = CscMatrix::zeros((n, n));
    let cones = [SupportedConeT::ZeroConeT(a_eq.len()), SupportedConeT::NonnegativeConeT(n + a_in.len())];
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .max_iter(200)
        .build()
        .map_err(|e| EquilibriumError::Setup(e.to_string()))?;
    let mut solver =
        DefaultSolver::new(&p, q, &a, &b, &cones, settings).map_err(|e| EquilibriumError::Setup(e.to_string()))?;
    solver.solve();
    match solver.solution.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => Ok(LpOutcome::Solved(solver.solution.x.clone())),
        SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => Ok(LpOutcome::Infeasible),
        SolverStatus::DualInfeasible | SolverStatus::AlmostDualInfeasible => Ok(LpOutcome::Unbounded),
        other => Err(EquilibriumError::Solver { status: format!("{other:?}") }),
    }
}

/// Whether the equilibrium LP has a solution, decided by clarabel. Also checks the torques of limbs that
/// carry no force.
pub fn feasible(lp: &EquilibriumLp) -> Result<bool, EquilibriumError> {
    Ok(solve(lp)?.is_some())
}

/// The normalised cone multipliers of a solution of the equilibrium LP, or `None` when it is infeasible.
pub fn solve(lp: &EquilibriumLp) -> Result<Option<Vec<f64>>, EquilibriumError> {
    if !lp.unsupported_torques_ok {
        return Ok(None);
    }
    let n = lp.n;
    let a_eq: Vec<Vec<f64>> = lp.a_eq.iter().map(|r| r[..n].to_vec()).collect();
    let a_in: Vec<Vec<f64>> = lp.a_in[..lp.m_in].iter().map(|r| r[..n].to_vec()).collect();
    // A pure feasibility problem (zero objective). Minimising the total cone multiplier instead was tried
    // and made clarabel stall (MaxIterations) on ordinary instances; with a zero objective it stalls only
    // on LPs very close to the feasibility boundary (counted by the `equilibrium_agreement` test).
    match solve_lp(&vec![0.0; n], &a_eq, &lp.b_eq, &a_in, &lp.b_in[..lp.m_in])? {
        LpOutcome::Solved(x) => Ok(Some(x)),
        LpOutcome::Infeasible => Ok(None),
        // With a zero objective the problem cannot be unbounded.
        LpOutcome::Unbounded => Err(EquilibriumError::Solver { status: "DualInfeasible".into() }),
    }
}
