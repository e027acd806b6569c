"""The Moving Slide's nominal model (section V-A): y'' = f(y, y') + g(y) u (eq. 36), its
state-dependent linear form A(x) x = [y'; f] (after eq. 36) and the discrete model (eq. 37).

Reduced platform-space model of the closed-loop tree (docs/robot.md): q(y) by inverse kinematics,
q' = S(y) y', q'' = S y'' + sigma(y, y') with sigma = S' y' (the loops' second derivative),
and, projecting M q'' + h(q, q') = B_act u + J_c' lambda onto the loops' velocity space,

    M_y = S' M S,   f = -M_y^{-1} S' (M sigma + h),   g = M_y^{-1} S' B_act.

f is quadratic in y' (sigma and h are), so f = N y' with N = 1/2 df/dy' (Euler's theorem for
homogeneous functions): the decomposition of eq. (37) is A(x) = [[0, I], [0, N]].
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import scipy.linalg
from scipy.linalg import lapack

from moving_slide.errors import BadInput, SingularMatrixError, StateError
from robot.differences import NO_DIFFERENCES, PlantDifferences
from robot.kinematics import CRANKS, NQ, Kinematics, as_array
from robot.mjcf import build_mjcf
from robot.parameters import SlideParameters
from robot.pinocchio_model import build_model

_EPS = 1e-17          # truncation bound of the phi2 series in the discretisation
_SERIES_MAX = 0.5     # above this bound on ||N Ts|| the series gives way to scipy's expm
_EYE = np.eye(3)
_EYE6 = np.eye(6)
_INVERSE_FACTORIALS = tuple(1.0 / math.factorial(j) for j in range(45))      # 1 / j!


class MovingSlide:
    """Nominal (Pinocchio) model of the Moving Slide for one parameter set.

    With ``differences`` it is the model of the mismatched robot (:mod:`robot.differences`):
    the same geometry, the masses of the simulated robot (scaled, payload folded into the
    platform). Its ``mjcf`` is then the simulated robot's. Damping and friction are not in
    f, g (eq. 36); the sensing keys are :mod:`robot.sensing`'s.

    Parameters
    ----------
    params : SlideParameters, optional
        Geometry and inertia; default the paper-calibrated set.
    differences : PlantDifferences, optional
        What the simulated robot has and the model does not; default none.

    Examples
    --------
    >>> import numpy as np
    >>> slide = MovingSlide()
    >>> y, yd = np.array([0.01, 0.0, 0.0]), np.zeros(3)
    >>> f, g = slide.dynamics(y, yd)                  # y'' = f(y, y') + g(y) u (eq. 36)
    >>> g.shape
    (3, 4)
    >>> A, B = slide.discrete_model(y, yd, Ts=0.01)   # eqs. 37-38
    >>> A.shape, B.shape
    ((6, 6), (6, 4))
    >>> 0.2 < float(slide.singularity_margin(y)) <= 1.0
    True
    """

    def __init__(self, params: SlideParameters | None = None,
                 differences: PlantDifferences = NO_DIFFERENCES) -> None:
        self.params = params if params is not None else SlideParameters()
        self.differences = differences
        self.kinematics = Kinematics(self.params)
        self.model = build_model(self.params, differences)
        self.data = self.model.createData()
        self._zero_nv = np.zeros(NQ)
        self._work = np.zeros((NQ, 10))                # see _terms; the last four columns: B_act
        self._work[CRANKS, 6:] = np.eye(len(CRANKS))
        self._right = np.zeros((6, 7))                 # see _zero_order_hold: [X, G; I, 0]
        self._right[3:, :3] = _EYE

    # ---------------------------------------------------------------- eqs. (36)-(37)
    def dynamics(self, y: np.ndarray, yd: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """f (3,) and g (3, 4) of eq. (36) at pose y (3,), velocity yd (3,)."""
        yd = as_array(yd, "yd", (3,))
        ng = self._terms(as_array(y, "y", (3,)), yd)
        return ng[:, :3] @ yd, ng[:, 3:].copy()

    def continuous_model(self, y: np.ndarray, yd: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Ac (6, 6), Bc (6, 4) with Ac x = [y'; f(y, y')] and Bc = [0; g(y)] (after eq. 36)."""
        ng = self._terms(as_array(y, "y", (3,)), as_array(yd, "yd", (3,)))
        ac = np.zeros((6, 6))
        ac[:3, 3:] = _EYE
        ac[3:, 3:] = ng[:, :3]
        return ac, np.vstack((np.zeros((3, 4)), ng[:, 3:]))

    def discrete_model(self, y: np.ndarray, yd: np.ndarray, Ts: float) -> tuple[np.ndarray, np.ndarray]:
        """A (6, 6), B (6, 4) of eq. (37): exact zero-order hold of (Ac, Bc) over Ts."""
        return _zero_order_hold(self._terms(as_array(y, "y", (3,)), as_array(yd, "yd", (3,))), _check_ts(Ts),
                                self._right)

    def linearise(self, y: np.ndarray, yd: np.ndarray, Ts: float
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(f, g, A, B) of eqs. (36)-(37) from one evaluation of the model."""
        yd = as_array(yd, "yd", (3,))
        Ts = _check_ts(Ts)
        ng = self._terms(as_array(y, "y", (3,)), yd)
        a, b = _zero_order_hold(ng, Ts, self._right)
        return ng[:, :3] @ yd, ng[:, 3:].copy(), a, b

    def _terms(self, y: np.ndarray, yd: np.ndarray) -> np.ndarray:
        """[N, g] (3, 7) at a validated state: N = 1/2 df/dy' (so that f = N y') and g."""
        l1, l2 = self.kinematics.l1, self.kinematics.l2
        q = y.tolist()                                 # joint vector: pose, then the chains' angles
        vx, vy, vpsi = yd.tolist()
        margin = self.params.min_margin
        rows = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0]
        for theta1, theta2, sin2, c2, (u1x, u1y), (u2x, u2y), (ax, ay), _ in self.kinematics.solve(*q):
            if abs(sin2) < margin:
                raise StateError(f"pose y = {y} puts a chain near its serial singularity: "
                                 f"|sin(theta2)| = {abs(sin2):.3f}, allowed >= {margin}")
            # rows of [S, d sigma / d y'], two per chain; those of S for theta1 and phi = theta1 + theta2
            # as Chain.rows (inlined: the call costs more than the arithmetic): theta1' = u2 . p' / (L1 sin theta2),
            # phi' = -u1 . p' / (L2 sin theta2) with the pin velocity p' = (x' - psi' arm_y, y' + psi' arm_x)
            k1, k2 = 1.0 / (l1 * sin2), -1.0 / (l2 * sin2)
            r0, r1, r2 = k1 * u2x, k1 * u2y, k1 * (ax * u2y - ay * u2x)
            p0, p1, p2 = k2 * u1x, k2 * u1y, k2 * (ax * u1y - ay * u1x)
            w1 = r0 * vx + r1 * vy + r2 * vpsi         # theta1'
            wp = p0 * vx + p1 * vy + p2 * vpsi         # phi'
            a1, a2 = 2 * l1 * w1, 2 * l2 * wp          # 2 L1 theta1', 2 L2 phi'
            # d sigma / d y' per chain: with c = -psi'^2 arm + L1 theta1'^2 u1 + L2 phi'^2 u2,
            # theta1'' = u2 . c / (L1 sin theta2), phi'' = -u1 . c / (L2 sin theta2), u1 . u2 = cos theta2
            e1 = 2 * vpsi * (u1x * ax + u1y * ay)
            e2 = 2 * vpsi * (u2x * ax + u2y * ay)
            d0, d1, d2 = (k1 * (a1 * c2 * r0 + a2 * p0), k1 * (a1 * c2 * r1 + a2 * p1),
                          k1 * (a1 * c2 * r2 + a2 * p2 - e2))
            f0, f1, f2 = (k2 * (a1 * r0 + a2 * c2 * p0), k2 * (a1 * r1 + a2 * c2 * p1),
                          k2 * (a1 * r2 + a2 * c2 * p2 - e1))
            q += (theta1, theta2)
            rows += (r0, r1, r2, d0, d1, d2, p0 - r0, p1 - r1, p2 - r2, f0 - d0, f1 - d1, f2 - d2)
        packed = np.array(q + rows)                    # one conversion (~20 ns a float) for q and T
        t = packed[NQ:].reshape(NQ, 6)                 # T = [S, d sigma / d y'] (11, 6)
        s = t[:, :3]
        _, dtau_dv, mass = pin.computeRNEADerivatives(self.model, self.data, packed[:NQ], s @ yd, self._zero_nv)
        # the bias M sigma + h(q, q') is quadratic in y': d bias / d y' = dh/dq' S + M dsigma/dy'
        work = self._work                              # [M S, d bias / d y', B_act] (11, 10)
        np.matmul(mass, t, out=work[:, :6])
        work[:, 3:6] += dtau_dv @ s
        w = s.T @ work                                 # [M_y, S' d bias / d y', S' B_act], M_y = S' M S
        _, ng, info = lapack.dposv(w[:, :3], w[:, 3:])  # M_y^{-1} [S' d bias / d y', S' B_act]
        if info != 0:
            raise SingularMatrixError(f"M_y = S' M S is not positive definite at y = {y} (info={info})")
        ng[:, :3] *= -0.5                              # N = -1/2 M_y^{-1} S' d bias / d y'; g = M_y^{-1} S' B_act
        return ng

    # ---------------------------------------------------------------- kinematics and model
    def inverse_kinematics(self, y: np.ndarray) -> np.ndarray:
        """Joint vector q (11,) or (N, 11) for pose(s) y."""
        return self.kinematics.inverse_kinematics(y)

    def joint_velocities(self, y: np.ndarray, yd: np.ndarray) -> np.ndarray:
        """q' = S(y) y' (11,) or (N, 11)."""
        return self.kinematics.joint_velocities(y, yd)

    def singularity_margin(self, y: np.ndarray) -> np.ndarray | float:
        """Distance to singularity in [0, 1], 1 at home."""
        return self.kinematics.singularity_margin(y)

    def link_points(self, y: np.ndarray) -> np.ndarray:
        """(4, 3, 2) or (N, 4, 3, 2) points [base, elbow, pin] per chain."""
        return self.kinematics.link_points(y)

    def mjcf(self, timestep: float = 1e-3, integrator: str = "implicitfast",
             torque_limit: float = math.inf) -> str:
        """MJCF of this robot (the simulated 'real robot'), see :func:`robot.mjcf.build_mjcf`."""
        return build_mjcf(self.params, timestep, self.differences, integrator, torque_limit)


def _check_ts(Ts: float) -> float:
    if not (isinstance(Ts, (int, float)) and math.isfinite(Ts) and Ts > 0.0):
        raise BadInput(f"Ts = {Ts!r}: must lie in (0, inf) s")
    return Ts


def _zero_order_hold(ng: np.ndarray, Ts: float, right: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Exact ZOH of x' = [[0, I], [0, N]] x + [0; g] u over Ts (eq. 37), in closed form.

    exp([[0, I, 0], [0, N, g], [0, 0, 0]] Ts) with X = N Ts, G = g Ts and
    phi1 = sum X^k / (k+1)!, phi2 = sum X^k / (k+2)!  (phi1 = I + X phi2, e^X = I + phi1 X):
    A = [[I, Ts phi1], [0, e^X]],  B = [[Ts phi2 G], [phi1 G]], i.e. in one product
    [A_12, B_1; A_22, B_2] = [Ts phi2, Ts I; phi1, I] [X, G; I, 0].
    ``ng`` is [N, g] (3, 7); ``right`` a work array (6, 7) holding [I, 0] in its last three rows.
    """
    xg = np.multiply(ng, Ts, out=right[:3])           # [X, G]
    entries = xg[:, :3].ravel().tolist()              # X, row by row
    x0, x1, x2, x3, x4, x5, x6, x7, x8 = map(abs, entries)
    bound = max(x0 + x1 + x2, x3 + x4 + x5, x6 + x7 + x8)    # ||X||_inf
    if bound > _SERIES_MAX:
        w = np.zeros((10, 10))
        w[:3, 3:6], w[3:6, 3:] = Ts * _EYE, xg
        e = scipy.linalg.expm(w)
        return e[:6, :6], e[:6, 6:]
    k, term = 0, 0.5                                  # first term X^k / (k + 2)! below eps: stop there
    while term >= _EPS:
        k += 1
        term *= bound / (k + 2)
    phi2 = (_INVERSE_FACTORIALS[k + 1], 0.0, 0.0, 0.0, _INVERSE_FACTORIALS[k + 1], 0.0, 0.0, 0.0,
            _INVERSE_FACTORIALS[k + 1])
    for j in range(k - 2, -1, -1):                    # Horner over j = k-1 .. 0 of X^j / (j + 2)!
        phi2 = _identity_plus_product(_INVERSE_FACTORIALS[j + 2], entries, phi2)
    phi1 = _identity_plus_product(1.0, entries, phi2)
    p0, p1, p2, p3, p4, p5, p6, p7, p8 = phi2
    left = np.array((Ts * p0, Ts * p1, Ts * p2, Ts, 0.0, 0.0,      # [Ts phi2, Ts I; phi1, I] (6, 6)
                     Ts * p3, Ts * p4, Ts * p5, 0.0, Ts, 0.0,
                     Ts * p6, Ts * p7, Ts * p8, 0.0, 0.0, Ts,
                     *phi1[0:3], 1.0, 0.0, 0.0,
                     *phi1[3:6], 0.0, 1.0, 0.0,
                     *phi1[6:9], 0.0, 0.0, 1.0)).reshape(6, 6)
    m = left @ right                                  # [A_12, B_1; A_22, B_2] (6, 7)
    a = _EYE6.copy()                                  # A_11 = I, A_21 = 0
    a[:, 3:] = m[:, :3]
    return a, m[:, 3:].copy()


def _identity_plus_product(c: float, x: list[float], p: tuple[float, ...]) -> tuple[float, ...]:
    """c I + X P for 3 x 3 matrices given as 9 floats, row by row (a step of Horner's scheme).

    On Python floats: at 3 x 3 one numpy product costs more (~1 us a call) than its 27
    multiplications.
    """
    x0, x1, x2, x3, x4, x5, x6, x7, x8 = x
    p0, p1, p2, p3, p4, p5, p6, p7, p8 = p
    return (c + x0 * p0 + x1 * p3 + x2 * p6, x0 * p1 + x1 * p4 + x2 * p7, x0 * p2 + x1 * p5 + x2 * p8,
            x3 * p0 + x4 * p3 + x5 * p6, c + x3 * p1 + x4 * p4 + x5 * p7, x3 * p2 + x4 * p5 + x5 * p8,
            x6 * p0 + x7 * p3 + x8 * p6, x6 * p1 + x7 * p4 + x8 * p7, c + x6 * p2 + x7 * p5 + x8 * p8)
