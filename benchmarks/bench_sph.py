"""SPH core throughput: particle-steps per second, split by phase, and numba compile time.

A steel 4340 cylinder (12.7 mm x 15 mm) at 675 m/s onto a bonded SiC (3 mm) / Al 6061-T651
(7 mm) square plate, full model, the paper's materials (solver.materials). The plate side is
chosen so that the total is about ``--particles``. Threads: NUMBA_NUM_THREADS.

    NUMBA_NUM_THREADS=2 python benchmarks/bench_sph.py --particles 100000 --steps 30
    python benchmarks/bench_sph.py --skin 0 0.1 0.2 0.4    # neighbour-list skin study
"""

from __future__ import annotations

import argparse
import math
import os
import subprocess
import sys
import tempfile
import time

import numba
import numpy as np

from solver.materials import get_material, pack_materials, update_points
from solver.sph import Solver, SPHParameters
from solver.sph.lattice import box
from solver.sph.particles import Particles


def impact_case(n_target: int) -> tuple[Particles, list]:
    mats = [get_material(n) for n in ("SiC", "Al6061-T651", "Steel4340")]
    radius, length, thickness = 6.35e-3, 15e-3, 10e-3
    # volume ~ n dx^3 with plate side 2.5 x the projectile diameter
    side = 2.5 * 2 * radius
    dx = ((side**2 * thickness + math.pi * radius**2 * length) / n_target) ** (1 / 3)
    side = max(side, 2 * radius + 4 * dx)
    half = round(side / 2 / dx) * dx
    cer = box((-half, -half, -3e-3), (half, half, 0), dx, mats[0].density, mat=0, body=0)
    al = box((-half, -half, -thickness), (half, half, -3e-3), dx, mats[1].density, mat=1, body=0)
    rod = box((-radius, -radius, dx), (radius, radius, dx + length), dx, mats[2].density,
              mat=2, body=1, velocity=(0, 0, -675.0))
    rod = rod.take((rod.x[:, 0] ** 2 + rod.x[:, 1] ** 2) <= radius**2)
    plate = Particles.concat([cer, al])
    edge = np.max(np.abs(plate.x[:, :2]), axis=1) > half - 2 * dx
    plate.fixed = edge
    p = Particles.concat([plate, rod])
    p.sort_by_cell(2.6 * dx)
    return p, mats


def run(n: int, steps: int, skin: float, warm: int, repeat: int) -> dict:
    """Time ``repeat`` blocks of ``steps`` steps after ``warm`` untimed ones; keep the best block
    (the machine is shared, so the fastest block is the one least disturbed by other load)."""
    p, mats = impact_case(n)
    solver = Solver(SPHParameters(skin=skin), pack_materials(mats), update_points)
    solver.initialise(p)
    for _ in range(warm):  # run into the impact so the contact and plasticity are active
        solver.step(p, solver.stable_dt(p))
    blocks = []
    for _ in range(repeat):
        solver.timings = dict.fromkeys(solver.timings, 0.0)
        rebuild0 = solver.rebuilds
        t0 = time.perf_counter()
        c0 = time.process_time()
        for _ in range(steps):
            solver.step(p, solver.stable_dt(p))
        wall = time.perf_counter() - t0
        blocks.append({"wall": wall, "cpu": time.process_time() - c0,
                       "timings": dict(solver.timings), "rebuilds": solver.rebuilds - rebuild0})
    best = min(blocks, key=lambda b: b["wall"])
    return {"particles": len(p), "steps": steps, **best,
            "rate": len(p) * steps / best["wall"],
            "rate_cpu": len(p) * steps / best["cpu"],
            "median_rate": float(np.median([len(p) * steps / b["wall"] for b in blocks])),
            "listed": solver.neighbours.offsets[-1] / len(p)}


def first_step_time() -> float:
    """Wall time of the first step of a tiny case in this process [s]."""
    p, mats = impact_case(2000)
    t0 = time.perf_counter()
    solver = Solver(SPHParameters(), pack_materials(mats), update_points)
    solver.step(p, solver.stable_dt(p))
    return time.perf_counter() - t0


def compile_times() -> tuple[float, float]:
    """First-step time with an empty numba cache (compile) and with the cache filled (load) [s],
    each in a fresh interpreter."""
    code = ("import sys; sys.path.insert(0, 'benchmarks'); import bench_sph; "
            "print(bench_sph.first_step_time())")
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        out = [float(subprocess.run([sys.executable, "-c", code], env=env, check=True,
                                    capture_output=True, text=True).stdout.split()[-1])
               for _ in range(2)]
    return out[0], out[1]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--particles", type=int, default=100_000)
    ap.add_argument("--steps", type=int, default=30)
    ap.add_argument("--warm", type=int, default=40, help="untimed steps before timing")
    ap.add_argument("--skin", type=float, nargs="+", default=[SPHParameters().skin])
    ap.add_argument("--repeat", type=int, default=3, help="timed blocks; the best is reported")
    ap.add_argument("--no-compile", action="store_true", help="skip the compile-time runs")
    args = ap.parse_args()
    print(f"numba {numba.__version__}, threads {numba.get_num_threads()}")
    if not args.no_compile:
        cold, warm = compile_times()
        print(f"numba compile (first step, empty cache) {cold:.1f} s; from cache {warm:.1f} s")
    for skin in args.skin:
        r = run(args.particles, args.steps, skin, args.warm, args.repeat)
        t = r["timings"]
        total = sum(t.values())
        split = ", ".join(f"{k} {v / r['steps'] * 1e3:.1f} ms ({v / total:.0%})"
                          for k, v in t.items())
        print(f"skin {skin:.2f} h: {r['particles']} particles, best of {args.repeat} blocks of "
              f"{r['steps']} steps, {r['rebuilds']} rebuilds, {r['listed']:.0f} listed pairs per "
              f"particle (half list)")
        print(f"  {r['rate']:.3g} particle-steps/s (median block {r['median_rate']:.3g}; "
              f"{r['rate_cpu']:.3g} per CPU-second); {r['wall'] / r['steps'] * 1e3:.1f} ms/step: "
              f"{split}")
        print(f"  CPU time / wall time = {r['cpu'] / r['wall']:.2f} with {numba.get_num_threads()} "
              f"threads (below the thread count: serial phases or other load on the machine; "
              f"load average {os.getloadavg()[0]:.1f})")


if __name__ == "__main__":
    main()
