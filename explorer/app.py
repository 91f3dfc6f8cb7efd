"""The served dashboard: ``panel serve explorer/app.py --args --runs DIR`` (default ``runs/``).

Local use only unless told otherwise: ``python -m explorer`` listens on 127.0.0.1, and under a
plain ``panel serve`` (which listens on every interface) a session from a non-loopback address
gets a refusal page instead of the dashboard unless ``--allow-remote`` is passed after
``--args``. On the first start with an empty runs directory the paper's 3/7 mm case at 675 m/s
(quarter model, coarse, small plate: :mod:`explorer.first_start`) starts in the background, and
the SPH tab follows it live with its progress; ``--no-sample`` turns that off.
"""

from __future__ import annotations

import argparse
import ipaddress
import sys

import panel as pn

from explorer.layout import ExplorerApp


def parse_args(argv: list[str]) -> argparse.Namespace:
    """Options after ``--args``: ``--runs DIR``, ``--no-sample``."""
    parser = argparse.ArgumentParser(prog="explorer/app.py")
    parser.add_argument("--runs", default="runs", help="directory of SPH run files (*.h5)")
    parser.add_argument("--no-sample", dest="sample", action="store_false",
                        help="do not start the sample run when the runs directory is empty")
    parser.add_argument("--allow-remote", action="store_true",
                        help="serve sessions from other machines too (default: loopback only)")
    return parser.parse_args(argv)


def is_local(remote_ip: str | None) -> bool:
    """True for a loopback address (or none known: not a served session)."""
    if not remote_ip:
        return True
    try:
        return ipaddress.ip_address(remote_ip.split("%")[0]).is_loopback
    except ValueError:
        return False


def _session_ip() -> str | None:
    context = getattr(pn.state.curdoc, "session_context", None)
    request = getattr(context, "request", None)
    return getattr(request, "remote_ip", None) if request is not None else None


def start_sample_once(runs_dir: str):
    """Start the sample run once per server process if ``runs_dir`` has no run; returns it.

    Every session gets the same process (None when none was started), so each one's SPH tab
    shows its progress.
    """
    key = f"explorer-sample:{runs_dir}"
    if key in pn.state.cache:
        return pn.state.cache[key]
    from explorer.first_start import start_sample_if_empty

    try:
        pn.state.cache[key] = start_sample_if_empty(runs_dir)
    except (ValueError, OSError) as exc:
        pn.state.cache[key] = None
        print(f"explorer: the sample run was not started: {exc}", file=sys.stderr)
    return pn.state.cache[key]


pn.extension("vtk", inline=True)

if __name__.startswith("bokeh"):
    _args = parse_args(sys.argv[1:])
    if not (_args.allow_remote or is_local(_session_ip())):
        pn.pane.Markdown("This dashboard serves local connections only (start it with "
                         "`--args --allow-remote` to share it).").servable(title="Armour explorer")
    else:
        _sample = start_sample_once(_args.runs) if _args.sample else None
        ExplorerApp(runs_dir=_args.runs, sample=_sample).servable(title="Armour explorer")
