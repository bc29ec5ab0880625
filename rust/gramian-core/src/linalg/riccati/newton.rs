//! Residuals of the original (generalized) equations and one Newton step on them.
//!
//! Continuous (Kleinman 1968): with `K = R⁻¹ (Bᵀ X E + Sᵀ)` and `A_k = A − B K`
//! the derivative of the residual `F(X)` is `Δ ↦ A_kᵀ Δ E + Eᵀ Δ A_k`, so the
//! correction solves the Lyapunov equation `A_kᵀ Δ E + Eᵀ Δ A_k = −F(X)`.
//!
//! Discrete (Hewer 1971): with `K = (R + Bᵀ X B)⁻¹ (Bᵀ X A + Sᵀ)` and
//! `A_k = A − B K` the derivative is `Δ ↦ A_kᵀ Δ A_k − Eᵀ Δ E`, so the correction
//! solves the Stein equation `A_kᵀ Δ A_k − Eᵀ Δ E + F(X) = 0`.
//!
//! With `E` both are brought to `E = I` by the congruence `E⁻ᵀ · E⁻¹`
//! (`Â_k = A_k E⁻¹`), balanced by a diagonal similarity (see [`ClosedLoop`]),
//! and solved by the Bartels–Stewart solvers of [`crate::linalg::lyapunov`].
//!
//! | here | SLICOT / paper |
//! | --- | --- |
//! | [`continuous_step`] | Kleinman 1968; the Newton step of `SG02CD` (`dico = 'C'`) |
//! | [`discrete_step`] | Hewer 1971; `SG02CD` (`dico = 'D'`) |

use super::scaling::balance_nonnegative;
use super::standard::{solve_et, symmetrize, times_einv};
use super::Problem;
use crate::error::{GramianError, Result};
use crate::linalg::lyapunov::{solve_continuous_lyapunov_real, solve_discrete_lyapunov_real};
use faer::linalg::matmul::matmul;
use faer::linalg::solvers::{PartialPivLu, Solve};
use faer::{Accum, Mat, MatRef, Par};

/// The residual `F(X)`, its size relative to the terms that make it up, and the
/// gain `K` (m×n).
pub(crate) struct Residual {
    pub f: Mat<f64>,
    pub relative: f64,
    pub k: Mat<f64>,
}

/// `M E` (or `M` when `E = I`).
fn times_e(m: MatRef<'_, f64>, e: Option<MatRef<'_, f64>>, par: Par) -> Mat<f64> {
    match e {
        None => m.to_owned(),
        Some(e) => {
            let mut out = Mat::<f64>::zeros(m.nrows(), e.ncols());
            matmul(out.as_mut(), Accum::Replace, m, e, 1.0, par);
            out
        }
    }
}

fn product(a: MatRef<'_, f64>, b: MatRef<'_, f64>, par: Par) -> Mat<f64> {
    let mut out = Mat::<f64>::zeros(a.nrows(), b.ncols());
    matmul(out.as_mut(), Accum::Replace, a, b, 1.0, par);
    out
}

/// `‖F‖_F / (sum of the Frobenius norms of its terms)`, 0 when all vanish.
fn relative(f: &Mat<f64>, terms: f64) -> f64 {
    let nf = f.norm_l2();
    if terms > 0.0 {
        nf / terms
    } else {
        nf
    }
}

/// Continuous residual `Aᵀ X E + Eᵀ X A − (Eᵀ X B + S) R⁻¹ (Bᵀ X E + Sᵀ) + Q`.
pub(crate) fn continuous_residual(
    p: &Problem<'_>,
    r_lu: &PartialPivLu<f64>,
    x: MatRef<'_, f64>,
    par: Par,
) -> Residual {
    let xe = times_e(x, p.e, par);
    let atxe = product(p.a.transpose(), xe.as_ref(), par);
    let mut nmat = product(p.b.transpose(), xe.as_ref(), par); // Bᵀ X E + Sᵀ
    if let Some(s) = p.s {
        nmat += s.transpose();
    }
    let k = r_lu.solve(&nmat);
    let quad = product(nmat.transpose(), k.as_ref(), par);
    let mut f = &atxe + atxe.transpose() - &quad + p.q;
    symmetrize(&mut f);
    let terms = 2.0 * atxe.norm_l2() + quad.norm_l2() + p.q.norm_l2();
    Residual {
        relative: relative(&f, terms),
        f,
        k,
    }
}

/// Discrete residual `Aᵀ X A − Eᵀ X E − (Aᵀ X B + S)(R + Bᵀ X B)⁻¹(Bᵀ X A + Sᵀ) + Q`.
/// Fails when `R + Bᵀ X B` is exactly singular or the gain overflows.
///
/// `W = R + Bᵀ X B` is not refused for a small condition estimate: it is
/// ill-conditioned whenever `Bᵀ X B` dominates `R` in some directions only (more
/// inputs than states, where `Bᵀ X B` has rank ≤ n, or a large `B`: at n = 1,
/// m = 4, ‖B‖ = 1e7 its rcond is 3e-16 for a solution X = 2 that scipy and we
/// compute to full accuracy), yet the gain `K = W⁻¹ (Bᵀ X A + Sᵀ)` enters the
/// equation and the closed loop only through `B K` and `(Aᵀ X B + S) K`, which a
/// backward-stable LU solve gives to working accuracy relative to `‖B‖ ‖K‖`:
/// its error `W⁻¹ δW K` is damped by `B W⁻¹` in exactly the directions where `W`
/// is large. Whether `X` holds is decided by the residual and the closed-loop
/// eigenvalues ([`super::stability`]), not by the conditioning of `W`.
pub(crate) fn discrete_residual(p: &Problem<'_>, x: MatRef<'_, f64>, par: Par) -> Result<Residual> {
    let xa = product(x, p.a, par);
    let atxa = product(p.a.transpose(), xa.as_ref(), par);
    let xe = times_e(x, p.e, par);
    let etxe = match p.e {
        None => x.to_owned(),
        Some(e) => product(e.transpose(), xe.as_ref(), par),
    };
    let xb = product(x, p.b, par);
    let w = product(p.b.transpose(), xb.as_ref(), par) + p.r; // R + Bᵀ X B
    let mut nmat = product(p.b.transpose(), xa.as_ref(), par); // Bᵀ X A + Sᵀ
    if let Some(s) = p.s {
        nmat += s.transpose();
    }
    let w_lu = w.partial_piv_lu();
    let k = w_lu.solve(&nmat);
    let finite = (0..k.ncols()).all(|j| (0..k.nrows()).all(|i| k[(i, j)].is_finite()));
    if !finite {
        return Err(GramianError::Singular(format!(
            "R + Bᵀ X B is singular at the computed X (the gain (R + Bᵀ X B)⁻¹ (Bᵀ X A + Sᵀ) is \
             not finite); {}",
            super::stability::ADVICE
        )));
    }
    let quad = product(nmat.transpose(), k.as_ref(), par);
    let f = joseph(p, x, etxe.as_ref(), k.as_ref(), par);
    let terms = atxa.norm_l2() + etxe.norm_l2() + quad.norm_l2() + p.q.norm_l2();
    Ok(Residual {
        relative: relative(&f, terms),
        f,
        k,
    })
}

/// The discrete residual in Joseph's form at the gain `K` of `X`,
/// `F = A_kᵀ X A_k − Eᵀ X E + [I; −K]ᵀ [Q S; Sᵀ R] [I; −K]` with `A_k = A − B K`
/// (expand `A_kᵀ X A_k` and use `(R + BᵀXB) K = BᵀXA + Sᵀ`), symmetrized.
///
/// It equals the residual of [`discrete_residual`]'s docstring but is stationary in
/// `K`: the error of the computed gain (the solve with a possibly ill-conditioned
/// `R + BᵀXB`) enters only at second order, whereas in `AᵀXA − (AᵀXB + S) K` it
/// enters at first order, multiplied by `‖AᵀXB‖`, and the two large terms cancel.
/// The Newton (Hewer) correction is only as accurate as this residual: on a
/// strongly unstable 7-state system (|λ(A)| up to 10.4, one input, ‖X‖ = 1.2e12,
/// campaign recipe seed=0, dtype='int') the plain form leaves X 1.5e-4 off a 60-digit
/// reference at a relative residual of 4e-15, this form 5e-7 (scipy: 4e-6).
fn joseph(
    p: &Problem<'_>,
    x: MatRef<'_, f64>,
    etxe: MatRef<'_, f64>,
    k: MatRef<'_, f64>,
    par: Par,
) -> Mat<f64> {
    let mut ak = p.a.to_owned();
    matmul(ak.as_mut(), Accum::Add, p.b, k, -1.0, par);
    let xak = product(x, ak.as_ref(), par);
    let mut f = product(ak.transpose(), xak.as_ref(), par) - etxe + p.q;
    let rk = product(p.r, k, par);
    matmul(f.as_mut(), Accum::Add, k.transpose(), rk.as_ref(), 1.0, par);
    if let Some(s) = p.s {
        let sk = product(s, k, par);
        f -= &sk + sk.transpose();
    }
    symmetrize(&mut f);
    f
}

/// The closed loop at `X`, balanced: `a = D⁻¹ Â_k D` with `Â_k = (A − B K) E⁻¹`,
/// and `f = D F̂ D` with `F̂ = E⁻ᵀ F E⁻¹`, for a diagonal `D` (powers of two) that
/// balances `Â_k` (see [`balance_nonnegative`]).
///
/// Any diagonal `D` maps the correction equations to themselves:
/// `Â_kᵀ Δ + Δ Â_k = −F̂` becomes `aᵀ Δ' + Δ' a = −f` and
/// `Â_kᵀ Δ Â_k − Δ + F̂ = 0` becomes `aᵀ Δ' a − Δ' + f = 0`, with `Δ' = D Δ D`.
/// The balancing keeps the Lyapunov solver's separation test (relative to
/// `‖a‖`) meaningful when the data are badly scaled (a closed loop with
/// `‖Â_k‖ ≈ 10²⁰` and eigenvalues of size 10 would otherwise look singular).
pub(crate) struct ClosedLoop {
    pub a: Mat<f64>,
    pub f: Mat<f64>,
    pub d: Vec<f64>,
}

/// The [`ClosedLoop`] at the residual `res`.
pub(crate) fn closed_loop(
    p: &Problem<'_>,
    e_lu: Option<&PartialPivLu<f64>>,
    res: &Residual,
    par: Par,
) -> ClosedLoop {
    let mut ak = p.a.to_owned();
    matmul(ak.as_mut(), Accum::Add, p.b, res.k.as_ref(), -1.0, par);
    let (mut a, mut f) = match e_lu {
        None => (ak, res.f.clone()),
        Some(lu) => {
            let ak = times_einv(lu, ak.as_ref());
            let ef = solve_et(lu, res.f.as_ref());
            let mut fh = times_einv(lu, ef.as_ref());
            symmetrize(&mut fh);
            (ak, fh)
        }
    };
    let n = a.nrows();
    let mut w = Mat::<f64>::from_fn(n, n, |i, j| if i == j { 0.0 } else { a[(i, j)].abs() });
    let d = if w.norm_max().is_finite() {
        balance_nonnegative(&mut w)
    } else {
        vec![1.0; n]
    };
    for j in 0..n {
        for i in 0..n {
            a[(i, j)] *= d[j] / d[i];
            f[(i, j)] *= d[i] * d[j];
        }
    }
    ClosedLoop { a, f, d }
}

/// `Δ = D⁻¹ Δ' D⁻¹`, symmetrized.
fn unscale(cl: &ClosedLoop, mut delta: Mat<f64>) -> Mat<f64> {
    let n = cl.d.len();
    for j in 0..n {
        for i in 0..n {
            delta[(i, j)] /= cl.d[i] * cl.d[j];
        }
    }
    symmetrize(&mut delta);
    delta
}

/// Newton–Kleinman correction `Δ` of the continuous equation at `X`.
pub(crate) fn continuous_step(cl: &ClosedLoop, par: Par) -> Result<Mat<f64>> {
    // aᵀ Δ' + Δ' a = −f is `a' X + X a'ᵀ = q` with a' = aᵀ.
    let sol = solve_continuous_lyapunov_real(cl.a.transpose(), (-&cl.f).as_ref(), par)?;
    Ok(unscale(cl, sol.x))
}

/// Hewer correction `Δ` of the discrete equation at `X`.
pub(crate) fn discrete_step(cl: &ClosedLoop, par: Par) -> Result<Mat<f64>> {
    // aᵀ Δ' a − Δ' + f = 0 is `a' X a'ᵀ − X + q = 0` with a' = aᵀ.
    let sol = solve_discrete_lyapunov_real(cl.a.transpose(), cl.f.as_ref(), par)?;
    Ok(unscale(cl, sol.x))
}
