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
# # 5. Validation against published experiments
#
# The solver beside measurements it was not tuned to: Taylor impact tests (a flat-ended rod
# fired onto a rigid anvil, the recovered rod measured) of 4340 steel and 6061-T6 aluminium, and
# the ballistic limits V50 of 6061-T651 plates struck by the 20 mm fragment-simulating projectile.
# Everything comes from `solver.validation`: the data (`data`), the experiments as solver
# commands (`suite`), a rod's measures (`taylor`), the % differences (`scoring`), the tables
# (`report`) and the figures (`figures`).
#
# Without `ARMOUR_QUICK` the notebook reads the results of `python -m solver validate` from its
# cache (`runs/validation/`, one JSON file per experiment, current only if made with the current
# code and parameters). Where the cache holds no Taylor result it says so and runs the 208 m/s
# 4340 shot at the quick suite's coarse spacing (D0/8), so there is always one computed shot.
# With `ARMOUR_QUICK=1` (the test suite) it runs only that coarse shot. A coarse shot is a look
# at the machinery: `docs/validation.md` reports the full suite.

# %%
import io
import os
from pathlib import Path
import matplotlib.pyplot as plt
from IPython.display import Image, Markdown, display
import solver
from solver.cli.validate import DEFAULT_OUT
from solver.geometry import PROJECTILE, build_particles
from solver.report import markdown_table
from solver.validation import cache, campaign, data, execute, figures, report, suite
from solver.validation.taylor import measure_taylor_rod

QUICK = os.environ.get("ARMOUR_QUICK") == "1"
ROOT = Path(solver.__file__).resolve().parents[1]
CACHE = ROOT / DEFAULT_OUT["full"]


def show(fig):
    """Display a figure as PNG (solver.validation.figures switches pyplot to Agg)."""
    png = io.BytesIO()
    fig.savefig(png, format="png", dpi=report.DPI)
    plt.close(fig)
    display(Image(png.getvalue()))


# %% [markdown]
# ## The experimental data and their sources
#
# Shipped in `solver/data/validation/` (edge units: mm, m/s; `solver.validation.data` returns SI)
# with the credit of their transcription. The suite uses the room-temperature shots of the lot of
# each Johnson-Cook material set: Johnson & Cook's 4340 (Rc 30) and Wilkins & Guinan's 6061-T6;
# the files also hold other lots (House et al.'s Rc 58 steel, ...), not compared here.

# %%
for key, (data_key, source, material, title) in suite.TAYLOR_SERIES.items():
    shots = [s for s in data.taylor_shots(data_key, source=source) if not s.preheated]
    rows = [[f"{s.l0 * 1e3:g}", f"{s.d0 * 1e3:g}", f"{s.v0:g}", f"{s.lf * 1e3:.2f}",
             f"{s.lf_over_l0:.3f}", f"{s.dm * 1e3:.1f}", f"{s.w * 1e3:.2f}"] for s in shots]
    display(Markdown(f"### {title}: {len(shots)} shots, simulated with `{material}`\n\n"
                     + " ".join(data.file_notes(data.TAYLOR_FILES[data_key][0])[:3])
                     + f"\n\nSource of these shots: {shots[0].source}. `nan`: not reported.\n\n"
                     + markdown_table(["L0 (mm)", "D0 (mm)", "V0 (m/s)", "L_f (mm)", "L_f/L0",
                                       "D_m (mm)", "W (mm)"], rows)))

plates = data.plate_v50()
display(Markdown("### 6061-T651 plates, 20 mm FSP\n\n"
                 + " ".join(data.file_notes(data.V50_FILE)[:4]) + "\n\n"
                 + markdown_table(["plate (mm)", "FSP mass (g)", "FSP diameter (mm)",
                                   "V50 (m/s)", "in the suite"],
                                  [[f"{p.thickness * 1e3:g}", f"{p.projectile_mass * 1e3:g}",
                                    f"{p.projectile_diameter * 1e3:g}", f"{p.v50:g}",
                                    "yes" if p.thickness * 1e3 <= suite.MAX_PLATE_MM else "no"]
                                   for p in plates])))

# %% [markdown]
# ## How a Taylor run is set up and measured
#
# Each experiment of the suite is one `python -m solver` command; all of them run with the SPH
# defaults, only the spacing is chosen per family (rods at D0/16 in the full suite). The command
# builds the anvil case of `solver.validation.taylor_run.taylor_case`: the rod is the projectile,
# flat-ended, moving in -z onto the rigid wall z = 0 (`target.kind = "anvil"`), quarter model,
# run until the rod is at rest or rebounds. The rod is then measured from its final particle
# positions by `solver.validation.taylor.measure_taylor_rod`: the final length L_f from the
# impact face to the top particle plane (+ dx/2), the footprint diameter D_m at the face, W at
# 0.2 L0, and the outline radius per particle layer (the profile). Applied to the initial
# lattice it returns the lattice's length (L0 within a fraction of a spacing) and a diameter a
# fraction of a spacing larger (the outline of a square lattice cut to a circle): a bias of the
# same order in D_m and W.

# %%
experiments = suite.build_suite(suite.FULL)
study_name = suite.taylor_name(suite.STUDY_SHOT[0], suite.study_shot())
full_208 = next(e for e in experiments if e.name == study_name)
coarse_208 = next(e for e in suite.build_suite(suite.QUICK) if e.name == study_name)
print(f"{len(experiments)} experiments in the full suite; the 208 m/s 4340 shot:")
print(full_208.command)
case = execute.build_case(full_208)
print(f"target {case.target.kind!r} ({case.target.wall} wall), nose {case.projectile.nose!r}, "
      f"spacing {case.resolution.spacing * 1e3:.4g} mm, quarter {case.run.quarter}, "
      f"end time cap {case.run.end_time * 1e6:.0f} us")
initial = build_particles(case)
rod = measure_taylor_rod(initial.position, case.resolution.spacing, l0=case.projectile.length,
                         mask=initial.body == PROJECTILE, quarter=True)
print(f"initial rod as measured: L {rod.final_length_mm:.3f} mm (L0 "
      f"{case.projectile.length * 1e3:g}), D {rod.mushroom_diameter_mm:.3f} mm (D0 "
      f"{case.projectile.diameter * 1e3:g}; outline radius "
      f"{(rod.mushroom_diameter_mm - case.projectile.diameter * 1e3) / 2 / rod.spacing_mm:+.2f} "
      f"dx beyond it on the square lattice), {rod.n_particles} particles")

# %% [markdown]
# ## The computed results
#
# Full mode: the current records of the cache (`solver.validation.campaign.current_records`,
# keyed by each experiment's command, case, parameters and the physics source). Quick mode, or
# a cache without Taylor results: the coarse 208 m/s shot, run here through its own command
# (`solver.validation.execute.run_experiment`).

# %%
pairs = [(e, None) for e in experiments]
if not QUICK:
    keys = campaign.keys_of(experiments)
    pairs = campaign.current_records(experiments, CACHE, keys)
    done = [e.name for e, r in pairs if r and not r.get("error")]
    print(f"{CACHE.relative_to(ROOT)}: {len(done)} of {len(experiments)} experiments have a "
          "current result")
if not any(r and not r.get("error") for e, r in pairs if e.kind == "taylor"):
    if not QUICK:
        print("No current Taylor result: run them with\n  python -m solver validate"
              "            # all 36 (hours; resumable)\n"
              "  python -m solver validate --only 'taylor-4340-*'   # one series\n"
              f"Meanwhile the coarse shot runs here:\n{coarse_208.command}")
    record = {"result": execute.run_experiment(coarse_208), "error": None}
    pairs = [(coarse_208, record) if e.name == study_name else (e, None) for e in experiments]
results = [(e, (r or {}).get("result") if r and not r.get("error") else None) for e, r in pairs]

# %% [markdown]
# ## Computed against measured
#
# Per series, the shots with a result: measured, computed and `100 (computed - measured) /
# measured`, against the goals L_f within 3 % and D_m within 6 % (`suite.GOALS_PCT`). The spacing
# dx limits what a diameter can resolve to about one dx, a length to about dx/2.

# %%
for key, (_, _, _, title) in suite.TAYLOR_SERIES.items():
    series = [(e, r) for e, r in pairs if e.series == key and not e.study]
    with_result = [(e, r) for e, r in series if r]
    display(Markdown(f"### {title}: {len(with_result)} of {len(series)} shots\n\n"
                     + (report.taylor_table(with_result) if with_result else "No results.")))
plate_pairs = [(e, r) for e, r in pairs if e.series == "v50"]
if any(r for _, r in plate_pairs):
    display(Markdown("### Plate V50\n\n" + "\n".join(
        [report.V50_HEADER, *(report.v50_row(e, r) for e, r in plate_pairs)])))
else:
    print("Plate V50: no results (python -m solver validate --only 'v50-*')")

# %% [markdown]
# ## Final rod profiles
#
# The computed outline (blue) over the measured final length (dashed), footprint D_m (x) and W
# (+), the initial rod in grey.

# %%
for key, (_, _, _, title) in suite.TAYLOR_SERIES.items():
    done = [(e, r) for e, r in results if e.series == key and not e.study and r]
    if done:
        show(figures.figure_profiles(done, f"{title}, dx {done[0][0].spacing_mm:.3g} mm"))

# %% [markdown]
# ## L_f / L0 against V0, per series
#
# Measured (open circles) for every shot of the series, computed (filled squares) where a result
# exists, one colour per initial length.

# %%
for key, (_, _, _, title) in suite.TAYLOR_SERIES.items():
    series = [(e, r) for e, r in results if e.series == key and not e.study]
    computed = any(r for _, r in series)
    show(figures.figure_length_ratio(series, title + ("" if computed else
                                                      ": measured only, nothing computed")))

# %% [markdown]
# **Reading the results.** The tables are the cache's (or the coarse run's) numbers, not
# selected: a shot missing its goal stays in. `docs/validation.md` (written by
# `python -m solver validate`) gives every experiment's command, the spacing study of the
# 208 m/s shot and, for each missed goal, what the data say about why.
