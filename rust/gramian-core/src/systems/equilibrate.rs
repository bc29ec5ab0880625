//! Diagonal state equilibration of a system `(A, B, C)`: Parlett–Reinsch
//! balancing of the compound matrix with the stopping rule of James, Langou &
//! Lowery (2014), as LAPACK's `dgebal` since 3.5.0.
//!
//! A state similarity `x = D x̃` with `D = diag(d)`, every `dᵢ` a power of 2 (so
//! the scaling is exact, no rounding at all):
//!
//! ```text
//! Ã = D⁻¹ A D,   B̃ = D⁻¹ B,   C̃ = C D      (G̃(s) = G(s), D-term unchanged)
//! ```
//!
//! `d` is chosen so that, for every state `i`, the 2-norms of row `i` and of
//! column `i` of the compound matrix, *diagonal entry included*,
//!
//! ```text
//! S = [ A  B ]      r = ‖[A[i, :]  B[i, :]]‖₂,   c = ‖[A[:, i]; C[:, i]]‖₂
//!     [ C  0 ]
//! ```
//!
//! are nearly equal ([`Scope::System`]: `B` and `C` are balanced with `A`; the
//! input and output scales themselves are not changed); with
//! [`Scope::StateMatrix`] only `A` counts (`dgebal`, `job = 'S'`). Each sweep
//! visits the states in order and scales state `i` by `f = 2^e`, the power of 2
//! that brings `c f` and `r / f` within a factor 2 of each other (dgebal's
//! doubling/halving, in closed form), when that reduces `c + r` by at least 5 %
//! (`c f + r / f < 0.95 (c + r)`); sweeps stop when no state is scaled (at most
//! 100). A state whose row or column is zero is left alone.
//!
//! Why the diagonal counts (JLL): `aᵢᵢ` does not change under the scaling, so
//! with it excluded (EISPACK `balanc`, LAPACK before 3.5.0, SLICOT `TB01ID`) the
//! off-diagonal entries of a (nearly) triangular `A` can be balanced away against
//! each other or against a tiny `C` — the norm keeps decreasing towards that of
//! the diagonal — and the spread of `d` diverges (1e28 was seen for a real Schur
//! form with `‖B‖ ‖C‖ ≪ ‖A‖²`), leaving the coupling below the rounding of the
//! diagonal. Counted in both norms, it stops the balancing once the coupling is
//! of the order of the diagonal. The test is conservative: with `c'`, `r'` the
//! norms without `aᵢᵢ`, an accepted step lowers `‖S‖²_F` by at least
//! `0.0975 (c + r)²` (from `(c f)(r/f) = c r`), so `‖S‖_F` decreases
//! monotonically and the balancing terminates.
//!
//! Range: norms are computed with a scaled sum of squares and compared as
//! `log2`, so entries near the underflow (1e-300) or overflow (1e300) thresholds
//! are balanced like any others; a step is shortened so that the entries it
//! moves (the largest of the column growing, of the row shrinking, or the other
//! way round) and `dᵢ` stay within `2^±960` (dgebal's `SFMIN2`/`SFMAX2`), and an
//! entry already beyond is never moved further out.
//!
//! Invariants: transfer function, poles, Hankel singular values, every system
//! norm; the reductions and norms call this first so that their Schur forms and
//! Lyapunov solves see a well-scaled `A` (their backward errors are relative to
//! `‖Ã‖`, not to the possibly huge `‖A‖` of badly scaled coordinates). They use
//! [`equilibrate_if_worthwhile`]: like LAPACK's drivers, which scale a matrix
//! only when its norm is outside a safe range, they keep coordinates that are
//! already well scaled (the balancing would reduce `‖S‖_F` by less than
//! [`MIN_REDUCTION`], i.e. gain less than one digit of backward error) and so
//! leave the rounding of well-scaled problems unchanged.
//!
//! | here | paper / LAPACK / SLICOT | difference |
//! | --- | --- | --- |
//! | [`equilibrate`] with [`Scope::StateMatrix`] | James, Langou & Lowery (2014), arXiv:1401.5766; LAPACK `dgebal` ≥ 3.5.0, `job = 'S'` | same norms, step and test (the same `d` up to ties in rounding); no permutation step (`job = 'P'`); at most 100 sweeps |
//! | [`equilibrate`] with [`Scope::System`] | SLICOT `TB01ID` (`JOB = 'A'`) | `TB01ID`: 1-norms without the diagonal (pre-3.5 `dgebal`), powers of 10 (not exact in binary), `MAXRED` limit for zero rows/columns; here JLL's 2-norms with the diagonal and powers of 2 |
//! | [`balance`] | EISPACK `balanc`, LAPACK `dgebal` < 3.5.0 (`job = 'S'`) | 2-norms, the diagonal excluded (kept for the additive decomposition, see [`balance`]) |
//! | [`balanced_norm`] | — | `‖D⁻¹ A D‖_F` after [`balance`] |

use crate::error::{require_shape, require_square, GramianError, Result};
use faer::{Mat, MatRef};

/// Which rows and columns enter the norms that are balanced.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scope {
    /// The compound matrix `[A B; C 0]`: `B` and `C` are balanced with `A`.
    System,
    /// `A` only (`B`, `C` are transformed but do not influence `D`).
    StateMatrix,
}

/// Which norms a balancing step compares (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Rule {
    /// James–Langou–Lowery: 2-norms with the diagonal, dgebal's step and test.
    Jll,
    /// Without the diagonal (pre-3.5 dgebal, 2-norms): [`balance`] only.
    OffDiagonal,
}

/// An equilibrated system `(D⁻¹ A D, D⁻¹ B, C D)` and the diagonal of `D`.
#[derive(Debug, Clone)]
pub struct Equilibrated {
    pub a: Mat<f64>,
    pub b: Mat<f64>,
    pub c: Mat<f64>,
    /// The powers of 2 on the diagonal of `D` (`x = D x̃`).
    pub d: Vec<f64>,
    /// `‖S‖_F / ‖S̃‖_F` of the compound matrices `S = [A B; C 0]` before and
    /// after (of `A` alone for [`Scope::StateMatrix`]); 1 for an empty system.
    pub reduction: f64,
}

/// [`equilibrate_if_worthwhile`] applies the scaling when it reduces `‖S‖_F` by
/// at least this factor.
pub const MIN_REDUCTION: f64 = 10.0;

/// Largest number of balancing sweeps.
const MAX_SWEEPS: usize = 100;
/// A step is taken when it reduces `c + r` below this fraction (dgebal's 0.95).
const REDUCTION: f64 = 0.95;
/// The entries a step moves, and `d`, stay within `2^±GUARD_EXPONENT` (dgebal's
/// `SFMIN2 = 2 · safe minimum / ε ≈ 2^-969` and its reciprocal, rounded down).
const GUARD_EXPONENT: i32 = 960;

/// Equilibrates `(A, B, C)` by a diagonal power-of-2 similarity (module docs).
///
/// Errors: `InvalidInput` for inconsistent shapes or non-finite entries.
pub fn equilibrate(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    c: MatRef<'_, f64>,
    scope: Scope,
) -> Result<Equilibrated> {
    let n = require_square(a, "A")?;
    require_shape(b, n, b.ncols(), "B")?;
    require_shape(c, c.nrows(), n, "C")?;
    for (m, name) in [(a, "A"), (b, "B"), (c, "C")] {
        if !m.is_all_finite() {
            return Err(GramianError::InvalidInput(format!(
                "{name} has non-finite entries"
            )));
        }
    }
    let mut ae = a.to_owned();
    let mut be = b.to_owned();
    let mut ce = c.to_owned();
    let d = balance_in_place(&mut ae, &mut be, &mut ce, scope, Rule::Jll);
    let with_io = scope == Scope::System;
    let log2_compound = |a: MatRef<'_, f64>, b: MatRef<'_, f64>, c: MatRef<'_, f64>| {
        let parts = [log2_norm(a), log2_norm(b), log2_norm(c)];
        let parts = if with_io { &parts[..] } else { &parts[..1] };
        let top = parts.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        if top == f64::NEG_INFINITY {
            return top;
        }
        top + 0.5
            * parts
                .iter()
                .map(|l| (2.0 * (l - top)).exp2())
                .sum::<f64>()
                .log2()
    };
    let before = log2_compound(a, b, c);
    let after = log2_compound(ae.as_ref(), be.as_ref(), ce.as_ref());
    let reduction = if before.is_finite() && after.is_finite() {
        (before - after).exp2()
    } else {
        1.0
    };
    Ok(Equilibrated {
        a: ae,
        b: be,
        c: ce,
        d,
        reduction,
    })
}

/// [`equilibrate`], but `None` (keep the coordinates) when the scaling would
/// reduce `‖S‖_F` by less than [`MIN_REDUCTION`].
pub fn equilibrate_if_worthwhile(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    c: MatRef<'_, f64>,
    scope: Scope,
) -> Result<Option<Equilibrated>> {
    let e = equilibrate(a, b, c, scope)?;
    Ok((e.reduction >= MIN_REDUCTION).then_some(e))
}

/// Parlett–Reinsch balancing `A_bal = D⁻¹ A D` of `A` alone (powers of 2, exact)
/// with the diagonal *excluded* from the norms (pre-3.5 `dgebal`, 2-norms; a zero
/// off-diagonal row or column is left alone, so a triangular `A` is kept). Used
/// by the additive decomposition, whose decoupling-condition warning is
/// calibrated in these coordinates: JLL balancing moves the ill-conditioning of
/// `[−η 1; 0 η]` into `D` (coupling `η`, `‖Y‖ = O(1)`), where `‖Y‖` no longer
/// sees that the parts cancel. Non-finite entries are ignored in the norms.
pub fn balance(a: MatRef<'_, f64>) -> (Mat<f64>, Vec<f64>) {
    let n = a.nrows();
    let mut m = a.to_owned();
    let (mut b, mut c) = (Mat::<f64>::zeros(n, 0), Mat::<f64>::zeros(0, n));
    let d = balance_in_place(
        &mut m,
        &mut b,
        &mut c,
        Scope::StateMatrix,
        Rule::OffDiagonal,
    );
    (m, d)
}

/// `ν = ‖D⁻¹ A D‖_F` of the balanced matrix of [`balance`].
pub fn balanced_norm(a: MatRef<'_, f64>) -> f64 {
    balance(a).0.norm_l2()
}

/// `log2 ‖M‖_F` computed without overflow or underflow (−∞ for `M = 0`;
/// non-finite entries are skipped).
pub fn log2_norm(m: MatRef<'_, f64>) -> f64 {
    let mut acc = Norm::ZERO;
    for j in 0..m.ncols() {
        for i in 0..m.nrows() {
            acc.add(m[(i, j)]);
        }
    }
    acc.log2()
}

/// Below this a plain sum of squares may have lost terms to underflow.
const SAFE_SUM: f64 = f64::from_bits((1023 - 900) << 52); // 2⁻⁹⁰⁰

/// A 2-norm accumulated without overflow or underflow: `scale · √ssq`.
#[derive(Clone, Copy)]
struct Norm {
    scale: f64,
    ssq: f64,
}

impl Norm {
    const ZERO: Self = Self {
        scale: 0.0,
        ssq: 1.0,
    };

    fn add(&mut self, x: f64) {
        let x = x.abs();
        if x == 0.0 || !x.is_finite() {
            return;
        }
        if x > self.scale {
            let r = self.scale / x;
            self.ssq = 1.0 + self.ssq * r * r;
            self.scale = x;
        } else {
            let r = x / self.scale;
            self.ssq += r * r;
        }
    }

    /// The norm from a plain sum of squares `ssq` of some values when it is
    /// safe: finite (no overflow) and at least [`SAFE_SUM`], so that the squares
    /// lost to underflow (each below 2⁻¹⁰²²) cannot matter; otherwise the scaled
    /// sum over `values()` (non-finite values skipped, as [`Norm::add`]).
    fn checked<I: Iterator<Item = f64>>(ssq: f64, values: impl FnOnce() -> I) -> Self {
        if ssq.is_finite() && ssq >= SAFE_SUM {
            return Self { scale: 1.0, ssq };
        }
        let mut acc = Self::ZERO;
        values().for_each(|x| acc.add(x));
        acc
    }

    /// `log2` of the norm (−∞ for zero).
    fn log2(self) -> f64 {
        self.scale.log2() + 0.5 * self.ssq.log2()
    }
}

/// Balances `a`, `b`, `c` in place and returns `d` (see the module docs).
fn balance_in_place(
    a: &mut Mat<f64>,
    b: &mut Mat<f64>,
    c: &mut Mat<f64>,
    scope: Scope,
    rule: Rule,
) -> Vec<f64> {
    let n = a.nrows();
    let jll = rule == Rule::Jll;
    let with_io = scope == Scope::System;
    let mut d = vec![1.0; n];
    for _ in 0..MAX_SWEEPS {
        let mut converged = true;
        for i in 0..n {
            // Norms with the diagonal (JLL) or without; the largest entries
            // that the step moves (off the diagonal) for the range guard. Plain
            // sums of squares first; the scaled sum only where they are unsafe.
            let (mut col_ssq, mut row_ssq) = (0.0f64, 0.0f64);
            let (mut col_max, mut row_max) = (0.0f64, 0.0f64);
            let col_a = a.col_as_slice(i);
            for (k, &x) in col_a.iter().enumerate() {
                let y = a[(i, k)];
                if k != i {
                    col_max = col_max.max(x.abs());
                    row_max = row_max.max(y.abs());
                }
                if k != i || jll {
                    col_ssq += x * x;
                    row_ssq += y * y;
                }
            }
            if with_io {
                for k in 0..c.nrows() {
                    col_ssq += c[(k, i)] * c[(k, i)];
                    col_max = col_max.max(c[(k, i)].abs());
                }
                for k in 0..b.ncols() {
                    row_ssq += b[(i, k)] * b[(i, k)];
                    row_max = row_max.max(b[(i, k)].abs());
                }
            }
            let keep = |k: usize| k != i || jll;
            let col = Norm::checked(col_ssq, || {
                let io = (0..c.nrows()).filter(|_| with_io).map(|k| c[(k, i)]);
                (0..n).filter(|&k| keep(k)).map(|k| a[(k, i)]).chain(io)
            });
            let row = Norm::checked(row_ssq, || {
                let io = (0..b.ncols()).filter(|_| with_io).map(|k| b[(i, k)]);
                (0..n).filter(|&k| keep(k)).map(|k| a[(i, k)]).chain(io)
            });
            if col.scale == 0.0 || row.scale == 0.0 {
                continue; // a zero row or column (with its diagonal): nothing to balance
            }
            let (lc, lr) = (col.log2(), row.log2());
            let e = if jll {
                step_exponent(lr - lc)
            } else {
                // |lr − lc| < 2200 (finite entries): the cast is exact.
                (0.5 * (lr - lc)).round().clamp(-64.0, 64.0) as i32
            };
            let e = guarded(e, col_max, row_max, d[i]);
            if e == 0 {
                continue;
            }
            // JLL's test c·f + r/f < 0.95 (c + r), or the off-diagonal one
            // (c f)² + (r/f)² < 0.95 (c² + r²), relative to max(c, r).
            let top = lc.max(lr);
            let p = if jll { 1.0 } else { 2.0 };
            let rel = |l: f64| (p * (l - top)).exp2();
            let ef = f64::from(e);
            if rel(lc + ef) + rel(lr - ef) >= REDUCTION * (rel(lc) + rel(lr)) {
                continue;
            }
            converged = false;
            let f = ef.exp2();
            d[i] *= f;
            for k in 0..n {
                a[(k, i)] *= f;
                a[(i, k)] /= f;
            }
            for k in 0..b.ncols() {
                b[(i, k)] /= f;
            }
            for k in 0..c.nrows() {
                c[(k, i)] *= f;
            }
        }
        if converged {
            break;
        }
    }
    d
}

/// The exponent `e` of the step `f = 2^e` for `log2(r/c) = l`: dgebal's doubling
/// (`f ← 2f` while `c f < (r/f)/2`) and halving (`f ← f/2` while `(c f)/2 ≥ r/f`)
/// in closed form, so that afterwards `c f` and `r/f` are within a factor 2.
fn step_exponent(l: f64) -> i32 {
    // |l| ≤ 2·(1024 + 27): the norms of finite entries lie in [2^-1075, 2^1051).
    if l > 1.0 {
        ((l - 1.0) / 2.0).ceil() as i32
    } else if l <= -1.0 {
        -(((-l - 1.0) / 2.0).floor() as i32 + 1)
    } else {
        0
    }
}

/// `e` shortened towards 0 so that the moved entries stay within
/// `2^±GUARD_EXPONENT` (when `dᵢ` grows, the column's largest entry `col_max · 2^e`
/// below `2^G` and the row's largest `row_max / 2^e` not below `2^-G`; the other
/// way round when it shrinks) and `|log2 dᵢ| ≤ G`. An entry already outside the
/// range is never moved further out; an empty part (maximum 0) moves nothing.
fn guarded(e: i32, col_max: f64, row_max: f64, di: f64) -> i32 {
    let g = GUARD_EXPONENT;
    // floor(log2 x) of a nonzero finite x lies in [-1075, 1023]: the casts are exact.
    let exp = |x: f64| (x > 0.0).then(|| x.log2().floor() as i32);
    let ld = exp(di).unwrap_or(0); // dᵢ is a power of 2 in [2^-G, 2^G]
    let (ec, er) = (exp(col_max), exp(row_max));
    let room = if e > 0 {
        let grow = ec.map_or(g, |x| g - 1 - x);
        let shrink = er.map_or(g, |x| x + g);
        grow.min(shrink).min(g - ld)
    } else {
        let shrink = ec.map_or(g, |x| x + g);
        let grow = er.map_or(g, |x| g - 1 - x);
        grow.min(shrink).min(g + ld)
    };
    e.clamp(-room.max(0), room.max(0))
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::rngs::StdRng;
    use rand::{Rng, SeedableRng};
    use rand_distr::StandardNormal;

    fn random(rows: usize, cols: usize, rng: &mut StdRng) -> Mat<f64> {
        Mat::from_fn(rows, cols, |_, _| rng.sample(StandardNormal))
    }

    /// A random system seen through the state scaling `x = S x̂`, `S` spanning
    /// `10^±spread`: `(S⁻¹ A S, S⁻¹ B, C S)`.
    fn badly_scaled(n: usize, spread: f64, seed: u64) -> [Mat<f64>; 6] {
        let mut rng = StdRng::seed_from_u64(seed);
        let (a, b, c) = (
            random(n, n, &mut rng),
            random(n, 2, &mut rng),
            random(3, n, &mut rng),
        );
        let s: Vec<f64> = (0..n)
            .map(|i| 10f64.powf(spread * (2.0 * i as f64 / (n - 1) as f64 - 1.0)))
            .collect();
        let sa = Mat::from_fn(n, n, |i, j| a[(i, j)] * s[j] / s[i]);
        let sb = Mat::from_fn(n, 2, |i, j| b[(i, j)] / s[i]);
        let sc = Mat::from_fn(3, n, |i, j| c[(i, j)] * s[j]);
        [a, b, c, sa, sb, sc]
    }

    #[test]
    fn undoes_a_bad_state_scaling_exactly() {
        let [a, _, _, sa, sb, sc] = badly_scaled(12, 6.0, 3);
        let e = equilibrate(sa.as_ref(), sb.as_ref(), sc.as_ref(), Scope::System).unwrap();
        // The transformation is exact: Ã = D⁻¹ (S⁻¹ A S) D entry by entry.
        for i in 0..12 {
            assert!(e.d[i].log2().fract() == 0.0);
            for j in 0..12 {
                assert_eq!(e.a[(i, j)], sa[(i, j)] * e.d[j] / e.d[i]);
            }
            assert_eq!(e.b[(i, 1)], sb[(i, 1)] / e.d[i]);
            assert_eq!(e.c[(2, i)], sc[(2, i)] * e.d[i]);
        }
        // ... and brings ‖A‖_F back to the order of the well-scaled one (≈ 1e12 before).
        let (before, after, orig) = (sa.norm_l2(), e.a.norm_l2(), a.norm_l2());
        assert!(before > 1e10 * orig);
        assert!(after < 4.0 * orig, "{after} vs {orig}");
        assert!(e.b.norm_l2() < 1e3 && e.c.norm_l2() < 1e3);
        assert!(e.reduction > 1e8);
        let kept = equilibrate_if_worthwhile(a.as_ref(), e.b.as_ref(), e.c.as_ref(), Scope::System)
            .unwrap();
        assert!(kept.is_none(), "a well-scaled system is kept as it is");
    }

    #[test]
    fn extreme_magnitudes_are_balanced() {
        // The same scaled system times 1e-200 and 1e160: sums of squares would
        // underflow or overflow; the scaled norms do not.
        let [_, _, _, sa, sb, sc] = badly_scaled(8, 4.0, 5);
        let reference = equilibrate(sa.as_ref(), sb.as_ref(), sc.as_ref(), Scope::System).unwrap();
        for factor in [1e-200, 1e160] {
            let (fa, fb, fc) = (factor * &sa, factor * &sb, factor * &sc);
            let e = equilibrate(fa.as_ref(), fb.as_ref(), fc.as_ref(), Scope::System).unwrap();
            assert_eq!(e.d, reference.d, "factor {factor:e}");
        }
    }

    #[test]
    fn state_matrix_scope_is_dgebal() {
        // Balanced already: left alone.
        let t = Mat::from_fn(2, 2, |i, j| [[1.0, 1.0], [1.0, 2.0]][i][j]);
        let (bal, d) = balance(t.as_ref());
        assert_eq!(d, vec![1.0, 1.0]);
        assert_eq!(bal, t);
        let full = Mat::from_fn(2, 2, |i, j| [[1.0, 4096.0], [1.0, 2.0]][i][j]);
        let (bal, d) = balance(full.as_ref());
        assert_eq!(d, vec![64.0, 1.0]);
        assert_eq!(bal[(0, 1)], 64.0);
        assert_eq!(bal[(1, 0)], 64.0);
        // Upper triangular with a huge coupling: the diagonal counts (JLL), so the
        // coupling is brought down to the order of the diagonal, not to zero.
        // LAPACK 3.12's dgebal (job 'S', via scipy.linalg.matrix_balance) gives
        // the same d = [2^14, 2^-5] and coupling 2. B and C do not enter.
        let a = Mat::from_fn(2, 2, |i, j| [[1.0, 1024.0 * 1024.0], [0.0, 2.0]][i][j]);
        let b = Mat::from_fn(2, 1, |_, _| 1e30);
        let c = Mat::<f64>::zeros(1, 2);
        let e = equilibrate(a.as_ref(), b.as_ref(), c.as_ref(), Scope::StateMatrix).unwrap();
        assert_eq!(e.d, vec![16384.0, 1.0 / 32.0]);
        assert_eq!(e.a[(0, 1)], 2.0);
        assert_eq!((e.a[(0, 0)], e.a[(1, 0)], e.a[(1, 1)]), (1.0, 0.0, 2.0));
        // A diagonal coupling to the diagonal only (1000 on it): dgebal gives [1, 1/4].
        let m = Mat::from_fn(2, 2, |i, j| [[1000.0, 16.0], [1.0, 0.0]][i][j]);
        let e = equilibrate(m.as_ref(), b.as_ref(), c.as_ref(), Scope::StateMatrix).unwrap();
        assert_eq!(e.d, vec![1.0, 0.25]);
        // balance (diagonal excluded) keeps a triangular matrix as it is.
        assert_eq!(balance(a.as_ref()).1, vec![1.0, 1.0]);
        // Nothing to balance in a nilpotent Jordan block (zero row and column).
        let j = Mat::from_fn(2, 2, |i, j| if (i, j) == (0, 1) { 1.0 } else { 0.0 });
        assert_eq!(balance(j.as_ref()).1, vec![1.0, 1.0]);
    }

    /// A random upper triangular `A` (diagonal in [-3, -0.1]) with `‖B‖ ≈ 1e8` and
    /// `‖C‖ ≈ 1e-40`: `‖B‖ ‖C‖ ≪ ‖A‖²`, the case where excluding the diagonal
    /// spread `d` over about 1e28.
    fn triangular_system(n: usize, seed: u64) -> [Mat<f64>; 3] {
        let mut rng = StdRng::seed_from_u64(seed);
        let a = Mat::from_fn(n, n, |i, j| {
            let x: f64 = rng.sample(StandardNormal);
            match i.cmp(&j) {
                std::cmp::Ordering::Less => x,
                std::cmp::Ordering::Equal => -0.1 - 2.9 * rng.random::<f64>(),
                std::cmp::Ordering::Greater => 0.0,
            }
        });
        let b = 1e8 * random(n, 2, &mut rng);
        let c = 1e-40 * random(2, n, &mut rng);
        [a, b, c]
    }

    #[test]
    fn triangular_a_keeps_its_coupling() {
        for seed in 0..4 {
            let [a, b, c] = triangular_system(16, seed);
            let e = equilibrate(a.as_ref(), b.as_ref(), c.as_ref(), Scope::System).unwrap();
            let (lo, hi) = e.d.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &x| {
                (lo.min(x), hi.max(x))
            });
            // Measured: hi / lo = 2^1…2^6; with the diagonal excluded it was 2^92 (seed
            // 0) and the coupling check below failed.
            assert!(hi / lo <= 2f64.powi(8), "seed {seed}: spread {:e}", hi / lo);
            // Still triangular, same diagonal, exactly the similarity.
            for i in 0..16 {
                for j in 0..16 {
                    assert_eq!(e.a[(i, j)], a[(i, j)] * e.d[j] / e.d[i]);
                }
            }
            // The coupling is not balanced away: ‖strict upper part‖ of the order of ‖diag‖.
            let upper = Mat::from_fn(16, 16, |i, j| if i < j { e.a[(i, j)] } else { 0.0 });
            let diag = Mat::from_fn(16, 16, |i, j| if i == j { e.a[(i, j)] } else { 0.0 });
            assert!(upper.norm_l2() > 0.1 * diag.norm_l2(), "seed {seed}");
            assert!(e.reduction >= 1.0);
        }
    }

    #[test]
    fn entries_near_the_range_limits_do_not_overflow() {
        // A coupling of 1e300 against 1e-300: balancing wants a factor 2^±997
        // per state; the guard keeps every entry and d finite and nonzero.
        let a = Mat::from_fn(3, 3, |i, j| {
            [[1.0, 1e300, 0.0], [1e-300, 1.0, 1e300], [0.0, 1e-300, 1.0]][i][j]
        });
        let b = Mat::from_fn(3, 1, |i, _| [1e300, 1.0, 1e-300][i]);
        let c = Mat::from_fn(1, 3, |_, j| [1e-300, 1.0, 1e300][j]);
        for scope in [Scope::System, Scope::StateMatrix] {
            let e = equilibrate(a.as_ref(), b.as_ref(), c.as_ref(), scope).unwrap();
            for x in
                e.a.col_iter()
                    .flat_map(|c| c.iter().copied())
                    .chain(e.d.iter().copied())
            {
                assert!(x.is_finite(), "{scope:?}: {x:e}");
            }
            assert!(e.d.iter().all(|&x| x > 0.0 && x.log2().abs() <= 960.0));
            for i in 0..3 {
                for j in 0..3 {
                    assert_eq!(e.a[(i, j)], a[(i, j)] * e.d[j] / e.d[i]);
                }
            }
            // The norm went down (the huge couplings were moved towards 1).
            assert!(e.reduction > 1e100, "{scope:?}: {}", e.reduction);
        }
        // Entries at the largest finite magnitude are not moved further out.
        let big = Mat::from_fn(2, 2, |i, j| [[1.0, f64::MAX], [1.0, 1.0]][i][j]);
        let (bal, d) = balance(big.as_ref());
        assert!(bal.is_all_finite() && d.iter().all(|x| x.is_finite() && *x > 0.0));
    }

    #[test]
    fn rejects_bad_input() {
        let a = Mat::<f64>::zeros(2, 3);
        let b = Mat::<f64>::zeros(2, 1);
        let c = Mat::<f64>::zeros(1, 2);
        assert!(equilibrate(a.as_ref(), b.as_ref(), c.as_ref(), Scope::System).is_err());
        let mut a = Mat::<f64>::zeros(2, 2);
        a[(0, 1)] = f64::NAN;
        assert!(equilibrate(a.as_ref(), b.as_ref(), c.as_ref(), Scope::System).is_err());
        let e = Mat::<f64>::zeros(0, 0);
        let r = equilibrate(
            e.as_ref(),
            Mat::<f64>::zeros(0, 2).as_ref(),
            Mat::<f64>::zeros(1, 0).as_ref(),
            Scope::System,
        )
        .unwrap();
        assert!(r.d.is_empty());
    }
}
