"""numba caches the compiled kernels beside their module (an editable install writes
``kviewer/core/__pycache__``; a read-only install falls back to numba's per-user cache),
so that a fresh install compiles them once and later processes load them."""

import os

import numba
import pytest

from kviewer.core import _kernels as K


def test_the_kernels_cache_lies_beside_their_module_where_it_is_writable():
    folder = os.path.join(os.path.dirname(K.__file__), "__pycache__")
    if os.environ.get("NUMBA_CACHE_DIR") or not os.access(os.path.dirname(K.__file__), os.W_OK):
        pytest.skip("numba's own cache folder (NUMBA_CACHE_DIR, or a read-only install)")
    kernels = [f for f in vars(K).values() if isinstance(f, numba.core.registry.CPUDispatcher)]
    assert kernels
    for f in kernels:
        assert f._cache._cache_path == folder


def test_the_warm_up_compiles_every_kernel(tmp_path):
    """``python -m kviewer.core.warm`` (run by ``make env``) leaves no kernel for the first
    window to compile: in a process with an empty cache, every dispatcher is compiled."""
    import subprocess
    import sys

    code = (
        "from kviewer.core.warm import dispatchers, warm\n"
        "warm()\n"
        "print(' '.join(f.__name__ for f in dispatchers() if not f.signatures) or 'none')\n"
        "print(len(dispatchers()))\n"
    )
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path)}
    done = subprocess.run(
        [sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True
    )
    missing, count = done.stdout.split("\n")[:2]
    assert missing == "none", f"kernels the warm-up does not compile: {missing}"
    assert int(count) >= 12
    assert any(tmp_path.rglob("*.nbi"))  # written to the cache
