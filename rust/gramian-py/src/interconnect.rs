//! `#[pyfunction]` wrappers of the system interconnections
//! (`gramian_core::systems::interconnect`). Each system comes as a tuple
//! `(A, B, C, D)` of float64 arrays and each result goes back as one.

use crate::convert::{system_view, to_numpy, SystemPy};
use crate::errors::run;
use gramian_core::systems::bilinear::Realization;
use gramian_core::systems::interconnect::{self, Feedback, Rolloff, System};
use numpy::PyArray2;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

type Arr<'py> = Bound<'py, PyArray2<f64>>;
type SysOut<'py> = (Arr<'py>, Arr<'py>, Arr<'py>, Arr<'py>);
/// Zero-copy views of a system tuple.
fn views<'a>(s: &'a SystemPy<'_>) -> PyResult<System<'a>> {
    system_view(s, "")
}

/// The core's checked [`System`] of views (`what` names it in errors).
fn checked<'a>(v: System<'a>, what: &str) -> gramian_core::Result<System<'a>> {
    System::new(v.a, v.b, v.c, v.d, what)
}

fn out<'py>(py: Python<'py>, r: &Realization) -> SysOut<'py> {
    (
        to_numpy(py, &r.0),
        to_numpy(py, &r.1),
        to_numpy(py, &r.2),
        to_numpy(py, &r.3),
    )
}

/// Series `G2·G1` (u → g1 → g2), parallel `G1 + G2`, difference `G1 − G2`.
#[pyfunction]
fn connect<'py>(
    py: Python<'py>,
    kind: &str,
    g1: SystemPy<'py>,
    g2: SystemPy<'py>,
) -> PyResult<SysOut<'py>> {
    let (v1, v2) = (views(&g1)?, views(&g2)?);
    let f = match kind {
        "series" => interconnect::series,
        "parallel" => interconnect::parallel,
        "difference" => interconnect::difference,
        _ => {
            return Err(PyValueError::new_err(format!(
                "kind must be 'series', 'parallel' or 'difference', got {kind:?}"
            )))
        }
    };
    let r = run(py, || f(checked(v1, "sys1")?, checked(v2, "sys2")?))?;
    Ok(out(py, &r))
}

/// Feedback `G1 (I − sign·G2 G1)⁻¹`, `sign` = −1 (negative) or +1.
#[pyfunction]
fn feedback<'py>(
    py: Python<'py>,
    g1: SystemPy<'py>,
    g2: SystemPy<'py>,
    sign: i32,
) -> PyResult<SysOut<'py>> {
    let sign = match sign {
        -1 => Feedback::Negative,
        1 => Feedback::Positive,
        _ => {
            return Err(PyValueError::new_err(format!(
                "sign must be -1 or +1, got {sign}"
            )))
        }
    };
    let (v1, v2) = (views(&g1)?, views(&g2)?);
    let r = run(py, || {
        interconnect::feedback(checked(v1, "sys1")?, checked(v2, "sys2")?, sign)
    })?;
    Ok(out(py, &r))
}

/// Enns' weighting `G (I + K G)⁻¹` for the loop u = −K y.
#[pyfunction]
fn closed_loop_weighting<'py>(
    py: Python<'py>,
    plant: SystemPy<'py>,
    controller: SystemPy<'py>,
) -> PyResult<SysOut<'py>> {
    let (vg, vk) = (views(&plant)?, views(&controller)?);
    let r = run(py, || {
        interconnect::closed_loop_weighting(checked(vg, "plant")?, checked(vk, "controller")?)
    })?;
    Ok(out(py, &r))
}

/// `G⁻¹` of a square system with invertible D.
#[pyfunction]
fn inverse<'py>(py: Python<'py>, g: SystemPy<'py>) -> PyResult<SysOut<'py>> {
    let v = views(&g)?;
    let r = run(py, || interconnect::inverse(checked(v, "sys")?))?;
    Ok(out(py, &r))
}

/// `G⁻¹H` (`side` 'left') or `HG⁻¹` ('right') for a strictly proper G with first-
/// or second-order rolloff (Enns Tables IV.4/IV.5); also returns the rolloff order.
#[pyfunction]
fn inverse_product<'py>(
    py: Python<'py>,
    g: SystemPy<'py>,
    h: SystemPy<'py>,
    side: &str,
    alpha: f64,
    beta: f64,
) -> PyResult<(SysOut<'py>, u8)> {
    let left = match side {
        "left" => true,
        "right" => false,
        _ => {
            return Err(PyValueError::new_err(format!(
                "side must be 'left' or 'right', got {side:?}"
            )))
        }
    };
    let (vg, vh) = (views(&g)?, views(&h)?);
    let (r, rolloff) = run(py, || {
        let (g, h) = (checked(vg, "G")?, checked(vh, "H")?);
        if left {
            interconnect::inverse_times(g, h, (alpha, beta))
        } else {
            interconnect::times_inverse(h, g, (alpha, beta))
        }
    })?;
    let order = match rolloff {
        Rolloff::First => 1,
        Rolloff::Second => 2,
    };
    Ok((out(py, &r), order))
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(connect, m)?)?;
    m.add_function(wrap_pyfunction!(feedback, m)?)?;
    m.add_function(wrap_pyfunction!(closed_loop_weighting, m)?)?;
    m.add_function(wrap_pyfunction!(inverse, m)?)?;
    m.add_function(wrap_pyfunction!(inverse_product, m)?)?;
    Ok(())
}
