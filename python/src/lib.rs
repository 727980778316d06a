//! # clamber-py
//!
//! The Python bindings of clamber: the native module `clamber._clamber` of the Python package `clamber`
//! (`python/`, built by maturin: `pip install ./python`). Every function is a conversion around the
//! umbrella crate's public API (`clamber::plan_default`'s `PlanJob`, `clamber::shipped`,
//! `clamber::verify`, `clamber::render`, `clamber::learn::pipeline`); the Python side adds the exception
//! classes and type stubs. `docs/python.md` is the user's guide.

mod convert;
mod errors;
mod interrupt;
mod learning;
mod planning;
mod problem;

use pyo3::prelude::*;

/// clamber's native module: problems, planning, plans, classifiers and learning (import `clamber`, which
/// re-exports all of it).
#[pymodule]
fn _clamber(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<problem::Robot>()?;
    m.add_class::<problem::Terrain>()?;
    m.add_class::<problem::Problem>()?;
    m.add_function(wrap_pyfunction!(problem::shipped_problems, m)?)?;
    m.add_function(wrap_pyfunction!(problem::random_problem, m)?)?;
    m.add_function(wrap_pyfunction!(problem::wall_problem, m)?)?;
    m.add_class::<planning::Plan>()?;
    m.add_class::<planning::Motion>()?;
    m.add_function(wrap_pyfunction!(planning::plan, m)?)?;
    m.add_function(wrap_pyfunction!(planning::default_settings, m)?)?;
    m.add_function(wrap_pyfunction!(planning::planners, m)?)?;
    m.add_class::<learning::Classifier>()?;
    m.add_function(wrap_pyfunction!(learning::shipped_classifiers, m)?)?;
    m.add_function(wrap_pyfunction!(learning::label, m)?)?;
    m.add_function(wrap_pyfunction!(learning::train, m)?)?;
    m.add_function(wrap_pyfunction!(learning::learn, m)?)?;
    Ok(())
}
