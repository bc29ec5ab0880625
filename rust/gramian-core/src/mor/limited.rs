//! Frequency- and time-limited Gramians (Gawronski–Juang) and their balancing.
//!
//! For a stable continuous-time `(A, B, C)` with the Gramians
//! `A P + P Aᵀ + B Bᵀ = 0`, `Aᵀ Q + Q A + Cᵀ C = 0`:
//!
//! **Frequency band `[ω₁, ω₂]`.** `P_Ω = (1/2π) ∫_{ω₁ ≤ |ν| ≤ ω₂} H(iν) B Bᵀ H(iν)ᴴ dν`
//! with `H(s) = (sI − A)⁻¹` is
//!
//! ```text
//! P_Ω = S_Ω P + P S_Ωᵀ,   S_Ω = S(ω₂) − S(ω₁),
//! S(ω) = (i/2π) log((A + iωI)(A − iωI)⁻¹) = (1/2π) ∫_{−ω}^{ω} (iνI − A)⁻¹ dν   (real),
//! ```
//!
//! `S(0) = 0`, `S(∞) = I/2`; equivalently `A P_Ω + P_Ω Aᵀ + S_Ω B Bᵀ + B Bᵀ S_Ωᵀ = 0`.
//! Dually `Q_Ω = S_Ωᵀ Q + Q S_Ω` (`S` of `Aᵀ` is `Sᵀ`).
//!
//! **Time interval `[t₀, t₁]`.** `P_T = ∫_{t₀}^{t₁} e^{At} B Bᵀ e^{Aᵀt} dt` is
//!
//! ```text
//! P_T = e^{At₀} P e^{Aᵀt₀} − e^{At₁} P e^{Aᵀt₁}      (e^{A·∞} = 0),
//! A P_T + P_T Aᵀ + e^{At₀} B Bᵀ e^{Aᵀt₀} − e^{At₁} B Bᵀ e^{Aᵀt₁} = 0,
//! ```
//!
//! and `Q_T = e^{Aᵀt₀} Q e^{At₀} − e^{Aᵀt₁} Q e^{At₁}`.
//!
//! Everything runs in ONE real Schur basis `A = Z T Zᵀ`: `P̂ = Zᵀ P Z` from the
//! triangular Lyapunov solver, `S(ω)` of `T` by Schur–Parlett
//! ([`real_schur_function`] with [`CayleyLog`]), `e^{Tt}` by [`expm`].
//!
//! **Indefinite Gramians.** `P_Ω`, `Q_Ω` (and `P_T`, `Q_T` for `t₀ > 0`) are
//! symmetric but need not be semidefinite (the right-hand side above is
//! indefinite). As in Gawronski–Juang and MORLAB's default
//! (`ml_ct_flbt`/`ml_ct_tlbt` without the modified Gramians), they are used
//! as they are, factored by a symmetric eigendecomposition with the negative
//! eigenvalues dropped: `P_Ω ≈ V₊ Λ₊ V₊ᵀ = Lc Lcᵀ` (likewise `Q`), then the
//! square-root balancing of [`Balancer::from_factors_in_basis`]. Consequences:
//! the reduced model is not guaranteed stable and no a-priori error bound
//! holds; [`LimitedBalancer::negative`] reports the largest dropped
//! eigenvalue relative to the largest one, per Gramian. For the band `(0, ∞)`
//! and the interval `(0, ∞)` the limited Gramians are exactly `P` and `Q`, and
//! the reduction is plain balanced truncation.
//!
//! | here | paper / counterpart |
//! | --- | --- |
//! | [`Limit::Frequency`] | Gawronski & Juang, Int. J. Control 52 (1990); Gugercin & Antoulas, Int. J. Control 77 (2004); MATLAB `balred` `FreqIntervals`; MORLAB `ml_ct_flbt` |
//! | [`Limit::Time`] | Gawronski & Juang (1990); MATLAB `balred` `TimeIntervals`; MORLAB `ml_ct_tlbt` |

use crate::error::{require_system, GramianError, Result};
use crate::linalg::lyapunov::solve_triangular_lyapunov_real;
use crate::linalg::matfun::{expm, first_unstable, real_schur_function, CayleyLog};
use crate::linalg::schur::real_schur;
use crate::mor::balance::Balancer;
use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, MatRef, Par};

/// Which limited Gramians.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Limit {
    /// The band `ω₁ ≤ |ω| ≤ ω₂` (`0 ≤ ω₁ < ω₂ ≤ ∞`, rad per time unit).
    Frequency(f64, f64),
    /// The interval `t₀ ≤ t ≤ t₁` (`0 ≤ t₀ < t₁ ≤ ∞`).
    Time(f64, f64),
}

impl Limit {
    fn check(self) -> Result<(f64, f64)> {
        let (lo, hi, what) = match self {
            Limit::Frequency(a, b) => (a, b, "frequency band"),
            Limit::Time(a, b) => (a, b, "time interval"),
        };
        if lo.is_nan() || hi.is_nan() || lo < 0.0 || lo.is_infinite() || lo >= hi {
            return Err(GramianError::InvalidInput(format!(
                "the {what} ({lo}, {hi}) must satisfy 0 <= lower < upper (upper may be inf)"
            )));
        }
        Ok((lo, hi))
    }
}

/// The limited Gramians in the Schur basis: `P_L = Z p Zᵀ`, `Q_L = Z q Zᵀ`.
pub struct LimitedGramians {
    pub z: Mat<f64>,
    pub p: Mat<f64>,
    pub q: Mat<f64>,
}

impl LimitedGramians {
    /// `(P_L, Q_L)` in the original coordinates.
    pub fn original(&self, par: Par) -> (Mat<f64>, Mat<f64>) {
        let back = |x: &Mat<f64>| {
            let zx = product(self.z.as_ref(), x.as_ref(), par);
            symmetrized(product(zx.as_ref(), self.z.transpose(), par))
        };
        (back(&self.p), back(&self.q))
    }
}

/// Computes the limited Gramians of the stable continuous-time `(A, B, C)`
/// (module documentation).
///
/// Errors: `InvalidInput` for shapes, non-finite entries or a bad band /
/// interval; `NotStable` unless `A` is Hurwitz; the kernels' errors
/// (`NoConvergence` from Schur–Parlett for eigenvalue clusters it cannot
/// handle, `Singular`).
pub fn limited_gramians(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    c: MatRef<'_, f64>,
    limit: Limit,
    par: Par,
) -> Result<LimitedGramians> {
    let n = a.nrows();
    let d = Mat::<f64>::zeros(c.nrows(), b.ncols());
    require_system(a, b, c, d.as_ref())?;
    for (x, name) in [(a, "A"), (b, "B"), (c, "C")] {
        if !x.is_all_finite() {
            return Err(GramianError::InvalidInput(format!(
                "{name} must not contain NaN or Inf"
            )));
        }
    }
    let (lo, hi) = limit.check()?;
    let (t, z) = real_schur(a, par)?;
    if let Some(ev) = first_unstable(t.as_ref()) {
        return Err(GramianError::NotStable(format!(
            "limited Gramians need a stable A (all poles in the open left half plane), \
             it has the pole {}{:+}j",
            ev.re, ev.im
        )));
    }
    // P̂: T P̂ + P̂ Tᵀ = −B̂ B̂ᵀ. Q̂ via the flipped form: with J the reversal,
    // Tf = J Tᵀ J is upper quasi-triangular and Q̂ = J Y J, Tf Y + Y Tfᵀ = −(Ĉ J)ᵀ(Ĉ J).
    let bh = product(z.transpose(), b, par);
    let ch = product(c, z.as_ref(), par);
    let mut p = product(bh.as_ref(), bh.transpose(), par);
    p *= faer::Scale(-1.0);
    solve_triangular_lyapunov_real(t.as_ref(), p.as_mut(), par)?;
    let tf = Mat::from_fn(n, n, |i, j| t[(n - 1 - j, n - 1 - i)]);
    let cj = Mat::from_fn(c.nrows(), n, |i, j| ch[(i, n - 1 - j)]);
    let mut y = product(cj.transpose(), cj.as_ref(), par);
    y *= faer::Scale(-1.0);
    solve_triangular_lyapunov_real(tf.as_ref(), y.as_mut(), par)?;
    let q = Mat::from_fn(n, n, |i, j| y[(n - 1 - i, n - 1 - j)]);
    let (p, q) = match limit {
        Limit::Frequency(..) => {
            if lo == 0.0 && hi == f64::INFINITY {
                (p, q)
            } else {
                let s = band_operator(t.as_ref(), lo, hi, par)?;
                // P_Ω = S P + P Sᵀ, Q_Ω = Sᵀ Q + Q S (symmetric by construction).
                let sp = product(s.as_ref(), p.as_ref(), par);
                let qs = product(q.as_ref(), s.as_ref(), par);
                (
                    Mat::from_fn(n, n, |i, j| sp[(i, j)] + sp[(j, i)]),
                    Mat::from_fn(n, n, |i, j| qs[(i, j)] + qs[(j, i)]),
                )
            }
        }
        Limit::Time(..) => {
            let mut pt = Mat::<f64>::zeros(n, n);
            let mut qt = Mat::<f64>::zeros(n, n);
            for (time, sign) in [(lo, 1.0), (hi, -1.0)] {
                if time == f64::INFINITY {
                    continue; // e^{T·∞} = 0 for a stable T
                }
                if time == 0.0 {
                    pt += Mat::from_fn(n, n, |i, j| sign * p[(i, j)]);
                    qt += Mat::from_fn(n, n, |i, j| sign * q[(i, j)]);
                    continue;
                }
                let tt = Mat::from_fn(n, n, |i, j| t[(i, j)] * time);
                let e = expm(tt.as_ref(), par)?;
                let ep = product(e.as_ref(), p.as_ref(), par);
                matmul(
                    pt.as_mut(),
                    Accum::Add,
                    ep.as_ref(),
                    e.transpose(),
                    sign,
                    par,
                );
                let qe = product(q.as_ref(), e.as_ref(), par);
                matmul(
                    qt.as_mut(),
                    Accum::Add,
                    e.transpose(),
                    qe.as_ref(),
                    sign,
                    par,
                );
            }
            (symmetrized(pt), symmetrized(qt))
        }
    };
    Ok(LimitedGramians { z, p, q })
}

/// `S(ω₂) − S(ω₁)` of the real Schur factor `t` (`S(0) = 0`, `S(∞) = I/2`).
fn band_operator(t: MatRef<'_, f64>, lo: f64, hi: f64, par: Par) -> Result<Mat<f64>> {
    let n = t.nrows();
    let at = |w: f64| -> Result<Mat<f64>> {
        if w == 0.0 {
            Ok(Mat::zeros(n, n))
        } else if w == f64::INFINITY {
            Ok(Mat::from_fn(n, n, |i, j| if i == j { 0.5 } else { 0.0 }))
        } else {
            real_schur_function(t, &CayleyLog { omega: w }, par)
        }
    };
    let mut s = at(hi)?;
    s -= at(lo)?;
    Ok(s)
}

/// The balancing data of the limited Gramians, and what their factorization dropped.
pub struct LimitedBalancer {
    pub balancer: Balancer,
    /// Per Gramian (controllability, observability): the most negative
    /// eigenvalue over the largest one (0 when semidefinite), and the number of
    /// eigenvalues ≤ 0 dropped.
    pub negative: [(f64, usize); 2],
}

/// The limited Gramians of the stable `(A, B, C, D)` (continuous time), factored
/// with their negative part dropped, and the square-root balancing data
/// (module documentation).
pub fn limited_balancer(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    c: MatRef<'_, f64>,
    d: MatRef<'_, f64>,
    limit: Limit,
    par: Par,
) -> Result<LimitedBalancer> {
    require_system(a, b, c, d)?;
    let g = limited_gramians(a, b, c, limit, par)?;
    let (rc, nc) = positive_factor(g.p.as_ref())?;
    let (ro, no) = positive_factor(g.q.as_ref())?;
    let balancer = Balancer::from_factors_in_basis(a, b, c, d, false, g.z, rc, ro, par)?;
    Ok(LimitedBalancer {
        balancer,
        negative: [nc, no],
    })
}

/// `V₊ √Λ₊` from the symmetric eigendecomposition of `x` (eigenvalues ≤ 0
/// dropped), with `(λ_min / λ_max, number dropped)`.
fn positive_factor(x: MatRef<'_, f64>) -> Result<(Mat<f64>, (f64, usize))> {
    let n = x.nrows();
    if n == 0 {
        return Ok((Mat::zeros(0, 0), (0.0, 0)));
    }
    let evd = x.self_adjoint_eigen(faer::Side::Lower).map_err(|_| {
        GramianError::NoConvergence("eigendecomposition of a limited Gramian".into())
    })?;
    let s = evd.S();
    let u = evd.U();
    let top = (0..n).map(|i| s[i]).fold(0.0, f64::max);
    let keep: Vec<usize> = (0..n).filter(|&j| s[j] > 0.0).collect();
    let lowest = (0..n).map(|i| s[i]).fold(0.0, f64::min);
    let ratio = if top > 0.0 { lowest / top } else { 0.0 };
    let l = Mat::from_fn(n, keep.len(), |i, k| u[(i, keep[k])] * s[keep[k]].sqrt());
    Ok((l, (ratio, n - keep.len())))
}

fn symmetrized(x: Mat<f64>) -> Mat<f64> {
    let n = x.nrows();
    Mat::from_fn(n, n, |i, j| 0.5 * (x[(i, j)] + x[(j, i)]))
}

fn product(x: MatRef<'_, f64>, y: MatRef<'_, f64>, par: Par) -> Mat<f64> {
    let mut out = Mat::<f64>::zeros(x.nrows(), y.ncols());
    matmul(out.as_mut(), Accum::Replace, x, y, 1.0, par);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn system() -> (Mat<f64>, Mat<f64>, Mat<f64>) {
        let n = 6;
        let a = Mat::from_fn(n, n, |i, j| {
            if i == j {
                -1.0 - i as f64
            } else if j == i + 1 {
                2.0
            } else if i == j + 1 {
                -2.0
            } else {
                0.0
            }
        });
        let b = Mat::from_fn(n, 1, |i, _| 1.0 + i as f64 * 0.1);
        let c = Mat::from_fn(1, n, |_, j| 1.0 - j as f64 * 0.1);
        (a, b, c)
    }

    #[test]
    fn full_band_and_interval_give_the_plain_gramians() {
        let (a, b, c) = system();
        let f = limited_gramians(
            a.as_ref(),
            b.as_ref(),
            c.as_ref(),
            Limit::Frequency(0.0, f64::INFINITY),
            Par::Seq,
        )
        .unwrap();
        let t = limited_gramians(
            a.as_ref(),
            b.as_ref(),
            c.as_ref(),
            Limit::Time(0.0, f64::INFINITY),
            Par::Seq,
        )
        .unwrap();
        let (pf, _) = f.original(Par::Seq);
        let (pt, _) = t.original(Par::Seq);
        let diff = &pf - &pt;
        assert!(diff.norm_l2() < 1e-14 * pf.norm_l2());
    }

    #[test]
    fn two_bands_add_up() {
        // P_[0,1] + P_[1,∞] = P.
        let (a, b, c) = system();
        let get = |l| {
            limited_gramians(a.as_ref(), b.as_ref(), c.as_ref(), l, Par::Seq)
                .unwrap()
                .original(Par::Seq)
        };
        let (p1, q1) = get(Limit::Frequency(0.0, 1.0));
        let (p2, q2) = get(Limit::Frequency(1.0, f64::INFINITY));
        let (p, q) = get(Limit::Frequency(0.0, f64::INFINITY));
        assert!((&(&p1 + &p2) - &p).norm_l2() < 1e-13 * p.norm_l2());
        assert!((&(&q1 + &q2) - &q).norm_l2() < 1e-13 * q.norm_l2());
        let (t1, _) = get(Limit::Time(0.0, 0.7));
        let (t2, _) = get(Limit::Time(0.7, f64::INFINITY));
        assert!((&(&t1 + &t2) - &p).norm_l2() < 1e-13 * p.norm_l2());
    }

    #[test]
    fn bad_limits_and_unstable_systems_are_errors() {
        let (a, b, c) = system();
        for l in [
            Limit::Frequency(2.0, 1.0),
            Limit::Frequency(1.0, 1.0),
            Limit::Frequency(-1.0, 1.0),
            Limit::Time(f64::NAN, 1.0),
            Limit::Time(f64::INFINITY, f64::INFINITY),
        ] {
            assert!(matches!(
                limited_gramians(a.as_ref(), b.as_ref(), c.as_ref(), l, Par::Seq),
                Err(GramianError::InvalidInput(_))
            ));
        }
        let mut u = a.clone();
        u[(0, 0)] = 1.0;
        u[(0, 1)] = 0.0;
        assert!(matches!(
            limited_gramians(
                u.as_ref(),
                b.as_ref(),
                c.as_ref(),
                Limit::Time(0.0, 1.0),
                Par::Seq
            ),
            Err(GramianError::NotStable(_))
        ));
    }
}
