"""The MPI domain on one rank (no MPI): a solver on it must be the serial solver exactly."""

import numpy as np
import pytest

from solver.config import load_case
from solver.parallel import MPIDomain
from solver.parallel.comm import allgather_rows, gather_by_id, world_comm
from solver.parallel.domain import replace_particles
from solver.run import run_case
from solver.sph import MirrorGhosts, Particles, quarter_planes
from solver.sph.boundaries import GHOST_FIELDS

CASE = "solver/data/cases/quick.toml"


def _cloud(n=400, seed=3):
    rng = np.random.default_rng(seed)
    p = Particles.allocate(n)
    p.x = rng.uniform([0, 0, -0.01], [0.02, 0.02, 0.0], size=(n, 3))
    p.v = rng.normal(size=(n, 3))
    p.S = rng.normal(size=(n, 6))
    p.m = rng.uniform(1, 2, n)
    p.rho = rng.uniform(1, 2, n)
    p.h = np.full(n, 1e-3)
    return p


def test_one_rank_ghosts_are_the_mirror_ghosts():
    p = _cloud()
    ref = MirrorGhosts(quarter_planes())
    ref.select(p, 3e-3)
    domain = MPIDomain(None)
    domain.redistribute(p, np.arange(len(p)))
    domain.select_halo(p, 3e-3)
    mine = MirrorGhosts(quarter_planes())
    mine.select(p, 3e-3, halo=domain.halo_rows(p))
    assert len(mine) == len(ref) > 0
    a, b = ref.fill(p), mine.fill(p, domain.halo_rows(p))
    for name in GHOST_FIELDS:
        np.testing.assert_array_equal(a[name], b[name], err_msg=name)


def test_one_rank_has_no_halo():
    p = _cloud()
    domain = MPIDomain(None)
    domain.redistribute(p, np.arange(len(p)))
    domain.select_halo(p, 3e-3)
    assert domain.halo_rows(p) is None  # so the solver gathers no halo, as on a single domain


def test_decomposed_solver_on_one_rank_is_the_core_solver_bit_for_bit():
    # the core solver (solver.sph.Solver with mirror ghosts on its single domain), stepped by
    # hand, against the same solver on the MPI domain of one rank (redistribution, rebuild vote
    # and reductions included), each from its own copy of the initial particles, each with its
    # own time step
    from solver.geometry import build_particles
    from solver.materials import pack_materials
    from solver.run import make_particles, make_solver
    from solver.sph import Solver

    case = load_case(CASE)
    ps = build_particles(case)
    core_p, dec_p = make_particles(ps), make_particles(ps)
    core = make_solver(case, ps)
    dec = Solver(core.params, pack_materials(list(ps.materials)),
                 ghosts=MirrorGhosts(quarter_planes()), domain=MPIDomain(None))
    core.initialise(core_p)
    dec.initialise(dec_p, np.arange(ps.n, dtype=np.int64))
    assert not np.shares_memory(core_p.v, dec_p.v)
    for _ in range(150):  # into the impact (the projectile starts one spacing above the plate)
        dt = core.stable_dt(core_p)
        assert dec.stable_dt(dec_p) == dt
        core.step(core_p, dt)
        dec.step(dec_p, dt)
    assert dec.rebuilds == core.rebuilds > 10
    order = np.argsort(dec.ids)
    for name in ("x", "v", "rho", "e", "S", "damage"):
        np.testing.assert_array_equal(getattr(dec_p, name)[order], getattr(core_p, name),
                                      err_msg=name)
    assert np.abs(core_p.v[ps.body == 0, 2]).min() < 675.0  # the impact has begun


def test_run_case_snapshots_name_every_particle_once():
    case = load_case(CASE, {"end_us": 4.0, "output_us": 2.0})
    snaps = []
    summary = run_case(case, progress=False,
                       on_snapshot=lambda t, k, f: snaps.append((t, k, f["id"].copy())))
    assert [k for _, k, _ in snaps][0] == 0 and len(snaps) == 3  # 0, 2, 4 us
    for _, _, ids in snaps:
        assert np.array_equal(np.sort(ids), np.arange(summary.particles))


def test_world_comm_is_none_outside_a_launcher():
    assert world_comm({}) is None


def test_replace_particles_changes_the_count_and_checks_shapes():
    p = _cloud(10)
    fields = p.take(np.arange(4)).fields()
    replace_particles(p, fields)
    assert len(p) == 4 and p.S.shape == (4, 6)
    fields["S"] = np.zeros((3, 6))
    with pytest.raises(ValueError, match="'S'"):
        replace_particles(p, fields)


def test_serial_gathers():
    ids = np.array([2, 0, 1])
    out = gather_by_id(None, ids, {"a": np.array([20.0, 0.0, 10.0])}, 3)
    np.testing.assert_array_equal(out["a"], [0.0, 10.0, 20.0])
    np.testing.assert_array_equal(allgather_rows(None, np.array([1.0, 2.0])), [1.0, 2.0])
