"""What moves a Taylor shot's answer? One change at a time against the library defaults.

Runs ``python -m solver taylor`` on one rod (quarter model) with the library's set and default
numerics, then with one thing changed per run:

- ``mirror wall``: the anvil as a mirror plane (exact SPH sums at the face, no truncated kernel)
  instead of the push-only wall (``--wall mirror``);
- ``no failure``: the Johnson-Cook failure constants replaced by a failure strain of 1e6;
- ``no failure, no heating``: also no plastic work turned into heat (``taylor_quinney = 0``),
  so no thermal softening;
- ``no failure, no rate term``: also the Johnson-Cook rate constant C = 0;
- ``finer spacing``: D0/24 instead of D0/16.

The variant material sets are written as ``.toml`` files on top of the library's set (its
``base``), in a temporary folder. Prints L_f, D_m and the undeformed length X with their
differences from the published shot, and Taylor's (1948) dynamic yield stress of the run beside
the shot's (the same estimator applied to both).

    python benchmarks/taylor_sensitivity.py --material Steel4340-JC1985 --v0 282 --length-mm 12.7
    python benchmarks/taylor_sensitivity.py --material Al6061-T6-JC1985 --v0 262 --length-mm 85.6
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

NO_FAILURE = "[jc_failure]\nd1 = 1.0e6\nd2 = 0.0\nd3 = 0.0\nd4 = 0.0\nd5 = 0.0\n"


def variant_files(material: str, folder: Path) -> dict[str, str]:
    """The variant material files on top of the library set ``material``: label -> path."""
    texts = {
        "no failure": NO_FAILURE,
        "no failure, no heating": "taylor_quinney = 0.0\n" + NO_FAILURE,
        "no failure, no rate term": NO_FAILURE + "[johnson_cook]\nc = 0.0\n",
    }
    out = {}
    for k, (label, body) in enumerate(texts.items()):
        path = folder / f"variant{k}.toml"
        path.write_text(f'name = "{material} ({label})"\nbase = "{material}"\n'
                        f'source = "taylor_sensitivity: {label}"\n' + body)
        out[label] = str(path)
    return out


def num(value, fmt: str) -> str:
    """A number of the JSON (null: ``-``) formatted."""
    return "-" if value is None else format(value, fmt)


def pct(value) -> str:
    """A per-cent difference of the JSON (null: ``-``), seven characters wide."""
    return f"{'-':>7}" if value is None else f"{value:+6.1f}%"


def run_taylor(argv: list[str]) -> dict:
    cmd = [sys.executable, "-m", "solver", "taylor", *argv, "--quarter", "--json", "--quiet"]
    done = subprocess.run(cmd, capture_output=True, text=True, check=False)
    if done.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed:\n{done.stderr}")
    return json.loads(done.stdout)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--material", required=True)
    ap.add_argument("--v0", type=float, required=True)
    ap.add_argument("--length-mm", type=float, required=True)
    ap.add_argument("--diameter-mm", type=float, default=7.62)
    ap.add_argument("--spacing-mm", type=float,
                    help="spacing of every run but the finer one (default: the command's, D0/16)")
    ap.add_argument("--only", nargs="*", help="labels to run (default all)")
    args = ap.parse_args()
    d0 = args.diameter_mm
    rod = ["--v0", f"{args.v0:g}", "--length-mm", f"{args.length_mm:g}",
           "--diameter-mm", f"{d0:g}"]
    spacing = [] if args.spacing_mm is None else ["--spacing-mm", f"{args.spacing_mm:g}"]
    with tempfile.TemporaryDirectory(prefix="taylor-sensitivity-") as tmp:
        files = variant_files(args.material, Path(tmp))
        runs = {"library set, defaults": ["--material", args.material, *spacing],
                "mirror wall": ["--material", args.material, "--wall", "mirror", *spacing],
                **{label: ["--material", path, *spacing] for label, path in files.items()},
                "finer spacing (D0/24)": ["--material", args.material,
                                          "--spacing-mm", f"{d0 / 24:.6g}"]}
        if args.only:
            runs = {k: v for k, v in runs.items() if k in args.only}
        print(f"{args.material}, {args.v0:g} m/s, L0 {args.length_mm:g} mm, D0 {d0:g} mm "
              f"(threads {os.environ.get('NUMBA_NUM_THREADS', 'all')})")
        print(f"{'run':<28} {'L_f':>7} {'diff':>7} {'D_m':>7} {'diff':>7} {'X':>6} "
              f"{'Y_Taylor':>9} {'shot':>6} {'status':>9} {'wall s':>7}")
        for label, argv in runs.items():
            r = run_taylor(argv + rod)
            m = r.get("measured") or {}
            print(f"{label:<28} {num(r['final_length_mm'], '7.2f')} "
                  f"{pct(m.get('lf_diff_pct'))} "
                  f"{num(r['mushroom_diameter_mm'], '7.2f')} {pct(m.get('dm_diff_pct'))} "
                  f"{num(r.get('undeformed_length_mm'), '6.2f')} "
                  f"{num(r.get('taylor_yield_mpa'), '9.0f')} "
                  f"{num(m.get('taylor_yield_mpa'), '6.0f')} {r['status']:>9} "
                  f"{r['wall_s']:7.1f}", flush=True)


if __name__ == "__main__":
    main()
