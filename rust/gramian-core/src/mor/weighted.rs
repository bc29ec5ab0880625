//! Frequency-weighted balanced truncation (Enns, paper 002, ch. III, Table III.1)
//! and its stability-guaranteeing variants.
//!
//! The plant `G = (A, B, C, D)` (stable, n states) is weighted by an input weight
//! `W_i = (A_w, B_w, C_w, D_w)` (feeding `G`'s inputs) and an output weight
//! `W_o = (A_v, B_v, C_v, D_v)` (fed by `G`'s outputs). The cascade `G W_i` has
//!
//! ```text
//! Ā = [A  B C_w; 0  A_w],   B̄ = [B D_w; B_w],
//! ```
//!
//! and its controllability Gramian `P̄ = [P11 P12; P12ᵀ P22]` is found block by
//! block (never as one dense `(n + n_w)` equation), continuous time:
//!
//! ```text
//! A_w P22 + P22 A_wᵀ + B_w B_wᵀ = 0                         (weight, small)
//! A P12 + P12 A_wᵀ + B (C_w P22 + D_w B_wᵀ) = 0              (Sylvester, coupling)
//! A P11 + P11 Aᵀ + X = 0,   X = B C_w P12ᵀ + P12 C_wᵀ Bᵀ + B D_w D_wᵀ Bᵀ
//! ```
//!
//! and discrete time (Stein equations `P̄ = Ā P̄ Āᵀ + B̄ B̄ᵀ`):
//!
//! ```text
//! P22 − A_w P22 A_wᵀ = B_w B_wᵀ
//! P12 − A P12 A_wᵀ = B (C_w P22 A_wᵀ + D_w B_wᵀ)
//! P11 − A P11 Aᵀ = X,   X = B C_w P12ᵀ Aᵀ + A P12 C_wᵀ Bᵀ + B (C_w P22 C_wᵀ + D_w D_wᵀ) Bᵀ.
//! ```
//!
//! The weighted observability Gramian `Q` is the same construction for the dual
//! `(Aᵀ, Cᵀ)` with the dual weight `(A_vᵀ, C_vᵀ, B_vᵀ, D_vᵀ)` (the cascade
//! `W_o G`). Without a weight on a side, `X = B Bᵀ` (resp. `Cᵀ C`).
//!
//! The right-hand side `X` decides the variant:
//! * [`Variant::Enns`]: `P = P11` (a block of a true Gramian, so PSD); the reduced
//!   model may be unstable when both weights are present.
//! * [`Variant::Enhanced`]: `X` is replaced by its positive semidefinite part
//!   `X₊ = U max(Λ, 0) Uᵀ` (SLICOT `AB09ID`, `JOBC = JOBO = 'E'`, Varga–Anderson):
//!   `P ≥ P11` solves a Lyapunov equation with a PSD right-hand side, so the
//!   truncated model is stable.
//! * [`Variant::Wsl`]: `X` is replaced by `|X| = U |Λ| Uᵀ` (Wang–Sreeram–Liu 1999):
//!   with `|X| = B̃ B̃ᵀ`, `B = B̃ K` (and `|Y| = C̃ᵀ C̃`, `C = L C̃`) the model is stable
//!   and `‖W_o (G − G_r) W_i‖∞ ≤ 2 ‖W_o L‖∞ ‖K W_i‖∞ Σ_{j>r} σ_j`.
//!
//! Everything runs in the Schur basis of `A = Z T Zᵀ` (one Schur form): the
//! weight's block on the weight's own Schur form, the coupling block by the
//! triangular Sylvester/Stein kernels; the observability side uses the flipped
//! form `J Tᵀ J` (upper quasi-triangular, `J` the reversal), as in
//! [`crate::linalg::hammarling`]. The Gramians enter the balancing SVD as
//! factors, never as matrices (that keeps the small weighted singular values
//! accurate): Enns' block is the leading n rows of the Hammarling factor of the
//! whole cascade Gramian in the Schur basis `diag(Z, Z_w)`, where the cascade
//! matrix `[T  Zᵀ B C_w Z_w; 0  T_w]` is quasi-triangular (one triangular
//! recursion of order `n + n_w`: no pseudo-inverse of `P22`, which loses digits
//! when the weight's Gramian is ill-conditioned); the modified variants' `X₊`,
//! `|X|` are factored from the low-rank form `X = G Φ Gᵀ` (`G` with `m + n_w`
//! columns) and their Lyapunov factors come from [`gramian_factors_schur`]
//! (Hammarling) on the one Schur form; the
//! square-root projection is that of [`Balancer::from_factors_in_basis`].
//! [`weighted_gramian`] returns one side's Enns block `P11` (`Q11`) as a matrix
//! (for Enns' plant reduction, [`crate::mor::plant`]).
//!
//! **Level-3 route** ([`weighted_balancer_schur`] with [`GramianSolver`], Enns'
//! variant only). The full cascade `u → W_i → G → W_o` ([`series`], states
//! `[x_w; x; x_v]`) has the block lower triangular
//!
//! ```text
//! Â = [A_w 0 0; B C_w  A  0; B_v D C_w  B_v C  A_v],  B̂ = [B_w; B D_w; B_v D D_w],
//! Ĉ = [D_v D C_w  D_v C  C_v]
//! ```
//!
//! so its controllability Gramian's leading `(x_w, x)` block is the Gramian `P̄`
//! of `G W_i` (those states do not see `x_v`) and its observability Gramian's
//! trailing `(x, x_v)` block is that of `W_o G` (`Âᵀ` is upper triangular). ONE
//! certified dual sign iteration (squared Smith in discrete time) on `Â`,
//! [`crate::mor::route::gramian_factors`] with [`GramianSolver::Sign`], gives
//! factors `P̂ = R Rᵀ`, `Q̂ = L Lᵀ`; the `x` rows of `R` and `L` factor `P11` and
//! `Q11` exactly (up to the certified residual), and enter the balancing SVD
//! as they are (low rank, basis `Z = I`). The certification and its thresholds
//! are the route's ([`crate::mor::route`]); [`GramianSolver::Auto`] tries this
//! route when the cascade has at least [`SIGN_MIN_ORDER`] (discrete:
//! [`SMITH_MIN_ORDER`]) states, the weights are small enough for it to be the
//! cheaper route ([`SIGN_COST_RATIO`]) and no weight's Schur form is given (with a given
//! form, as for the compensator's closed loop, the Schur path's main cost is
//! paid already), and falls back to the Schur path on any failure, keeping the
//! reason in [`GramianRoute::fallback`]. The enhanced and WSL variants modify
//! the right-hand side `X` built from `P12`, `P22` before a second Lyapunov
//! solve: they stay on the Schur path (a forced `Sign` is refused for them).
//!
//! | here | paper / SLICOT |
//! | --- | --- |
//! | [`weighted_gramian`] | Enns (1984), paper 002 Table III.1 (one side); `AB09IY` (`JOBC`/`JOBO = 'S'`), the matrix instead of its factor |
//! | [`Variant::Enns`] | Enns (1984), paper 002 Table III.1; `AB09ID` (`JOBC = JOBO = 'S'`, `ALPHAC = ALPHAO = 0`) |
//! | [`Variant::Enhanced`] | Varga–Anderson (2003); `AB09ID` (`JOBC = JOBO = 'E'`), `AB09IY` |
//! | [`Variant::Wsl`] | Wang, Sreeram & Liu, IEEE TAC 44 (1999) |
//! | [`weighted_balancer`] + [`Balancer::truncate`] | `AB09ID` (`JOB = 'B'`) |
//! | [`weighted_balancer_schur`] | the same with a weight's Schur form given (`SB16AD`'s closed-loop weight, computed once by [`crate::mor::compensator`]) |
//! | level-3 route (`level3_factors`) | the cascade realizations of Enns Table III.1, their Gramians by the dual sign iteration of Benner, Quintana-Ortí, Quintana-Ortí 2000 |

use crate::error::{require_shape, require_square, require_system, GramianError, Result};
use crate::linalg::hammarling::gramian_factors_schur;
use crate::linalg::lyapunov::{
    solve_triangular_discrete_lyapunov_real, solve_triangular_lyapunov_real,
};
use crate::linalg::schur::blocks::eigenvalues;
use crate::linalg::schur::blocks::is_quasi_triangular;
use crate::linalg::schur::real_schur;
use crate::linalg::sylvester::{
    back_transform, solve_triangular_stein_real, solve_triangular_sylvester_real, Product,
};
use crate::mor::balance::Balancer;
use crate::mor::route::{
    gramian_factors, GramianMethod, GramianRoute, GramianSolver, SIGN_MIN_ORDER, SMITH_MIN_ORDER,
};
use crate::systems::interconnect::{series, System};
use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, MatRef, Par};

/// [`GramianSolver::Auto`] tries the level-3 route only when
/// `SIGN_COST_RATIO · N³ ≤ n³ + n_w³ + n_v³` (`N = n + n_w + n_v` the cascade
/// order): the route's measured cost on the cascade, about 0.65 of one Schur
/// form of its order ([`crate::mor::route`], n = 400), must stay below the
/// Schur forms of the plant and the weights that the Schur path computes. A
/// large weight fails it: the compensator's n = 200 controller with its
/// 400-state closed loop took 0.49–1.0 s by the sign route against 0.26–0.36 s
/// by the Schur path (2-core AMD EPYC, AVX2, one thread, under load).
pub const SIGN_COST_RATIO: f64 = 0.65;

/// A frequency weight `(A, B, C, D)` (stable, proper): a [`System`] whose
/// fields may be filled directly (the checks are [`weighted_balancer`]'s and
/// [`weighted_gramian`]'s).
pub type Weight<'a> = System<'a>;

/// The side of the plant a weight sits on (see [`weighted_gramian`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WeightSide {
    /// `G W_i`: the weight feeds the plant's inputs (controllability Gramian).
    Input,
    /// `W_o G`: the weight is fed by the plant's outputs (observability Gramian).
    Output,
}

/// The choice of weighted Gramians (see the module documentation).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variant {
    /// Leading blocks of the cascade Gramians (Enns).
    Enns,
    /// Right-hand sides replaced by their PSD parts (Varga–Anderson, `AB09ID` 'E').
    Enhanced,
    /// Right-hand sides replaced by their absolute values (Wang–Sreeram–Liu).
    Wsl,
}

/// The balancing data of the weighted Gramians and the variant's by-products.
pub struct WeightedBalancer {
    /// Square-root balancing data of `(A, B, C, D)` with the weighted `P`, `Q`.
    pub balancer: Balancer,
    /// [`Variant::Wsl`]: `K` with `B = B̃ K` (`|X| = B̃ B̃ᵀ`); `None` for the other
    /// variants or when `B` is not in the range of `B̃`.
    pub k: Option<Mat<f64>>,
    /// [`Variant::Wsl`]: `L` with `C = L C̃` (`|Y| = C̃ᵀ C̃`), as `k`.
    pub l: Option<Mat<f64>>,
    /// For the modified variants with a weight on that side: the smallest
    /// eigenvalue of the right-hand side `X` (controllability, index 0) and `Y`
    /// (observability, index 1) relative to their largest magnitude (negative:
    /// `X` indefinite, modified); 0 elsewhere.
    pub rhs_min_eig: [f64; 2],
}

/// `alpha · x y` (a new matrix).
fn mul(x: MatRef<'_, f64>, y: MatRef<'_, f64>, alpha: f64, par: Par) -> Mat<f64> {
    let mut out = Mat::<f64>::zeros(x.nrows(), y.ncols());
    matmul(out.as_mut(), Accum::Replace, x, y, alpha, par);
    out
}

/// Fails with `NotStable` unless the eigenvalues of the quasi-triangular `t` are
/// in the open left half plane (continuous) or the open unit disk (discrete).
fn require_stable(t: MatRef<'_, f64>, discrete: bool, what: &str) -> Result<()> {
    for ev in eigenvalues(t) {
        let stable = if discrete {
            ev.norm() < 1.0
        } else {
            ev.re < 0.0
        };
        if !stable {
            let region = if discrete {
                "inside the unit circle"
            } else {
                "in the open left half plane"
            };
            return Err(GramianError::NotStable(format!(
                "{what} must be stable (all poles {region}), it has the pole {}{:+}j",
                ev.re, ev.im
            )));
        }
    }
    Ok(())
}

/// A real Schur form `(T, Z)` of a weight's `A = Z T Zᵀ`, given by a caller that
/// has it already (the closed-loop weighting of [`crate::mor::compensator`]).
pub type SchurForm<'a> = (MatRef<'a, f64>, MatRef<'a, f64>);

/// `InvalidInput` unless `(t, z)` is a real Schur form of `a` (`what` names it):
/// shapes, `t` quasi-triangular, and on a fixed probe vector `x`,
/// `‖A Z x − Z T x‖ ≤ c n ε ‖A‖_F ‖x‖` and `‖Zᵀ Z x − x‖ ≤ c n ε ‖x‖` (`c = 100`):
/// `O(n²)`, a guard against a form of another matrix, not a proof.
pub fn require_schur_form(a: MatRef<'_, f64>, (t, z): SchurForm<'_>, what: &str) -> Result<()> {
    let n = a.nrows();
    require_shape(t, n, n, &format!("the Schur form T of {what}"))?;
    require_shape(z, n, n, &format!("the Schur vectors Z of {what}"))?;
    let bad = |msg: &str| {
        Err(GramianError::InvalidInput(format!(
            "the given Schur form of {what} is not one: {msg}"
        )))
    };
    if !t.is_all_finite() || !z.is_all_finite() || !is_quasi_triangular(t) {
        return bad("T must be finite and quasi-upper-triangular");
    }
    let x = Mat::from_fn(n, 1, |i, _| 1.0 + ((i * 7919) % 13) as f64 / 13.0);
    let zx = mul(z, x.as_ref(), 1.0, Par::Seq);
    let tx = mul(t, x.as_ref(), 1.0, Par::Seq);
    let mut r = mul(a, zx.as_ref(), 1.0, Par::Seq);
    matmul(r.as_mut(), Accum::Add, z, tx.as_ref(), -1.0, Par::Seq);
    let mut o = mul(z.transpose(), zx.as_ref(), 1.0, Par::Seq);
    o -= &x;
    let tol = 100.0 * (n.max(1) as f64) * f64::EPSILON * x.norm_l2();
    if r.norm_l2() > tol * a.norm_l2() {
        return bad("A Z ≠ Z T");
    }
    if o.norm_l2() > tol {
        return bad("Z is not orthogonal");
    }
    Ok(())
}

/// The dual form: `Aᵀ = (Z J) (J Tᵀ J) (Z J)ᵀ` (`J` the reversal), the Schur form
/// of the [`dual`] weight's `A`.
fn dual_schur((t, z): SchurForm<'_>) -> (Mat<f64>, Mat<f64>) {
    let n = t.nrows();
    (
        Mat::from_fn(n, n, |i, j| t[(n - 1 - j, n - 1 - i)]),
        Mat::from_fn(n, n, |i, j| z[(i, n - 1 - j)]),
    )
}

/// The weight's Gramian block `P22` and the coupling block `P12` (Schur basis of
/// the plant, `t`, `bh = Zᵀ B`) of the cascade `G W` (module documentation), on
/// the weight's given Schur form or one computed here.
fn coupling(
    t: MatRef<'_, f64>,
    bh: MatRef<'_, f64>,
    w: Weight<'_>,
    schur: Option<SchurForm<'_>>,
    discrete: bool,
    par: Par,
) -> Result<(Mat<f64>, Mat<f64>)> {
    let (tw, zw) = match schur {
        Some((tw, zw)) => (tw.to_owned(), zw.to_owned()),
        None => real_schur(w.a, par)?,
    };
    require_stable(tw.as_ref(), discrete, "the weight")?;
    // P22 = Z_w Y22 Z_wᵀ: T_w Y22 + Y22 T_wᵀ = −B̂_w B̂_wᵀ (continuous) or
    // Y22 − T_w Y22 T_wᵀ = B̂_w B̂_wᵀ (discrete), B̂_w = Z_wᵀ B_w.
    let bwh = mul(zw.transpose(), w.b, 1.0, par);
    let sign = if discrete { 1.0 } else { -1.0 };
    let mut y22 = mul(bwh.as_ref(), bwh.transpose(), sign, par);
    if discrete {
        solve_triangular_discrete_lyapunov_real(tw.as_ref(), y22.as_mut(), par)?;
    } else {
        solve_triangular_lyapunov_real(tw.as_ref(), y22.as_mut(), par)?;
    }
    back_transform(zw.as_ref(), &mut y22, zw.as_ref(), Product::Hermitian, par);
    let p22 = y22;
    // R = B (C_w P22 [A_wᵀ] + D_w B_wᵀ); with Y = P12 Z_w the equation is
    // T Y + Y T_wᵀ = −R Z_w (continuous) or Y − T Y T_wᵀ = R Z_w (discrete).
    let cp = mul(w.c, p22.as_ref(), 1.0, par);
    let mut inner = if discrete {
        mul(cp.as_ref(), w.a.transpose(), 1.0, par)
    } else {
        cp
    };
    matmul(inner.as_mut(), Accum::Add, w.d, w.b.transpose(), 1.0, par);
    let r = mul(bh, inner.as_ref(), 1.0, par);
    let mut y = mul(r.as_ref(), zw.as_ref(), sign, par);
    if discrete {
        solve_triangular_stein_real(t, tw.as_ref(), y.as_mut(), par)?;
    } else {
        solve_triangular_sylvester_real(t, tw.as_ref(), y.as_mut(), par)?;
    }
    let p12 = mul(y.as_ref(), zw.transpose(), 1.0, par);
    Ok((p22, p12))
}

/// The right-hand side `X` of the plant block (`A P11 + P11 Aᵀ + X = 0`, or
/// `P11 − A P11 Aᵀ = X`) in the Schur basis, in the low-rank form `X = G Φ Gᵀ`:
/// `G = [B, [A] P12]` (n × (m + n_w)), `Φ = [N C_w; C_wᵀ 0]` with
/// `N = [C_w P22 C_wᵀ] + D_w D_wᵀ` (the bracketed terms in discrete time only).
fn plant_rhs(
    t: MatRef<'_, f64>,
    bh: MatRef<'_, f64>,
    w: Weight<'_>,
    p22: MatRef<'_, f64>,
    p12: Mat<f64>,
    discrete: bool,
    par: Par,
) -> (Mat<f64>, Mat<f64>) {
    let (n, m, nw) = (bh.nrows(), bh.ncols(), p22.nrows());
    let g2 = if discrete {
        mul(t, p12.as_ref(), 1.0, par)
    } else {
        p12
    };
    let g = Mat::from_fn(
        n,
        m + nw,
        |i, j| {
            if j < m {
                bh[(i, j)]
            } else {
                g2[(i, j - m)]
            }
        },
    );
    let mut nmat = mul(w.d, w.d.transpose(), 1.0, par);
    if discrete {
        let cp22 = mul(w.c, p22, 1.0, par);
        matmul(
            nmat.as_mut(),
            Accum::Add,
            cp22.as_ref(),
            w.c.transpose(),
            1.0,
            par,
        );
    }
    let phi = Mat::from_fn(m + nw, m + nw, |i, j| match (i < m, j < m) {
        (true, true) => nmat[(i, j)],
        (true, false) => w.c[(i, j - m)],
        (false, true) => w.c[(j, i - m)],
        (false, false) => 0.0,
    });
    (g, phi)
}

/// Enns' factor of the leading block: `P̂11 = E Eᵀ` (Schur basis of the plant),
/// `E` the first n rows of the Hammarling factor of the whole cascade Gramian in
/// the Schur basis `diag(I, Z_w)`, where the cascade matrix is upper
/// quasi-triangular,
///
/// ```text
/// T̄ = [T  B̂ C_w Z_w; 0  T_w],   B̄ = [B̂ D_w; Z_wᵀ B_w]    (B̂ = Zᵀ B),
/// ```
///
/// so one triangular Hammarling recursion of order `n + n_w` gives `E`
/// (n × (n + n_w)) with no Sylvester solve, no pseudo-inverse of `P22` and no
/// eigendecomposition: it stays accurate when the weight's Gramian is
/// ill-conditioned (a large weight such as the compensator's closed loop).
fn enns_factor(
    t: MatRef<'_, f64>,
    bh: MatRef<'_, f64>,
    w: Weight<'_>,
    schur: Option<SchurForm<'_>>,
    discrete: bool,
    par: Par,
) -> Result<Mat<f64>> {
    let (tw, zw) = match schur {
        Some((tw, zw)) => (tw.to_owned(), zw.to_owned()),
        None => real_schur(w.a, par)?,
    };
    require_stable(tw.as_ref(), discrete, "the weight")?;
    let (n, nw) = (t.nrows(), tw.nrows());
    let big = n + nw;
    let cz = mul(w.c, zw.as_ref(), 1.0, par);
    let t12 = mul(bh, cz.as_ref(), 1.0, par);
    let mut tt = Mat::<f64>::zeros(big, big);
    tt.as_mut().submatrix_mut(0, 0, n, n).copy_from(t);
    tt.as_mut().submatrix_mut(0, n, n, nw).copy_from(&t12);
    tt.as_mut().submatrix_mut(n, n, nw, nw).copy_from(&tw);
    let mut bb = Mat::<f64>::zeros(big, w.b.ncols());
    matmul(
        bb.as_mut().subrows_mut(0, n),
        Accum::Replace,
        bh,
        w.d,
        1.0,
        par,
    );
    matmul(
        bb.as_mut().subrows_mut(n, nw),
        Accum::Replace,
        zw.transpose(),
        w.b,
        1.0,
        par,
    );
    let none = Mat::<f64>::zeros(0, big);
    let (rc, _) = gramian_factors_schur(
        tt.as_ref(),
        Mat::<f64>::identity(big, big).as_ref(),
        bb.as_ref(),
        none.as_ref(),
        discrete,
        par,
    )?;
    Ok(rc.as_ref().subrows(0, n).to_owned())
}

/// `X = G Φ Gᵀ` modified by the variant: `(F, K, λ_min/|λ|_max)` with the new
/// right-hand side `F Fᵀ` (`X₊` for `Enhanced`, `|X|` for `Wsl`) and, for `Wsl`,
/// `K = F⁺ B` when `B = F K` holds (to `√ε` relative). The eigendecomposition is
/// that of the small `R Φ Rᵀ` with `G = Q R` (`X = (Q V) Λ (Q V)ᵀ`): the zero
/// eigenvalues of `X` stay exactly zero instead of becoming rounding noise.
fn modified_rhs(
    g: MatRef<'_, f64>,
    phi: MatRef<'_, f64>,
    bh: MatRef<'_, f64>,
    variant: Variant,
    par: Par,
) -> Result<(Mat<f64>, Option<Mat<f64>>, f64)> {
    let n = g.nrows();
    let q = g.qr().compute_thin_Q();
    let r = mul(q.transpose(), g, 1.0, par);
    let rp = mul(r.as_ref(), phi, 1.0, par);
    let h = mul(rp.as_ref(), r.transpose(), 1.0, par);
    let kq = h.nrows();
    if kq == 0 {
        return Ok((Mat::zeros(n, 0), Some(Mat::zeros(0, bh.ncols())), 0.0));
    }
    let evd = h.self_adjoint_eigen(faer::Side::Lower).map_err(|_| {
        GramianError::NoConvergence(
            "eigendecomposition of the weighted Gramian's right-hand side".into(),
        )
    })?;
    let s = evd.S();
    let u = mul(q.as_ref(), evd.U(), 1.0, par);
    let top = (0..kq).map(|i| s[i].abs()).fold(0.0, f64::max);
    let tol = f64::EPSILON * top;
    let keep: Vec<usize> = (0..kq)
        .filter(|&i| match variant {
            Variant::Wsl => s[i].abs() > tol,
            _ => s[i] > tol,
        })
        .collect();
    let f = Mat::from_fn(n, keep.len(), |i, j| {
        u[(i, keep[j])] * s[keep[j]].abs().sqrt()
    });
    let lowest = if kq < n { s[0].min(0.0) } else { s[0] };
    let ratio = if top > 0.0 { lowest / top } else { 0.0 };
    if variant != Variant::Wsl {
        return Ok((f, None, ratio));
    }
    // K = |Λ_k|^{-1/2} U_kᵀ B (least squares, U_k orthonormal) and its residual.
    let uk = Mat::from_fn(n, keep.len(), |i, j| u[(i, keep[j])]);
    let mut k = mul(uk.transpose(), bh, 1.0, par);
    for (row, &i) in keep.iter().enumerate() {
        let scale = 1.0 / s[i].abs().sqrt();
        for col in 0..k.ncols() {
            k[(row, col)] *= scale;
        }
    }
    let mut res = bh.to_owned();
    matmul(res.as_mut(), Accum::Add, f.as_ref(), k.as_ref(), -1.0, par);
    let ok = res.norm_l2() <= f64::EPSILON.sqrt() * bh.norm_l2().max(f64::MIN_POSITIVE);
    Ok((f, ok.then_some(k), ratio))
}

/// One side's weighted Gramian in the Schur basis of the plant (`t`, `bh = Zᵀ B`)
/// as `P̂ = S + E Eᵀ`, `S` the solution of the Lyapunov (Stein) equation with the
/// PSD right-hand side `F Fᵀ`; the variant's `K` (`Some(I)` for `Wsl` without a
/// weight) and the relative smallest eigenvalue of `X` (modified variants).
struct Side {
    f: Mat<f64>,
    e: Mat<f64>,
    k: Option<Mat<f64>>,
    ratio: f64,
}

fn side_factors(
    t: MatRef<'_, f64>,
    bh: MatRef<'_, f64>,
    weight: Option<Weight<'_>>,
    schur: Option<SchurForm<'_>>,
    variant: Variant,
    discrete: bool,
    par: Par,
) -> Result<Side> {
    let n = bh.nrows();
    let Some(w) = weight else {
        let k = (variant == Variant::Wsl).then(|| Mat::identity(bh.ncols(), bh.ncols()));
        return Ok(Side {
            f: bh.to_owned(),
            e: Mat::zeros(n, 0),
            k,
            ratio: 0.0,
        });
    };
    if variant == Variant::Enns {
        return Ok(Side {
            f: Mat::zeros(n, 0),
            e: enns_factor(t, bh, w, schur, discrete, par)?,
            k: None,
            ratio: 0.0,
        });
    }
    let (p22, p12) = coupling(t, bh, w, schur, discrete, par)?;
    let (g, phi) = plant_rhs(t, bh, w, p22.as_ref(), p12, discrete, par);
    let (f, k, ratio) = modified_rhs(g.as_ref(), phi.as_ref(), bh, variant, par)?;
    Ok(Side {
        f,
        e: Mat::zeros(n, 0),
        k,
        ratio,
    })
}

/// The factor `[L E]` (n × (k + k_e)) of `L Lᵀ + E Eᵀ`, for the balancer as it is
/// (no QR to square it up: the balancing SVD takes rectangular factors); just `E`
/// when `L` is the (zero) factor of an empty right-hand side.
fn joined(l: Mat<f64>, e: &Mat<f64>, l_is_zero: bool) -> Mat<f64> {
    if l_is_zero {
        return e.clone();
    }
    if e.ncols() == 0 {
        return l;
    }
    let (n, k) = (l.nrows(), l.ncols());
    Mat::from_fn(n, k + e.ncols(), |i, j| {
        if j < k {
            l[(i, j)]
        } else {
            e[(i, j - k)]
        }
    })
}

/// Checks a weight's shapes; `outputs`/`inputs` are the dimensions it must have
/// on the side that touches the plant (`None`: free).
fn check_weight(
    w: &Weight<'_>,
    name: &str,
    outputs: Option<usize>,
    inputs: Option<usize>,
) -> Result<()> {
    let (_, m, p) = require_system(w.a, w.b, w.c, w.d)
        .map_err(|e| GramianError::InvalidInput(format!("{name}: {e}")))?;
    if let Some(want) = outputs {
        if p != want {
            return Err(GramianError::InvalidInput(format!(
                "{name} has {p} outputs, the plant has {want} inputs"
            )));
        }
    }
    if let Some(want) = inputs {
        if m != want {
            return Err(GramianError::InvalidInput(format!(
                "{name} has {m} inputs, the plant has {want} outputs"
            )));
        }
    }
    Ok(())
}

/// `InvalidInput` unless the plant's matrices and the weights are finite.
fn require_finite(plant: &[(MatRef<'_, f64>, &str)], weights: &[Weight<'_>]) -> Result<()> {
    for (m, name) in plant {
        if !m.is_all_finite() {
            return Err(GramianError::InvalidInput(format!(
                "{name} must not contain NaN or Inf"
            )));
        }
    }
    for w in weights {
        if ![w.a, w.b, w.c, w.d].iter().all(|m| m.is_all_finite()) {
            return Err(GramianError::InvalidInput(
                "the weights must not contain NaN or Inf".into(),
            ));
        }
    }
    Ok(())
}

/// The dual weight `(Aᵀ, Cᵀ, Bᵀ, Dᵀ)` (the transfer function transposed): an
/// output weight of `(A, B, C)` is an input weight of `(Aᵀ, Cᵀ, Bᵀ)`.
fn dual(w: Weight<'_>) -> Weight<'_> {
    Weight {
        a: w.a.transpose(),
        b: w.c.transpose(),
        c: w.b.transpose(),
        d: w.d.transpose(),
    }
}

/// Enns' weighted Gramian factors by the level-3 route: the certified sign
/// (continuous) or squared Smith (discrete) iteration of
/// [`crate::mor::route::gramian_factors`] ([`GramianSolver::Sign`]) on the full
/// cascade `u → W_i → G → W_o` of [`series`] (states `[x_w; x; x_v]`, block
/// lower triangular, see the module documentation). Returns `(Rc, Ro, route)`:
/// the rows of `x` of the cascade's factors, `P11 = Rc Rcᵀ`, `Q11 = Ro Roᵀ`
/// (original basis of the plant), and the route of the cascade solve.
///
/// Errors: the route's for an uncertified iteration, a `NotStable` one
/// reworded to name the plant or a weight (the cascade is not stable).
fn level3_factors(
    g: System<'_>,
    input: Option<Weight<'_>>,
    output: Option<Weight<'_>>,
    discrete: bool,
    par: Par,
) -> Result<(Mat<f64>, Mat<f64>, GramianRoute)> {
    let (n, nw) = (g.n(), input.map_or(0, |w| w.a.nrows()));
    let mut cascade = (
        g.a.to_owned(),
        g.b.to_owned(),
        g.c.to_owned(),
        g.d.to_owned(),
    );
    for (first, w) in [(true, input), (false, output)] {
        let Some(w) = w else { continue };
        let (ca, cb, cc, cd) = &cascade;
        let current = System {
            a: ca.as_ref(),
            b: cb.as_ref(),
            c: cc.as_ref(),
            d: cd.as_ref(),
        };
        cascade = if first {
            series(w, current)?
        } else {
            series(current, w)?
        };
    }
    let (ca, cb, cc, _) = &cascade;
    let f = gramian_factors(
        ca.as_ref(),
        cb.as_ref(),
        cc.as_ref(),
        discrete,
        GramianSolver::Sign,
        par,
    )
    .map_err(|e| match e {
        GramianError::NotStable(msg) => GramianError::NotStable(format!(
            "the plant or a weight must be stable (the weighted cascade is not): {msg}"
        )),
        other => other,
    })?;
    // A Sign solve returns level-3 factors, whose basis is Z = I (route module
    // documentation), or an error: the rows of x are those of the factors.
    let rows = |r: &Mat<f64>| r.as_ref().subrows(nw, n).to_owned();
    Ok((rows(&f.rc), rows(&f.ro), f.route))
}

/// Enns' frequency-weighted Gramian of the stable plant `A` (n × n) on the
/// plant's states (paper 002 Table III.1), as a symmetric PSD n × n matrix:
///
/// * [`WeightSide::Input`], `bc = B` (n × m), `weight = W_i` with m outputs:
///   `P11`, the leading block of the controllability Gramian `P̄` of the
///   cascade `G W_i` (`u → W_i → G`), `Ā = [A B C_w; 0 A_w]`, `B̄ = [B D_w; B_w]`,
///   `Ā P̄ + P̄ Āᵀ + B̄ B̄ᵀ = 0` (continuous) or `P̄ = Ā P̄ Āᵀ + B̄ B̄ᵀ` (discrete);
/// * [`WeightSide::Output`], `bc = C` (p × n), `weight = W_o` with p inputs:
///   `Q11`, the leading block of the observability Gramian `Q̄` of `W_o G`
///   (`G → W_o`), `Ā = [A 0; B_v C A_v]`, `C̄ = [D_v C  C_v]`,
///   `Āᵀ Q̄ + Q̄ Ā + C̄ᵀ C̄ = 0` (continuous) or `Q̄ = Āᵀ Q̄ Ā + C̄ᵀ C̄` (discrete);
///   computed as the `Input` Gramian of the dual `(Aᵀ, Cᵀ)`, [`dual`] weight.
///
/// Only `(A, B)` (resp. `(A, C)`) and the weight enter. The blocks are those of
/// the module documentation, never one dense `(n + n_w)` equation: one Schur
/// form of `A`, the weight's Lyapunov (Stein) equation on the weight's Schur
/// form, a triangular Sylvester (Stein) solve for `P12`, and the plant block's
/// triangular Lyapunov (Stein) equation with `X = G Φ Gᵀ`. The result is the
/// matrix itself, exactly symmetric and PSD up to rounding (the balancing of
/// [`weighted_balancer`] works with factors instead, for its small values).
///
/// Errors: `InvalidInput` for shapes or non-finite entries, `NotStable` for an
/// unstable `A` or weight, `Singular`/`NoConvergence` from the kernels.
pub fn weighted_gramian(
    a: MatRef<'_, f64>,
    bc: MatRef<'_, f64>,
    weight: Weight<'_>,
    side: WeightSide,
    discrete: bool,
    par: Par,
) -> Result<Mat<f64>> {
    let n = require_square(a, "A")?;
    let (a, b, w) = match side {
        WeightSide::Input => {
            require_shape(bc, n, bc.ncols(), "B")?;
            check_weight(&weight, "the input weight", Some(bc.ncols()), None)?;
            (a, bc, weight)
        }
        WeightSide::Output => {
            require_shape(bc, bc.nrows(), n, "C")?;
            check_weight(&weight, "the output weight", None, Some(bc.nrows()))?;
            (a.transpose(), bc.transpose(), dual(weight))
        }
    };
    require_finite(&[(a, "A"), (b, "B/C")], &[w])?;
    let (t, z) = real_schur(a, par)?;
    require_stable(t.as_ref(), discrete, "the plant")?;
    let bh = mul(z.transpose(), b, 1.0, par);
    let (p22, p12) = coupling(t.as_ref(), bh.as_ref(), w, None, discrete, par)?;
    let (g, phi) = plant_rhs(t.as_ref(), bh.as_ref(), w, p22.as_ref(), p12, discrete, par);
    // In the Schur basis, P11 = Z Y Zᵀ: T Y + Y Tᵀ = −G Φ Gᵀ (continuous) or
    // Y − T Y Tᵀ = G Φ Gᵀ (discrete).
    let sign = if discrete { 1.0 } else { -1.0 };
    let gphi = mul(g.as_ref(), phi.as_ref(), sign, par);
    let mut y = mul(gphi.as_ref(), g.transpose(), 1.0, par);
    if discrete {
        solve_triangular_discrete_lyapunov_real(t.as_ref(), y.as_mut(), par)?;
    } else {
        solve_triangular_lyapunov_real(t.as_ref(), y.as_mut(), par)?;
    }
    // Z Y Zᵀ as a Hermitian product: exactly symmetric.
    back_transform(z.as_ref(), &mut y, z.as_ref(), Product::Hermitian, par);
    Ok(y)
}

/// Weighted Gramians of the stable `(A, B, C, D)` and their square-root balancing
/// data (see the module documentation). `input` maps its inputs to the plant's
/// `m` inputs, `output` the plant's `p` outputs to its outputs; both must be
/// stable (`NotStable` otherwise, as for an unstable `A`).
#[allow(clippy::too_many_arguments)]
pub fn weighted_balancer(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    c: MatRef<'_, f64>,
    d: MatRef<'_, f64>,
    input: Option<Weight<'_>>,
    output: Option<Weight<'_>>,
    variant: Variant,
    discrete: bool,
    par: Par,
) -> Result<WeightedBalancer> {
    weighted_balancer_schur(
        a,
        b,
        c,
        d,
        input.map(|w| (w, None)),
        output.map(|w| (w, None)),
        variant,
        discrete,
        GramianSolver::Schur,
        par,
    )
}

/// [`weighted_balancer`] with the Gramian route `solver` (see the module
/// documentation, "Level-3 route") and, for each weight, optionally its real
/// Schur form (checked by [`require_schur_form`]) so that it is not computed
/// again: the closed-loop weighting of compensator reduction has its form
/// already. [`WeightedBalancer::balancer`]'s [`Balancer::route`] says which
/// route ran and, for [`GramianSolver::Auto`], why the level-3 one was not used.
///
/// Errors: those of [`weighted_balancer`]; `InvalidInput` for
/// [`GramianSolver::Sign`] with a variant other than [`Variant::Enns`]; for a
/// forced level-3 solve that is not certified the error of
/// [`crate::mor::route::gramian_factors`] (`NotStable` naming the plant or a
/// weight when the cascade is not stable).
#[allow(clippy::too_many_arguments)]
pub fn weighted_balancer_schur(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    c: MatRef<'_, f64>,
    d: MatRef<'_, f64>,
    input: Option<(Weight<'_>, Option<SchurForm<'_>>)>,
    output: Option<(Weight<'_>, Option<SchurForm<'_>>)>,
    variant: Variant,
    discrete: bool,
    solver: GramianSolver,
    par: Par,
) -> Result<WeightedBalancer> {
    let (n, _, p) = require_system(a, b, c, d)?;
    if let Some((w, schur)) = &input {
        check_weight(w, "input_weight", Some(b.ncols()), None)?;
        if let Some(s) = schur {
            require_schur_form(w.a, *s, "input_weight.A")?;
        }
    }
    if let Some((w, schur)) = &output {
        check_weight(w, "output_weight", None, Some(p))?;
        if let Some(s) = schur {
            require_schur_form(w.a, *s, "output_weight.A")?;
        }
    }
    let weights: Vec<Weight<'_>> = input.iter().chain(output.iter()).map(|x| x.0).collect();
    require_finite(&[(a, "A"), (b, "B"), (c, "C"), (d, "D")], &weights)?;
    let given_schur = input.and_then(|x| x.1).is_some() || output.and_then(|x| x.1).is_some();
    let cascade_order = n + weights.iter().map(|w| w.a.nrows()).sum::<usize>();
    let min_order = if discrete {
        SMITH_MIN_ORDER
    } else {
        SIGN_MIN_ORDER
    };
    let try_fast = match solver {
        GramianSolver::Schur => false,
        GramianSolver::Sign if variant != Variant::Enns => {
            return Err(GramianError::InvalidInput(format!(
                "the level-3 Gramian route (solver Sign) computes Enns' Gramians only, \
                 not the {variant:?} variant (its right-hand side needs the Schur path)"
            )))
        }
        GramianSolver::Sign => true,
        GramianSolver::Auto => {
            let cube = |k: usize| (k as f64).powi(3);
            let schur_cubes = cube(n) + weights.iter().map(|w| cube(w.a.nrows())).sum::<f64>();
            variant == Variant::Enns
                && !given_schur
                && cascade_order >= min_order
                && SIGN_COST_RATIO * cube(cascade_order) <= schur_cubes
        }
    };
    let mut fallback = None;
    if try_fast {
        let system = System { a, b, c, d };
        match level3_factors(
            system,
            input.map(|x| x.0),
            output.map(|x| x.0),
            discrete,
            par,
        ) {
            Ok((rc, ro, route)) => {
                let eye = Mat::<f64>::identity(n, n);
                let balancer =
                    Balancer::from_factors_in_basis(a, b, c, d, discrete, eye, rc, ro, par)?
                        .with_route(route);
                return Ok(WeightedBalancer {
                    balancer,
                    k: None,
                    l: None,
                    rhs_min_eig: [0.0, 0.0],
                });
            }
            Err(e) if solver == GramianSolver::Auto => fallback = Some(e.to_string()),
            Err(e) => return Err(e),
        }
    }
    let output_schur = output.and_then(|(_, s)| s).map(dual_schur);
    let (t, z) = real_schur(a, par)?;
    require_stable(t.as_ref(), discrete, "the plant")?;
    let bh = mul(z.transpose(), b, 1.0, par);
    let ch = mul(c, z.as_ref(), 1.0, par);
    let sc = side_factors(
        t.as_ref(),
        bh.as_ref(),
        input.map(|x| x.0),
        input.and_then(|x| x.1),
        variant,
        discrete,
        par,
    )?;
    // Dual side in the flipped basis: Aᵀ = (Z J) (J Tᵀ J) (Z J)ᵀ, input matrix J Ĉᵀ.
    let tf = Mat::from_fn(n, n, |i, j| t[(n - 1 - j, n - 1 - i)]);
    let cf = Mat::from_fn(n, p, |i, j| ch[(j, n - 1 - i)]);
    let so = side_factors(
        tf.as_ref(),
        cf.as_ref(),
        output.map(|x| dual(x.0)),
        output_schur.as_ref().map(|(t, z)| (t.as_ref(), z.as_ref())),
        variant,
        discrete,
        par,
    )?;
    drop(tf);
    // Back from the flipped basis: the flipped solution X̃ with right-hand side
    // F Fᵀ gives Q̂ = J X̃ J, which solves Tᵀ Q̂ + Q̂ T + Gᵀ G = 0 with G = (J F)ᵀ.
    let flip = |m: &Mat<f64>| Mat::from_fn(m.nrows(), m.ncols(), |i, j| m[(n - 1 - i, j)]);
    let go = flip(&so.f).transpose().to_owned();
    let eo = flip(&so.e);
    // Both Lyapunov (Stein) factors on the one Schur form, in its basis (Z = I).
    let (lc, lo) = gramian_factors_schur(
        t.as_ref(),
        Mat::<f64>::identity(n, n).as_ref(),
        sc.f.as_ref(),
        go.as_ref(),
        discrete,
        par,
    )?;
    drop(t);
    let rc = joined(lc, &sc.e, sc.f.ncols() == 0);
    let ro = joined(lo, &eo, so.f.ncols() == 0);
    let route = GramianRoute {
        method: GramianMethod::Schur,
        fallback,
        sign: None,
        smith: None,
        hsv_floor: 0.0,
    };
    let balancer =
        Balancer::from_factors_in_basis(a, b, c, d, discrete, z, rc, ro, par)?.with_route(route);
    let (k, kd, ratio_c, ratio_o) = (sc.k, so.k, sc.ratio, so.ratio);
    Ok(WeightedBalancer {
        balancer,
        k,
        l: kd.map(|k| k.transpose().to_owned()),
        rhs_min_eig: [ratio_c, ratio_o],
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::lyapunov::{solve_continuous_lyapunov_real, solve_discrete_lyapunov_real};

    fn weight<'a>(
        a: &'a Mat<f64>,
        b: &'a Mat<f64>,
        c: &'a Mat<f64>,
        d: &'a Mat<f64>,
    ) -> Weight<'a> {
        Weight {
            a: a.as_ref(),
            b: b.as_ref(),
            c: c.as_ref(),
            d: d.as_ref(),
        }
    }

    fn sample(n: usize, m: usize, seed: u64) -> Mat<f64> {
        let mut state = seed;
        Mat::from_fn(n, m, |_, _| {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((state >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        })
    }

    fn stable(n: usize, seed: u64, discrete: bool) -> Mat<f64> {
        let mut a = sample(n, n, seed);
        let shift = if discrete { 0.0 } else { n as f64 };
        for i in 0..n {
            a[(i, i)] -= shift;
        }
        if discrete {
            let s = 0.9 / (n as f64).sqrt();
            for j in 0..n {
                for i in 0..n {
                    a[(i, j)] *= s * 2.0;
                }
            }
        }
        a
    }

    /// The leading block of the dense cascade Gramian (reference).
    fn cascade_p11(a: &Mat<f64>, b: &Mat<f64>, w: Weight<'_>, discrete: bool) -> Mat<f64> {
        let (n, nw) = (a.nrows(), w.a.nrows());
        let bcw = b * w.c;
        let abar = Mat::from_fn(n + nw, n + nw, |i, j| match (i < n, j < n) {
            (true, true) => a[(i, j)],
            (true, false) => bcw[(i, j - n)],
            (false, true) => 0.0,
            (false, false) => w.a[(i - n, j - n)],
        });
        let bdw = b * w.d;
        let bbar = Mat::from_fn(n + nw, w.b.ncols(), |i, j| {
            if i < n {
                bdw[(i, j)]
            } else {
                w.b[(i - n, j)]
            }
        });
        leading_block(&abar, &(&bbar * bbar.transpose()), n, discrete)
    }

    /// `X[:n, :n]` of the dense solution of `A X + X Aᵀ + Q = 0` (continuous) or
    /// `A X Aᵀ − X + Q = 0` (discrete).
    fn leading_block(a: &Mat<f64>, q: &Mat<f64>, n: usize, discrete: bool) -> Mat<f64> {
        let x = if discrete {
            solve_discrete_lyapunov_real(a.as_ref(), q.as_ref(), Par::Seq)
        } else {
            let neg = -q;
            solve_continuous_lyapunov_real(a.as_ref(), neg.as_ref(), Par::Seq)
        };
        x.unwrap().x.as_ref().submatrix(0, 0, n, n).to_owned()
    }

    /// The leading block of the dense observability Gramian of `W_o G`
    /// (`Ā = [A 0; B_v C A_v]`, `C̄ = [D_v C  C_v]`), reference.
    fn cascade_q11(a: &Mat<f64>, c: &Mat<f64>, v: Weight<'_>, discrete: bool) -> Mat<f64> {
        let (n, nv) = (a.nrows(), v.a.nrows());
        let bvc = v.b * c;
        let abar = Mat::from_fn(n + nv, n + nv, |i, j| match (i < n, j < n) {
            (true, true) => a[(i, j)],
            (true, false) => 0.0,
            (false, true) => bvc[(i - n, j)],
            (false, false) => v.a[(i - n, j - n)],
        });
        let dvc = v.d * c;
        let cbar = Mat::from_fn(v.c.nrows(), n + nv, |i, j| {
            if j < n {
                dvc[(i, j)]
            } else {
                v.c[(i, j - n)]
            }
        });
        let at = abar.transpose().to_owned();
        leading_block(&at, &(cbar.transpose() * &cbar), n, discrete)
    }

    /// [`weighted_gramian`] (structured) against the dense Lyapunov solve of the
    /// whole cascade, both sides, continuous and discrete, with a 2×2 block in
    /// the weight (complex poles) and `D_w ≠ 0`.
    #[test]
    fn weighted_gramian_matches_dense_cascade() {
        for discrete in [false, true] {
            let (n, m, p, nw) = (8, 2, 3, 4);
            let a = stable(n, 21, discrete);
            let (b, c) = (sample(n, m, 22), sample(p, n, 23));
            let aw = stable(nw, 24, discrete);
            let (bw, cw, dw) = (sample(nw, 3, 25), sample(m, nw, 26), sample(m, 3, 27));
            let wi = weight(&aw, &bw, &cw, &dw);
            let av = stable(nw, 28, discrete);
            let (bv, cv, dv) = (sample(nw, p, 29), sample(2, nw, 30), sample(2, p, 31));
            let wo = weight(&av, &bv, &cv, &dv);
            let cases = [
                (
                    WeightSide::Input,
                    b.as_ref(),
                    wi,
                    cascade_p11(&a, &b, wi, discrete),
                ),
                (
                    WeightSide::Output,
                    c.as_ref(),
                    wo,
                    cascade_q11(&a, &c, wo, discrete),
                ),
            ];
            for (side, bc, w, reference) in cases {
                let got = weighted_gramian(a.as_ref(), bc, w, side, discrete, Par::Seq).unwrap();
                let err = (&got - &reference).norm_l2() / reference.norm_l2();
                assert!(
                    err < 1e-12,
                    "{side:?}, discrete={discrete}: relative error {err:e}"
                );
                assert_eq!(got, got.transpose().to_owned());
            }
        }
    }

    #[test]
    fn weighted_gramian_rejects_bad_input() {
        let a = stable(3, 1, false);
        let (b, c) = (sample(3, 1, 2), sample(2, 3, 3));
        let (pos, neg) = (
            Mat::from_fn(1, 1, |_, _| 1.0),
            Mat::from_fn(1, 1, |_, _| -1.0),
        );
        let two = Mat::from_fn(2, 1, |_, _| 1.0);
        let zero1 = Mat::<f64>::zeros(1, 1);
        let zero2 = Mat::<f64>::zeros(2, 1);
        // An unstable weight; 2 outputs for the plant's 1 input; 1 input for the
        // plant's 2 outputs; a B with the wrong number of rows.
        let cases = [
            (
                b.as_ref(),
                weight(&pos, &pos, &pos, &zero1),
                WeightSide::Input,
                "must be stable",
            ),
            (
                b.as_ref(),
                weight(&neg, &pos, &two, &zero2),
                WeightSide::Input,
                "2 outputs",
            ),
            (
                c.as_ref(),
                weight(&neg, &pos, &pos, &zero1),
                WeightSide::Output,
                "1 inputs",
            ),
            (
                b.transpose(),
                weight(&neg, &pos, &pos, &zero1),
                WeightSide::Input,
                "B must",
            ),
        ];
        for (bc, w, side, expected) in cases {
            match weighted_gramian(a.as_ref(), bc, w, side, false, Par::Seq) {
                Err(GramianError::NotStable(msg) | GramianError::InvalidInput(msg)) => {
                    assert!(msg.contains(expected), "{msg:?} lacks {expected:?}")
                }
                other => panic!("{side:?}, {expected:?}: got {other:?}"),
            }
        }
    }

    #[test]
    fn enns_block_matches_dense_cascade() {
        for discrete in [false, true] {
            let (n, m, nw, mw) = (7, 2, 3, 2);
            let a = stable(n, 1, discrete);
            let b = sample(n, m, 2);
            let aw = stable(nw, 3, discrete);
            let (bw, cw, dw) = (sample(nw, mw, 4), sample(m, nw, 5), sample(m, mw, 6));
            let w = weight(&aw, &bw, &cw, &dw);
            let (t, z) = real_schur(a.as_ref(), Par::Seq).unwrap();
            let bh = z.transpose() * &b;
            let sd = side_factors(
                t.as_ref(),
                bh.as_ref(),
                Some(w),
                None,
                Variant::Enns,
                discrete,
                Par::Seq,
            )
            .unwrap();
            let ff = &sd.f * sd.f.transpose();
            let s = if discrete {
                solve_discrete_lyapunov_real(t.as_ref(), ff.as_ref(), Par::Seq)
            } else {
                let neg = Mat::from_fn(n, n, |i, j| -ff[(i, j)]);
                solve_continuous_lyapunov_real(t.as_ref(), neg.as_ref(), Par::Seq)
            }
            .unwrap()
            .x;
            let ph = &s + &sd.e * sd.e.transpose();
            let p = &z * &ph * z.transpose();
            let reference = cascade_p11(&a, &b, w, discrete);
            let err = (&p - &reference).norm_l2() / reference.norm_l2();
            assert!(err < 1e-12, "discrete={discrete}: relative error {err:e}");
        }
    }

    #[test]
    fn low_rank_rhs_matches_dense_modification() {
        // X = G Φ Gᵀ formed densely, its eigendecomposition modified densely, against
        // the low-rank path; and B = F K for the WSL variant.
        let (n, m, nw) = (9, 2, 3);
        let a = stable(n, 11, false);
        let b = sample(n, m, 12);
        let aw = stable(nw, 13, false);
        let (bw, cw, dw) = (sample(nw, 2, 14), sample(m, nw, 15), sample(m, 2, 16));
        let w = weight(&aw, &bw, &cw, &dw);
        let (t, z) = real_schur(a.as_ref(), Par::Seq).unwrap();
        let bh = z.transpose() * &b;
        let (p22, p12) = coupling(t.as_ref(), bh.as_ref(), w, None, false, Par::Seq).unwrap();
        let (g, phi) = plant_rhs(
            t.as_ref(),
            bh.as_ref(),
            w,
            p22.as_ref(),
            p12,
            false,
            Par::Seq,
        );
        let x = &g * &phi * g.transpose();
        let evd = x.self_adjoint_eigen(faer::Side::Lower).unwrap();
        let (s, u) = (evd.S(), evd.U());
        for variant in [Variant::Enhanced, Variant::Wsl] {
            let (f, k, ratio) =
                modified_rhs(g.as_ref(), phi.as_ref(), bh.as_ref(), variant, Par::Seq).unwrap();
            let reference = Mat::from_fn(n, n, |i, j| {
                (0..n)
                    .map(|l| {
                        let lam = if variant == Variant::Wsl {
                            s[l].abs()
                        } else {
                            s[l].max(0.0)
                        };
                        u[(i, l)] * lam * u[(j, l)]
                    })
                    .sum::<f64>()
            });
            let ff = &f * f.transpose();
            let err = (&ff - &reference).norm_l2() / reference.norm_l2();
            assert!(err < 1e-12, "{variant:?}: relative error {err:e}");
            assert!(ratio < 0.0, "X is indefinite here");
            if variant == Variant::Wsl {
                let k = k.expect("B lies in the range of G");
                let res = (&f * &k - &bh).norm_l2() / bh.norm_l2();
                assert!(res < 1e-12, "B = F K residual {res:e}");
            }
        }
    }

    #[test]
    fn unstable_weight_is_rejected() {
        let a = stable(4, 1, false);
        let (b, c, d) = (sample(4, 1, 2), sample(1, 4, 3), Mat::<f64>::zeros(1, 1));
        let aw = Mat::from_fn(1, 1, |_, _| 1.0);
        let one = Mat::from_fn(1, 1, |_, _| 1.0);
        let w = weight(&aw, &one, &one, &one);
        let r = weighted_balancer(
            a.as_ref(),
            b.as_ref(),
            c.as_ref(),
            d.as_ref(),
            Some(w),
            None,
            Variant::Enns,
            false,
            Par::Seq,
        );
        assert!(matches!(r, Err(GramianError::NotStable(_))));
    }
}
