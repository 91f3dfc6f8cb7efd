# ---
# jupyter:
#   jupytext:
#     formats: ipynb,py:percent
#     text_representation:
#       extension: .py
#       format_name: percent
#       format_version: '1.3'
#       jupytext_version: 1.19.8
#   kernelspec:
#     display_name: Python 3
#     language: python
#     name: python3
# ---

# %% [markdown]
# # The explorer's components in a notebook
#
# The dashboard (`panel serve explorer/app.py --args --runs runs`) is built from components that also
# display here. `pn.extension(..., inline=True)` serves Panel's and vtk.js's JavaScript from the
# kernel, so nothing is fetched from a CDN.

# %%
import os

import panel as pn

pn.extension("vtk", inline=True)
# `make notebooks` executes this without a browser (ARMOUR_STATIC=1): the committed notebook then
# shows the view's plots as a static figure instead of the live widgets (megabytes of JavaScript)
STATIC = os.environ.get("ARMOUR_STATIC") == "1"

# %% [markdown]
# ## Analytical view
# The paper's 3/7 mm SiC / Al 6061-T651 target at 675 m/s: move the sliders; the read-outs and the
# plots follow (Florence's model and the modified cone-radius model, with the paper's table points).

# %%
from explorer import AnalyticalView
from explorer.static_view import analytical_figure

view = AnalyticalView()
analytical_figure(view) if STATIC else view

# %% [markdown]
# The same state can be driven from code. Here: a 6 mm ceramic at the kept total thickness of
# 10 mm (so 4 mm of aluminium), the paper's second case; its table 5 points appear on the plot above.

# %%
view.set_inputs(h1_mm=6.0)
if STATIC:
    display(analytical_figure(view))
{model: {k: round(v, 2) for k, v in r.items()} for model, r in view.state.result.readouts.items()}

# %%
# the design question: where is the best split of 10 mm at 675 m/s?
view.state.result.sweep_optimum  # model -> (h1 mm, h2 mm, V_bl m/s)

# %% [markdown]
# ## SPH beside the models
# The committed SPH sweep (`docs/data/sweep_summary.csv`) is on the plots above for the h1/h2
# shown (green diamonds), with the momentum bound on V_r and the measured cone on the section;
# the model variants (here `consistent` and `sph-calibrated`, the cone law fitted to the SPH cone
# radii, `docs/cone_law.md`) and the momentum form of Recht-Ipson can be switched on. The error
# bars are the resolution study's (`docs/data/resolution_uncertainty.csv`: the largest
# |V_r(dx) - V_r(dx')| over the finer spacings dx' < dx, at the sweep's spacing).

# %%
view.set_inputs(variants=("consistent", "sph-calibrated"), momentum=True)
if STATIC:
    display(analytical_figure(view))
sph = view.figures["v_r"][1]["sph_sweep"].data
{"V0 (m/s)": sph["v0"], "SPH V_r (m/s)": [round(v, 1) for v in sph["y"]],
 "status": sph["status"], "note": view.figures["v_r"][1]["note"].text}

# %% [markdown]
# ## SPH runs
# The run browser and viewer over a runs directory (here `runs/` beside the notebook; empty until a run
# is made, e.g. `python -m solver run solver/data/cases/quick.toml --out runs/quick.h5`).

# %%
from explorer import SPHView

sph_view = SPHView("runs", analytical=view, refresh_ms=0, render_mode="static image")
sph_view.folder.pane.object or sph_view.browser.table.object if STATIC else sph_view
