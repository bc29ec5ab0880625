//! `#[pyfunction]` wrapper of the squared Smith Gramian factors of a
//! discrete-time system (for tests and benchmarks; not wired into the public
//! API yet).

use crate::convert::{parallelism, view};
use crate::errors::run;
use crate::sign::{factors_to_py, Arr, FactorReport};
use gramian_core::linalg::smith::{gramian_factors_smith as factors, SmithFailure, SmithOptions};
use numpy::PyReadonlyArray2;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Stein Gramian factors by the squared Smith iteration: `(R, L, info)` with
/// `P = R Rᵀ`, `Q = L Lᵀ`; `info` has the keys of `gramian_factors_sign`:
/// `certified`, `reason` (None or the failure message), `failure` (None or its
/// kind), `iterations`, `distance` (the larger relative size of the newest
/// blocks), `rcond` (the stability margin proved, `1 − radius_bound`),
/// `residual_c`, `residual_o`, `rank_c`, `rank_o`, `max_rank_c`, `max_rank_o`;
/// and `radius_bound` (Gelfand's upper bound on the spectral radius).
/// `max_iter`, `max_rank_ratio` and `compression` (multiple of `√(n ε)`)
/// override the core's defaults (tests, benchmarks).
#[pyfunction]
#[pyo3(signature = (a, b, c, max_iter=None, max_rank_ratio=None, compression=None))]
fn gramian_factors_smith<'py>(
    py: Python<'py>,
    a: PyReadonlyArray2<'py, f64>,
    b: PyReadonlyArray2<'py, f64>,
    c: PyReadonlyArray2<'py, f64>,
    max_iter: Option<usize>,
    max_rank_ratio: Option<f64>,
    compression: Option<f64>,
) -> PyResult<(Arr<'py>, Arr<'py>, Bound<'py, PyDict>)> {
    let (av, bv, cv) = (view(&a, "a")?, view(&b, "b")?, view(&c, "c")?);
    let mut opts = SmithOptions::default();
    if let Some(k) = max_iter {
        opts.max_iter = k;
    }
    if let Some(x) = max_rank_ratio {
        opts.max_rank_ratio = x;
    }
    if let Some(x) = compression {
        opts.compression = x;
    }
    let s = run(py, || factors(av, bv, cv, parallelism(av.nrows()), &opts))?;
    let i = &s.info;
    let report = FactorReport {
        failure: i.failure.map(|f| (f.to_string(), kind(f))),
        iterations: i.iterations,
        distance: i.block_c.max(i.block_o),
        rcond: 1.0 - i.radius_bound,
        residuals: (i.residual_c, i.residual_o),
        max_ranks: (i.max_rank_c, i.max_rank_o),
    };
    let (r, l, info) = factors_to_py(py, &s.r, &s.l, report)?;
    info.set_item("radius_bound", i.radius_bound)?;
    Ok((r, l, info))
}

/// A short name of the failure kind.
fn kind(f: SmithFailure) -> &'static str {
    match f {
        SmithFailure::NotStable { .. } => "not_stable",
        SmithFailure::Breakdown { .. } => "breakdown",
        SmithFailure::RankLimit { .. } => "rank_limit",
        SmithFailure::IterationLimit { .. } => "iteration_limit",
        SmithFailure::Residual { .. } => "residual",
        _ => "other",
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(gramian_factors_smith, m)?)?;
    Ok(())
}
