"""The headless command line: pictures, movies, meshes, the convergence study, errors."""

import csv
import os
import subprocess
import sys
import time

import imageio.v3 as iio
import numpy as np
import pytest
import pyvista as pv

from kviewer.cli import main
from kviewer.core import convergence_study, fit_slope, get_preset
from kviewer.core.animation import AnimationSettings
from kviewer.core.session import Session
from kviewer.scene.movie import Cancelled, write_movie


def run(command: str, out) -> int:
    """``kviewer COMMAND --out OUT``, the command written as on a shell."""
    return main(command.split() + ["--out", str(out)])


def test_render_gives_a_picture_whose_3d_area_is_not_blank(tmp_path):
    out = tmp_path / "dini.png"
    assert run("render --preset dini --size 400 300", out) == 0
    img = iio.imread(out)
    assert img.shape[:2] == (300, 400)
    centre = img[100:200, 130:270, :3].astype(float)
    assert centre.std() > 10  # the surface is there, not a uniform background
    assert not any(p.name.startswith(".kviewer-") for p in tmp_path.iterdir())


def test_render_with_lambda_and_transparent_background(tmp_path):
    # in a process of its own, as a user runs it: inside the pytest process, after a GUI
    # test had put a window full screen, VTK's off-screen alpha came out opaque
    out = tmp_path / "t.png"
    cmd = "render --preset pseudosphere --lam 1.6 --transparent --size 200 160"
    args = [sys.executable, "-m", "kviewer", *cmd.split(), "--out", str(out)]
    assert subprocess.run(args, capture_output=True, timeout=120).returncode == 0
    img = iio.imread(out)
    assert img.shape[2] == 4 and img[0, 0, 3] == 0  # corner transparent


@pytest.mark.parametrize("view", ["gauss", "domain", "bianchi", "cube"])
def test_render_each_teaching_view(tmp_path, view):
    """``--view``: a picture carrying its session, different from the 3D surface view."""
    out, surface = tmp_path / f"{view}.png", tmp_path / "surface.png"
    assert run(f"render --preset two-soliton --n 32 --size 320 240 --view {view}", out) == 0
    assert run("render --preset two-soliton --n 32 --size 320 240", surface) == 0
    img, ref = iio.imread(out)[..., :3].astype(float), iio.imread(surface)[..., :3].astype(float)
    assert img.shape == (240, 320, 3) and img.std() > 10
    assert np.abs(img - ref).mean() > 5
    assert Session.load(out) == Session.load(surface)  # the same session, another view


def test_a_teaching_view_is_a_png(tmp_path, capsys):
    assert run("render --preset generic --view gauss", tmp_path / "g.svg") == 2
    assert "--view gauss writes a PNG" in capsys.readouterr().err
    assert not (tmp_path / "g.svg").exists()


def test_the_build_movie_fills_the_net_from_the_axes(tmp_path):
    """``--animate build``: the first frame shows only the axes, the last the whole net,
    and the finished net is held at the end."""
    out = tmp_path / "build.mp4"
    assert (
        run("movie --preset two-soliton --animate build --fps 6 --seconds 1 --size 240 180", out)
        == 0
    )
    frames = [f[..., :3].astype(float) for f in iio.imiter(out)]
    assert len(frames) == 6  # fps x seconds, the finished net held at the end within them
    bg = frames[-1][0, 0]
    drawn = [np.abs(f - bg).sum(axis=-1).__gt__(30).mean() for f in frames]
    assert drawn[0] < drawn[5]  # (the finished surface is there, ghosted, from the start)
    assert np.abs(frames[-1] - frames[-2]).mean() < 1.0  # held (up to the MP4 encoding)
    assert np.abs(frames[0] - frames[5]).mean() > 3 * np.abs(frames[-1] - frames[-2]).mean()


@pytest.mark.parametrize("ext,fps,seconds", [("gif", 5, 1.2), ("mp4", 8, 1.0)])
def test_a_movie_has_exactly_the_requested_frames(tmp_path, ext, fps, seconds):
    out = tmp_path / f"family.{ext}"
    cmd = f"movie --preset dini --animate family --fps {fps} --seconds {seconds}"
    assert run(cmd + " --size 320 240 --n 32", out) == 0
    frames = list(iio.imiter(out))
    assert len(frames) == round(fps * seconds)
    # the surface moves from frame to frame
    assert np.abs(frames[0].astype(float) - frames[len(frames) // 2].astype(float)).mean() > 1


@pytest.mark.parametrize("fps,seconds", [(4, 1), (6, 1), (24, 5), (2.5, 1), (1, 0.6), (30, 7.3)])
def test_every_animation_has_round_fps_times_seconds_frames(fps, seconds):
    """Before: the build movie had a second more than asked (--fps 4 --seconds 1: 8
    frames), and fewer where the build had fewer steps than frames (issue 15)."""
    from kviewer.scene.movie import build_movie_frames

    count = round(fps * seconds) or 1
    s = Session.from_preset("amsler").replace(n=8)
    s = s.replace(chain=((1.5, 0.3),))
    for kind in ("family", "backlund", "convergence"):
        settings = AnimationSettings(kind, fps=fps, seconds=seconds, ks=(2, 3, 4))
        assert len(settings.frames(s)) == count, kind
    for steps in (3, count, 200):  # fewer build steps than frames, as many, more
        ts = build_movie_frames(steps, fps, seconds)
        assert len(ts) == count and ts[-1] == steps - 1  # ends on the finished net
        assert ts == sorted(ts) and (count < 2 or ts[0] == 0)  # from the axes


def test_a_build_movie_file_has_exactly_the_requested_frames(tmp_path):
    # an MP4: a GIF merges repeated frames (the held net) into one of a longer duration
    out = tmp_path / "build.mp4"
    cmd = "movie --preset generic --animate build --n 8 --fps 4 --seconds 1 --size 160 128"
    assert run(cmd, out) == 0
    assert len(list(iio.imiter(out))) == 4


def test_backlund_and_convergence_movies(tmp_path):
    out = tmp_path / "b.gif"
    small = " --fps 4 --seconds 1 --size 200 160"
    assert run("movie --preset vacuum --animate backlund --n 24" + small, out) == 0
    assert len(list(iio.imiter(out))) == 4
    out = tmp_path / "c.gif"
    assert run("movie --preset amsler --animate convergence --k 2 4" + small, out) == 0
    assert len(list(iio.imiter(out))) == 4


def test_a_cancelled_movie_leaves_no_file(tmp_path):
    out = tmp_path / "x.mp4"
    calls = []

    def cancelled():
        calls.append(1)
        return len(calls) > 3

    with pytest.raises(Cancelled):
        write_movie(
            Session.from_preset("dini").replace(n=16),
            AnimationSettings("family", fps=10, seconds=2),
            str(out),
            size=(160, 128),
            cancelled=cancelled,
        )
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("ext", ["vtp", "vts", "ply", "obj", "stl", "gltf"])
def test_each_mesh_format_loads_back_with_its_points(tmp_path, ext):
    out = tmp_path / f"net.{ext}"
    assert run("export --preset dini --n 24", out) == 0
    mesh = pv.read(out)
    if isinstance(mesh, pv.MultiBlock):
        mesh = mesh.combine()
    assert mesh.n_points == 25 * 25
    if ext in ("vtp", "vts", "ply", "obj"):
        F = Session.from_preset("dini").replace(n=24)
        from kviewer.core.pipeline import Pipeline

        pts = Pipeline().net_frame(F).F.transpose(1, 0, 2).reshape(-1, 3)
        np.testing.assert_allclose(np.asarray(mesh.points), pts, atol=1e-5)


def test_smooth_surface_and_polylines_export(tmp_path):
    assert run("export --preset amsler --n 20 --smooth", tmp_path / "s.vtp") == 0
    assert pv.read(tmp_path / "s.vtp").n_points == 21 * 21
    assert run("export --preset amsler --n 20 --lines", tmp_path / "l.vtp") == 0
    lines = pv.read(tmp_path / "l.vtp")
    assert lines.n_lines == 2 * 21 and set(np.unique(lines.cell_data["family"])) == {0, 1}


def test_convergence_reproduces_the_engine_slopes(tmp_path):
    prefix = tmp_path / "fig3"
    p = get_preset("generic")
    for sampling in ("vertex", "midpoint"):
        assert (
            run(
                f"convergence --preset generic --r 1 --k 3 7 --sampling {sampling}",
                f"{prefix}-{sampling}",
            )
            == 0
        )
        with open(f"{prefix}-{sampling}.csv") as fh:
            rows = list(csv.DictReader(fh))
        eps = np.array([float(r["eps"]) for r in rows])
        err = np.array([float(r["err_smooth"]) for r in rows])
        engine = convergence_study(p.a0, p.b0, 1.0, range(3, 8), sampling=sampling)
        assert fit_slope(eps, err) == pytest.approx(engine.slope_smooth, abs=1e-6)
        expected = 1.0 if sampling == "vertex" else 2.0
        assert abs(fit_slope(eps, err) - expected) < 0.1
        assert os.path.getsize(f"{prefix}-{sampling}.png") > 10_000


def test_convergence_never_writes_or_prints_nan(tmp_path, capsys):
    """Before: the finest net's cell read "nan", and two k's printed "nan against the
    finest net" (issue 15)."""
    assert run("convergence --preset generic --r 1 --k 3 4", tmp_path / "c") == 0
    out = capsys.readouterr().out
    assert "nan" not in out.lower()
    assert "no slope against the finest net (a rate needs two nets coarser" in out
    text = (tmp_path / "c.csv").read_text()
    assert "nan" not in text.lower()
    rows = list(csv.DictReader(text.splitlines()))
    assert [r["err_finest"] for r in rows][-1] == ""  # the reference: no error against itself
    assert float(rows[0]["err_finest"]) > 0 and all(float(r["err_smooth"]) > 0 for r in rows)


@pytest.mark.parametrize(
    "args,message",
    [
        (["render", "--preset", "dini", "--out", "x.jpg"], "must be a .png"),
        (["export", "--preset", "dini", "--lines", "--out", "x.stl"], "surfaces only"),
        (["export", "--preset", "dini", "--out", "x.foo"], "unknown mesh format"),
        (
            ["movie", "--preset", "dini", "--animate", "backlund", "--out", "x.gif"],
            "no Baecklund step",
        ),
        (["render", "missing.json", "--out", "x.png"], "cannot read"),
        (["render", "--preset", "dini", "--n", "1", "--r", "9", "--out", "x.png"], "eps = r/n"),
        (["export", "--preset", "dini", "--out", "/no/such/folder/x.vtp"], "no such folder"),
    ],
)
def test_mistakes_exit_2_with_the_reason(tmp_path, capsys, args, message, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(args) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err
    assert not [p for p in tmp_path.iterdir() if p.suffix in (".png", ".stl", ".gif", ".vtp")]


def test_help_of_every_subcommand():
    for cmd in ("render", "movie", "export", "convergence"):
        r = subprocess.run(
            [sys.executable, "-m", "kviewer", cmd, "--help"],
            capture_output=True,
            text=True,
            timeout=60,
        )
        assert r.returncode == 0 and "usage: kviewer " + cmd in r.stdout


# --- budgets before any work (issue 8, "CLI") ---------------------------------------------


@pytest.fixture
def no_work(monkeypatch):
    """Fail the test if a solve starts: a refusal must come before any work."""
    from kviewer.core.pipeline import Pipeline

    def refuse(*a, **k):
        raise AssertionError("the work started before the request was checked")

    monkeypatch.setattr(Pipeline, "net_frame", refuse)
    monkeypatch.setattr("kviewer.core.convergence.convergence_study", refuse)


MOVIE = "movie --preset dini --animate family"


@pytest.mark.parametrize(
    "command,message",
    [
        (f"{MOVIE} --fps inf", "fps must be between 1 and 120, got inf"),
        (f"{MOVIE} --fps nan", "fps must be between 1 and 120"),
        (f"{MOVIE} --fps 0", "fps must be between 1 and 120"),
        (f"{MOVIE} --fps 1e9 --seconds 1e9", "fps must be between 1 and 120"),
        (f"{MOVIE} --fps 100 --seconds 1e9", "frames; at most 10000"),
        (f"{MOVIE} --seconds 0", "seconds must be positive"),
        (f"{MOVIE} --seconds=-inf", "seconds must be positive"),
        (f"{MOVIE} --size 0 0", "at least 16 x 16, got 0 x 0"),
        (f"{MOVIE} --size -16 16", "at least 16 x 16, got -16 x 16"),
        (f"{MOVIE} --size 100000 100000", "at most 7680 x 4320"),
        (f"{MOVIE} --fps 120 --seconds 80 --size 7680 4320", "run it anyway with --yes"),
        (f"{MOVIE} --L 1", "L must be above 1"),
        (f"{MOVIE} --L inf", "L must be above 1"),
        ("movie --preset amsler --animate convergence --k 5 3", "K1 <= K2"),
        ("render --preset dini --size 1200 900 --scale 20", "at most 16384 px a side"),
        ("render --preset dini --size 0 0", "at least 16 x 16"),
        ("render --preset dini --size 8000 8000 --scale 2", "run it anyway with --yes"),
        ("convergence --preset generic --k 5 40", "k may be at most 14 here"),
        ("convergence --preset generic --r 4 --k 5 14", "run it anyway with --yes"),
        ("convergence --preset generic --k 9 5", "K1 <= K2"),
    ],
)
def test_a_request_over_budget_is_refused_before_any_work(
    tmp_path, capsys, no_work, command, message
):
    """Before: --fps inf and --size 100000 100000 crashed (SIGABRT), --size 0 0 wrote a
    300 x 300 file, convergence --k 5 40 ran for ever."""
    ext = {"movie": "mp4", "render": "png", "convergence": "c"}[command.split()[0]]
    t0 = time.perf_counter()
    assert run(command, tmp_path / f"out.{ext}") == 2
    assert time.perf_counter() - t0 < 10
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err
    assert len(err.strip().splitlines()) == 1
    assert os.listdir(tmp_path) == []


def test_the_estimate_says_how_long_and_how_much_memory(tmp_path, capsys, no_work):
    assert run("convergence --preset generic --r 4 --k 5 14", tmp_path / "c") == 2
    err = capsys.readouterr().err
    assert "5.73 billion vertices" in err and "about 10 min and 1.79 GiB of memory" in err


def test_yes_goes_ahead_over_budget(tmp_path, capsys, monkeypatch):
    import kviewer.core.budget as budget

    monkeypatch.setattr(budget, "NS_PER_VERTEX_STUDY", 1e9)  # pretend each vertex takes 1 s
    cmd = "convergence --preset generic --r 1 --k 3 4"
    assert run(cmd, tmp_path / "c") == 2
    assert "--yes" in capsys.readouterr().err and os.listdir(tmp_path) == []
    assert run(cmd + " --yes", tmp_path / "c") == 0
    assert sorted(os.listdir(tmp_path)) == ["c.csv", "c.png"]
    assert "going ahead (--yes)" in capsys.readouterr().err


def test_an_empty_session_name_is_not_the_default_scene(tmp_path, capsys):
    """Before: ``kviewer render ''`` rendered the generic preset and exited 0."""
    assert main(["render", "", "--out", str(tmp_path / "x.png")]) == 2
    assert "empty" in capsys.readouterr().err and os.listdir(tmp_path) == []


# --- one error boundary -----------------------------------------------------------------


def _raise(exc):
    def boom(*a, **k):
        raise exc

    return boom


@pytest.mark.parametrize(
    "exc,status,message",
    [
        (OSError(28, "No space left on device", "x.png"), 2, "No space left on device: x.png"),
        (MemoryError("Unable to allocate 35.8 GiB"), 2, "not enough memory: Unable to allocate"),
        (np.linalg.LinAlgError("SVD did not converge"), 2, "cannot place the camera"),
        (RuntimeError("vtkEGLRenderWindow: no device\nmore VTK text"), 2, "no device"),
        (ValueError("lambda must be positive"), 2, "lambda must be positive"),
        (KeyError("oops"), 1, "internal error: KeyError"),
        (RecursionError("deep"), 1, "internal error: RecursionError"),
    ],
)
def test_every_failure_is_one_line_and_a_nonzero_status(
    tmp_path, capsys, monkeypatch, exc, status, message
):
    """Before: render caught nothing (OSError, MemoryError, RuntimeError, LinAlgError
    ended in a traceback)."""
    import kviewer.scene.render

    monkeypatch.setattr(kviewer.scene.render, "render_session", _raise(exc))
    monkeypatch.delenv("KVIEWER_DEBUG", raising=False)
    assert run("render --preset dini", tmp_path / "x.png") == status
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err
    lines = err.strip().splitlines()
    assert len(lines) == (1 if status == 2 else 2)
    if status == 1:
        assert "please report" in err and "--debug" in err
    # the same with --debug: the traceback too
    assert run("render --preset dini --debug", tmp_path / "x.png") == status
    assert "Traceback" in capsys.readouterr().err


def test_kviewer_debug_in_the_environment_prints_the_traceback(tmp_path, capsys, monkeypatch):
    import kviewer.scene.render

    monkeypatch.setattr(kviewer.scene.render, "render_session", _raise(KeyError("x")))
    monkeypatch.setenv("KVIEWER_DEBUG", "1")
    assert run("render --preset dini", tmp_path / "x.png") == 1
    assert "Traceback" in capsys.readouterr().err


def test_a_broken_subcommand_fails_loudly_instead_of_opening_the_gui(monkeypatch):
    """Before: ``except ImportError: pass`` turned a broken cli_export into a GUI launch."""
    import kviewer.cli.gui

    monkeypatch.setitem(sys.modules, "kviewer.cli.movie", None)  # import fails
    monkeypatch.setattr(kviewer.cli.gui, "run", _raise(AssertionError("the GUI started")))
    with pytest.raises(ImportError):
        main(["movie", "--preset", "dini", "--animate", "family", "--out", "x.mp4"])


def test_the_entry_point_and_every_option_are_kept():
    import tomllib

    with open(os.path.join(os.path.dirname(__file__), "..", "pyproject.toml"), "rb") as fh:
        assert tomllib.load(fh)["project"]["scripts"]["kviewer"] == "kviewer.cli:main"
    r = subprocess.run(
        [sys.executable, "-m", "kviewer", "movie", "--help"],
        capture_output=True,
        text=True,
        timeout=60,
    )
    for option in ("--animate", "--fps", "--seconds", "--size", "--L", "--mode", "--k"):
        assert option in r.stdout
    for option in ("--lam", "--n", "--r", "--sampling", "--yes", "--preset"):
        assert option in r.stdout


# --- boxes around the origin and rectangular lattices (issue 10) -------------------------


def test_export_on_a_box_puts_the_origin_at_its_vertex(tmp_path):
    out = tmp_path / "box.vtp"
    assert run("export --preset generic --box -1 1 -2 2 --n 16 32", out) == 0
    mesh = pv.read(out)
    assert mesh.n_points == 17 * 33
    # structured order, i fastest: vertex (i, j) is point j (nx + 1) + i; the origin is
    # vertex (8, 16), F = 0 there, and nowhere else on the box's corner
    P = np.asarray(mesh.points).reshape(33, 17, 3)
    assert np.abs(P[16, 8]).max() < 1e-6 and np.abs(P[0, 0]).max() > 0.1
    s = Session.from_json(str(mesh.field_data["kviewer-session"][0]))
    assert s.r == ((-1.0, 1.0), (-2.0, 2.0)) and s.n == (16, 32)


def test_render_on_a_box_with_a_rectangular_lattice_carries_it(tmp_path):
    out = tmp_path / "box.png"
    assert run("render --preset two-soliton --box -2 2 -1 3 --n 64 64 --size 320 240", out) == 0
    s = Session.load(out)
    assert s.box.ranges == ((-2.0, 2.0), (-1.0, 3.0)) and s.grid.j0 == 16
    img = iio.imread(out)
    assert img[60:180, 80:240, :3].astype(float).std() > 10


def test_cells_before_the_session_file_leave_it_the_session(tmp_path):
    path = tmp_path / "s.json"
    Session.from_preset("dini").save(path)
    out = tmp_path / "x.vtp"
    assert main(["export", "--n", "12", "24", str(path), "--out", str(out)]) == 0
    assert pv.read(out).n_points == 13 * 25
    assert main(["export", "--n", "12", str(path), "--out", str(out)]) == 0
    assert pv.read(out).n_points == 13 * 13


def test_a_family_movie_on_a_box(tmp_path):
    out = tmp_path / "box.gif"
    cmd = "movie --preset generic --animate family --fps 3 --seconds 1 --size 160 128"
    assert run(cmd + " --box -2 2 -1 1 --n 32 16", out) == 0
    assert len(list(iio.imiter(out))) == 3


@pytest.mark.parametrize("command", ["render", "export", "movie --animate family"])
@pytest.mark.parametrize(
    "options,message",
    [
        ("--box 1 2 -1 1", "the x-interval [1, 2] must contain 0"),
        ("--box -1 1 -3 -2", "the y-interval [-3, -2] must contain 0"),
        ("--box 1 -1 -1 1", "empty or reversed"),
        ("--box -1 2 -1 1 --n 7", "the origin is not a vertex"),
        ("--n 16 15 --box -1 1 -1 1", "the origin is not a vertex"),
        ("--box -1 1 -1 1 --r 2", "--box and --r both give the domain"),
        ("--n 8 8 8", "--n takes N or NX NY"),
        ("--n 0 8", "nx must be at least 1"),
        ("--box -1 1 0 inf", "must be finite"),
    ],
)
def test_a_box_or_lattice_that_is_none_exits_2_with_the_reason(
    tmp_path, capsys, command, options, message
):
    out = tmp_path / ("x.gif" if command.startswith("movie") else "x.png")
    if command == "export":
        out = tmp_path / "x.vtp"
    try:
        status = run(f"{command} --preset generic {options}", out)
    except SystemExit as exc:  # argparse's own refusals (a malformed --n)
        status = exc.code
    err = capsys.readouterr().err
    assert status == 2, err
    assert message in err and "Traceback" not in err
    assert list(tmp_path.iterdir()) == []


# --- negative numbers are values (issue 15) ----------------------------------------------


def _numeric_options(parser):
    """(option, how many numbers, type) of every option of ``parser`` that takes numbers."""
    for action in parser._actions:
        if action.dest == "n":
            yield "--n", 2, int  # NX NY
        elif action.option_strings and action.type in (int, float):
            yield action.option_strings[0], action.nargs or 1, action.type


@pytest.mark.parametrize("command", ["render", "movie", "export", "convergence", "gui"])
def test_a_negative_number_is_the_value_of_every_numeric_option(command):
    """Before: ``--box -1e-300 1 -1 1`` said "expected 4 arguments" (argparse took
    -1e-300, -.5 and -inf for options)."""
    import importlib

    parser = importlib.import_module(f"kviewer.cli.{command}").parser()
    base = ["--preset", "generic"] + (["--out", "x"] if command != "gui" else [])
    base += ["--animate", "family"] if command == "movie" else []
    options = list(_numeric_options(parser))
    assert {"--size", "--n", "--box", "--fps", "--k", "--lam"} & {o for o, _, _ in options}
    for option, nargs, kind in options:
        count = nargs if isinstance(nargs, int) else 2  # "+": two of them
        texts = ["-3"] * count if kind is int else (["-1e-300", "-.5", "-inf", "-7"] * 4)[:count]
        args = parser.parse_args([*base, option, *texts])
        value = getattr(args, parser._option_string_actions[option].dest)
        values = list(value) if isinstance(value, (list, tuple)) else [value]
        if values and isinstance(values[-1], (list, tuple)):  # a repeatable option
            values = list(values[-1])
        assert values == [kind(t) for t in texts], option


@pytest.mark.parametrize(
    "command,message",
    [
        ("render --preset generic --lam -.5", "lambda must be positive and finite, got -0.5"),
        ("render --preset generic --lam -inf", "lambda must be positive and finite, got -inf"),
        ("render --preset generic --r -1e-300", "r must be positive and finite, got -1e-300"),
        ("render --preset generic --box -inf 1 -1 1", "must be finite"),
        ("export --preset generic --n -8", "n must be at least 1, got -8"),
        (f"{MOVIE} --fps -inf", "fps must be between 1 and 120, got -inf"),
        (f"{MOVIE} --seconds -1e-300", "seconds must be positive"),
        (f"{MOVIE} --L -2", "L must be above 1"),
        ("convergence --preset generic --r -.5", "r must be between"),
        ("convergence --preset generic --k -3 -1", "the coarsest k is -3, k must be at least 0"),
    ],
)
def test_a_negative_value_that_makes_no_sense_is_refused_with_the_reason(
    tmp_path, capsys, no_work, command, message
):
    ext = {"movie": "mp4", "render": "png", "export": "vtp", "convergence": "c"}
    assert run(command, tmp_path / f"out.{ext[command.split()[0]]}") == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1, err
    assert os.listdir(tmp_path) == []


def test_a_box_with_a_negative_side_in_any_notation_is_read(tmp_path):
    out = tmp_path / "box.vtp"
    assert run("export --preset generic --box -.5 .5 -5e-1 0.5 --n 8", out) == 0
    assert pv.read(out).n_points == 9 * 9
    assert Session.from_json(str(pv.read(out).field_data["kviewer-session"][0])).r == (
        (-0.5, 0.5),
        (-0.5, 0.5),
    )


# --- colours (issue 15) ----------------------------------------------------------------


@pytest.mark.parametrize("view", ["surface", "gauss"])
@pytest.mark.parametrize("colour", ["#12345", "#aabbccdd", "aabbcc", "nosuch", " red", "#12g"])
def test_a_colour_that_is_none_is_refused_saying_what_is_accepted(
    tmp_path, capsys, no_work, colour, view
):
    """Before: ``--background '#12345'`` was drawn as #123405."""
    out = tmp_path / "x.png"
    assert main(["render", "--preset", "dini", "--view", view, "--background", colour,
                 "--out", str(out)]) == 2  # fmt: skip
    err = capsys.readouterr().err
    assert f"unknown background colour {colour!r}: give #rgb, #rrggbb or a colour name" in err
    assert len(err.strip().splitlines()) == 1 and os.listdir(tmp_path) == []


def test_a_background_colour_is_drawn_as_typed(tmp_path):
    from kviewer.scene.render import check_background

    out = tmp_path / "x.png"
    cmd = ["render", "--preset", "dini", "--n", "16", "--size", "160", "120"]
    assert main(cmd + ["--background", "#abc", "--out", str(out)]) == 0
    assert tuple(iio.imread(out)[0, 0, :3]) == (0xAA, 0xBB, 0xCC)  # the corner: background
    assert check_background("#1F77B4") == check_background("tab:blue") == "#1f77b4"
    assert check_background("light grey") == check_background("lightgrey") == "#d3d3d3"


# --- warnings: one line, no source (issue 15) -------------------------------------------


def kviewer_stderr(*args, cwd=None) -> str:
    """stderr of ``python -m kviewer ARGS`` (exit status 0), headless as on a server."""
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "KVIEWER_DEBUG")}
    r = subprocess.run(
        [sys.executable, "-m", "kviewer", *map(str, args)],
        capture_output=True, text=True, timeout=300, env=env, cwd=cwd,
    )  # fmt: skip
    assert r.returncode == 0, r.stderr
    return r.stderr


def assert_no_source_lines(err: str) -> None:
    assert "Warning:" not in err and ".py:" not in err and "kviewer/" not in err, err


def test_a_tiny_domain_renders_without_warnings(tmp_path):
    """Before: r = 1e-300 printed numpy's "overflow encountered in divide" with the
    source line of kviewer/core/smooth.py (the smooth reference's interpolation), and
    the Gauss view "All-NaN slice encountered" (every normal of the net NaN)."""
    for view in ("surface", "gauss"):
        out = tmp_path / f"{view}.png"
        err = kviewer_stderr("render", "--preset", "generic", "--r", "1e-300", "--view", view,
                             "--size", 160, 120, "--n", 16, "--out", out)  # fmt: skip
        assert_no_source_lines(err)
        assert "warning" not in err and out.exists()


def test_the_gauss_view_of_the_vacuum_seed_is_silent(tmp_path):
    """The seed's stars lie on lines (no normal): before, "All-NaN slice encountered"."""
    path = tmp_path / "seed.json"
    Session.from_preset("vacuum").replace(stage=0, n=16).save(path)
    err = kviewer_stderr("render", path, "--view", "gauss", "--size", 160, 120,
                         "--out", tmp_path / "g.png")  # fmt: skip
    assert_no_source_lines(err)
    assert "warning" not in err


def test_any_warning_is_one_line_without_its_source(tmp_path):
    """A warning that still happens (numpy's, or kviewer's own) reads as one line."""
    script = (
        "import sys, warnings, numpy as np\n"
        "import kviewer.cli.render as render\n"
        "from kviewer.cli import main\n"
        "def run(argv):\n"
        "    np.float64(1e308) * 10.0\n"
        "    warnings.warn('first line\\nsecond line', UserWarning)\n"
        "    return 0\n"
        "render.run = run\n"
        "sys.exit(main(['render']))\n"
    )
    env = {k: v for k, v in os.environ.items() if k != "KVIEWER_DEBUG"}
    r = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                       timeout=120, env=env)  # fmt: skip
    assert r.returncode == 0
    assert r.stderr.splitlines() == [
        "kviewer: warning: overflow encountered in scalar multiply",
        "kviewer: warning: first line",
    ]
    # with --debug, Python's own format: where it came from
    r = subprocess.run([sys.executable, "-c", script.replace("'render'", "'render', '--debug'")],
                       capture_output=True, text=True, timeout=120, env=env)  # fmt: skip
    assert "RuntimeWarning: overflow" in r.stderr and "<string>" in r.stderr


def test_the_one_line_format_is_kviewers_command_only(tmp_path, capsys):
    """Importing kviewer or running main() in a process of one's own (a notebook, a
    script) leaves Python's warnings format as it was after main returns."""
    import warnings

    before = warnings.showwarning
    assert main(["render", "--preset", "dini", "--out", str(tmp_path / "x.jpg")]) == 2
    assert warnings.showwarning is before
    assert "must be a .png" in capsys.readouterr().err


def test_box_and_cells_are_in_every_subcommands_help():
    from kviewer.cli import export, movie, render

    for mod in (render, movie, export):
        text = mod.parser().format_help()
        assert "--box X0 X1 Y0 Y1" in text and "--n N [NY]" in text


# --- messages name what was typed and what is accepted (issue 18) ------------------------


@pytest.mark.parametrize(
    "command,message",
    [
        (
            "movie --preset generic --animate convergence --k 5 20",
            "kviewer: --k 5 20: the finest k is 20, k may be at most 14 here (eps = 2^-k on "
            "[0, 4]^2 needs n = 4 * 2^k cells a side, at most 65536)",
        ),
        (
            "movie --preset generic --animate convergence --k 5 16",
            "kviewer: --k 5 16: the finest k is 16, k may be at most 14 here (eps = 2^-k on "
            "[0, 4]^2 needs n = 4 * 2^k cells a side, at most 65536)",
        ),
        (
            "movie --preset generic --r 0.25 --n 8 --animate convergence --k 5 20",
            "kviewer: --k 5 20: the finest k is 20, k may be at most 16 here (the finest eps "
            "of the convergence animation is 2^-16)",
        ),
        (
            "movie --preset dini --animate convergence --k 5 14",
            "kviewer: --k 5 14: the finest k is 14, k may be at most 13 here (eps = 2^-k on "
            "[-1.5, 1.5] x [-4, 4] needs ny = 8 * 2^k cells along y, at most 65536)",
        ),
        (
            "movie --preset pseudosphere --animate convergence --k 0 3",
            "kviewer: --k 0 3: the coarsest k is 0, k must be at least 1 here (eps = 2^-k "
            "must divide every side of [-1.5, 1.5]^2, so that the nets share their vertices; "
            "x0 = -1.5 is not a multiple of eps = 2^-0 = 1)",
        ),
        (
            "movie --preset amsler --animate convergence --k 5 3",
            "kviewer: --k 5 3: needs K1 <= K2 (the coarsest k first: --k 3 5)",
        ),
        (
            "convergence --preset generic --k 5 20",
            "kviewer: --k 5 20: the finest k is 20, k may be at most 14 here (eps = 2^-k on "
            "[0, 4]^2 needs n = 4 * 2^k cells a side, at most 65536)",
        ),
        (
            "export --preset generic --stage 3",
            "kviewer: --stage 3: the session has stages 0..0 (the seed only; add Baecklund "
            "steps with --backlund ALPHA THETA0)",
        ),
        (
            "export --preset vacuum --stage -2",
            "kviewer: --stage -2: the session has stages 0..1 (0 the seed, 1 after one step; "
            "-1 the last)",
        ),
        (
            "export --preset generic --backlund 0.8 0.5 --backlund 1.5 -1 --stage 3",
            "kviewer: --stage 3: the session has stages 0..2 (0 the seed, 2 after 2 steps; "
            "-1 the last)",
        ),
        (
            "movie --preset generic --animate baecklund",
            "kviewer: --animate baecklund: the session has no Baecklund step to animate (add "
            "steps with --backlund ALPHA THETA0, or take --preset vacuum)",
        ),
    ],
)
def test_a_refusal_names_what_was_typed_and_what_is_accepted(
    tmp_path, capsys, no_work, command, message
):
    """Before: "k must be between 0 and 16, got 17" for --k 5 20, "nx = 131072 is too
    large" for --k 5 16, "stage 3 out of range -1..0" for --stage 3. A user's mistake
    exits with status 2 (1 is kept for a bug in kviewer, see kviewer.cli)."""
    ext = {"movie": "mp4", "export": "vtp", "convergence": "c"}[command.split()[0]]
    assert run(command, tmp_path / f"out.{ext}") == 2
    err = capsys.readouterr().err
    assert err.strip() == message
    assert os.listdir(tmp_path) == []


def test_the_animations_are_listed_with_the_proper_name_baecklund(tmp_path):
    """--help and the refusal of an unknown animation list "baecklund"; "backlund" (the
    window's and older scripts' spelling) and "Bäcklund" are still taken."""
    from kviewer.cli.movie import parser

    text = parser().format_help()
    assert "{family,baecklund,convergence,build}" in text
    assert "backlund" not in text.replace("--backlund", "")  # the option of the Python API's name
    r = subprocess.run(
        [sys.executable, "-m", "kviewer", "movie", "--preset", "vacuum", "--animate", "nope",
         "--out", str(tmp_path / "x.gif")],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert r.returncode == 2
    assert r.stderr.strip().splitlines()[-1] == (
        "kviewer movie: error: argument --animate: 'nope' is no animation; choose family, "
        "baecklund, convergence or build"
    )
    for typed in ("baecklund", "backlund", "Bäcklund"):
        args = parser().parse_args(["--preset", "vacuum", "--animate", typed, "--out", "x.gif"])
        assert args.animate == "backlund"  # the kind of kviewer.core.animation


def test_the_chains_movie_stands_on_its_last_stage_as_f2_not_f2_to_f2(tmp_path):
    """Before: the frame where the loop turns (u = R) was captioned "F2 -> F2"."""
    s = Session.from_preset("generic").replace(n=8, chain=((0.8, 0.5), (1.5, 1.0)))
    frames = AnimationSettings("backlund", fps=5, seconds=1).frames(s)
    labels = [f.label for f in frames]
    assert labels == ["F0", "F0 -> F1", "F1", "F1 -> F2", "F2"]
    pingpong = AnimationSettings("backlund", fps=8, seconds=1, mode="ping-pong").frames(s)
    for f in pingpong:
        a, _, b = f.label.partition(" -> ")
        assert a != b and (not b or int(b[1:]) == int(a[1:]) + 1), f.label


def test_backlund_adds_steps_after_the_sessions_chain(tmp_path):
    out = tmp_path / "v.vtp"
    assert run("export --preset vacuum --n 16 --backlund 1.4 0.3 --stage 2", out) == 0
    s = Session.from_json(str(pv.read(out).field_data["kviewer-session"][0]))
    assert s.chain == ((1.0, np.pi / 2), (1.4, 0.3)) and s.stage == 2


@pytest.mark.parametrize(
    "argv,message",
    [
        (
            ["--size", "100", "100"],
            "kviewer: --size 100 100: W and H must be between 200 and 16384",
        ),
        (["web", "--idle", "0"], "kviewer: --idle 0: must be a positive number of seconds"),
        (["web", "--max-sessions", "0"], "kviewer: --max-sessions 0: must be at least 1"),
        (
            ["render", "--preset", "dini", "--out", "x.jpg"],
            "kviewer: --out x.jpg: must be a .png, .svg or .pdf file",
        ),
    ],
)
def test_the_gui_web_and_render_options_name_the_value_typed(capsys, no_work, argv, message):
    assert main(argv) == 2
    assert capsys.readouterr().err.strip() == message


def test_a_box_beyond_the_knots_mirrors_the_splines_and_says_so(tmp_path, capsys):
    # the generic preset's knots cover [0, 4]: extrapolated, its b0 reached -22 at y = -4
    out = tmp_path / "wide.html"
    assert main(["export", "--preset", "generic", "--box", "-4", "4", "-4", "4", "--n", "32",
                 "--out", str(out)]) == 0  # fmt: skip
    assert "mirrored at the ends, not extrapolated" in capsys.readouterr().err
    s, old = Session.load(out), Session.from_preset("generic")
    t = np.linspace(-4, 4, 801)
    for new, was in ((s.a0, old.a0), (s.b0, old.b0)):
        assert new.x[0] == -4 and new.x[-1] == 4
        lo, hi = min(was.y), max(was.y)
        assert lo - 0.3 * (hi - lo) <= new(t).min() and new(t).max() <= hi + 0.3 * (hi - lo)


def test_the_window_movie_settings_file_and_the_progress_protocol(tmp_path):
    """What the window runs: the animation as its settings object's JSON (--settings,
    k = 2, 4, 5 kept as they are, not widened to a range) and the progress as protocol
    lines on stdout (before: regexes over whatever the command printed)."""
    import json

    from kviewer.core.progress import progress_line, read_progress

    settings = AnimationSettings("convergence", fps=3, seconds=1, ks=(2, 4, 5))
    assert AnimationSettings.from_dict(json.loads(json.dumps(settings.to_dict()))) == settings
    path = tmp_path / "animation.json"
    path.write_text(json.dumps(settings.to_dict()))
    out = tmp_path / "m.gif"
    argv = ["movie", "--preset", "amsler", "--settings", str(path), "--out", str(out)]
    proc = subprocess.run(
        [sys.executable, "-m", "kviewer", *argv, "--size", "160", "128"],
        capture_output=True,
        text=True,
        timeout=300,
        env=dict(os.environ, KVIEWER_PROGRESS="1"),
    )
    assert proc.returncode == 0, proc.stderr
    steps = [p for p in map(read_progress, proc.stdout.splitlines()) if p is not None]
    assert steps and steps[-1] == (1.0, "frame 3 of 3")
    assert [f for f, _ in steps] == sorted(f for f, _ in steps)
    assert len(list(iio.imiter(out))) == 3
    assert read_progress(progress_line(2, 8, "frame  2\nof 8")) == (0.25, "frame 2 of 8")
    for other in ("frame 3/4", "50 %", "kviewer-progress 5 4 x", "kviewer-progress a b"):
        assert read_progress(other) is None


@pytest.mark.parametrize(
    "content,message",
    [
        ('{"kind": "family", "speed": 2}', "unknown animation setting 'speed'"),
        ('{"kind": "family", "fps": 500}', "fps"),
        ("[1, 2]", "must be a JSON object"),
        ("{not json", "--settings"),
    ],
)
def test_a_bad_settings_file_exits_2_with_the_reason(tmp_path, capsys, content, message):
    path = tmp_path / "a.json"
    path.write_text(content)
    argv = ["movie", "--preset", "dini", "--settings", str(path), "--out", str(tmp_path / "m.gif")]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err
    assert main(argv[:3] + ["--animate", "family"] + argv[3:]) == 2  # both: which one?
    assert "not both" in capsys.readouterr().err
    assert not (tmp_path / "m.gif").exists()


def test_a_long_job_says_what_it_costs_before_it_starts(capsys):
    """A convergence study of two minutes, within the budget, started without a word
    (a usability trial): a job estimated over 10 s says so first."""
    from kviewer.cli.common import announce
    from kviewer.core.budget import Estimate

    for seconds, said in ((2.0, ""), (120.0, "kviewer: a study: about 2 min")):
        announce(Estimate("a study", seconds, 2**20))
        assert capsys.readouterr().err.startswith(said)
    announce(Estimate("a study", 1e4, 2**20))
    assert capsys.readouterr().err.startswith("kviewer: going ahead (--yes): a study")


def test_progress_into_a_log_is_a_line_every_few_seconds(capsys, monkeypatch):
    """Into a file or a pipe the progress line was rewritten with carriage returns five
    times a second: hundreds of joined lines in a log. There it is a plain line every
    5 s (and the last one), in a terminal the line that overwrites itself."""
    import kviewer.cli.common as common

    clock = [0.0]
    monkeypatch.setattr(common.time, "perf_counter", lambda: clock[0])
    bar = common.Progress("convergence r = 1")
    for k in range(1, 101):  # 100 reports over 20 s
        clock[0] = 0.2 * k
        bar(k, 100)
    err = capsys.readouterr().err
    assert "\r" not in err
    lines = err.splitlines()
    assert 4 <= len(lines) <= 6 and lines[-1].startswith("convergence r = 1: 100.0%")
