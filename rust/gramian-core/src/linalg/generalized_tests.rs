//! Tests of the generalized Stein / Lyapunov solvers against a dense Kronecker
//! solve (`vec(X)` of order n², small n only), the ordinary solvers (every
//! `Nᵢ = 0`) and the existence check.

use super::*;
use crate::linalg::lyapunov::solve_discrete_lyapunov_real;
use faer::linalg::solvers::Solve;
use rand::rngs::StdRng;
use rand::SeedableRng;
use rand_distr::{Distribution, StandardNormal};

fn randn(rng: &mut StdRng, m: usize, n: usize) -> Mat<f64> {
    Mat::from_fn(m, n, |_, _| StandardNormal.sample(rng))
}

fn scaled(m: &Mat<f64>, s: f64) -> Mat<f64> {
    Mat::from_fn(m.nrows(), m.ncols(), |i, j| s * m[(i, j)])
}

/// The Kronecker matrix of `X ↦ Σ Mⱼ X Mⱼᵀ` on column-major `vec(X)`:
/// `vec(M X Mᵀ) = (M ⊗ M) vec(X)`.
fn kron_sum(ms: &[&Mat<f64>]) -> Mat<f64> {
    let n = ms[0].nrows();
    Mat::from_fn(n * n, n * n, |r, c| {
        let (i, j) = (r % n, r / n);
        let (k, l) = (c % n, c / n);
        ms.iter().map(|m| m[(i, k)] * m[(j, l)]).sum()
    })
}

/// Dense solve of `Σ Mⱼ X Mⱼᵀ + s X + Q = 0` with `ms` including `A` (Stein, s = −1).
fn kron_stein(a: &Mat<f64>, n: &[Mat<f64>], q: &Mat<f64>) -> Mat<f64> {
    let k = a.nrows();
    let mut ms: Vec<&Mat<f64>> = vec![a];
    ms.extend(n.iter());
    let mut g = kron_sum(&ms);
    for i in 0..k * k {
        g[(i, i)] -= 1.0;
    }
    let rhs = Mat::from_fn(k * k, 1, |r, _| -q[(r % k, r / k)]);
    let v = g.partial_piv_lu().solve(&rhs);
    Mat::from_fn(k, k, |i, j| v[(i + k * j, 0)])
}

/// Dense solve of `A X + X Aᵀ + Σ N X Nᵀ + Q = 0`.
fn kron_lyap(a: &Mat<f64>, n: &[Mat<f64>], q: &Mat<f64>) -> Mat<f64> {
    let k = a.nrows();
    let refs: Vec<&Mat<f64>> = n.iter().collect();
    let mut g = kron_sum(&refs);
    let eye = Mat::<f64>::identity(k, k);
    // vec(A X) = (I ⊗ A) vec X, vec(X Aᵀ) = (A ⊗ I) vec X (column-major)
    for r in 0..k * k {
        for c in 0..k * k {
            let (i, j, p, l) = (r % k, r / k, c % k, c / k);
            g[(r, c)] += eye[(j, l)] * a[(i, p)] + a[(j, l)] * eye[(i, p)];
        }
    }
    let rhs = Mat::from_fn(k * k, 1, |r, _| -q[(r % k, r / k)]);
    let v = g.partial_piv_lu().solve(&rhs);
    Mat::from_fn(k, k, |i, j| v[(i + k * j, 0)])
}

fn rel(x: &Mat<f64>, y: &Mat<f64>) -> f64 {
    (x - y).norm_l2() / y.norm_l2()
}

fn case(
    rng: &mut StdRng,
    k: usize,
    l: usize,
    sa: f64,
    sn: f64,
) -> (Mat<f64>, Vec<Mat<f64>>, Mat<f64>) {
    let a = scaled(&randn(rng, k, k), sa / (k as f64).sqrt());
    let n: Vec<Mat<f64>> = (0..l)
        .map(|_| scaled(&randn(rng, k, k), sn / (k as f64).sqrt()))
        .collect();
    let b = randn(rng, k, 2);
    let q = &b * b.transpose();
    (a, n, q)
}

#[test]
fn stein_matches_kronecker_solve() {
    let mut rng = StdRng::seed_from_u64(12);
    for &(k, l) in &[(1, 1), (3, 2), (6, 1), (9, 3)] {
        let (a, n, q) = case(&mut rng, k, l, 0.5, 0.3);
        let refs: Vec<MatRef<'_, f64>> = n.iter().map(|m| m.as_ref()).collect();
        let opts = GeneralizedOptions::default();
        let s =
            solve_generalized_stein(a.as_ref(), &refs, q.as_ref(), false, &opts, Par::Seq).unwrap();
        assert!(s.residual <= 1e-13, "residual {}", s.residual);
        assert!(rel(&s.x, &kron_stein(&a, &n, &q)) < 1e-11);
        // transposed form = plain form of the transposes
        let at = a.transpose().to_owned();
        let nt: Vec<Mat<f64>> = n.iter().map(|m| m.transpose().to_owned()).collect();
        let st =
            solve_generalized_stein(a.as_ref(), &refs, q.as_ref(), true, &opts, Par::Seq).unwrap();
        assert!(rel(&st.x, &kron_stein(&at, &nt, &q)) < 1e-11);
    }
}

#[test]
fn lyapunov_matches_kronecker_solve() {
    let mut rng = StdRng::seed_from_u64(13);
    for &(k, l) in &[(1, 1), (4, 2), (8, 1)] {
        let (mut a, n, q) = case(&mut rng, k, l, 1.0, 0.4);
        for i in 0..k {
            a[(i, i)] -= 3.0;
        }
        let refs: Vec<MatRef<'_, f64>> = n.iter().map(|m| m.as_ref()).collect();
        let opts = GeneralizedOptions::default();
        let s = solve_generalized_lyapunov(a.as_ref(), &refs, q.as_ref(), false, &opts, Par::Seq)
            .unwrap();
        assert!(s.residual <= 1e-13, "residual {}", s.residual);
        assert!(rel(&s.x, &kron_lyap(&a, &n, &q)) < 1e-11);
    }
}

#[test]
fn no_n_terms_is_the_ordinary_stein_equation() {
    let mut rng = StdRng::seed_from_u64(14);
    let (a, _, q) = case(&mut rng, 12, 0, 0.8, 0.0);
    let opts = GeneralizedOptions::default();
    let s = solve_generalized_stein(a.as_ref(), &[], q.as_ref(), false, &opts, Par::Seq).unwrap();
    let x = solve_discrete_lyapunov_real(a.as_ref(), q.as_ref(), Par::Seq)
        .unwrap()
        .x;
    assert_eq!(s.iterations, 1);
    assert_eq!(s.spectral_radius, 0.0);
    assert!(rel(&s.x, &x) < 1e-14);
}

#[test]
fn spectral_radius_estimate_and_refusal() {
    // scalar: L⁻¹Π = n²/(1 − a²) exactly
    let a = Mat::from_fn(1, 1, |_, _| 0.6);
    let n = Mat::from_fn(1, 1, |_, _| 0.7);
    let q = Mat::from_fn(1, 1, |_, _| 1.0);
    let opts = GeneralizedOptions::default();
    let s = solve_generalized_stein(
        a.as_ref(),
        &[n.as_ref()],
        q.as_ref(),
        false,
        &opts,
        Par::Seq,
    )
    .unwrap();
    assert!((s.spectral_radius - 0.49 / 0.64).abs() < 1e-14);
    // the fixed point stops at a relative residual of 1e-13; the error is that
    // over 1 − ρ = 0.23 (linear convergence), relative to X = 6.67
    let exact = 1.0 / (1.0 - 0.36 - 0.49);
    assert!(
        (s.x[(0, 0)] - exact).abs() < 1e-12 * exact / (1.0 - 0.49 / 0.64),
        "{}",
        s.x[(0, 0)] - exact
    );
    // a² + n² > 1 with |a| < 1: A stable, the operator not a contraction
    let n = Mat::from_fn(1, 1, |_, _| 0.9);
    let err = solve_generalized_stein(
        a.as_ref(),
        &[n.as_ref()],
        q.as_ref(),
        false,
        &opts,
        Par::Seq,
    )
    .unwrap_err();
    assert!(
        matches!(err, GramianError::NotStable(ref m) if m.contains("1.265625")),
        "{err}"
    );
    // unstable A
    let a = Mat::from_fn(1, 1, |_, _| 1.5);
    let err = solve_generalized_stein(
        a.as_ref(),
        &[n.as_ref()],
        q.as_ref(),
        false,
        &opts,
        Par::Seq,
    )
    .unwrap_err();
    assert!(matches!(err, GramianError::NotStable(_)));
}

#[test]
fn slow_but_valid_case_converges() {
    // ρ(L⁻¹Π) = 0.98: about 1600 steps, not refused
    let a = Mat::from_fn(2, 2, |i, j| if i == j { 0.5 } else { 0.0 });
    let s = (0.98f64 * 0.75).sqrt();
    let n = Mat::from_fn(2, 2, |i, j| if i == j { s } else { 0.0 });
    let q = Mat::<f64>::identity(2, 2);
    let opts = GeneralizedOptions::default();
    let r = solve_generalized_stein(
        a.as_ref(),
        &[n.as_ref()],
        q.as_ref(),
        false,
        &opts,
        Par::Seq,
    )
    .unwrap();
    assert!((r.spectral_radius - 0.98).abs() < 1e-10);
    let exact = 1.0 / (1.0 - 0.25 - s * s);
    assert!((r.x[(0, 0)] - exact).abs() < 1e-11 * exact);
    assert!(r.iterations > 1000);
}

#[test]
fn bad_input_is_refused() {
    let a = Mat::<f64>::identity(3, 3);
    let q = Mat::<f64>::identity(3, 3);
    let n = Mat::<f64>::zeros(2, 2);
    let opts = GeneralizedOptions::default();
    let e = solve_generalized_stein(
        a.as_ref(),
        &[n.as_ref()],
        q.as_ref(),
        false,
        &opts,
        Par::Seq,
    )
    .unwrap_err();
    assert!(matches!(e, GramianError::InvalidInput(ref m) if m.contains("n_list[0]")));
    let mut qn = q.clone();
    qn[(0, 1)] = f64::NAN;
    let e =
        solve_generalized_stein(a.as_ref(), &[], qn.as_ref(), false, &opts, Par::Seq).unwrap_err();
    assert!(matches!(e, GramianError::InvalidInput(_)));
    let mut qs = q.clone();
    qs[(0, 1)] = 1.0;
    let e =
        solve_generalized_stein(a.as_ref(), &[], qs.as_ref(), false, &opts, Par::Seq).unwrap_err();
    assert!(matches!(e, GramianError::InvalidInput(ref m) if m.contains("symmetric")));
}

#[test]
fn unreachable_tolerance_stalls_with_the_residual() {
    let mut rng = StdRng::seed_from_u64(15);
    let (a, n, q) = case(&mut rng, 10, 2, 0.5, 0.3);
    let refs: Vec<MatRef<'_, f64>> = n.iter().map(|m| m.as_ref()).collect();
    let opts = GeneralizedOptions {
        tol: 1e-30,
        ..Default::default()
    };
    let e =
        solve_generalized_stein(a.as_ref(), &refs, q.as_ref(), false, &opts, Par::Seq).unwrap_err();
    assert!(
        matches!(e, GramianError::NoConvergence(ref m) if m.contains("relative residual")),
        "{e}"
    );
}
