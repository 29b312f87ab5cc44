"""The smooth preview while a knot is dragged: Richardson's extrapolation of the nets of
n and 2n cells (:data:`kviewer.core.pipeline.PREVIEW_ORDER`), measured against the exact
(spectral, full-degree) smooth surface: its error, its order and its distance readout."""

import numpy as np
import pytest

from kviewer.core.pipeline import PREVIEW_EXTRAPOLATED, Pipeline
from kviewer.core.session import Session

CASES = [
    ("generic", {}),
    ("amsler", {}),
    ("breather", {}),
    ("vacuum", {"lam": 1.7}),  # a Baecklund stage, lambda away from 1
    ("generic", {"r": ((-1.0, 3.0), (0.0, 2.0))}),  # a box, eps_x = 2 eps_y
    ("generic", {"sampling": "vertex"}),
]


def errors(name, changes, ns, morph=None):
    """(preview error, net error) over the diameter, for each n, and the last frames."""
    out = []
    for n in ns:
        s = Session.from_preset(name).replace(**changes)
        cells = (n, n // 2) if "r" in changes else n
        s = s.replace(n=cells)
        pipe = Pipeline()
        G = pipe.smooth_frame(s, morph=morph).F
        net = pipe.net_frame(s, morph=morph)
        preview = pipe.smooth_frame(s, net=net, morph=morph, preview=True)
        diameter = np.ptp(G.reshape(-1, 3), axis=0).max()
        out.append((np.abs(preview.F - G).max() / diameter, np.abs(net.F - G).max() / diameter))
    return out, net, preview


@pytest.mark.parametrize("name,changes", CASES)
def test_the_preview_is_sub_pixel_and_of_the_extrapolated_order(name, changes):
    vertex = changes.get("sampling") == "vertex"
    errs, net, preview = errors(name, changes, (32, 64, 128))
    (e32, _), (e64, _), (e128, d128) = errs
    # Richardson raises the order: 4 for midpoint sampling (the net's error is even in
    # eps), 2 for vertex sampling (the net's own order is 1)
    order = 2 if vertex else 4
    for fine, coarse in ((e64, e32), (e128, e64)):
        assert np.log2(coarse / fine) > order - 0.3, (coarse, fine)
    # at the drag's resolution (n = 128): far under a pixel of 1920 (5e-4 of the width)
    assert e128 < (2e-4 if vertex else 1e-4), e128
    assert e128 < d128 / 30  # and far closer than the net it is drawn with
    assert preview.preview
    # the readout: |F^eps - F| at every vertex, against the preview
    d = np.linalg.norm(net.F - preview.F, axis=-1)
    np.testing.assert_allclose(preview.distance, d, atol=0, rtol=0)
    assert preview.max_distance == d.max()


def test_a_blend_between_stages_is_previewed_as_the_exact_blend():
    errs, _, _ = errors("vacuum", {}, (128,), morph=0.4)
    assert errs[0][0] < 1e-4


def test_a_large_net_is_previewed_at_a_low_degree():
    s = Session.from_preset("generic").replace(n=2 * PREVIEW_EXTRAPOLATED)
    pipe = Pipeline()
    G = pipe.smooth_frame(s, most=64).F
    preview = pipe.smooth_frame(s, most=64, preview=True)
    assert preview.preview and np.abs(preview.F - G).max() < 1e-6
