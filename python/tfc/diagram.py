"""tfc.Diagram: a plant, a law and a reference composed from Python as blocks of the C++
block layer (tfc/sim/diagram.hpp), and simulated by its engines.

::

    d = tfc.Diagram()
    d.state_space("plant", A, B, C, D, x0=[10, -5, 0, 0])
    d.state_feedback("lqr", tfc.lqr(A, B, Q, R).K)       # u = -K x
    d.connect("plant.x", "lqr.x")
    d.connect("lqr.u", "plant.u")
    d.export_output("plant.y", "position")
    run = d.simulate(t_end=20, output_interval=0.01)      # the exact engine: the loop is linear

Ports: a state space has input "u" and outputs "y" and "x"; a state feedback input "x",
output "u"; a servo inputs "r" and "x", output "u"; steps output "y".
"""
from __future__ import annotations

import json

import numpy as np

from tfc import _core
from tfc.runs import Run


class Diagram:
    """Blocks and connections; each call is checked as it is made, and each simulation
    builds the diagram anew from them."""

    def __init__(self):
        self._calls: list[tuple[str, tuple]] = []
        self._probe = _core._DiagramBuilder()  # refuses a bad block or connection at once

    def _record(self, method: str, *args) -> "Diagram":
        getattr(self._probe, method)(*args)
        self._calls.append((method, args))
        return self

    def state_space(self, name: str, A, B, C, D=None, x0=None) -> "Diagram":
        """x' = A x + B u, y = C x + D u (D zeros if not given), from x0 (zeros)."""
        A, B, C = (np.atleast_2d(np.asarray(M, dtype=float)) for M in (A, B, C))
        D = np.zeros((C.shape[0], B.shape[1])) if D is None else np.atleast_2d(np.asarray(D, dtype=float))
        x0 = None if x0 is None else np.asarray(x0, dtype=float).ravel()
        return self._record("state_space", name, A, B, C, D, x0)

    def state_feedback(self, name: str, K) -> "Diagram":
        """u = -K x."""
        return self._record("state_feedback", name, np.atleast_2d(np.asarray(K, dtype=float)))

    def sampled_state_feedback(self, name: str, K, period: float) -> "Diagram":
        """u_k = -K x(t_k) every `period` s, held between samples."""
        return self._record("sampled_state_feedback", name, np.atleast_2d(np.asarray(K, dtype=float)), float(period))

    def servo(self, name: str, Ki, Kx, C) -> "Diagram":
        """The LQR servo u = -Ki xi - Kx x, xi' = r - C x (gains of tfc.lqr_servo)."""
        mats = (np.atleast_2d(np.asarray(M, dtype=float)) for M in (Ki, Kx, C))
        return self._record("servo", name, *mats)

    def sampled_servo(self, name: str, Ki, Kx, C, period: float) -> "Diagram":
        """The discrete servo of tfc.dlqr_servo, every `period` s."""
        mats = (np.atleast_2d(np.asarray(M, dtype=float)) for M in (Ki, Kx, C))
        return self._record("sampled_servo", name, *mats, float(period))

    def steps(self, name: str, times, values) -> "Diagram":
        """A piecewise-constant reference: values[i] from times[i] on."""
        return self._record("steps", name, [float(t) for t in times], [float(v) for v in values])

    def connect(self, source: str, target: str) -> "Diagram":
        """An output port ("block.port") to an input port."""
        return self._record("connect", source, target)

    def export_output(self, source: str, name: str) -> "Diagram":
        """An output port as columns of the table: name_1, name_2, ... (name if it is one)."""
        return self._record("export_output", source, name)

    def simulate(self, t_end: float, output_interval: float = 0.1, *, t_start: float = 0.0,
                 engine: str = "automatic", rtol: float = 1e-8, atol: float = 1e-10) -> Run:
        """Simulates on the engine named (automatic: the exact flow where the diagram is
        linear between its events, else CVODE); the table holds t and the exported outputs."""
        builder = _core._DiagramBuilder()
        for method, args in self._calls:
            getattr(builder, method)(*args)
        summary, names, columns = builder.simulate(float(t_start), float(t_end), float(output_interval), engine,
                                                   float(rtol), float(atol))
        return Run(json.loads(summary), names, columns, "")
