"""Generic hybrid-system core: H = (C, F, D, G), its simulator and its solutions.

Knows nothing of palms or blocks; the palm–object model and the bouncing ball are built on it.
"""

from nonprehensile.hybrid.inputs import FunctionInput, Input, PiecewiseConstantInput, ZeroInput, as_input
from nonprehensile.hybrid.simulator import SimulationOptions, simulate
from nonprehensile.hybrid.solution import Ambiguity, HybridSolution, Jump, Termination
from nonprehensile.hybrid.system import Guard, HybridSystem, Mode, Priority

__all__ = [
    "Ambiguity",
    "FunctionInput",
    "Guard",
    "HybridSolution",
    "HybridSystem",
    "Input",
    "Jump",
    "Mode",
    "PiecewiseConstantInput",
    "Priority",
    "SimulationOptions",
    "Termination",
    "ZeroInput",
    "as_input",
    "simulate",
]
