//! Matrix functions from the Schur form: the exponential `e^{A}` (scaling and
//! squaring with the degree-13 Padé approximant) and analytic functions `f(T)`
//! of a real Schur factor by the Schur–Parlett method on its complex Schur form.
//!
//! **Schur–Parlett** ([`real_schur_function`]). With `T = Q U Qᴴ` (complex
//! upper triangular `U`, from [`real_to_complex_schur`]), `f(T) = Q f(U) Qᴴ`.
//! The eigenvalues are grouped into clusters: `λᵢ`, `λⱼ` are linked when
//! `|λᵢ − λⱼ| ≤ min(δ · min(d(λᵢ), d(λⱼ)), δₐ · ρ)`, `δ =` [`CLUSTER_DELTA`],
//! `d(λ)` the distance of `λ` to the nearest singularity of `f`, `ρ` the
//! spectral radius, `δₐ =` [`CLUSTER_ABS`] (transitive closure). The second
//! term keeps the clusters small for dense spectra (Davies–Higham's `δ = 0.1`
//! alone chains all 500 eigenvalues of a random stable matrix into one
//! cluster, for which the Taylor series diverges numerically); the price is
//! that the Sylvester solves between clusters see separations down to
//! `δₐ ρ`, amplifying rounding by at most about `1/δₐ`; a
//! cluster that is not contiguous on the diagonal is made so by reordering
//! (`ztrsen`). `f(U)` is then formed recursively: split `U = [U₁₁ U₁₂; 0 U₂₂]`
//! at the cluster boundary nearest the middle, `F₁₁ = f(U₁₁)`, `F₂₂ = f(U₂₂)`,
//! and the off-diagonal block from the Sylvester equation (Parlett's recurrence
//! in block form, from `U F = F U`)
//!
//! ```text
//! U₁₁ F₁₂ − F₁₂ U₂₂ = F₁₁ U₁₂ − U₁₂ F₂₂,
//! ```
//!
//! whose spectra are δ-separated by construction. A single eigenvalue gives
//! `f(λ)`; a cluster of several is evaluated by the Taylor series about its
//! mean `σ`, `f(σ I + N) = Σ_k f⁽ᵏ⁾(σ)/k! Nᵏ`, which converges when the cluster's
//! radius is below `d(σ)`; a cluster wider than half of `d(σ)` or a series that
//! has not converged after [`TAYLOR_MAX_TERMS`] terms is reported as
//! `NoConvergence` (the method's documented limit: clusters of eigenvalues
//! close to a singularity of `f` relative to their spread, e.g. a defective
//! eigenvalue within `δ·d` of another one, chains of many such).
//!
//! **Exponential** ([`expm`]): Higham's scaling and squaring with the degree-13
//! diagonal Padé approximant `r₁₃(A/2ˢ)^{2ˢ}`, `s` from `‖A‖₁ / θ₁₃`
//! (θ₁₃ = 5.37). Applied to a Schur factor `T` (quasi-triangular) it gives
//! `e^{T}` with `e^{A} = Z e^{T} Zᵀ`.
//!
//! | here | paper / counterpart |
//! | --- | --- |
//! | [`real_schur_function`] | Davies & Higham, SIAM J. Matrix Anal. Appl. 25 (2003) (Schur–Parlett); MATLAB `funm`; `scipy.linalg.funm`, `logm` |
//! | [`CayleyLog`] | Gawronski & Juang (1990), `S(ω) = (i/2π) log((A + iωI)(A − iωI)⁻¹)`; MORLAB `ml_ct_flbt` |
//! | [`expm`] | Higham, SIAM J. Matrix Anal. Appl. 26 (2005); `scipy.linalg.expm`, MATLAB `expm` |

use crate::error::{require_square, GramianError, Result};
use crate::linalg::schur::blocks::{blocks, eigenvalues};
use crate::linalg::schur::real_to_complex_schur;
use crate::linalg::schur::reorder::reorder_complex_par;
use crate::linalg::sylvester::solve_triangular_sylvester_complex;
use faer::linalg::matmul::matmul;
use faer::linalg::solvers::Solve;
use faer::{c64, Accum, Mat, MatRef, Par};

/// Relative linking distance of the eigenvalue clustering (Davies–Higham use 0.1).
pub const CLUSTER_DELTA: f64 = 0.1;

/// Linking distance of the clustering relative to the spectral radius.
pub const CLUSTER_ABS: f64 = 1e-3;

/// Largest number of Taylor terms for one cluster.
pub const TAYLOR_MAX_TERMS: usize = 400;

/// A scalar function analytic on the spectrum, as the Schur–Parlett method needs it.
pub trait Analytic {
    /// `f(z)`.
    fn value(&self, z: c64) -> c64;
    /// The Taylor coefficient `f⁽ᵏ⁾(σ) / k!`, `k ≥ 1`.
    fn taylor(&self, sigma: c64, k: usize) -> c64;
    /// Distance of `z` to the nearest singularity of `f` (`f64::INFINITY` for an
    /// entire function).
    fn singular_distance(&self, z: c64) -> f64;
}

/// `f(λ) = (i/2π) log((λ + iω)/(λ − iω))` with the principal logarithm, written
/// `(i/2π) [log(−λ − iω) − log(−λ + iω)]` (equal for `Re λ < 0`, where both
/// arguments lie in the right half plane): `S(ω) = f(A)` is the real matrix
/// `(1/2π) ∫_{−ω}^{ω} (iν I − A)⁻¹ dν` of Gawronski–Juang (`= I/2` in the limit
/// `ω → ∞`, `0` at `ω = 0`). Singularities at `λ = ∓iω`.
#[derive(Debug, Clone, Copy)]
pub struct CayleyLog {
    /// The frequency `ω > 0` (finite).
    pub omega: f64,
}

impl Analytic for CayleyLog {
    fn value(&self, z: c64) -> c64 {
        let w = c64::new(0.0, self.omega);
        let d = (-z - w).ln() - (-z + w).ln();
        c64::new(0.0, 0.5 / std::f64::consts::PI) * d
    }

    fn taylor(&self, sigma: c64, k: usize) -> c64 {
        // d^k/dλ^k log(−λ ∓ iω) = −(k−1)! (−1)^{k} ... : f⁽ᵏ⁾/k! =
        // (i/2π) (−1)^{k−1}/k [(σ + iω)^{−k} − (σ − iω)^{−k}].
        let w = c64::new(0.0, self.omega);
        let kk = k as i32;
        let sign = if k % 2 == 1 { 1.0 } else { -1.0 };
        let d = (sigma + w).powi(-kk) - (sigma - w).powi(-kk);
        c64::new(0.0, 0.5 / std::f64::consts::PI) * d * (sign / k as f64)
    }

    fn singular_distance(&self, z: c64) -> f64 {
        let w = c64::new(0.0, self.omega);
        (z + w).norm().min((z - w).norm())
    }
}

/// `f(T)` for a real upper quasi-triangular `T` (a real Schur factor with
/// standardized 2×2 blocks) and an `f` with `f(z̄) = conj f(z)` (so that `f(T)`
/// is real): the real part of `Q f(U) Qᴴ` (module documentation). With
/// `A = Z T Zᵀ`, `f(A) = Z f(T) Zᵀ`.
///
/// Errors: `InvalidInput` for a non-square or non-finite `T`, `NoConvergence`
/// for an eigenvalue cluster the Taylor series cannot handle, `Singular` from
/// the Sylvester solves, `ReorderFailed` from the clustering's reordering.
pub fn real_schur_function<F: Analytic>(t: MatRef<'_, f64>, f: &F, par: Par) -> Result<Mat<f64>> {
    let n = require_square(t, "T")?;
    if !t.is_all_finite() {
        return Err(GramianError::InvalidInput(
            "T must not contain NaN or Inf".into(),
        ));
    }
    // Q is the identity but for one 2×2 unitary rotation per 2×2 block of T.
    let (mut u, q) = real_to_complex_schur(t, Mat::<f64>::identity(n, n).as_ref());
    let eig: Vec<c64> = (0..n).map(|i| u[(i, i)]).collect();
    let mut label = clusters(&eig, f);
    let mut w: Option<Mat<c64>> = None;
    if !contiguous(&label) {
        let mut wm = Mat::<c64>::identity(n, n);
        make_contiguous(&mut u, &mut wm, &mut label, par)?;
        w = Some(wm);
    }
    let groups = groups(&label);
    let mut fu = parlett(u.as_ref(), &groups, 0, f, par)?;
    if let Some(wm) = w {
        let tmp = product_c(wm.as_ref(), fu.as_ref(), par);
        let wh = Mat::from_fn(n, n, |i, j| wm[(j, i)].conj());
        fu = product_c(tmp.as_ref(), wh.as_ref(), par);
    }
    // Q F Qᴴ with the block-diagonal Q, O(n²).
    let bl = blocks(t);
    let mut out = Mat::<f64>::zeros(n, n);
    for bi in &bl {
        for bj in &bl {
            for i in bi.start..bi.start + bi.size {
                for j in bj.start..bj.start + bj.size {
                    let mut s = c64::new(0.0, 0.0);
                    for k in bi.start..bi.start + bi.size {
                        for l in bj.start..bj.start + bj.size {
                            s += q[(i, k)] * fu[(k, l)] * q[(j, l)].conj();
                        }
                    }
                    out[(i, j)] = s.re;
                }
            }
        }
    }
    if !out.is_all_finite() {
        return Err(GramianError::NoConvergence(
            "the Schur–Parlett evaluation produced non-finite entries".into(),
        ));
    }
    Ok(out)
}

/// Cluster labels (0, 1, … in order of first appearance) by the linking rule of
/// the module documentation (union–find, `O(n²)`).
fn clusters<F: Analytic>(eig: &[c64], f: &F) -> Vec<usize> {
    let n = eig.len();
    let mut parent: Vec<usize> = (0..n).collect();
    fn root(p: &mut [usize], mut i: usize) -> usize {
        while p[i] != i {
            p[i] = p[p[i]];
            i = p[i];
        }
        i
    }
    let dist: Vec<f64> = eig.iter().map(|&z| f.singular_distance(z)).collect();
    let radius = eig.iter().map(|z| z.norm()).fold(0.0, f64::max);
    for i in 0..n {
        for j in (i + 1)..n {
            let limit = (CLUSTER_DELTA * dist[i].min(dist[j])).min(CLUSTER_ABS * radius);
            if (eig[i] - eig[j]).norm() <= limit {
                let (ri, rj) = (root(&mut parent, i), root(&mut parent, j));
                if ri != rj {
                    parent[ri.max(rj)] = ri.min(rj);
                }
            }
        }
    }
    let mut relabel = vec![usize::MAX; n];
    let mut next = 0;
    (0..n)
        .map(|i| {
            let r = root(&mut parent, i);
            if relabel[r] == usize::MAX {
                relabel[r] = next;
                next += 1;
            }
            relabel[r]
        })
        .collect()
}

/// Whether every cluster occupies consecutive diagonal positions.
fn contiguous(label: &[usize]) -> bool {
    let mut seen = vec![false; label.len()];
    for (k, &l) in label.iter().enumerate() {
        if seen[l] && label[k - 1] != l {
            return false;
        }
        seen[l] = true;
    }
    true
}

/// Reorders `U` (and accumulates `W`, `U_old = W U_new Wᴴ`) so that each
/// cluster of several eigenvalues is contiguous: the multi-eigenvalue clusters
/// are moved to the top one after another; singletons may stay anywhere.
fn make_contiguous(
    u: &mut Mat<c64>,
    w: &mut Mat<c64>,
    label: &mut Vec<usize>,
    par: Par,
) -> Result<()> {
    let n = label.len();
    let count = label.iter().max().map_or(0, |&m| m + 1);
    let mut size = vec![0usize; count];
    for &l in label.iter() {
        size[l] += 1;
    }
    let mut done = vec![false; count];
    for c in 0..count {
        if size[c] < 2 {
            continue;
        }
        done[c] = true;
        let select: Vec<bool> = label.iter().map(|&l| done[l] && size[l] > 1).collect();
        reorder_complex_par(u.as_mut(), w.as_mut(), &select, par)?;
        // The selected positions lead, each part in its original relative order.
        let mut new: Vec<usize> = (0..n).filter(|&k| select[k]).map(|k| label[k]).collect();
        new.extend((0..n).filter(|&k| !select[k]).map(|k| label[k]));
        *label = new;
    }
    Ok(())
}

/// `(start, size)` of the contiguous runs of equal labels.
fn groups(label: &[usize]) -> Vec<(usize, usize)> {
    let mut out: Vec<(usize, usize)> = Vec::new();
    for (k, &l) in label.iter().enumerate() {
        match out.last_mut() {
            Some((s, len)) if label[*s] == l => *len += 1,
            _ => out.push((k, 1)),
        }
    }
    out
}

/// `f(U)` for the upper triangular `U` whose diagonal runs are `groups`
/// (positions relative to `offset`), recursively (module documentation).
fn parlett<F: Analytic>(
    u: MatRef<'_, c64>,
    groups: &[(usize, usize)],
    offset: usize,
    f: &F,
    par: Par,
) -> Result<Mat<c64>> {
    let n = u.nrows();
    if groups.len() <= 1 {
        return cluster_function(u, f);
    }
    // The group boundary nearest the middle (at least one group on each side).
    let mut split = 1;
    let mut best = usize::MAX;
    for (g, &(s, _)) in groups.iter().enumerate().skip(1) {
        let d = (s - offset).abs_diff(n / 2);
        if d < best {
            best = d;
            split = g;
        }
    }
    let k = groups[split].0 - offset;
    let u11 = u.submatrix(0, 0, k, k);
    let u12 = u.submatrix(0, k, k, n - k);
    let u22 = u.submatrix(k, k, n - k, n - k);
    let f11 = parlett(u11, &groups[..split], offset, f, par)?;
    let f22 = parlett(u22, &groups[split..], offset + k, f, par)?;
    // U₁₁ X − X U₂₂ = F₁₁ U₁₂ − U₁₂ F₂₂. The kernel solves T Y + Y Sᴴ = C with
    // both upper triangular: S = J (−U₂₂)ᴴ J (J the reversal), Y = X J, C = R J.
    let mut r = product_c(f11.as_ref(), u12, par);
    matmul(
        r.as_mut(),
        Accum::Add,
        u12,
        f22.as_ref(),
        c64::new(-1.0, 0.0),
        par,
    );
    let m = n - k;
    let s = Mat::from_fn(m, m, |i, j| -u22[(m - 1 - j, m - 1 - i)].conj());
    let mut y = Mat::from_fn(k, m, |i, j| r[(i, m - 1 - j)]);
    solve_triangular_sylvester_complex(u11, s.as_ref(), y.as_mut(), par)?;
    let mut out = Mat::<c64>::zeros(n, n);
    out.as_mut().submatrix_mut(0, 0, k, k).copy_from(&f11);
    out.as_mut().submatrix_mut(k, k, m, m).copy_from(&f22);
    for j in 0..m {
        for i in 0..k {
            out[(i, k + j)] = y[(i, m - 1 - j)];
        }
    }
    Ok(out)
}

/// `f` of one cluster block: `f(λ)` for 1×1, the Taylor series about the mean
/// otherwise.
fn cluster_function<F: Analytic>(u: MatRef<'_, c64>, f: &F) -> Result<Mat<c64>> {
    let m = u.nrows();
    if m == 1 {
        return Ok(Mat::from_fn(1, 1, |_, _| f.value(u[(0, 0)])));
    }
    let mut sigma = c64::new(0.0, 0.0);
    for i in 0..m {
        sigma += u[(i, i)];
    }
    sigma /= m as f64;
    let radius = (0..m)
        .map(|i| (u[(i, i)] - sigma).norm())
        .fold(0.0, f64::max);
    let d = f.singular_distance(sigma);
    if radius > 0.5 * d {
        return Err(GramianError::NoConvergence(format!(
            "Schur–Parlett: a cluster of {m} eigenvalues around {sigma} has the radius \
             {radius:e}, more than half its distance {d:e} to a singularity of the function"
        )));
    }
    let mut nmat = u.to_owned();
    for i in 0..m {
        nmat[(i, i)] -= sigma;
    }
    let mut out = Mat::<c64>::zeros(m, m);
    let f0 = f.value(sigma);
    for i in 0..m {
        out[(i, i)] = f0;
    }
    let mut power = Mat::<c64>::identity(m, m);
    let mut small = 0;
    for k in 1..=TAYLOR_MAX_TERMS {
        power = product_c(power.as_ref(), nmat.as_ref(), Par::Seq);
        let c = f.taylor(sigma, k);
        let mut term_norm = 0.0f64;
        for j in 0..m {
            for i in 0..m {
                let t = c * power[(i, j)];
                out[(i, j)] += t;
                term_norm = term_norm.max(t.norm());
            }
        }
        let fnorm = (0..m)
            .flat_map(|j| (0..m).map(move |i| (i, j)))
            .map(|(i, j)| out[(i, j)].norm())
            .fold(0.0, f64::max);
        // Stop after two consecutive negligible terms, once the nilpotent part
        // (at most m − 1 powers) is through.
        if k >= m && term_norm <= f64::EPSILON * fnorm {
            small += 1;
            if small == 2 {
                return Ok(out);
            }
        } else {
            small = 0;
        }
    }
    Err(GramianError::NoConvergence(format!(
        "Schur–Parlett: the Taylor series of a cluster of {m} eigenvalues around {sigma} \
         did not converge in {TAYLOR_MAX_TERMS} terms"
    )))
}

fn product_c(x: MatRef<'_, c64>, y: MatRef<'_, c64>, par: Par) -> Mat<c64> {
    let mut out = Mat::<c64>::zeros(x.nrows(), y.ncols());
    matmul(out.as_mut(), Accum::Replace, x, y, c64::new(1.0, 0.0), par);
    out
}

fn product(x: MatRef<'_, f64>, y: MatRef<'_, f64>, par: Par) -> Mat<f64> {
    let mut out = Mat::<f64>::zeros(x.nrows(), y.ncols());
    matmul(out.as_mut(), Accum::Replace, x, y, 1.0, par);
    out
}

/// Padé(13) coefficients `b₀ … b₁₃` (Higham 2005, Table 10.4 of "Functions of
/// Matrices").
const PADE13: [f64; 14] = [
    64_764_752_532_480_000.0,
    32_382_376_266_240_000.0,
    7_771_770_303_897_600.0,
    1_187_353_796_428_800.0,
    129_060_195_264_000.0,
    10_559_470_521_600.0,
    670_442_572_800.0,
    33_522_128_640.0,
    1_323_241_920.0,
    40_840_800.0,
    960_960.0,
    16_380.0,
    182.0,
    1.0,
];

/// θ₁₃: the largest `‖A‖₁` for which `r₁₃(A)` has backward error ≤ `2⁻⁵³`.
const THETA13: f64 = 5.371_920_351_148_152;

/// The matrix exponential `e^{A}` by scaling and squaring with the degree-13
/// Padé approximant (module documentation).
///
/// Errors: `InvalidInput` for a non-square or non-finite `A`; `Singular` when
/// the Padé denominator cannot be solved, `NoConvergence` when the result
/// overflows.
pub fn expm(a: MatRef<'_, f64>, par: Par) -> Result<Mat<f64>> {
    let n = require_square(a, "A")?;
    if !a.is_all_finite() {
        return Err(GramianError::InvalidInput(
            "A must not contain NaN or Inf".into(),
        ));
    }
    if n == 0 {
        return Ok(Mat::zeros(0, 0));
    }
    let norm1 = (0..n)
        .map(|j| (0..n).map(|i| a[(i, j)].abs()).sum::<f64>())
        .fold(0.0, f64::max);
    let s = if norm1 > THETA13 {
        (norm1 / THETA13).log2().ceil() as i32
    } else {
        0
    };
    let scale = 2f64.powi(-s);
    let x = Mat::from_fn(n, n, |i, j| a[(i, j)] * scale);
    let x2 = product(x.as_ref(), x.as_ref(), par);
    let x4 = product(x2.as_ref(), x2.as_ref(), par);
    let x6 = product(x2.as_ref(), x4.as_ref(), par);
    let b = &PADE13;
    let id = Mat::<f64>::identity(n, n);
    let lin = |c6: f64, c4: f64, c2: f64, c0: f64| -> Mat<f64> {
        Mat::from_fn(n, n, |i, j| {
            c6 * x6[(i, j)] + c4 * x4[(i, j)] + c2 * x2[(i, j)] + c0 * id[(i, j)]
        })
    };
    // U = X [X6 (b13 X6 + b11 X4 + b9 X2) + b7 X6 + b5 X4 + b3 X2 + b1 I]
    let mut inner_u = lin(b[7], b[5], b[3], b[1]);
    let hi_u = lin(b[13], b[11], b[9], 0.0);
    matmul(
        inner_u.as_mut(),
        Accum::Add,
        x6.as_ref(),
        hi_u.as_ref(),
        1.0,
        par,
    );
    let u = product(x.as_ref(), inner_u.as_ref(), par);
    // V = X6 (b12 X6 + b10 X4 + b8 X2) + b6 X6 + b4 X4 + b2 X2 + b0 I
    let mut v = lin(b[6], b[4], b[2], b[0]);
    let hi_v = lin(b[12], b[10], b[8], 0.0);
    matmul(v.as_mut(), Accum::Add, x6.as_ref(), hi_v.as_ref(), 1.0, par);
    let den = Mat::from_fn(n, n, |i, j| v[(i, j)] - u[(i, j)]);
    let num = Mat::from_fn(n, n, |i, j| v[(i, j)] + u[(i, j)]);
    let mut r = den.partial_piv_lu().solve(&num);
    if !r.is_all_finite() {
        return Err(GramianError::Singular(
            "expm: the Padé denominator is singular".into(),
        ));
    }
    for _ in 0..s {
        r = product(r.as_ref(), r.as_ref(), par);
    }
    if !r.is_all_finite() {
        return Err(GramianError::NoConvergence(
            "expm: the matrix exponential overflows".into(),
        ));
    }
    Ok(r)
}

/// Whether all eigenvalues of the real Schur factor `t` lie in the open left
/// half plane; returns the first one that does not.
pub fn first_unstable(t: MatRef<'_, f64>) -> Option<c64> {
    eigenvalues(t).into_iter().find(|ev| ev.re >= 0.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::schur::real_schur;

    fn max_abs_diff(a: MatRef<'_, f64>, b: MatRef<'_, f64>) -> f64 {
        let mut m = 0.0f64;
        for j in 0..a.ncols() {
            for i in 0..a.nrows() {
                m = m.max((a[(i, j)] - b[(i, j)]).abs());
            }
        }
        m
    }

    #[test]
    fn expm_of_a_rotation_generator() {
        // e^{[0 θ; −θ 0]} = [cos θ  sin θ; −sin θ  cos θ], θ large enough to scale.
        let th = 9.0;
        let a = Mat::from_fn(2, 2, |i, j| match (i, j) {
            (0, 1) => th,
            (1, 0) => -th,
            _ => 0.0,
        });
        let e = expm(a.as_ref(), Par::Seq).unwrap();
        let want = Mat::from_fn(2, 2, |i, j| match (i, j) {
            (0, 0) | (1, 1) => th.cos(),
            (0, 1) => th.sin(),
            _ => -th.sin(),
        });
        assert!(max_abs_diff(e.as_ref(), want.as_ref()) < 1e-13);
    }

    #[test]
    fn cayley_log_of_a_diagonal_matrix_and_its_limits() {
        // Real λ < 0: f(λ) = (1/π) arctan(ω/(−λ)).
        let f = CayleyLog { omega: 2.0 };
        for lam in [-0.5, -1.0, -7.0] {
            let v = f.value(c64::new(lam, 0.0));
            let want = (2.0 / -lam).atan() / std::f64::consts::PI;
            assert!((v.re - want).abs() < 1e-15 && v.im.abs() < 1e-15);
        }
        let big = CayleyLog { omega: 1e12 };
        assert!((big.value(c64::new(-1.0, 3.0)).re - 0.5).abs() < 1e-11);
    }

    #[test]
    fn parlett_agrees_with_the_taylor_cluster_path() {
        // A 2×2 standardized block and a real eigenvalue, plus a repeated
        // eigenvalue (cluster, Jordan-like): compare with the scalar identity
        // f(T) T = T f(T) and with the value on the eigenvectors' diagonal.
        let t = Mat::from_fn(5, 5, |i, j| match (i, j) {
            (0, 0) | (1, 1) => -0.3,
            (0, 1) => 2.0,
            (1, 0) => -1.5,
            (2, 2) | (3, 3) => -1.0,
            (2, 3) => 1.0,
            (4, 4) => -1.0 - 1e-9,
            (i, j) if j > i + 1 || (i < 2 && j >= 2) => 0.3,
            _ => 0.0,
        });
        let f = CayleyLog { omega: 1.3 };
        let s = real_schur_function(t.as_ref(), &f, Par::Seq).unwrap();
        let ts = product(t.as_ref(), s.as_ref(), Par::Seq);
        let st = product(s.as_ref(), t.as_ref(), Par::Seq);
        assert!(max_abs_diff(ts.as_ref(), st.as_ref()) < 1e-12);
        let want = (1.3f64).atan() / std::f64::consts::PI;
        assert!((s[(2, 2)] - want).abs() < 1e-14);
        assert!((s[(4, 4)] - want).abs() < 1e-8);
    }

    #[test]
    fn parlett_on_a_random_schur_form_commutes() {
        let n = 40;
        let mut seed = 7u64;
        let a = Mat::from_fn(n, n, |i, j| {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let r = ((seed >> 11) as f64) / ((1u64 << 53) as f64) - 0.5;
            r - if i == j { 6.0 } else { 0.0 }
        });
        let (t, _) = real_schur(a.as_ref(), Par::Seq).unwrap();
        let s = real_schur_function(t.as_ref(), &CayleyLog { omega: 3.0 }, Par::Seq).unwrap();
        let ts = product(t.as_ref(), s.as_ref(), Par::Seq);
        let st = product(s.as_ref(), t.as_ref(), Par::Seq);
        assert!(max_abs_diff(ts.as_ref(), st.as_ref()) < 1e-11);
    }
}
