//! Balancing of stable systems: Hankel singular values and the square-root,
//! balancing-free square-root and singular-perturbation reductions.
//!
//! With the Gramian factors `P = Lc Lcᵀ` (`A P + P Aᵀ + B Bᵀ = 0`) and
//! `Q = Lo Loᵀ` (`Aᵀ Q + Q A + Cᵀ C = 0`), both from ONE real Schur form of `A`
//! (or from the certified sign function, [`Balancer::with_solver`] and
//! [`crate::mor::route`]), and the SVD `Loᵀ Lc = U Σ Vᵀ`, the Hankel singular
//! values are `diag(Σ)` (padded with zeros to n when the factors have fewer
//! than n columns).
//! Discrete time uses the Stein equations `A P Aᵀ − P + B Bᵀ = 0` and
//! `Aᵀ Q A − Q + Cᵀ C = 0`.
//!
//! | here | SLICOT |
//! | --- | --- |
//! | [`Balancer::hsv`] | `AB13AD` |
//! | [`Balancer::truncate`] with [`Projection::SquareRoot`] | `AB09AD` (`JOB = 'B'`) |
//! | [`Balancer::truncate`] with [`Projection::BalancingFree`] | `AB09AD` (`JOB = 'N'`) |
//! | [`Balancer::truncate`] with [`Projection::Schur`] | — (Safonov–Chiang; MATLAB `schurmr`) |
//! | [`Balancer::singular_perturbation`] | `AB09BD` |

use crate::error::{require_system, GramianError, Result};
use crate::linalg::hammarling::gramian_factors_schur;
use crate::linalg::svd::BidiagonalSvd;
use crate::mor::route::{gramian_factors, GramianRoute, GramianSolver};
use faer::linalg::matmul::matmul;
use faer::linalg::solvers::Solve;
use faer::{Accum, Mat, MatRef, Par};

/// How the reduced basis is formed from the balancing SVD.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Projection {
    /// `T = Lc V₁ Σ₁^{-1/2}`, `Ti = Σ₁^{-1/2} U₁ᵀ Loᵀ`: the reduced model is balanced
    /// (Tombs–Postlethwaite, Laub–Heath–Paige–Ward).
    SquareRoot,
    /// `T = orth(Lc V₁)`, `Ti = (Wᵀ T)⁻¹ Wᵀ` with `W = orth(Lo U₁)`: same transfer
    /// function, better conditioned projection for nearly non-minimal systems (Varga).
    BalancingFree,
    /// Safonov–Chiang: orthonormal bases `V_R`, `V_L` of the dominant right and left
    /// invariant subspaces of `P Q` (here from the factors, see `dominant_bases`),
    /// `E = V_Lᵀ V_R = U_E Σ_E V_Eᵀ`, `T = V_R V_E Σ_E^{-1/2}`,
    /// `Ti = Σ_E^{-1/2} U_Eᵀ V_Lᵀ`: same transfer function, no balancing step.
    Schur,
}

/// A reduced model `(Ar, Br, Cr, Dr)` and its projection `Ar = Ti A T`
/// (`t`/`ti` are `None` where the reduction is not a projection).
pub struct Reduced {
    pub a: Mat<f64>,
    pub b: Mat<f64>,
    pub c: Mat<f64>,
    pub d: Mat<f64>,
    pub t: Option<Mat<f64>>,
    pub ti: Option<Mat<f64>>,
}

/// The balancing data of one stable system, computed once and reused for any order.
pub struct Balancer {
    a: Mat<f64>,
    b: Mat<f64>,
    c: Mat<f64>,
    d: Mat<f64>,
    discrete: bool,
    /// An orthogonal basis `Z` (the Schur vectors of `A`, or `I` for given Gramians)
    /// and the Gramian factors in it: `Lc = Z Rc`, `Lo = Z Ro`.
    z: Mat<f64>,
    rc: Mat<f64>,
    ro: Mat<f64>,
    /// The SVD of `Loᵀ Lc` (`U Σ Vᵀ`), kept bidiagonalized: its values are the
    /// Hankel singular values; leading vectors are formed for each order asked.
    /// Stored as the SVD of `(Loᵀ Lc)ᵀ` when `transposed` (more columns than rows).
    svd: BidiagonalSvd,
    transposed: bool,
    hsv: Vec<f64>,
    route: GramianRoute,
}

impl Balancer {
    /// Gramian factors from one Schur form of `A`, and the SVD of `Loᵀ Lc`.
    /// Fails with `NotStable` unless `A` is Hurwitz (or Schur-stable when `discrete`).
    pub fn new(
        a: MatRef<'_, f64>,
        b: MatRef<'_, f64>,
        c: MatRef<'_, f64>,
        d: MatRef<'_, f64>,
        discrete: bool,
        par: Par,
    ) -> Result<Self> {
        Self::with_solver(a, b, c, d, discrete, GramianSolver::Schur, par)
    }

    /// [`Balancer::new`] with the Gramian factors from the route `solver`
    /// chooses ([`crate::mor::route::gramian_factors`]: the certified sign
    /// function or the Schur path, with automatic fallback for
    /// [`GramianSolver::Auto`]); [`Balancer::route`] says which ran and why.
    pub fn with_solver(
        a: MatRef<'_, f64>,
        b: MatRef<'_, f64>,
        c: MatRef<'_, f64>,
        d: MatRef<'_, f64>,
        discrete: bool,
        solver: GramianSolver,
        par: Par,
    ) -> Result<Self> {
        require_system(a, b, c, d)?;
        // Memory: the Schur form T is dropped as soon as the factors exist
        // (before the SVD, whose workspace is the peak).
        let f = gramian_factors(a, b, c, discrete, solver, par)?;
        let mut balancer = Self::from_factors(a, b, c, d, discrete, f.z, f.rc, f.ro, par)?;
        balancer.route = f.route;
        Ok(balancer)
    }

    /// [`Balancer::new`] from a given real Schur form `A = Z T Zᵀ`.
    #[allow(clippy::too_many_arguments)]
    pub fn from_schur(
        a: MatRef<'_, f64>,
        b: MatRef<'_, f64>,
        c: MatRef<'_, f64>,
        d: MatRef<'_, f64>,
        discrete: bool,
        (t, z): (MatRef<'_, f64>, MatRef<'_, f64>),
        par: Par,
    ) -> Result<Self> {
        let (n, _, _) = require_system(a, b, c, d)?;
        crate::error::require_shape(t, n, n, "T")?;
        crate::error::require_shape(z, n, n, "Z")?;
        let (rc, ro) = gramian_factors_schur(t, z, b, c, discrete, par)?;
        let mut balancer = Self::from_factors(a, b, c, d, discrete, z.to_owned(), rc, ro, par)?;
        balancer.route.method = crate::mor::route::GramianMethod::Schur;
        Ok(balancer)
    }

    /// Balancing data from two given symmetric positive semidefinite "Gramians":
    /// `p` in the role of the controllability Gramian, `q` of the observability one
    /// (e.g. the filter and control Riccati solutions of LQG balancing). Their
    /// factors are `V √Λ₊` from symmetric eigendecompositions (negative eigenvalues
    /// from roundoff are set to zero); A need not be stable.
    #[allow(clippy::too_many_arguments)]
    pub fn from_gramians(
        a: MatRef<'_, f64>,
        b: MatRef<'_, f64>,
        c: MatRef<'_, f64>,
        d: MatRef<'_, f64>,
        discrete: bool,
        p: MatRef<'_, f64>,
        q: MatRef<'_, f64>,
        par: Par,
    ) -> Result<Self> {
        let (n, _, _) = require_system(a, b, c, d)?;
        crate::error::require_shape(p, n, n, "P")?;
        crate::error::require_shape(q, n, n, "Q")?;
        let lc = psd_factor(p, "P")?;
        let lo = psd_factor(q, "Q")?;
        Self::from_factors(a, b, c, d, discrete, Mat::identity(n, n), lc, lo, par)
    }

    /// Balancing data from factors given in an orthogonal basis `Z` (e.g. the
    /// Schur vectors of `A`): `P = (Z Rc)(Z Rc)ᵀ`, `Q = (Z Ro)(Z Ro)ᵀ`, `Rc`, `Ro`
    /// with n rows and any number of columns (frequency-weighted Gramians,
    /// `crate::mor::weighted`, pass `[L E]` without squaring it up first); the
    /// Hankel singular values are the leading n singular values of `Roᵀ Rc`.
    #[allow(clippy::too_many_arguments)]
    pub fn from_factors_in_basis(
        a: MatRef<'_, f64>,
        b: MatRef<'_, f64>,
        c: MatRef<'_, f64>,
        d: MatRef<'_, f64>,
        discrete: bool,
        z: Mat<f64>,
        rc: Mat<f64>,
        ro: Mat<f64>,
        par: Par,
    ) -> Result<Self> {
        let (n, _, _) = require_system(a, b, c, d)?;
        crate::error::require_shape(z.as_ref(), n, n, "Z")?;
        crate::error::require_shape(rc.as_ref(), n, rc.ncols(), "Rc")?;
        crate::error::require_shape(ro.as_ref(), n, ro.ncols(), "Ro")?;
        Self::from_factors(a, b, c, d, discrete, z, rc, ro, par)
    }

    /// Balancing data from factors `Lc = Z Rc` and `Lo = Z Ro` (`Z` orthogonal):
    /// `Loᵀ Lc = Roᵀ Zᵀ Z Rc = Roᵀ Rc`.
    #[allow(clippy::too_many_arguments)]
    fn from_factors(
        a: MatRef<'_, f64>,
        b: MatRef<'_, f64>,
        c: MatRef<'_, f64>,
        d: MatRef<'_, f64>,
        discrete: bool,
        z: Mat<f64>,
        rc: Mat<f64>,
        ro: Mat<f64>,
        par: Par,
    ) -> Result<Self> {
        // Memory: the product becomes the SVD's storage; no U, V of full size.
        let transposed = ro.ncols() < rc.ncols();
        let prod = if transposed {
            product(rc.transpose(), ro.as_ref(), par)
        } else {
            product(ro.transpose(), rc.as_ref(), par)
        };
        let svd = BidiagonalSvd::new(prod, par)?;
        // Rank ≤ n (the factors have n rows): rectangular factors add only zeros;
        // factors of fewer than n columns (sign route) have rank < n: the other
        // values are reported as exactly 0.
        let n = z.nrows();
        let values = svd.values();
        let mut hsv = values[..values.len().min(n)].to_vec();
        hsv.resize(n, 0.0);
        Ok(Self {
            a: a.to_owned(),
            b: b.to_owned(),
            c: c.to_owned(),
            d: d.to_owned(),
            discrete,
            z,
            rc,
            ro,
            svd,
            transposed,
            hsv,
            route: GramianRoute::given(),
        })
    }

    /// `self` with the route that produced its factors, for callers that
    /// computed them themselves ([`crate::mor::weighted`]).
    pub fn with_route(mut self, route: GramianRoute) -> Self {
        self.route = route;
        self
    }

    /// Which solver produced the Gramian factors, and why (see
    /// [`crate::mor::route`]).
    pub fn route(&self) -> &GramianRoute {
        &self.route
    }

    /// Hankel singular values, descending.
    pub fn hsv(&self) -> &[f64] {
        &self.hsv
    }

    /// Whether the system is discrete time (Stein-equation Gramians).
    pub fn is_discrete(&self) -> bool {
        self.discrete
    }

    /// Number of Hankel singular values that are numerically nonzero: those above
    /// `n·ε·σ₁` (the order of a minimal realization).
    pub fn minimal_order(&self) -> usize {
        let n = self.hsv.len();
        let Some(&s1) = self.hsv.first() else {
            return 0;
        };
        let floor = (n.max(1) as f64) * f64::EPSILON * s1;
        self.hsv
            .iter()
            .take_while(|&&s| s > floor && s > 0.0)
            .count()
    }

    /// Relative residuals `(ρ_P, ρ_Q)` of the two Gramians, computed from their
    /// factors `P = Lc Lcᵀ`, `Q = Lo Loᵀ` (never from a product of the Schur form):
    ///
    /// ```text
    /// continuous  ρ_P = ‖A P + P Aᵀ + B Bᵀ‖_F / (2‖A‖_F ‖P‖_F + ‖B‖_F²)
    /// discrete    ρ_P = ‖A P Aᵀ − P + B Bᵀ‖_F / (‖A‖_F² ‖P‖_F + ‖P‖_F + ‖B‖_F²)
    /// ```
    ///
    /// and `ρ_Q` alike with `(Aᵀ, Cᵀ)`. A backward stable solve gives `O(n ε)`.
    /// For [`Balancer::from_gramians`] these measure how far the given matrices
    /// are from the Lyapunov (Stein) Gramians. About `10 n³` flops per Gramian,
    /// one extra `n × n` matrix and `n × 64` blocks of workspace.
    pub fn gramian_residuals(&self, par: Par) -> (f64, f64) {
        let a = self.a.as_ref();
        let factor = |r: &Mat<f64>| {
            let mut l = Mat::<f64>::zeros(self.z.nrows(), r.ncols());
            matmul(
                l.as_mut(),
                Accum::Replace,
                self.z.as_ref(),
                r.as_ref(),
                1.0,
                par,
            );
            l
        };
        let lc = factor(&self.rc);
        let rp = lyapunov_residual(a, lc.as_ref(), self.b.as_ref(), self.discrete, par);
        drop(lc);
        let lo = factor(&self.ro);
        let rq = lyapunov_residual(
            a.transpose(),
            lo.as_ref(),
            self.c.transpose(),
            self.discrete,
            par,
        );
        (rp, rq)
    }

    /// Estimates of [`Self::gramian_residuals`] in `O(n²)` (not `O(n³)`) flops:
    /// `‖R‖_F ≈ ‖R G‖_F / √k` and `‖P‖_F ≈ ‖P G‖_F / √k` for `k =`
    /// [`RESIDUAL_PROBES`] Gaussian columns `G` (fixed seed: the same system
    /// gives the same estimate). `E‖R G‖_F² = k ‖R‖_F²`; with 16 probes the
    /// estimate lies between 0.57 and 1.46 times the exact value with probability
    /// 99 % even for a rank-one `R` (χ²₁₆ quantiles), closer for residuals spread
    /// over many directions, which roundoff residuals are.
    pub fn gramian_residual_estimates(&self, par: Par) -> (f64, f64) {
        let n = self.z.nrows();
        let g = gaussian_probes(n, RESIDUAL_PROBES);
        let a = self.a.as_ref();
        let rp = self.residual_estimate(a, &self.rc, self.b.as_ref(), g.as_ref(), par);
        let rq =
            self.residual_estimate(a.transpose(), &self.ro, self.c.transpose(), g.as_ref(), par);
        (rp, rq)
    }

    /// The estimate of one relative residual, `X = Z R Rᵀ Zᵀ` applied to probes only.
    fn residual_estimate(
        &self,
        op: MatRef<'_, f64>,
        r: &Mat<f64>,
        f: MatRef<'_, f64>,
        g: MatRef<'_, f64>,
        par: Par,
    ) -> f64 {
        let x_times = |y: MatRef<'_, f64>| {
            let zty = product(self.z.transpose(), y, par);
            let rt = product(r.transpose(), zty.as_ref(), par);
            self.factor_times(r, rt.as_ref(), par)
        };
        let xg = x_times(g);
        let mut rg = product(f, product(f.transpose(), g, par).as_ref(), par);
        if self.discrete {
            // op X opᵀ g − X g + F Fᵀ g
            let opt_g = product(op.transpose(), g, par);
            let x_opt_g = x_times(opt_g.as_ref());
            matmul(rg.as_mut(), Accum::Add, op, x_opt_g.as_ref(), 1.0, par);
            rg -= &xg;
        } else {
            // op X g + X opᵀ g + F Fᵀ g
            matmul(rg.as_mut(), Accum::Add, op, xg.as_ref(), 1.0, par);
            let opt_g = product(op.transpose(), g, par);
            rg += x_times(opt_g.as_ref());
        }
        let k = (g.ncols().max(1)) as f64;
        let (res, nx) = (rg.norm_l2() / k.sqrt(), xg.norm_l2() / k.sqrt());
        let (na, nf2) = (op.norm_l2(), f.squared_norm_l2());
        let scale = if self.discrete {
            na * na * nx + nx + nf2
        } else {
            2.0 * na * nx + nf2
        };
        if scale > 0.0 {
            res / scale
        } else {
            0.0
        }
    }

    /// Balanced truncation to `order` states (`order ≤ minimal_order()`).
    pub fn truncate(&self, order: usize, projection: Projection, par: Par) -> Result<Reduced> {
        self.check_order(order)?;
        let (t, ti) = match projection {
            Projection::SquareRoot => self.square_root_basis(order, par)?,
            Projection::BalancingFree => self.balancing_free_basis(order, par)?,
            Projection::Schur => self.schur_basis(order, par)?,
        };
        Ok(self.project(t, ti, par))
    }

    /// Balanced singular perturbation approximation of `order` states: the
    /// minimal balanced realization with its last states set to steady state
    /// (matches the DC gain, continuous; the gain at z = 1, discrete).
    pub fn singular_perturbation(&self, order: usize, par: Par) -> Result<Reduced> {
        self.check_order(order)?;
        let nmin = self.minimal_order();
        let (t, ti) = self.square_root_basis(nmin, par)?;
        let full = self.project(t, ti, par);
        if order == nmin {
            return Ok(Reduced {
                t: None,
                ti: None,
                ..full
            });
        }
        let r = order;
        let k = nmin - r;
        let a11 = full.a.as_ref().submatrix(0, 0, r, r);
        let a12 = full.a.as_ref().submatrix(0, r, r, k);
        let a21 = full.a.as_ref().submatrix(r, 0, k, r);
        let a22 = full.a.as_ref().submatrix(r, r, k, k);
        let (b1, b2) = (full.b.as_ref().subrows(0, r), full.b.as_ref().subrows(r, k));
        let (c1, c2) = (full.c.as_ref().subcols(0, r), full.c.as_ref().subcols(r, k));
        // Continuous: 0 = A21 x1 + A22 x2 + B2 u  →  x2 = −A22⁻¹ (A21 x1 + B2 u).
        // Discrete:   x2 = A21 x1 + A22 x2 + B2 u →  x2 = (I − A22)⁻¹ (A21 x1 + B2 u).
        let mut m22 = Mat::<f64>::zeros(k, k);
        for j in 0..k {
            for i in 0..k {
                let delta = if i == j { 1.0 } else { 0.0 };
                m22[(i, j)] = if self.discrete {
                    delta - a22[(i, j)]
                } else {
                    -a22[(i, j)]
                };
            }
        }
        let lu = m22.partial_piv_lu();
        let mut rhs = Mat::<f64>::zeros(k, r + self.b.ncols());
        rhs.as_mut().subcols_mut(0, r).copy_from(a21);
        rhs.as_mut().subcols_mut(r, self.b.ncols()).copy_from(b2);
        let x = lu.solve(&rhs); // [M⁻¹ A21, M⁻¹ B2]
        if !x.as_ref().is_all_finite() {
            return Err(GramianError::Singular(
                "singular perturbation failed: the truncated part A22 is singular".into(),
            ));
        }
        let (xa, xb) = (
            x.as_ref().subcols(0, r),
            x.as_ref().subcols(r, self.b.ncols()),
        );
        let mut ar = a11.to_owned();
        matmul(ar.as_mut(), Accum::Add, a12, xa, 1.0, par);
        let mut br = b1.to_owned();
        matmul(br.as_mut(), Accum::Add, a12, xb, 1.0, par);
        let mut cr = c1.to_owned();
        matmul(cr.as_mut(), Accum::Add, c2, xa, 1.0, par);
        let mut dr = full.d.clone();
        matmul(dr.as_mut(), Accum::Add, c2, xb, 1.0, par);
        Ok(Reduced {
            a: ar,
            b: br,
            c: cr,
            d: dr,
            t: None,
            ti: None,
        })
    }

    fn check_order(&self, order: usize) -> Result<()> {
        let nmin = self.minimal_order();
        if order > nmin {
            return Err(GramianError::InvalidInput(format!(
                "order {order} exceeds the order of a minimal realization ({nmin}: the remaining \
                 Hankel singular values are numerically zero)"
            )));
        }
        Ok(())
    }

    /// `Z (R X)`: the Gramian factor `Lc = Z Rc` (or `Lo = Z Ro`) times `X`.
    fn factor_times(&self, r: &Mat<f64>, x: MatRef<'_, f64>, par: Par) -> Mat<f64> {
        let rx = product(r.as_ref(), x, par);
        product(self.z.as_ref(), rx.as_ref(), par)
    }

    /// `(U₁, V₁)`: the leading `r` left and right singular vectors of `Loᵀ Lc`.
    fn leading_vectors(&self, r: usize, par: Par) -> Result<(Mat<f64>, Mat<f64>)> {
        let (left, right) = self.svd.leading_vectors(r, par)?;
        Ok(if self.transposed {
            (right, left)
        } else {
            (left, right)
        })
    }

    fn square_root_basis(&self, r: usize, par: Par) -> Result<(Mat<f64>, Mat<f64>)> {
        let scale: Vec<f64> = self.hsv[..r].iter().map(|s| 1.0 / s.sqrt()).collect();
        let (u1, v1) = self.leading_vectors(r, par)?;
        let t = self.factor_times(&self.rc, v1.as_ref(), par);
        // Tiᵀ = Lo U₁ Σ₁^{-1/2}
        let tit = self.factor_times(&self.ro, u1.as_ref(), par);
        Ok(scaled_pair(t, tit, &scale))
    }

    /// Orthonormal bases `V_R = orth(Lc V₁)` and `V_L = orth(Lo U₁)` of the
    /// dominant right and left invariant subspaces of `P Q` (`P Q Lc V₁ =
    /// Lc V₁ Σ₁²`), from the factors rather than from `P Q`, whose formation
    /// would square the spread of the Hankel singular values.
    fn dominant_bases(&self, r: usize, par: Par) -> Result<(Mat<f64>, Mat<f64>)> {
        let (u1, v1) = self.leading_vectors(r, par)?;
        let x = self.factor_times(&self.rc, v1.as_ref(), par);
        let y = self.factor_times(&self.ro, u1.as_ref(), par);
        Ok((x.qr().compute_thin_Q(), y.qr().compute_thin_Q()))
    }

    fn balancing_free_basis(&self, r: usize, par: Par) -> Result<(Mat<f64>, Mat<f64>)> {
        let (t, w) = self.dominant_bases(r, par)?;
        let mut wt = Mat::<f64>::zeros(r, r);
        matmul(
            wt.as_mut(),
            Accum::Replace,
            w.transpose(),
            t.as_ref(),
            1.0,
            par,
        );
        let ti = wt.partial_piv_lu().solve(w.transpose().to_owned());
        if !ti.as_ref().is_all_finite() {
            return Err(GramianError::Singular(
                "balancing-free projection is singular (WᵀT not invertible)".into(),
            ));
        }
        Ok((t, ti))
    }

    /// The bases of [`Projection::Schur`]: with `(V_R, V_L)` from
    /// [`Self::dominant_bases`], the SVD `E = V_Lᵀ V_R = U_E Σ_E V_Eᵀ` splits `E⁻¹`
    /// symmetrically.
    fn schur_basis(&self, r: usize, par: Par) -> Result<(Mat<f64>, Mat<f64>)> {
        let (vr, vl) = self.dominant_bases(r, par)?;
        let mut e = Mat::<f64>::zeros(r, r);
        matmul(
            e.as_mut(),
            Accum::Replace,
            vl.transpose(),
            vr.as_ref(),
            1.0,
            par,
        );
        let svd_e = BidiagonalSvd::new(e, Par::Seq)?;
        let se = svd_e.values().to_vec();
        let (ue, ve) = svd_e.leading_vectors(r, Par::Seq)?;
        if r > 0 && se[r - 1] <= (r as f64) * f64::EPSILON * se[0] {
            return Err(GramianError::Singular(
                "Schur balanced truncation: the left and right dominant subspaces are \
                 numerically orthogonal (E = V_Lᵀ V_R is singular)"
                    .into(),
            ));
        }
        let scale: Vec<f64> = se.iter().map(|s| 1.0 / s.sqrt()).collect();
        let n = vr.nrows();
        let mut t = Mat::<f64>::zeros(n, r);
        matmul(
            t.as_mut(),
            Accum::Replace,
            vr.as_ref(),
            ve.as_ref(),
            1.0,
            par,
        );
        let mut tit = Mat::<f64>::zeros(n, r);
        matmul(
            tit.as_mut(),
            Accum::Replace,
            vl.as_ref(),
            ue.as_ref(),
            1.0,
            par,
        );
        Ok(scaled_pair(t, tit, &scale))
    }

    fn project(&self, t: Mat<f64>, ti: Mat<f64>, par: Par) -> Reduced {
        let (n, r) = (t.nrows(), t.ncols());
        let mut at = Mat::<f64>::zeros(n, r);
        matmul(
            at.as_mut(),
            Accum::Replace,
            self.a.as_ref(),
            t.as_ref(),
            1.0,
            par,
        );
        let mut ar = Mat::<f64>::zeros(r, r);
        matmul(
            ar.as_mut(),
            Accum::Replace,
            ti.as_ref(),
            at.as_ref(),
            1.0,
            par,
        );
        let mut br = Mat::<f64>::zeros(r, self.b.ncols());
        matmul(
            br.as_mut(),
            Accum::Replace,
            ti.as_ref(),
            self.b.as_ref(),
            1.0,
            par,
        );
        let mut cr = Mat::<f64>::zeros(self.c.nrows(), r);
        matmul(
            cr.as_mut(),
            Accum::Replace,
            self.c.as_ref(),
            t.as_ref(),
            1.0,
            par,
        );
        Reduced {
            a: ar,
            b: br,
            c: cr,
            d: self.d.clone(),
            t: Some(t),
            ti: Some(ti),
        }
    }
}

/// `(T S, (Tiᵀ S)ᵀ)` for `S = diag(scale)`: the two bases of a projection with
/// their columns scaled alike.
fn scaled_pair(mut t: Mat<f64>, mut tit: Mat<f64>, scale: &[f64]) -> (Mat<f64>, Mat<f64>) {
    for (j, &s) in scale.iter().enumerate() {
        for i in 0..t.nrows() {
            t[(i, j)] *= s;
            tit[(i, j)] *= s;
        }
    }
    (t, tit.transpose().to_owned())
}

/// A factor `L` with `X = L Lᵀ` of a symmetric positive semidefinite `X`:
/// `L = V diag(√max(λ, 0))` from `X = V diag(λ) Vᵀ` (only the lower triangle is read).
/// Fails when `X` has a clearly negative eigenvalue (below `−√ε · λ_max`).
fn psd_factor(x: MatRef<'_, f64>, name: &str) -> Result<Mat<f64>> {
    let n = x.nrows();
    if !x.is_all_finite() {
        return Err(GramianError::InvalidInput(format!(
            "{name} must not contain NaN or Inf"
        )));
    }
    if n == 0 {
        return Ok(Mat::zeros(0, 0));
    }
    let evd = x
        .self_adjoint_eigen(faer::Side::Lower)
        .map_err(|_| GramianError::NoConvergence(format!("eigendecomposition of {name}")))?;
    let s = evd.S();
    let top = (0..n).map(|i| s[i].abs()).fold(0.0, f64::max);
    let lowest = s[0];
    if lowest < -f64::EPSILON.sqrt() * top {
        return Err(GramianError::InvalidInput(format!(
            "{name} must be positive semidefinite, it has the eigenvalue {lowest:e} \
             (largest {top:e})"
        )));
    }
    let mut l = evd.U().to_owned();
    for j in 0..n {
        let w = s[j].max(0.0).sqrt();
        for i in 0..n {
            l[(i, j)] *= w;
        }
    }
    Ok(l)
}

/// Probe columns of [`Balancer::gramian_residual_estimates`].
pub const RESIDUAL_PROBES: usize = 16;

/// `n × k` standard normal entries from a fixed-seed generator (Box–Muller on a
/// 64-bit LCG): deterministic, no global state.
fn gaussian_probes(n: usize, k: usize) -> Mat<f64> {
    let mut seed = 0x2545_f491_4f6c_dd1d_u64;
    let mut uniform = move || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        // In (0, 1]: never 0, so the logarithm is finite.
        ((seed >> 11) as f64 + 1.0) / ((1u64 << 53) as f64)
    };
    Mat::from_fn(n, k, |_, _| {
        let (u1, u2) = (uniform(), uniform());
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    })
}

/// `X Y` (a new matrix).
fn product(x: MatRef<'_, f64>, y: MatRef<'_, f64>, par: Par) -> Mat<f64> {
    let mut out = Mat::<f64>::zeros(x.nrows(), y.ncols());
    matmul(out.as_mut(), Accum::Replace, x, y, 1.0, par);
    out
}

/// The relative residual of `X = L Lᵀ` in `op X + X opᵀ + F Fᵀ = 0` (or
/// `op X opᵀ − X + F Fᵀ = 0` when `discrete`), see [`Balancer::gramian_residuals`];
/// formed by blocks of columns, `X[:, J] = L L[J, :]ᵀ` and
/// `X opᵀ[:, J] = L (Lᵀ op[J, :]ᵀ)`, so `X` itself is never stored.
fn lyapunov_residual(
    op: MatRef<'_, f64>,
    l: MatRef<'_, f64>,
    f: MatRef<'_, f64>,
    discrete: bool,
    par: Par,
) -> f64 {
    const BLOCK: usize = 64;
    let (n, k) = (l.nrows(), l.ncols());
    let (mut res2, mut x2) = (0.0f64, 0.0f64);
    let mut j0 = 0;
    while j0 < n {
        let w = BLOCK.min(n - j0);
        let mut xj = Mat::<f64>::zeros(n, w); // X[:, J]
        matmul(
            xj.as_mut(),
            Accum::Replace,
            l,
            l.subrows(j0, w).transpose(),
            1.0,
            par,
        );
        let mut ltop = Mat::<f64>::zeros(k, w); // Lᵀ op[J, :]ᵀ
        matmul(
            ltop.as_mut(),
            Accum::Replace,
            l.transpose(),
            op.subrows(j0, w).transpose(),
            1.0,
            par,
        );
        let mut xopt = Mat::<f64>::zeros(n, w); // (X opᵀ)[:, J]
        matmul(xopt.as_mut(), Accum::Replace, l, ltop.as_ref(), 1.0, par);
        let mut rj = Mat::<f64>::zeros(n, w);
        matmul(
            rj.as_mut(),
            Accum::Replace,
            f,
            f.subrows(j0, w).transpose(),
            1.0,
            par,
        );
        if discrete {
            // op X opᵀ − X + F Fᵀ
            matmul(rj.as_mut(), Accum::Add, op, xopt.as_ref(), 1.0, par);
            rj -= &xj;
        } else {
            // op X + X opᵀ + F Fᵀ
            matmul(rj.as_mut(), Accum::Add, op, xj.as_ref(), 1.0, par);
            rj += &xopt;
        }
        res2 += rj.squared_norm_l2();
        x2 += xj.squared_norm_l2();
        j0 += w;
    }
    let (na, nf2, nx) = (op.norm_l2(), f.squared_norm_l2(), x2.sqrt());
    let scale = if discrete {
        na * na * nx + nx + nf2
    } else {
        2.0 * na * nx + nf2
    };
    if scale > 0.0 {
        res2.sqrt() / scale
    } else {
        0.0
    }
}
