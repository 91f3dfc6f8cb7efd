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
# # 2. One SPH impact
#
# A single run of our SPH solver (`solver.run.run_case`): the projectile's velocity history, the
# energy budget, the damage field rendered with pyvista at the times of the paper's figures 8-13
# (0, 10, 20, 30 and 50 us; the paper prints them as 0.010013 etc. "s", ABAQUS step times in ms),
# and the measured ceramic cone radius beside both analytical models.
#
# With `ARMOUR_QUICK=1` (the test suite) the case is `solver/data/cases/quick.toml` cut to 40 us:
# 2 mm spacing, a 40 mm quarter plate and 6/6 mm layers, because three particles must fit across
# each layer. That is a look at the machinery, not a result. Without it the paper's 3/7 mm target
# runs at 1 mm on a 40 mm quarter plate (minutes).

# %%
import os
from importlib import resources
import numpy as np
import matplotlib.pyplot as plt
from solver import analytic
from solver.config import load_case
from solver.run import run_case

QUICK = os.environ.get("ARMOUR_QUICK") == "1"
quick_toml = resources.files("solver") / "data" / "cases" / "quick.toml"
if QUICK:
    case = load_case(quick_toml, {"end_us": 40.0, "output_us": 10.0})
else:
    case = load_case(quick_toml, {"ceramic_mm": 3.0, "backing_mm": 7.0, "spacing_mm": 1.0,
                                  "end_us": 100.0, "output_us": 10.0})
print(case.to_toml())

# %%
series, snapshots = [], []
KEEP = ("x", "damage", "mat", "body", "von_mises")

def on_snapshot(time_s, step, fields):
    snapshots.append((time_s, {k: np.array(fields[k]) for k in KEEP}))

summary = run_case(case, on_snapshot=on_snapshot, on_step=series.append, progress=False)
cols = {k: np.array([row[k] for row in series]) for k in series[0]}
for k, v in summary.to_dict().items():
    print(f"{k:28s} {v}")

# %% [markdown]
# ## Velocity history
#
# The mass-weighted axial velocity of the projectile (positive in the direction of flight).
# `solver.results` defines V_r: the mean over the first settled 2 us window after the tail has left
# the back face; 0 if the projectile stopped, negative if it rebounds, NaN (`unfinished`) if the
# run ended before either.

# %%
t_us = cols["time"] * 1e6
fig, ax = plt.subplots(figsize=(6.4, 3.6))
ax.plot(t_us, cols["v_proj"], "k-")
ax.axhline(case.projectile.v0, color="0.6", ls=":", label="V0")
if np.isfinite(summary.v_r):
    ax.axhline(summary.v_r, color="C3", ls="--", label=f"V_r = {summary.v_r:.1f} m/s")
ax.set_xlabel("time (us)")
ax.set_ylabel("projectile velocity (m/s)")
ax.set_title(f"{summary.status}: V0 = {summary.v0:g} m/s")
ax.grid(alpha=0.3)
ax.legend()

# %% [markdown]
# ## Energy budget
#
# Kinetic + internal + contact spring is the conserved total (`e_total`); the plastic work, the
# artificial-viscosity work and the contact damping are parts of the internal energy, drawn on
# their own. With the quarter model these are the modelled quarter's energies.

# %%
fig, ax = plt.subplots(figsize=(6.4, 3.8))
for name, style in (("e_kinetic", "-"), ("e_internal", "-"), ("e_contact_spring", "-"),
                    ("e_total", "k-"), ("e_plastic_work", "--"), ("e_av_work", "--"),
                    ("e_contact_work", "--")):
    ax.plot(t_us, cols[name], style, label=name[2:])
ax.set_xlabel("time (us)")
ax.set_ylabel("energy (J)")
ax.grid(alpha=0.3)
ax.legend(fontsize=8)
drift = (cols["e_total"] - cols["e_total"][0]) / cols["e_total"][0]
print(f"total energy drift: max |dE|/E0 = {np.abs(drift).max():.2e} (summary: "
      f"{summary.energy_error:.2e})")

# %% [markdown]
# ## The damage field (pyvista, off screen)
#
# A slab of particles 1.5 spacings thick around the plane y = 0 through the impact axis, coloured
# by damage (projectile grey), at the snapshot nearest each of the paper's figure times reached by
# the run. The images are pyvista screenshots shown with matplotlib.

# %%
import pyvista as pv
from solver.geometry import PROJECTILE

pv.OFF_SCREEN = True
wanted_us = [0.0, 10.0, 20.0, 30.0, 50.0]
times = np.array([t for t, _ in snapshots]) * 1e6
picked = sorted({int(np.argmin(np.abs(times - w))) for w in wanted_us if w <= times[-1] + 1e-6})
slab = 1.5 * case.resolution.spacing
images = []
for i in picked:
    t, f = snapshots[i]
    keep = np.abs(f["x"][:, 1]) <= slab
    pl = pv.Plotter(off_screen=True, window_size=(520, 420))
    proj = keep & (f["body"] == PROJECTILE)
    rest = keep & ~proj
    cloud = pv.PolyData(f["x"][rest] * 1e3)
    cloud["damage"] = f["damage"][rest]
    pl.add_mesh(cloud, scalars="damage", clim=(0, 1), cmap="inferno", point_size=7,
                render_points_as_spheres=True,
                scalar_bar_args={"title": "damage", "vertical": True, "position_x": 0.85,
                                 "position_y": 0.1, "height": 0.8, "width": 0.08})
    if proj.any():
        pl.add_mesh(pv.PolyData(f["x"][proj] * 1e3), color="lightgrey", point_size=7,
                    render_points_as_spheres=True)
    pl.view_xz()
    pl.reset_camera()
    images.append((t * 1e6, pl.screenshot(return_img=True)))
    pl.close()
fig, axes = plt.subplots(1, len(images), figsize=(3.2 * len(images), 3.0))
for ax, (t_us_i, img) in zip(np.atleast_1d(axes), images):
    ax.imshow(img)
    ax.set_title(f"t = {t_us_i:.1f} us")
    ax.axis("off")
fig.tight_layout()

# %% [markdown]
# ## Cone radius: measured vs both models
#
# Measured: the equal-area radius of the damaged (damage >= 0.5) ceramic particles in the layer at
# the ceramic's back face (`solver.results.cone_radius`). Models: Florence's eq. (4) and the modified
# model at this case's h1, h2 and V0 (identical, see notebook 1), and Florence's eq. (3).

# %%
h1_mm, h2_mm = case.target.h1 * 1e3, case.target.h2 * 1e3
target, projectile = analytic.paper_target(h1_mm, h2_mm), analytic.paper_projectile()
rows = []
for model in ("florence", "modified", "florence-eq3"):
    a = float(analytic.cone_radius(model, target, projectile, [case.projectile.v0])[0]) * 1e3
    diff = 100 * (summary.cone_radius_mm - a) / a
    rows.append((model, a, diff))
    print(f"{model:13s} a = {a:6.2f} mm   measured {summary.cone_radius_mm:6.2f} mm "
          f"({diff:+.0f} %)")
print(f"spacing {case.resolution.spacing * 1e3:g} mm: the measured radius is resolved to "
      f"about one spacing")
