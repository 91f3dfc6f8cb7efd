"""The explorer: a Panel dashboard over the analytical models and the SPH runs.

``from explorer import AnalyticalView`` gives components that display in a notebook after
``pn.extension(inline=True)``; ``panel serve explorer/app.py --args --runs DIR`` serves them all.
The names are imported on first use, so ``import explorer`` stays light.
"""

from __future__ import annotations

import importlib

_EXPORTS = {
    "AnalyticalState": "explorer.state",
    "AnalyticalResult": "explorer.state",
    "AnalyticalView": "explorer.views",
    "ExplorerApp": "explorer.layout",
    "RunCatalogue": "explorer.data",
    "RunBrowser": "explorer.run_views",
    "SPHView": "explorer.run_views",
    "RunForm": "explorer.run_views",
    "ParticleScene": "explorer.scenes",
    "CompareView": "explorer.compare_view",
    "RunRenderer": "explorer.render",
    "SnapshotCache": "explorer.data",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str):
    if name in _EXPORTS:
        return getattr(importlib.import_module(_EXPORTS[name]), name)
    raise AttributeError(f"module 'explorer' has no attribute {name!r}")
