"""Our solver beside PySPH on PySPH's own 3D solid-impact example, in one run.

PySPH (pypr/pysph) ships ``pysph.examples.solid_mech.impact3d``: a steel sphere (r 5 mm) at
3.1 km/s into a 2 x 40 x 40 mm aluminium plate, dx 0.5 mm, h 1.3 dx, about 37,000 particles,
Gaussian kernel, predictor-corrector integrator (two rate evaluations per step), the bodies
interacting through the SPH sums. This script times it for two step counts and takes the
difference (setup, compilation and the first steps drop out), then times ours on the closest
case our command line builds: a hemispherical-nosed steel rod 10 mm across and 10 mm long at
3.1 km/s into a 2 mm Al 6061-T651 plate of 40 mm side, full model, dx 0.5 mm
(``python -m solver bench``: the default numerics, one numba thread). It prints both
per-step times, the particle-steps per second and their ratio.

PySPH is not a dependency of this project; give the Python of an environment that has it::

    python3 -m venv /tmp/pysph && /tmp/pysph/bin/pip install pysph
    python benchmarks/bench_pysph.py --pysph-python /tmp/pysph/bin/python [--kernel cubic]

``--kernel cubic`` runs PySPH's example with the cubic spline (our kernel, support 2h) in place
of its Gaussian (support 3h, about 3.4 times the neighbours), the nearer comparison of the
pair loops. Both run on one core (``--no-openmp``; NUMBA_NUM_THREADS=1).
"""

from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
import textwrap

#: our case nearest to PySPH's impact3d (flags of ``python -m solver bench``)
OUR_CASE = ["--layer", "Al6061-T651:2", "--plate-mm", "40", "--diameter-mm", "10",
            "--length-mm", "10", "--nose", "hemispherical", "--projectile", "Steel4340",
            "--v0", "3100", "--spacing-mm", "0.5", "--full", "--end-us", "20"]

#: runs PySPH's example, its kernel replaced when asked (argv: kernel name, then its options)
PYSPH_DRIVER = textwrap.dedent("""
    import sys
    from pysph.base.kernels import CubicSpline
    from pysph.examples.solid_mech import impact3d

    class Impact(impact3d.Impact):
        def create_solver(self):
            solver = super().create_solver()
            if KERNEL == "cubic":
                solver.kernel = CubicSpline(dim=3)
            return solver

    KERNEL = sys.argv.pop(1)
    Impact().run()
""")


def pysph_run_seconds(python: str, kernel: str, steps: int, workdir: str) -> tuple[float, int]:
    """(``Run took`` seconds, particles) of PySPH's impact3d for ``steps`` steps."""
    driver = os.path.join(workdir, "impact3d_driver.py")
    with open(driver, "w") as fh:
        fh.write(PYSPH_DRIVER)
    out = subprocess.run(
        [python, driver, kernel, "--max-steps", str(steps), "--disable-output", "--no-openmp",
         "-d", os.path.join(workdir, f"out-{kernel}-{steps}")],
        capture_output=True, text=True, check=True, cwd=workdir).stdout
    took = re.search(r"Run took:\s*([0-9.]+)", out)
    total = re.search(r"Total:\s*([0-9]+)", out)
    if not (took and total):
        raise RuntimeError(f"unexpected PySPH output:\n{out[-2000:]}")
    return float(took.group(1)), int(total.group(1))


def ours(steps: int) -> dict:
    """``python -m solver bench --json`` on :data:`OUR_CASE`, one numba thread."""
    env = dict(os.environ, NUMBA_NUM_THREADS="1")
    out = subprocess.run([sys.executable, "-m", "solver", "bench", *OUR_CASE, "--steps",
                          str(steps), "--warm", "5", "--repeat", "3", "--no-compile", "--json"],
                         capture_output=True, text=True, check=True, env=env).stdout
    return json.loads(out)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--pysph-python", required=True, help="a Python that imports pysph")
    p.add_argument("--kernel", choices=("gaussian", "cubic"), default="gaussian",
                   help="PySPH's kernel: its example's Gaussian, or our cubic spline")
    p.add_argument("--steps", type=int, nargs=2, default=(10, 30), metavar=("A", "B"),
                   help="PySPH step counts; the per-step time is the difference over B - A")
    args = p.parse_args(argv)
    a, b = args.steps
    if not 0 < a < b:
        p.error("--steps needs 0 < A < B")
    with tempfile.TemporaryDirectory() as work:
        pysph_run_seconds(args.pysph_python, args.kernel, 1, work)  # compiles, untimed
        ta, n = pysph_run_seconds(args.pysph_python, args.kernel, a, work)
        tb, _ = pysph_run_seconds(args.pysph_python, args.kernel, b, work)
    pysph_step = (tb - ta) / (b - a)
    print(f"PySPH: {a} steps {ta:.2f} s, {b} steps {tb:.2f} s")
    us = ours(10)
    our_step = us["wall_s"] / us["steps"]
    pysph_rate = n / pysph_step
    print(f"PySPH impact3d ({args.kernel} kernel): {n} particles, {pysph_step * 1e3:.0f} ms/step "
          f"({b - a} steps), {pysph_rate:.3g} particle-steps/s")
    print(f"ours (hemispherical rod, same plate and spacing): {us['particles']} particles, "
          f"{our_step * 1e3:.1f} ms/step, {us['particle_steps_per_s']:.3g} particle-steps/s, "
          f"{us['ns_per_pair']:.1f} ns per listed pair")
    print(f"ratio (ours / PySPH, particle-steps/s): {us['particle_steps_per_s'] / pysph_rate:.1f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
