//! Tests of the sign-function Gramian factors against the Schur path
//! (Hammarling, `SB03OD`'s method): Gramians, Hankel singular values,
//! certification and every failure reason.

use super::*;
use crate::linalg::hammarling::lyapunov_factor;
use crate::linalg::schur::blocks::eigenvalues;
use crate::linalg::schur::real_schur;
use rand::rngs::StdRng;
use rand::SeedableRng;
use rand_distr::{Distribution, StandardNormal};

fn randn(rng: &mut StdRng, m: usize, n: usize) -> Mat<f64> {
    Mat::from_fn(m, n, |_, _| StandardNormal.sample(rng))
}

fn mul(a: MatRef<'_, f64>, b: MatRef<'_, f64>) -> Mat<f64> {
    a * b
}

/// Random Hurwitz matrix with max Re λ = −0.3.
fn stable(rng: &mut StdRng, n: usize) -> Mat<f64> {
    let g = randn(rng, n, n);
    let (t, _) = real_schur(g.as_ref(), Par::Seq).unwrap();
    let re = eigenvalues(t.as_ref())
        .iter()
        .map(|e| e.re)
        .fold(f64::NEG_INFINITY, f64::max);
    Mat::from_fn(n, n, |i, j| g[(i, j)] - if i == j { re + 0.3 } else { 0.0 })
}

/// Random orthogonal matrix (Q of a Gaussian matrix).
fn orthogonal(rng: &mut StdRng, n: usize) -> Mat<f64> {
    randn(rng, n, n).qr().compute_Q()
}

/// `Q D Qᵀ` for a block-diagonal `D` given as its dense matrix.
fn similar(rng: &mut StdRng, d: &Mat<f64>) -> Mat<f64> {
    let q = orthogonal(rng, d.nrows());
    mul(mul(q.as_ref(), d.as_ref()).as_ref(), q.transpose())
}

/// Singular values of `Lᵀ R` (Hankel singular values), descending.
fn hsv(l: MatRef<'_, f64>, r: MatRef<'_, f64>) -> Vec<f64> {
    let p = mul(l.transpose(), r);
    if p.nrows() == 0 || p.ncols() == 0 {
        return vec![];
    }
    p.singular_values().unwrap()
}

fn rel(x: &Mat<f64>, y: &Mat<f64>) -> f64 {
    let mut d = x.clone();
    d -= y;
    d.norm_l2() / y.norm_l2().max(f64::MIN_POSITIVE)
}

/// Compares with the Hammarling factors; returns (Gramian error, HSV error).
fn compare(a: &Mat<f64>, b: &Mat<f64>, c: &Mat<f64>) -> (f64, f64, SignInfo) {
    let s = run(a, b, c);
    assert!(s.is_certified(), "{:?}", s.info);
    let lc = lyapunov_factor(a.as_ref(), b.as_ref(), false, Par::Seq).unwrap();
    let ct = c.transpose().to_owned();
    let lo = lyapunov_factor(a.transpose(), ct.as_ref(), false, Par::Seq).unwrap();
    let p = mul(lc.as_ref(), lc.transpose());
    let q = mul(lo.as_ref(), lo.transpose());
    let ps = mul(s.r.as_ref(), s.r.transpose());
    let qs = mul(s.l.as_ref(), s.l.transpose());
    let gram = rel(&ps, &p).max(rel(&qs, &q));
    let (h, hs) = (
        hsv(lo.as_ref(), lc.as_ref()),
        hsv(s.l.as_ref(), s.r.as_ref()),
    );
    let mut herr = 0.0f64;
    if let Some(&top) = h.first() {
        for (i, &v) in h.iter().enumerate() {
            if v >= 1e-10 * top {
                let w = hs.get(i).copied().unwrap_or(0.0);
                herr = herr.max((w - v).abs() / v);
            }
        }
    }
    (gram, herr, s.info)
}

#[test]
fn inverse_is_an_inverse() {
    let mut rng = StdRng::seed_from_u64(1);
    for n in [1, 3, 70, 150] {
        let a = stable(&mut rng, n);
        let mut inv = Mat::zeros(n, n);
        assert!(Inverter::new(n, Par::Seq).invert(&a, &mut inv, Par::Seq));
        let id = mul(a.as_ref(), inv.as_ref());
        assert!(rel(&id, &Mat::identity(n, n)) < 1e-12);
    }
}

#[test]
fn agrees_with_hammarling_on_random_stable_systems() {
    let mut rng = StdRng::seed_from_u64(7);
    let mut worst = (0.0f64, 0.0f64, 0.0f64);
    for (k, n) in [1usize, 2, 3, 5, 8, 17, 40, 64, 100, 200]
        .into_iter()
        .enumerate()
    {
        let (m, p) = (1 + k % 5, 1 + (k * 3) % 5);
        let a = stable(&mut rng, n);
        let b = randn(&mut rng, n, m);
        let c = randn(&mut rng, p, n);
        let (g, h, info) = compare(&a, &b, &c);
        assert!(g < 1e-10, "n={n}: Gramian error {g:.1e}");
        assert!(h < 1e-8, "n={n}: HSV error {h:.1e}");
        assert!(info.iterations <= 20, "n={n}: {} steps", info.iterations);
        worst = (
            worst.0.max(g),
            worst.1.max(h),
            worst.2.max(info.residual_c.max(info.residual_o)),
        );
    }
    eprintln!(
        "worst Gramian error {:.1e}, HSV error {:.1e}, residual {:.1e}",
        worst.0, worst.1, worst.2
    );
}

#[test]
fn agrees_with_hammarling_on_a_non_normal_matrix() {
    // A Jordan block of order 30 at −1 (defective: departure from normality
    // ‖N‖_F = √29), rotated to a full matrix, and an upper triangular matrix
    // with graded diagonal and a full strictly upper part.
    let mut rng = StdRng::seed_from_u64(11);
    let n = 30;
    let j = Mat::from_fn(n, n, |i, j| {
        if i == j {
            -1.0
        } else if j == i + 1 {
            1.0
        } else {
            0.0
        }
    });
    let t = Mat::from_fn(n, n, |i, j| match i.cmp(&j) {
        std::cmp::Ordering::Equal => -(1.0 + 0.5 * i as f64),
        std::cmp::Ordering::Less => 0.5,
        std::cmp::Ordering::Greater => 0.0,
    });
    for d in [j, t] {
        let a = similar(&mut rng, &d);
        let b = randn(&mut rng, n, 2);
        let c = randn(&mut rng, 3, n);
        let (g, h, info) = compare(&a, &b, &c);
        eprintln!("non-normal: Gramian error {g:.1e}, HSV error {h:.1e}, {info:?}");
        assert!(g < 1e-9 && h < 1e-8, "{g:.1e} {h:.1e}");
    }
}

#[test]
fn low_rank_factors_are_compressed() {
    // Well-separated spectrum: the Gramians have fast-decaying eigenvalues, so
    // the factors stay far below n columns.
    let mut rng = StdRng::seed_from_u64(5);
    let n = 150;
    let d = Mat::from_fn(n, n, |i, j| if i == j { -(1.0 + i as f64) } else { 0.0 });
    let a = similar(&mut rng, &d);
    let b = randn(&mut rng, n, 1);
    let c = randn(&mut rng, 1, n);
    let (g, _, info) = compare(&a, &b, &c);
    assert!(g < 1e-10, "{g:.1e}");
    let s = gramian_factors_sign(
        a.as_ref(),
        b.as_ref(),
        c.as_ref(),
        Par::Seq,
        &SignOptions::default(),
    )
    .unwrap();
    assert!(s.is_certified(), "{:?}", s.info);
    assert!(s.r.ncols() < n / 2 && s.l.ncols() < n / 2, "{info:?}");
    // Orthogonal columns.
    let g = mul(s.r.transpose(), s.r.as_ref());
    for i in 0..g.nrows() {
        for j in 0..i {
            assert!(g[(i, j)].abs() <= 1e-12 * g[(0, 0)]);
        }
    }
}

/// The defaults without the rank limit (the accuracy is tested at every rank;
/// `rank_limit_is_reported` tests the limit).
fn any_rank() -> SignOptions {
    SignOptions {
        max_rank_ratio: f64::INFINITY,
        ..SignOptions::default()
    }
}

fn run(a: &Mat<f64>, b: &Mat<f64>, c: &Mat<f64>) -> SignFactors {
    gramian_factors_sign(a.as_ref(), b.as_ref(), c.as_ref(), Par::Seq, &any_rank()).unwrap()
}

#[test]
fn rank_limit_is_reported() {
    let mut rng = StdRng::seed_from_u64(13);
    let n = 40;
    let a = stable(&mut rng, n);
    let b = randn(&mut rng, n, 2);
    let c = randn(&mut rng, 2, n);
    let opts = SignOptions::default();
    let s = gramian_factors_sign(a.as_ref(), b.as_ref(), c.as_ref(), Par::Seq, &opts).unwrap();
    assert!(
        matches!(s.info.failure, Some(SignFailure::RankLimit { rank, .. }) if rank > n / 2),
        "{:?}",
        s.info
    );
    assert!(s.certified().unwrap_err().to_string().contains("rank"));
}

/// `diag(head, −1, −2, …)` rotated by a random orthogonal matrix.
fn with_head(rng: &mut StdRng, head: &[[f64; 2]; 2], size: usize, n: usize) -> Mat<f64> {
    let d = Mat::from_fn(n, n, |i, j| {
        if i < size && j < size {
            head[i][j]
        } else if i == j {
            -((i + 1 - size) as f64)
        } else {
            0.0
        }
    });
    similar(rng, &d)
}

#[test]
fn eigenvalue_near_the_axis_falls_back() {
    let mut rng = StdRng::seed_from_u64(3);
    let n = 12;
    let b = randn(&mut rng, n, 2);
    let c = randn(&mut rng, 2, n);
    // a real eigenvalue at −1e-10
    let a = with_head(&mut rng, &[[-1e-10, 0.0], [0.0, 0.0]], 1, n);
    let s = run(&a, &b, &c);
    assert!(
        matches!(
            s.info.failure,
            Some(SignFailure::IllConditioned { step: 0, .. })
        ),
        "{:?}",
        s.info
    );
    assert!(s.clone().certified().is_err());
    // a Jordan block at the axis (eigenvalue 0, defective)
    let a = with_head(&mut rng, &[[0.0, 1.0], [0.0, 0.0]], 2, n);
    assert!(matches!(
        run(&a, &b, &c).info.failure,
        Some(SignFailure::IllConditioned { .. })
    ));
    // a Jordan block just left of the axis
    let a = with_head(&mut rng, &[[-1e-9, 1.0], [0.0, -1e-9]], 2, n);
    assert!(matches!(
        run(&a, &b, &c).info.failure,
        Some(SignFailure::IllConditioned { .. })
    ));
    // a lightly damped pair −1e-9 ± i: every iterate is well conditioned
    // (A₁ ≈ −1e-9·I on that pair, rescaled by the next c_k); certified after
    // many steps (28). The equation's condition number is at least
    // 2‖A‖‖P‖/‖BBᵀ‖ ≈ 1e9, so both paths carry errors near 1e9·ε: they agree to
    // about 1e-6 (not to the 1e-8 of the well-conditioned cases; open, see the
    // report of issue 14).
    let a = with_head(&mut rng, &[[-1e-9, 1.0], [-1.0, -1e-9]], 2, n);
    let (g, h, info) = compare(&a, &b, &c);
    eprintln!("lightly damped: Gramian error {g:.1e}, HSV error {h:.1e}, {info:?}");
    assert!(g < 1e-5 && h < 1e-5, "{g:.1e} {h:.1e}");
}

#[test]
fn unstable_matrix_is_not_certified() {
    let mut rng = StdRng::seed_from_u64(4);
    let n = 10;
    let b = randn(&mut rng, n, 1);
    let c = randn(&mut rng, 1, n);
    let a = with_head(&mut rng, &[[0.5, 0.0], [0.0, -2.0]], 2, n);
    let s = run(&a, &b, &c);
    assert!(
        matches!(s.info.failure, Some(SignFailure::WrongSign { .. })),
        "{:?}",
        s.info
    );
    let msg = s.certified().unwrap_err().to_string();
    assert!(msg.contains("not Hurwitz"), "{msg}");
}

#[test]
fn iteration_limit_is_reported() {
    let mut rng = StdRng::seed_from_u64(8);
    let n = 20;
    let a = stable(&mut rng, n);
    let b = randn(&mut rng, n, 1);
    let c = randn(&mut rng, 1, n);
    let opts = SignOptions {
        max_iter: 1,
        ..any_rank()
    };
    let s = gramian_factors_sign(a.as_ref(), b.as_ref(), c.as_ref(), Par::Seq, &opts).unwrap();
    assert!(matches!(
        s.info.failure,
        Some(SignFailure::IterationLimit { steps: 1, .. })
    ));
    assert!(s.info.residual_c.is_nan());
}

#[test]
fn empty_dimensions() {
    let mut rng = StdRng::seed_from_u64(9);
    let s = run(&Mat::zeros(0, 0), &Mat::zeros(0, 2), &Mat::zeros(3, 0));
    assert!(s.is_certified());
    assert_eq!((s.r.nrows(), s.l.nrows()), (0, 0));
    let n = 6;
    let a = stable(&mut rng, n);
    // m = 0 and p = 0: zero Gramians, zero-column factors
    let s = run(&a, &Mat::zeros(n, 0), &Mat::zeros(0, n));
    assert!(s.is_certified(), "{:?}", s.info);
    assert_eq!((s.r.shape(), s.l.shape()), ((n, 0), (n, 0)));
    assert_eq!((s.info.residual_c, s.info.residual_o), (0.0, 0.0));
    // B = 0 with m > 0
    let c = randn(&mut rng, 2, n);
    let s = run(&a, &Mat::zeros(n, 3), &c);
    assert!(s.is_certified());
    assert_eq!(s.r.ncols(), 0);
    assert!(s.l.ncols() > 0);
    // more inputs than states
    let (g, h, _) = compare(&a, &randn(&mut rng, n, 9), &c);
    assert!(g < 1e-10 && h < 1e-8, "{g:.1e} {h:.1e}");
}

#[test]
fn bad_input_is_an_error() {
    let a = Mat::<f64>::from_fn(3, 3, |i, j| if i == j { -1.0 } else { 0.0 });
    let b = Mat::<f64>::zeros(3, 1);
    let c = Mat::<f64>::zeros(1, 3);
    let opts = SignOptions::default();
    let nonsquare = Mat::<f64>::zeros(3, 2);
    assert!(matches!(
        gramian_factors_sign(nonsquare.as_ref(), b.as_ref(), c.as_ref(), Par::Seq, &opts),
        Err(GramianError::InvalidInput(_))
    ));
    let bad_b = Mat::<f64>::zeros(2, 1);
    assert!(matches!(
        gramian_factors_sign(a.as_ref(), bad_b.as_ref(), c.as_ref(), Par::Seq, &opts),
        Err(GramianError::InvalidInput(_))
    ));
    let mut nan = a.clone();
    nan[(1, 2)] = f64::NAN;
    let e = gramian_factors_sign(nan.as_ref(), b.as_ref(), c.as_ref(), Par::Seq, &opts);
    assert!(matches!(e, Err(GramianError::InvalidInput(ref m)) if m.contains("(1, 2)")));
}

#[test]
fn factored_residual_matches_the_dense_one() {
    let mut rng = StdRng::seed_from_u64(12);
    let n = 40;
    let a = stable(&mut rng, n);
    let z = randn(&mut rng, n, 5);
    let f = randn(&mut rng, n, 2);
    // dense: ‖A Z Zᵀ + Z Zᵀ Aᵀ + F Fᵀ‖_F / (2‖A‖_F‖ZZᵀ‖_F + ‖FFᵀ‖_F)
    let x = mul(z.as_ref(), z.transpose());
    let mut res = mul(a.as_ref(), x.as_ref());
    res += mul(x.as_ref(), a.transpose());
    res += mul(f.as_ref(), f.transpose());
    let ff = mul(f.as_ref(), f.transpose());
    let dense = res.norm_l2() / (2.0 * a.norm_l2() * x.norm_l2() + ff.norm_l2());
    let factored = lyapunov_residual(a.as_ref(), z.as_ref(), f.as_ref(), Par::Seq);
    assert!(
        (dense - factored).abs() <= 1e-12 * dense,
        "{dense} {factored}"
    );
    // 2k + m ≥ n: the dense branch
    let z = randn(&mut rng, n, 25);
    let x = mul(z.as_ref(), z.transpose());
    let mut res = mul(a.as_ref(), x.as_ref());
    res += mul(x.as_ref(), a.transpose());
    res += mul(f.as_ref(), f.transpose());
    let dense = res.norm_l2() / (2.0 * a.norm_l2() * x.norm_l2() + ff.norm_l2());
    let factored = lyapunov_residual(a.as_ref(), z.as_ref(), f.as_ref(), Par::Seq);
    assert!(
        (dense - factored).abs() <= 1e-12 * dense,
        "{dense} {factored}"
    );
}

#[test]
fn neumann_last_step_matches_the_inverse() {
    // A = −I + E with ‖E‖_F = 1e-6: the series step equals [Z, A⁻¹ Z] / √2.
    let mut rng = StdRng::seed_from_u64(21);
    let n = 60;
    let g = randn(&mut rng, n, n);
    let scale = 1e-6 / g.norm_l2();
    let a = Mat::from_fn(n, n, |i, j| {
        scale * g[(i, j)] - if i == j { 1.0 } else { 0.0 }
    });
    let z = randn(&mut rng, n, 3);
    let norms = IterateNorms::of(&a);
    assert!((norms.shift_norm() - 1e-6).abs() < 1e-15);
    // Not the last step and not at rounding level after it: the inverse.
    assert_eq!(neumann_terms(&norms, false, 1e-30, n, 6), None);
    let terms = neumann_terms(&norms, true, 0.0, n, 6).unwrap();
    assert_eq!(terms, 2); // e³ / (1 − e) ≤ ε < e² / (1 − e)
                          // Too many factor columns: the inverse is cheaper.
    assert_eq!(neumann_terms(&norms, true, 0.0, n, n), None);
    let mut inv = Mat::zeros(n, n);
    assert!(Inverter::new(n, Par::Seq).invert(&a, &mut inv, Par::Seq));
    let s = std::f64::consts::FRAC_1_SQRT_2;
    let e = Mat::from_fn(n, n, |i, j| a[(i, j)] + if i == j { 1.0 } else { 0.0 });
    let w = neumann_extend(&z, e.as_ref(), terms, s, Par::Seq);
    let iz = mul(inv.as_ref(), z.as_ref());
    let reference = Mat::from_fn(n, 6, |i, j| {
        s * if j < 3 { z[(i, j)] } else { iz[(i, j - 3)] }
    });
    assert!(rel(&w, &reference) < 1e-15, "{:.1e}", rel(&w, &reference));
    // The distance of an iterate near −I is computed without cancellation.
    let (d, exact) = (norms.distance * norms.frobenius, e.norm_l2());
    assert!((d - exact).abs() <= 1e-14 * exact, "{d:e} vs {exact:e}");
}

#[test]
fn last_step_by_the_series_keeps_the_accuracy() {
    // Random stable systems large enough that the series is cheaper: the
    // iteration stops after a series step (the distance is its bound, far
    // below what a computed iterate can show) and the Gramians agree with
    // Hammarling's.
    let mut rng = StdRng::seed_from_u64(23);
    let n = 120;
    let a = stable(&mut rng, n);
    let b = randn(&mut rng, n, 2);
    let c = randn(&mut rng, 2, n);
    let (g, h, info) = compare(&a, &b, &c);
    assert!(info.distance < 1e-17, "{info:?}");
    assert!(g < 1e-10 && h < 1e-8, "{g:.1e} {h:.1e}");
}
