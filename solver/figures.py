"""The paper's analytical figures (15-21) and tables (4-7), regenerated with matplotlib.

Used by the notebooks and the results report; each function returns a ``matplotlib.figure.Figure``
(or plain arrays/dicts) and never shows or saves anything itself.
"""

from __future__ import annotations

import numpy as np

from solver import analytic, config
from solver.paper import TABLE_CASES, paper_table, table_speeds

#: impact speeds of the paper's tables 4-7, m/s
PAPER_V0 = table_speeds()
#: the ceramic/backing splits (mm) of figure 15: 3/7, 4/6 and 6/4 (figures 8-13 use the same)
FIGURE_CASES = ((3.0, 7.0), (4.0, 6.0), (6.0, 4.0))
_STYLE = {"florence": "-", "modified": "--", "florence-eq3": ":", "consistent": "-."}


def _speeds(n: int = 120) -> np.ndarray:
    return np.linspace(300.0, 900.0, n)


def comparison_table(number: int, models=analytic.PAPER_MODELS) -> dict[str, np.ndarray]:
    """Our values beside one of the paper's tables 4-7, with % differences.

    Returns columns ``v0``, ``paper_<col>`` for each of the paper's columns, ``ours_<model>``
    and ``diff_<model>_vs_<col>_pct`` = 100 (ours - paper)/paper.
    """
    if number not in TABLE_CASES:
        raise ValueError(f"comparison tables are {sorted(TABLE_CASES)}, not {number!r}")
    h1, h2 = TABLE_CASES[number]
    table = paper_table(number)
    quantity = "v_r" if number in (4, 5) else "e_abs"
    suffix = "" if quantity == "v_r" else "_j"
    out = {"v0": table["v0"]}
    for col in ("florence", "modified", "sph"):
        out[f"paper_{col}"] = table[f"{quantity}_{col}{suffix}"]
    target, projectile = analytic.paper_target(h1, h2), analytic.paper_projectile()
    for model in models:
        r = analytic.evaluate(model, target, projectile, table["v0"])
        ours = r.v_r if quantity == "v_r" else r.e_abs
        out[f"ours_{model}"] = ours
        for col in ("florence", "modified", "sph"):
            paper = out[f"paper_{col}"]
            out[f"diff_{model}_vs_{col}_pct"] = 100.0 * (ours - paper) / paper
    return out


def figure_cone_radius(cases=FIGURE_CASES, models=analytic.PAPER_MODELS):
    """Figure 15: cone radius against impact speed for several ceramic/backing splits."""
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    v = _speeds()
    projectile = analytic.paper_projectile()
    for h1, h2 in cases:
        target = analytic.paper_target(h1, h2)
        for model in models:
            a = analytic.cone_radius(model, target, projectile, v)
            ax.plot(v, a * 1e3, _STYLE.get(model, "-"), label=f"{model} {h1:g}/{h2:g} mm")
    ax.set_xlabel("impact velocity V0 (m/s)")
    ax.set_ylabel("ceramic cone radius a (mm)")
    ax.set_title("Cone radius (paper fig. 15)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    return fig


def _table_for(h1: float, h2: float, kind: str) -> dict[str, np.ndarray] | None:
    for number, case in TABLE_CASES.items():
        if case == (h1, h2) and (number in (4, 5)) == (kind == "v_r"):
            return paper_table(number)
    return None


def figure_recht_ipson(h1: float, h2: float, kind: str = "v_r", models=analytic.PAPER_MODELS,
                       extra_points: dict[str, tuple[np.ndarray, np.ndarray]] | None = None):
    """Figures 16-18 (``kind="v_r"``) or 19-21 (``kind="e_abs"``) for one target.

    The models' curves over V0 with the paper's table points where the paper has a table for this
    split; ``extra_points`` adds labelled (v0, value) point sets, e.g. our SPH results.
    """
    import matplotlib.pyplot as plt

    if kind not in ("v_r", "e_abs"):
        raise ValueError(f"kind must be 'v_r' or 'e_abs', got {kind!r}")
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    v = _speeds()
    target, projectile = analytic.paper_target(h1, h2), analytic.paper_projectile()
    for model in models:
        r = analytic.evaluate(model, target, projectile, v)
        ax.plot(v, r.v_r if kind == "v_r" else r.e_abs, _STYLE.get(model, "-"),
                label=f"{model} (ours)")
    table = _table_for(h1, h2, kind)
    if table is not None:
        suffix = "" if kind == "v_r" else "_j"
        for col, marker in (("florence", "o"), ("modified", "s"), ("sph", "^")):
            ax.plot(table["v0"], table[f"{kind}_{col}{suffix}"], marker, mfc="none",
                    label=f"paper {col}")
    for label, (x, y) in (extra_points or {}).items():
        ax.plot(x, y, "k*", ms=9, label=label)
    ax.set_xlabel("impact velocity V0 (m/s)")
    ax.set_ylabel("residual velocity V_r (m/s)" if kind == "v_r" else "absorbed energy (J)")
    which = "figs. 16-18" if kind == "v_r" else "figs. 19-21"
    ax.set_title(f"SiC {h1:g} mm / Al 6061-T651 {h2:g} mm (paper {which})")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    return fig


def figure_design_sweep(h1: float = config.PAPER_CERAMIC_MM, h2: float = config.PAPER_BACKING_MM,
                        v0: float = config.PAPER_V0, models=analytic.PAPER_MODELS):
    """V_bl against ceramic thickness at fixed total thickness and at fixed areal density."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(10, 4), sharey=True)
    target, projectile = analytic.paper_target(h1, h2), analytic.paper_projectile()
    for ax, constraint in zip(axes, ("thickness", "areal_density"), strict=True):
        s = analytic.design_sweep(target, projectile, constraint, v0, models=models)
        for model in models:
            ax.plot(s.h1 * 1e3, s.v_bl[model], _STYLE.get(model, "-"), label=model)
            h1_opt, _, v_opt = s.optimum[model]
            ax.plot([h1_opt * 1e3], [v_opt], "r*", ms=12)
            ax.annotate(f"optimum h1 = {h1_opt * 1e3:.2f} mm", (h1_opt * 1e3, v_opt),
                        textcoords="offset points", xytext=(-60, 8), fontsize=8)
        held = (f"h1 + h2 = {target.total_thickness * 1e3:g} mm" if constraint == "thickness"
                else f"areal density {target.areal_density:.1f} kg/m2")
        ax.set_title(f"fixed {held}")
        ax.set_xlabel("ceramic thickness h1 (mm)")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel(f"ballistic limit V_bl (m/s), theta at {v0:g} m/s")
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    return fig
