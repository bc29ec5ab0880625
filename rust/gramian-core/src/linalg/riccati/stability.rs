//! The stabilization check of a computed Riccati solution: the eigenvalues of its
//! closed loop, not the ones the Schur method selected.
//!
//! The Schur method picks `n` stable eigenvalues of the Hamiltonian matrix (or
//! symplectic pencil); the closed loop of `X = U₂ U₁⁻¹` has exactly those only
//! in exact arithmetic. When `U₁` is ill conditioned (the problem is close to
//! one without a stabilizing solution: unstable modes barely reachable from
//! `B`, `‖X‖` huge) the computed `X` can be far from them, and the Newton steps
//! that follow converge to whatever solution is nearest, stabilizing or not. So
//! the returned `X` is checked on its closed loop `Â_k = (A − B K) E⁻¹` (similar
//! to `E⁻¹ (A − B K)`, `K` the gain of [`super::newton`]), balanced by a
//! diagonal similarity (powers of two, [`super::scaling::balance_nonnegative`]
//! on `|Â_k|`).
//!
//! The decision is relative to the scale and to the sensitivity of the
//! closed-loop spectrum. The computed eigenvalues are those of `Â_k + E` with
//! `‖E‖ ≈ ε ‖Â_k‖_F` (backward stability of the QR algorithm, after the
//! rounding of `A − B K` itself), so an eigenvalue `λ_i` with condition number
//! `κ_i = ‖y_i‖ ‖x_i‖ / |y_iᴴ x_i|` (left and right eigenvectors) is uncertain
//! by about `κ_i ε ‖Â_k‖_F` (LAPACK's bound `ε ‖A‖ / s_i` of `dtrsna`), and in
//! any case by the floor `δ = 10 n ε ‖Â_k‖_F` (the same rule as the
//! Hamiltonian eigenvalues' in [`super::subspace`]): `u_i = max(δ, κ_i ε ‖Â_k‖_F)`.
//! With the stability margin `m_i = −Re λ_i` (continuous) or `m_i = 1 − |λ_i|`
//! (discrete):
//!
//! 1. `m_i > u_i` for every `i`: `X` is stabilizing (the usual case, also for a
//!    huge, ill-conditioned `X` whose closed-loop eigenvalues are far from the
//!    boundary relative to their sensitivity);
//! 2. `m_i ≤ −u_i` for some `i`: that eigenvalue is unstable beyond its
//!    rounding uncertainty, `X` is not stabilizing: `Singular`;
//! 3. otherwise the first-order bounds cannot decide (an eigenvalue within its
//!    uncertainty of the boundary, or sensitive eigenvalues of a strongly
//!    non-normal closed loop, whose `κ_i` overstate how far they can move: the
//!    closed loops of barely stabilizable problems have `κ_i` up to 1e9 and
//!    still a distance to instability of 20 `ε ‖Â_k‖_F`). Then the distance to
//!    instability itself decides, against `β₀ = 10 ε ‖Â_k‖_F`:
//!    * continuous: Byers' test (1988): `β(Â_k) = min_ω σ_min(Â_k − iωI) ≤ β₀`
//!      iff the Hamiltonian matrix `[Â_k  −β₀ I; β₀ I  −Â_kᵀ]` has an eigenvalue
//!      on the imaginary axis; `X` is accepted iff all its eigenvalues are
//!      farther than `10·2n·ε` times its norm from the axis;
//!    * discrete: a Lyapunov certificate, `P` from `Â_kᵀ P Â_k − P = −I` with
//!      residual `R`: when `P` is positive definite every `Â_k + Δ` with
//!      `‖Δ‖ < r = √(‖Â_k‖² + (1 − ‖R‖)/‖P‖) − ‖Â_k‖` is stable
//!      (`(Â_k + Δ)ᵀ P (Â_k + Δ) − P` stays negative definite; Frobenius norms
//!      as upper bounds of the 2-norms); `X` is accepted iff `r > β₀`, or
//!      else iff every margin exceeds the floor, `m_i > δ`. The certificate
//!      alone would refuse strongly non-normal stable loops (DAREX 12,
//!      `Â = [0 1e6; 0 0]`: `r = 5e-19` while the true distance to
//!      instability is 1e-6), so in discrete time an eigenvalue undecided by
//!      its first-order bound is refused only when it is within the floor `δ`
//!      of the unit circle; a discrete analogue of Byers' test (unimodular
//!      eigenvalues of a symplectic pencil) is not implemented.
//!
//! So an `X` is accepted only when its closed loop is stable together with
//! everything within its rounding uncertainty (case 1 to first order, case 3
//! by a distance to instability), and refused when it is within rounding distance of an
//! unstable matrix (then it is not numerically distinguishable from a
//! non-stabilizing one). The threshold scales with `‖Â_k‖` and with each
//! eigenvalue's sensitivity, not with an absolute level: a truly stabilizing `X`
//! of an ill-conditioned problem whose closed loop has entries of order 1e7 and
//! eigenvalues of order 1e-2 is accepted when those eigenvalues are well
//! conditioned, and refused when `κ_i ε ‖Â_k‖` exceeds their margin.
//!
//! | here | LAPACK / paper |
//! | --- | --- |
//! | [`require_stabilizing`] | `dgebal` (`job = 'S'`) + `dgeev` (`jobvl = jobvr = 'V'`) + `dtrsna` (`job = 'E'`) on the closed loop |
//! | case 3, continuous | Byers 1988, "A bisection method for measuring the distance of a stable matrix to the unstable matrices" (one step of it) |
//! | case 3, discrete | Lyapunov (Stein) stability certificate |

use super::newton::ClosedLoop;
use crate::error::{GramianError, Result};
use crate::linalg::lyapunov::{solve_continuous_lyapunov_real, solve_discrete_lyapunov_real};
use faer::diag::Diag;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::evd::{evd_real, evd_scratch, ComputeEigenvectors};
use faer::linalg::matmul::matmul;
use faer::{c64, Accum, ColRef, Mat, MatRef, Par, Side};

/// Continuous or discrete time: which stability region.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Time {
    Continuous,
    Discrete,
}

/// An eigenvalue and its condition number `κ = ‖y‖ ‖x‖ / |yᴴ x|` (infinite for
/// a numerically defective one).
#[derive(Clone, Copy, Debug)]
struct Eigen {
    lambda: c64,
    kappa: f64,
}

/// `κ` of the eigenvalue with right eigenvector `xr + i xi` and left eigenvector
/// `yr + i yi` (`xi = yi = 0` for a real one).
fn condition(
    xr: ColRef<'_, f64>,
    xi: ColRef<'_, f64>,
    yr: ColRef<'_, f64>,
    yi: ColRef<'_, f64>,
) -> f64 {
    let dot = |u: ColRef<'_, f64>, v: ColRef<'_, f64>| -> f64 {
        (0..u.nrows()).map(|i| u[i] * v[i]).sum()
    };
    // yᴴ x = (yrᵀ xr + yiᵀ xi) + i (yrᵀ xi − yiᵀ xr)
    let re = dot(yr, xr) + dot(yi, xi);
    let im = dot(yr, xi) - dot(yi, xr);
    let nx = (xr.squared_norm_l2() + xi.squared_norm_l2()).sqrt();
    let ny = (yr.squared_norm_l2() + yi.squared_norm_l2()).sqrt();
    let k = nx * ny / re.hypot(im);
    if k.is_nan() {
        f64::INFINITY
    } else {
        k.max(1.0)
    }
}

/// Eigenvalues and their condition numbers of a real square matrix with finite
/// entries (Hessenberg reduction, QR iteration, left and right eigenvectors).
fn eigen(a: MatRef<'_, f64>, par: Par) -> Result<Vec<Eigen>> {
    let n = a.nrows();
    let mut re = Diag::<f64>::zeros(n);
    let mut im = Diag::<f64>::zeros(n);
    let mut ul = Mat::<f64>::zeros(n, n);
    let mut ur = Mat::<f64>::zeros(n, n);
    let mut mem = MemBuffer::new(evd_scratch::<f64>(
        n,
        ComputeEigenvectors::Yes,
        ComputeEigenvectors::Yes,
        par,
        Default::default(),
    ));
    evd_real(
        a,
        re.as_mut(),
        im.as_mut(),
        Some(ul.as_mut()),
        Some(ur.as_mut()),
        par,
        MemStack::new(&mut mem),
        Default::default(),
    )
    .map_err(|_| {
        GramianError::NoConvergence(
            "the eigenvalues of the closed loop A − B K of the computed Riccati solution \
             did not converge"
                .into(),
        )
    })?;
    let zero = Mat::<f64>::zeros(n, 1);
    let zero = zero.col(0);
    let mut out = Vec::with_capacity(n);
    let mut i = 0;
    while i < n {
        let lambda = c64::new(re[i], im[i]);
        // A complex pair is stored as (re, im) columns i, i+1 (LAPACK's layout);
        // `i + 1 < n` guards the index should the pair be cut off.
        if im[i] != 0.0 && i + 1 < n {
            let kappa = condition(ur.col(i), ur.col(i + 1), ul.col(i), ul.col(i + 1));
            out.push(Eigen { lambda, kappa });
            out.push(Eigen {
                lambda: c64::new(re[i + 1], im[i + 1]),
                kappa,
            });
            i += 2;
        } else {
            let kappa = condition(ur.col(i), zero, ul.col(i), zero);
            out.push(Eigen { lambda, kappa });
            i += 1;
        }
    }
    Ok(out)
}

/// Byers' test (case 3, continuous): whether the distance to instability of
/// `a` exceeds `beta`, i.e. `[a −βI; βI −aᵀ]` has no eigenvalue within
/// `10·2n·ε` times its Frobenius norm of the imaginary axis.
fn distance_exceeds(a: MatRef<'_, f64>, beta: f64, par: Par) -> Result<bool> {
    let n = a.nrows();
    let h = Mat::from_fn(2 * n, 2 * n, |i, j| match (i < n, j < n) {
        (true, true) => a[(i, j)],
        (false, false) => -a[(j - n, i - n)],
        (true, false) if j - n == i => -beta,
        (false, true) if i - n == j => beta,
        _ => 0.0,
    });
    let tau = 10.0 * (2 * n) as f64 * f64::EPSILON * h.norm_l2();
    let mut re = Diag::<f64>::zeros(2 * n);
    let mut im = Diag::<f64>::zeros(2 * n);
    let mut mem = MemBuffer::new(evd_scratch::<f64>(
        2 * n,
        ComputeEigenvectors::No,
        ComputeEigenvectors::No,
        par,
        Default::default(),
    ));
    evd_real(
        h.as_ref(),
        re.as_mut(),
        im.as_mut(),
        None,
        None,
        par,
        MemStack::new(&mut mem),
        Default::default(),
    )
    .map_err(|_| {
        GramianError::NoConvergence(
            "the eigenvalues of the distance-to-instability test of the closed loop did not \
             converge"
                .into(),
        )
    })?;
    Ok((0..2 * n).all(|i| re[i].abs() > tau))
}

/// The radius `r` of the Lyapunov certificate of the module documentation (case
/// 3): every `a + Δ` with `‖Δ‖₂ < r` is stable. None when the certificate fails
/// (the Lyapunov solve fails, `P` is not positive definite, or `‖R‖ ≥ 1`).
fn certified_radius(a: MatRef<'_, f64>, time: Time, par: Par) -> Option<f64> {
    let n = a.nrows();
    let id = Mat::<f64>::identity(n, n);
    // lyapunov: A X + X Aᵀ = Q, and A X Aᵀ − X + Q = 0; here A = âᵀ.
    let p = match time {
        Time::Continuous => solve_continuous_lyapunov_real(a.transpose(), (-&id).as_ref(), par),
        Time::Discrete => solve_discrete_lyapunov_real(a.transpose(), id.as_ref(), par),
    }
    .ok()?
    .x;
    let p = Mat::from_fn(n, n, |i, j| 0.5 * (p[(i, j)] + p[(j, i)]));
    if !p.as_ref().is_all_finite() || p.llt(Side::Lower).is_err() {
        return None;
    }
    let mut pa = Mat::<f64>::zeros(n, n);
    matmul(pa.as_mut(), Accum::Replace, p.as_ref(), a, 1.0, par);
    let r = match time {
        // Âᵀ P + P Â + I
        Time::Continuous => &pa + pa.transpose() + &id,
        // Âᵀ P Â − P + I
        Time::Discrete => {
            let mut r = &id - &p;
            matmul(r.as_mut(), Accum::Add, a.transpose(), pa.as_ref(), 1.0, par);
            r
        }
    };
    let (pn, rn, an) = (p.norm_l2(), r.norm_l2(), a.norm_l2());
    if rn.is_nan() || rn >= 1.0 || pn.is_nan() || pn <= 0.0 {
        return None;
    }
    let slack = (1.0 - rn) / pn;
    Some(match time {
        Time::Continuous => 0.5 * slack,
        // √(an² + slack) − an, without the cancellation
        Time::Discrete => slack / ((an * an + slack).sqrt() + an),
    })
}

/// What the user can do about a missing or non-stabilizing solution.
pub(crate) const ADVICE: &str = "check that every unstable mode of A (Re λ ≥ 0, or |λ| ≥ 1 in \
     discrete time) is clearly reachable from B and that no mode on the stability boundary is \
     unobservable from Q; a nearly unstabilizable (A, B) has a huge, ill-conditioned solution";

/// Fails with `Singular` unless the closed loop `cl` (balanced, see
/// [`ClosedLoop`]) is stable by the rule of the module documentation.
pub(crate) fn require_stabilizing(cl: &ClosedLoop, time: Time, par: Par) -> Result<()> {
    let a = cl.a.as_ref();
    let n = a.nrows();
    if n == 0 {
        return Ok(());
    }
    let norm = a.norm_l2();
    if !norm.is_finite() {
        return Err(GramianError::Singular(format!(
            "no stabilizing solution found: the closed loop A − B K of the computed solution \
             overflows; {ADVICE}"
        )));
    }
    let delta = 10.0 * n as f64 * f64::EPSILON * norm;
    let backward = f64::EPSILON * norm;
    let margin = |l: c64| match time {
        Time::Continuous => -l.re,
        Time::Discrete => 1.0 - l.norm(),
    };
    let uncertainty = |e: &Eigen| delta.max(e.kappa * backward);
    let describe = |e: &Eigen| match time {
        Time::Continuous => format!("an eigenvalue with real part {:.2e}", e.lambda.re),
        Time::Discrete => format!("an eigenvalue of modulus {:.6}", e.lambda.norm()),
    };
    // The clearly unstable eigenvalue and the undecided one of smallest margin.
    let (mut unstable, mut undecided): (Option<Eigen>, Option<Eigen>) = (None, None);
    for e in eigen(a, par)? {
        let (m, unc) = (margin(e.lambda), uncertainty(&e));
        if m.is_nan() || m <= -unc {
            if unstable.is_none_or(|u| m.is_nan() || m < margin(u.lambda)) {
                unstable = Some(e);
            }
        } else if m <= unc && undecided.is_none_or(|u| m < margin(u.lambda)) {
            undecided = Some(e);
        }
    }
    if let Some(e) = unstable {
        return Err(GramianError::Singular(format!(
            "no stabilizing solution found: the computed X is not stabilizing (its closed \
             loop A − B K has {}, beyond its rounding uncertainty {:.1e}); {ADVICE}",
            describe(&e),
            uncertainty(&e)
        )));
    }
    if let Some(e) = undecided.filter(|e| margin(e.lambda) <= 0.0) {
        // A distance to instability (Byers) or a floor says nothing about the
        // side of the boundary: a computed eigenvalue on the unstable side is
        // refused.
        return Err(GramianError::Singular(format!(
            "no stabilizing solution found: the computed X is not numerically stabilizing \
             (its closed loop A − B K has {}, on the unstable side of the boundary within \
             its rounding uncertainty {:.1e}); {ADVICE}",
            describe(&e),
            uncertainty(&e)
        )));
    }
    if let Some(e) = undecided {
        let beta = 10.0 * backward;
        let certificate = match time {
            Time::Continuous => {
                if distance_exceeds(a, beta, par)? {
                    return Ok(());
                }
                "its distance to instability is below".to_string()
            }
            Time::Discrete => {
                let radius = certified_radius(a, time, par);
                // The Stein certificate is pessimistic for strongly non-normal
                // loops (DAREX 12, `[0 1e6; 0 0]`: r = 5e-19 for a true distance
                // of 1e-6): without it, the floor rule decides (module doc).
                if radius.is_some_and(|r| r > beta) || margin(e.lambda) > delta {
                    return Ok(());
                }
                match radius {
                    Some(r) => format!(
                        "its distance to instability is certified only down to {r:.1e}, not"
                    ),
                    None => "no Lyapunov certificate proves its distance to instability above"
                        .to_string(),
                }
            }
        };
        return Err(GramianError::Singular(format!(
            "no stabilizing solution found: the computed X is not numerically stabilizing \
             (its closed loop A − B K has {}, within its rounding uncertainty {:.1e} of the \
             stability boundary (eigenvalue condition number {:.1e}), and {certificate} the \
             rounding level {beta:.1e}); {ADVICE}",
            describe(&e),
            uncertainty(&e),
            e.kappa
        )));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn closed_loop(a: Mat<f64>) -> ClosedLoop {
        let n = a.nrows();
        ClosedLoop {
            a,
            f: Mat::zeros(n, n),
            d: vec![1.0; n],
        }
    }

    fn check(a: Mat<f64>, time: Time) -> Result<()> {
        require_stabilizing(&closed_loop(a), time, Par::Seq)
    }

    /// `diag(−μ, −1, −2)`: normal, `κ = 1`, margin `μ` against the floor
    /// `10·3·ε·‖A‖_F ≈ 1.5e-14`.
    #[test]
    fn normal_closed_loop_is_decided_by_the_floor() {
        let diag =
            |mu: f64| Mat::from_fn(3, 3, |i, j| if i != j { 0.0 } else { [-mu, -1.0, -2.0][i] });
        assert!(check(diag(1e-12), Time::Continuous).is_ok());
        let err = check(diag(1e-16), Time::Continuous)
            .unwrap_err()
            .to_string();
        assert!(err.contains("within its rounding uncertainty"), "{err}");
        let err = check(diag(-1e-10), Time::Continuous)
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("not stabilizing") && err.contains("reachable from B"),
            "{err}"
        );
        // discrete: moduli 1 − μ, 0.5, 0.25
        let disc = |mu: f64| {
            Mat::from_fn(3, 3, |i, j| {
                if i != j {
                    0.0
                } else {
                    [1.0 - mu, 0.5, -0.25][i]
                }
            })
        };
        assert!(check(disc(1e-12), Time::Discrete).is_ok());
        assert!(check(disc(1e-16), Time::Discrete).is_err());
        assert!(check(disc(-1e-10), Time::Discrete).is_err());
    }

    /// `[−μ t; 0 −1]`: the eigenvalue `−μ` has `κ = √(1 + (t/(1−μ))²)` and the
    /// matrix is within `≈ μ/t` of a singular one (perturb the (2,1) entry by
    /// `μ/t`). The old absolute rule (`μ > 10 n ε ‖A‖_F`) accepted `μ = 1e-6,
    /// t = 1e8` (distance to instability 1e-14, below the rounding level
    /// `ε ‖A‖ = 2e-8`); now refused. `μ = 1e-3, t = 1e3` (distance 1e-6 ≫
    /// `ε ‖A‖`) is accepted.
    #[test]
    fn sensitive_eigenvalue_near_the_axis_is_refused() {
        let tri = |mu: f64, t: f64| Mat::from_fn(2, 2, |i, j| [[-mu, t], [0.0, -1.0]][i][j]);
        let err = check(tri(1e-6, 1e8), Time::Continuous)
            .unwrap_err()
            .to_string();
        assert!(err.contains("not numerically stabilizing"), "{err}");
        assert!(check(tri(1e-3, 1e3), Time::Continuous).is_ok());
        // its exact κ, from the eigenvectors
        let ev = eigen(tri(1e-3, 1e3).as_ref(), Par::Seq).unwrap();
        let small = ev.iter().find(|e| e.lambda.re > -0.5).unwrap();
        let exact = (1.0 + (1e3 / (1.0 - 1e-3_f64)).powi(2)).sqrt();
        assert!(
            (small.kappa / exact - 1.0).abs() < 1e-10,
            "{} {exact}",
            small.kappa
        );
    }

    /// An exact Jordan block `−I + N` (n = 16): `κ` is astronomically large (the
    /// first-order bound says nothing), the Lyapunov certificate proves a distance
    /// to instability `≥ 0.04`: accepted. Rotated by an orthogonal similarity
    /// (the eigenvalues split by `ε^{1/16}`), the same.
    #[test]
    fn defective_cluster_is_decided_by_the_certificate() {
        let n = 16;
        let j = Mat::from_fn(n, n, |i, k| {
            if i == k {
                -1.0
            } else if k == i + 1 {
                1.0
            } else {
                0.0
            }
        });
        let ev = eigen(j.as_ref(), Par::Seq).unwrap();
        assert!(ev
            .iter()
            .all(|e| e.kappa * f64::EPSILON * j.norm_l2() > 1.0));
        let r = certified_radius(j.as_ref(), Time::Continuous, Par::Seq).unwrap();
        assert!(r > 0.04 && r < 1.0, "{r}");
        assert!(check(j.clone(), Time::Continuous).is_ok());
        // Householder reflector H = I − 2 v vᵀ / vᵀv, v = (1, 2, …, n)
        let v: Vec<f64> = (1..=n).map(|i| i as f64).collect();
        let vv: f64 = v.iter().map(|x| x * x).sum();
        let h = Mat::from_fn(n, n, |i, k| {
            f64::from(u8::from(i == k)) - 2.0 * v[i] * v[k] / vv
        });
        let hj = &h * &j * &h;
        assert!(check(hj.clone(), Time::Continuous).is_ok());
        // shifted across the axis it is refused
        let shifted = &hj + Mat::<f64>::identity(n, n) * 1.5;
        assert!(check(shifted, Time::Continuous).is_err());
        // discrete: 0.5 (I + N) has spectral radius 0.5
        let jd = Mat::from_fn(n, n, |i, k| if i == k || k == i + 1 { 0.5 } else { 0.0 });
        assert!(certified_radius(jd.as_ref(), Time::Discrete, Par::Seq).is_some());
        assert!(check(jd, Time::Discrete).is_ok());
    }
}
