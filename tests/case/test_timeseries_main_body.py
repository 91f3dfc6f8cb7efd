"""The time series follows the projectile's main body, not the debris the crack rule sets free."""

import numpy as np
import pytest

from solver.geometry import PROJECTILE
from solver.sph.domain import SingleDomain
from solver.sph.lattice import box
from solver.timeseries import GlobalTracker


class _Solver:
    """What a tracker row reads of a solver: the domain, the step counters, the energies."""

    domain = SingleDomain()
    steps, time = 1, 1e-6

    def energy_budget(self, p):
        return {"total": 0.0}


def _projectile_with_debris(n_debris):
    # a 4 x 4 x 10 mm rod moving at 376 m/s in -z, past a back face at z = -20 mm; the
    # top n_debris particles are fully failed and thrown back at +100 m/s (as seen in the
    # 6/4 mm, 866 m/s sweep run)
    p = box((0, 0, -40e-3), (4e-3, 4e-3, -30e-3), 1e-3, 7850.0, body=PROJECTILE,
            velocity=(0, 0, -376.0))
    top = np.argsort(p.x[:, 2])[len(p) - n_debris:]
    p.damage[top] = 1.0
    p.v[top, 2] = 100.0
    p.x[top, 2] += 60e-3  # far behind, above the target's front face
    return p, top


def test_debris_neither_holds_the_tail_nor_slows_the_mean():
    p, top = _projectile_with_debris(4)  # 4 of 160 particles: 2.5 %, above the 0.99 quantile
    row = GlobalTracker(half_plane=0.5e-3).row(_Solver(), p, 1e-8)
    intact = np.ones(len(p), bool)
    intact[top] = False
    assert row["v_proj"] == pytest.approx(376.0)                  # the rod's own speed
    assert row["z_tail"] <= p.x[intact, 2].max() + 1e-12          # the rod's tail, below -20 mm
    assert row["z_tail"] < -20e-3
    # the mass average over all particles, debris included, would be off by 3 %:
    v_all = -np.sum(p.m * p.v[:, 2]) / np.sum(p.m)
    assert v_all == pytest.approx(376.0 - 476.0 * 4 / 160)


def test_a_wholly_failed_projectile_is_still_tracked():
    p, _ = _projectile_with_debris(0)
    p.damage[:] = 1.0
    row = GlobalTracker(half_plane=0.5e-3).row(_Solver(), p, 1e-8)
    assert row["v_proj"] == pytest.approx(376.0)


def test_intact_particles_left_at_the_entry_face_are_not_the_main_body():
    # as in the 6/4 mm, 800 m/s sweep run: a few particles of the rod's tail, not fully failed,
    # stay stuck in the crater at z = +1 mm while the rod has left the plate's back face; a
    # damage-based choice would keep them (and its tail quantile would sit above the front
    # face), the largest fragment does not
    p, top = _projectile_with_debris(4)
    p.damage[top] = 0.5
    p.v[top, 2] = 0.0
    p.x[top, 2] = 1e-3 + 1.6e-3 * np.arange(4)  # 1.6 mm apart: four pieces of their own
    row = GlobalTracker(half_plane=0.5e-3).row(_Solver(), p, 1e-8)
    assert row["v_proj"] == pytest.approx(376.0)
    assert row["z_tail"] < -20e-3
    intact_tail = np.quantile(p.x[p.damage < 1.0, 2], 0.99)
    assert intact_tail > 0.0  # what the damage-based choice reported


def test_row_helpers_are_numpy_masks_and_maxima():
    # the tracker's one-pass helpers against the numpy selections they replace
    from solver import results
    from solver.timeseries import _body_rows, _largest_von_mises

    rng = np.random.default_rng(3)
    n = 2000
    x, v, m = rng.standard_normal((n, 3)), 100 * rng.standard_normal((n, 3)), rng.random(n)
    body = rng.integers(0, 2, n).astype(np.int32)
    mat = rng.integers(0, 3, n).astype(np.int32)
    S = 1e8 * rng.standard_normal((n, 6))
    sel = body == PROJECTILE
    want = np.column_stack([x[sel], m[sel], m[sel] * v[sel, 2]])
    assert np.array_equal(_body_rows(x, m, v, body, PROJECTILE), want)
    assert _largest_von_mises(S, mat, 2) == results.von_mises(S[mat == 2]).max()
    assert _largest_von_mises(S, mat, 7) == 0.0            # no such material: 0, as before
    S[np.flatnonzero(mat == 2)[5], 3] = np.nan
    assert np.isnan(_largest_von_mises(S, mat, 2))         # numpy's max keeps a NaN
