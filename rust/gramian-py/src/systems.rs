//! `#[pyfunction]` wrappers of the system-level kernels (frequency response,
//! norms, equilibration).

use crate::convert::{abcd_view, parallelism, to_numpy, view};
use crate::errors::run;
use faer::c64;
use gramian_core::mor::minimal;
use gramian_core::systems::equilibrate::Scope;
use gramian_core::systems::interconnect::System;
use gramian_core::systems::norms::Spectrum;
use gramian_core::systems::{equilibrate, frequency};
use numpy::ndarray::Array3;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArray3, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

type Arr<'py> = Bound<'py, PyArray2<f64>>;
type EquilibratedPy<'py> = (
    Arr<'py>,
    Arr<'py>,
    Arr<'py>,
    Bound<'py, PyArray1<f64>>,
    bool,
);

/// G(s_k) = C (s_k I − A)⁻¹ B + D at every point: array of shape (k, p, m).
#[pyfunction]
fn transfer_values<'py>(
    py: Python<'py>,
    a: PyReadonlyArray2<'py, f64>,
    b: PyReadonlyArray2<'py, f64>,
    c: PyReadonlyArray2<'py, f64>,
    d: PyReadonlyArray2<'py, f64>,
    s: PyReadonlyArray1<'py, c64>,
) -> PyResult<Bound<'py, PyArray3<c64>>> {
    let System {
        a: av,
        b: bv,
        c: cv,
        d: dv,
    } = abcd_view(&a, &b, &c, &d)?;
    let points = s
        .as_slice()
        .map_err(|_| PyValueError::new_err("s must be a contiguous 1-D complex array"))?
        .to_vec();
    let (p, m) = (cv.nrows(), bv.ncols());
    let values = run(py, || {
        frequency::transfer_values(av, bv, cv, dv, &points, parallelism(av.nrows()))
    })?;
    let shape = (points.len(), p, m);
    let array = Array3::from_shape_vec(shape, values)
        .map_err(|e| PyValueError::new_err(format!("internal shape error: {e}")))?;
    Ok(array.into_pyarray(py))
}

/// (‖G‖∞, ω_peak) of a stable continuous-time system (Hamiltonian level sets).
#[pyfunction]
fn hinf_norm_continuous<'py>(
    py: Python<'py>,
    a: PyReadonlyArray2<'py, f64>,
    b: PyReadonlyArray2<'py, f64>,
    c: PyReadonlyArray2<'py, f64>,
    d: PyReadonlyArray2<'py, f64>,
    tol: f64,
) -> PyResult<(f64, f64)> {
    system_norm(py, [&a, &b, &c, &d], tol, false, Spectrum::Stable)
}

/// (‖G‖∞, θ_peak) of a discrete-time system, θ in radians per sample; (inf, NaN)
/// when unstable.
#[pyfunction]
fn hinf_norm_discrete<'py>(
    py: Python<'py>,
    a: PyReadonlyArray2<'py, f64>,
    b: PyReadonlyArray2<'py, f64>,
    c: PyReadonlyArray2<'py, f64>,
    d: PyReadonlyArray2<'py, f64>,
    tol: f64,
) -> PyResult<(f64, f64)> {
    system_norm(py, [&a, &b, &c, &d], tol, true, Spectrum::Stable)
}

/// (‖G‖_L∞, ω_peak) on the imaginary axis of a continuous-time system that may
/// be unstable; (inf, ω) for a pole on the axis at ω.
#[pyfunction]
fn linf_norm_continuous<'py>(
    py: Python<'py>,
    a: PyReadonlyArray2<'py, f64>,
    b: PyReadonlyArray2<'py, f64>,
    c: PyReadonlyArray2<'py, f64>,
    d: PyReadonlyArray2<'py, f64>,
    tol: f64,
) -> PyResult<(f64, f64)> {
    system_norm(py, [&a, &b, &c, &d], tol, false, Spectrum::OffAxis)
}

/// (‖G‖_L∞, θ_peak) on the unit circle of a discrete-time system that may be
/// unstable, θ in radians per sample; (inf, θ) for a pole on the circle at e^{jθ}.
#[pyfunction]
fn linf_norm_discrete<'py>(
    py: Python<'py>,
    a: PyReadonlyArray2<'py, f64>,
    b: PyReadonlyArray2<'py, f64>,
    c: PyReadonlyArray2<'py, f64>,
    d: PyReadonlyArray2<'py, f64>,
    tol: f64,
) -> PyResult<(f64, f64)> {
    system_norm(py, [&a, &b, &c, &d], tol, true, Spectrum::OffAxis)
}

/// Diagonal state equilibration (power-of-2 similarity x = D x̃):
/// (D⁻¹ A D, D⁻¹ B, C D, diag(D), applied). `scope` 'system' balances [A B; C 0],
/// 'state' A only. With `always=False` the scaling is applied only when
/// worthwhile (otherwise the input comes back with D = I and applied = False).
#[pyfunction(name = "equilibrate")]
fn equilibrate_system<'py>(
    py: Python<'py>,
    a: PyReadonlyArray2<'py, f64>,
    b: PyReadonlyArray2<'py, f64>,
    c: PyReadonlyArray2<'py, f64>,
    scope: &str,
    always: bool,
) -> PyResult<EquilibratedPy<'py>> {
    let scope = match scope {
        "system" => Scope::System,
        "state" => Scope::StateMatrix,
        _ => {
            return Err(PyValueError::new_err(format!(
                "scope must be 'system' or 'state', got {scope:?}"
            )))
        }
    };
    let (av, bv, cv) = (view(&a, "A")?, view(&b, "B")?, view(&c, "C")?);
    let e = run(py, || {
        if always {
            equilibrate::equilibrate(av, bv, cv, scope).map(Some)
        } else {
            equilibrate::equilibrate_if_worthwhile(av, bv, cv, scope)
        }
    })?;
    Ok(match e {
        Some(e) => (
            to_numpy(py, &e.a),
            to_numpy(py, &e.b),
            to_numpy(py, &e.c),
            e.d.into_pyarray(py),
            true,
        ),
        None => (
            to_numpy(py, &av.to_owned()),
            to_numpy(py, &bv.to_owned()),
            to_numpy(py, &cv.to_owned()),
            vec![1.0; av.nrows()].into_pyarray(py),
            false,
        ),
    })
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(transfer_values, m)?)?;
    m.add_function(wrap_pyfunction!(hinf_norm_continuous, m)?)?;
    m.add_function(wrap_pyfunction!(hinf_norm_discrete, m)?)?;
    m.add_function(wrap_pyfunction!(linf_norm_continuous, m)?)?;
    m.add_function(wrap_pyfunction!(linf_norm_discrete, m)?)?;
    m.add_function(wrap_pyfunction!(equilibrate_system, m)?)?;
    Ok(())
}

/// The core norm `(value, peak)` of the system `(A, B, C, D)` (H∞ or L∞ by
/// `spectrum`, in the time domain of `discrete`), with the balanced minimal
/// realization for cancelling states, GIL released: the one body of the four
/// norm bindings.
fn system_norm(
    py: Python<'_>,
    [a, b, c, d]: [&PyReadonlyArray2<'_, f64>; 4],
    tol: f64,
    discrete: bool,
    spectrum: Spectrum,
) -> PyResult<(f64, f64)> {
    let (av, bv, cv, dv) = (view(a, "A")?, view(b, "B")?, view(c, "C")?, view(d, "D")?);
    run(py, || {
        minimal::system_norm(
            av,
            bv,
            cv,
            dv,
            tol,
            parallelism(av.nrows()),
            discrete,
            spectrum,
        )
    })
}
