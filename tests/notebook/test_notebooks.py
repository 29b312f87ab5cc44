"""The teaching notebooks in resources/notebooks run top to bottom in this environment
(nbclient, as ``jupyter execute`` does), without errors, and show their scene or plot."""

from __future__ import annotations

import base64
import io
import pathlib

import pytest

nbformat = pytest.importorskip("nbformat")  # the `notebook` extra
nbclient = pytest.importorskip("nbclient")

NOTEBOOKS = sorted((pathlib.Path(__file__).parents[2] / "resources" / "notebooks").glob("*.ipynb"))
WIDGET = "application/vnd.jupyter.widget-view+json"


def test_there_are_three_teaching_notebooks():
    assert [p.name[:3] for p in NOTEBOOKS] == ["01-", "02-", "03-"]


def outputs(nb) -> list[dict]:
    return [o for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", [])]


@pytest.mark.slow
@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_the_notebook_runs_and_shows_a_picture(path, tmp_path):
    from PIL import Image

    nb = nbformat.read(path, as_version=4)
    assert not outputs(nb), "notebooks are kept without outputs"
    client = nbclient.NotebookClient(
        nb,
        timeout=120,  # a cell; a widget output must not stall the run
        startup_timeout=120,
        kernel_name="python3",
        resources={"metadata": {"path": str(tmp_path)}},  # files it writes go here
    )
    client.execute()
    outs = outputs(nb)
    errors = [o for o in outs if o.output_type == "error"]
    assert not errors, errors[0]["evalue"] if errors else ""
    images = [o for o in outs if "image/png" in o.get("data", {})]
    assert images, "no picture in the notebook's outputs"
    for o in images:
        img = Image.open(io.BytesIO(base64.b64decode(o["data"]["image/png"])))
        assert min(img.size) >= 100
        assert len(img.convert("RGB").getcolors(1 << 20)) > 50  # a picture, not a blank
    scenes = [o for o in images if WIDGET in o["data"]]
    if "kn.show" in "".join(c.source for c in nb.cells):
        assert scenes, "the scene widget has no picture beside its widget view"
