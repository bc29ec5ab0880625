//! `#[pyfunction]` wrappers of Enns' plant-reduction steps
//! (`gramian_core::mor::plant`): the projection `U ↦ G_sr` and the weighted
//! Gramian `f(U)` of the cascade with the stable spectral factor of the weighting.

use crate::convert::{parallelism, system_view, to_numpy, view, SystemPy};
use crate::errors::run;
use gramian_core::mor::plant::{self, Uncertainty};
use numpy::{PyArray1, PyArray2, PyReadonlyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

type Arr<'py> = Bound<'py, PyArray2<f64>>;
type In<'py> = PyReadonlyArray2<'py, f64>;

fn side(uncertainty: &str) -> PyResult<Uncertainty> {
    match uncertainty {
        "output" => Ok(Uncertainty::Output),
        "input" => Ok(Uncertainty::Input),
        _ => Err(PyValueError::new_err(format!(
            "uncertainty must be 'output' or 'input', got {uncertainty:?}"
        ))),
    }
}

/// `f(U)`: the weighted Gramian of `(F, G, H)` with the stable weighting `w`
/// (`(A, B, C, D)`), on the plant's states (`mor::plant::weighted_gramian`).
#[pyfunction]
fn plant_weighted_gramian<'py>(
    py: Python<'py>,
    f: In<'py>,
    g: In<'py>,
    h: In<'py>,
    w: SystemPy<'py>,
    uncertainty: &str,
) -> PyResult<Arr<'py>> {
    let which = side(uncertainty)?;
    let (vf, vg, vh) = (view(&f, "F")?, view(&g, "G")?, view(&h, "H")?);
    let vw = system_view(&w, "the weighting")?;
    let par = parallelism(vf.nrows() + vw.a.nrows());
    let u = run(py, || plant::weighted_gramian(vf, vg, vh, vw, which, par))?;
    Ok(to_numpy(py, &u))
}

/// `(A₁₁, B₁, C₁, eigenvalues of U descending)` of the order-`r` projection.
#[pyfunction]
#[allow(clippy::type_complexity)]
fn plant_project<'py>(
    py: Python<'py>,
    f: In<'py>,
    g: In<'py>,
    h: In<'py>,
    u: In<'py>,
    r: usize,
) -> PyResult<(Arr<'py>, Arr<'py>, Arr<'py>, Bound<'py, PyArray1<f64>>)> {
    let (vf, vg, vh, vu) = (
        view(&f, "F")?,
        view(&g, "G")?,
        view(&h, "H")?,
        view(&u, "U")?,
    );
    let p = run(py, || plant::project(vf, vg, vh, vu, r))?;
    Ok((
        to_numpy(py, &p.a),
        to_numpy(py, &p.b),
        to_numpy(py, &p.c),
        PyArray1::from_vec(py, p.eigenvalues),
    ))
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(plant_weighted_gramian, m)?)?;
    m.add_function(wrap_pyfunction!(plant_project, m)?)?;
    Ok(())
}
