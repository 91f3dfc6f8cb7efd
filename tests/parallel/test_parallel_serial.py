"""Rank-agnostic logic of the decomposition layer, checked in one process."""

import itertools

import numpy as np
import pytest

from solver.parallel import Halo, build_halo, migrate, rcb, threads_for
from solver.parallel.decomposition import imbalance, should_rebalance


def random_cloud(n, seed=0):
    rng = np.random.default_rng(seed)
    # clustered: a dense "projectile" above a flat "plate", as in the impact case
    plate = rng.uniform([-0.05, -0.05, -0.01], [0.05, 0.05, 0.0], size=(n - n // 5, 3))
    proj = rng.uniform([-0.006, -0.006, 0.0], [0.006, 0.006, 0.015], size=(n // 5, 3))
    return np.vstack([plate, proj])


@pytest.mark.parametrize("n_parts", [1, 2, 3, 4, 7, 8])
def test_rcb_balances_counts_of_a_random_cloud(n_parts):
    x = random_cloud(20000)
    dec = rcb(x, n_parts)
    counts = np.bincount(dec.owner(x), minlength=n_parts)
    assert counts.sum() == len(x) and (dec.owner(x) >= 0).all()
    # continuous coordinates: each box within a few particles of N / P
    assert np.abs(counts - len(x) / n_parts).max() <= 3, counts


def test_rcb_weights_balance_cost_not_count():
    x = random_cloud(20000, seed=1)
    w = np.where(x[:, 0] > 0.02, 4.0, 1.0)  # one side of the plate costs 4 x (e.g. damaged)
    dec = rcb(x, 4, weights=w)
    owner = dec.owner(x)
    cost = np.bincount(owner, weights=w, minlength=4)
    assert np.abs(cost / cost.mean() - 1).max() < 2e-3
    counts = np.bincount(owner, minlength=4)
    assert counts.max() / counts.min() > 1.2  # so counts are not what got balanced


def test_rcb_boxes_tile_the_domain():
    x = random_cloud(5000, seed=2)
    dec = rcb(x, 6)
    lo, hi = dec.finite_boxes()
    domain = np.prod(dec.bounds[1] - dec.bounds[0])
    assert np.isclose(np.prod(hi - lo, axis=1).sum(), domain, rtol=1e-12)
    for a, b in itertools.combinations(range(6), 2):  # pairwise overlap volume zero
        overlap = np.clip(np.minimum(hi[a], hi[b]) - np.maximum(lo[a], lo[b]), 0, None)
        assert np.prod(overlap) == 0.0
    # every point of space, inside the domain or far outside it, has exactly one owner
    probe = np.random.default_rng(3).uniform(-1.0, 1.0, size=(20000, 3))
    inside = ((probe[:, None, :] >= dec.lo[None]) & (probe[:, None, :] < dec.hi[None])).all(-1)
    assert (inside.sum(axis=1) == 1).all()
    np.testing.assert_array_equal(dec.owner(probe), inside.argmax(axis=1))


def test_rcb_on_a_lattice_splits_between_planes():
    g = (np.arange(40) + 0.5) * 1e-3
    x = np.stack(np.meshgrid(g, g[:20], g[:10], indexing="ij"), -1).reshape(-1, 3)
    dec = rcb(x, 4)
    counts = np.bincount(dec.owner(x), minlength=4)
    # 40 x 20 x 10 lattice: cut x at 20 planes, then x again at 10: 2000 each, exactly
    np.testing.assert_array_equal(counts, [2000] * 4)
    # and half way between lattice planes (19.5 | 20.5 mm, 9.5 | 10.5 mm): symmetric halos
    faces = np.unique(np.concatenate([dec.lo[:, 0], dec.hi[:, 0]]))
    np.testing.assert_allclose(faces[np.isfinite(faces)], [10e-3, 20e-3, 30e-3], rtol=1e-12)


def test_owner_of_nan_is_minus_one():
    dec = rcb(random_cloud(100), 2)
    assert dec.owner(np.array([[np.nan, 0.0, 0.0]]))[0] == -1


def test_rcb_refuses_bad_input():
    with pytest.raises(ValueError):
        rcb(np.zeros((0, 3)), 2)
    with pytest.raises(ValueError):
        rcb(random_cloud(10), 0)


def test_serial_paths_are_no_ops():
    x = random_cloud(1000)
    fields = {"x": x, "m": np.ones(len(x))}
    dec = rcb(x, 1)
    assert migrate(fields, dec, None) is fields
    halo = build_halo(x, dec, 1e-3, None)
    assert isinstance(halo, Halo) and halo.n_ghost == 0 and halo.n_total == len(x)
    ext = halo.extend(fields)
    np.testing.assert_array_equal(ext["x"], x)
    halo.exchange(ext, ["x"])  # nothing to do, must not fail
    assert imbalance(123, None) == 0.0 and not should_rebalance(5, None)


def test_threads_per_rank_never_oversubscribe():
    assert threads_for(cores=2, ranks_on_node=2) == 1
    assert threads_for(cores=2, ranks_on_node=1) == 2
    assert threads_for(cores=16, ranks_on_node=3) == 5
    assert threads_for(cores=2, ranks_on_node=4) == 1
    assert threads_for(cores=64, ranks_on_node=8, bound_cores=4) == 4
    for cores, ranks in itertools.product(range(1, 33), range(1, 33)):
        t = threads_for(cores, ranks)
        assert t >= 1 and (ranks * t <= cores or t == 1)


def test_packed_rows_travel_segment_by_segment():
    # pack_rows / unpack_rows with per-rank segments: each segment occupies counts[r] rows'
    # worth of bytes where Alltoallv sends it, and unpacks to exactly its own rows
    from solver.parallel.comm import pack_rows, row_bytes, unpack_rows

    rng = np.random.default_rng(5)
    n = 50
    arrays = [rng.standard_normal((n, 3)), rng.integers(-9, 9, n).astype(np.int32),
              rng.random(n) < 0.5, rng.standard_normal((n, 6)), rng.standard_normal(n)]
    index = rng.choice(n, 17, replace=False)
    counts = np.array([5, 0, 12])
    buf = pack_rows(arrays, index, counts)
    width = sum(row_bytes(a) for a in arrays)
    assert buf.shape == (17, width)
    outs = [np.empty((17, *a.shape[1:]), a.dtype) for a in arrays]
    unpack_rows(buf, outs, counts)
    for out, a in zip(outs, arrays, strict=True):
        assert np.array_equal(out, a[index])
    # the last segment alone: its bytes are rows 5..17 of the buffer, as one rank receives them
    tail = [np.empty((12, *a.shape[1:]), a.dtype) for a in arrays]
    unpack_rows(buf[5:], tail, counts[2:])
    for out, a in zip(tail, arrays, strict=True):
        assert np.array_equal(out, a[index[5:]])
    with pytest.raises(ValueError, match="add up to 16 rows, not 17"):
        pack_rows(arrays, index, [5, 11])
