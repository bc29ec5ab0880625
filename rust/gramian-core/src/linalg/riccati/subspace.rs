//! The stable invariant subspace of a 2n×2n matrix and the Riccati solution
//! `X = U₂ U₁⁻¹` it spans (Laub's Schur method).
//!
//! One real Schur form `C = Z T Zᵀ` is reordered so that the eigenvalues with
//! negative real part lead; there must be exactly `n` of them, none too close to
//! the imaginary axis. The first n Schur vectors `[U₁; U₂]` then span the stable
//! subspace, `X = U₂ U₁⁻¹` (U₁ must be well conditioned), and `U₁ᵀ U₂` must be
//! symmetric (it is for the Hamiltonian / symplectic problems, Laub 1979, Thm. 5).

use super::condition::rcond_lu;
use super::stability::ADVICE;
use super::standard::symmetrize;
use crate::error::{GramianError, Result};
use crate::linalg::schur::blocks::eigenvalues;
use crate::linalg::schur::real_schur;
use crate::linalg::schur::reorder::reorder_real_par;
use faer::linalg::matmul::matmul;
use faer::linalg::solvers::Solve;
use faer::{Accum, Mat, Par};

/// What the Schur method found.
pub(crate) struct Subspace {
    pub x: Mat<f64>,
    /// Reciprocal condition estimate of `U₁` (small: X is ill-conditioned).
    pub rcond: f64,
}

/// Message for a spectrum that does not split into n stable and n unstable
/// eigenvalues.
fn no_split(what: &str, boundary: &str, stable: usize, n: usize) -> GramianError {
    GramianError::Singular(format!(
        "no stabilizing solution: the {what} has {stable} stable eigenvalues instead of {n} \
         (eigenvalues on, or too close to, the {boundary}); {ADVICE}"
    ))
}

/// Solves for `X` from the matrix `c` whose left-half-plane eigenvalues define
/// the stabilizing solution. `what` names the matrix and `boundary` the boundary
/// of its stability region in the error messages. `isotropy` refuses a computed
/// subspace that is far from isotropic; without it (a second attempt, whose
/// result the caller's residual and closed-loop checks judge) the symmetric part
/// of `X` is returned for the Newton steps to refine.
pub(crate) fn stable_solution(
    c: Mat<f64>,
    what: &str,
    boundary: &str,
    isotropy: bool,
    par: Par,
) -> Result<Subspace> {
    let n2 = c.nrows();
    let n = n2 / 2;
    let scale = c.norm_l2().max(f64::MIN_POSITIVE);
    let (mut t, mut z) = real_schur(c.as_ref(), par)?;
    drop(c);
    let ev = eigenvalues(t.as_ref());
    let tol = 10.0 * n2 as f64 * f64::EPSILON * scale;
    if ev.iter().any(|l| l.re.abs() <= tol) {
        return Err(GramianError::Singular(format!(
            "no stabilizing solution: the {what} has eigenvalues on (or too close to) the \
             {boundary}; {ADVICE}"
        )));
    }
    let select: Vec<bool> = ev.iter().map(|l| l.re < 0.0).collect();
    let stable = select.iter().filter(|&&s| s).count();
    if stable != n {
        return Err(no_split(what, boundary, stable, n));
    }
    let sdim = reorder_real_par(t.as_mut(), z.as_mut(), &select, par)?;
    drop(t);
    if sdim != n {
        return Err(no_split(what, boundary, sdim, n));
    }
    let u1 = z.as_ref().submatrix(0, 0, n, n);
    let u2 = z.as_ref().submatrix(n, 0, n, n);
    let lu = u1.partial_piv_lu();
    let rcond = rcond_lu(u1, &lu);
    if rcond < f64::EPSILON {
        return Err(GramianError::Singular(format!(
            "no finite stabilizing solution: the stable subspace basis U₁ is singular \
             (reciprocal condition number {rcond:.1e}); {ADVICE}"
        )));
    }
    // U₁ᵀ U₂ is symmetric for an isotropic (Lagrangian) subspace.
    let mut sym = Mat::<f64>::zeros(n, n);
    matmul(sym.as_mut(), Accum::Replace, u1.transpose(), u2, 1.0, par);
    let asym = (&sym - sym.transpose()).norm_l2();
    if isotropy && asym > 0.1 * sym.norm_l2().max(1e3 * f64::EPSILON) {
        return Err(GramianError::Singular(format!(
            "no stabilizing solution: the {what} has eigenvalues too close to the {boundary} \
             (the computed stable subspace is not isotropic); {ADVICE}"
        )));
    }
    // Xᵀ = U₁⁻ᵀ U₂ᵀ, and X is symmetric.
    let mut x = lu.solve_transpose(u2.transpose()).transpose().to_owned();
    symmetrize(&mut x);
    Ok(Subspace { x, rcond })
}
