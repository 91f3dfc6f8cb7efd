"""The quick case: V_r and energy_error at full precision, loop time, median ms per step, load.

    NUMBA_NUM_THREADS=1 python benchmarks/quick_case_timing.py [end_us] [spacing_mm]
"""

import json
import os
import sys
import time

import numba
import numpy as np

from solver.config import load_case
from solver.run import run_case


def main(argv):
    over = {}
    if argv:
        over["end_us"] = float(argv[0])
    if len(argv) > 1:
        over["spacing_mm"] = float(argv[1])
    case = load_case("solver/data/cases/quick.toml", over)
    load0 = os.getloadavg()[0]
    marks = []
    s = run_case(case, progress=False, on_step=lambda row: marks.append(time.perf_counter()))
    per_step = np.diff(marks[1:]) * 1e3  # after the first step (which loads the kernels)
    print(json.dumps({
        "v_r": repr(s.v_r), "energy_error": repr(s.energy_error), "steps": s.steps,
        "particles": s.particles, "loop_s": round(marks[-1] - marks[1], 2),
        "median_ms": round(float(np.median(per_step)), 3),
        "p10_ms": round(float(np.percentile(per_step, 10)), 3),
        "threads": numba.get_num_threads(), "load": [load0, os.getloadavg()[0]]}))


if __name__ == "__main__":
    main(sys.argv[1:])
