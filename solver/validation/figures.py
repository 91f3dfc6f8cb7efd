"""The validation report's figures (matplotlib): rod profiles, Lf/L0 against V0, V_r around V50.

Each function takes experiments with their stored results (:mod:`solver.validation.execute`;
edge units, mm and m/s) and returns a ``matplotlib.figure.Figure``; nothing is shown or saved
here (:mod:`solver.validation.report` saves them). ``items`` are ``(experiment, result)`` pairs;
a pair without a result is left out of the plot.
"""

from __future__ import annotations

import math

import numpy as np

#: figure width (inches) and the height of one row of panels
WIDTH_IN = 7.5
ROW_IN = 2.6
#: panels per row of a profile figure
PROFILE_COLUMNS = 5


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _finite(value) -> bool:
    return value is not None and math.isfinite(float(value))


def draw_profile(ax, experiment, result, label: str | None = None, color: str = "C0",
                 measured: bool = True) -> None:
    """A rod's computed outline (+-radius against height) over the measurement.

    The initial rod in grey, the measured final length dashed, the footprint D_m and W as
    crosses where reported.
    """
    m = experiment.measured
    prof = result.get("profile") or {}
    z, r = np.asarray(prof.get("z_mm", []), float), np.asarray(prof.get("radius_mm", []), float)
    if z.size:
        top = result.get("final_length_mm") or z[-1]
        z = np.concatenate([[0.0], z, [top]])  # the face on the anvil, the rod's top plane
        r = np.concatenate([[r[0]], r, [r[-1]]])
        ax.plot(np.concatenate([-r[::-1], r]), np.concatenate([z[::-1], z]), color=color,
                lw=1.2, label=label)
    if not measured:
        return
    half_d0, l0 = 0.5 * m["d0_mm"], m["l0_mm"]
    ax.plot([-half_d0, -half_d0, half_d0, half_d0], [0, l0, l0, 0], color="0.75", lw=0.8)
    ax.axhline(m["lf_mm"], color="k", ls="--", lw=0.8)
    if _finite(m.get("dm_mm")):
        ax.plot([-0.5 * m["dm_mm"], 0.5 * m["dm_mm"]], [0, 0], "kx", ms=6)
    if _finite(m.get("w_mm")):
        h = 0.2 * l0
        ax.plot([-0.5 * m["w_mm"], 0.5 * m["w_mm"]], [h, h], "k+", ms=7)


def figure_profiles(items, title: str):
    """One panel per shot: its computed final profile over the measured L_f, D_m, W."""
    plt = _pyplot()
    items = [(e, r) for e, r in items if r]
    n = max(1, len(items))
    cols = min(PROFILE_COLUMNS, n)
    rows = math.ceil(n / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(WIDTH_IN, ROW_IN * rows + 0.6), squeeze=False)
    for ax in axes.flat[len(items):]:
        ax.set_visible(False)
    for ax, (e, r) in zip(axes.flat, items, strict=False):
        draw_profile(ax, e, r)
        ax.set_title(f"L0 {e.measured['l0_mm']:g} mm, {e.measured['v0']:g} m/s", fontsize=8)
        ax.set_aspect("equal")
        ax.tick_params(labelsize=7)
    for ax in axes[:, 0]:
        ax.set_ylabel("height (mm)", fontsize=8)
    for ax in axes[-1, :]:
        ax.set_xlabel("radius (mm)", fontsize=8)
    fig.suptitle(f"{title}\ncomputed profile (blue); measured L_f (dashed), D_m (x), W (+); "
                 "initial rod (grey)", fontsize=8)
    fig.tight_layout()
    return fig


def figure_length_ratio(items, title: str):
    """L_f/L0 against V0 for one series: measured (open) and computed (filled), per L0."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6.0, 4.0))
    lengths = sorted({e.measured["l0_mm"] for e, _ in items})
    for i, l0 in enumerate(lengths):
        group = sorted([(e, r) for e, r in items if e.measured["l0_mm"] == l0],
                       key=lambda p: p[0].measured["v0"])
        v = [e.measured["v0"] for e, _ in group]
        ax.plot(v, [e.measured["lf_mm"] / l0 for e, _ in group], "o", mfc="none",
                color=f"C{i}", label=f"measured, L0 {l0:g} mm")
        done = [(e, r) for e, r in group if r and _finite(r.get("final_length_mm"))]
        ax.plot([e.measured["v0"] for e, _ in done],
                [r["final_length_mm"] / l0 for _, r in done], "s-", color=f"C{i}", ms=4,
                label=f"computed, L0 {l0:g} mm")
    ax.set_xlabel("V0 (m/s)")
    ax.set_ylabel("L_f / L0")
    ax.set_title(title, fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    return fig


def figure_spacing_study(points):
    """The spacing study: the profiles at each spacing, and L_f's and D_m's % differences.

    Left, the profiles over the measurement; right, the differences against the spacing.
    """
    from solver.validation.scoring import taylor_comparisons
    from solver.validation.suite import GOALS_PCT

    plt = _pyplot()
    fig, (ax0, ax1) = plt.subplots(1, 2, figsize=(WIDTH_IN, 3.8))
    done = [(e, r) for e, r in points if r]
    for i, (e, r) in enumerate(done):
        draw_profile(ax0, e, r, label=f"dx {e.spacing_mm:.3g} mm", color=f"C{i}",
                     measured=(i == 0))
    ax0.set_aspect("equal")
    ax0.set_xlabel("radius (mm)")
    ax0.set_ylabel("height (mm)")
    ax0.legend(fontsize=7)
    if done:
        dx = [e.spacing_mm for e, _ in done]
        for q, marker in (("lf", "o-"), ("dm", "s-")):
            diffs = [next(c for c in taylor_comparisons(e, r) if c.quantity == q).diff_pct
                     for e, r in done]
            ax1.plot(dx, diffs, marker, label=f"{q.upper()} difference (%)")
        lf, dm = GOALS_PCT["lf"], GOALS_PCT["dm"]
        ax1.axhspan(-lf, lf, color="C0", alpha=0.1, label=f"L_f goal +-{lf:g} %")
        ax1.axhline(dm, color="C1", ls=":", lw=0.8, label=f"D_m goal +-{dm:g} %")
        ax1.axhline(-dm, color="C1", ls=":", lw=0.8)
        ax1.invert_xaxis()
        ax1.set_title(done[0][0].name.rsplit("-d", 1)[0], fontsize=8)
    ax1.axhline(0, color="k", lw=0.6)
    ax1.set_xlabel("spacing dx (mm)")
    ax1.set_ylabel("computed - measured (%)")
    ax1.grid(alpha=0.3)
    ax1.legend(fontsize=7)
    fig.tight_layout()
    return fig


def figure_residual_velocity(items):
    """One panel per plate: the search's runs' V_r against V0 around the limit.

    V_r is 0 for a stopped and negative for a rebounding projectile; beside them the published
    V50 with its 15 % band, the computed limit and the Recht-Ipson fit.
    """
    from solver.fitting import recht_ipson
    from solver.validation.suite import GOALS_PCT

    plt = _pyplot()
    n = max(1, len(items))
    fig, axes = plt.subplots(1, n, figsize=(WIDTH_IN, 3.4), squeeze=False)
    for ax, (e, r) in zip(axes.flat, items, strict=False):
        v50 = e.measured["v50"]
        goal = GOALS_PCT["v50"] / 100.0
        ax.axvspan((1 - goal) * v50, (1 + goal) * v50, color="0.85",
                   label=f"V50 +-{GOALS_PCT['v50']:g} %")
        ax.axvline(v50, color="k", lw=1.0, label=f"V50 measured {v50:g}")
        runs = (r or {}).get("runs") or []
        for perforated, style, text in ((True, "o", "perforated"),
                                        (False, "x", "not perforated")):
            pts = [(x["v0"], x["v_r"]) for x in runs if bool(x["perforated"]) == perforated
                   and x.get("v_r") is not None]
            if pts:
                ax.plot(*zip(*pts, strict=True), style, color="C0", label=text)
        if r and _finite(r.get("v_bl")):
            ax.axvline(r["v_bl"], color="C3", ls="--", label=f"V_bl computed {r['v_bl']:.0f}")
        fit = (r or {}).get("recht_ipson")
        if fit:
            v = np.linspace(fit["v_bl"], max(x["v0"] for x in runs), 100)
            ax.plot(v, recht_ipson(v, fit["a"], fit["p"], fit["v_bl"]), color="C2", lw=0.8,
                    label="Recht-Ipson fit")
        ax.set_title(f"{e.measured['thickness_mm']:g} mm plate", fontsize=9)
        ax.set_xlabel("V0 (m/s)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=6)
    axes[0, 0].set_ylabel("V_r (m/s)")
    fig.tight_layout()
    return fig
