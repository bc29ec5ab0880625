//! Discrete-time algebraic Riccati equation by QZ on the extended pencil: the
//! route for the ill-conditioned and large-gain equations that the Cayley route of
//! [`super::discrete`] solves inaccurately or refuses.
//!
//! The equation `Aᵀ X A − Eᵀ X E − (Aᵀ X B + S)(R + Bᵀ X B)⁻¹(Bᵀ X A + Sᵀ) + Q = 0`
//! (see [`super`]) is not reduced to a standard triple: neither `R` nor `E` is
//! inverted and no Cayley transform is formed. Its stabilizing solution spans,
//! with the gain `K`, the deflating subspace `[I; X E; −K]` of the (2n+m)-pencil
//!
//! ```text
//!     ⎡  A   0   B ⎤       ⎡ E   0   0 ⎤
//! H = ⎢ −Q   Eᵀ −S ⎥,  J = ⎢ 0   Aᵀ  0 ⎥,
//!     ⎣  Sᵀ  0   R ⎦       ⎣ 0  −Bᵀ  0 ⎦
//! ```
//!
//! for its n finite eigenvalues inside the unit circle (the closed-loop poles; the
//! other n are their reciprocals, the remaining m are infinite). Steps:
//!
//! 1. balancing (`balanced`): a diagonal similarity `D⁻¹ (H, J) D` by powers of
//!    two from a Parlett–Reinsch balancing of `|H| + |J|` with zero diagonal
//!    ([`balance_nonnegative`]), made symplectic on the first 2n rows as
//!    `D = diag(d, d⁻¹, s₃)`, `dᵢ = 2^round(log₂ √(sᵢ / s_{n+i}))` (Benner 2001;
//!    scipy's choice too). Without it the filter DARE of an 8-state system with
//!    `‖B‖ ≈ ‖C‖ ≈ 3e3` came out 1e-2 off, with it 7e-7 (before the Newton steps);
//! 2. compression: with `[B; −S; R] = W [R₀; 0]` (Householder QR, `W` orthogonal),
//!    the last 2n rows of `Wᵀ (H, J)` without its last m columns are a regular
//!    2n×2n pencil with the same finite eigenvalues and the deflating subspace
//!    `[U₁; U₂]` = the first 2n rows of `[I; X E; −K]` (Van Dooren 1981);
//! 3. QZ ([`crate::linalg::qz`]) and the reordering of the eigenvalues inside the unit
//!    circle to the top; there must be exactly n;
//! 4. `X = U₂ (E U₁)⁻¹` from an orthonormal basis of `[E U₁; U₂]` (a QR when
//!    `E ≠ I`), with the reciprocal condition of its top block checked and the
//!    isotropy of the subspace (`U₁ᵀ U₂` symmetric) tested, symmetrized and unscaled,
//!    `X = d⁻¹ X' d⁻¹`.
//!
//! Cost: the QZ kernel is unblocked and sequential; at n = 300 it takes about seven
//! times the whole Cayley route (2n = 600: 10 s against 1.5 s, measured under load),
//! and at n ≤ 25 about as much again as the whole Cayley route. So the driver
//! ([`super::solve_discrete_are`]) runs it only where the Cayley route is
//! unreliable: when that route is refused, or when its solution is ill conditioned
//! (`U₁`'s reciprocal condition below `RCOND_SUSPECT`) or its Newton steps stalled
//! above the convergence level; see the driver for which result is kept.
//!
//! | here | SLICOT / paper |
//! | --- | --- |
//! | [`qz_solution`] | `SB02OD` (`dico = 'D'`, `jobb = 'B'`, `fact = 'N'`); Van Dooren, SIAM J. Sci. Stat. Comput. 2 (1981) 121–135; Arnold & Laub, Proc. IEEE 72 (1984) 1746–1754; `scipy.linalg.solve_discrete_are` |
//! | compression (step 2) | `SB02OY` (`jobb = 'B'`) |
//! | balancing (step 1) | `dgebal` (`job = 'S'`) on `|H| + |J|`, symplectic: Benner, *Symplectic balancing of Hamiltonian matrices*, SIAM J. Sci. Comput. 22 (2001) 1885–1904 |
//! | reordering (step 3) | `dtgsen` via [`qz_inside_unit_circle`] |

use super::condition::rcond_lu;
use super::scaling::balance_nonnegative;
use super::stability::ADVICE;
use super::standard::symmetrize;
use super::subspace::Subspace;
use super::Problem;
use crate::error::{GramianError, Result};
use crate::linalg::qz::qz_inside_unit_circle;
use faer::linalg::matmul::matmul;
use faer::linalg::solvers::Solve;
use faer::{Accum, Mat, MatRef, Par};

/// The extended pencil `(H, J)` of the module documentation, (2n+m)×(2n+m).
fn extended_pencil(p: &Problem<'_>) -> (Mat<f64>, Mat<f64>) {
    let (n, m) = (p.a.nrows(), p.b.ncols());
    let size = 2 * n + m;
    let mut h = Mat::<f64>::zeros(size, size);
    let mut j = Mat::<f64>::zeros(size, size);
    for c in 0..n {
        for r in 0..n {
            h[(r, c)] = p.a[(r, c)];
            h[(n + r, c)] = -p.q[(r, c)];
            h[(n + r, n + c)] = p.e.map_or(if r == c { 1.0 } else { 0.0 }, |e| e[(c, r)]);
            j[(r, c)] = p.e.map_or(if r == c { 1.0 } else { 0.0 }, |e| e[(r, c)]);
            j[(n + r, n + c)] = p.a[(c, r)];
        }
    }
    for c in 0..m {
        for r in 0..n {
            h[(r, 2 * n + c)] = p.b[(r, c)];
            j[(2 * n + c, n + r)] = -p.b[(r, c)];
            if let Some(s) = p.s {
                h[(n + r, 2 * n + c)] = -s[(r, c)];
                h[(2 * n + c, r)] = s[(r, c)];
            }
        }
        for r in 0..m {
            h[(2 * n + r, 2 * n + c)] = p.r[(r, c)];
        }
    }
    (h, j)
}

/// The diagonal `t` of the balancing similarity `D = diag(t)` (step 1 of the module
/// documentation): `(H, J) ← D⁻¹ (H, J) D`.
fn pencil_scaling(h: &Mat<f64>, j: &Mat<f64>, n: usize) -> Vec<f64> {
    let size = h.nrows();
    let mut w = Mat::<f64>::from_fn(size, size, |r, c| {
        if r == c {
            0.0
        } else {
            h[(r, c)].abs() + j[(r, c)].abs()
        }
    });
    if !w.norm_max().is_finite() {
        return vec![1.0; size];
    }
    let s = balance_nonnegative(&mut w);
    let mut t = s.clone();
    for i in 0..n {
        let half = ((s[i].log2() - s[n + i].log2()) / 2.0).round() as i32;
        t[i] = 2f64.powi(half);
        t[n + i] = 2f64.powi(-half);
    }
    t
}

/// `M ← D⁻¹ M D` for `D = diag(t)` (exact: powers of two).
fn similarity(m: &mut Mat<f64>, t: &[f64]) {
    for c in 0..m.ncols() {
        for r in 0..m.nrows() {
            m[(r, c)] *= t[c] / t[r];
        }
    }
}

fn product(a: MatRef<'_, f64>, b: MatRef<'_, f64>, par: Par) -> Mat<f64> {
    let mut out = Mat::<f64>::zeros(a.nrows(), b.ncols());
    matmul(out.as_mut(), Accum::Replace, a, b, 1.0, par);
    out
}

/// The 2n×2n pencil of step 2: the last 2n rows of `Wᵀ (H, J)`, first 2n columns,
/// `W` the orthogonal factor of the last m columns of `H`.
fn compressed(h: &Mat<f64>, j: &Mat<f64>, n: usize, par: Par) -> (Mat<f64>, Mat<f64>) {
    let size = h.nrows();
    let m = size - 2 * n;
    let (h0, j0) = (h.as_ref().subcols(0, 2 * n), j.as_ref().subcols(0, 2 * n));
    if m == 0 {
        return (h0.to_owned(), j0.to_owned());
    }
    let w = h.as_ref().subcols(2 * n, m).qr().compute_Q();
    let w2 = w.as_ref().subcols(m, 2 * n);
    (
        product(w2.transpose(), h0, par),
        product(w2.transpose(), j0, par),
    )
}

/// The QZ solution of the discrete equation (before refinement); `rcond` is that of
/// the top block of the orthonormal basis of `[E U₁; U₂]` (balanced coordinates).
///
/// Errors: `Singular` when the pencil does not have exactly n eigenvalues inside the
/// unit circle, the basis is singular or the subspace is not isotropic;
/// `NoConvergence` / `ReorderFailed` from the QZ kernel.
pub(crate) fn qz_solution(p: &Problem<'_>, balanced: bool, par: Par) -> Result<Subspace> {
    let n = p.a.nrows();
    let (mut h, mut j) = extended_pencil(p);
    let t = if balanced {
        pencil_scaling(&h, &j, n)
    } else {
        vec![1.0; h.nrows()]
    };
    similarity(&mut h, &t);
    similarity(&mut j, &t);
    let (hc, jc) = compressed(&h, &j, n, par);
    drop((h, j));
    let (f, k) = qz_inside_unit_circle(hc.as_ref(), jc.as_ref())?;
    if k != n {
        return Err(GramianError::Singular(format!(
            "no stabilizing solution: the extended symplectic pencil has {k} eigenvalues \
             inside the unit circle instead of {n} (eigenvalues on, or too close to, the unit \
             circle); {ADVICE}"
        )));
    }
    let z = f.z;
    let (mut u1, mut u2) = (
        z.as_ref().submatrix(0, 0, n, n).to_owned(),
        z.as_ref().submatrix(n, 0, n, n).to_owned(),
    );
    if let Some(e) = p.e {
        // E acts in the unscaled coordinates: E' = d⁻¹ E d on the balanced U₁ (rows
        // of the first block are scaled by d), so the basis of [E' U₁; U₂] is formed
        // with the scaled E'.
        let es = Mat::<f64>::from_fn(n, n, |r, c| e[(r, c)] * t[c] / t[r]);
        let top = product(es.as_ref(), u1.as_ref(), par);
        let stacked =
            Mat::<f64>::from_fn(
                2 * n,
                n,
                |r, c| {
                    if r < n {
                        top[(r, c)]
                    } else {
                        u2[(r - n, c)]
                    }
                },
            );
        let basis = stacked.qr().compute_thin_Q();
        u1 = basis.as_ref().submatrix(0, 0, n, n).to_owned();
        u2 = basis.as_ref().submatrix(n, 0, n, n).to_owned();
    }
    let lu = u1.partial_piv_lu();
    let rcond = rcond_lu(u1.as_ref(), &lu);
    if rcond < f64::EPSILON {
        return Err(GramianError::Singular(format!(
            "no finite stabilizing solution: the stable deflating subspace basis U₁ of the \
             extended pencil is singular (reciprocal condition number {rcond:.1e}); {ADVICE}"
        )));
    }
    let sym = product(u1.transpose(), u2.as_ref(), par);
    let asym = (&sym - sym.transpose()).norm_l2();
    if asym > 0.1 * sym.norm_l2().max(1e3 * f64::EPSILON) {
        return Err(GramianError::Singular(format!(
            "no stabilizing solution: the extended symplectic pencil has eigenvalues too \
             close to the unit circle (the computed stable subspace is not isotropic); {ADVICE}"
        )));
    }
    // Xᵀ = U₁⁻ᵀ U₂ᵀ; X' = d X d in the balanced coordinates.
    let mut x = lu.solve_transpose(u2.transpose()).transpose().to_owned();
    symmetrize(&mut x);
    for c in 0..n {
        for r in 0..n {
            x[(r, c)] /= t[r] * t[c];
        }
    }
    Ok(Subspace { x, rcond })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scalar(v: f64) -> Mat<f64> {
        Mat::from_fn(1, 1, |_, _| v)
    }

    /// n = m = 1 with `E` and `S`: multiplying the equation by `r + b² x` gives
    /// `e² b² x² − β x − γ = 0`, `β = (a² − e²) r + q b² − 2 a b s`, `γ = q r − s²`.
    #[test]
    fn scalar_closed_form_with_e_and_s() {
        // (Before the driver's Newton steps; a large-gain case, b = 3e3, q = 1e7, is
        // only 1.3e-9 close here and is left to tests/test_riccati_qz.py.)
        {
            let (a, b, q, r, e, s) = (2.0, 1.0, 3.0, 1.0, 0.7, 0.3);
            let (am, bm, qm, rm, em, sm) = (
                scalar(a),
                scalar(b),
                scalar(q),
                scalar(r),
                scalar(e),
                scalar(s),
            );
            let p = Problem {
                a: am.as_ref(),
                b: bm.as_ref(),
                q: qm.as_ref(),
                r: rm.as_ref(),
                e: Some(em.as_ref()),
                s: Some(sm.as_ref()),
            };
            let beta = (a * a - e * e) * r + q * b * b - 2.0 * a * b * s;
            let gamma = q * r - s * s;
            let c2 = e * e * b * b;
            let exact = (beta + (beta * beta + 4.0 * c2 * gamma).sqrt()) / (2.0 * c2);
            for balanced in [false, true] {
                let sub = qz_solution(&p, balanced, Par::Seq).unwrap();
                let x = sub.x[(0, 0)];
                assert!(
                    (x - exact).abs() <= 1e-10 * exact,
                    "{a} {b}: {x} vs {exact}"
                );
            }
        }
    }

    /// No inputs (m = 0): the Stein equation `Aᵀ X A − X + Q = 0`, here diagonal.
    #[test]
    fn stein_equation_without_inputs() {
        let a = Mat::<f64>::from_fn(2, 2, |i, j| if i == j { [0.5, -0.8][i] } else { 0.0 });
        let q = Mat::<f64>::from_fn(2, 2, |i, j| if i == j { [3.0, 1.0][i] } else { 0.0 });
        let (b, r) = (Mat::<f64>::zeros(2, 0), Mat::<f64>::zeros(0, 0));
        let p = Problem::standard(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref());
        let sub = qz_solution(&p, true, Par::Seq).unwrap();
        for i in 0..2 {
            let exact = q[(i, i)] / (1.0 - a[(i, i)] * a[(i, i)]);
            assert!((sub.x[(i, i)] - exact).abs() <= 1e-13 * exact);
        }
        assert!(sub.x[(0, 1)].abs() <= 1e-14);
    }
}
