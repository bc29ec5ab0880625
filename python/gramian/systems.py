"""The state-space system type and conversion from other libraries' systems."""

from __future__ import annotations

import numbers

import numpy as np

from ._validation import as_matrix

__all__ = ["StateSpace", "as_statespace", "error_system", "equilibrate"]


class StateSpace:
    """A linear time-invariant system in state-space form.

    Continuous time (``dt=None``): ``ẋ = A x + B u``, ``y = C x + D u``.
    Discrete time (``dt > 0``): ``x[k+1] = A x[k] + B u[k]``, ``y[k] = C x[k] + D u[k]``.

    Parameters
    ----------
    A : (n, n) array_like
    B : (n, m) array_like
    C : (p, n) array_like
    D : (p, m) array_like, optional
        Zero when omitted.
    dt : float, optional, keyword-only
        Sampling time; None for continuous time.
    """

    __slots__ = ("A", "B", "C", "D", "dt")

    def __init__(self, A, B, C, D=None, *, dt=None):
        a = _real_matrix(A, "A", ndmin=2)
        if a.shape[0] != a.shape[1]:
            raise ValueError(f"A must be square, got shape {a.shape}")
        n = a.shape[0]
        b = _real_matrix(B, "B", rows=n)
        c = _real_matrix(C, "C", cols=n)
        m, p = b.shape[1], c.shape[0]
        d = np.zeros((p, m)) if D is None else _real_matrix(D, "D", rows=p, cols=m)
        if b.shape[0] != n:
            raise ValueError(f"B must have {n} rows (the order of A), got shape {b.shape}")
        if c.shape[1] != n:
            raise ValueError(f"C must have {n} columns (the order of A), got shape {c.shape}")
        if d.shape != (p, m):
            raise ValueError(f"D must have shape {(p, m)} (outputs × inputs), got {d.shape}")
        self.A, self.B, self.C, self.D = a, b, c, d
        self.dt = _check_dt(dt)

    # ---------------------------------------------------------------- shape
    @property
    def n(self) -> int:
        """Number of states."""
        return self.A.shape[0]

    @property
    def m(self) -> int:
        """Number of inputs."""
        return self.B.shape[1]

    @property
    def p(self) -> int:
        """Number of outputs."""
        return self.C.shape[0]

    @property
    def is_discrete(self) -> bool:
        """True for a discrete-time system."""
        return self.dt is not None

    def __repr__(self) -> str:
        domain = "continuous" if self.dt is None else f"discrete, dt={self.dt}"
        return f"StateSpace(n={self.n}, m={self.m}, p={self.p}, {domain})"

    # ------------------------------------------------------------- analysis
    def poles(self) -> np.ndarray:
        """Eigenvalues of A, from the core's real Schur form (in its diagonal order,
        a complex pair with the positive imaginary part first)."""
        return schur_poles(self.A)

    def is_stable(self) -> bool:
        """Asymptotic stability: Re λ < 0 (continuous) or |λ| < 1 (discrete)."""
        poles = self.poles()
        if poles.size == 0:
            return True
        if self.dt is None:
            return bool(np.max(poles.real) < 0)
        return bool(np.max(np.abs(poles)) < 1)

    def __call__(self, s):
        """Transfer matrix ``G(s) = C (sI − A)⁻¹ B + D`` at complex point(s) `s`.

        A scalar gives a (p, m) array, an array of k points a (k, p, m) array.
        """
        s_arr = np.asarray(s, dtype=complex)
        values = _evaluate(self, s_arr.reshape(-1))
        return values[0] if s_arr.ndim == 0 else values

    def freqresp(self, w) -> np.ndarray:
        """Frequency response at angular frequencies `w` (rad/s): shape (len(w), p, m).

        Evaluates G(jω) in continuous time and G(e^{jω·dt}) in discrete time.
        """
        w = np.asarray(w, dtype=float).reshape(-1)
        s = 1j * w if self.dt is None else np.exp(1j * w * self.dt)
        return _evaluate(self, s)

    # ---------------------------------------------------------- conversion
    def to_control(self):
        """The same system as a ``control.StateSpace`` (python-control)."""
        import control

        return control.ss(self.A, self.B, self.C, self.D, 0 if self.dt is None else self.dt)

    @classmethod
    def from_control(cls, sys) -> "StateSpace":
        """Convert a python-control ``StateSpace`` or ``TransferFunction``."""
        import control

        if not isinstance(sys, control.StateSpace):
            sys = control.ss(sys)
        dt = sys.dt
        if dt is True:
            raise ValueError("the python-control system has an unspecified sampling time (dt=True); set dt")
        return cls(sys.A, sys.B, sys.C, sys.D, dt=None if not dt else float(dt))

    def to_scipy(self):
        """The same system as a ``scipy.signal.StateSpace``."""
        import scipy.signal as sig

        if self.dt is None:
            return sig.StateSpace(self.A, self.B, self.C, self.D)
        return sig.StateSpace(self.A, self.B, self.C, self.D, dt=self.dt)


def schur_poles(a: np.ndarray) -> np.ndarray:
    """Eigenvalues of the real square matrix `a`, read off the core's real Schur form
    of its balanced ``D⁻¹ a D`` (diagonal powers of 2, exact: ``dgebal`` as in LAPACK's
    eigenvalue drivers). Without the balancing the eigenvalues of a badly scaled `a` can
    be far off although the Schur form is backward stable (a 25-state matrix with
    entries from 1e-13 to 1e9: spectral radius 13.9 instead of 0.905)."""
    from . import _core

    n = a.shape[0]
    if n == 0:
        return np.zeros(0, dtype=complex)
    balanced, *_ = _core.equilibrate(a, np.zeros((n, 0)), np.zeros((0, n)), "state", True)
    t, _ = _core.schur_real(balanced)
    return _core.schur_eigenvalues(t)


def _real_matrix(x, name, *, rows=None, cols=None, ndmin=None):
    arr = np.asarray(x)
    if arr.ndim < 2 and arr.size == 0 and (rows is not None or cols is not None):
        # An empty B or C for a static or state-less system: shape it from context.
        arr = np.zeros((rows or 0, cols or 0))
    elif arr.ndim < 2:
        arr = np.atleast_2d(arr)
    return as_matrix(arr, name, allow_complex=False)


def _check_dt(dt):
    if dt is None:
        return None
    if isinstance(dt, bool) or not isinstance(dt, numbers.Real) or not np.isfinite(dt) or dt <= 0:
        raise ValueError(f"dt must be None (continuous time) or a positive sampling time, got {dt!r}")
    return float(dt)


def _evaluate(sys: StateSpace, s: np.ndarray) -> np.ndarray:
    """G(s_k) for every point, shape (k, p, m)."""
    from . import _core

    return _core.transfer_values(sys.A, sys.B, sys.C, sys.D, np.ascontiguousarray(s, dtype=complex))


def as_statespace(sys) -> StateSpace:
    """Accept a gramian, python-control or scipy.signal system, or an (A, B, C[, D]) tuple."""
    if isinstance(sys, StateSpace):
        return sys
    if isinstance(sys, (tuple, list)):
        if len(sys) not in (3, 4):
            raise ValueError(f"a system tuple must be (A, B, C) or (A, B, C, D), got {len(sys)} entries")
        return StateSpace(*sys)
    module = type(sys).__module__ or ""
    if module.startswith("control"):
        return StateSpace.from_control(sys)
    if module.startswith("scipy.signal"):
        if not hasattr(sys, "A"):
            sys = sys.to_ss()
        dt = getattr(sys, "dt", None)
        return StateSpace(sys.A, sys.B, sys.C, sys.D, dt=dt)
    raise ValueError(
        f"cannot use a {type(sys).__name__} as a system: pass a gramian.StateSpace, a "
        "control.StateSpace, a scipy.signal system or an (A, B, C[, D]) tuple"
    )


def error_system(g: StateSpace, gr: StateSpace) -> StateSpace:
    """G − G_r as one state-space system (parallel connection)."""
    n, r = g.n, gr.n
    a = np.block([[g.A, np.zeros((n, r))], [np.zeros((r, n)), gr.A]])
    b = np.vstack([g.B, gr.B])
    c = np.hstack([g.C, -gr.C])
    return StateSpace(a, b, c, g.D - gr.D, dt=g.dt)


def equilibrate(sys, *, scope="system", always=True) -> tuple[StateSpace, np.ndarray]:
    """Diagonal state equilibration ``x = D x̃`` (as SLICOT TB01ID, with the rule of LAPACK dgebal ≥ 3.5).

    Returns the system ``(D⁻¹ A D, D⁻¹ B, C D, D)`` and the diagonal ``d`` of
    ``D``, whose entries are powers of 2, so the transformation is exact. ``d``
    makes the 2-norms of row ``i`` and column ``i`` of the compound matrix
    ``[A B; C 0]`` (diagonal of ``A`` included, James, Langou & Lowery 2014, so
    that a triangular ``A`` keeps its coupling) nearly equal for every state
    (Parlett–Reinsch iteration); with ``scope='state'`` only ``A`` counts
    (LAPACK ``dgebal`` ≥ 3.5.0, ``job='S'``: the same ``d`` as
    ``scipy.linalg.matrix_balance(a, permute=False)``). The transfer function, poles and Hankel
    singular values do not change; the reductions and norms call this first
    so that their Schur forms and Lyapunov solves see well-scaled coordinates.

    Parameters
    ----------
    sys : system
        Continuous or discrete time.
    scope : {'system', 'state'}, keyword-only
        Balance ``[A B; C 0]`` (default) or ``A`` alone.
    always : bool, keyword-only
        True (default): apply the scaling. False: apply it only when it reduces
        ``‖[A B; C 0]‖_F`` by at least a factor 10 (one digit of backward error),
        otherwise return the system unchanged with ``d = 1``: the policy of the
        reductions and norms, which thus leave well-scaled input as it is.

    Returns
    -------
    equilibrated : StateSpace
        Same ``D`` and ``dt``.
    d : (n,) ndarray
        ``x = d * x̃`` (elementwise).
    """
    from . import _core

    s = as_statespace(sys)
    if scope not in ("system", "state"):
        raise ValueError(f"scope must be 'system' or 'state', got {scope!r}")
    a, b, c, d, applied = _core.equilibrate(s.A, s.B, s.C, scope, bool(always))
    if not applied:
        return s, np.asarray(d)
    return StateSpace(a, b, c, s.D, dt=s.dt), np.asarray(d)
