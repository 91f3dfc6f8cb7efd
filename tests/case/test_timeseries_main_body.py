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
