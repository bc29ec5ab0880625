//! Frequency- and time-limited Gramians and their balancing
//! (`gramian_core::mor::limited`): conversion and GIL release only.

use crate::balance::PyBalancer;
use crate::convert::{parallelism, to_numpy, view};
use crate::errors::run;
use gramian_core::mor::limited::{self, Limit};
use numpy::{PyArray2, PyReadonlyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

type Arr<'py> = Bound<'py, PyArray2<f64>>;

fn parse_limit(kind: &str, lo: f64, hi: f64) -> PyResult<Limit> {
    match kind {
        "frequency" => Ok(Limit::Frequency(lo, hi)),
        "time" => Ok(Limit::Time(lo, hi)),
        _ => Err(PyValueError::new_err(format!(
            "kind must be 'frequency' or 'time', got {kind:?}"
        ))),
    }
}

/// The limited Gramians `(P_L, Q_L)` of the stable continuous-time `(A, B, C)`:
/// `kind` 'frequency' (band `lo ≤ |ω| ≤ hi`) or 'time' (`lo ≤ t ≤ hi`);
/// `hi` may be `inf`.
#[pyfunction]
fn limited_gramians<'py>(
    py: Python<'py>,
    a: PyReadonlyArray2<'_, f64>,
    b: PyReadonlyArray2<'_, f64>,
    c: PyReadonlyArray2<'_, f64>,
    kind: &str,
    lo: f64,
    hi: f64,
) -> PyResult<(Arr<'py>, Arr<'py>)> {
    let (av, bv, cv) = (view(&a, "A")?, view(&b, "B")?, view(&c, "C")?);
    let limit = parse_limit(kind, lo, hi)?;
    let par = parallelism(av.nrows());
    let (p, q) = run(py, || {
        Ok(limited::limited_gramians(av, bv, cv, limit, par)?.original(par))
    })?;
    Ok((to_numpy(py, &p), to_numpy(py, &q)))
}

/// Balancing data of the limited Gramians (negative part dropped) and, per
/// Gramian (controllability, observability), `(λ_min/λ_max, number dropped)`.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
#[allow(clippy::type_complexity)]
fn limited_balancer(
    py: Python<'_>,
    a: PyReadonlyArray2<'_, f64>,
    b: PyReadonlyArray2<'_, f64>,
    c: PyReadonlyArray2<'_, f64>,
    d: PyReadonlyArray2<'_, f64>,
    kind: &str,
    lo: f64,
    hi: f64,
) -> PyResult<(PyBalancer, ((f64, usize), (f64, usize)))> {
    let (av, bv, cv, dv) = (
        view(&a, "A")?,
        view(&b, "B")?,
        view(&c, "C")?,
        view(&d, "D")?,
    );
    let limit = parse_limit(kind, lo, hi)?;
    let out = run(py, || {
        limited::limited_balancer(av, bv, cv, dv, limit, parallelism(av.nrows()))
    })?;
    let [nc, no] = out.negative;
    Ok((
        PyBalancer {
            inner: out.balancer,
        },
        (nc, no),
    ))
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(limited_gramians, m)?)?;
    m.add_function(wrap_pyfunction!(limited_balancer, m)?)
}
