"""Taylor impact tests run by the solver: the rod-on-anvil case, the run, its measures.

A Taylor test fires a flat-ended rod at V0 onto a rigid anvil and measures the recovered rod
[Taylor1948]_. Here the rod is the case's projectile, moving in -z, and the anvil is the target
``kind = "anvil"`` (the wall z = 0, :mod:`solver.sph.wall`); the run goes on until the rod is at
rest or rebounds (:class:`solver.stopping.RodAtRest`), bounded by an end time; the measures of
:func:`solver.validation.taylor.measure_taylor_rod` are read from the final positions and set
beside the published shot of the same rod and speed, if there is one
(:func:`solver.validation.data.taylor_shots`).

The command line is ``python -m solver taylor`` (:mod:`solver.cli.taylor`).

References
----------
.. [Taylor1948] G.I. Taylor, "The use of flat-ended projectiles for determining dynamic yield
   stress. I. Theoretical considerations", Proc. R. Soc. Lond. A 194 (1948) 289-299.

Examples
--------
>>> case = taylor_case("Steel4340-JC1985", 208.0, 25.4, 7.62, spacing_mm=1.0, quarter=True)
>>> case.target.kind, case.projectile.nose, round(case.run.end_time * 1e6, 3)
('anvil', 'flat', 366.346)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from solver.config import Case, load_case
from solver.validation.scoring import percent_difference

#: default spacing: this many particles across the rod's diameter (D0/16: 0.476 mm for the
#: 7.62 mm rods of the shipped shots)
DEFAULT_PARTICLES_ACROSS = 16
#: default end time, a cap the stopping rule should not reach: this many times L0 / V0, but at
#: least :data:`MIN_END_US`. The rod's impact face stops after about 2 (L0 - Lf) / V0 (a mean
#: speed V0/2 over the shortening): 0.2-0.5 L0/V0 for the 4340 shots (the runs stop at 0.2,
#: 0.35 and 0.48 L0/V0), 1.3 L0/V0 for the most shortened shipped shot (6061-T6 at 603 m/s,
#: Lf/L0 = 0.37)
END_TIME_LENGTHS = 3.0
MIN_END_US = 20.0
#: snapshots per run by default (the last one is what is measured)
DEFAULT_SNAPSHOTS = 20
#: library materials -> the Taylor data set of the same material lot
#: (:data:`solver.validation.data.TAYLOR_FILES`)
TAYLOR_DATA = {
    "Steel4340-JC1985": "4340_steel",
    "Steel4340": "4340_steel",
    "Al6061-T6-JC1985": "6061T6_aluminium",
    "Al6061-T6-JC1985-no-failure": "6061T6_aluminium",
}
#: a published shot matches a run whose V0 is this close (m/s) and whose L0, D0 are this close
#: (m): the data's own rounding
MATCH_V0 = 0.5
MATCH_LENGTH = 0.05e-3


def default_end_us(l0_mm: float, v0: float) -> float:
    """The default end time (us): ``END_TIME_LENGTHS L0 / V0``, at least :data:`MIN_END_US`."""
    return max(MIN_END_US, END_TIME_LENGTHS * l0_mm * 1e-3 / v0 * 1e6)


def taylor_case(material: str, v0: float, length_mm: float, diameter_mm: float, *,
                spacing_mm: float | None = None, quarter: bool = False, wall: str = "push",
                end_us: float | None = None, output_us: float | None = None,
                sph: dict | None = None, name: str = "taylor") -> Case:
    """The validated case of a Taylor test: a flat-ended rod onto the rigid anvil z = 0.

    Parameters
    ----------
    material : str
        The rod's material (a library name).
    v0 : float
        Impact speed (m/s).
    length_mm, diameter_mm : float
        The rod's length L0 and diameter D0 (mm).
    spacing_mm : float, optional
        Particle spacing (mm); default D0 / :data:`DEFAULT_PARTICLES_ACROSS`.
    quarter : bool
        Quarter model (symmetry planes x = 0, y = 0).
    wall : {"push", "mirror"}
        The anvil's model (:mod:`solver.sph.wall`).
    end_us, output_us : float, optional
        End time (default :func:`default_end_us`) and snapshot interval (default a
        :data:`DEFAULT_SNAPSHOTS`-th of it), us.
    sph : dict, optional
        SPH numerical parameters (the ``[sph]`` table).
    name : str
        The case's label.

    Raises
    ------
    solver.config.CaseError
        Any invalid value, naming the field.
    """
    if spacing_mm is None and isinstance(diameter_mm, (int, float)) and diameter_mm > 0:
        spacing_mm = diameter_mm / DEFAULT_PARTICLES_ACROSS
    if end_us is None and all(isinstance(x, (int, float)) and x > 0 for x in (length_mm, v0)):
        end_us = default_end_us(length_mm, v0)
    if output_us is None and end_us is not None:
        output_us = end_us / DEFAULT_SNAPSHOTS
    overrides = {
        "kind": "anvil", "wall": wall, "projectile_material": material, "v0": v0,
        "length_mm": length_mm, "diameter_mm": diameter_mm, "nose": "flat",
        "spacing_mm": spacing_mm, "quarter": bool(quarter), "end_us": end_us,
        "output_us": output_us, "stop_when_settled": True,
        **{f"sph.{k}": v for k, v in (sph or {}).items()},
    }
    case = load_case(None, overrides)
    return case.replace(name=name)


def _data_set(material: str) -> str | None:
    """The Taylor data set of a library name, or of a material file's ``base``.

    A variant of a library set is compared with that set's shots.
    """
    from solver.materials import normalise_name
    from solver.materials.library import is_material_file
    from solver.materials.toml_io import read_toml

    seen = set()
    while is_material_file(material) and material not in seen:
        seen.add(material)
        base = read_toml(material).get("base")
        if not isinstance(base, str):
            return None
        material = base
    return {normalise_name(k): v for k, v in TAYLOR_DATA.items()}.get(normalise_name(material))


def matching_shot(case: Case):
    """The published shot of the case's rod material, L0, D0 and V0, or None.

    A material file is matched through its ``base`` set (:data:`TAYLOR_DATA`).
    """
    from solver.validation.data import taylor_shots

    p = case.projectile
    key = _data_set(p.material)
    if key is None:
        return None
    for shot in taylor_shots(key):
        if (abs(shot.v0 - p.v0) <= MATCH_V0 and abs(shot.l0 - p.length) <= MATCH_LENGTH
                and abs(shot.d0 - p.diameter) <= MATCH_LENGTH):
            return shot
    return None


def taylor_yield_mpa(density: float, v0: float, l0_mm: float, lf_mm: float,
                     x_mm: float) -> float:
    """Taylor's (1948) dynamic yield stress (MPa) of a rod, or NaN where it is undefined.

    :func:`solver.validation.closed_form.taylor_yield_stress` of the rod's initial density,
    speed, initial and final length and undeformed length X (mm here); NaN when X is unknown
    or zero (the whole rod yielded) or not ``X <= L_f < L0``.
    """
    from solver.validation.closed_form import taylor_yield_stress

    try:
        return taylor_yield_stress(density, v0, l0_mm * 1e-3, lf_mm * 1e-3, x_mm * 1e-3) / 1e6
    except ValueError:
        return math.nan


def compare_with_shot(measures, shot) -> dict:
    """The published measures of ``shot`` (mm) and the run's differences from them (%).

    With the shot's undeformed length X, also Taylor's yield stress of the shot
    (``taylor_yield_mpa``, from its own L_f and X: the dynamic strength the shot implies).
    """
    pairs = {"lf": (measures.final_length_mm, shot.lf), "dm": (measures.mushroom_diameter_mm,
                                                              shot.dm),
             "w": (measures.w_mm, shot.w), "xf": (measures.undeformed_length_mm, shot.xf)}
    out = {"source": shot.source, "note": shot.note, "row": shot.row,
           "v0": shot.v0, "l0_mm": shot.l0 * 1e3, "d0_mm": shot.d0 * 1e3}
    for name, (ours, theirs) in pairs.items():
        out[f"{name}_mm"] = theirs * 1e3
        out[f"{name}_diff_pct"] = percent_difference(ours, theirs * 1e3)
    out["taylor_yield_mpa"] = taylor_yield_mpa(shot.density, shot.v0, shot.l0 * 1e3,
                                               shot.lf * 1e3, shot.xf * 1e3)
    return out


@dataclass(frozen=True)
class TaylorResult:
    """A Taylor run's outcome: its summary, the rod's measures and the matching shot."""

    case: Case
    summary: object  # solver.run.RunSummary
    measures: object  # solver.validation.taylor.TaylorMeasures
    shot: object | None  # solver.validation.data.TaylorShot
    stop_reason: str | None
    density: float = math.nan  # the rod material's initial density (kg/m^3)
    failed_particles: int = 0  # rod particles fully failed (damage >= 1) at the end

    @property
    def taylor_yield_mpa(self) -> float:
        """Taylor's yield stress (MPa) of the computed rod: its L_f and X (NaN if undefined)."""
        p, m = self.case.projectile, self.measures
        return taylor_yield_mpa(self.density, p.v0, p.length * 1e3, m.final_length_mm,
                                m.undeformed_length_mm)

    def to_dict(self) -> dict:
        """The JSON of ``python -m solver taylor`` (NaN left as NaN)."""
        p, s, m = self.case.projectile, self.summary, self.measures
        return {
            "material": p.material,
            "v0": p.v0,
            "l0_mm": p.length * 1e3,
            "d0_mm": p.diameter * 1e3,
            "spacing_mm": self.case.resolution.spacing * 1e3,
            "quarter": self.case.run.quarter,
            "wall": self.case.target.wall,
            "status": s.status,
            "final_length_mm": m.final_length_mm,
            "final_length_anvil_mm": final_length_from_anvil(m),
            "mushroom_diameter_mm": m.mushroom_diameter_mm,
            "mushroom_diameter_max_mm": m.mushroom_diameter_max_mm,
            "w_mm": m.w_mm,
            "undeformed_length_mm": m.undeformed_length_mm,
            "taylor_yield_mpa": self.taylor_yield_mpa,
            "face_offset_mm": m.face_offset_mm,
            "energy_error": s.energy_error,
            "particles": s.particles,
            "failed_particles": self.failed_particles,
            "main_piece_fraction": m.main_piece_fraction,
            "steps": s.steps,
            "wall_s": s.wall_s,
            "end_time_us": s.end_time_us,
            "v_final": s.v_final,
            "profile": {"z_mm": np.asarray(m.profile_z_mm).tolist(),
                        "radius_mm": np.asarray(m.profile_radius_mm).tolist()},
            "measured": None if self.shot is None else compare_with_shot(m, self.shot),
        }


def final_length_from_anvil(measures) -> float:
    """The final length (mm) counted from the anvil's face z = 0 while the rod touches it.

    :func:`~solver.validation.taylor.measure_taylor_rod` counts heights from the rod's own
    impact face, its lowest particle centre less dx/2 (``face_offset_mm`` above the anvil).
    On the wall that face lies slightly below z = 0 (negative offset): by the push wall's
    overlap (a few hundredths of a mm), or, on a mirror plane, because the particle layer next
    to the plane is squeezed towards it (its centres nearer than dx/2). The rod's material
    then still ends at the wall, so the length from z = 0 is ``L_f + face_offset``. A rod that
    has left the wall (positive offset) is measured from its own face: ``L_f``.
    """
    return measures.final_length_mm + min(0.0, measures.face_offset_mm)


def run_taylor(case: Case, *, progress: bool = False, on_snapshot=None, on_step=None,
               rest_ke_fraction: float | None = None) -> TaylorResult:
    """Run a Taylor case (one process) and measure the rod's final shape.

    Parameters
    ----------
    case : Case
        An anvil case (:func:`taylor_case`).
    progress : bool
        Show the run's progress bar.
    on_snapshot, on_step : callable, optional
        The run's hooks (:func:`solver.run.run_case`), e.g. a run file's writer.
    rest_ke_fraction : float, optional
        The stopping rule's kinetic-energy fraction (default
        :data:`solver.stopping.REST_KE_FRACTION`); 0 waits for the rebound (push wall).

    Returns
    -------
    TaylorResult
    """
    from solver.geometry import PROJECTILE
    from solver.materials import get_material
    from solver.run import CaseRun
    from solver.sph.kernels import SUPPORT
    from solver.validation.taylor import measure_taylor_rod

    if not case.target.is_anvil:
        raise ValueError("a Taylor run needs an anvil target (target.kind = 'anvil')")
    run = CaseRun(case)
    if rest_ke_fraction is not None:
        from solver.geometry import wall_reach
        from solver.stopping import RodAtRest

        run.rule = RodAtRest(wall_reach(case), can_leave=case.target.wall == "push",
                             ke_fraction=rest_ke_fraction)
    summary = run.run(on_snapshot=on_snapshot, on_step=on_step, progress=progress)
    p = run.particles
    rod = p.body == PROJECTILE
    measures = measure_taylor_rod(p.x, case.resolution.spacing, l0=case.projectile.length,
                                  mask=rod, plastic_strain=p.eps_p, quarter=case.run.quarter,
                                  link=SUPPORT * case.resolution.h)
    return TaylorResult(case, summary, measures, matching_shot(case), run.stop_reason,
                        float(get_material(case.projectile.material).density),
                        int(np.count_nonzero(p.damage[rod] >= 1.0)))


__all__ = ["TaylorResult", "compare_with_shot", "default_end_us", "final_length_from_anvil",
           "matching_shot", "run_taylor", "taylor_case", "taylor_yield_mpa"]
