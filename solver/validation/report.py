"""The validation report: ``docs/validation.md`` and its figures from the suite's stored results.

:func:`write_report` takes the suite (:func:`solver.validation.suite.build_suite`) and, for each
experiment, its current record of the cache (:mod:`solver.validation.cache`; None: not run
with the current code and parameters) and writes one Markdown file with, per experiment, the
command that reproduces it, its spacing, particles, wall time, the computed values beside the
measured with the % difference and whether each goal is met; a section on every missed goal
with what the data say about why (:func:`solver.validation.scoring.miss_reason`); and the PNG
figures (:mod:`solver.validation.figures`) in ``figures/validation/`` beside it.
"""

from __future__ import annotations

import dataclasses
import datetime as _dt
import math
import os
from pathlib import Path

from solver.validation import figures, scoring
from solver.validation.suite import (
    GOALS_PCT,
    STUDY_SHOT,
    TAYLOR_SERIES,
    TAYLOR_SERIES_NOTES,
    Experiment,
    study_points,
)

#: the figures' folder, relative to the report's
FIGURES_DIR = "figures/validation"
#: PNG resolution
DPI = 110
#: where the Taylor misses are taken apart, one change at a time (said below the misses)
TAYLOR_MISSES_NOTE = (
    "What makes the Taylor misses, one change at a time (the wall, failure, heating, the rate "
    "term, the spacing, the kernel-gradient correction), and Taylor's (1948) yield stress of "
    "runs and shots: docs/taylor_misses.md (`benchmarks/taylor_sensitivity.py`).")


def _f(value, fmt: str = ".2f") -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "-"
    return format(value, fmt)


def _pct(value: float) -> str:
    return "-" if not math.isfinite(value) else f"{value:+.1f} %"


def _met(flag: bool | None) -> str:
    return {True: "yes", False: "**no**", None: "-"}[flag]


def _wall(result: dict | None) -> str:
    return _f((result or {}).get("wall_s"), ".0f")


def taylor_row(experiment: Experiment, record: dict | None) -> str:
    """One Markdown table row of a Taylor shot (see :func:`taylor_table`)."""
    e, m = experiment, experiment.measured
    result = (record or {}).get("result") or {}
    cells = [f"`{e.name}`", f"{m['v0']:g}", f"{m['l0_mm']:g}", _f(e.spacing_mm, ".3g")]
    if record is None or record.get("error"):
        why = "not run" if record is None else f"failed: {record['error']}"
        return "| " + " | ".join(cells + [why] + [""] * 12) + " |"
    for c in scoring.taylor_comparisons(e, result):
        cells += [_f(c.measured), _f(c.computed), _pct(c.diff_pct)]
        if c.quantity != "w":
            cells.append(_met(c.meets))
    piece = result.get("main_piece_fraction")
    cells += [str(result.get("status", "-")), "-" if piece is None else f"{100 * piece:.0f} %",
              str(result.get("particles", "-")), _wall(result)]
    return "| " + " | ".join(cells) + " |"


TAYLOR_HEADER = ("| experiment | V0 (m/s) | L0 (mm) | dx (mm) | L_f measured | L_f | diff | "
                 f"within {GOALS_PCT['lf']:g} % | D_m measured | D_m | diff | "
                 f"within {GOALS_PCT['dm']:g} % | W measured | W | diff | status | main piece | "
                 "particles | wall (s) |\n|---|---:|---:|---:|---:|---:|---:|---|---:|---:|---:|"
                 "---|---:|---:|---:|---|---:|---:|---:|")


def taylor_table(pairs) -> str:
    """A Markdown table of Taylor shots (lengths and diameters in mm)."""
    return "\n".join([TAYLOR_HEADER, *(taylor_row(e, r) for e, r in pairs)])


V50_HEADER = ("| experiment | plate (mm) | dx (mm) | V50 measured (m/s) | V_bl computed | "
              f"diff | within {GOALS_PCT['v50']:g} % | bracket (m/s) | runs | particles | "
              "wall (s) |\n|---|---:|---:|---:|---:|---:|---|---|---:|---:|---:|")


def v50_row(experiment: Experiment, record: dict | None) -> str:
    """One Markdown table row of a plate's ballistic-limit search.

    A search that stopped on an error shows the bracket of its finished runs
    (:func:`~solver.validation.scoring.finished_bracket`), its midpoint marked ``(partial)`` and
    the goal decided only if the whole bracket lies inside or outside it.
    """
    e = experiment
    result = (record or {}).get("result") or {}
    cells = [f"`{e.name}`", f"{e.measured['thickness_mm']:g}", _f(e.spacing_mm, "g"),
             f"{e.measured['v50']:g}"]
    runs = result.get("runs") or []
    tail = [str(len(runs)) if runs else "", str(result.get("particles") or ""), _wall(result)]
    if record is None:
        return "| " + " | ".join(cells + ["not run", "", "", ""] + tail) + " |"
    if record.get("error"):
        bracket = scoring.finished_bracket(runs)
        if bracket is None:
            return "| " + " | ".join(cells + [f"failed: {record['error']}", "", "", ""]
                                     + tail) + " |"
        mid = 0.5 * (bracket[0] + bracket[1])
        met = scoring.bracket_meets(bracket, e.measured["v50"], GOALS_PCT["v50"])
        if met is None:  # a midpoint of a bracket across the goal's edge means nothing
            cells += ["-", "-", "undecided"]
        else:
            cells += [f"{mid:.1f} (partial)",
                      _pct(scoring.percent_difference(mid, e.measured["v50"])), _met(met)]
        cells.append(f"{bracket[0]:.1f} - {bracket[1]:.1f}")
        return "| " + " | ".join(cells + tail) + " |"
    c = scoring.v50_comparison(e, result)
    bracket = f"{_f(result.get('v_below'), '.1f')} - {_f(result.get('v_above'), '.1f')}"
    cells += [_f(c.computed, ".1f"), _pct(c.diff_pct), _met(c.meets), bracket]
    return "| " + " | ".join(cells + tail) + " |"


def partial_search_item(experiment: Experiment, record: dict) -> str:
    """The missed-goals item of a search that stopped on an error."""
    e, runs = experiment, (record.get("result") or {}).get("runs") or []
    bracket = scoring.finished_bracket(runs)
    if bracket is None:
        return f"- `{e.name}`: no result: {record['error']}"
    v50, goal = e.measured["v50"], GOALS_PCT["v50"]
    lo, hi = (scoring.percent_difference(v, v50) for v in bracket)
    met = scoring.bracket_meets(bracket, v50, goal)
    verdict = {True: "within the goal", False: "misses the goal",
               None: "undecided against the goal"}[met]
    text = (f"- `{e.name}` V50: the search stopped ({record['error']}); its finished runs "
            f"bracket the limit at {bracket[0]:.1f} - {bracket[1]:.1f} m/s ({_pct(lo)} to "
            f"{_pct(hi)}, goal {goal:g} %): {verdict}")
    if met is False:
        mid = 0.5 * (bracket[0] + bracket[1])
        c = scoring.Comparison("v50", "V50 (m/s)", mid, v50, goal)
        text += f"; {scoring.miss_reason(e, c, {})}"
    return text + ("" if text.endswith(".") else ".")


def commands_list(pairs) -> str:
    """The command of each experiment, one Markdown list item each."""
    return "\n".join(f"- `{e.name}`: `{e.command}`" for e, _ in pairs)


def missed_goals(pairs, study) -> list[str]:
    """One Markdown list item per missed goal, with its reason; failed experiments too."""
    items = []
    for e, record in pairs:
        if record is None:
            continue
        result = record.get("result") or {}
        if record.get("error"):
            items.append(partial_search_item(e, record) if e.kind == "ballistic-limit"
                         else f"- `{e.name}`: no result: {record['error']}")
            continue
        for c in scoring.comparisons(e, result):
            if c.meets is False:
                same = e.kind == "taylor" and e.series == STUDY_SHOT[0]
                why = scoring.miss_reason(e, c, result, study if same else None)
                items.append(f"- `{e.name}` {c.label.split(' ')[0]} {_pct(c.diff_pct)} "
                             f"(goal {c.goal_pct:g} %): {why}")
    return items


def summary_rows(pairs) -> list[str]:
    """Per series and goal: experiments with a result, how many compared, how many met."""
    rows = []
    groups = [(k, TAYLOR_SERIES[k][3]) for k in TAYLOR_SERIES] + [("v50", "plate V50")]
    for key, title in groups:
        members = [(e, r) for e, r in pairs if e.series == key and not e.study]
        if not members:
            continue
        done = [(e, r) for e, r in members if r and not r.get("error")]
        for q in (("lf", "dm") if key != "v50" else ("v50",)):
            comps = [c for e, r in done for c in scoring.comparisons(e, r["result"])
                     if c.quantity == q and c.meets is not None]
            met = sum(1 for c in comps if c.meets)
            rows.append(f"| {title} | {q} | {GOALS_PCT[q]:g} % | {len(done)} of {len(members)} "
                        f"| {len(comps)} | {met} |")
    return rows


def _save(fig, folder: Path, name: str, report_dir: Path) -> str:
    import matplotlib.pyplot as plt

    folder.mkdir(parents=True, exist_ok=True)
    path = folder / name
    fig.savefig(path, dpi=DPI)
    plt.close(fig)
    return os.path.relpath(path, report_dir)


def _results(pairs):
    return [(e, (r or {}).get("result") if r and not r.get("error") else None)
            for e, r in pairs]


def write_figures(pairs, folder: Path, report_dir: Path) -> dict[str, str]:
    """Every figure of the report as a PNG in ``folder``; figure key -> path from the report."""
    paths = {}
    results = _results(pairs)
    for key in TAYLOR_SERIES:
        series = [(e, r) for e, r in results if e.series == key and not e.study]
        if not any(r for _, r in series):
            continue
        title = TAYLOR_SERIES[key][3]
        paths[f"lf-{key}"] = _save(figures.figure_length_ratio(series, title), folder,
                                   f"taylor_{key}_lf_over_l0.png", report_dir)
        for l0 in sorted({e.measured["l0_mm"] for e, _ in series}):
            group = [(e, r) for e, r in series if e.measured["l0_mm"] == l0]
            if any(r for _, r in group):
                paths[f"profiles-{key}-{l0:g}"] = _save(
                    figures.figure_profiles(group, f"{title}, L0 {l0:g} mm"), folder,
                    f"taylor_{key}_L{l0:g}_profiles.png", report_dir)
    study = study_points([e for e, _ in results])
    result_of = {e.name: r for e, r in results}
    study_pairs = [(e, result_of[e.name]) for e in study]
    if sum(1 for _, r in study_pairs if r) >= 1:
        paths["study"] = _save(figures.figure_spacing_study(study_pairs), folder,
                               "taylor_spacing_study.png", report_dir)
    plates = [(e, (r or {}).get("result")) for e, r in pairs if e.series == "v50"]
    if any(r for _, r in plates):
        paths["v50"] = _save(figures.figure_residual_velocity(plates), folder,
                             "v50_residual_velocity.png", report_dir)
    return paths


def _parameters_table(sph) -> str:
    rows = ["| SPH parameter | value |", "|---|---|"]
    rows += [f"| `{k}` | {v} |" for k, v in sph.items() if k != "source"]
    return "\n".join(rows)


def write_report(pairs, path: str | Path, *, command: str, settings, sph_parameters,
                 code_key: str, figures_dir: str | Path | None = None) -> Path:
    """Write the Markdown report and its figures; returns the report's path.

    Parameters
    ----------
    pairs : list of (Experiment, dict or None)
        Every experiment of the suite with its current cache record (None: not run).
    path : path
        The Markdown file.
    command : str
        The command that made the report.
    settings : solver.validation.suite.Settings
        The suite's spacings and extents.
    sph_parameters : solver.sph.SPHParameters
        The numerical parameters every experiment ran with.
    code_key : str
        The fingerprint of the solver's physics and the experiments' code
        (:func:`cache.code_fingerprint`, all kinds).
    figures_dir : path, optional
        The PNGs' folder (default :data:`FIGURES_DIR` beside the report).
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    folder = Path(figures_dir) if figures_dir else path.parent / FIGURES_DIR
    figs = write_figures(pairs, folder, path.parent)
    record_of = {e.name: r for e, r in pairs}
    study = [(e, (record_of[e.name] or {}).get("result"))
             for e in study_points([e for e, _ in pairs])]
    n_done = sum(1 for _, r in pairs if r and not r.get("error"))

    def fig(key: str, caption: str) -> list[str]:
        return [f"![{caption}]({figs[key]})", ""] if key in figs else []

    lines = [
        "# Validation against published experiments", "",
        f"Written by `{command}` on {_dt.date.today().isoformat()} from the results in its "
        f"cache: {n_done} of {len(pairs)} experiments done with the current code and "
        f"parameters (settings `{settings.name}`, code key `{code_key[:12]}`). The command is "
        "resumable: run it again to run what is missing, or after a change of the numerics, "
        "which gives the experiments another key and runs them again. "
        "`python -m solver validate --only NAME` runs one experiment (shell patterns).", "",
        "One set of numerical parameters for every experiment: the SPH defaults, those of the "
        "armour runs (no `--sph` flag, nothing tuned per experiment). Only the spacing is "
        "chosen, once per family: Taylor rods at D0/"
        f"{settings.taylor_particles_across}, plates at {settings.plate_spacing_mm:g} mm. "
        "Quarter models. Wall times are the solver runs' own (a search: the sum of its runs), "
        f"with {os.environ.get('NUMBA_NUM_THREADS', 'the default number of')} numba "
        "thread(s) on a 2-core machine shared with other work.", "",
        _parameters_table(dataclasses.asdict(sph_parameters)), "",
        "## Summary", "",
        "| series | quantity | goal | experiments done | compared | goal met |",
        "|---|---|---:|---|---:|---:|", *summary_rows(pairs), "",
    ]
    for key, (_, _, material, title) in TAYLOR_SERIES.items():
        series = [(e, r) for e, r in pairs if e.series == key and not e.study]
        lines += [f"## Taylor impact: {title}", "",
                  f"Material `{material}` (the library's set of the same lot; its density, not "
                  "the shots'), a flat-ended rod onto the rigid push wall, run until at rest or "
                  "rebounding (`python -m solver taylor`). Lengths and diameters in mm; `-`: not "
                  "reported or not computed. The measures are those of the rod's main piece, its "
                  "largest connected piece (`main piece`: its share of the rod's particles), as "
                  "the experiments measure the recovered rod: debris thrown off a fractured foot "
                  "does not count (`solver/validation/taylor.py`).",
                  *(["", TAYLOR_SERIES_NOTES[key]] if key in TAYLOR_SERIES_NOTES else []),
                  "", taylor_table(series), "",
                  *fig(f"lf-{key}", f"Lf/L0 against V0, {title}")]
        for figure_key in sorted(k for k in figs if k.startswith(f"profiles-{key}-")):
            lines += fig(figure_key, f"final profiles, {title}")
        lines += ["Commands:", "", commands_list(series), ""]
    if study:
        lines += ["## Spacing study", "",
                  f"The shot `{study[0][0].name}` at D0/"
                  + ", D0/".join(f"{e.measured['d0_mm'] / e.spacing_mm:.0f}" for e, _ in study)
                  + ".", "", taylor_table([(e, record_of[e.name]) for e, _ in study]), "",
                  *fig("study", "spacing study"),
                  "Commands:", "", commands_list(study), ""]
    plates = [(e, r) for e, r in pairs if e.series == "v50"]
    if plates:
        lines += ["## Plate ballistic limits: 6061-T651 and the 20 mm FSP", "",
                  "The FSP (53.78 g, 19.9 mm, 4340H steel at Rc 29-31 by MIL-DTL-46593) is "
                  "modelled as a flat-ended cylinder of equal mass and diameter "
                  f"(`{plates[0][0].argv[plates[0][0].argv.index('--length-mm') + 1]}` mm long "
                  "at the library's density), material `Steel4340-JC1985` (the Rc 30 lot); "
                  f"the plate `{plates[0][0].argv[2].split(':')[0]}`, a square of "
                  f"{settings.plate_side_mm:g} mm side, clamped. Bisection on V0 from 0.5 to "
                  f"1.5 V50 to a final bracket of {100 * settings.v50_tol_fraction:g} % of V50 "
                  "(`python -m solver ballistic-limit`); V_bl is its midpoint.", "",
                  V50_HEADER, *(v50_row(e, r) for e, r in plates), "",
                  *fig("v50", "V_r against V0 around each ballistic limit"),
                  "Commands (each run a run file in `--out`):", "", commands_list(plates), ""]
    misses = missed_goals(pairs, study)
    taylor_missed = missed_goals([(e, r) for e, r in pairs if e.kind == "taylor"], study)
    lines += ["## Goals missed, and why", "",
              *(misses or ["None of the finished experiments misses its goal."]), "",
              *([TAYLOR_MISSES_NOTE, ""] if taylor_missed else [])]
    not_run = [e.name for e, r in pairs if r is None]
    if not_run:
        lines += ["## Not run yet", "", "Run `python -m solver validate` again for: "
                  + ", ".join(f"`{n}`" for n in not_run) + ".", ""]
    path.write_text("\n".join(lines))
    return path
