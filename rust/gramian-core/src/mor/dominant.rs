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
use crate::linalg::hammarling::gramian_factors_schur;
use crate::linalg::schur::blocks::eigenvalues;
use crate::linalg::schur::real_schur;
use crate::linalg::schur::reorder::move_block_real;
use crate::systems::norms::hinf_norm;
use faer::linalg::matmul::matmul;
use faer::linalg::matmul::triangular::{matmul as tri_matmul, BlockStructure};
use faer::linalg::triangular_solve::{solve_lower_triangular_in_place, solve_upper_triangular_in_place};
use faer::{Accum, Mat, MatRef, Par};

/// Relative size below which a diagonal entry of the Cholesky factor `R` of the
/// observability Gramian counts as zero (times `n·ε`): an unobservable mode.
const RANK_TOL: f64 = 100.0;

/// The reduced model and the diagnostics of [`dominant_pole_truncation`].
#[derive(Debug, Clone)]
pub struct DominantReduction {
    /// Reduced `A_r` (quasi-triangular, the kept poles on its diagonal blocks).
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
    /// The exact cost `‖C̃_i (sI − M_i)⁻¹ B̃_i‖∞` of removing each discarded
    /// block from the bottom (equal to `discarded` for real poles); their sum
    /// bounds `‖G − G_r‖∞`.
    pub discarded_exact: Vec<f64>,
    /// `max |R_ii| / min |R_ii|` of the Cholesky factor: a lower bound on the
    /// condition number of the transformation `Z R⁻¹`.
    pub cond_factor: f64,
}

/// Paper 003's reduction of the stable continuous-time `(A, B, C)` to `order`
/// states (see the module documentation).
///
/// Errors: `InvalidInput` for shapes, non-finite entries, `order > n`, or an
/// order that would split a complex pair when no real pole is left to fill the
/// last state; `NotStable` when `A` has an eigenvalue with `Re λ ≥ 0`;
/// `Singular` when the observability Gramian is singular to working precision
/// (unobservable modes); `NoConvergence` / `ReorderFailed` from the Schur kernels.
pub fn dominant_pole_truncation(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    c: MatRef<'_, f64>,
    order: usize,
    par: Par,
) -> Result<DominantReduction> {
    let d = Mat::<f64>::zeros(c.nrows(), b.ncols());
    let (n, m, p) = require_system(a, b, c, d.as_ref())?;
    for (x, name) in [(a, "A"), (b, "B"), (c, "C")] {
        crate::linalg::hammarling::require_finite(x, name)?;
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
    // Y = Rᵀ R with R = Roᵀ upper triangular (no controllability factor: m = 0).
    let none = Mat::<f64>::zeros(n, 0);
    let (_, ro) = gramian_factors_schur(t.as_ref(), z.as_ref(), none.as_ref(), c, false, par)?;
    let r = ro.transpose().to_owned();
    let cond_factor = check_factor(r.as_ref())?;

    // Ã = R T R⁻¹: Ãᵀ = R⁻ᵀ (R T)ᵀ, then T's block structure restored exactly.
    let mut rt = Mat::<f64>::zeros(n, n);
    tri_matmul(
        rt.as_mut(),
        BlockStructure::Rectangular,
        Accum::Replace,
        r.as_ref(),
        BlockStructure::TriangularUpper,
        t.as_ref(),
        BlockStructure::Rectangular,
        1.0,
        par,
    );
    let mut at_t = rt.transpose().to_owned();
    solve_lower_triangular_in_place(r.transpose(), at_t.as_mut(), par);
    let mut at = at_t.transpose().to_owned();
    for j in 0..n {
        for i in (j + 1)..n {
            let in_block = i == j + 1 && t[(i, j)] != 0.0;
            if !in_block {
                at[(i, j)] = 0.0;
            }
        }
    }
    // B̃ = R Zᵀ B, C̃ = C Z R⁻¹ (C̃ᵀ = R⁻ᵀ (C Z)ᵀ).
    let mut ztb = Mat::<f64>::zeros(n, m);
    matmul(ztb.as_mut(), Accum::Replace, z.transpose(), b, 1.0, par);
    let mut b0 = Mat::<f64>::zeros(n, m);
    tri_matmul(
        b0.as_mut(),
        BlockStructure::Rectangular,
        Accum::Replace,
        r.as_ref(),
        BlockStructure::TriangularUpper,
        ztb.as_ref(),
        BlockStructure::Rectangular,
        1.0,
        par,
    );
    let mut c0t = Mat::<f64>::zeros(n, p);
    matmul(c0t.as_mut(), Accum::Replace, z.transpose(), c.transpose(), 1.0, par);
    solve_lower_triangular_in_place(r.transpose(), c0t.as_mut(), par);
    let c0 = c0t.transpose().to_owned();

    // Algorithm 2.3.2 with the swaps accumulated in `q` (B̃ = qᵀ B̃₀, C̃ = C̃₀ q).
    let mut q = Mat::<f64>::identity(n, n);
    let (mut bt, mut ct) = (b0.clone(), c0.clone());
    let (mut dominance, mut sizes) = (Vec::new(), Vec::new());
    let mut k = 0;
    while k < order {
        let budget = order - k;
        let candidates = blocks_from(at.as_ref(), k);
        let best = candidates
            .iter()
            .filter(|&&(_, size)| size <= budget)
            .map(|&(i, size)| (measure(at.as_ref(), bt.as_ref(), ct.as_ref(), i, size), i, size))
            .max_by(|x, y| x.0.total_cmp(&y.0));
        let Some((value, from, size)) = best else {
            return Err(GramianError::InvalidInput(format!(
                "order {order} would split a complex pole pair: after the {k} most dominant \
                 states only complex pairs are left; use order {} or {}",
                order - 1,
                order + 1
            )));
        };
        move_block_real(at.as_mut(), q.as_mut(), from, k)?;
        matmul(bt.as_mut(), Accum::Replace, q.transpose(), b0.as_ref(), 1.0, par);
        matmul(ct.as_mut(), Accum::Replace, c0.as_ref(), q.as_ref(), 1.0, par);
        dominance.push(value);
        sizes.push(size);
        k += size;
    }
    let mut discarded = Vec::new();
    let mut discarded_exact = Vec::new();
    for (i, size) in blocks_from(at.as_ref(), order) {
        let value = measure(at.as_ref(), bt.as_ref(), ct.as_ref(), i, size);
        discarded.push(value);
        discarded_exact.push(if size == 1 {
            value
        } else {
            let dz = Mat::<f64>::zeros(p, m);
            let mi = at.as_ref().submatrix(i, i, 2, 2);
            hinf_norm(
                mi,
                bt.as_ref().subrows(i, 2),
                ct.as_ref().subcols(i, 2),
                dz.as_ref(),
                1e-10,
                Par::Seq,
            )?
            .0
        });
    }

    // Projections: V = Z R⁻¹ q[:, :r], W = q[:, :r]ᵀ R Zᵀ.
    let q_r = q.as_ref().subcols(0, order);
    let mut rinv_q = q_r.to_owned();
    solve_upper_triangular_in_place(r.as_ref(), rinv_q.as_mut(), par);
    let mut v = Mat::<f64>::zeros(n, order);
    matmul(v.as_mut(), Accum::Replace, z.as_ref(), rinv_q.as_ref(), 1.0, par);
    let mut rq = Mat::<f64>::zeros(n, order);
    tri_matmul(
        rq.as_mut(),
        BlockStructure::Rectangular,
        Accum::Replace,
        r.transpose(),
        BlockStructure::TriangularLower,
        q_r,
        BlockStructure::Rectangular,
        1.0,
        par,
    );
    let mut w_t = Mat::<f64>::zeros(n, order);
    matmul(w_t.as_mut(), Accum::Replace, z.as_ref(), rq.as_ref(), 1.0, par);

    Ok(DominantReduction {
        a: at.as_ref().submatrix(0, 0, order, order).to_owned(),
        b: bt.as_ref().subrows(0, order).to_owned(),
        c: ct.as_ref().subcols(0, order).to_owned(),
        v,
        w: w_t.transpose().to_owned(),
        dominance,
        sizes,
        discarded,
        discarded_exact,
        cond_factor,
    })
}

/// `max |R_ii| / min |R_ii|`, or `Singular` when a diagonal entry is zero to
/// working precision (an unobservable mode: `R⁻¹` does not exist).
fn check_factor(r: MatRef<'_, f64>) -> Result<f64> {
    let n = r.nrows();
    let diag: Vec<f64> = (0..n).map(|i| r[(i, i)].abs()).collect();
    let hi = diag.iter().copied().fold(0.0, f64::max);
    let lo = diag.iter().copied().fold(f64::INFINITY, f64::min);
    if n > 0 && (hi == 0.0 || lo <= RANK_TOL * n as f64 * f64::EPSILON * hi) {
        return Err(GramianError::Singular(format!(
            "the observability Gramian is singular to working precision (Cholesky diagonal \
             ratio {lo:e}/{hi:e}): the system has unobservable modes, which the transformation \
             T = U R⁻¹ of paper 003 cannot handle; remove them first (a minimal realization)"
        )));
    }
    Ok(if n == 0 { 1.0 } else { hi / lo })
}

/// The diagonal blocks `(start, size)` of the quasi-triangular `t` from row `k` on
/// (`k` must start a block).
fn blocks_from(t: MatRef<'_, f64>, k: usize) -> Vec<(usize, usize)> {
    let n = t.nrows();
    let mut out = Vec::new();
    let mut i = k;
    while i < n {
        let size = if i + 1 < n && t[(i + 1, i)] != 0.0 { 2 } else { 1 };
        out.push((i, size));
        i += size;
    }
    out
}

/// `R_i = ‖C̃_i B̃_i‖₂ / |Re λ_i|` of the block at row `i` (size 1 or 2).
fn measure(t: MatRef<'_, f64>, b: MatRef<'_, f64>, c: MatRef<'_, f64>, i: usize, size: usize) -> f64 {
    let re = if size == 1 {
        t[(i, i)]
    } else {
        0.5 * (t[(i, i)] + t[(i + 1, i + 1)])
    };
    let ci = c.subcols(i, size);
    let bi = b.subrows(i, size);
    let norm = if size == 1 {
        ci.norm_l2() * bi.norm_l2()
    } else {
        // ‖C B‖₂² = λ_max((CᵀC)(BBᵀ)), a 2×2 product of PSD matrices.
        let g = gram(ci.transpose());
        let h = gram(bi);
        let prod = [
            [
                g[0][0] * h[0][0] + g[0][1] * h[1][0],
                g[0][0] * h[0][1] + g[0][1] * h[1][1],
            ],
            [
                g[1][0] * h[0][0] + g[1][1] * h[1][0],
                g[1][0] * h[0][1] + g[1][1] * h[1][1],
            ],
        ];
        let tr = prod[0][0] + prod[1][1];
        let det = prod[0][0] * prod[1][1] - prod[0][1] * prod[1][0];
        let disc = (0.25 * tr * tr - det).max(0.0).sqrt();
        (0.5 * tr + disc).max(0.0).sqrt()
    };
    norm / re.abs()
}

/// `X Xᵀ` of the 2×k matrix `x`.
fn gram(x: MatRef<'_, f64>) -> [[f64; 2]; 2] {
    let dot = |r: usize, s: usize| (0..x.ncols()).map(|j| x[(r, j)] * x[(s, j)]).sum::<f64>();
    let off = dot(0, 1);
    [[dot(0, 0), off], [off, dot(1, 1)]]
}
