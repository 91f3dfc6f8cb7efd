"""``python -m solver bench`` reports numbers that add up (no timing thresholds)."""

import json
import subprocess
import sys

import pytest


def bench(*args):
    return subprocess.run([sys.executable, "-m", "solver", "bench", *args], capture_output=True,
                          text=True, timeout=300, env={"NUMBA_NUM_THREADS": "1",
                                                       **__import__("os").environ})


def test_bench_json_is_consistent():
    out = bench("--spacing-mm", "1", "--plate-mm", "24", "--quarter", "--steps", "2", "--warm",
                "1", "--repeat", "1", "--no-compile", "--json")
    assert out.returncode == 0, out.stderr
    r = json.loads(out.stdout)
    # quarter of a 24 mm plate at 1 mm: 12 x 12 columns x 10 planes = 1440 target particles, plus
    # the quarter projectile (more than 30 particles for a 6.35 mm radius, 15 mm long)
    assert r["particles"] > 1440 + 30
    assert r["particle_steps_per_s"] == pytest.approx(r["particles"] * r["steps"] / r["wall_s"])
    phases = sum(r["phases_ms_per_step"].values()) * r["steps"] / 1e3
    assert 0.5 * r["wall_s"] < phases <= 1.01 * r["wall_s"]
    assert set(r["phases_ms_per_step"]) == {"neighbours", "forces", "material", "integration"}
    assert r["cold_compile_s"] is None
    assert r["pairs"] > r["particles"] and r["ns_per_pair"] > 0
    assert r["peak_rss_bytes"] > 0 and r["bytes_per_particle"] > 0
    assert r["physics"]["av"] == "bulk" and r["physics"]["contact_normal"] == "colour"


def test_bench_bad_arguments_exit_2():
    out = bench("--steps", "0")
    assert out.returncode == 2 and "--steps" in out.stderr
