//! `#[pyfunction]` wrappers of compensator reduction's closed loop and error
//! (core `mor::compensator`): one real Schur form of the loop for all uses.

use crate::convert::{parallelism, system_view, to_numpy, SystemPy};
use crate::errors::run;
use crate::weighted::{schur_view, SchurPy};
use faer::c64;
use gramian_core::mor::compensator::{self, Uncertainty};
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

type Arr<'py> = Bound<'py, PyArray2<f64>>;
type SysOut<'py> = (Arr<'py>, Arr<'py>, Arr<'py>, Arr<'py>);

/// `(W, T, Z, poles, stable)` of the loop `u = −K y`: the weighting
/// `W = G (I + K G)⁻¹` (states `[x_G; x_K]`), the real Schur form
/// `A_w = Z T Zᵀ`, its eigenvalues (the closed-loop poles) and whether they are
/// all stable.
#[pyfunction]
#[allow(clippy::type_complexity)]
fn closed_loop<'py>(
    py: Python<'py>,
    plant: SystemPy<'py>,
    controller: SystemPy<'py>,
    discrete: bool,
) -> PyResult<(
    SysOut<'py>,
    Arr<'py>,
    Arr<'py>,
    Bound<'py, PyArray1<c64>>,
    bool,
)> {
    let (g, k) = (
        system_view(&plant, "plant")?,
        system_view(&controller, "controller")?,
    );
    let par = parallelism(g.n() + k.n());
    let cl = run(py, || compensator::closed_loop(g, k, discrete, par))?;
    let w = &cl.weight;
    Ok((
        (
            to_numpy(py, &w.0),
            to_numpy(py, &w.1),
            to_numpy(py, &w.2),
            to_numpy(py, &w.3),
        ),
        to_numpy(py, &cl.t),
        to_numpy(py, &cl.z),
        cl.poles.clone().into_pyarray(py),
        cl.stable,
    ))
}

/// `(E∞, peak)`: the L∞ norm of `(K − K_r) W` ('input') or `W (K − K_r)`
/// ('output') on the closed-loop Schur form `schur` from `closed_loop`; the peak
/// in rad/s (continuous) or radians per sample (discrete).
#[pyfunction]
#[allow(clippy::too_many_arguments)]
fn compensator_error<'py>(
    py: Python<'py>,
    plant: SystemPy<'py>,
    controller: SystemPy<'py>,
    reduced: SystemPy<'py>,
    schur: SchurPy<'py>,
    uncertainty: &str,
    discrete: bool,
    tol: f64,
) -> PyResult<(f64, f64)> {
    let side = match uncertainty {
        "input" => Uncertainty::Input,
        "output" => Uncertainty::Output,
        _ => {
            return Err(PyValueError::new_err(format!(
                "uncertainty must be 'input' or 'output', got {uncertainty:?}"
            )))
        }
    };
    let (g, k, kr) = (
        system_view(&plant, "plant")?,
        system_view(&controller, "controller")?,
        system_view(&reduced, "reduced")?,
    );
    let form = schur_view(&schur)?;
    let par = parallelism(g.n() + k.n());
    run(py, || {
        compensator::reduction_error(g, k, kr, form, side, discrete, tol, par)
    })
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(closed_loop, m)?)?;
    m.add_function(wrap_pyfunction!(compensator_error, m)?)
}
