//! Balanced minimal realization for the norms of error systems.
//!
//! A realization whose states nearly cancel — the error system `G − G_r` of a good
//! reduction, or a weighted error `(K − K_r) W` — has a transfer function far
//! smaller than its `‖B‖ ‖C‖`; the Hamiltonian of its H∞/L∞ level-set test then
//! has blocks of size `‖B‖²/γ`, `‖C‖²/γ`, too badly scaled for the squared-
//! eigenvalue method, and the iteration would need the dense `2n × 2n`
//! eigenvalues. Its Hankel singular values are at most `‖G‖∞`, so in balanced
//! coordinates `‖B‖² ≤ 2 ‖A‖ σ₁` is of the size of the norm again, and most
//! states can be truncated: keeping the leading `r` of them (square-root balanced
//! truncation, Tombs–Postlethwaite) changes the transfer function by at most
//! `δ = 2 Σ_{i>r} σ_i` (Glover's bound), which [`BalancedRealization`] keeps
//! below the tolerance [`crate::systems::norms::system_norm`] gives it. The bound
//! is evaluated on the computed Hankel singular values, so it holds to their
//! accuracy (absolute `O(n ε ‖P‖^½ ‖Q‖^½)`); the returned norm is always an
//! attained value of the given realization, a true lower bound.
//!
//!
//! [`linf_norm_schur`] does the same for a caller that has the real Schur form of
//! `A` already (the compensator's error system, [`crate::mor::compensator`]): the
//! Gramians on that form, the truncation with the lower bound
//! `max(σ₁, ‖D‖₂, σ_max(G(s₀)))` (the Hankel norm is below the H∞ norm), the
//! level-set iteration on the small realization, and the value re-evaluated on the
//! given realization at the peak found; no second Schur form of `A`.
//!
//! | here | counterpart |
//! | --- | --- |
//! | [`BalancedRealization`] | SLICOT `TB01PD`-like minimal realization by `AB09AD` (`JOB = 'B'`) at tolerance δ |
//! | [`system_norm`], [`linf_norm_schur`] | SLICOT `AB13DD` on that realization |

use crate::error::{require_system, Result};
use crate::linalg::schur::blocks::eigenvalues;
use crate::mor::balance::{Balancer, Projection};
use crate::systems::frequency::TransferEvaluator;
use crate::systems::norms::{self, sigma_max, Rerealize, Rerealized, Spectrum};
use faer::{c64, Mat, MatRef, Par};

/// The balanced truncation of a stable continuous-time system to the fewest
/// states whose error bound `2 Σ_{i>r} σ_i` stays within the allowed tail.
pub struct BalancedRealization;

impl Rerealize for BalancedRealization {
    fn rerealize(
        &self,
        a: MatRef<'_, f64>,
        b: MatRef<'_, f64>,
        c: MatRef<'_, f64>,
        schur: (MatRef<'_, f64>, MatRef<'_, f64>),
        tail: f64,
        par: Par,
    ) -> Option<Rerealized> {
        let d = Mat::<f64>::zeros(c.nrows(), b.ncols());
        let balancer = Balancer::from_schur(a, b, c, d.as_ref(), false, schur, par).ok()?;
        let order = truncation_order(balancer.hsv(), balancer.minimal_order(), tail)?;
        let bound = 2.0 * balancer.hsv()[order..].iter().sum::<f64>();
        let reduced = balancer.truncate(order, Projection::SquareRoot, par).ok()?;
        Some(Rerealized {
            a: reduced.a,
            b: reduced.b,
            c: reduced.c,
            bound,
        })
    }
}

/// The smallest `r ≤ minimal` with `2 Σ_{i>r} σ_i ≤ tail` (σ sorted decreasing),
/// or `None` when even the minimal order exceeds it.
fn truncation_order(hsv: &[f64], minimal: usize, tail: f64) -> Option<usize> {
    let mut order = hsv.len();
    let mut sum = 0.0;
    while order > 0 && 2.0 * (sum + hsv[order - 1]) <= tail {
        sum += hsv[order - 1];
        order -= 1;
    }
    (order <= minimal).then_some(order)
}

/// [`norms::system_norm`] with [`BalancedRealization`] as the remedy for
/// cancelling realizations: the four H∞/L∞ norms as the library's users get them.
#[allow(clippy::too_many_arguments)]
pub fn system_norm(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    c: MatRef<'_, f64>,
    d: MatRef<'_, f64>,
    tol: f64,
    par: Par,
    discrete: bool,
    spectrum: Spectrum,
) -> Result<(f64, f64)> {
    norms::system_norm(
        a,
        b,
        c,
        d,
        tol,
        par,
        discrete,
        spectrum,
        Some(&BalancedRealization),
    )
}

/// The L∞ norm `(γ, peak)` of `(A, B, C, D)` (continuous time: `ω_peak` in rad/s;
/// discrete: `θ_peak ∈ [0, π]`), as [`system_norm`] with [`Spectrum::OffAxis`],
/// for a caller that has a real Schur form `A = Z T Zᵀ` (`schur = (T, Z)`, trusted:
/// the callers build it from forms they computed).
///
/// Stable `A`: with the Hankel singular values σ from `(T, Z)` and the lower bound
/// `β = max(σ₁, ‖D‖₂, σ_max(G(s₀)))` of the norm (`s₀ = 0`, or `z = 1`), the
/// square-root balanced truncation `G̃` with `δ = 2 Σ_{i>r} σ_i ≤ tol β / 4` has
/// `‖G − G̃‖∞ ≤ δ`; the level-set iteration on `G̃` (to `tol / 2`) gives the peak
/// `ω̃`, and `γ = σ_max(G(jω̃))` on the given realization (or `σ_max(G(s₀))` when
/// larger) is returned: `γ ≤ ‖G‖ ≤ (1 + tol/2) γ̃ + δ ≤ (1 + 2 tol) γ`, the
/// guarantee of [`system_norm`]. Otherwise (an unstable `A`, no usable truncation)
/// [`system_norm`] on the given realization.
///
/// Errors: those of [`system_norm`].
#[allow(clippy::too_many_arguments)]
pub fn linf_norm_schur(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    c: MatRef<'_, f64>,
    d: MatRef<'_, f64>,
    (t, z): (MatRef<'_, f64>, MatRef<'_, f64>),
    tol: f64,
    discrete: bool,
    par: Par,
) -> Result<(f64, f64)> {
    let general = || system_norm(a, b, c, d, tol, par, discrete, Spectrum::OffAxis);
    if !(tol > 0.0 && tol < 1.0) {
        return general(); // its error names the bad tol
    }
    let (n, m, p) = require_system(a, b, c, d)?;
    crate::error::require_shape(t, n, n, "T")?;
    crate::error::require_shape(z, n, n, "Z")?;
    let finite = [a, b, c, d].iter().all(|x| x.is_all_finite());
    let stable = eigenvalues(t)
        .iter()
        .all(|l| if discrete { l.norm() < 1.0 } else { l.re < 0.0 });
    if n == 0 || m == 0 || p == 0 || !finite || !stable {
        return general();
    }
    let balancer = Balancer::from_schur(a, b, c, d, discrete, (t, z), par)?;
    let g = TransferEvaluator::from_real_schur(b, c, d, (t.to_owned(), z.to_owned()), par);
    let s0 = c64::new(if discrete { 1.0 } else { 0.0 }, 0.0);
    let at_s0 = sigma_max(g.eval(s0).as_ref());
    let hsv = balancer.hsv();
    let beta = hsv[0].max(sigma_max(d)).max(at_s0);
    if !beta.is_finite() {
        return general();
    }
    if beta == 0.0 {
        return Ok((0.0, 0.0));
    }
    let Some(order) = truncation_order(hsv, balancer.minimal_order(), 0.25 * tol * beta) else {
        return general();
    };
    let small = balancer.truncate(order, Projection::SquareRoot, par)?;
    let (_, peak) = system_norm(
        small.a.as_ref(),
        small.b.as_ref(),
        small.c.as_ref(),
        d,
        0.5 * tol,
        par,
        discrete,
        Spectrum::OffAxis,
    )?;
    let value = if discrete {
        sigma_max(g.eval(c64::new(peak.cos(), peak.sin())).as_ref())
    } else if peak.is_finite() {
        sigma_max(g.eval(c64::new(0.0, peak)).as_ref())
    } else {
        sigma_max(d)
    };
    if !value.is_finite() {
        return general();
    }
    Ok(if value >= at_s0 {
        (value, peak)
    } else {
        (at_s0, 0.0)
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::schur::real_schur;
    use crate::systems::interconnect::{difference, System};
    use rand::rngs::StdRng;
    use rand::{Rng, SeedableRng};
    use rand_distr::StandardNormal;

    fn random(rows: usize, cols: usize, rng: &mut StdRng) -> Mat<f64> {
        Mat::from_fn(rows, cols, |_, _| rng.sample(StandardNormal))
    }

    #[test]
    fn truncation_order_keeps_the_tail_within_the_allowance() {
        let hsv = [1.0, 1e-3, 1e-6, 1e-9, 0.0];
        assert_eq!(truncation_order(&hsv, 4, 1e-12), Some(4));
        assert_eq!(truncation_order(&hsv, 4, 2.1e-9), Some(3));
        assert_eq!(truncation_order(&hsv, 4, 2.1e-6), Some(2));
        assert_eq!(truncation_order(&hsv, 4, 10.0), Some(0));
        // a tail above the allowance beyond the minimal order: no realization
        assert_eq!(truncation_order(&hsv, 2, 1e-12), None);
    }

    /// `G − G_r` for the balanced truncation of a random stable system to the
    /// states with `σ > 1e-6 σ₁`: `(A_e, B_e, C_e, D_e)` and `2 Σ_{i>r} σ_i`.
    fn error_system(discrete: bool, seed: u64) -> ([Mat<f64>; 4], f64) {
        let mut rng = StdRng::seed_from_u64(seed);
        let (n, m, p) = (30, 2, 3);
        let scale = 1.0 / (n as f64).sqrt();
        let mut a = random(n, n, &mut rng) * scale * if discrete { 0.6 } else { 1.0 };
        if !discrete {
            for i in 0..n {
                a[(i, i)] -= 3.0;
            }
        }
        let (b, c) = (random(n, m, &mut rng), random(p, n, &mut rng));
        let d = Mat::<f64>::zeros(p, m);
        let bal = Balancer::new(
            a.as_ref(),
            b.as_ref(),
            c.as_ref(),
            d.as_ref(),
            discrete,
            Par::Seq,
        )
        .unwrap();
        let r = bal
            .hsv()
            .iter()
            .filter(|&&s| s > 1e-6 * bal.hsv()[0])
            .count();
        assert!(r < n);
        let red = bal.truncate(r, Projection::SquareRoot, Par::Seq).unwrap();
        let full = System {
            a: a.as_ref(),
            b: b.as_ref(),
            c: c.as_ref(),
            d: d.as_ref(),
        };
        let reduced = System {
            a: red.a.as_ref(),
            b: red.b.as_ref(),
            c: red.c.as_ref(),
            d: red.d.as_ref(),
        };
        let (ae, be, ce, de) = difference(full, reduced).unwrap();
        let bound = 2.0 * bal.hsv()[r..].iter().sum::<f64>();
        ([ae, be, ce, de], bound)
    }

    #[test]
    fn error_system_norm_agrees_with_the_dense_iteration() {
        for discrete in [false, true] {
            for seed in [1, 2, 3] {
                let ([a, b, c, d], bound) = error_system(discrete, seed);
                let tol = 1e-10;
                let args = (a.as_ref(), b.as_ref(), c.as_ref(), d.as_ref());
                let ours = system_norm(
                    args.0,
                    args.1,
                    args.2,
                    args.3,
                    tol,
                    Par::Seq,
                    discrete,
                    Spectrum::Stable,
                )
                .unwrap();
                let dense = norms::system_norm(
                    args.0,
                    args.1,
                    args.2,
                    args.3,
                    tol,
                    Par::Seq,
                    discrete,
                    Spectrum::Stable,
                    None,
                )
                .unwrap();
                // The values of this realization carry about 1e-9 relative noise.
                assert!(
                    (ours.0 - dense.0).abs() <= 1e-8 * dense.0,
                    "{discrete} {seed}: {ours:?} vs {dense:?}"
                );
                assert!(
                    ours.0 <= bound * (1.0 + 1e-9),
                    "{ours:?} above the bound {bound}"
                );
            }
        }
    }

    /// [`BalancedRealization`] of `(A, B, C)` with the Schur form computed here.
    fn rerealized(a: &Mat<f64>, b: &Mat<f64>, c: &Mat<f64>, tail: f64) -> Option<Rerealized> {
        let (t, z) = real_schur(a.as_ref(), Par::Seq).unwrap();
        let schur = (t.as_ref(), z.as_ref());
        BalancedRealization.rerealize(a.as_ref(), b.as_ref(), c.as_ref(), schur, tail, Par::Seq)
    }

    #[test]
    fn balanced_realization_truncates_the_cancelling_states() {
        let ([a, b, c, _], _) = error_system(false, 4);
        let tail = 1e-14;
        let r = rerealized(&a, &b, &c, tail).unwrap();
        let k = r.a.nrows();
        assert!(k < a.nrows(), "{k} states kept of {}", a.nrows());
        assert_eq!((r.b.nrows(), r.c.ncols()), (k, k));
        assert!(r.bound <= tail);
        // An unstable A has no Gramians: no realization (the caller goes dense).
        let mut unstable = a.clone();
        unstable[(0, 0)] += 100.0;
        assert!(rerealized(&unstable, &b, &c, tail).is_none());
    }
}
