//! Complex (Hermitian) Riccati equations through the real embedding
//! `φ(M) = [Re M, −Im M; Im M, Re M]`.
//!
//! `φ` is an injective algebra homomorphism with `φ(Mᴴ) = φ(M)ᵀ`, so the complex
//! equation in `X` is the real equation of the same form in `φ(X)`; the closed
//! loop `φ(A − B K)` has the eigenvalues of `A − B K` and their conjugates, so
//! the stabilizing solution of the embedded equation is `φ(X)` of the
//! stabilizing `X`. The price is a real problem of twice the size.
//!
//! | here | SLICOT / scipy |
//! | --- | --- |
//! | [`solve_continuous_are_complex`] | `SB02MD`/`SB02OD` have no complex version; scipy's `solve_continuous_are` with complex data (QZ on the complex extended pencil) |
//! | [`solve_discrete_are_complex`] | scipy's `solve_discrete_are` with complex data |

use super::{solve_continuous_are, solve_discrete_are, AreSolution, Problem};
use crate::error::Result;
use crate::linalg::threads;
use faer::{c64, Mat, MatRef, Par};

/// Data of a complex Riccati equation (conjugate transposes in place of the
/// transposes of [`Problem`]).
#[derive(Clone, Copy, Debug)]
pub struct ComplexProblem<'a> {
    /// n×n.
    pub a: MatRef<'a, c64>,
    /// n×m.
    pub b: MatRef<'a, c64>,
    /// n×n, Hermitian.
    pub q: MatRef<'a, c64>,
    /// m×m, Hermitian.
    pub r: MatRef<'a, c64>,
    /// n×n, nonsingular; None for `E = I`.
    pub e: Option<MatRef<'a, c64>>,
    /// n×m; None for `S = 0`.
    pub s: Option<MatRef<'a, c64>>,
}

impl ComplexProblem<'_> {
    /// The default parallelism: the real embedding has order 2n, its
    /// Hamiltonian 4n (see [`Problem::parallelism`]).
    pub fn parallelism(&self) -> Par {
        threads::parallelism(4 * self.a.nrows())
    }
}

/// `φ(M)`.
fn embed(m: MatRef<'_, c64>) -> Mat<f64> {
    let (r, c) = m.shape();
    Mat::<f64>::from_fn(2 * r, 2 * c, |i, j| {
        let v = m[(i % r, j % c)];
        match (i < r, j < c) {
            (true, true) | (false, false) => v.re,
            (true, false) => -v.im,
            (false, true) => v.im,
        }
    })
}

/// `X` from `φ(X)` (averaging the two copies of each part).
fn unembed(x: &Mat<f64>) -> Mat<c64> {
    let n = x.nrows() / 2;
    Mat::<c64>::from_fn(n, n, |i, j| {
        let re = 0.5 * (x[(i, j)] + x[(n + i, n + j)]);
        let im = 0.5 * (x[(n + i, j)] - x[(i, n + j)]);
        c64::new(re, im)
    })
}

/// Embeds the problem, solves it with `solve`, and reads `X` back.
fn via_embedding(
    p: &ComplexProblem<'_>,
    solve: impl Fn(&Problem<'_>) -> Result<AreSolution<f64>>,
) -> Result<AreSolution<c64>> {
    let (a, b, q, r) = (embed(p.a), embed(p.b), embed(p.q), embed(p.r));
    let e = p.e.map(embed);
    let s = p.s.map(embed);
    let real = Problem {
        a: a.as_ref(),
        b: b.as_ref(),
        q: q.as_ref(),
        r: r.as_ref(),
        e: e.as_ref().map(|m| m.as_ref()),
        s: s.as_ref().map(|m| m.as_ref()),
    };
    let sol = solve(&real)?;
    Ok(AreSolution {
        x: unembed(&sol.x),
        rcond: sol.rcond,
        residual_schur: sol.residual_schur,
        residual: sol.residual,
        refined: sol.refined,
        disagreement: sol.disagreement,
    })
}

/// Complex continuous-time Riccati equation
/// `Aᴴ X E + Eᴴ X A − (Eᴴ X B + S) R⁻¹ (Bᴴ X E + Sᴴ) + Q = 0`; see
/// [`solve_continuous_are`].
pub fn solve_continuous_are_complex(
    p: &ComplexProblem<'_>,
    balanced: bool,
    par: Par,
) -> Result<AreSolution<c64>> {
    via_embedding(p, |real| solve_continuous_are(real, balanced, par))
}

/// Complex discrete-time Riccati equation
/// `Aᴴ X A − Eᴴ X E − (Aᴴ X B + S)(R + Bᴴ X B)⁻¹(Bᴴ X A + Sᴴ) + Q = 0`; see
/// [`solve_discrete_are`].
pub fn solve_discrete_are_complex(
    p: &ComplexProblem<'_>,
    balanced: bool,
    par: Par,
) -> Result<AreSolution<c64>> {
    via_embedding(p, |real| solve_discrete_are(real, balanced, par))
}
