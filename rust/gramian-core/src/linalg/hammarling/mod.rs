//! Hammarling's method: the Cholesky factor of a Lyapunov / Stein solution,
//! computed directly (the solution `X` itself is never formed).
//!
//! * controllability: `A X + X Aᵀ + B Bᵀ = 0` (continuous, `A` Hurwitz) or
//!   `A X Aᵀ − X + B Bᵀ = 0` (discrete, spectral radius < 1);
//! * observability: `Aᵀ X + X A + Cᵀ C = 0` or `Aᵀ X A − X + Cᵀ C = 0`.
//!
//! All functions return the lower triangular `L` with `X = L Lᵀ` and `diag(L) ≥ 0`.
//!
//! Method: with the real Schur form `A = Z T Zᵀ` the equation becomes triangular.
//! The observability equation is `Tᵀ Y + Y T + C̃ᵀ C̃ = 0` with `C̃ = C Z`,
//! `X = Z Y Zᵀ`. The controllability equation is brought to the same form by the
//! flip `P` (reversal of indices): `S = P Tᵀ P` is again upper quasi-triangular and
//! `W = P Zᵀ X Z P` solves `Sᵀ W + W S + C̃ᵀ C̃ = 0` with `C̃ = (Zᵀ B)ᵀ P`. The block
//! Hammarling recursion (module `recursion`) gives an upper triangular `U` with
//! `Y = Uᵀ U` (resp. `W = Uᵀ U`); then `X = (U V)ᵀ (U V)` with `V = Zᵀ`
//! (resp. `V = P Zᵀ`), and a QR factorization `U V = Q R` gives `L = Rᵀ`
//! (rows of `R` negated where needed so that `diag(L) ≥ 0`).
//!
//! | here | SLICOT |
//! | --- | --- |
//! | [`lyapunov_factor`] | `SB03OD` (`FACT = 'N'`, `TRANS = 'T'`) |
//! | [`lyapunov_factor_with_rcond`] | `SB03OD` + the `sep` estimate of `SB03QD` (from the eigenvalues) |
//! | [`lyapunov_factor_schur`] | `SB03OD` (`FACT = 'F'`, `TRANS = 'T'`) |
//! | [`lyapunov_factor_schur_transposed`] | `SB03OD` (`FACT = 'F'`, `TRANS = 'N'`) |
//! | recursion on the Schur form | `SB03OT` (block variant, Kressner 2008) |
//!
//! SLICOT returns an upper triangular `U` (`X = U Uᵀ` resp. `X = Uᵀ U`); here the
//! factor is always lower triangular, `X = L Lᵀ`, and SLICOT's `scale` is always 1.

mod householder;
mod recursion;
mod step;
mod sylvester;

use crate::error::{require_shape, require_square, GramianError, Result};
use crate::linalg::schur::blocks::{blocks, eigenvalues, is_quasi_triangular};
use crate::linalg::schur::real_schur;
use crate::linalg::sylvester::scaling::{exponent, scale_by_exponent};
use crate::linalg::sylvester::separation::{self, Kind};
use crate::linalg::sylvester::Solved;
use faer::linalg::matmul::matmul;
use faer::linalg::matmul::triangular::{matmul as tri_matmul, BlockStructure};
use faer::{c64, Accum, Mat, MatRef, Par};
use householder::Reflectors;

/// Column-block size of the block Hammarling recursion.
const BLOCK: usize = 64;

/// Lower triangular `L`, `X = L Lᵀ`, for `A X + X Aᵀ + B Bᵀ = 0` (continuous, `A`
/// Hurwitz) or `A X Aᵀ − X + B Bᵀ = 0` (discrete, spectral radius of `A` < 1).
///
/// `a` is n×n, `b` n×m with any m ≥ 0 (`m = 0` or `B = 0` gives `L = 0`). An unstable
/// `A` gives [`GramianError::NotStable`].
pub fn lyapunov_factor(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    discrete: bool,
    par: Par,
) -> Result<Mat<f64>> {
    Ok(lyapunov_factor_with_rcond(a, b, discrete, par)?.x)
}

/// [`lyapunov_factor`] together with the reciprocal condition estimate of the
/// equation ([`Solved::rcond`]: the smallest `|λᵢ + λⱼ|`, resp. `|1 − λᵢ λ̄ⱼ|`,
/// over the eigenvalues of `A`, relative to `‖A‖_F`, resp. `max(1, ‖A‖_F²)`).
/// A tiny value means that `X` (and so `L`) is very sensitive to the data: `A`
/// is nearly unstable.
pub fn lyapunov_factor_with_rcond(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    discrete: bool,
    par: Par,
) -> Result<Solved<f64>> {
    let n = require_square(a, "a")?;
    require_shape(b, n, b.ncols(), "b")?;
    require_finite(a, "a")?;
    let (t, z) = real_schur(a, par)?;
    // `real_schur` returns standardized 2×2 blocks (equal diagonal, off-diagonal
    // entries of opposite signs), which `check_schur` accepts as complex pairs
    // whatever their size: its "split it" error cannot come from here.
    let x = lyapunov_factor_schur(t.as_ref(), z.as_ref(), b, discrete, par)?;
    let kind = if discrete {
        Kind::Discrete
    } else {
        Kind::Continuous
    };
    let rcond = separation::estimate(t.as_ref(), t.as_ref(), kind).map_or(1.0, |s| s.rcond());
    Ok(Solved { x, rcond })
}

/// Same as [`lyapunov_factor`], given the real Schur form `A = Z T Zᵀ` (`T`
/// quasi-upper-triangular with 2×2 blocks for complex pairs only, `Z` orthogonal).
pub fn lyapunov_factor_schur(
    t: MatRef<'_, f64>,
    z: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    discrete: bool,
    par: Par,
) -> Result<Mat<f64>> {
    let n = check_schur(t, z, discrete)?;
    require_shape(b, n, b.ncols(), "b")?;
    require_finite(b, "b")?;
    // S = P Tᵀ P, C̃ = (Zᵀ B)ᵀ P, Zᵀ-side of the back transformation: P Zᵀ.
    let s = Mat::from_fn(n, n, |i, j| t[(n - 1 - j, n - 1 - i)]);
    let mut ztb = Mat::zeros(n, b.ncols());
    matmul(ztb.as_mut(), Accum::Replace, z.transpose(), b, 1.0, par);
    let c = Mat::from_fn(b.ncols(), n, |i, j| ztb[(n - 1 - j, i)]);
    let pzt = Mat::from_fn(n, n, |i, j| z[(j, n - 1 - i)]);
    factor_from_triangular(s.as_ref(), c, pzt.as_ref(), discrete, par)
}

/// Observability factor: lower triangular `L`, `X = L Lᵀ`, for `Aᵀ X + X A + Cᵀ C = 0`
/// (continuous) or `Aᵀ X A − X + Cᵀ C = 0` (discrete), given the real Schur form
/// `A = Z T Zᵀ`; `c` is p×n with any p ≥ 0.
pub fn lyapunov_factor_schur_transposed(
    t: MatRef<'_, f64>,
    z: MatRef<'_, f64>,
    c: MatRef<'_, f64>,
    discrete: bool,
    par: Par,
) -> Result<Mat<f64>> {
    let n = check_schur(t, z, discrete)?;
    require_shape(c, c.nrows(), n, "c")?;
    require_finite(c, "c")?;
    let mut cz = Mat::zeros(c.nrows(), n);
    matmul(cz.as_mut(), Accum::Replace, c, z, 1.0, par);
    factor_from_triangular(
        t.to_owned().as_ref(),
        cz,
        z.transpose().to_owned().as_ref(),
        discrete,
        par,
    )
}

/// Square-root factors of both Gramians in the Schur basis of `A = Z T Zᵀ`:
/// `(Rc, Ro)` with `P = (Z Rc)(Z Rc)ᵀ` and `Q = (Z Ro)(Z Ro)ᵀ` (`P`, `Q` the
/// controllability and observability Gramians of `(A, B, C)`, continuous or
/// discrete). With the notation of the module documentation `Ro = Uᵀ` and
/// `Rc = P Uᵀ`; they are not brought to triangular form in the original basis
/// (no product with `Z`, no QR): balancing needs only `Roᵀ Rc` and products
/// with a few columns.
pub fn gramian_factors_schur(
    t: MatRef<'_, f64>,
    z: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    c: MatRef<'_, f64>,
    discrete: bool,
    par: Par,
) -> Result<(Mat<f64>, Mat<f64>)> {
    let n = check_schur(t, z, discrete)?;
    require_shape(b, n, b.ncols(), "b")?;
    require_shape(c, c.nrows(), n, "c")?;
    require_finite(b, "b")?;
    require_finite(c, "c")?;
    // The two recursions are independent: run them as two tasks of rayon's pool
    // (one after the other on a single thread).
    let (uc, uo) = rayon::join(
        || {
            let s = Mat::from_fn(n, n, |i, j| t[(n - 1 - j, n - 1 - i)]);
            let mut ztb = Mat::zeros(n, b.ncols());
            matmul(ztb.as_mut(), Accum::Replace, z.transpose(), b, 1.0, par);
            let ct = Mat::from_fn(b.ncols(), n, |i, j| ztb[(n - 1 - j, i)]);
            triangular_factor(s.as_ref(), ct, discrete, par)
        },
        || {
            let mut cz = Mat::zeros(c.nrows(), n);
            matmul(cz.as_mut(), Accum::Replace, c, z, 1.0, par);
            triangular_factor(t, cz, discrete, par)
        },
    );
    let ((uc, ec), (uo, eo)) = (uc?, uo?);
    let mut rc = Mat::from_fn(n, n, |i, j| uc[(j, n - 1 - i)]);
    let mut ro = uo.transpose().to_owned();
    scale_by_exponent(rc.as_mut(), ec);
    scale_by_exponent(ro.as_mut(), eo);
    Ok((rc, ro))
}

/// Upper triangular `U'` and an exponent `e` with `U = 2^e U'`, `W = UᵀU` solving
/// `Sᵀ W + W S + CᵀC = 0` (or the Stein analogue), `S` upper quasi-triangular.
///
/// The recursion runs on `αS` (continuous only) and `βC`, `α = 4^k`, `β = 2^j`
/// powers of two that bring the data near 1 when it lies outside `[2⁻¹⁰⁰, 2¹⁰⁰]`
/// (see [`crate::linalg::sylvester::scaling`]): then `W' = (β²/α) W`, so
/// `U = (√α/β) U'` exactly. This keeps, e.g., the 2×2 steps' discriminants and
/// `C`'s squares in range for `A ≈ 1e±160`.
fn triangular_factor(
    s: MatRef<'_, f64>,
    c: Mat<f64>,
    discrete: bool,
    par: Par,
) -> Result<(Mat<f64>, i32)> {
    let n = s.nrows();
    if n == 0 || c.nrows() == 0 {
        return Ok((Mat::zeros(n, n), 0));
    }
    let mut c = c;
    let eb = exponent(c.norm_max());
    scale_by_exponent(c.as_mut(), eb);
    let ea = if discrete {
        0
    } else {
        let e = exponent(s.norm_max());
        e - e.rem_euclid(2)
    };
    let scaled = (ea != 0).then(|| {
        let mut m = s.to_owned();
        scale_by_exponent(m.as_mut(), ea);
        m
    });
    let s = scaled.as_ref().map_or(s, |m| m.as_ref());
    // More rows than columns: compress C to its n×n triangular factor first.
    let r = if c.nrows() > n {
        Reflectors::factor(c.as_mut(), par);
        c.as_ref().subrows(0, n).to_owned()
    } else {
        c
    };
    let u = recursion::factor(s, r, discrete, BLOCK, false, par)?.u;
    Ok((u, ea / 2 - eb))
}

/// `L` from `Sᵀ W + W S + CᵀC = 0` (or the Stein analogue) and `X = Vᵀ W V`:
/// `W = UᵀU` by the recursion, then `(U V)ᵀ(U V) = Rᵀ R` by QR.
fn factor_from_triangular(
    s: MatRef<'_, f64>,
    c: Mat<f64>,
    v: MatRef<'_, f64>,
    discrete: bool,
    par: Par,
) -> Result<Mat<f64>> {
    let n = s.nrows();
    if n == 0 || c.nrows() == 0 {
        return Ok(Mat::zeros(n, n));
    }
    let (u, e) = triangular_factor(s, c, discrete, par)?;
    let mut uv = Mat::zeros(n, n);
    tri_matmul(
        uv.as_mut(),
        BlockStructure::Rectangular,
        Accum::Replace,
        &u,
        BlockStructure::TriangularUpper,
        v,
        BlockStructure::Rectangular,
        1.0,
        par,
    );
    Reflectors::factor(uv.as_mut(), par);
    let mut l = Mat::from_fn(n, n, |i, j| {
        let sign = if uv[(j, j)] < 0.0 { -1.0 } else { 1.0 };
        if i >= j {
            sign * uv[(j, i)]
        } else {
            0.0
        }
    });
    scale_by_exponent(l.as_mut(), e);
    Ok(l)
}

/// Validates a Schur form (`t`, `z` both n×n and finite, `t` quasi-triangular
/// with 2×2 blocks holding complex pairs) and the stability of `t`; returns n.
fn check_schur(t: MatRef<'_, f64>, z: MatRef<'_, f64>, discrete: bool) -> Result<usize> {
    let n = require_square(t, "t")?;
    require_shape(z, n, n, "z")?;
    require_finite(t, "t")?;
    require_finite(z, "z")?;
    if !is_quasi_triangular(t) {
        return Err(GramianError::InvalidInput(
            "t must be quasi-upper-triangular (real Schur form)".into(),
        ));
    }
    for bl in blocks(t) {
        let k = bl.start;
        if bl.size == 2 && !has_complex_pair(t.submatrix(k, k, 2, 2)) {
            return Err(GramianError::InvalidInput(format!(
                "t has a 2x2 diagonal block at {k} with real eigenvalues; split it (standardize the Schur form)"
            )));
        }
    }
    for ev in eigenvalues(t) {
        check_stable(ev, discrete)?;
    }
    Ok(n)
}

/// True if the 2×2 block `b` has non-real eigenvalues, whatever the size of its
/// entries: a block in standard form (equal diagonal, off-diagonal entries of
/// opposite signs, what [`real_schur`] returns) by its signs alone, any other one
/// by its discriminant after scaling the block to entries of at most 1 (the
/// plain discriminant under- or overflows beyond `1e±154`).
fn has_complex_pair(b: MatRef<'_, f64>) -> bool {
    let (p, q, r, s) = (b[(0, 0)], b[(0, 1)], b[(1, 0)], b[(1, 1)]);
    if p == s {
        return q != 0.0 && r != 0.0 && (q < 0.0) != (r < 0.0);
    }
    let m = p.abs().max(q.abs()).max(r.abs()).max(s.abs());
    let (p, q, r, s) = (p / m, q / m, r / m, s / m);
    let half = 0.5 * (p - s);
    half * half + q * r < 0.0
}

fn check_stable(ev: c64, discrete: bool) -> Result<()> {
    let fmt = if ev.im >= 0.0 {
        format!("{}+{}j", ev.re, ev.im)
    } else {
        format!("{}-{}j", ev.re, -ev.im)
    };
    if discrete {
        let modulus = ev.re.hypot(ev.im);
        if modulus >= 1.0 {
            return Err(GramianError::NotStable(format!(
                "A is not stable (eigenvalue {fmt} has modulus {modulus} >= 1); lyapunov_factor (discrete) needs spectral radius < 1"
            )));
        }
    } else if ev.re >= 0.0 {
        return Err(GramianError::NotStable(format!(
            "A is not stable (eigenvalue {fmt} has nonnegative real part); lyapunov_factor needs a Hurwitz A"
        )));
    }
    Ok(())
}

/// Fails with [`GramianError::InvalidInput`] naming the first non-finite entry of `x`.
pub(crate) fn require_finite(x: MatRef<'_, f64>, name: &str) -> Result<()> {
    for j in 0..x.ncols() {
        for i in 0..x.nrows() {
            if !x[(i, j)].is_finite() {
                return Err(GramianError::InvalidInput(format!(
                    "{name} contains a non-finite entry at ({i}, {j})"
                )));
            }
        }
    }
    Ok(())
}
