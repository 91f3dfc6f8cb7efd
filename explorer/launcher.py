"""Start SPH runs from the dashboard: ``[mpirun -n N] python -m solver run ...`` as a subprocess.

The command is an argument list (never a shell string). The inputs pass the command line's own
validation (:func:`solver.config.load_case`) before anything starts; the run writes
``RUNS_DIR/NAME.h5``, which the run browser lists while it grows, and its terminal output goes to
``RUNS_DIR/NAME.log``. No Panel here; :class:`explorer.run_views.RunForm` is the form.
"""

from __future__ import annotations

import os
import re
import shutil
import signal
import subprocess
import sys
from dataclasses import dataclass, field
from pathlib import Path

#: allowed run names: letters, digits, ``_`` and ``-`` (the file stays inside the runs directory)
NAME_PATTERN = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_-]{0,63}$")


@dataclass(frozen=True)
class LaunchRequest:
    """What the "run SPH" form asks for (edge units).

    Attributes
    ----------
    name : str
        Run name; the file is ``RUNS_DIR/name.h5``.
    h1_mm, h2_mm : float or None
        Ceramic and backing thickness (mm); None keeps the case's.
    v0 : float or None
        Impact speed (m/s).
    spacing_mm : float or None
        Particle spacing (mm).
    ranks : int
        MPI ranks (1 runs without mpirun).
    case_file : str or None
        A case file (TOML) to start from; None: the defaults (the paper's case).
    extra : dict
        Further overrides by their command-line names (``plate_mm``, ``end_us``, ``quarter``...).
    """

    name: str
    h1_mm: float | None = None
    h2_mm: float | None = None
    v0: float | None = None
    spacing_mm: float | None = None
    ranks: int = 1
    case_file: str | None = None
    extra: dict = field(default_factory=dict)

    def overrides(self) -> dict:
        """The case overrides of :func:`solver.config.load_case`."""
        return {"ceramic_mm": self.h1_mm, "backing_mm": self.h2_mm, "v0": self.v0,
                "spacing_mm": self.spacing_mm, **self.extra}


def max_ranks() -> int:
    """The most ranks the form allows: the machine's cores."""
    return max(os.cpu_count() or 1, 1)


def _mpirun() -> str:
    beside = Path(sys.executable).with_name("mpirun")
    if beside.exists():
        return str(beside)
    found = shutil.which("mpirun")
    if found is None:
        raise ValueError("ranks > 1 needs mpirun (the mpich wheel brings it); none found")
    return found


_FLAGS = {"ceramic_mm": "--ceramic-mm", "backing_mm": "--backing-mm", "v0": "--v0",
          "spacing_mm": "--spacing-mm", "plate_mm": "--plate-mm", "end_us": "--end-us",
          "output_us": "--output-us", "diameter_mm": "--diameter-mm",
          "length_mm": "--length-mm"}


def build_command(request: LaunchRequest, runs_dir: str | Path, overwrite: bool = False):
    """Validate a request and return ``(argv, out_path, case)``.

    Raises
    ------
    ValueError
        A bad name, an existing output (unless ``overwrite``), a rank count outside
        ``[1, max_ranks()]``, or any case rule of the command line (``CaseError``).
    """
    from solver.config import load_case

    if not NAME_PATTERN.match(request.name or ""):
        raise ValueError("run name: 1-64 letters, digits, '_' or '-', starting with a letter "
                         f"or digit; got {request.name!r}")
    ranks = int(request.ranks)
    if not 1 <= ranks <= max_ranks():
        raise ValueError(f"ranks must lie in [1, {max_ranks()}], got {request.ranks!r}")
    case = load_case(request.case_file, request.overrides())
    runs = Path(runs_dir)
    out = runs / f"{request.name}.h5"
    if out.exists() and not overwrite:
        raise ValueError(f"a run named {request.name!r} exists already in {runs}")
    argv = [sys.executable, "-m", "solver", "run"]
    if request.case_file:
        argv.append(str(request.case_file))
    for key, value in request.overrides().items():
        if value is None:
            continue
        if key == "quarter":
            argv.append("--quarter" if value else "--full")
        elif key in _FLAGS:
            argv += [_FLAGS[key], repr(float(value))]
        else:
            raise ValueError(f"no command-line flag for {key!r}")
    argv += ["--out", str(out)]
    if overwrite:
        argv.append("--overwrite")
    if ranks > 1:
        argv = [_mpirun(), "-n", str(ranks), *argv]
    return argv, out, case


class RunProcess:
    """One started run: its process, log file and output file.

    Parameters
    ----------
    argv : list of str
        The command (from :func:`build_command`).
    out : Path
        The run file it writes.
    """

    def __init__(self, argv: list[str], out: Path):
        self.argv = list(argv)
        self.out = Path(out)
        self.log_path = self.out.with_suffix(".log")
        self.out.parent.mkdir(parents=True, exist_ok=True)
        self._log = open(self.log_path, "wb")
        env = {**os.environ, "PYTHONUNBUFFERED": "1"}
        self.process = subprocess.Popen(self.argv, stdout=self._log, stderr=subprocess.STDOUT,
                                        stdin=subprocess.DEVNULL, env=env,
                                        start_new_session=True)

    @property
    def name(self) -> str:
        """The run's name."""
        return self.out.stem

    def poll(self) -> int | None:
        """The exit code, or None while it runs."""
        code = self.process.poll()
        if code is not None and not self._log.closed:
            self._log.close()
        return code

    def cancel(self, timeout_s: float = 10.0) -> int:
        """Stop the run (SIGTERM to its process group, SIGKILL after ``timeout_s``)."""
        if self.poll() is None:
            try:
                os.killpg(self.process.pid, signal.SIGTERM)
            except ProcessLookupError:
                pass
            try:
                self.process.wait(timeout=timeout_s)
            except subprocess.TimeoutExpired:
                os.killpg(self.process.pid, signal.SIGKILL)
                self.process.wait()
        return self.poll()

    def last_line(self, max_bytes: int = 4096) -> str:
        """The latest line of the run's output (a progress bar's latest state)."""
        try:
            with open(self.log_path, "rb") as fh:
                fh.seek(0, os.SEEK_END)
                size = fh.tell()
                fh.seek(max(size - max_bytes, 0))
                text = fh.read().decode(errors="replace")
        except OSError:
            return ""
        pieces = [p.strip() for p in re.split(r"[\r\n]", text) if p.strip()]
        return pieces[-1] if pieces else ""
