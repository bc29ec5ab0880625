//! numpy ⇄ faer conversion: zero-copy views of input arrays, owned C-ordered outputs.

use faer::{Mat, MatRef};
use gramian_core::mor::route::GramianSolver;
use gramian_core::systems::interconnect::System;
use numpy::ndarray::Array2;
use numpy::{
    Element, IntoPyArray, PyArray2, PyArrayMethods, PyReadonlyArray2, PyUntypedArrayMethods,
};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// A faer view of a 2-D numpy array of any strides (in elements; negative allowed).
///
/// The view borrows the array's buffer; the caller keeps `array` alive (and
/// borrowed read-only) for as long as the view is used.
pub fn view<'a, T: Element>(
    array: &'a PyReadonlyArray2<'_, T>,
    name: &str,
) -> PyResult<MatRef<'a, T>> {
    let shape = array.shape();
    let (rows, cols) = (shape[0], shape[1]);
    let itemsize = std::mem::size_of::<T>() as isize;
    let strides = array.strides();
    if strides.iter().any(|s| s % itemsize != 0)
        || !(array.data() as usize).is_multiple_of(std::mem::align_of::<T>())
    {
        return Err(PyValueError::new_err(format!(
            "{name}: array memory is not aligned to its element size; pass a copy (numpy.ascontiguousarray)"
        )));
    }
    let (rs, cs) = (strides[0] / itemsize, strides[1] / itemsize);
    // SAFETY: numpy guarantees that `data + i*rs + j*cs` is inside the buffer for
    // i < rows, j < cols, the pointer is aligned (checked above), and the read-only
    // borrow held by `array` outlives the returned view.
    Ok(unsafe { MatRef::from_raw_parts(array.data() as *const T, rows, cols, rs, cs) })
}

/// A new C-contiguous numpy array holding a copy of `m`.
pub fn to_numpy<'py, T: Element + Copy>(py: Python<'py>, m: &Mat<T>) -> Bound<'py, PyArray2<T>> {
    Array2::from_shape_fn((m.nrows(), m.ncols()), |(i, j)| m[(i, j)]).into_pyarray(py)
}

/// The core's thread policy (sequential below an order), re-exported for the
/// wrappers: see `gramian_core::linalg::threads`.
pub use gramian_core::linalg::threads::parallelism;

/// A system `(A, B, C, D)` as it comes from Python: four float64 arrays.
pub(crate) type SystemPy<'py> = (
    PyReadonlyArray2<'py, f64>,
    PyReadonlyArray2<'py, f64>,
    PyReadonlyArray2<'py, f64>,
    PyReadonlyArray2<'py, f64>,
);

/// Zero-copy views of a system tuple (unchecked shapes); a nonempty `name`
/// prefixes the matrices in errors (`name.A`).
pub(crate) fn system_view<'a>(s: &'a SystemPy<'_>, name: &str) -> PyResult<System<'a>> {
    let label = |m: &str| {
        if name.is_empty() {
            m.to_string()
        } else {
            format!("{name}.{m}")
        }
    };
    Ok(System {
        a: view(&s.0, &label("A"))?,
        b: view(&s.1, &label("B"))?,
        c: view(&s.2, &label("C"))?,
        d: view(&s.3, &label("D"))?,
    })
}

/// Zero-copy views of a system passed as four arrays `A, B, C, D` (unchecked shapes).
pub(crate) fn abcd_view<'a>(
    a: &'a PyReadonlyArray2<'_, f64>,
    b: &'a PyReadonlyArray2<'_, f64>,
    c: &'a PyReadonlyArray2<'_, f64>,
    d: &'a PyReadonlyArray2<'_, f64>,
) -> PyResult<System<'a>> {
    Ok(System {
        a: view(a, "A")?,
        b: view(b, "B")?,
        c: view(c, "C")?,
        d: view(d, "D")?,
    })
}

/// The Gramian route named by Python's `solver` keyword (`'auto'`, `'schur'`, `'sign'`).
pub(crate) fn gramian_solver(name: &str) -> PyResult<GramianSolver> {
    match name {
        "auto" => Ok(GramianSolver::Auto),
        "schur" => Ok(GramianSolver::Schur),
        "sign" => Ok(GramianSolver::Sign),
        _ => Err(PyValueError::new_err(format!(
            "solver must be 'auto', 'schur' or 'sign', got {name:?}"
        ))),
    }
}
