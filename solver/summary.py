"""What a run gives: :class:`RunSummary`, from the recorded time series and the final state.

The definitions (residual velocity, penetration time, absorbed energy, cone radius, energy
error) are those of :mod:`solver.results`; this module applies them to one run of
:mod:`solver.run`.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from solver import results
from solver.config import Case
from solver.geometry import MAT_CERAMIC, ParticleSet, planes_through

#: damage at and above which a ceramic particle counts as broken for the cone radius
CONE_DAMAGE_THRESHOLD = 0.5


@dataclass(frozen=True)
class RunSummary:
    """What a run gives (the keys of ``python -m solver run --json``).

    Attributes
    ----------
    v0 : float
        Impact speed (m/s).
    v_r : float
        Residual velocity (m/s) as defined in :mod:`solver.results`: 0 if stopped, negative for
        a rebound, NaN if the run ended before the projectile's speed settled (``status``).
    v_r_bound_backing_plug, v_r_bound_stack_plug : float
        The momentum bound on V_r (m/s, :func:`solver.results.momentum_bound`) for a plug of the
        projectile's diameter through the backing (last layer) alone and through the whole
        target; a V_r above them breaks momentum conservation. NaN for a nose other than flat
        and for an anvil.
    status : str
        ``"perforated"``, ``"stopped"``, ``"rebound"`` or ``"unfinished"``; on an anvil the
        stopping rule's reason (:mod:`solver.stopping`), ``"unfinished"`` if it did not fire.
    penetration_time_s : float
        Exit time less impact time (s); NaN if the projectile did not exit.
    e_abs_j : float
        Absorbed energy ``M_p (V0^2 - V_r^2) / 2`` (J), whole projectile.
    cone_radius_mm : float
        Damaged radius at the ceramic's back face (mm), equal-area definition; NaN unless the
        first layer is a ceramic.
    energy_error : float
        ``max |E(t) - E(0)| / E(0)`` of the total energy (kinetic + internal + contact spring).
    particles, steps : int
        Particles modelled and time steps taken.
    wall_s : float
        Wall time of the time loop (s), compilation included.
    v_final : float
        Projectile velocity at the end of the run (m/s).
    end_time_us : float
        Simulated time reached (us).
    projectile_mass_g : float
        Whole projectile's mass (g).
    peak_von_mises_backing_mpa : float
        Largest von Mises stress in the backing (the last layer) over the run (MPa), the
        paper's table 3 measure.
    """

    v0: float
    v_r: float
    v_r_bound_backing_plug: float
    v_r_bound_stack_plug: float
    status: str
    penetration_time_s: float
    e_abs_j: float
    cone_radius_mm: float
    energy_error: float
    particles: int
    steps: int
    wall_s: float
    v_final: float
    end_time_us: float
    projectile_mass_g: float
    peak_von_mises_backing_mpa: float

    def to_dict(self) -> dict:
        """The summary as a flat dict (JSON-ready except NaN)."""
        return dataclasses.asdict(self)


def _first_layer_is_ceramic(case: Case) -> bool:
    """Whether the target's first layer is a ceramic (a JH-2 material) that breaks in a cone."""
    stack = case.target.stack
    if not stack:
        return False
    from solver.materials import get_material

    return get_material(stack[0].material).kind == "ceramic"


def momentum_bounds(case: Case, projectile_mass: float) -> tuple[float, float]:
    """V_r bounds (m/s) for a plug through the last layer alone and through the whole stack.

    A plug is what a flat nose punches; for other noses (which push material aside) and for an
    anvil the bounds are NaN.
    """
    stack = case.target.stack
    if case.projectile.nose != "flat" or not stack:
        return float("nan"), float("nan")
    from solver.materials import get_material

    layers = [(layer.thickness, get_material(layer.material).density) for layer in stack]
    r, v0 = case.projectile.radius, case.projectile.v0
    return (results.momentum_bound(v0, projectile_mass, results.plug_mass(r, layers[-1:])),
            results.momentum_bound(v0, projectile_mass, results.plug_mass(r, layers)))


def summarise(case: Case, ps: ParticleSet, final: dict, tracker, steps: int,
              wall: float) -> RunSummary:
    """The run summary from the tracked series and the final state.

    ``final`` holds the particles' ``mat``, ``fixed`` and ``damage`` in the order of ``ps`` (by
    global id); the cone radius reads the damage at their initial positions.
    """
    t = tracker.array("time")
    v = tracker.array("v_proj")
    pen = results.penetration_times(t, tracker.array("z_nose"), tracker.array("z_tail"),
                                    z_back=-case.target.thickness)
    v0 = case.projectile.v0
    res = results.residual_velocity(t, v, v0, pen.t_exit)
    m_p = ps.projectile_mass()
    if not (np.array_equal(final["mat"], ps.material)
            and np.array_equal(final["fixed"], ps.fixed)):
        raise RuntimeError("the final particles, in id order, are not the initial ones: the "
                           "cone radius cannot be mapped back to their initial positions")
    cone = float("nan")  # the cone is the first layer's, when it is a ceramic
    if _first_layer_is_ceramic(case):
        h1 = case.target.stack[0].thickness
        cone = results.cone_radius(
            ps.position, final["damage"], ps.material == MAT_CERAMIC,
            z_back_of_ceramic=-h1, band=planes_through(h1, ps.spacing)[1],
            cell_area=ps.spacing**2, threshold=CONE_DAMAGE_THRESHOLD,
            symmetry_factor=ps.symmetry_factor,
        )
    bound_backing, bound_stack = momentum_bounds(case, m_p)
    return RunSummary(
        v0=float(v0),
        v_r=res.value,
        status=res.status,
        penetration_time_s=pen.duration if pen.perforated else float("nan"),
        e_abs_j=results.absorbed_energy(m_p, v0, res.value),
        cone_radius_mm=cone * 1e3,
        energy_error=results.energy_error(tracker.array("e_total")),
        particles=ps.n,
        steps=int(steps),
        wall_s=float(wall),
        v_final=float(v[-1]),
        end_time_us=float(t[-1] * 1e6),
        projectile_mass_g=m_p * 1e3,
        peak_von_mises_backing_mpa=tracker.peak_vm_backing * 1e-6,
        v_r_bound_backing_plug=bound_backing,
        v_r_bound_stack_plug=bound_stack,
    )
