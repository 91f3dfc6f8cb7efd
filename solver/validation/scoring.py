"""Computed against measured: the % differences, the goals of issue 12, and why a goal is missed.

Pure functions of an experiment (:class:`solver.validation.suite.Experiment`) and its stored
result (the JSON of its command, :mod:`solver.validation.execute`), in edge units (mm, m/s).

The difference is ``100 (computed - measured) / measured``; a goal is met when its magnitude is
at most the goal (:data:`solver.validation.suite.GOALS_PCT`). Where a goal is missed,
:func:`miss_reason` says what the data show about why: the run never came to rest, the miss
lies within what the spacing can resolve, the spacing study's own change, the sign (softer or
stiffer than the experiment), or the search's error.

Examples
--------
>>> percent_difference(22.0, 20.0)
10.0
>>> c = Comparison("lf", "L_f (mm)", computed=23.1, measured=22.479, goal_pct=3.0)
>>> round(c.diff_pct, 2), c.meets
(2.76, True)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from solver.validation.suite import GOALS_PCT, SERIES_WITHOUT_FAILURE, Experiment

#: a footprint whose outermost particle lies beyond this many rod diameters is no mushroom but
#: particles spread along the anvil: the largest footprint of the shipped shots is 2.18 D0
#: (Wilkins & Guinan, 6061-T6 at 373 m/s: Dm 16.6 mm, D0 7.62 mm)
SPREAD_FOOTPRINT_D0 = 3.0


def percent_difference(computed, measured) -> float:
    """``100 (computed - measured) / measured``; NaN if either is missing or measured is 0."""
    try:
        c, m = float(computed), float(measured)
    except (TypeError, ValueError):
        return math.nan
    if not (math.isfinite(c) and math.isfinite(m)) or m == 0.0:
        return math.nan
    return 100.0 * (c - m) / m


@dataclass(frozen=True)
class Comparison:
    """One computed quantity beside its measurement.

    Attributes
    ----------
    quantity : str
        ``"lf"``, ``"dm"``, ``"w"`` or ``"v50"``.
    label : str
        Its name in the report, with the unit.
    computed, measured : float
        NaN where missing (not computed, or not reported).
    goal_pct : float
        The goal, NaN for a quantity without one (W).
    """

    quantity: str
    label: str
    computed: float
    measured: float
    goal_pct: float = math.nan

    @property
    def diff_pct(self) -> float:
        """The % difference (:func:`percent_difference`)."""
        return percent_difference(self.computed, self.measured)

    @property
    def meets(self) -> bool | None:
        """True or False against the goal; None without a goal or without both values."""
        d = self.diff_pct
        if math.isnan(self.goal_pct) or math.isnan(d):
            return None
        return abs(d) <= self.goal_pct


def _num(value) -> float:
    return math.nan if value is None else float(value)


def taylor_comparisons(experiment: Experiment, result: dict | None) -> list[Comparison]:
    """L_f and D_m (with their goals) and W (without) of a Taylor experiment."""
    result = result or {}
    m = experiment.measured
    return [
        Comparison("lf", "L_f (mm)", _num(result.get("final_length_mm")), _num(m["lf_mm"]),
                   GOALS_PCT["lf"]),
        Comparison("dm", "D_m (mm)", _num(result.get("mushroom_diameter_mm")),
                   _num(m["dm_mm"]), GOALS_PCT["dm"]),
        Comparison("w", "W (mm)", _num(result.get("w_mm")), _num(m["w_mm"])),
    ]


def v50_comparison(experiment: Experiment, result: dict | None) -> Comparison:
    """The computed ballistic limit beside the published V50."""
    return Comparison("v50", "V50 (m/s)", _num((result or {}).get("v_bl")),
                      _num(experiment.measured["v50"]), GOALS_PCT["v50"])


def finished_bracket(runs) -> tuple[float, float] | None:
    """The bracket (m/s) of a search's finished runs; None without one of each outcome.

    The slowest run that perforated, and the fastest below it that did not.
    """
    above = [r["v0"] for r in runs if r.get("perforated")]
    if not above:
        return None
    below = [r["v0"] for r in runs if not r.get("perforated") and r["v0"] < min(above)]
    return (max(below), min(above)) if below else None


def bracket_meets(bracket: tuple[float, float], measured: float, goal_pct: float) -> bool | None:
    """Whether a bracket of the limit lies within the goal of ``measured``.

    True: wholly within ``goal_pct``; False: wholly outside; None: across the goal's edge.
    """
    lo, hi = (percent_difference(v, measured) for v in bracket)
    if abs(lo) <= goal_pct and abs(hi) <= goal_pct:
        return True
    if hi < -goal_pct or lo > goal_pct:
        return False
    return None


def comparisons(experiment: Experiment, result: dict | None) -> list[Comparison]:
    """Every comparison of an experiment."""
    if experiment.kind == "taylor":
        return taylor_comparisons(experiment, result)
    return [v50_comparison(experiment, result)]


def resolution_pct(experiment: Experiment, comparison: Comparison) -> float:
    """What the spacing resolves of a quantity, in % of the measurement.

    A diameter is read within about one spacing (the outline of a layer, two sides of dx/2,
    :mod:`solver.validation.taylor`); a length within half a spacing (the rod's top plane is
    exact on a lattice, but its impact face lies within the wall's reach of dx/2); a ballistic
    limit within half the search's final bracket, which holds no spacing error.
    """
    m = comparison.measured
    if comparison.quantity in ("dm", "w"):
        return 100.0 * experiment.spacing_mm / m
    if comparison.quantity == "lf":
        return 100.0 * 0.5 * experiment.spacing_mm / m
    return math.nan


def study_change_pct(points: list[tuple[Experiment, dict | None]], quantity: str) -> float:
    """The spacing study's change of a quantity from its coarsest to its finest point (%).

    ``100 (finest - coarsest) / coarsest`` over the finished points; NaN with fewer than two.
    """
    key = {"lf": "final_length_mm", "dm": "mushroom_diameter_mm", "w": "w_mm"}[quantity]
    values = [(e.spacing_mm, _num(r.get(key))) for e, r in points if r]
    values = [v for v in values if math.isfinite(v[1])]
    if len(values) < 2:
        return math.nan
    values.sort(reverse=True)  # coarsest first
    return percent_difference(values[-1][1], values[0][1])


def _sign_phrase(comparison: Comparison) -> str:
    d = comparison.diff_pct
    if comparison.quantity == "lf":
        return ("the rod shortens more than in the experiment (a softer response)" if d < 0
                else "the rod shortens less than in the experiment (a stiffer response)")
    if comparison.quantity == "dm":
        return ("the footprint spreads more than in the experiment" if d > 0
                else "the footprint spreads less than in the experiment")
    if comparison.quantity == "v50":
        return ("the plate resists less than in the experiment" if d < 0
                else "the plate resists more than in the experiment")
    return ""


def spread_footprint(experiment: Experiment, result: dict | None) -> str:
    """A sentence if the rod's foot has spread along the anvil (:data:`SPREAD_FOOTPRINT_D0`)."""
    d_max = _num((result or {}).get("mushroom_diameter_max_mm"))
    d0 = experiment.measured.get("d0_mm", math.nan)
    if not (math.isfinite(d_max) and d_max > SPREAD_FOOTPRINT_D0 * d0):
        return ""
    across = (f"the layer on the anvil is {d_max:.0f} mm across ({d_max / d0:.1f} D0), spread "
              "along the frictionless wall, no mushroom")
    if experiment.series in SERIES_WITHOUT_FAILURE:
        return f"the rod's foot flowed apart without failing: {across}"
    return (f"the rod's foot came apart: {across} (failed material, docs/numerics_failure.md)")


def miss_reason(experiment: Experiment, comparison: Comparison, result: dict | None,
                study: list[tuple[Experiment, dict | None]] | None = None) -> str:
    """Why a comparison misses its goal, from what the data show (one or more sentences)."""
    parts = []
    result = result or {}
    if result.get("status") == "unfinished":
        parts.append("the run reached its end-time cap before the rod came to rest")
    spread = spread_footprint(experiment, result)
    if spread:
        parts.append(spread)
    res = resolution_pct(experiment, comparison)
    if math.isfinite(res) and abs(comparison.diff_pct) <= comparison.goal_pct + res:
        parts.append(f"the miss lies within what the spacing resolves (+-{res:.1f} % at "
                     f"{experiment.spacing_mm:.3g} mm): not decided at this spacing")
    if study and comparison.quantity in ("lf", "dm"):
        change = study_change_pct(study, comparison.quantity)
        finest = min(e.spacing_mm for e, r in study if r) if any(r for _, r in study) else None
        if math.isfinite(change) and finest is not None:
            converged = abs(change) <= 0.5 * comparison.goal_pct
            parts.append(f"the spacing study ({study[0][0].name.rsplit('-d', 1)[0]}, the only "
                         f"one) changes it by {change:+.1f} % from {study[0][0].spacing_mm:.3g} "
                         f"to {finest:.3g} mm ("
                         f"{'converged' if converged else 'not converged'} there)")
    if comparison.quantity == "v50":
        n_through = experiment.measured["thickness_mm"] / experiment.spacing_mm
        parts.append(f"{n_through:.1f} particles through the plate at {experiment.spacing_mm:g} "
                     "mm and no spacing study of the plates: not shown converged; the FSP's "
                     "chisel nose is modelled flat")
    phrase = _sign_phrase(comparison)
    if comparison.quantity == "lf":
        l0 = experiment.measured["l0_mm"]
        ours, theirs = l0 - comparison.computed, l0 - comparison.measured
        phrase += (f" (shortening L0 - L_f {ours:.2f} mm against {theirs:.2f} mm, "
                   f"{_pct_text(percent_difference(ours, theirs))})")
    if phrase:
        parts.insert(0, phrase)
    if comparison.quantity == "lf":
        strength = taylor_strength(result)
        if strength:
            parts.append(strength)
    return "; ".join(parts) + "."


def taylor_strength(result: dict | None) -> str:
    """Taylor's (1948) yield stress of the run beside the shot's, where both are known.

    The same estimator applied to the computed rod (its L_f and undeformed length X) and to the
    recovered one, so the estimator's own idealisation (a rigid-perfectly plastic rod) is common
    to both: the two numbers compare the dynamic strength the run delivers with the one the
    shot implies.
    """
    result = result or {}
    ours = _num(result.get("taylor_yield_mpa"))
    shot = result.get("measured") or {}
    theirs = _num(shot.get("taylor_yield_mpa"))
    if not (math.isfinite(ours) and math.isfinite(theirs)):
        return ""
    return (f"Taylor's (1948) yield stress of the run's L_f and X is {ours:.0f} MPa against "
            f"the shot's {theirs:.0f} MPa ({_pct_text(percent_difference(ours, theirs))}; "
            f"X {_num(result.get('undeformed_length_mm')):.2f} mm against "
            f"{_num(shot.get('xf_mm')):.2f} mm)")


def _pct_text(value: float) -> str:
    return "-" if not math.isfinite(value) else f"{value:+.0f} %"
