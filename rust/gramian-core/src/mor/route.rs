//! Which Gramian solver the balanced-truncation family uses: a certified
//! level-3 iteration (the matrix sign function [`crate::linalg::sign`] in
//! continuous time, the squared Smith iteration [`crate::linalg::smith`] in
//! discrete time) or one real Schur form and Hammarling's method
//! ([`crate::linalg::hammarling`]), and why.
//!
//! ```text
//! A P + P Aᵀ + B Bᵀ = 0,   Aᵀ Q + Q A + Cᵀ C = 0     (continuous time)
//! A P Aᵀ − P + B Bᵀ = 0,   Aᵀ Q A − Q + Cᵀ C = 0     (discrete time)
//! ```
//!
//! * [`GramianSolver::Schur`]: one real Schur form of `A`, triangular Cholesky
//!   factors by Hammarling's method (continuous and discrete time). Always
//!   accurate; cost ≈ 25 n³ flops dominated by the Schur form.
//! * [`GramianSolver::Sign`]: the level-3 iteration. In continuous time the
//!   dual factored sign iteration (at most [`SIGN_MAX_STEPS`] steps), in
//!   discrete time the squared Smith iteration (rank limit
//!   [`smith_rank_limit`]` · n`: `n/4`, at least `min(n/3, 128)`); low-rank factors `R`, `L` with
//!   `P = R Rᵀ`, `Q = L Lᵀ` (in the basis `Z = I`), accepted only when certified
//!   (see the module documentations of [`crate::linalg::sign`] and
//!   [`crate::linalg::smith`]); an uncertified result is an error, never used.
//! * [`GramianSolver::Auto`]: the level-3 iteration for continuous-time
//!   systems of order `n ≥` [`SIGN_MIN_ORDER`] and discrete-time systems of
//!   order `n ≥` [`SMITH_MIN_ORDER`], falling back to the Schur path whenever it
//!   is not certified (the reason is kept in [`GramianRoute::fallback`]); the
//!   Schur path otherwise, and also when `A` is reducible to diagonal blocks all
//!   smaller than that order (their Schur forms are cheap; the reason is kept too).
//!
//! Compression: for balanced truncation the sign and Smith factors are compressed with
//! [`BT_COMPRESSION`]` · √(n ε)` (relative to the largest singular value of
//! the factor), tighter than the sign module's default, so that the Hankel
//! singular values down to `10⁻¹⁰ σ₁` agree with the Schur path (measured on
//! the benchmark models, see the tests). Singular values of the factors below
//! that level are dropped: the Hankel singular values beyond the factor rank
//! are reported as `0`, and each of them is at most about
//! [`GramianRoute::hsv_floor`] `= 2 τ ‖R‖₂ ‖L‖₂` (first order in the compression).
//!
//! | here | published / software counterpart |
//! | --- | --- |
//! | sign-function balanced truncation | Benner, Quintana-Ortí, Quintana-Ortí 2000; MORLAB `ml_bt` (`lyapdl_sgn`) |
//! | Smith-iteration discrete-time balanced truncation | Benner, Quintana-Ortí, Quintana-Ortí 2002; MORLAB `ml_dt_bt` (`ml_dlyapdl_smith`) |
//! | Schur path | SLICOT `AB09AD` (`SB03OU`) |

use crate::error::Result;
use crate::linalg::hammarling::gramian_factors_schur;
use crate::linalg::schur::decouple::decouple;
use crate::linalg::schur::real_schur;
use crate::linalg::sign::{gramian_factors_sign, SignInfo, SignOptions};
use crate::linalg::smith::{gramian_factors_smith, SmithInfo, SmithOptions};
use faer::{Mat, MatRef, Par};

/// Which Gramian solver to use.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GramianSolver {
    /// Sign function for continuous time with `n ≥` [`SIGN_MIN_ORDER`],
    /// squared Smith for discrete time with `n ≥` [`SMITH_MIN_ORDER`], Schur
    /// path on any failure of their certification, Schur path otherwise.
    Auto,
    /// Always the Schur form and Hammarling's method.
    Schur,
    /// The level-3 iteration: the sign function in continuous time, the
    /// squared Smith iteration in discrete time; an error when it is not
    /// certified.
    Sign,
}

/// The smallest order for which [`GramianSolver::Auto`] tries the sign
/// function. Measured with `benches/bench_bt_route.py --crossover`
/// (`Balancer` by both routes, random stable systems with 4 inputs and
/// outputs, interleaved, best of 5, 2-core AMD EPYC with AVX2, under load):
/// sign / Schur time 2.1 at n = 200, 0.72 at n = 250, 0.47 at n = 300, 0.65 at
/// n = 400; below n ≈ 150 the factor ranks of these systems exceed n/2 (the
/// rank limit of the certification) and the sign route would fall back anyway.
pub const SIGN_MIN_ORDER: usize = 250;

/// Most sign steps the route takes (both [`GramianSolver::Auto`] and
/// [`GramianSolver::Sign`]; the sign module's own default is 50). Each step
/// costs about one LU-based inverse (≈ 2 n³ flops) against ≈ 25 n³ for the Schur
/// path: measured, 6 steps take 0.45× the Schur path's time at n = 800, so the
/// break-even is near 13 steps. A well-separated spectrum needs 6–10 steps;
/// many more mean an eigenvalue close to the imaginary axis (the scaled
/// iteration gains about a factor 2 per step on the relative distance
/// `|Re λ| / |λ|`: 34 steps at 10⁻⁹), where the Schur path is cheaper.
pub const SIGN_MAX_STEPS: usize = 16;

/// The smallest order for which [`GramianSolver::Auto`] tries the squared
/// Smith iteration in discrete time. Measured (`Balancer` by both routes,
/// bilinear transforms of random stable systems as in `benches/bench_smith.py`,
/// best of 5, 2-core AMD EPYC with AVX2, under load): with one input and
/// output (factor ranks ≈ 28) Smith / Schur time 0.53 at n = 120, 0.37 at
/// n = 160, 0.30 at n = 200–300; but below n ≈ 200 most Gramians exceed the
/// rank limit (four inputs and outputs: ranks ≈ 100 for every n ≥ 250), and a
/// refused attempt adds 0.2–0.4 of the Schur time (see below).
pub const SMITH_MIN_ORDER: usize = 200;

/// Rank limit of the squared Smith factors on the balanced-truncation route
/// (both [`GramianSolver::Auto`] and [`GramianSolver::Sign`]), as a fraction of
/// n, for large n; [`smith_rank_limit`] raises it to `min(n/3, `
/// [`SMITH_MIN_RANK_LIMIT`]`)` for small n. The limit is checked after every
/// step's compression ([`crate::linalg::smith`]), so a refused run stops at
/// the first step whose factor exceeds it. Measured (`benches/bench_smith.py`
/// systems, n = 800, AVX2, under load): Smith / Schur time 0.27 at factor
/// ranks ≈ 93, 2.1 at ranks ≈ 355 (the compressions dominate). On the
/// high-rank `disk` system at n = 800 a refused attempt (6 steps, rank 256)
/// costs 0.15 s against 0.79 s for the Schur path (+19 %); with the limit n/3
/// it reached rank 395 before stopping and cost 0.49 s (+72 %).
pub const SMITH_MAX_RANK_RATIO: f64 = 0.25;

/// Floor of the Smith rank limit for small n (capped at n/3): the cost of an
/// accepted run depends on the rank ratio `r/n` (the compressions cost
/// `≈ 40 n r²` per step against `2 n³` for the squaring), and the run's total
/// against the Schur path's stays below 0.75 up to `r ≈ n/3`. Measured with
/// `benches/bench_bt_route.py`'s discrete systems (CPU time, one thread,
/// AVX2, under load), Smith / Schur: 0.42 at n = 400, r = 106 (refused by
/// n/4 = 100 before: the attempt was wasted and `auto` was slower than the
/// Schur path alone); 0.56 at n = 300, r = 103; 0.73 at n = 600, r = 207;
/// 0.82 at n = 400, r = 150; 0.96–1.4 at r/n ≈ 0.48. Gramians of four-port
/// systems have ranks ≈ 100 for every n ≥ 250, so the floor accepts them from
/// n ≈ 300 on, where n/4 refused them up to n ≈ 420.
pub const SMITH_MIN_RANK_LIMIT: usize = 128;

/// The Smith rank limit of the balanced-truncation route as a fraction of n:
/// `max(n/4, min(n/3, 128)) / n` (see [`SMITH_MAX_RANK_RATIO`] and
/// [`SMITH_MIN_RANK_LIMIT`]).
pub fn smith_rank_limit(n: usize) -> f64 {
    if n == 0 {
        return SMITH_MAX_RANK_RATIO;
    }
    let floor = (SMITH_MIN_RANK_LIMIT as f64).min(n as f64 / 3.0);
    SMITH_MAX_RANK_RATIO.max(floor / n as f64)
}

/// Compression tolerance of the sign and Smith factors for balanced truncation, as a
/// multiple of `√(n ε)` (see the module documentation).
pub const BT_COMPRESSION: f64 = 1e-6;

/// The method that produced the Gramian factors.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GramianMethod {
    /// Real Schur form and Hammarling's method.
    Schur,
    /// The certified sign iteration.
    Sign,
    /// The certified squared Smith iteration.
    Smith,
    /// Gramians or factors given by the caller.
    Given,
}

impl GramianMethod {
    /// `"schur"`, `"sign"`, `"smith"` or `"given"`.
    pub fn name(self) -> &'static str {
        match self {
            GramianMethod::Schur => "schur",
            GramianMethod::Sign => "sign",
            GramianMethod::Smith => "smith",
            GramianMethod::Given => "given",
        }
    }
}

/// Which path ran and why.
#[derive(Debug, Clone, PartialEq)]
pub struct GramianRoute {
    /// The method whose factors are used.
    pub method: GramianMethod,
    /// Why the level-3 iteration was tried and not used (its failure message),
    /// when [`GramianSolver::Auto`] fell back to the Schur path.
    pub fallback: Option<String>,
    /// What the sign iteration did, whenever it ran (also when it was not used).
    pub sign: Option<SignInfo>,
    /// What the squared Smith iteration did, whenever it ran.
    pub smith: Option<SmithInfo>,
    /// Upper estimate of a Hankel singular value dropped by the compression of
    /// the sign or Smith factors, `2 τ ‖R‖₂ ‖L‖₂` (0 for the other methods): to first order
    /// in the compression, `‖Lᵀ R − L̂ᵀ R̂‖₂ ≤ ‖L‖ ‖R − R̂‖ + ‖L − L̂‖ ‖R‖`.
    pub hsv_floor: f64,
}

impl GramianRoute {
    /// The route of factors that did not come from a solver here.
    pub fn given() -> Self {
        Self {
            method: GramianMethod::Given,
            fallback: None,
            sign: None,
            smith: None,
            hsv_floor: 0.0,
        }
    }

    fn schur(fallback: Option<String>, sign: Option<SignInfo>, smith: Option<SmithInfo>) -> Self {
        Self {
            method: GramianMethod::Schur,
            fallback,
            sign,
            smith,
            hsv_floor: 0.0,
        }
    }
}

/// Gramian factors `P = (Z Rc)(Z Rc)ᵀ`, `Q = (Z Ro)(Z Ro)ᵀ` in an orthogonal
/// basis `Z`, and the route that produced them.
pub struct RoutedFactors {
    /// The Schur vectors of `A`, or `I` on the sign and Smith routes.
    pub z: Mat<f64>,
    pub rc: Mat<f64>,
    pub ro: Mat<f64>,
    pub route: GramianRoute,
}

/// Gramian factors in an orthogonal basis, `P = (Z Rc)(Z Rc)ᵀ`,
/// `Q = (Z Ro)(Z Ro)ᵀ`, by the route `solver` chooses (see the module
/// documentation); `Z` is the Schur basis of `A` or `I` for the sign and
/// Smith routes.
///
/// Errors: for a forced level-3 solve that is not certified, the error of
/// [`crate::linalg::sign::SignFactors::certified`] or
/// [`crate::linalg::smith::SmithFactors::certified`]; the Schur path's errors
/// (`NotStable` for an unstable `A`).
pub fn gramian_factors(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    c: MatRef<'_, f64>,
    discrete: bool,
    solver: GramianSolver,
    par: Par,
) -> Result<RoutedFactors> {
    let n = a.nrows();
    let min_order = if discrete {
        SMITH_MIN_ORDER
    } else {
        SIGN_MIN_ORDER
    };
    let mut fallback = None;
    let try_fast = match solver {
        GramianSolver::Schur => false,
        GramianSolver::Sign => true,
        GramianSolver::Auto if n < min_order => false,
        GramianSolver::Auto => match largest_decoupled_block(a) {
            Some(k) if k < min_order => {
                fallback = Some(format!(
                    "A decouples into diagonal blocks of order at most {k}: \
                     the Schur path is cheaper"
                ));
                false
            }
            _ => true,
        },
    };
    let mut sign_info = None;
    let mut smith_info = None;
    if try_fast {
        let tau = BT_COMPRESSION * (n as f64 * f64::EPSILON).sqrt();
        let (method, r, l, failure) = if discrete {
            let opts = SmithOptions {
                compression: BT_COMPRESSION,
                max_rank_ratio: smith_rank_limit(n),
                ..SmithOptions::default()
            };
            let s = gramian_factors_smith(a, b, c, par, &opts)?;
            smith_info = Some(s.info.clone());
            let failure = s.info.failure.map(|f| (f.to_string(), f.to_error()));
            (GramianMethod::Smith, s.r, s.l, failure)
        } else {
            let opts = SignOptions {
                compression: BT_COMPRESSION,
                max_iter: SIGN_MAX_STEPS,
                ..SignOptions::default()
            };
            let s = gramian_factors_sign(a, b, c, par, &opts)?;
            sign_info = Some(s.info.clone());
            let failure = s.info.failure.map(|f| (f.to_string(), f.to_error()));
            (GramianMethod::Sign, s.r, s.l, failure)
        };
        match failure {
            None => {
                let hsv_floor =
                    2.0 * tau * top_column_norm(r.as_ref()) * top_column_norm(l.as_ref());
                let route = GramianRoute {
                    method,
                    fallback: None,
                    sign: sign_info,
                    smith: smith_info,
                    hsv_floor,
                };
                return Ok(RoutedFactors {
                    z: Mat::identity(n, n),
                    rc: r,
                    ro: l,
                    route,
                });
            }
            Some((reason, _)) if solver == GramianSolver::Auto => fallback = Some(reason),
            Some((_, error)) => return Err(error),
        }
    }
    let (t, z) = real_schur(a, par)?;
    let (rc, ro) = gramian_factors_schur(t.as_ref(), z.as_ref(), b, c, discrete, par)?;
    drop(t);
    Ok(RoutedFactors {
        z,
        rc,
        ro,
        route: GramianRoute::schur(fallback, sign_info, smith_info),
    })
}

/// The order of the largest diagonal block of the block triangular form of a
/// reducible `A` ([`decouple`]; `None` when `A` is irreducible). The Schur path
/// then costs `Σ kᵢ³` for the blocks' Schur forms (iss1R: 135 blocks of order 2,
/// its Schur form 1 ms), the level-3 route still `O(n³)` per step.
fn largest_decoupled_block(a: MatRef<'_, f64>) -> Option<usize> {
    let d = decouple(a)?;
    (0..d.len()).map(|b| d.block(b).len()).max()
}

/// `‖R‖₂` of a factor with orthogonal columns: the largest column norm.
fn top_column_norm(r: MatRef<'_, f64>) -> f64 {
    (0..r.ncols())
        .map(|j| r.col(j).norm_l2())
        .fold(0.0, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::GramianError;
    use crate::mor::balance::Balancer;
    use rand::rngs::StdRng;
    use rand::SeedableRng;
    use rand_distr::{Distribution, StandardNormal};

    fn randn(rng: &mut StdRng, m: usize, n: usize) -> Mat<f64> {
        Mat::from_fn(m, n, |_, _| StandardNormal.sample(rng))
    }

    /// `G/√n − 2.5 I`: Hurwitz (the spectrum of `G/√n` lies in the disc of
    /// radius ≈ 1, within 1.5 with overwhelming probability).
    fn system(n: usize, ports: usize, seed: u64) -> (Mat<f64>, Mat<f64>, Mat<f64>, Mat<f64>) {
        let mut rng = StdRng::seed_from_u64(seed);
        let g = randn(&mut rng, n, n);
        let s = 1.0 / (n as f64).sqrt();
        let a = Mat::from_fn(n, n, |i, j| s * g[(i, j)] - if i == j { 2.5 } else { 0.0 });
        let b = randn(&mut rng, n, ports);
        let c = randn(&mut rng, ports, n);
        (a, b, c, Mat::zeros(ports, ports))
    }

    fn balancer(
        sys: &(Mat<f64>, Mat<f64>, Mat<f64>, Mat<f64>),
        discrete: bool,
        solver: GramianSolver,
    ) -> Result<Balancer> {
        let (a, b, c, d) = sys;
        Balancer::with_solver(
            a.as_ref(),
            b.as_ref(),
            c.as_ref(),
            d.as_ref(),
            discrete,
            solver,
            Par::Seq,
        )
    }

    #[test]
    fn auto_takes_the_sign_route_above_the_threshold_and_agrees_with_schur() {
        let sys = system(SIGN_MIN_ORDER + 10, 2, 1);
        let auto = balancer(&sys, false, GramianSolver::Auto).unwrap();
        let schur = balancer(&sys, false, GramianSolver::Schur).unwrap();
        assert_eq!(auto.route().method, GramianMethod::Sign);
        assert!(auto.route().fallback.is_none());
        assert!(auto.route().hsv_floor > 0.0);
        assert_eq!(schur.route().method, GramianMethod::Schur);
        assert!(schur.route().sign.is_none());
        let (hs, hz) = (auto.hsv(), schur.hsv());
        assert_eq!(hs.len(), hz.len());
        for (s, z) in hs.iter().zip(hz) {
            if *z >= 1e-10 * hz[0] {
                assert!((s - z).abs() <= 1e-8 * z, "{s} vs {z}");
            } else {
                assert!((s - z).abs() <= auto.route().hsv_floor + 1e-12 * hz[0]);
            }
        }
    }

    #[test]
    fn smith_rank_limit_has_a_floor_below_n_third() {
        let limit = |n: usize| smith_rank_limit(n) * n as f64;
        assert!((limit(400) - 128.0).abs() < 1e-9);
        assert!((limit(300) - 100.0).abs() < 1e-9);
        assert!((limit(200) - 200.0 / 3.0).abs() < 1e-9);
        assert!((limit(512) - 128.0).abs() < 1e-9);
        assert!((limit(1000) - 250.0).abs() < 1e-9);
        assert_eq!(smith_rank_limit(0), SMITH_MAX_RANK_RATIO);
    }

    #[test]
    fn auto_below_the_threshold_uses_schur() {
        let sys = system(40, 2, 2);
        let auto = balancer(&sys, false, GramianSolver::Auto).unwrap();
        assert_eq!(auto.route().method, GramianMethod::Schur);
        assert!(auto.route().sign.is_none());
        // Discrete: A/4 has spectral radius < 1 (‖A‖ ≲ 4.5, eigenvalues within 1 of −2.5).
        let (a, b, c, d) = system(SMITH_MIN_ORDER - 10, 1, 3);
        let sys = (a * faer::Scale(1.0 / 4.0), b, c, d);
        let auto = balancer(&sys, true, GramianSolver::Auto).unwrap();
        assert_eq!(auto.route().method, GramianMethod::Schur);
        assert!(auto.route().smith.is_none());
    }

    #[test]
    fn auto_keeps_the_schur_path_for_a_matrix_of_small_decoupled_blocks() {
        // Modal form of a lightly damped structure, as iss1R: 2×2 blocks only.
        let n = SIGN_MIN_ORDER + 10;
        let (_, b, c, d) = system(n, 3, 8);
        let a = Mat::from_fn(n, n, |i, j| {
            let (k, w) = (i / 2, 1.0 + (i / 2) as f64);
            match (i == j, j / 2 == k, i % 2) {
                (true, _, _) => -0.01 * w,
                (false, true, 0) => w,
                (false, true, _) => -w,
                _ => 0.0,
            }
        });
        let sys = (a, b, c, d);
        let auto = balancer(&sys, false, GramianSolver::Auto).unwrap();
        assert_eq!(auto.route().method, GramianMethod::Schur);
        assert!(auto.route().sign.is_none(), "no sign attempt");
        let reason = auto.route().fallback.clone().unwrap();
        assert!(reason.contains("order at most 2"), "{reason}");
        let schur = balancer(&sys, false, GramianSolver::Schur).unwrap();
        assert_eq!(auto.hsv(), schur.hsv());
    }

    /// The stable random `A/4` with its first state replaced by a decoupled
    /// mode at `radius` (seen by `B` and `C`).
    fn with_mode(a: &Mat<f64>, radius: f64) -> Mat<f64> {
        Mat::from_fn(a.nrows(), a.ncols(), |i, j| match (i, j) {
            (0, 0) => radius,
            (0, _) | (_, 0) => 0.0,
            _ => a[(i, j)] / 4.0,
        })
    }

    #[test]
    fn discrete_auto_takes_the_smith_route_and_agrees_with_schur() {
        let (a, b, c, d) = system(SMITH_MIN_ORDER + 60, 1, 6);
        let sys = (a * faer::Scale(1.0 / 4.0), b, c, d);
        let auto = balancer(&sys, true, GramianSolver::Auto).unwrap();
        let schur = balancer(&sys, true, GramianSolver::Schur).unwrap();
        assert_eq!(auto.route().method, GramianMethod::Smith);
        assert!(auto.route().smith.is_some() && auto.route().fallback.is_none());
        let (hs, hz) = (auto.hsv(), schur.hsv());
        for (s, z) in hs.iter().zip(hz) {
            if *z >= 1e-10 * hz[0] {
                assert!((s - z).abs() <= 1e-8 * z, "{s} vs {z}");
            } else {
                assert!((s - z).abs() <= auto.route().hsv_floor + 1e-12 * hz[0]);
            }
        }
        // Nearly unstable (ρ = 1 − 1e-12): the forced route reports it.
        let (a, b, c, d) = system(SMITH_MIN_ORDER + 10, 1, 7);
        let sys = (with_mode(&a, 1.0 - 1e-12), b, c, d);
        let err = balancer(&sys, true, GramianSolver::Sign).err().unwrap();
        assert!(
            matches!(err, GramianError::NotStable(ref m) if m.contains("Smith")),
            "{err:?}"
        );
        let auto = balancer(&sys, true, GramianSolver::Auto);
        if let Ok(auto) = auto {
            assert_eq!(auto.route().method, GramianMethod::Schur);
            assert!(auto
                .route()
                .fallback
                .as_deref()
                .unwrap()
                .contains("unit circle"));
        }
    }

    #[test]
    fn uncertified_sign_falls_back_or_fails() {
        // Many ports: Gramians of high numerical rank (rank limit).
        let sys = system(SIGN_MIN_ORDER + 10, 60, 4);
        let auto = balancer(&sys, false, GramianSolver::Auto).unwrap();
        assert_eq!(auto.route().method, GramianMethod::Schur);
        assert!(auto.route().fallback.as_deref().unwrap().contains("rank"));
        assert!(auto.route().sign.is_some());
        let err = balancer(&sys, false, GramianSolver::Sign).err().unwrap();
        assert!(matches!(err, GramianError::NoConvergence(ref m) if m.contains("rank")));
        // Unstable A: the Schur path's NotStable after the fallback.
        let (a, b, c, d) = system(SIGN_MIN_ORDER + 10, 1, 5);
        let shifted = Mat::from_fn(a.nrows(), a.ncols(), |i, j| {
            a[(i, j)] + if i == j { 3.0 } else { 0.0 }
        });
        let err = balancer(&(shifted, b, c, d), false, GramianSolver::Auto)
            .err()
            .unwrap();
        assert!(matches!(err, GramianError::NotStable(_)));
    }
}
