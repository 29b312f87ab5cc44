"""The headless command line: pictures, movies, meshes, the convergence study, errors."""

import csv
import os
import subprocess
import sys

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
    out = tmp_path / "t.png"
    assert run("render --preset pseudosphere --lam 1.6 --transparent --size 200 160", out) == 0
    img = iio.imread(out)
    assert img.shape[2] == 4 and img[0, 0, 3] == 0  # corner transparent


@pytest.mark.parametrize("ext,fps,seconds", [("gif", 5, 1.2), ("mp4", 8, 1.0)])
def test_a_movie_has_exactly_the_requested_frames(tmp_path, ext, fps, seconds):
    out = tmp_path / f"family.{ext}"
    cmd = f"movie --preset dini --animate family --fps {fps} --seconds {seconds}"
    assert run(cmd + " --size 320 240 --n 32", out) == 0
    frames = list(iio.imiter(out))
    assert len(frames) == round(fps * seconds)
    # the surface moves from frame to frame
    assert np.abs(frames[0].astype(float) - frames[len(frames) // 2].astype(float)).mean() > 1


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
