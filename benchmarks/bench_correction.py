"""What the kernel-gradient correction costs: the bench case with and without it, interleaved.

Runs ``solver.bench.run_bench`` on the default bench case (the paper's 3/7 mm case, full
100 mm plate, 1 mm) for each set of ``--sph`` flags in turn, ``--rounds`` times, in one
process, and prints each round and the best of each: interleaving keeps a busy or drifting
machine from favouring one set. NUMBA_NUM_THREADS sets the threads.

    python benchmarks/bench_correction.py
    python benchmarks/bench_correction.py --rounds 5 --set plain=use_correction=false \\
        --set contact=use_correction=true,correct_ceramics=false,correction_scope=contact
"""

from __future__ import annotations

import argparse

from solver.bench import run_bench
from solver.cli.bench import bench_case
from solver.cli.run import add_case_flags

#: each set spelt out, so that the names keep their meaning whatever the defaults (since
#: 2026-12-25 the defaults are "contact")
SETS = {
    "plain": "use_correction=false",
    "metals": "use_correction=true,correct_ceramics=false,correction_scope=all",
    "contact": "use_correction=true,correct_ceramics=false,correction_scope=contact",
}


def _case_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser()
    add_case_flags(p)
    return p


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--steps", type=int, default=20)
    ap.add_argument("--warm", type=int, default=10)
    ap.add_argument("--set", action="append", metavar="NAME=FLAGS",
                    help="a named set of comma-separated SPH flags (default: the three above)")
    args = ap.parse_args()
    sets = dict(s.split("=", 1) for s in args.set) if args.set else SETS
    best: dict[str, float] = {}
    forces: dict[str, float] = {}
    for r in range(args.rounds):
        for name, flags in sets.items():
            case = bench_case(_case_parser().parse_args(
                [a for f in flags.split(",") if f for a in ("--sph", f)]))
            res = run_bench(case, args.steps, args.warm, repeat=2)
            f_ms = res.phases_s["forces"] / res.steps * 1e3
            print(f"round {r + 1} {name:8s} {res.rate:.4g} particle-steps/s, forces {f_ms:.1f} "
                  f"ms/step, {res.ns_per_pair:.1f} ns per pair, {res.threads} threads",
                  flush=True)
            best[name] = max(best.get(name, 0.0), res.rate)
            forces[name] = min(forces.get(name, float("inf")), f_ms)
    ref = next(iter(sets))
    for name in sets:
        change = 100 * (best[name] / best[ref] - 1)
        print(f"best {name:8s} {best[name]:.4g} particle-steps/s ({change:+.1f} %), "
              f"forces {forces[name]:.1f} ms/step")


if __name__ == "__main__":
    main()
