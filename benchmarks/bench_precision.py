"""Are the pair loops limited by memory traffic? The same kernels on float64 and float32 data.

Runs the bench case (the paper's 3/7 mm case at 675 m/s, full 100 mm plate, 1 mm spacing:
101,860 particles) ``--steps`` steps into the impact, takes the arguments the solver passed to
its two pair loops in the last step (:func:`solver.sph.equations.kinematics` and
:func:`solver.sph.equations.momentum_rate`), and times each loop on them as they are (float64)
and with every floating-point particle array cast to float32 (numba compiles the same source
for the narrower type: half the bytes per neighbour read, the arithmetic still in float64 where
it meets a float64 constant). Prints the best of ``--repeat`` calls in ms and ns per listed pair,
and the largest difference of the float32 result from the float64 one, relative to the largest
float64 value. If the float32 loops are not faster, the loops are not limited by the bytes they
read, and storing neighbour data in float32 cannot speed them up.

    NUMBA_NUM_THREADS=1 python benchmarks/bench_precision.py [--steps 150] [--repeat 5]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import solver.sph.equations as equations
from solver.sph.pairs import PairArrays


def capture(steps: int) -> dict:
    """The last arguments of each pair loop after ``steps`` steps of the bench case."""
    from solver.cli.bench import BENCH_SPACING_MM
    from solver.config import load_case
    from solver.run import CaseRun

    seen = {}
    originals = {name: getattr(equations, name) for name in ("kinematics", "momentum_rate")}

    def spy(name):
        def call(*args, **kwargs):
            seen[name] = (args, kwargs)
            return originals[name](*args, **kwargs)
        return call

    for name in originals:
        setattr(equations, name, spy(name))
    try:
        run = CaseRun(load_case(None, {"spacing_mm": BENCH_SPACING_MM}))
        run.run(progress=False, max_steps=steps)
    finally:
        for name, fn in originals.items():
            setattr(equations, name, fn)
    return seen


def narrow(value):
    """Non-empty float64 arrays (also inside a PairArrays) as float32; all else unchanged.

    The empty placeholders (no kernel-gradient correction) stay: the kernels mix them with
    their float64 results.
    """
    if isinstance(value, PairArrays):
        return PairArrays(*(narrow(v) for v in value))
    if isinstance(value, np.ndarray) and value.dtype == np.float64 and value.size:
        return value.astype(np.float32)
    return value


def best_ms(fn, args, kwargs, repeat: int):
    fn(*args, **kwargs)  # compile (float32: a new specialisation) and warm the caches
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn(*args, **kwargs)
        times.append(time.perf_counter() - t0)
    return 1e3 * min(times), out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--steps", type=int, default=150, help="steps into the run first")
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    seen = capture(args.steps)
    pairs = seen["momentum_rate"][0][0]
    n_pairs = int(pairs.offsets[-1])
    print(f"{pairs.n_owned} particles, {n_pairs} listed pairs, after {args.steps} steps")
    for name in ("kinematics", "momentum_rate"):
        fn = getattr(equations, name)
        call_args, kwargs = seen[name]
        narrowed = tuple(narrow(a) for a in call_args)
        t64, out64 = best_ms(fn, call_args, kwargs, args.repeat)
        t32, out32 = best_ms(fn, narrowed, {k: narrow(v) for k, v in kwargs.items()},
                             args.repeat)
        ref, low = np.asarray(out64[0], dtype=float), np.asarray(out32[0], dtype=float)
        diff = float(np.abs(low - ref).max() / max(np.abs(ref).max(), 1e-300))
        for label, t in (("float64", t64), ("float32", t32)):
            print(f"  {name:14s} {label}: {t:7.1f} ms, {1e6 * t / n_pairs:5.1f} ns per pair")
        print(f"  {name:14s} float32 against float64: largest difference {diff:.2e} of the "
              "largest value")


if __name__ == "__main__":
    main()
