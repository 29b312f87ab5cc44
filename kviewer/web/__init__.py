"""kviewer in the browser: ``kviewer web`` serves the 3D view and its controls to a
class, each browser with a scene of its own.

* :mod:`.front`: the one address the teacher gives out. A small aiohttp server that
  gives each new browser a scene process of its own (a trame server on a free port of
  127.0.0.1) and proxies its page and websocket there; it ends the scenes of browsers
  gone for a while and refuses politely beyond a cap.
* :mod:`.page`: one browser's scene: the session, the pipeline and a :class:`KScene`
  (the desktop's scene code, no second renderer of the net) behind a trame page with the
  controls; the view is trame-vtk's ``VtkLocalView`` (vtk.js draws the scene in the
  browser; every asset is served locally).
* :mod:`.child`: the entry point of a scene process (``python -m kviewer.web.child``).
* :mod:`.upload`, :mod:`.legend`, :mod:`.curves`: what the page needs in plain Python
  (an uploaded session or PNG read in memory; the colour legend drawn in HTML; the
  Goursat curves as SVG and their edits).
* :mod:`.bench`: how many students one machine serves (``python -m kviewer.web.bench``).

No Qt here (tests/test_layers.py keeps it so).
"""
