//! `#[pyfunction]` wrapper of modal truncation.

use crate::convert::{parallelism, to_numpy, view};
use crate::errors::run;
use faer::c64;
use gramian_core::mor::modal::{self, Select};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

type Arr<'py> = Bound<'py, PyArray2<f64>>;
type ModalPy<'py> = (
    (Arr<'py>, Arr<'py>, Arr<'py>, Arr<'py>),
    (Arr<'py>, Arr<'py>),
    Bound<'py, PyArray1<c64>>,
    Vec<bool>,
    Bound<'py, PyArray1<f64>>,
    (f64, f64, f64, f64),
);

/// `((A_r, B_r, C_r, D_r), (T, Ti), poles, kept, measures, (‖Y‖_F, cond, rcond,
/// modal_coupling))`. `select` is `"dominance"`, `"slowest"`, `"band"` (with
/// `band = (lo, hi)`, discrete: per sample) or `"mask"` (with `mask` over the
/// poles in Schur order).
#[pyfunction]
#[pyo3(signature = (a, b, c, d, order, select, band, mask, match_dc, discrete))]
#[allow(clippy::too_many_arguments)]
fn modal_truncation<'py>(
    py: Python<'py>,
    a: PyReadonlyArray2<'py, f64>,
    b: PyReadonlyArray2<'py, f64>,
    c: PyReadonlyArray2<'py, f64>,
    d: PyReadonlyArray2<'py, f64>,
    order: Option<usize>,
    select: &str,
    band: Option<(f64, f64)>,
    mask: Option<Vec<bool>>,
    match_dc: bool,
    discrete: bool,
) -> PyResult<ModalPy<'py>> {
    let sel = match (select, band, mask) {
        ("dominance", None, None) => Select::Dominance,
        ("slowest", None, None) => Select::Slowest,
        ("band", Some((lo, hi)), None) => Select::Band(lo, hi),
        ("mask", None, Some(m)) => Select::Mask(m),
        _ => {
            return Err(PyValueError::new_err(format!(
                "select must be 'dominance', 'slowest', 'band' (with band) or 'mask' \
                 (with mask), got {select:?}"
            )))
        }
    };
    let (av, bv, cv, dv) = (
        view(&a, "A")?,
        view(&b, "B")?,
        view(&c, "C")?,
        view(&d, "D")?,
    );
    let r = run(py, || {
        modal::modal_truncation(
            av,
            bv,
            cv,
            dv,
            order,
            &sel,
            match_dc,
            discrete,
            parallelism(av.nrows()),
        )
    })?;
    Ok((
        (
            to_numpy(py, &r.a),
            to_numpy(py, &r.b),
            to_numpy(py, &r.c),
            to_numpy(py, &r.d),
        ),
        (to_numpy(py, &r.t), to_numpy(py, &r.ti)),
        r.poles.into_pyarray(py),
        r.kept,
        r.measures.into_pyarray(py),
        (r.y_norm, r.cond, r.rcond, r.modal_coupling),
    ))
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(modal_truncation, m)?)?;
    Ok(())
}
