"""Every hostile input of the issue "No silent failure anywhere" (formulas, session files,
the API): each is refused with a one-line ValueError, quickly and without allocating,
or gives the right answer; none hangs, blows up, or returns a wrong or NaN result."""

import json
import os
import signal
import time

import numpy as np
import pytest

from kviewer import discrete_surface, smooth_surface
from kviewer.core import Formula, Spline, get_preset, solve_net, solve_smooth
from kviewer.core.curves import CURVE_BOUND, check_curve
from kviewer.core.net import MAX_CHAIN
from kviewer.core.session import MAX_SESSION_BYTES, Session
from kviewer.core.smooth import estimate_smooth

from .limits import MEMORY_LIMIT, Worker, bounded


def refused(fn, *args, match=None, seconds=10.0):
    """fn(*args) gives a one-line ValueError (matching ``match``) in a bounded child."""
    out = bounded(fn, *args, seconds=seconds)
    assert out.refused, f"not refused: {out}"
    assert "\n" not in out.value, out.value
    if match is not None:
        assert match in out.value, out.value
    return out


# --- formulas --------------------------------------------------------------------------


@pytest.mark.parametrize(
    "text",
    ["9**9**9", "10**10**8", "2**2**40", "10**400", "2**2**2**2**2", "(10**300)*(10**300)"],
)
def test_huge_constant_powers_are_inf_at_once_and_refused(text):
    # they used to compute an exact integer power for hours, or raise OverflowError
    out = refused(Formula, text, match="not finite", seconds=5)
    assert out.seconds < 2


def test_a_huge_power_of_x_is_refused_where_it_is_not_finite():
    f = Formula("x**9**9**9")  # float64: 0 below 1, inf beyond
    assert f(np.array([0.5]))[0] == 0.0
    with pytest.raises(ValueError, match="a0 is not finite at x = 1"):
        discrete_surface(f, 1.0, 4.0, 16)
    assert discrete_surface(f, 1.0, 0.9, 16).shape == (17, 17, 3)  # fine on [0, 0.9]


@pytest.mark.parametrize("text", ["(-8)**(1/3)", "(-1)**0.5", "sin", "sin + 1", "sin(sin)"])
def test_nan_constants_and_bare_functions_are_value_errors(text):
    with pytest.raises(ValueError):
        Formula(text)


def test_a_nan_part_of_a_formula_is_refused_not_dropped():
    # (-8)**(1/3) used to be complex with its imaginary part dropped "with a warning"
    for fn in (discrete_surface, smooth_surface):
        with pytest.raises(ValueError, match="a0 is not finite at x = 0"):
            fn("(-8)**(1/3) + 0*x", 1.0, 2.0, 8)


@pytest.mark.parametrize(
    "text",
    ["-" * 1000 + "x", "+".join(["x"] * 10_000), "+".join(["x"] * 200_000), "(" * 300 + "x"],
)
def test_long_and_deep_formulas_are_value_errors(text):
    # RecursionError or MemoryError from the parser before
    t = time.perf_counter()
    with pytest.raises(ValueError, match="too long|too complex|nested|not valid"):
        Formula(text)
    assert time.perf_counter() - t < 1


@pytest.mark.parametrize("text", ["sin(x, x)", "hypot(x, 1, x)", "minimum(x, 1, x)"])
def test_an_extra_argument_is_refused_not_passed_as_out(text):
    # numpy took the extra argument as out= and overwrote the caller's x
    with pytest.raises(ValueError, match="takes exactly"):
        Formula(text)


def test_a_formula_never_writes_into_the_caller_s_array():
    x = np.linspace(0, 1, 7)
    before = x.copy()
    y = Formula("sin(x) + hypot(x, 1)")(x)
    np.testing.assert_array_equal(x, before)
    np.testing.assert_allclose(y, np.sin(before) + np.hypot(before, 1))


def test_a_callable_that_writes_into_its_argument_corrupts_nothing():
    def writer(x):
        np.sin(x, out=x)  # writes into the array it was given
        return x

    pure = lambda x: np.sin(x)  # noqa: E731
    np.testing.assert_array_equal(
        discrete_surface(writer, 1.0, 2.0, 32), discrete_surface(pure, 1.0, 2.0, 32)
    )
    F = smooth_surface(writer, 1.0, 2.0, 16)
    assert np.isfinite(F).all()  # it was NaN: the solver's own nodes were overwritten
    np.testing.assert_allclose(F, smooth_surface(pure, 1.0, 2.0, 16), atol=1e-12)


@pytest.mark.parametrize(
    "func,match",
    [
        (lambda x: x + 0.5j, "complex"),
        (lambda x: np.exp(1j * x), "complex"),
        (lambda x: 1 / 0, "ZeroDivisionError"),
        (lambda x: None, "not numbers"),
        (lambda x: np.ones(3), "shape"),
    ],
)
def test_a_bad_callable_is_a_value_error(func, match):
    for fn in (discrete_surface, smooth_surface):
        with pytest.raises(ValueError, match=match):
            fn(func, 1.0, 2.0, 8)


# --- a curve is judged on its whole interval --------------------------------------------


@pytest.mark.parametrize("a0", ["1/(x-2)", "1/(x-2.0003)", "tan(x)", "1/(x-1.5)**2"])
def test_a_pole_between_the_samples_is_refused_by_net_and_smooth_alike(a0):
    # midpoint samples of [0, 4] at n = 128 miss x = 2: the net used to re-solve
    messages = []
    for fn in (
        lambda: discrete_surface(a0, 1.0, 4.0, 128, sampling="midpoint"),
        lambda: smooth_surface(a0, 1.0, 4.0, 8),
        lambda: Session.from_preset("generic").replace(a0=Formula(a0)),
    ):
        with pytest.raises(ValueError) as info:
            fn()
        messages.append(str(info.value))
    assert len(set(messages)) == 1, messages  # one check, one message
    assert "a0" in messages[0] and ("pole" in messages[0] or "not finite" in messages[0])


def test_a_pole_is_named_with_where_it_is():
    with pytest.raises(ValueError, match=r"a0 = -3.3\de\+03 near x = 2: a pole\?"):
        check_curve(Formula("1/(x-2.0003)"), 0.0, 4.0, "a0")
    with pytest.raises(ValueError, match="a0 is not finite at x = 2"):
        check_curve(Formula("1/(x-2)"), 0.0, 4.0, "a0")
    # b0 is a function of y: its message said "at x = 0" (a usability trial)
    with pytest.raises(ValueError, match="b0 is not finite at y = 0"):
        discrete_surface(0.0, "sqrt(-1-y)", 4.0, 16)
    with pytest.raises(ValueError, match=r"the curve = -3.3\de\+03 near y = 2: a pole\?"):
        check_curve(Formula("1/(y-2.0003)"), 0.0, 4.0, var="y")


def test_values_beyond_the_bound_are_refused_and_below_it_accepted():
    with pytest.raises(ValueError, match="reaches 2e\\+03"):
        discrete_surface(2 * CURVE_BOUND, 1.0, 4.0, 16)
    assert np.isfinite(discrete_surface(300.0, 1.0, 4.0, 16)).all()
    # the dense check catches a pole of residue 1 anywhere on [0, 4]
    for p in np.random.default_rng(1).uniform(0, 4, 50):
        with pytest.raises(ValueError):
            check_curve(Formula(f"1/(x - {p!r})"), 0.0, 4.0, "a0")


def test_checking_a_curve_is_fast():
    p = get_preset("two-soliton")
    t = time.perf_counter()
    for k in range(20):  # uncached: a new interval each time
        check_curve(p.a0, 0.0, 4.0 + k * 1e-9, "a0")
    assert (time.perf_counter() - t) / 20 < 0.05  # measured: about 0.1 ms


# --- session files ------------------------------------------------------------------------


def _session(**changes):
    d = Session.from_preset("generic").to_dict()
    d.update(changes)
    return d


@pytest.mark.parametrize(
    "text,match",
    [
        (json.dumps(_session(n=float("inf"))), "Infinity"),
        (json.dumps(_session(r=float("nan"))), "NaN"),
        (json.dumps(_session(n="128")), "n must be an integer"),
        (json.dumps(_session(r="4")), "r must be a real number"),
        (json.dumps(_session(r=True)), "r must be a real number"),
        (json.dumps(_session(stage=1.5)), "stage must be an integer"),
        (json.dumps(_session(lam=[1])), "lam must be a real number"),
        (json.dumps(_session(n=10**400)), "too large"),
        (json.dumps(_session(chain=[[1.2, 10**400]])), "too large"),
        (json.dumps(_session(chain=[[True, 0.0]])), "alpha must be a real number"),
        (json.dumps(_session(chain=[[1.2, 0.5]] * 1000)), f"at most {MAX_CHAIN} steps"),
        (json.dumps(_session(chain=[[1.2, 0.5]] * 50)), f"at most {MAX_CHAIN} steps"),
        (json.dumps(_session(a0={"kind": "constant", "value": 2000})), "must stay below"),
        (json.dumps(_session(a0={"kind": "formula", "expression": "1/(x-0.5)"})), "not finite"),
        (json.dumps(_session(a0={"kind": "formula", "expression": "9**9**9"})), "not finite"),
        (
            json.dumps(_session(a0={"kind": "spline", "x": list(range(1000)), "y": [0] * 1000})),
            "at most 200 knots",
        ),
        (
            json.dumps(_session(a0={"kind": "spline", "x": [0, 1], "y": [0, "1"]})),
            "must be a real number",
        ),
        (json.dumps(_session(display={"show_net": 1})), "true or false"),
        (json.dumps(_session(preset=["x"])), "preset must be a string"),
        (json.dumps(_session(evil=1)), "unknown field"),
        ('{"format": "kviewer-session", "a0": ' + "[" * 1000 + "]" * 1000 + "}", None),
        ("[" * 100_000 + "]" * 100_000, "nested too deeply"),
        ('{"a": ' * 5000 + "1" + "}" * 5000, "nested too deeply"),
        ("x" * (MAX_SESSION_BYTES + 1), "too large"),
    ],
)
def test_malformed_sessions_are_one_line_value_errors(text, match):
    refused(Session.from_json, text, match=match, seconds=5)


def test_valid_but_expensive_sessions_load_fast_and_their_smooth_solve_is_refused_fast():
    for changes in (
        dict(a0={"kind": "constant", "value": 300.0}),  # was a 95 s hang
        dict(r=20.0, n=128),  # was 6 minutes of Picard and 6.4 GB
        dict(lam=1e-6),  # asked for 3 PiB
        dict(
            a0={"kind": "spline", "x": list(np.linspace(0, 4, 200)), "y": [0.1] * 200},
            b0={"kind": "spline", "x": list(np.linspace(0, 4, 200)), "y": [1.0] * 200},
        ),
    ):
        s = Session.from_dict(_session(**changes))

        def smooth(s=s):
            return solve_smooth(s.a0, s.b0, s.r, backlund=s.chain, lam_range=(s.lam,))

        refused(smooth, match="the smooth reference needs", seconds=5)
        net = bounded(lambda s=s: solve_net(s.a0, s.b0, s.r, s.n).surface(s.lam), seconds=5)
        assert net.kind == "ok" and np.isfinite(net.value).all()


def test_only_small_regular_files_are_read(tmp_path):
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    big = tmp_path / "big.json"
    big.write_bytes(b" " * (MAX_SESSION_BYTES + 1))
    bad = tmp_path / "bad.json"
    bad.write_bytes(b"\xff\xfe not utf-8")
    for path, match in (
        (fifo, "not a regular file"),  # a FIFO used to hang the loader
        ("/dev/zero", "not a regular file"),  # was read up to 10.7 GB
        (tmp_path, "a folder"),
        (big, "too large"),
        (bad, "UTF-8"),
        (tmp_path / "missing.json", "No such file"),
        ("", "empty"),  # `kviewer render ''` rendered the default scene
    ):
        refused(Session.load, path, match=match, seconds=5)


def test_a_valid_session_still_loads(tmp_path):
    s = Session.from_preset("breather").replace(lam=1.3, stage=0, chain=[(1.2, 0.5)])
    s.save(tmp_path / "s.json")
    assert Session.load(tmp_path / "s.json") == s
    assert Session.load(str(tmp_path / "s.json")) == s


def test_a_session_integer_may_be_written_as_an_integral_float():
    d = _session(n=64.0, stage=-1.0)
    assert Session.from_dict(d).n == 64


# --- the API --------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "kwargs",
    [
        dict(lam=1e-3),
        dict(lam=1e-6),
        dict(backlund=[(1e-3, 0.5)]),
        dict(backlund=[(1e3, 0.5)]),
        dict(a0=1000.0),
        dict(r=20.0),
    ],
)
def test_smooth_surface_over_budget_is_refused_before_allocating(kwargs):
    args = dict(a0=0.3, b0=1.0, r=4.0, n=16) | kwargs

    def call():
        return smooth_surface(args.pop("a0"), args.pop("b0"), args.pop("r"), args.pop("n"), **args)

    out = refused(call, match="the smooth reference needs", seconds=5)
    assert "limit" in out.value and out.seconds < 3


def test_the_smooth_estimate_names_its_cause():
    for kwargs, cause in (
        (dict(lam_range=(1e-3,)), "lambda = 0.001"),
        (dict(backlund=[(1e3, 0.5)]), "alpha = 1000"),
        (dict(a0=1000.0), "|a0| up to 1e+03"),
    ):
        est = estimate_smooth(kwargs.pop("a0", 0.3), 1.0, 4.0, **kwargs)
        with pytest.raises(ValueError, match="the smooth reference needs") as info:
            est.check()
        assert cause in str(info.value)


def test_lambda_is_checked_before_the_solve(monkeypatch):
    import kviewer.api

    solves = []
    monkeypatch.setattr(kviewer.api, "solve_net", lambda *a, **k: solves.append(a))
    with pytest.raises(ValueError, match="lambda"):
        discrete_surface(0.3, 1.0, 4.0, 2048, lam=1e-160)  # was 98 % NaN after the solve
    assert solves == []  # refused before the solve began


@pytest.mark.parametrize(
    "kwargs,match",
    [
        (dict(n=10**400), "too large"),
        (dict(r=10**400), "too large"),
        (dict(n=1e400), "integer"),
        (dict(backlund=[(1.2, 10**400)]), "too large"),
        (dict(backlund=[(10**400, 0.1)]), "too large"),
        (dict(n=True), "integer"),
        (dict(r="4"), "real number"),
        (dict(lam=10**400), "too large"),
        (dict(backlund=[(1.2, 0.5)] * (MAX_CHAIN + 1)), "at most"),
        (dict(backlund=iter(lambda: (1.2, 0.5), None)), "at most"),  # an endless generator
        (dict(backlund=[("1.2", 0.5)]), "real number"),
        (dict(backlund=3), "sequence"),
        (dict(sampling=["midpoint"]), "sampling"),
    ],
)
def test_bad_api_arguments_are_value_errors(kwargs, match):
    args = dict(r=4.0, n=16) | kwargs
    for fn in (discrete_surface, smooth_surface):
        if fn is smooth_surface and "sampling" in args:
            continue
        refused(lambda: fn(0.3, 1.0, **args), match=match, seconds=5)


def test_none_or_an_object_is_not_a_curve():
    for bad in (None, object(), [1, 2], True, 10**400):
        with pytest.raises(ValueError):
            discrete_surface(bad, 1.0, 4.0, 8)


def test_a_generator_chain_is_read_once_by_both_functions():
    chain = [(1.2, 0.5), (0.8, -0.3)]
    for fn in (discrete_surface, smooth_surface):
        np.testing.assert_array_equal(
            fn(0.3, 1.0, 2.0, 16, backlund=(s for s in chain)),
            fn(0.3, 1.0, 2.0, 16, backlund=chain),
        )
    # the smooth surface used to drop a generator chain silently: it is not the seed
    assert np.abs(smooth_surface(0.3, 1.0, 2.0, 16, backlund=iter(chain))).max() > 0.5


def test_a_non_finite_surface_is_an_error_not_a_nan_array():
    net = solve_net(0.3, 1.0, 2.0, 16)
    net.B = net.B.copy()
    net.B[3, 4] = np.nan  # as if a solve had gone wrong
    with pytest.raises(ValueError, match="not finite at lambda = 1"):
        net.surface(1.0)
    sol = solve_smooth(0.3, 1.0, 2.0)
    sol.b[0] = sol.b[0].copy()
    sol.b[0][5, 5] = np.inf
    with pytest.raises(ValueError, match="not finite"):
        sol.surface(8)


def test_the_goursat_iteration_stops_at_its_rounding_floor():
    # r = 12 stalls near 1e-10 (rounding amplified like exp(2 r)): it used to run 500
    # iterations and raise RuntimeError; now it converges, and the result is smooth data
    t = time.perf_counter()
    sol = solve_smooth(0.5, 1.0, 12.0, h_max=0.5)
    assert time.perf_counter() - t < 30
    coarse = solve_smooth(0.5, 1.0, 12.0, h_max=0.5, degree=16)
    X, Y = np.linspace(0, 12, 9), np.linspace(0, 12, 9)
    a1 = sol.y.interpolate(sol.x.interpolate(sol.a[0], X, 0), Y, 1)
    a2 = coarse.y.interpolate(coarse.x.interpolate(coarse.a[0], X, 0), Y, 1)
    assert np.abs(a1 - a2).max() < 1e-6


def test_valid_input_is_unchanged_by_the_checks():
    p = get_preset("generic")
    F = discrete_surface(p.a0, p.b0, p.r, 64, backlund=[(1.2, 0.5)])
    G = smooth_surface(p.a0, p.b0, p.r, 64, backlund=[(1.2, 0.5)])
    assert F.shape == G.shape == (65, 65, 3) and np.abs(F - G).max() < 5e-3
    s = Spline((0.0, 2.0, 4.0), (0.1, 0.4, 0.2))
    assert np.isfinite(discrete_surface(s, "1.2 + 0.2*cos(x)", 4.0, 32)).all()


# --- the bounds themselves: a test that cannot fail checks nothing ----------------------


def _sleep(seconds: float) -> None:
    time.sleep(seconds)


def _allocate(nbytes: int) -> int:
    return len(bytearray(nbytes))


def _crash() -> None:
    os.kill(os.getpid(), signal.SIGKILL)


@pytest.mark.parametrize("run", ["bounded", "worker"])
def test_the_bounds_fail_a_hang_a_blow_up_and_a_crash_and_the_next_call_runs(run):
    worker = Worker()
    call = bounded if run == "bounded" else worker
    try:
        t = time.perf_counter()
        with pytest.raises(AssertionError, match="ran past 0.5 s"):
            call(_sleep, 30, seconds=0.5)
        assert time.perf_counter() - t < 5
        with pytest.raises(AssertionError, match="raised MemoryError"):
            call(_allocate, 2 * MEMORY_LIMIT, seconds=10)
        with pytest.raises(AssertionError, match="crashed"):
            call(_crash, seconds=10)
        assert call(_allocate, 1000, seconds=10).value == 1000
        assert call(int, "x", seconds=10).refused
    finally:
        worker.close()
