"""kviewer: smooth and discrete K-surfaces (constant negative Gaussian curvature).

>>> import kviewer
>>> F = kviewer.discrete_surface("0.5 + 0.3*sin(x)", 1.2, r=2.0, n=64)
>>> F.shape
(65, 65, 3)
"""

from typing import TYPE_CHECKING

__version__ = "0.1.0"
__all__ = ["__version__", "discrete_surface", "gauss_map", "smooth_surface"]

if TYPE_CHECKING:
    from .api import discrete_surface, gauss_map, smooth_surface


def __getattr__(name: str):
    # the functions (numba, scipy) are imported on first use, so that ``kviewer --help``
    # and the subcommands import only what they need
    if name in __all__:
        from . import api

        return getattr(api, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
