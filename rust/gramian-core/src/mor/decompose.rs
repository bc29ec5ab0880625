//! Stable/antistable additive decomposition `G = G_s + G_u` of a state-space
//! system (Enns' scheme for unstable plants; Bavely & Stewart's block
//! diagonalization).
//!
//! 1. Real Schur form `A = Z T Zᵀ`, reordered so that the stable eigenvalues lead:
//!    `T = [T11 T12; 0 T22]` with `λ(T11)` stable and `λ(T22)` unstable.
//! 2. The Sylvester equation `T11 Y − Y T22 = −T12` gives the block
//!    diagonalization `W⁻¹ T W = diag(T11, T22)` with `W = [I Y; 0 I]`,
//!    `W⁻¹ = [I −Y; 0 I]`.
//! 3. With the overall transformation `x = S x̃`, `S = Z W`, `S⁻¹ = W⁻¹ Zᵀ`:
//!    `G_s = (T11, (S⁻¹B)₁, (CS)₁)`, `G_u = (T22, (S⁻¹B)₂, (CS)₂)`.
//!
//! `A` is first balanced, `A ← D⁻¹ A D` (diagonal `D`, powers of 2, exact;
//! [`balance`]), as LAPACK's eigenvalue drivers do, so that the Schur form's
//! eigenvalue errors are of the order `ε·ν` used by the margin below; `D` is
//! folded into the returned transformation (`D Z W`).
//!
//! Stability is decided with a margin `δ` so that poles on or numerically near
//! the stability boundary count as unstable: continuous time `Re λ < −δ·ν`,
//! discrete time `|λ| < 1 − δ·max(1, ν)`, where `ν = ‖D⁻¹ A D‖_F` is the
//! Frobenius norm of `A` after diagonal (Parlett–Reinsch) balancing
//! ([`balanced_norm`]): the scale of the eigenvalue rounding errors, invariant
//! to a scaling of the states (a companion form has a huge `‖A‖_F` but well
//! determined eigenvalues).
//!
//! How accurate the parts are is not `cond(W)` alone: with `Zᵀ D⁻¹ B = [B₁; B₂]`
//! and `C D Z = [C₁ C₂]` the parts are `B_s = B₁ − Y B₂`, `C_s = C₁`,
//! `B_u = B₂`, `C_u = C₁ Y + C₂`, so every rounding error that `Y` amplifies
//! (in `Y B₂`, in `C₁ Y`, and the Sylvester residual `R` dropped from the
//! off-diagonal block, which enters `G_s + G_u` as `C₁ (sI − T11)⁻¹ R (sI − T22)⁻¹ B₂`)
//! carries the factor `‖C₁‖ ‖Y‖ ‖B₂‖`. Relative to the scale `‖B‖ ‖C‖` of the
//! realization's own rounding errors that is the [`Decomposition::amplification`]
//! `1 + ‖Y‖_F ‖C₁‖_F ‖B₂‖_F / (‖B‖_F ‖C‖_F)` (balanced coordinates): about
//! `log₁₀` of it digits of `G_s` and `G_u` are lost to their cancellation. A
//! huge `Y` is harmless when the unstable part is barely reachable (`B₂ ≈ 0`)
//! or the stable part barely observable (`C₁ ≈ 0`); `cond(W) ≈ ‖Y‖²` (which is
//! `cond(S)`) overstates the loss also otherwise, by a square.
//!
//! | here | SLICOT / LAPACK |
//! | --- | --- |
//! | [`stable_antistable`] | `TB01KD` (`dgebal` + `dgees` + `dtrsen` + `dtrsyl`) |
//! | [`balance`] | `dgebal` (`job = 'S'`) |

use crate::error::{require_system, GramianError, Result};
use crate::linalg::schur::blocks::eigenvalues;
use crate::linalg::schur::real_schur;
use crate::linalg::schur::reorder::reorder_real_par;
use crate::linalg::sylvester::triangular_sylvester;
use faer::linalg::matmul::matmul;
use faer::{c64, Accum, Mat, MatRef, Par};

/// A state-space triple `(A, B, C)`.
#[derive(Debug, Clone)]
pub struct Triple {
    pub a: Mat<f64>,
    pub b: Mat<f64>,
    pub c: Mat<f64>,
}

/// Result of [`stable_antistable`].
#[derive(Debug, Clone)]
pub struct Decomposition {
    /// Stable part `(T11, B_s, C_s)`; `T11` is in real Schur form.
    pub stable: Triple,
    /// Unstable part `(T22, B_u, C_u)`; `T22` is in real Schur form.
    pub unstable: Triple,
    /// `S = D Z W` (`x = S x̃`): `S⁻¹ A S = diag(A_s, A_u)`.
    pub t: Mat<f64>,
    /// `S⁻¹ = W⁻¹ Zᵀ D⁻¹`.
    pub ti: Mat<f64>,
    /// `‖Y‖_F` of the coupling solution.
    pub y_norm: f64,
    /// Separation estimate of the Sylvester equation (smallest `|λ_s − λ_u|`
    /// relative to `max(‖T11‖_F, ‖T22‖_F)`); 1 when one part is empty.
    pub rcond: f64,
    /// The absolute margin used: `δ·ν` (continuous) or `δ·max(1, ν)` (discrete).
    pub margin: f64,
    /// Upper bound on the 2-norm condition number of `W`:
    /// `((y + √(y² + 4)) / 2)²` with `y = ‖Y‖_F` (1 when `Y` is empty).
    pub cond: f64,
    /// How much the decoupling amplifies the rounding errors of `G_s + G_u`
    /// relative to those of the given realization:
    /// `1 + ‖Y‖_F ‖C₁‖_F ‖B₂‖_F / (‖B‖_F ‖C‖_F)` (see the module docs; 1 when a
    /// part is empty or `B` or `C` vanishes). At most about `√cond`.
    pub amplification: f64,
}

/// Default stability margin `δ` (relative), about `7·√ε`: a double pole on the
/// boundary, which rounding splits by about `√ε·‖A‖`, is classified as unstable
/// as a whole.
pub const DEFAULT_MARGIN: f64 = 1e-7;

/// Whether the eigenvalue `lam` counts as stable with the absolute margin `tol`.
fn is_stable(lam: c64, discrete: bool, tol: f64) -> bool {
    if discrete {
        lam.norm() < 1.0 - tol
    } else {
        lam.re < -tol
    }
}

/// The absolute margin for a matrix of balanced norm `nu` (see the module docs).
pub fn absolute_margin(nu: f64, discrete: bool, margin: f64) -> f64 {
    if discrete {
        margin * nu.max(1.0)
    } else {
        margin * nu
    }
}

pub use crate::systems::equilibrate::{balance, balanced_norm};

/// Additive decomposition `C(sI − A)⁻¹B = G_s + G_u` into the stable and the
/// unstable (including marginally stable) part; see the module docs for the
/// equations and the stability margin `margin` (≥ 0, relative).
///
/// Errors: `InvalidInput` for shapes, non-finite entries or a bad margin;
/// `Singular` when a stable and an unstable pole are numerically equal (the
/// parts cannot be decoupled); Schur/reordering failures are passed on.
pub fn stable_antistable(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    c: MatRef<'_, f64>,
    discrete: bool,
    margin: f64,
    par: Par,
) -> Result<Decomposition> {
    let d = Mat::<f64>::zeros(c.nrows(), b.ncols());
    let (n, _, _) = require_system(a, b, c, d.as_ref())?;
    if !(margin.is_finite() && margin >= 0.0) {
        return Err(GramianError::InvalidInput(format!(
            "the stability margin must be a finite nonnegative number, got {margin}"
        )));
    }
    for (m, name) in [(a, "A"), (b, "B"), (c, "C")] {
        if !m.is_all_finite() {
            return Err(GramianError::InvalidInput(format!(
                "{name} has non-finite entries"
            )));
        }
    }
    // Work on the balanced system (D⁻¹ A D, D⁻¹ B, C D); D is folded into S below.
    let (ab, dscale) = balance(a);
    let tol = absolute_margin(ab.norm_l2(), discrete, margin);
    let bb = Mat::from_fn(n, b.ncols(), |i, j| b[(i, j)] / dscale[i]);
    let cb = Mat::from_fn(c.nrows(), n, |i, j| c[(i, j)] * dscale[j]);
    let (mut t, mut z) = real_schur(ab.as_ref(), par)?;
    let select: Vec<bool> = eigenvalues(t.as_ref())
        .into_iter()
        .map(|lam| is_stable(lam, discrete, tol))
        .collect();
    let k = reorder_real_par(t.as_mut(), z.as_mut(), &select, par)?;
    let u = n - k;

    // Y from T11 Y − Y T22 = −T12 (k × u).
    let mut y = Mat::<f64>::zeros(k, u);
    let mut rcond = 1.0;
    if k > 0 && u > 0 {
        let (yy, r) = coupling(
            t.as_ref().norm_l2(),
            t.as_ref().submatrix(0, 0, k, k),
            t.as_ref().submatrix(k, k, u, u),
            t.as_ref().submatrix(0, k, k, u),
            par,
            &describe_equal,
        )?;
        y = yy;
        rcond = r;
    }
    let y_norm = y.norm_l2();
    let cond = if k > 0 && u > 0 {
        let s = (y_norm + (y_norm * y_norm + 4.0).sqrt()) / 2.0;
        s * s
    } else {
        1.0
    };

    let amplification = amplification(z.as_ref(), k, y_norm, bb.as_ref(), cb.as_ref(), par);

    // S = Z W = [Z1, Z1 Y + Z2];  S⁻¹ = W⁻¹ Zᵀ = [Z1ᵀ − Y Z2ᵀ; Z2ᵀ].
    let (z1, z2) = (z.as_ref().subcols(0, k), z.as_ref().subcols(k, u));
    let mut s = z.clone();
    matmul(
        s.as_mut().subcols_mut(k, u),
        Accum::Add,
        z1,
        y.as_ref(),
        1.0,
        par,
    );
    let mut si = z.transpose().to_owned();
    matmul(
        si.as_mut().subrows_mut(0, k),
        Accum::Add,
        y.as_ref(),
        z2.transpose(),
        -1.0,
        par,
    );
    let mut sb = Mat::<f64>::zeros(n, b.ncols());
    matmul(
        sb.as_mut(),
        Accum::Replace,
        si.as_ref(),
        bb.as_ref(),
        1.0,
        par,
    );
    let mut cs = Mat::<f64>::zeros(c.nrows(), n);
    matmul(
        cs.as_mut(),
        Accum::Replace,
        cb.as_ref(),
        s.as_ref(),
        1.0,
        par,
    );
    // Overall: x = D S x̃, x̃ = S⁻¹ D⁻¹ x.
    let s = Mat::from_fn(n, n, |i, j| dscale[i] * s[(i, j)]);
    let si = Mat::from_fn(n, n, |i, j| si[(i, j)] / dscale[j]);

    let stable = Triple {
        a: t.as_ref().submatrix(0, 0, k, k).to_owned(),
        b: sb.as_ref().subrows(0, k).to_owned(),
        c: cs.as_ref().subcols(0, k).to_owned(),
    };
    let unstable = Triple {
        a: t.as_ref().submatrix(k, k, u, u).to_owned(),
        b: sb.as_ref().subrows(k, u).to_owned(),
        c: cs.as_ref().subcols(k, u).to_owned(),
    };
    Ok(Decomposition {
        stable,
        unstable,
        t: s,
        ti: si,
        y_norm,
        rcond,
        margin: tol,
        cond,
        amplification,
    })
}

/// [`Decomposition::amplification`] from the Schur vectors `z` (stable ones
/// first, `k` of them), `‖Y‖_F` and the balanced `B`, `C`.
fn amplification(
    z: MatRef<'_, f64>,
    k: usize,
    y_norm: f64,
    b: MatRef<'_, f64>,
    c: MatRef<'_, f64>,
    par: Par,
) -> f64 {
    let n = z.nrows();
    let scale = b.norm_l2() * c.norm_l2();
    if k == 0 || k == n || y_norm == 0.0 || scale == 0.0 {
        return 1.0;
    }
    let mut b2 = Mat::<f64>::zeros(n - k, b.ncols());
    matmul(
        b2.as_mut(),
        Accum::Replace,
        z.subcols(k, n - k).transpose(),
        b,
        1.0,
        par,
    );
    let mut c1 = Mat::<f64>::zeros(c.nrows(), k);
    matmul(c1.as_mut(), Accum::Replace, c, z.subcols(0, k), 1.0, par);
    // ‖C₁‖ ‖B₂‖ ≤ ‖C‖ ‖B‖: the quotient cannot overflow unless ‖Y‖ does
    let ratio = (c1.norm_l2() / c.norm_l2()) * (b2.norm_l2() / b.norm_l2());
    1.0 + y_norm * ratio
}

/// Solves `T11 Y − Y T22 = −T12` for quasi-upper-triangular `T11` (k×k) and
/// `T22` (u×u); returns `(Y, rcond)`. `scale` is `‖T‖_F` of the whole Schur
/// form: an eigenvalue `λ` of `T11` and `μ` of `T22` closer than `10·n·ε·scale`
/// are equal to working accuracy, and the equation is refused as singular with
/// the message `describe(λ, μ)`.
///
/// The triangular kernel solves `T X + X Sᵀ = C` with `S` quasi-upper-triangular.
/// With the reversal permutation `J`, `S = −J T22ᵀ J` is quasi-upper-triangular,
/// `Sᵀ = −J T22 J`, and `X = Y J` solves it for `C = −T12 J`.
pub(crate) fn coupling(
    scale: f64,
    t11: MatRef<'_, f64>,
    t22: MatRef<'_, f64>,
    t12: MatRef<'_, f64>,
    par: Par,
    describe: &dyn Fn(c64, c64) -> String,
) -> Result<(Mat<f64>, f64)> {
    let (k, u) = (t11.nrows(), t22.nrows());
    let (ls, lu) = (eigenvalues(t11), eigenvalues(t22));
    let floor = 10.0 * (k + u) as f64 * f64::EPSILON * scale;
    for &x in &ls {
        for &w in &lu {
            if (x - w).norm() <= floor {
                return Err(GramianError::Singular(describe(x, w)));
            }
        }
    }
    let s = Mat::from_fn(u, u, |i, j| -t22[(u - 1 - j, u - 1 - i)]);
    let mut x = Mat::from_fn(k, u, |i, j| -t12[(i, u - 1 - j)]);
    let flipped = |lam: c64, mu: c64| describe(lam, -mu.conj());
    let rcond = triangular_sylvester(t11, s.as_ref(), x.as_mut(), par, &flipped)?;
    let y = Mat::from_fn(k, u, |i, j| x[(i, u - 1 - j)]);
    if !y.as_ref().is_all_finite() {
        return Err(GramianError::Singular(
            "the coupling equation T11 Y − Y T22 = −T12 overflowed: the two groups of \
             poles are too close to be decoupled"
                .into(),
        ));
    }
    Ok((y, rcond))
}

fn describe_equal(stable: c64, unstable: c64) -> String {
    format!(
        "a stable pole ({}) and an unstable pole ({}) are numerically equal: the stable \
         and unstable parts cannot be decoupled (a larger stability margin counts both \
         as unstable)",
        fmt(stable),
        fmt(unstable)
    )
}

fn fmt(z: c64) -> String {
    if z.im == 0.0 {
        format!("{:.6e}", z.re)
    } else {
        format!("{:.6e}{:+.6e}i", z.re, z.im)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::linalg::solvers::{DenseSolveCore, Solve};
    use rand::rngs::StdRng;
    use rand::{Rng, SeedableRng};
    use rand_distr::StandardNormal;

    /// The decomposition with the default margin, on one thread.
    fn split(a: &Mat<f64>, b: &Mat<f64>, c: &Mat<f64>, discrete: bool) -> Decomposition {
        stable_antistable(
            a.as_ref(),
            b.as_ref(),
            c.as_ref(),
            discrete,
            DEFAULT_MARGIN,
            Par::Seq,
        )
        .unwrap()
    }

    fn random(rows: usize, cols: usize, rng: &mut StdRng) -> Mat<f64> {
        Mat::from_fn(rows, cols, |_, _| rng.sample(StandardNormal))
    }

    fn mul(a: MatRef<'_, f64>, b: MatRef<'_, f64>) -> Mat<f64> {
        let mut out = Mat::<f64>::zeros(a.nrows(), b.ncols());
        matmul(out.as_mut(), Accum::Replace, a, b, 1.0, Par::Seq);
        out
    }

    fn rel_diff(x: MatRef<'_, f64>, y: MatRef<'_, f64>) -> f64 {
        (x - y).norm_l2() / y.norm_l2().max(1e-300)
    }

    /// A random system with prescribed eigenvalues: real ones `re`, complex pairs
    /// `(σ, ω)`, hidden behind a random similarity.
    fn system(
        re: &[f64],
        pairs: &[(f64, f64)],
        m: usize,
        p: usize,
        rng: &mut StdRng,
    ) -> (Mat<f64>, Mat<f64>, Mat<f64>) {
        let n = re.len() + 2 * pairs.len();
        let mut d = Mat::<f64>::zeros(n, n);
        for (i, &l) in re.iter().enumerate() {
            d[(i, i)] = l;
        }
        for (j, &(sig, om)) in pairs.iter().enumerate() {
            let i = re.len() + 2 * j;
            d[(i, i)] = sig;
            d[(i + 1, i + 1)] = sig;
            d[(i, i + 1)] = om;
            d[(i + 1, i)] = -om;
        }
        let mut v = random(n, n, rng);
        for i in 0..n {
            v[(i, i)] += 3.0;
        }
        let vi = v.partial_piv_lu().inverse();
        let a = mul(mul(v.as_ref(), d.as_ref()).as_ref(), vi.as_ref());
        (a, random(n, m, rng), random(p, n, rng))
    }

    fn check(a: &Mat<f64>, b: &Mat<f64>, c: &Mat<f64>, dec: &Decomposition, k: usize) {
        let n = a.nrows();
        assert_eq!(dec.stable.a.nrows(), k);
        assert_eq!(dec.unstable.a.nrows(), n - k);
        // S⁻¹ S = I and S⁻¹ A S = diag(A_s, A_u).
        let eye = Mat::<f64>::identity(n, n);
        assert!(rel_diff(mul(dec.ti.as_ref(), dec.t.as_ref()).as_ref(), eye.as_ref()) < 1e-12);
        let sas = mul(mul(dec.ti.as_ref(), a.as_ref()).as_ref(), dec.t.as_ref());
        let mut blk = Mat::<f64>::zeros(n, n);
        blk.as_mut()
            .submatrix_mut(0, 0, k, k)
            .copy_from(dec.stable.a.as_ref());
        blk.as_mut()
            .submatrix_mut(k, k, n - k, n - k)
            .copy_from(dec.unstable.a.as_ref());
        assert!(
            rel_diff(sas.as_ref(), blk.as_ref()) < 1e-11,
            "not block diagonal"
        );
        let sb = mul(dec.ti.as_ref(), b.as_ref());
        let cs = mul(c.as_ref(), dec.t.as_ref());
        assert!(rel_diff(dec.stable.b.as_ref(), sb.as_ref().subrows(0, k)) < 1e-13 || k == 0);
        assert!(rel_diff(dec.unstable.c.as_ref(), cs.as_ref().subcols(k, n - k)) < 1e-13 || k == n);
    }

    #[test]
    fn continuous_split_block_diagonalizes() {
        let mut rng = StdRng::seed_from_u64(1);
        let (a, b, c) = system(
            &[-1.0, 2.0, -0.5, 0.0],
            &[(-0.3, 2.0), (0.4, 1.0)],
            2,
            3,
            &mut rng,
        );
        let dec = split(&a, &b, &c, false);
        check(&a, &b, &c, &dec, 4);
        for l in eigenvalues(dec.stable.a.as_ref()) {
            assert!(l.re < 0.0);
        }
        let mut un: Vec<f64> = eigenvalues(dec.unstable.a.as_ref())
            .iter()
            .map(|l| l.re)
            .collect();
        un.sort_by(f64::total_cmp);
        let want = [0.0, 0.4, 0.4, 2.0];
        for (g, w) in un.iter().zip(want) {
            assert!((g - w).abs() < 1e-10, "{un:?}");
        }
        assert!(dec.y_norm > 0.0 && dec.cond >= 1.0 && dec.rcond > 0.0);
    }

    #[test]
    fn transfer_function_is_the_sum() {
        // C (sI − A)⁻¹ B = G_s(s) + G_u(s) at a real test point s.
        let mut rng = StdRng::seed_from_u64(2);
        let (a, b, c) = system(&[-2.0, 1.0, 3.0], &[(-1.0, 4.0)], 1, 1, &mut rng);
        let dec = split(&a, &b, &c, false);
        let eval = |a: &Mat<f64>, b: &Mat<f64>, c: &Mat<f64>, s: f64| -> f64 {
            let n = a.nrows();
            if n == 0 {
                return 0.0;
            }
            let m = Mat::from_fn(n, n, |i, j| if i == j { s } else { 0.0 } - a[(i, j)]);
            let x = m.partial_piv_lu().solve(b);
            mul(c.as_ref(), x.as_ref())[(0, 0)]
        };
        for s in [0.37, 5.0, -0.7] {
            let g = eval(&a, &b, &c, s);
            let gs = eval(&dec.stable.a, &dec.stable.b, &dec.stable.c, s);
            let gu = eval(&dec.unstable.a, &dec.unstable.b, &dec.unstable.c, s);
            assert!(
                (g - gs - gu).abs() <= 1e-10 * g.abs().max(1.0),
                "{g} vs {gs} + {gu}"
            );
        }
    }

    #[test]
    fn discrete_split_uses_the_unit_circle() {
        let mut rng = StdRng::seed_from_u64(3);
        let (a, b, c) = system(
            &[0.5, -1.5, 1.0, -0.9],
            &[(0.3, 0.5), (0.8, 0.8)],
            2,
            2,
            &mut rng,
        );
        let dec = split(&a, &b, &c, true);
        check(&a, &b, &c, &dec, 4);
        for l in eigenvalues(dec.stable.a.as_ref()) {
            assert!(l.norm() < 1.0);
        }
        for l in eigenvalues(dec.unstable.a.as_ref()) {
            assert!(l.norm() >= 1.0 - 1e-10);
        }
    }

    #[test]
    fn margin_moves_near_boundary_poles_to_the_unstable_part() {
        let mut rng = StdRng::seed_from_u64(4);
        let (a, b, c) = system(&[-1e-3, -1.0, -2.0], &[], 1, 1, &mut rng);
        let run = |margin| {
            stable_antistable(a.as_ref(), b.as_ref(), c.as_ref(), false, margin, Par::Seq).unwrap()
        };
        assert_eq!(run(DEFAULT_MARGIN).unstable.a.nrows(), 0);
        // ν is a few units: a margin of 1e-2 covers the pole at −1e-3.
        let dec = run(1e-2);
        assert_eq!(dec.unstable.a.nrows(), 1);
        assert!((dec.unstable.a[(0, 0)] + 1e-3).abs() < 1e-12);
    }

    #[test]
    fn all_stable_or_all_unstable() {
        let mut rng = StdRng::seed_from_u64(5);
        for re in [[-1.0, -2.0, -3.0], [1.0, 0.0, 2.0]] {
            let (a, b, c) = system(&re, &[], 2, 1, &mut rng);
            let dec = split(&a, &b, &c, false);
            let k = if re[0] < 0.0 { 3 } else { 0 };
            check(&a, &b, &c, &dec, k);
            assert_eq!(dec.y_norm, 0.0);
            assert_eq!((dec.cond, dec.rcond), (1.0, 1.0));
        }
        let e = Mat::<f64>::zeros(0, 0);
        let dec = stable_antistable(
            e.as_ref(),
            Mat::zeros(0, 1).as_ref(),
            Mat::zeros(1, 0).as_ref(),
            false,
            0.0,
            Par::Seq,
        )
        .unwrap();
        assert_eq!(dec.stable.a.nrows() + dec.unstable.a.nrows(), 0);
    }

    #[test]
    fn nearly_equal_poles_are_refused() {
        // Stable pole −η and unstable pole +η with η at rounding level.
        let a = faer::mat![[-1e-17, 1.0], [0.0, 1e-17]];
        let b = faer::mat![[1.0], [1.0]];
        let c = faer::mat![[1.0, 1.0]];
        let err = stable_antistable(a.as_ref(), b.as_ref(), c.as_ref(), false, 0.0, Par::Seq)
            .unwrap_err();
        assert!(matches!(err, GramianError::Singular(_)), "{err:?}");
    }

    #[test]
    fn balanced_norm_ignores_state_scaling() {
        let mut rng = StdRng::seed_from_u64(6);
        let a = random(6, 6, &mut rng);
        let scales = [1.0, 1e6, 1e-4, 3.0, 1e3, 1e-8];
        let scaled = Mat::from_fn(6, 6, |i, j| a[(i, j)] * scales[j] / scales[i]);
        assert!(scaled.norm_l2() > 1e10 * a.norm_l2());
        let (nu, nu_scaled) = (balanced_norm(a.as_ref()), balanced_norm(scaled.as_ref()));
        assert!(nu <= a.norm_l2() * (1.0 + 1e-12));
        assert!(
            nu_scaled < 3.0 * nu && nu < 3.0 * nu_scaled,
            "{nu} vs {nu_scaled}"
        );
        // A triangular matrix cannot be balanced further than its diagonal allows.
        let t = faer::mat![[1.0, 0.0], [0.0, 2.0]];
        assert!((balanced_norm(t.as_ref()) - 5f64.sqrt()).abs() < 1e-15);
    }

    #[test]
    fn badly_scaled_double_integrator_stays_together() {
        // A double pole at 0, an undamped pair and stable poles, behind a state
        // scaling spanning 1e±4: balancing undoes the scaling, and the double
        // pole (split by rounding) is classified as unstable as a whole.
        let mut rng = StdRng::seed_from_u64(9);
        let mut d = Mat::<f64>::zeros(6, 6);
        d[(0, 1)] = 1.0;
        d[(2, 3)] = 3.0;
        d[(3, 2)] = -3.0;
        for (i, l) in [(4, -1.0), (5, -2.5)] {
            d[(i, i)] = l;
        }
        let q = random(6, 6, &mut rng).qr().compute_Q();
        let scales = [1e4, 1e-4, 3.0, 1e2, 1e-3, 1.0];
        let m = Mat::from_fn(6, 6, |i, j| q[(i, j)] * scales[j]);
        let mi = m.partial_piv_lu().inverse();
        let a = mul(mul(mi.as_ref(), d.as_ref()).as_ref(), m.as_ref());
        let (b, c) = (random(6, 1, &mut rng), random(1, 6, &mut rng));
        let dec = split(&a, &b, &c, false);
        assert_eq!(dec.unstable.a.nrows(), 4);
        assert!(dec.cond < 1e6, "cond {}", dec.cond);
        let eye = Mat::<f64>::identity(6, 6);
        assert!(rel_diff(mul(dec.ti.as_ref(), dec.t.as_ref()).as_ref(), eye.as_ref()) < 1e-10);
    }

    #[test]
    fn bad_input_is_an_error() {
        let a = Mat::<f64>::identity(2, 2);
        let b = Mat::<f64>::zeros(3, 1);
        let c = Mat::<f64>::zeros(1, 2);
        assert!(matches!(
            stable_antistable(a.as_ref(), b.as_ref(), c.as_ref(), false, 1e-7, Par::Seq),
            Err(GramianError::InvalidInput(_))
        ));
        let b = Mat::<f64>::zeros(2, 1);
        for margin in [-1.0, f64::NAN] {
            assert!(
                stable_antistable(a.as_ref(), b.as_ref(), c.as_ref(), false, margin, Par::Seq)
                    .is_err()
            );
        }
        let mut a = a;
        a[(0, 1)] = f64::INFINITY;
        assert!(matches!(
            stable_antistable(a.as_ref(), b.as_ref(), c.as_ref(), false, 1e-7, Par::Seq),
            Err(GramianError::InvalidInput(_))
        ));
    }
}
