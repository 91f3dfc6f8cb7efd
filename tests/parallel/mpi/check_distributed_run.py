"""A tiny impact case run by :func:`solver.run.run_case` on this many ranks.

Usage: ``[mpirun -n P] python check_distributed_run.py END_US OUT.npz``. Rank 0 saves, for every
snapshot (every 2 us), the particle fields in global id order and the rank that owned each
particle, and the projectile velocity history and the summary, for the test to compare with a
run on another rank count.
"""

import json
import sys

import numpy as np
from mpi4py import MPI

from solver.config import load_case
from solver.parallel.comm import gather_by_id
from solver.run import run_case

comm = MPI.COMM_WORLD
end_us, out = float(sys.argv[1]), sys.argv[2]
case = load_case("solver/data/cases/quick.toml", {"end_us": end_us, "output_us": 2.0})
snaps = []
times = []


def on_snapshot(time, step, fields):
    ids = fields["id"]
    arrays = {k: np.array(fields[k]) for k in ("x", "v", "pressure", "S", "damage")}
    arrays["owner"] = np.full(len(ids), comm.Get_rank(), dtype=np.int64)
    snaps.append(gather_by_id(comm, ids, arrays, comm.allreduce(len(ids))))
    times.append(time)


rows = []
summary = run_case(case, on_snapshot=on_snapshot, on_step=rows.append, progress=False,
                   comm=comm)
if comm.Get_rank() == 0:
    stacked = {k: np.stack([s[k] for s in snaps]) for k in snaps[0]}
    np.savez(out, times=np.array(times), v_proj=np.array([r["v_proj"] for r in rows]),
             summary=json.dumps(summary.to_dict()), **stacked)
    print("DONE", comm.Get_size(), summary.v_final, summary.steps)
