"""The solver's seams: its domain, the explicit velocity of the force stage, particle counts."""

import numba
import numpy as np
import pytest

from solver.sph.domain import SingleDomain
from solver.sph.elastic import AL6061_ELASTIC
from solver.sph.integrator import PARTICLES_PER_THREAD, thread_count
from solver.sph.lattice import box

from .helpers import make_solver


def _block():
    p = box((0, 0, 0), (5e-3, 5e-3, 5e-3), 1e-3, 2703.0)
    p.v = np.random.default_rng(1).normal(size=p.v.shape) * 20.0
    return p


def test_a_changed_particle_count_is_refused_not_silently_reinitialised():
    p = _block()
    solver = make_solver([AL6061_ELASTIC])
    solver.step(p, solver.stable_dt(p))  # the first call initialises
    fewer = p.take(np.arange(len(p) - 1))
    for call in (solver.stable_dt, lambda q: solver.step(q, 1e-9),
                 solver.contact_spring_energy):
        with pytest.raises(ValueError, match="initialise"):
            call(fewer)
    assert solver.steps == 1
    solver.initialise(fewer)  # explicitly: a new particle set
    solver.step(fewer, solver.stable_dt(fewer))
    assert solver.steps == 2 and len(solver.ids) == len(fewer)


def test_force_rates_take_the_velocity_explicitly_and_leave_the_particles_alone():
    p = _block()
    solver = make_solver([AL6061_ELASTIC])
    solver.initialise(p)
    v_before = p.v
    v_other = p.v + 5.0
    given = solver.force_rates(p, v=v_other)
    assert p.v is v_before and not np.shares_memory(p.v, v_other)
    q = p.copy()
    q.v = v_other
    plain = make_solver([AL6061_ELASTIC])
    plain.initialise(q)
    stored = plain.force_rates(q)
    for name in ("accel", "dissipation", "av_heating", "contact_heating"):
        np.testing.assert_array_equal(getattr(given, name), getattr(stored, name), err_msg=name)


def test_single_domain_communicates_nothing():
    d = SingleDomain()
    p = _block()
    ids = np.arange(len(p))
    moved = d.redistribute(p, ids)
    assert moved.ids is ids and not moved.changed
    with pytest.raises(ValueError):
        d.redistribute(p, ids[1:])
    assert d.needs_rebuild(True) and not d.needs_rebuild(False)
    assert d.halo_rows(p) is None
    assert d.global_min(2.0) == 2.0 and d.global_max(3.0) == 3.0
    np.testing.assert_array_equal(d.global_sum([1.0, 2.0]), [1.0, 2.0])
    np.testing.assert_array_equal(d.allgather(np.array([4.0])), [4.0])


def test_small_problems_step_on_one_thread_and_numba_keeps_its_count():
    assert thread_count(10, 8) == 1
    assert thread_count(3 * PARTICLES_PER_THREAD, 2) == 2  # the user's bound caps it
    assert thread_count(3 * PARTICLES_PER_THREAD, 8) == 3
    p = _block()
    solver = make_solver([AL6061_ELASTIC])
    before = numba.get_num_threads()
    solver.step(p, solver.stable_dt(p))
    assert solver.threads == 1 and numba.get_num_threads() == before
