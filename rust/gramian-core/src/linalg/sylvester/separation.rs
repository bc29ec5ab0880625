//! Spectral separation of a triangular matrix equation: the smallest divisor the
//! substitution meets, its size relative to the problem scale (`rcond`), and the
//! refusal of numerically singular equations.
//!
//! The linear operator `Y ↦ T Y + Y Sᴴ` has eigenvalues `λᵢ + conj(μⱼ)`, and
//! `Y ↦ Y − T Y Sᴴ` has eigenvalues `1 − λᵢ conj(μⱼ)` (`λᵢ` eigenvalues of `T`,
//! `μⱼ` of `S`); these are the divisors of the 1×1 steps of the substitution and
//! the eigenvalues of its 2×2-block systems. The smallest one bounds the
//! separation `sep(T, −Sᴴ)` from above (it is the separation itself for normal
//! `T`, `S`); the test is relative to the problem scale, so it does not depend
//! on the units of `T` and `S`.
//!
//! | here | LAPACK / SLICOT |
//! | --- | --- |
//! | [`check`] | the `smin = max(eps·max|T|, smlnum)` perturbation test of `dtrsyl` / `SB03MY` (here a refusal instead of a perturbed pivot) |
//! | [`estimate`] | the eigenvalue-based lower estimate of `sep` (cf. `SB03QD`'s `sep` estimate, here O(mn) from the diagonals) |

use super::scalar::Scalar;
use crate::error::{GramianError, Result};
use crate::linalg::schur::power_of_two_scaling;
use faer::{c64, MatRef};

/// Which triangular equation: `T Y + Y Sᴴ = C` or `Y − T Y Sᴴ = C`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Kind {
    Continuous,
    Discrete,
}

/// Formats `z` for error messages.
pub(crate) fn fmt_c64(z: c64) -> String {
    if z.im == 0.0 {
        format!("{:.6e}", z.re)
    } else {
        format!("{:.6e}{:+.6e}i", z.re, z.im)
    }
}

/// The smallest divisor of a triangular equation and where it occurs, both the
/// divisor and the scale multiplied by one power of two `u` (so that neither
/// overflows: at `‖T‖ ≈ ‖S‖ ≈ 1e160` the discrete scale `‖T‖ ‖S‖` is 1e320).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Separation {
    /// `u ·` smallest `|λᵢ + conj(μⱼ)|` (continuous) or `|1 − λᵢ conj(μⱼ)|` (discrete).
    pub divisor: f64,
    /// `u · max(‖T‖_F, ‖S‖_F)` (continuous) or `u · max(1, ‖T‖_F ‖S‖_F)` (discrete).
    pub scale: f64,
    /// The eigenvalues `(λ, μ)` of the smallest divisor.
    pub pair: (c64, c64),
}

impl Separation {
    /// `divisor / scale` (1 when both are zero: nothing to divide).
    pub(crate) fn rcond(&self) -> f64 {
        if self.scale == 0.0 {
            return if self.divisor == 0.0 { 0.0 } else { 1.0 };
        }
        self.divisor / self.scale
    }
}

/// The smallest divisor of the equation of `kind` with triangular factors `t`,
/// `s`; `None` for an empty problem.
///
/// The divisors are compared after division by (a power of two near) the
/// problem scale, so their squares neither underflow nor overflow whatever the
/// units of `T` and `S` (at `‖T‖ ≈ 1e-200` the plain squares would all be 0).
pub(crate) fn estimate<S: Scalar>(
    t: MatRef<'_, S>,
    s: MatRef<'_, S>,
    kind: Kind,
) -> Option<Separation> {
    let (lam, mu) = (S::eigenvalues(t), S::eigenvalues(s));
    if lam.is_empty() || mu.is_empty() {
        return None;
    }
    let (nt, ns) = (t.norm_l2(), s.norm_l2());
    // Powers of two: the products with them are exact. Continuous: u ≈ 1/max(‖T‖, ‖S‖);
    // discrete: u = u_t u_s with u_t ≈ 1/‖T‖ when ‖T‖ > 1 (else 1), so that
    // u (1 − λ μ̄) = u − (u_t λ)(u_s μ̄) has factors of modulus ≤ about 2.
    let pow2 = |x: f64| {
        if x > 0.0 {
            power_of_two_scaling(x, 1.0)
        } else {
            1.0
        }
    };
    let (ut, us) = match kind {
        Kind::Continuous => (pow2(nt.max(ns)), 1.0),
        Kind::Discrete => (
            if nt > 1.0 { pow2(nt) } else { 1.0 },
            if ns > 1.0 { pow2(ns) } else { 1.0 },
        ),
    };
    let u = ut * us;
    let scale = match kind {
        Kind::Continuous => nt.max(ns) * u,
        Kind::Discrete => u.max((nt * ut) * (ns * us)),
    };
    let (mut best, mut pair) = (f64::INFINITY, (lam[0], mu[0]));
    for &m in &mu {
        let mc = m.conj();
        for &l in &lam {
            let d = match kind {
                Kind::Continuous => (l + mc) * u,
                Kind::Discrete => c64::new(u, 0.0) - (l * ut) * (mc * us),
            };
            let d2 = d.re * d.re + d.im * d.im;
            // A NaN divisor is kept (and then refused by `check`).
            if (d2 < best || d2.is_nan()) && !best.is_nan() {
                (best, pair) = (d2, (l, m));
            }
        }
    }
    Some(Separation {
        divisor: best.sqrt(),
        scale,
        pair,
    })
}

/// Returns `rcond` = (smallest divisor) / scale, with scale `max(‖T‖_F, ‖S‖_F)`
/// (continuous) or `max(1, ‖T‖_F ‖S‖_F)` (discrete); `1.0` for an empty problem.
///
/// Fails with [`GramianError::Singular`] when the smallest divisor is at most
/// `10 · max(m, n) · eps · scale` (within the backward error of the Schur forms
/// of being exactly singular); the message is `describe(λ, μ)` for the offending
/// eigenvalues `λ` of `T` and `μ` of `S`.
pub(crate) fn check<S: Scalar>(
    t: MatRef<'_, S>,
    s: MatRef<'_, S>,
    kind: Kind,
    describe: &dyn Fn(c64, c64) -> String,
) -> Result<f64> {
    let Some(sep) = estimate(t, s, kind) else {
        return Ok(1.0);
    };
    let size = 10.0 * t.nrows().max(s.nrows()) as f64;
    // Written so that a NaN divisor is refused too.
    if sep.divisor.partial_cmp(&(size * f64::EPSILON * sep.scale))
        != Some(std::cmp::Ordering::Greater)
    {
        return Err(GramianError::Singular(describe(sep.pair.0, sep.pair.1)));
    }
    Ok(sep.rcond())
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::Mat;

    fn one(x: f64) -> Mat<f64> {
        Mat::from_fn(1, 1, |_, _| x)
    }

    #[test]
    fn discrete_scale_beyond_the_overflow_threshold() {
        // 1 − λ μ̄ = 1 − 6e320: well separated, though λ μ̄ itself overflows
        let (t, s) = (one(2e160), one(3e160));
        let sep = estimate(t.as_ref(), s.as_ref(), Kind::Discrete).unwrap();
        assert!((sep.rcond() - 1.0).abs() < 1e-12, "{}", sep.rcond());
        let no = |_: c64, _: c64| String::new();
        assert!(check(t.as_ref(), s.as_ref(), Kind::Discrete, &no).is_ok());
        // and at λ μ̄ = 1 exactly (2^500 · 2^-500) the equation is refused
        let (t, s) = (one(2f64.powi(500)), one(2f64.powi(-500)));
        assert!(check(t.as_ref(), s.as_ref(), Kind::Discrete, &no).is_err());
    }

    #[test]
    fn tiny_scales_keep_their_separation() {
        let no = |_: c64, _: c64| String::new();
        let (t, s) = (one(1e-200), one(2e-200));
        let sep = estimate(t.as_ref(), s.as_ref(), Kind::Discrete).unwrap();
        assert!((sep.rcond() - 1.0).abs() < 1e-12);
        let sep = estimate(t.as_ref(), s.as_ref(), Kind::Continuous).unwrap();
        assert!((sep.rcond() - 1.5).abs() < 1e-12, "{}", sep.rcond());
        let (t, s) = (one(1e-200), one(-1e-200));
        assert!(check(t.as_ref(), s.as_ref(), Kind::Continuous, &no).is_err());
    }
}
