"""Playback and figures: meshcat (live and self-contained HTML) and matplotlib PNGs.

``viz`` knows :class:`pinarm.Robot` and :class:`pinarm.sim.Trajectory` only. meshcat,
matplotlib and playwright are imported when first used.

- :func:`play`, :func:`export_html` (:mod:`pinarm.viz.meshcat`): a trajectory in meshcat, live
  or as one HTML file that plays offline, with :class:`Overlays`;
- :mod:`pinarm.viz.plots`: tracking errors, efforts, tip paths, energy, eigenvalues, root loci,
  phase portraits as PNG files;
- :mod:`pinarm.viz.site`: the tour's index page; :mod:`pinarm.viz.browser`: headless Chromium
  and a local web server (the README's screenshots are :mod:`pinarm.screenshots`);
- :mod:`pinarm.viz.server`: meshcat's server on 127.0.0.1, ending with its owner.
"""

from pinarm.viz import plots
from pinarm.viz.meshcat import FRAME_BUDGET, Playback, export_html, network_references, play
from pinarm.viz.overlays import Overlays
from pinarm.viz.plots import SavedFigure

__all__ = [
    "FRAME_BUDGET",
    "Overlays",
    "Playback",
    "SavedFigure",
    "export_html",
    "network_references",
    "play",
    "plots",
]
