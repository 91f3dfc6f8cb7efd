"""Time integration: a kick-drift-kick leapfrog with midpoint kinematics (second order).

One step of length dt, from (x_n, v_n, a_n, state_n):

1. kick      v_{n+1/2} = v_n + dt/2 a_n
2. drift     x_{n+1/2} = x_n + dt/2 v_{n+1/2}
3. kinematic rates at the midpoint: velocity gradient L, strain rate D, spin W, d rho/dt
4. advance the material over dt: rho_{n+1} = rho_n + dt d rho/dt, then the material model
   (``update_points``) turns D, W into S_{n+1}, p_{n+1}, c_{n+1}, plastic work; the AV's
   per-particle state follows from the midpoint L: the bulk-viscosity pressure q (from div v,
   with rho_{n+1}, c_{n+1}) or Balsara's factor (``SPHParameters.av``)
5. drift     x_{n+1} = x_{n+1/2} + dt/2 v_{n+1/2}
6. force rates at x_{n+1} with sigma_{n+1} (and q): a_{n+1} (SPH + contact), dissipation; the
   AV and the contact damping see the predicted v_{n+1} = v_{n+1/2} + dt/2 a_n
7. advance the energy: e_{n+1} = e_n + dt (sigma_{n+1/2} : D / rho_{n+1/2} + (q_n + q_{n+1})/2)
   with q the dissipation (AV, artificial stress, contact damping) of the force stages
8. kick      v_{n+1} = v_{n+1/2} + dt/2 a_{n+1}

This is the central-difference scheme of explicit solid codes written with synchronised
velocities; it needs one pair loop for the kinematics and one for the forces per step. The
stress is advanced once per step with the midpoint strain rate, which is what the material
update's interface (S updated in place over dt) expects. As in hydrocodes, the bulk viscosity
of a step comes from that step's (midpoint) volumetric strain rate.

Energy bookkeeping: besides e, each particle accumulates the parts of de/dt on their own, by
the same rule as e (J/kg): ``plastic_work`` (the material's Y deps_p / rho), ``av_work``,
``art_stress_work`` (the artificial stress' work, which has either sign), ``contact_work``,
``pressure_work`` ((tr sigma / 3) tr D / rho: compression energy, thermal expansion and JH-2
bulking work) and ``failure_release`` (the elastic shear energy of points whose deviator the
material update zeroed, as it heats e without being plastic work);
:meth:`Solver.energy_budget` sums them with the elastic shear energy stored in S, and reports
what they leave of the internal energy as ``unaccounted`` (the return map's and the time
discretisation's residue; tests/sph/test_real_materials.py holds it to 0.5 % of the impact
energy).

The kinematic stage also gives each particle its body's outward surface normal and the
direction to its failed neighbours (``normal``, ``crack``: :func:`.equations.kinematics`), which
the next force stage (contact normal, cracks) and the next kinematic stage (cracks) read. After
the material update, a particle whose equivalent plastic strain reaches its material's
``erosion_strain`` is eroded (``eroded``): from then on it takes part in no pair and flies on
with its mass, momentum and energy (docs/numerics_failure.md).
"""

from __future__ import annotations

import time
from contextlib import contextmanager
from dataclasses import dataclass

import numba
import numpy as np

from solver.materials import slots
from solver.materials.state import Deformation, MaterialResponse, MaterialState

from . import contact, energy, equations, pointwise, wall
from .boundaries import GHOST_FIELDS
from .domain import SingleDomain
from .kernels import SUPPORT, kernel_id
from .neighbours import build_neighbours, largest_norm, max_displacement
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
_NO_VISC = np.zeros(0)  # the Monaghan form reads no per-particle AV state
_NO_RATE = np.zeros((0, 6))

#: owned particles a numba thread must have before a step uses it. On an idle 2-core machine
#: 2 threads beat 1 at every size measured (docs/performance.md: 1.35x at 664 particles, 1.5x
#: at 4,465, the pair loops 1.85x at 20,688), so a step uses all of numba's threads but for the
#: smallest sets. Every parallel region (about 15 a step) waits for its slowest thread: on a
#: shared, loaded machine 2 threads were slower than 1 (3.4x at 5,265 particles at load 3.5-4.2),
#: and there ``NUMBA_NUM_THREADS=1`` is the user's bound. The thread count changes how the pair
#: loops' per-chunk sums are grouped, so results differ between thread counts by round-off.
PARTICLES_PER_THREAD = 300


def thread_count(n_owned: int, most: int) -> int:
    """Numba threads for a step of ``n_owned`` particles: one per PARTICLES_PER_THREAD, 1..most."""
    return max(1, min(int(most), n_owned // PARTICLES_PER_THREAD))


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
    contact_spring: float = 0.0  # energy in the contact pairs' springs at this state [J]


class _WithArrays:
    """The particles ``p`` read with some arrays replaced or added (nothing of ``p`` changes)."""

    def __init__(self, p: Particles, **arrays: np.ndarray):
        self._p = p
        self.__dict__.update(arrays)

    def __getattr__(self, name):
        return getattr(self._p, name)

    def __len__(self) -> int:
        return len(self._p)


class Solver:
    """Updated-Lagrangian SPH for solids, advanced by :meth:`step`.

    Parameters
    ----------
    params : SPHParameters
        Numerical parameters.
    material_params : np.ndarray
        The packed material table handed to ``material_update`` (``pack_materials(...)``).
    material_update : callable, optional
        ``update_points(params, mat_id, state, deformation, dt, response)`` with the named
        tuples of :mod:`solver.materials.state` (``MaterialState``, ``Deformation``,
        ``MaterialResponse``); default
        ``solver.materials.update_points_parallel`` (the same results, over numba threads).
    ghosts : MirrorGhosts, optional
        Mirror ghosts of the symmetry planes (:class:`~solver.sph.boundaries.MirrorGhosts`):
        images of the owned particles and of the domain's halo.
    domain : optional
        Where the particles live (:mod:`solver.sph.domain`): :class:`SingleDomain` by default,
        :class:`solver.parallel.MPIDomain` for one rank of a decomposed run.
    wall : WallParameters, optional
        A rigid push-only wall (:mod:`solver.sph.wall`): its force joins the contact forces,
        its spring energy the contact spring energy, its damping heat the contact heating.

    Attributes
    ----------
    ids : ndarray of int64 or None
        Global id of each owned particle, in the order of the particle arrays (set by
        :meth:`initialise`; the domain's redistribution keeps it in step with the particles).
    neighbours : NeighbourList or None
        The current half neighbour list of the owned particles.
    steps, time, rebuilds : int, float, int
        Steps taken, simulated time [s] and neighbour-list builds.
    timings : dict of str to float
        Wall time [s] spent in each of :data:`PHASES`.
    max_threads : int
        The most numba threads a step uses (numba's thread count when the solver was made:
        ``NUMBA_NUM_THREADS``, or a rank's share of the cores); :meth:`initialise` and
        :meth:`step` use :func:`thread_count` of them and restore numba's count after.
    threads : int
        The numba threads of the last :meth:`initialise` or :meth:`step`.

    Examples
    --------
    >>> solver = Solver(SPHParameters(), table, update_points)      # doctest: +SKIP
    >>> solver.initialise(particles)                                # doctest: +SKIP
    >>> for _ in range(100):                                        # doctest: +SKIP
    ...     solver.step(particles, solver.stable_dt(particles))
    """

    def __init__(self, params: SPHParameters, material_params: np.ndarray,
                 material_update=None, ghosts=None, domain=None, wall=None):
        if material_update is None:  # every point is independent: spread over numba threads
            from solver.materials import update_points_parallel as material_update
        self.params = params
        self._kid = kernel_id(params.kernel)
        self._momentum = equations.momentum_parameters(params)
        self._av = equations.AV_IDS[params.av]
        self._contact = contact.contact_parameters(params)
        self._colour = params.contact_normal == "colour"
        self.material_params = np.ascontiguousarray(material_params, dtype=np.float64)
        # the colour contact's reference sound speed of each material, sqrt(K / rho0)
        self._c0 = np.sqrt(self.material_params[:, slots.BULK]
                           / self.material_params[:, slots.RHO0])
        limit = self.material_params[:, slots.EROSION_STRAIN]
        # 0 (a table without the slot set) and the packed "no cap" 1e30 mean no erosion
        self._erosion = np.where((limit > 0.0) & (limit < 1e29), limit, np.inf)
        self._ceramic = self.material_params[:, slots.KIND] == slots.KIND_CERAMIC
        self.material_update = material_update
        self.ghosts = ghosts
        self.domain = SingleDomain() if domain is None else domain
        self.wall = wall
        self.timings = dict.fromkeys(PHASES, 0.0)
        self.max_threads = numba.get_num_threads()
        self.threads = self.max_threads
        self.steps = 0
        self.rebuilds = 0
        self.time = 0.0
        self.ids = None
        self.neighbours = None
        self._spans = None
        self._slots = None
        self._normal_slots = None
        self._plain = None  # the rows the correction leaves plain (_plain_rows)
        self._n = -1  # particles at the last build (-1: not initialised)
        self._skin = 0.0
        self._spring = None  # (steps, p.x, contact spring energy) of the last force stage
        self._correction = None  # (steps, B) of the last kinematic stage, with the correction

    # -- setup ---------------------------------------------------------------------------------
    @contextmanager
    def _threads(self, n_owned: int):
        """Run the block on :func:`thread_count` numba threads; restore numba's count after."""
        before = numba.get_num_threads()
        self.threads = thread_count(n_owned, self.max_threads)
        numba.set_num_threads(self.threads)
        try:
            yield
        finally:
            numba.set_num_threads(before)

    def initialise(self, p: Particles, ids: np.ndarray | None = None,
                   resume: bool = False) -> None:
        """Validate ``p``, evaluate its EOS (pressure, sound speed) and its accelerations.

        ``ids`` are the particles' global ids (default ``0 .. len(p) - 1``). The domain's first
        redistribution happens here, so ``p`` may change length on a decomposed run.

        ``resume=True`` continues from a state this solver wrote (a run file's snapshot): the
        state is taken as it is (no EOS or force evaluation: pressure, sound speed,
        accelerations, normals are the step's), and the first neighbour list is the one the
        writing run had, built at ``p.x_build``, so the continued run is the uninterrupted one
        (to round-off on a decomposed run, whose rows may be ordered otherwise).
        """
        with self._threads(len(p)):
            self._initialise(p, ids, resume)

    def _initialise(self, p: Particles, ids, resume: bool = False) -> None:
        self._validate(p)
        ids = np.arange(len(p)) if ids is None else ids
        if len(ids) != len(p):
            raise ValueError(f"{len(ids)} ids for {len(p)} particles")
        self.ids = np.ascontiguousarray(ids, dtype=np.int64)
        if resume:
            self._build(p, at_last_build=True)
            self._spring = None
            return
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
        p.div_v = np.zeros(len(p))
        for _ in range(2):  # the normals, then their flatness, and the crack directions
            self.kinematic_rates(p)
        forces = self.force_rates(p)
        p.accel = forces.accel
        p.heat_rate = forces.dissipation + forces.contact_heating
        pointwise.zero_fixed(p.v, p.fixed)
        pointwise.zero_fixed(p.accel, p.fixed)
        self._spring = (self.steps, p.x, forces.contact_spring)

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
        if self.ghosts is not None:
            self.ghosts.check_side(p.x)

    def _require_initialised(self, p: Particles) -> None:
        """Initialise on first use; refuse particles that changed behind the solver's back."""
        if self._n < 0:
            self.initialise(p)
        elif len(p) != self._n:
            raise ValueError(
                f"{len(p)} particles given, the solver holds {self._n}: particles are added or "
                "removed only by the domain's redistribution; call initialise() for a new set")

    # -- neighbours and ghosts -----------------------------------------------------------------
    def _build(self, p: Particles, at_last_build: bool = False) -> None:
        """Redistribute (the domain), choose the ghosts and build the neighbour list.

        ``at_last_build``: at the positions ``p.x_build`` of the last build (a resumed run's
        first list), which stay as they are; else at ``p.x``, which become ``p.x_build``.
        """
        t0 = time.perf_counter()
        moved = self.domain.redistribute(p, self.ids)
        self.ids = moved.ids
        h_max = float(p.h.max())
        self._skin = self.params.skin * h_max
        radius = self.domain.global_max(SUPPORT * h_max + self._skin)
        x_now = p.x
        if at_last_build:
            p.x = p.x_build
        try:
            self.domain.select_halo(p, radius)
            if self.ghosts is not None:
                self.ghosts.select(p, radius, halo=self.domain.halo_rows(p))
            x, h, body = self._gather(p, ("x", "h", "body"))
            last = self.neighbours  # its longest row: the new list's likely row length
            longest = (int(np.diff(last.offsets).max(initial=0)) + 8 if last is not None
                       else None)
            self.neighbours = NeighbourList(len(p), *build_neighbours(x, h, len(p), self._skin,
                                                                      capacity=longest))
            self._spans = None  # the chunks of the new list, made on first use (_chunks)
            self._slots = equations.contact_slots(self.neighbours, body)
            self._near = np.flatnonzero(self._slots >= 0)
            self._plain = self._plain_rows(p)
        finally:
            p.x = x_now
        # only the surface law reads the normals and their flatness: no slots, no colour sums
        self._normal_slots = (self._slots if self._contact.surface
                              else np.full(len(p), -1, np.int32))
        if not at_last_build:
            p.x_build = p.x.copy()
        self._n = len(p)
        self.rebuilds += 1
        self.timings["neighbours"] += time.perf_counter() - t0

    def _plain_rows(self, p: Particles) -> np.ndarray | None:
        """Owned rows that keep the plain kernel gradient under ``use_correction`` (B = I).

        The ceramics unless ``correct_ceramics``; with ``correction_scope = "contact"`` also
        every row farther than the kernel's reach plus the skin from another body (no
        neighbour of another body in the list just built) and from a push wall. Fixed until
        the next rebuild, as the list is. None without the correction.
        """
        if not self.params.use_correction:
            return None
        plain = (self._ceramic[p.mat] if not self.params.correct_ceramics
                 else np.zeros(len(p), np.bool_))
        if self.params.correction_scope == "contact":
            near = self._slots >= 0
            if self.wall is not None:
                gap = self.wall.side * (p.x[:, self.wall.axis] - self.wall.position)
                near |= gap < SUPPORT * p.h + self._skin
            plain = plain | ~near
        return plain

    def _chunks(self) -> tuple[int, tuple]:
        """The pair loops' chunk count and :func:`.equations.chunk_spans` of the current list.

        The spans depend on the list and the chunk count only, so they are made once per list
        (and again if the thread count changed), not in every pair loop: a pass over the whole
        list, 1.9 ms of a 2-thread step of the bench case per loop.
        """
        nchunk = equations.n_chunks()
        if self._spans is None or self._spans[0] != nchunk:
            self._spans = (nchunk, equations.chunk_spans(self.neighbours, nchunk))
        return self._spans

    def _ensure_neighbours(self, p: Particles, dt: float) -> None:
        """Rebuild unless every particle stays within half the skin until the end of the step.

        On a decomposed run the decision is every process's (the domain's vote).
        """
        t0 = time.perf_counter()
        v_half = largest_norm(p.v) + 0.5 * dt * largest_norm(p.accel)
        moved = max_displacement(p.x, p.x_build) + dt * v_half
        self.timings["neighbours"] += time.perf_counter() - t0
        if self.domain.needs_rebuild(2.0 * moved >= self._skin):
            self._build(p)

    def _gather(self, p: Particles, names) -> list[np.ndarray]:
        """Owned arrays followed by the halo's and the mirror ghosts' (no copy without ghosts).

        The halo is refreshed on every call (collective on a decomposed run).
        """
        halo = self.domain.halo_rows(p, names)
        if self.ghosts is not None and len(self.ghosts):
            return self.ghosts.extend(p, names, halo)
        if halo is None:
            return [getattr(p, n) for n in names]
        return [np.concatenate([getattr(p, n), halo[n]]) for n in names]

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
        body, under the surface contact law, the one that reads them; 0 elsewhere) and
        ``p.crack`` (:func:`.equations.kinematics`,
        :func:`.equations.unit_normals`) for the stages that follow.
        """
        t0 = time.perf_counter()
        f, _ = self._pair_arrays(p)
        pairs = self.neighbours
        nchunk, spans = self._chunks()
        moments = plain = None
        if self.params.use_correction:
            moments = np.empty((len(p), 6))
            plain = self._plain
        cracks = bool(np.any(f.state & (OPEN | ERODED)))
        L, KG, C = equations.kinematics(pairs, f, self._kid, nchunk, self._normal_slots, cracks,
                                        spans, moments, plain)
        if moments is not None:
            B = equations.correction_from_moments(moments, plain, nchunk)
            equations.correct_gradient(L, B)
            self._correction = (self.steps, B)
        p.normal, p.flatness, p.crack = equations.unit_normals(KG, self._normal_slots, C, p.h)
        D, W = equations.strain_rate_and_spin(L)
        rho_dot = equations.continuity_rate(p.rho, L)
        self.timings["forces"] += time.perf_counter() - t0
        return KinematicRates(L, D, W, rho_dot)

    def force_rates(self, p: Particles, v: np.ndarray | None = None) -> ForceRates:
        """Accelerations (SPH stress + contact) and heating rates of the current state.

        ``v`` (N, 3), if given, is the velocity the AV and the contact damping see instead of
        ``p.v`` (its ghosts included): the step passes the end-of-step predictor
        v_{n+1/2} + dt/2 a_n, so that the dissipated power is centred where the force acts
        (second order in dt).
        """
        t0 = time.perf_counter()
        replaced = {} if v is None else {"v": v}
        extra = {equations.AV_BULK: ("q_bulk", "strain_rate"),
                 equations.AV_BALSARA: ("balsara",)}.get(self._av, ())
        if self.params.use_correction:  # the step's kinematic stage's B, in the same exchange
            replaced["correction"] = self._stage_correction()
            extra = (*extra, "correction")
        source = _WithArrays(p, **replaced) if replaced else p
        f, (pressure, S, *visc) = self._pair_arrays(source, ("pressure", "S", *extra))
        B = visc.pop() if self.params.use_correction else None
        sigma = equations.total_stress(pressure, S)
        R = equations.artificial_stress(sigma, f.rho, self.params.art_stress_eps,
                                        equations.n_chunks())
        rate = _NO_RATE
        if self._av == equations.AV_BULK:
            visc, rate = visc[0] / f.rho**2, visc[1]  # q / rho^2: the momentum sum's pressure
        elif self._av == equations.AV_BALSARA:
            visc = visc[0]
        else:
            visc = _NO_VISC
        nchunk, spans = self._chunks()
        accel, diss, av = equations.momentum_rate(self.neighbours, f, sigma, R, visc, rate,
                                                  self._momentum, self._kid, nchunk, B, spans)
        if self._colour:
            a_c, heat_c, spring = self._colour_contact(source, f)
        else:
            a_c, heat_c, spring = contact.contact_rate(self.neighbours, f, self._contact,
                                                       nchunk, spans)
        accel += a_c
        if self.wall is not None:
            a_w, heat_w = wall.wall_rate(f.x, f.v, f.m, f.h, f.sound_speed, len(p), self.wall)
            accel += a_w
            heat_c = heat_c + heat_w
        self.timings["forces"] += time.perf_counter() - t0
        return ForceRates(accel, diss, av, heat_c, float(spring.sum()))

    def _stage_correction(self) -> np.ndarray:
        """B (n_owned, 6) of this step's kinematic stage, which the force stage uses.

        I in the rows it leaves plain (:meth:`_plain_rows`). The kinematic stage sums the
        moments inside its pair loop, at the midpoint positions; the force stage half a step
        later uses that B (one moment sum per step: a pass of its own cost a third of the
        step). The force stays antisymmetric per pair whichever B it uses, so momentum is
        exact; the energy budget pairs the force with the velocity gradient as before.
        """
        if self._correction is None or self._correction[0] != self.steps:
            raise RuntimeError("the force stage needs the kinematic stage of its step first")
        return self._correction[1]

    def _colour_contact(self, p, f: PairArrays, accelerations: bool = True):
        """The colour law's (accel, heat, spring energy per row) (:mod:`.contact`).

        Each owned row's load comes from its colour sums; the ghosts' loads are gathered from
        their owners (one more halo exchange) before the force loop. ``accelerations=False``
        skips both (the spring energy alone).
        """
        nchunk = equations.n_chunks()
        load, heat, spring = contact.colour_load(self.neighbours, f, self._contact, self._near,
                                                 self._slots, p.mat, self._c0, nchunk)
        if not accelerations:
            return None, heat, spring
        (loads,) = self._gather(_WithArrays(p, contact_load=load), ("contact_load",))
        accel = contact.colour_rate(self.neighbours, f, self._contact, self._near, self._slots,
                                    loads, nchunk)
        return accel, heat, spring

    # -- step ----------------------------------------------------------------------------------
    def stable_dt(self, p: Particles) -> float:
        """CFL step [s]: cfl min_i h_i / (c_i + |v_i| + s_i), the smallest over the processes.

        s_i = 1.2 beta h_i max(0, -div v_i) for the pair viscosities (the quadratic term of
        Monaghan's signal speed; the alpha c term is left out as before); for the bulk
        viscosity s_i = 2 c_q h_i max(0, -div v_i), c_q = 3/14 beta, from the hydrocode step
        h / (Q + sqrt(Q^2 + c^2)) >= h / (c + 2 Q), Q = c_q h |div v|. Its linear term needs no
        share: as a viscosity nu = c_l c h it limits dt to h^2 / (6 nu) = 0.56 h / c (c_l = 0.3),
        above the CFL step 0.3 h / c. The first call initialises the solver.
        """
        self._require_initialised(p)
        if self._av == equations.AV_BULK:
            k = 2.0 * equations.BULK_QUADRATIC_PER_BETA * self.params.beta
        else:
            k = 1.2 * self.params.beta
        t = equations.smallest_signal_time(p.h, p.sound_speed, p.v, p.div_v, k)
        return self.domain.global_min(self.params.cfl * t)

    def step(self, p: Particles, dt: float) -> None:
        """Advance the particles ``p`` in place by ``dt`` [s] (see the module docstring).

        At a neighbour-list rebuild the domain may redistribute the particles, so on a decomposed
        run ``p`` may change length (and :attr:`ids` with it).
        """
        if not dt > 0:
            raise ValueError(f"time step must be positive, got {dt}")
        self._require_initialised(p)
        with self._threads(len(p)):
            self._step(p, dt)

    def _step(self, p: Particles, dt: float) -> None:
        self._ensure_neighbours(p, dt)
        self._kick(p, 0.5 * dt)
        self._drift(p, 0.5 * dt)
        kin = self.kinematic_rates(p)
        sigma_n, rho_mid, plastic = self._advance_material(p, kin, dt)
        self._update_viscosity(p, kin)
        self._drift(p, 0.5 * dt)
        v_end = pointwise.kicked(p.v, p.accel, 0.5 * dt, p.fixed)
        forces = self.force_rates(p, v=v_end)
        self._advance_energy(p, kin, forces, sigma_n, rho_mid, plastic, dt)
        p.accel = forces.accel
        pointwise.zero_fixed(p.accel, p.fixed)
        self._kick(p, 0.5 * dt)
        self.steps += 1
        self.time += dt
        # the force stage ran at the end-of-step positions, which the budget then reads
        self._spring = (self.steps, p.x, forces.contact_spring)

    def _kick(self, p: Particles, dt: float) -> None:
        t0 = time.perf_counter()
        pointwise.kick(p.v, p.accel, dt, p.fixed)
        self.timings["integration"] += time.perf_counter() - t0

    def _drift(self, p: Particles, dt: float) -> None:
        t0 = time.perf_counter()
        pointwise.drift(p.x, p.v, dt)  # fixed particles have v = 0
        self.timings["integration"] += time.perf_counter() - t0

    def _advance_material(self, p: Particles, kin: KinematicRates, dt: float):
        """Density and stress over dt from the midpoint kinematics.

        Returns (sigma_n, rho_mid, plastic): the stress at the start of the step, the midpoint
        density and the step's specific plastic work.
        """
        t0 = time.perf_counter()
        sigma_n = equations.total_stress(p.pressure, p.S)
        rho_mid, e_pred, p.div_v = pointwise.advance_density(p.rho, kin.rho_dot, p.e, sigma_n,
                                                             kin.D, kin.L, dt)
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
        return sigma_n, rho_mid, plastic

    def _update_viscosity(self, p: Particles, kin: KinematicRates) -> None:
        """The per-particle AV state the force stage reads: bulk q or Balsara's factor."""
        t0 = time.perf_counter()
        if self._av == equations.AV_BULK:
            p.q_bulk = equations.bulk_viscosity(kin.L, p.rho, p.h, p.sound_speed,
                                                self.params.alpha, self.params.beta)
            p.strain_rate = kin.D
        elif self._av == equations.AV_BALSARA:
            p.balsara = equations.balsara_factor(kin.L, p.sound_speed, p.h,
                                                 self.params.balsara_eps)
        self.timings["forces"] += time.perf_counter() - t0

    def _erode(self, p: Particles) -> None:
        """Mark eroded the particles whose plastic strain reached their erosion strain."""
        if np.isfinite(self._erosion).any():
            p.eroded |= p.eps_p >= self._erosion[p.mat]

    def _advance_energy(self, p, kin, forces, sigma_n, rho_mid, plastic, dt) -> None:
        """Internal energy and the budget's counters over the step (:mod:`.energy`)."""
        t0 = time.perf_counter()
        energy.advance_energy(dt, sigma_n, p.pressure, p.S, kin.D, rho_mid, plastic, p.mat,
                              self.material_params, forces.dissipation, forces.av_heating,
                              forces.contact_heating, p.e, p.heat_rate, p.av_work,
                              p.art_stress_work, p.contact_work, p.pressure_work,
                              p.failure_release)
        self.timings["integration"] += time.perf_counter() - t0

    # -- diagnostics ---------------------------------------------------------------------------
    def contact_spring_energy(self, p: Particles) -> float:
        """Energy stored in the contact springs of this process's particles now [J]."""
        self._require_initialised(p)
        f, _ = self._pair_arrays(p)
        if self._colour:
            return float(self._colour_contact(p, f, accelerations=False)[2].sum())
        return float(contact.contact_energy(self.neighbours, f, self._contact))

    def _spring_energy_now(self, p: Particles) -> float:
        """:meth:`contact_spring_energy`, from the last force stage when it ran at this state.

        The spring energy reads positions, masses, sound speeds, normals and the pair state,
        none of which changes between a step's force stage and its end.
        """
        if self._spring is not None and self._spring[0] == self.steps and self._spring[1] is p.x:
            return self._spring[2]
        return self.contact_spring_energy(p)

    def energy_budget(self, p: Particles) -> dict[str, float]:
        """Energies [J]: kinetic, internal, contact spring, their sum ``total``, and the budget.

        The internal energy's parts (module docstring): ``plastic_work``, ``av_work``,
        ``art_stress_work``, ``contact_work``, ``pressure_work``, ``failure_release``, and
        ``elastic_shear``, the shear strain energy stored in S now, sum m S:S / (4 G rho) with G
        of the particle's material (slot ``SHEAR``); ``unaccounted`` is the internal energy less
        their sum (for particles that started with e = 0). The contact spring energy includes
        the push wall's (:mod:`solver.sph.wall`).

        With symmetry planes these are the energies of the modelled part only; on a decomposed
        run they are summed over the domain's processes.
        """
        sums = dict(zip(energy.SUMS, energy.energy_sums(
            p.m, p.v, p.e, p.S, p.rho, p.mat, self.material_params, p.plastic_work, p.av_work,
            p.art_stress_work, p.contact_work, p.pressure_work, p.failure_release), strict=True))
        kinetic, internal = sums.pop("kinetic"), sums.pop("internal")
        parts = {name: float(value) for name, value in sums.items()}
        spring = self._spring_energy_now(p)
        if self.wall is not None:
            spring += float(wall.wall_energy(p.x, p.m, p.h, p.sound_speed, len(p), self.wall))
        local = {
            "kinetic": kinetic,
            "internal": internal,
            **parts,
            "unaccounted": internal - sum(parts.values()),
            "contact_spring": spring,
            "total": kinetic + internal + spring,
        }
        total = self.domain.global_sum(np.array(list(local.values())))
        return {k: float(v) for k, v in zip(local, total, strict=True)}

    def phase_fractions(self) -> dict[str, float]:
        """Share of the measured wall time spent in each phase."""
        total = sum(self.timings.values()) or 1.0
        return {k: v / total for k, v in self.timings.items()}


__all__ = ["ForceRates", "KinematicRates", "Solver", "GHOST_FIELDS"]
