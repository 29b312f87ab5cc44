"""Pure numpy/scipy/numba core of kviewer: no Qt, no VTK.

Usable from a notebook or a script; the scene and app layers build on it.
"""

from .backlund import bianchi_fourth, bianchi_theta0
from .convergence import ConvergenceResult, convergence_study, fit_slope
from .curves import Constant, Curve, Formula, Spline, as_curve, curve_from_dict
from .net import KNet, iter_surface_rows, sample_goursat, solve_net
from .presets import PRESETS, Preset, get_preset
from .smooth import SmoothSolution, solve_smooth

__all__ = [
    "PRESETS",
    "Constant",
    "ConvergenceResult",
    "Curve",
    "Formula",
    "KNet",
    "Preset",
    "SmoothSolution",
    "Spline",
    "as_curve",
    "bianchi_fourth",
    "bianchi_theta0",
    "convergence_study",
    "curve_from_dict",
    "fit_slope",
    "get_preset",
    "iter_surface_rows",
    "sample_goursat",
    "solve_net",
    "solve_smooth",
]
