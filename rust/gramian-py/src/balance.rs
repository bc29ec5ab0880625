//! `Balancer` Python class: balancing data of one stable system, reused for any order.

use crate::convert::{abcd_view, gramian_solver, parallelism, to_numpy, view};
use crate::errors::run;
use gramian_core::mor::balance::{self, Projection, Reduced};
use gramian_core::mor::hankel;
use gramian_core::mor::route::{SIGN_MIN_ORDER, SMITH_MIN_ORDER};
use gramian_core::systems::interconnect::System;
use numpy::{PyArray2, PyReadonlyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

type Arr<'py> = Bound<'py, PyArray2<f64>>;
type HankelPy<'py> = (ReducedPy<'py>, f64, usize, Arr<'py>, Vec<f64>, f64, f64);
type ReducedPy<'py> = (
    Arr<'py>,
    Arr<'py>,
    Arr<'py>,
    Arr<'py>,
    Option<Arr<'py>>,
    Option<Arr<'py>>,
);

/// Gramian factors (one real Schur form of A, or the certified sign function:
/// `solver`), and the SVD of Loᵀ Lc.
#[pyclass(name = "Balancer", module = "gramian._core", frozen)]
pub struct PyBalancer {
    pub(crate) inner: balance::Balancer,
}

fn to_py<'py>(py: Python<'py>, r: Reduced) -> ReducedPy<'py> {
    (
        to_numpy(py, &r.a),
        to_numpy(py, &r.b),
        to_numpy(py, &r.c),
        to_numpy(py, &r.d),
        r.t.as_ref().map(|t| to_numpy(py, t)),
        r.ti.as_ref().map(|t| to_numpy(py, t)),
    )
}

#[pymethods]
impl PyBalancer {
    #[new]
    #[pyo3(signature = (a, b, c, d, discrete, solver="schur"))]
    fn new(
        py: Python<'_>,
        a: PyReadonlyArray2<'_, f64>,
        b: PyReadonlyArray2<'_, f64>,
        c: PyReadonlyArray2<'_, f64>,
        d: PyReadonlyArray2<'_, f64>,
        discrete: bool,
        solver: &str,
    ) -> PyResult<Self> {
        let System {
            a: av,
            b: bv,
            c: cv,
            d: dv,
        } = abcd_view(&a, &b, &c, &d)?;
        let solver = gramian_solver(solver)?;
        let inner = run(py, || {
            balance::Balancer::with_solver(
                av,
                bv,
                cv,
                dv,
                discrete,
                solver,
                parallelism(av.nrows()),
            )
        })?;
        Ok(Self { inner })
    }

    /// Which Gramian solver ran: a dict with `method` ('sign', 'smith', 'schur'
    /// or 'given'), `fallback` (None or the reason the level-3 iteration was
    /// not used), `hsv_floor` (upper estimate of a Hankel singular value
    /// dropped by the sign / Smith factors' compression, 0 otherwise) and,
    /// where the sign iteration ran, `sign_iterations`, `sign_residuals`
    /// (controllability, observability) and `sign_ranks` (largest factor
    /// column counts during the iteration); likewise `smith_iterations`,
    /// `smith_residuals` and `smith_ranks` where the squared Smith iteration ran.
    fn route<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let r = self.inner.route();
        let out = PyDict::new(py);
        out.set_item("method", r.method.name())?;
        out.set_item("fallback", r.fallback.clone())?;
        out.set_item("hsv_floor", r.hsv_floor)?;
        if let Some(s) = &r.sign {
            out.set_item("sign_iterations", s.iterations)?;
            out.set_item("sign_residuals", (s.residual_c, s.residual_o))?;
            out.set_item("sign_ranks", (s.max_rank_c, s.max_rank_o))?;
        }
        if let Some(s) = &r.smith {
            out.set_item("smith_iterations", s.iterations)?;
            out.set_item("smith_residuals", (s.residual_c, s.residual_o))?;
            out.set_item("smith_ranks", (s.max_rank_c, s.max_rank_o))?;
        }
        Ok(out)
    }

    /// Balancing data from two given PSD Gramians: `p` (controllability role) and
    /// `q` (observability role); A need not be stable.
    #[staticmethod]
    #[allow(clippy::too_many_arguments)]
    fn from_gramians(
        py: Python<'_>,
        a: PyReadonlyArray2<'_, f64>,
        b: PyReadonlyArray2<'_, f64>,
        c: PyReadonlyArray2<'_, f64>,
        d: PyReadonlyArray2<'_, f64>,
        discrete: bool,
        p: PyReadonlyArray2<'_, f64>,
        q: PyReadonlyArray2<'_, f64>,
    ) -> PyResult<Self> {
        let System {
            a: av,
            b: bv,
            c: cv,
            d: dv,
        } = abcd_view(&a, &b, &c, &d)?;
        let (pv, qv) = (view(&p, "P")?, view(&q, "Q")?);
        let inner = run(py, || {
            balance::Balancer::from_gramians(
                av,
                bv,
                cv,
                dv,
                discrete,
                pv,
                qv,
                parallelism(av.nrows()),
            )
        })?;
        Ok(Self { inner })
    }

    /// Hankel singular values, descending.
    fn hsv(&self) -> Vec<f64> {
        self.inner.hsv().to_vec()
    }

    /// Order of a minimal realization (number of numerically nonzero HSVs).
    fn minimal_order(&self) -> usize {
        self.inner.minimal_order()
    }

    /// Relative Gramian residuals (ρ_P, ρ_Q) from the factors (see the core docs):
    /// exact (O(n³)), or estimated from random probes (O(n²)) when `estimate`.
    #[pyo3(signature = (estimate=false))]
    fn gramian_residuals(&self, py: Python<'_>, estimate: bool) -> PyResult<(f64, f64)> {
        let par = parallelism(self.inner.hsv().len());
        run(py, || {
            Ok(if estimate {
                self.inner.gramian_residual_estimates(par)
            } else {
                self.inner.gramian_residuals(par)
            })
        })
    }

    /// Balanced truncation: (Ar, Br, Cr, Dr, T, Ti); method 'sqrt', 'balfree' or 'schur'.
    fn truncate<'py>(
        &self,
        py: Python<'py>,
        order: usize,
        method: &str,
    ) -> PyResult<ReducedPy<'py>> {
        let projection = match method {
            "sqrt" => Projection::SquareRoot,
            "balfree" => Projection::BalancingFree,
            "schur" => Projection::Schur,
            _ => return Err(PyValueError::new_err(format!("unknown method {method:?}"))),
        };
        let r = run(py, || {
            self.inner
                .truncate(order, projection, parallelism(self.inner.hsv().len()))
        })?;
        Ok(to_py(py, r))
    }

    /// Glover's optimal Hankel-norm approximation with the D term:
    /// ((Ar, Br, Cr, Dr, None, None), σ_{k+1}, its multiplicity, D₀ (zeros when not
    /// used), HSVs of the antistable part, decoupling condition bound, ‖G − G_r‖∞).
    fn hankel_norm<'py>(&self, py: Python<'py>, order: usize) -> PyResult<HankelPy<'py>> {
        let h = run(py, || {
            hankel::hankel_norm_approximation(
                &self.inner,
                order,
                parallelism(self.inner.hsv().len()),
            )
        })?;
        Ok((
            to_py(py, h.reduced),
            h.sigma,
            h.multiplicity,
            to_numpy(py, &h.d_term),
            h.antistable_hsv,
            h.decoupling_cond,
            h.hinf_error,
        ))
    }

    /// Singular perturbation approximation: (Ar, Br, Cr, Dr, None, None).
    fn singular_perturbation<'py>(
        &self,
        py: Python<'py>,
        order: usize,
    ) -> PyResult<ReducedPy<'py>> {
        let r = run(py, || {
            self.inner
                .singular_perturbation(order, parallelism(self.inner.hsv().len()))
        })?;
        Ok(to_py(py, r))
    }
}

/// The smallest order for which solver='auto' tries the sign function.
#[pyfunction]
fn sign_min_order() -> usize {
    SIGN_MIN_ORDER
}

/// The smallest order for which solver='auto' tries the squared Smith
/// iteration (discrete time).
#[pyfunction]
fn smith_min_order() -> usize {
    SMITH_MIN_ORDER
}

/// Hankel singular values closer than this (relative) count as one repeated value.
#[pyfunction]
fn repeated_rtol() -> f64 {
    hankel::REPEATED_RTOL
}

/// Whether two Hankel singular values count as one repeated value (the core's one
/// definition: both positive, relative difference ≤ `repeated_rtol()`).
#[pyfunction]
fn repeated_hsv(a: f64, b: f64) -> bool {
    hankel::repeated(a, b)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(repeated_rtol, m)?)?;
    m.add_function(wrap_pyfunction!(sign_min_order, m)?)?;
    m.add_function(wrap_pyfunction!(smith_min_order, m)?)?;
    m.add_function(wrap_pyfunction!(repeated_hsv, m)?)?;
    m.add_class::<PyBalancer>()
}
