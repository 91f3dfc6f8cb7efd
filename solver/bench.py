"""Throughput of the default impact case: particle-steps per second split by phase.

``python -m solver bench`` runs the case through the time loop of ``run``
(:class:`solver.run.CaseRun`: the same particles, solver, time step, time series and stopping
rules; the paper's 3/7 mm case by default, full 100 mm plate at 1 mm spacing: about 100k
particles), for some untimed steps into the impact and then blocks of timed steps, and reports
the best block (the machine may be shared) with the solver's own phase timers (neighbours,
forces, material update, integration) and the rest of the loop (the time step and the time
series row). The numba compile time is the first step's wall time in a fresh interpreter with
an empty numba cache.
"""

from __future__ import annotations

import os
import resource
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass

from solver.config import Case
from solver.run import CaseRun


@dataclass(frozen=True)
class BenchResult:
    """One benchmark: particle count, timed steps and the best block's numbers."""

    particles: int
    steps: int
    wall_s: float
    phases_s: dict
    threads: int
    first_step_s: float
    pairs: int = 0            # listed pairs (half neighbour list) at the end
    peak_rss_bytes: int = 0   # the process's peak resident memory
    base_rss_bytes: int = 0   # its resident memory before the case was set up
    physics: dict | None = None  # the numerical options the run used (:data:`PHYSICS`)
    jit_compiles: int = 0     # functions numba compiled in this process during the run

    @property
    def rate(self) -> float:
        """Particle-steps per second of the best block."""
        return self.particles * self.steps / self.wall_s

    @property
    def ns_per_pair(self) -> float:
        """Wall time of the ``forces`` phase per listed pair and step (ns; both pair loops)."""
        return self.phases_s.get("forces", 0.0) / self.steps / max(self.pairs, 1) * 1e9

    @property
    def bytes_per_particle(self) -> float:
        """Peak resident memory added by the run, per particle (bytes).

        Includes the compiler's working memory when numba compiled during the run
        (:attr:`jit_compiles` > 0, a cold or stale cache): 5,775 bytes against 2,498 with a warm
        cache for the default case on two threads. Only a run with no compile measures the
        particles' memory.
        """
        return (self.peak_rss_bytes - self.base_rss_bytes) / self.particles

    @property
    def other_s(self) -> float:
        """Wall time of the best block outside the solver's phases (s).

        The time step, the time series row and the hooks.
        """
        return self.wall_s - sum(self.phases_s.values())


#: the :class:`~solver.sph.SPHParameters` that say which physics a benchmark ran
PHYSICS = ("kernel", "av", "use_correction", "correct_ceramics", "correction_scope",
           "contact_normal", "contact_friction", "crack_opening", "art_stress_eps", "skin")


def resident_bytes() -> int:
    """Resident memory of this process now (bytes; Linux ``/proc``, else the peak so far)."""
    try:
        with open("/proc/self/statm") as f:
            return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")
    except OSError:
        return peak_resident_bytes()


def peak_resident_bytes() -> int:
    """Peak resident memory of this process (bytes; ru_maxrss is in KiB on Linux)."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024


def count_compiles(fn, *args, **kwargs):
    """``(fn(*args, **kwargs), n)``: n functions that numba compiled meanwhile (cache misses).

    Numba fires its ``numba:compile`` event only when it compiles (not on a cache hit).
    """
    from numba.core import event

    with event.install_recorder("numba:compile") as recorder:
        result = fn(*args, **kwargs)
    return result, sum(1 for _, ev in recorder.buffer if ev.is_start)


def run_bench(case: Case, steps: int = 20, warm: int = 20, repeat: int = 3) -> BenchResult:
    """Time ``repeat`` blocks of ``steps`` steps of the run loop; keep the best block.

    The blocks follow ``warm`` untimed steps, after the first step (which compiles).
    """
    if min(steps, repeat) < 1 or warm < 0:
        raise ValueError("steps and repeat must be >= 1 and warm >= 0")
    base = resident_bytes()
    run, setup_compiles = count_compiles(CaseRun, case)
    marks = []  # (wall clock, phase timers) at the t = 0 row and after every step

    def on_step(_row):
        marks.append((time.perf_counter(), dict(run.solver.timings)))

    total = 1 + warm + repeat * steps
    _, run_compiles = count_compiles(run.run, on_step=on_step, progress=False, max_steps=total)
    if len(marks) < total + 1:
        raise ValueError(f"the case ended after {len(marks) - 1} steps; the benchmark needs "
                         f"{total}: give a later end time")
    best = None
    for block in range(repeat):
        start = 1 + warm + block * steps
        (t0, before), (t1, after) = marks[start], marks[start + steps]
        if best is None or t1 - t0 < best[0]:
            best = (t1 - t0, {k: after[k] - before[k] for k in after})
    return BenchResult(particles=run.initial.n, steps=steps, wall_s=best[0], phases_s=best[1],
                       threads=run.solver.threads, first_step_s=marks[1][0] - marks[0][0],
                       pairs=int(run.solver.neighbours.offsets[-1]),
                       peak_rss_bytes=peak_resident_bytes(), base_rss_bytes=base,
                       physics={k: getattr(run.solver.params, k) for k in PHYSICS},
                       jit_compiles=setup_compiles + run_compiles)


def cold_compile_seconds(argv: list[str]) -> float:
    """First-step wall time (s) of ``bench`` in a fresh interpreter with an empty numba cache."""
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        out = subprocess.run([sys.executable, "-m", "solver", "bench", *argv, "--steps", "1",
                              "--warm", "0", "--repeat", "1", "--no-compile", "--json"],
                             env=env, check=True, capture_output=True, text=True)
    import json

    return float(json.loads(out.stdout)["first_step_s"])
