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
# # 3. The sweep: tables 4-7 from our SPH
#
# Reads a committed sweep summary (`docs/data/`), made with `python -m solver sweep` (the command
# is quoted below, from the summary's `sweep.json` when it sits beside it), and shows our SPH
# residual velocities and absorbed energies beside the paper's SPH columns and both analytical
# models, with difference columns, then Recht-Ipson curves fitted to our SPH points
# (`solver.fitting`: `V_r = a (V0^p - V_bl^p)^(1/p)`).
#
# `docs/data/sweep_summary.csv` is the full 16-case sweep (h1/h2 = 3/7 and 6/4 mm, the paper's
# eight speeds, 0.75 mm spacing, the coarsest converged one, quarter model of a 50 mm plate;
# `sweep_1mm/` holds the same cases at 1 mm); `python -m solver report` writes
# the same tables to `docs/results.md`.

# %%
from pathlib import Path
from IPython.display import Markdown, display
import solver
from solver import report, sweep

DATA = Path(solver.__file__).resolve().parents[1] / "docs" / "data"
SUMMARY = DATA / "sweep_summary.csv"
rows, manifest, path = report.load_summary(SUMMARY)
print(f"{path.name}: {len(rows)} cases")
for inv in manifest.get("invocations", [])[:3]:
    print(" ".join(inv["command"]))
shown = ["case", "v0", "v_r", "status", "e_abs_j", "cone_radius_mm", "particles", "wall_s"]
display(Markdown(report.markdown_table(shown, [[r[c] if isinstance(r[c], str) else f"{r[c]:.4g}"
                                                for c in shown] for r in rows])))

# %% [markdown]
# ## Residual velocity and absorbed energy (tables 4-7) per split
#
# Differences are ours minus the reference; `-` where a value is missing (the paper has no SPH
# column for this split or speed, or the run did not end perforated, stopped or rebounding).

# %%
groups = report.group_rows(rows)
for g in groups:
    display(Markdown(f"### SiC {g.h1_mm:g} mm / Al {g.h2_mm:g} mm, spacing {g.spacing_mm:g} mm"
                     "\n\n**Residual velocity (m/s)**\n\n" + report.velocity_section(g)
                     + "\n\n**Absorbed energy (J)**\n\n" + report.energy_section(g)
                     + "\n\n**Cone radius**\n\n" + report.cone_section(g)))

# %% [markdown]
# ## Recht-Ipson fits to our SPH points
#
# Free exponent p and the classic p = 2. Stopped and rebounding runs count as V_r = 0. A fit needs
# at least 3 (2 with p fixed) usable points and one perforation; otherwise its row shows `-`.

# %%
display(Markdown(report.fit_section(groups)))
for g in groups:
    fig = report.figure_group(g, "v_r")

# %% [markdown]
# ## Where our SPH and the paper's differ: momentum
#
# A plug punched out of the target moves at least as fast as the projectile, so momentum bounds
# V_r from above and the absorbed energy from below (`solver.results.momentum_bound`).

# %%
display(Markdown(report.momentum_section(groups)))

# %% [markdown]
# **Reading the numbers.** The tables are recomputed from the CSVs, so what they say depends on
# the committed data; the resolution study (`docs/data/convergence.csv`, made by
# `python -m solver convergence`) says how far the sweep's spacing is from the finer ones. The
# paper's SPH used ABAQUS with a 0.6 mm critical zone; our numbers are compared with it, not
# tuned to it.

# %%
import numpy as np

from explorer.sph_points import half_width, read_uncertainty

conv = [r for r in sweep.read_summary(DATA / "convergence_runs.csv")
        if r["v_r"] is not None and np.isfinite(r["v_r"])]
bars, _ = read_uncertainty(DATA / "resolution_uncertainty.csv")
for r in sorted(conv, key=lambda r: -r["spacing_mm"]):
    w = half_width(bars, "v_r", r["spacing_mm"])
    print(f"{r['case']}: V_r {r['v_r']:.1f} m/s"
          + (f" +- {w:.1f} (the largest distance to a finer spacing)" if w is not None else
             " (the finest: the reference)"))
