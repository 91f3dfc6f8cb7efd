"""Cone half-angle laws of the form of eq. (5), and the data file that holds a fitted one.

Eq. (5) of the paper [Fellows1999] is linear in the impact speed,
``theta = (V - 220)/780 * 34 deg + 34 deg``. Written as

    theta(V) = theta_ref + slope (V - v_ref)

it is :meth:`ConeLaw.eq5` (``theta_ref = 34 deg``, ``v_ref = 220 m/s``, ``slope = 34/780 deg
per m/s``). :mod:`solver.cone_calibration` fits ``theta_ref`` and ``slope`` to the cone radii
measured by SPH runs and writes them to a JSON file (:data:`DEFAULT_FILE`, made by ``python -m
solver calibrate-cone``); :func:`load_cone_law` reads it back for the ``sph-calibrated`` model of
:mod:`solver.analytic`.

A fitted line can fall below zero at low speed: the law is held at theta = 0 there (a cone no
wider than the projectile, ``a = a_p``), and a speed where it reaches 90 deg has no cone.

File keys (SI inside, degrees and m/s in the file): ``form`` (this law's text),
``theta_ref_deg``, ``v_ref_m_s``, ``slope_deg_per_m_s``, ``sources`` (a list of the runs fitted,
each with at least ``case``), and the fit's record (``from``, ``command``, ``rms_residual_mm``,
``n_points``, ``v0_range_m_s``).

Examples
--------
>>> law = ConeLaw.eq5()
>>> round(float(np.degrees(law.half_angle([675.0])[0])), 4)
53.8333
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np

#: the committed fit to the SPH sweep (``python -m solver calibrate-cone``)
DEFAULT_FILE = Path(__file__).resolve().parents[1] / "docs" / "data" / "cone_law_sph.json"

#: the law's text, written into the file
FORM = "theta(V0) = max(0, theta_ref + slope (V0 - v_ref)), the form of eq. (5)"

#: eq. (5) [Fellows1999]: 34 deg at 220 m/s, 34 deg more per 780 m/s
EQ5_THETA_REF_DEG = 34.0
EQ5_V_REF = 220.0
EQ5_V_SCALE = 780.0


class ConeLawError(ValueError):
    """A cone-law file that is missing, unreadable or malformed (the message says which)."""


@dataclass(frozen=True)
class ConeLaw:
    """A linear cone half-angle law, ``theta = max(0, theta_ref + slope (V - v_ref))``.

    Attributes
    ----------
    theta_ref : float
        Half-angle at ``v_ref`` (rad).
    slope : float
        d theta / d V (rad per m/s).
    v_ref : float
        Reference speed (m/s).
    sources : tuple of str
        The runs it was fitted to (case names); empty for eq. (5).
    origin : str
        Where it comes from (a file path, or "eq. (5)").
    """

    theta_ref: float
    slope: float
    v_ref: float = EQ5_V_REF
    sources: tuple[str, ...] = ()
    origin: str = ""

    @classmethod
    def eq5(cls) -> ConeLaw:
        """The paper's eq. (5)."""
        theta = math.radians(EQ5_THETA_REF_DEG)
        return cls(theta, theta / EQ5_V_SCALE, EQ5_V_REF, (), "eq. (5)")

    def raw_angle(self, v0) -> np.ndarray:
        """The line ``theta_ref + slope (V - v_ref)`` (rad), not held at zero."""
        return self.theta_ref + self.slope * (np.asarray(v0, dtype=float) - self.v_ref)

    def half_angle(self, v0) -> np.ndarray:
        """Cone half-angle theta (rad) at impact speeds ``v0`` (m/s).

        Raises
        ------
        ValueError
            Where the law reaches 90 deg: no cone exists.
        """
        v = np.atleast_1d(np.asarray(v0, dtype=float))
        theta = np.clip(self.raw_angle(v), 0.0, None)
        if np.any(theta >= 0.5 * math.pi):
            raise ValueError(
                f"the cone law ({self.origin or 'fitted'}) gives a half-angle >= 90 deg at "
                f"v0 = {v[theta >= 0.5 * math.pi].tolist()} m/s: no cone"
            )
        return theta

    def to_file_dict(self) -> dict:
        """The law's coefficients as the file's keys (degrees, m/s)."""
        return {"form": FORM, "theta_ref_deg": math.degrees(self.theta_ref),
                "v_ref_m_s": self.v_ref, "slope_deg_per_m_s": math.degrees(self.slope)}


def _number(data: dict, key: str, path: Path) -> float:
    value = data.get(key)
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ConeLawError(f"cone-law file {path}: {key!r} must be a finite number, "
                           f"got {value!r}")
    return float(value)


def load_cone_law(path: str | Path = DEFAULT_FILE) -> ConeLaw:
    """Read a fitted cone law (the file of ``python -m solver calibrate-cone``).

    The file is read again only when its size or modification time changes.

    Raises
    ------
    ConeLawError
        A missing or unreadable file, not JSON, or a missing or non-numeric coefficient, or no
        source runs named; the message names the file and the command that makes it.
    """
    path = Path(path)
    try:
        st = path.stat()
    except FileNotFoundError:
        raise ConeLawError(f"no cone-law file {path}; {_REMAKE}") from None
    except OSError as exc:
        raise ConeLawError(f"cone-law file {path} cannot be read: {exc}") from None
    return _load(str(path), st.st_mtime_ns, st.st_size)


_REMAKE = "make it with: python -m solver calibrate-cone --from SUMMARY.csv --out FILE"


@lru_cache(maxsize=16)
def _load(name: str, _mtime_ns: int, _size: int) -> ConeLaw:
    path, remake = Path(name), _REMAKE
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise ConeLawError(f"cone-law file {path} cannot be read: {exc}") from None
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise ConeLawError(f"cone-law file {path} is not JSON ({exc}); {remake}") from None
    if not isinstance(data, dict):
        raise ConeLawError(f"cone-law file {path} must hold a JSON object; {remake}")
    theta_ref = _number(data, "theta_ref_deg", path)
    slope = _number(data, "slope_deg_per_m_s", path)
    v_ref = _number(data, "v_ref_m_s", path)
    sources = data.get("sources")
    if not isinstance(sources, list) or not sources or not all(
            isinstance(s, dict) and s.get("case") for s in sources):
        raise ConeLawError(f"cone-law file {path}: 'sources' must list the runs fitted, each "
                           f"with its 'case'; {remake}")
    return ConeLaw(math.radians(theta_ref), math.radians(slope), v_ref,
                   tuple(str(s["case"]) for s in sources), str(path))
