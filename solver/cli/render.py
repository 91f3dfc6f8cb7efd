"""``python -m solver render RUN.h5 --field damage --out FILE``: a run's damage field for reports.

One snapshot as a PNG (the last, or the one nearest ``--time-us``), or every snapshot as a GIF
or MP4 movie (``--all``, the default for a movie file), in one of the dashboard's views::

    python -m solver render runs/sample_quick.h5 --field damage --view section --out cone.png
    python -m solver render runs/sample_quick.h5 --time-us 20 --view back --out back.png
    python -m solver render runs/sample_quick.h5 --field damage --all --out damage.gif

The drawing is the explorer's (:mod:`explorer.render`, pyvista off-screen), imported only when
this command runs: the solver itself never imports pyvista or Panel. MP4 needs imageio-ffmpeg.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from solver.cli import UsageError

#: the ``--view`` choices (the explorer's views)
VIEW_CHOICES = ("section", "back", "oblique")
#: the ``--field`` choices (the explorer's short field names)
FIELD_CHOICES = ("damage", "plastic_strain", "von_mises", "pressure", "speed", "material",
                 "temperature")
#: ``--hide`` names of the material ids (0 projectile, 1 ceramic, 2 backing)
ROLE_IDS = {"projectile": 0, "ceramic": 1, "backing": 2}
#: relative slack on the run's time span for ``--time-us``
TIME_TOLERANCE = 1e-6


def add_parser(subparsers) -> argparse.ArgumentParser:
    """Register the ``render`` command."""
    p = subparsers.add_parser(
        "render",
        help="draw a run's field (PNG of one snapshot, GIF/MP4 of all)",
        description="Draw a run file's field as the dashboard does: particles as spheres of the "
                    "spacing's diameter, scalar bar with unit, mm axes, materials legend.",
    )
    p.add_argument("run_file", metavar="RUN.h5", help="a run file (python -m solver run --out)")
    p.add_argument("--field", default="damage", choices=FIELD_CHOICES,
                   help="field to colour by (default damage)")
    when = p.add_mutually_exclusive_group()
    when.add_argument("--time-us", type=float, metavar="T",
                      help="the snapshot nearest to T us (PNG; default: the last snapshot)")
    when.add_argument("--all", action="store_true",
                      help="every snapshot (a movie: --out *.gif or *.mp4)")
    p.add_argument("--view", default="section", choices=VIEW_CHOICES,
                   help="section (y = 0, default), back (ceramic back face), oblique (3D)")
    p.add_argument("--hide", default="", metavar="NAMES",
                   help="materials not drawn, comma-separated: projectile, ceramic, backing "
                        "or material ids")
    p.add_argument("--size", default="1200x800", metavar="WxH",
                   help="pixels (default 1200x800; movies want multiples of 16)")
    p.add_argument("--fps", type=float, default=4.0, help="movie frames per second (default 4)")
    p.add_argument("--out", required=True, metavar="FILE",
                   help="FILE.png (one snapshot) or FILE.gif / FILE.mp4 (all snapshots)")
    p.set_defaults(command="render")
    return p


def _size(text: str) -> tuple[int, int]:
    try:
        width, height = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise UsageError(f"--size must be WIDTHxHEIGHT, e.g. 1200x800, got {text!r}") from None
    if not (16 <= width <= 8192 and 16 <= height <= 8192):
        raise UsageError(f"--size must be between 16 and 8192 pixels a side, got {text!r}")
    return width, height


def _hidden(text: str) -> list[int]:
    out = []
    for item in (t.strip().lower() for t in text.split(",") if t.strip()):
        if item in ROLE_IDS:
            out.append(ROLE_IDS[item])
        elif item.isdigit():
            out.append(int(item))
        else:
            raise UsageError(f"--hide takes {', '.join(ROLE_IDS)} or material ids, got {item!r}")
    return out


def _open(path: Path):
    from solver.io import open_run

    if not path.is_file():
        raise UsageError(f"no run file {path}")
    run = open_run(path)
    if run.status == "corrupt":
        raise UsageError(f"{path} cannot be read: {run.problem}")
    if run.n_snapshots == 0:
        raise UsageError(f"{path} has no complete snapshot yet")
    return run


def run(args) -> int:
    """Draw the requested image or movie; print its path."""
    out = Path(args.out)
    suffix = out.suffix.lower()
    if suffix not in (".png", ".gif", ".mp4"):
        raise UsageError(f"--out must end in .png, .gif or .mp4, got {args.out!r}")
    movie = suffix != ".png"
    if movie and args.time_us is not None:
        raise UsageError("a movie (.gif, .mp4) has every snapshot: leave out --time-us")
    if not movie and args.all:
        raise UsageError("--all draws a movie: --out must end in .gif or .mp4")
    if not out.parent.is_dir():
        raise UsageError(f"no folder {out.parent} for --out")
    if args.fps <= 0:
        raise UsageError(f"--fps must be positive, got {args.fps:g}")
    size = _size(args.size)
    hidden = _hidden(args.hide)
    run_file = _open(Path(args.run_file))

    from explorer.data import available_fields, field_label

    label = field_label(args.field)
    if label not in available_fields(run_file.field_names):
        raise UsageError(f"{args.run_file} has no {args.field} field (fields: "
                         f"{', '.join(run_file.field_names)})")
    if suffix == ".mp4":
        import importlib.util

        if importlib.util.find_spec("imageio_ffmpeg") is None:
            raise UsageError("an MP4 needs imageio-ffmpeg (pip install imageio-ffmpeg); "
                             "a .gif needs nothing more")

    from explorer.render import RunRenderer, write_movie, write_png

    renderer = RunRenderer(run_file)
    if movie:
        frames = write_movie(renderer, label, args.view, out, fps=args.fps, window_size=size,
                             hidden=hidden)
        print(f"written: {out} ({frames} frames, {label}, {args.view} view)")
        return 0
    index = run_file.n_snapshots - 1
    if args.time_us is not None:
        times = renderer.times_us
        slack = TIME_TOLERANCE * max(abs(times[-1]), 1.0)
        if not times[0] - slack <= args.time_us <= times[-1] + slack:
            raise UsageError(f"--time-us {args.time_us:g} is outside the run's snapshots "
                             f"({times[0]:g} to {times[-1]:g} us)")
        index = renderer.nearest(args.time_us)
    write_png(renderer, index, label, args.view, out, window_size=size, hidden=hidden)
    t_us = run_file.snapshots[index].time * 1e6
    print(f"written: {out} (snapshot {index + 1} of {run_file.n_snapshots}, t = {t_us:.2f} us, "
          f"{label}, {args.view} view)")
    return 0
