"""The ballistic limit by bisection on the impact speed, independent of how a run is executed.

:func:`find_ballistic_limit` is given a function ``run_at(v0) -> outcome`` (perforated or not,
the residual velocity V_r, and what identifies the run, e.g. its run file) and a speed bracket.
It checks both ends first (the lower end must not perforate, the upper end must), then halves
the bracket ``[v_below, v_above]`` (``v_below``: the fastest run that did not perforate,
``v_above``: the slowest that did) until its width is at most ``tol``. The ballistic limit is the
midpoint of the final bracket, ``v_bl = (v_below + v_above) / 2``, within ``tol / 2`` of any
limit of a monotonic response. The number of runs is two end checks plus
``ceil(log2((v_max - v_min) / tol))`` bisections (:func:`bisection_steps`).

Resuming: ``known`` outcomes (earlier runs, e.g. :func:`finished_outcomes` of the search's folder)
are used instead of running again wherever the search asks for a speed they hold (within
``match_tol``): bisection visits the same speeds again, so a restarted search repeats no finished
run. Outcomes at other speeds are not used (they would change the sequence of speeds).

Perforated means the projectile left the target's back face (:mod:`solver.results`: status
``"perforated"``); ``"stopped"`` (V_r = 0) and ``"rebound"`` (V_r < 0) are not perforated; an
``"unfinished"`` run cannot be classified and is refused (``python -m solver ballistic-limit``
first continues such a run to a later end time, :data:`solver.cli.ballistic.EXTEND_UP_TO`).

The result also holds the Recht-Ipson curve fitted through the search's runs
(:func:`solver.fitting.fit_recht_ipson`: the perforating runs carry the curve, the others enter
as V_r = 0 and bound V_bl from below); it needs three perforating runs for a free exponent
(two with ``p`` fixed), else the fit is None with the reason.

Examples
--------
>>> def run_at(v0):                       # a target with V_bl = 310 m/s, a = 1, p = 2
...     v_r = max(v0**2 - 310.0**2, 0.0) ** 0.5
...     return Outcome(v0, perforated=v_r > 0, v_r=v_r)
>>> res = find_ballistic_limit(run_at, 100.0, 500.0, tol=5.0)
>>> res.v_below < 310.0 < res.v_above, res.v_above - res.v_below <= 5.0, len(res.runs)
(True, True, 9)
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path

from solver.fitting import RechtIpsonFit, fit_recht_ipson

#: solver statuses (solver.results) and whether they mean perforated
STATUS_PERFORATED = {"perforated": True, "stopped": False, "rebound": False}
#: default tolerance (m/s) within which a known outcome counts as run at the requested speed
MATCH_TOL = 1e-6


@dataclass(frozen=True)
class Outcome:
    """One run of a ballistic-limit search.

    Attributes
    ----------
    v0 : float
        The impact speed it ran at (m/s).
    perforated : bool
        Whether the projectile perforated the target.
    v_r : float
        Residual velocity (m/s; 0 stopped, negative rebound, as in :mod:`solver.results`).
    run : str
        What identifies the run (its run file, a label); may be empty.
    status : str
        The solver's status where known (``perforated``, ``stopped``, ``rebound``).
    """

    v0: float
    perforated: bool
    v_r: float
    run: str = ""
    status: str = ""

    @classmethod
    def from_summary(cls, summary: Mapping, run: str = "") -> Outcome:
        """The outcome of a run summary, as stored in a finished run file.

        The summary's keys are those of ``python -m solver run --json``: ``v0``, ``v_r`` and
        ``status``.

        Raises
        ------
        ValueError
            No ``v0`` or ``status``, or a status that is neither perforated nor not (e.g.
            ``"unfinished"``: run it longer).
        """
        status = summary.get("status")
        if status not in STATUS_PERFORATED:
            raise ValueError(f"run {run or '?'}: status {status!r} says neither perforated nor "
                             f"not ({sorted(STATUS_PERFORATED)}); an unfinished run needs a "
                             "longer end time")
        if summary.get("v0") is None:
            raise ValueError(f"run {run or '?'}: the summary has no v0")
        v_r = summary.get("v_r")
        return cls(v0=float(summary["v0"]), perforated=STATUS_PERFORATED[status],
                   v_r=math.nan if v_r is None else float(v_r), run=str(run), status=status)

    def to_dict(self) -> dict:
        """The outcome as a plain dict."""
        return {"v0": self.v0, "perforated": self.perforated, "v_r": self.v_r, "run": self.run,
                "status": self.status}


def as_outcome(v0: float, value) -> Outcome:
    """An :class:`Outcome` from what a ``run_at`` returned for speed ``v0``.

    Parameters
    ----------
    v0 : float
        The speed asked for (m/s); used when ``value`` does not say where it ran.
    value : Outcome or mapping
        An Outcome; a mapping with ``perforated`` and ``v_r`` (optionally ``v0``, ``run`` or
        ``path``, ``status``); or a run summary with ``status`` and ``v_r``.
    """
    if isinstance(value, Outcome):
        return value
    if isinstance(value, Mapping):
        run = str(value.get("run", value.get("path", "")) or "")
        if "perforated" not in value:
            return Outcome.from_summary({"v0": v0, **value}, run=run)
        if not isinstance(value["perforated"], bool):
            raise ValueError(f"run at {v0:g} m/s: 'perforated' must be True or False, got "
                             f"{value['perforated']!r}")
        return Outcome(v0=float(value.get("v0", v0)), perforated=value["perforated"],
                       v_r=float(value["v_r"]), run=run, status=str(value.get("status", "")))
    raise TypeError(f"run_at({v0:g}) returned {type(value).__name__}; expected an Outcome or a "
                    "mapping with 'perforated' and 'v_r'")


def bisection_steps(v_min: float, v_max: float, tol: float) -> int:
    """Bisections that bring ``[v_min, v_max]`` to a width of at most ``tol``.

    ``ceil(log2((v_max - v_min) / tol))``, 0 if the bracket is already that narrow; a search
    makes this many runs plus the two end checks.
    """
    _check_bracket(v_min, v_max, tol)
    n, width = 0, float(v_max) - float(v_min)
    while width > tol:  # the search's own loop, so that rounding cannot make them differ
        width *= 0.5
        n += 1
    return n


def _check_bracket(v_min, v_max, tol):
    for name, value in (("v_min", v_min), ("v_max", v_max), ("tol", tol)):
        try:
            finite = math.isfinite(float(value))
        except (TypeError, ValueError):
            finite = False
        if not finite:
            raise ValueError(f"{name} must be a finite number (m/s), got {value!r}")
    if v_min <= 0:
        raise ValueError(f"v_min must be > 0 m/s, got {v_min!r}")
    if v_min >= v_max:
        raise ValueError(f"v_min must be below v_max, got v_min = {v_min!r}, v_max = {v_max!r} "
                         "m/s")
    if tol <= 0:
        raise ValueError(f"tol must be > 0 m/s, got {tol!r}")


def _describe(o: Outcome) -> str:
    status = f", {o.status}" if o.status else ""
    return f"V0 = {o.v0:g} m/s gives V_r = {o.v_r:.4g} m/s{status}"


def _clean(value):
    """JSON-ready: NaN and infinities as None, recursively."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: _clean(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_clean(v) for v in value]
    return value


@dataclass(frozen=True)
class BallisticLimit:
    """The result of :func:`find_ballistic_limit` (m/s).

    Attributes
    ----------
    v_bl : float
        The ballistic limit, midpoint of the final bracket.
    v_below, v_above : float
        The final bracket: the fastest run that did not perforate and the slowest that did.
    v_min, v_max, tol : float
        The search's bracket and tolerance.
    runs : tuple of Outcome
        The search's runs in the order it used them (both ends first).
    reused : tuple of bool
        For each run, whether it came from ``known`` instead of being run.
    fit : RechtIpsonFit or None
        The Recht-Ipson curve through the runs; None if it could not be fitted.
    fit_error : str
        Why there is no fit (empty when there is one).
    """

    v_bl: float
    v_below: float
    v_above: float
    v_min: float
    v_max: float
    tol: float
    runs: tuple[Outcome, ...]
    reused: tuple[bool, ...]
    fit: RechtIpsonFit | None = None
    fit_error: str = ""

    @property
    def n_new_runs(self) -> int:
        """Runs made by this search (not taken from ``known``)."""
        return sum(1 for r in self.reused if not r)

    @property
    def width(self) -> float:
        """Width of the final bracket, ``v_above - v_below``."""
        return self.v_above - self.v_below

    def to_dict(self) -> dict:
        """The result as JSON-ready values (NaN as None)."""
        fit = None
        if self.fit is not None:
            fit = {"a": self.fit.a, "p": self.fit.p, "v_bl": self.fit.v_bl, "rms": self.fit.rms,
                   "n": self.fit.n, "p_fixed": self.fit.p_fixed}
        return _clean({
            "v_bl": self.v_bl, "v_below": self.v_below, "v_above": self.v_above,
            "width": self.width, "v_min": self.v_min, "v_max": self.v_max, "tol": self.tol,
            "n_runs": len(self.runs), "n_new_runs": self.n_new_runs,
            "runs": [{**o.to_dict(), "reused": r} for o, r in zip(self.runs, self.reused,
                                                                  strict=True)],
            "recht_ipson": fit, "recht_ipson_error": self.fit_error or None,
        })

    def to_json(self, indent: int | None = 1) -> str:
        """The result as JSON text (:meth:`to_dict`)."""
        return json.dumps(self.to_dict(), indent=indent)

    def write_json(self, path: str | Path) -> Path:
        """Write :meth:`to_json` atomically (a temporary file beside it, then moved over)."""
        path = Path(path)
        tmp = path.with_name(f".{path.name}.tmp")
        tmp.write_text(self.to_json() + "\n")
        os.replace(tmp, path)
        return path


def find_ballistic_limit(
    run_at: Callable[[float], object],
    v_min: float,
    v_max: float,
    tol: float,
    known: Iterable[Outcome] | None = None,
    *,
    p: float | None = None,
    match_tol: float = MATCH_TOL,
    on_outcome: Callable[[Outcome], object] | None = None,
) -> BallisticLimit:
    """Bisection on the impact speed for the ballistic limit.

    Parameters
    ----------
    run_at : callable
        ``run_at(v0)`` runs the case at ``v0`` (m/s) and returns an :class:`Outcome` (or a
        mapping, see :func:`as_outcome`). Called only for speeds ``known`` does not hold.
    v_min, v_max : float
        The bracket (m/s): ``v_min`` must not perforate, ``v_max`` must.
    tol : float
        Largest width of the final bracket (m/s).
    known : iterable of Outcome or mapping, optional
        Earlier outcomes to reuse (resuming): Outcomes (e.g. :func:`finished_outcomes`) or
        mappings with ``v0`` (e.g. the ``runs`` of a saved :meth:`BallisticLimit.to_json`).
    p : float, optional
        Hold the Recht-Ipson exponent fixed in the fit (default: fitted).
    match_tol : float
        A known outcome within this distance of a requested speed (m/s) stands for it.
    on_outcome : callable, optional
        Called with every new outcome as soon as it is known (e.g. to log it).

    Returns
    -------
    BallisticLimit

    Raises
    ------
    ValueError
        A bad bracket or tolerance (before anything runs); both ends perforate, neither does, or
        only the lower one does (after the two end checks; the message gives their V_r).
    """
    _check_bracket(v_min, v_max, tol)
    pool = [o if isinstance(o, Outcome) else as_outcome(float(o["v0"]), o)
            for o in (known or ())]
    runs: list[Outcome] = []
    reused: list[bool] = []

    def outcome_at(v0: float) -> Outcome:
        for o in pool:
            if abs(o.v0 - v0) <= match_tol:
                runs.append(o)
                reused.append(True)
                return o
        o = as_outcome(v0, run_at(v0))
        runs.append(o)
        reused.append(False)
        pool.append(o)
        if on_outcome is not None:
            on_outcome(o)
        return o

    low, high = outcome_at(float(v_min)), outcome_at(float(v_max))
    if low.perforated and high.perforated:
        raise ValueError(f"both ends perforate ({_describe(low)}; {_describe(high)}): the "
                         "ballistic limit lies below v_min; lower v_min")
    if not low.perforated and not high.perforated:
        raise ValueError(f"neither end perforates ({_describe(low)}; {_describe(high)}): the "
                         "ballistic limit lies above v_max; raise v_max")
    if low.perforated:
        raise ValueError(f"the lower end perforates and the upper does not ({_describe(low)}; "
                         f"{_describe(high)}): no bracket of a monotonic response")
    below, above = low.v0, high.v0
    while above - below > tol:
        o = outcome_at(0.5 * (below + above))
        if not below < o.v0 < above:
            raise ValueError(f"the run asked for at {0.5 * (below + above):g} m/s ran at "
                             f"{o.v0:g} m/s, outside the bracket ({below:g}, {above:g}) m/s: "
                             "the runs' speed resolution is coarser than tol")
        if o.perforated:
            above = o.v0
        else:
            below = o.v0

    fit, fit_error = None, ""
    try:
        fit = fit_recht_ipson([o.v0 for o in runs], [o.v_r if o.perforated else 0.0
                                                     for o in runs], p=p)
    except ValueError as exc:
        fit_error = str(exc)
    return BallisticLimit(v_bl=0.5 * (below + above), v_below=below, v_above=above,
                          v_min=float(v_min), v_max=float(v_max), tol=float(tol),
                          runs=tuple(runs), reused=tuple(reused), fit=fit, fit_error=fit_error)


def finished_outcomes(folder: str | Path, pattern: str = "*.h5") -> list[Outcome]:
    """The outcomes of the finished runs in a folder, for resuming a search.

    A run counts when its run file says ``finished`` and holds a summary whose status is
    perforated, stopped or rebound (:func:`solver.sweep.finished_run_summary`, the sweep's own
    test of a finished case); running, killed, failed, unreadable and unfinished runs are left
    out (a search runs them again).

    Parameters
    ----------
    folder : path
        The folder of the search's run files (missing: no outcomes).
    pattern : str
        Glob of the run files in it.

    Returns
    -------
    list of Outcome
        Sorted by V0; ``run`` is the run file's path.
    """
    from solver.sweep import finished_run_summary

    folder = Path(folder)
    if not folder.is_dir():
        return []
    out = []
    for path in sorted(folder.glob(pattern)):
        summary = finished_run_summary(path)
        if summary is None or summary.get("status") not in STATUS_PERFORATED:
            continue
        if summary.get("v0") is None:
            continue
        out.append(Outcome.from_summary(summary, run=str(path)))
    return sorted(out, key=lambda o: o.v0)
