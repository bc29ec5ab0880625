//! Low-rank factors of both Gramians of a stable continuous-time system by the
//! matrix sign function (the dual factored Newton iteration): no Schur form, only
//! one LU-based inverse and a few products per step.
//!
//! For `A` Hurwitz, `B` n×m, `C` p×n, the Gramians solve
//!
//! ```text
//! A P + P Aᵀ + B Bᵀ = 0        Aᵀ Q + Q A + Cᵀ C = 0
//! ```
//!
//! and are returned as `P = R Rᵀ`, `Q = L Lᵀ` with thin factors `R` (n×r_c) and
//! `L` (n×r_o) of numerical rank (the columns of `R` and `L` are orthogonal).
//!
//! # The iteration
//!
//! With `A₀ = A`, `B₀ = B`, `C₀ = C` and a scaling `c_k > 0`,
//!
//! ```text
//! A_{k+1} = (A_k / c_k + c_k A_k⁻¹) / 2
//! B_{k+1} = [B_k,  c_k A_k⁻¹ B_k] / √(2 c_k)
//! C_{k+1} = [C_k;  c_k C_k A_k⁻¹] / √(2 c_k)
//! ```
//!
//! One inverse `A_k⁻¹` (partial-pivoting LU) serves the three updates.
//! Derivation of the constants: if `A_k P + P A_kᵀ + W_k = 0`, then
//! `A_k⁻¹ P + P A_k⁻ᵀ = −A_k⁻¹ W_k A_k⁻ᵀ`, so `P` also solves the equation with
//! `A_{k+1}` and `W_{k+1} = (W_k / c_k + c_k A_k⁻¹ W_k A_k⁻ᵀ) / 2`, which is
//! `B_{k+1} B_{k+1}ᵀ` for `W_k = B_k B_kᵀ`. The iterates `A_k` converge
//! (quadratically, Roberts 1980) to `sign(A) = −I`; in the limit `−2P + W_∞ = 0`,
//! i.e. `P = B_∞ B_∞ᵀ / 2`, so `R = B_∞ / √2`, and likewise `L = C_∞ᵀ / √2`.
//! More precisely `W_k / 2 − P = −((A_k + I) P + P (A_k + I)ᵀ) / 2`, so the
//! relative error of `R Rᵀ` is at most about `‖A_k + I‖₂`.
//!
//! * **Rank compression.** Each step doubles the columns of the factors; they are
//!   compressed after every step: `Z = Q T` (thin QR), `T = U Σ Vᵀ` (SVD of the
//!   small triangle), `Z ← Q U₁ Σ₁` keeping the singular values
//!   `σᵢ > τ σ₁`, `τ = 10⁻⁴ √(n ε)` by default ([`SignOptions::compression`] is
//!   the multiple of `√(n ε)`). `Z Zᵀ` changes by at most `τ² ‖Z‖₂²` (relative
//!   `≈ 10⁻⁸ n ε` in `P`: far below rounding). MORLAB uses `10⁻² √(n ε)`.
//! * **Scaling.** Frobenius-norm scaling `c_k = √(‖A_k‖_F / ‖A_k⁻¹‖_F)` (so that
//!   `A_k / c_k` and `c_k A_k⁻¹` have the same norm; Byers' `√(‖A⁻¹‖/‖A‖)` for the
//!   convention `(γ A + (γ A)⁻¹) / 2`, `γ = 1/c`) while
//!   `‖A_k + I‖_F > 10⁻² ‖A_k‖_F`, then `c_k = 1` (plain quadratic Newton).
//! * **Stopping.** The iteration has converged when
//!   `‖A_k + I‖_F ≤ tol ‖A_k‖_F` ([`SignOptions::tol`], default `10⁻⁶`); it then
//!   takes [`SignOptions::extra_steps`] more steps (default 2; quadratic
//!   convergence brings `10⁻⁶` to rounding level in two), cut short once
//!   `‖A_k + I‖_F ≤ 10 n ε ‖A_k‖_F`.
//! * **The last step by a series.** The step after which the iteration stops
//!   (the last extra step, or one whose result is predicted at rounding level:
//!   with `E = A_k + I`, `e = ‖E‖_F ≥ ‖E‖₂`, unscaled,
//!   `A_{k+1} + I = −E² (I − E)⁻¹ / 2`, so `‖A_{k+1} + I‖_F ≤ e² / (2 (1 − e))`)
//!   needs `A_k⁻¹` only on the factors and not `A_{k+1}`: when `e ≤ 10⁻²` it
//!   applies the Neumann series `A_k⁻¹ Z = −Σ_{j ≤ J} Eʲ Z` with the first `J`
//!   for which the remainder `e^{J+1} / (1 − e) ≤ ε` (relative to `‖Z‖₂`),
//!   provided its `J` products with the factors cost less than an inverse
//!   (`J (r_c + r_o) < n + r_c + r_o`; in practice `J = 1`, two products
//!   `E Z` instead of `2 n³` flops: one inverse in six saved).
//!   [`SignInfo::distance`] is then the bound above.
//!
//! # Certification
//!
//! The result is accepted only when every check passes; otherwise
//! [`SignInfo::failure`] says why and the caller falls back to the Schur path
//! ([`crate::linalg::hammarling`]), which is always accurate:
//!
//! * every `A_k` well conditioned: `1 / (‖A_k‖₁ ‖A_k⁻¹‖₁) ≥ rcond_min` (default
//!   `√ε`), computed exactly from the inverse; an eigenvalue close to the
//!   imaginary axis (relative to `‖A‖`) or a defective one there fails this;
//! * no stagnation: once `‖A_k + I‖_F ≤ 10⁻² ‖A_k‖_F` each step must at least halve
//!   it until `tol` is reached;
//! * convergence to `−I`: iterates that settle (`‖A_{k+1} − A_k‖_F ≤ 10⁻⁸ ‖A_k‖_F`)
//!   elsewhere mean eigenvalues in the closed right half-plane;
//! * at most [`SignOptions::max_iter`] steps (default 50);
//! * factor ranks at most [`SignOptions::max_rank_ratio`]` · n` (default `n/2`;
//!   never below `2(m + p)`): beyond, the QR and SVD of the `n × 2r` factors each
//!   step cost more than the Schur form they replace (measured: the ISS 12A
//!   model, n = 1412, ranks ≈ 1300, takes minutes), so the Schur path is used;
//! * the relative Lyapunov residuals
//!   `ρ_P = ‖A P + P Aᵀ + B Bᵀ‖_F / (2 ‖A‖_F ‖P‖_F + ‖B Bᵀ‖_F)` and the dual
//!   `ρ_Q` at most [`SignOptions::residual_max`] (default `10⁻¹¹`, a bound the
//!   Schur path meets on the test suites by two orders of magnitude, see the
//!   tests).
//!
//! The residual is computed in factored form: with `α = ‖A R‖_F / ‖R‖_F`,
//! `M = [A R / √α, √α R, B] = Q T` (thin QR) and
//! `A R Rᵀ + R Rᵀ Aᵀ + B Bᵀ = M J Mᵀ`, `J = [[0, I, 0], [I, 0, 0], [0, 0, I]]`,
//! so `ρ_P` needs only `‖T J Tᵀ‖_F` (`(2r+m)²` entries; the scaling by `α`
//! balances the two blocks so the rounding of the QR stays at
//! `ε ‖A‖ ‖P‖`). When `2r + m ≥ n` the n×n residual is formed instead (cheaper).
//!
//! | here | published / software counterpart |
//! | --- | --- |
//! | the sign iteration with scaling | Roberts 1980 (Int. J. Control 32); Byers 1987 (scaling) |
//! | factored Lyapunov solver, column compression | Benner, Quintana-Ortí 1999; Benner, Claver, Quintana-Ortí 1998 |
//! | dual iteration for both Gramians, balanced truncation | Benner, Quintana-Ortí, Quintana-Ortí 2000 |
//! | [`gramian_factors_sign`] | MORLAB `ml_lyap_sgn` / `ml_lyapdl_sgn` (continuous case) |
//! | the inverse | LAPACK `dgetrf` + `dgetri` |

use crate::error::{require_shape, require_square, GramianError, Result};
use crate::linalg::hammarling::require_finite;
use crate::linalg::threads::PARALLEL_MIN_ORDER;
use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::lu::partial_pivoting::{factor as lu, inverse as lu_inverse};
use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, MatRef, Par};
use std::fmt;

/// Tuning of [`gramian_factors_sign`]; see the module documentation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SignOptions {
    /// Converged when `‖A_k + I‖_F ≤ tol ‖A_k‖_F`.
    pub tol: f64,
    /// Steps taken after convergence (cut short at rounding level).
    pub extra_steps: usize,
    /// Maximum number of steps.
    pub max_iter: usize,
    /// Compression tolerance as a multiple of `√(n ε)` (relative to the largest
    /// singular value of the factor).
    pub compression: f64,
    /// Smallest accepted reciprocal 1-norm condition number of an iterate.
    pub rcond_min: f64,
    /// Largest accepted relative Lyapunov residual.
    pub residual_max: f64,
    /// Largest accepted factor rank as a fraction of n.
    pub max_rank_ratio: f64,
}

impl Default for SignOptions {
    fn default() -> Self {
        Self {
            tol: 1e-6,
            extra_steps: 2,
            max_iter: 50,
            compression: 1e-4,
            rcond_min: f64::EPSILON.sqrt(),
            residual_max: 1e-11,
            max_rank_ratio: 0.5,
        }
    }
}

/// Why a sign-function solve was not accepted (the caller falls back to the
/// Schur path).
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum SignFailure {
    /// The iterate of `step` (0 = `A` itself) has reciprocal condition number
    /// `rcond` below the threshold (0: singular): an eigenvalue of `A` is close to
    /// the imaginary axis, relative to `‖A‖`.
    IllConditioned { step: usize, rcond: f64 },
    /// `‖A_k + I‖_F / ‖A_k‖_F` stopped decreasing at `distance`.
    Stagnation { step: usize, distance: f64 },
    /// The iterates settled at a matrix other than `−I` (`distance` from it):
    /// `A` has eigenvalues in the closed right half-plane.
    WrongSign { step: usize, distance: f64 },
    /// A factor reached `rank` columns (more than the accepted fraction of n):
    /// the compressions would cost more than a Schur form.
    RankLimit { step: usize, rank: usize },
    /// The factors of `step` overflowed.
    Breakdown { step: usize },
    /// No convergence within the maximum number of steps.
    IterationLimit { steps: usize, distance: f64 },
    /// Converged, but a relative Lyapunov residual is above the threshold.
    Residual {
        controllability: f64,
        observability: f64,
    },
}

impl fmt::Display for SignFailure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            SignFailure::IllConditioned { step, rcond } => write!(
                f,
                "sign iteration: iterate {step} is singular or ill-conditioned (reciprocal condition number {rcond:.1e}); A has an eigenvalue close to the imaginary axis"
            ),
            SignFailure::Stagnation { step, distance } => write!(
                f,
                "sign iteration stagnated at step {step} (||A_k + I||_F / ||A_k||_F = {distance:.1e})"
            ),
            SignFailure::WrongSign { step, distance } => write!(
                f,
                "sign iteration converged at step {step} to a sign other than -I (distance {distance:.1e}); A is not Hurwitz"
            ),
            SignFailure::RankLimit { step, rank } => write!(
                f,
                "sign iteration: a Gramian factor reached rank {rank} at step {step}; the Schur path is cheaper for Gramians of high numerical rank"
            ),
            SignFailure::Breakdown { step } => {
                write!(f, "sign iteration: the factors overflowed at step {step}")
            }
            SignFailure::IterationLimit { steps, distance } => write!(
                f,
                "sign iteration did not converge in {steps} steps (||A_k + I||_F / ||A_k||_F = {distance:.1e}); slow convergence means an eigenvalue of A close to the imaginary axis"
            ),
            SignFailure::Residual {
                controllability,
                observability,
            } => write!(
                f,
                "sign iteration: relative Lyapunov residuals {controllability:.1e} (controllability), {observability:.1e} (observability) above the threshold"
            ),
        }
    }
}

/// What the iteration did.
#[derive(Debug, Clone, PartialEq)]
pub struct SignInfo {
    /// Number of steps taken (inverses, and a last step by the series).
    pub iterations: usize,
    /// Final `‖A_k + I‖_F / ‖A_k‖_F` (after a last step by the series, its
    /// upper bound).
    pub distance: f64,
    /// Smallest reciprocal condition number of the iterates.
    pub rcond: f64,
    /// Relative residuals `ρ_P`, `ρ_Q` (see the module documentation); NaN
    /// when the iteration gave up before convergence.
    pub residual_c: f64,
    pub residual_o: f64,
    /// Largest column counts of the factors during the iteration.
    pub max_rank_c: usize,
    pub max_rank_o: usize,
    /// `None` when the result is certified.
    pub failure: Option<SignFailure>,
}

/// `P = R Rᵀ`, `Q = L Lᵀ` and how they were obtained.
#[derive(Debug, Clone)]
pub struct SignFactors {
    /// n×r_c, orthogonal columns.
    pub r: Mat<f64>,
    /// n×r_o, orthogonal columns.
    pub l: Mat<f64>,
    pub info: SignInfo,
}

impl SignFactors {
    /// True when every check of the module documentation passed.
    pub fn is_certified(&self) -> bool {
        self.info.failure.is_none()
    }

    /// `self` if certified, else the error of [`SignFailure::to_error`].
    pub fn certified(self) -> Result<Self> {
        match self.info.failure {
            None => Ok(self),
            Some(f) => Err(f.to_error()),
        }
    }
}

impl SignFailure {
    /// The error of a forced sign solve that failed this way, with the reason:
    /// [`GramianError::Singular`] for an ill-conditioned iterate,
    /// [`GramianError::NotStable`] for a sign other than `−I`,
    /// [`GramianError::NoConvergence`] otherwise.
    pub fn to_error(self) -> GramianError {
        let msg = self.to_string();
        match self {
            SignFailure::IllConditioned { .. } => GramianError::Singular(msg),
            SignFailure::WrongSign { .. } => GramianError::NotStable(msg),
            _ => GramianError::NoConvergence(msg),
        }
    }
}

/// Gramian factors of the stable continuous-time `(A, B, C)` by the dual
/// factored sign iteration (see the module documentation): `P = R Rᵀ` with
/// `A P + P Aᵀ + B Bᵀ = 0` and `Q = L Lᵀ` with `Aᵀ Q + Q A + Cᵀ C = 0`.
///
/// `a` n×n, `b` n×m, `c` p×n (any n, m, p ≥ 0). Fails only on bad input (shapes,
/// non-finite entries); a numerical failure is reported in
/// [`SignInfo::failure`] with the factors as far as they got (not to be used:
/// see [`SignFactors::certified`]).
pub fn gramian_factors_sign(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    c: MatRef<'_, f64>,
    par: Par,
    opts: &SignOptions,
) -> Result<SignFactors> {
    let n = require_square(a, "a")?;
    require_shape(b, n, b.ncols(), "b")?;
    require_shape(c, c.nrows(), n, "c")?;
    for (x, name) in [(a, "a"), (b, "b"), (c, "c")] {
        require_finite(x, name)?;
    }
    let nf = n as f64;
    let eps = f64::EPSILON;
    let tau = opts.compression * (nf * eps).sqrt();
    let mut info = SignInfo {
        iterations: 0,
        distance: 0.0,
        rcond: 1.0,
        residual_c: 0.0,
        residual_o: 0.0,
        max_rank_c: 0,
        max_rank_o: 0,
        failure: None,
    };
    if n == 0 {
        return Ok(SignFactors {
            r: Mat::zeros(0, 0),
            l: Mat::zeros(0, 0),
            info,
        });
    }
    let mut ak = a.to_owned();
    let mut r = compress(b.to_owned(), tau, par)?;
    let mut l = compress(c.transpose().to_owned(), tau, par)?;
    info.max_rank_c = r.ncols();
    info.max_rank_o = l.ncols();
    let mut norms = IterateNorms::of(&ak);
    info.distance = norms.distance;
    let mut inverter = Inverter::new(n, par);
    let mut inv = Mat::<f64>::zeros(n, n);
    let mut scaling = true;
    let mut converged = false;
    let mut extra = 0;
    let mut failure = None;
    let rounding = 10.0 * nf * eps;
    loop {
        if info.iterations == opts.max_iter {
            failure = Some(SignFailure::IterationLimit {
                steps: info.iterations,
                distance: info.distance,
            });
            break;
        }
        let step = info.iterations;
        // The last step by the Neumann series of A_k⁻¹ when that is cheaper
        // than the inverse (see the module documentation).
        let last = converged && extra + 1 >= opts.extra_steps;
        if let Some(terms) = (!scaling)
            .then(|| neumann_terms(&norms, last, rounding, n, r.ncols() + l.ncols()))
            .flatten()
        {
            // E = A_k + I; A_k⁻¹ Z = −Σ_{j ≤ J} Eʲ Z up to rounding.
            for i in 0..n {
                ak[(i, i)] += 1.0;
            }
            let s = std::f64::consts::FRAC_1_SQRT_2;
            let (wr, wl) = (
                neumann_extend(&r, ak.as_ref(), terms, s, par),
                neumann_extend(&l, ak.transpose(), terms, s, par),
            );
            if !(wr.norm_l2().is_finite() && wl.norm_l2().is_finite()) {
                failure = Some(SignFailure::Breakdown { step });
                break;
            }
            r = compress(wr, tau, par)?;
            l = compress(wl, tau, par)?;
            info.max_rank_c = info.max_rank_c.max(r.ncols());
            info.max_rank_o = info.max_rank_o.max(l.ncols());
            info.iterations += 1;
            info.distance = norms.next_distance_bound(n);
            let rank = r.ncols().max(l.ncols());
            if rank as f64 > opts.max_rank_ratio * nf && rank > 2 * (b.ncols() + c.nrows()) {
                failure = Some(SignFailure::RankLimit { step, rank });
            }
            break;
        }
        if !inverter.invert(&ak, &mut inv, par) {
            failure = Some(SignFailure::IllConditioned { step, rcond: 0.0 });
            break;
        }
        let (inv_norm1, inv_fro) = norm1_and_frobenius(inv.as_ref());
        let rcond = if inv_fro.is_finite() {
            1.0 / (norms.norm1 * inv_norm1)
        } else {
            0.0
        };
        info.rcond = info.rcond.min(rcond);
        if rcond.is_nan() || rcond < opts.rcond_min {
            failure = Some(SignFailure::IllConditioned { step, rcond });
            break;
        }
        let ck = if scaling {
            (norms.frobenius / inv_fro).sqrt()
        } else {
            1.0
        };
        let s = 1.0 / (2.0 * ck).sqrt();
        // [Z, c A⁻¹ Z] / √(2c) for R, [Z, c A⁻ᵀ Z] / √(2c) for L = Cᵀ.
        let extend = |z: &Mat<f64>, op: MatRef<'_, f64>| {
            let k = z.ncols();
            let mut w = Mat::<f64>::zeros(n, 2 * k);
            w.as_mut().subcols_mut(0, k).copy_from(z.as_ref());
            matmul(
                w.as_mut().subcols_mut(k, k),
                Accum::Replace,
                op,
                z.as_ref(),
                ck,
                par,
            );
            w *= faer::Scale(s);
            w
        };
        let (wr, wl) = (extend(&r, inv.as_ref()), extend(&l, inv.transpose()));
        if !(wr.norm_l2().is_finite() && wl.norm_l2().is_finite()) {
            failure = Some(SignFailure::Breakdown { step });
            break;
        }
        r = compress(wr, tau, par)?;
        l = compress(wl, tau, par)?;
        info.max_rank_c = info.max_rank_c.max(r.ncols());
        info.max_rank_o = info.max_rank_o.max(l.ncols());
        let rank = r.ncols().max(l.ncols());
        if rank as f64 > opts.max_rank_ratio * nf && rank > 2 * (b.ncols() + c.nrows()) {
            failure = Some(SignFailure::RankLimit { step, rank });
            break;
        }
        // A_{k+1} = (A_k / c + c A_k⁻¹) / 2 in place, and its change.
        let change = update(&mut ak, &inv, ck);
        norms = IterateNorms::of(&ak);
        let previous = info.distance;
        info.distance = norms.distance;
        info.iterations += 1;
        if !info.distance.is_finite() {
            failure = Some(SignFailure::IllConditioned { step, rcond: 0.0 });
            break;
        }
        if info.distance <= 1e-2 {
            scaling = false;
        }
        if converged {
            extra += 1;
            if extra >= opts.extra_steps || info.distance <= rounding {
                break;
            }
            continue;
        }
        if info.distance <= opts.tol {
            converged = true;
            if opts.extra_steps == 0 || info.distance <= rounding {
                break;
            }
            continue;
        }
        if change <= 1e-8 {
            failure = Some(SignFailure::WrongSign {
                step: info.iterations,
                distance: info.distance,
            });
            break;
        }
        if previous <= 1e-2 && info.distance > 0.5 * previous {
            failure = Some(SignFailure::Stagnation {
                step: info.iterations,
                distance: info.distance,
            });
            break;
        }
    }
    drop(inv);
    drop(ak);
    let half = faer::Scale(std::f64::consts::FRAC_1_SQRT_2);
    r *= half;
    l *= half;
    if failure.is_none() {
        info.residual_c = lyapunov_residual(a, r.as_ref(), b, par);
        info.residual_o = lyapunov_residual(a.transpose(), l.as_ref(), c.transpose(), par);
        let worst = info.residual_c.max(info.residual_o);
        if worst.is_nan() || worst > opts.residual_max {
            failure = Some(SignFailure::Residual {
                controllability: info.residual_c,
                observability: info.residual_o,
            });
        }
    } else {
        info.residual_c = f64::NAN;
        info.residual_o = f64::NAN;
    }
    info.failure = failure;
    Ok(SignFactors { r, l, info })
}

/// Norms of an iterate `A_k` (one pass over it).
#[derive(Debug, Clone, Copy)]
struct IterateNorms {
    /// `‖A_k‖₁` (largest absolute column sum).
    norm1: f64,
    /// `‖A_k‖_F`.
    frobenius: f64,
    /// `‖A_k + I‖_F / ‖A_k‖_F`.
    distance: f64,
}

impl IterateNorms {
    fn of(a: &Mat<f64>) -> Self {
        let (mut norm1, mut sq, mut shifted) = (0.0f64, 0.0f64, 0.0f64);
        for j in 0..a.ncols() {
            let col = a.col_as_slice(j);
            // ‖A + I‖_F² differs from ‖A‖_F² only in the diagonal entry; the
            // off-diagonal squares are summed apart (no cancellation when A ≈ −I).
            let (mut abs, mut off) = (0.0, 0.0);
            for (i, &x) in col.iter().enumerate() {
                abs += x.abs();
                if i != j {
                    off += x * x;
                }
            }
            norm1 = norm1.max(abs);
            let d = col.get(j).copied().unwrap_or(0.0);
            sq += off + d * d;
            shifted += off + (d + 1.0) * (d + 1.0);
        }
        let frobenius = sq.sqrt();
        Self {
            norm1,
            frobenius,
            distance: shifted.sqrt() / frobenius,
        }
    }

    /// `e = ‖A_k + I‖_F` (≥ `‖E‖₂` for `E = A_k + I`).
    fn shift_norm(&self) -> f64 {
        self.distance * self.frobenius
    }

    /// Upper bound on `‖A_{k+1} + I‖_F / ‖A_{k+1}‖_F` after an unscaled step:
    /// `A_{k+1} + I = −E² (I − E)⁻¹ / 2`, so `‖A_{k+1} + I‖_F ≤ e² / (2 (1 − e))`,
    /// and `‖A_{k+1}‖_F ≥ √n − ‖A_{k+1} + I‖_F`.
    fn next_distance_bound(&self, n: usize) -> f64 {
        let e = self.shift_norm();
        let next = e * e / (2.0 * (1.0 - e));
        next / ((n as f64).sqrt() - next)
    }
}

/// Number `J` of terms of the Neumann series `A_k⁻¹ Z = −Σ_{j ≤ J} Eʲ Z`
/// (`E = A_k + I`) for the last step, or `None` when the inverse is used: the
/// series is used only for the step after which the iteration stops (`last`,
/// or the predicted distance at rounding level), with `e = ‖E‖_F ≤ 10⁻²`, a
/// truncation error `e^{J+1} / (1 − e) ≤ ε`, and when its `J` products with the
/// `k` factor columns (`2 n² k J` flops) cost less than the inverse and one
/// product (`2 n³ + 2 n² k`).
fn neumann_terms(
    norms: &IterateNorms,
    last: bool,
    rounding: f64,
    n: usize,
    k: usize,
) -> Option<usize> {
    let e = norms.shift_norm();
    if e.is_nan() || e > 1e-2 || !(last || norms.next_distance_bound(n) <= rounding) {
        return None;
    }
    let mut terms = 1;
    let mut tail = e * e / (1.0 - e);
    while tail > f64::EPSILON {
        terms += 1;
        tail *= e;
    }
    ((terms - 1) * k < n).then_some(terms)
}

/// `[Z, −Σ_{j ≤ J} Eʲ Z] · s` (`op = E` or `Eᵀ`, `Z` n×k).
fn neumann_extend(z: &Mat<f64>, op: MatRef<'_, f64>, terms: usize, s: f64, par: Par) -> Mat<f64> {
    let (n, k) = z.shape();
    let mut term = z.clone();
    let mut sum = z.clone();
    let mut next = Mat::<f64>::zeros(n, k);
    for _ in 0..terms {
        matmul(next.as_mut(), Accum::Replace, op, term.as_ref(), 1.0, par);
        std::mem::swap(&mut term, &mut next);
        sum += &term;
    }
    let mut w = Mat::<f64>::zeros(n, 2 * k);
    w.as_mut().subcols_mut(0, k).copy_from(z.as_ref());
    w.as_mut().subcols_mut(k, k).copy_from(sum.as_ref());
    w *= faer::Scale(s);
    for j in k..2 * k {
        for x in w.col_as_slice_mut(j) {
            *x = -*x;
        }
    }
    w
}

/// `A ← (A / c + c A⁻¹) / 2` in place (one pass); returns
/// `‖A_new − A_old‖_F / ‖A_new‖_F`.
fn update(a: &mut Mat<f64>, inv: &Mat<f64>, c: f64) -> f64 {
    let (h, hc) = (0.5 / c, 0.5 * c);
    let (mut change, mut size) = (0.0f64, 0.0f64);
    for j in 0..a.ncols() {
        for (x, &y) in a.col_as_slice_mut(j).iter_mut().zip(inv.col_as_slice(j)) {
            let new = h * *x + hc * y;
            let d = new - *x;
            change += d * d;
            size += new * new;
            *x = new;
        }
    }
    (change / size).sqrt()
}

/// `(‖A‖₁, ‖A‖_F)` in one pass.
fn norm1_and_frobenius(a: MatRef<'_, f64>) -> (f64, f64) {
    let (mut norm1, mut sq) = (0.0f64, 0.0f64);
    for col in a.col_iter() {
        let (mut abs, mut s2) = (0.0, 0.0);
        for &x in col.iter() {
            abs += x.abs();
            s2 += x * x;
        }
        norm1 = norm1.max(abs);
        sq += s2;
    }
    (norm1, sq.sqrt())
}

/// The LU-based inverse with its buffers kept across the steps.
struct Inverter {
    factors: Mat<f64>,
    perm: Vec<usize>,
    perm_inv: Vec<usize>,
    mem: MemBuffer,
}

impl Inverter {
    fn new(n: usize, par: Par) -> Self {
        Self {
            factors: Mat::zeros(n, n),
            perm: vec![0; n],
            perm_inv: vec![0; n],
            mem: MemBuffer::new(
                lu::lu_in_place_scratch::<usize, f64>(n, n, par, Default::default())
                    .or(lu_inverse::inverse_scratch::<usize, f64>(n, par)),
            ),
        }
    }

    /// `out ← A⁻¹` by partial-pivoting LU (`A` and `out` n×n, the `n` of
    /// [`Inverter::new`]); false when a pivot is zero.
    fn invert(&mut self, a: &Mat<f64>, out: &mut Mat<f64>, par: Par) -> bool {
        let n = a.nrows();
        self.factors.copy_from(a);
        let (_, p) = lu::lu_in_place(
            self.factors.as_mut(),
            &mut self.perm,
            &mut self.perm_inv,
            par,
            MemStack::new(&mut self.mem),
            Default::default(),
        );
        if (0..n).any(|i| self.factors[(i, i)] == 0.0) {
            return false;
        }
        // `inverse` reads the strictly lower part of its `L` argument (unit
        // diagonal implied) and the upper triangle of `U`: both live in `factors`.
        lu_inverse::inverse(
            out.as_mut(),
            self.factors.as_ref(),
            self.factors.as_ref(),
            p,
            par,
            MemStack::new(&mut self.mem),
        );
        true
    }
}

/// 1-norm (largest absolute column sum).
pub(crate) fn norm1(a: MatRef<'_, f64>) -> f64 {
    norm1_and_frobenius(a).0
}

/// Column compression of `Z` (n×k): `Z = Q T`, `T = U Σ Vᵀ`, returns `Q U₁ Σ₁`
/// with the singular values `σᵢ > tau σ₁` (n×0 for `Z = 0`).
///
/// In place and with `par` throughout: the QR factorization overwrites `Z`,
/// the SVD of the small triangle computes no `V`, and `Q` is never formed (its
/// Householder reflectors are applied to `[U₁ Σ₁; 0]`).
pub(crate) fn compress(mut z: Mat<f64>, tau: f64, par: Par) -> Result<Mat<f64>> {
    use faer::linalg::householder::{
        apply_block_householder_sequence_on_the_left_in_place_scratch as apply_scratch,
        apply_block_householder_sequence_on_the_left_in_place_with_conj as apply_q,
    };
    use faer::linalg::qr::no_pivoting::factor::{
        qr_in_place, qr_in_place_scratch, recommended_block_size,
    };
    use faer::linalg::svd::{svd, svd_scratch, ComputeSvdVectors};
    let (n, k) = z.shape();
    if n == 0 || k == 0 {
        return Ok(Mat::zeros(n, 0));
    }
    let size = n.min(k);
    let svd_par = if size < PARALLEL_MIN_ORDER {
        Par::Seq
    } else {
        par
    };
    let block = recommended_block_size::<f64>(n, k);
    let mut coeff = Mat::<f64>::zeros(block, size);
    let mut mem = MemBuffer::new(StackReq::any_of(&[
        qr_in_place_scratch::<f64>(n, k, block, par, Default::default()),
        svd_scratch::<f64>(
            size,
            k,
            ComputeSvdVectors::Thin,
            ComputeSvdVectors::No,
            svd_par,
            Default::default(),
        ),
        apply_scratch::<f64>(n, block, size),
    ]));
    qr_in_place(
        z.as_mut(),
        coeff.as_mut(),
        par,
        MemStack::new(&mut mem),
        Default::default(),
    );
    // T: the upper trapezoid of the first `size` rows (the reflectors below).
    let t = Mat::<f64>::from_fn(size, k, |i, j| if i <= j { z[(i, j)] } else { 0.0 });
    let mut sv = faer::Col::<f64>::zeros(size);
    let mut u = Mat::<f64>::zeros(size, size);
    svd(
        t.as_ref(),
        sv.as_diagonal_mut(),
        Some(u.as_mut()),
        None,
        svd_par,
        MemStack::new(&mut mem),
        Default::default(),
    )
    .map_err(|_| {
        GramianError::NoConvergence(
            "sign iteration: the SVD in the factor compression did not converge".into(),
        )
    })?;
    let top = sv[0];
    let keep = (0..size)
        .take_while(|&i| top > 0.0 && sv[i] > tau * top)
        .count();
    // [U₁ Σ₁; 0], then Q applied in place.
    let mut out = Mat::<f64>::zeros(n, keep);
    for j in 0..keep {
        for i in 0..size {
            out[(i, j)] = u[(i, j)] * sv[j];
        }
    }
    apply_q(
        z.as_ref().subcols(0, size),
        coeff.as_ref(),
        faer::Conj::No,
        out.as_mut(),
        par,
        MemStack::new(&mut mem),
    );
    Ok(out)
}

/// `ρ = ‖op X + X opᵀ + F Fᵀ‖_F / (2 ‖op‖_F ‖X‖_F + ‖F Fᵀ‖_F)` for `X = Z Zᵀ`
/// (see the module documentation for the factored form).
pub(crate) fn lyapunov_residual(
    op: MatRef<'_, f64>,
    z: MatRef<'_, f64>,
    f: MatRef<'_, f64>,
    par: Par,
) -> f64 {
    let (n, k, m) = (z.nrows(), z.ncols(), f.ncols());
    let gram = |x: MatRef<'_, f64>| {
        let mut g = Mat::<f64>::zeros(x.ncols(), x.ncols());
        matmul(g.as_mut(), Accum::Replace, x.transpose(), x, 1.0, par);
        g
    };
    let (nx, nff) = (gram(z).norm_l2(), gram(f).norm_l2());
    let scale = 2.0 * op.norm_l2() * nx + nff;
    if scale.is_nan() || scale <= 0.0 {
        return 0.0;
    }
    let mut az = Mat::<f64>::zeros(n, k);
    matmul(az.as_mut(), Accum::Replace, op, z, 1.0, par);
    let res = if 2 * k + m < n {
        let alpha = if k > 0 && az.norm_l2() > 0.0 {
            az.norm_l2() / z.norm_l2()
        } else {
            1.0
        };
        let (sa, sz) = (1.0 / alpha.sqrt(), alpha.sqrt());
        let w = 2 * k + m;
        let mmat = Mat::<f64>::from_fn(n, w, |i, j| {
            if j < k {
                sa * az[(i, j)]
            } else if j < 2 * k {
                sz * z[(i, j - k)]
            } else {
                f[(i, j - 2 * k)]
            }
        });
        let t = triangle_of_qr(mmat, par);
        let t = t.as_ref();
        // T J Tᵀ = T₁ T₂ᵀ + T₂ T₁ᵀ + T₃ T₃ᵀ.
        let (t1, t2, t3) = (t.subcols(0, k), t.subcols(k, k), t.subcols(2 * k, m));
        let mut s = Mat::<f64>::zeros(t.nrows(), t.nrows());
        matmul(s.as_mut(), Accum::Replace, t1, t2.transpose(), 1.0, par);
        matmul(s.as_mut(), Accum::Add, t2, t1.transpose(), 1.0, par);
        matmul(s.as_mut(), Accum::Add, t3, t3.transpose(), 1.0, par);
        s.norm_l2()
    } else {
        let mut s = Mat::<f64>::zeros(n, n);
        matmul(
            s.as_mut(),
            Accum::Replace,
            az.as_ref(),
            z.transpose(),
            1.0,
            par,
        );
        matmul(s.as_mut(), Accum::Add, z, az.transpose(), 1.0, par);
        matmul(s.as_mut(), Accum::Add, f, f.transpose(), 1.0, par);
        s.norm_l2()
    };
    res / scale
}

/// The triangle `T` (w×w) of the thin QR factorization `M = Q T` (`M` n×w,
/// `n ≥ w`), in place and with `par`; `Q` is not formed.
fn triangle_of_qr(mut m: Mat<f64>, par: Par) -> Mat<f64> {
    use faer::linalg::qr::no_pivoting::factor::{
        qr_in_place, qr_in_place_scratch, recommended_block_size,
    };
    let (n, w) = m.shape();
    let size = n.min(w);
    if size == 0 {
        return Mat::zeros(size, w);
    }
    let block = recommended_block_size::<f64>(n, w);
    let mut coeff = Mat::<f64>::zeros(block, size);
    let mut mem = MemBuffer::new(qr_in_place_scratch::<f64>(
        n,
        w,
        block,
        par,
        Default::default(),
    ));
    qr_in_place(
        m.as_mut(),
        coeff.as_mut(),
        par,
        MemStack::new(&mut mem),
        Default::default(),
    );
    Mat::<f64>::from_fn(size, w, |i, j| if i <= j { m[(i, j)] } else { 0.0 })
}

#[cfg(test)]
#[path = "sign_tests.rs"]
mod tests;
