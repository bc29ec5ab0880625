//! Dominant-pole truncation in the Schur basis with pole retention (paper 003,
//! Vũ Ngọc Kiên after Minh & Takaba 2011, Algorithms 2.3.1–2.3.2).
//!
//! Algorithm 2.3.1: the real Schur form `A = Z T Zᵀ`, the observability Gramian
//! in that basis, `Tᵀ Y + Y T + (C Z)ᵀ (C Z) = 0`, its Cholesky factor
//! `Y = Rᵀ R` (`R` upper triangular, from Hammarling's recursion directly), and
//! the state transformation `x = Z R⁻¹ x̃`:
//!
//! ```text
//! Ã = R T R⁻¹,   B̃ = R Zᵀ B,   C̃ = C Z R⁻¹,   Ãᵀ + Ã + C̃ᵀ C̃ = 0.
//! ```
//!
//! `Ã` is quasi-triangular with `T`'s block structure and the observability
//! Gramian of `(Ã, C̃)` is `I`; orthogonal similarities keep both properties.
//!
//! `R⁻¹` is never formed on all `n` states: for a few outputs the Gramian's
//! eigenvalues decay fast and `R` is numerically singular (diagonal entries
//! down to 1e-240 for n = 1000, p = 2), so `Ã`, `C̃` do not exist in floating
//! point. Everything the algorithm needs is `B̃ = R Zᵀ B` and the diagonal
//! blocks `Ã_ii = R_ii T_ii R_ii⁻¹` (from `Ãᵀ + Ã = −C̃ᵀC̃`, `C̃_iᵀC̃_i = −(Ã_ii +
//! Ã_iiᵀ)`, so `‖C̃_i B̃_i‖₂² = λ_max(−(Ã_ii + Ã_iiᵀ) B̃_i B̃_iᵀ)`; for a real pole
//! `‖C̃_i‖² = 2|λ_i|`). A swap `T ← Gᵀ T G` in the Schur basis is the swap
//! `Ã ← Ωᵀ Ã Ω` of the transformed form with `Ωᵀ R G` upper triangular, so the
//! pair `(T, R)` is updated instead (`R ← Ωᵀ R G`, `B̃ ← Ωᵀ B̃`), window by
//! window ([`WINDOW`] positions at a time, each window's `G` applied to the
//! rest of the rows and columns as a product). Only the kept leading factor
//! `R₁₁` (well conditioned: its poles are the dominant ones) is inverted:
//! `A_r = R₁₁ T₁₁ R₁₁⁻¹`, `B_r = B̃₁`, `C_r = C Z₁ R₁₁⁻¹`.
//!
//! Algorithm 2.3.2: for every diagonal block `i` of the part not yet chosen
//! (rows `k..n`), the dominance measure
//!
//! ```text
//! R_i = ‖C̃_i B̃_i‖₂ / |Re λ_i|      (C̃_i: the block's p×1 or p×2 columns of C̃,
//!                                    B̃_i: its 1×m or 2×m rows of B̃)
//! ```
//!
//! the block with the largest `R_i` is moved to row `k` by adjacent Bai–Demmel
//! swaps ([`move_block_real`], which also accumulates them), `k` grows by the
//! block size and the measures of the rest are evaluated again on the swapped
//! `B̃`, `C̃` (the paper's step 6: the deflated system `(Â, B̂, Ĉ)` is the
//! trailing part of the swapped one). When the block chosen would not fit in
//! the remaining budget (a pair with one state left), the most dominant block
//! that fits is taken. The reduced model is the leading `r×r` part: its poles
//! are eigenvalues of `T` moved by swaps only, i.e. poles of `A` to rounding.
//!
//! Error bound (the paper's eq. (6); its sum runs over the *discarded* poles,
//! printed as `Λ_r` by a misprint). In the final basis, removing the trailing
//! block `i` changes the transfer function by `C̃ (sI − Ã)⁻¹ E_i B̃_i`, and
//! `Ãᵀ + Ã = −C̃ᵀC̃` gives `‖C̃ (jω − Ã)⁻¹ E_i y‖ = ‖C̃_i (jω − M_i)⁻¹ y‖` (`M_i`
//! the block). For a real pole this is `√(2/|λ_i|)·|y|` at `ω = 0`, and since
//! `‖C̃_i‖² = 2|λ_i|` the removal costs exactly `R_i`; removing the discarded
//! blocks one at a time from the bottom, `‖G − G_r‖∞ ≤ Σ_{i>r} R_i`, with the
//! measures of the final basis. For a discarded complex pair the term is
//! `‖C̃_i (sI − M_i)⁻¹ B̃_i‖∞`, which `R_i` equals when `M_i` is normal and may
//! underestimate otherwise; [`DominantReduction::discarded`] reports the
//! paper's `R_i` and [`DominantReduction::discarded_exact`] the exact terms.
//!
//! | here | paper 003 / counterpart |
//! | --- | --- |
//! | [`dominant_pole_truncation`] | Algorithms 2.3.1 (Schur form, Gramian, `T = U R⁻¹`) and 2.3.2 (ordering by `R_i`), eq. (6) |
//! | Schur form, Cholesky factor of `Y` | LAPACK `dgees`; SLICOT `SB03OT` (via [`gramian_factors_schur`]) |
//! | moving a block to the top | LAPACK `dtrexc` ([`move_block_real`]) |

use crate::error::{require_system, GramianError, Result};
use crate::linalg::hammarling::{gramian_factors_schur, require_finite};
use crate::linalg::schur::blocks::eigenvalues;
use crate::linalg::schur::real_schur;
use crate::linalg::schur::reorder::move_block_real;
use crate::systems::norms::hinf_norm;
use faer::linalg::matmul::matmul;
use faer::linalg::matmul::triangular::{matmul as tri_matmul, BlockStructure};
use faer::linalg::triangular_solve::solve_lower_triangular_in_place;
use faer::{Accum, Mat, MatMut, MatRef, Par};

/// Relative size (times `n·ε`) below which a diagonal entry of the kept factor
/// `R₁₁` counts as zero: a kept mode that is unobservable.
const RANK_TOL: f64 = 100.0;

/// Number of positions a block is moved up per window (the window's `G` is then
/// applied to the rows and columns outside it as one product).
pub const WINDOW: usize = 24;

/// The reduced model and the diagnostics of [`dominant_pole_truncation`].
#[derive(Debug, Clone)]
pub struct DominantReduction {
    /// Reduced `A_r = R₁₁ T₁₁ R₁₁⁻¹` (quasi-triangular, the kept poles on its
    /// diagonal blocks; observability Gramian `I`).
    pub a: Mat<f64>,
    /// Reduced `B_r`.
    pub b: Mat<f64>,
    /// Reduced `C_r`.
    pub c: Mat<f64>,
    /// Right projection `V` (n×r): `A_r = W A V`, `B_r = W B`, `C_r = C V`.
    pub v: Mat<f64>,
    /// Left projection `W` (r×n), `W V = I`.
    pub w: Mat<f64>,
    /// The measure `R_i` of each chosen block when it was chosen, in the order
    /// chosen.
    pub dominance: Vec<f64>,
    /// The size (1 or 2) of each chosen block.
    pub sizes: Vec<usize>,
    /// The measures `R_i` of the discarded blocks in the final basis (top to
    /// bottom); their sum is the paper's bound (6).
    pub discarded: Vec<f64>,
    /// The exact cost `‖C̃_i (sI − Ã_ii)⁻¹ B̃_i‖∞` of removing each discarded
    /// block from the bottom (equal to `discarded` for real poles); their sum
    /// bounds `‖G − G_r‖∞`.
    pub discarded_exact: Vec<f64>,
    /// `max |R_ii| / min |R_ii|` over the kept factor `R₁₁`: a lower bound on
    /// its condition number.
    pub cond_factor: f64,
}

/// The Schur form, the Gramian factor and `B̃` during the reordering.
struct State {
    /// Real Schur form `T` (reordered).
    t: Mat<f64>,
    /// Schur vectors `Z` (reordered).
    z: Mat<f64>,
    /// Upper triangular `R`, `Zᵀ Q Z = Rᵀ R`.
    r: Mat<f64>,
    /// `B̃ = R Zᵀ B`.
    bt: Mat<f64>,
}

/// Paper 003's reduction of the stable continuous-time `(A, B, C)` to `order`
/// states (see the module documentation).
///
/// Errors: `InvalidInput` for shapes, non-finite entries, `order > n`, or an
/// order that would split a complex pair when no real pole is left to fill the
/// last state; `NotStable` when `A` has an eigenvalue with `Re λ ≥ 0`;
/// `Singular` when a kept pole is unobservable to working precision;
/// `NoConvergence` / `ReorderFailed` from the Schur kernels.
pub fn dominant_pole_truncation(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    c: MatRef<'_, f64>,
    order: usize,
    par: Par,
) -> Result<DominantReduction> {
    let d = Mat::<f64>::zeros(c.nrows(), b.ncols());
    let (n, m, _) = require_system(a, b, c, d.as_ref())?;
    for (x, name) in [(a, "A"), (b, "B"), (c, "C")] {
        require_finite(x, name)?;
    }
    if order > n {
        return Err(GramianError::InvalidInput(format!(
            "order must be at most the number of states {n}, got {order}"
        )));
    }
    let (t, z) = real_schur(a, par)?;
    if let Some(ev) = eigenvalues(t.as_ref()).into_iter().find(|ev| ev.re >= 0.0) {
        return Err(GramianError::NotStable(format!(
            "dominant_pole_truncation needs a stable A, but it has the eigenvalue {}{:+}j; \
             for unstable systems use unstable_bt (stable/antistable splitting) or shifted_bt \
             (frequency shift)",
            ev.re, ev.im
        )));
    }
    // Zᵀ Q Z = Rᵀ R with R = Roᵀ upper triangular (no controllability factor: m = 0).
    let none = Mat::<f64>::zeros(n, 0);
    let (_, ro) = gramian_factors_schur(t.as_ref(), z.as_ref(), none.as_ref(), c, false, par)?;
    let r = ro.transpose().to_owned();
    let mut ztb = Mat::<f64>::zeros(n, m);
    matmul(ztb.as_mut(), Accum::Replace, z.transpose(), b, 1.0, par);
    let mut bt = Mat::<f64>::zeros(n, m);
    tri_matmul(
        bt.as_mut(),
        BlockStructure::Rectangular,
        Accum::Replace,
        r.as_ref(),
        BlockStructure::TriangularUpper,
        ztb.as_ref(),
        BlockStructure::Rectangular,
        1.0,
        par,
    );
    let mut st = State { t, z, r, bt };

    // Algorithm 2.3.2.
    let (mut dominance, mut sizes) = (Vec::new(), Vec::new());
    let mut k = 0;
    while k < order {
        let budget = order - k;
        let best = blocks_from(st.t.as_ref(), k)
            .into_iter()
            .filter(|&(_, size)| size <= budget)
            .map(|(i, size)| (measure(&st, i, size), i, size))
            .max_by(|x, y| x.0.total_cmp(&y.0));
        let Some((value, from, size)) = best else {
            return Err(GramianError::InvalidInput(format!(
                "order {order} would split a complex pole pair: after the {k} most dominant \
                 states only complex pairs are left; use order {} or {}",
                order - 1,
                order + 1
            )));
        };
        move_up(&mut st, from, k, par)?;
        dominance.push(value);
        sizes.push(size);
        k += size;
    }
    let mut discarded = Vec::new();
    let mut discarded_exact = Vec::new();
    for (i, size) in blocks_from(st.t.as_ref(), order) {
        let value = measure(&st, i, size);
        discarded.push(value);
        discarded_exact.push(if size == 1 {
            value
        } else {
            exact_pair_term(&st, i)?
        });
    }
    finish(
        st,
        c,
        order,
        dominance,
        sizes,
        discarded,
        discarded_exact,
        par,
    )
}

/// The reduced model from the leading `order` states of the reordered form.
#[allow(clippy::too_many_arguments)]
fn finish(
    st: State,
    c: MatRef<'_, f64>,
    order: usize,
    dominance: Vec<f64>,
    sizes: Vec<usize>,
    discarded: Vec<f64>,
    discarded_exact: Vec<f64>,
    par: Par,
) -> Result<DominantReduction> {
    let n = st.t.nrows();
    let r11 = st.r.as_ref().submatrix(0, 0, order, order);
    let cond_factor = check_factor(r11, st.r.as_ref())?;
    // A_r = R₁₁ T₁₁ R₁₁⁻¹ (A_rᵀ = R₁₁⁻ᵀ (R₁₁ T₁₁)ᵀ), block structure of T₁₁ kept.
    let t11 = st.t.as_ref().submatrix(0, 0, order, order);
    let mut rt = Mat::<f64>::zeros(order, order);
    tri_matmul(
        rt.as_mut(),
        BlockStructure::Rectangular,
        Accum::Replace,
        r11,
        BlockStructure::TriangularUpper,
        t11,
        BlockStructure::Rectangular,
        1.0,
        par,
    );
    let mut ar_t = rt.transpose().to_owned();
    solve_lower_triangular_in_place(r11.transpose(), ar_t.as_mut(), par);
    let mut ar = ar_t.transpose().to_owned();
    for j in 0..order {
        for i in (j + 1)..order {
            if !(i == j + 1 && t11[(i, j)] != 0.0) {
                ar[(i, j)] = 0.0;
            }
        }
    }
    // V = Z₁ R₁₁⁻¹ (Vᵀ = R₁₁⁻ᵀ Z₁ᵀ), C_r = C V, W = R[:r, :] Zᵀ.
    let mut v_t = st.z.as_ref().subcols(0, order).transpose().to_owned();
    solve_lower_triangular_in_place(r11.transpose(), v_t.as_mut(), par);
    let v = v_t.transpose().to_owned();
    let mut cr = Mat::<f64>::zeros(c.nrows(), order);
    matmul(cr.as_mut(), Accum::Replace, c, v.as_ref(), 1.0, par);
    let mut w = Mat::<f64>::zeros(order, n);
    matmul(
        w.as_mut(),
        Accum::Replace,
        st.r.as_ref().subrows(0, order),
        st.z.transpose(),
        1.0,
        par,
    );
    Ok(DominantReduction {
        a: ar,
        b: st.bt.as_ref().subrows(0, order).to_owned(),
        c: cr,
        v,
        w,
        dominance,
        sizes,
        discarded,
        discarded_exact,
        cond_factor,
    })
}

/// Moves the block at row `from` up to row `k`, window by window, updating
/// `T`, `Z`, `R` and `B̃`.
fn move_up(st: &mut State, from: usize, k: usize, par: Par) -> Result<()> {
    let n = st.t.nrows();
    let nb = block_size(st.t.as_ref(), from);
    let mut pos = from;
    while pos > k {
        let mut lo = pos.saturating_sub(WINDOW).max(k);
        // Do not cut a 2×2 block: `lo` must start one.
        if lo > k && st.t[(lo, lo - 1)] != 0.0 {
            lo -= 1;
        }
        let hi = pos + nb;
        let w = hi - lo;
        let mut g = Mat::<f64>::identity(w, w);
        move_block_real(
            st.t.as_mut().submatrix_mut(lo, lo, w, w),
            g.as_mut(),
            pos - lo,
            0,
        )?;
        // T: the columns above the window and the rows right of it.
        let above = st.t.as_ref().submatrix(0, lo, lo, w).to_owned();
        matmul(
            st.t.as_mut().submatrix_mut(0, lo, lo, w),
            Accum::Replace,
            above.as_ref(),
            g.as_ref(),
            1.0,
            par,
        );
        let right = st.t.as_ref().submatrix(lo, hi, w, n - hi).to_owned();
        matmul(
            st.t.as_mut().submatrix_mut(lo, hi, w, n - hi),
            Accum::Replace,
            g.transpose(),
            right.as_ref(),
            1.0,
            par,
        );
        let zc = st.z.as_ref().subcols(lo, w).to_owned();
        matmul(
            st.z.as_mut().subcols_mut(lo, w),
            Accum::Replace,
            zc.as_ref(),
            g.as_ref(),
            1.0,
            par,
        );
        // R ← R G on rows 0..hi (R is zero below), then Ωᵀ from the left.
        let rc = st.r.as_ref().submatrix(0, lo, hi, w).to_owned();
        matmul(
            st.r.as_mut().submatrix_mut(0, lo, hi, w),
            Accum::Replace,
            rc.as_ref(),
            g.as_ref(),
            1.0,
            par,
        );
        retriangularize(st, lo, w, par);
        pos = lo;
    }
    Ok(())
}

/// `R[lo..lo+w, lo..lo+w] = Ω R'`: applies `Ωᵀ` to the rows `lo..lo+w` of `R`
/// (columns `lo..n`) and of `B̃`.
fn retriangularize(st: &mut State, lo: usize, w: usize, par: Par) {
    let n = st.r.ncols();
    let qr = st.r.as_ref().submatrix(lo, lo, w, w).qr();
    let omega = qr.compute_Q();
    let rows = st.r.as_ref().submatrix(lo, lo, w, n - lo).to_owned();
    apply_left(
        st.r.as_mut().submatrix_mut(lo, lo, w, n - lo),
        omega.as_ref(),
        rows.as_ref(),
        par,
    );
    for j in 0..w {
        for i in (j + 1)..w {
            st.r[(lo + i, lo + j)] = 0.0;
        }
    }
    let brows = st.bt.as_ref().subrows(lo, w).to_owned();
    apply_left(
        st.bt.as_mut().subrows_mut(lo, w),
        omega.as_ref(),
        brows.as_ref(),
        par,
    );
}

/// `dst = Ωᵀ src`.
fn apply_left(dst: MatMut<'_, f64>, omega: MatRef<'_, f64>, src: MatRef<'_, f64>, par: Par) {
    matmul(dst, Accum::Replace, omega.transpose(), src, 1.0, par);
}

/// Size of the diagonal block starting at row `i` of the quasi-triangular `t`.
fn block_size(t: MatRef<'_, f64>, i: usize) -> usize {
    if i + 1 < t.nrows() && t[(i + 1, i)] != 0.0 {
        2
    } else {
        1
    }
}

/// The diagonal blocks `(start, size)` of the quasi-triangular `t` from row `k` on
/// (`k` must start a block).
fn blocks_from(t: MatRef<'_, f64>, k: usize) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut i = k;
    while i < t.nrows() {
        let size = block_size(t, i);
        out.push((i, size));
        i += size;
    }
    out
}

/// The 2×2 diagonal block `Ã_ii = R_ii T_ii R_ii⁻¹` at row `i` (`R_ii` scaled to
/// entries of at most 1 first; the result does not depend on its scale).
fn transformed_pair(st: &State, i: usize) -> [[f64; 2]; 2] {
    let (r0, r01, r1) = (st.r[(i, i)], st.r[(i, i + 1)], st.r[(i + 1, i + 1)]);
    let s = r0.abs().max(r01.abs()).max(r1.abs());
    if s == 0.0 || !s.is_finite() {
        return [[f64::NAN; 2]; 2];
    }
    let (r0, r01, r1) = (r0 / s, r01 / s, r1 / s);
    let t = |a: usize, b: usize| st.t[(i + a, i + b)];
    // R T with R = [[r0, r01], [0, r1]], then times R⁻¹ = [[1/r0, −r01/(r0 r1)], [0, 1/r1]].
    let rt = [
        [r0 * t(0, 0) + r01 * t(1, 0), r0 * t(0, 1) + r01 * t(1, 1)],
        [r1 * t(1, 0), r1 * t(1, 1)],
    ];
    let inv = [[1.0 / r0, -r01 / (r0 * r1)], [0.0, 1.0 / r1]];
    let mut out = [[0.0; 2]; 2];
    for (a, row) in out.iter_mut().enumerate() {
        for (b, x) in row.iter_mut().enumerate() {
            *x = rt[a][0] * inv[0][b] + rt[a][1] * inv[1][b];
        }
    }
    out
}

/// `R_i = ‖C̃_i B̃_i‖₂ / |Re λ_i|` of the block at row `i` (size 1 or 2), from
/// `C̃_iᵀ C̃_i = −(Ã_ii + Ã_iiᵀ)`; 0 where it cannot be evaluated (a block with
/// a zero Gramian factor: unobservable, no contribution).
fn measure(st: &State, i: usize, size: usize) -> f64 {
    let bi = st.bt.as_ref().subrows(i, size);
    let value = if size == 1 {
        let lam = st.t[(i, i)].abs();
        (2.0 / lam).sqrt() * bi.norm_l2()
    } else {
        let mt = transformed_pair(st, i);
        let re = 0.5 * (st.t[(i, i)] + st.t[(i + 1, i + 1)]);
        let g = [
            [-2.0 * mt[0][0], -(mt[0][1] + mt[1][0])],
            [-(mt[0][1] + mt[1][0]), -2.0 * mt[1][1]],
        ];
        let h = gram(bi);
        let prod = |a: usize, b: usize| g[a][0] * h[0][b] + g[a][1] * h[1][b];
        let tr = prod(0, 0) + prod(1, 1);
        let det = prod(0, 0) * prod(1, 1) - prod(0, 1) * prod(1, 0);
        let disc = (0.25 * tr * tr - det).max(0.0).sqrt();
        (0.5 * tr + disc).max(0.0).sqrt() / re.abs()
    };
    if value.is_finite() {
        value
    } else {
        0.0
    }
}

/// `‖C̃_i (sI − Ã_ii)⁻¹ B̃_i‖∞` of the discarded pair at row `i`, with `C̃_i` the
/// symmetric square root of `−(Ã_ii + Ã_iiᵀ)` (any factor gives the same norm).
fn exact_pair_term(st: &State, i: usize) -> Result<f64> {
    let mt = transformed_pair(st, i);
    if !mt.iter().flatten().all(|x| x.is_finite()) {
        return Ok(0.0);
    }
    let s = Mat::from_fn(2, 2, |a, b| -(mt[a][b] + mt[b][a]));
    let eig = s.self_adjoint_eigen(faer::Side::Lower).map_err(|_| {
        GramianError::NoConvergence("2x2 symmetric eigenproblem did not converge".into())
    })?;
    let u = eig.U();
    let sv = eig.S();
    let root = Mat::from_fn(2, 2, |a, b| {
        (0..2)
            .map(|k| u[(a, k)] * sv[k].max(0.0).sqrt() * u[(b, k)])
            .sum::<f64>()
    });
    let ma = Mat::from_fn(2, 2, |a, b| mt[a][b]);
    let bi = st.bt.as_ref().subrows(i, 2);
    let dz = Mat::<f64>::zeros(2, bi.ncols());
    Ok(hinf_norm(ma.as_ref(), bi, root.as_ref(), dz.as_ref(), 1e-10, Par::Seq)?.0)
}

/// `max |R_ii| / min |R_ii|` over the kept factor `r11`, or `Singular` when a
/// diagonal entry is zero to working precision relative to the whole `r`.
fn check_factor(r11: MatRef<'_, f64>, r: MatRef<'_, f64>) -> Result<f64> {
    let n = r.nrows();
    let k = r11.nrows();
    let hi_all = (0..n).map(|i| r[(i, i)].abs()).fold(0.0, f64::max);
    let diag: Vec<f64> = (0..k).map(|i| r11[(i, i)].abs()).collect();
    let hi = diag.iter().copied().fold(0.0, f64::max);
    let lo = diag.iter().copied().fold(f64::INFINITY, f64::min);
    if k > 0 && (hi_all == 0.0 || lo <= RANK_TOL * n as f64 * f64::EPSILON * hi_all) {
        return Err(GramianError::Singular(format!(
            "a kept pole is unobservable to working precision (Cholesky factor of the \
             observability Gramian: diagonal entry {lo:e} against {hi_all:e}); the \
             transformation T = U R⁻¹ of paper 003 needs it invertible: remove unobservable \
             modes first (a minimal realization)"
        )));
    }
    Ok(if k == 0 { 1.0 } else { hi / lo })
}

/// `X Xᵀ` of the 2×k matrix `x`.
fn gram(x: MatRef<'_, f64>) -> [[f64; 2]; 2] {
    let dot = |r: usize, s: usize| (0..x.ncols()).map(|j| x[(r, j)] * x[(s, j)]).sum::<f64>();
    let off = dot(0, 1);
    [[dot(0, 0), off], [off, dot(1, 1)]]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A diagonal system with residues 1 at −1, −2, −50 and a pair at −3 ± 4i:
    /// the kept poles are original poles, the reduced observability Gramian is
    /// `I`, and the pair rule refuses an order that would split the pair.
    #[test]
    fn keeps_poles_and_refuses_split_pairs() {
        let a = Mat::from_fn(5, 5, |i, j| match (i, j) {
            (0, 0) => -1.0,
            (1, 1) => -2.0,
            (2, 2) | (3, 3) => -3.0,
            (2, 3) => 4.0,
            (3, 2) => -4.0,
            (4, 4) => -50.0,
            _ => 0.0,
        });
        let b = Mat::from_fn(5, 1, |_, _| 1.0);
        let c = Mat::from_fn(1, 5, |_, _| 1.0);
        for order in 0..=5 {
            let red = dominant_pole_truncation(a.as_ref(), b.as_ref(), c.as_ref(), order, Par::Seq)
                .unwrap();
            assert_eq!(red.a.nrows(), order);
            for ev in eigenvalues(red.a.as_ref()) {
                let hit = [
                    (-1.0, 0.0),
                    (-2.0, 0.0),
                    (-3.0, 4.0),
                    (-3.0, -4.0),
                    (-50.0, 0.0),
                ]
                .iter()
                .any(|&(re, im)| (ev.re - re).abs() + (ev.im - im).abs() < 1e-10);
                assert!(hit, "{ev}");
            }
            // A_rᵀ + A_r + C_rᵀ C_r = 0
            for i in 0..order {
                for j in 0..order {
                    let s = red.a[(i, j)] + red.a[(j, i)] + red.c[(0, i)] * red.c[(0, j)];
                    assert!(s.abs() < 1e-10, "{s}");
                }
            }
        }
        let only_pairs = a.as_ref().submatrix(2, 2, 2, 2).to_owned();
        let err = dominant_pole_truncation(
            only_pairs.as_ref(),
            b.as_ref().subrows(0, 2),
            c.as_ref().subcols(0, 2),
            1,
            Par::Seq,
        );
        assert!(matches!(err, Err(GramianError::InvalidInput(_))));
    }
}
