"""kviewer: smooth and discrete K-surfaces (constant negative Gaussian curvature).

>>> import kviewer
>>> F = kviewer.discrete_surface("0.5 + 0.3*sin(x)", 1.2, r=2.0, n=64)
>>> F.shape
(65, 65, 3)
"""

from .api import discrete_surface, gauss_map, smooth_surface

__version__ = "0.1.0"
__all__ = ["__version__", "discrete_surface", "gauss_map", "smooth_surface"]
