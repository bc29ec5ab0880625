//! `#[pyfunction]` wrapper of the frequency-weighted Gramians (core `mor::weighted`).

use crate::balance::PyBalancer;
use crate::convert::{
    abcd_view, gramian_solver, parallelism, system_view, to_numpy, view, SystemPy,
};
use crate::errors::run;
use gramian_core::mor::weighted::{self, Variant};
use gramian_core::systems::interconnect::System;
use numpy::{PyArray2, PyReadonlyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

type Arr<'py> = Bound<'py, PyArray2<f64>>;
/// A real Schur form `(T, Z)` as it comes from Python.
pub(crate) type SchurPy<'py> = (PyReadonlyArray2<'py, f64>, PyReadonlyArray2<'py, f64>);

/// Zero-copy views of a Schur form tuple.
pub(crate) fn schur_view<'a>(s: &'a SchurPy<'_>) -> PyResult<weighted::SchurForm<'a>> {
    Ok((view(&s.0, "T")?, view(&s.1, "Z")?))
}

/// `(Balancer, K, L, (λ_min(X)/|λ|_max, λ_min(Y)/|λ|_max))`: square-root balancing
/// data of `(A, B, C, D)` with the frequency-weighted Gramians of `variant`
/// ('enns', 'enhanced', 'wsl'); `K`, `L` (`B = B̃ K`, `C = L C̃`) for 'wsl' only.
/// `input_schur`/`output_schur`: a real Schur form `(T, Z)` of that weight's `A`
/// the caller has already (checked, not recomputed). `solver` ('auto',
/// 'schur', 'sign'): the Gramian route (core `weighted_balancer_schur`); the
/// balancer's `route()` reports it.
#[pyfunction]
#[pyo3(signature = (a, b, c, d, discrete, input_weight, output_weight, variant, input_schur=None, output_schur=None, solver="schur"))]
#[allow(clippy::too_many_arguments, clippy::type_complexity)]
fn weighted_balancer<'py>(
    py: Python<'py>,
    a: PyReadonlyArray2<'py, f64>,
    b: PyReadonlyArray2<'py, f64>,
    c: PyReadonlyArray2<'py, f64>,
    d: PyReadonlyArray2<'py, f64>,
    discrete: bool,
    input_weight: Option<SystemPy<'py>>,
    output_weight: Option<SystemPy<'py>>,
    variant: &str,
    input_schur: Option<SchurPy<'py>>,
    output_schur: Option<SchurPy<'py>>,
    solver: &str,
) -> PyResult<(PyBalancer, Option<Arr<'py>>, Option<Arr<'py>>, (f64, f64))> {
    let variant = match variant {
        "enns" => Variant::Enns,
        "enhanced" => Variant::Enhanced,
        "wsl" => Variant::Wsl,
        _ => {
            return Err(PyValueError::new_err(format!(
                "unknown variant {variant:?}"
            )))
        }
    };
    let solver = gramian_solver(solver)?;
    let System {
        a: av,
        b: bv,
        c: cv,
        d: dv,
    } = abcd_view(&a, &b, &c, &d)?;
    let wi = input_weight
        .as_ref()
        .map(|w| system_view(w, "input_weight"))
        .transpose()?;
    let wo = output_weight
        .as_ref()
        .map(|w| system_view(w, "output_weight"))
        .transpose()?;
    let si = input_schur.as_ref().map(schur_view).transpose()?;
    let so = output_schur.as_ref().map(schur_view).transpose()?;
    let out = run(py, || {
        weighted::weighted_balancer_schur(
            av,
            bv,
            cv,
            dv,
            wi.map(|w| (w, si)),
            wo.map(|w| (w, so)),
            variant,
            discrete,
            solver,
            parallelism(av.nrows()),
        )
    })?;
    Ok((
        PyBalancer {
            inner: out.balancer,
        },
        out.k.as_ref().map(|k| to_numpy(py, k)),
        out.l.as_ref().map(|l| to_numpy(py, l)),
        (out.rhs_min_eig[0], out.rhs_min_eig[1]),
    ))
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(weighted_balancer, m)?)
}
