//! Transfer-function values `G(s) = C (sI − A)⁻¹ B + D` at many points.
//!
//! One complex Schur form `A = Z T Zᴴ` (from the real Schur form) serves every point: with `B̂ = Zᴴ B` and
//! `Ĉ = C Z`, `G(s) = Ĉ (sI − T)⁻¹ B̂ + D`, a triangular back substitution of
//! O(n² m) per point instead of an O(n³) factorization.
//!
//! | here | SLICOT |
//! | --- | --- |
//! | [`transfer_values`] | `TB05AD` (which uses a Hessenberg form) |

use crate::error::{require_system, GramianError, Result};
use crate::linalg::schur::{real_schur, real_to_complex_schur};
use faer::linalg::matmul::matmul;
use faer::{c64, Accum, Mat, MatRef, Par};
use rayon::prelude::*;

/// A system prepared for evaluating its transfer matrix at many points.
pub struct TransferEvaluator {
    /// The real Schur form `A = Z T Zᵀ` the complex one comes from.
    real: (Mat<f64>, Mat<f64>),
    t: Mat<c64>,
    bz: Mat<c64>,
    cz: Mat<c64>,
    d: Mat<c64>,
}

fn complexify(x: MatRef<'_, f64>) -> Mat<c64> {
    Mat::from_fn(x.nrows(), x.ncols(), |i, j| c64::new(x[(i, j)], 0.0))
}

impl TransferEvaluator {
    /// Computes the complex Schur form of `A` and the transformed `B`, `C`.
    pub fn new(
        a: MatRef<'_, f64>,
        b: MatRef<'_, f64>,
        c: MatRef<'_, f64>,
        d: MatRef<'_, f64>,
        par: Par,
    ) -> Result<Self> {
        require_system(a, b, c, d)?;
        for (x, name) in [(a, "A"), (b, "B"), (c, "C"), (d, "D")] {
            if !x.is_all_finite() {
                return Err(GramianError::InvalidInput(format!(
                    "{name} has non-finite entries"
                )));
            }
        }
        let (tr, zr) = real_schur(a, par)?;
        Ok(Self::from_real_schur(b, c, d, (tr, zr), par))
    }

    /// [`TransferEvaluator::new`] from a given real Schur form `A = Z T Zᵀ`
    /// (the caller's: shapes and finiteness as checked by `new`).
    pub fn from_real_schur(
        b: MatRef<'_, f64>,
        c: MatRef<'_, f64>,
        d: MatRef<'_, f64>,
        (tr, zr): (Mat<f64>, Mat<f64>),
        par: Par,
    ) -> Self {
        let (n, m, p) = (tr.nrows(), b.ncols(), c.nrows());
        let (t, z) = real_to_complex_schur(tr.as_ref(), zr.as_ref());
        let one = c64::new(1.0, 0.0);
        let mut bz = Mat::<c64>::zeros(n, m);
        matmul(
            bz.as_mut(),
            Accum::Replace,
            z.adjoint(),
            complexify(b).as_ref(),
            one,
            par,
        );
        let mut cz = Mat::<c64>::zeros(p, n);
        matmul(
            cz.as_mut(),
            Accum::Replace,
            complexify(c).as_ref(),
            z.as_ref(),
            one,
            par,
        );
        Self {
            real: (tr, zr),
            t,
            bz,
            cz,
            d: complexify(d),
        }
    }

    /// The real Schur form `(T, Z)` of `A` (`A = Z T Zᵀ`), for callers that need
    /// it too (e.g. the Gramians of [`crate::systems::norms::Rerealize`]).
    pub fn real_schur(&self) -> (MatRef<'_, f64>, MatRef<'_, f64>) {
        (self.real.0.as_ref(), self.real.1.as_ref())
    }

    /// Number of outputs and inputs `(p, m)`.
    pub fn shape(&self) -> (usize, usize) {
        (self.d.nrows(), self.d.ncols())
    }

    /// Eigenvalues of `A` (the diagonal of its complex Schur form).
    pub fn poles(&self) -> Vec<c64> {
        // `t` is n × n: every (i, i) is inside.
        (0..self.t.nrows()).map(|i| self.t[(i, i)]).collect()
    }

    /// `G(s)`; a point on a pole gives infinite entries.
    pub fn eval(&self, s: c64) -> Mat<c64> {
        let y = shifted_triangular_solve(self.t.as_ref(), self.bz.as_ref(), s);
        let mut g = self.d.clone();
        matmul(
            g.as_mut(),
            Accum::Add,
            self.cz.as_ref(),
            y.as_ref(),
            c64::new(1.0, 0.0),
            Par::Seq,
        );
        g
    }

    /// `G(s_k)` for every point (in parallel), as one row-major `(k, p, m)` buffer.
    pub fn eval_many(&self, points: &[c64]) -> Vec<c64> {
        let (p, m) = self.shape();
        let block = p * m;
        let mut out = vec![c64::new(0.0, 0.0); points.len() * block];
        if block == 0 {
            return out;
        }
        out.par_chunks_mut(block)
            .zip(points.par_iter())
            .for_each(|(dst, &s)| {
                // `dst` has p·m entries and `g` is p × m: i·m + j < p·m.
                let g = self.eval(s);
                for i in 0..p {
                    for j in 0..m {
                        dst[i * m + j] = g[(i, j)];
                    }
                }
            });
        out
    }
}

/// `G(s_k) = C (s_k I − A)⁻¹ B + D` for every `s_k`, returned as one row-major
/// buffer of shape `(k, p, m)`. A point on a pole gives infinite entries.
pub fn transfer_values(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    c: MatRef<'_, f64>,
    d: MatRef<'_, f64>,
    points: &[c64],
    par: Par,
) -> Result<Vec<c64>> {
    Ok(TransferEvaluator::new(a, b, c, d, par)?.eval_many(points))
}

/// Solves `(sI − T) Y = R` for upper-triangular `T` by column-oriented back
/// substitution (reads `T` column by column, contiguous in memory).
///
/// `t` is the n × n Schur form and `r` has n rows (both from [`TransferEvaluator::new`],
/// whose shapes `require_system` checked), so every index below is in range.
fn shifted_triangular_solve(t: MatRef<'_, c64>, r: MatRef<'_, c64>, s: c64) -> Mat<c64> {
    let n = t.nrows();
    let mut y = r.to_owned();
    for col in 0..y.ncols() {
        for j in (0..n).rev() {
            let yj = y[(j, col)] / (s - t[(j, j)]);
            y[(j, col)] = yj;
            if yj != c64::new(0.0, 0.0) {
                for i in 0..j {
                    // (sI − T) has −T[i, j] above the diagonal.
                    y[(i, col)] += t[(i, j)] * yj;
                }
            }
        }
    }
    y
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::linalg::solvers::Solve;

    #[test]
    fn first_order_lag() {
        // G(s) = 2 / (s + 3) + 0.5
        let a = Mat::from_fn(1, 1, |_, _| -3.0);
        let b = Mat::from_fn(1, 1, |_, _| 1.0);
        let c = Mat::from_fn(1, 1, |_, _| 2.0);
        let d = Mat::from_fn(1, 1, |_, _| 0.5);
        let s = [c64::new(0.0, 0.0), c64::new(0.0, 3.0)];
        let g =
            transfer_values(a.as_ref(), b.as_ref(), c.as_ref(), d.as_ref(), &s, Par::Seq).unwrap();
        assert!((g[0] - c64::new(2.0 / 3.0 + 0.5, 0.0)).norm() < 1e-15);
        let expect = c64::new(2.0, 0.0) / c64::new(3.0, 3.0) + c64::new(0.5, 0.0);
        assert!((g[1] - expect).norm() < 1e-15);
    }

    #[test]
    fn matches_dense_solve() {
        let n = 7;
        let a = Mat::from_fn(n, n, |i, j| {
            ((i * 7 + j * 3) % 11) as f64 / 5.0 - 1.0 - if i == j { 3.0 } else { 0.0 }
        });
        let b = Mat::from_fn(n, 2, |i, j| (i + 2 * j) as f64 / 3.0 - 1.0);
        let c = Mat::from_fn(3, n, |i, j| ((i * j) % 5) as f64 - 2.0);
        let d = Mat::<f64>::zeros(3, 2);
        let s = c64::new(0.3, 1.7);
        let g = transfer_values(
            a.as_ref(),
            b.as_ref(),
            c.as_ref(),
            d.as_ref(),
            &[s],
            Par::Seq,
        )
        .unwrap();
        let m = Mat::from_fn(n, n, |i, j| {
            let diag = if i == j { s } else { c64::new(0.0, 0.0) };
            diag - c64::new(a[(i, j)], 0.0)
        });
        let x = m.partial_piv_lu().solve(complexify(b.as_ref()));
        for i in 0..3 {
            for j in 0..2 {
                let mut v = c64::new(0.0, 0.0);
                for k in 0..n {
                    v += c64::new(c[(i, k)], 0.0) * x[(k, j)];
                }
                assert!((v - g[i * 2 + j]).norm() < 1e-12 * (1.0 + v.norm()));
            }
        }
    }
}
