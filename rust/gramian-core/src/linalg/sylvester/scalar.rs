//! The two scalar types of the solvers (`f64` with real Schur forms, `c64` with
//! complex Schur forms) behind one private trait, so that every kernel is
//! written once.

use crate::error::Result;
use crate::linalg::schur::{self, blocks};
use faer::traits::ComplexField;
use faer::{c64, Mat, MatRef, Par};
use std::ops::{Add, AddAssign, Div, Mul, Neg, Sub, SubAssign};

/// A scalar of a (quasi-)triangular Schur form: `f64` (1×1 and 2×2 diagonal
/// blocks) or `c64` (1×1 blocks only).
pub(crate) trait Scalar:
    ComplexField<Real = f64>
    + Copy
    + Send
    + Sync
    + PartialEq
    + std::fmt::Debug
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
    + 'static
{
    /// `x + 0i`.
    fn real(x: f64) -> Self;
    /// Complex conjugate.
    fn cj(self) -> Self;
    /// Modulus.
    fn modulus(self) -> f64;
    /// False for NaN or infinite parts.
    fn finite(self) -> bool;
    /// `self / d` for `d ≠ 0` without forming `|d|²` (Smith's algorithm for `c64`),
    /// so that it neither overflows nor underflows when the quotient does not.
    fn quotient(self, d: Self) -> Self;
    /// `is_start[k]` is true when a diagonal block of `t` begins at row `k`;
    /// `None` when `t` is not (quasi-)upper-triangular.
    fn block_starts(t: MatRef<'_, Self>) -> Option<Vec<bool>>;
    /// Eigenvalues of the (quasi-)triangular `t`, in diagonal order.
    fn eigenvalues(t: MatRef<'_, Self>) -> Vec<c64>;
    /// Schur form `A = Z T Zᴴ` (real or complex).
    fn schur(a: MatRef<'_, Self>, par: Par) -> Result<(Mat<Self>, Mat<Self>)>;
}

impl Scalar for f64 {
    fn real(x: f64) -> Self {
        x
    }
    fn cj(self) -> Self {
        self
    }
    fn modulus(self) -> f64 {
        self.abs()
    }
    fn finite(self) -> bool {
        self.is_finite()
    }
    fn quotient(self, d: Self) -> Self {
        self / d
    }
    fn block_starts(t: MatRef<'_, f64>) -> Option<Vec<bool>> {
        if !blocks::is_quasi_triangular(t) {
            return None;
        }
        let mut starts = vec![false; t.nrows()];
        for b in blocks::blocks(t) {
            starts[b.start] = true;
        }
        Some(starts)
    }
    fn eigenvalues(t: MatRef<'_, f64>) -> Vec<c64> {
        blocks::eigenvalues(t)
    }
    fn schur(a: MatRef<'_, f64>, par: Par) -> Result<(Mat<f64>, Mat<f64>)> {
        schur::real_schur(a, par)
    }
}

impl Scalar for c64 {
    fn real(x: f64) -> Self {
        c64::new(x, 0.0)
    }
    fn cj(self) -> Self {
        self.conj()
    }
    fn modulus(self) -> f64 {
        self.norm()
    }
    fn finite(self) -> bool {
        self.re.is_finite() && self.im.is_finite()
    }
    fn quotient(self, d: Self) -> Self {
        // `Complex`'s `/` divides by `|d|²`, which overflows for |d| > 1e154 (a
        // quotient 0) and underflows for |d| < 1e-154; Smith (1962) divides by the
        // larger part of `d` first.
        if d.re.abs() >= d.im.abs() {
            let r = d.im / d.re;
            let den = d.re + d.im * r;
            c64::new((self.re + self.im * r) / den, (self.im - self.re * r) / den)
        } else {
            let r = d.re / d.im;
            let den = d.re * r + d.im;
            c64::new((self.re * r + self.im) / den, (self.im * r - self.re) / den)
        }
    }
    fn block_starts(t: MatRef<'_, c64>) -> Option<Vec<bool>> {
        let n = t.nrows();
        let zero = c64::new(0.0, 0.0);
        let upper = (0..n).all(|j| ((j + 1)..n).all(|i| t[(i, j)] == zero));
        upper.then(|| vec![true; n])
    }
    fn eigenvalues(t: MatRef<'_, c64>) -> Vec<c64> {
        (0..t.nrows()).map(|k| t[(k, k)]).collect()
    }
    fn schur(a: MatRef<'_, c64>, par: Par) -> Result<(Mat<c64>, Mat<c64>)> {
        schur::complex_schur(a, par)
    }
}
