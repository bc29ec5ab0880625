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
//!
//! | here | SLICOT / paper |
//! | --- | --- |
//! | [`schur_solution`] | `SB02MD` (`dico = 'D'`), which forms the symplectic matrix with `A⁻¹`; here the Cayley transform of the pencil instead (Laub 1979; Arnold–Laub 1984, the approach of `SB02OD` without QZ) |

use super::condition::rcond_lu;
use super::scaling::{scaled, unscale_solution};
use super::standard::reduce;
use super::subspace::{stable_solution, Subspace};
use super::Problem;
use crate::error::Result;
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

/// Schur-method solution of the discrete equation (before refinement). `flip`
/// takes the other Cayley map than the condition rule below picks: when both
/// `L ± M` are ill conditioned (rcond 1e-18 for a cheap-control problem with
/// `‖Ã‖ ≈ 2e7`), their condition numbers do not tell which map is accurate, so the
/// caller tries the second one when the first solution fails its checks; that
/// second attempt skips the isotropy test of [`stable_solution`] (its subspace may
/// be only roughly right, which the Newton steps repair or the checks refuse).
pub(crate) fn schur_solution(
    p: &Problem<'_>,
    balanced: bool,
    flip: bool,
    par: Par,
) -> Result<Subspace> {
    let std = reduce(p, par)?;
    let (a, g, q, d) = scaled(std.a, std.g, std.q, balanced);
    let plus = pencil_sum(&a, &g, &q, 1.0);
    let minus = pencil_sum(&a, &g, &q, -1.0);
    let plus_lu = plus.partial_piv_lu();
    let rc_plus = rcond_lu(plus.as_ref(), &plus_lu);
    let use_plus = rc_plus >= RCOND_SWITCH || {
        let minus_lu = minus.partial_piv_lu();
        // Both maps ill conditioned is not proof of an eigenvalue at ±1 (a badly
        // scaled pencil shows it too): go on with the better one; the residual and
        // closed-loop checks of the caller decide whether the solution holds.
        rcond_lu(minus.as_ref(), &minus_lu) <= rc_plus
    };
    let c = if use_plus != flip {
        plus_lu.solve(&minus)
    } else {
        minus.partial_piv_lu().solve(&plus)
    };
    drop((plus, minus, a, g, q));
    let mut sub = stable_solution(c, "symplectic pencil", "unit circle", !flip, par)?;
    unscale_solution(&d, &mut sub.x);
    Ok(sub)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::schur::blocks::eigenvalues;
    use crate::linalg::schur::real_schur;

    /// The Cayley map sends the pencil eigenvalues λ to (λ − 1)/(λ + 1).
    #[test]
    fn cayley_map_of_the_symplectic_pencil() {
        // Compare with the eigenvalues of M⁻¹ L (M is invertible here).
        let n = 2;
        let a = Mat::<f64>::from_fn(n, n, |i, j| [[0.9, 0.4], [-0.3, 1.3]][i][j]);
        let g = Mat::<f64>::from_fn(n, n, |i, j| [[1.0, 0.2], [0.2, 0.5]][i][j]);
        let q = Mat::<f64>::from_fn(n, n, |i, j| [[2.0, -0.1], [-0.1, 1.0]][i][j]);
        let plus = pencil_sum(&a, &g, &q, 1.0);
        let minus = pencil_sum(&a, &g, &q, -1.0);
        let c = plus.partial_piv_lu().solve(&minus);
        // L and M from L ± M.
        let l = (&plus + &minus) * faer::Scale(0.5);
        let m = (&plus - &minus) * faer::Scale(0.5);
        let ml = m.partial_piv_lu().solve(&l);
        let mut lam: Vec<_> = eigenvalues(real_schur(ml.as_ref(), Par::Seq).unwrap().0.as_ref());
        let mut mu: Vec<_> = eigenvalues(real_schur(c.as_ref(), Par::Seq).unwrap().0.as_ref());
        let mapped = |l: faer::c64| (l - faer::c64::new(1.0, 0.0)) / (l + faer::c64::new(1.0, 0.0));
        let key =
            |z: &faer::c64| (z.re * 1e6).round() as i64 * 1_000_000 + (z.im * 1e3).round() as i64;
        let mut image: Vec<_> = lam.drain(..).map(mapped).collect();
        image.sort_by_key(key);
        mu.sort_by_key(key);
        for (x, y) in image.iter().zip(&mu) {
            assert!((x - y).norm() < 1e-12, "{x:?} vs {y:?}");
        }
        // Symplectic: the eigenvalues come in pairs λ, 1/λ, i.e. μ, −μ.
        let stable = mu.iter().filter(|z| z.re < 0.0).count();
        assert_eq!(stable, n);
    }
}
