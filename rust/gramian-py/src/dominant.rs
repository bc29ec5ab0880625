//! `#[pyfunction]` wrapper of paper 003's dominant-pole truncation in the Schur
//! basis (`gramian_core::mor::dominant`).

use crate::convert::{parallelism, to_numpy, view};
use crate::errors::run;
use gramian_core::mor::dominant;
use numpy::{PyArray1, PyArray2, PyReadonlyArray2};
use pyo3::prelude::*;

type Arr<'py> = Bound<'py, PyArray2<f64>>;
type Vec1<'py> = Bound<'py, PyArray1<f64>>;
type DominantPy<'py> = (
    (Arr<'py>, Arr<'py>, Arr<'py>),
    (Arr<'py>, Arr<'py>),
    Vec1<'py>,
    Vec<usize>,
    Vec1<'py>,
    Vec1<'py>,
    f64,
);

/// `((A_r, B_r, C_r), (V, W), dominance, block sizes, discarded R_i, exact
/// discarded terms, cond of the Cholesky factor)` of the order-`order` reduction.
#[pyfunction]
fn dominant_pole_truncation<'py>(
    py: Python<'py>,
    a: PyReadonlyArray2<'py, f64>,
    b: PyReadonlyArray2<'py, f64>,
    c: PyReadonlyArray2<'py, f64>,
    order: usize,
) -> PyResult<DominantPy<'py>> {
    let (av, bv, cv) = (view(&a, "A")?, view(&b, "B")?, view(&c, "C")?);
    let par = parallelism(av.nrows());
    let red = run(py, || {
        dominant::dominant_pole_truncation(av, bv, cv, order, par)
    })?;
    Ok((
        (
            to_numpy(py, &red.a),
            to_numpy(py, &red.b),
            to_numpy(py, &red.c),
        ),
        (to_numpy(py, &red.v), to_numpy(py, &red.w)),
        PyArray1::from_vec(py, red.dominance),
        red.sizes,
        PyArray1::from_vec(py, red.discarded),
        PyArray1::from_vec(py, red.discarded_exact),
        red.cond_factor,
    ))
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(dominant_pole_truncation, m)?)?;
    Ok(())
}
