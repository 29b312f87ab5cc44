"""Property-based tests (hypothesis) of the error boundary: random formulas, mutated
session files and random API arguments each give a result or a one-line ValueError,
within a time bound and an address-space bound (:mod:`tests.core.limits`), never
another exception, a hang, a blow-up or a non-finite result.

The examples are derandomized (the same every run, so CI is stable) and few enough that
the module takes well under a minute; raise ``max_examples`` locally to search harder.
"""

import copy
import json
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from kviewer import discrete_surface, smooth_surface
from kviewer.core import PRESETS
from kviewer.core.curves import Formula, check_curve
from kviewer.core.net import solve_net
from kviewer.core.session import Session
from kviewer.core.smooth import estimate_smooth

from .limits import Worker, bounded

SETTINGS = dict(
    deadline=None,  # time is bounded by the tests themselves, generously for a busy CI
    derandomize=True,
    database=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)

# --- formulas from the grammar ----------------------------------------------------------

FUNCTIONS = (
    "sin cos tan arcsin arccos arctan arctan2 sinh cosh tanh arcsinh arccosh arctanh exp "
    "log log10 log2 sqrt abs sign floor ceil minimum maximum hypot asin acos atan atan2 sech"
).split()
NUMBERS = st.one_of(
    st.integers(0, 10**6).map(str),
    st.sampled_from(["9", "10", "2", "300", "400", "1e308", "1e999", "0.5", "1e-320", "10**400"]),
    st.floats(0, 1e300, allow_nan=False, allow_infinity=False).map(repr),
    st.integers(10**20, 10**60).map(str),
)
ATOMS = st.one_of(NUMBERS, st.just("x"), st.sampled_from(["pi", "e", "tau"]))


def _compound(sub):
    return st.one_of(
        st.tuples(sub, st.sampled_from(["+", "-", "*", "/", "**", "%", "//"]), sub).map(
            lambda t: f"({t[0]} {t[1]} {t[2]})"
        ),
        st.tuples(st.sampled_from(["-", "+", "--"]), sub).map("".join),
        # calls with the right number of inputs and the wrong one
        st.tuples(st.sampled_from(FUNCTIONS), st.lists(sub, min_size=0, max_size=3)).map(
            lambda t: f"{t[0]}({', '.join(t[1])})"
        ),
        st.tuples(sub, sub).map(lambda t: f"{t[0]}**{t[1]}**{t[0]}"),  # towers
    )


FORMULAS = st.recursive(ATOMS, _compound, max_leaves=24)
NOISE = st.text(alphabet="x()+-*/%. 0123456789eaisnpq,=[]_'\"", max_size=60)


def _judge_formula(text: str) -> str:
    """Formula(text) and its check on [0, 4]: a curve with finite checked values, or a
    ValueError, and nothing written into the caller's array."""
    try:
        f = Formula(text)
    except ValueError as exc:
        assert "\n" not in str(exc)
        return "formula refused"
    x = np.linspace(-1.0, 5.0, 33)
    before = x.copy()
    try:
        y = f(x)
    except ValueError:
        pass
    else:
        assert y.shape == x.shape and y.dtype == np.float64
    np.testing.assert_array_equal(x, before)
    try:
        m = check_curve(f, 0.0, 4.0, "a0")
    except ValueError as exc:
        assert "\n" not in str(exc)
        return "formula refused on [0, 4]"
    assert math.isfinite(m)
    return "formula accepted"


@pytest.fixture(scope="module")
def worker():
    w = Worker()
    yield w
    w.close()


@settings(max_examples=800, **SETTINGS)
@given(text=st.one_of(FORMULAS, NOISE))
def test_random_formulas_give_a_curve_or_a_value_error(worker, text):
    out = worker(_judge_formula, text, seconds=5)  # a hang or a blow-up fails here
    event(out.value)
    assert out.seconds < 1  # measured: under a millisecond


# --- mutated session files -----------------------------------------------------------------

DEEP = "__deep__"
HOSTILE_VALUES = st.one_of(
    st.floats(0.05, 6),  # plausible values, so that some mutants stay valid
    st.integers(1, 300),
    st.sampled_from(
        [True, False, None, "", "128", "x" * 3000, [], {}, [1.0], {"kind": "constant"}, DEEP]
    ),
    st.sampled_from([0, -1, 1, 2, 1.5, 10**400, -(10**400), 2**63, 1e308, -1e308, 1e-320]),
    st.sampled_from([float("inf"), float("-inf"), float("nan")]),
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(-(10**6), 10**6),
    st.lists(st.floats(-10, 10), max_size=300),
    st.lists(st.tuples(st.floats(0.01, 100), st.floats(-10, 10)).map(list), max_size=60),
    st.sampled_from(
        [
            {"kind": "formula", "expression": "9**9**9"},
            {"kind": "formula", "expression": "1/(x-2)"},
            {"kind": "formula", "expression": "sin(x, x)"},
            {"kind": "formula", "expression": "-" * 1000 + "x"},
            {"kind": "constant", "value": 300.0},
            {"kind": "constant", "value": 2000.0},
            {"kind": "spline", "x": list(range(1000)), "y": [0.0] * 1000},
        ]
    ),
)


def _paths(d, prefix=()):
    """Every (path, value) inside a session dict, containers included."""
    yield prefix, d
    if isinstance(d, dict):
        for k, v in d.items():
            yield from _paths(v, prefix + (k,))
    elif isinstance(d, list):
        for i, v in enumerate(d):
            yield from _paths(v, prefix + (i,))


def _session_dicts():
    out = []
    for name in PRESETS:
        s = Session.from_preset(name)
        out.append(s.to_dict())
        out.append(s.replace(chain=[(1.2, 0.5), (0.8, -0.3)], stage=1, lam=1.3).to_dict())
    return out


BASES = _session_dicts()


def _hostile(draw):
    return copy.deepcopy(draw(HOSTILE_VALUES))  # the mutants are mutated further


@st.composite
def mutated_sessions(draw):
    d = json.loads(json.dumps(draw(st.sampled_from(BASES))))
    for _ in range(draw(st.integers(1, 3))):
        paths = [p for p, _ in _paths(d) if 0 < len(p) <= 3]
        path = draw(st.sampled_from(paths))
        parent = d
        for k in path[:-1]:
            parent = parent[k]
        action = draw(st.sampled_from(["replace", "replace", "replace", "delete", "add"]))
        if action == "delete":
            del parent[path[-1]]
        elif action == "add" and isinstance(parent, dict):
            parent[draw(st.sampled_from(["evil", "x", "n", "kind"]))] = _hostile(draw)
        else:
            parent[path[-1]] = _hostile(draw)
    text = json.dumps(d)  # NaN and Infinity as Python writes them
    return text.replace(json.dumps(DEEP), "[" * 1000 + "]" * 1000)


def _load_and_use(text: str):
    """What `kviewer render FILE` does with a session, short of rendering: load it,
    estimate its smooth reference, solve its net where that is cheap."""
    s = Session.from_json(text)
    estimate_smooth(s.a0, s.b0, s.r, backlund=s.chain, lam_range=(s.lam,)).check()
    if max(s.cells) <= 256:
        F = solve_net(s.a0, s.b0, s.r, s.n, backlund=s.chain, sampling=s.sampling)
        F = F.surface(s.lam, s.shown_stage)
        assert np.isfinite(F).all()
    return "ok"


@settings(max_examples=200, **SETTINGS)
@given(text=mutated_sessions())
def test_mutated_sessions_give_a_session_or_a_one_line_value_error(worker, text):
    out = worker(_load_and_use, text, seconds=20)
    event(f"session {out.kind}")
    if out.refused:
        assert "\n" not in out.value and len(out.value) < 600, out.value
    assert out.seconds < 20


# --- random API arguments -------------------------------------------------------------------


def _writer(x):
    np.cos(x, out=x)
    return 0.5 * x


CURVES = st.one_of(
    st.floats(-5, 5),
    st.sampled_from([0.0, 300.0, 1000.0, 1e300, float("nan"), 10**400, True, None, "x", ""]),
    st.sampled_from(["0.5 + 0.3*sin(2*x)", "1/(x-2)", "sqrt(x)", "9**9**9", "x**x", "log(x)"]),
    st.sampled_from([np.sin, _writer, np.exp, abs]),
    FORMULAS.filter(lambda t: len(t) < 200),
)
REALS_HOSTILE = st.sampled_from(
    [0, -1, 10**400, float("inf"), float("nan"), True, "4", 1e-300, 1e300]
)
REALS = st.one_of(st.floats(0.25, 4), st.floats(0.25, 4), REALS_HOSTILE)
SIZES = st.one_of(
    st.integers(1, 64),
    st.integers(1, 64),
    st.sampled_from([0, -3, 1.5, 10**400, 2**40, 10**6, True, float("inf"), "8"]),
)
LAMS = st.one_of(
    st.floats(0.3, 3),
    st.floats(-300, 300).map(lambda t: 10.0**t),
    st.sampled_from([0.0, -1.0, float("nan"), float("inf"), 1e-160, 10**400, "1"]),
)
STEPS = st.tuples(
    st.one_of(st.floats(0.3, 3), st.floats(-6, 6).map(lambda t: 10.0**t), st.just(10**400)),
    st.one_of(st.floats(-4, 4), st.sampled_from([float("nan"), 10**400, "0.5"])),
)
CHAINS = st.one_of(
    st.lists(STEPS, max_size=3),
    st.lists(STEPS, max_size=3).map(iter),  # a generator
    st.sampled_from([3, "ab", [(1.0,)], [(1.0, 2.0, 3.0)], [(1.2, 0.5)] * 25]),
)


def _result(fn, *args, **kwargs):
    F = fn(*args, **kwargs)
    n = int(args[3])
    assert isinstance(F, np.ndarray) and F.shape == (n + 1, n + 1, 3) and F.dtype == np.float64
    assert np.isfinite(F).all()
    return "ok"


@settings(max_examples=150, **SETTINGS)
@given(CURVES, CURVES, REALS, SIZES, LAMS, CHAINS, st.sampled_from(["midpoint", "vertex", "x"]))
def test_discrete_surface_gives_a_finite_net_or_a_value_error(
    worker, a0, b0, r, n, lam, chain, sampling
):
    out = worker(
        _result, discrete_surface, a0, b0, r, n, lam=lam, backlund=chain, sampling=sampling
    )
    event(f"net {out.kind}")
    assert out.seconds < 20


@settings(max_examples=60, **SETTINGS)
@given(CURVES, CURVES, st.one_of(st.floats(0.25, 2), REALS_HOSTILE), SIZES, LAMS, CHAINS)
def test_smooth_surface_gives_a_finite_surface_or_a_value_error(a0, b0, r, n, lam, chain):
    out = bounded(_result, smooth_surface, a0, b0, r, n, lam=lam, backlund=chain, seconds=30)
    event(f"smooth {out.kind}")
    assert out.seconds < 30
