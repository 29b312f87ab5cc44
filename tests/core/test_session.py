"""The session file format and atomic writing."""

import json
import os
import stat

import pytest

from kviewer.core.curves import Formula
from kviewer.core.files import atomic_path
from kviewer.core.session import Session


def test_every_preset_round_trips_through_json(tmp_path):
    from kviewer.core import PRESETS

    for name in PRESETS:
        s = Session.from_preset(name).replace(lam=1.3, show_segments=True)
        path = tmp_path / f"{name}.json"
        s.save(path)
        assert Session.load(path) == s


@pytest.mark.parametrize(
    "mutate,match",
    [
        (lambda d: d.pop("format"), "not a kviewer session"),
        (lambda d: d.update(version=99), "version"),
        (lambda d: d.update(n=0), "n must be at least 1"),
        (
            lambda d: d.update(a0={"kind": "formula", "expression": "__import__('os')"}),
            "only calls of numpy functions",
        ),
        (lambda d: d.update(chain=[[100.0, 0.0]]), "eps\\*alpha/2"),
        (lambda d: d["display"].update(color_by="rainbow"), "color_by"),
        (lambda d: d["display"].update(evil=1), "display"),
        (lambda d: d.pop("a0"), "malformed"),
    ],
)
def test_malformed_or_foreign_sessions_are_refused(mutate, match):
    d = Session.from_preset("generic").to_dict()
    mutate(d)
    with pytest.raises(ValueError, match=match):
        Session.from_json(json.dumps(d))


def test_an_invalid_edit_changes_nothing():
    s = Session.from_preset("dini")
    with pytest.raises(ValueError):
        s.replace(r=-1.0)
    assert s.r == Session.from_preset("dini").r
    assert s.replace(a0=Formula("0.1*x")).a0 == Formula("0.1*x")


def test_atomic_write_keeps_the_old_file_when_the_write_fails(tmp_path):
    target = tmp_path / "s.json"
    target.write_text("good")
    with pytest.raises(RuntimeError):
        with atomic_path(target) as tmp:
            with open(tmp, "w") as fh:
                fh.write("half")
            raise RuntimeError("disk full")
    assert target.read_text() == "good"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.json"]


def test_atomic_write_gives_the_usual_file_mode(tmp_path):
    Session.from_preset("generic").save(tmp_path / "s.json")
    mask = os.umask(0)
    os.umask(mask)
    assert stat.S_IMODE(os.stat(tmp_path / "s.json").st_mode) == 0o666 & ~mask


def test_pipeline_keeps_smooth_frames_within_its_budget():
    from kviewer.core.pipeline import Pipeline

    s = Session.from_preset("generic").replace(n=16)
    pipe = Pipeline()
    first = pipe.smooth_frame(s, lam=1.5)
    assert pipe.smooth_frame(s, lam=1.5) is first  # found again, not recomputed
    pipe.smooth_cache_bytes = 3 * first.F.nbytes  # room for about two frames
    for lam in (0.8, 0.9, 1.1):
        pipe.smooth_frame(s, lam=lam)
    assert len(pipe._smooth_frames) == 2 and pipe.smooth_frame(s, lam=1.5) is not first
    other = s.replace(a0=Formula("0.2 + 0.1*x"))
    pipe.smooth_frame(other)
    assert len(pipe._smooth_frames) == 1  # frames of the old data are gone
