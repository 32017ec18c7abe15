"""tfc from Python: the C++ library's Riccati designs and margins, and its scenario runs.

numpy in, numpy out. Errors carry tfc's own messages: ``tfc.InputError`` (a ``ValueError``;
``tfc.ScenarioError`` is one) for bad matrices, keys and values, ``tfc.RiccatiError`` (a
``ValueError``) for a design with no stabilising solution, ``tfc.SolverError`` (a
``RuntimeError``) when the integrator fails, ``tfc.OutputError`` (an ``OSError``).
"""
from tfc._core import (
    Error,
    InputError,
    LqrResult,
    LqrServoResult,
    Margins,
    OutputError,
    RiccatiError,
    RiccatiResult,
    ScenarioError,
    SolverError,
    __version__,
)
from tfc.designs import care, dare, dlqr, dlqr_servo, lqr, lqr_servo, margins
from tfc.diagram import Diagram
from tfc.runs import Run, run

__all__ = [
    "Error", "InputError", "ScenarioError", "RiccatiError", "SolverError", "OutputError",
    "RiccatiResult", "LqrResult", "LqrServoResult", "Margins",
    "care", "dare", "lqr", "dlqr", "lqr_servo", "dlqr_servo", "margins",
    "Run", "run", "Diagram", "__version__",
]
