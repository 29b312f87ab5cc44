"""``matplotlib.pyplot`` run on its first use, for kviewer's own processes.

pyvista's plotting imports pyplot at its top (for a default colour cycle kviewer never
asks for), and running pyplot (its backends, the artists' docstrings) was 0.35-0.65 s of
each start of the window, of ``kviewer render`` and of the web page on this project's
machines. kviewer itself uses matplotlib's object API only (``Figure``, the Agg canvas).
The command line calls :func:`defer_pyplot` before anything imports pyvista; a library
user's process (a notebook) is left as it is.
"""

from __future__ import annotations

import importlib.machinery
import importlib.util
import sys
import threading
import types

__all__ = ["DeferredModule", "defer_pyplot"]

_NAME = "matplotlib.pyplot"
_lock = threading.RLock()


class DeferredModule(types.ModuleType):
    """Stands in sys.modules for a module not yet run: the import statement finds it (its
    ``__spec__`` is there), and its first attribute that it lacks runs the real module,
    which then replaces it in sys.modules; the names bound to the stand-in keep working
    (each attribute is the real module's)."""

    def __getattr__(self, name: str):
        return getattr(_real(self), name)


def _real(stand_in: DeferredModule) -> types.ModuleType:
    with _lock:
        real = stand_in.__dict__.get("_real")
        if real is None:
            spec = stand_in.__spec__
            real = importlib.util.module_from_spec(spec)
            stand_in._real = real  # a re-entrant use while it runs sees it, as an import would
            sys.modules[spec.name] = real
            try:
                spec.loader.exec_module(real)
            except BaseException:
                sys.modules[spec.name] = stand_in
                del stand_in._real
                raise
            parent, _, child = spec.name.rpartition(".")
            setattr(sys.modules[parent], child, real)
        return real


def defer_pyplot() -> bool:
    """Put the stand-in for ``matplotlib.pyplot`` in sys.modules; False where pyplot is
    imported already or matplotlib is not found (nothing is changed then)."""
    with _lock:
        if _NAME in sys.modules:
            return False
        parent = importlib.util.find_spec("matplotlib")  # found, not imported
        if parent is None or not parent.submodule_search_locations:
            return False
        spec = importlib.machinery.PathFinder.find_spec(_NAME, parent.submodule_search_locations)
        if spec is None or spec.loader is None:
            return False
        stand_in = DeferredModule(_NAME)
        stand_in.__spec__, stand_in.__loader__ = spec, spec.loader
        stand_in.__file__ = spec.origin
        sys.modules[_NAME] = stand_in
        return True
