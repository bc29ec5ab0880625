//! Structure-preserving doubling for the discrete equation in standard form
//! `X = Ãᵀ X (I + G X)⁻¹ Ã + Q̃` (the triple of [`super::standard`]): the fallback of
//! the Cayley/Schur method of [`super::discrete`].
//!
//! With `A₀ = Ã`, `G₀ = G`, `H₀ = Q̃` and `Wₖ = I + Gₖ Hₖ`:
//!
//! * `Aₖ₊₁ = Aₖ Wₖ⁻¹ Aₖ`,
//! * `Gₖ₊₁ = Gₖ + Aₖ Wₖ⁻¹ Gₖ Aₖᵀ`,
//! * `Hₖ₊₁ = Hₖ + Aₖᵀ Hₖ Wₖ⁻¹ Aₖ`,
//!
//! and `Hₖ → X` quadratically (error `O(ρ^(2ᵏ))`, `ρ` the spectral radius of the
//! closed loop) when the symplectic pencil has no eigenvalues on the unit circle.
//! `Wₖ⁻¹ Gₖ` and `Hₖ Wₖ⁻¹` are symmetric (push-through), so every iterate stays
//! symmetric. Only n×n solves are involved, never the 2n×2n Cayley matrix, whose
//! norm grows like `‖G‖ ‖Q̃‖`: with cheap control (`‖B‖ ‖C‖ ≳ 10⁸` for `R ≈ I`) its
//! computed eigenvalues near ±1 are off by O(1), so the Schur method miscounts the
//! stable ones or meets a singular `U₁` although the equation is well posed.
//!
//! | here | paper |
//! | --- | --- |
//! | [`doubling_solution`] | SDA of Chu, Fan, Lin & Wang (2004), convergence by Lin & Xu (2006); cf. the doubling of Anderson (1978) |

use super::scaling::{scaled, unscale_solution};
use super::standard::{reduce, symmetrize};
use super::subspace::Subspace;
use super::Problem;
use crate::error::{GramianError, Result};
use faer::linalg::matmul::matmul;
use faer::linalg::solvers::Solve;
use faer::{Accum, Mat, MatRef, Par};

/// Doubling steps before giving up (quadratic convergence needs about
/// `log₂(log ε / log ρ)`: 10 for ρ = 0.99999).
const MAX_STEPS: usize = 60;

fn product(a: MatRef<'_, f64>, b: MatRef<'_, f64>, par: Par) -> Mat<f64> {
    let mut out = Mat::<f64>::zeros(a.nrows(), b.ncols());
    matmul(out.as_mut(), Accum::Replace, a, b, 1.0, par);
    out
}

fn all_finite(m: &Mat<f64>) -> bool {
    (0..m.ncols()).all(|j| (0..m.nrows()).all(|i| m[(i, j)].is_finite()))
}

fn diverged() -> GramianError {
    GramianError::Singular(
        "the doubling iteration of the discrete Riccati equation diverged".into(),
    )
}

/// The doubling solution of the discrete equation (before refinement). `rcond`
/// is that of the orthonormal basis `U₁` of `[I; X']` (`X'` the balanced
/// solution), `1/(1 + ‖X'‖²)` up to the norm estimate, the quantity the Schur
/// method reports.
pub(crate) fn doubling_solution(p: &Problem<'_>, balanced: bool, par: Par) -> Result<Subspace> {
    let std = reduce(p, par)?;
    let (mut a, mut g, mut h, d) = scaled(std.a, std.g, std.q, balanced);
    let n = a.nrows();
    let tol = n as f64 * f64::EPSILON;
    for _ in 0..MAX_STEPS {
        let mut w = product(g.as_ref(), h.as_ref(), par);
        for i in 0..n {
            w[(i, i)] += 1.0;
        }
        let lu = w.partial_piv_lu();
        let wa = lu.solve(&a); // W⁻¹ A
        let mut wg = lu.solve(&g); // W⁻¹ G (symmetric)
        symmetrize(&mut wg);
        let a_next = product(a.as_ref(), wa.as_ref(), par);
        let agw = product(a.as_ref(), wg.as_ref(), par);
        let mut g_next = g.clone();
        matmul(
            g_next.as_mut(),
            Accum::Add,
            agw.as_ref(),
            a.transpose(),
            1.0,
            par,
        );
        let hwa = product(h.as_ref(), wa.as_ref(), par);
        let mut h_next = h.clone();
        matmul(
            h_next.as_mut(),
            Accum::Add,
            a.transpose(),
            hwa.as_ref(),
            1.0,
            par,
        );
        symmetrize(&mut g_next);
        symmetrize(&mut h_next);
        if !(all_finite(&a_next) && all_finite(&g_next) && all_finite(&h_next)) {
            return Err(diverged());
        }
        let change = (&h_next - &h).norm_l2();
        let size = h_next.norm_l2();
        (a, g, h) = (a_next, g_next, h_next);
        if change <= tol * size {
            break;
        }
    }
    let rcond = 1.0 / (1.0 + h.norm_l2() * h.norm_l2());
    unscale_solution(&d, &mut h);
    Ok(Subspace { x: h, rcond })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scalar(v: f64) -> Mat<f64> {
        Mat::from_fn(1, 1, |_, _| v)
    }

    /// n = m = 1: `g x² + (1 − a² − q g) x − q = 0` with `g = b²/r`.
    #[test]
    fn doubling_matches_the_scalar_closed_form() {
        for (a, b, q, r) in [
            (2.0, 1.0, 3.0, 1.0),
            (0.5, 1e4, 1e4, 1.0),
            (-1.5, 0.1, 2.0, 4.0),
        ] {
            let (am, bm, qm, rm) = (scalar(a), scalar(b), scalar(q), scalar(r));
            let p = Problem::standard(am.as_ref(), bm.as_ref(), qm.as_ref(), rm.as_ref());
            let g = b * b / r;
            let c = a * a - 1.0 + q * g;
            let exact = (c + (c * c + 4.0 * g * q).sqrt()) / (2.0 * g);
            for balanced in [false, true] {
                let sub = doubling_solution(&p, balanced, Par::Seq).unwrap();
                let x = sub.x[(0, 0)];
                assert!(
                    (x - exact).abs() <= 1e-12 * exact,
                    "{a} {b}: {x} vs {exact}"
                );
                assert!(sub.rcond > 0.0 && sub.rcond <= 1.0);
            }
        }
    }
}
