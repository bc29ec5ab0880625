//! Continuous-time algebraic Riccati equation by the matrix sign function of
//! the Hamiltonian, iterated on its symmetric form `J H`: no Schur form, one
//! symmetric indefinite (`LBLᵀ`, Bunch–Kaufman) inverse of order 2n per step.
//!
//! For the standard triple `(Ã, G, Q̃)` of [`super::standard`] (scaled by
//! [`super::scaling`]) the stabilizing solution of `Ãᵀ X + X Ã − X G X + Q̃ = 0`
//! spans the stable invariant subspace of `H = [Ã, −G; −Q̃, −Ãᵀ]`:
//! `H [I; X] = [I; X] (Ã − G X)` with `Ã − G X` Hurwitz. With `S = sign(H)`
//! (eigenvalues `−1` on that subspace, `+1` on the other), `(S + I) [I; X] = 0`.
//!
//! # The iteration
//!
//! `J = [0, I; −I, 0]`; `J H = [−Q̃, −Ãᵀ; −Ã, G]` is symmetric, and so is every
//! Newton iterate `Z_k = J H_k` of `H_{k+1} = (H_k / c_k + c_k H_k⁻¹) / 2`:
//!
//! ```text
//! Z_{k+1} = (Z_k / c_k + c_k J Z_k⁻¹ J) / 2,     J M J = [−M₂₂, M₂₁; M₁₂, −M₁₁]
//! ```
//!
//! (`H_k⁻¹ = Z_k⁻¹ J`). `Z_k⁻¹` comes from `Π Z_k Πᵀ = L B Lᵀ` (Bunch–Kaufman
//! with partial/diagonal pivoting, `B` block diagonal with 1×1 and 2×2 blocks)
//! as `L⁻ᵀ B⁻¹ L⁻¹`: the factorization, the unit triangular inverse and the
//! triangle of the symmetric product cost `(2n)³/3` flops each, `(2n)³` in all,
//! half of an LU-based inverse (`2 (2n)³`). The `O(n²)` work around them runs
//! by columns in parallel: `B⁻¹ L⁻¹` in one pass, and the update of `Z`, its
//! change, and the 1-norms of `Z_{k+1}` and `Z_k⁻¹` (for the condition check)
//! in another (before: four sequential passes, 15% of a step single-threaded).
//!
//! Where the time goes (n = 800, one thread, process CPU time, under load):
//! 11 steps of about 0.24 s (factorization 35%, triangular inverse 25%,
//! triangular product 25%, the `O(n²)` passes 15%), 0.3 s for the reduction,
//! the least-squares `X` and `rcond`, and 1.7 s in the driver after it (one
//! Newton step: a Lyapunov solve of order n, 1.0 s; the closed-loop
//! eigenvalues, 0.6 s; two residuals), of 4.7 s in all; SB02MD 7.3–8.7 s.
//!
//! * **Scaling** (Byers 1987): determinantal, `c_k = |det Z_k|^{1/2n}`
//!   (`|det J| = 1`; `det B` is free from the factorization), while the relative
//!   change `‖Z_{k+1} − Z_k‖_F / ‖Z_{k+1}‖_F` is above `10⁻²`, then `c_k = 1`.
//!   After the symplectic scaling of [`super::scaling`] `c_k` stays near 1; the
//!   Frobenius scaling `√(‖Z_k‖_F / ‖Z_k⁻¹‖_F)` took the same 11 steps on the
//!   benchmark CARE: the count is set by eigenvalues close to the axis relative
//!   to their modulus, which no scalar scaling moves. Measured on its
//!   eigenvalues (`|λ|` from 0.029 to 59, smallest `|Re λ| / |λ|` 0.054;
//!   scalar Newton per eigenvalue, same stopping): no scaling 11 steps,
//!   determinantal 11, Frobenius 11, the optimal `c = √(|λ|_max |λ|_min)` 9;
//!   with that `c` from power-iteration estimates of `ρ(H)`, `ρ(H⁻¹)` (a
//!   numpy prototype on the matrix) 11 again: no cheap scaling saves a step.
//! * **Stopping** (early switch): after the step whose relative change is at
//!   most [`SWITCH`] (`10⁻⁴`): the iterate it produced is within about the
//!   square of that change (`10⁻⁸`) of `J S` (quadratic convergence), and the
//!   Newton–Kleinman step of [`super::newton`] that the driver applies next (one
//!   Lyapunov solve of order n, which the Schur path pays too) squares the error
//!   of `X` again. On the benchmark CARE (n = 800, `benches/bench_care_sign.py`)
//!   this saves the last of 11 steps: relative residual 4.5e-11 before the
//!   Newton step, 8.0e-14 after it (Schur path: 1.4e-11, 8.6e-14).
//! * **Solution** (Byers 1987; Gardiner–Laub 1986): with `S = −J Z_∞`
//!   (`W₁₁ = −Z₂₁`, `W₁₂ = −Z₂₂`, `W₂₁ = Z₁₁`, `W₂₂ = Z₁₂`), the 2n×n least-squares
//!   problem `[W₁₂; W₂₂ + I] X = −[W₁₁ + I; W₂₁]`, by Householder QR; `X` is
//!   symmetrized and unscaled. `E ≠ I` and `S ≠ 0` enter through the reduction
//!   to the standard triple (explicit, condition-checked `E⁻¹` and `R⁻¹`), as on
//!   the Schur path, instead of Gardiner–Laub's generalized iteration.
//!
//! # When it gives up
//!
//! Every failure is a [`GramianError`] whose message says why; the driver's
//! `'auto'` method then solves by the Schur method instead, `'sign'` reports it:
//!
//! * an iterate is singular or ill conditioned: `1 / (‖Z_k‖₁ ‖Z_k⁻¹‖₁) <`
//!   [`RCOND_MIN`] (computed exactly from the inverse): Hamiltonian eigenvalues
//!   close to the imaginary axis, relative to `‖H‖`, map to eigenvalues close to
//!   zero within a step (`(δ + iω + 1/(δ + iω))/2 ≈ δ` for `ω = 1`);
//! * stagnation: once the change is below `10⁻²`, each step must at least halve
//!   it (quadratic convergence) until [`SWITCH`]; it stalls above it when the
//!   rounding level `ε cond(H)` is above [`SWITCH`];
//! * more than [`MAX_ITER`] steps (slow convergence: eigenvalues near the axis);
//! * the least-squares matrix `[W₁₂; W₂₂ + I]` rank deficient (its triangular
//!   factor has a diagonal ratio below [`RCOND_MIN`]): no graph subspace.
//!
//! The driver then refines, and accepts the result only if its residual and the
//! closed-loop stability pass the Schur path's checks.
//!
//! | here | paper / software counterpart |
//! | --- | --- |
//! | the sign function solution of the CARE | Roberts 1980 (Int. J. Control 32) |
//! | determinantal scaling, `X` from the sign, the symmetric `J H` form | Byers 1987 (Linear Algebra Appl. 85) |
//! | generalized (`E ≠ I`) sign iteration and the least-squares `X` | Gardiner–Laub 1986 (Int. J. Control 44) |
//! | the inverse | LAPACK `dsytrf` + `dsytri` (Bunch–Kaufman) |
//! | for comparison | SLICOT `SB02MD` / `SB02RD`: Laub's Schur method, no sign function ([`super::continuous`]) |

use super::scaling::{scaled, unscale_solution};
use super::standard::{reduce, symmetrize};
use super::subspace::Subspace;
use super::Problem;
use crate::error::{GramianError, Result};
use crate::linalg::sign::norm1;
use faer::diag::Diag;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::lblt::factor as lblt;
use faer::linalg::matmul::triangular::{matmul as tri_matmul, BlockStructure};
use faer::linalg::solvers::SolveLstsq;
use faer::linalg::triangular_inverse::invert_unit_lower_triangular;
use faer::{Accum, Mat, MatRef, Par};
use rayon::prelude::*;

/// Converged when the relative change of an iterate is at most this: the
/// iterate it produced is then within about `SWITCH²` = 1e-8 of the limit
/// (quadratic convergence), and the Newton step of the driver takes over.
pub(crate) const SWITCH: f64 = 1e-4;
/// Largest number of steps: the benchmark CARE takes 10 (n = 800); at 20 the
/// iteration costs more than the Schur method (one step of order 2n = 1600 took
/// 0.2 s single-threaded, the Schur solution 3.2 s).
pub(crate) const MAX_ITER: usize = 20;
/// Smallest accepted reciprocal 1-norm condition number of an iterate (and of
/// the triangular factor of the least-squares matrix). Random benchmark CAREs
/// (`riccati_problem`, n = 300, Q = I) reach 1e-8 in their first steps and
/// still give residuals at the Schur path's level: the residual check after the
/// refinement, not this bound, decides accuracy; this bound catches breakdown.
pub(crate) const RCOND_MIN: f64 = 1e-11;
/// Below this relative change the scaling is switched off.
const SCALING_OFF: f64 = 1e-2;

/// What the iteration did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SignReport {
    /// Steps (inverses) taken.
    pub iterations: usize,
    /// Smallest reciprocal condition number of the iterates.
    pub rcond: f64,
    /// Final relative change `‖Z_{k+1} − Z_k‖_F / ‖Z_{k+1}‖_F`.
    pub change: f64,
}

/// `Z⁻¹` of a symmetric `Z` (lower triangle read) by Bunch–Kaufman, as a
/// [`PermutedInverse`]; `None` when a pivot block is singular or the inverse is
/// not finite. Needs `N ≥ 1`.
fn symmetric_inverse(z: MatRef<'_, f64>, par: Par) -> Option<PermutedInverse> {
    let n = z.nrows();
    let mut f = z.to_owned();
    let mut sub = Diag::<f64>::zeros(n);
    let mut perm = vec![0usize; n];
    let mut perm_inv = vec![0usize; n];
    let mut mem = MemBuffer::new(lblt::cholesky_in_place_scratch::<usize, f64>(
        n,
        par,
        Default::default(),
    ));
    // Rook pivoting: bounded entries of L (more stable than partial pivoting),
    // and measured slightly faster than faer's default at 2n = 1600.
    let mut params: lblt::LbltParams = faer::Auto::<f64>::auto();
    params.pivoting = lblt::PivotingStrategy::Rook;
    lblt::cholesky_in_place(
        f.as_mut(),
        sub.as_mut(),
        &mut perm,
        &mut perm_inv,
        par,
        MemStack::new(&mut mem),
        params.into(),
    );
    // Pivot blocks: (start, size) with B's entries d (diagonal) and s (sub).
    let mut blocks = Vec::with_capacity(n);
    let mut logdet = 0.0;
    let mut j = 0;
    while j < n {
        if sub[j] != 0.0 && j + 1 < n {
            let (a, b, s) = (f[(j, j)], f[(j + 1, j + 1)], sub[j]);
            let det = a * b - s * s;
            if det == 0.0 || !det.is_finite() {
                return None;
            }
            logdet += det.abs().ln();
            // B⁻¹ block [[b, −s], [−s, a]] / det
            blocks.push((j, 2, [b / det, -s / det, a / det]));
            f[(j + 1, j)] = 0.0;
            j += 2;
        } else {
            let d = f[(j, j)];
            if d == 0.0 || !d.is_finite() {
                return None;
            }
            logdet += d.abs().ln();
            blocks.push((j, 1, [1.0 / d, 0.0, 0.0]));
            j += 1;
        }
    }
    // The block holding each row, for the column loop below.
    let mut block_of_row = vec![0usize; n];
    for (b, &(j, size, _)) in blocks.iter().enumerate() {
        block_of_row[j..j + size].fill(b);
    }
    let mut linv = Mat::<f64>::zeros(n, n);
    invert_unit_lower_triangular(linv.as_mut(), f.as_ref(), par);
    drop(f);
    // Column by column (in parallel): L⁻¹ made unit lower (diagonal 1, strict
    // upper zero), then M = B⁻¹ L⁻¹, lower triangle (the superdiagonal entries
    // of the 2×2 blocks do not reach the lower triangle of L⁻ᵀ M).
    let mut m = Mat::<f64>::zeros(n, n);
    linv.par_col_iter_mut()
        .zip(m.par_col_iter_mut())
        .enumerate()
        .with_min_len(chunk(n, par))
        .for_each(|(c, (lc, mc))| {
            let (lc, mc) = (contiguous(lc), contiguous(mc));
            lc[..c].fill(0.0);
            lc[c] = 1.0;
            for &(j, size, inv) in &blocks[block_of_row[c]..] {
                if size == 1 {
                    mc[j] = inv[0] * lc[j];
                } else {
                    let (x0, x1) = (lc[j], lc[j + 1]);
                    if j >= c {
                        mc[j] = inv[0] * x0 + inv[1] * x1;
                    }
                    mc[j + 1] = inv[1] * x0 + inv[2] * x1;
                }
            }
        });
    let mut y = Mat::<f64>::zeros(n, n);
    tri_matmul(
        y.as_mut(),
        BlockStructure::TriangularLower,
        Accum::Replace,
        linv.transpose(),
        BlockStructure::UnitTriangularUpper,
        m.as_ref(),
        BlockStructure::TriangularLower,
        1.0,
        par,
    );
    drop((linv, m));
    mirror_lower(&mut y);
    y.norm_l2().is_finite().then_some(PermutedInverse {
        y,
        perm: perm_inv,
        logdet,
    })
}

/// `Z⁻¹` as `Z⁻¹[i, j] = y[perm[i], perm[j]]` (`y` symmetric, full).
struct PermutedInverse {
    y: Mat<f64>,
    perm: Vec<usize>,
    logdet: f64,
}

/// Copies the strict lower triangle of the square `y` to its upper one (by
/// tiles, so that the transposed reads stay in cache).
fn mirror_lower(y: &mut Mat<f64>) {
    const TILE: usize = 32;
    let n = y.nrows();
    for jb in (0..n).step_by(TILE) {
        for ib in (0..=jb).step_by(TILE) {
            for j in jb..(jb + TILE).min(n) {
                for i in ib..(ib + TILE).min(j) {
                    y[(i, j)] = y[(j, i)];
                }
            }
        }
    }
}

/// Columns per parallel task for a loop over the `n` columns of an order-`n`
/// matrix: one task per thread of `par` (all in one with `Par::Seq`).
fn chunk(n: usize, par: Par) -> usize {
    n.div_ceil(par.degree().max(1)).max(1)
}

/// The entries of a column of a [`Mat`] as a slice.
fn contiguous(col: faer::ColMut<'_, f64>) -> &mut [f64] {
    // Unreachable `expect`: the columns of an owned `Mat` have unit row stride.
    col.try_as_col_major_mut()
        .expect("columns of an owned Mat are contiguous")
        .as_slice_mut()
}

/// `J H` for `H = [A, −G; −Q, −Aᵀ]`: `[−Q, −Aᵀ; −A, G]`.
fn j_hamiltonian(a: &Mat<f64>, g: &Mat<f64>, q: &Mat<f64>) -> Mat<f64> {
    let n = a.nrows();
    Mat::<f64>::from_fn(2 * n, 2 * n, |i, j| match (i < n, j < n) {
        (true, true) => -q[(i, j)],
        (true, false) => -a[(j - n, i)],
        (false, true) => -a[(i - n, j)],
        (false, false) => g[(i - n, j - n)],
    })
}

/// Sums over the columns of one update pass: `diff2`, `norm2` (squared
/// Frobenius norms of the change and of the new iterate) add up; `z_abs`,
/// `y_abs` (absolute column sums of the new iterate and of the inverse) are
/// maximized, giving 1-norms.
#[derive(Default, Clone, Copy)]
struct ColumnSums {
    diff2: f64,
    norm2: f64,
    z_abs: f64,
    y_abs: f64,
}

impl ColumnSums {
    fn merge(a: Self, b: Self) -> Self {
        Self {
            diff2: a.diff2 + b.diff2,
            norm2: a.norm2 + b.norm2,
            z_abs: a.z_abs.max(b.z_abs),
            y_abs: a.y_abs.max(b.y_abs),
        }
    }
}

/// The converged `Z = J sign(H)` of `Z₀` (see the module documentation).
fn iterate(mut z: Mat<f64>, par: Par) -> Result<(Mat<f64>, SignReport)> {
    let n2 = z.nrows();
    let n = n2 / 2;
    let mut report = SignReport {
        iterations: 0,
        rcond: 1.0,
        change: f64::INFINITY,
    };
    let mut scaling = true;
    let mut z_norm1 = norm1(z.as_ref());
    loop {
        if report.iterations == MAX_ITER {
            return Err(GramianError::NoConvergence(format!(
                "sign iteration (CARE): no convergence in {MAX_ITER} steps (relative change \
                 {:.1e}); slow convergence means Hamiltonian eigenvalues close to the imaginary axis",
                report.change
            )));
        }
        let step = report.iterations;
        let ill = |rcond: f64| {
            GramianError::Singular(format!(
                "sign iteration (CARE): iterate {step} is singular or ill-conditioned (reciprocal \
                 condition number {rcond:.1e}); the Hamiltonian matrix has eigenvalues close to \
                 the imaginary axis"
            ))
        };
        let Some(inv) = symmetric_inverse(z.as_ref(), par) else {
            return Err(ill(0.0));
        };
        let c = if scaling {
            (inv.logdet / n2 as f64).exp()
        } else {
            1.0
        };
        let c = if c.is_finite() && c > 0.0 { c } else { 1.0 };
        // Z_{k+1} = (Z / c + c J Z⁻¹ J) / 2 in place, with
        // (J Z⁻¹ J)[i, j] = −t_i t_j Z⁻¹[σ(i), σ(j)] = −t_i t_j y[ρ(i), ρ(j)],
        // t = (1, …, 1, −1, …, −1), σ swapping the halves, ρ = perm ∘ σ.
        // One pass, by columns in parallel, also gives ‖Z⁻¹‖₁ (the column sums
        // of `y`, permuted) and the column sums of Z_{k+1} for the next rcond.
        let rho: Vec<usize> = (0..n2)
            .map(|i| inv.perm[if i < n { i + n } else { i - n }])
            .collect();
        let (hc, hi) = (0.5 / c, 0.5 * c);
        let (rho, y) = (&rho, &inv.y);
        let sums = z
            .par_col_iter_mut()
            .enumerate()
            .with_min_len(chunk(n2, par))
            .map(|(j, zj)| {
                let yj = y.col_as_slice(rho[j]);
                let tj = if j < n { hi } else { -hi };
                let mut s = ColumnSums::default();
                for (i, zij) in contiguous(zj).iter_mut().enumerate() {
                    let t = if i < n { -tj } else { tj };
                    let yij = yj[rho[i]];
                    let new = hc * *zij + t * yij;
                    s.diff2 += (new - *zij) * (new - *zij);
                    s.norm2 += new * new;
                    s.z_abs += new.abs();
                    s.y_abs += yij.abs();
                    *zij = new;
                }
                s
            })
            .reduce(ColumnSums::default, ColumnSums::merge);
        drop(inv);
        let rcond = 1.0 / (z_norm1 * sums.y_abs);
        z_norm1 = sums.z_abs;
        report.rcond = report.rcond.min(rcond);
        if rcond.is_nan() || rcond < RCOND_MIN {
            return Err(ill(rcond));
        }
        let (diff2, norm2) = (sums.diff2, sums.norm2);
        let change = (diff2 / norm2).sqrt();
        let previous = report.change;
        report.change = change;
        report.iterations += 1;
        if !change.is_finite() {
            return Err(ill(0.0));
        }
        if change <= SWITCH {
            return Ok((z, report));
        }
        if change <= SCALING_OFF {
            if !scaling && change > 0.5 * previous {
                return Err(GramianError::NoConvergence(format!(
                    "sign iteration (CARE) stagnated at step {} (relative change {change:.1e}, \
                     previous {previous:.1e}); the Hamiltonian matrix is too ill-conditioned \
                     for it",
                    report.iterations
                )));
            }
            scaling = false;
        }
    }
}

/// `X` from `Z = J sign(H)` by the least-squares problem of the module
/// documentation.
fn solution_from_sign(z: &Mat<f64>) -> Result<Mat<f64>> {
    let n = z.nrows() / 2;
    // [W₁₂; W₂₂ + I] = [−Z₂₂; Z₁₂ + I],  −[W₁₁ + I; W₂₁] = [Z₂₁ − I; −Z₁₁].
    let lhs = Mat::<f64>::from_fn(2 * n, n, |i, j| {
        if i < n {
            -z[(n + i, n + j)]
        } else {
            z[(i - n, n + j)] + if i - n == j { 1.0 } else { 0.0 }
        }
    });
    let rhs = Mat::<f64>::from_fn(2 * n, n, |i, j| {
        if i < n {
            z[(n + i, j)] - if i == j { 1.0 } else { 0.0 }
        } else {
            -z[(i - n, j)]
        }
    });
    let qr = lhs.qr();
    let r = qr.thin_R();
    let diag = (0..n).map(|i| r[(i, i)].abs());
    let (lo, hi) = diag.fold((f64::INFINITY, 0.0f64), |(lo, hi), d| {
        (lo.min(d), hi.max(d))
    });
    if !(lo >= RCOND_MIN * hi && hi.is_finite()) {
        return Err(GramianError::Singular(format!(
            "sign iteration (CARE): the stable subspace from the sign function is not a graph \
             (diagonal ratio of the triangular factor {:.1e}); no stabilizing solution, or one \
             too ill-conditioned for this method",
            lo / hi
        )));
    }
    let mut x = qr.solve_lstsq(rhs.as_ref());
    symmetrize(&mut x);
    Ok(x)
}

/// The reciprocal 2-norm condition number of `U₁` in the orthonormal basis
/// `[U₁; U₂] = [I; X] (I + X²)^{-1/2}` of the subspace of the (scaled) `X`:
/// `√(1 + min λᵢ²) / √(1 + max λᵢ²)` over the eigenvalues `λᵢ` of `X`. This is
/// the quantity the Schur path reports as `rcond` (there estimated from the
/// computed `U₁`), so the callers' warnings mean the same on both paths.
fn basis_rcond(x: &Mat<f64>) -> Result<f64> {
    let ev = x.self_adjoint_eigenvalues(faer::Side::Lower).map_err(|_| {
        GramianError::NoConvergence(
            "sign iteration (CARE): the eigenvalues of the computed X did not converge".into(),
        )
    })?;
    let (lo, hi) = ev.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &l| {
        (lo.min(l.abs()), hi.max(l.abs()))
    });
    Ok(((1.0 + lo * lo) / (1.0 + hi * hi)).sqrt())
}

/// Sign-function solution of the continuous equation (before refinement) and
/// what the iteration did. Errors: those of the reduction (singular `R` or
/// `E`), and the failures of the module documentation.
pub(crate) fn sign_solution(
    p: &Problem<'_>,
    balanced: bool,
    par: Par,
) -> Result<(Subspace, SignReport)> {
    let std = reduce(p, par)?;
    let (a, g, q, d) = scaled(std.a, std.g, std.q, balanced);
    let z0 = j_hamiltonian(&a, &g, &q);
    drop((a, g, q));
    let (z, report) = iterate(z0, par)?;
    let mut x = solution_from_sign(&z)?;
    drop(z);
    let rcond = basis_rcond(&x)?;
    unscale_solution(&d, &mut x);
    Ok((Subspace { x, rcond }, report))
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    fn random(n: usize, m: usize, seed: u64) -> Mat<f64> {
        let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
        Mat::from_fn(n, m, |_, _| rng.random::<f64>() - 0.5)
    }

    #[test]
    fn symmetric_inverse_inverts_indefinite_matrices() {
        for (n, seed) in [(1, 1), (2, 2), (7, 3), (40, 4), (130, 5)] {
            let g = random(n, n, seed);
            let z = &g + g.transpose();
            let pinv = symmetric_inverse(z.as_ref(), Par::Seq).unwrap();
            let logdet = pinv.logdet;
            let inv = Mat::<f64>::from_fn(n, n, |i, j| pinv.y[(pinv.perm[i], pinv.perm[j])]);
            let eye = Mat::<f64>::identity(n, n);
            let err = (&z * &inv - &eye).norm_max();
            assert!(err < 1e-10, "n = {n}: ‖Z Z⁻¹ − I‖ = {err:e}");
            assert!((&inv - inv.transpose()).norm_max() == 0.0);
            // log|det| against the LU's
            let lu = z.partial_piv_lu();
            let u = lu.U();
            let lu_logdet: f64 = (0..n).map(|i| u[(i, i)].abs().ln()).sum();
            assert!((logdet - lu_logdet).abs() < 1e-9 * (1.0 + lu_logdet.abs()));
        }
    }

    #[test]
    fn singular_matrix_has_no_inverse() {
        let z = Mat::<f64>::zeros(3, 3);
        assert!(symmetric_inverse(z.as_ref(), Par::Seq).is_none());
    }

    #[test]
    fn scalar_care_closed_form() {
        // 2 a x − x² b²/r + q = 0: x = r (a + √(a² + b² q/r)) / b².
        let (a, b, q, r) = (-0.5, 2.0, 3.0, 0.25);
        let one = |v: f64| Mat::<f64>::from_fn(1, 1, |_, _| v);
        let (am, bm, qm, rm) = (one(a), one(b), one(q), one(r));
        let p = Problem::standard(am.as_ref(), bm.as_ref(), qm.as_ref(), rm.as_ref());
        let (sub, report) = sign_solution(&p, true, Par::Seq).unwrap();
        let expected = r * (a + (a * a + b * b * q / r).sqrt()) / (b * b);
        assert!(
            (sub.x[(0, 0)] - expected).abs() < 1e-8 * expected,
            "{}",
            sub.x[(0, 0)]
        );
        assert!(report.iterations >= 1 && report.change <= SWITCH);
    }

    #[test]
    fn sign_solution_solves_random_care() {
        let n = 30;
        let a = random(n, n, 11) - Mat::<f64>::identity(n, n) * faer::Scale(0.5);
        let b = random(n, 2, 12);
        let c = random(2, n, 13);
        let q = c.transpose() * &c + Mat::<f64>::identity(n, n) * faer::Scale(0.01);
        let r = Mat::<f64>::identity(2, 2);
        let p = Problem::standard(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref());
        let (sub, report) = sign_solution(&p, true, Par::Seq).unwrap();
        let x = &sub.x;
        let res = a.transpose() * x + x * &a - x * &b * b.transpose() * x + &q;
        let terms = 2.0 * (a.transpose() * x).norm_l2()
            + (x * &b * b.transpose() * x).norm_l2()
            + q.norm_l2();
        assert!(res.norm_l2() / terms < 1e-8, "{:e}", res.norm_l2() / terms);
        assert!(report.iterations < 20, "{report:?}");
    }

    #[test]
    fn eigenvalues_near_the_axis_are_refused() {
        // A = [[−δ, 1], [−1, −δ]], tiny B: Hamiltonian eigenvalues ≈ ±(δ ± i).
        let delta = 1e-10;
        let a = Mat::<f64>::from_fn(2, 2, |i, j| [[-delta, 1.0], [-1.0, -delta]][i][j]);
        let b = Mat::<f64>::from_fn(2, 1, |i, _| [1e-6, 0.0][i]);
        let q = Mat::<f64>::identity(2, 2);
        let r = Mat::<f64>::identity(1, 1);
        let p = Problem::standard(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref());
        let Err(err) = sign_solution(&p, true, Par::Seq) else {
            panic!("the sign iteration accepted eigenvalues at 1e-10 from the axis");
        };
        assert!(
            matches!(
                err,
                GramianError::Singular(_) | GramianError::NoConvergence(_)
            ),
            "{err}"
        );
    }

    /// Order 200 (the `Auto` threshold): 99 damped 2×2 blocks controllable from
    /// `B`, one at `−δ ± i` uncontrollable, so that the Hamiltonian has the
    /// eigenvalues `±(δ ± i)`.
    fn near_axis_problem(delta: f64) -> (Mat<f64>, Mat<f64>, Mat<f64>, Mat<f64>) {
        let n = 200;
        let a = Mat::<f64>::from_fn(n, n, |i, j| {
            let (bi, bj) = (i / 2, j / 2);
            if bi != bj {
                return 0.0;
            }
            let (damp, omega) = if bi == 0 {
                (delta, 1.0)
            } else {
                (1.0, 0.1 * bi as f64)
            };
            match (i % 2, j % 2) {
                (0, 0) | (1, 1) => -damp,
                (0, 1) => omega,
                _ => -omega,
            }
        });
        let mut b = random(n, 3, 21);
        for k in 0..3 {
            b[(0, k)] = 0.0;
            b[(1, k)] = 0.0;
        }
        (a, b, Mat::identity(n, n), Mat::identity(3, 3))
    }

    #[test]
    fn driver_falls_back_to_schur_near_the_axis() {
        use super::super::{solve_continuous_are_with, CareMethod};
        let (a, b, q, r) = near_axis_problem(1e-9);
        let p = Problem::standard(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref());
        let Err(err) = solve_continuous_are_with(&p, true, CareMethod::Sign, Par::Seq) else {
            panic!("forced sign accepted eigenvalues at 1e-9 from the axis");
        };
        assert!(
            matches!(
                err,
                GramianError::Singular(_) | GramianError::NoConvergence(_)
            ),
            "{err}"
        );
        let (sol, path) = solve_continuous_are_with(&p, true, CareMethod::Auto, Par::Seq).unwrap();
        assert_eq!(path.method, "schur");
        assert!(path.fallback.unwrap().starts_with("sign iteration (CARE)"));
        assert!(sol.residual < 1e-12, "{}", sol.residual);
        // the uncontrollable block: Aᵀ X + X A + I = 0 there, X = I / (2δ)
        assert!(
            (sol.x[(0, 0)] * 2e-9 - 1.0).abs() < 1e-6,
            "{}",
            sol.x[(0, 0)]
        );
        // well away from the axis the sign path runs and agrees with Schur
        let (a, b, q, r) = near_axis_problem(0.5);
        let p = Problem::standard(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref());
        let (sign, path) = solve_continuous_are_with(&p, true, CareMethod::Auto, Par::Seq).unwrap();
        assert_eq!(path.method, "sign", "{path:?}");
        assert!(path.sign.unwrap().iterations > 0);
        let (schur, _) = solve_continuous_are_with(&p, true, CareMethod::Schur, Par::Seq).unwrap();
        let diff = (&sign.x - &schur.x).norm_max() / schur.x.norm_max();
        assert!(diff < 1e-12, "{diff:e}");
        assert!(sign.residual < 1e-13 && schur.residual < 1e-13);
    }
}
