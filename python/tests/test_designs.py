"""tfc's designs held against python-control on the same matrices, to 1e-10 relative."""
import control
import numpy as np
import pytest

import tfc

RTOL = 1e-10


def close(a, b, rtol=RTOL):
    a, b = np.asarray(a), np.asarray(b)
    assert a.shape == b.shape
    assert np.linalg.norm(a - b) <= rtol * max(np.linalg.norm(b), 1e-300), (a, b)


def plants():
    """The chapter 3 Nomoto heading plant (SPEC: K = 0.5, T = 30 s, with the servo's
    integrator), a double integrator, and a seeded random 5-state, 2-input plant."""
    K, T = 0.5, 30.0
    yield "nomoto", np.array([[0, 1], [0, -1 / T]]), np.array([[0], [K / T]]), np.diag([1.0, 10.0]), np.array([[2.0]])
    yield "double_integrator", np.array([[0.0, 1], [0, 0]]), np.array([[0.0], [1]]), np.eye(2), np.eye(1)
    rng = np.random.default_rng(7)
    A = rng.standard_normal((5, 5))
    B = rng.standard_normal((5, 2))
    M = rng.standard_normal((5, 5))
    yield "random5", A, B, M @ M.T + np.eye(5), np.diag([1.0, 3.0])


@pytest.mark.parametrize("name,A,B,Q,R", list(plants()), ids=[p[0] for p in plants()])
def test_lqr_and_care_match_python_control(name, A, B, Q, R):
    K, S, E = control.lqr(A, B, Q, R)
    design = tfc.lqr(A, B, Q, R)
    close(design.K, K)
    close(design.P, S)
    close(np.sort_complex(design.poles), np.sort_complex(E), 1e-9)
    assert design.relative_residual < 1e-12
    X, _, G = control.care(A, B, Q, R)
    solution = tfc.care(A, B, Q, R)
    close(solution.P, X)
    close(solution.P, solution.P.T, 1e-14)


@pytest.mark.parametrize("name,A,B,Q,R", list(plants()), ids=[p[0] for p in plants()])
def test_dlqr_and_dare_match_python_control(name, A, B, Q, R):
    Ad = np.eye(len(A)) + 0.1 * A  # a sampled plant, its own stability irrelevant to the DARE
    Bd = 0.1 * B
    K, S, E = control.dlqr(Ad, Bd, Q, R)
    design = tfc.dlqr(Ad, Bd, Q, R)
    close(design.K, K)
    close(design.P, S)
    assert np.all(np.abs(design.poles) < 1)
    X, _, _ = control.dare(Ad, Bd, Q, R)
    close(tfc.dare(Ad, Bd, Q, R).P, X)


def test_cross_weight_matches_python_control():
    _, A, B, Q, R = list(plants())[2]
    N = 0.1 * np.arange(10.0).reshape(5, 2)
    K, S, _ = control.lqr(A, B, Q, R, N)
    design = tfc.lqr(A, B, Q, R, N)
    close(design.K, K)
    close(design.P, S)


def test_lqr_servo_is_lqr_on_the_augmented_plant():
    A = np.array([[0, 1], [0, -1 / 30]])
    B = np.array([[0], [0.5 / 30]])
    C = np.array([[1.0, 0]])
    Q = np.diag([0.03, 1.0, 10.0])
    R = np.array([[1.0]])
    servo = tfc.lqr_servo(A, B, C, Q, R)
    A_aug = np.block([[np.zeros((1, 1)), -C], [np.zeros((2, 1)), A]])
    B_aug = np.vstack([np.zeros((1, 1)), B])
    close(servo.A_aug, A_aug, 1e-15)
    K, S, _ = control.lqr(A_aug, B_aug, Q, R)
    close(servo.K, K)
    close(servo.P, S)
    close(np.hstack([servo.Ki, servo.Kx]), servo.K, 1e-15)


def test_margins_match_python_control():
    # The Nomoto plant under the LQR state feedback, broken at the rudder: L = K (sI - A)^-1 B.
    A = np.array([[0, 1], [0, -1 / 30]])
    B = np.array([[0], [0.5 / 30]])
    K = tfc.lqr(A, B, np.diag([1.0, 10.0]), np.array([[2.0]])).K
    loop = control.ss(A, B, K, 0)
    gm, pm, wcg, wcp = control.margin(loop)
    m = tfc.margins(A, B, K)
    assert np.isinf(gm) and np.isinf(m.gain_margin)
    close(m.phase_margin, np.radians(pm))
    close(m.gain_crossover, wcp)
    # A loop with both margins finite: three lags.
    A3 = np.array([[-1.0, 0, 0], [1, -2, 0], [0, 1, -3]])
    B3 = np.array([[1.0], [0], [0]])
    C3 = np.array([[0, 0, 30.0]])
    gm, pm, wcg, wcp = control.margin(control.ss(A3, B3, C3, 0))
    m = tfc.margins(A3, B3, C3)
    close(m.gain_margin, gm)
    close(m.phase_crossover, wcg)
    close(m.phase_margin, np.radians(pm))
    close(m.gain_crossover, wcp)
    assert 0 < m.delay_margin < np.inf


def test_bad_input_raises_tfc_errors_with_tfc_messages():
    with pytest.raises(tfc.InputError, match="B is 3x1"):
        tfc.lqr(np.eye(2), np.ones((3, 1)), np.eye(2), np.eye(1))
    with pytest.raises(ValueError, match="finite"):  # an InputError is a ValueError
        tfc.care(np.eye(2), np.ones((2, 1)), np.diag([np.nan, 1.0]), np.eye(1))
    with pytest.raises(tfc.RiccatiError, match="stabilis"):  # the mode at 2 is out of B's reach
        tfc.lqr(np.diag([1.0, 2.0]), np.array([[1.0], [0.0]]), np.eye(2), np.eye(1))
    with pytest.raises(tfc.InputError, match="method 'qz'"):
        tfc.care(np.eye(1), np.eye(1), np.eye(1), np.eye(1), method="qz")
    with pytest.raises(tfc.InputError, match="not one column"):
        tfc.margins(np.eye(2), np.eye(2), np.ones((1, 2)))
    assert issubclass(tfc.SolverError, RuntimeError) and issubclass(tfc.OutputError, OSError)


def test_lists_and_scalars_are_matrices():
    K = tfc.lqr([[0, 1], [0, 0]], [[0], [1]], [[1, 0], [0, 1]], 1).K
    close(K, [[1.0, np.sqrt(3)]], 1e-14)
    with pytest.raises(tfc.InputError, match=r"A: a matrix \(2-D array\) is needed, got shape \(2,\)"):
        tfc.lqr([0, 1], [[0], [1]], np.eye(2), 1)
