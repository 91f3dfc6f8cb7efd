"""Material choices of the analytical view, taken from :mod:`solver.materials` when present.

The analytical models need a ceramic's density and a backing metal's density, ultimate tensile
strength and failure strain. When the materials library is importable, its ceramics and the
metals with a finite UTS and elongation are offered by name (a metal given for the SPH solver
alone, with NaN there, is left out); otherwise (or for a name it lacks) the paper's two target
materials from :func:`solver.analytic.paper_target` are the only choice, so the view works
either way.
"""

from __future__ import annotations

import math
from functools import lru_cache

#: names used when the materials library is absent: the paper's tables 1-2
PAPER_CERAMIC = "SiC (paper)"
PAPER_BACKING = "Al 6061-T651 (paper)"

#: steel 4340 density (kg/m^3), the paper's table 2; sizes the projectile in the sketch
STEEL_4340_DENSITY = 7850.0


@lru_cache(maxsize=1)
def _library():
    try:
        from solver.materials import get_material, material_names
    except ImportError:
        return None
    try:
        names = list(material_names())
    except Exception:
        return None
    return get_material, names


@lru_cache(maxsize=1)
def _paper_layers() -> tuple[dict, dict]:
    from solver.analytic import paper_target

    t = paper_target(h1_mm=3.0, h2_mm=7.0)
    ceramic = {"density": float(t.ceramic.density), "source": "paper table 1 (SiC)"}
    backing = {
        "density": float(t.backing.density),
        "uts": float(t.backing.uts),
        "failure_strain": float(t.backing.failure_strain),
        "source": "paper table 2 (Al 6061-T651)",
    }
    return ceramic, backing


def _names_of_kind(kind: str) -> list[str]:
    lib = _library()
    if lib is None:
        return []
    get_material, names = lib
    return [n for n in names if getattr(get_material(n), "kind", None) == kind]


def ceramic_names() -> list[str]:
    """Ceramic names on offer, the default first."""
    names = _names_of_kind("ceramic")
    return names if names else [PAPER_CERAMIC]


def _has_backing_data(name: str) -> bool:
    """Whether a metal has the finite UTS and failure strain the backing models need."""
    m = _library()[0](name)
    return all(math.isfinite(float(getattr(m, key, math.nan)))
               for key in ("ultimate_strength", "failure_strain"))


def backing_names() -> list[str]:
    """Backing (metal) names on offer, the default first.

    Metals with a finite UTS and elongation, the projectile steel left out.
    """
    names = [n for n in _names_of_kind("metal")
             if "4340" not in n.lower() and _has_backing_data(n)]
    return names if names else [PAPER_BACKING]


def _pick(names: list[str], *hints: str) -> str:
    for hint in hints:
        for name in names:
            if hint in name.lower().replace(" ", "").replace("-", ""):
                return name
    return names[0]


def default_ceramic() -> str:
    """The paper's ceramic (SiC) by its library name."""
    return _pick(ceramic_names(), "sic")


def default_backing() -> str:
    """The paper's backing (Al 6061-T651) by its library name."""
    return _pick(backing_names(), "6061", "al")


def ceramic_properties(name: str) -> dict:
    """``{"density": kg/m^3, "source": str}`` of a ceramic name.

    Raises
    ------
    ValueError
        For a name that is not on offer.
    """
    if name not in ceramic_names():
        raise ValueError(f"ceramic must be one of {ceramic_names()}, got {name!r}")
    if name == PAPER_CERAMIC:
        return _paper_layers()[0]
    m = _library()[0](name)
    return {"density": float(m.density), "source": getattr(m, "source", name)}


def backing_properties(name: str) -> dict:
    """``{"density": kg/m^3, "uts": Pa, "failure_strain": -, "source": str}`` of a metal name.

    Raises
    ------
    ValueError
        For a name that is not on offer.
    """
    if name not in backing_names():
        raise ValueError(f"backing must be one of {backing_names()}, got {name!r}")
    if name == PAPER_BACKING:
        return _paper_layers()[1]
    m = _library()[0](name)
    return {
        "density": float(m.density),
        "uts": float(m.ultimate_strength),
        "failure_strain": float(m.failure_strain),
        "source": getattr(m, "source", name),
    }


def projectile_density() -> float:
    """Projectile density (kg/m^3): steel 4340 from the library, else the paper's table 2."""
    lib = _library()
    if lib is not None:
        get_material, names = lib
        for name in names:
            if "4340" in name:
                return float(get_material(name).density)
    return STEEL_4340_DENSITY


def build_target(ceramic: str, backing: str, h1: float, h2: float):
    """A :class:`solver.analytic.Target` from material names and thicknesses (m)."""
    from solver.analytic import BackingLayer, CeramicLayer, Target

    c, b = ceramic_properties(ceramic), backing_properties(backing)
    return Target(
        ceramic=CeramicLayer(density=c["density"], thickness=h1),
        backing=BackingLayer(
            density=b["density"], thickness=h2, uts=b["uts"], failure_strain=b["failure_strain"]
        ),
    )
