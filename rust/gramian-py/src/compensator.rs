//! `#[pyfunction]` wrappers of compensator reduction's closed loop and error
//! (core `mor::compensator`): one real Schur form of the loop for all uses.

use crate::balance::PyBalancer;
use crate::convert::{parallelism, system_view, to_numpy, view, SystemPy};
use crate::errors::run;
use crate::weighted::{schur_view, SchurPy};
use faer::c64;
use gramian_core::mor::compensator::{self, Uncertainty};
use gramian_core::mor::route::GramianSolver;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArray2};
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
    let side = side(uncertainty)?;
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

/// 'input' or 'output' as an [`Uncertainty`].
fn side(uncertainty: &str) -> PyResult<Uncertainty> {
    match uncertainty {
        "input" => Ok(Uncertainty::Input),
        "output" => Ok(Uncertainty::Output),
        _ => Err(PyValueError::new_err(format!(
            "uncertainty must be 'input' or 'output', got {uncertainty:?}"
        ))),
    }
}

/// Enns' weighted Gramian factor `F` of the controller by the loop identity
/// (core `loop_gramian_factor`): `F Fᵀ = P` ('input') or `Q` ('output') from
/// the loop's Schur form `schur` of `closed_loop`.
#[pyfunction]
fn loop_gramian_factor<'py>(
    py: Python<'py>,
    plant: SystemPy<'py>,
    controller: SystemPy<'py>,
    schur: SchurPy<'py>,
    uncertainty: &str,
    discrete: bool,
) -> PyResult<Arr<'py>> {
    let side = side(uncertainty)?;
    let (g, k) = (
        system_view(&plant, "plant")?,
        system_view(&controller, "controller")?,
    );
    let form = schur_view(&schur)?;
    let par = parallelism(g.n() + k.n());
    let f = run(py, || {
        compensator::loop_gramian_factor(g, k, form, side, discrete, par)
    })?;
    Ok(to_numpy(py, &f))
}

/// Balancing data of the stable `(A, B, C, D)` with the Gramian of side `given`
/// ('input': `P = F Fᵀ`, 'output': `Q = F Fᵀ`) given and the other by the route
/// `solver` ('auto', 'schur', 'sign'; core `given_factor_balancer`).
#[pyfunction]
#[allow(clippy::too_many_arguments)]
fn given_factor_balancer<'py>(
    py: Python<'py>,
    a: PyReadonlyArray2<'py, f64>,
    b: PyReadonlyArray2<'py, f64>,
    c: PyReadonlyArray2<'py, f64>,
    d: PyReadonlyArray2<'py, f64>,
    discrete: bool,
    given: &str,
    factor: PyReadonlyArray2<'py, f64>,
    solver: &str,
) -> PyResult<PyBalancer> {
    let given = side(given)?;
    let solver = match solver {
        "auto" => GramianSolver::Auto,
        "schur" => GramianSolver::Schur,
        "sign" => GramianSolver::Sign,
        _ => {
            return Err(PyValueError::new_err(format!(
                "solver must be 'auto', 'schur' or 'sign', got {solver:?}"
            )))
        }
    };
    let (av, bv, cv, dv, fv) = (
        view(&a, "A")?,
        view(&b, "B")?,
        view(&c, "C")?,
        view(&d, "D")?,
        view(&factor, "factor")?,
    );
    let par = parallelism(av.nrows());
    let inner = run(py, || {
        compensator::given_factor_balancer(av, bv, cv, dv, given, fv, discrete, solver, par)
    })?;
    Ok(PyBalancer { inner })
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(closed_loop, m)?)?;
    m.add_function(wrap_pyfunction!(loop_gramian_factor, m)?)?;
    m.add_function(wrap_pyfunction!(given_factor_balancer, m)?)?;
    m.add_function(wrap_pyfunction!(compensator_error, m)?)
}
