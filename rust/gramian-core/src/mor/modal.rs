//! Modal truncation: keep a chosen set of poles (modes) exactly, discard the rest.
//!
//! 1. `A` is equilibrated, `A ← D⁻¹ A D` (diagonal powers of 2, exact; the same
//!    scaling as `StateSpace.poles()`), and put in real Schur form
//!    `A = Z T Zᵀ`. The diagonal order of `T` is the order of `sys.poles()`
//!    (a complex pair with the positive imaginary part first), which is the order
//!    of a boolean selection mask.
//! 2. The selected poles are moved to the top by reordering,
//!    `T = [T11 T12; 0 T22]`, and the split is block-diagonalized by the
//!    Sylvester equation `T11 Y − Y T22 = −T12`: `W⁻¹ T W = diag(T11, T22)`
//!    with `W = [I Y; 0 I]`, `W⁻¹ = [I −Y; 0 I]` (Bavely–Stewart; the same
//!    `coupling` as the stable/antistable decomposition).
//! 3. With `S = D Z W`: `G_r = (T11, (S⁻¹B)₁, (CS)₁, D)`, so `T = D Z₁` (n×r)
//!    and `Ti = (Z₁ᵀ − Y Z₂ᵀ) D⁻¹` (r×n), `Ti A T = T11`, `Ti T = I`. The
//!    kept `A` is `T11`, upper quasi-triangular, so its eigenvalues are exactly
//!    (to the rounding of the reordering) the selected poles of `A`.
//! 4. `match_dc`: the discarded part `G₂ = (T22, B₂, C₂)` is replaced by its
//!    value at `s = 0` (continuous, `D_r = D − C₂ T22⁻¹ B₂`) or `z = 1`
//!    (discrete, `D_r = D − C₂ (T22 − I)⁻¹ B₂`), the singular-perturbation
//!    residual: `G_r(0) = G(0)` (resp. `G_r(1) = G(1)`).
//!
//! The condition of the split is `cond₂(W) ≤ ((y + √(y² + 4))/2)²` with
//! `y = ‖Y‖_F` (equality with the 2-norm), and the separation estimate of the
//! Sylvester equation (`rcond`, the smallest `|λ₁ − λ₂|` relative to the scale).
//!
//! **Dominance measure.** For a simple pole `λ` with right/left eigenvectors
//! `v`, `w` (`wᵀ v = 1`) the residue of `G` at `λ` is `R = (C v)(wᵀ B)`, rank
//! one, so `‖R‖₂ = ‖C v‖ ‖wᵀ B‖`; the measure is `‖R‖₂ / |Re λ|` (continuous,
//! the DC contribution scale of the mode) or `‖R‖₂ / |1 − |λ||` (discrete, the
//! distance to the unit circle in place of the distance to the imaginary axis).
//! A complex pair is one mode with the measure of either member (they are
//! equal). A mode on the boundary (`Re λ = 0`, `|λ| = 1`) has measure `+∞`
//! (kept first) unless its residue is zero (measure 0).
//!
//! The residues need the modes individually. Rather than computing `n` left and
//! `n` right eigenvectors of `T` by substitution (`dtrevc`, `2·n³/3` complex
//! scalar operations in loops), `T` is block-diagonalized completely by
//! divide and conquer: split the block list in the middle, solve the split's
//! Sylvester equation with the blocked recursive solver (level-3 products),
//! update `C̃ ← C̃ W` (`C̃₂ += C̃₁ Y`) and `B̃ ← W⁻¹ B̃` (`B̃₁ −= Y B̃₂`),
//! recurse into both halves. `T` itself is not changed (its diagonal blocks are
//! the blocks of the modal form), only `p + m` rows/columns are transformed, and
//! the cost is about `n³/3` flops in matrix products, below that of the Schur
//! form. The column `C̃ᵢ` (p×1 or p×2) and row `B̃ᵢ` of a block are then the
//! modal `Cᵢ`, `Bᵢ`. For a 2×2 block `[[a, β], [γ, a]]` (standard form,
//! `βγ < 0`, `λ = a + iω`, `ω = √(−βγ)`) the eigenvectors are `v = (β, iω)`,
//! `w = (γ, iω)`, `wᵀ v = 2βγ`, so `‖R‖₂ = ‖Cᵢ v‖ ‖wᵀ Bᵢ‖ / (2|βγ|)`, which
//! does not depend on the real basis of the block. The largest `‖Y‖_F` met
//! in the recursion is reported: when it is large (a nearly defective `A`) the
//! individual residues are large and nearly cancel, and the measures are
//! unreliable. Two numerically equal poles (a Jordan block in exact arithmetic)
//! cannot be separated: `Singular`.
//!
//! **Slowest.** Smallest natural frequency first: `|λ|` (continuous) or
//! `|ln λ|` (discrete, the natural frequency per sample of `z = e^{s·dt}`;
//! `λ = 0` is infinitely fast). **Band** `[lo, hi]`: the modes whose natural
//! frequency (the same quantity) lies in the closed interval.
//!
//! | here | counterpart |
//! | --- | --- |
//! | [`modal_truncation`] | MATLAB `modalsep` / `balred` modal option (`reducespec(sys, "modal")`), MORLAB `ml_ct_mt` / `ml_dt_mt`, Varga's modal reduction (Varga 1995, "Enhanced modal approach for model reduction"); SLICOT `TB01KD` for the split |
//! | [`modal_residue_norms`] | residues from the complete block diagonalization (Bavely–Stewart 1979), in place of LAPACK `dtrevc` eigenvectors |

use crate::error::{require_system, GramianError, Result};
use crate::linalg::schur::blocks::{blocks, eigenvalues, Block};
use crate::linalg::schur::real_schur;
use crate::linalg::schur::reorder::reorder_real_par;
use crate::linalg::sylvester::solve_triangular_sylvester_real;
use crate::mor::decompose::coupling;
use crate::systems::equilibrate::{equilibrate, Scope};
use faer::linalg::matmul::matmul;
use faer::prelude::{Reborrow, ReborrowMut};
use faer::{c64, Accum, Mat, MatMut, MatRef, Par};

/// Which modes to keep.
#[derive(Debug, Clone, PartialEq)]
pub enum Select {
    /// The `order` states of the largest dominance measure.
    Dominance,
    /// The `order` states of the smallest natural frequency.
    Slowest,
    /// The modes with natural frequency in `[lo, hi]` (discrete: per sample).
    Band(f64, f64),
    /// A mask over the poles in Schur diagonal order (`StateSpace.poles()`).
    Mask(Vec<bool>),
}

/// Result of [`modal_truncation`].
#[derive(Debug, Clone)]
pub struct Modal {
    /// Reduced `(A_r, B_r, C_r, D_r)`; `A_r` is in real Schur form.
    pub a: Mat<f64>,
    pub b: Mat<f64>,
    pub c: Mat<f64>,
    pub d: Mat<f64>,
    /// `T` (n×r) and `Ti` (r×n): `A_r = Ti A T`, `B_r = Ti B`, `C_r = C T`.
    pub t: Mat<f64>,
    pub ti: Mat<f64>,
    /// All poles in Schur diagonal order (the order of `StateSpace.poles()`).
    pub poles: Vec<c64>,
    /// Which poles are kept (same order).
    pub kept: Vec<bool>,
    /// The selection measure of each pole (same order): the dominance measure,
    /// or the natural frequency for `Slowest` / `Band` / `Mask`.
    pub measures: Vec<f64>,
    /// `‖Y‖_F` of the kept/discarded split.
    pub y_norm: f64,
    /// Bound on `cond₂(W)`, `W = [I Y; 0 I]` (1 when a part is empty).
    pub cond: f64,
    /// Separation estimate of the split's Sylvester equation (1 when a part is empty).
    pub rcond: f64,
    /// Largest `‖Y‖_F` of the complete block diagonalization, or eigenvector
    /// condition of a 2×2 block (dominance only, else 0).
    pub modal_coupling: f64,
}

/// Natural frequency of a pole: `|λ|` (continuous) or `|ln λ|` (discrete).
fn natural_frequency(lam: c64, discrete: bool) -> f64 {
    if discrete {
        let r = lam.norm();
        if r == 0.0 {
            f64::INFINITY
        } else {
            r.ln().hypot(lam.im.atan2(lam.re))
        }
    } else {
        lam.norm()
    }
}

/// Dominance `‖R‖₂ / dist(λ, boundary)`; 0 for a zero residue, `+∞` on the boundary.
fn dominance(residue: f64, lam: c64, discrete: bool) -> f64 {
    if residue == 0.0 {
        return 0.0;
    }
    let dist = if discrete {
        (1.0 - lam.norm()).abs()
    } else {
        lam.re.abs()
    };
    residue / dist
}

fn fmt(z: c64) -> String {
    if z.im == 0.0 {
        format!("{:.6e}", z.re)
    } else {
        format!("{:.6e}{:+.6e}i", z.re, z.im)
    }
}

fn mul(a: MatRef<'_, f64>, b: MatRef<'_, f64>, par: Par) -> Mat<f64> {
    let mut out = Mat::<f64>::zeros(a.nrows(), b.ncols());
    matmul(out.as_mut(), Accum::Replace, a, b, 1.0, par);
    out
}

/// `‖R‖₂` of the residue of every diagonal block of the quasi-triangular `t`
/// (standardized 2×2 blocks) for the system `(t, b, c)`, one value per block,
/// and the largest coupling norm met (including, for a 2×2 block, the condition
/// `√(max(|β|,|γ|)/min(|β|,|γ|))` of its complex eigenvector basis, large for a
/// nearly defective pair split by rounding into `λ ± iδ`); see the module docs. `c` (p×n) and `b`
/// (n×m) are overwritten by their modal counterparts.
pub fn modal_residue_norms(
    t: MatRef<'_, f64>,
    mut b: MatMut<'_, f64>,
    mut c: MatMut<'_, f64>,
    par: Par,
) -> Result<(Vec<f64>, f64)> {
    let list = blocks(t);
    let scale = t.norm_l2();
    let mut worst = 0.0f64;
    diagonalize(t, b.as_mut(), c.as_mut(), &list, 0, scale, par, &mut worst)?;
    let norms = list
        .iter()
        .map(|blk| -> f64 {
            let k = blk.start;
            if blk.size == 1 {
                return c.as_ref().col(k).norm_l2() * b.as_ref().row(k).norm_l2();
            }
            let (beta, gamma) = (t[(k, k + 1)], t[(k + 1, k)]);
            let omega = (-beta * gamma).abs().sqrt();
            // cond₂ of the eigenvector basis [v, v̄] of the block.
            let (big, small) = (beta.abs().max(gamma.abs()), beta.abs().min(gamma.abs()));
            worst = worst.max((big / small).sqrt());
            // ‖β c₀ + iω c₁‖ and ‖γ b₀ + iω b₁‖.
            let cv = (0..c.nrows())
                .map(|i| (beta * c[(i, k)]).hypot(omega * c[(i, k + 1)]).powi(2))
                .sum::<f64>()
                .sqrt();
            let wb = (0..b.ncols())
                .map(|j| (gamma * b[(k, j)]).hypot(omega * b[(k + 1, j)]).powi(2))
                .sum::<f64>()
                .sqrt();
            cv * wb / (2.0 * (beta * gamma).abs())
        })
        .collect();
    Ok((norms, worst))
}

/// One divide-and-conquer step of the complete block diagonalization of the
/// diagonal blocks `list` (positions relative to the whole `T`, `offset` the
/// first row of the current submatrix `t`).
#[allow(clippy::too_many_arguments)]
fn diagonalize(
    t: MatRef<'_, f64>,
    mut b: MatMut<'_, f64>,
    mut c: MatMut<'_, f64>,
    list: &[Block],
    offset: usize,
    scale: f64,
    par: Par,
    worst: &mut f64,
) -> Result<()> {
    if list.len() < 2 {
        return Ok(());
    }
    let mid = list.len() / 2;
    let n = t.nrows();
    let k = list[mid].start - offset;
    let u = n - k;
    let describe = |x: c64, w: c64| {
        format!(
            "A has two numerically equal poles ({} and {}): the modes cannot be separated \
             for their dominance measures (a defective or repeated eigenvalue); use \
             select='slowest', a band or a mask that keeps or discards them together",
            fmt(x),
            fmt(w)
        )
    };
    let (y, _) = coupling(
        scale,
        t.submatrix(0, 0, k, k),
        t.submatrix(k, k, u, u),
        t.submatrix(0, k, k, u),
        par,
        &describe,
    )?;
    *worst = worst.max(y.norm_l2());
    {
        let (c1, c2) = c.rb_mut().split_at_col_mut(k);
        matmul(c2, Accum::Add, c1.rb(), y.as_ref(), 1.0, par);
    }
    {
        let (b1, b2) = b.rb_mut().split_at_row_mut(k);
        matmul(b1, Accum::Add, y.as_ref(), b2.rb(), -1.0, par);
    }
    let (b1, b2) = b.split_at_row_mut(k);
    let (c1, c2) = c.split_at_col_mut(k);
    diagonalize(
        t.submatrix(0, 0, k, k),
        b1,
        c1,
        &list[..mid],
        offset,
        scale,
        par,
        worst,
    )?;
    diagonalize(
        t.submatrix(k, k, u, u),
        b2,
        c2,
        &list[mid..],
        offset + k,
        scale,
        par,
        worst,
    )
}

/// The blocks chosen by ranking: walk the blocks in the order `rank` and take
/// them while they fit into `order` states; a complex pair that would be split
/// is an error.
fn take_ranked(list: &[Block], rank: &[usize], order: usize, poles: &[c64]) -> Result<Vec<bool>> {
    let n = poles.len();
    let mut kept = vec![false; n];
    let mut taken = 0;
    for &i in rank {
        if taken == order {
            break;
        }
        let blk = list[i];
        if taken + blk.size > order {
            return Err(GramianError::InvalidInput(format!(
                "order {order} would split the complex pair {} (a complex-conjugate pair \
                 stays whole in modal truncation): use order {} or {}",
                fmt(poles[blk.start]),
                order - 1,
                order + 1
            )));
        }
        for x in &mut kept[blk.start..blk.start + blk.size] {
            *x = true;
        }
        taken += blk.size;
    }
    Ok(kept)
}

/// Modal truncation of `(A, B, C, D)`; see the module docs.
///
/// `order`: the number of kept states; required for `Dominance` and `Slowest`,
/// optional for `Band` and `Mask` (then it must equal the number selected).
/// Unstable poles are allowed.
///
/// Errors: `InvalidInput` for shapes, non-finite entries, an order out of range,
/// a split complex pair, a bad mask or band, an order that does not match the
/// selection, or (`match_dc`) a discarded pole at `0` (continuous) / `1`
/// (discrete); `Singular` when a kept and a discarded pole are numerically
/// equal, or (dominance) two poles are; Schur/reordering failures are passed on.
#[allow(clippy::too_many_arguments)]
pub fn modal_truncation(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    c: MatRef<'_, f64>,
    d: MatRef<'_, f64>,
    order: Option<usize>,
    select: &Select,
    match_dc: bool,
    discrete: bool,
    par: Par,
) -> Result<Modal> {
    let (n, m, _) = require_system(a, b, c, d)?;
    for (x, name) in [(a, "A"), (b, "B"), (c, "C"), (d, "D")] {
        if !x.is_all_finite() {
            return Err(GramianError::InvalidInput(format!(
                "{name} has non-finite entries"
            )));
        }
    }
    if let Some(r) = order {
        if r > n {
            return Err(GramianError::InvalidInput(format!(
                "order must be between 0 and n = {n}, got {r}"
            )));
        }
    }
    let eq = equilibrate(a, b, c, Scope::StateMatrix)?;
    let (mut t, mut z) = real_schur(eq.a.as_ref(), par)?;
    let poles = eigenvalues(t.as_ref());
    let list = blocks(t.as_ref());
    let freq: Vec<f64> = poles
        .iter()
        .map(|&l| natural_frequency(l, discrete))
        .collect();

    let mut modal_coupling = 0.0;
    let (kept, measures) = match select {
        Select::Dominance | Select::Slowest => {
            let Some(r) = order else {
                return Err(GramianError::InvalidInput(
                    "order is required for select='dominance' and 'slowest'".into(),
                ));
            };
            let key: Vec<f64> = if *select == Select::Dominance {
                let mut bt = mul(z.transpose(), eq.b.as_ref(), par);
                let mut ct = mul(eq.c.as_ref(), z.as_ref(), par);
                let (norms, worst) =
                    modal_residue_norms(t.as_ref(), bt.as_mut(), ct.as_mut(), par)?;
                modal_coupling = worst;
                let mut per_pole = vec![0.0; n];
                for (blk, &nr) in list.iter().zip(&norms) {
                    let mu = dominance(nr, poles[blk.start], discrete);
                    for x in &mut per_pole[blk.start..blk.start + blk.size] {
                        *x = mu;
                    }
                }
                per_pole
            } else {
                freq.clone()
            };
            let mut rank: Vec<usize> = (0..list.len()).collect();
            // Stable sorts: ties keep the Schur order.
            if *select == Select::Dominance {
                rank.sort_by(|&i, &j| key[list[j].start].total_cmp(&key[list[i].start]));
            } else {
                rank.sort_by(|&i, &j| key[list[i].start].total_cmp(&key[list[j].start]));
            }
            (take_ranked(&list, &rank, r, &poles)?, key)
        }
        Select::Band(lo, hi) => {
            if !(lo.is_finite() && *lo >= 0.0 && hi > lo) {
                return Err(GramianError::InvalidInput(format!(
                    "the frequency band (w_lo, w_hi) needs 0 <= w_lo < w_hi (w_hi may be \
                     inf), got ({lo}, {hi})"
                )));
            }
            let kept: Vec<bool> = freq.iter().map(|&f| *lo <= f && f <= *hi).collect();
            if !kept.iter().any(|&k| k) {
                return Err(GramianError::InvalidInput(format!(
                    "no pole has its natural frequency in the band [{lo}, {hi}]"
                )));
            }
            (kept, freq.clone())
        }
        Select::Mask(mask) => {
            if mask.len() != n {
                return Err(GramianError::InvalidInput(format!(
                    "the mask must have one entry per pole (n = {n}, in the order of \
                     sys.poles()), got {}",
                    mask.len()
                )));
            }
            for blk in &list {
                if blk.size == 2 && mask[blk.start] != mask[blk.start + 1] {
                    return Err(GramianError::InvalidInput(format!(
                        "the mask must select both members of the complex pair {} ± {}i \
                         (positions {} and {} of sys.poles()) or neither",
                        poles[blk.start].re,
                        poles[blk.start].im.abs(),
                        blk.start,
                        blk.start + 1
                    )));
                }
            }
            (mask.clone(), freq.clone())
        }
    };
    let r = kept.iter().filter(|&&k| k).count();
    if let Some(o) = order {
        if o != r {
            return Err(GramianError::InvalidInput(format!(
                "order = {o} but the selection keeps {r} states: pass order={r} or None"
            )));
        }
    }

    // Kept poles to the top, then the split.
    let k = reorder_real_par(t.as_mut(), z.as_mut(), &kept, par)?;
    debug_assert_eq!(k, r);
    let u = n - k;
    let (mut y, mut rcond) = (Mat::<f64>::zeros(k, u), 1.0);
    if k > 0 && u > 0 {
        let describe = |x: c64, w: c64| {
            format!(
                "a kept pole ({}) and a discarded pole ({}) are numerically equal: they \
                 cannot be decoupled; keep or discard both",
                fmt(x),
                fmt(w)
            )
        };
        (y, rcond) = coupling(
            t.as_ref().norm_l2(),
            t.as_ref().submatrix(0, 0, k, k),
            t.as_ref().submatrix(k, k, u, u),
            t.as_ref().submatrix(0, k, k, u),
            par,
            &describe,
        )?;
    }
    let y_norm = y.norm_l2();
    let cond = if k > 0 && u > 0 {
        let s = (y_norm + (y_norm * y_norm + 4.0).sqrt()) / 2.0;
        s * s
    } else {
        1.0
    };

    // T = D Z₁, Ti = (Z₁ᵀ − Y Z₂ᵀ) D⁻¹.
    let dsc = &eq.d;
    let (z1, z2) = (z.as_ref().subcols(0, k), z.as_ref().subcols(k, u));
    let mut ti_bal = z1.transpose().to_owned();
    matmul(
        ti_bal.as_mut(),
        Accum::Add,
        y.as_ref(),
        z2.transpose(),
        -1.0,
        par,
    );
    let ar = t.as_ref().submatrix(0, 0, k, k).to_owned();
    let br = mul(ti_bal.as_ref(), eq.b.as_ref(), par);
    let cr = mul(eq.c.as_ref(), z1, par);
    let mut dr = d.to_owned();
    if match_dc && u > 0 {
        // Discarded part: (T22, Z₂ᵀ B̃, C̃ (Z₁ Y + Z₂)).
        let b2 = mul(z2.transpose(), eq.b.as_ref(), par);
        let mut s2 = z2.to_owned();
        matmul(s2.as_mut(), Accum::Add, z1, y.as_ref(), 1.0, par);
        let c2 = mul(eq.c.as_ref(), s2.as_ref(), par);
        // X = (T22 − σ I)⁻¹ B₂ by the quasi-triangular solve T22' X + X 0 = B₂.
        let sigma = if discrete { 1.0 } else { 0.0 };
        let mut t22 = t.as_ref().submatrix(k, k, u, u).to_owned();
        for i in 0..u {
            t22[(i, i)] -= sigma;
        }
        let mut x = b2;
        let zero = Mat::<f64>::zeros(m, m);
        solve_triangular_sylvester_real(t22.as_ref(), zero.as_ref(), x.as_mut(), par).map_err(
            |_| {
                GramianError::InvalidInput(format!(
                    "match_dc=True needs the discarded modes to have no pole at {} (their \
                     DC gain is infinite): keep that pole or use match_dc=False",
                    if discrete { "z = 1" } else { "s = 0" }
                ))
            },
        )?;
        matmul(dr.as_mut(), Accum::Add, c2.as_ref(), x.as_ref(), -1.0, par);
    }
    let tm = Mat::from_fn(n, k, |i, j| dsc[i] * z1[(i, j)]);
    let ti = Mat::from_fn(k, n, |i, j| ti_bal[(i, j)] / dsc[j]);
    Ok(Modal {
        a: ar,
        b: br,
        c: cr,
        d: dr,
        t: tm,
        ti,
        poles,
        kept,
        measures,
        y_norm,
        cond,
        rcond,
        modal_coupling,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::rngs::StdRng;
    use rand::{Rng, SeedableRng};
    use rand_distr::StandardNormal;

    fn random(rows: usize, cols: usize, rng: &mut StdRng) -> Mat<f64> {
        Mat::from_fn(rows, cols, |_, _| rng.sample(StandardNormal))
    }

    /// `(A, B, C)` with poles `re` and pairs `σ ± iω`, behind a random similarity.
    fn system(re: &[f64], pairs: &[(f64, f64)], rng: &mut StdRng) -> (Mat<f64>, Mat<f64>) {
        let n = re.len() + 2 * pairs.len();
        let mut dm = Mat::<f64>::zeros(n, n);
        for (i, &l) in re.iter().enumerate() {
            dm[(i, i)] = l;
        }
        for (j, &(s, w)) in pairs.iter().enumerate() {
            let k = re.len() + 2 * j;
            dm[(k, k)] = s;
            dm[(k + 1, k + 1)] = s;
            dm[(k, k + 1)] = w;
            dm[(k + 1, k)] = -w;
        }
        let v = random(n, n, rng);
        let vi = faer::linalg::solvers::DenseSolveCore::inverse(&v.partial_piv_lu());
        (
            mul(
                mul(v.as_ref(), dm.as_ref(), Par::Seq).as_ref(),
                vi.as_ref(),
                Par::Seq,
            ),
            v,
        )
    }

    #[test]
    fn residues_of_a_modal_system() {
        // Modal form given directly: residues are ‖c_i‖‖b_i‖ for real poles.
        let mut rng = StdRng::seed_from_u64(3);
        let (a, _) = system(&[-1.0, -3.0, -0.5], &[(-0.2, 4.0), (-1.0, 1.0)], &mut rng);
        let (b, c) = (random(7, 2, &mut rng), random(3, 7, &mut rng));
        let d = Mat::<f64>::zeros(3, 2);
        let full = modal_truncation(
            a.as_ref(),
            b.as_ref(),
            c.as_ref(),
            d.as_ref(),
            Some(7),
            &Select::Dominance,
            false,
            false,
            Par::Seq,
        )
        .unwrap();
        assert!(full.kept.iter().all(|&k| k));
        assert!(full.measures.iter().all(|x| x.is_finite() && *x > 0.0));
        // Keeping the two slowest states.
        let one = modal_truncation(
            a.as_ref(),
            b.as_ref(),
            c.as_ref(),
            d.as_ref(),
            Some(2),
            &Select::Slowest,
            false,
            false,
            Par::Seq,
        );
        // The slowest mode is -0.5 (|λ| = 0.5), then -1 (|λ| = 1) before |−1±i| = √2.
        let one = one.unwrap();
        let mut kept: Vec<f64> = eigenvalues(one.a.as_ref()).iter().map(|l| l.re).collect();
        kept.sort_by(f64::total_cmp);
        assert!((kept[0] + 1.0).abs() < 1e-10 && (kept[1] + 0.5).abs() < 1e-10);
        // Ti A T = A_r, Ti T = I.
        let tat = mul(
            mul(one.ti.as_ref(), a.as_ref(), Par::Seq).as_ref(),
            one.t.as_ref(),
            Par::Seq,
        );
        assert!((tat.as_ref() - one.a.as_ref()).norm_l2() < 1e-10);
        let tt = mul(one.ti.as_ref(), one.t.as_ref(), Par::Seq);
        assert!((tt.as_ref() - Mat::<f64>::identity(2, 2)).norm_l2() < 1e-10);
    }

    #[test]
    fn split_pair_and_bad_mask_are_errors() {
        let mut rng = StdRng::seed_from_u64(5);
        let (a, _) = system(&[-1.0], &[(-0.1, 2.0)], &mut rng);
        let (b, c) = (random(3, 1, &mut rng), random(1, 3, &mut rng));
        let d = Mat::<f64>::zeros(1, 1);
        let run = |order: Option<usize>, sel: Select| {
            modal_truncation(
                a.as_ref(),
                b.as_ref(),
                c.as_ref(),
                d.as_ref(),
                order,
                &sel,
                false,
                false,
                Par::Seq,
            )
        };
        // The pair −0.1 ± 2i dominates (|Re λ| small): order 1 would split it.
        let err = run(Some(1), Select::Dominance).unwrap_err().to_string();
        assert!(err.contains("split the complex pair"), "{err}");
        let err = run(None, Select::Mask(vec![true, false]))
            .unwrap_err()
            .to_string();
        assert!(err.contains("one entry per pole"), "{err}");
        assert!(run(None, Select::Band(2.0, 1.0)).is_err());
        assert!(run(None, Select::Band(10.0, 20.0)).is_err());
        let ok = run(None, Select::Band(1.5, 3.0)).unwrap();
        assert_eq!(ok.a.nrows(), 2);
    }

    #[test]
    fn match_dc_keeps_the_dc_gain() {
        let mut rng = StdRng::seed_from_u64(8);
        let (a, _) = system(&[-1.0, -2.0, -5.0], &[(-0.3, 1.0)], &mut rng);
        let (b, c) = (random(5, 2, &mut rng), random(2, 5, &mut rng));
        let d = random(2, 2, &mut rng);
        let dc =
            |a: MatRef<'_, f64>, b: MatRef<'_, f64>, c: MatRef<'_, f64>, d: MatRef<'_, f64>| {
                let x = a.partial_piv_lu().solve(b);
                d - mul(c, x.as_ref(), Par::Seq)
            };
        let red = modal_truncation(
            a.as_ref(),
            b.as_ref(),
            c.as_ref(),
            d.as_ref(),
            Some(3), // −1 and the pair −0.3 ± i (|λ| ≈ 1.04); 2 would split the pair
            &Select::Slowest,
            true,
            false,
            Par::Seq,
        )
        .unwrap();
        let g0 = dc(a.as_ref(), b.as_ref(), c.as_ref(), d.as_ref());
        let gr0 = dc(
            red.a.as_ref(),
            red.b.as_ref(),
            red.c.as_ref(),
            red.d.as_ref(),
        );
        assert!((g0.as_ref() - gr0.as_ref()).norm_l2() < 1e-10 * g0.norm_l2());
    }

    use faer::linalg::solvers::Solve;
}
