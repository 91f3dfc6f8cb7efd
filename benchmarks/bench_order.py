"""Does the storage order of the particles matter for the step time?

Runs ``python -m solver bench``'s loop (:func:`solver.bench.run_bench`, the default case: the
paper's 3/7 mm target, full 100 mm plate) with the initial particles stored

- ``as-built``: the order :func:`solver.geometry.build_particles` makes them (projectile, then
  each layer, lattice rows with x fastest), which the solver keeps on one process;
- ``morton``: sorted along a Z-order (Morton) curve of cells of two spacings;
- ``random``: shuffled (seed 1), the worst case of a run whose particles have mixed.

The neighbour search and the pair loops are the same; only the memory access pattern changes.

    NUMBA_NUM_THREADS=1 python benchmarks/bench_order.py as-built morton random [--spacing-mm 1]
"""

from __future__ import annotations

import argparse
import dataclasses

import numpy as np

import solver.run as run_module
from solver.bench import run_bench
from solver.config import load_case

ORDERS = ("as-built", "morton", "random")


def morton_order(x: np.ndarray, cell: float) -> np.ndarray:
    """The permutation sorting the points ``x`` (N, 3) along a Z-order curve of ``cell`` cells."""
    q = np.floor((x - x.min(axis=0)) / cell).astype(np.uint64)
    key = np.zeros(len(x), np.uint64)
    for bit in range(21):
        for axis in range(3):
            key |= ((q[:, axis] >> np.uint64(bit)) & np.uint64(1)) << np.uint64(3 * bit + axis)
    return np.argsort(key, kind="stable")


def reordered(build, order: str):
    """``build`` (a particle-set builder) with its result permuted into ``order``."""

    def build_in_order(case, *args, **kwargs):
        ps = build(case, *args, **kwargs)
        n = len(ps.mass)
        if order == "as-built":
            return ps
        perm = (np.random.default_rng(1).permutation(n) if order == "random"
                else morton_order(ps.position, 2.0 * ps.spacing))
        per_particle = {f.name: getattr(ps, f.name)[perm] for f in dataclasses.fields(ps)
                        if isinstance(getattr(ps, f.name), np.ndarray)
                        and getattr(ps, f.name).shape[:1] == (n,)}
        return dataclasses.replace(ps, **per_particle)

    return build_in_order


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("orders", nargs="+", choices=ORDERS)
    parser.add_argument("--spacing-mm", type=float, default=1.0)
    parser.add_argument("--steps", type=int, default=10)
    parser.add_argument("--warm", type=int, default=5)
    parser.add_argument("--repeat", type=int, default=2)
    args = parser.parse_args()
    build = run_module.build_particles
    case = load_case(None, {"spacing_mm": args.spacing_mm})
    print("order      particles  particle-steps/s  ns/pair  ms/step by phase")
    for order in args.orders:
        run_module.build_particles = reordered(build, order)
        r = run_bench(case, steps=args.steps, warm=args.warm, repeat=args.repeat)
        phases = ", ".join(f"{k} {v / r.steps * 1e3:.1f}" for k, v in r.phases_s.items())
        print(f"{order:10s} {r.particles:9d}  {r.rate:16.3e}  {r.ns_per_pair:7.1f}  {phases}")
    run_module.build_particles = build


if __name__ == "__main__":
    main()
