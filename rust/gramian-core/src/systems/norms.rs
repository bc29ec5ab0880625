//! The H∞ norm of a stable system, and the L∞ norm on the imaginary axis (unit
//! circle) of any system without poles there, by the Hamiltonian level-set
//! iteration (Boyd–Balakrishnan 1990, Bruinsma–Steinbuch 1990).
//!
//! γ is a singular value of `G(jω)` exactly when `jω` is an eigenvalue of
//!
//! ```text
//! H(γ) = [ A − B R⁻¹ Dᵀ C        −γ B R⁻¹ Bᵀ        ]    R = DᵀD − γ² I
//!        [ γ Cᵀ S⁻¹ C            −(A − B R⁻¹ Dᵀ C)ᵀ ]    S = DDᵀ − γ² I
//! ```
//!
//! whenever `jω` is not an eigenvalue of `A`; stability is not needed. So the
//! same iteration gives `‖G‖_L∞ = sup_ω σ_max(G(jω))` of an unstable system
//! ([`linf_norm`]); the H∞ norm ([`hinf_norm`]) is that number for a stable
//! system and `∞` otherwise.
//!
//! Starting from a lower bound γ_lb (the best of σ_max(G(jω)) at DC, at the
//! resonant poles' frequencies and on a frequency grid, locally maximized; and
//! ‖D‖ at infinity), each step takes γ = (1 + 2 tol) γ_lb, finds the imaginary
//! eigenvalues of H(γ), and raises γ_lb to the largest σ_max(G(jω)) found in the
//! intervals they bound (at the midpoint, then by a local maximization). No
//! imaginary eigenvalue means ‖G‖∞ < γ: the result satisfies
//! `γ_lb ≤ ‖G‖∞ ≤ (1 + 2 tol) γ_lb`. Convergence is quadratic; the initial bound
//! usually makes the first test succeed.
//!
//! The eigenvalues of H(γ) come from Van Loan's square-reduced method
//! ([`crate::linalg::hamiltonian`]: λ² from an n × n problem, about half the work of the
//! 2n × 2n one), whose error grows for small |λ|; see `imaginary_eigenvalues`
//! for how crossings far below ‖H‖ are handled (a probed band near DC, or the
//! 2n × 2n eigenvalues when a slow pole makes that unsafe).
//!
//! Before the iteration the system is equilibrated (`TB01ID`-style diagonal
//! similarity) and scaled by powers of 2, `G̃(s) = G(βs)/α` (exact:
//! `‖G‖∞ = α‖G̃‖∞`, `ω_peak = β ω̃_peak`), so that inputs with entries near
//! 1e-200 or 1e200 are handled like well-scaled ones. Discrete time goes
//! through the bilinear map of [`crate::systems::bilinear`], which maps the unit
//! circle onto the imaginary axis (and keeps poles off it).
//!
//! | here | SLICOT |
//! | --- | --- |
//! | [`hinf_norm`] | `AB13DD` (`DICO = 'C'`, with `TB01ID` equilibration) |
//! | [`hinf_norm_discrete`] | `AB13DD` (`DICO = 'D'`) |
//! | [`linf_norm`], [`linf_norm_discrete`] | `AB13DD` (which computes the L∞ norm for any `A` without eigenvalues on the axis/circle) |

use crate::error::{require_system, GramianError, Result};
use crate::linalg::hamiltonian::{eigenvalues, squared_eigenvalues, Hamiltonian};
use crate::linalg::schur::{blocks, real_schur};
use crate::linalg::sylvester::scaling::scale_by_exponent;
use crate::linalg::sylvester::Scalar;
use crate::systems::bilinear::{bilinear, Direction};
use crate::systems::equilibrate::{equilibrate_if_worthwhile, log2_norm, Scope};
use crate::systems::frequency::TransferEvaluator;
use faer::linalg::matmul::matmul;
use faer::linalg::solvers::Solve;
use faer::{c64, Accum, Mat, MatRef, Par};

/// Largest number of level-set steps (convergence takes a handful).
const MAX_STEPS: usize = 60;

/// `(‖G‖∞, ω_peak)` of a continuous-time system.
///
/// `ω_peak = ∞` when the norm is `‖D‖₂`, attained at infinite frequency, and 0
/// when `G` is constant (no states). A system with no inputs or no outputs has
/// the empty transfer matrix: `(0, 0)`. `(∞, NaN)` when `A` has an eigenvalue
/// with nonnegative real part (no peak frequency).
///
/// The system is first equilibrated (diagonal power-of-2 state similarity,
/// [`crate::systems::equilibrate`]) and scaled by powers of 2 in magnitude and
/// frequency (see [`Scaled`]), so the iteration sees entries of order one
/// whatever the scale of the input (1e-200 or 1e200 alike).
///
/// Errors: `InvalidInput` for shapes, non-finite entries or `tol ∉ (0, 1)`;
/// `NoConvergence` when the iteration does not converge or the frequency
/// response cannot be evaluated.
pub fn hinf_norm(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    c: MatRef<'_, f64>,
    d: MatRef<'_, f64>,
    tol: f64,
    par: Par,
) -> Result<(f64, f64)> {
    continuous_norm(a, b, c, d, tol, par, Spectrum::Stable, None)
}

/// `(‖G‖_L∞, ω_peak)`: `sup_ω σ_max(G(jω))` of a continuous-time system whose
/// `A` may be unstable, by the same level-set iteration as [`hinf_norm`] (which
/// is this function after its stability check).
///
/// The conventions of [`hinf_norm`] for `ω_peak` and for empty systems. When `A`
/// has an eigenvalue on the imaginary axis (`|Re λ| ≤ AXIS_TOL · ‖A‖_F` after
/// scaling, i.e. within rounding), the result is `(∞, |Im λ|)`: the realization
/// has a pole there (even if it is an uncontrollable or unobservable mode that
/// the transfer matrix does not show; remove such modes first).
///
/// Errors: those of [`hinf_norm`].
pub fn linf_norm(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    c: MatRef<'_, f64>,
    d: MatRef<'_, f64>,
    tol: f64,
    par: Par,
) -> Result<(f64, f64)> {
    continuous_norm(a, b, c, d, tol, par, Spectrum::OffAxis, None)
}

/// Which spectra of `A` a norm accepts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Spectrum {
    /// H∞: `(∞, NaN)` unless every pole is in the open left half plane (disc).
    Stable,
    /// L∞: any poles, `(∞, ω)` only for a pole on the axis (circle) at ω.
    OffAxis,
}

/// Poles within this multiple of `‖A‖_F` (relative to the unit circle's radius
/// 1 in discrete time, times `max(1, ‖A‖_F)`) of the axis count as on it.
pub const AXIS_TOL: f64 = 100.0 * f64::EPSILON;

/// A realization with (nearly) the transfer function of a given stable one on
/// which the level-set iteration resolves its crossings: the caller's remedy for
/// realizations whose states cancel, such as the error system `G − G_r` of a good
/// reduction (its Hamiltonian, with blocks of size `‖B‖²/γ` and `‖C‖²/γ` for a
/// small norm γ, is too badly scaled for the squared-eigenvalue method).
/// [`crate::mor::minimal`] supplies the balanced minimal realization; without
/// one, the iteration falls back to the eigenvalues of the `2n × 2n` H(γ).
pub trait Rerealize {
    /// A realization of the stable `(A, B, C)` within `tail` in H∞, or `None`
    /// when there is none; `schur = (T, Z)` is a real Schur form `A = Z T Zᵀ`.
    fn rerealize(
        &self,
        a: MatRef<'_, f64>,
        b: MatRef<'_, f64>,
        c: MatRef<'_, f64>,
        schur: (MatRef<'_, f64>, MatRef<'_, f64>),
        tail: f64,
        par: Par,
    ) -> Option<Rerealized>;
}

/// `(Ã, B̃, C̃)` with `‖C (sI − A)⁻¹ B − C̃ (sI − Ã)⁻¹ B̃‖∞ ≤ bound`.
pub struct Rerealized {
    pub a: Mat<f64>,
    pub b: Mat<f64>,
    pub c: Mat<f64>,
    pub bound: f64,
}

/// Any of the four norms ([`hinf_norm`], [`linf_norm`] and their discrete-time
/// forms: `discrete` selects the time domain, `spectrum` H∞ or L∞), with
/// `rerealize` used where the given realization's Hamiltonian cannot be resolved
/// by the squared-eigenvalue method (see [`Rerealize`]). The result has the
/// guarantee of [`hinf_norm`], `γ ≤ ‖G‖ ≤ (1 + 2 tol) γ`, in either case.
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
    rerealize: Option<&dyn Rerealize>,
) -> Result<(f64, f64)> {
    if discrete {
        discrete_norm(a, b, c, d, tol, par, spectrum, rerealize)
    } else {
        continuous_norm(a, b, c, d, tol, par, spectrum, rerealize)
    }
}

/// [`hinf_norm`] or [`linf_norm`] of a continuous-time system.
#[allow(clippy::too_many_arguments)]
fn continuous_norm(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    c: MatRef<'_, f64>,
    d: MatRef<'_, f64>,
    tol: f64,
    par: Par,
    spectrum: Spectrum,
    rerealize: Option<&dyn Rerealize>,
) -> Result<(f64, f64)> {
    let Some(s) = Scaled::new(a, b, c, d, tol, true)? else {
        return Ok(trivial(d));
    };
    let (gamma, omega) = scaled_norm(&s, tol, par, spectrum, rerealize)?;
    Ok((gamma * s.alpha, omega * s.beta))
}

/// `(‖G‖∞, θ_peak)` of a discrete-time system, `θ_peak ∈ [0, π]` in radians per
/// sample (`G(e^{jθ})` peaks there; divide by the sampling time for rad/s).
///
/// The same conventions as [`hinf_norm`]: `(0, 0)` without inputs or outputs,
/// `(‖D‖₂, 0)` without states, `(∞, NaN)` when `A` has an eigenvalue with
/// `|λ| ≥ 1`. After equilibration and magnitude scaling, the bilinear map
/// ([`crate::systems::bilinear`], `z = (1 + s)/(1 − s)`, which keeps the norm
/// and maps `θ` to `ω = tan(θ/2)`) gives a continuous system for [`hinf_norm`].
///
/// Errors: those of [`hinf_norm`], and `Singular` when `I + A` is numerically
/// singular (a stable pole within rounding of `z = −1`).
pub fn hinf_norm_discrete(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    c: MatRef<'_, f64>,
    d: MatRef<'_, f64>,
    tol: f64,
    par: Par,
) -> Result<(f64, f64)> {
    discrete_norm(a, b, c, d, tol, par, Spectrum::Stable, None)
}

/// `(‖G‖_L∞, θ_peak)`: `sup_θ σ_max(G(e^{jθ}))` of a discrete-time system whose
/// `A` may be unstable, `θ_peak ∈ [0, π]`; [`hinf_norm_discrete`] without the
/// stability requirement. `(∞, |arg λ|)` when `A` has an eigenvalue on the unit
/// circle (`||λ| − 1| ≤ AXIS_TOL · max(1, ‖A‖_F)` after scaling).
///
/// Errors: those of [`hinf_norm_discrete`].
pub fn linf_norm_discrete(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    c: MatRef<'_, f64>,
    d: MatRef<'_, f64>,
    tol: f64,
    par: Par,
) -> Result<(f64, f64)> {
    discrete_norm(a, b, c, d, tol, par, Spectrum::OffAxis, None)
}

/// [`hinf_norm_discrete`] or [`linf_norm_discrete`].
#[allow(clippy::too_many_arguments)]
fn discrete_norm(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    c: MatRef<'_, f64>,
    d: MatRef<'_, f64>,
    tol: f64,
    par: Par,
    spectrum: Spectrum,
    rerealize: Option<&dyn Rerealize>,
) -> Result<(f64, f64)> {
    let Some(s) = Scaled::new(a, b, c, d, tol, false)? else {
        return Ok(trivial(d));
    };
    let (t, _) = real_schur(s.a.as_ref(), par)?;
    let poles = blocks::eigenvalues(t.as_ref());
    match spectrum {
        Spectrum::Stable => {
            if poles.iter().any(|l| l.norm() >= 1.0 || l.norm().is_nan()) {
                return Ok((f64::INFINITY, f64::NAN));
            }
        }
        Spectrum::OffAxis => {
            if poles.iter().any(|l| l.norm().is_nan()) {
                return Err(GramianError::NoConvergence(
                    "L∞ norm: the Schur form of A has non-finite eigenvalues".into(),
                ));
            }
            let band = AXIS_TOL * s.a.norm_l2().max(1.0);
            if let Some(l) = poles.iter().find(|l| (l.norm() - 1.0).abs() <= band) {
                return Ok((f64::INFINITY, l.im.atan2(l.re).abs()));
            }
        }
    }
    let (ac, bc, cc, dc) = bilinear(
        s.a.as_ref(),
        s.b.as_ref(),
        s.c.as_ref(),
        s.d.as_ref(),
        Direction::ToContinuous,
    )?;
    let (gamma, omega) = continuous_norm(
        ac.as_ref(),
        bc.as_ref(),
        cc.as_ref(),
        dc.as_ref(),
        tol,
        par,
        spectrum,
        rerealize,
    )?;
    if gamma.is_infinite() && spectrum == Spectrum::Stable {
        // The map keeps stability; a pole pushed onto the axis by rounding.
        return Ok((f64::INFINITY, f64::NAN));
    }
    let theta = if omega.is_infinite() {
        std::f64::consts::PI
    } else {
        2.0 * omega.atan()
    };
    Ok((gamma * s.alpha, theta))
}

/// The norm of a system without states, inputs or outputs: `(‖D‖₂, 0)`
/// (0 for an empty `D`).
fn trivial(d: MatRef<'_, f64>) -> (f64, f64) {
    (sigma_max(d), 0.0)
}

/// `G̃(s) = G(β s) / α` of the equilibrated system (`Ã, B̃, C̃`, the input
/// itself when it is well scaled already, see
/// [`crate::systems::equilibrate::equilibrate_if_worthwhile`]):
/// `(Ã / β, B̃ / (β 2^{k_b}), C̃ / 2^{k_c}, D / α)` with `α = 2^{k_b + k_c}`.
///
/// `β = 2^round(log2 ‖Ã‖_F)` (frequency scaling; only for continuous time, where
/// it keeps `‖G‖∞` and maps the peak `ω̃` to `ω = β ω̃`; 1 in discrete time),
/// `α = 2^round(log2 max(‖B̃‖‖C̃‖/β, ‖D‖))` (magnitude: `‖G‖∞ = α ‖G̃‖∞`), split
/// between `B` and `C` so that both get about the same norm. Powers of 2 keep
/// every entry exact (barring subnormals). As LAPACK's drivers scale a matrix
/// only outside a safe range, each scaling is applied only when its exponent
/// exceeds [`SAFE_EXPONENT`] (so well-scaled input is iterated on as given).
struct Scaled {
    a: Mat<f64>,
    b: Mat<f64>,
    c: Mat<f64>,
    d: Mat<f64>,
    alpha: f64,
    beta: f64,
}

/// Scalings by `2^k` with `|k| ≤ SAFE_EXPONENT` (about 1e±19) are skipped: the
/// Hamiltonian's entries (up to `‖A‖²`, `γ²`) stay far from under/overflow.
const SAFE_EXPONENT: f64 = 64.0;

impl Scaled {
    /// Validates the system and `tol`; `None` when it has no states, inputs or
    /// outputs (its norm is [`trivial`]).
    fn new(
        a: MatRef<'_, f64>,
        b: MatRef<'_, f64>,
        c: MatRef<'_, f64>,
        d: MatRef<'_, f64>,
        tol: f64,
        continuous: bool,
    ) -> Result<Option<Self>> {
        if !(tol > 0.0 && tol < 1.0) {
            return Err(GramianError::InvalidInput(format!(
                "tol must be in (0, 1), got {tol}"
            )));
        }
        let (n, m, p) = require_system(a, b, c, d)?;
        if !d.is_all_finite() {
            return Err(GramianError::InvalidInput(
                "D has non-finite entries".into(),
            ));
        }
        // Checks A, B, C for NaN/Inf.
        let e = equilibrate_if_worthwhile(a, b, c, Scope::System)?;
        if n == 0 || m == 0 || p == 0 {
            return Ok(None);
        }
        let (a, b, c) = match &e {
            Some(e) => (e.a.as_ref(), e.b.as_ref(), e.c.as_ref()),
            None => (a, b, c),
        };
        let exponent = |x: f64| {
            if x.is_finite() && x.abs() > SAFE_EXPONENT {
                x.round()
            } else {
                0.0
            }
        };
        let kf = if continuous {
            exponent(log2_norm(a))
        } else {
            0.0
        };
        let (lb, lc) = (log2_norm(b) - kf, log2_norm(c));
        let both = lb.is_finite() && lc.is_finite();
        let lg = if both { lb + lc } else { f64::NEG_INFINITY };
        let ka = exponent(lg.max(log2_norm(d)));
        // k_b − k_c ≈ lb − lc and k_b + k_c = ka balance ‖B̃‖ and ‖C̃‖.
        let kb = if ka == 0.0 {
            0.0
        } else if both {
            (0.5 * (ka + lb - lc)).round()
        } else {
            (0.5 * ka).round()
        };
        let kc = ka - kb;
        let scaled = |m: MatRef<'_, f64>, k: f64| (-k).exp2() * m;
        Ok(Some(Self {
            a: scaled(a, kf),
            b: scaled(b, kf + kb),
            c: scaled(c, kc),
            d: scaled(d, ka),
            alpha: ka.exp2(),
            beta: kf.exp2(),
        }))
    }
}

/// [`hinf_norm`] or [`linf_norm`] of a scaled, nonempty system.
fn scaled_norm(
    s: &Scaled,
    tol: f64,
    par: Par,
    spectrum: Spectrum,
    rerealize: Option<&dyn Rerealize>,
) -> Result<(f64, f64)> {
    let (a, b, c, d) = (s.a.as_ref(), s.b.as_ref(), s.c.as_ref(), s.d.as_ref());
    let g = TransferEvaluator::new(a, b, c, d, par)?;
    let poles = g.poles();
    if poles.iter().any(|p| !p.re.is_finite()) {
        return Err(GramianError::NoConvergence(
            "H∞ norm: the Schur form of A has non-finite eigenvalues".into(),
        ));
    }
    match spectrum {
        Spectrum::Stable => {
            if poles.iter().any(|p| p.re >= 0.0) {
                return Ok((f64::INFINITY, f64::NAN));
            }
        }
        Spectrum::OffAxis => {
            let band = AXIS_TOL * a.norm_l2();
            if let Some(p) = poles.iter().find(|p| p.re.abs() <= band) {
                return Ok((f64::INFINITY, p.im.abs()));
            }
        }
    }
    let sigma = |w: f64| sigma_max(g.eval(c64::new(0.0, w)).as_ref());
    let (mut gamma_lb, mut peak) = initial_bound(&g, &poles, &sigma)?;
    let d_norm = sigma_max(d);
    if d_norm >= gamma_lb {
        (gamma_lb, peak) = (d_norm, f64::INFINITY);
    }
    if gamma_lb == 0.0 {
        return Ok((0.0, 0.0));
    }
    // Only a stable realization can be rerealized (balanced).
    let stable = poles.iter().all(|p| p.re < 0.0);
    let rerealize = rerealize.filter(|_| stable);
    level_set(a, b, c, d, &g, (gamma_lb, peak), tol, par, rerealize)
}

/// The level-set iteration from the lower bound `(γ_lb, ω)` (γ_lb ≥ ‖D‖₂, > 0)
/// of the system `g` = (a, b, c, d) without poles on the imaginary axis.
#[allow(clippy::too_many_arguments)]
fn level_set(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    c: MatRef<'_, f64>,
    d: MatRef<'_, f64>,
    g: &TransferEvaluator,
    start: (f64, f64),
    tol: f64,
    par: Par,
    rerealize: Option<&dyn Rerealize>,
) -> Result<(f64, f64)> {
    let sigma = |w: f64| sigma_max(g.eval(c64::new(0.0, w)).as_ref());
    let (mut gamma_lb, mut peak) = start;
    let slowest = g
        .poles()
        .iter()
        .map(|p| p.norm())
        .fold(f64::INFINITY, f64::min);
    // A strongly cancelling realization is rerealized before any Hamiltonian is
    // formed (its squared eigenvalues would be unusable); a milder one when they
    // turn out to be.
    let cancelling = b.norm_l2() * c.norm_l2() > CANCELLATION_RATIO * gamma_lb * a.norm_l2();
    if let Some(r) = rerealize.filter(|_| cancelling) {
        if let Some(result) = rerealized_norm(r, a, b, c, d, g, (gamma_lb, peak), tol, par) {
            return result;
        }
    }
    for _ in 0..MAX_STEPS {
        let gamma = (1.0 + 2.0 * tol) * gamma_lb;
        let (omegas, band) = match imaginary_eigenvalues(a, b, c, d, gamma, slowest, par)? {
            Crossings::Resolved(found) => found,
            Crossings::Unresolved(blocks) => {
                let remedy = rerealize
                    .and_then(|r| rerealized_norm(r, a, b, c, d, g, (gamma_lb, peak), tol, par));
                match remedy {
                    Some(result) => return result,
                    None => dense_crossings(&blocks, par)?,
                }
            }
        };
        if omegas.is_empty() && band.is_none() {
            return Ok((gamma_lb, peak));
        }
        let above = |s: f64| s > gamma * (1.0 + 8.0 * f64::EPSILON);
        // Unresolved low crossings lie in the band [0, 2ω_u], where σ_max is smooth
        // and nearly linear in ω² (the poles are far): its maximum there is at an
        // end; a few points are probed.
        let mut band_confirmed = false;
        if let Some(wb) = band {
            for w in [0.0, 0.5 * wb, wb, 1.5 * wb, 2.0 * wb] {
                let s = sigma(w);
                if s > gamma_lb {
                    (gamma_lb, peak) = (s, w);
                }
                band_confirmed |= above(s);
            }
        }
        // σ_max > γ between consecutive crossings: the midpoints (Bruinsma–Steinbuch),
        // then a local maximization inside each interval so that the next
        // certification usually succeeds. Every gap between consecutive
        // candidates is searched (spurious candidates only split intervals), and
        // so is [0, ω₁]: σ_max(G(jω)) is even in ω, so an odd number of
        // nonnegative crossings means σ_max > γ at DC.
        let mut intervals: Vec<(f64, f64)> =
            omegas.first().map(|w| (0.0, w.0)).into_iter().collect();
        intervals.extend(omegas.windows(2).map(|w| (w[0].0, w[1].0)));
        // Raises γ_lb to the best local maximum in the brackets; true when one
        // exceeds the tested level γ.
        let mut search = |brackets: &mut dyn Iterator<Item = (f64, f64, f64)>| {
            let mut confirmed = false;
            for (lo, mid, hi) in brackets {
                let (s, w) = local_max(&sigma, lo, mid, hi);
                if s > gamma_lb {
                    gamma_lb = s;
                    peak = w;
                }
                confirmed |= above(s);
            }
            confirmed
        };
        // In exact arithmetic σ_max exceeds γ inside these intervals. The crossings
        // of a very sharp peak carry the eigenvalue error of a nearly double pair,
        // so the peak may lie just outside the interval they bound: then search
        // the neighbourhood of each crossing that its error may spread over. If
        // still no value above γ is found, the crossings are rounding artifacts at
        // the peak (σ_max ≈ γ there) or spurious candidates: stop.
        let in_intervals = search(&mut intervals.iter().map(|&(lo, hi)| (lo, 0.5 * (lo + hi), hi)));
        let confirmed = band_confirmed
            || in_intervals
            || search(
                &mut omegas
                    .iter()
                    .map(|&(w, slack)| (w * (1.0 - slack), w, w * (1.0 + slack))),
            );
        if !confirmed {
            return Ok((gamma_lb, peak));
        }
    }
    Err(GramianError::NoConvergence(format!(
        "H∞ level-set iteration did not converge in {MAX_STEPS} steps (last lower bound {gamma_lb})"
    )))
}

/// `‖B‖_F ‖C‖_F / (γ_lb ‖A‖_F)` above which the states of a realization cancel so
/// much that its Hamiltonian (blocks `‖B‖²/γ`, `‖C‖²/γ` against `‖A‖`) is
/// rerealized at once (a speed choice only: the result has the same guarantee).
const CANCELLATION_RATIO: f64 = 1e4;

/// Largest number of poles whose frequencies `Im p` seed the lower bound, the
/// least damped first (all resonant ones for n ≤ 2000: n evaluations of O(n²)
/// cost less than one Hamiltonian solve).
const POLE_CANDIDATES: usize = 1000;
/// Poles with a damping ratio `|Re p| / |p|` below this are resonant candidates;
/// better damped ones give broad peaks that the grid finds.
const RESONANT_DAMPING: f64 = 0.3;
/// The least damped poles whose modulus `|p|` is a candidate too.
const REFINED_POLES: usize = 24;
/// Points of the logarithmic frequency grid spanning the poles' magnitudes.
const GRID_POINTS: usize = 24;
/// Local maxima of the sampled values refined by [`local_max`].
const REFINED_MAXIMA: usize = 3;

/// A lower bound `(σ_max(G(jω)), ω)` attained at a finite ω: σ_max at DC, at the
/// frequencies of the least damped poles and on a logarithmic grid, with the
/// best local maxima refined. Each value costs one O(n²) evaluation, far less
/// than a Hamiltonian eigenvalue solve, and a bound within `(1 + 2 tol)` of the
/// norm lets the first certification succeed.
///
/// Errors: `NoConvergence` when no sampled value is a number (an overflow in
/// the frequency response; the caller scales the system so that it cannot).
fn initial_bound(
    g: &TransferEvaluator,
    poles: &[c64],
    sigma: &impl Fn(f64) -> f64,
) -> Result<(f64, f64)> {
    let mut upper: Vec<&c64> = poles.iter().filter(|p| p.im >= 0.0).collect();
    let damping = |p: &c64| p.re.abs() / p.norm().max(f64::MIN_POSITIVE);
    upper.sort_by(|x, y| damping(x).total_cmp(&damping(y)));
    let mut freqs = vec![0.0];
    for (k, p) in upper.iter().enumerate().take(POLE_CANDIDATES) {
        if damping(p) < RESONANT_DAMPING {
            freqs.push(p.im);
        }
        if k < REFINED_POLES {
            freqs.push(p.norm());
        }
    }
    let (lo, hi) = poles
        .iter()
        .map(|p| p.norm())
        .fold((f64::INFINITY, 0.0f64), |(l, h), r| (l.min(r), h.max(r)));
    if lo > 0.0 && hi.is_finite() {
        let (l0, l1) = ((0.1 * lo).ln(), (10.0 * hi).ln());
        for k in 0..GRID_POINTS {
            freqs.push((l0 + (l1 - l0) * k as f64 / (GRID_POINTS - 1) as f64).exp());
        }
    }
    freqs.retain(|w| w.is_finite() && *w >= 0.0);
    freqs.sort_by(f64::total_cmp);
    freqs.dedup();
    let points: Vec<c64> = freqs.iter().map(|&w| c64::new(0.0, w)).collect();
    let (p, m) = g.shape();
    let values = g.eval_many(&points);
    // p·m > 0: the callers return early for systems without inputs or outputs.
    let sig: Vec<f64> = values
        .chunks(p * m)
        .map(|blk| sigma_max(MatRef::from_row_major_slice(blk, p, m)))
        .collect();
    // Local maxima of the sampled curve, best first.
    let k = freqs.len();
    let mut maxima: Vec<usize> = (0..k)
        .filter(|&i| (i == 0 || sig[i] >= sig[i - 1]) && (i + 1 == k || sig[i] >= sig[i + 1]))
        .collect();
    maxima.sort_by(|&x, &y| sig[y].total_cmp(&sig[x]));
    // Every index below is < k = freqs.len() = sig.len() (k ≥ 1: DC is always sampled).
    let Some(&top) = maxima.first() else {
        return Err(GramianError::NoConvergence(
            "H∞ norm: the frequency response is not finite on the initial grid".into(),
        ));
    };
    let mut best = (sig[top], freqs[top]);
    // DC is a stationary point already (σ_max is even in ω).
    for &i in maxima.iter().filter(|&&i| i > 0).take(REFINED_MAXIMA) {
        let lo = if i == 0 { 0.0 } else { freqs[i - 1] };
        let hi = if i + 1 == k {
            2.0 * freqs[i]
        } else {
            freqs[i + 1]
        };
        let (s, w) = local_max(sigma, lo, freqs[i], hi);
        if s > best.0 {
            best = (s, w);
        }
    }
    Ok(best)
}

/// Largest number of golden-section steps of [`local_max`].
const GOLDEN_STEPS: usize = 80;
/// Golden-section searches stop when the bracket is this narrow (relative): a
/// resonance of damping ζ needs about ζ·√tol to resolve σ to `tol`.
const GOLDEN_RESOLUTION: f64 = 1e-13;
/// Smallest relative half-width of the neighbourhood of an unconfirmed crossing
/// searched for the peak (above the ≈ √ε error of a nearly double imaginary
/// eigenvalue; low crossings get a wider one, see [`imaginary_eigenvalues`]).
const CROSSING_SLACK: f64 = 1e-6;

/// The largest `(σ(ω), ω)` seen by a golden-section search for a maximum of σ
/// on `[lo, hi]`, `mid` being evaluated too.
fn local_max(sigma: &impl Fn(f64) -> f64, lo: f64, mid: f64, hi: f64) -> (f64, f64) {
    let inv_phi = 0.5 * (5f64.sqrt() - 1.0);
    let (mut a, mut b) = (lo, hi);
    let mut best = (sigma(mid), mid);
    let mut x1 = b - inv_phi * (b - a);
    let mut x2 = a + inv_phi * (b - a);
    let (mut f1, mut f2) = (sigma(x1), sigma(x2));
    for _ in 0..GOLDEN_STEPS {
        if f1.max(f2) > best.0 {
            best = if f1 > f2 { (f1, x1) } else { (f2, x2) };
        }
        if b - a <= GOLDEN_RESOLUTION * b.abs() {
            break;
        }
        if f1 >= f2 {
            b = x2;
            (x2, f2) = (x1, f1);
            x1 = b - inv_phi * (b - a);
            f1 = sigma(x1);
        } else {
            a = x1;
            (x1, f1) = (x2, f2);
            x2 = a + inv_phi * (b - a);
            f2 = sigma(x2);
        }
    }
    if f1.max(f2) > best.0 {
        best = if f1 > f2 { (f1, x1) } else { (f2, x2) };
    }
    best
}

/// `μ = λ²` are trusted to classify `λ` where `|μ|` exceeds this multiple of their
/// absolute error `η`: there `ω = √|μ|` is accurate to `η / (2|μ|) ≤ 5e-5`
/// relative (`√(η/|μ|) ≤ 1e-2` for a nearly double pair).
const SQUARED_TRUST: f64 = 1e4;
/// Below `ω_u = √(SQUARED_TRUST · η)` the crossings are not resolved by `μ`; the
/// whole band `[0, ω_u]` is searched instead when the slowest pole is this many
/// times farther (σ_max is then smooth and even there, so a golden-section search
/// finds its maximum; a peak at DC gives such `μ` at every certification).
const SMOOTH_BAND: f64 = 100.0;

/// Candidate crossings `(ω, relative slack)` and the unresolved band's `ω_u`.
type Candidates = (Vec<(f64, f64)>, Option<f64>);

/// What the squared eigenvalues of H(γ) tell about its imaginary eigenvalues.
enum Crossings {
    /// The candidates (see [`imaginary_eigenvalues`]).
    Resolved(Candidates),
    /// Too inaccurate near the slowest poles: H(γ) is returned for a dense solve.
    Unresolved(Box<HamiltonianBlocks>),
}

/// The norm through a better realization `(Ã, B̃, C̃, D)` from `rerealize`, with
/// `‖G − G̃‖∞ ≤ δ ≤ tol γ_lb / 4`: `γ̃` and its peak `ω̃` to `tol / 2`, then
/// `γ = σ_max(G(jω̃))` on the given realization (a true lower bound), or the
/// current bound if larger. `‖G‖ ≤ (1 + tol) γ̃ + δ ≤ (1 + tol)(γ + δ) + δ ≤
/// (1 + 2 tol) γ`: the guarantee of the iteration. `None` when `rerealize`
/// has no realization (or its norm fails): the caller goes dense.
#[allow(clippy::too_many_arguments)]
fn rerealized_norm(
    rerealize: &dyn Rerealize,
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    c: MatRef<'_, f64>,
    d: MatRef<'_, f64>,
    g: &TransferEvaluator,
    (gamma_lb, peak): (f64, f64),
    tol: f64,
    par: Par,
) -> Option<Result<(f64, f64)>> {
    let sigma = |w: f64| sigma_max(g.eval(c64::new(0.0, w)).as_ref());
    let r = rerealize.rerealize(a, b, c, g.real_schur(), 0.25 * tol * gamma_lb, par)?;
    let (_, omega) = continuous_norm(
        r.a.as_ref(),
        r.b.as_ref(),
        r.c.as_ref(),
        d,
        0.5 * tol,
        par,
        Spectrum::OffAxis,
        None,
    )
    .ok()?;
    let at_peak = if omega.is_finite() {
        (sigma(omega), omega)
    } else {
        (sigma_max(d), f64::INFINITY)
    };
    if !at_peak.0.is_finite() {
        return None;
    }
    Some(Ok(if at_peak.0 >= gamma_lb {
        at_peak
    } else {
        (gamma_lb, peak)
    }))
}

/// Sorted nonnegative candidates ω for jω an eigenvalue of H(γ), each with the
/// relative half-width of the neighbourhood its error may spread over.
///
/// The eigenvalues come as `μ = λ²` from the square-reduced method
/// ([`crate::linalg::hamiltonian`]), with an absolute error `η ≈ n ε ‖H²‖`. A simple
/// imaginary pair `±jω` gives a real `μ = −ω²` (it stays exactly real under real
/// perturbations); a nearly double one may turn into a complex pair with
/// `|Im μ| ≲ √(η |μ|)`. Every `μ` with `Re μ ≤ η` and `|Im μ|` below that bound
/// is taken (a spurious candidate only costs σ_max evaluations: the level-set
/// step keeps only values above γ). ω = √|μ| is accurate to `≈ √(η/|μ|)` relative.
/// `μ` too small to resolve give the band `[0, 2ω_u]` (returned as `Some(ω_u)`)
/// when the slowest pole (modulus `slowest`) is far enough; otherwise the
/// crossings are [`Crossings::Unresolved`] (for [`dense_crossings`]).
#[allow(clippy::too_many_arguments)]
fn imaginary_eigenvalues(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    c: MatRef<'_, f64>,
    d: MatRef<'_, f64>,
    gamma: f64,
    slowest: f64,
    par: Par,
) -> Result<Crossings> {
    let n = a.nrows();
    let blocks = hamiltonian_blocks(a, b, c, d, gamma, par);
    let (mu, scale) = squared_eigenvalues(&blocks.view(), par)?;
    let eta = (n as f64) * f64::EPSILON * scale;
    let mu_u = SQUARED_TRUST * eta;
    if !squares_usable(&mu, mu_u, slowest) {
        return Ok(Crossings::Unresolved(Box::new(blocks)));
    }
    let unresolved = mu.iter().any(|m| m.norm() <= mu_u);
    let band = unresolved.then(|| mu_u.sqrt());
    let mut omegas: Vec<(f64, f64)> = mu
        .iter()
        .filter(|m| m.norm() > mu_u)
        .filter(|m| m.im >= 0.0 && m.re <= eta && m.im <= 2.0 * (eta * m.norm()).sqrt())
        .map(|m| {
            let slack = (4.0 * (eta / m.norm()).sqrt()).max(CROSSING_SLACK);
            (m.norm().sqrt(), slack)
        })
        .collect();
    omegas.sort_by(|x, y| x.0.total_cmp(&y.0));
    Ok(Crossings::Resolved((omegas, band)))
}

/// Candidate crossings from the eigenvalues of the `2n × 2n` H(γ) itself
/// (accurate for small `|λ|` too; about twice the work of the squared method).
fn dense_crossings(blocks: &HamiltonianBlocks, par: Par) -> Result<Candidates> {
    let mut omegas: Vec<(f64, f64)> = eigenvalues(blocks.view().dense(par)?.as_ref())?
        .iter()
        .filter(|l| l.im >= 0.0 && l.re.abs() <= 1e-8 * l.norm().max(1.0))
        .map(|l| (l.im, CROSSING_SLACK))
        .collect();
    omegas.sort_by(|x, y| x.0.total_cmp(&y.0));
    Ok((omegas, None))
}

/// Whether the `μ = λ²` (trusted above `mu_u`) classify the crossings: all
/// resolved, or the unresolved band `[0, √mu_u]` far below the slowest pole.
fn squares_usable(mu: &[c64], mu_u: f64, slowest: f64) -> bool {
    mu.iter().all(|m| m.norm() > mu_u) || slowest > SMOOTH_BAND * mu_u.sqrt()
}

/// The owned blocks of H(γ); [`HamiltonianBlocks::view`] lends them as a [`Hamiltonian`].
struct HamiltonianBlocks {
    f: Mat<f64>,
    g_l: Mat<f64>,
    g_r: Mat<f64>,
    q_l: Mat<f64>,
    q_r: Mat<f64>,
}

impl HamiltonianBlocks {
    fn view(&self) -> Hamiltonian<'_> {
        Hamiltonian {
            f: self.f.as_ref(),
            g_l: self.g_l.as_ref(),
            g_r: self.g_r.as_ref(),
            q_l: self.q_l.as_ref(),
            q_r: self.q_r.as_ref(),
        }
    }
}

/// The blocks of H(γ) of the module documentation: `F = A − B R⁻¹ Dᵀ C`,
/// `G = G_l G_rᵀ = −γ B R⁻¹ Bᵀ`, `Q = Q_l Q_rᵀ = γ Cᵀ S⁻¹ C` (γ > ‖D‖₂).
fn hamiltonian_blocks(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    c: MatRef<'_, f64>,
    d: MatRef<'_, f64>,
    gamma: f64,
    par: Par,
) -> HamiltonianBlocks {
    let n = a.nrows();
    let (p, m) = d.shape();
    let g2 = gamma * gamma;
    let mut r = Mat::<f64>::zeros(m, m); // DᵀD − γ² I
    matmul(r.as_mut(), Accum::Replace, d.transpose(), d, 1.0, par);
    let mut s = Mat::<f64>::zeros(p, p); // DDᵀ − γ² I
    matmul(s.as_mut(), Accum::Replace, d, d.transpose(), 1.0, par);
    for i in 0..m {
        r[(i, i)] -= g2;
    }
    for i in 0..p {
        s[(i, i)] -= g2;
    }
    // γ > ‖D‖₂ (γ = (1 + 2 tol) γ_lb with γ_lb ≥ ‖D‖₂ > … or γ_lb > 0 = ‖D‖₂):
    // R and S are negative definite, so the LU solves below are regular.
    let r_lu = r.partial_piv_lu();
    let mut dtc = Mat::<f64>::zeros(m, n);
    matmul(dtc.as_mut(), Accum::Replace, d.transpose(), c, 1.0, par);
    let rinv_dtc = r_lu.solve(&dtc);
    let rinv_bt = r_lu.solve(b.transpose().to_owned());
    let sinv_c = s.partial_piv_lu().solve(c.to_owned());
    let mut f = a.to_owned();
    matmul(f.as_mut(), Accum::Add, b, rinv_dtc.as_ref(), -1.0, par);
    let g_l = Mat::from_fn(n, m, |i, j| -gamma * b[(i, j)]);
    let q_l = Mat::from_fn(n, p, |i, j| gamma * c[(j, i)]);
    HamiltonianBlocks {
        f,
        g_l,
        g_r: rinv_bt.transpose().to_owned(),
        q_l,
        q_r: sinv_c.transpose().to_owned(),
    }
}

/// Largest singular value (0 for an empty matrix), real or complex. Entries far
/// from 1 (a static gain of 1e260, say) are scaled by a power of two first, so
/// that the SVD neither overflows nor underflows.
pub(crate) fn sigma_max<T: Scalar>(g: MatRef<'_, T>) -> f64 {
    fn unscaled<T: Scalar>(g: MatRef<'_, T>) -> f64 {
        if g.nrows() == 1 || g.ncols() == 1 {
            return g.norm_l2();
        }
        g.singular_values().map(|s| s[0]).unwrap_or(f64::NAN)
    }
    if g.nrows() == 0 || g.ncols() == 0 {
        return 0.0;
    }
    let amax = g.norm_max();
    if !amax.is_finite() || amax == 0.0 || (1e-150..=1e150).contains(&amax) {
        return unscaled(g);
    }
    let k = amax.log2().round() as i32;
    let mut x = g.to_owned();
    scale_by_exponent(x.as_mut(), -k);
    let mut y = Mat::from_fn(1, 1, |_, _| unscaled(x.as_ref()));
    scale_by_exponent(y.as_mut(), k);
    y[(0, 0)]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn static_gain_far_from_one() {
        // σ_max of [[3, 4], [0, 0]]·2^±900 and of the row [3, 4]·2^±900 is 5·2^±900
        // (no overflow in the SVD; faer's norm_l2 alone underflows at 2^-900)
        for k in [-900, 900] {
            let s = 2f64.powi(k);
            for rows in [1, 2] {
                let d = Mat::from_fn(rows, 2, |i, j| [[3.0, 4.0], [0.0, 0.0]][i][j] * s);
                let (a, b) = (Mat::<f64>::zeros(0, 0), Mat::zeros(0, 2));
                let c = Mat::zeros(rows, 0);
                let (norm, peak) = hinf_norm(
                    a.as_ref(),
                    b.as_ref(),
                    c.as_ref(),
                    d.as_ref(),
                    1e-10,
                    Par::Seq,
                )
                .unwrap();
                assert!(
                    (norm / (5.0 * s) - 1.0).abs() < 1e-14 && peak == 0.0,
                    "{norm}"
                );
            }
        }
    }

    #[test]
    fn second_order_resonance() {
        // G(s) = ω² / (s² + 2ζω s + ω²): peak 1/(2ζ√(1−ζ²)) at ω√(1−2ζ²)
        let (w0, z) = (10.0, 0.01);
        let a = Mat::from_fn(2, 2, |i, j| [[0.0, 1.0], [-w0 * w0, -2.0 * z * w0]][i][j]);
        let b = Mat::from_fn(2, 1, |i, _| [0.0, 1.0][i]);
        let c = Mat::from_fn(1, 2, |_, j| [w0 * w0, 0.0][j]);
        let d = Mat::<f64>::zeros(1, 1);
        let (norm, peak) = hinf_norm(
            a.as_ref(),
            b.as_ref(),
            c.as_ref(),
            d.as_ref(),
            1e-12,
            Par::Seq,
        )
        .unwrap();
        let expect = 1.0 / (2.0 * z * (1.0 - z * z).sqrt());
        assert!((norm - expect).abs() <= 1e-9 * expect);
        assert!((peak - w0 * (1.0 - 2.0 * z * z).sqrt()).abs() <= 1e-5 * w0);
    }

    /// Two decoupled modes `ω / ((s + σ)² + ω²)` (modal real form) as a 2 × 2
    /// system: σ_max(G) = max of the two, each peaking at `1/(2σ)` at `√(ω² − σ²)`.
    fn two_modes(slow: (f64, f64), fast: (f64, f64)) -> [Mat<f64>; 4] {
        let mut a = Mat::<f64>::zeros(4, 4);
        for (k, (w, s)) in [slow, fast].into_iter().enumerate() {
            let o = 2 * k;
            a[(o, o)] = -s;
            a[(o + 1, o + 1)] = -s;
            a[(o, o + 1)] = w;
            a[(o + 1, o)] = -w;
        }
        let b = Mat::from_fn(4, 2, |i, j| if i == 2 * j + 1 { 1.0 } else { 0.0 });
        let c = Mat::from_fn(2, 4, |i, j| if j == 2 * i { 1.0 } else { 0.0 });
        [a, b, c, Mat::<f64>::zeros(2, 2)]
    }

    /// The level-set iteration alone, from the value at DC (far below the peak)
    /// or from just below the peak (nearly double crossings).
    fn check_level_set(sys: &[Mat<f64>; 4], start: (f64, f64), expect: (f64, f64)) {
        let [a, b, c, d] = sys;
        let g = TransferEvaluator::new(a.as_ref(), b.as_ref(), c.as_ref(), d.as_ref(), Par::Seq)
            .unwrap();
        let (norm, peak) = level_set(
            a.as_ref(),
            b.as_ref(),
            c.as_ref(),
            d.as_ref(),
            &g,
            start,
            1e-12,
            Par::Seq,
            None,
        )
        .unwrap();
        assert!(
            (norm - expect.0).abs() <= 1e-9 * expect.0,
            "{norm} vs {}",
            expect.0
        );
        assert!(
            (peak - expect.1).abs() <= 1e-4 * expect.1 + 1e-6,
            "{peak} vs {}",
            expect.1
        );
    }

    /// `μ = λ²` of H(γ) and their error scale.
    fn squared_spectrum(sys: &[Mat<f64>; 4], gamma: f64) -> (Vec<c64>, f64) {
        let [a, b, c, d] = sys;
        let blocks = hamiltonian_blocks(
            a.as_ref(),
            b.as_ref(),
            c.as_ref(),
            d.as_ref(),
            gamma,
            Par::Seq,
        );
        squared_eigenvalues(&blocks.view(), Par::Seq).unwrap()
    }

    /// Whether the square-reduced eigenvalues are used for H(γ) (not the fallback).
    fn squared_trusted(sys: &[Mat<f64>; 4], gamma: f64) -> bool {
        let a = &sys[0];
        let (mu, scale) = squared_spectrum(sys, gamma);
        let slowest = (0..4)
            .map(|i| a[(i, i)].hypot(a[(i, i ^ 1)]))
            .fold(f64::INFINITY, f64::min);
        squares_usable(&mu, SQUARED_TRUST * 4.0 * f64::EPSILON * scale, slowest)
    }

    #[test]
    fn level_set_peak_at_dc() {
        // Real poles, a well-damped MIMO system: σ_max peaks at DC.
        let mut a = Mat::<f64>::zeros(4, 4);
        for (i, p) in [-1.0, -3.0, -5.0, -7.0].into_iter().enumerate() {
            a[(i, i)] = p;
        }
        a[(0, 1)] = 0.5;
        let b = Mat::from_fn(4, 2, |i, j| {
            [[1.0, 0.2], [0.3, 1.0], [0.5, -0.4], [1.0, 2.0]][i][j]
        });
        let c = Mat::from_fn(2, 4, |i, j| {
            [[1.0, 0.0, 2.0, -1.0], [0.5, 1.0, 0.0, 3.0]][i][j]
        });
        let sys = [a, b, c, Mat::<f64>::zeros(2, 2)];
        let [a, b, c, d] = &sys;
        let g = TransferEvaluator::new(a.as_ref(), b.as_ref(), c.as_ref(), d.as_ref(), Par::Seq)
            .unwrap();
        let dc = sigma_max(g.eval(c64::new(0.0, 0.0)).as_ref());
        // At γ just above the DC peak, H(γ) has a pair ±λ near 0: unresolved μ.
        let (mu, scale) = squared_spectrum(&sys, dc * (1.0 + 1e-12));
        assert!(mu
            .iter()
            .any(|m| m.norm() <= SQUARED_TRUST * 4.0 * f64::EPSILON * scale));
        assert!(squared_trusted(&sys, dc * (1.0 + 1e-12)));
        check_level_set(&sys, (dc, 0.0), (dc, 0.0));
        check_level_set(&sys, (0.5 * dc, 0.0), (dc, 0.0));
        // Crossings inside the unresolved band: found by its probes.
        check_level_set(&sys, (dc * (1.0 - 1e-9), 0.0), (dc, 0.0));
    }

    #[test]
    fn level_set_finds_low_frequency_peak() {
        // Slow sharp mode at ω = 0.01 (peak 5000), fast mode at ω = 10: the
        // crossings are 1000 times below ‖H‖, where μ = λ² is still trusted.
        let (slow, fast) = ((0.01, 1e-4), (10.0, 3.0));
        let sys = two_modes(slow, fast);
        let expect = (
            1.0 / (2.0 * slow.1),
            (slow.0 * slow.0 - slow.1 * slow.1).sqrt(),
        );
        assert!(squared_trusted(&sys, 0.5 * expect.0));
        let dc = slow.0 / (slow.0 * slow.0 + slow.1 * slow.1);
        check_level_set(&sys, (dc, 0.0), expect);
        check_level_set(&sys, (expect.0 * (1.0 - 1e-9), 0.9 * expect.1), expect);
        check_level_set(&sys, (expect.0 * (1.0 - 1e-6), 1.1 * expect.1), expect);
    }

    #[test]
    fn level_set_stiff_low_frequency_peak_falls_back() {
        // Slow mode at ω = 1e-4 under a fast one at 1e3: λ² loses the slow
        // crossings, so the 2n × 2n eigenvalues are used.
        let (slow, fast) = ((1e-4, 1e-6), (1e3, 300.0));
        let sys = two_modes(slow, fast);
        let expect = (
            1.0 / (2.0 * slow.1),
            (slow.0 * slow.0 - slow.1 * slow.1).sqrt(),
        );
        assert!(!squared_trusted(&sys, 0.5 * expect.0));
        let dc = slow.0 / (slow.0 * slow.0 + slow.1 * slow.1);
        check_level_set(&sys, (dc, 0.0), expect);
        check_level_set(&sys, (expect.0 * (1.0 - 1e-9), 0.9 * expect.1), expect);
    }

    #[test]
    fn level_set_fast_peak_dominates() {
        // The fast mode's peak is the larger: found from DC (where the slow one is).
        let (slow, fast) = ((0.1, 0.05), (20.0, 0.002));
        let sys = two_modes(slow, fast);
        let expect = (
            1.0 / (2.0 * fast.1),
            (fast.0 * fast.0 - fast.1 * fast.1).sqrt(),
        );
        assert!(squared_trusted(&sys, 0.5 * expect.0));
        let dc = slow.0 / (slow.0 * slow.0 + slow.1 * slow.1);
        check_level_set(&sys, (dc, 0.0), expect);
    }

    /// The resonance `ω/((s + σ)² + ω²)` with `A`, `B` of order `scale`: `G₀(s/scale)`.
    fn scaled_mode(scale: f64, magnitude: f64) -> [Mat<f64>; 4] {
        let (s, w) = (0.01, 3.0);
        let a = Mat::from_fn(2, 2, |i, j| scale * [[-s, w], [-w, -s]][i][j]);
        let b = Mat::from_fn(2, 1, |i, _| [0.0, scale * magnitude][i]);
        let c = Mat::from_fn(1, 2, |_, j| [1.0, 0.0][j]);
        [a, b, c, Mat::<f64>::zeros(1, 1)]
    }

    #[test]
    fn extreme_scales_in_frequency_and_magnitude() {
        let (peak, at) = (50.0, (9.0f64 - 1e-4).sqrt());
        for scale in [1e-200, 1e-160, 1.0, 1e160, 1e200] {
            for magnitude in [1e-100, 1.0, 1e100] {
                let [a, b, c, d] = scaled_mode(scale, magnitude);
                let (norm, w) = hinf_norm(
                    a.as_ref(),
                    b.as_ref(),
                    c.as_ref(),
                    d.as_ref(),
                    1e-12,
                    Par::Seq,
                )
                .unwrap();
                let expect = peak * magnitude;
                assert!(
                    (norm - expect).abs() <= 1e-10 * expect,
                    "{scale:e} {magnitude:e}: {norm:e}"
                );
                assert!((w - scale * at).abs() <= 1e-6 * scale * at);
            }
        }
    }

    #[test]
    fn empty_and_unstable_systems() {
        let a = Mat::from_fn(2, 2, |i, j| [[-1.0, 2.0], [0.0, -3.0]][i][j]);
        let run = |a: &Mat<f64>, b: &Mat<f64>, c: &Mat<f64>, d: &Mat<f64>, discrete: bool| {
            let f = if discrete {
                hinf_norm_discrete
            } else {
                hinf_norm
            };
            f(
                a.as_ref(),
                b.as_ref(),
                c.as_ref(),
                d.as_ref(),
                1e-10,
                Par::Seq,
            )
            .unwrap()
        };
        for discrete in [false, true] {
            let a = if discrete { 0.2 * &a } else { a.clone() };
            // m = 0, p = 0: the empty transfer matrix.
            let (b0, c) = (Mat::<f64>::zeros(2, 0), Mat::<f64>::ones(3, 2));
            assert_eq!(run(&a, &b0, &c, &Mat::zeros(3, 0), discrete), (0.0, 0.0));
            let (b, c0) = (Mat::<f64>::ones(2, 2), Mat::<f64>::zeros(0, 2));
            assert_eq!(run(&a, &b, &c0, &Mat::zeros(0, 2), discrete), (0.0, 0.0));
            // n = 0: ‖D‖₂.
            let d = Mat::from_fn(1, 2, |_, j| [3.0, 4.0][j]);
            let (norm, w) = run(
                &Mat::zeros(0, 0),
                &Mat::zeros(0, 2),
                &Mat::zeros(1, 0),
                &d,
                discrete,
            );
            assert!((norm - 5.0).abs() < 1e-15 && w == 0.0);
            // Unstable: (∞, NaN).
            let u = Mat::from_fn(1, 1, |_, _| 1.5);
            let one = Mat::<f64>::ones(1, 1);
            let (norm, w) = run(&u, &one, &one, &one, discrete);
            assert!(norm.is_infinite() && w.is_nan());
        }
        // Non-finite input is an error, not a panic.
        let mut bad = a.clone();
        bad[(0, 1)] = f64::NAN;
        let one = Mat::<f64>::ones(2, 1);
        let r = hinf_norm(
            bad.as_ref(),
            one.as_ref(),
            one.transpose(),
            Mat::<f64>::zeros(1, 1).as_ref(),
            1e-10,
            Par::Seq,
        );
        assert!(matches!(r, Err(GramianError::InvalidInput(_))));
    }

    /// `(norm, peak)` of [`linf_norm`] or [`linf_norm_discrete`].
    fn linf(sys: &[Mat<f64>; 4], discrete: bool) -> (f64, f64) {
        let [a, b, c, d] = sys;
        let f = if discrete {
            linf_norm_discrete
        } else {
            linf_norm
        };
        f(
            a.as_ref(),
            b.as_ref(),
            c.as_ref(),
            d.as_ref(),
            1e-12,
            Par::Seq,
        )
        .unwrap()
    }

    #[test]
    fn linf_of_unstable_systems() {
        // Mirroring a mode's real part keeps |G(jω)|: the L∞ norm of the
        // unstable twin equals the H∞ norm of the stable one.
        let (slow, fast) = ((0.5, 0.01), (20.0, 0.4));
        let stable = two_modes(slow, fast);
        let mut unstable = stable.clone();
        for i in 0..2 {
            unstable[0][(i, i)] = -unstable[0][(i, i)];
        }
        let expect = (
            1.0 / (2.0 * slow.1),
            (slow.0 * slow.0 - slow.1 * slow.1).sqrt(),
        );
        for sys in [&stable, &unstable] {
            let (norm, peak) = linf(sys, false);
            assert!((norm - expect.0).abs() <= 1e-9 * expect.0, "{norm}");
            assert!((peak - expect.1).abs() <= 1e-4 * expect.1);
        }
        let [a, b, c, d] = &unstable;
        let h = hinf_norm(
            a.as_ref(),
            b.as_ref(),
            c.as_ref(),
            d.as_ref(),
            1e-12,
            Par::Seq,
        )
        .unwrap();
        assert!(h.0.is_infinite() && h.1.is_nan());
        // G(s) = 1/(s − 1): |G(jω)| = 1/√(1 + ω²), maximal at DC.
        let one = Mat::<f64>::ones(1, 1);
        let sys = [one.clone(), one.clone(), one.clone(), Mat::zeros(1, 1)];
        let (norm, peak) = linf(&sys, false);
        assert!((norm - 1.0).abs() <= 1e-10 && peak.abs() <= 1e-6);
        // Discrete G(z) = 1/(z − 2): |e^{jθ} − 2| ≥ 1, equality at θ = 0; and
        // G(z) = 1/(z + 2) peaks at θ = π.
        for (pole, theta) in [(2.0, 0.0), (-2.0, std::f64::consts::PI)] {
            let a = Mat::from_fn(1, 1, |_, _| pole);
            let sys = [a, one.clone(), one.clone(), Mat::zeros(1, 1)];
            let (norm, peak) = linf(&sys, true);
            assert!((norm - 1.0).abs() <= 1e-10, "{norm}");
            assert!((peak - theta).abs() <= 1e-5, "{peak}");
        }
    }

    #[test]
    fn linf_with_a_pole_on_the_axis_is_infinite() {
        // A pure oscillator ±2j (continuous), e^{±jπ/3} (discrete).
        let w = 2.0;
        let a = Mat::from_fn(2, 2, |i, j| [[0.0, w], [-w, 0.0]][i][j]);
        let b = Mat::from_fn(2, 1, |i, _| [0.0, 1.0][i]);
        let c = Mat::from_fn(1, 2, |_, j| [1.0, 0.0][j]);
        let sys = [a, b.clone(), c.clone(), Mat::zeros(1, 1)];
        let (norm, peak) = linf(&sys, false);
        assert!(norm.is_infinite() && (peak - w).abs() <= 1e-12);
        let t = std::f64::consts::FRAC_PI_3;
        let a = Mat::from_fn(2, 2, |i, j| [[t.cos(), t.sin()], [-t.sin(), t.cos()]][i][j]);
        let sys = [a, b, c, Mat::zeros(1, 1)];
        let (norm, peak) = linf(&sys, true);
        assert!(norm.is_infinite() && (peak - t).abs() <= 1e-12);
    }
}
