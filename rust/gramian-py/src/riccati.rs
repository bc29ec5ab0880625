//! `#[pyfunction]` wrappers of the Riccati kernels (`gramian_core::linalg::riccati`).

use crate::convert::{to_numpy, view};
use crate::errors::run;
use faer::c64;
use gramian_core::linalg::riccati::{self, AreSolution, CareMethod, ComplexProblem, Problem};
use numpy::{PyArray2, PyReadonlyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

type Arr<'py, T> = Bound<'py, PyArray2<T>>;
/// `(X, rcond, residual of the Schur solution, residual, refined, disagreement)`.
type Out<'py, T> = (Arr<'py, T>, f64, f64, f64, bool, f64);

fn output<'py, T: numpy::Element + Copy>(py: Python<'py>, s: AreSolution<T>) -> Out<'py, T> {
    (
        to_numpy(py, &s.x),
        s.rcond,
        s.residual_schur,
        s.residual,
        s.refined,
        s.disagreement,
    )
}

/// The equation's data viewed from the numpy arguments (`e`, `s` optional),
/// as the real [`Problem`] or the [`ComplexProblem`].
macro_rules! problem {
    ($kind:ident, $a:ident, $b:ident, $q:ident, $r:ident, $e:ident, $s:ident) => {
        $kind {
            a: view(&$a, "a")?,
            b: view(&$b, "b")?,
            q: view(&$q, "q")?,
            r: view(&$r, "r")?,
            e: $e.as_ref().map(|e| view(e, "e")).transpose()?,
            s: $s.as_ref().map(|s| view(s, "s")).transpose()?,
        }
    };
}

/// Defines the real and complex wrappers of one equation.
macro_rules! riccati_pair {
    ($real:ident, $complex:ident, $kreal:path, $kcomplex:path, $doc:literal) => {
        #[doc = $doc]
        #[pyfunction]
        #[pyo3(signature = (a, b, q, r, e, s, balanced))]
        #[allow(clippy::too_many_arguments)]
        fn $real<'py>(
            py: Python<'py>,
            a: PyReadonlyArray2<'py, f64>,
            b: PyReadonlyArray2<'py, f64>,
            q: PyReadonlyArray2<'py, f64>,
            r: PyReadonlyArray2<'py, f64>,
            e: Option<PyReadonlyArray2<'py, f64>>,
            s: Option<PyReadonlyArray2<'py, f64>>,
            balanced: bool,
        ) -> PyResult<Out<'py, f64>> {
            let p = problem!(Problem, a, b, q, r, e, s);
            let par = p.parallelism();
            let sol = run(py, || $kreal(&p, balanced, par))?;
            Ok(output(py, sol))
        }
        #[doc = $doc]
        #[pyfunction]
        #[pyo3(signature = (a, b, q, r, e, s, balanced))]
        #[allow(clippy::too_many_arguments)]
        fn $complex<'py>(
            py: Python<'py>,
            a: PyReadonlyArray2<'py, c64>,
            b: PyReadonlyArray2<'py, c64>,
            q: PyReadonlyArray2<'py, c64>,
            r: PyReadonlyArray2<'py, c64>,
            e: Option<PyReadonlyArray2<'py, c64>>,
            s: Option<PyReadonlyArray2<'py, c64>>,
            balanced: bool,
        ) -> PyResult<Out<'py, c64>> {
            let p = problem!(ComplexProblem, a, b, q, r, e, s);
            let par = p.parallelism();
            let sol = run(py, || $kcomplex(&p, balanced, par))?;
            Ok(output(py, sol))
        }
    };
}

riccati_pair!(
    solve_continuous_are_real,
    solve_continuous_are_complex,
    riccati::solve_continuous_are,
    riccati::solve_continuous_are_complex,
    "Aᴴ X E + Eᴴ X A − (Eᴴ X B + S) R⁻¹ (Bᴴ X E + Sᴴ) + Q = 0: returns (X, rcond, residual_schur, residual, refined)."
);
riccati_pair!(
    solve_discrete_are_real,
    solve_discrete_are_complex,
    riccati::solve_discrete_are,
    riccati::solve_discrete_are_complex,
    "Aᴴ X A − Eᴴ X E − (Aᴴ X B + S)(R + Bᴴ X B)⁻¹(Bᴴ X A + Sᴴ) + Q = 0: returns (X, rcond, residual_schur, residual, refined)."
);

/// `(X, rcond, residual_schur, residual, refined, method, fallback, sign_iterations)`:
/// [`Out`] and the [`riccati::CarePath`] (`fallback` and `sign_iterations` None
/// when they do not apply).
type CareOut<'py> = (
    Arr<'py, f64>,
    f64,
    f64,
    f64,
    bool,
    &'static str,
    Option<String>,
    Option<usize>,
);

/// The real CARE with a choice of method (`'auto'`, `'schur'`, `'sign'`):
/// `Aᵀ X E + Eᵀ X A − (Eᵀ X B + S) R⁻¹ (Bᵀ X E + Sᵀ) + Q = 0`; returns
/// `(X, rcond, residual_schur, residual, refined, method, fallback, sign_iterations)`.
#[pyfunction]
#[pyo3(signature = (a, b, q, r, e, s, balanced, method))]
#[allow(clippy::too_many_arguments)]
fn solve_continuous_are_method<'py>(
    py: Python<'py>,
    a: PyReadonlyArray2<'py, f64>,
    b: PyReadonlyArray2<'py, f64>,
    q: PyReadonlyArray2<'py, f64>,
    r: PyReadonlyArray2<'py, f64>,
    e: Option<PyReadonlyArray2<'py, f64>>,
    s: Option<PyReadonlyArray2<'py, f64>>,
    balanced: bool,
    method: &str,
) -> PyResult<CareOut<'py>> {
    let method = match method {
        "auto" => CareMethod::Auto,
        "schur" => CareMethod::Schur,
        "sign" => CareMethod::Sign,
        other => {
            return Err(PyValueError::new_err(format!(
                "method must be 'auto', 'schur' or 'sign', not {other:?}"
            )))
        }
    };
    let p = problem!(Problem, a, b, q, r, e, s);
    let par = p.parallelism();
    let (sol, path) = run(py, || {
        riccati::solve_continuous_are_with(&p, balanced, method, par)
    })?;
    let (x, rcond, res_schur, res, refined, _) = output(py, sol);
    let iterations = path.sign.map(|rep| rep.iterations);
    Ok((
        x,
        rcond,
        res_schur,
        res,
        refined,
        path.method,
        path.fallback,
        iterations,
    ))
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(solve_continuous_are_method, m)?)?;
    m.add_function(wrap_pyfunction!(solve_continuous_are_real, m)?)?;
    m.add_function(wrap_pyfunction!(solve_continuous_are_complex, m)?)?;
    m.add_function(wrap_pyfunction!(solve_discrete_are_real, m)?)?;
    m.add_function(wrap_pyfunction!(solve_discrete_are_complex, m)?)?;
    Ok(())
}
