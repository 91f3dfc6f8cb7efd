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
# # 1. The analytical models: the paper's tables 4-7 and figures 15-21
#
# Florence's cone-radius model (eq. 4 with the half-angle of eq. 5), the paper's modified model
# (eqs. 5-18) and Recht-Ipson (eqs. 36-37), evaluated by `solver.analytic` for the paper's
# SiC / Al 6061-T651 targets and the 12.7 mm x 15 mm steel 4340 projectile (14.92 g).
# Everything here is computed; the paper's values come from its tables shipped as CSV.

# %%
import numpy as np
import pandas as pd
import matplotlib
import matplotlib.pyplot as plt
from solver import analytic, figures
from solver.paper import paper_table
pd.set_option("display.precision", 2)
projectile = analytic.paper_projectile()
print(f"projectile mass {projectile.mass * 1e3:.2f} g, radius {projectile.radius * 1e3:.2f} mm")

# %% [markdown]
# ## The modified model is Florence's eq. (4)
#
# With the geometrically sound readings of the garbled eqs. (11) and (15) (see
# `solver.analytic.modified_geometry`), phi = atan(a_p / h2) in both branches, so the
# modified cone radius equals eq. (4). The next cell measures the largest difference over a grid.

# %%
v = np.linspace(300, 900, 61)
worst = 0.0
for h1 in np.linspace(1, 9, 17):
    t = analytic.paper_target(h1, 10 - h1)
    a_mod = analytic.cone_radius("modified", t, projectile, v)
    a_flo = analytic.cone_radius("florence", t, projectile, v)
    worst = max(worst, float(np.max(np.abs(a_mod - a_flo) / a_flo)))
print(f"max relative difference modified vs Florence eq. (4): {worst:.1e}")

# %% [markdown]
# ## Tables 4-7 beside the paper
#
# `ours_*` are our values; `diff_*_pct` = 100 (ours - paper) / paper.

# %%
summary = []
for number in (4, 5, 6, 7):
    t = pd.DataFrame(figures.comparison_table(number))
    display_cols = ["v0", "paper_florence", "paper_modified", "paper_sph", "ours_florence",
                    "ours_modified", "diff_florence_vs_florence_pct", "diff_modified_vs_sph_pct"]
    print(f"Table {number}")
    print(t[display_cols].to_string(index=False))
    for col in ("florence", "sph"):
        d = np.abs(t[f"diff_florence_vs_{col}_pct"])
        summary.append((number, col, d.max(), d.mean()))
pd.DataFrame(summary, columns=["table", "paper column", "max |diff| %", "mean |diff| %"])

# %% [markdown]
# **Reading the numbers.** For 3/7 mm our residual velocities are above the paper's
# analytical columns at every speed (by 0.4 % at 866 m/s, 17 % at 350 m/s); for 6/4 mm they are
# below at high speed (-12 % at 866 m/s) and above at low speed. The cause is the ballistic limit:
# eq. (20) makes it grow much faster with V0 (through theta of eq. 5) than the V_bl implied by the
# paper's columns, `sqrt(V0^2 - V_r^2)` (next cell). No reading of eqs. (19)-(20) with the paper's
# inputs reproduces its columns, so nothing is tuned. The paper's own tables are also inconsistent
# in two places (table 6 SPH at 730 m/s, table 7's analytical energies), see
# `tests/analytic/test_paper_tables.py`.

# %%
for number in (4, 5):
    t = paper_table(number)
    implied = np.sqrt(t["v0"] ** 2 - t["v_r_florence"] ** 2)
    h1, h2 = {4: (3, 7), 5: (6, 4)}[number]
    ours = analytic.evaluate("florence", analytic.paper_target(h1, h2), projectile, t["v0"]).v_bl
    print(f"table {number}: V_bl implied by the paper {np.round(implied)}")
    print(f"          eq. (20) here               {np.round(ours)}")

# %% [markdown]
# ## Figure 15: cone radius

# %%
fig = figures.figure_cone_radius()

# %% [markdown]
# ## Figures 16-18: residual velocity (Recht-Ipson)

# %%
for h1, h2 in figures.FIGURE_CASES:
    figures.figure_recht_ipson(h1, h2, "v_r")

# %% [markdown]
# ## Figures 19-21: absorbed energy

# %%
for h1, h2 in figures.FIGURE_CASES:
    figures.figure_recht_ipson(h1, h2, "e_abs")

# %% [markdown]
# ## Beyond the paper: where is the optimum split?
#
# Hetherington's question: at a fixed total thickness (10 mm) or a fixed areal density, which
# ceramic thickness maximises the ballistic limit? The paper concludes 'thicker ceramic is better'
# from two points (3/7 and 6/4); the sweep shows the whole curve and an interior optimum.

# %%
fig = figures.figure_design_sweep(3.0, 7.0, v0=675.0)
for c in ("thickness", "areal_density"):
    s = analytic.design_sweep(analytic.paper_target(3, 7), projectile, c, 675.0)
    h1, h2, vbl = s.optimum["florence"]
    print(f"{c}: optimum h1 = {h1 * 1e3:.2f} mm, h2 = {h2 * 1e3:.2f} mm, V_bl = {vbl:.0f} m/s")
