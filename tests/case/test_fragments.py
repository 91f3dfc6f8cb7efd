"""Fragments: single-linkage pieces at the link length, and the heaviest one."""

import numpy as np
import pytest
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from solver.fragments import fragment_roots, largest_fragment
from solver.sph.lattice import box


def _scipy_labels(x, link):
    pairs = cKDTree(x).query_pairs(link, output_type="ndarray")
    graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(len(x),) * 2)
    return connected_components(graph, directed=False)[1]


def _same_partition(a, b):
    # two labellings are the same partition when each label of one maps to one label of the other
    pairs = set(zip(a.tolist(), b.tolist(), strict=True))
    return len(pairs) == len(set(a.tolist())) == len(set(b.tolist()))


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_pieces_equal_scipys_connected_components(seed):
    # random clusters: dense enough that many chains form, sparse enough for many pieces
    rng = np.random.default_rng(seed)
    x = rng.uniform(0.0, 20e-3, size=(600, 3))
    roots = fragment_roots(x, 1.5e-3)
    labels = _scipy_labels(x, 1.5e-3)
    assert 10 < len(set(labels.tolist())) < 600
    assert _same_partition(roots, labels)


def test_a_gap_of_half_a_spacing_splits_a_lattice():
    # two 1 mm lattices whose facing planes are 1.6 mm apart (a 0.6 mm gap) are two pieces at
    # the 1.5 mm link; 1.4 mm apart they are one
    a = box((0, 0, 0), (4e-3, 4e-3, 4e-3), 1e-3, 7850.0)
    top = a.x[:, 2].max()
    for gap, pieces in ((1.6e-3, 2), (1.4e-3, 1)):
        b = a.x + [0.0, 0.0, top - a.x[:, 2].min() + gap]
        roots = fragment_roots(np.vstack([a.x, b]), 1.5e-3)
        assert len(set(roots.tolist())) == pieces


def test_the_heaviest_piece_not_the_most_numerous():
    # 20 light particles in a row (1 mm apart) and a heavier pair far away
    chain = np.column_stack([np.zeros(20), np.zeros(20), np.arange(20) * 1e-3])
    pair = np.array([[1.0, 0.0, 0.0], [1.0, 0.0, 1e-3]])
    m = np.concatenate([np.full(20, 1.0), np.full(2, 11.0)])  # 20 kg vs 22 kg
    main = largest_fragment(np.vstack([chain, pair]), m, 1.5e-3)
    assert main.tolist() == [False] * 20 + [True, True]


def test_bad_input():
    assert largest_fragment(np.zeros((0, 3)), np.zeros(0), 1e-3).size == 0
    assert largest_fragment(np.zeros((1, 3)), np.ones(1), 1e-3).tolist() == [True]
    with pytest.raises(ValueError, match="link length"):
        largest_fragment(np.zeros((2, 3)), np.ones(2), 0.0)
