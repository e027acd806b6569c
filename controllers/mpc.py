"""Unconstrained model predictive control with a state-dependent model (paper eqs. 9-20).

Every step the model is re-linearised at the measured state, x_{k+1} = A_k x_k + B_k u_k,
y_k = C x_k with C = [I_3 0] (eqs. 37-38, 41), and the first move of the minimiser of

    J_k = ||Q_Y (Yhat_{k+1} - R_{k+1})||^2 + ||Q_U U_k||^2,  Yhat_{k+1} = F_p,k x_k + G_p,k U_k  (9, 11)

is applied: u_k = M K_R,k (R_{k+1} - F_p,k x_k)                                        (15-19)

How it is computed (same numbers as eq. 15, fewer flops):
- G_p,k is block lower-triangular Toeplitz, so only its Markov parameters C A^i B are formed,
  together with F_p,k x_k = (C A^i x_k), by repeated multiplication (eq. 12).
- With the scaled variables G~ = Q_Y G_p,k Q_U^-1, e~ = Q_Y (R_{k+1} - F_p,k x_k), eq. 15 is
  u_k = Q_u^-1 M (G~'G~ + I)^-1 G~' e~ = Q_u^-1 M G~' (G~ G~' + I)^-1 e~  (push-through identity),
  so one Cholesky factorisation of the (3 Np x 3 Np) matrix S = G~ G~' + I and one triangular
  solve pair give u_k; M G~' is the first block column of G~, transposed. S is smaller than the
  (4 Np x 4 Np) normal matrix of eq. 15 and has the same condition number.
- S inherits the Toeplitz structure: S[a, b] = S[a-1, b-1] + G~_a G~_b', so it is accumulated
  along its block diagonals from the rank-4 product of the first block column.

Options beyond the paper (all off by default, which leaves every result bit-identical):
- ``constrained``: the torques obey a box |u| <= torque_limit and a rate bound
  |u_{k+j} - u_{k+j-1}| <= torque_rate_limit Ts over the horizon (controllers.horizon_qp).
  The closed form gives the whole unconstrained plan U_k = Q_U^-1 G~' z; if it meets every
  bound it is the constrained minimiser too (the QP is convex) and is returned as it is;
  otherwise daqp solves the QP, warm-started from the previous active set.
- ``model = "jacobian"``: the model is the exact discrete Jacobian of the closed-chain
  dynamics at (x_k, u_{k-1}) (robot.jacobian), an affine prediction
  x_{j+1} = A x_j + B u_j + d with d = F(x_k, u_{k-1}) - A x_k - B u_{k-1}, where F is the
  discrete map of the affine model over Ts. The free response of eq. 12 gains the term
  sum_{m<i} C A^m d; G_p,k is unchanged in form.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from scipy.linalg import lapack

from controllers.base import NU, NX, NY, check_step_inputs
from controllers.horizon_qp import HorizonQP, ToeplitzTranspose, block_toeplitz
from moving_slide.checks import square_root_weight
from moving_slide.errors import BadInput, SingularMatrixError, StateError
from robot.kinematics import all_finite

Linearise = Callable[[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]
"""(y, y') -> (A (6, 6), B (6, 4)), the discrete model of eqs. 37-38 at the configured Ts."""

AffineLinearise = Callable[[np.ndarray, np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray, np.ndarray]]
"""(y, y', u_{k-1}) -> (A (6, 6), B (6, 4), x_{k+1} (6,)) for model = "jacobian": the Jacobians of
the discrete map at (x_k, u_{k-1}) and its value F(x_k, u_{k-1}) (robot.jacobian)."""

MODELS = ("sdc", "jacobian")

Weight = float | tuple[tuple[float, ...], ...]
"""A square-root weight of eq. 9: q (meaning q I) or a symmetric positive-definite matrix."""


def _weight(field: str, value: object, size: int) -> Weight:
    """The square-root weight rule shared with synthesis (moving_slide.checks), stored
    hashable: a float, or the matrix as a tuple of rows."""
    weight = square_root_weight(field, value, size)
    return weight if isinstance(weight, float) else tuple(tuple(float(v) for v in row) for row in weight)


@dataclass(frozen=True)
class MPCSettings:
    """Predictive controller settings; the defaults are the paper's identical settings (V-B)."""

    # sampling period [s] of the model returned by `linearise`; in a scenario, timing.Ts
    # (a scenario file does not set it in [controllers.NAME])
    Ts: float = field(default=0.01, metadata={"from": "timing.Ts"})
    horizon: int = 10          # prediction horizon Np >= 1
    Qy: Weight = 0.05          # square-root output weight Q_y (eq. 9)
    Qu: Weight = 1e-4          # square-root input weight Q_u (eq. 9)
    preview: bool = False      # True: R_{k+1} = (r_{k+1}, ..., r_{k+Np}); False: r_{k+j} = r_{k+1}
    constrained: bool = False  # True: solve the box / rate constrained horizon QP (horizon_qp)
    # |u_i| bound [N m], one or one per drive; in a scenario, robot.torque_limit (known to both)
    torque_limit: float | tuple[float, ...] | None = field(default=None, metadata={"from": "robot.torque_limit"})
    # |u_k - u_{k-1}| / Ts bound [N m/s]; in a scenario, robot.torque_rate_limit
    torque_rate_limit: float | tuple[float, ...] | None = field(default=None,
                                                                metadata={"from": "robot.torque_rate_limit"})
    model: str = "sdc"         # "sdc": eqs. 37-38; "jacobian": exact discrete Jacobian (robot.jacobian)

    def __post_init__(self) -> None:
        if isinstance(self.Ts, bool) or not isinstance(self.Ts, (int, float)) or not (
            math.isfinite(self.Ts) and self.Ts > 0.0
        ):
            raise BadInput(f"MPCSettings.Ts = {self.Ts!r}: must be a finite number > 0 [s]")
        if isinstance(self.horizon, bool) or not isinstance(self.horizon, (int, np.integer)) or self.horizon < 1:
            raise BadInput(f"MPCSettings.horizon = {self.horizon!r}: must be an integer >= 1")
        if not isinstance(self.preview, (bool, np.bool_)):
            raise BadInput(f"MPCSettings.preview = {self.preview!r}: must be True or False")
        object.__setattr__(self, "Ts", float(self.Ts))
        object.__setattr__(self, "horizon", int(self.horizon))
        object.__setattr__(self, "preview", bool(self.preview))
        object.__setattr__(self, "Qy", _weight(f"{type(self).__name__}.Qy", self.Qy, NY))
        object.__setattr__(self, "Qu", _weight(f"{type(self).__name__}.Qu", self.Qu, NU))
        if not isinstance(self.constrained, (bool, np.bool_)):
            raise BadInput(f"MPCSettings.constrained = {self.constrained!r}: must be True or False")
        object.__setattr__(self, "constrained", bool(self.constrained))
        for name in ("torque_limit", "torque_rate_limit"):
            object.__setattr__(self, name, _per_drive(f"MPCSettings.{name}", getattr(self, name)))
        if self.model not in MODELS:
            raise BadInput(f"MPCSettings.model = {self.model!r}: must be one of {list(MODELS)}")


def _per_drive(field: str, value: object) -> tuple[float, ...] | None:
    """None, or a bound > 0 for all drives (a scalar) or one per drive (4 values), as 4 floats."""
    if value is None:
        return None
    allowed = f"must be None, a finite number > 0 or {NU} of them (one per drive)"
    if isinstance(value, (bool, str)):
        raise BadInput(f"{field} = {value!r}: {allowed}")
    try:
        arr = np.broadcast_to(np.asarray(value, dtype=float), (NU,))
    except (TypeError, ValueError):
        raise BadInput(f"{field} = {value!r}: {allowed}") from None
    if np.ndim(value) > 1 or not (np.isfinite(arr).all() and (arr > 0.0).all()):
        raise BadInput(f"{field} = {value!r}: {allowed}")
    return tuple(float(v) for v in arr)


def predictions(A: np.ndarray, B: np.ndarray, X: np.ndarray, horizon: int) -> tuple[np.ndarray, np.ndarray]:
    """Blocks of eq. 12: G_i = C A^i B for i = 0..Np-1 (Np, 3, 4) and F_p,k X = C A^i X, i = 1..Np.

    The powers A^i [B X] come from repeated multiplication, doubling the known range each
    time (A^(n+i) = A^n A^i), so a horizon of Np costs about 2 log2(Np) products.
    """
    V = np.empty((horizon + 1, NX, NU + X.shape[1]))
    V[0, :, :NU] = B
    V[0, :, NU:] = X
    power, n = A, 1                      # invariant: power = A^n, V[:n] = A^i [B X] known
    while n <= horizon:
        m = min(n, horizon + 1 - n)
        np.matmul(power, V[:m], out=V[n:n + m])
        n += m
        if n <= horizon:
            power = power @ power
    CV = V[:, :NY]                       # C = [I_3 0] (eq. 41): y is the first three states
    return CV[:horizon, :, :NU], CV[1:, :, NU:]


class _Weights:
    """Square-root weights Q_y, Q_u as a float (q I fast path) or a matrix; Q_y may also be
    the vector of its diagonal (the tuned MPC's)."""

    def __init__(self, Qy: Weight | np.ndarray, Qu: Weight | np.ndarray) -> None:
        self.Qy = Qy if isinstance(Qy, float) else np.asarray(Qy, dtype=float)
        self.Qu = Qu if isinstance(Qu, float) else np.asarray(Qu, dtype=float)

    def outputs(self, Y: np.ndarray) -> np.ndarray:
        """Q_y Y_i for a stack Y (Np, 3, k): the block-diagonal Q_Y of eq. 9."""
        if isinstance(self.Qy, float):
            return self.Qy * Y
        return self.Qy[:, None] * Y if self.Qy.ndim == 1 else self.Qy @ Y

    def markov(self, G: np.ndarray) -> np.ndarray:
        """First block column of G~ = Q_Y G_p,k Q_U^-1, stacked (3 Np, 4)."""
        g = self.outputs(G).reshape(-1, NU)
        return g / self.Qu if isinstance(self.Qu, float) else np.linalg.solve(self.Qu, g.T).T

    def input(self, v: np.ndarray) -> np.ndarray:
        """Q_u^-1 v: back from the scaled input Q_u u."""
        return v / self.Qu if isinstance(self.Qu, float) else np.linalg.solve(self.Qu, v)


class _DualNormal:
    """Cholesky factor of S = G~ G~' + I for a block lower-triangular Toeplitz G~ (3 Np x 4 Np)."""

    def __init__(self, horizon: int) -> None:
        n = NY * horizon
        self._S = np.zeros((n, n))
        S, p = self._S, NY
        # S[a, b] = sum_{s <= min(a, b)} G~_{a-s} G~_{b-s}' = S[a-1, b-1] + G~_a G~_b' (b <= a)
        self._walk = [(S[p * a:p * a + p, p:p * a + p], S[p * a - p:p * a, :p * a]) for a in range(1, horizon)]

    def factor(self, g: np.ndarray) -> np.ndarray:
        """Upper factor R, S = R'R, from the first block column g (3 Np, 4) of G~."""
        S = self._S
        np.matmul(g, g.T, out=S)                 # P[a, b] = G~_a G~_b'
        for dst, src in self._walk:              # lower block triangle of G~ G~'
            dst += src
        S.flat[::S.shape[0] + 1] += 1.0
        R, info = lapack.dpotrf(S.T, lower=0, clean=0, overwrite_a=1)   # S.T: Fortran view, no copy
        if info != 0:
            raise SingularMatrixError(f"Cholesky factorisation of the MPC normal matrix failed (info={info})")
        return R

    @staticmethod
    def solve(R: np.ndarray, rhs: np.ndarray) -> np.ndarray:
        """S^-1 rhs by the triangular solve pair R' R."""
        z, info = lapack.dpotrs(R, rhs, lower=0)
        if info != 0:
            raise SingularMatrixError(f"triangular solve with the MPC normal matrix failed (info={info})")
        return z


def _check_model(A: np.ndarray, B: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    A = np.asarray(A, dtype=float)
    B = np.asarray(B, dtype=float)
    if A.shape != (NX, NX) or B.shape != (NX, NU) or not (all_finite(A) and all_finite(B)):
        error = BadInput if A.shape != (NX, NX) or B.shape != (NX, NU) else StateError
        raise error(f"model (A, B) has shapes ({A.shape}, {B.shape}): must be finite ({NX}, {NX}), ({NX}, {NU})")
    return A, B


class MPC:
    """Predictive controller re-linearised at the measured state every step (eqs. 15-19, 37-38).

    Parameters
    ----------
    settings : MPCSettings
        Horizon Np, square-root weights Q_y, Q_u, reference preview (ERRATA 10), Ts, and the
        options beyond the paper (constraints, the model).
    linearise : callable
        A :data:`Linearise` ``(y, y') -> (A_k, B_k)`` for ``model = "sdc"``, e.g.
        ``lambda y, yd: slide.discrete_model(y, yd, Ts)``; an :data:`AffineLinearise` for
        ``model = "jacobian"``.
    name : str
        Shown in logs and tables.

    Examples
    --------
    >>> import numpy as np
    >>> from robot import MovingSlide
    >>> slide = MovingSlide()
    >>> mpc = MPC(MPCSettings(horizon=10, preview=True),
    ...           lambda y, yd: slide.discrete_model(y, yd, 0.01))
    >>> r = np.tile([0.001, 0.0, 0.0], (mpc.horizon + 1, 1))   # hold 1 mm to the right
    >>> u = mpc.step(np.zeros(6), r)                          # x = (y, y') measured
    >>> A, B = slide.discrete_model(np.zeros(3), np.zeros(3), 0.01)
    >>> u.shape, bool((B @ u)[3] > 0)                         # it pushes towards +x
    ((4,), True)

    With the torques bounded (a QP, solved only when the closed form breaks a bound):

    >>> import numpy as np
    >>> from synthesis.plant import PAPER_A, PAPER_B
    >>> s = MPCSettings(horizon=10, constrained=True, torque_limit=0.5)
    >>> mpc = MPC(s, lambda y, yd: (PAPER_A, PAPER_B))
    >>> u = mpc.step(np.zeros(6), np.full((2, 3), 0.01))
    >>> bool(np.abs(u).max() <= 0.5), mpc.diagnostics()["bounds_active"]
    (True, 1.0)
    """

    def __init__(self, settings: MPCSettings, linearise: Linearise | AffineLinearise, name: str = "MPC") -> None:
        self.settings = settings
        self.name = name
        self._linearise = linearise
        self._weights = _Weights(settings.Qy, settings.Qu)
        self._normal = _DualNormal(settings.horizon)
        self._qp = None
        if settings.constrained:
            if settings.torque_limit is None and settings.torque_rate_limit is None:
                raise BadInput(f"{name}: constrained = True needs a torque_limit or a torque_rate_limit "
                               "(both None)")
            rate = None if settings.torque_rate_limit is None else np.array(settings.torque_rate_limit) * settings.Ts
            limit = None if settings.torque_limit is None else np.array(settings.torque_limit)
            self._qp = HorizonQP(settings.horizon, limit, rate)
            # Q_U (eq. 9): the scalar q of q I, or the block-diagonal matrix
            self._Qu_blocks = settings.Qu if isinstance(settings.Qu, float) else np.kron(
                np.eye(settings.horizon), np.asarray(settings.Qu))
            self._plan = ToeplitzTranspose(settings.horizon)
        self._u_prev = np.zeros(NU)
        self._bounds_active = False

    @property
    def horizon(self) -> int:
        """Future references used: Np with preview, only r_{k+1} without."""
        return self.settings.horizon if self.settings.preview else 1

    def reset(self) -> None:
        """Forget the last torque u_{k-1} (back to 0) and the QP's active set."""
        self._u_prev = np.zeros(NU)
        self._bounds_active = False
        if self._qp is not None:
            self._qp.reset()

    def diagnostics(self) -> dict[str, float]:
        """Constrained: whether a bound was active at this step's solution (1.0 / 0.0) and how many."""
        if self._qp is None:
            return {}
        return {"bounds_active": float(self._bounds_active),
                "active_bounds": float(self._qp.active if self._bounds_active else 0)}

    def step(self, x: np.ndarray, r: np.ndarray) -> np.ndarray:
        x, r = check_step_inputs(x, r, self.horizon)
        A, B, d = self.model(x)
        u = self._control(A, B, d, x, r)
        self._u_prev = u
        return u

    def _control(self, A: np.ndarray, B: np.ndarray, d: np.ndarray | None, x: np.ndarray, r: np.ndarray
                 ) -> np.ndarray:
        """u_k for the step's model; the tuned MPC adds its weight update here."""
        return self.solve(A, B, x, r, d=d)

    def model(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
        """(A_k, B_k, d_k) at the state x_k = (y_k, y'_k): eqs. 37-38 with d_k = None ("sdc"), or
        the Jacobians at (x_k, u_{k-1}) with d_k = F(x_k, u_{k-1}) - A_k x_k - B_k u_{k-1} ("jacobian")."""
        if self.settings.model == "sdc":
            return (*_check_model(*self._linearise(x[:NY], x[NY:])), None)
        A, B, x_next = self._linearise(x[:NY], x[NY:], self._u_prev)
        A, B = _check_model(A, B)
        x_next = np.asarray(x_next, dtype=float)
        if x_next.shape != (NX,) or not all_finite(x_next):
            error = BadInput if x_next.shape != (NX,) else StateError
            raise error(f"model x_(k+1) has shape {x_next.shape}: must be a finite ({NX},) state")
        return A, B, x_next - A @ x - B @ self._u_prev

    def solve(self, A: np.ndarray, B: np.ndarray, x: np.ndarray, r: np.ndarray,
              Qy: np.ndarray | None = None, d: np.ndarray | None = None) -> np.ndarray:
        """u_k = M K_R,k (R_{k+1} - F_p,k x_k) for the model (A, B) (eqs. 15-19); Qy overrides Q_y
        (a matrix, or the vector of a diagonal one); d is the affine term of the model
        x_{j+1} = A x_j + B u_j + d (None: linear). Constrained: the first move of the QP's plan."""
        Np = self.settings.horizon
        weights = self._weights if Qy is None else _Weights(Qy, self._weights.Qu)
        if d is None:
            G, Fx = predictions(A, B, x[:, None], Np)                              # eq. 12
            free = Fx[:, :, 0]                                                     # F_p,k x_k
        else:
            G, Fx = predictions(A, B, np.column_stack((x, d)), Np)
            free = Fx[:, :, 0] + np.cumsum(np.vstack((d[:NY], Fx[:-1, :, 1])), axis=0)   # + sum C A^m d
        R = r[1:] if self.settings.preview else r[1]   # R_{k+1}; without preview r_{k+j} = r_{k+1}, ERRATA 10
        e = weights.outputs((R - free)[:, :, None]).ravel()                       # Q_Y (R_{k+1} - F_p,k x_k)
        g = weights.markov(G)                                                      # G~ = Q_Y G_p,k Q_U^-1
        z = self._normal.solve(self._normal.factor(g), e)                         # (G~ G~' + I)^-1 e~
        u = weights.input(g.T @ z)                                                 # u_k = Q_u^-1 M G~' z
        if self._qp is None:
            return u
        plan = weights.input(self._plan(g, z).T).T.ravel()                         # U_k = Q_U^-1 G~' z
        plan[:NU] = u
        self._bounds_active = not self._qp.feasible(plan, self._u_prev)
        if not self._bounds_active:
            self._qp.reset()                   # the unconstrained plan is the QP's minimiser
            return u
        return self._qp.solve(block_toeplitz(g, Np), e, self._Qu_blocks, self._u_prev)[:NU]


def constant_reference_gains(settings: MPCSettings, A: np.ndarray, B: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Kx = M K_X,k (4, 6) and Kr = M K_R,k [I; ...; I] (4, 3) of eq. 20 for the model (A, B).

    With R_{k+1} = (r, ..., r) the predictive law is u_k = Kx x_k + Kr r (eqs. 17, 20).
    """
    A, B = _check_model(A, B)
    Np = settings.horizon
    weights = _Weights(settings.Qy, settings.Qu)
    G, F = predictions(A, B, np.eye(NX), Np)                  # eq. 12, F (Np, 3, 6)
    g = weights.markov(G)
    normal = _DualNormal(Np)
    Z = normal.solve(normal.factor(g), g)                     # S^-1 G~ (3 Np, 4)
    # M K_R,k = Q_u^-1 M G~' S^-1 Q_Y (eq. 18), one (4, 3) block per future reference
    MKR = weights.input(weights.outputs(Z.reshape(Np, NY, NU)).reshape(-1, NU).T)
    Kx = -MKR @ F.reshape(-1, NX)                             # M K_X,k = -M K_R,k F_p,k (eq. 19)
    Kr = MKR.reshape(NU, Np, NY).sum(axis=1)                  # eq. 20
    return Kx, Kr
