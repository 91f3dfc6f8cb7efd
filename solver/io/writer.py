"""Write a run as it goes: particle snapshots, the time series, metadata, and the summary.

Design (see ``docs/hdf5_layout.md``):

- **One file per run, gathered to a writer rank.** h5py has no parallel HDF5, so rank 0 writes;
  the other ranks stream their pieces to it one rank at a time with buffer ``Send``/``Recv``
  (:mod:`solver.io.gather`), so rank 0 never holds more than one rank's piece beyond its own.
- **Not SWMR, default file format, flushed after each snapshot.** An SWMR file killed mid-run does
  not open without ``swmr=True`` (so not in ParaView); this file always opens plainly. Readers open
  it with file locking off, and trust only what ``/run/progress`` says is committed: the counters
  are written after the data and before each ``flush()``.
- **Commit order per snapshot:** grow and fill the particle datasets, then the VTKHDF ``Steps``
  entries other than the step times, ``flush()``; ``NSteps``, ``flush()``; the step time
  (``Steps/Values``), ``flush()``; ``/run/progress``, ``flush()``. On disk ``Steps/Values`` is
  never longer than ``NSteps`` (VTK's reader corrupts its heap on such a file, see
  ``_commit_snapshot``). A kill at any point leaves the committed snapshots readable; whatever
  lies past them is ignored by :func:`solver.io.reader.open_run` (``/run/progress``) and by VTK
  (``NSteps``; killed after that flush and before the last, VTK lists the new step, whose data
  are complete), and cut away by :meth:`RunWriter.resume`.
- **Errors never touch committed data:** the free disk space is checked before a snapshot, and an
  ``OSError`` while writing raises :class:`SnapshotWriteError` without advancing the counters.

Examples
--------
>>> w = RunWriter("runs/demo.h5", overwrite=True)                       # doctest: +SKIP
>>> w.write_metadata({"v0": 675.0}, {"steel": {"density": 7850.0}})      # doctest: +SKIP
>>> w.write_snapshot(0.0, 0, particles.fields())                         # doctest: +SKIP
>>> w.append_series({"step": 1, "time": 1e-8, "v_proj": 674.9})          # doctest: +SKIP
>>> w.finish({"v_r": 612.0})                                             # doctest: +SKIP
"""

from __future__ import annotations

import dataclasses
import datetime as _dt
import json
import os
import shutil
import socket
import time as _time
from collections.abc import Mapping
from pathlib import Path

import h5py
import numpy as np

from solver.ranks import rank_of, size_of

from . import layout
from .errors import OutputExistsError, OutputPathError, RunFileError, SnapshotWriteError
from .gather import WRITER_RANK, allgather_counts, raise_if_any, share_error, stream_to_writer

#: bytes per particle of the vertex cell topology (int64 connectivity + offset)
_VERTEX_BYTES = 16


def _utc_now() -> str:
    return _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds")


def _json_default(obj):
    if callable(getattr(obj, "to_dict", None)):  # typed objects that know their plain form
        return obj.to_dict()
    if isinstance(obj, Mapping):
        return dict(obj)
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return dataclasses.asdict(obj)
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    return str(obj)  # Path, enum, ...: metadata is for people; never fail a run over it


def to_json(obj) -> str:
    """JSON text of a metadata object (dicts, dataclasses, numpy values; others as ``str``)."""
    return json.dumps(obj, default=_json_default, sort_keys=True)


def _check_output_path(path: Path, mode: str) -> None:
    """Refuse clearly before HDF5 gets a chance to fail cryptically."""
    if path.is_dir():
        raise OutputPathError(f"output path {path} is a directory")
    parent = path.parent if str(path.parent) else Path(".")
    if not parent.is_dir():
        raise OutputPathError(f"cannot write {path}: folder {parent} does not exist")
    if mode == "resume":
        if not path.is_file():
            raise OutputPathError(f"cannot resume {path}: no such file")
        if not os.access(path, os.W_OK):
            raise OutputPathError(f"cannot resume {path}: file is not writable")
        return
    if path.exists() and mode != "overwrite":
        raise OutputExistsError(f"output file {path} exists (use --overwrite to replace it)")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise OutputPathError(f"cannot write {path}: folder {parent} is not writable")


class RunWriter:
    """Writer of one run file, usable as the run layer's snapshot and step hooks.

    Collective over ``comm``: every rank constructs it and calls :meth:`write_snapshot` with its
    own particles; :meth:`append_series`, :meth:`write_metadata` and :meth:`finish` take global
    values (the same on every rank) and write them on the writer rank. Serial when ``comm`` is
    ``None`` or has one rank (no MPI call is made then).

    Parameters
    ----------
    path : str or Path
        The run file (conventionally ``runs/NAME.h5``).
    comm : mpi4py communicator, optional
    overwrite : bool
        Replace an existing file; otherwise an existing file raises :class:`OutputExistsError`.
    resume : bool
        Continue an existing run file: cut it back to its last committed snapshot (see
        :meth:`resume`, which also returns that snapshot).
    chunk_rows : int
        HDF5 chunk length of the per-particle datasets.
    vertex_cells : bool
        Write one VTK vertex cell per particle so ParaView renders the points directly
        (16 bytes per particle per snapshot). Without them the points still load.
    series_flush_s : float
        Buffered time-series rows are written at each snapshot and at least this often (s).
    """

    def __init__(self, path, comm=None, *, overwrite: bool = False, resume: bool = False,
                 chunk_rows: int = 16384, vertex_cells: bool = True,
                 series_flush_s: float = 2.0):
        self.path = Path(path)
        self.comm = comm
        self.rank = rank_of(comm)
        self.size = size_of(comm)
        self.chunk_rows = int(chunk_rows)
        self.vertex_cells = bool(vertex_cells)
        self.series_flush_s = float(series_flush_s)
        self._file = None
        self._schema: dict[str, tuple[np.dtype, tuple]] | None = None
        self._series_names: list[str] | None = None
        self._series_rows: list[dict] = []
        self._last_series_flush = _time.monotonic()
        self._broken: str | None = None
        self._frozen = False
        self._closed = False
        mode = "resume" if resume else ("overwrite" if overwrite else "create")
        error = None
        if self.rank == WRITER_RANK:
            try:
                self._open(mode)
            except RunFileError as exc:
                error = exc
            except OSError as exc:
                error = OutputPathError(f"cannot open {self.path} for writing: {exc}")
        share_error(comm, error)
        self._schema, self._n_snapshots = self._share_state()

    # ------------------------------------------------------------------ opening
    def _open(self, mode: str) -> None:
        _check_output_path(self.path, mode)
        if mode == "resume":
            from .reader import open_run

            state = open_run(self.path)
            if state.status == "corrupt":
                raise OutputPathError(f"cannot resume {self.path}: {state.problem}")
            if state.status == "running":
                raise OutputPathError(f"cannot resume {self.path}: its writer is still running")
            f = h5py.File(self.path, "r+", locking=False, rdcc_nbytes=0)
            progress = f["run/progress"][:]
            n_snap = int(progress[layout.PROGRESS_SNAPSHOTS])
            rows = int(f["run/snapshot_series_rows"][n_snap - 1]) if n_snap else 0
            layout.truncate_to(f, n_snap, rows)
            progress[layout.PROGRESS_SERIES_ROWS] = rows
            f["run/progress"][:] = progress
            f["run/status"][()] = np.bytes_("running")
            f["run/meta"].attrs["resumed_utc"] = _utc_now()
            self._file = f
            self._series_names = list(f["run/series"]) or None
        else:
            if mode == "overwrite" and self.path.exists():
                self.path.unlink()
            f = h5py.File(self.path, "w-", locking=False, rdcc_nbytes=0)
            self._file = f
            layout.create_skeleton(f, self.chunk_rows)
            f["run/meta"].attrs["start_time_utc"] = _utc_now()
        f["run"].attrs["writer_pid"] = np.int64(os.getpid())
        f["run"].attrs["writer_host"] = socket.gethostname()
        f["run/meta"].attrs["mpi_size"] = np.int64(self.size)
        f["run/heartbeat_unix"][()] = _time.time()
        f.flush()

    def _share_state(self):
        """Field schema and snapshot count of the opened file, known on every rank."""
        schema, n_snap = None, 0
        if self.rank == WRITER_RANK:
            n_snap = int(self._file["run/progress"][layout.PROGRESS_SNAPSHOTS])
            pd = self._file["VTKHDF/PointData"]
            schema = {name: (np.dtype(pd[name].attrs["numpy_dtype"]), pd[name].shape[1:])
                      for name in pd} or None
            if schema is not None:
                schema[layout.POINTS_FIELD] = (np.dtype(np.float64), (3,))
        if self.size > 1:
            schema, n_snap = self.comm.bcast((schema, n_snap), root=WRITER_RANK)  # once
        return schema, n_snap

    # ------------------------------------------------------------------ snapshots
    def _check_fields(self, fields: dict) -> dict[str, np.ndarray]:
        if self._broken:
            raise SnapshotWriteError(f"writer for {self.path} stopped after: {self._broken}")
        if layout.POINTS_FIELD not in fields:
            raise ValueError(f"snapshot fields need the positions {layout.POINTS_FIELD!r}")
        arrays = {name: np.asarray(a) for name, a in fields.items()}
        n = arrays[layout.POINTS_FIELD].shape[0]
        for name, a in arrays.items():
            if a.ndim == 0 or a.shape[0] != n:
                raise ValueError(f"field {name!r} has shape {a.shape}, expected leading dim {n}")
            if a.ndim > 2:
                raise ValueError(f"field {name!r} has {a.ndim} dimensions; at most 2 are stored")
            layout.encode_dtype(a.dtype)
        if arrays[layout.POINTS_FIELD].shape[1:] != (3,):
            raise ValueError(f"positions must have shape (N, 3), got {arrays['x'].shape}")
        schema = {name: (a.dtype, a.shape[1:]) for name, a in arrays.items()}
        if self._schema is not None and set(schema) != set(self._schema):
            raise ValueError(f"snapshot fields {sorted(schema)} differ from the file's "
                             f"{sorted(self._schema)}")
        if self._schema is not None:
            for name, (dt, tail) in self._schema.items():
                if tail != schema[name][1]:
                    raise ValueError(f"field {name!r} changed shape to {schema[name][1]}")
                arrays[name] = arrays[name].astype(dt, copy=False)
        return arrays

    def write_snapshot(self, time: float, step: int, fields: dict) -> int:
        """Write one snapshot of all particle fields (collective); returns its index.

        Parameters
        ----------
        time : float
            Simulated time, s.
        step : int
            Time-step number.
        fields : dict of str to ndarray
            This rank's particles: every array with leading dimension N, positions under ``"x"``
            (m). Bool fields are stored as uint8 and read back as bool.

        Raises
        ------
        SnapshotWriteError
            Not enough disk space, or an I/O error. The snapshots written before are intact.
        """
        try:
            return self._write_snapshot(time, step, fields)
        except SnapshotWriteError as exc:  # every rank now knows the writer is broken
            if self._broken is None:
                self._broken = str(exc)
            raise

    def _write_snapshot(self, time, step, fields):
        error, arrays = None, None
        try:
            arrays = self._check_fields(fields)
        except (ValueError, SnapshotWriteError) as exc:
            error = exc
        raise_if_any(self.comm, error)
        if self._schema is None and self.size > 1:
            # first snapshot: every rank sends its pieces in the writer rank's dtypes (once)
            schema = {n: (a.dtype.str, a.shape[1:]) for n, a in arrays.items()}
            schema = self.comm.bcast(schema if self.rank == WRITER_RANK else None,
                                     root=WRITER_RANK)
            if set(schema) != set(arrays) or any(
                    schema[n][1] != a.shape[1:] for n, a in arrays.items()):
                error = ValueError(f"rank {self.rank}'s snapshot fields do not match the "
                                   "writer rank's (names or shapes)")
            else:
                arrays = {n: a.astype(schema[n][0], copy=False) for n, a in arrays.items()}
            raise_if_any(self.comm, error)
        names = sorted(arrays)
        counts = allgather_counts(self.comm, arrays[layout.POINTS_FIELD].shape[0])
        total = int(counts.sum())
        error = None
        if self.rank == WRITER_RANK:
            try:
                if self._schema is None:
                    self._create_fields(arrays)
                self._check_space(arrays, total)
                self._grow_points(total)
            except (OSError, ValueError) as exc:
                error = self._fail(exc, "before writing")
        share_error(self.comm, error)
        self._schema = {name: (a.dtype, a.shape[1:]) for name, a in arrays.items()}

        for tag, name in enumerate(names):
            ds = self._target(name)
            stream_to_writer(self.comm, arrays[name], counts,
                             lambda off, piece, ds=ds: self._write_rows(ds, off, piece), tag=tag)
        error = None
        if self.rank == WRITER_RANK:
            try:
                if self._broken is None:
                    self._commit_snapshot(time, step, total)
            except (OSError, RuntimeError) as exc:
                error = self._fail(exc, "while committing")
            if self._broken is not None and error is None:
                error = SnapshotWriteError(f"could not write a snapshot to {self.path}: "
                                           f"{self._broken}; earlier snapshots are intact")
        share_error(self.comm, error)
        self._n_snapshots += 1
        return self._n_snapshots - 1

    @property
    def n_snapshots(self) -> int:
        """Snapshots committed so far (the same on every rank)."""
        return self._n_snapshots

    def _create_fields(self, arrays):
        for name, a in arrays.items():
            if name != layout.POINTS_FIELD:
                layout.add_point_field(self._file, name, a.dtype, a.shape[1:], self.chunk_rows)

    def _check_space(self, arrays, total):
        per_particle = sum(a.dtype.itemsize * int(np.prod(a.shape[1:])) for a in arrays.values())
        need = total * (per_particle + (_VERTEX_BYTES if self.vertex_cells else 0))
        free = shutil.disk_usage(self.path.parent if str(self.path.parent) else ".").free
        margin = 16 * 2**20
        if free < 1.1 * need + margin:
            raise SnapshotWriteError(
                f"not enough disk space for a snapshot of {total} particles in {self.path}: "
                f"{need / 2**20:.1f} MiB needed, {free / 2**20:.1f} MiB free")

    def _grow_points(self, total):
        vtk = self._file["VTKHDF"]
        self._row0 = layout.grow(vtk["Points"], total)
        for name in vtk["PointData"]:
            layout.grow(vtk["PointData"][name], total)

    def _target(self, name):
        if self.rank != WRITER_RANK:
            return None
        if name == layout.POINTS_FIELD:
            return self._file["VTKHDF/Points"]
        return self._file["VTKHDF/PointData"][name]

    def _write_rows(self, ds, offset, piece):
        if self._broken is not None or piece.shape[0] == 0:
            return
        try:
            start = self._row0 + offset
            ds[start:start + piece.shape[0]] = piece.astype(ds.dtype, copy=False)
        except (OSError, RuntimeError) as exc:
            self._fail(exc, f"writing {ds.name}")

    def _commit_snapshot(self, time, step, total):
        f = self._file
        vtk = f["VTKHDF"]
        steps = vtk["Steps"]
        k = steps["Values"].shape[0]
        point_offset = self._row0
        cell_off = np.zeros(len(layout.TOPOLOGIES), dtype=np.int64)
        conn_off = np.zeros(len(layout.TOPOLOGIES), dtype=np.int64)
        for t, topo in enumerate(layout.TOPOLOGIES):
            g = vtk[topo]
            cell_off[t] = int(g["NumberOfCells"][:].sum())
            conn_off[t] = g["Connectivity"].shape[0]
            n = total if (topo == "Vertices" and self.vertex_cells) else 0
            layout.append(g["NumberOfCells"], n)
            layout.append(g["NumberOfConnectivityIds"], n)
            layout.append(g["Offsets"], np.arange(n + 1, dtype=np.int64))
            if n:
                layout.append(g["Connectivity"], np.arange(n, dtype=np.int64))
        layout.append(vtk["NumberOfPoints"], total)
        layout.append(steps["PartOffsets"], k)
        layout.append(steps["NumberOfParts"], 1)
        layout.append(steps["PointOffsets"], point_offset)
        layout.append(steps["CellOffsets"], cell_off)
        layout.append(steps["ConnectivityIdOffsets"], conn_off)
        for name in steps["PointDataOffsets"]:
            layout.append(steps["PointDataOffsets"][name], point_offset)
        self._flush_series_rows()
        run = f["run"]
        series_rows = self._series_row_count()
        layout.append(run["snapshot_step"], int(step))
        layout.append(run["snapshot_series_rows"], series_rows)
        # VTK's reader sizes its buffer of step times by NSteps and then reads all of
        # Steps/Values into it: a Values longer than NSteps corrupts its heap (a file killed
        # between the two crashed the reader, in ParaView too). So NSteps grows, on disk, before
        # Values does; a file killed in between shows VTK the new step without its time.
        f.flush()
        steps.attrs.modify("NSteps", np.int64(k + 1))
        f.flush()
        layout.append(steps["Values"], float(time))
        self._publish(np.array([k + 1, series_rows, int(step)], dtype=np.int64))

    def _publish(self, progress) -> None:
        """Make what was written durable, then the counters that say so: two flushes.

        The counters (``/run/progress``, the heartbeat) are written in place, and HDF5 may put
        them in the file before the metadata of the data they count (its cache writes when it
        likes, and a flush writes raw data before the superblock): a writer killed in between
        left a committed snapshot past the file's recorded end ("addr overflow" on reading it;
        once in 8 kill -9 trials on a loaded machine). Flushing first puts the data, their
        metadata and the file's end on disk; the counters then only overwrite fixed-size values
        in place, in one more flush.
        """
        f = self._file
        f.flush()
        f["run/progress"][:] = progress
        f["run/heartbeat_unix"][()] = _time.time()
        f.flush()

    def _fail(self, exc, where) -> SnapshotWriteError:
        if isinstance(exc, SnapshotWriteError):
            self._broken = str(exc)
            return exc
        self._freeze()
        self._broken = f"{type(exc).__name__} {where}: {exc}"
        return SnapshotWriteError(f"could not write a snapshot to {self.path} ({self._broken}); "
                                  "earlier snapshots are intact")

    def _freeze(self) -> None:
        """After an I/O error, let nothing more reach the disk, not even HDF5's flush at close.

        A flush that fails half way (disk full) can leave the file unreadable; the last good
        flush is intact on disk. HDF5's descriptor is replaced by a read-only one on the same
        file, so every later write fails before touching it.
        """
        if self._frozen or self._file is None:
            return
        self._frozen = True
        try:
            status_offset = self._file["run/status"].id.get_offset()
            fd = self._file.id.get_vfd_handle()
            readonly = os.open(self.path, os.O_RDONLY)
            os.dup2(readonly, fd)
            os.close(readonly)
        except (OSError, ValueError, TypeError, KeyError):
            return
        if status_offset is not None:  # 16 bytes in place: marks the run failed, moves nothing
            try:
                rw = os.open(self.path, os.O_WRONLY)
                try:
                    os.pwrite(rw, np.bytes_("failed").ljust(16, b"\0"), status_offset)
                finally:
                    os.close(rw)
            except OSError:
                pass

    # ------------------------------------------------------------------ time series
    def append_series(self, row: dict) -> None:
        """Record one row of the global time series (same values on every rank).

        Rows are buffered and written at each snapshot and every ``series_flush_s`` seconds.
        The columns are fixed by the first row; each value is a number.
        """
        if self.rank != WRITER_RANK:
            return
        if self._series_names is None:
            self._series_names = list(row)
        elif set(row) != set(self._series_names):
            raise ValueError(f"series row keys {sorted(row)} differ from {self._series_names}")
        self._series_rows.append(row)
        if _time.monotonic() - self._last_series_flush > self.series_flush_s:
            if self._broken is None:
                try:
                    self._flush_series_rows()
                    progress = self._file["run/progress"][:]
                    progress[layout.PROGRESS_SERIES_ROWS] = self._series_row_count()
                    self._publish(progress)
                except (OSError, RuntimeError) as exc:
                    raise self._fail(exc, "writing series rows") from exc

    def _series_row_count(self) -> int:
        g = self._file["run/series"]
        names = list(g)
        return g[names[0]].shape[0] if names else 0

    def _flush_series_rows(self):
        self._last_series_flush = _time.monotonic()
        if not self._series_rows:
            return
        g = self._file["run/series"]
        for name in self._series_names:
            col = np.array([r[name] for r in self._series_rows])
            if name not in g:
                dtype = np.int64 if col.dtype.kind in "iub" else np.float64
                g.create_dataset(name, shape=(0,), maxshape=(None,), dtype=dtype, chunks=(4096,))
            layout.append(g[name], col)
        self._series_rows = []

    # ------------------------------------------------------------------ metadata, end
    def write_metadata(self, case, materials=None, *, code_version: str | None = None,
                       extra: dict | None = None) -> None:
        """Store the validated case, the material parameters and the code version (as JSON)."""
        if self.rank != WRITER_RANK:
            return
        if code_version is None:
            from solver import __version__ as code_version
        meta = self._file["run/meta"].attrs
        meta["case_json"] = to_json(case)
        meta["materials_json"] = to_json(materials if materials is not None else {})
        meta["code_version"] = str(code_version)
        meta["extra_json"] = to_json(extra or {})
        self._file.flush()

    def finish(self, summary=None, *, status: str = "finished", error: str | None = None) -> None:
        """Write the summary, end time and final status, and close the file (collective)."""
        if self._closed:
            return
        if status not in layout.STATUSES:
            raise ValueError(f"status must be one of {layout.STATUSES}, got {status!r}")
        self._closed = True
        problem = None
        try:
            self._finish_on_writer(summary, status, error)
        except (OSError, ValueError) as exc:
            problem = exc
        share_error(self.comm, problem)

    def _finish_on_writer(self, summary, status, error):
        if self.rank != WRITER_RANK:
            return
        f = self._file
        try:
            if not self._frozen:
                self._write_end(f, summary, status, error)
        except (OSError, RuntimeError) as exc:
            self._freeze()
            raise SnapshotWriteError(f"could not finish {self.path}: {exc}") from exc
        finally:
            try:
                f.close()
            except (OSError, RuntimeError):
                if not self._frozen:
                    raise SnapshotWriteError(f"could not close {self.path}") from None

    def _write_end(self, f, summary, status, error):
        if self._broken is None:
            self._flush_series_rows()
            f.flush()  # the rows before the counter that says so (see _publish)
            f["run/progress"][layout.PROGRESS_SERIES_ROWS] = self._series_row_count()
        meta = f["run/meta"].attrs
        meta["summary_json"] = to_json(summary if summary is not None else {})
        meta["end_time_utc"] = _utc_now()
        if error or self._broken:
            meta["error"] = error or self._broken
        f["run/status"][()] = np.bytes_("failed" if self._broken else status)
        f.flush()

    def close(self) -> None:
        """Close without a summary; the run counts as failed unless :meth:`finish` ran."""
        self.finish(status="failed", error="writer closed before the run finished")

    def __enter__(self):
        return self

    def __exit__(self, exc_type, exc, tb):
        if exc is not None:
            self.finish(status="failed", error=f"{exc_type.__name__}: {exc}")
        else:
            self.close()
        return False

    # ------------------------------------------------------------------ restart
    @classmethod
    def resume(cls, path, comm=None, **kwargs):
        """Reopen a stopped run to continue it; returns ``(writer, state)``.

        ``state`` is the last complete snapshot (:class:`solver.io.reader.RestartState`) read on
        every rank, before the writer cuts the file back to it.
        """
        from .reader import read_restart

        state = read_restart(path)
        if size_of(comm) > 1:
            comm.Barrier()
        return cls(path, comm, resume=True, **kwargs), state
