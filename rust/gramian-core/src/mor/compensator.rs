//! Compensator reduction with closed-loop weights (Enns, paper 002, ch. IV,
//! Table IV.1): the closed loop and the reduction error on ONE real Schur form.
//!
//! For the loop `u = −K y` around the plant `G`, the weighting is
//! `W = G (I + K G)⁻¹ = (I + G K)⁻¹ G` ([`crate::systems::interconnect::closed_loop_weighting`],
//! states `[x_G; x_K]`, `A_w` the closed-loop matrix). [`closed_loop`] computes
//! `W` and the real Schur form `A_w = Z_w T_w Z_wᵀ` once; the caller reuses that
//! form for the loop's stability (the eigenvalues of `T_w`), for the weighted
//! Gramians ([`crate::mor::weighted::weighted_balancer_schur`]) and for
//! [`reduction_error`], the L∞ norm of
//!
//! ```text
//! input uncertainty:   (K − K_r) W = I − S − K_r W,    S = (I + K G)⁻¹
//! output uncertainty:  W (K − K_r) = I − S_o − W K_r,  S_o = (I + G K)⁻¹
//! ```
//!
//! `S` shares `(A_w, B_w)` with `W` (it is the map to the plant input `u` of the
//! same loop): with `M = (I + D_K D_G)⁻¹`, `C_s = −M [D_K C_G, C_K]`, `D_s = M`.
//! `S_o` shares `(A_w, C_w)`: with `N = (I + D_G D_K)⁻¹`,
//! `B_so = [−B_G D_K N; B_K N]`, `D_so = N`. The error systems then have
//! `n_G + n_K + r` states (not the `2(n_G + n_K) + r` of the plain cascade) and
//! block triangular matrices,
//!
//! ```text
//! input:   states [x_r; x_w]:  A = [A_r  B_r C_w; 0  A_w],  B = [B_r D_w; B_w],
//!          C = [−C_r, −C_s − D_r C_w],  D = I − D_s − D_r D_w
//! output:  states [ξ; x_r]:    A = [A_w  B_w C_r; 0  A_r],  B = [B_so + B_w D_r; B_r],
//!          C = [−C_w, −D_w C_r],  D = I − D_so − D_w D_r
//! ```
//!
//! whose real Schur forms are `diag(Z₁, Z₂)`, `[T₁  Z₁ᵀ A₁₂ Z₂; 0  T₂]` from
//! those of the diagonal blocks: only the `r × r` form of `A_r` is new. The norm
//! is [`crate::mor::minimal::linf_norm_schur`] on that form.
//!
//! **Loop identity** ([`loop_gramian_factor`]). Enns' weighted Gramians of `K`
//! need not come from the `n_K + n_G + n_K` states of the cascade `K·W` (or
//! `W·K`): with input uncertainty, drive the loop at the plant input,
//! `u = v − K y`, `y = G u`, from zero initial state. Then `y = W v`, and the
//! loop's controller state obeys `ẋ_K = A_K x_K + B_K y`, the equation of the
//! cascade's `K` state fed by `y = W v`: the two are equal for every `v`. So
//! Enns' `P` (the `K` block of the cascade's controllability Gramian) is the
//! `x_K` block of the controllability Gramian of `(A_w, B_w)`,
//!
//! ```text
//! A_w P_w + P_w A_wᵀ + B_w B_wᵀ = 0  (continuous),  P_w = A_w P_w A_wᵀ + B_w B_wᵀ  (discrete),
//! P = [P_w]_{x_K x_K}.
//! ```
//!
//! With output uncertainty, the cascade `W·K` from the initial state `x_K(0) = ξ`
//! (no input) feeds `C_K e^{A_K t} ξ` into the plant input of the loop; its
//! output is that of the loop started at `x_G(0) = 0`, `x_K(0) = −ξ` (the
//! difference of the cascade's and the loop's controller states obeys the loop's
//! controller equation): Enns' `Q` is the `x_K` block of the observability
//! Gramian of `(A_w, C_w)`, `A_wᵀ Q_w + Q_w A_w + C_wᵀ C_w = 0`. SLICOT
//! `SB16AD` uses the same identity. One Lyapunov (Stein) factor on the loop's
//! Schur form replaces the weight's Lyapunov, the coupling Sylvester and the
//! plant-block solves of [`crate::mor::weighted`]; [`given_factor_balancer`]
//! pairs it with the controller's own (unweighted) Gramian.
//!
//! | here | paper / SLICOT |
//! | --- | --- |
//! | [`closed_loop`] | Enns Table IV.2 (`W`); SLICOT `SB16AD` closes the loop as `u = +K y` |
//! | [`loop_gramian_factor`], [`given_factor_balancer`] | Enns Table IV.1 (`P`, `Q` of the cascades); SLICOT `SB16AD` (`JOBC = JOBO = 'S'`, the loop's Gramians) |
//! | [`reduction_error`] | Enns Table IV.1 (`E∞`); SLICOT `AB13DD` of the error system |

use crate::error::{require_shape, GramianError, Result};
use crate::linalg::hammarling::{lyapunov_factor_schur, lyapunov_factor_schur_transposed};
use crate::linalg::schur::blocks::eigenvalues;
use crate::linalg::schur::real_schur;
use crate::mor::balance::Balancer;
use crate::mor::minimal::linf_norm_schur;
use crate::mor::route::{gramian_factors, GramianMethod, GramianSolver};
use crate::mor::weighted::{require_schur_form, SchurForm};
use crate::systems::bilinear::Realization;
use crate::systems::interconnect::{closed_loop_weighting, System};
use faer::linalg::solvers::Solve;
use faer::{c64, Mat, MatRef, Par};

/// The closed loop `u = −K y`: the weighting `W` (states `[x_G; x_K]`), the real
/// Schur form `A_w = Z T Zᵀ` and the closed-loop poles (the eigenvalues of `T`,
/// in its diagonal order).
pub struct ClosedLoop {
    pub weight: Realization,
    pub t: Mat<f64>,
    pub z: Mat<f64>,
    pub poles: Vec<c64>,
    /// Every pole in the open left half plane (continuous) or unit disk (discrete).
    pub stable: bool,
}

/// The side on which the reduction error is represented (Table IV.1).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Uncertainty {
    /// `‖(K − K_r) W‖∞`, `W` the input weight.
    Input,
    /// `‖W (K − K_r)‖∞`, `W` the output weight.
    Output,
}

/// Whether every pole is stable in the time domain of `discrete`.
pub fn poles_stable(poles: &[c64], discrete: bool) -> bool {
    poles
        .iter()
        .all(|l| if discrete { l.norm() < 1.0 } else { l.re < 0.0 })
}

/// The loop of `g` with `k` (`u = −K y`): `W`, its Schur form and poles.
///
/// Errors: `InvalidInput` for dimensions or non-finite entries and for an
/// ill-posed loop (`I + D_K D_G` singular, see
/// [`crate::systems::interconnect::closed_loop_weighting`]); `NoConvergence` from the Schur form.
pub fn closed_loop(g: System<'_>, k: System<'_>, discrete: bool, par: Par) -> Result<ClosedLoop> {
    let g = System::new(g.a, g.b, g.c, g.d, "the plant")?;
    let k = System::new(k.a, k.b, k.c, k.d, "the controller")?;
    let weight = closed_loop_weighting(g, k)?;
    let (t, z) = real_schur(weight.0.as_ref(), par)?;
    let poles = eigenvalues(t.as_ref());
    let stable = poles_stable(&poles, discrete);
    Ok(ClosedLoop {
        weight,
        t,
        z,
        poles,
        stable,
    })
}

/// Enns' weighted Gramian factor of the controller by the loop identity (see
/// the module documentation): the rows `x_K` of a Cholesky factor `L_w`
/// (`L_w L_wᵀ = P_w`, resp. `Q_w`) of the loop's controllability Gramian of
/// `(A_w, B_w)` (`Uncertainty::Input`) or observability Gramian of `(A_w, C_w)`
/// (`Output`), `A_w = Z T Zᵀ` the loop's Schur form `schur` from [`closed_loop`]
/// (checked by [`require_schur_form`]). The result `F` (`n_K` rows) has
/// `F Fᵀ = P` (resp. `Q`), Enns' Gramian of `K` with the closed-loop weighting
/// `W` on that side, in the coordinates of `k`.
///
/// Errors: `InvalidInput` for dimensions, non-finite entries, an ill-posed loop
/// or a Schur form of another matrix; `NotStable` for an unstable loop.
pub fn loop_gramian_factor(
    g: System<'_>,
    k: System<'_>,
    schur: SchurForm<'_>,
    uncertainty: Uncertainty,
    discrete: bool,
    par: Par,
) -> Result<Mat<f64>> {
    let g = System::new(g.a, g.b, g.c, g.d, "the plant")?;
    let k = System::new(k.a, k.b, k.c, k.d, "the controller")?;
    let (aw, bw, cw, _) = closed_loop_weighting(g, k)?;
    require_schur_form(aw.as_ref(), schur, "the closed-loop matrix")?;
    let (t, z) = schur;
    let full = match uncertainty {
        Uncertainty::Input => lyapunov_factor_schur(t, z, bw.as_ref(), discrete, par)?,
        Uncertainty::Output => lyapunov_factor_schur_transposed(t, z, cw.as_ref(), discrete, par)?,
    };
    // States [x_G; x_K] (closed_loop_weighting): the controller's rows.
    Ok(full.as_ref().subrows(g.n(), k.n()).to_owned())
}

/// Square-root balancing data of the stable controller `(A, B, C, D)` with one
/// Gramian given as a factor `F` (n rows): `P = F Fᵀ` for `Uncertainty::Input`
/// (the weighted side of compensator reduction, [`loop_gramian_factor`]), the
/// observability Gramian `Q` by the route `solver`
/// ([`crate::mor::route::gramian_factors`]); `Q = F Fᵀ` and `P` by the route for
/// `Output`. The route is recorded in [`Balancer::route`]; on the sign and Smith
/// routes its `hsv_floor` (`2 τ ‖R‖₂ ‖L‖₂`) is rescaled to the given factor
/// (with `‖F‖_F ≥ ‖F‖₂`, an upper estimate).
///
/// Errors: `InvalidInput` for shapes and non-finite entries; `NotStable`
/// (naming the plant, as [`crate::mor::weighted`] does for the system being
/// reduced) for an unstable `A`; those of the route.
#[allow(clippy::too_many_arguments)]
pub fn given_factor_balancer(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    c: MatRef<'_, f64>,
    d: MatRef<'_, f64>,
    given: Uncertainty,
    factor: MatRef<'_, f64>,
    discrete: bool,
    solver: GramianSolver,
    par: Par,
) -> Result<Balancer> {
    let s = System::new(a, b, c, d, "the plant")?;
    let n = s.n();
    require_shape(factor, n, factor.ncols(), "the given Gramian factor")?;
    if !factor.is_all_finite() {
        return Err(GramianError::InvalidInput(
            "the given Gramian factor must not contain NaN or Inf".into(),
        ));
    }
    let f = gramian_factors(a, b, c, discrete, solver, par).map_err(|e| match e {
        GramianError::NotStable(msg) => GramianError::NotStable(format!(
            "the plant (the controller being reduced) must be stable: {msg}"
        )),
        other => other,
    })?;
    let mut route = f.route;
    let top = |r: MatRef<'_, f64>| {
        (0..r.ncols())
            .map(|j| r.col(j).norm_l2())
            .fold(0.0, f64::max)
    };
    let (rc, ro) = match given {
        Uncertainty::Input => {
            if matches!(route.method, GramianMethod::Sign | GramianMethod::Smith) {
                let own = top(f.rc.as_ref());
                if own > 0.0 {
                    route.hsv_floor *= factor.norm_l2() / own;
                }
            }
            (factor.to_owned(), &f.z * &f.ro)
        }
        Uncertainty::Output => {
            if matches!(route.method, GramianMethod::Sign | GramianMethod::Smith) {
                let own = top(f.ro.as_ref());
                if own > 0.0 {
                    route.hsv_floor *= factor.norm_l2() / own;
                }
            }
            (&f.z * &f.rc, factor.to_owned())
        }
    };
    let eye = Mat::<f64>::identity(n, n);
    Ok(Balancer::from_factors_in_basis(a, b, c, d, discrete, eye, rc, ro, par)?.with_route(route))
}

/// `x y` (a new matrix).
fn mul(x: MatRef<'_, f64>, y: MatRef<'_, f64>) -> Mat<f64> {
    x * y
}

/// `[X₁₁ X₁₂; X₂₁ X₂₂]` from four blocks of matching sizes.
fn blocks(
    x11: MatRef<'_, f64>,
    x12: MatRef<'_, f64>,
    x21: MatRef<'_, f64>,
    x22: MatRef<'_, f64>,
) -> Mat<f64> {
    let (r1, c1) = (x11.nrows(), x11.ncols());
    let mut out = Mat::zeros(r1 + x21.nrows(), c1 + x12.ncols());
    out.as_mut().submatrix_mut(0, 0, r1, c1).copy_from(x11);
    out.as_mut()
        .submatrix_mut(0, c1, r1, x12.ncols())
        .copy_from(x12);
    out.as_mut()
        .submatrix_mut(r1, 0, x21.nrows(), c1)
        .copy_from(x21);
    out.as_mut()
        .submatrix_mut(r1, c1, x21.nrows(), x12.ncols())
        .copy_from(x22);
    out
}

/// The real Schur form of `[A₁ A₁₂; 0 A₂]` from those of `A₁` and `A₂`:
/// `Z = diag(Z₁, Z₂)`, `T = [T₁  Z₁ᵀ A₁₂ Z₂; 0  T₂]`.
fn triangular_schur(
    (t1, z1): SchurForm<'_>,
    a12: MatRef<'_, f64>,
    (t2, z2): SchurForm<'_>,
) -> (Mat<f64>, Mat<f64>) {
    let (n1, n2) = (t1.nrows(), t2.nrows());
    let t12 = mul(mul(z1.transpose(), a12).as_ref(), z2);
    let zero = Mat::<f64>::zeros(n2, n1);
    let t = blocks(t1, t12.as_ref(), zero.as_ref(), t2);
    let z = blocks(z1, Mat::zeros(n1, n2).as_ref(), zero.as_ref(), z2);
    (t, z)
}

/// `X⁻¹` of the small loop matrix `I + D₁ D₂` (checked: the loop is well posed).
fn loop_inverse(d1: MatRef<'_, f64>, d2: MatRef<'_, f64>, what: &str) -> Result<Mat<f64>> {
    let m = d1.nrows();
    let x = Mat::<f64>::identity(m, m) + d1 * d2;
    let inv = x.partial_piv_lu().solve(Mat::<f64>::identity(m, m));
    if !inv.as_ref().is_all_finite() || (&x * &inv - Mat::<f64>::identity(m, m)).norm_l2() > 1e-8 {
        return Err(GramianError::InvalidInput(format!(
            "the loop is ill posed: {what} is singular to working precision"
        )));
    }
    Ok(inv)
}

/// `E∞` of Table IV.1 and its peak frequency: the L∞ norm of `(K − K_r) W`
/// (`Uncertainty::Input`) or `W (K − K_r)` (`Output`), `W` the weighting of the
/// loop of `g` with `k` whose Schur form `schur` [`closed_loop`] computed
/// (checked by [`require_schur_form`]); `kr` the reduced controller (any poles:
/// an unstable `K_r` goes through the general norm). Continuous time: `ω_peak`
/// in rad/s; discrete: `θ_peak ∈ [0, π]`. `tol` as in
/// [`crate::mor::minimal::system_norm`].
///
/// Errors: `InvalidInput` for dimensions, non-finite entries, an ill-posed loop
/// or a Schur form of another matrix; those of the norm.
#[allow(clippy::too_many_arguments)]
pub fn reduction_error(
    g: System<'_>,
    k: System<'_>,
    kr: System<'_>,
    schur: SchurForm<'_>,
    uncertainty: Uncertainty,
    discrete: bool,
    tol: f64,
    par: Par,
) -> Result<(f64, f64)> {
    let g = System::new(g.a, g.b, g.c, g.d, "the plant")?;
    let k = System::new(k.a, k.b, k.c, k.d, "the controller")?;
    let kr = System::new(kr.a, kr.b, kr.c, kr.d, "the reduced controller")?;
    if (kr.p(), kr.m()) != (k.p(), k.m()) {
        return Err(GramianError::InvalidInput(format!(
            "the reduced controller must be {}×{} like the controller, got {}×{}",
            k.p(),
            k.m(),
            kr.p(),
            kr.m()
        )));
    }
    let (aw, bw, cw, dw) = closed_loop_weighting(g, k)?;
    require_schur_form(aw.as_ref(), schur, "the closed-loop matrix")?;
    let (tr, zr) = real_schur(kr.a, par)?;
    let kr_schur = (tr.as_ref(), zr.as_ref());
    let (nw, nr) = (aw.nrows(), kr.n());
    let (a, b, c, d, (t, z)) = match uncertainty {
        Uncertainty::Input => {
            let m = g.m();
            let mm = loop_inverse(k.d, g.d, "I + D_K D_G")?;
            // C_s = −M [D_K C_G, C_K]
            let cs = -(&mm
                * blocks(
                    mul(k.d, g.c).as_ref(),
                    k.c,
                    Mat::zeros(0, g.n()).as_ref(),
                    Mat::zeros(0, k.n()).as_ref(),
                ));
            let brcw = mul(kr.b, cw.as_ref());
            let a = blocks(
                kr.a,
                brcw.as_ref(),
                Mat::zeros(nw, nr).as_ref(),
                aw.as_ref(),
            );
            let b = blocks(
                mul(kr.b, dw.as_ref()).as_ref(),
                Mat::zeros(nr, 0).as_ref(),
                bw.as_ref(),
                Mat::zeros(nw, 0).as_ref(),
            );
            let c = blocks(
                (-kr.c.to_owned()).as_ref(),
                (-(&cs + mul(kr.d, cw.as_ref()))).as_ref(),
                Mat::zeros(0, nr).as_ref(),
                Mat::zeros(0, nw).as_ref(),
            );
            let d = Mat::<f64>::identity(m, m) - &mm - mul(kr.d, dw.as_ref());
            let form = triangular_schur(kr_schur, brcw.as_ref(), schur);
            (a, b, c, d, form)
        }
        Uncertainty::Output => {
            let p = g.p();
            let nn = loop_inverse(g.d, k.d, "I + D_G D_K")?;
            // B_so = [−B_G D_K N; B_K N]
            let bso = blocks(
                (-(mul(g.b, k.d) * &nn)).as_ref(),
                Mat::zeros(g.n(), 0).as_ref(),
                (k.b * &nn).as_ref(),
                Mat::zeros(k.n(), 0).as_ref(),
            );
            let bwcr = mul(bw.as_ref(), kr.c);
            let a = blocks(
                aw.as_ref(),
                bwcr.as_ref(),
                Mat::zeros(nr, nw).as_ref(),
                kr.a,
            );
            let b = blocks(
                (&bso + mul(bw.as_ref(), kr.d)).as_ref(),
                Mat::zeros(nw, 0).as_ref(),
                kr.b,
                Mat::zeros(nr, 0).as_ref(),
            );
            let c = blocks(
                (-&cw).as_ref(),
                (-mul(dw.as_ref(), kr.c)).as_ref(),
                Mat::zeros(0, nw).as_ref(),
                Mat::zeros(0, nr).as_ref(),
            );
            let d = Mat::<f64>::identity(p, p) - &nn - mul(dw.as_ref(), kr.d);
            let form = triangular_schur(schur, bwcr.as_ref(), kr_schur);
            (a, b, c, d, form)
        }
    };
    linf_norm_schur(
        a.as_ref(),
        b.as_ref(),
        c.as_ref(),
        d.as_ref(),
        (t.as_ref(), z.as_ref()),
        tol,
        discrete,
        par,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mor::minimal::system_norm;
    use crate::systems::interconnect::{difference, series};
    use crate::systems::norms::Spectrum;
    use rand::rngs::StdRng;
    use rand::{Rng, SeedableRng};
    use rand_distr::StandardNormal;

    fn random(rows: usize, cols: usize, rng: &mut StdRng) -> Mat<f64> {
        Mat::from_fn(rows, cols, |_, _| rng.sample(StandardNormal))
    }

    fn view(s: &Realization) -> System<'_> {
        System {
            a: s.0.as_ref(),
            b: s.1.as_ref(),
            c: s.2.as_ref(),
            d: s.3.as_ref(),
        }
    }

    /// A stable plant (continuous: shifted; discrete: scaled), a stabilizing
    /// controller is not needed for the algebra: the norms below are L∞.
    fn system(n: usize, m: usize, p: usize, discrete: bool, rng: &mut StdRng) -> Realization {
        let mut a = random(n, n, rng) * (0.5 / (n as f64).sqrt());
        if !discrete {
            for i in 0..n {
                a[(i, i)] -= 1.5;
            }
        }
        (
            a,
            random(n, m, rng),
            random(p, n, rng),
            random(p, m, rng) * 0.1,
        )
    }

    /// `(K − K_r) W` and `W (K − K_r)` through [`reduction_error`] against the
    /// plain cascade of [`series`] and [`difference`] (no structure, its own
    /// Schur form in the general norm), continuous and discrete, with
    /// feedthrough terms in `G`, `K` and `K_r`.
    #[test]
    fn reduction_error_matches_the_plain_cascade() {
        let mut rng = StdRng::seed_from_u64(7);
        for discrete in [false, true] {
            let (m, p) = (2, 3);
            let g = system(9, m, p, discrete, &mut rng);
            let mut k = system(7, p, m, discrete, &mut rng);
            // A weak controller: the loop stays stable (the structured path).
            k.1 *= 0.1;
            k.2 *= 0.1;
            k.3 *= 0.1;
            let kr = system(3, p, m, discrete, &mut rng);
            let cl = closed_loop(view(&g), view(&k), discrete, Par::Seq).unwrap();
            assert!(cl.stable);
            let schur = (cl.t.as_ref(), cl.z.as_ref());
            let w = view(&cl.weight);
            let e = difference(view(&k), view(&kr)).unwrap();
            let tol = 1e-10;
            for (side, plain) in [
                (Uncertainty::Input, series(w, view(&e)).unwrap()),
                (Uncertainty::Output, series(view(&e), w).unwrap()),
            ] {
                let got = reduction_error(
                    view(&g),
                    view(&k),
                    view(&kr),
                    schur,
                    side,
                    discrete,
                    tol,
                    Par::Seq,
                )
                .unwrap();
                let (a, b, c, d) = &plain;
                let reference = system_norm(
                    a.as_ref(),
                    b.as_ref(),
                    c.as_ref(),
                    d.as_ref(),
                    tol,
                    Par::Seq,
                    discrete,
                    Spectrum::OffAxis,
                )
                .unwrap();
                assert!(
                    (got.0 - reference.0).abs() <= 1e-8 * reference.0,
                    "{side:?} discrete={discrete}: {got:?} vs {reference:?}"
                );
            }
        }
    }

    /// The loop identity: the controller rows of the loop's Gramian factor give
    /// Enns' cascade Gramians of [`crate::mor::weighted::weighted_gramian`] (the
    /// `K·W` and `W·K` cascades, block by block), continuous and discrete, with
    /// feedthrough terms; and [`given_factor_balancer`] with that factor has the
    /// weighted singular values of [`crate::mor::weighted::weighted_balancer`].
    #[test]
    fn loop_identity_matches_the_cascade_gramians() {
        use crate::mor::weighted::{weighted_balancer, weighted_gramian, Variant, WeightSide};
        let mut rng = StdRng::seed_from_u64(11);
        for discrete in [false, true] {
            let (m, p) = (2, 3);
            let g = system(8, m, p, discrete, &mut rng);
            let mut k = system(6, p, m, discrete, &mut rng);
            k.1 *= 0.1;
            k.2 *= 0.1;
            k.3 *= 0.1;
            let cl = closed_loop(view(&g), view(&k), discrete, Par::Seq).unwrap();
            assert!(cl.stable);
            let schur = (cl.t.as_ref(), cl.z.as_ref());
            let w = view(&cl.weight);
            for side in [Uncertainty::Input, Uncertainty::Output] {
                let f = loop_gramian_factor(view(&g), view(&k), schur, side, discrete, Par::Seq)
                    .unwrap();
                let got = &f * f.transpose();
                let (bc, ws) = match side {
                    Uncertainty::Input => (k.1.as_ref(), WeightSide::Input),
                    Uncertainty::Output => (k.2.as_ref(), WeightSide::Output),
                };
                let reference =
                    weighted_gramian(k.0.as_ref(), bc, w, ws, discrete, Par::Seq).unwrap();
                let err = (&got - &reference).norm_l2() / reference.norm_l2();
                assert!(err < 1e-12, "{side:?} discrete={discrete}: {err:e}");
                let (wi, wo) = match side {
                    Uncertainty::Input => (Some(w), None),
                    Uncertainty::Output => (None, Some(w)),
                };
                let ours = given_factor_balancer(
                    k.0.as_ref(),
                    k.1.as_ref(),
                    k.2.as_ref(),
                    k.3.as_ref(),
                    side,
                    f.as_ref(),
                    discrete,
                    GramianSolver::Schur,
                    Par::Seq,
                )
                .unwrap();
                let cascade = weighted_balancer(
                    k.0.as_ref(),
                    k.1.as_ref(),
                    k.2.as_ref(),
                    k.3.as_ref(),
                    wi,
                    wo,
                    Variant::Enns,
                    discrete,
                    Par::Seq,
                )
                .unwrap();
                let (h1, h2) = (ours.hsv(), cascade.balancer.hsv());
                assert_eq!(h1.len(), h2.len());
                for (x, y) in h1.iter().zip(h2) {
                    assert!((x - y).abs() <= 1e-10 * h2[0], "{h1:?} vs {h2:?}");
                }
            }
        }
        // A factor of the wrong height is refused, never a panic.
        let g = system(4, 1, 1, false, &mut rng);
        let bad = Mat::<f64>::zeros(3, 2);
        assert!(matches!(
            given_factor_balancer(
                g.0.as_ref(),
                g.1.as_ref(),
                g.2.as_ref(),
                g.3.as_ref(),
                Uncertainty::Input,
                bad.as_ref(),
                false,
                GramianSolver::Auto,
                Par::Seq
            ),
            Err(GramianError::InvalidInput(_))
        ));
    }

    /// The structured Schur form of the error system is one: `A Z = Z T`.
    #[test]
    fn triangular_schur_is_a_schur_form() {
        let mut rng = StdRng::seed_from_u64(3);
        let (a1, a2, a12) = (
            random(5, 5, &mut rng),
            random(4, 4, &mut rng),
            random(5, 4, &mut rng),
        );
        let (t1, z1) = real_schur(a1.as_ref(), Par::Seq).unwrap();
        let (t2, z2) = real_schur(a2.as_ref(), Par::Seq).unwrap();
        let (t, z) = triangular_schur(
            (t1.as_ref(), z1.as_ref()),
            a12.as_ref(),
            (t2.as_ref(), z2.as_ref()),
        );
        let a = blocks(
            a1.as_ref(),
            a12.as_ref(),
            Mat::zeros(4, 5).as_ref(),
            a2.as_ref(),
        );
        let res = (&a * &z - &z * &t).norm_l2() / a.norm_l2();
        assert!(res < 1e-13, "residual {res:e}");
        assert!(require_schur_form(a.as_ref(), (t.as_ref(), z.as_ref()), "A").is_ok());
        // A form of another matrix is rejected.
        let other = &a + Mat::<f64>::identity(9, 9);
        assert!(require_schur_form(other.as_ref(), (t.as_ref(), z.as_ref()), "A").is_err());
    }

    #[test]
    fn closed_loop_poles_and_ill_posed_loops() {
        let mut rng = StdRng::seed_from_u64(5);
        let g = system(6, 2, 2, false, &mut rng);
        let k = system(4, 2, 2, false, &mut rng);
        let cl = closed_loop(view(&g), view(&k), false, Par::Seq).unwrap();
        assert_eq!(cl.poles.len(), 10);
        assert_eq!(cl.stable, poles_stable(&cl.poles, false));
        // D_K = −D_G⁻¹: I + D_K D_G = 0.
        let dg = Mat::<f64>::identity(2, 2);
        let g1 = (g.0.clone(), g.1.clone(), g.2.clone(), dg.clone());
        let k1 = (k.0.clone(), k.1.clone(), k.2.clone(), -dg);
        assert!(matches!(
            closed_loop(view(&g1), view(&k1), false, Par::Seq),
            Err(GramianError::InvalidInput(_))
        ));
    }
}
