"""tfc.Diagram: blocks composed from Python and simulated by the C++ engines."""
import numpy as np
import pytest
from scipy.linalg import expm

import tfc

M, C_DRAG = 2.0, 0.4
A = np.array([[0, 0, 1, 0], [0, 0, 0, 1], [0, 0, -C_DRAG / M, 0], [0, 0, 0, -C_DRAG / M]])
B = np.array([[0, 0], [0, 0], [1 / M, 0], [0, 1 / M]])
X0 = np.array([10.0, -5, 0, 0])


def mimo_loop():
    K = tfc.lqr(A, B, np.diag([1, 1, 0.1, 0.1]), np.eye(2)).K
    d = tfc.Diagram()
    d.state_space("plant", A, B, np.eye(2, 4), x0=X0)
    d.state_feedback("lqr", K)
    d.connect("plant.x", "lqr.x")
    d.connect("lqr.u", "plant.u")
    d.export_output("plant.y", "position")
    d.export_output("lqr.u", "force")
    return d, K


def test_an_lqr_loop_runs_exactly_on_the_exact_engine():
    d, K = mimo_loop()
    run = d.simulate(t_end=20, output_interval=0.01)
    assert run.summary["engine"] == "exact"  # automatic: the loop is linear
    t = run.table["t"]
    assert len(t) == 2001 and t[-1] == pytest.approx(20)
    closed = A - B @ K
    for k in (100, 1000, 2000):
        x = expm(closed * t[k]) @ X0
        np.testing.assert_allclose([run.table["position_1"][k], run.table["position_2"][k]], x[:2], rtol=0, atol=1e-9)
        np.testing.assert_allclose([run.table["force_1"][k], run.table["force_2"][k]], -K @ x, rtol=0, atol=1e-9)
    cvode = d.simulate(t_end=20, output_interval=0.01, engine="monolithic", rtol=1e-12, atol=1e-13)
    assert cvode.summary["solver"]["steps"] > 0
    np.testing.assert_allclose(cvode.table["position_1"], run.table["position_1"], rtol=0, atol=1e-8)


def test_a_servo_tracks_a_stepped_reference():
    # The chapter 3 Nomoto heading plant (K = 0.5, T = 30 s) under the LQR servo.
    Ap = np.array([[0, 1], [0, -1 / 30]])
    Bp = np.array([[0], [0.5 / 30]])
    Cp = np.array([[1.0, 0]])
    servo = tfc.lqr_servo(Ap, Bp, Cp, np.diag([0.03, 1, 10]), np.eye(1))
    d = tfc.Diagram()
    d.state_space("ship", Ap, Bp, Cp)
    d.servo("servo", servo.Ki, servo.Kx, Cp)
    d.steps("heading", [0, 100], [0.5, -0.2])
    d.connect("heading.y", "servo.r")
    d.connect("ship.x", "servo.x")
    d.connect("servo.u", "ship.u")
    d.export_output("ship.y", "psi")
    run = d.simulate(t_end=400, output_interval=0.5)
    assert run.summary["engine"] == "exact"
    psi = run.table["psi"]
    assert psi[int(99.5 / 0.5)] == pytest.approx(0.5, abs=1e-3)  # settled before the second step
    assert psi[-1] == pytest.approx(-0.2, abs=1e-6)
    assert run.summary["solver"]["events"] >= 1  # the step is an event of the engine


def test_bad_blocks_and_ports_are_refused_when_made():
    d = tfc.Diagram()
    with pytest.raises(tfc.InputError, match="B needs one row per state"):
        d.state_space("plant", np.eye(2), np.ones((3, 1)), np.eye(2))
    d.state_space("plant", np.eye(2), np.ones((2, 1)), np.eye(2))
    with pytest.raises(tfc.InputError, match="block 'plant' has no output port 'z'"):
        d.connect("plant.z", "plant.u")
    with pytest.raises(tfc.InputError, match="engine 'rk4'"):
        d.simulate(1.0, engine="rk4")
