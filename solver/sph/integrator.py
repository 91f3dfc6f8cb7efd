"""Time integration: a kick-drift-kick leapfrog with midpoint kinematics (second order).

One step of length dt, from (x_n, v_n, a_n, state_n):

1. kick      v_{n+1/2} = v_n + dt/2 a_n
2. drift     x_{n+1/2} = x_n + dt/2 v_{n+1/2}
3. kinematic rates at the midpoint: velocity gradient L, strain rate D, spin W, d rho/dt
4. advance the material over dt: rho_{n+1} = rho_n + dt d rho/dt, then the material model
   (``update_points``) turns D, W into S_{n+1}, p_{n+1}, c_{n+1}, plastic work
5. drift     x_{n+1} = x_{n+1/2} + dt/2 v_{n+1/2}
6. force rates at x_{n+1} with sigma_{n+1}: a_{n+1} (SPH + contact), dissipation; the AV and
   the contact damping see the predicted v_{n+1} = v_{n+1/2} + dt/2 a_n
7. advance the energy: e_{n+1} = e_n + dt (sigma_{n+1/2} : D / rho_{n+1/2} + (q_n + q_{n+1})/2)
   with q the dissipation (AV, artificial stress, contact damping) of the force stages
8. kick      v_{n+1} = v_{n+1/2} + dt/2 a_{n+1}

This is the central-difference scheme of explicit solid codes written with synchronised
velocities; it needs one pair loop for the kinematics and one for the forces per step. The
stress is advanced once per step with the midpoint strain rate, which is what the material
update's interface (S updated in place over dt) expects.

The kinematic stage also gives each particle its body's outward surface normal and the
direction to its failed neighbours (``normal``, ``crack``: :func:`.equations.kinematics`), which
the next force stage (contact normal, cracks) and the next kinematic stage (cracks) read. After
the material update, a particle whose equivalent plastic strain reaches its material's
``erosion_strain`` is eroded (``eroded``): from then on it takes part in no pair and flies on
with its mass, momentum and energy (docs/numerics_failure.md).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from solver.materials import slots
from solver.materials.state import Deformation, MaterialResponse, MaterialState

from . import contact, equations
from .boundaries import GHOST_FIELDS, apply_fixed
from .kernels import SUPPORT, kernel_id
from .neighbours import build_neighbours, max_displacement
from .pairs import (
    ERODED,
    GATHERED,
    OPEN,
    STATE_SOURCES,
    NeighbourList,
    PairArrays,
    make_pair_arrays,
)
from .parameters import SPHParameters
from .particles import Particles

PHASES = ("neighbours", "forces", "material", "integration")


@dataclass
class KinematicRates:
    """Midpoint kinematics of the owned particles (SI units)."""

    L: np.ndarray        # (N, 3, 3) velocity gradient [1/s]
    D: np.ndarray        # (N, 6) strain rate [1/s]
    W: np.ndarray        # (N, 3) spin [1/s]
    rho_dot: np.ndarray  # (N,) density rate [kg/m^3/s]


@dataclass
class ForceRates:
    """Force-stage rates of the owned particles (SI units)."""

    accel: np.ndarray         # (N, 3) [m/s^2]
    dissipation: np.ndarray   # (N,) AV + artificial-stress heat rate [W/kg]
    av_heating: np.ndarray    # (N,) AV part [W/kg]
    contact_heating: np.ndarray  # (N,) contact damping heat rate [W/kg]


class Solver:
    """Updated-Lagrangian SPH for solids, advanced by :meth:`step`.

    Parameters
    ----------
    params : SPHParameters
        Numerical parameters.
    material_params : np.ndarray
        The packed material table handed to ``material_update`` (``pack_materials(...)``).
    material_update : callable, optional
        ``update_points(params, mat_id, rho, e, S, eps_p, damage, temperature, dp_bulk,
        strain_rate, spin, dt, pressure, sound_speed, plastic_work)``; default
        ``solver.materials.update_points_parallel`` (the same results, over numba threads).
    ghosts : object, optional
        Ghost provider with ``select(particles, radius)`` and ``fill(particles) -> dict`` of
        :data:`~solver.sph.boundaries.GHOST_FIELDS` (:class:`~solver.sph.boundaries.MirrorGhosts`
        for symmetry planes, or a parallel halo).

    Examples
    --------
    >>> solver = Solver(SPHParameters(), table, update_points)      # doctest: +SKIP
    >>> for _ in range(100):                                        # doctest: +SKIP
    ...     solver.step(particles, solver.stable_dt(particles))
    """

    def __init__(self, params: SPHParameters, material_params: np.ndarray,
                 material_update=None, ghosts=None):
        if material_update is None:  # every point is independent: spread over numba threads
            from solver.materials import update_points_parallel as material_update
        self.params = params
        self._kid = kernel_id(params.kernel)
        self._momentum = equations.momentum_parameters(params)
        self._contact = contact.contact_parameters(params)
        self.material_params = np.ascontiguousarray(material_params, dtype=np.float64)
        limit = self.material_params[:, slots.EROSION_STRAIN]
        # 0 (a table without the slot set) and the packed "no cap" 1e30 mean no erosion
        self._erosion = np.where((limit > 0.0) & (limit < 1e29), limit, np.inf)
        self.material_update = material_update
        self.ghosts = ghosts
        self.timings = dict.fromkeys(PHASES, 0.0)
        self.steps = 0
        self.rebuilds = 0
        self.time = 0.0
        self._n = -1
        self._offsets = None
        self._indices = None
        self._slots = None
        self._x_build = None
        self._div_v = None
        self._skin = 0.0

    # -- setup ---------------------------------------------------------------------------------
    def initialise(self, p: Particles) -> None:
        """Validate ``p``, evaluate its EOS (pressure, sound speed) and its accelerations."""
        self._validate(p)
        zeros6 = np.zeros((len(p), 6))
        zeros3 = np.zeros((len(p), 3))
        t0 = time.perf_counter()
        self.material_update(self.material_params, p.mat,
                             MaterialState(p.rho, p.e, p.S, p.eps_p, p.damage, p.temperature,
                                           p.dp_bulk),
                             Deformation(zeros6, zeros3), 0.0,
                             MaterialResponse(p.pressure, p.sound_speed, np.zeros(len(p))))
        self.timings["material"] += time.perf_counter() - t0
        self._build(p)
        self._div_v = np.zeros(len(p))
        for _ in range(2):  # the normals, then their flatness, and the crack directions
            self.kinematic_rates(p)
        forces = self.force_rates(p)
        p.accel = forces.accel
        p.heat_rate = forces.dissipation + forces.contact_heating
        apply_fixed(p.fixed, p.v, p.accel)

    def _validate(self, p: Particles) -> None:
        if len(p) == 0:
            raise ValueError("no particles")
        for name in ("m", "rho", "h"):
            if not np.all(getattr(p, name) > 0):
                raise ValueError(f"particle {name} must be positive")
        if not np.all(np.isfinite(p.x)) or not np.all(np.isfinite(p.v)):
            raise ValueError("non-finite particle positions or velocities")
        if p.mat.min() < 0 or p.mat.max() >= self.material_params.shape[0]:
            raise ValueError("particle material ids outside the material table")
        if self.ghosts is not None and hasattr(self.ghosts, "check_side"):
            self.ghosts.check_side(p.x)

    # -- neighbours and ghosts -----------------------------------------------------------------
    def _build(self, p: Particles) -> None:
        t0 = time.perf_counter()
        h_max = float(p.h.max())
        self._skin = self.params.skin * h_max
        if self.ghosts is not None:
            self.ghosts.select(p, SUPPORT * h_max + self._skin)
        x, h, body = self._gather(p, ("x", "h", "body"))
        self._offsets, self._indices = build_neighbours(x, h, len(p), self._skin)
        self._slots = equations.contact_slots(
            NeighbourList(len(p), self._offsets, self._indices), body)
        self._x_build = p.x.copy()
        self._n = len(p)
        self.rebuilds += 1
        self.timings["neighbours"] += time.perf_counter() - t0

    def _ensure_neighbours(self, p: Particles, dt: float) -> None:
        """Rebuild unless every particle stays within half the skin until the end of the step."""
        if self._n != len(p) or self._offsets is None:
            self._build(p)
            return
        t0 = time.perf_counter()
        v_half = np.sqrt((p.v**2).sum(axis=1)).max() + 0.5 * dt * np.sqrt(
            (p.accel**2).sum(axis=1)).max()
        moved = max_displacement(p.x, self._x_build) + dt * v_half
        self.timings["neighbours"] += time.perf_counter() - t0
        if 2.0 * moved >= self._skin:
            self._build(p)

    def _gather(self, p: Particles, names) -> list[np.ndarray]:
        """Owned arrays followed by the ghosts' (no copy when there are no ghosts)."""
        if self.ghosts is None or len(self.ghosts) == 0:
            return [getattr(p, n) for n in names]
        g = self.ghosts.fill(p)
        return [np.concatenate([getattr(p, n), g[n]]) for n in names]

    def _pair_arrays(self, p: Particles, extra=()) -> tuple[PairArrays, list[np.ndarray]]:
        """The :class:`PairArrays` of the owned rows and ghosts, and the ``extra`` fields'."""
        names = tuple(dict.fromkeys((*GATHERED, *STATE_SOURCES, *extra)))
        arrays = dict(zip(names, self._gather(p, names), strict=True))
        return (make_pair_arrays(arrays, self.params.crack_opening),
                [arrays[name] for name in extra])

    # -- rates ---------------------------------------------------------------------------------
    def kinematic_rates(self, p: Particles) -> KinematicRates:
        """Velocity gradient, strain rate, spin and density rate of the current state.

        Also sets ``p.normal``, ``p.flatness`` (of the particles with a neighbour of another
        body; 0 elsewhere) and ``p.crack`` (:func:`.equations.kinematics`,
        :func:`.equations.unit_normals`) for the stages that follow.
        """
        t0 = time.perf_counter()
        f, _ = self._pair_arrays(p)
        pairs = NeighbourList(len(p), self._offsets, self._indices)
        if self.params.use_correction:
            B = equations.correction_matrix(pairs, f, self._kid, equations.n_chunks())
        else:
            B = np.zeros((0, 3, 3))
        cracks = bool(np.any(f.state & (OPEN | ERODED)))
        L, KG, C = equations.kinematics(pairs, f, B, self.params.use_correction, self._kid,
                                        equations.n_chunks(), self._slots, cracks)
        p.normal, p.flatness, p.crack = equations.unit_normals(KG, self._slots, C, p.h)
        D, W = equations.strain_rate_and_spin(L)
        rho_dot = equations.continuity_rate(p.rho, L)
        self.timings["forces"] += time.perf_counter() - t0
        return KinematicRates(L, D, W, rho_dot)

    def force_rates(self, p: Particles, v_end: np.ndarray | None = None) -> ForceRates:
        """Accelerations (SPH stress + contact) and heating rates of the current state.

        ``v_end`` (N, 3), if given, is the velocity the AV and the contact damping see instead of
        ``p.v``: the step passes the end-of-step predictor v_{n+1/2} + dt/2 a_n, so that the
        dissipated power is centred where the force acts (second order in dt).
        """
        t0 = time.perf_counter()
        if v_end is not None:
            v_saved = p.v
            p.v = v_end
        f, (pressure, S) = self._pair_arrays(p, ("pressure", "S"))
        if v_end is not None:
            p.v = v_saved
        pairs = NeighbourList(len(p), self._offsets, self._indices)
        sigma = equations.total_stress(pressure, S)
        R = equations.artificial_stress(sigma, f.rho, self.params.art_stress_eps)
        accel, diss, av = equations.momentum_rate(pairs, f, sigma, R, self._momentum, self._kid,
                                                  equations.n_chunks())
        a_c, heat_c = contact.contact_rate(pairs, f, self._contact, equations.n_chunks())
        accel += a_c
        self.timings["forces"] += time.perf_counter() - t0
        return ForceRates(accel, diss, av, heat_c)

    # -- step ----------------------------------------------------------------------------------
    def stable_dt(self, p: Particles) -> float:
        """CFL step cfl min_i h_i / (c_i + |v_i| + 1.2 beta h_i max(0, -div v_i)) [s]."""
        if self._n != len(p):
            self.initialise(p)
        speed = np.sqrt((p.v**2).sum(axis=1))
        compress = np.maximum(0.0, -self._div_v) if self._div_v.shape[0] == len(p) else 0.0
        signal = p.sound_speed + speed + 1.2 * self.params.beta * p.h * compress
        return float(self.params.cfl * np.min(p.h / signal))

    def step(self, p: Particles, dt: float) -> None:
        """Advance the particles ``p`` in place by ``dt`` [s] (see the module docstring)."""
        if not dt > 0:
            raise ValueError(f"time step must be positive, got {dt}")
        if self._n != len(p):
            self.initialise(p)
        self._ensure_neighbours(p, dt)
        self._kick(p, 0.5 * dt)
        self._drift(p, 0.5 * dt)
        kin = self.kinematic_rates(p)
        sigma_n, rho_mid = self._advance_material(p, kin, dt)
        self._drift(p, 0.5 * dt)
        v_end = p.v + 0.5 * dt * p.accel
        apply_fixed(p.fixed, v_end)
        forces = self.force_rates(p, v_end)
        self._advance_energy(p, kin, forces, sigma_n, rho_mid, dt)
        p.accel = forces.accel
        apply_fixed(p.fixed, p.accel)
        self._kick(p, 0.5 * dt)
        self.steps += 1
        self.time += dt

    def _kick(self, p: Particles, dt: float) -> None:
        t0 = time.perf_counter()
        p.v += dt * p.accel
        apply_fixed(p.fixed, p.v)
        self.timings["integration"] += time.perf_counter() - t0

    def _drift(self, p: Particles, dt: float) -> None:
        t0 = time.perf_counter()
        p.x += dt * p.v  # fixed particles have v = 0
        self.timings["integration"] += time.perf_counter() - t0

    def _advance_material(self, p: Particles, kin: KinematicRates, dt: float):
        """Density and stress over dt from the midpoint kinematics; returns (sigma_n, rho_mid)."""
        t0 = time.perf_counter()
        sigma_n = equations.total_stress(p.pressure, p.S)
        rho_mid = p.rho + 0.5 * dt * kin.rho_dot
        e_pred = p.e + dt * equations.stress_power(sigma_n, kin.D, rho_mid)
        p.rho += dt * kin.rho_dot
        self._div_v = kin.L[:, 0, 0] + kin.L[:, 1, 1] + kin.L[:, 2, 2]
        self.timings["integration"] += time.perf_counter() - t0
        t0 = time.perf_counter()
        plastic = np.zeros(len(p))
        self.material_update(self.material_params, p.mat,
                             MaterialState(p.rho, e_pred, p.S, p.eps_p, p.damage, p.temperature,
                                           p.dp_bulk),
                             Deformation(kin.D, kin.W), dt,
                             MaterialResponse(p.pressure, p.sound_speed, plastic))
        p.plastic_work += plastic
        self._erode(p)
        self.timings["material"] += time.perf_counter() - t0
        return sigma_n, rho_mid

    def _erode(self, p: Particles) -> None:
        """Mark eroded the particles whose plastic strain reached their erosion strain."""
        if np.isfinite(self._erosion).any():
            p.eroded |= p.eps_p >= self._erosion[p.mat]

    def _advance_energy(self, p, kin, forces, sigma_n, rho_mid, dt) -> None:
        t0 = time.perf_counter()
        sigma_mid = 0.5 * (sigma_n + equations.total_stress(p.pressure, p.S))
        heat = forces.dissipation + forces.contact_heating
        # dissipation by the trapezoidal rule, q_n from the last step's force stage: it is then
        # centred like the kicks that remove the same work from the kinetic energy
        heat_mid = 0.5 * (p.heat_rate + heat)
        p.e += dt * equations.energy_rate(sigma_mid, kin.D, rho_mid, heat_mid)
        p.heat_rate = heat
        p.av_work += dt * forces.av_heating
        p.contact_work += dt * forces.contact_heating
        self.timings["integration"] += time.perf_counter() - t0

    # -- diagnostics ---------------------------------------------------------------------------
    def contact_spring_energy(self, p: Particles) -> float:
        """Energy stored in the contact springs now [J]."""
        if self._n != len(p):
            self.initialise(p)
        f, _ = self._pair_arrays(p)
        pairs = NeighbourList(len(p), self._offsets, self._indices)
        return float(contact.contact_energy(pairs, f, self._contact))

    def energy_budget(self, p: Particles) -> dict[str, float]:
        """Energies [J] of kinetic, internal, contact spring, and their sum ``total``.

        Internal energy includes the heat of plastic work, AV and contact damping, which are
        also listed on their own (``plastic_work``, ``av_work``, ``contact_work``).

        With symmetry planes these are the energies of the modelled part only.
        """
        kinetic = 0.5 * float(np.sum(p.m * (p.v**2).sum(axis=1)))
        internal = float(np.sum(p.m * p.e))
        spring = self.contact_spring_energy(p)
        return {
            "kinetic": kinetic,
            "internal": internal,
            "plastic_work": float(np.sum(p.m * p.plastic_work)),
            "av_work": float(np.sum(p.m * p.av_work)),
            "contact_work": float(np.sum(p.m * p.contact_work)),
            "contact_spring": spring,
            "total": kinetic + internal + spring,
        }

    def phase_fractions(self) -> dict[str, float]:
        """Share of the measured wall time spent in each phase."""
        total = sum(self.timings.values()) or 1.0
        return {k: v / total for k, v in self.timings.items()}


__all__ = ["ForceRates", "KinematicRates", "Solver", "GHOST_FIELDS"]
