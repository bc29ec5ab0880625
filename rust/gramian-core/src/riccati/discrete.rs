//! Discrete-time algebraic Riccati equation by a Cayley-transformed symplectic
//! pencil and the real Schur method (no QZ, no inverse of `A`).
//!
//! The stabilizing solution of `X = Ãᵀ X (I + G X)⁻¹ Ã + Q̃` (the standard triple
//! of [`super::standard`]) spans the deflating subspace `[I; X]` of
//! `L − λ M`, `L = [Ã, 0; −Q̃, I]`, `M = [I, G; 0, Ãᵀ]`, for the n eigenvalues
//! `|λ| < 1`. The Cayley transform `C = (L + M)⁻¹ (L − M)` has the same invariant
//! subspaces and eigenvalues `μ = (λ − 1)/(λ + 1)`, and `|λ| < 1 ⟺ Re μ < 0`,
//! so the continuous subspace solver applies. `L + M` is singular only for
//! `λ = −1` (on the unit circle, so no stabilizing solution); when it is ill
//! conditioned the inverse map `(L − M)⁻¹ (L + M)` (eigenvalues `1/μ`, same sign
//! of the real part, singular only for `λ = 1`) is used instead. A singular `A`
//! gives `λ = 0` and `λ = ∞`, i.e. `μ = −1` and `μ = 1`: no special case.

use super::condition::rcond_lu;
use super::scaling::{apply, symplectic_scaling, unscale_solution};
use super::standard::{reduce, RCOND_SINGULAR};
use super::subspace::{stable_solution, Subspace};
use super::Problem;
use crate::error::{GramianError, Result};
use faer::linalg::solvers::Solve;
use faer::{Mat, Par};

/// Below this reciprocal condition of `L + M` the other Cayley map is tried.
const RCOND_SWITCH: f64 = 1e-6;

/// `L + σ M` for σ = ±1.
fn pencil_sum(a: &Mat<f64>, g: &Mat<f64>, q: &Mat<f64>, sigma: f64) -> Mat<f64> {
    let n = a.nrows();
    Mat::<f64>::from_fn(2 * n, 2 * n, |i, j| {
        let delta = if i == j { 1.0 } else { 0.0 };
        match (i < n, j < n) {
            (true, true) => a[(i, j)] + sigma * delta,
            (true, false) => sigma * g[(i, j - n)],
            (false, true) => -q[(i - n, j)],
            (false, false) => delta + sigma * a[(j - n, i - n)],
        }
    })
}

/// Schur-method solution of the discrete equation (before refinement).
pub(crate) fn schur_solution(p: &Problem<'_>, balanced: bool, par: Par) -> Result<Subspace> {
    let n = p.a.nrows();
    let std = reduce(p, par)?;
    let (mut a, mut g, mut q) = (std.a, std.g, std.q);
    let d = if balanced {
        symplectic_scaling(a.as_ref(), g.as_ref(), q.as_ref())
    } else {
        vec![1.0; n]
    };
    apply(&d, &mut a, &mut g, &mut q);
    let plus = pencil_sum(&a, &g, &q, 1.0);
    let minus = pencil_sum(&a, &g, &q, -1.0);
    let plus_lu = plus.partial_piv_lu();
    let rc_plus = rcond_lu(plus.as_ref(), &plus_lu);
    let c = if rc_plus >= RCOND_SWITCH {
        plus_lu.solve(&minus)
    } else {
        let minus_lu = minus.partial_piv_lu();
        let rc_minus = rcond_lu(minus.as_ref(), &minus_lu);
        if rc_minus.max(rc_plus) < RCOND_SINGULAR {
            return Err(GramianError::Singular(format!(
                "no stabilizing solution: the symplectic pencil has eigenvalues at both ±1 \
                 (reciprocal condition numbers {rc_plus:.1e}, {rc_minus:.1e})"
            )));
        }
        if rc_minus > rc_plus {
            minus_lu.solve(&plus)
        } else {
            plus_lu.solve(&minus)
        }
    };
    drop((plus, minus, a, g, q));
    let mut sub = stable_solution(c, "symplectic pencil", "unit circle", par)?;
    unscale_solution(&d, &mut sub.x);
    Ok(sub)
}
