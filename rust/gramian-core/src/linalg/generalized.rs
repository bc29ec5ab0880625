//! Generalized (bilinear / state-affine) Lyapunov and Stein equations: the
//! Gramians of bilinear and state-affine systems.
//!
//! * [`solve_generalized_stein`]: `A X Aᵀ + Σᵢ Nᵢ X Nᵢᵀ − X + Q = 0`
//!   (`trans`: `Aᵀ X A + Σᵢ Nᵢᵀ X Nᵢ − X + Q = 0`), Al-Baiyat's eqs. (7)/(8)
//!   with `Q = Σᵢ Bᵢ Bᵢᵀ`, resp. `Q = Cᵀ C`.
//! * [`solve_generalized_lyapunov`]: `A X + X Aᵀ + Σᵢ Nᵢ X Nᵢᵀ + Q = 0`
//!   (`trans`: `Aᵀ X + X A + Σᵢ Nᵢᵀ X Nᵢ + Q = 0`), the Gramians of the
//!   continuous bilinear system `x' = A x + Σ u_k N_k x + B u` with `Q = B Bᵀ`.
//!   Note the sign of `Q`: it is the Gramian convention (`+ Q = 0`), not
//!   scipy's `A X + X Aᵀ = Q`.
//!
//! Method (the fixed-point iteration of Damm / Benner–Damm, in the Schur basis):
//! with the ordinary Stein operator `L(X) = X − A X Aᵀ` (resp. the Lyapunov
//! operator `L(X) = −(A X + X Aᵀ)`) and `Π(X) = Σᵢ Nᵢ X Nᵢᵀ` the equation is
//! `L(X) = Q + Π(X)`. One real Schur form `A = Z T Zᵀ` is computed; with
//! `Y = Zᵀ X Z`, `Ñᵢ = Zᵀ Nᵢ Z` the iteration `Y₀ = 0`,
//! `Y_{k+1} = L_T⁻¹(Q̃ + Σ Ñᵢ Y_k Ñᵢᵀ)` solves one triangular Stein / Lyapunov
//! equation per step (the kernels of [`crate::linalg::lyapunov`]); no n²×n²
//! matrix is formed. Each iterate is symmetrized (the symmetric kernels return
//! exactly symmetric solutions).
//!
//! Existence: `L⁻¹` and `Π` are positive (they map the cone of positive
//! semidefinite matrices into itself) when `A` is stable. By the theory of
//! regular splittings of resolvent-positive operators (Damm, *Rational Matrix
//! Equations in Stochastic Control*, Thm. 3.2.10; Schneider's theorem), the
//! operator `W ↦ A W Aᵀ + Π(W)` has spectral radius < 1 (resp.
//! `W ↦ A W + W Aᵀ + Π(W)` is stable) if and only if `A` is stable (|λ| < 1,
//! resp. Re λ < 0) **and** `ρ(L⁻¹Π) < 1`. The kernels check the spectrum of `T`
//! and estimate `ρ(L⁻¹Π)` by a matrix-free power iteration started at the
//! identity (an interior point of the cone, so the trace ratios tend to `ρ`),
//! and refuse with [`GramianError::NotStable`] (a `ValueError` in Python)
//! quoting the estimate. `ρ(L⁻¹Π)` is also the contraction factor of the
//! fixed-point iteration: it converges linearly for every valid problem.
//!
//! Stopping: on the relative residual of the full equation, computed in the
//! original basis on the returned `X`,
//! `‖R‖_F / (‖Q‖_F + ‖X‖_F)` (Stein) and `‖R‖_F / (‖Q‖_F + 2‖A‖_F ‖X‖_F)`
//! (Lyapunov). Between these checks the cheap estimate `‖Π(Y_{k+1}) − Π(Y_k)‖_F`
//! (the residual left by the exact step) decides when to check. A residual that
//! stops decreasing fails with [`GramianError::NoConvergence`] naming the
//! residual reached.
//!
//! | here | counterpart |
//! | --- | --- |
//! | [`solve_generalized_stein`] | Al-Baiyat eqs. (7)/(8) (solved there by Kronecker products); M-M.E.S.S. `mess_lyap`-type bilinear Gramians |
//! | [`solve_generalized_lyapunov`] | Benner–Damm (2011) fixed-point iteration on `L⁻¹Π`; M-M.E.S.S. bilinear BT Gramians |
//! | inner step | SLICOT `SB03MX` / `SB03MY` (triangular Stein / Lyapunov) |

use crate::error::{require_shape, require_square, GramianError, Result};
use crate::linalg::lyapunov::{
    solve_triangular_discrete_lyapunov_real, solve_triangular_lyapunov_real,
};
use crate::linalg::schur::real_schur;
use crate::linalg::sylvester::{congruence, require_finite, Product, Scalar};
use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, MatRef, Par};

/// Which ordinary operator `L` the equation is built on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Time {
    /// `L(X) = X − A X Aᵀ`.
    Discrete,
    /// `L(X) = −(A X + X Aᵀ)`.
    Continuous,
}

/// Iteration controls of the generalized solvers.
#[derive(Debug, Clone, Copy)]
pub struct GeneralizedOptions {
    /// Relative residual of the full equation at which the iteration stops.
    pub tol: f64,
    /// Most fixed-point steps.
    pub max_iter: usize,
    /// Most power-iteration steps of the spectral-radius estimate.
    pub power_steps: usize,
}

impl Default for GeneralizedOptions {
    fn default() -> Self {
        Self {
            tol: 1e-13,
            max_iter: 20_000,
            power_steps: 200,
        }
    }
}

/// A generalized Gramian with the iteration's report.
#[derive(Debug, Clone)]
pub struct GeneralizedSolution {
    /// The symmetric solution `X`.
    pub x: Mat<f64>,
    /// Fixed-point steps taken.
    pub iterations: usize,
    /// Relative residual of the full equation (see the module doc).
    pub residual: f64,
    /// Estimate of `ρ(L⁻¹Π)` (0 when every `Nᵢ` is zero).
    pub spectral_radius: f64,
    /// Power-iteration steps spent on that estimate.
    pub power_steps: usize,
}

/// Solves `A X Aᵀ + Σᵢ Nᵢ X Nᵢᵀ − X + Q = 0` (`trans`: `Aᵀ X A + Σᵢ Nᵢᵀ X Nᵢ − X + Q = 0`)
/// for symmetric `Q`.
///
/// Fails with `NotStable` when `ρ(A) ≥ 1` or the estimate of `ρ(L⁻¹Π)` is ≥ 1
/// (no solution: the operator `W ↦ A W Aᵀ + Π(W)` has spectral radius ≥ 1), with
/// `InvalidInput` for wrong shapes, a non-symmetric `Q` or non-finite entries,
/// and with `NoConvergence` when the residual stalls above `opts.tol`.
pub fn solve_generalized_stein(
    a: MatRef<'_, f64>,
    n: &[MatRef<'_, f64>],
    q: MatRef<'_, f64>,
    trans: bool,
    opts: &GeneralizedOptions,
    par: Par,
) -> Result<GeneralizedSolution> {
    solve(a, n, q, trans, Time::Discrete, opts, par)
}

/// Solves `A X + X Aᵀ + Σᵢ Nᵢ X Nᵢᵀ + Q = 0` (`trans`: `Aᵀ X + X A + Σᵢ Nᵢᵀ X Nᵢ + Q = 0`)
/// for symmetric `Q`.
///
/// Fails with `NotStable` when `A` has an eigenvalue with Re λ ≥ 0 or the
/// estimate of `ρ(L⁻¹Π)` is ≥ 1 (the generalized Lyapunov operator is not
/// stable); otherwise as [`solve_generalized_stein`].
pub fn solve_generalized_lyapunov(
    a: MatRef<'_, f64>,
    n: &[MatRef<'_, f64>],
    q: MatRef<'_, f64>,
    trans: bool,
    opts: &GeneralizedOptions,
    par: Par,
) -> Result<GeneralizedSolution> {
    solve(a, n, q, trans, Time::Continuous, opts, par)
}

/// Shapes, finiteness and symmetry of the inputs; returns the order.
fn validate(a: MatRef<'_, f64>, n: &[MatRef<'_, f64>], q: MatRef<'_, f64>) -> Result<usize> {
    let order = require_square(a, "a")?;
    require_finite(a, "a")?;
    for (i, ni) in n.iter().enumerate() {
        require_shape(*ni, order, order, &format!("n_list[{i}]"))?;
        require_finite(*ni, &format!("n_list[{i}]"))?;
    }
    require_shape(q, order, order, "q")?;
    require_finite(q, "q")?;
    let tol = 1e-12 * q.norm_max();
    let symmetric = (0..order).all(|j| (0..j).all(|i| (q[(i, j)] - q[(j, i)]).abs() <= tol));
    if !symmetric {
        return Err(GramianError::InvalidInput(
            "q must be symmetric (the generalized Gramian equations are solved for symmetric Q)"
                .into(),
        ));
    }
    Ok(order)
}

/// Fails with `NotStable` unless `T` has |λ| < 1 (discrete) or Re λ < 0 (continuous).
fn require_stable(t: MatRef<'_, f64>, time: Time) -> Result<()> {
    let eig = <f64 as Scalar>::eigenvalues(t);
    match time {
        Time::Discrete => {
            let r = eig.iter().map(|l| l.re.hypot(l.im)).fold(0.0, f64::max);
            if r.partial_cmp(&1.0) != Some(std::cmp::Ordering::Less) {
                return Err(GramianError::NotStable(format!(
                    "A has spectral radius {r:.6} ≥ 1: the generalized Stein equation has no \
                     solution (the operator W ↦ A W Aᵀ + Σ Nᵢ W Nᵢᵀ has spectral radius ≥ 1)"
                )));
            }
        }
        Time::Continuous => {
            let r = eig.iter().map(|l| l.re).fold(f64::NEG_INFINITY, f64::max);
            if r.partial_cmp(&0.0) != Some(std::cmp::Ordering::Less) {
                return Err(GramianError::NotStable(format!(
                    "A has an eigenvalue with real part {r:.6e} ≥ 0: the generalized Lyapunov \
                     operator X ↦ A X + X Aᵀ + Σ Nᵢ X Nᵢᵀ is not stable"
                )));
            }
        }
    }
    Ok(())
}

/// The Schur-basis data of one equation: `T`, `Z`, `Ñᵢ = Zᵀ Nᵢ Z`.
struct Basis {
    t: Mat<f64>,
    z: Mat<f64>,
    n: Vec<Mat<f64>>,
    time: Time,
    par: Par,
}

impl Basis {
    /// `Π̃(Y) = Σ Ñᵢ Y Ñᵢᵀ` (symmetric `Y`; exactly symmetric result).
    fn pi(&self, y: MatRef<'_, f64>) -> Mat<f64> {
        let k = y.nrows();
        let mut s = Mat::<f64>::zeros(k, k);
        for ni in &self.n {
            let term = congruence(
                ni.transpose(),
                y,
                ni.transpose(),
                Product::Hermitian,
                self.par,
            );
            s += &term;
        }
        s
    }

    /// `L_T⁻¹(C)`: solves `Y − T Y Tᵀ = C` or `T Y + Y Tᵀ = −C` for symmetric `C`.
    fn l_inv(&self, mut c: Mat<f64>) -> Result<Mat<f64>> {
        match self.time {
            Time::Discrete => {
                solve_triangular_discrete_lyapunov_real(self.t.as_ref(), c.as_mut(), self.par)?;
            }
            Time::Continuous => {
                c *= faer::Scale(-1.0);
                solve_triangular_lyapunov_real(self.t.as_ref(), c.as_mut(), self.par)?;
            }
        }
        Ok(c)
    }

    /// Power-iteration estimate of `ρ(L⁻¹Π)` from `W₀ = I`: trace ratios, stopped
    /// once two consecutive ones differ by less than a tenth of their distance
    /// from 1 (the decision the estimate is for) or by 1e-3 relative.
    fn spectral_radius(&self, max_steps: usize) -> Result<(f64, usize)> {
        let k = self.t.nrows();
        if self.n.is_empty() || k == 0 {
            return Ok((0.0, 0));
        }
        let mut w = Mat::<f64>::identity(k, k);
        let mut trace_w = k as f64;
        let mut prev = f64::NAN;
        let mut est = 0.0;
        for step in 1..=max_steps.max(1) {
            let next = self.l_inv(self.pi(w.as_ref()))?;
            let trace_next: f64 = (0..k).map(|i| next[(i, i)]).sum();
            est = trace_next / trace_w;
            if !est.is_finite() || est <= 0.0 {
                // Π(W) = 0 on the whole cone interior means Π = 0.
                return Ok((est.max(0.0), step));
            }
            let delta = (est - prev).abs();
            if step >= 2 && (delta <= 0.1 * (1.0 - est).abs() || delta <= 1e-3 * est) {
                return Ok((est, step));
            }
            prev = est;
            // normalize to trace 1 (no overflow or underflow of the powers)
            w = next * faer::Scale(1.0 / trace_next);
            trace_w = 1.0;
        }
        Ok((est, max_steps))
    }
}

/// `‖R‖_F / scale` of the full equation on `x` in the original basis.
fn full_residual(
    a: MatRef<'_, f64>,
    n: &[MatRef<'_, f64>],
    q: MatRef<'_, f64>,
    x: MatRef<'_, f64>,
    time: Time,
    par: Par,
) -> f64 {
    let k = a.nrows();
    let mut r = q.to_owned();
    for ni in n {
        r += congruence(ni.transpose(), x, ni.transpose(), Product::Full, par);
    }
    let (xn, qn) = (x.norm_l2(), q.norm_l2());
    let scale = match time {
        Time::Discrete => {
            r += congruence(a.transpose(), x, a.transpose(), Product::Full, par);
            r -= x;
            qn + xn
        }
        Time::Continuous => {
            let mut ax = Mat::<f64>::zeros(k, k);
            matmul(ax.as_mut(), Accum::Replace, a, x, 1.0, par);
            r += &ax;
            r += ax.transpose();
            qn + 2.0 * a.norm_l2() * xn
        }
    };
    if scale > 0.0 {
        r.norm_l2() / scale
    } else {
        0.0
    }
}

fn solve(
    a: MatRef<'_, f64>,
    n: &[MatRef<'_, f64>],
    q: MatRef<'_, f64>,
    trans: bool,
    time: Time,
    opts: &GeneralizedOptions,
    par: Par,
) -> Result<GeneralizedSolution> {
    let order = validate(a, n, q)?;
    if opts.tol.is_nan() || opts.tol <= 0.0 {
        return Err(GramianError::InvalidInput(format!(
            "tol must be positive, got {}",
            opts.tol
        )));
    }
    // The transposed form is the plain one for Aᵀ, Nᵢᵀ.
    let (a, n): (MatRef<'_, f64>, Vec<MatRef<'_, f64>>) = if trans {
        (a.transpose(), n.iter().map(|m| m.transpose()).collect())
    } else {
        (a, n.to_vec())
    };
    if order == 0 {
        return Ok(GeneralizedSolution {
            x: Mat::zeros(0, 0),
            iterations: 0,
            residual: 0.0,
            spectral_radius: 0.0,
            power_steps: 0,
        });
    }
    let (t, z) = real_schur(a, par)?;
    require_stable(t.as_ref(), time)?;
    let nt: Vec<Mat<f64>> = n
        .iter()
        .map(|ni| congruence(z.as_ref(), *ni, z.as_ref(), Product::Full, par))
        .collect();
    let basis = Basis {
        t,
        z,
        n: nt,
        time,
        par,
    };
    let (rho, power_steps) = basis.spectral_radius(opts.power_steps)?;
    if rho.partial_cmp(&1.0) != Some(std::cmp::Ordering::Less) {
        return Err(GramianError::NotStable(format!(
            "no solution: the spectral radius of W ↦ L⁻¹(Σ Nᵢ W Nᵢᵀ) is estimated at {rho:.6} ≥ 1 \
             (power iteration, {power_steps} steps), so the operator {} is not {}",
            match time {
                Time::Discrete => "W ↦ A W Aᵀ + Σ Nᵢ W Nᵢᵀ",
                Time::Continuous => "W ↦ A W + W Aᵀ + Σ Nᵢ W Nᵢᵀ",
            },
            match time {
                Time::Discrete => "a contraction (spectral radius ≥ 1)",
                Time::Continuous => "stable",
            }
        )));
    }
    let qt = congruence(
        basis.z.as_ref(),
        q,
        basis.z.as_ref(),
        Product::Hermitian,
        par,
    );
    let qn = qt.norm_l2();
    let to_original = |y: &Mat<f64>| {
        congruence(
            basis.z.transpose(),
            y.as_ref(),
            basis.z.transpose(),
            Product::Hermitian,
            par,
        )
    };

    let mut s = Mat::<f64>::zeros(order, order); // Π̃(Y_k), Y₀ = 0
    let tn = basis.t.norm_l2();
    let mut best_cheap = f64::INFINITY;
    let mut since_improved = 0usize;
    let mut last = f64::INFINITY; // the latest full residual checked
    for k in 1..=opts.max_iter.max(1) {
        let y = basis.l_inv(&qt + &s)?;
        let s_new = if basis.n.is_empty() {
            Mat::zeros(order, order)
        } else {
            basis.pi(y.as_ref())
        };
        let yn = y.norm_l2();
        let scale = match time {
            Time::Discrete => qn + yn,
            Time::Continuous => qn + 2.0 * tn * yn,
        };
        let cheap = (&s_new - &s).norm_l2() / scale.max(f64::MIN_POSITIVE);
        s = s_new;
        if cheap <= opts.tol {
            let x = to_original(&y);
            let res = full_residual(a, &n, q, x.as_ref(), time, par);
            if res <= opts.tol {
                return Ok(GeneralizedSolution {
                    x,
                    iterations: k,
                    residual: res,
                    spectral_radius: rho,
                    power_steps,
                });
            }
            last = res;
        }
        if cheap < (1.0 - 1e-9) * best_cheap {
            best_cheap = cheap;
            since_improved = 0;
        } else {
            since_improved += 1;
        }
        if !cheap.is_finite() || since_improved >= 50 {
            let reached = if last.is_finite() { last } else { cheap };
            return Err(GramianError::NoConvergence(format!(
                "the generalized {} iteration stalled after {k} steps at relative residual \
                 {reached:.3e} > tol = {:.1e} (estimated contraction factor {rho:.4})",
                match time {
                    Time::Discrete => "Stein",
                    Time::Continuous => "Lyapunov",
                },
                opts.tol
            )));
        }
    }
    Err(GramianError::NoConvergence(format!(
        "the generalized {} iteration reached max_iter = {} steps with the relative residual \
         estimate {best_cheap:.3e} > tol = {:.1e} (estimated contraction factor {rho:.4})",
        match time {
            Time::Discrete => "Stein",
            Time::Continuous => "Lyapunov",
        },
        opts.max_iter,
        opts.tol
    )))
}

#[cfg(test)]
#[path = "generalized_tests.rs"]
mod tests;
