"""Pure numpy/scipy/numba core of kviewer: no Qt, no VTK.

Usable from a notebook or a script; the scene and app layers build on it. The names
below are imported on first use (numba and scipy take seconds), so that a module of
kviewer that needs only the session or the presets does not pay for the solver.
"""

from importlib import import_module
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from .backlund import bianchi_fourth, bianchi_theta0
    from .convergence import ConvergenceResult, convergence_study, fit_slope
    from .curves import Constant, Curve, Formula, Spline, as_curve, curve_from_dict
    from .net import KNet, iter_surface_rows, sample_goursat, solve_net
    from .presets import PRESETS, Preset, get_preset
    from .smooth import SmoothSolution, solve_smooth

_MODULE = {
    "bianchi_fourth": "backlund",
    "bianchi_theta0": "backlund",
    "ConvergenceResult": "convergence",
    "convergence_study": "convergence",
    "fit_slope": "convergence",
    "Constant": "curves",
    "Curve": "curves",
    "Formula": "curves",
    "Spline": "curves",
    "as_curve": "curves",
    "curve_from_dict": "curves",
    "KNet": "net",
    "iter_surface_rows": "net",
    "sample_goursat": "net",
    "solve_net": "net",
    "PRESETS": "presets",
    "Preset": "presets",
    "get_preset": "presets",
    "SmoothSolution": "smooth",
    "solve_smooth": "smooth",
}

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


def __getattr__(name: str):
    module = _MODULE.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    return getattr(import_module(f".{module}", __name__), name)


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
