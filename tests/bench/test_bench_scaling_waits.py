"""``benchmarks/bench_scaling.py --waits``: the waits from the ranks' sync-point marks, by hand."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

_PATH = Path(__file__).resolve().parents[2] / "benchmarks" / "bench_scaling.py"


def _bench_scaling():
    spec = importlib.util.spec_from_file_location("bench_scaling", _PATH)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _marks(phases, points):
    """Each rank's (point, arrival, departure): a barrier holds every rank until the last."""
    marks = [[(points[0], 0.0, 0.0)] for _ in phases]
    t = 0.0
    for k, point in enumerate(points[1:]):
        arrivals = [t + d[k] for d in phases]
        t = max(arrivals)
        for r, a in enumerate(arrivals):
            marks[r].append((point, a, t))
    return marks


def test_waits_per_point_and_with_one_sync_per_step():
    points = ["time step minimum", "rebuild vote", "kinematic halo"] * 2 + ["time step minimum"]
    # rank 1 is slow in every phase of step 1 and fast in every phase of step 2
    phases = [[1.0, 1.0, 1.0, 1.0, 1.0, 1.0], [2.0, 2.0, 2.0, 0.0, 0.0, 0.0]]
    w = _bench_scaling()._waits(_marks(phases, points), steps=2)
    # now: rank 0 waits 1 s at each sync of step 1, rank 1 1 s at each of step 2: per point
    # 1 s over 2 steps = 500 ms per step
    for r in range(2):
        assert w["per_point"][r] == pytest.approx(
            {"rebuild vote": 500.0, "kinematic halo": 500.0, "time step minimum": 500.0})
    # one sync per step: step 1 sums 3 s against 6 s (rank 0 waits 3 s), step 2 3 s against
    # 0 s (rank 1 waits 3 s): 1.5 s per step each, the same waiting as with three syncs
    assert w["one_sync_per_step"] == pytest.approx([1500.0, 1500.0])


def test_waits_that_cancel_within_a_step():
    points = ["time step minimum", "rebuild vote", "kinematic halo"]
    # rank 0 slow in the first phase, rank 1 in the second, by the same 1 s: they cancel
    w = _bench_scaling()._waits(_marks([[2.0, 1.0], [1.0, 2.0]], points[:2] + [points[0]]), 1)
    assert w["one_sync_per_step"] == pytest.approx([0.0, 0.0])
    assert sum(w["per_point"][0].values()) == pytest.approx(1000.0)
    with pytest.raises(RuntimeError, match="different sync points"):
        _bench_scaling()._waits([[("a", 0, 0)], [("b", 0, 0)]], 1)
