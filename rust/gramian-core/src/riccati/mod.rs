//! Algebraic Riccati equations (scipy.linalg conventions), stabilizing solution:
//!
//! * continuous (CARE): `Aᵀ X E + Eᵀ X A − (Eᵀ X B + S) R⁻¹ (Bᵀ X E + Sᵀ) + Q = 0`;
//! * discrete (DARE): `Aᵀ X A − Eᵀ X E − (Aᵀ X B + S)(R + Bᵀ X B)⁻¹(Bᵀ X A + Sᵀ) + Q = 0`.
//!
//! `E` defaults to `I`, `S` to 0; `Q` and `R` are symmetric, `R` (and `E`)
//! nonsingular. Method: reduction to the standard triple (`standard`),
//! symplectic scaling (`scaling`), Laub's Schur method on the Hamiltonian matrix
//! (`continuous`) or on a Cayley transform of the symplectic pencil (`discrete`),
//! then one Newton step on the original equation (`newton`), kept when it
//! lowers the residual. Complex (Hermitian) equations are solved through their
//! real embedding (`complex`).
//!
//! | here | SLICOT / scipy |
//! | --- | --- |
//! | [`solve_continuous_are`] | `SB02MD` (`dico = 'C'`) + `SB02OD` generalization; `scipy.linalg.solve_continuous_are` |
//! | [`solve_discrete_are`] | `SB02MD` (`dico = 'D'`, here without `A⁻¹`); `scipy.linalg.solve_discrete_are` |
//! | refinement | Newton–Kleinman / Hewer step (`SG02CD`-style) |

mod complex;
mod condition;
mod continuous;
mod discrete;
mod newton;
mod scaling;
mod standard;
mod subspace;

pub use complex::{solve_continuous_are_complex, solve_discrete_are_complex, ComplexProblem};

use crate::error::{require_shape, require_square, Result};
use crate::sylvester::require_finite;
use faer::{Mat, MatRef, Par};
use standard::factor_checked;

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
}

impl Problem<'_> {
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

/// Below this relative residual the Schur solution is at roundoff level and the
/// Newton step is skipped (it cannot improve it measurably).
const ROUNDOFF: f64 = 64.0 * f64::EPSILON;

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
    }
}

/// Solves the continuous-time algebraic Riccati equation (see the module
/// documentation) for its stabilizing solution.
///
/// `balanced` enables the symplectic scaling. Errors: `InvalidInput` for shapes
/// or non-finite data, `Singular` for a (numerically) singular `R` or `E` and
/// when no stabilizing solution exists (Hamiltonian eigenvalues on or near the
/// imaginary axis, singular subspace basis), `ReorderFailed` / `NoConvergence`
/// from the Schur kernels.
pub fn solve_continuous_are(p: &Problem<'_>, balanced: bool, par: Par) -> Result<AreSolution<f64>> {
    if p.validate()?.0 == 0 {
        return Ok(empty());
    }
    let sub = continuous::schur_solution(p, balanced, par)?;
    let r_lu = factor_checked(p.r, "R")?;
    let e_lu = match p.e {
        Some(e) => Some(factor_checked(e, "E")?),
        None => None,
    };
    let res = newton::continuous_residual(p, &r_lu, sub.x.as_ref(), par);
    let mut out = AreSolution {
        residual_schur: res.relative,
        residual: res.relative,
        x: sub.x,
        rcond: sub.rcond,
        refined: false,
    };
    if res.relative > ROUNDOFF {
        if let Ok(delta) = newton::continuous_step(p, e_lu.as_ref(), &res, par) {
            let x1 = &out.x + &delta;
            let res1 = newton::continuous_residual(p, &r_lu, x1.as_ref(), par);
            if res1.relative < res.relative {
                (out.x, out.residual, out.refined) = (x1, res1.relative, true);
            }
        }
    }
    Ok(out)
}

/// Solves the discrete-time algebraic Riccati equation (see the module
/// documentation) for its stabilizing solution. Errors as
/// [`solve_continuous_are`] (eigenvalues on or near the unit circle).
pub fn solve_discrete_are(p: &Problem<'_>, balanced: bool, par: Par) -> Result<AreSolution<f64>> {
    if p.validate()?.0 == 0 {
        return Ok(empty());
    }
    let sub = discrete::schur_solution(p, balanced, par)?;
    let e_lu = match p.e {
        Some(e) => Some(factor_checked(e, "E")?),
        None => None,
    };
    let res = newton::discrete_residual(p, sub.x.as_ref(), par)?;
    let mut out = AreSolution {
        residual_schur: res.relative,
        residual: res.relative,
        x: sub.x,
        rcond: sub.rcond,
        refined: false,
    };
    if res.relative > ROUNDOFF {
        if let Ok(delta) = newton::discrete_step(p, e_lu.as_ref(), &res, par) {
            let x1 = &out.x + &delta;
            if let Ok(res1) = newton::discrete_residual(p, x1.as_ref(), par) {
                if res1.relative < res.relative {
                    (out.x, out.residual, out.refined) = (x1, res1.relative, true);
                }
            }
        }
    }
    Ok(out)
}
