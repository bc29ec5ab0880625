//! Enns' plant order reduction (thesis, Table IV.7): the two core steps of the
//! map `U ↦ f(U)` whose fixed point is the reduced plant.
//!
//! For output uncertainty the stable part of the plant is given in an output
//! normal realization `{F, G, H}` (`F + Fᵀ + HᵀH = 0`, Table IV.3), so its
//! observability Gramian is `I`. One evaluation of `f` is
//!
//! 1. [`project`]: `U = W Λ Wᵀ` (eigenvalues descending), `W₁` = the `r` leading
//!    eigenvectors, `G_sr = (W₁ᵀFW₁, W₁ᵀG, HW₁)` — frequency-weighted balanced
//!    truncation in the output-normal coordinates (the balancing transform
//!    `T = WΛ^{1/4}` cancels, so only `W₁` matters);
//! 2. the weighting `W_i = G_r⁻¹H_o` (Tables IV.4/IV.5, `systems::interconnect`)
//!    and its stable spectral factor `W_i₋` (Table IV.6), assembled by the caller;
//! 3. [`weighted_gramian`]: `f(U)` = the block on `G_s`'s states of the
//!    controllability Gramian `X` of the cascade `G_s · W_i₋`,
//!    `A X + X Aᵀ + B Bᵀ = 0` (Table III.1's input-weighted Gramian).
//!
//! Input uncertainty is the dual column (input normal `F + Fᵀ + GGᵀ = 0`,
//! `W_o = H_i G_r⁻¹`, the observability Gramian of `W_o₋ · G_s`), obtained here
//! by transposition: `Y(F, H, W_o) = X(Fᵀ, Hᵀ, W_oᵀ)`.
//!
//! | here | paper / SLICOT |
//! | --- | --- |
//! | [`project`] | Enns Table IV.7 rows "eigenvalue decomposition", "reduced order model" |
//! | [`weighted_gramian`] | Enns Table III.1 (weighted Gramian), Table IV.7 "solve for grammian"; `AB09ID` step (weighted Gramians, Enns' choice) |
//!
//! [`weighted_gramian`] is the structured kernel of frequency-weighted balanced
//! truncation, [`crate::mor::weighted::weighted_gramian`] (Sylvester solve for
//! the coupling block, one Schur form of `F`): this module only says which side.

use crate::error::{require_shape, require_square, GramianError, Result};
use crate::linalg::sylvester::require_finite;
use crate::mor::weighted::{self, Weight, WeightSide};
use faer::{Mat, MatRef, Par};

/// Which Gramian the fixed point iterates on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Uncertainty {
    /// Output uncertainty: `U`, controllability Gramian of `G_s · W_i₋`.
    Output,
    /// Input uncertainty: `Y`, observability Gramian of `W_o₋ · G_s`.
    Input,
}

/// The frequency-weighted Gramian `f(U)` of the stable part `(F, G, H)` of the
/// plant (continuous time):
///
/// - `Output`: with the input weighting `w = W_i₋` (`m × k`, stable), the block
///   on the plant's states of `X`, `A X + X Aᵀ + B Bᵀ = 0`, for the cascade
///   `u → W_i₋ → G_s` (`A = [F G C_w; 0 A_w]`, `B = [G D_w; B_w]`);
/// - `Input`: with the output weighting `w = W_o₋` (`k × p`), the block of the
///   observability Gramian `Aᵀ Y + Y A + Cᵀ C = 0` of `G_s → W_o₋`
///   (`A = [F 0; B_w H A_w]`, `C = [D_w H  C_w]`).
///
/// Both are [`weighted::weighted_gramian`] (`WeightSide::Input` with `G`,
/// resp. `WeightSide::Output` with `H`).
///
/// Errors: `InvalidInput` for shapes or non-finite entries; `NotStable` when
/// `F` or the weighting is not stable.
pub fn weighted_gramian(
    f: MatRef<'_, f64>,
    g: MatRef<'_, f64>,
    h: MatRef<'_, f64>,
    w: Weight<'_>,
    side: Uncertainty,
    par: Par,
) -> Result<Mat<f64>> {
    let n = require_square(f, "F")?;
    require_shape(g, n, g.ncols(), "G")?;
    require_shape(h, h.nrows(), n, "H")?;
    match side {
        Uncertainty::Output => weighted::weighted_gramian(f, g, w, WeightSide::Input, false, par),
        Uncertainty::Input => weighted::weighted_gramian(f, h, w, WeightSide::Output, false, par),
    }
}

/// Reduced stable part and the spectrum of `U` (see [`project`]).
#[derive(Debug, Clone)]
pub struct Projection {
    /// `W₁ᵀ F W₁` (r × r).
    pub a: Mat<f64>,
    /// `W₁ᵀ G` (r × m).
    pub b: Mat<f64>,
    /// `H W₁` (p × r).
    pub c: Mat<f64>,
    /// `W₁` (n × r), the leading eigenvectors of `U`.
    pub w1: Mat<f64>,
    /// Eigenvalues of `U`, descending (`Σ = diag(√λ)` is the weighted balanced Gramian).
    pub eigenvalues: Vec<f64>,
}

/// Weighted balanced truncation in output (input) normal coordinates:
/// `U = W Λ Wᵀ` with `λ₁ ≥ … ≥ λ_n`, `W₁ = W[:, :r]`,
/// `G_sr = H W₁ (sI − W₁ᵀ F W₁)⁻¹ W₁ᵀ G` (Enns Table IV.7; independent of Λ).
///
/// Errors: `InvalidInput` for shapes, non-finite or non-symmetric `U`, `r > n`,
/// an indefinite `U` (eigenvalue below `−√ε λ₁`), or `λ_r = λ_{r+1}` within
/// `1e-12 λ₁` (the cut would split a repeated eigenvalue and `W₁` is not unique);
/// `NoConvergence` if the eigensolver fails.
pub fn project(
    f: MatRef<'_, f64>,
    g: MatRef<'_, f64>,
    h: MatRef<'_, f64>,
    u: MatRef<'_, f64>,
    r: usize,
) -> Result<Projection> {
    let n = require_square(f, "F")?;
    require_shape(g, n, g.ncols(), "G")?;
    require_shape(h, h.nrows(), n, "H")?;
    require_shape(u, n, n, "U")?;
    for (x, name) in [(f, "F"), (g, "G"), (h, "H"), (u, "U")] {
        require_finite(x, name)?;
    }
    if r > n {
        return Err(GramianError::InvalidInput(format!(
            "order {r} exceeds the {n} states of the stable part"
        )));
    }
    let scale = u.norm_max();
    let asym = (u - u.transpose()).norm_max();
    if asym > 1e-8 * scale {
        return Err(GramianError::InvalidInput(format!(
            "U must be symmetric (max |U − Uᵀ| = {asym:e}, max |U| = {scale:e})"
        )));
    }
    if n == 0 {
        return Ok(Projection {
            a: Mat::zeros(0, 0),
            b: Mat::zeros(0, g.ncols()),
            c: Mat::zeros(h.nrows(), 0),
            w1: Mat::zeros(0, 0),
            eigenvalues: Vec::new(),
        });
    }
    let evd = u
        .self_adjoint_eigen(faer::Side::Lower)
        .map_err(|_| GramianError::NoConvergence("eigendecomposition of U".into()))?;
    let s = evd.S();
    // faer returns ascending eigenvalues: reverse to descending.
    let eigenvalues: Vec<f64> = (0..n).rev().map(|i| s[i]).collect();
    let top = eigenvalues[0].abs();
    let lowest = eigenvalues[n - 1];
    if lowest < -f64::EPSILON.sqrt() * top {
        return Err(GramianError::InvalidInput(format!(
            "U must be positive semidefinite, it has the eigenvalue {lowest:e} (largest {top:e})"
        )));
    }
    if r > 0 && r < n && (eigenvalues[r - 1] - eigenvalues[r]).abs() <= 1e-12 * top {
        return Err(GramianError::InvalidInput(format!(
            "order {r} splits the repeated eigenvalue {:e} of U: choose another order",
            eigenvalues[r]
        )));
    }
    let v = evd.U();
    let w1 = Mat::<f64>::from_fn(n, r, |i, j| v[(i, n - 1 - j)]);
    let a = w1.transpose() * f * &w1;
    let b = w1.transpose() * g;
    let c = h * &w1;
    Ok(Projection {
        a,
        b,
        c,
        w1,
        eigenvalues,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::lyapunov::solve_continuous_lyapunov_real;
    use crate::systems::interconnect::{series, System};

    /// `G_s = 1/(s + 1/2)` (output normal: F = −1/2, H = 1), `W = 1/(s+2)`: the
    /// cascade `x_w' = −2 x_w + u`, `x' = −x/2 + x_w`, its Lyapunov equation solved by hand.
    #[test]
    fn scalar_weighted_gramian() {
        let f = Mat::from_fn(1, 1, |_, _| -0.5);
        let g = Mat::from_fn(1, 1, |_, _| 1.0);
        let h = Mat::from_fn(1, 1, |_, _| 1.0);
        let (aw, bw, cw, dw) = (
            Mat::from_fn(1, 1, |_, _| -2.0),
            Mat::from_fn(1, 1, |_, _| 1.0),
            Mat::from_fn(1, 1, |_, _| 1.0),
            Mat::<f64>::zeros(1, 1),
        );
        let w = System::new(aw.as_ref(), bw.as_ref(), cw.as_ref(), dw.as_ref(), "W").unwrap();
        let u = weighted_gramian(
            f.as_ref(),
            g.as_ref(),
            h.as_ref(),
            w,
            Uncertainty::Output,
            Par::Seq,
        )
        .unwrap();
        // X11 = 1/4, X12: −2.5 X12 + X11 = 0 → 0.1, X22: −X22 + 2 X12 = 0 → 0.2.
        assert!((u[(0, 0)] - 0.2).abs() < 1e-14);
        let y = weighted_gramian(
            f.as_ref(),
            g.as_ref(),
            h.as_ref(),
            w,
            Uncertainty::Input,
            Par::Seq,
        )
        .unwrap();
        assert!((y[(0, 0)] - 0.2).abs() < 1e-14);
    }

    /// The old dense path as reference: the plant block of the Lyapunov solution
    /// of the whole cascade `series(W, G_s)` (states `[x_W; x_G]`), `Output`;
    /// `Input` via the cascade `series(G_s, W)` (states `[x_G; x_W]`) and its
    /// observability equation.
    fn dense(
        f: &Mat<f64>,
        g: &Mat<f64>,
        h: &Mat<f64>,
        w: System<'_>,
        side: Uncertainty,
    ) -> Mat<f64> {
        let n = f.nrows();
        let zd = Mat::<f64>::zeros(h.nrows(), g.ncols());
        let plant = System::new(f.as_ref(), g.as_ref(), h.as_ref(), zd.as_ref(), "G_s").unwrap();
        let (x, at) = match side {
            Uncertainty::Output => {
                let (a, b, _, _) = series(w, plant).unwrap();
                let q = -(&b * b.transpose());
                (
                    solve_continuous_lyapunov_real(a.as_ref(), q.as_ref(), Par::Seq),
                    w.n(),
                )
            }
            Uncertainty::Input => {
                let (a, _, c, _) = series(plant, w).unwrap();
                let q = -(c.transpose() * &c);
                let at = a.transpose().to_owned();
                (
                    solve_continuous_lyapunov_real(at.as_ref(), q.as_ref(), Par::Seq),
                    0,
                )
            }
        };
        x.unwrap().x.as_ref().submatrix(at, at, n, n).to_owned()
    }

    #[test]
    fn weighted_gramian_matches_dense_cascade() {
        // A stable 5-state plant with 2 inputs and 3 outputs, weights with a pair of
        // complex poles and a feedthrough.
        let f = Mat::from_fn(5, 5, |i, j| {
            if i == j {
                -1.0 - i as f64
            } else {
                0.3 * ((3 * i + 7 * j) % 5) as f64 - 0.6
            }
        });
        let g = Mat::from_fn(5, 2, |i, j| ((i + 2 * j) % 3) as f64 - 0.5);
        let h = Mat::from_fn(3, 5, |i, j| ((2 * i + j) % 4) as f64 - 1.2);
        let aw = Mat::from_fn(3, 3, |i, j| match (i, j) {
            (0, 0) | (1, 1) => -0.5,
            (0, 1) => 2.0,
            (1, 0) => -2.0,
            (2, 2) => -3.0,
            _ => 0.1,
        });
        for side in [Uncertainty::Output, Uncertainty::Input] {
            let (k_in, k_out) = match side {
                Uncertainty::Output => (4, 2),
                Uncertainty::Input => (3, 2),
            };
            let bw = Mat::from_fn(3, k_in, |i, j| 0.5 * ((i + j) % 3) as f64 - 0.4);
            let cw = Mat::from_fn(k_out, 3, |i, j| ((i * j + 1) % 3) as f64 - 0.7);
            let dw = Mat::from_fn(k_out, k_in, |i, j| 0.2 * (i as f64 - j as f64));
            let w = System::new(aw.as_ref(), bw.as_ref(), cw.as_ref(), dw.as_ref(), "W").unwrap();
            let got =
                weighted_gramian(f.as_ref(), g.as_ref(), h.as_ref(), w, side, Par::Seq).unwrap();
            let reference = dense(&f, &g, &h, w, side);
            let err = (&got - &reference).norm_l2() / reference.norm_l2();
            assert!(err < 1e-12, "{side:?}: relative error {err:e}");
        }
    }

    #[test]
    fn project_picks_leading_eigenvectors() {
        let f = Mat::from_fn(2, 2, |i, j| if i == j { -1.0 - i as f64 } else { 0.0 });
        let g = Mat::from_fn(2, 1, |_, _| 1.0);
        let h = Mat::from_fn(1, 2, |_, j| 1.0 + j as f64);
        let u = Mat::from_fn(2, 2, |i, j| if i == j { 1.0 + 2.0 * i as f64 } else { 0.0 });
        let p = project(f.as_ref(), g.as_ref(), h.as_ref(), u.as_ref(), 1).unwrap();
        assert!((p.a[(0, 0)] + 2.0).abs() < 1e-14);
        assert!((p.b[(0, 0)] * p.c[(0, 0)] - 2.0).abs() < 1e-14);
        assert_eq!(p.eigenvalues, vec![3.0, 1.0]);
        assert!(project(f.as_ref(), g.as_ref(), h.as_ref(), u.as_ref(), 3).is_err());
        let bad = Mat::from_fn(2, 2, |i, j| if i == j { -1.0 } else { 0.0 });
        assert!(project(f.as_ref(), g.as_ref(), h.as_ref(), bad.as_ref(), 1).is_err());
    }
}
