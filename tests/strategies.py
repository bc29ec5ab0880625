"""Generated inputs for the test suite (hypothesis strategies) and their references.

Shared by ``test_campaign.py`` and ``test_robustness.py``. Every generator draws a
numpy seed and a few structural choices from hypothesis and builds the matrices
with numpy, so examples are cheap, deterministic for a fixed hypothesis seed and
shrink to small sizes.

The ``KNOWN_*`` constants below restrict the generated ranges to what the kernels
handle correctly *today*. Each is a known defect of issue 9, reproduced in
``tests/README.md`` (section "Generated-input campaign"); the lead widens them as
the fixes land. Never widen a property tolerance instead.
"""

from __future__ import annotations

import os
import time
import warnings
from collections import Counter, defaultdict
from dataclasses import dataclass, field

import numpy as np
from hypothesis import HealthCheck, Phase, settings
from hypothesis import strategies as st

import gramian
from gramian.exceptions import InternalError, LinAlgError, LinAlgWarning

# --------------------------------------------------------------- known issues
# Each constant is the widest range that passes on the branch where it was set.

#: Overall scales of the data (entries of A, B, C, Q, …) are drawn from
#: 10^[−K, K] with K = log10 of this. Beyond about 1e±150 the complex Schur form,
#: hinf_norm, lyapunov_factor and the Lyapunov/Sylvester separation tests break
#: (issue 9, helpers A and B). The full campaign range is 1e±300.
KNOWN_SCALE_LIMIT = 1e150  # lifted when the kernels scale, issue 9
#: Entries of the "raw" matrices of the linear-algebra kernels: magnitudes below
#: this are drawn as 0. A 1×1 Lyapunov equation a x + x a = q with a = 8.7e-249
#: is refused as singular ("λ + conj(μ) ≈ 0"), an absolute threshold (issue 9, helper B).
#: Lifted to the full range once the separation test became relative (issue 9).
KNOWN_TINY_ENTRY = 1e-300
#: Spread of the diagonal state scaling applied to systems given to the reductions
#: (10^±s). At 1e±6 schur_bt returns unstable models and BT/HNA exceed their bounds
#: (issue 9, helper A: balancing/equilibration inside every reduction).
#: Fifth round (issue 9): 1e6, the issue's target. The reductions equilibrate; the
#: remaining blocker was lqg_bt's reference: scipy's μ on the badly scaled system with
#: the cancelling cross term Q − S R⁻¹ Sᵀ was up to 1.4e-5 off a 60-digit mpmath
#: solution where ours was 4e-7. The reference is now scipy on the exactly equivalent
#: well-scaled system (Case.unscaled) without the cross term, with its own rounding
#: noise (test_campaign._lqg_reference). Our DARE's residual is now in Joseph's form
#: (Hewer steps 1.5e-4 → 7e-7 on a strongly unstable case).
KNOWN_STATE_SCALING_SPREAD = 1e6  # the target, issue 9
#: Complex matrices of the linear-algebra kernels stay below this scale: a complex
#: 2×2 solve_discrete_lyapunov at 1e150 returns NaN without an exception, a complex
#: 8×8 one at 1e89 returns X = 0 for Q ≠ 0 (scipy: residual at rounding level), the complex
#: Schur form of a real matrix at 1e200 is not unitary and at 1e-200 contains NaN
#: (issue 9, complex Schur path, helper B).
#: Raised to 1e150 with the complex Schur protection (issue 9); lowered to 1e120 after
#: the 10⁴-example run: a complex 8×8 discrete Lyapunov (Stein) equation with entries of
#: `a` ≈ 1e133 and `q` ≈ 1e7 returns X = 0 (the solution is ≈ 1e-259, representable;
#: scipy's residual is smaller). Cause: the complex division of the Stein leaf kernel
#: (num_complex's `/`) formed |1 − λ conj(μ)|², which overflows once |λ μ| > 1e154
#: (quotient 0; NaN at 1e150). Fixed by Smith's division (issue 9, helper C): now
#: KNOWN_SCALE_LIMIT, as for real data (the 1e300 of test_schur's complex output trips
#: the harness's safe_norm, whose complex division by a subnormal maximum overflows).
#: Fifth round: safe_norm takes the moduli first (no complex division by a subnormal
#: maximum); test_schur now runs both forms over the full 1e±300 (1000 examples:
#: ok 949, ValueError 51 for the NaN/Inf inputs). This limit stays for the complex
#: Lyapunov/Sylvester solvers (separation-test products beyond 1e154, not retried).
KNOWN_COMPLEX_SCALE_LIMIT = 1e150
#: Scale of the Riccati data (A's time scale, B, and C with Q = CᵀC): at B ~ 1e75,
#: C ~ 1e37 solve_discrete_are refuses ("the stable subspace basis U₁ is singular")
#: a problem scipy solves; with a cross term S and C ~ 1e9 (‖Q‖ ~ 1e18)
#: solve_continuous_are returns an X whose closed loop has an eigenvalue at
#: Re λ ≈ +4.6e20 without SingularEquationError; solve_discrete_are with E, S and
#: C ~ 1e7 likewise (issue 9, Riccati scaling and the stabilization check, helper C).
#: Fixed: the B ~ 1e75 / C ~ 1e37 refusal came from the rcond test of R + BᵀXB in the
#: residual (no longer a refusal; test_riccati.py), the two non-stabilizing cases are
#: now SingularEquationError (scipy fails on both). Still open, so the limit stays: a
#: DARE whose gain ‖B‖‖C‖/‖R‖^½ passes about 1e8 (‖G‖‖Q‖ ≳ 1e16) is refused
#: ("the symplectic pencil has 8 stable eigenvalues instead of 9", or "U₁ singular")
#: although scipy's QZ solves it: the Cayley matrix (L + M)⁻¹(L − M) of the pencil has
#: a norm of about ‖G‖‖Q‖, so its computed eigenvalues near ±1 are off by O(1). E.g.
#: build_are(build_case(seed=4294967295, n=9, m=1, p=4, kind='unstable', discrete=True,
#: exp_b=4, exp_c=4), seed=345, r_exp=1, use_e=False, use_s=True, discrete=True); in a
#: 800-problem stress (R = rrᵀ + 10^k I, Q = CᵀC, ‖B‖, ‖C‖ = 10^(−7…7)) 7 of 16 such
#: refusals remain with the fallbacks (the other Cayley map, then the doubling of
#: riccati/doubling.rs), none at gain ≤ 1e8; the example above is one of them.
#: The CARE passes the campaign at 1e150 (1000 examples).
#: Fifth round: the Hamiltonian/symplectic blocks are also norm-scaled (‖G‖ = ‖Q‖,
#: riccati/scaling.rs), which solves barely stabilizable CAREs that were refused
#: (‖X‖ = 5e18); the DARE reproducer above is still refused at every gain 1e4…1e40
#: (scipy solves it at 1e4 and fails from 1e6 on), so this limit now applies to the
#: DARE only and the CARE has its own, KNOWN_CARE_SCALE_LIMIT.
#: Sixth round (QZ on the extended pencil, riccati/extended.rs, as the fallback and the
#: check of an ill-conditioned Cayley solution): the large-gain refusals are solved
#: (the filter DARE of recipe seed=277 at ‖B‖ ≈ ‖C‖ ≈ 3e3 to 1e-13; the test_riccati
#: campaign passes at 3e3 with 2000 examples). Raised to 3e3, not further: at 1e4 the
#: campaign meets build_are(build_case(seed=0, n=3, m=3, p=1, kind='random',
#: discrete=True, structure='unobservable', exp_b=4, exp_c=4), seed=4, r_exp=0,
#: use_e=False, use_s=False, discrete=True), where our X agrees with scipy's to 3.6e-16
#: but R + BᵀXB has condition 3e16, so the campaign's closed loop A − B K from
#: np.linalg.solve is 2.67 from ours and 0.64 from scipy's (stabilization is not
#: determined by X to working precision); at 1e6 near-circle pencils whose eigenvalue
#: count (0.9963 against 1.0016) depends on rounding (seed=2, n=15, m=4, kind='on_axis',
#: exp_b=6, time_exp=-6, seed=21671, r_exp=-3) are refused where scipy's LAPACK QZ
#: happens to count right (tests/test_riccati_qz.py, issue 9).
KNOWN_ARE_SCALE_LIMIT = 3e3  # the campaign's closed-loop check needs R + BᵀXB well conditioned
#: Scale of the CARE data in the campaign (see KNOWN_ARE_SCALE_LIMIT): the general
#: KNOWN_SCALE_LIMIT (issue 9, fifth round).
KNOWN_CARE_SCALE_LIMIT = KNOWN_SCALE_LIMIT
#: hinf_norm of a system with no inputs or no outputs panics (InternalError;
#: issue 9, helper A): the campaign gives hinf_norm m, p ≥ this.
#: Now 0: m = 0 / p = 0 give the documented norm 0 (issue 9).
KNOWN_HINF_MIN_IO = 0
#: h2_norm squares ‖C L‖_F before the square root: it overflows to inf (with a
#: RuntimeWarning) once ‖G‖₂ passes about 1e154, and underflows to 0.0 below about
#: 1e-162 (an exact 0 for a nonzero system; issue 9, system scaling, helper A).
#: The h2_norm campaign keeps the B, C and time scales below this.
#: Raised to 1e150 once h2_norm scales before squaring (issue 9).
KNOWN_H2_SCALE_LIMIT = 1e150
#: The gain scale of generated systems (product of the B and C scales, 10^(kB + kC))
#: stayed within 10^±120 until the bidiagonal SVD (scaled by a power of 2) and the
#: gain scaling of the Hankel-norm steps; now the full 10^±300. Before: at B ~ 1e75, C ~ 1e150 the reductions raise "SVD of the
#: Gramian factor product did not converge", at a gain of 1e-150
#: hankel_norm_approximation raises "the SVD of C₂ did not converge" (ConvergenceError)
#: and shifted_bt at 1e-209 returns a model with a pole right of the shift, all on
#: well-conditioned systems (issue 9, system scaling, helpers A and D).
KNOWN_GAIN_LIMIT = 1e300  # lifted when the reductions scale B and C, issue 9
#: solve_discrete_are with more inputs than states (R + BᵀXB then has rank-deficient
#: BᵀXB) and a large B refuses with "R + Bᵀ X B is singular or too ill-conditioned"
#: (rcond 1e-16) where scipy's solution is accurate and stabilizing
#: (issue 9, Riccati, helper C). For m > n the campaign keeps ‖B‖ below this.
#: Fixed (no rcond refusal of R + BᵀXB; test_dare_wide_b_closed_form): passes the
#: campaign at 1e50 with KNOWN_ARE_SCALE_LIMIT = 1e150. Not raised further than
#: 1e7: above ‖B‖²‖X‖/‖R‖ ≈ 1e16 the campaign's own check (np.linalg.solve of
#: R + BᵀXB) raises "Singular matrix", and the large-gain DARE refusals above apply.
KNOWN_DARE_WIDE_B_LIMIT = 1e7  # the campaign's check needs R + BᵀXB solvable, issue 9
#: lqg_bt's characteristic values μ² are compared with scipy's to 1e-5 relative, or to
#: 10 ε cond (cond: the larger condition number of scipy's DARE solutions X, Y) up to
#: KNOWN_LQG_ILL_RTOL when that is larger: our DARE (Cayley route) is up to 50× less
#: accurate than scipy's (QZ on the extended pencil) on ill-conditioned equations.
#: Recipes, against 45-digit mpmath solutions (Newton-refined):
#: build_case(seed=4294967295, n=19, m=2, p=1, kind='unstable', discrete=True,
#: with_d=True, spread=3.248, order='F'): cond Y = 2.6e16, our Y 1.4e-5 off, scipy's
#: 4.7e-6; μ₁² ours 9e-5, scipy 5e-6 off (scipy's tail μ² off by factors up to 1e11,
#: ours by at most 4.5). build_case(seed=15474040, n=9, m=1, p=4, kind='unstable',
#: discrete=True, with_d=True, spread=3.721, exp_b=1, exp_c=-1, time_exp=-1,
#: order='F'): cond X = 4.9e11, our X 1.7e-4 off, scipy's 7.5e-6; μ₁² ours 4e-4,
#: scipy 7e-6 off. Lifted when the DARE uses QZ on the extended pencil (issue 9).
KNOWN_LQG_ILL_RTOL = 1e-3
#: Largest generated order; the full range of the issue is 0…40.
MAX_N = 40

FULL_SCALE_LIMIT = 1e300

EPS = float(np.finfo(float).eps)

# ------------------------------------------------------------------ budgets

#: Examples per campaign test: small in CI, GRAMIAN_CAMPAIGN_EXAMPLES for a long run.
LARGE_BUDGET = int(os.environ.get("GRAMIAN_CAMPAIGN_EXAMPLES", "0") or 0)
CI_EXAMPLES = 25


def campaign_settings(ci_examples: int = CI_EXAMPLES):
    """hypothesis settings: derandomized (a fixed seed), no deadline, bounded budget."""
    return settings(
        max_examples=LARGE_BUDGET or ci_examples,
        deadline=None,
        derandomize=True,
        database=None,
        suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large,
                               HealthCheck.filter_too_much],
        print_blob=True,
        # GRAMIAN_CAMPAIGN_NOSHRINK=1: report the first failing example as drawn (fast
        # triage of a long run; the recipe in the message reproduces it).
        phases=[Phase.explicit, Phase.reuse, Phase.generate]
        if os.environ.get("GRAMIAN_CAMPAIGN_NOSHRINK") else list(Phase),
    )


# ----------------------------------------------------------------- outcomes

#: Exceptions a public function may raise on bad or hopeless input.
DOCUMENTED = (ValueError, LinAlgError)


@dataclass
class Outcomes:
    """Counts calls and outcome classes per public function; remembers the slowest call."""

    calls: Counter = field(default_factory=Counter)
    classes: dict = field(default_factory=lambda: defaultdict(Counter))
    slowest: dict = field(default_factory=dict)

    def record(self, name: str, outcome: str, seconds: float, what: str) -> None:
        self.calls[name] += 1
        self.classes[name][outcome] += 1
        if seconds > self.slowest.get(name, (0.0, ""))[0]:
            self.slowest[name] = (seconds, what)

    def report(self) -> str:
        lines = [f"{'function':34s} {'calls':>7s}  slowest  outcome classes"]
        for name in sorted(self.calls):
            classes = ", ".join(f"{k} {v}" for k, v in self.classes[name].most_common())
            sec, what = self.slowest[name]
            lines.append(f"{name:34s} {self.calls[name]:7d} {sec:7.3f}s  {classes}")
            lines.append(f"{'':34s} {'':7s}  slowest call: {what}")
        total = sum(self.calls.values())
        lines.append(f"total calls: {total}")
        return "\n".join(lines)


OUTCOMES = Outcomes()


#: numpy's floating-point warnings: an overflow or NaN inside a public function.
_FLOATING_POINT = ("overflow encountered", "invalid value encountered", "divide by zero encountered",
                   "underflow encountered")


class Undocumented(AssertionError):
    """A public function raised something it does not document (or a panic)."""


def call(name: str, fn, *args, what: str = "", warned: list | None = None, **kwargs):
    """Run ``fn(*args, **kwargs)``; return ``(result, None)`` or ``(None, exception)``.

    Documented exceptions (ValueError, LinAlgError subclasses) are returned for the
    caller to judge; the names of the LinAlgWarning / RuntimeWarning classes raised
    are appended to ``warned`` when it is given (a warned result may be judged
    by the accuracy the warning states); InternalError (a Rust panic) and every
    other exception fail the test. Warnings other than LinAlgWarning and
    gramian's documented RuntimeWarnings fail too.
    """
    t0 = time.perf_counter()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            result = fn(*args, **kwargs)
        except InternalError as exc:
            OUTCOMES.record(name, "InternalError", time.perf_counter() - t0, what)
            raise Undocumented(f"{name}: a panic reached Python: {exc}") from exc
        except DOCUMENTED as exc:
            OUTCOMES.record(name, type(exc).__name__, time.perf_counter() - t0, what)
            return None, exc
        except Exception as exc:
            OUTCOMES.record(name, f"undocumented {type(exc).__name__}", time.perf_counter() - t0, what)
            raise Undocumented(f"{name}: undocumented {type(exc).__name__}: {exc}") from exc
    elapsed = time.perf_counter() - t0
    kinds = sorted({w.category.__name__ for w in caught})
    for w in caught:
        if not issubclass(w.category, (LinAlgWarning, RuntimeWarning)) or (
            w.category is RuntimeWarning and str(w.message).startswith(_FLOATING_POINT)
        ):
            OUTCOMES.record(name, f"undocumented {w.category.__name__}", elapsed, what)
            raise Undocumented(f"{name}: undocumented warning {w.category.__name__}: {w.message} "
                               f"({w.filename}:{w.lineno})")
    OUTCOMES.record(name, "ok" + "".join(f"+{k}" for k in kinds), elapsed, what)
    if warned is not None:
        warned.extend(kinds)
    return result, None


# ------------------------------------------------------------- primitives

def seeds():
    return st.integers(0, 2**32 - 1)


def orders(max_n: int = MAX_N):
    """n in 0…max_n, small sizes much more often (they are where edge cases live)."""
    return st.one_of(st.integers(0, 4), st.integers(0, 10), st.integers(0, max_n))


def exponents(limit: float = KNOWN_SCALE_LIMIT):
    """Decimal exponents k of an overall scale 10^k, biased to 0 and the extremes."""
    k = int(np.floor(np.log10(limit)))
    return st.one_of(st.just(0), st.integers(-k, k), st.sampled_from([-k, k, -k // 2, k // 2]))


def layout(x: np.ndarray, kind: str) -> np.ndarray:
    """The same values in C order, Fortran order, or as a strided view."""
    if kind == "F":
        return np.asfortranarray(x)
    if kind == "strided":
        big = np.zeros((2 * x.shape[0] + 1, 2 * x.shape[1] + 1), dtype=x.dtype)
        big[1::2, 1::2] = x
        return big[1::2, 1::2]
    return np.ascontiguousarray(x)


def as_dtype(x: np.ndarray, kind: str) -> np.ndarray:
    """`x` in another dtype: 'int' rounds to integers in −5…5 (the caller uses the rounded
    values), 'float32' casts when the values are in float32's range (else float64)."""
    big = float(np.abs(x).max()) if x.size else 0.0
    if kind == "int":
        return np.rint(5 * (x.real / big)).astype(np.int64) if big > 0 else np.zeros(x.shape, np.int64)
    if kind == "float32":
        small = np.abs(x[x != 0]).min() if np.any(x != 0) else 1.0
        return x.astype(np.float32) if big < 1e37 and small > 1e-37 else x
    if kind == "complex":
        return x.astype(np.complex128)
    return x


def dress(x: np.ndarray, dtype: str, order: str) -> tuple[np.ndarray, np.ndarray]:
    """``(argument, reference)``: the array as passed and its exact float64/complex128 value."""
    arg = layout(as_dtype(x, dtype), order)
    ref = np.asarray(arg, dtype=np.complex128 if np.iscomplexobj(arg) else np.float64)
    return arg, ref


dtypes_real = st.sampled_from(["float64", "float64", "int", "float32"])
dtypes_any = st.sampled_from(["float64", "float64", "int", "float32", "complex"])
layouts = st.sampled_from(["C", "F", "strided"])


def raw_matrix(rng: np.random.Generator, rows: int, cols: int, style: str) -> np.ndarray:
    """A matrix of one of several entry styles (integers, normal, wide range, sparse)."""
    if style == "int":
        return rng.integers(-5, 6, (rows, cols)).astype(float)
    if style == "wide":  # entries spanning many orders of magnitude
        exps = rng.uniform(-8, 8, (rows, cols))
        return rng.standard_normal((rows, cols)) * 10.0**exps
    if style == "sparse":
        return rng.standard_normal((rows, cols)) * (rng.random((rows, cols)) < 0.2)
    if style == "zero":
        return np.zeros((rows, cols))
    return rng.standard_normal((rows, cols))


entry_styles = st.sampled_from(["normal", "normal", "int", "wide", "sparse", "zero"])


def clip_tiny(x: np.ndarray) -> np.ndarray:
    """Entries below KNOWN_TINY_ENTRY (relative to 1) set to zero (known issue)."""
    x = x.copy()
    x[np.abs(x) < KNOWN_TINY_ENTRY] = 0.0
    return x


# ---------------------------------------------------------------- spectra

SPECTRA = ["random", "defective", "nearly_defective", "repeated", "on_axis", "near_axis",
           "unstable", "integrator"]


def spectrum_matrix(rng: np.random.Generator, n: int, kind: str, *, stable_margin: float = 0.1) -> np.ndarray:
    """A real block matrix J with a spectrum of the given kind (continuous time).

    'random': stable, Re λ ≤ −margin; 'defective': Jordan blocks; 'nearly_defective':
    Jordan blocks with 1e-8 perturbations; 'repeated': one eigenvalue several times
    (diagonalizable); 'on_axis': undamped modes ±jω and 0; 'near_axis': Re λ ≈ −1e-9;
    'unstable': some Re λ > 0; 'integrator': a chain of integrators.
    """
    if n == 0:
        return np.zeros((0, 0))
    blocks = []
    k = 0
    while k < n:
        room = n - k
        if kind in ("defective", "nearly_defective") and room >= 2:
            size = int(rng.integers(2, min(room, 4) + 1))
            lam = -rng.uniform(stable_margin, 3.0)
            j = lam * np.eye(size) + np.diag(np.ones(size - 1), 1)
            if kind == "nearly_defective":
                j = j + 1e-8 * np.diag(rng.standard_normal(size))
            blocks.append(j)
            k += size
        elif kind == "repeated":
            blocks.append(np.array([[-1.0]]))
            k += 1
        elif kind in ("on_axis", "near_axis") and room >= 2 and rng.random() < 0.7:
            w = rng.uniform(0.5, 5.0)
            re = 0.0 if kind == "on_axis" else -1e-9
            blocks.append(np.array([[re, w], [-w, re]]))
            k += 2
        elif kind == "on_axis" and rng.random() < 0.3:
            blocks.append(np.array([[0.0]]))
            k += 1
        elif kind == "unstable" and rng.random() < 0.4:
            if room >= 2 and rng.random() < 0.5:
                re, w = rng.uniform(0.1, 2.0), rng.uniform(0.5, 3.0)
                blocks.append(np.array([[re, w], [-w, re]]))
                k += 2
            else:
                blocks.append(np.array([[rng.uniform(0.1, 3.0)]]))
                k += 1
        elif kind == "integrator":
            size = room
            blocks.append(np.diag(np.ones(size - 1), 1))
            k += size
        elif room >= 2 and rng.random() < 0.5:
            re, w = -rng.uniform(stable_margin, 3.0), rng.uniform(0.1, 5.0)
            blocks.append(np.array([[re, w], [-w, re]]))
            k += 2
        else:
            blocks.append(np.array([[-rng.uniform(stable_margin, 3.0)]]))
            k += 1
    from scipy.linalg import block_diag

    return block_diag(*blocks)


def similarity(rng: np.random.Generator, n: int, cond: float = 10.0) -> np.ndarray:
    """A random matrix with condition number ≈ `cond` (orthogonal × graded × orthogonal)."""
    if n == 0:
        return np.zeros((0, 0))
    q1, _ = np.linalg.qr(rng.standard_normal((n, n)))
    q2, _ = np.linalg.qr(rng.standard_normal((n, n)))
    return q1 @ np.diag(np.logspace(0, np.log10(cond), n)) @ q2


def cayley(a: np.ndarray) -> np.ndarray:
    """Continuous → discrete spectrum, z = (1 + s)/(1 − s): LHP → disc, axis → circle."""
    n = a.shape[0]
    return np.linalg.solve(np.eye(n) - a, np.eye(n) + a) if n else a


# ---------------------------------------------------------------- systems

@dataclass
class Case:
    """A generated system: the matrices as passed and their float64 reference values."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    dt: float | None
    kind: str
    args: tuple = ()
    recipe: str = ""
    #: The diagonal state scaling d of the build (A = d⁻¹ A₀ d, B = d⁻¹ B₀, C = C₀ d), or
    #: None: :meth:`unscaled` undoes it for references computed on the well-scaled system.
    state_scaling: np.ndarray | None = None

    def __repr__(self):
        # The recipe rebuilds the example; the matrices' repr (up to 40 × 40 of
        # them) would trip hypothesis's "overly large repr" warning on a failure.
        return self.recipe or f"Case(kind={self.kind!r}, n={self.n})"

    def _repr_pretty_(self, printer, cycle):  # hypothesis's printer prefers this
        printer.text(repr(self))

    @property
    def n(self):
        return self.A.shape[0]

    @property
    def m(self):
        return self.B.shape[1]

    @property
    def p(self):
        return self.C.shape[0]

    def unscaled(self):
        """(A₀, B₀, C₀, D) = (d A d⁻¹, d B, C d⁻¹, D): the reference values with the state
        scaling undone, an equivalent system (the same transfer function, Gramian
        products and characteristic values up to similarity) in the well-scaled
        coordinates of the build (each entry rounded once)."""
        d = self.state_scaling
        if d is None:
            return self.A, self.B, self.C, self.D
        return self.A * d[:, None] / d[None, :], self.B * d[:, None], self.C / d[None, :], self.D

    def system(self):
        """The reference system (float64 copies)."""
        return gramian.StateSpace(self.A, self.B, self.C, self.D, dt=self.dt)

    @property
    def given(self):
        """The system as passed to a public function: an (A, B, C, D) tuple of the
        dressed arrays in continuous time, a StateSpace of them in discrete time."""
        if self.dt is None:
            return self.args
        return gramian.StateSpace(*self.args, dt=self.dt)


@st.composite
def systems(draw, *, kinds=None, discrete=None, max_n=MAX_N, min_io=0, max_io=4,
            state_scaling=True, scale_limit=KNOWN_SCALE_LIMIT, stable_margin=0.1):
    """A system with a chosen spectrum, (un)controllable/observable modes, D ≠ 0,
    dtype and layout; ``Case.args`` are the arguments as passed, ``Case.A…D`` the values.

    ``Case.recipe`` is a :func:`build_case` call that rebuilds the example.
    """
    params = dict(
        seed=draw(seeds()),
        n=draw(orders(max_n)),
        m=draw(st.integers(min_io, max_io)),
        p=draw(st.integers(min_io, max_io)),
        kind=draw(st.sampled_from(SPECTRA if kinds is None else kinds)),
        discrete=draw(st.booleans()) if discrete is None else discrete,
        structure=draw(st.sampled_from(["full", "full", "uncontrollable", "unobservable"])),
        with_d=draw(st.booleans()),
        spread=round(draw(st.floats(0, np.log10(KNOWN_STATE_SCALING_SPREAD))), 3) if state_scaling else 0.0,
        exp_b=draw(exponents(scale_limit)),
        exp_c=draw(exponents(scale_limit)),
        time_exp=draw(exponents(min(scale_limit, 1e100))),
        dtype=draw(dtypes_real),
        order=draw(layouts),
        stable_margin=stable_margin,
    )
    gain = int(np.floor(np.log10(KNOWN_GAIN_LIMIT)))
    params["exp_c"] = int(np.clip(params["exp_c"], -gain - params["exp_b"], gain - params["exp_b"]))
    # continuous time: B and C are also multiplied by √α = 10^(time_exp/2); keep the
    # resulting entries within the scale limit too
    k = int(np.floor(np.log10(scale_limit)))
    if not params["discrete"]:
        half = params["time_exp"] // 2
        params["exp_b"] = int(np.clip(params["exp_b"], -k - half, k - half))
        params["exp_c"] = int(np.clip(params["exp_c"], -k - half, k - half))
    return build_case(**params)


def build_case(*, seed, n, m, p, kind, discrete, structure="full", with_d=False, spread=0.0,
               exp_b=0, exp_c=0, time_exp=0, dtype="float64", order="C", stable_margin=0.1) -> Case:
    """The system of one campaign example (see :func:`systems`), rebuilt from its recipe."""
    rng = np.random.default_rng(seed)
    j = spectrum_matrix(rng, n, kind, stable_margin=stable_margin)
    b = rng.standard_normal((n, m))
    c = rng.standard_normal((p, n))
    # J is upper triangular: span(e_1 … e_k) is invariant, so B with zero trailing
    # rows leaves the trailing modes unreachable, C with zero leading columns
    # leaves the leading modes unobservable.
    if structure == "uncontrollable" and n:
        b[n - max(1, n // 3):] = 0.0
    if structure == "unobservable" and n:
        c[:, : max(1, n // 3)] = 0.0
    v = similarity(rng, n)
    a = v @ j @ np.linalg.solve(v, np.eye(n)) if n else j
    b = v @ b
    c = c @ np.linalg.solve(v, np.eye(n)) if n else c
    if discrete:
        a = cayley(a)
    # time scale (continuous only: keeps the HSVs), input and output scales, state scaling
    if not discrete:
        alpha = 10.0**time_exp
        a = alpha * a
        b, c = np.sqrt(alpha) * b, np.sqrt(alpha) * c
    b = b * 10.0**exp_b
    c = c * 10.0**exp_c
    dscale = None
    if n and spread > 0:
        dscale = 10.0 ** rng.uniform(-spread, spread, n)
        a = a / dscale[:, None] * dscale[None, :]
        b, c = b / dscale[:, None], c * dscale[None, :]
    d = rng.standard_normal((p, m)) * 10.0 ** (exp_b + exp_c) if with_d else np.zeros((p, m))
    if dtype == "int":  # integer data: a fresh integer system of the same shape
        a = rng.integers(-2, 3, (n, n)).astype(float)
        if kind in ("random", "defective", "nearly_defective", "repeated"):
            # stable by Gershgorin (continuous); nilpotent, i.e. defective at 0 (discrete)
            a = np.triu(a, 1) if discrete else a - (2 * n + 1) * np.eye(n)
        b = rng.integers(-3, 4, (n, m)).astype(float)
        c = rng.integers(-3, 4, (p, n)).astype(float)
        d = rng.integers(-2, 3, (p, m)).astype(float) if with_d else np.zeros((p, m))
        dscale = None
    args = tuple(layout(as_dtype(x, dtype), order) for x in (a, b, c, d))
    ref = tuple(np.asarray(x, dtype=np.float64) for x in args)
    if not all(np.isfinite(x).all() for x in ref):  # float32 overflow: use the float64 data
        args, ref = tuple(layout(x, order) for x in (a, b, c, d)), (a, b, c, d)
    recipe = (f"build_case(seed={seed}, n={n}, m={m}, p={p}, kind={kind!r}, discrete={discrete}, "
              f"structure={structure!r}, with_d={with_d}, spread={spread}, exp_b={exp_b}, "
              f"exp_c={exp_c}, time_exp={time_exp}, dtype={dtype!r}, order={order!r})")
    return Case(*ref, dt=1.0 if discrete else None, kind=kind, args=args, recipe=recipe,
                state_scaling=dscale)


# ------------------------------------------------------------- references

def transfer(a, b, c, d, points) -> np.ndarray:
    """``C (zI − A)⁻¹ B + D`` at each point, batched numpy solves (independent of the core)."""
    points = np.asarray(points, dtype=complex)
    n = a.shape[0]
    if n == 0:
        return np.broadcast_to(d.astype(complex), (len(points),) + d.shape).copy()
    lhs = points[:, None, None] * np.eye(n)[None] - a[None].astype(complex)
    rhs = np.broadcast_to(b.astype(complex), (len(points),) + b.shape)
    with np.errstate(all="ignore"):
        try:
            x = np.linalg.solve(lhs, rhs)
        except np.linalg.LinAlgError:  # a point on a pole: G is infinite there
            x = np.empty(rhs.shape, dtype=complex)
            for k in range(len(points)):
                try:
                    x[k] = np.linalg.solve(lhs[k], rhs[k])
                except np.linalg.LinAlgError:
                    x[k] = np.inf
        return c[None] @ x + d[None]


def sigma_max(values: np.ndarray) -> np.ndarray:
    """Largest singular value of each (p, m) matrix."""
    if values.shape[1] == 0 or values.shape[2] == 0:
        return np.zeros(values.shape[0])
    # a point on a pole (inf, or nan from inf · 0 in C (sI − A)⁻¹ B): G is infinite there
    finite = np.isfinite(values).all(axis=(1, 2))
    out = np.full(values.shape[0], np.inf)
    out[finite] = np.linalg.norm(values[finite], ord=2, axis=(1, 2))
    return out


def axis_points(a: np.ndarray, dt, count: int = 400) -> np.ndarray:
    """Points on the stability boundary (jω or e^{jθ}) spanning the dynamics of `a`."""
    if dt is not None:
        return np.exp(1j * np.linspace(0.0, np.pi, count))
    lam = np.abs(np.linalg.eigvals(a)) if a.shape[0] else np.zeros(0)
    lam = lam[lam > 0]
    lo = np.log10(lam.min()) - 2 if lam.size else -3
    hi = np.log10(lam.max()) + 2 if lam.size else 3
    return 1j * np.concatenate([[0.0], np.logspace(lo, hi, count)])


def evaluation_noise(g, points, seed: int = 0) -> float:
    """How well numpy can evaluate G at `points` in the given realization: max σ of the
    difference to the same G in a random orthogonal basis (the resolvent of e.g. a
    nilpotent integer matrix is so ill-conditioned that this is far above ε‖G‖)."""
    n = g[0].shape[0]
    if n == 0:
        return 0.0
    q, _ = np.linalg.qr(np.random.default_rng(seed).standard_normal((n, n)))
    h = (q.T @ g[0] @ q, q.T @ g[1], g[2] @ q, g[3])
    with np.errstate(all="ignore"):
        diff = transfer(*g, points) - transfer(*h, points)
    if not np.isfinite(diff).all():
        # the rotated realization cannot be evaluated at all (e.g. a 3-state integrator
        # chain at time scale 1e100, points at 1e94: rounding moves its eigenvalues by
        # (ε‖A‖)^(1/3) ≈ |z|): no digit of numpy's value of G there is reliable
        return np.inf
    return float(sigma_max(diff).max())


def grid_error(g, r, dt, count: int = 400) -> float:
    """max σ(G − G_r) on a dense grid of the boundary, refined around the peak.

    `g`, `r`: tuples (A, B, C, D). A lower estimate of ‖G − G_r‖∞, so a value above
    a promised bound (plus the evaluation noise of both realizations, see
    :func:`evaluation_noise`) is a proven violation.
    """
    pts = axis_points(g[0], dt, count)
    def err(points):
        return sigma_max(transfer(*g, points) - transfer(*r, points))
    e = err(pts)
    k = int(np.argmax(e))
    lo, hi = pts[max(k - 1, 0)], pts[min(k + 1, len(pts) - 1)]
    if dt is None:
        fine = 1j * np.linspace(lo.imag, hi.imag, 200)
    else:
        fine = np.exp(1j * np.linspace(np.angle(lo), np.angle(hi), 200))
    return float(max(e.max(), err(fine).max()))


def is_stable(a: np.ndarray, dt, margin: float = 0.0) -> bool:
    """Asymptotic stability by numpy's eigenvalues (margin relative to ‖A‖)."""
    if a.shape[0] == 0:
        return True
    lam = np.linalg.eigvals(a)
    if dt is None:
        return bool(lam.real.max() < -margin * np.linalg.norm(a, 1))
    return bool(np.abs(lam).max() < 1 - margin)


def safe_norm(x) -> float:
    """Frobenius norm without under/overflow of the squares (on the float64 moduli: a
    complex or float32 array divided by a subnormal maximum would overflow)."""
    mag = np.abs(np.asarray(x)).astype(np.float64)
    big = float(mag.max()) if mag.size else 0.0
    return float(big * np.linalg.norm(mag / big)) if big > 0 and np.isfinite(big) else big
