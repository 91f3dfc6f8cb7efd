"""The run catalogue: the SPH run files of one directory, read through :mod:`solver.io`.

This is the only module of the explorer that opens run files. It keeps the views away from the
file layout (an adapter over :func:`solver.io.open_run`), stays inside its directory, and never
lets one bad file break the listing: a corrupt, partial or foreign file becomes an entry with
status ``"corrupt"`` and a one-line reason.

Examples
--------
>>> cat = RunCatalogue("runs")                         # doctest: +SKIP
>>> [(e.name, e.status) for e in cat.entries()]        # doctest: +SKIP
[('paper_3_7_coarse', 'finished')]
>>> run = cat.open("paper_3_7_coarse")                 # doctest: +SKIP
>>> run.read_snapshot(-1, ["x", "damage"])             # doctest: +SKIP
"""

from __future__ import annotations

import math
import threading
from collections import OrderedDict
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

#: file name patterns listed as runs
RUN_SUFFIXES = (".h5", ".hdf5")

#: display name -> candidate snapshot field names, first found wins (units after the conversion
#: in :func:`field_values`)
FIELD_CHOICES = {
    "damage (-)": ("damage",),
    "plastic strain (-)": ("eps_p", "plastic_strain"),
    "von Mises stress (MPa)": ("von_mises", "sigma_vm", "S"),
    "pressure (MPa)": ("pressure", "p"),
    "speed (m/s)": ("v", "velocity"),
    "material": ("mat", "material"),
    "temperature (K)": ("temperature", "T"),
}

#: short field names (the command line's ``--field``) -> display name
FIELD_NAMES = {
    "damage": "damage (-)",
    "plastic_strain": "plastic strain (-)",
    "von_mises": "von Mises stress (MPa)",
    "pressure": "pressure (MPa)",
    "speed": "speed (m/s)",
    "material": "material",
    "temperature": "temperature (K)",
}

#: material roles by material id (:mod:`solver.geometry`: 0 projectile, 1 ceramic, 2 backing)
MATERIAL_ROLES = {0: ("projectile", "material"), 1: ("target", "ceramic"),
                  2: ("target", "backing")}

#: bytes of decoded snapshot fields kept by :data:`SNAPSHOT_CACHE`
SNAPSHOT_CACHE_BYTES = 512 * 2**20


def _first(mapping: dict, *keys, default=None):
    for key in keys:
        if isinstance(mapping, dict) and mapping.get(key) is not None:
            return mapping[key]
    return default


def _number(value) -> float | None:
    try:
        value = float(value)
    except (TypeError, ValueError):
        return None
    return value if math.isfinite(value) else None


def case_summary(case: dict) -> dict:
    """h1, h2 (mm), V0 (m/s), spacing (mm) of a stored case, in either stored form.

    Parameters
    ----------
    case : dict
        The case as stored in a run file's metadata: the SI dataclass form (``target.h1`` in m)
        or the case-file form in edge units (``target.ceramic_mm``).

    Returns
    -------
    dict
        ``h1_mm``, ``h2_mm``, ``v0``, ``spacing_mm``, ``quarter``, ``name``; None where absent.
    """
    case = case if isinstance(case, dict) else {}
    target = case.get("target", {}) or {}
    proj = case.get("projectile", {}) or {}
    res = case.get("resolution", {}) or {}
    run = case.get("run", {}) or {}

    def mm(table, edge_key, si_key):
        edge = _number(_first(table, edge_key))
        if edge is not None:
            return edge
        si = _number(_first(table, si_key))
        return None if si is None else si * 1e3

    return {
        "h1_mm": mm(target, "ceramic_mm", "h1"),
        "h2_mm": mm(target, "backing_mm", "h2"),
        "v0": _number(_first(proj, "v0")),
        "spacing_mm": mm(res, "spacing_mm", "spacing"),
        "quarter": bool(_first(run, "quarter", default=False)),
        "name": case.get("name"),
    }


def run_summary(summary: dict) -> dict:
    """V_r (m/s), cone radius (mm), absorbed energy (J), penetration time (us) of a summary.

    Accepts SI keys (``cone_radius`` in m, ``penetration_time`` in s) or edge-unit keys
    (``cone_radius_mm``, ``penetration_time_us``); None where absent or not finite.
    """
    summary = summary if isinstance(summary, dict) else {}
    cone = _number(_first(summary, "cone_radius_mm"))
    if cone is None:
        si = _number(_first(summary, "cone_radius"))
        cone = None if si is None else si * 1e3
    t_pen = _number(_first(summary, "penetration_time_us"))
    if t_pen is None:
        si = _number(_first(summary, "penetration_time", "penetration_time_s"))
        t_pen = None if si is None else si * 1e6
    return {
        "v_r": _number(_first(summary, "v_r", "residual_velocity")),
        "cone_radius_mm": cone,
        "e_abs_j": _number(_first(summary, "e_abs_j", "absorbed_energy_j", "absorbed_energy")),
        "penetration_time_us": t_pen,
    }


@dataclass
class RunEntry:
    """One file of the runs directory as the browser lists it.

    Attributes
    ----------
    name : str
        File name without suffix (the key of :meth:`RunCatalogue.open`).
    path : Path
        The file, inside the catalogue's directory.
    status : str
        "running", "finished", "failed" or "corrupt".
    problem : str
        Why a run is corrupt or failed ('' otherwise).
    n_snapshots : int
        Complete snapshots.
    case : dict
        :func:`case_summary` of the stored case.
    summary : dict
        :func:`run_summary` of the stored run summary.
    """

    name: str
    path: Path
    status: str
    problem: str = ""
    n_snapshots: int = 0
    case: dict = field(default_factory=dict)
    summary: dict = field(default_factory=dict)

    def label(self) -> str:
        """One line for the browser: name, status, case and result."""
        c, s = self.case, self.summary
        parts = [f"{self.name} [{self.status}]"]
        if c.get("h1_mm") is not None and c.get("h2_mm") is not None:
            parts.append(f"{c['h1_mm']:g}/{c['h2_mm']:g} mm")
        if c.get("v0") is not None:
            parts.append(f"V0 {c['v0']:g} m/s")
        if s.get("v_r") is not None:
            parts.append(f"V_r {s['v_r']:.1f} m/s")
        return ", ".join(parts)


class RunCatalogue:
    """The run files of one directory, re-read only when a file changes.

    Parameters
    ----------
    runs_dir : str or Path
        The directory. Nothing outside it is opened: names are looked up in the listing, and
        files (or links) that resolve outside the directory are left out.
    """

    def __init__(self, runs_dir: str | Path):
        self.runs_dir = Path(runs_dir)
        self._cache: dict[str, tuple[tuple, RunEntry]] = {}

    def _root(self) -> Path:
        return self.runs_dir.resolve()

    def _paths(self) -> list[Path]:
        if not self.runs_dir.is_dir():
            return []
        root = self._root()
        out = []
        for path in sorted(self.runs_dir.iterdir()):
            if path.suffix.lower() not in RUN_SUFFIXES:
                continue
            try:
                real = path.resolve(strict=True)
            except OSError:
                continue
            if real.parent != root or not real.is_file():
                continue  # a link out of the directory, or a directory named *.h5
            out.append(path)
        return out

    def entries(self) -> list[RunEntry]:
        """All runs, sorted by name; a changed file (size, mtime) is read again."""
        found = {}
        for path in self._paths():
            try:
                st = path.stat()
                stamp = (st.st_size, st.st_mtime_ns)
            except OSError:
                continue
            cached = self._cache.get(path.name)
            if cached is not None and cached[0] == stamp and cached[1].status != "running":
                entry = cached[1]
            else:
                entry = self._read_entry(path)
            found[path.name] = (stamp, entry)
        self._cache = found
        return [entry for _, entry in found.values()]

    def names(self) -> list[str]:
        """Run names, sorted."""
        return [e.name for e in self.entries()]

    def entry(self, name: str) -> RunEntry:
        """The entry of one run name.

        Raises
        ------
        KeyError
            For a name that is not a run file of this directory.
        """
        for e in self.entries():
            if e.name == name:
                return e
        raise KeyError(f"no run named {name!r} in {self.runs_dir}")

    def open(self, name: str):
        """The reader (:class:`solver.io.RunFile`) of one listed run.

        Raises
        ------
        KeyError
            For a name that is not listed.
        ValueError
            For a corrupt run (the reason is the message).
        """
        e = self.entry(name)
        if e.status == "corrupt":
            raise ValueError(f"run {name!r} cannot be read: {e.problem}")
        from solver.io import open_run

        return open_run(e.path)

    @staticmethod
    def _read_entry(path: Path) -> RunEntry:
        entry = RunCatalogue._read_entry_raw(path)
        entry.problem = entry.problem.replace(str(path), path.name)
        return entry

    @staticmethod
    def _read_entry_raw(path: Path) -> RunEntry:
        name = path.stem
        try:
            from solver.io import open_run

            run = open_run(path)
        except Exception as exc:  # one bad file must not break the listing
            return RunEntry(name, path, "corrupt", f"{type(exc).__name__}: {exc}")
        if run.status == "corrupt":
            return RunEntry(name, path, "corrupt", run.problem)
        try:
            meta = run.metadata()
        except Exception as exc:
            return RunEntry(name, path, "corrupt", f"unreadable metadata: {exc}")
        return RunEntry(
            name=name,
            path=path,
            status=run.status,
            problem=run.problem or str(meta.get("error", "") or ""),
            n_snapshots=run.n_snapshots,
            case=case_summary(meta.get("case", {})),
            summary=run_summary(meta.get("summary", {})),
        )


def available_fields(field_names) -> list[str]:
    """Display names of :data:`FIELD_CHOICES` that a run's snapshot fields can give."""
    names = set(field_names)
    return [label for label, keys in FIELD_CHOICES.items() if any(k in names for k in keys)]


def source_field(label: str, field_names) -> str:
    """The stored field behind a display name (the first candidate present)."""
    for key in FIELD_CHOICES[label]:
        if key in set(field_names):
            return key
    raise KeyError(f"no field for {label!r} among {sorted(field_names)}")


def field_values(label: str, key: str, values: np.ndarray) -> np.ndarray:
    """One scalar per particle for a display name, in the unit its label names.

    Parameters
    ----------
    label : str
        A key of :data:`FIELD_CHOICES`.
    key : str
        The stored field (from :func:`source_field`).
    values : ndarray
        That field's array: (N,) scalars, (N, 3) velocity, or (N, 6) deviatoric stress in the
        order xx, yy, zz, xy, yz, zx (docs/conventions.md) for ``key == "S"``.
    """
    a = np.asarray(values)
    if label.startswith("speed"):
        return np.linalg.norm(a.reshape(len(a), -1), axis=1)
    if key == "S":
        d = a[:, :3]
        s = a[:, 3:]
        j2 = 0.5 * np.sum(d * d, axis=1) + np.sum(s * s, axis=1)
        return np.sqrt(3.0 * j2) * 1e-6
    if "(MPa)" in label:
        return a.astype(float) * 1e-6
    return a.astype(float)


def field_label(name: str) -> str:
    """The display name of a field given by display name, short name or stored name.

    Raises
    ------
    KeyError
        For a name that is none of these (the message lists the short names).
    """
    if name in FIELD_CHOICES:
        return name
    if name in FIELD_NAMES:
        return FIELD_NAMES[name]
    for label, keys in FIELD_CHOICES.items():
        if name in keys:
            return label
    raise KeyError(f"unknown field {name!r}; choose one of {', '.join(FIELD_NAMES)}")


def material_names(case: dict) -> dict[int, str]:
    """Material id -> ``"name (role)"`` from a stored case, e.g. ``{1: "SiC (ceramic)"}``.

    Parameters
    ----------
    case : dict
        The case of a run file's metadata (either stored form); a missing name gives the role
        alone.
    """
    case = case if isinstance(case, dict) else {}
    out = {}
    for mat_id, (table, key) in MATERIAL_ROLES.items():
        role = "projectile" if table == "projectile" else key
        name = (case.get(table) or {}).get(key)
        out[mat_id] = f"{name} ({role})" if name else role
    return out


class SnapshotCache:
    """Decoded snapshot fields, the least recently used dropped first past ``max_bytes``.

    A field is keyed by (file, snapshot index, step, time, field name): a committed snapshot of
    a run does not change, so a cached field stays valid while the file grows.

    Parameters
    ----------
    max_bytes : int
        Bytes of arrays kept.

    Attributes
    ----------
    hits, misses : int
        Fields served from the cache and read from files.
    """

    def __init__(self, max_bytes: int = SNAPSHOT_CACHE_BYTES):
        self.max_bytes = int(max_bytes)
        self._items: OrderedDict[tuple, np.ndarray] = OrderedDict()
        self._bytes = 0
        self._lock = threading.Lock()
        self.hits = 0
        self.misses = 0

    @staticmethod
    def _key(run, index: int, name: str) -> tuple:
        info = run.snapshots[index]
        return (str(Path(run.path).resolve()), info.index, info.step, info.time, name)

    def read(self, run, index: int, names) -> dict[str, np.ndarray]:
        """Fields ``names`` of snapshot ``index`` of ``run`` (a :class:`solver.io.RunFile`).

        The arrays are shared with the cache: do not modify them.
        """
        index = range(run.n_snapshots)[index]  # negative indices; IndexError when outside
        out, missing = {}, []
        with self._lock:
            for name in names:
                key = self._key(run, index, name)
                if key in self._items:
                    self._items.move_to_end(key)
                    out[name] = self._items[key]
                    self.hits += 1
                else:
                    missing.append(name)
        if missing:
            read = run.read_snapshot(index, missing)
            with self._lock:
                for name in missing:
                    array = np.asarray(read[name])
                    array.flags.writeable = False
                    out[name] = array
                    self.misses += 1
                    self._store(self._key(run, index, name), array)
        return {name: out[name] for name in names}

    def _store(self, key: tuple, array: np.ndarray) -> None:
        if array.nbytes > self.max_bytes:
            return
        old = self._items.pop(key, None)
        if old is not None:
            self._bytes -= old.nbytes
        self._items[key] = array
        self._bytes += array.nbytes
        while self._bytes > self.max_bytes and self._items:
            _, dropped = self._items.popitem(last=False)
            self._bytes -= dropped.nbytes

    @property
    def nbytes(self) -> int:
        """Bytes held."""
        return self._bytes

    def clear(self) -> None:
        """Drop everything."""
        with self._lock:
            self._items.clear()
            self._bytes = 0


#: the cache shared by the views of one server process
SNAPSHOT_CACHE = SnapshotCache()
