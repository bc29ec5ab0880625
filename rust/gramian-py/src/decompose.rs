//! `#[pyfunction]` wrapper of the stable/antistable decomposition.

use crate::convert::{parallelism, to_numpy, view};
use crate::errors::run;
use gramian_core::mor::decompose;
use numpy::{PyArray2, PyReadonlyArray2};
use pyo3::prelude::*;

type Arr<'py> = Bound<'py, PyArray2<f64>>;
type DecompositionPy<'py> = (
    (Arr<'py>, Arr<'py>, Arr<'py>),
    (Arr<'py>, Arr<'py>, Arr<'py>),
    Arr<'py>,
    Arr<'py>,
    f64,
    f64,
    f64,
    f64,
    f64,
);

/// `((A_s, B_s, C_s), (A_u, B_u, C_u), S, S⁻¹, ‖Y‖_F, rcond, cond, absolute margin, amplification)`
/// with `S⁻¹ A S = diag(A_s, A_u)`; stable means `Re λ < −margin·ν` (continuous)
/// or `|λ| < 1 − margin·max(1, ν)` (discrete), `ν` the balanced norm of `A`.
#[pyfunction]
fn stable_antistable<'py>(
    py: Python<'py>,
    a: PyReadonlyArray2<'py, f64>,
    b: PyReadonlyArray2<'py, f64>,
    c: PyReadonlyArray2<'py, f64>,
    discrete: bool,
    margin: f64,
) -> PyResult<DecompositionPy<'py>> {
    let (av, bv, cv) = (view(&a, "A")?, view(&b, "B")?, view(&c, "C")?);
    let dec = run(py, || {
        decompose::stable_antistable(av, bv, cv, discrete, margin, parallelism(av.nrows()))
    })?;
    let part = |t: &decompose::Triple| (to_numpy(py, &t.a), to_numpy(py, &t.b), to_numpy(py, &t.c));
    Ok((
        part(&dec.stable),
        part(&dec.unstable),
        to_numpy(py, &dec.t),
        to_numpy(py, &dec.ti),
        dec.y_norm,
        dec.rcond,
        dec.cond,
        dec.margin,
        dec.amplification,
    ))
}

/// `‖D⁻¹ A D‖_F` after diagonal (Parlett–Reinsch) balancing: the scale of `A`'s
/// eigenvalue errors.
#[pyfunction]
fn balanced_norm(a: PyReadonlyArray2<'_, f64>) -> PyResult<f64> {
    let av = view(&a, "A")?;
    if av.nrows() != av.ncols() {
        return Err(pyo3::exceptions::PyValueError::new_err("A must be square"));
    }
    Ok(decompose::balanced_norm(av))
}

/// The default relative stability margin of [`stable_antistable`].
#[pyfunction]
fn default_stability_margin() -> f64 {
    decompose::DEFAULT_MARGIN
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(stable_antistable, m)?)?;
    m.add_function(wrap_pyfunction!(default_stability_margin, m)?)?;
    m.add_function(wrap_pyfunction!(balanced_norm, m)?)?;
    Ok(())
}
