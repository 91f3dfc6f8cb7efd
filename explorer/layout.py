"""The whole dashboard as one component: analytical view, SPH runs, comparison of two runs."""

from __future__ import annotations

from pathlib import Path

import panel as pn

from explorer.views import AnalyticalView


class ExplorerApp(pn.viewable.Viewer):
    """Tabs "Analytical models", "SPH runs" and "Compare runs" over one runs directory.

    Parameters
    ----------
    runs_dir : str or Path
        Directory of SPH run files; only files inside it are opened.
    """

    def __init__(self, runs_dir: str | Path = "runs", **params):
        super().__init__(**params)
        self.runs_dir = Path(runs_dir)
        self.analytical = AnalyticalView()
        self.sph = self._sph_view()
        self.compare = self._compare_view()
        if hasattr(self.sph, "refresh_hooks") and hasattr(self.compare, "refresh"):
            self.sph.refresh_hooks.append(self.compare.refresh)  # new runs appear there too
        self.tabs = pn.Tabs(("Analytical models", self.analytical), ("SPH runs", self.sph),
                            ("Compare runs", self.compare), dynamic=False)

    def _sph_view(self):
        try:
            from explorer.run_views import SPHView
        except ImportError:
            return pn.pane.Markdown("The SPH run browser is not available in this build.")
        return SPHView(runs_dir=self.runs_dir, analytical=self.analytical)

    def _compare_view(self):
        try:
            from explorer.compare_view import CompareView
        except ImportError:
            return pn.pane.Markdown("The run comparison is not available in this build.")
        return CompareView(runs_dir=self.runs_dir)

    def __panel__(self):
        header = pn.pane.Markdown(
            "## Ceramic/aluminium armour explorer\n"
            "Florence's and the modified cone-radius models (Recht-Ipson residual velocity) for a "
            "SiC / Al 6061-T651 target struck by a steel 4340 cylinder; SPH runs below.",
            margin=(0, 10),
        )
        return pn.Column(header, self.tabs)
