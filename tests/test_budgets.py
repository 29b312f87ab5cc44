"""Budgets hold on every path (issue 15): pictures and movies show a net at one cell a
pixel at most (a finer net streamed, never held); meshes, which want every vertex, are
estimated first; every estimate is held against the memory the process can really have
(the free memory, and ``ulimit -v``), refused outright beyond it even with --yes,
before VTK or numpy are asked for it."""

import os
import resource
import subprocess
import sys

import pytest

from kviewer.cli import main
from kviewer.core import pipeline
from kviewer.core.session import Session
from kviewer.scene import render as scene_render


def run(command: str, out) -> int:
    """``kviewer COMMAND --out OUT``, the command written as on a shell."""
    return main(command.split() + ["--out", str(out)])


@pytest.fixture
def no_work(monkeypatch):
    """Fail the test if a solve starts: a refusal must come before any work."""

    def refuse(*a, **k):
        raise AssertionError("the work started before the request was checked")

    for name in ("net", "net_frame", "smooth_frame"):
        monkeypatch.setattr(pipeline.Pipeline, name, refuse)
    monkeypatch.setattr(pipeline, "solve_net", refuse)


def test_a_picture_shows_at_most_a_cell_a_pixel_and_never_holds_the_net(tmp_path, monkeypatch):
    """Before: a 64 x 48 picture of n = 4096 drew all 16.8 million vertices, after
    solving and holding the whole net (75 s, 7.2 GB; n = 16384 was killed at 24 GB)."""

    def no_solve(*a, **k):
        raise AssertionError("the whole net was solved for a picture")

    monkeypatch.setattr(pipeline, "solve_net", no_solve)
    shown = []
    real = scene_render.show_frames

    def spy(scene, s, net, smooth):
        shown.append(net.F.shape)
        return real(scene, s, net, smooth)

    monkeypatch.setattr(scene_render, "show_frames", spy)
    s = Session.from_preset("generic").replace(n=1500, show_smooth=False)
    s.save(str(tmp_path / "s.json"))
    assert run(f"render {tmp_path / 's.json'} --size 64 48", tmp_path / "x.png") == 0
    (shape,) = shown
    assert 33 <= shape[0] <= 65 and shape[:2] == (shape[0], shape[0])  # every 24th vertex
    assert os.path.getsize(tmp_path / "x.png") > 1000


MOVIE = "movie --preset generic --animate"


@pytest.mark.parametrize(
    "command,message",
    [
        ("export --preset generic --n 4096", "run it anyway with --yes"),
        ("export --preset generic --n 4096 --smooth", "run it anyway with --yes"),
        ("export --preset generic --n 16384 --yes", "memory available: refused"),
        (f"{MOVIE} build --n 16384 --yes", "memory available: refused"),
        (f"{MOVIE} build --n 6000", "run it anyway with --yes"),
        ("render --preset generic --view domain --n 6000", "run it anyway with --yes"),
    ],
)
def test_a_mesh_or_a_whole_net_over_budget_is_refused_before_any_work(
    tmp_path, capsys, no_work, command, message
):
    """Before: ``export --n 4096`` wrote 16.8 million vertices without asking (7 GB),
    ``--n 16384`` until the kernel killed it; the build movie solved its net before its
    estimate."""
    ext = "vtp" if command.startswith("export") else "mp4" if "movie" in command else "png"
    assert run(command, tmp_path / f"out.{ext}") == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err
    assert len(err.strip().splitlines()) == 1
    assert os.listdir(tmp_path) == []


def kviewer_under_limit(args: list[str], cwd, limit: int = 3 * 2**30):
    """``python -m kviewer ARGS`` with its address space limited to ``limit`` bytes (as
    ``ulimit -v`` does), in a process of its own."""

    def limited():
        hard = resource.getrlimit(resource.RLIMIT_AS)[1]
        resource.setrlimit(resource.RLIMIT_AS, (limit, hard))

    env = {k: v for k, v in os.environ.items() if k != "KVIEWER_DEBUG"}
    return subprocess.run(
        [sys.executable, "-m", "kviewer", *args],
        preexec_fn=limited,
        capture_output=True,
        text=True,
        timeout=300,
        cwd=cwd,
        env=env,
    )


@pytest.mark.parametrize(
    "args",
    [
        ["render", "--preset", "dini", "--size", "16384", "16384", "--yes", "--out", "x.png"],
        ["render", "--preset", "dini", "--size", "6000", "6000", "--yes", "--out", "x.svg"],
    ],
)
def test_under_a_memory_limit_a_picture_vtk_cannot_allocate_is_refused_not_aborted(tmp_path, args):
    """Before: VTK's std::bad_alloc aborted the process (SIGABRT, status -6) under
    ``ulimit -v``, --yes or not: its buffers were never compared with the memory left."""
    r = kviewer_under_limit(args, tmp_path)
    assert r.returncode == 2, (r.returncode, r.stderr[-2000:])
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in r.stderr
    assert "picture" in lines[0] and "ulimit -v): refused" in lines[0]
    assert os.listdir(tmp_path) == []


@pytest.mark.slow
def test_under_a_memory_limit_a_picture_of_a_large_net_is_drawn(tmp_path):
    """Before: a picture of n = 4096 held the whole net and its mesh (some 5 GB beside
    the renderer) and failed under a 3 GiB limit; at one cell a pixel, streamed, it
    needs the picture's memory."""
    s = Session.from_preset("generic").replace(n=4096, show_smooth=False)
    s.save(str(tmp_path / "big.json"))
    r = kviewer_under_limit(
        ["render", "big.json", "--size", "160", "120", "--out", "x.png"], tmp_path
    )
    assert r.returncode == 0, r.stderr[-2000:]
    assert os.path.getsize(tmp_path / "x.png") > 1000
