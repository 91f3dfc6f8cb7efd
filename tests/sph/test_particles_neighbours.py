"""Particle container round trips and the cell-list neighbour search against brute force."""

import numpy as np
import pytest

from solver.sph.lattice import box
from solver.sph.neighbours import build_neighbours
from solver.sph.particles import FIELDS, Particles


def test_fields_round_trip_concat_take_and_sort():
    a = box((0, 0, 0), (3e-3, 2e-3, 2e-3), 1e-3, 2700.0, body=0)
    b = box((0, 0, 5e-3), (2e-3, 2e-3, 6e-3), 1e-3, 7850.0, body=1, mat=1)
    p = Particles.concat([a, b])
    assert len(p) == len(a) + len(b) == 16
    f = p.fields()
    assert set(f) == set(FIELDS) and all(v.shape[0] == 16 for v in f.values())
    q = Particles.from_fields({k: v.copy() for k, v in f.items()})
    assert np.array_equal(q.x, p.x) and q.mat.dtype == np.int32
    t = p.take(p.body == 1)
    assert len(t) == 4 and np.all(t.mat == 1)
    rng = np.random.default_rng(0)
    q.reorder(rng.permutation(16))
    order = q.sort_by_cell(1e-3)
    key = np.lexsort((q.x[:, 0], q.x[:, 1], q.x[:, 2]))
    assert np.array_equal(key, np.arange(16))  # z-major, x fastest on this lattice
    assert order.shape == (16,)
    with pytest.raises(ValueError):
        q.x = np.zeros((3, 3))
    with pytest.raises(ValueError):
        Particles.from_fields({"x": np.zeros((2, 3))})


def _brute(x, h, n_owned, skin):
    pairs = set()
    for i in range(n_owned):
        r = np.sqrt(((x - x[i]) ** 2).sum(1))
        reach = (h + h[i]) + skin  # 2 * (h_i + h_j)/2
        for j in np.nonzero(r < reach)[0]:
            if j != i:
                pairs.add((i, int(j)))
    return pairs


@pytest.mark.parametrize("skin", [0.0, 0.3e-3])
@pytest.mark.parametrize("half", [True, False])
def test_neighbours_match_brute_force_with_ghosts(skin, half):
    rng = np.random.default_rng(1)
    n, g = 300, 80
    x = rng.uniform(0, 8e-3, size=(n + g, 3))
    x[n:, 0] -= 8e-3  # ghosts beside the owned region
    x[5] = (30e-3, 30e-3, 30e-3)  # a stray particle far away
    h = rng.uniform(0.8e-3, 1.3e-3, size=n + g)
    off, idx = build_neighbours(x, h, n, skin, half=half)
    assert off.shape == (n + 1,)
    rows = [(i, int(j)) for i in range(n) for j in idx[off[i]:off[i + 1]]]
    got = set(rows)
    assert len(rows) == len(got)  # no pair twice in a row
    expected = _brute(x, h, n, skin)
    if half:  # owned pairs once, in the lower row; owned-ghost pairs in the owned row
        expected = {(i, j) for i, j in expected if j > i}
    assert got == expected
    assert idx.max() >= n  # ghosts appear as neighbours


@pytest.mark.parametrize("capacity", [1, 9, 400])
def test_the_row_capacity_to_try_first_does_not_change_the_list(capacity):
    # too short (a second search), about right, too long: the same list, unsigned indices
    rng = np.random.default_rng(4)
    x = rng.uniform(0, 6e-3, size=(250, 3))
    h = rng.uniform(0.8e-3, 1.2e-3, size=250)
    off0, idx0 = build_neighbours(x, h, 200, 0.2e-3)
    off, idx = build_neighbours(x, h, 200, 0.2e-3, capacity=capacity)
    assert np.diff(off0).max() > 9  # so that 1 and 9 overflow
    assert np.array_equal(off, off0) and np.array_equal(idx, idx0)
    assert idx.dtype == np.uint32
