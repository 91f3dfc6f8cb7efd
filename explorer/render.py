"""Run files -> scene frames, PNG images and movies (no Panel here).

The dashboard's views and ``python -m solver render`` draw through this module: a
:class:`RunRenderer` reads snapshots through the shared :data:`explorer.data.SNAPSHOT_CACHE`,
knows the run's spacing, symmetry, ceramic back face and materials from its metadata, and turns
a snapshot into a :class:`explorer.scenes.SceneFrame` for one view; :func:`write_png` and
:func:`write_movie` draw frames off-screen.

Examples
--------
>>> from solver.io import open_run                                     # doctest: +SKIP
>>> r = RunRenderer(open_run("runs/sample_quick.h5"))                  # doctest: +SKIP
>>> write_png(r, -1, "damage (-)", "section", "damage.png")            # doctest: +SKIP
>>> write_movie(r, "damage (-)", "section", "damage.gif")              # doctest: +SKIP
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from explorer.data import (
    SNAPSHOT_CACHE,
    case_summary,
    field_values,
    material_names,
    source_field,
)
from explorer.scenes import (
    ParticleScene,
    SceneFrame,
    ViewGeometry,
    build_frame,
    field_style,
    mirror_planes,
    mirrored,
    points_bounds,
    view_mask,
    view_note,
)

#: pixels of exported images and movies (multiples of 16, as video encoders want)
EXPORT_SIZE = (1200, 800)
#: movie formats by file suffix
MOVIE_SUFFIXES = (".gif", ".mp4")
#: spacing (m) assumed when a run's case does not say
DEFAULT_SPACING = 1e-3


class RunRenderer:
    """Scene frames of one run.

    Parameters
    ----------
    run : solver.io.RunFile
        An open run (``status`` other than ``"corrupt"``).
    cache : explorer.data.SnapshotCache, optional
        Where decoded snapshots are kept (default: the process-wide one).
    name : str, optional
        Shown in captions (default: the file's stem).

    Attributes
    ----------
    geometry : explorer.scenes.ViewGeometry
        Spacing, symmetry and the ceramic's back face from the stored case.
    materials : dict
        Material id -> name (role).
    """

    def __init__(self, run, cache=None, name: str | None = None):
        self.run = run
        self.cache = SNAPSHOT_CACHE if cache is None else cache
        self.name = name or Path(run.path).stem
        try:
            meta = run.metadata()
        except Exception:  # a run without readable metadata still draws, with defaults
            meta = {}
        case = meta.get("case", {}) or {}
        summary = case_summary(case)
        spacing_mm = summary.get("spacing_mm")
        h1_mm = summary.get("h1_mm")
        self.geometry = ViewGeometry(
            spacing=spacing_mm * 1e-3 if spacing_mm else DEFAULT_SPACING,
            quarter=bool(summary.get("quarter")),
            ceramic_back_z=-h1_mm * 1e-3 if h1_mm else None,
        )
        self.materials = material_names(case)
        self._bounds: dict[tuple, tuple] = {}

    # ------------------------------------------------------------------ times
    @property
    def times_us(self) -> np.ndarray:
        """Simulated time of each snapshot (us)."""
        return np.array([s.time * 1e6 for s in self.run.snapshots])

    def nearest(self, time_us: float) -> int:
        """Index of the snapshot nearest to ``time_us`` (us)."""
        times = self.times_us
        if times.size == 0:
            raise IndexError(f"{self.run.path} has no snapshot")
        return int(np.argmin(np.abs(times - float(time_us))))

    # ------------------------------------------------------------------ data
    def read(self, index: int, names) -> dict:
        """Fields of snapshot ``index`` through the cache."""
        return self.cache.read(self.run, index, list(names))

    def values(self, index: int, label: str) -> np.ndarray:
        """One value per particle of display field ``label`` (in its unit)."""
        key = source_field(label, self.run.field_names)
        return field_values(label, key, self.read(index, [key])[key])

    def reference_positions(self, index: int) -> np.ndarray:
        """Positions (m) at the first snapshot of the particles of snapshot ``index``.

        Matched by the ``id`` field where the run has one; otherwise by order (a run keeps its
        particles). Falls back to the snapshot's own positions when the counts differ.
        """
        x = self.read(index, ["x"])["x"]
        x0 = self.read(0, ["x"])["x"]
        if "id" in self.run.field_names:
            ids = self.read(index, ["id"])["id"]
            ids0 = self.read(0, ["id"])["id"]
            if np.array_equal(ids, ids0):
                return x0
            order = np.argsort(ids0)
            at = np.searchsorted(ids0, ids, sorter=order)
            at = np.clip(at, 0, len(ids0) - 1)
            found = ids0[order[at]] == ids
            out = np.array(x, dtype=float)
            out[found] = x0[order[at[found]]]
            return out
        return x0 if len(x0) == len(x) else x

    def bounds(self, view: str, hidden=()) -> tuple:
        """Axes extent (mm) of a view over the run: first and last snapshots, padded."""
        hidden = tuple(sorted(int(h) for h in hidden))
        n = self.run.n_snapshots
        key = (view, hidden, n)
        if key not in self._bounds:
            points = []
            for index in sorted({0, n - 1}):
                data = self.read(index, ["x", "mat"])
                ref = self.reference_positions(index) if view == "back" else None
                keep = view_mask(view, data["x"], data["mat"], self.geometry, hidden, ref)
                shown, _ = mirrored(data["x"][keep] * 1e3, np.zeros(int(keep.sum())),
                                    mirror_planes(view, self.geometry.quarter))
                points.append(shown)
            self._bounds = {key: points_bounds(np.vstack(points),
                                               0.5 * self.geometry.spacing * 1e3)}
        return self._bounds[key]

    def value_range(self, label: str, view: str, hidden=()) -> tuple | None:
        """The colour range of a field over every snapshot (None where the field fixes one)."""
        style = field_style(label)
        if style.fixed_range is not None or style.categorical:
            return None
        lo, hi = np.inf, -np.inf
        for index in range(self.run.n_snapshots):
            data = self.read(index, ["x", "mat"])
            ref = self.reference_positions(index) if view == "back" else None
            keep = view_mask(view, data["x"], data["mat"], self.geometry, hidden, ref)
            values = self.values(index, label)[keep]
            values = values[np.isfinite(values)]
            if values.size:
                lo, hi = min(lo, float(values.min())), max(hi, float(values.max()))
        if not np.isfinite(lo):
            return None
        return (lo, hi) if hi > lo else (lo, lo + 1.0)

    # ------------------------------------------------------------------ frames
    def caption(self, index: int, label: str, view: str) -> str:
        """Corner text: run, time, field and what the view shows."""
        t_us = self.run.snapshots[index].time * 1e6
        return (f"{self.name}   t = {t_us:.2f} us   {field_style(label).title}\n"
                f"{view_note(view, self.geometry.quarter)}")

    def frame(self, index: int, label: str, view: str, hidden=(), clim=None,
              caption: bool = True) -> SceneFrame:
        """Snapshot ``index`` of display field ``label`` in ``view``, materials ``hidden`` left out.

        Parameters
        ----------
        index : int
            Snapshot (negative counts from the end).
        label : str
            Display field (:data:`explorer.data.FIELD_CHOICES`).
        view : str
            A key of :data:`explorer.scenes.VIEWS`.
        hidden : iterable of int
            Material ids not drawn.
        clim : (float, float), optional
            Colour range (default: the field's fixed range or the shown values' range).
        caption : bool
            Put the caption into the frame.
        """
        index = range(self.run.n_snapshots)[index]
        data = self.read(index, ["x", "mat"])
        ref = self.reference_positions(index) if view == "back" else None
        values = data["mat"] if field_style(label).categorical else self.values(index, label)
        return build_frame(data["x"], values, data["mat"], label, view, self.geometry,
                           materials=self.materials, hidden=hidden, x_reference=ref, clim=clim,
                           caption=self.caption(index, label, view) if caption else "",
                           bounds=self.bounds(view, hidden))


def snapshot_png(renderer: RunRenderer, index: int, label: str, view: str,
                 window_size=EXPORT_SIZE, hidden=(), camera: dict | None = None) -> bytes:
    """One snapshot drawn off-screen, as PNG bytes (arguments as :func:`write_png`)."""
    scene = ParticleScene(window_size=window_size)
    try:
        scene.show(renderer.frame(index, label, view, hidden))
        if camera:
            scene.set_camera(camera)
        return scene.png()
    finally:
        scene.close()


def write_png(renderer: RunRenderer, index: int, label: str, view: str, path,
              window_size=EXPORT_SIZE, hidden=(), camera: dict | None = None) -> Path:
    """Draw one snapshot off-screen into a PNG file.

    Parameters
    ----------
    renderer : RunRenderer
    index : int
        Snapshot.
    label, view, hidden
        As :meth:`RunRenderer.frame`.
    path : str or Path
        The PNG file.
    window_size : (int, int)
        Pixels.
    camera : dict, optional
        A camera (:meth:`explorer.scenes.ParticleScene.camera_state`, or the vtk.js pane's
        ``camera``) instead of the view's preset.
    """
    path = Path(path)
    path.write_bytes(snapshot_png(renderer, index, label, view, window_size, hidden, camera))
    return path


def write_movie(renderer: RunRenderer, label: str, view: str, path, indices=None, fps: float = 4,
                window_size=EXPORT_SIZE, hidden=(), camera: dict | None = None) -> int:
    """Draw snapshots into a GIF or MP4 file (pyvista's movie writers); returns the frame count.

    The camera, the axes and the colour range stay fixed over the movie (the range of a field
    without a fixed one spans every snapshot). MP4 needs ``imageio-ffmpeg``.

    Parameters
    ----------
    renderer : RunRenderer
    label, view, hidden
        As :meth:`RunRenderer.frame`.
    path : str or Path
        ``*.gif`` or ``*.mp4``.
    indices : iterable of int, optional
        Snapshots (default: all).
    fps : float
        Frames per second.
    window_size : (int, int)
        Pixels.
    camera : dict, optional
        As :func:`write_png`.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in MOVIE_SUFFIXES:
        raise ValueError(f"a movie is one of {', '.join(MOVIE_SUFFIXES)}, got {path.name!r}")
    indices = list(range(renderer.run.n_snapshots) if indices is None else indices)
    if not indices:
        raise ValueError(f"{renderer.run.path} has no snapshot to draw")
    clim = renderer.value_range(label, view, hidden)
    scene = ParticleScene(window_size=window_size)
    try:
        scene.show(renderer.frame(indices[0], label, view, hidden, clim))
        if camera:
            scene.set_camera(camera)
        if suffix == ".gif":
            scene.plotter.open_gif(str(path), fps=fps)
        else:
            scene.plotter.open_movie(str(path), framerate=fps, quality=7)
        for index in indices:
            scene.show(renderer.frame(index, label, view, hidden, clim))
            scene.set_interactive(False)
            scene.plotter.write_frame()
    finally:
        scene.close()  # closes the movie writer too
    return len(indices)
