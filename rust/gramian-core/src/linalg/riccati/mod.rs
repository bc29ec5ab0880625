//! Algebraic Riccati equations (scipy.linalg conventions), stabilizing solution:
//!
//! * continuous (CARE): `Aᵀ X E + Eᵀ X A − (Eᵀ X B + S) R⁻¹ (Bᵀ X E + Sᵀ) + Q = 0`;
//! * discrete (DARE): `Aᵀ X A − Eᵀ X E − (Aᵀ X B + S)(R + Bᵀ X B)⁻¹(Bᵀ X A + Sᵀ) + Q = 0`.
//!
//! `E` defaults to `I`, `S` to 0; `Q` and `R` are symmetric, `R` (and `E`)
//! nonsingular. Method: reduction to the standard triple (`standard`),
//! symplectic scaling (`scaling`), Laub's Schur method on the Hamiltonian matrix
//! (`continuous`) or on a Cayley transform of the symplectic pencil (`discrete`),
//! (with QZ on the extended (2n+m)-pencil of `extended`, the other Cayley map and
//! the structure-preserving doubling of `doubling` as the fallbacks of the
//! discrete one, and `extended` also as the check of an ill-conditioned Cayley
//! solution; see [`solve_discrete_are`] for why QZ is not the primary route), then Newton steps on the original equation (`newton`; at least one, each
//! kept only when it lowers the residual), then the checks that the result is
//! a solution and is stabilizing (`stability`: closed-loop eigenvalues, not the
//! selected ones). Complex (Hermitian) equations are solved through their real
//! embedding (`complex`).
//!
//! No panic is reachable from the inputs: shapes are validated before any
//! product (`Problem::validate`), every index in the submodules is bounded by
//! the validated sizes, and singular `R`, `E`, `U₁`, `R + BᵀXB` are reported as
//! errors from condition estimates before anything is solved with them.
//!
//! | here | SLICOT / scipy |
//! | --- | --- |
//! | [`solve_continuous_are`] | `SB02MD` (`dico = 'C'`) + `SB02OD` generalization; `scipy.linalg.solve_continuous_are` |
//! | [`solve_discrete_are`] | `SB02MD` (`dico = 'D'`, here without `A⁻¹`); `scipy.linalg.solve_discrete_are` |
//! | discrete fallback and check (`extended`) | `SB02OD` (`dico = 'D'`); Van Dooren 1981; Arnold–Laub 1984 |
//! | discrete fallback (`doubling`) | SDA, Chu–Fan–Lin–Wang 2004 |
//! | refinement | Newton–Kleinman / Hewer step (`SG02CD`-style) |

mod complex;
mod condition;
mod continuous;
mod discrete;
mod doubling;
mod extended;
mod newton;
mod scaling;
mod sign;
mod stability;
pub(crate) mod standard;
mod subspace;

pub use complex::{solve_continuous_are_complex, solve_discrete_are_complex, ComplexProblem};
pub use sign::SignReport;

use crate::error::{require_shape, require_square, GramianError, Result};
use crate::linalg::sylvester::require_finite;
use crate::linalg::threads;
use faer::linalg::solvers::PartialPivLu;
use faer::{Mat, MatRef, Par};
use newton::Residual;
use stability::Time;
use standard::factor_input;
use subspace::Subspace;

/// Data of a (real) Riccati equation; see the module documentation.
#[derive(Clone, Copy, Debug)]
pub struct Problem<'a> {
    /// n×n.
    pub a: MatRef<'a, f64>,
    /// n×m.
    pub b: MatRef<'a, f64>,
    /// n×n, symmetric.
    pub q: MatRef<'a, f64>,
    /// m×m, symmetric.
    pub r: MatRef<'a, f64>,
    /// n×n, nonsingular; None for `E = I`.
    pub e: Option<MatRef<'a, f64>>,
    /// n×m; None for `S = 0`.
    pub s: Option<MatRef<'a, f64>>,
}

/// The stabilizing solution and how it was obtained.
#[derive(Debug, Clone)]
pub struct AreSolution<T> {
    /// The solution `X` (symmetric / Hermitian).
    pub x: Mat<T>,
    /// Reciprocal condition estimate of the subspace basis `U₁` (`X = U₂ U₁⁻¹`).
    pub rcond: f64,
    /// Relative residual of the Schur-method solution (Frobenius norm of the
    /// residual over the sum of the norms of its terms).
    pub residual_schur: f64,
    /// Relative residual of the returned solution.
    pub residual: f64,
    /// Whether the Newton correction was applied (it is kept only when it
    /// lowers the residual).
    pub refined: bool,
    /// Relative distance `‖X₁ − X₂‖_F / max(‖X₁‖_F, ‖X₂‖_F)` between the solutions
    /// of two independent routes when both were computed (the suspect Cayley
    /// solution of [`solve_discrete_are`] and the QZ one), else 0. A lower bound
    /// on the forward error of one of them: residuals cannot rank two solutions
    /// once both are at the rounding level of their own evaluation (at
    /// cond X = 7e11 the residual-preferred one is 1.2e-4 off), so the caller
    /// warns when this is large.
    pub disagreement: f64,
}

impl<'a> Problem<'a> {
    /// The standard equation: `E = I`, `S = 0`.
    pub fn standard(
        a: MatRef<'a, f64>,
        b: MatRef<'a, f64>,
        q: MatRef<'a, f64>,
        r: MatRef<'a, f64>,
    ) -> Self {
        Self {
            a,
            b,
            q,
            r,
            e: None,
            s: None,
        }
    }

    /// The default parallelism for this problem: the one of
    /// [`threads::parallelism`] for the 2n×2n Hamiltonian (or Cayley-transformed
    /// symplectic) matrix whose Schur form is most of the work.
    pub fn parallelism(&self) -> Par {
        threads::parallelism(2 * self.a.nrows())
    }

    /// Checks shapes and finiteness; returns `(n, m)`.
    fn validate(&self) -> Result<(usize, usize)> {
        let n = require_square(self.a, "a")?;
        let m = self.b.ncols();
        require_shape(self.b, n, m, "b")?;
        require_shape(self.q, n, n, "q")?;
        require_shape(self.r, m, m, "r")?;
        for (mat, name) in [(self.a, "a"), (self.b, "b"), (self.q, "q"), (self.r, "r")] {
            require_finite(mat, name)?;
        }
        if let Some(e) = self.e {
            require_shape(e, n, n, "e")?;
            require_finite(e, "e")?;
        }
        if let Some(s) = self.s {
            require_shape(s, n, m, "s")?;
            require_finite(s, "s")?;
        }
        Ok((n, m))
    }
}

/// Newton steps continue (up to [`MAX_STEPS`]) only while the residual is above
/// this level and each step at least halves it: one step usually reaches it from
/// a Schur solution (quadratic convergence); more are needed when the Schur
/// method itself was inaccurate (large `‖G‖ ‖Q‖`, ill-conditioned `U₁`).
const CONVERGED: f64 = 1e-12;
const MAX_STEPS: usize = 10;

fn empty<T>() -> AreSolution<T>
where
    T: faer::traits::ComplexField,
{
    AreSolution {
        x: Mat::zeros(0, 0),
        rcond: 1.0,
        residual_schur: 0.0,
        residual: 0.0,
        refined: false,
        disagreement: 0.0,
    }
}

/// Newton refinement of the Schur solution `sub`: `residual(X)` evaluates the
/// original equation, `step(X, F)` returns the correction. A step is kept only
/// if it lowers the residual; a failing residual or step ends the refinement.
/// Returns the solution and the residual (with the gain) of the returned `X`.
///
/// At least one step is tried unless the residual is exactly zero, also when it
/// is already at roundoff level: a small residual does not make the Schur
/// solution accurate to working precision (its forward error carries the
/// conditioning of `U₁`, and of the shift of [`discrete_schur`]), and one step
/// from there lands on the rounding of the exact solution. For example darex #3
/// of Benner–Laub–Mehrmann (solution `I`, singular `R`): the Schur solution has
/// entries `1 ± 2·10⁻¹⁵` (relative residual 1e-16), one step gives `I` exactly.
/// The step costs one Lyapunov (Stein) solve of order n, about a tenth of the
/// Schur method's 2n×2n work.
fn refine(
    sub: Subspace,
    residual: impl Fn(MatRef<'_, f64>) -> Result<Residual>,
    step: impl Fn(&Residual) -> Result<Mat<f64>>,
) -> Result<(AreSolution<f64>, Residual)> {
    let mut res = residual(sub.x.as_ref())?;
    let mut out = AreSolution {
        residual_schur: res.relative,
        residual: res.relative,
        x: sub.x,
        rcond: sub.rcond,
        refined: false,
        disagreement: 0.0,
    };
    if res.relative == 0.0 {
        return Ok((out, res));
    }
    for _ in 0..MAX_STEPS {
        let Ok(delta) = step(&res) else { break };
        let x1 = &out.x + &delta;
        let Ok(res1) = residual(x1.as_ref()) else {
            break;
        };
        if res1.relative.is_nan() || res1.relative >= res.relative {
            break;
        }
        let enough = res1.relative <= CONVERGED || res1.relative > 0.5 * res.relative;
        (out.x, out.residual, out.refined) = (x1, res1.relative, true);
        res = res1;
        if enough {
            break;
        }
    }
    Ok((out, res))
}

/// Above this relative residual the returned `X` is not a solution at all (not
/// two digits of backward accuracy): `Singular` rather than an answer. This
/// happens only when the Schur solution was garbage (a nearly singular `U₁`)
/// and the Newton steps could not repair it; residuals between √ε and this are
/// returned and flagged by the Python layer's `LinAlgWarning`.
const RESIDUAL_FAIL: f64 = 1e-2;

/// Fails with `Singular` when the refined solution is not a solution
/// ([`RESIDUAL_FAIL`]) or not stabilizing ([`stability`]).
fn require_solution(
    sol: &AreSolution<f64>,
    cl: &newton::ClosedLoop,
    time: Time,
    par: Par,
) -> Result<()> {
    if sol.residual.is_nan() || sol.residual > RESIDUAL_FAIL {
        return Err(GramianError::Singular(format!(
            "no stabilizing solution found: the computed X does not solve the equation \
             (relative residual {:.1e}, reciprocal condition of U₁ {:.1e}); {}",
            sol.residual,
            sol.rcond,
            stability::ADVICE
        )));
    }
    stability::require_stabilizing(cl, time, par)
}

/// LU factors of `E`, or None for `E = I`; a (numerically) singular `E` is
/// invalid input (as in scipy).
fn factor_e(p: &Problem<'_>) -> Result<Option<PartialPivLu<f64>>> {
    p.e.map(|e| factor_input(e, "e")).transpose()
}

/// Solves the continuous-time algebraic Riccati equation (see the module
/// documentation) for its stabilizing solution, by [`CareMethod::Auto`]; see
/// [`solve_continuous_are_with`].
pub fn solve_continuous_are(p: &Problem<'_>, balanced: bool, par: Par) -> Result<AreSolution<f64>> {
    solve_continuous_are_with(p, balanced, CareMethod::Auto, par).map(|(sol, _)| sol)
}

/// How [`solve_continuous_are_with`] computes the solution before the Newton
/// refinement.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CareMethod {
    /// The sign function from order [`CARE_SIGN_MIN_ORDER`] on, with the Schur
    /// method as the fallback whenever it fails or its result does not pass the
    /// checks; the Schur method below.
    Auto,
    /// Laub's Schur method on the Hamiltonian matrix (`continuous`).
    Schur,
    /// The matrix sign function of the Hamiltonian (`sign`), no fallback:
    /// its failures are errors.
    Sign,
}

/// Which path produced a CARE solution and what the sign iteration did.
#[derive(Clone, Debug, PartialEq)]
pub struct CarePath {
    /// `"schur"` or `"sign"`.
    pub method: &'static str,
    /// Why the sign function was not accepted (`None` when it was accepted or
    /// not tried).
    pub fallback: Option<String>,
    /// The sign iteration, when it ran to convergence.
    pub sign: Option<SignReport>,
}

/// From this order on [`CareMethod::Auto`] tries the sign function (measured:
/// see `benches/bench_care_sign.py`).
pub const CARE_SIGN_MIN_ORDER: usize = 200;

/// A refined sign-function solution is accepted by [`CareMethod::Auto`] only
/// with a relative residual at most this: the level the Schur path with its
/// Newton refinement reaches on the test suites (1e-16…1e-13, see the Python
/// `_ARE_RESIDUAL_WARN` notes); above, the Schur path is run.
pub const CARE_SIGN_RESIDUAL_MAX: f64 = 1e-13;

/// [`solve_continuous_are`] with a choice of [`CareMethod`]; returns the
/// solution and the [`CarePath`] taken.
///
/// `balanced` enables the symplectic scaling. Errors: `InvalidInput` for shapes,
/// non-finite data and a (numerically) singular `R` or `E`; `Singular` when no
/// stabilizing solution exists (Hamiltonian eigenvalues on or near the
/// imaginary axis, singular subspace basis) or the computed one is not
/// stabilizing (see [`stability`]) or not a solution (relative residual above
/// [`RESIDUAL_FAIL`] after refinement); `ReorderFailed` / `NoConvergence` from the
/// Schur kernels; with [`CareMethod::Sign`] also the sign iteration's failures
/// (`Singular` for an ill-conditioned iterate or a non-graph subspace,
/// `NoConvergence` for stagnation or the step limit) and `NoConvergence` when
/// its refined residual is above [`CARE_SIGN_RESIDUAL_MAX`].
pub fn solve_continuous_are_with(
    p: &Problem<'_>,
    balanced: bool,
    method: CareMethod,
    par: Par,
) -> Result<(AreSolution<f64>, CarePath)> {
    let (n, _) = p.validate()?;
    let r_lu = factor_input(p.r, "r")?;
    let e_lu = factor_e(p)?;
    let schur_path = |fallback: Option<String>| CarePath {
        method: "schur",
        fallback,
        sign: None,
    };
    if n == 0 {
        return Ok((empty(), schur_path(None)));
    }
    let e_lu = e_lu.as_ref();
    let finish = |sub: Subspace| -> Result<AreSolution<f64>> {
        let (sol, res) = refine(
            sub,
            |x| Ok(newton::continuous_residual(p, &r_lu, x, par)),
            |res| newton::continuous_step(&newton::closed_loop(p, e_lu, res, par), par),
        )?;
        let cl = newton::closed_loop(p, e_lu, &res, par);
        require_solution(&sol, &cl, Time::Continuous, par)?;
        Ok(sol)
    };
    let try_sign = match method {
        CareMethod::Schur => false,
        CareMethod::Sign => true,
        CareMethod::Auto => n >= CARE_SIGN_MIN_ORDER,
    };
    if try_sign {
        let signed = sign::sign_solution(p, balanced, par).and_then(|(sub, report)| {
            let sol = finish(sub)?;
            if sol.residual.is_nan() || sol.residual > CARE_SIGN_RESIDUAL_MAX {
                return Err(GramianError::NoConvergence(format!(
                    "sign iteration (CARE): relative residual {:.1e} after refinement, above \
                     the Schur path's level {CARE_SIGN_RESIDUAL_MAX:.0e}",
                    sol.residual
                )));
            }
            Ok((sol, report))
        });
        match (signed, method) {
            (Ok((sol, report)), _) => {
                let path = CarePath {
                    method: "sign",
                    fallback: None,
                    sign: Some(report),
                };
                return Ok((sol, path));
            }
            (Err(err), CareMethod::Sign) => return Err(err),
            (Err(err), _) => {
                let sol = finish(continuous::schur_solution(p, balanced, par)?)?;
                return Ok((sol, schur_path(Some(err.to_string()))));
            }
        }
    }
    let sol = finish(continuous::schur_solution(p, balanced, par)?)?;
    Ok((sol, schur_path(None)))
}

/// Solves the discrete-time algebraic Riccati equation (see the module
/// documentation) for its stabilizing solution. Errors as
/// [`solve_continuous_are`] (eigenvalues on or near the unit circle; `R` may be
/// singular as long as `R + Bᵀ X B` is not).
///
/// Routes. The Cayley route ([`discrete`]) is primary because it is the fast one:
/// the QZ kernel is unblocked and sequential, and the extended-pencil route
/// ([`extended`]) costs about seven times the whole Cayley route at n = 300 (QZ of
/// the 600×600 pencil 10 s against 1.5 s; the benchmark problem is solved by both
/// to a relative residual of 3e-16) and about as much again at n ≤ 50. QZ is
/// run (1) when the Cayley route is refused (large gains: the Cayley matrix has a
/// norm of about `‖G‖ ‖Q‖`, so its eigenvalues near ±1 are off by O(1); the filter
/// DARE of campaign recipe seed=277 at ‖B‖ ≈ ‖C‖ ≈ 3e3 is now solved to 1e-13) and
/// (2) when the Cayley solution is suspect ([`suspect`]: `U₁` ill conditioned or
/// the Newton steps stalled), where it is kept by [`prefer_qz`] (at cond X = 5e11
/// the Cayley solution was 2.6e-4 off a high-precision solution, the QZ one is
/// 7e-7 off, scipy's 6e-7; the same equation in other coordinates, cond X = 7e11,
/// keeps the Cayley solution, 1.2e-4 off, because the QZ one's residual is above √ε). No answer is silently worse than before: the QZ
/// solution passes the same residual and closed-loop checks, and replaces a
/// Cayley solution only on a residual criterion.
pub fn solve_discrete_are(p: &Problem<'_>, balanced: bool, par: Par) -> Result<AreSolution<f64>> {
    let (n, _) = p.validate()?;
    let e_lu = factor_e(p)?;
    if n == 0 {
        return Ok(empty());
    }
    let e_lu = e_lu.as_ref();
    let finish = |sub: Subspace| -> Result<AreSolution<f64>> {
        let (sol, res) = refine(
            sub,
            |x| newton::discrete_residual(p, x, par),
            |res| newton::discrete_step(&newton::closed_loop(p, e_lu, res, par), par),
        )?;
        let cl = newton::closed_loop(p, e_lu, &res, par);
        require_solution(&sol, &cl, Time::Discrete, par)?;
        Ok(sol)
    };
    let qz = || {
        let sub = extended::qz_solution(p, balanced, par)?;
        let sol = match newton_is_noise(p, e_lu, &sub, par) {
            Some(sol) => {
                let res = newton::discrete_residual(p, sol.x.as_ref(), par)?;
                let cl = newton::closed_loop(p, e_lu, &res, par);
                require_solution(&sol, &cl, Time::Discrete, par)?;
                sol
            }
            None => finish(sub)?,
        };
        second_route(sol)
    };
    match discrete_schur(p, balanced, false, par).and_then(finish) {
        // An ill-conditioned Cayley solution (see `suspect`) is compared with the QZ
        // solution of the extended pencil, which does not form `R⁻¹`, `E⁻¹` or the
        // Cayley inverse: the QZ one is kept when it passes the same checks with a
        // residual no larger than `QZ_RESIDUAL_SLACK` times the Cayley one's.
        // Either way the two solutions' distance is recorded (`disagreement`).
        Ok(sol) if suspect(&sol) => Ok(match qz() {
            Ok(alt) => {
                let d = relative_distance(alt.x.as_ref(), sol.x.as_ref());
                let mut kept = if prefer_qz(&alt, &sol) { alt } else { sol };
                kept.disagreement = d;
                kept
            }
            Err(_) => sol,
        }),
        // The Schur method can refuse or miss a well-posed equation whose Cayley
        // matrix is too non-normal (cheap control, large gains): the QZ route,
        // the other Cayley map and then the doubling iteration are tried, each kept
        // only if it passes the same checks; else the first diagnosis stands.
        Err(GramianError::Singular(msg)) => qz()
            .or_else(|_| {
                discrete_schur(p, balanced, true, par)
                    .and_then(finish)
                    .and_then(second_route)
            })
            .or_else(|_| {
                doubling::doubling_solution(p, balanced, par)
                    .and_then(finish)
                    .and_then(second_route)
            })
            .map_err(|_| GramianError::Singular(msg)),
        other => other,
    }
}

/// A solution from a second route (after the Cayley route refused or was
/// suspect) is held to [`STALLED_RESIDUAL`] rather than [`RESIDUAL_FAIL`]: on a
/// near-boundary pencil that the Cayley route refuses (campaign recipe
/// `build_are(build_case(seed=322927, n=2, m=2, p=2, kind='near_axis',
/// discrete=True, structure='uncontrollable', exp_b=3, exp_c=6, dtype='float32',
/// order='F'), seed=47836, r_exp=0, use_e=True, use_s=True, discrete=True)`) the
/// other Cayley map gave residual 7e-4, an exactly singular `R + BᵀXB` and a
/// closed loop with an eigenvalue of modulus 1.03 by scipy's gain; scipy fails there
/// too.
fn second_route(sol: AreSolution<f64>) -> Result<AreSolution<f64>> {
    if sol.residual > STALLED_RESIDUAL {
        return Err(GramianError::Singular(format!(
            "no stabilizing solution found: the fallback solution has relative residual {:.1e}",
            sol.residual
        )));
    }
    Ok(sol)
}

/// Below this reciprocal condition of `U₁` the Cayley solution of the DARE is
/// compared with the QZ one ([`extended`]).
const RCOND_SUSPECT: f64 = 1e-8;

/// Above this factor of the Cayley solution's residual the QZ solution is not
/// preferred (both are refined by the same Newton steps; the QZ one is the more
/// accurate where `U₁` is ill conditioned, e.g. 1e-9 against 1e-4 relative error
/// at cond X = 5e11, while its residual can be a few times larger).
const QZ_RESIDUAL_SLACK: f64 = 10.0;

/// Whether the Cayley solution `sol` is ill conditioned or its Newton steps
/// stalled above [`CONVERGED`]: then the QZ route is tried as well.
fn suspect(sol: &AreSolution<f64>) -> bool {
    sol.rcond < RCOND_SUSPECT || sol.residual > CONVERGED
}

/// `‖x − y‖_F / max(‖x‖_F, ‖y‖_F)` (0 when both vanish).
fn relative_distance(x: MatRef<'_, f64>, y: MatRef<'_, f64>) -> f64 {
    let scale = x.norm_l2().max(y.norm_l2());
    if scale > 0.0 {
        (x - y).norm_l2() / scale
    } else {
        0.0
    }
}

/// Whether the QZ solution `alt` replaces the suspect Cayley solution `sol` (both
/// passed the checks): when its residual is at most [`QZ_RESIDUAL_SLACK`] times
/// larger, or, when the Cayley refinement stalled above [`CONVERGED`], below
/// `√ε`. A stalled refinement means that the residual has reached
/// the rounding of its own evaluation, where it no longer ranks solutions by
/// accuracy: at cond X = 7e11 (recipe `seed=15474040` of
/// `tests/test_riccati_qz.py`) the rounded exact solution has relative residual
/// 1.5e-11, the refined Cayley solution 6.9e-11 at a relative error of 1.2e-4,
/// the QZ solution 5e-8 at about 1e-6 (scipy's: 6.6e-9 at 3.1e-7); with the `√ε`
/// stop the Cayley one is kept there, while in the unscaled coordinates of that
/// recipe (cond X = 5e11) the QZ one (7e-7 off, Cayley 2.6e-4) is taken.
///
/// The second clause stops at `√ε`, the level above which the Python layer warns:
/// the QZ solution never brings a `LinAlgWarning` that the Cayley one does not have
/// (a random well-conditioned n = 30 equation with `E`, `S` has a stalled Cayley
/// solution and a QZ one at 2.3e-8).
fn prefer_qz(alt: &AreSolution<f64>, sol: &AreSolution<f64>) -> bool {
    alt.residual <= QZ_RESIDUAL_SLACK * sol.residual
        || (sol.residual > CONVERGED && alt.residual <= f64::EPSILON.sqrt())
}

/// The residual a second route must reach ([`second_route`]): two digits above
/// `√ε`, four below [`RESIDUAL_FAIL`].
const STALLED_RESIDUAL: f64 = 1e-6;

/// Whether the Newton (Hewer) corrections of the QZ solution `sub` are noise: the
/// second correction is not clearly smaller than the first (a genuine Newton
/// sequence contracts quadratically; one driven by the rounding of the residual,
/// amplified by a nearly singular Stein operator, does not). Then `sub` is
/// returned unrefined (`Some`), else `None` (refine as the other routes). At
/// cond X = 7e11 the first correction moved a solution 8.6e-8 off the exact one to
/// 2.8e-5 off, while lowering the computed residual from 2e-9 to 6e-10.
fn newton_is_noise(
    p: &Problem<'_>,
    e_lu: Option<&PartialPivLu<f64>>,
    sub: &Subspace,
    par: Par,
) -> Option<AreSolution<f64>> {
    let res0 = newton::discrete_residual(p, sub.x.as_ref(), par).ok()?;
    // Far from a solution the corrections are far above the rounding of the
    // residual (and may contract only linearly at first).
    if res0.relative <= CONVERGED || res0.relative > NOISE_TEST_MAX {
        return None;
    }
    let step0 = newton::discrete_step(&newton::closed_loop(p, e_lu, &res0, par), par).ok()?;
    let x1 = &sub.x + &step0;
    let res1 = newton::discrete_residual(p, x1.as_ref(), par).ok()?;
    let step1 = newton::discrete_step(&newton::closed_loop(p, e_lu, &res1, par), par).ok()?;
    let (d0, d1) = (step0.norm_l2(), step1.norm_l2());
    if d1 <= NEWTON_CONTRACTION * d0 || !d1.is_finite() {
        return None;
    }
    Some(AreSolution {
        x: sub.x.clone(),
        rcond: sub.rcond,
        residual_schur: res0.relative,
        residual: res0.relative,
        refined: false,
        disagreement: 0.0,
    })
}

/// Above this relative residual of the QZ solution its Newton corrections are
/// not tested for noise ([`newton_is_noise`]).
const NOISE_TEST_MAX: f64 = 1e-4;

/// The contraction of the first two Newton corrections below which they count as
/// genuine ([`newton_is_noise`]).
const NEWTON_CONTRACTION: f64 = 0.1;

/// Below this reciprocal condition number of `R` the discrete equation is
/// solved in the shifted form of [`discrete_schur`].
const RCOND_SHIFT: f64 = 1e-13;

/// Schur solution of the discrete equation, also for singular `R` (which the
/// DARE allows as long as `R + Bᵀ X B` is nonsingular). For `X = Y + ρ I` the
/// equation in `Y` is the DARE with `Q + ρ (Aᵀ A − Eᵀ E)`, `R + ρ Bᵀ B`,
/// `S + ρ Aᵀ B` and the same stabilizing gain; `ρ > 0` (a typical size of `X`)
/// makes its `R` nonsingular when `B` has full column rank.
/// `flip` as in [`discrete::schur_solution`].
fn discrete_schur(p: &Problem<'_>, balanced: bool, flip: bool, par: Par) -> Result<Subspace> {
    let lu = p.r.partial_piv_lu();
    if condition::rcond_lu(p.r, &lu) >= RCOND_SHIFT {
        return discrete::schur_solution(p, balanced, flip, par);
    }
    let n = p.a.nrows();
    let eye = Mat::<f64>::identity(n, n);
    let e = p.e.unwrap_or(eye.as_ref());
    let norm2 = |m: MatRef<'_, f64>| m.norm_l2() * m.norm_l2();
    let rho = (p.r.norm_l2() + p.q.norm_l2())
        / (norm2(p.a) + norm2(e) + norm2(p.b)).max(f64::MIN_POSITIVE);
    let rho = if rho > 0.0 { rho } else { 1.0 };
    let q = p.q + (p.a.transpose() * p.a - e.transpose() * e) * faer::Scale(rho);
    let r = p.r + p.b.transpose() * p.b * faer::Scale(rho);
    let mut s = p.a.transpose() * p.b * faer::Scale(rho);
    if let Some(s0) = p.s {
        s += s0;
    }
    let (mut q, mut r) = (q, r);
    standard::symmetrize(&mut q);
    standard::symmetrize(&mut r);
    let shifted = Problem {
        q: q.as_ref(),
        r: r.as_ref(),
        s: Some(s.as_ref()),
        ..*p
    };
    let mut sub =
        discrete::schur_solution(&shifted, balanced, flip, par).map_err(|err| match err {
            GramianError::Singular(msg) if msg.starts_with("R ") => GramianError::Singular(
                "R is singular and R + ρ BᵀB too (B has dependent columns): not supported".into(),
            ),
            other => other,
        })?;
    for i in 0..n {
        sub.x[(i, i)] += rho;
    }
    Ok(sub)
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::c64;

    fn problem<'a>(
        a: &'a Mat<f64>,
        b: &'a Mat<f64>,
        q: &'a Mat<f64>,
        r: &'a Mat<f64>,
    ) -> Problem<'a> {
        Problem::standard(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref())
    }

    fn scalar(v: f64) -> Mat<f64> {
        Mat::from_fn(1, 1, |_, _| v)
    }

    #[test]
    fn scalar_care_closed_form() {
        // 2 a x − x² b²/r + q = 0: x = r (a + √(a² + b² q/r)) / b².
        let (a, b, q, r) = (-0.5, 2.0, 3.0, 0.25);
        let (am, bm, qm, rm) = (scalar(a), scalar(b), scalar(q), scalar(r));
        for balanced in [false, true] {
            let sol =
                solve_continuous_are(&problem(&am, &bm, &qm, &rm), balanced, Par::Seq).unwrap();
            let expected = r * (a + (a * a + b * b * q / r).sqrt()) / (b * b);
            assert!((sol.x[(0, 0)] - expected).abs() < 1e-14 * expected);
        }
    }

    #[test]
    fn scalar_dare_with_singular_a_and_zero_r() {
        // a = 0: x = q. And r = 0, a = 2: x = q (the gain cancels the state).
        let (bm, qm) = (scalar(1.0), scalar(3.0));
        let sol = solve_discrete_are(
            &problem(&scalar(0.0), &bm, &qm, &scalar(1.0)),
            true,
            Par::Seq,
        )
        .unwrap();
        assert!((sol.x[(0, 0)] - 3.0).abs() < 1e-14);
        let sol = solve_discrete_are(
            &problem(&scalar(2.0), &bm, &qm, &scalar(0.0)),
            true,
            Par::Seq,
        )
        .unwrap();
        assert!((sol.x[(0, 0)] - 3.0).abs() < 1e-13, "{}", sol.x[(0, 0)]);
    }

    #[test]
    fn care_two_by_two_residual_and_refinement_report() {
        let a = Mat::<f64>::from_fn(2, 2, |i, j| [[1.0, 2.0], [-3.0, 0.5]][i][j]);
        let b = Mat::<f64>::from_fn(2, 1, |i, _| [0.0, 1.0][i]);
        let q = Mat::<f64>::identity(2, 2);
        let r = scalar(1.0);
        let sol = solve_continuous_are(&problem(&a, &b, &q, &r), true, Par::Seq).unwrap();
        assert!(sol.residual <= sol.residual_schur);
        assert!(sol.residual < 1e-14, "{}", sol.residual);
        assert_eq!(sol.x[(0, 1)], sol.x[(1, 0)]);
    }

    #[test]
    fn no_stabilizing_solution_is_reported() {
        // Unstable mode 1 not reachable from b.
        let a = Mat::<f64>::from_fn(2, 2, |i, j| if i == j { [1.0, -1.0][i] } else { 0.0 });
        let b = Mat::<f64>::from_fn(2, 1, |i, _| [0.0, 1.0][i]);
        let q = Mat::<f64>::identity(2, 2);
        let r = scalar(1.0);
        let err = solve_continuous_are(&problem(&a, &b, &q, &r), true, Par::Seq).unwrap_err();
        assert!(matches!(err, GramianError::Singular(_)), "{err}");
        let ad = Mat::<f64>::from_fn(2, 2, |i, j| if i == j { [2.0, 0.5][i] } else { 0.0 });
        let err = solve_discrete_are(&problem(&ad, &b, &q, &r), true, Par::Seq).unwrap_err();
        assert!(matches!(err, GramianError::Singular(_)), "{err}");
    }

    #[test]
    fn complex_scalar_care_matches_real_formula() {
        // For n = m = 1: 2 Re(a) x − |b|² x² / r + q = 0.
        let (a, b, q, r) = (c64::new(0.3, 2.0), c64::new(1.0, -1.0), 2.0, 1.5);
        let c = |v: c64| Mat::<c64>::from_fn(1, 1, |_, _| v);
        let (am, bm, qm, rm) = (c(a), c(b), c(c64::new(q, 0.0)), c(c64::new(r, 0.0)));
        let p = ComplexProblem {
            a: am.as_ref(),
            b: bm.as_ref(),
            q: qm.as_ref(),
            r: rm.as_ref(),
            e: None,
            s: None,
        };
        let sol = solve_continuous_are_complex(&p, true, Par::Seq).unwrap();
        let b2 = b.norm_sqr();
        let expected = r * (a.re + (a.re * a.re + b2 * q / r).sqrt()) / b2;
        assert!((sol.x[(0, 0)].re - expected).abs() < 1e-13 * expected);
        assert!(sol.x[(0, 0)].im.abs() < 1e-13);
    }
}
