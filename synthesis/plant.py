"""The generalised plant of the paper (eqs. 1-3, 7-8, 13) and its paper instance (eqs. 39-41).

Only matrices live here: the plant knows no robot. The controlled output is
``z = C_zx x + D_zr r + D_zu u`` with ``C_zx = [Qy C; 0]``, ``D_zr = [-Qy; 0]``,
``D_zu = [0; Qu]`` (eq. 13), so ``z' z`` is the one-step cost of eq. (9).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from moving_slide.checks import square_root_weight
from moving_slide.errors import BadInput

__all__ = ["GeneralisedPlant", "paper_plant", "PAPER_A", "PAPER_B"]


def _matrix(name: str, value: object, shape: tuple[int, int] | None = None) -> np.ndarray:
    """A finite float matrix, read-only, or ValueError naming the field."""
    try:
        array = np.array(value, dtype=float)
    except (TypeError, ValueError) as error:
        raise BadInput(f"{name}: must be a real matrix ({error})") from None
    if array.ndim != 2:
        raise BadInput(f"{name}: must be a 2-D matrix, got {array.ndim}-D")
    if shape is not None and array.shape != shape:
        raise BadInput(f"{name}: shape must be {shape}, got {array.shape}")
    if not np.all(np.isfinite(array)):
        raise BadInput(f"{name}: entries must be finite (no NaN or inf)")
    array.setflags(write=False)
    return array


def _weight(name: str, value: object, size: int) -> np.ndarray:
    """A square-root weight (the rule of moving_slide.checks, shared with the controllers) as
    a read-only matrix: scalar q -> q I_size."""
    weight = square_root_weight(name, value, size)
    if isinstance(weight, float):
        weight = weight * np.eye(size)
        weight.setflags(write=False)
    return weight


@dataclass(frozen=True)
class GeneralisedPlant:
    """x+ = A x + B_xw w + B u, y = C x, z = C_zx x + D_zr r + D_zu u (eqs. 1-3, 13).

    ``Qy`` (m_y x m_y) and ``Qu`` (m_u x m_u) are the square roots of the weights of eq. (9);
    scalars mean that scalar times the identity. ``Ts`` is the sampling period [s].
    """

    A: np.ndarray
    B: np.ndarray
    B_xw: np.ndarray
    C: np.ndarray
    Qy: np.ndarray | float
    Qu: np.ndarray | float
    Ts: float
    E: np.ndarray = field(init=False, repr=False)
    F: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        A = _matrix("A", self.A)
        n = A.shape[0]
        if A.shape != (n, n) or n == 0:
            raise BadInput(f"A: must be square and non-empty, got shape {A.shape}")
        B = _matrix("B", self.B)
        if B.shape[0] != n or B.shape[1] == 0:
            raise BadInput(f"B: must have {n} rows (n_x) and >= 1 column, got {B.shape}")
        B_xw = _matrix("B_xw", self.B_xw)
        if B_xw.shape[0] != n or B_xw.shape[1] == 0:
            raise BadInput(f"B_xw: must have {n} rows (n_x) and >= 1 column, got {B_xw.shape}")
        C = _matrix("C", self.C)
        if C.shape[1] != n or not 1 <= C.shape[0] <= n:
            raise BadInput(f"C: must be (m_y, {n}) with 1 <= m_y <= {n}, got {C.shape}")
        Ts = float(self.Ts)
        if not np.isfinite(Ts) or Ts <= 0.0:
            raise BadInput(f"Ts: must be finite and > 0, got {self.Ts}")
        for name, value in (("A", A), ("B", B), ("B_xw", B_xw), ("C", C), ("Ts", Ts)):
            object.__setattr__(self, name, value)
        object.__setattr__(self, "Qy", _weight("Qy", self.Qy, C.shape[0]))
        object.__setattr__(self, "Qu", _weight("Qu", self.Qu, B.shape[1]))
        E, F = self._rest_at_reference()
        object.__setattr__(self, "E", E)
        object.__setattr__(self, "F", F)

    def _rest_at_reference(self) -> tuple[np.ndarray, np.ndarray]:
        """(E, F) with x = E r, u = F r an equilibrium where y = r (ERRATA 6).

        Solves [A - I, B; C, 0] [E; F] = [0; I] (minimum norm). For the paper plant this
        gives E = [I_3; 0], F = 0, i.e. the state "at the reference, at rest".
        """
        n, m = self.B.shape
        p = self.C.shape[0]
        lhs = np.block([[self.A - np.eye(n), self.B], [self.C, np.zeros((p, m))]])
        rhs = np.vstack([np.zeros((n, p)), np.eye(p)])
        solution = np.linalg.lstsq(lhs, rhs, rcond=None)[0]
        residual = np.linalg.norm(lhs @ solution - rhs)
        if residual > 1e-8:
            raise BadInput(f"A, B, C: no equilibrium holds y at an arbitrary reference "
                             f"(residual {residual:.3g} must be <= 1e-8); tracking is impossible")
        E, F = solution[:n], solution[n:]
        E.setflags(write=False)
        F.setflags(write=False)
        return E, F

    @property
    def n_x(self) -> int:
        return self.A.shape[0]

    @property
    def m_u(self) -> int:
        return self.B.shape[1]

    @property
    def m_w(self) -> int:
        return self.B_xw.shape[1]

    @property
    def m_y(self) -> int:
        return self.C.shape[0]

    @property
    def m_z(self) -> int:
        return self.m_y + self.m_u

    @property
    def C_zx(self) -> np.ndarray:
        """[Qy C; 0] (eq. 13)."""
        return np.vstack([self.Qy @ self.C, np.zeros((self.m_u, self.n_x))])

    @property
    def D_zr(self) -> np.ndarray:
        """[-Qy; 0] (eq. 13)."""
        return np.vstack([-self.Qy, np.zeros((self.m_u, self.m_y))])

    @property
    def D_zu(self) -> np.ndarray:
        """[0; Qu] (eq. 13)."""
        return np.vstack([np.zeros((self.m_y, self.m_u)), self.Qu])

    def tracking_gain(self, Kx: np.ndarray) -> np.ndarray:
        """Kr = F - Kx E: u = Kx (x - E r) + F r has unit DC gain r -> y (ERRATA 6).

        For the paper plant F = 0 and this is ERRATA 6's Kr = -Kx E.
        """
        return self.F - Kx @ self.E


# eq. (39): averaged state matrix of the Moving Slide, Ts = 0.01 s.
PAPER_A = np.array([
    [1, 0, 0, 0.01, 1.8789e-9, -6.3286e-13],
    [0, 1, 0, -5.8784e-10, 0.01, -4.0357e-12],
    [0, 0, 1, 1.9878e-6, -1.7937e-5, 0.01],
    [0, 0, 0, 1, 3.8207e-7, -1.2168e-10],
    [0, 0, 0, -2.2561e-7, 1, -8.0817e-10],
    [0, 0, 0, 0.00039757, -0.0035874, 1],
])
PAPER_A.setflags(write=False)

# eq. (40) with ERRATA 1: B[4, 1] = -0.010626 (printed -0.016626).
PAPER_B = np.array([
    [-5.507e-5, -5.4653e-5, 5.5052e-5, 5.4642e-5],
    [5.3431e-5, -5.3128e-5, -5.346e-5, 5.3159e-5],
    [-0.0017779, -0.0017399, -0.0017781, -0.0017403],
    [-0.011014, -0.010931, 0.01101, 0.010929],
    [0.010686, -0.010626, -0.010692, 0.010632],
    [-0.35558, -0.34797, -0.35561, -0.34807],
])
PAPER_B.setflags(write=False)


def paper_plant(qy: np.ndarray | float = 0.05, qu: np.ndarray | float = 1e-4,
                A: np.ndarray | None = None, B: np.ndarray | None = None) -> GeneralisedPlant:
    """The paper's plant (eqs. 39-41): C = [I_3 0], B_xw = I_6, Ts = 0.01 s.

    ``A``, ``B`` replace the printed matrices (e.g. by the robot's averaged model).
    """
    A = PAPER_A if A is None else A
    B = PAPER_B if B is None else B
    n = np.shape(A)[0] if np.ndim(A) == 2 else 6
    return GeneralisedPlant(A=A, B=B, B_xw=np.eye(n), C=np.eye(3, n), Qy=qy, Qu=qu, Ts=0.01)
