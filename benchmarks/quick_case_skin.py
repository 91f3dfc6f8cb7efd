"""The quick case with another neighbour-list skin (fraction of h): rebuilds, pairs, phases.

    NUMBA_NUM_THREADS=1 python benchmarks/quick_case_skin.py SKIN
"""

import dataclasses
import json
import os
import sys
import time

from solver.config import load_case
from solver.run import CaseRun


def main(skin: float):
    case = load_case("solver/data/cases/quick.toml", {})
    case = dataclasses.replace(case, sph={**dict(case.sph), "skin": skin})
    load0 = os.getloadavg()[0]
    run = CaseRun(case)
    marks = []
    s = run.run(progress=False, on_step=lambda row: marks.append(time.perf_counter()))
    solver = run.solver
    print(json.dumps({
        "skin": skin, "v_r": repr(s.v_r), "energy_error": repr(s.energy_error),
        "steps": s.steps, "rebuilds": solver.rebuilds,
        "pairs": int(solver.neighbours.offsets[-1]), "loop_s": round(marks[-1] - marks[1], 2),
        "ms_per_step": {k: round(v / s.steps * 1e3, 3) for k, v in solver.timings.items()},
        "load": [load0, os.getloadavg()[0]]}))


if __name__ == "__main__":
    main(float(sys.argv[1]))
