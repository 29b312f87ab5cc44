"""Files that are really atomic: the folder checked before the work, every writer's errors
checked, nothing left behind on a full disk or a signal, any case of suffix."""

import contextlib
import os
import select
import signal
import subprocess
import sys
import time

import imageio.v3 as iio
import numpy as np
import pytest
import pyvista as pv

from kviewer.cli import main
from kviewer.core import files
from kviewer.core.files import atomic_path, check_output, cleanup_partials, write_atomic


def run(command: str, out) -> int:
    """``kviewer COMMAND --out OUT``, the command written as on a shell."""
    return main(command.split() + ["--out", str(out)])


def leftovers(folder) -> list[str]:
    return sorted(p for p in os.listdir(folder))


@contextlib.contextmanager
def small_tmpfs(folder, size="64k", options=""):
    """A tmpfs of ``size`` at ``folder``; skipped where mounting is not permitted."""
    os.makedirs(folder, exist_ok=True)
    opts = f"size={size}" + (f",{options}" if options else "")
    r = subprocess.run(
        ["mount", "-t", "tmpfs", "-o", opts, "tmpfs", str(folder)],
        capture_output=True,
        text=True,
    )
    if r.returncode != 0:
        pytest.skip(f"cannot mount a small tmpfs here ({r.stderr.strip() or 'not root'})")
    try:
        yield folder
    finally:
        subprocess.run(["umount", "-l", str(folder)], capture_output=True)


# --- kviewer.core.files -----------------------------------------------------------------


def test_the_temporary_suffix_is_lower_case_and_the_final_name_kept(tmp_path):
    with atomic_path(tmp_path / "x.PNG") as tmp:
        assert tmp.endswith(".part.png") and os.path.basename(tmp).startswith(".kviewer-")
        with open(tmp, "wb") as fh:
            fh.write(b"data")
    assert leftovers(tmp_path) == ["x.PNG"]


def test_an_empty_or_unverified_write_keeps_the_old_file(tmp_path):
    target = tmp_path / "keep.txt"
    target.write_bytes(b"old")
    with pytest.raises(OSError, match="nothing was written"), atomic_path(target):
        pass
    assert target.read_bytes() == b"old"

    def refuse(tmp):
        raise OSError("the file on disk is incomplete")

    with pytest.raises(OSError, match="incomplete"), atomic_path(target, verify=refuse) as tmp:
        with open(tmp, "wb") as fh:
            fh.write(b"new")
    assert target.read_bytes() == b"old" and leftovers(tmp_path) == ["keep.txt"]


@pytest.mark.parametrize(
    "make,message",
    [
        (lambda d: d / "missing" / "x.png", "no such folder"),
        (lambda d: ((d / "file").write_text("."), d / "file" / "x.png")[1], "is not a folder"),
        (lambda d: d, "it is a folder"),
        (lambda d: "", "give a file name"),
    ],
)
def test_a_folder_that_cannot_take_the_file_is_one_line(tmp_path, make, message):
    with pytest.raises(OSError, match=message):
        check_output(make(tmp_path))


def test_a_read_only_folder_is_refused_before_any_work(tmp_path, monkeypatch, capsys):
    from kviewer.core.pipeline import Pipeline

    def no_work(*a, **k):
        raise AssertionError("the work started before the folder was checked")

    monkeypatch.setattr(Pipeline, "net_frame", no_work)
    with small_tmpfs(tmp_path / "ro", options="ro") as ro:
        for cmd, out in [
            ("render --preset dini", "p.png"),
            ("export --preset dini", "m.ply"),
            ("movie --preset dini --animate family", "m.gif"),
            ("convergence --preset generic --r 1 --k 3 4", "c"),
        ]:
            assert run(cmd, ro / out) == 2, cmd
            err = capsys.readouterr().err
            assert "read-only file system" in err and "Traceback" not in err
            assert len(err.strip().splitlines()) == 1


def test_a_full_disk_is_an_oserror_and_leaves_nothing(tmp_path, monkeypatch):
    with small_tmpfs(tmp_path / "full", size="64k") as full:
        with pytest.raises(OSError, match="needs .* only"):
            write_atomic(full / "big.bin", b"x" * 200_000)
        assert leftovers(full) == []
        # the free space said yes, the disk said no: the write itself is checked
        monkeypatch.setattr(files, "free_bytes", lambda folder: 2**40)
        with pytest.raises(OSError, match="no space left"):
            write_atomic(full / "big.bin", b"x" * 200_000)
        assert leftovers(full) == []


def test_live_temporary_files_are_removed_by_the_cleanup(tmp_path):
    with pytest.raises(OSError), atomic_path(tmp_path / "m.mp4") as tmp:
        with open(tmp, "wb") as fh:
            fh.write(b"half a movie")
        assert files.live_partials() == [tmp]
        cleanup_partials()  # what the signal handlers and atexit do
        assert not os.path.exists(tmp)
    assert leftovers(tmp_path) == [] and files.live_partials() == []


# --- every writer, through the command line ---------------------------------------------


@pytest.mark.parametrize(
    "cmd,name",
    [
        ("render --preset dini --size 200 160", "x.PNG"),
        ("export --preset dini --n 16", "m.PLY"),
        ("export --preset dini --n 16", "m.Vtp"),
        ("movie --preset dini --animate family --fps 4 --seconds 1 --size 160 128 --n 16", "m.GIF"),
        ("movie --preset dini --animate family --fps 4 --seconds 1 --size 160 128 --n 16", "m.MP4"),
    ],
)
def test_an_upper_case_suffix_works(tmp_path, cmd, name):
    assert run(cmd, tmp_path / name) == 0
    assert leftovers(tmp_path) == [name]
    if name.lower().endswith((".gif", ".mp4")):
        assert len(list(iio.imiter(tmp_path / name))) == 4
    elif name.lower().endswith(".png"):
        assert iio.imread(tmp_path / name).shape[:2] == (160, 200)
    else:
        assert pv.read(tmp_path / name).n_points == 17 * 17


FULL_DISK = [
    "export --preset dini --n 64 --out m.ply",
    "export --preset dini --n 64 --out m.obj",
    "export --preset dini --n 64 --out m.gltf",
    "export --preset dini --n 64 --out m.vtp",
    "export --preset dini --n 64 --out m.vts",
    "export --preset dini --n 64 --out m.stl",
    "movie --preset dini --animate family --fps 10 --seconds 2 --size 320 240 --n 24 --out m.gif",
    "movie --preset dini --animate family --fps 10 --seconds 2 --size 640 480 --n 24 --out m.mp4",
    "convergence --preset generic --r 1 --k 3 5 --out c",
]


@pytest.mark.parametrize("checked_first", [True, False], ids=["free-space", "write-error"])
@pytest.mark.parametrize("cmd", FULL_DISK, ids=lambda c: c.split()[-1])
def test_a_full_disk_exits_nonzero_and_leaves_no_file(tmp_path, cmd, checked_first, monkeypatch):
    """Before: "wrote m.ply", exit 0, a truncated file (and m.vtp segfaulted)."""
    if not checked_first:  # the free-space check passes: the writer's own error must stop it
        monkeypatch.setattr(files, "free_bytes", lambda folder: 2**40)
    with small_tmpfs(tmp_path / "full", size="16k") as full:
        *words, out = cmd.split()
        status = main(words + [str(full / out)])
        assert status == 2
        assert leftovers(full) == []


def test_a_full_disk_in_a_subprocess_gives_a_message_not_a_crash(tmp_path):
    """``export m.vtp`` used to segfault in VTK's XML writer (inline binary mode on ENOSPC)."""
    with small_tmpfs(tmp_path / "full", size="64k") as full:
        for ext in ("vtp", "stl", "ply"):
            r = subprocess.run(
                [sys.executable, "-m", "kviewer", "export", "--preset", "dini", "--n", "64"]
                + ["--out", str(full / f"m.{ext}")],
                capture_output=True,
                text=True,
                timeout=120,
            )
            assert r.returncode == 2, r.stderr
            assert "kviewer: cannot write" in r.stderr and "Traceback" not in r.stderr
            assert leftovers(full) == []


# --- signals ----------------------------------------------------------------------------


def _wait_for(proc, text: bytes, timeout: float = 120.0) -> bytes:
    seen, t0 = b"", time.monotonic()
    while text not in seen:
        if time.monotonic() - t0 > timeout or proc.poll() is not None:
            raise AssertionError(f"never saw {text!r}: {seen[-500:]!r}")
        ready, _, _ = select.select([proc.stderr], [], [], 0.5)
        if ready:
            seen += os.read(proc.stderr.fileno(), 4096)
    return seen


@pytest.mark.parametrize(
    "sig,ext",
    [
        (signal.SIGTERM, "mp4"),
        (signal.SIGHUP, "mp4"),
        (signal.SIGINT, "mp4"),
        (signal.SIGTERM, "gif"),
    ],
    ids=["TERM-mp4", "HUP-mp4", "INT-mp4", "TERM-gif"],
)
def test_a_signal_mid_movie_leaves_no_part_file(tmp_path, sig, ext):
    """Before: SIGTERM or SIGHUP left ``.kviewer-*.part.*`` files."""
    out = tmp_path / f"m.{ext}"
    proc = subprocess.Popen(
        [sys.executable, "-m", "kviewer", "movie", "--preset", "dini", "--animate", "family"]
        + ["--fps", "10", "--seconds", "60", "--size", "320", "240", "--n", "24"]
        + ["--out", str(out), "--yes"],
        stderr=subprocess.PIPE,
        stdout=subprocess.DEVNULL,
    )
    try:
        _wait_for(proc, b"frame ")  # the progress line is printed at most every 0.2 s
        if ext == "mp4":
            t0 = time.monotonic()  # the part file is there while the movie is written
            while not any(p.startswith(".kviewer-") for p in leftovers(tmp_path)):
                assert time.monotonic() - t0 < 30, "no part file while the movie is written"
                time.sleep(0.05)
        proc.send_signal(sig)
        status = proc.wait(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert status == 128 + sig
    assert leftovers(tmp_path) == []


def test_a_nan_surface_is_never_written(tmp_path, capsys):
    """A NaN net (lambda = 1e-160) gives no picture, mesh or movie, and exit 2."""
    for cmd, out in [
        ("render --preset dini --size 200 160 --lam 1e-160", "p.png"),
        ("export --preset dini --n 16 --lam 1e-160", "m.ply"),
    ]:
        assert run(cmd, tmp_path / out) == 2
        err = capsys.readouterr().err
        assert "Traceback" not in err and err.startswith("kviewer: ")
    assert leftovers(tmp_path) == []
    from kviewer.scene.export import save_mesh

    mesh = pv.Plane()
    mesh.points[3] = np.nan
    with pytest.raises(ValueError, match="non-finite"):
        save_mesh(mesh, str(tmp_path / "nan.vtp"))
    assert leftovers(tmp_path) == []
