//! Continuous-time algebraic Riccati equation by the Hamiltonian Schur method.
//!
//! `Hamiltonian H = [Ã, −G; −Q̃, −Ãᵀ]` of the standard triple (see
//! [`super::standard`]), optionally scaled (see [`super::scaling`]); its stable
//! invariant subspace gives `X` (see [`super::subspace`]). This is SLICOT
//! `SB02MD` (`dico = 'C'`) with the reduction of `SB02OD`'s generalized data done
//! by explicit inverses of the (checked) well-conditioned `E` and `R`.

use super::scaling::{scaled, unscale_solution};
use super::standard::reduce;
use super::subspace::{stable_solution, Subspace};
use super::Problem;
use crate::error::Result;
use faer::{Mat, Par};

/// Schur-method solution of the continuous equation (before refinement).
pub(crate) fn schur_solution(p: &Problem<'_>, balanced: bool, par: Par) -> Result<Subspace> {
    let n = p.a.nrows();
    let std = reduce(p, par)?;
    let (a, g, q, d) = scaled(std.a, std.g, std.q, balanced);
    let h = Mat::<f64>::from_fn(2 * n, 2 * n, |i, j| match (i < n, j < n) {
        (true, true) => a[(i, j)],
        (true, false) => -g[(i, j - n)],
        (false, true) => -q[(i - n, j)],
        (false, false) => -a[(j - n, i - n)],
    });
    drop((a, g, q));
    let mut sub = stable_solution(h, "Hamiltonian matrix", "imaginary axis", true, par)?;
    unscale_solution(&d, &mut sub.x);
    Ok(sub)
}
