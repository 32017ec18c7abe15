"""The designs with numpy's conversions: any array-like (lists, ints) is taken as a float
matrix, a scalar as 1 x 1; the answers come from the C++ library (tfc._core)."""
from __future__ import annotations

import numpy as np

from tfc import _core


def matrix(name: str, value) -> np.ndarray:
    a = np.asarray(value, dtype=float)
    if a.ndim == 0:
        return a.reshape(1, 1)
    if a.ndim != 2:
        raise _core.InputError(f"{name}: a matrix (2-D array) is needed, got shape {a.shape}")
    return a


def care(A, B, Q, R, N=None, method: str = "automatic", residual_tolerance: float = 1e-8) -> _core.RiccatiResult:
    """A'P + PA - (PB + N) R^-1 (B'P + N') + Q = 0: its stabilising solution."""
    return _core.care(*_four(A, B, Q, R), _cross(N), method, residual_tolerance)


def dare(A, B, Q, R, N=None, method: str = "automatic", residual_tolerance: float = 1e-8) -> _core.RiccatiResult:
    """A'PA - P - (A'PB + N)(R + B'PB)^-1 (B'PA + N') + Q = 0: its stabilising solution."""
    return _core.dare(*_four(A, B, Q, R), _cross(N), method, residual_tolerance)


def lqr(A, B, Q, R, N=None, method: str = "automatic", residual_tolerance: float = 1e-8) -> _core.LqrResult:
    """Continuous LQR, u = -K x: K, the Riccati solution P, the closed loop's poles."""
    return _core.lqr(*_four(A, B, Q, R), _cross(N), method, residual_tolerance)


def dlqr(A, B, Q, R, N=None, method: str = "automatic", residual_tolerance: float = 1e-8) -> _core.LqrResult:
    """Discrete LQR, u[k] = -K x[k]."""
    return _core.dlqr(*_four(A, B, Q, R), _cross(N), method, residual_tolerance)


def lqr_servo(A, B, C, Q, R) -> _core.LqrServoResult:
    """The LQR servo (SPEC section 2): integrators xi' = r - C x prepended, Q over [xi; x]."""
    return _core.lqr_servo(matrix("A", A), matrix("B", B), matrix("C", C), matrix("Q", Q), matrix("R", R))


def dlqr_servo(A, B, C, Q, R, Ts: float) -> _core.LqrServoResult:
    """The discrete LQR servo: xi[k+1] = xi[k] + Ts (r - C x[k])."""
    return _core.dlqr_servo(matrix("A", A), matrix("B", B), matrix("C", C), matrix("Q", Q), matrix("R", R), Ts)


def margins(A, B, C, D: float = 0.0, delay: float = 0.0, w_min: float = 1e-4, w_max: float = 1e4,
            points: int = 4000) -> _core.Margins:
    """Gain, phase and delay margins of the loop L(s) = C (sI - A)^-1 B + D (B a column,
    C a row), with an added delay."""
    B, C = np.asarray(B, dtype=float), np.asarray(C, dtype=float)
    return _core.margins(matrix("A", A), B.reshape(-1, 1) if B.ndim == 1 else matrix("B", B),
                         C.reshape(1, -1) if C.ndim == 1 else matrix("C", C), D, delay, w_min, w_max, points)


def _four(A, B, Q, R):
    return matrix("A", A), matrix("B", B), matrix("Q", Q), matrix("R", R)


def _cross(N):
    return None if N is None else matrix("N", N)
