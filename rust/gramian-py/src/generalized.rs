//! `#[pyfunction]` wrappers of the generalized (bilinear / state-affine)
//! Stein and Lyapunov solvers of `gramian_core::linalg::generalized`.

use crate::convert::{parallelism, to_numpy, view};
use crate::errors::run;
use faer::{MatRef, Par};
use gramian_core::linalg::generalized::{
    solve_generalized_lyapunov, solve_generalized_stein, GeneralizedOptions, GeneralizedSolution,
};
use numpy::{PyArray2, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

type Arr<'py> = Bound<'py, PyArray2<f64>>;

/// The solution and its report: `(X, info)` with `info` holding `iterations`,
/// `residual`, `spectral_radius` (estimate of ρ(L⁻¹Π)) and `power_steps`.
fn to_py<'py>(py: Python<'py>, s: GeneralizedSolution) -> PyResult<(Arr<'py>, Bound<'py, PyDict>)> {
    let info = PyDict::new(py);
    info.set_item("iterations", s.iterations)?;
    info.set_item("residual", s.residual)?;
    info.set_item("spectral_radius", s.spectral_radius)?;
    info.set_item("power_steps", s.power_steps)?;
    Ok((to_numpy(py, &s.x), info))
}

fn options(tol: Option<f64>, max_iter: Option<usize>) -> GeneralizedOptions {
    let mut o = GeneralizedOptions::default();
    if let Some(t) = tol {
        o.tol = t;
    }
    if let Some(k) = max_iter {
        o.max_iter = k;
    }
    o
}

/// The kernels' common signature: `(a, n_list, q, trans, options, parallelism)`.
type Kernel = fn(
    MatRef<'_, f64>,
    &[MatRef<'_, f64>],
    MatRef<'_, f64>,
    bool,
    &GeneralizedOptions,
    Par,
) -> gramian_core::error::Result<GeneralizedSolution>;

/// Views the arguments, runs `kernel` without the GIL and converts its result.
#[allow(clippy::too_many_arguments)]
fn solve_with<'py>(
    py: Python<'py>,
    kernel: Kernel,
    a: PyReadonlyArray2<'py, f64>,
    n_list: Vec<PyReadonlyArray2<'py, f64>>,
    q: PyReadonlyArray2<'py, f64>,
    trans: bool,
    tol: Option<f64>,
    max_iter: Option<usize>,
) -> PyResult<(Arr<'py>, Bound<'py, PyDict>)> {
    let (av, qv) = (view(&a, "a")?, view(&q, "q")?);
    let nv: Vec<MatRef<'_, f64>> = n_list
        .iter()
        .enumerate()
        .map(|(i, m)| view(m, &format!("n_list[{i}]")))
        .collect::<PyResult<_>>()?;
    let opts = options(tol, max_iter);
    let s = run(py, || {
        kernel(av, &nv, qv, trans, &opts, parallelism(av.nrows()))
    })?;
    to_py(py, s)
}

/// `A X Aᵀ + Σ Nᵢ X Nᵢᵀ − X + Q = 0` (`trans`: `Aᵀ X A + Σ Nᵢᵀ X Nᵢ − X + Q = 0`):
/// returns `(X, info)`.
#[pyfunction]
#[pyo3(signature = (a, n_list, q, trans=false, tol=None, max_iter=None))]
fn solve_generalized_stein_real<'py>(
    py: Python<'py>,
    a: PyReadonlyArray2<'py, f64>,
    n_list: Vec<PyReadonlyArray2<'py, f64>>,
    q: PyReadonlyArray2<'py, f64>,
    trans: bool,
    tol: Option<f64>,
    max_iter: Option<usize>,
) -> PyResult<(Arr<'py>, Bound<'py, PyDict>)> {
    solve_with(
        py,
        solve_generalized_stein,
        a,
        n_list,
        q,
        trans,
        tol,
        max_iter,
    )
}

/// `A X + X Aᵀ + Σ Nᵢ X Nᵢᵀ + Q = 0` (`trans`: `Aᵀ X + X A + Σ Nᵢᵀ X Nᵢ + Q = 0`):
/// returns `(X, info)`.
#[pyfunction]
#[pyo3(signature = (a, n_list, q, trans=false, tol=None, max_iter=None))]
fn solve_generalized_lyapunov_real<'py>(
    py: Python<'py>,
    a: PyReadonlyArray2<'py, f64>,
    n_list: Vec<PyReadonlyArray2<'py, f64>>,
    q: PyReadonlyArray2<'py, f64>,
    trans: bool,
    tol: Option<f64>,
    max_iter: Option<usize>,
) -> PyResult<(Arr<'py>, Bound<'py, PyDict>)> {
    solve_with(
        py,
        solve_generalized_lyapunov,
        a,
        n_list,
        q,
        trans,
        tol,
        max_iter,
    )
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(solve_generalized_stein_real, m)?)?;
    m.add_function(wrap_pyfunction!(solve_generalized_lyapunov_real, m)?)?;
    Ok(())
}
