"""The results report: a sweep's summary beside the paper and both models, as Markdown + PNG.

:func:`write_report` reads a sweep directory's ``summary.csv`` (and its ``sweep.json``, for the
commands that made it) or a summary CSV on its own (e.g. the committed ``docs/data/`` one), and
optionally a convergence table (``python -m solver convergence``), and writes ``docs/results.md``
with:

- how the data were made (the exact commands), the resolution and the wall times;
- per ceramic/backing split and spacing, the residual velocity (the paper's tables 4-5) and the
  absorbed energy (tables 6-7) of our SPH beside the paper's SPH and both analytical models, with
  difference columns and their max and mean absolute values;
- the measured cone radius beside both models';
- our SPH and the paper's SPH beside the momentum bound on V_r (and on the absorbed energy);
- Recht-Ipson curves fitted to our SPH points (:mod:`solver.fitting`);
- the resolution study (the paper's table 3), if given;
- the figures, as PNG files in ``docs/figures/``.

Everything is recomputed from the CSVs: ``python -m solver report SWEEP`` regenerates it all.
"""

from __future__ import annotations

import datetime as _dt
import math
import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from solver import sweep
from solver.fitting import RechtIpsonFit, fit_recht_ipson

#: statuses that carry a residual velocity (the others are excluded from every comparison)
VALID_STATUSES = ("perforated", "stopped", "rebound")


def load_summary(source: str | Path) -> tuple[list[dict], dict, Path]:
    """Rows, manifest and CSV path of a sweep directory or of a summary CSV file.

    The manifest (how the sweep was made) is ``NAME.json`` beside ``NAME.csv`` (a committed
    copy such as ``docs/data/sweep_summary.csv`` + ``sweep_summary.json``), else the folder's
    ``sweep.json``.
    """
    source = Path(source)
    path = source / sweep.SUMMARY_NAME if source.is_dir() else source
    if not path.is_file():
        raise ValueError(f"no sweep summary at {path}")
    manifest = sweep.read_manifest_for(path)
    rows = sweep.read_summary(path)
    if not rows:
        raise ValueError(f"{path} holds no rows")
    missing = [c for c in ("case", "h1_mm", "h2_mm", "v0", "spacing_mm", "v_r", "status")
               if c not in rows[0]]
    if missing:
        raise ValueError(f"{path} is not a sweep summary: no column(s) {', '.join(missing)}")
    return rows, manifest, path


@dataclass(frozen=True)
class Group:
    """The rows of one ceramic/backing split at one spacing, sorted by V0."""

    h1_mm: float
    h2_mm: float
    spacing_mm: float
    rows: tuple[dict, ...]

    @property
    def label(self) -> str:
        """``3/7 mm, dx 1 mm``."""
        return f"{self.h1_mm:g}/{self.h2_mm:g} mm, dx {self.spacing_mm:g} mm"

    @property
    def slug(self) -> str:
        """A file-name part: ``h3-7_dx1``."""
        return f"h{self.h1_mm:g}-{self.h2_mm:g}_dx{self.spacing_mm:g}"

    def column(self, name: str) -> np.ndarray:
        """One column as a float array (NaN where empty)."""
        return np.array([_num(r.get(name)) for r in self.rows], dtype=float)

    def valid(self) -> np.ndarray:
        """Rows whose run gave a residual velocity."""
        return np.array([r["status"] in VALID_STATUSES for r in self.rows], dtype=bool)

    def compared_v_r(self) -> np.ndarray:
        """Our V_r as compared with the paper and the models.

        NaN for rows without one; a rebound (negative V_r) counts as 0, not perforated, as the
        models and the paper's tables count it.
        """
        return np.where(self.valid(), np.clip(self.column("v_r"), 0.0, None), np.nan)


def _num(value) -> float:
    try:
        return float(value)
    except (TypeError, ValueError):
        return math.nan


def group_rows(rows: Sequence[dict]) -> list[Group]:
    """Rows grouped by (h1, h2, spacing), groups ordered by h1 then spacing (coarse first)."""
    keys: dict[tuple, list[dict]] = {}
    for r in rows:
        keys.setdefault((r["h1_mm"], r["h2_mm"], r["spacing_mm"]), []).append(r)
    return [Group(h1, h2, dx, tuple(sorted(keys[(h1, h2, dx)], key=lambda r: r["v0"])))
            for h1, h2, dx in sorted(keys, key=lambda k: (k[0], k[1], -k[2]))]


def diff_stats(ours, reference) -> tuple[float, float, int]:
    """Max and mean of ``|ours - reference|`` over the points where both are finite, and n."""
    d = np.abs(np.asarray(ours, dtype=float) - np.asarray(reference, dtype=float))
    d = d[np.isfinite(d)]
    if d.size == 0:
        return math.nan, math.nan, 0
    return float(d.max()), float(d.mean()), int(d.size)


def group_fit(group: Group, p: float | None = None) -> RechtIpsonFit | None:
    """The Recht-Ipson fit to a group's valid SPH points; None if they cannot determine one."""
    ok = group.valid()
    try:
        return fit_recht_ipson(group.column("v0")[ok], group.column("v_r")[ok], p=p)
    except ValueError:
        return None


# --- Markdown ------------------------------------------------------------------------------------


def _f(value, spec: str = ".1f") -> str:
    value = _num(value)
    return "-" if not math.isfinite(value) else format(value, spec)


def markdown_table(headers: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    """A GitHub-flavoured Markdown table (numbers right-aligned)."""
    lines = ["| " + " | ".join(headers) + " |", "|" + "|".join("---:" for _ in headers) + "|"]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(lines)


def _stats_line(name: str, ours, ref, unit: str) -> str:
    mx, mean, n = diff_stats(ours, ref)
    if n == 0:
        return f"- vs {name}: no common points"
    rel = np.abs((np.asarray(ours, float) - np.asarray(ref, float)) / np.asarray(ref, float))
    rel = rel[np.isfinite(rel)]
    return (f"- vs {name} ({n} points): max |diff| {mx:.1f} {unit} ({100 * rel.max():.1f} %), "
            f"mean |diff| {mean:.1f} {unit} ({100 * rel.mean():.1f} %)")


def velocity_section(group: Group) -> str:
    """The residual-velocity table of one group (the paper's table 4 or 5) with its statistics."""
    ours = group.compared_v_r()
    signed = np.where(group.valid(), group.column("v_r"), np.nan)
    paper = group.column("v_r_sph_paper")
    flo, mod = group.column("v_r_florence"), group.column("v_r_modified")
    rows = []
    for i, r in enumerate(group.rows):
        rows.append([_f(r["v0"], ".0f"), _f(signed[i]), r["status"], _f(paper[i]),
                     _f(ours[i] - paper[i], "+.1f"), _f(flo[i]), _f(ours[i] - flo[i], "+.1f"),
                     _f(mod[i]), _f(ours[i] - mod[i], "+.1f")])
    table = markdown_table(["V0 (m/s)", "our SPH V_r", "status", "paper SPH", "ours - paper",
                            "Florence", "ours - Flor.", "modified", "ours - mod."], rows)
    stats = [_stats_line("the paper's SPH", ours, paper, "m/s"),
             _stats_line("Florence's model", ours, flo, "m/s"),
             _stats_line("the modified model", ours, mod, "m/s")]
    return table + "\n\n" + "\n".join(stats)


def energy_section(group: Group) -> str:
    """The absorbed-energy table of one group (the paper's table 6 or 7) with its statistics."""
    ok = group.valid()
    ours = np.where(ok, group.column("e_abs_j"), np.nan)
    paper = group.column("e_abs_sph_paper_j")
    flo, mod = group.column("e_abs_florence_j"), group.column("e_abs_modified_j")
    rows = [[_f(r["v0"], ".0f"), _f(ours[i]), _f(paper[i]), _f(ours[i] - paper[i], "+.1f"),
             _f(flo[i]), _f(mod[i])] for i, r in enumerate(group.rows)]
    table = markdown_table(["V0 (m/s)", "our SPH E_abs (J)", "paper SPH", "ours - paper",
                            "Florence", "modified"], rows)
    stats = [_stats_line("the paper's SPH", ours, paper, "J"),
             _stats_line("Florence's model", ours, flo, "J")]
    return table + "\n\n" + "\n".join(stats)


def cone_section(group: Group) -> str:
    """Measured cone radius beside both models' (mm)."""
    rows = [[_f(r["v0"], ".0f"), _f(r.get("cone_radius_mm"), ".2f"),
             _f(r.get("cone_radius_florence_mm"), ".2f"),
             _f(r.get("cone_radius_modified_mm"), ".2f")] for r in group.rows]
    return markdown_table(["V0 (m/s)", "our SPH (mm)", "Florence eq. 4 (mm)", "modified (mm)"],
                          rows)


def fit_section(groups: Sequence[Group]) -> str:
    """Recht-Ipson fits (free p, and p = 2) to each group's SPH points."""
    rows = []
    for g in groups:
        for p in (None, 2.0):
            fit = group_fit(g, p)
            if fit is None:
                rows.append([g.label, "free" if p is None else "2 (fixed)", "-", "-", "-", "-",
                             "-"])
                continue
            vbl_model = g.column("v_bl_florence")
            rows.append([g.label, f"{fit.p:.2f}" if p is None else "2 (fixed)", f"{fit.a:.3f}",
                         f"{fit.v_bl:.0f}", f"{fit.rms:.1f}", str(fit.n),
                         f"{np.nanmin(vbl_model):.0f}-{np.nanmax(vbl_model):.0f}"])
    return markdown_table(["split", "p", "a", "V_bl (m/s)", "rms (m/s)", "points",
                           "Florence V_bl (m/s)"], rows)


def momentum_section(groups: Sequence[Group]) -> str:
    """Our SPH and the paper's SPH beside the momentum bound on V_r, as Markdown.

    The bound ``V0 M_p / (M_p + m_plug)`` (:func:`solver.results.momentum_bound_curves`, the
    paper's projectile and layer densities) for a plug of the projectile's radius through the
    whole stack and through the backing alone; a V_r above the stack bound needs plug mass that
    has vanished. The same bound on the absorbed energy: the projectile loses at least
    ``M_p V0^2 / 2 (1 - (M_p / (M_p + m_plug))^2)``, the plug's share of a perfectly inelastic
    collision.
    """
    from solver.analytic import paper_projectile, paper_target
    from solver.results import momentum_bound_curves

    projectile = paper_projectile()
    rows, counts = [], {"paper": [0, 0, 0.0], "ours": [0, 0, 0.0]}
    ratios: dict[str, list[float]] = {"paper": [], "ours": []}
    for g in groups:
        v0 = g.column("v0")
        bounds = momentum_bound_curves(paper_target(g.h1_mm, g.h2_mm), projectile, v0)
        stack, backing = bounds["stack_plug"], bounds["backing_plug"]
        e_min = 0.5 * projectile.mass * (v0**2 - stack**2)
        paper_v_r, paper_e, our_v_r, our_e = (g.column("v_r_sph_paper"),
                                              g.column("e_abs_sph_paper_j"), g.column("v_r"),
                                              g.column("e_abs_j"))
        for name, v_r, e_abs in (("paper", paper_v_r, paper_e),
                                 ("ours", g.compared_v_r(), our_e)):
            ok = np.isfinite(v_r)
            over = v_r[ok] - stack[ok]
            counts[name][0] += int(np.sum(over > 0))
            counts[name][1] += int(ok.sum())
            counts[name][2] = max(counts[name][2], float(over.max(initial=0.0)))
            ratios[name].extend((e_abs / e_min)[ok & (v_r > 0) & np.isfinite(e_abs)])
        for i in range(len(v0)):
            rows.append([f"{g.h1_mm:g}/{g.h2_mm:g}", _f(v0[i], ".0f"), _f(stack[i]),
                         _f(backing[i]), _f(paper_v_r[i]), _f(our_v_r[i]), _f(e_min[i], ".0f"),
                         _f(paper_e[i], ".0f"), _f(our_e[i], ".0f")])
    table = markdown_table(
        ["h1/h2 (mm)", "V0 (m/s)", "bound, SiC+Al plug", "bound, Al plug", "paper SPH V_r",
         "our V_r", "E_abs at least (J)", "paper E_abs (J)", "our E_abs (J)"], rows)
    paper_n, paper_of, paper_max = counts["paper"]
    ours_n, ours_of, ours_max = counts["ours"]
    return (
        "A flat-nosed projectile that punches a plug out of a clamped target pushes the plug at "
        "least as fast as itself, so momentum bounds its residual velocity, "
        "`V_r <= V0 M_p / (M_p + m_plug)`, with `m_plug` the target material in the "
        "projectile's footprint (`solver.results`), and with it the absorbed energy from below "
        f"(M_p = {projectile.mass * 1e3:.2f} g). The paper's SPH V_r lies above the bound of the "
        f"SiC+Al plug at {paper_n} of its {paper_of} speeds (by up to {paper_max:.1f} m/s), and so "
        "at those speeds its absorbed energies lie below the least the plug's momentum takes: "
        "its projectile passes "
        "as if the plug's mass had gone, which element deletion does. Our SPH: "
        f"{ours_n} of {ours_of} points above the bound"
        + (f" (by up to {ours_max:.1f} m/s)" if ours_n else "")
        + ". The bound covers only part of the distance between our V_r and the paper's "
        f"(the paper's excess over it is at most {paper_max:.1f} m/s); the rest is energy our "
        "target takes beyond the plug's share: over the perforating points the absorbed energy "
        f"is {_span(ratios['ours'])} times that least value in our SPH and "
        f"{_span(ratios['paper'])} times it in the paper's.\n\n" + table)


def _span(values) -> str:
    """``a-b`` of finite values (2 decimals), '-' when there are none."""
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    return "-" if v.size == 0 else f"{v.min():.2f}-{v.max():.2f}"


def convergence_section(table: list[dict]) -> str:
    """The resolution study (paper table 3) as Markdown."""
    from solver.paper import paper_table

    rows = [[_f(r["spacing_mm"], "g"), _f(r["particles"], ".0f"),
             _f(r["peak_von_mises_backing_mpa"]), _f(r["vm_change_pct"], "+.1f"),
             _f(r["v_r"]), _f(r["v_r_change_pct"], "+.1f"), r["status"], _f(r["wall_s"])]
            for r in table]
    head = (f"SiC {table[0]['h1_mm']:g} mm / Al 6061-T651 {table[0]['h2_mm']:g} mm at "
            f"{table[0]['v0']:g} m/s:\n\n") if table and "h1_mm" in table[0] else ""
    ours = head + markdown_table(["spacing (mm)", "particles", "peak von Mises, backing (MPa)",
                           "change (%)", "V_r (m/s)", "change (%)", "status", "wall (s)"], rows)
    t3 = paper_table(3)
    paper = markdown_table(["critical-zone element (mm)", "peak von Mises (MPa)"],
                           [[f"{c:g}", f"{s:.1f}"] for c, s in
                            zip(t3["critical_mm"], t3["peak_von_mises_mpa"], strict=True)])
    return (ours + "\n\nThe paper's table 3 (ABAQUS SPH; the non-critical zone and the projectile "
            "kept at 3 and 1.5 mm):\n\n" + paper)


# --- figures -----------------------------------------------------------------------------------


def figure_group(group: Group, kind: str = "v_r"):
    """V_r (or E_abs) against V0: our SPH points, the paper, both models and our Recht-Ipson fit."""
    from solver.figures import figure_recht_ipson

    ok = group.valid()
    column = "v_r" if kind == "v_r" else "e_abs_j"
    label = f"our SPH (dx {group.spacing_mm:g} mm)"
    fig = figure_recht_ipson(group.h1_mm, group.h2_mm, kind,
                             extra_points={label: (group.column("v0")[ok],
                                                   group.column(column)[ok])})
    fit = group_fit(group) if kind == "v_r" else None
    if fit is not None:
        ax = fig.axes[0]
        v = np.linspace(min(300.0, fit.v_bl), 900.0, 300)
        ax.plot(v, fit(v), "k:", lw=1.2,
                label=f"Recht-Ipson fit: a={fit.a:.2f}, p={fit.p:.2f}, V_bl={fit.v_bl:.0f}")
        ax.legend(fontsize=7)
    return fig


def figure_convergence(table: list[dict]):
    """Peak von Mises stress and V_r against spacing, with the paper's table 3."""
    import matplotlib.pyplot as plt

    from solver.paper import paper_table

    fig, (a1, a2) = plt.subplots(1, 2, figsize=(9, 3.6))
    dx = np.array([r["spacing_mm"] for r in table], float)
    a1.plot(dx, [r["peak_von_mises_backing_mpa"] for r in table], "ko-", label="our SPH")
    t3 = paper_table(3)
    a1.plot(t3["critical_mm"], t3["peak_von_mises_mpa"], "^", mfc="none",
            label="paper table 3 (critical zone)")
    a1.set_xlabel("particle spacing (mm)")
    a1.set_ylabel("peak von Mises stress, backing (MPa)")
    a2.plot(dx, [r["v_r"] for r in table], "ko-")
    a2.set_xlabel("particle spacing (mm)")
    a2.set_ylabel("residual velocity V_r (m/s)")
    for ax in (a1, a2):
        ax.invert_xaxis()
        ax.grid(alpha=0.3)
    a1.legend(fontsize=7)
    fig.tight_layout()
    return fig


# --- the whole report ----------------------------------------------------------------------------


def _commands(manifest: dict) -> list[str]:
    import shlex

    seen, out = set(), []
    for inv in manifest.get("invocations", []):
        text = shlex.join(inv.get("command", []))
        if text and text not in seen:
            seen.add(text)
            out.append(text)
    return out


def _shown(path: str | Path) -> str:
    """A path as the reader would type it: relative to the working folder when inside it."""
    path = Path(path)
    try:
        return path.resolve().relative_to(Path.cwd().resolve()).as_posix()
    except ValueError:
        return path.as_posix()


def _relative(path: Path, start: Path) -> str:
    return Path(os.path.relpath(path, start)).as_posix()


def write_report(source: str | Path, out: str | Path = "docs/results.md",
                 figures_dir: str | Path | None = None,
                 convergence: str | Path | None = None,
                 command: str | None = None, note: str | None = None) -> Path:
    """Write the results report and its figures.

    Parameters
    ----------
    source : path
        A sweep directory (with ``summary.csv`` and ``sweep.json``) or a summary CSV.
    out : path
        The Markdown file to write (its folder is made).
    figures_dir : path, optional
        Where the PNGs go (default ``figures/`` beside ``out``); linked relatively.
    convergence : path, optional
        A convergence table (``OUT/convergence.csv`` of ``python -m solver convergence``).
    command : str, optional
        The command that regenerates the report, quoted in it.
    note : str, optional
        A paragraph put under the title.

    Returns
    -------
    Path
        The Markdown file.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows, manifest, csv_path = load_summary(source)
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    figures_dir = Path(figures_dir) if figures_dir is not None else out.parent / "figures"
    figures_dir.mkdir(parents=True, exist_ok=True)
    groups = group_rows(rows)

    statuses: dict[str, int] = {}
    for r in rows:
        statuses[r["status"]] = statuses.get(r["status"], 0) + 1
    walls = np.array([_num(r.get("wall_s")) for r in rows])
    pwalls = np.array([_num(r.get("process_wall_s")) for r in rows])
    parts = np.array([_num(r.get("particles")) for r in rows])
    ranks = sorted({int(_num(r.get("ranks"))) for r in rows if math.isfinite(_num(r.get("ranks")))})

    md = ["# Results: our SPH beside the paper's SPH and both analytical models", ""]
    md.append(f"Generated {_dt.datetime.now(_dt.UTC).strftime('%Y-%m-%d %H:%M UTC')} from "
              f"`{_shown(csv_path)}` by `{command or 'python -m solver report ' + _shown(source)}`"
              ". Do not edit by hand: regenerate it.")
    if note:
        md += ["", note]
    md += ["", "## How the data were made", ""]
    cmds = _commands(manifest)
    if cmds:
        md.append("The sweep (each case `python -m solver run ... --json --out CASE.h5` in its "
                  "own process; re-running a command skips finished cases):")
        md += ["", "```", *cmds, "```", ""]
    else:
        md += ["No `sweep.json` beside the summary: the commands are not recorded.", ""]
    spacings = sorted({r["spacing_mm"] for r in rows})
    counts = ", ".join(f"{n} {s}" for s, n in sorted(statuses.items()))
    md.append(f"- Cases: {len(rows)} ({counts})")
    md.append(f"- Particle spacing: {', '.join(f'{s:g}' for s in spacings)} mm"
              f" (the paper's converged critical-zone element size: 0.6 mm)")
    if np.isfinite(parts).any():
        md.append(f"- Particles per case: {np.nanmin(parts):.0f} to {np.nanmax(parts):.0f}")
    if np.isfinite(walls).any():
        md.append(f"- Wall time of the solver loops: {np.nansum(walls):.0f} s in all, "
                  f"{np.nanmin(walls):.1f} to {np.nanmax(walls):.1f} s per case"
                  + (f"; whole processes {np.nansum(pwalls):.0f} s" if np.isfinite(pwalls).any()
                     else "")
                  + (f"; MPI ranks per case: {', '.join(map(str, ranks))}" if ranks else ""))
    md.append("- Analytical columns: `solver.analytic` with the paper's projectile (steel 4340, "
              "12.7 x 15 mm, 14.92 g) and materials; the modified model equals Florence's eq. (4) "
              "identically (see notebook 1), so their columns agree.")
    md.append("- Only runs that ended perforated, stopped or rebound enter the comparisons "
              "(`unfinished` and `failed` rows show '-'). The tables show our signed V_r "
              "(negative: a rebound, `solver.results`); the differences count a rebound as "
              "V_r = 0 (not perforated), as the models and the paper do.")

    overall = {"paper": ([], []), "florence": ([], [])}
    for g in groups:
        ours = g.compared_v_r()
        overall["paper"][0].extend(ours)
        overall["paper"][1].extend(g.column("v_r_sph_paper"))
        overall["florence"][0].extend(ours)
        overall["florence"][1].extend(g.column("v_r_florence"))
    md += ["", "## Summary of the residual-velocity differences", ""]
    md.append(_stats_line("the paper's SPH columns (tables 4-5)", *overall["paper"], "m/s"))
    md.append(_stats_line("Florence's model", *overall["florence"], "m/s"))

    for g in groups:
        md += ["", f"## SiC {g.h1_mm:g} mm / Al 6061-T651 {g.h2_mm:g} mm, spacing "
                   f"{g.spacing_mm:g} mm", ""]
        md += ["### Residual velocity (m/s; the paper's table 4 or 5)", "", velocity_section(g)]
        md += ["", "### Absorbed energy (J; the paper's table 6 or 7)", "", energy_section(g)]
        md += ["", "### Cone radius at the ceramic's back face", "", cone_section(g)]
        for kind in ("v_r", "e_abs"):
            fig = figure_group(g, kind)
            png = figures_dir / f"{kind}_{g.slug}.png"
            fig.savefig(png, dpi=110)
            plt.close(fig)
            what = "Residual velocity" if kind == "v_r" else "Absorbed energy"
            md += ["", f"![{what}, {g.label}]({_relative(png, out.parent)})"]

    md += ["", "## Where our SPH and the paper's differ: momentum", "", momentum_section(groups)]

    md += ["", "## Recht-Ipson fits to our SPH points", "",
           "`V_r = a (V0^p - V_bl^p)^(1/p)` above V_bl, 0 below (`solver.fitting`; stopped and "
           "rebounding runs count as V_r = 0). The last column is the range of Florence's "
           "ballistic limit eq. (20) over the group's speeds.", "", fit_section(groups)]

    if convergence is not None:
        from solver.cli.convergence import read_table

        table = read_table(convergence)
        md += ["", "## Resolution study (the paper's table 3)", "",
               f"From `{_shown(convergence)}`."]
        conv_cmds = _commands(sweep.read_manifest_for(convergence))
        if conv_cmds:
            md += ["", "```", *conv_cmds, "```"]
        md += ["", convergence_section(table)]
        fig = figure_convergence(table)
        png = figures_dir / "convergence.png"
        fig.savefig(png, dpi=110)
        plt.close(fig)
        md += ["", f"![Resolution study]({_relative(png, out.parent)})"]
    out.write_text("\n".join(md) + "\n")
    return out
