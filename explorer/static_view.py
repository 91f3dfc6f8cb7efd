"""The analytical view as a static matplotlib figure (for notebooks executed without a browser).

It draws what the view's Bokeh sources hold (the visible model curves, the paper's table points
and the SPH sweep's points), so the picture is the dashboard's plots, not a second computation.
No Panel here.
"""

from __future__ import annotations

import numpy as np

from explorer import plots

#: the velocity plots drawn, in order
QUANTITIES = ("v_r", "e_abs", "cone_radius")


def analytical_figure(view, quantities=QUANTITIES):
    """A matplotlib figure of an :class:`explorer.views.AnalyticalView`'s velocity plots."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(quantities), figsize=(5.0 * len(quantities), 3.8))
    for ax, quantity in zip(np.atleast_1d(axes), quantities, strict=True):
        bokeh_fig, sources = view.figures[quantity]
        curve = sources["curve"].data
        for key, line in sources["lines"].items():
            if line.visible and key in curve and np.isfinite(curve[key]).any():
                model = key.split("+")[0]
                ax.plot(curve["v0"], curve[key], color=plots.COLOURS.get(model, "k"),
                        ls="--" if key != model else "-", label=plots.label(key))
        paper = sources.get("paper")
        if paper is not None and len(paper.data.get("v0", [])):
            ax.plot(paper.data["v0"], paper.data["sph"], "s", mfc="none",
                    color=plots.COLOURS["sph"], label="paper's SPH")
        sweep = sources["sph_sweep"].data
        if len(sweep.get("v0", [])):
            ax.plot(sweep["v0"], sweep["y"], "D", color=plots.COLOURS["sph_sweep"],
                    label="our SPH sweep")
        ax.set_title(bokeh_fig.title.text, fontsize=10)
        ax.set_xlabel(bokeh_fig.xaxis[0].axis_label)
        ax.set_ylabel(bokeh_fig.yaxis[0].axis_label)
        ax.grid(alpha=0.3)
    np.atleast_1d(axes)[0].legend(fontsize=7)
    fig.tight_layout()
    plt.close(fig)  # shown once, as the returned object (not again by the inline backend)
    return fig
