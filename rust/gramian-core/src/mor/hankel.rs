//! Glover's optimal Hankel-norm approximation with his constant (D) term
//! (Glover, Int. J. Control 39, 1984).
//!
//! Start from a balanced minimal realization `(A, B, C, D)` with Gramians
//! `Σ = diag(σᵢ)` and an order `k` at which `σ_k > σ_{k+1} = σ` (multiplicity
//! `r`). With the `σ` block moved last, `Σ = diag(Σ₁, σ I_r)`, and a matrix `U`
//! with `B₂ = −C₂ᵀ U` (it exists because `B₂B₂ᵀ = C₂ᵀC₂` in a balanced
//! realization):
//!
//! ```text
//! Γ = Σ₁² − σ² I
//! Â = Γ⁻¹ (σ² A₁₁ᵀ + Σ₁ A₁₁ Σ₁ − σ C₁ᵀ U B₁ᵀ)     B̂ = Γ⁻¹ (Σ₁ B₁ + σ C₁ᵀ U)
//! Ĉ = C₁ Σ₁ + σ U B₁ᵀ                            D̂ = D − σ U
//! ```
//!
//! `U` is the smallest solution, the partial isometry `U₀` (p×m, rank ≤ r; the
//! choice of SLICOT's AB09CD). Inputs and outputs are padded to `q = p + m`, where
//! `U₀` has the orthogonal dilation `[U₀, I − U₀U₀ᵀ; I − U₀ᵀU₀, −U₀ᵀ]`: for the
//! padded system `G − Ĝ` is `σ` times an all-pass (Glover's Theorem 6.3), and so
//! its p×m block, the error of the unpadded system, has `‖G − Ĝ‖∞ = σ`. (Padding
//! only to `max(m, p)` forces a full-rank orthogonal `U` into the p×m block: the
//! same Hankel error, but an antistable part and an H∞ error up to 50 % larger on
//! MIMO systems.) `Â` has `k` stable and `n − k − r` antistable eigenvalues, and the
//! stable part `Ĝ₊` of `Ĝ` is an optimal Hankel-norm approximation of order `k`:
//! `‖G − Ĝ₊‖_H = σ_{k+1}`.
//!
//! Glover's D term: the antistable part `F` of `Ĝ` (without `D̂`, p×m) is, after
//! the substitution `s → −s`, a stable system whose Hankel singular values are at
//! most `σ_{k+r+1}, …`. Repeated zeroth-order steps (`k = 0`: `Ĝ` is entirely
//! antistable) peel one distinct value `σⱼ` off at a time, each leaving the
//! constant `−σⱼUⱼ`, so `D₀ = −Σⱼ σⱼUⱼ` satisfies `‖F − D₀‖∞ ≤ Σⱼ σⱼ` over the
//! distinct values, and `Ĝ₊ + D̂ + D₀` has `‖G − G_r‖∞ ≤ Σ` of the distinct
//! `σ_{k+1}, …, σ_n`. The first step uses `U₀` and the dilation to `q = p + m`;
//! the later ones act on the padded q×q remainder, whose `U` is the orthogonal
//! matrix nearest the swap of real and padded channels (so that little of it
//! falls into the p×m block). In the zeroth-order steps the Gramians of the
//! flipped remainder are `Σ₁(σ² − Σ₁²)⁻¹` and `Σ₁(σ² − Σ₁²)`, so it is rebalanced
//! by the diagonal scaling `(σ² − Σ₁²)^{1/2}`.
//!
//! The returned constant is the one of `D̂ + D₀` (the bound holds) and `D̂` alone
//! (AB09CD's) with the smaller `‖G − G_r‖∞`, both measured by [`hinf_norm`]
//! (tolerance 1e-10): never worse than AB09CD, never above the bound.
//!
//! Discrete time: the bilinear map `z = (1 + s)/(1 − s)` (with `√2` on `B` and
//! `C`) keeps the Gramians, hence balancing, the Hankel singular values and the
//! ∞-norm; the continuous result is mapped back.
//!
//! Gramian route: everything above starts from the balanced minimal
//! realization `G_min` of order `n_min =` [`Balancer::minimal_order`] (the
//! square-root truncation of the [`Balancer`]), whatever produced the
//! Gramian factors ([`crate::mor::route`]). With the certified sign (Smith)
//! factors of rank `k ≪ n`, `n_min ≤ k`:
//! the only `O(n³)` work is the factors' iteration and the `O(n² k)`
//! projection, and the all-pass step, the stable/antistable split and the
//! D-term run on `n_min` states. The values the factor compression removed
//! (reported as 0, each below [`crate::mor::route::GramianRoute::hsv_floor`])
//! are not in `G_min`: `‖G − G_min‖∞ ≤ 2 Σ` of them, which the caller adds to
//! the bound (Python: `compression_bound`, as for balanced truncation), and
//! [`HankelApproximation::hinf_error`] is `‖G_min − G_r‖∞`.
//!
//! | here | SLICOT / published |
//! | --- | --- |
//! | [`hankel_norm_approximation`] | `AB09CD` (its `U₀`; the D term of Glover's §9 when smaller) |
//! | [`dilated_coupling`] | Glover (1984) Theorem 6.3 with the dilation of a partial isometry |
//! | on sign-function factors | Benner, Quintana-Ortí, Quintana-Ortí, "Computing optimal Hankel norm approximations of large-scale systems", CDC 2004 |

use crate::error::{GramianError, Result};
use crate::mor::balance::{Balancer, Projection, Reduced};
use crate::mor::decompose::stable_antistable;
use crate::mor::minimal::system_norm;
use crate::systems::bilinear::{bilinear, Direction};
use crate::systems::interconnect::{difference, System};
use crate::systems::norms::Spectrum;
use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, MatRef, Par};

/// Hankel singular values closer than this (relative) count as one repeated value.
pub const REPEATED_RTOL: f64 = 1e-8;

/// Whether two Hankel singular values count as one repeated value: both
/// positive and `|a − b| ≤ REPEATED_RTOL · max(a, b)`. The one definition used by
/// the order checks of every reduction (Python calls it through the binding) and
/// by the multiplicities here; a zero (numerically removed) value repeats nothing.
pub fn repeated(a: f64, b: f64) -> bool {
    a > 0.0 && b > 0.0 && (a - b).abs() <= REPEATED_RTOL * a.max(b)
}

/// Number of values `s[j]`, `j ≥ k`, equal to `s[k]` (descending `s`).
fn multiplicity(s: &[f64], k: usize) -> usize {
    s[k..].iter().take_while(|&&x| repeated(s[k], x)).count()
}

/// Result of [`hankel_norm_approximation`].
pub struct HankelApproximation {
    /// `Ĝ₊ + D̂ + D₀` (`t`/`ti` are `None`: not a projection).
    pub reduced: Reduced,
    /// `σ_{k+1}`, the optimal Hankel-norm error (0 when nothing is removed).
    pub sigma: f64,
    /// Multiplicity of `σ_{k+1}`.
    pub multiplicity: usize,
    /// Glover's constant `D₀` (p × m), included in `reduced.d`.
    pub d_term: Mat<f64>,
    /// Hankel singular values of the antistable part `F(−s)`; in exact arithmetic
    /// `σ_{k+r+1}, …` of the minimal realization.
    pub antistable_hsv: Vec<f64>,
    /// `‖G_min − G_r‖∞` of the returned model, `G_min` the balanced minimal
    /// realization it was computed from (Hamiltonian level sets, tolerance 1e-10).
    pub hinf_error: f64,
    /// Bound on cond₂ of the stable/antistable decoupling of `Â`.
    pub decoupling_cond: f64,
}

/// Optimal Hankel-norm approximation of order `order` of the system held by `bal`
/// (continuous or discrete time), with Glover's D term; see the module docs.
///
/// `order` must not split a repeated Hankel singular value; an order at or above
/// the minimal order returns the balanced minimal realization.
///
/// Errors: `InvalidInput` for a splitting order; `Singular` when the bilinear
/// map is singular (a discrete pole at −1) or the all-pass step lost its inertia
/// to rounding (numerically equal Hankel singular values on either side of the cut).
pub fn hankel_norm_approximation(
    bal: &Balancer,
    order: usize,
    par: Par,
) -> Result<HankelApproximation> {
    let nmin = bal.minimal_order();
    let k = order.min(nmin);
    let full = bal.truncate(nmin, Projection::SquareRoot, par)?;
    let (p, m) = full.d.shape();
    if k == nmin {
        return Ok(HankelApproximation {
            reduced: Reduced {
                t: None,
                ti: None,
                ..full
            },
            sigma: 0.0,
            multiplicity: 0,
            d_term: Mat::zeros(p, m),
            antistable_hsv: Vec::new(),
            hinf_error: 0.0,
            decoupling_cond: 1.0,
        });
    }
    let s = &bal.hsv()[..nmin];
    if k > 0 && repeated(s[k - 1], s[k]) {
        return Err(GramianError::InvalidInput(format!(
            "order {k} splits the repeated Hankel singular value {:e}",
            s[k]
        )));
    }
    let discrete = bal.is_discrete();
    let (a, b, c, d) = if discrete {
        bilinear(
            full.a.as_ref(),
            full.b.as_ref(),
            full.c.as_ref(),
            full.d.as_ref(),
            Direction::ToContinuous,
        )?
    } else {
        (full.a, full.b, full.c, full.d)
    };
    // Gain scaling: B, C times α = 2^j and D times α² make σ₁ ≈ 1 (the balanced
    // realization stays balanced, its values times α²), so Γ = Σ₁² − σ² and the
    // D-term steps neither overflow nor underflow at any gain; undone at the end.
    let alpha = match s.first() {
        Some(&s1) if s1 > 0.0 => 2f64.powi((-(s1.log2() / 2.0).round() as i32).clamp(-500, 500)),
        _ => 1.0,
    };
    let gain = alpha * alpha;
    let (b, c, d) = (
        &b * faer::Scale(alpha),
        &c * faer::Scale(alpha),
        &d * faer::Scale(gain),
    );
    let s_scaled: Vec<f64> = s.iter().map(|x| x * gain).collect();
    let s = &s_scaled[..];
    let q = m + p;
    let r = multiplicity(s, k);
    let sigma = s[k];
    let u = dilated_coupling(b.as_ref().subrows(k, r), c.as_ref().subcols(k, r))?;
    let sys = Balanced {
        a: a.clone(),
        b: pad(b.as_ref(), nmin, q),
        c: pad(c.as_ref(), q, nmin),
        s: s.to_vec(),
    };
    let step = all_pass_step(&sys, k, r, u, par)?;
    let (a_hat, b_hat) = (
        scale_rows(&step.x, &step.gamma),
        scale_rows(&step.y, &step.gamma),
    );
    let dec = stable_antistable(
        a_hat.as_ref(),
        b_hat.as_ref(),
        step.c.as_ref(),
        false,
        0.0,
        par,
    )?;
    if dec.stable.a.nrows() != k {
        return Err(GramianError::Singular(format!(
            "the all-pass step of the Hankel-norm approximation has {} stable poles instead \
             of {k}: the Hankel singular values next to σ = {sigma:e} are too close to it \
             to be separated in floating point",
            dec.stable.a.nrows(),
            sigma = sigma / gain,
        )));
    }
    let anti = &dec.unstable;
    let flipped = (
        -&anti.a,
        -anti.b.as_ref().subcols(0, m),
        anti.c.as_ref().subrows(0, p).to_owned(),
    );
    let (d0, antistable_hsv) = d_term(flipped, par)?;
    let (ar, br, cr) = (
        dec.stable.a,
        dec.stable.b.as_ref().subcols(0, m).to_owned(),
        dec.stable.c.as_ref().subrows(0, p).to_owned(),
    );
    // D − σ U₀ (SLICOT's AB09CD), and Glover's D − σ U₀ + D₀, which carries the
    // bound; the one with the smaller error is kept (the ∞-norm is invariant
    // under the bilinear map, so it is measured in continuous time).
    let plain = &d - sigma * step.u.as_ref().submatrix(0, 0, p, m);
    let glover = &plain + &d0;
    let g = (a.as_ref(), b.as_ref(), c.as_ref(), d.as_ref());
    let h = (ar.as_ref(), br.as_ref(), cr.as_ref());
    let e_glover = error_norm(g, h, glover.as_ref(), par)?;
    let e_plain = if antistable_hsv.is_empty() {
        e_glover
    } else {
        error_norm(g, h, plain.as_ref(), par)?
    };
    let (dr, d_term, hinf_error) = if e_glover <= e_plain {
        (glover, d0, e_glover)
    } else {
        (plain, Mat::zeros(p, m), e_plain)
    };
    let (br, cr, dr) = (
        &br * faer::Scale(1.0 / alpha),
        &cr * faer::Scale(1.0 / alpha),
        &dr * faer::Scale(1.0 / gain),
    );
    let (d_term, hinf_error, sigma) = (
        &d_term * faer::Scale(1.0 / gain),
        hinf_error / gain,
        sigma / gain,
    );
    let antistable_hsv: Vec<f64> = antistable_hsv.iter().map(|x| x / gain).collect();
    let (ar, br, cr, dr) = if discrete {
        bilinear(
            ar.as_ref(),
            br.as_ref(),
            cr.as_ref(),
            dr.as_ref(),
            Direction::ToDiscrete,
        )?
    } else {
        (ar, br, cr, dr)
    };
    Ok(HankelApproximation {
        reduced: Reduced {
            a: ar,
            b: br,
            c: cr,
            d: dr,
            t: None,
            ti: None,
        },
        sigma,
        multiplicity: r,
        d_term,
        antistable_hsv,
        hinf_error,
        decoupling_cond: dec.cond,
    })
}

/// Tolerance of the H∞ norms that choose the constant term.
const ERROR_NORM_TOL: f64 = 1e-10;

/// `‖G − H‖∞` for the stable continuous-time `G = (a, b, c, d)` and
/// `H = (ar, br, cr, dr)`, from the error realization
/// `(diag(a, ar), [b; br], [c, −cr], d − dr)`.
fn error_norm(
    (a, b, c, d): (
        MatRef<'_, f64>,
        MatRef<'_, f64>,
        MatRef<'_, f64>,
        MatRef<'_, f64>,
    ),
    (ar, br, cr): (MatRef<'_, f64>, MatRef<'_, f64>, MatRef<'_, f64>),
    dr: MatRef<'_, f64>,
    par: Par,
) -> Result<f64> {
    let full = System { a, b, c, d };
    let reduced = System {
        a: ar,
        b: br,
        c: cr,
        d: dr,
    };
    let (ae, be, ce, de) = difference(full, reduced)?;
    // An error system: its states cancel, the case of the balanced minimal realization.
    let (norm, _) = system_norm(
        ae.as_ref(),
        be.as_ref(),
        ce.as_ref(),
        de.as_ref(),
        ERROR_NORM_TOL,
        par,
        false,
        Spectrum::Stable,
    )?;
    Ok(norm)
}

/// A balanced realization `(A, B, C)` with Gramians `diag(s)` (square: `B` n×q, `C` q×n).
struct Balanced {
    a: Mat<f64>,
    b: Mat<f64>,
    c: Mat<f64>,
    s: Vec<f64>,
}

/// One all-pass dilation step: `Â = Γ⁻¹ x`, `B̂ = Γ⁻¹ y`, `Ĉ = c`, `D̂ = D − σ u`.
struct Step {
    x: Mat<f64>,
    y: Mat<f64>,
    c: Mat<f64>,
    u: Mat<f64>,
    /// `Γ = Σ₁² − σ²` (diagonal).
    gamma: Vec<f64>,
    /// `Σ₁` (the kept values, in their original order).
    s1: Vec<f64>,
}

/// The formulas of the module docs for the block `k..k+r` of `σ = s[k]`, with
/// the orthogonal `u` (q×q) that solves `B₂ = −C₂ᵀ U`.
fn all_pass_step(sys: &Balanced, k: usize, r: usize, u: Mat<f64>, par: Par) -> Result<Step> {
    let n = sys.s.len();
    let q = sys.b.ncols();
    let sigma = sys.s[k];
    let kept: Vec<usize> = (0..k).chain(k + r..n).collect();
    let n1 = kept.len();
    let s1: Vec<f64> = kept.iter().map(|&i| sys.s[i]).collect();
    let a11 = Mat::from_fn(n1, n1, |i, j| sys.a[(kept[i], kept[j])]);
    let b1 = Mat::from_fn(n1, q, |i, j| sys.b[(kept[i], j)]);
    let c1 = Mat::from_fn(q, n1, |i, j| sys.c[(i, kept[j])]);
    let mut c1u = Mat::<f64>::zeros(n1, q); // C₁ᵀ U
    matmul(
        c1u.as_mut(),
        Accum::Replace,
        c1.transpose(),
        u.as_ref(),
        1.0,
        par,
    );
    let mut x = Mat::from_fn(n1, n1, |i, j| {
        sigma * sigma * a11[(j, i)] + s1[i] * a11[(i, j)] * s1[j]
    });
    matmul(
        x.as_mut(),
        Accum::Add,
        c1u.as_ref(),
        b1.transpose(),
        -sigma,
        par,
    );
    let y = Mat::from_fn(n1, q, |i, j| s1[i] * b1[(i, j)] + sigma * c1u[(i, j)]);
    let mut c = Mat::from_fn(q, n1, |i, j| c1[(i, j)] * s1[j]);
    matmul(
        c.as_mut(),
        Accum::Add,
        u.as_ref(),
        b1.transpose(),
        sigma,
        par,
    );
    let gamma = s1.iter().map(|&x| (x - sigma) * (x + sigma)).collect();
    Ok(Step {
        x,
        y,
        c,
        u,
        gamma,
        s1,
    })
}

/// The orthogonal dilation (q = p + m) of the partial isometry `U₀` (p×m) with
/// `B₂ = −C₂ᵀ U₀` for the unpadded `B₂` (r×m) and `C₂` (p×r):
///
/// ```text
/// U = [ U₀           I − U₀U₀ᵀ ]     (rows: p outputs, then m padded ones;
///     [ I − U₀ᵀU₀    −U₀ᵀ      ]      columns: m inputs, then p padded ones)
/// ```
///
/// `U₀U₀ᵀ` and `U₀ᵀU₀` are projections, so `U` is orthogonal, and `C₂ᵀ(I − U₀U₀ᵀ)
/// = 0`, so `U` solves the padded `B₂ = −C₂ᵀ U`. Only `U₀` enters the p×m system
/// `Ĝ`: it is the smallest solution (rank ≤ r, the one of SLICOT's AB09CD), where
/// an orthogonal p×m-padded `U` of full rank would add `σ` times a full-rank
/// constant to the error and enlarge the antistable part.
fn dilated_coupling(b2: MatRef<'_, f64>, c2: MatRef<'_, f64>) -> Result<Mat<f64>> {
    let u0 = partial_isometry(b2, c2)?;
    let (p, m) = u0.shape();
    let mut u = Mat::<f64>::zeros(p + m, p + m);
    u.as_mut().submatrix_mut(0, 0, p, m).copy_from(&u0);
    u.as_mut()
        .submatrix_mut(p, m, m, p)
        .copy_from(-u0.transpose());
    let mut top = Mat::<f64>::identity(p, p);
    matmul(
        top.as_mut(),
        Accum::Add,
        u0.as_ref(),
        u0.transpose(),
        -1.0,
        Par::Seq,
    );
    u.as_mut().submatrix_mut(0, m, p, p).copy_from(&top);
    let mut bottom = Mat::<f64>::identity(m, m);
    matmul(
        bottom.as_mut(),
        Accum::Add,
        u0.transpose(),
        u0.as_ref(),
        -1.0,
        Par::Seq,
    );
    u.as_mut().submatrix_mut(p, 0, m, m).copy_from(&bottom);
    Ok(u)
}

/// An orthogonal `U` (q×q) with `B₂ = −C₂ᵀ U` for a square (q inputs and
/// outputs) `B₂` (r×q), `C₂` (q×r): the polar factor of the partial isometry
/// [`partial_isometry`], which extends it to an orthogonal matrix.
fn coupling_orthogonal(
    b2: MatRef<'_, f64>,
    c2: MatRef<'_, f64>,
    (p, m): (usize, usize),
) -> Result<Mat<f64>> {
    let u0 = partial_isometry(b2, c2)?;
    let q = u0.nrows();
    let mut swap = Mat::<f64>::zeros(q, q);
    for i in 0..p {
        swap[(i, m + i)] = 1.0;
    }
    for j in 0..m {
        swap[(p + j, j)] = 1.0;
    }
    let mut left = Mat::<f64>::identity(q, q);
    matmul(
        left.as_mut(),
        Accum::Add,
        u0.as_ref(),
        u0.transpose(),
        -1.0,
        Par::Seq,
    );
    let mut right = Mat::<f64>::identity(q, q);
    matmul(
        right.as_mut(),
        Accum::Add,
        u0.transpose(),
        u0.as_ref(),
        -1.0,
        Par::Seq,
    );
    let mut ls = Mat::<f64>::zeros(q, q);
    matmul(
        ls.as_mut(),
        Accum::Replace,
        left.as_ref(),
        swap.as_ref(),
        1.0,
        Par::Seq,
    );
    let mut m0 = u0.clone();
    matmul(
        m0.as_mut(),
        Accum::Add,
        ls.as_ref(),
        right.as_ref(),
        1.0,
        Par::Seq,
    );
    polar(m0.as_ref())
}

/// The partial isometry `U₀ = −W Xᵀ` (p×m, orthonormal rows or columns) with
/// `B₂ = −C₂ᵀ U₀` for `B₂` (r×m) and `C₂` (p×r) with `B₂B₂ᵀ = C₂ᵀC₂`, from the SVD
/// `C₂ᵀ = V S Wᵀ` and the orthogonal polar factor `Xᵀ` of `Vᵀ B₂`.
fn partial_isometry(b2: MatRef<'_, f64>, c2: MatRef<'_, f64>) -> Result<Mat<f64>> {
    let svd = c2
        .transpose()
        .thin_svd()
        .map_err(|_| no_convergence("the SVD of C₂"))?;
    let mut vb = Mat::<f64>::zeros(svd.V().ncols(), b2.ncols()); // Vᵀ B₂
    matmul(
        vb.as_mut(),
        Accum::Replace,
        svd.U().transpose(),
        b2,
        1.0,
        Par::Seq,
    );
    let xt = polar(vb.as_ref())?;
    let mut u0 = Mat::<f64>::zeros(c2.nrows(), b2.ncols());
    matmul(
        u0.as_mut(),
        Accum::Replace,
        svd.V(),
        xt.as_ref(),
        -1.0,
        Par::Seq,
    );
    Ok(u0)
}

/// The orthogonal polar factor `P Qᵀ` of `M = P Φ Qᵀ` (rows ≤ columns: orthonormal rows).
fn polar(m: MatRef<'_, f64>) -> Result<Mat<f64>> {
    let svd = m
        .thin_svd()
        .map_err(|_| no_convergence("the SVD of a polar factor"))?;
    let mut out = Mat::<f64>::zeros(m.nrows(), m.ncols());
    matmul(
        out.as_mut(),
        Accum::Replace,
        svd.U(),
        svd.V().transpose(),
        1.0,
        Par::Seq,
    );
    Ok(out)
}

/// Glover's constant `D₀` (q×q) with `‖F − D₀‖∞ ≤ Σ` of the distinct Hankel
/// singular values of the stable `F(−s) = (a, b, c)`, and those values.
fn d_term((a, b, c): (Mat<f64>, Mat<f64>, Mat<f64>), par: Par) -> Result<(Mat<f64>, Vec<f64>)> {
    let (p, m) = (c.nrows(), b.ncols());
    let q = p + m;
    let mut d0 = Mat::<f64>::zeros(q, q);
    let n = a.nrows();
    if n == 0 {
        return Ok((Mat::zeros(p, m), Vec::new()));
    }
    let zero = Mat::<f64>::zeros(p, m);
    let bal = Balancer::new(
        a.as_ref(),
        b.as_ref(),
        c.as_ref(),
        zero.as_ref(),
        false,
        par,
    )?;
    let hsv = bal.hsv().to_vec();
    let nmin = bal.minimal_order();
    let first = bal.truncate(nmin, Projection::SquareRoot, par)?;
    let mut sys = Balanced {
        b: pad(first.b.as_ref(), nmin, q),
        c: pad(first.c.as_ref(), q, nmin),
        a: first.a,
        s: hsv[..nmin].to_vec(),
    };
    let mut padded = false;
    while !sys.s.is_empty() {
        let sigma = sys.s[0];
        let r = multiplicity(&sys.s, 0);
        let (b2, c2) = (sys.b.as_ref().subrows(0, r), sys.c.as_ref().subcols(0, r));
        let u = if padded {
            coupling_orthogonal(b2, c2, (p, m))?
        } else {
            dilated_coupling(b2.subcols(0, m), c2.subrows(0, p))?
        };
        padded = true;
        let step = all_pass_step(&sys, 0, r, u, par)?;
        d0 -= sigma * &step.u;
        // Flip s → −s and rebalance by g = (σ² − Σ₁²)^{1/2}: A = g⁻¹ X g⁻¹,
        // B = g⁻¹ Y, C = Ĉ g⁻¹ (the signs of Γ⁻¹ and of the flip cancel).
        let g: Vec<f64> = step.gamma.iter().map(|&x| (-x).sqrt()).collect();
        let n1 = g.len();
        sys = Balanced {
            a: Mat::from_fn(n1, n1, |i, j| step.x[(i, j)] / (g[i] * g[j])),
            b: Mat::from_fn(n1, q, |i, j| step.y[(i, j)] / g[i]),
            c: Mat::from_fn(q, n1, |i, j| step.c[(i, j)] / g[j]),
            s: step.s1,
        };
    }
    Ok((d0.as_ref().submatrix(0, 0, p, m).to_owned(), hsv))
}

/// `diag(γ)⁻¹ M`.
fn scale_rows(m: &Mat<f64>, gamma: &[f64]) -> Mat<f64> {
    Mat::from_fn(m.nrows(), m.ncols(), |i, j| m[(i, j)] / gamma[i])
}

/// `M` zero-padded to `rows × cols`.
fn pad(m: MatRef<'_, f64>, rows: usize, cols: usize) -> Mat<f64> {
    let mut out = Mat::<f64>::zeros(rows, cols);
    out.as_mut()
        .submatrix_mut(0, 0, m.nrows(), m.ncols())
        .copy_from(m);
    out
}

fn no_convergence(what: &str) -> GramianError {
    GramianError::NoConvergence(format!("{what} did not converge"))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::lyapunov::{solve_continuous_lyapunov_real, solve_discrete_lyapunov_real};
    use rand::rngs::StdRng;
    use rand::{Rng, SeedableRng};
    use rand_distr::StandardNormal;

    fn random(rows: usize, cols: usize, rng: &mut StdRng) -> Mat<f64> {
        Mat::from_fn(rows, cols, |_, _| rng.sample(StandardNormal))
    }

    fn balancer(a: &Mat<f64>, b: &Mat<f64>, c: &Mat<f64>, discrete: bool) -> Balancer {
        let d = Mat::<f64>::zeros(c.nrows(), b.ncols());
        Balancer::new(
            a.as_ref(),
            b.as_ref(),
            c.as_ref(),
            d.as_ref(),
            discrete,
            Par::Seq,
        )
        .unwrap()
    }

    #[test]
    fn enns_example_has_an_all_pass_error() {
        // G = 1/(s+1) + 1/(s+3); order 1: the error is σ₂ · all-pass, at DC too.
        let a = Mat::from_fn(2, 2, |i, j| if i == j { [-1.0, -3.0][i] } else { 0.0 });
        let (b, c) = (Mat::<f64>::ones(2, 1), Mat::<f64>::ones(1, 2));
        let h = hankel_norm_approximation(&balancer(&a, &b, &c, false), 1, Par::Seq).unwrap();
        assert!((h.sigma - 0.032_870_73).abs() < 1e-8);
        let r = &h.reduced;
        let dc = r.d[(0, 0)] - r.c[(0, 0)] * r.b[(0, 0)] / r.a[(0, 0)];
        assert!(((4.0 / 3.0 - dc).abs() - h.sigma).abs() < 1e-12);
        assert!((r.a[(0, 0)] + 1.3028).abs() < 5e-5);
    }

    #[test]
    fn bilinear_map_keeps_the_gramians_and_inverts() {
        let mut rng = StdRng::seed_from_u64(3);
        let n = 6;
        let mut a = random(n, n, &mut rng);
        let rho = crate::linalg::schur::blocks::eigenvalues(
            crate::linalg::schur::real_schur(a.as_ref(), Par::Seq)
                .unwrap()
                .0
                .as_ref(),
        )
        .iter()
        .map(|z| z.norm())
        .fold(0.0, f64::max);
        a *= faer::Scale(0.8 / rho);
        let (b, c, d) = (
            random(n, 2, &mut rng),
            random(3, n, &mut rng),
            random(3, 2, &mut rng),
        );
        let (ac, bc, cc, dc) = bilinear(
            a.as_ref(),
            b.as_ref(),
            c.as_ref(),
            d.as_ref(),
            Direction::ToContinuous,
        )
        .unwrap();
        let mut bbt = Mat::<f64>::zeros(n, n);
        matmul(
            bbt.as_mut(),
            Accum::Replace,
            b.as_ref(),
            b.transpose(),
            1.0,
            Par::Seq,
        );
        let mut bcbt = Mat::<f64>::zeros(n, n);
        matmul(
            bcbt.as_mut(),
            Accum::Replace,
            bc.as_ref(),
            bc.transpose(),
            -1.0,
            Par::Seq,
        );
        let pd = solve_discrete_lyapunov_real(a.as_ref(), bbt.as_ref(), Par::Seq)
            .unwrap()
            .x;
        let pc = solve_continuous_lyapunov_real(ac.as_ref(), bcbt.as_ref(), Par::Seq)
            .unwrap()
            .x;
        assert!((&pd - &pc).norm_l2() < 1e-12 * pd.norm_l2());
        let (a2, b2, c2, d2) = bilinear(
            ac.as_ref(),
            bc.as_ref(),
            cc.as_ref(),
            dc.as_ref(),
            Direction::ToDiscrete,
        )
        .unwrap();
        for (x, y) in [(&a2, &a), (&b2, &b), (&c2, &c), (&d2, &d)] {
            assert!((x - y).norm_l2() < 1e-12 * (1.0 + y.norm_l2()));
        }
    }

    #[test]
    fn coupling_matrix_is_orthogonal_and_solves_b2() {
        let mut rng = StdRng::seed_from_u64(5);
        // B₂ = V S Xᵀ and C₂ᵀ = V S Wᵀ share V S, so B₂B₂ᵀ = C₂ᵀC₂ (r = 2, q = 3).
        let vs = random(2, 2, &mut rng);
        let x = random(3, 2, &mut rng).qr().compute_thin_Q();
        let w = random(3, 2, &mut rng).qr().compute_thin_Q();
        let mut b2 = Mat::<f64>::zeros(2, 3);
        matmul(
            b2.as_mut(),
            Accum::Replace,
            vs.as_ref(),
            x.transpose(),
            1.0,
            Par::Seq,
        );
        let mut c2t = Mat::<f64>::zeros(2, 3);
        matmul(
            c2t.as_mut(),
            Accum::Replace,
            vs.as_ref(),
            w.transpose(),
            1.0,
            Par::Seq,
        );
        let u = coupling_orthogonal(b2.as_ref(), c2t.transpose(), (2, 1)).unwrap();
        let mut utu = Mat::<f64>::zeros(3, 3);
        matmul(
            utu.as_mut(),
            Accum::Replace,
            u.transpose(),
            u.as_ref(),
            1.0,
            Par::Seq,
        );
        assert!((&utu - Mat::<f64>::identity(3, 3)).norm_l2() < 1e-14);
        let mut res = b2.clone();
        matmul(
            res.as_mut(),
            Accum::Add,
            c2t.as_ref(),
            u.as_ref(),
            1.0,
            Par::Seq,
        );
        assert!(res.norm_l2() < 1e-14 * b2.norm_l2());
    }

    #[test]
    fn repeated_values_at_the_boundary() {
        let x = 1.0 - 0.99 * REPEATED_RTOL;
        assert!(repeated(1.0, x) && repeated(x, 1.0));
        assert!(!repeated(1.0, 1.0 - 1.01 * REPEATED_RTOL));
        assert!(repeated(1e-300, 1e-300) && !repeated(0.0, 0.0));
        assert!(!repeated(1e-20, 0.0) && !repeated(0.0, 1e-20));
        assert!(!repeated(f64::NAN, 1.0) && !repeated(1.0, f64::NAN));
    }

    #[test]
    fn dilation_is_orthogonal_and_keeps_the_smallest_solution() {
        let mut rng = StdRng::seed_from_u64(8);
        // r = 1, p = 3, m = 2: B₂ = ‖c‖ xᵀ, C₂ = c with a unit x.
        let c2 = random(3, 1, &mut rng);
        let x = random(2, 1, &mut rng);
        let x = &x * faer::Scale(1.0 / x.norm_l2());
        let b2 = Mat::from_fn(1, 2, |_, j| c2.norm_l2() * x[(j, 0)]);
        let u = dilated_coupling(b2.as_ref(), c2.as_ref()).unwrap();
        assert_eq!(u.shape(), (5, 5));
        let mut utu = Mat::<f64>::zeros(5, 5);
        matmul(
            utu.as_mut(),
            Accum::Replace,
            u.transpose(),
            u.as_ref(),
            1.0,
            Par::Seq,
        );
        assert!((&utu - Mat::<f64>::identity(5, 5)).norm_l2() < 1e-14);
        // The p×m block is U₀ = −c xᵀ/‖c‖ (rank one), and the padded equation holds.
        let u0 = Mat::from_fn(3, 2, |i, j| -c2[(i, 0)] * x[(j, 0)] / c2.norm_l2());
        assert!((u.as_ref().submatrix(0, 0, 3, 2) - &u0).norm_l2() < 1e-14);
        let (bp, cp) = (pad(b2.as_ref(), 1, 5), pad(c2.as_ref(), 5, 1));
        let mut res = bp.clone();
        matmul(
            res.as_mut(),
            Accum::Add,
            cp.transpose(),
            u.as_ref(),
            1.0,
            Par::Seq,
        );
        assert!(res.norm_l2() < 1e-14 * bp.norm_l2());
    }

    #[test]
    fn splitting_a_repeated_value_is_refused() {
        // diag(g, g): every Hankel singular value twice.
        let a = Mat::from_fn(4, 4, |i, j| {
            if i == j {
                [-1.0, -2.0, -1.0, -2.0][i]
            } else {
                0.0
            }
        });
        let b = Mat::from_fn(4, 2, |i, j| if i / 2 == j { 1.0 } else { 0.0 });
        let c = b.transpose().to_owned();
        let bal = balancer(&a, &b, &c, false);
        let err = hankel_norm_approximation(&bal, 1, Par::Seq).err().unwrap();
        assert!(matches!(err, GramianError::InvalidInput(_)));
        let h = hankel_norm_approximation(&bal, 2, Par::Seq).unwrap();
        assert_eq!((h.reduced.a.nrows(), h.multiplicity), (2, 2));
    }
    #[test]
    fn sign_route_gives_the_schur_path_model() {
        use crate::mor::route::{GramianMethod, GramianSolver, SIGN_MIN_ORDER};
        // G/√n − 2.5 I (Hurwitz), 3 inputs, 2 outputs.
        let n = SIGN_MIN_ORDER + 20;
        let mut rng = StdRng::seed_from_u64(11);
        let g = random(n, n, &mut rng);
        let s = 1.0 / (n as f64).sqrt();
        let a = Mat::from_fn(n, n, |i, j| s * g[(i, j)] - if i == j { 2.5 } else { 0.0 });
        let (b, c) = (random(n, 3, &mut rng), random(2, n, &mut rng));
        let d = Mat::<f64>::zeros(2, 3);
        let with = |solver| {
            Balancer::with_solver(
                a.as_ref(),
                b.as_ref(),
                c.as_ref(),
                d.as_ref(),
                false,
                solver,
                Par::Seq,
            )
            .unwrap()
        };
        let (sign, schur) = (with(GramianSolver::Sign), with(GramianSolver::Schur));
        assert_eq!(sign.route().method, GramianMethod::Sign);
        // The all-pass step works on the factors' rank, not on n.
        assert!(sign.minimal_order() < n / 2);
        let hs = hankel_norm_approximation(&sign, 8, Par::Seq).unwrap();
        let hz = hankel_norm_approximation(&schur, 8, Par::Seq).unwrap();
        assert!((hs.sigma - hz.sigma).abs() <= 1e-8 * hz.sigma);
        assert!((hs.hinf_error - hz.hinf_error).abs() <= 1e-6 * hz.hinf_error);
        let (rs, rz) = (&hs.reduced, &hz.reduced);
        assert_eq!(rs.a.nrows(), 8);
        // ‖G_sign − G_schur‖∞ of the two reduced models (both stable).
        let diff = error_norm(
            (rs.a.as_ref(), rs.b.as_ref(), rs.c.as_ref(), rs.d.as_ref()),
            (rz.a.as_ref(), rz.b.as_ref(), rz.c.as_ref()),
            rz.d.as_ref(),
            Par::Seq,
        )
        .unwrap();
        assert!(diff <= 1e-7 * hz.hinf_error, "{diff:e}");
    }
}
