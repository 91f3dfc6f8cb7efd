"""Strong scaling of the domain-decomposed SPH solver: the same case on 1 and 2 MPI ranks.

The paper's 3/7 mm case (steel 4340 cylinder at 675 m/s onto SiC / Al 6061-T651, 100 mm plate,
full model) at ``--spacing-mm`` (1 mm: about 100k particles), advanced ``--warm`` steps (numba
compilation, and into the impact so contact and plasticity are active), then ``--steps`` timed
steps. One numba thread per rank. Prints particle-steps/s for each rank count, the speed-up, the
share of the step spent in ghost exchange (halo selection, packing and ``Alltoallv``), the
ghost count, the share of each phase and each rank's CPU time / wall time, and the machine load
(``uptime``) before and after: the machine is shared, and a rank that gets half a core shows it
as CPU time / wall time ~ 0.5. The speed-up is printed in wall time, and in CPU time of the
busiest rank: what the wall-time speed-up would be with a core per rank (MPI busy-waits, so the
CPU time includes the time spent waiting for messages).

    python benchmarks/bench_scaling.py                     # N = 1 and N = 2
    python benchmarks/bench_scaling.py --ranks 1 2 4 --steps 20
    python benchmarks/bench_scaling.py --quarter --spacing-mm 0.6   # the paper-resolution case
    python benchmarks/bench_scaling.py --rounds 4   # interleaved, with the machine's ceiling
    python benchmarks/bench_scaling.py --ranks 2 --waits   # where the 2-rank step waits
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _time_waits(solver, domain, marks: list, on: list) -> None:
    """Record, at each sync point of a step, when this rank arrived and when all had.

    A barrier goes before each collective of the step (the time step's minimum, the rebuild
    vote, the three halo exchanges, a rebuild's), and while ``on[0]`` each appends (point,
    arrival, departure) to ``marks``: the departure minus the arrival is the wait that the
    collective would have had, without its transfer (:func:`_waits`).
    """
    stage = [""]

    def staged(fn, point):
        def wrapper(*args, **kwargs):
            stage[0] = point
            return fn(*args, **kwargs)
        return wrapper

    for method, point in (("kinematic_rates", "kinematic halo"), ("force_rates", "force halo"),
                          ("_colour_contact", "contact-load halo"), ("_build", "rebuild halo")):
        setattr(solver, method, staged(getattr(solver, method), point))

    def waited(fn, point=None):
        def wrapper(*args, **kwargs):
            if on[0]:
                t0 = time.perf_counter()
                domain.comm.Barrier()
                marks.append((point or stage[0], t0, time.perf_counter()))
            return fn(*args, **kwargs)
        return wrapper

    domain.needs_rebuild = waited(domain.needs_rebuild, "rebuild vote")
    domain.global_min = waited(domain.global_min, "time step minimum")
    domain.halo_rows = waited(domain.halo_rows)


def _waits(all_marks: list, steps: int) -> dict:
    """The ranks' waits from their :func:`_time_waits` marks (the same points on every rank).

    ``per_point``: each rank's ms per step waiting at each point. ``one_sync_per_step``: each
    rank's ms per step that it would wait if a step had one sync point only (its phases' times
    summed over the step, against the slowest rank's sum): what is left of the waiting if every
    exchange inside a step were overlapped with work, however well.
    """
    import numpy as np

    points = [m[0] for m in all_marks[0]]
    if any([m[0] for m in marks] != points for marks in all_marks):
        raise RuntimeError("the ranks passed different sync points")
    arrive = np.array([[m[1] for m in marks] for marks in all_marks])
    leave = np.array([[m[2] for m in marks] for marks in all_marks])
    per_point = [{} for _ in all_marks]
    for k, point in enumerate(points):
        for r in range(len(all_marks)):
            per_point[r][point] = per_point[r].get(point, 0.0) + leave[r, k] - arrive[r, k]
    # each phase's time on each rank: from leaving one sync point to arriving at the next
    phase = arrive[:, 1:] - leave[:, :-1]
    ends = [k for k in range(1, len(points)) if points[k] == "time step minimum"]
    one_sync = np.zeros(len(all_marks))
    for start, end in zip([0, *ends[:-1]], ends, strict=True):  # a step's phases
        total = phase[:, start:end].sum(axis=1)
        one_sync += total.max() - total
    n = max(len(ends), 1)
    return {"per_point": [{p: round(v / steps * 1e3, 2) for p, v in d.items()} for d in per_point],
            "one_sync_per_step": [round(v / n * 1e3, 2) for v in one_sync]}


def worker(spacing_mm: float, warm: int, steps: int, quarter: bool = False,
           plate_mm: float | None = None, waits: bool = False) -> None:
    """One rank of a timed run; rank 0 prints one JSON line (with ``waits``, the waits)."""
    import numba
    import numpy as np
    from mpi4py import MPI

    from solver.config import load_case
    from solver.geometry import build_particles
    from solver.parallel.comm import allreduce
    from solver.run import initial_state, make_solver

    comm = MPI.COMM_WORLD
    numba.set_num_threads(1)
    overrides = {"spacing_mm": spacing_mm, "quarter": quarter}
    if plate_mm is not None:
        overrides["plate_mm"] = plate_mm
    case = load_case(None, overrides)
    ps = build_particles(case)
    p, ids = initial_state(ps, comm)
    solver = make_solver(case, ps, comm)
    domain = solver.domain  # MPIDomain on N > 1 ranks, the single domain on one
    ghost_time = [0.0]

    def timed(fn):
        def wrapper(*args, **kwargs):
            t0 = time.perf_counter()
            try:
                return fn(*args, **kwargs)
            finally:
                ghost_time[0] += time.perf_counter() - t0
        return wrapper

    domain.halo_rows, domain.select_halo = timed(domain.halo_rows), timed(domain.select_halo)
    marks, timing = [], [False]
    if waits and comm.Get_size() > 1:
        _time_waits(solver, domain, marks, timing)
    t0 = time.perf_counter()
    solver.initialise(p, ids)
    for _ in range(warm):
        solver.step(p, solver.stable_dt(p))
    warm_s = time.perf_counter() - t0
    comm.Barrier()
    ghost_time[0] = 0.0
    rebuilds0 = solver.rebuilds
    solver.timings = dict.fromkeys(solver.timings, 0.0)
    cpu0 = time.process_time()
    timing[0] = True
    t0 = time.perf_counter()
    for _ in range(steps):
        solver.step(p, solver.stable_dt(p))
    comm.Barrier()
    wall = time.perf_counter() - t0
    timing[0] = False
    cpu = time.process_time() - cpu0
    n_total = int(allreduce(comm, np.array([len(p)]), "sum")[0])
    halo = getattr(domain, "halo", None)
    ghosts = comm.gather(0 if halo is None else halo.n_ghost, root=0)
    owned = comm.gather(len(p), root=0)
    ghost_share = comm.gather(ghost_time[0] / wall, root=0)
    phases = comm.gather({k: round(v / wall, 3) for k, v in solver.timings.items()}, root=0)
    cpu_share = comm.gather(round(cpu / wall, 3), root=0)
    all_marks = comm.gather(marks, root=0)
    if comm.Get_rank() == 0:
        print(json.dumps({
            "ranks": comm.Get_size(), "particles": n_total, "steps": steps, "wall_s": wall,
            "particle_steps_per_s": n_total * steps / wall, "warm_s": warm_s,
            "owned": owned, "ghosts": ghosts, "ghost_share": ghost_share,
            "rebuilds": solver.rebuilds - rebuilds0, "sim_time_us": solver.time * 1e6,
            "phases": phases, "cpu_share": cpu_share,
            **({"waits_ms_per_step": _waits(all_marks, steps)} if marks else {}),
        }))


def uptime() -> str:
    return subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()


def _worker_cmd(args, n: int) -> list[str]:
    mpirun = Path(sys.executable).with_name("mpirun")
    return [str(mpirun), "-n", str(n), sys.executable, __file__, "--worker",
            "--spacing-mm", str(args.spacing_mm), "--warm", str(args.warm),
            "--steps", str(args.steps)] + (["--quarter"] if args.quarter else []) + \
        ([] if args.plate_mm is None else ["--plate-mm", str(args.plate_mm)]) + \
        (["--waits"] if args.waits and n > 1 else [])


def _result(returncode: int, stdout: str, stderr: str, what: str) -> dict:
    """A worker's JSON line, or exit with its error."""
    if returncode != 0:
        sys.exit(f"{what} failed:\n{stderr[-3000:]}")
    return json.loads(stdout.strip().splitlines()[-1])


def run_ranks(args, n: int, env: dict) -> dict:
    """One timed run on ``n`` ranks."""
    proc = subprocess.run(_worker_cmd(args, n), capture_output=True, text=True, env=env,
                          cwd=ROOT)
    return _result(proc.returncode, proc.stdout, proc.stderr, f"N = {n}")


def run_two_serial(args, env: dict) -> list[dict]:
    """Two independent 1-rank runs at the same time: what the machine gives two processes."""
    cmd = _worker_cmd(args, 1)
    procs = [subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                              env=env, cwd=ROOT) for _ in range(2)]
    out = []
    for proc in procs:
        stdout, stderr = proc.communicate()  # waits: the return code is known after it
        out.append(_result(proc.returncode, stdout, stderr, "a concurrent 1-rank run"))
    return out


def print_run(n: int, r: dict) -> None:
    print(f"N = {n}: {r['particles']} particles, {r['steps']} steps in {r['wall_s']:.2f} s "
          f"-> {r['particle_steps_per_s']:.3g} particle-steps/s; owned {r['owned']}, "
          f"ghosts {r['ghosts']}, ghost exchange {[round(s, 3) for s in r['ghost_share']]} "
          f"of the step, {r['rebuilds']} rebuilds, t = {r['sim_time_us']:.2f} us "
          f"(warm-up incl. compile {r['warm_s']:.1f} s)", flush=True)
    print(f"       per rank: share of the wall time by phase {r['phases']}; CPU time / wall "
          f"time {r['cpu_share']} (below 1: the rank waited for a core or a message)",
          flush=True)
    if "waits_ms_per_step" in r:
        w = r["waits_ms_per_step"]
        print(f"       per rank: ms per step waiting for the other ranks at each sync point "
              f"{w['per_point']}; with one sync point per step it would be "
              f"{w['one_sync_per_step']}", flush=True)


def ceiling_rounds(args, env: dict) -> None:
    """Interleaved rounds of 1 rank alone, two 1-rank runs at once, and 2 ranks.

    The second gives the machine's own limit for two processes (shared caches, memory
    bandwidth, the hypervisor): (throughput of the two together) / (throughput of one alone).
    A 2-rank speed-up can reach it only with no cost of its own (ghost pairs, halo exchange,
    waiting at the exchanges for the slower rank).
    """
    speedups, ceilings = [], []
    for k in range(args.rounds):
        alone = run_ranks(args, 1, env)
        pair = run_two_serial(args, env)
        two = run_ranks(args, 2, env)
        rate = alone["particle_steps_per_s"]
        ceiling = sum(r["particle_steps_per_s"] for r in pair) / rate
        speedup = two["particle_steps_per_s"] / rate
        speedups.append(speedup)
        ceilings.append(ceiling)
        print(f"round {k + 1}: 1 rank {alone['wall_s']:.2f} s; two 1-rank runs at once "
              f"{pair[0]['wall_s']:.2f} / {pair[1]['wall_s']:.2f} s (ceiling {ceiling:.2f}); "
              f"2 ranks {two['wall_s']:.2f} s (speed-up {speedup:.2f}; ghost exchange "
              f"{[round(s, 3) for s in two['ghost_share']]} of the step)", flush=True)
    median = statistics.median
    print(f"speed-up 2 vs 1 rank: median {median(speedups):.2f}, best {max(speedups):.2f}, "
          f"worst {min(speedups):.2f}; the machine's ceiling (two independent processes): "
          f"median {median(ceilings):.2f}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ranks", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--spacing-mm", type=float, default=1.0)
    ap.add_argument("--warm", type=int, default=20)
    ap.add_argument("--steps", type=int, default=30)
    ap.add_argument("--quarter", action="store_true",
                    help="the quarter model (the paper-resolution run's), not the full one")
    ap.add_argument("--plate-mm", type=float, help="plate side (default the case's, 100 mm)")
    ap.add_argument("--rounds", type=int, default=0,
                    help="instead of --ranks: this many interleaved rounds of 1 rank, two "
                         "1-rank runs at once (the machine's ceiling) and 2 ranks")
    ap.add_argument("--waits", action="store_true",
                    help="time the waits for the other ranks at each sync point of a step (a "
                         "barrier before each collective: for finding them, not for speed)")
    ap.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.worker:
        worker(args.spacing_mm, args.warm, args.steps, args.quarter, args.plate_mm, args.waits)
        return
    if args.waits and args.rounds:
        ap.error("--waits adds barriers to the 2-rank runs: it finds the waits, and the "
                 "speed-up of --rounds would not be the solver's")
    env = dict(os.environ, NUMBA_NUM_THREADS="1", PYTHONPATH=str(ROOT),
               OMP_WAIT_POLICY="passive")
    print(f"load before: {uptime()}")
    if args.rounds:
        ceiling_rounds(args, env)
        print(f"load after:  {uptime()}")
        return
    results = {}
    for n in args.ranks:
        results[n] = r = run_ranks(args, n, env)
        print_run(n, r)
    print(f"load after:  {uptime()}")
    base = results.get(1)
    if base is not None:
        for n, r in results.items():
            if n != 1:
                cpu1 = base["wall_s"] * max(base["cpu_share"])
                cpu_n = r["wall_s"] * max(r["cpu_share"])
                print(f"speed-up N = {n} vs 1: "
                      f"{r['particle_steps_per_s'] / base['particle_steps_per_s']:.2f} in wall "
                      f"time; {cpu1 / cpu_n:.2f} in CPU time of the busiest rank (what it would "
                      "be with a free core per rank; MPI's busy-waiting counts as work)")


if __name__ == "__main__":
    main()
