"""Particle arrays -> pyvista scenes (no Panel here).

The solver stores positions in m; scenes are built in mm, the unit of the dashboard. A scene is
one of three views of a snapshot (:data:`VIEWS`):

``section``
    The particles of a slab ``|y| < spacing`` around the plane y = 0 through the impact axis,
    seen from -y: the ceramic cone shows in the slab. A quarter model (x >= 0, y >= 0) is
    mirrored about x = 0 for display (the scene's note says so).
``back``
    The ceramic's last layer above its back face z = -h1 (by reference, t = 0, position), seen
    from below: the damaged disc whose radius is the cone radius. A quarter model is mirrored
    about x = 0 and y = 0.
``oblique``
    The whole model in 3D, a full model cut at y = 0 (y <= 0 kept) so that the cone shows on the
    cut face; a quarter model is open on its symmetry planes already.

Particles are drawn as shaded spheres of the particle spacing's diameter (world size, not
screen pixels): a :vtk:`vtkGlyph3DMapper` for the interactive (vtk.js) pane, whose instancing
runs in the browser, and a sphere-shaded :vtk:`vtkPointGaussianMapper` splat of the same radius
for off-screen images (the glyph mapper is slow in a software OpenGL). Every scene has a scalar
bar with the field's name and unit (fixed range for damage, categories for materials), mm axes
and a legend of the shown materials.

Set ``VTK_DEFAULT_OPENGL_WINDOW=vtkEGLRenderWindow`` (done by :func:`offscreen_plotter` when
unset) to render off-screen without an X display.
"""

from __future__ import annotations

import io
import math
import os
from dataclasses import dataclass, field

import numpy as np

#: view name -> label shown in the dashboard
VIEWS = {"section": "side section (y = 0)", "back": "back face of the ceramic",
         "oblique": "oblique 3D"}

#: background of every scene (light, for reports), text and axes colour
BACKGROUND = "#ffffff"
FOREGROUND = "#202020"

#: material colours by material id (0 projectile, 1 ceramic, 2 backing, further ids cycle)
MATERIAL_COLOURS = ("#7f7f7f", "#d9a441", "#5b8fc9", "#59a14f", "#b07aa1", "#e15759")

#: sphere shading of the point-Gaussian splat: a disc of radius ScaleFactor, lit as a sphere
_SPHERE_SPLAT = """//VTK::Color::Impl
  float dist2 = dot(offsetVCVSOutput.xy, offsetVCVSOutput.xy);
  if (dist2 > 1.0) { discard; }
  float nz = sqrt(1.0 - dist2);
  float shade = 0.3 + 0.7 * max(dot(vec3(offsetVCVSOutput.xy, nz),
                                    normalize(vec3(-0.3, 0.4, 1.0))), 0.0);
  ambientColor *= shade;
  diffuseColor *= shade;
"""

#: sphere glyph resolution (longitudes, latitudes) of the interactive pane; an odd latitude
#: count puts vertices on the equator, so the glyph's width is its diameter
GLYPH_RESOLUTION = (8, 9)


@dataclass(frozen=True)
class FieldStyle:
    """How one display field is coloured.

    Attributes
    ----------
    title : str
        Scalar bar title: the field's name and unit, e.g. ``"damage (-)"``.
    cmap : str
        Colour map (matplotlib name).
    fixed_range : (float, float) or None
        The colour range where the field has one (damage 0-1); None: the shown values' range.
    categorical : bool
        Integer categories (material ids) named by the scene's categories.
    """

    title: str
    cmap: str = "viridis"
    fixed_range: tuple[float, float] | None = None
    categorical: bool = False


#: display field (keys of :data:`explorer.data.FIELD_CHOICES`) -> colouring
FIELD_STYLES = {
    "damage (-)": FieldStyle("damage (-)", "plasma", (0.0, 1.0)),
    "plastic strain (-)": FieldStyle("plastic strain (-)", "viridis"),
    "von Mises stress (MPa)": FieldStyle("von Mises stress (MPa)", "magma"),
    "pressure (MPa)": FieldStyle("pressure (MPa)", "coolwarm"),
    "speed (m/s)": FieldStyle("speed (m/s)", "viridis"),
    "material": FieldStyle("material", "tab10", categorical=True),
    "temperature (K)": FieldStyle("temperature (K)", "inferno"),
}


def field_style(label: str) -> FieldStyle:
    """The style of a display field (a plain viridis style titled ``label`` when unknown)."""
    return FIELD_STYLES.get(label, FieldStyle(label))


def colour_range(style: FieldStyle, values, categories: dict | None = None) -> tuple:
    """The colour range of a field: fixed, category bins, or the values' (never empty) range.

    Parameters
    ----------
    style : FieldStyle
    values : ndarray
        The shown values (used when the style has no fixed range).
    categories : dict, optional
        Category id -> name, for a categorical style: the range is ``(-0.5, max id + 0.5)``.
    """
    if style.fixed_range is not None:
        return tuple(float(v) for v in style.fixed_range)
    if style.categorical:
        top = max(categories) if categories else (int(np.max(values)) if len(values) else 0)
        return (-0.5, float(top) + 0.5)
    values = np.asarray(values, dtype=float)
    values = values[np.isfinite(values)]
    if values.size == 0:
        return (0.0, 1.0)
    lo, hi = float(values.min()), float(values.max())
    return (lo, hi) if hi > lo else (lo, lo + (abs(lo) * 1e-3 or 1.0))


# ---------------------------------------------------------------------------------- selection
@dataclass(frozen=True)
class ViewGeometry:
    """What a view needs to know of the run.

    Attributes
    ----------
    spacing : float
        Particle spacing (m): the sphere diameter and the section slab's half width.
    quarter : bool
        A quarter model (x >= 0, y >= 0), mirrored for display.
    ceramic_back_z : float or None
        The ceramic's back face z = -h1 (m); None: the lowest reference z of the ceramic.
    ceramic_id : int
        Material id of the ceramic.
    """

    spacing: float
    quarter: bool = False
    ceramic_back_z: float | None = None
    ceramic_id: int = 1


def view_mask(view: str, x, mat, geometry: ViewGeometry, hidden=(), x_reference=None):
    """The particles a view shows.

    Parameters
    ----------
    view : str
        A key of :data:`VIEWS`.
    x : ndarray (N, 3)
        Positions, m.
    mat : ndarray (N,)
        Material ids.
    geometry : ViewGeometry
    hidden : iterable of int
        Material ids left out.
    x_reference : ndarray (N, 3), optional
        Reference (initial) positions of the same particles, for the back-face layer; default
        ``x``.

    Returns
    -------
    ndarray of bool (N,)
    """
    if view not in VIEWS:
        raise ValueError(f"view must be one of {list(VIEWS)}, got {view!r}")
    x = np.asarray(x)
    mat = np.asarray(mat)
    keep = ~np.isin(mat, np.fromiter(hidden, dtype=int, count=-1)) if hidden else np.ones(
        len(x), dtype=bool)
    if view == "section":
        return keep & (np.abs(x[:, 1]) < geometry.spacing)
    if view == "back":
        ref = x if x_reference is None else np.asarray(x_reference)
        ceramic = mat == geometry.ceramic_id
        if not ceramic.any():
            return np.zeros(len(x), dtype=bool)
        z_back = geometry.ceramic_back_z
        if z_back is None:
            z_back = float(ref[ceramic, 2].min())
        return keep & ceramic & (ref[:, 2] <= z_back + geometry.spacing)
    if geometry.quarter:
        return keep
    return keep & (x[:, 1] <= 0.0)


def mirror_planes(view: str, quarter: bool) -> tuple[int, ...]:
    """Axes (0 for x = 0, 1 for y = 0) about which a view mirrors a quarter model."""
    if not quarter:
        return ()
    return {"section": (0,), "back": (0, 1)}.get(view, ())


def mirrored(points, values, planes: tuple[int, ...]):
    """Points and values with their mirror images about each plane of ``planes`` added."""
    points = np.asarray(points)
    values = np.asarray(values)
    for axis in planes:
        image = points.copy()
        image[:, axis] *= -1.0
        points = np.vstack([points, image])
        values = np.concatenate([values, values])
    return points, values


def view_note(view: str, quarter: bool) -> str:
    """One line saying what a view shows (mirroring included)."""
    if view == "section":
        text = "section: particles within one spacing of y = 0"
        return text + (" (quarter model, mirrored about x = 0)" if quarter else "")
    if view == "back":
        text = "ceramic back-face layer, seen from below"
        return text + (" (quarter model, mirrored)" if quarter else "")
    return "quarter model (open on x = 0, y = 0)" if quarter else "cut at y = 0 (y <= 0 kept)"


#: camera direction (from the scene's centre, towards the camera) and view-up of each view
CAMERAS = {
    "section": ((0.0, -1.0, 0.0), (0.0, 0.0, 1.0)),
    "back": ((0.0, 0.0, -1.0), (0.0, 1.0, 0.0)),
    "oblique": ((0.9, 2.2, 0.9), (0.0, 0.0, 1.0)),
}
#: the oblique camera of a quarter model faces its open symmetry planes
QUARTER_OBLIQUE = ((-1.2, -2.0, 0.9), (0.0, 0.0, 1.0))


def camera_preset(view: str, quarter: bool):
    """(direction towards the camera, view-up) of a view."""
    return QUARTER_OBLIQUE if (view == "oblique" and quarter) else CAMERAS[view]


@dataclass
class SceneFrame:
    """One snapshot's view, ready to draw (mm).

    Attributes
    ----------
    points : ndarray (M, 3)
        Sphere centres, mm (mirror images included).
    values : ndarray (M,)
        The coloured field.
    style : FieldStyle
    clim : (float, float)
        Colour range.
    view : str
    quarter : bool
    spacing_mm : float
        Sphere diameter, mm.
    materials : dict
        Material id -> name of the shown materials (the legend).
    categories : dict
        Category id -> name (material names) for a categorical field.
    caption : str
        Text drawn in the scene's corner (run, time, view note).
    bounds : 6 floats or None
        Axes extent, mm (xmin, xmax, ymin, ymax, zmin, zmax); None: the points' bounds.
    """

    points: np.ndarray
    values: np.ndarray
    style: FieldStyle
    clim: tuple
    view: str = "section"
    quarter: bool = False
    spacing_mm: float = 1.0
    materials: dict = field(default_factory=dict)
    categories: dict = field(default_factory=dict)
    caption: str = ""
    bounds: tuple | None = None


def build_frame(x, values, mat, label: str, view: str, geometry: ViewGeometry, *,
                materials: dict | None = None, hidden=(), x_reference=None, clim=None,
                caption: str = "", bounds=None) -> SceneFrame:
    """Select, mirror and convert one snapshot for a view.

    Parameters
    ----------
    x : ndarray (N, 3)
        Positions, m.
    values : ndarray (N,)
        The display field's values (in its unit).
    mat : ndarray (N,)
        Material ids.
    label : str
        Display field (a key of :data:`FIELD_STYLES`).
    view : str
        A key of :data:`VIEWS`.
    geometry : ViewGeometry
    materials : dict, optional
        Material id -> name (default ``"material <id>"``).
    hidden : iterable of int
        Material ids not drawn.
    x_reference : ndarray (N, 3), optional
        Reference positions for the back-face layer.
    clim : (float, float), optional
        Colour range; default: :func:`colour_range` of the shown values.
    caption : str
        Corner text.
    bounds : 6 floats, optional
        Axes extent in mm; default: the shown points' bounds.
    """
    mat = np.asarray(mat)
    style = field_style(label)
    names = dict(materials or {})
    for k in np.unique(mat):
        names.setdefault(int(k), f"material {int(k)}")
    keep = view_mask(view, x, mat, geometry, hidden, x_reference)
    points, shown = mirrored(np.asarray(x, dtype=float)[keep] * 1e3,
                             np.asarray(values, dtype=float)[keep],
                             mirror_planes(view, geometry.quarter))
    present = {int(k) for k in np.unique(mat[keep])}
    hidden = {int(h) for h in hidden}
    if clim is None:
        clim = colour_range(style, shown, names if style.categorical else None)
    return SceneFrame(
        points=np.ascontiguousarray(points), values=np.ascontiguousarray(shown), style=style,
        clim=tuple(float(c) for c in clim), view=view, quarter=geometry.quarter,
        spacing_mm=geometry.spacing * 1e3,
        materials={k: v for k, v in sorted(names.items()) if k in present and k not in hidden},
        categories=dict(sorted(names.items())) if style.categorical else {},
        caption=caption, bounds=None if bounds is None else tuple(float(b) for b in bounds))


def points_bounds(points, pad: float = 0.0) -> tuple:
    """(xmin, xmax, ymin, ymax, zmin, zmax) of points, padded by ``pad`` on every side."""
    points = np.asarray(points, dtype=float)
    if len(points) == 0:
        return (0.0, 1.0, 0.0, 1.0, 0.0, 1.0)
    lo, hi = points.min(axis=0) - pad, points.max(axis=0) + pad
    return (float(lo[0]), float(hi[0]), float(lo[1]), float(hi[1]), float(lo[2]), float(hi[2]))


def nice_ticks(lo: float, hi: float, n: int = 5) -> list[float]:
    """Round tick values (1, 2, 5 x 10^k steps) inside [lo, hi], at most about ``n``."""
    if not (math.isfinite(lo) and math.isfinite(hi)) or hi <= lo:
        return [float(lo)]
    raw = (hi - lo) / max(n, 1)
    power = 10.0 ** math.floor(math.log10(raw))
    step = next(m * power for m in (1.0, 2.0, 5.0, 10.0) if m * power >= raw)
    first = math.ceil(lo / step - 1e-9) * step
    ticks = [first + i * step for i in range(int((hi - first) / step + 1e-9) + 1)]
    return [round(t, 10) + 0.0 for t in ticks]


def rounded_bounds(bounds, n: int = 4):
    """Bounds widened to round tick steps, and the tick count of each axis.

    Returns
    -------
    (tuple, tuple)
        ``(xmin, xmax, ymin, ymax, zmin, zmax)`` on multiples of each axis's step, and the
        number of ticks (labels) of each axis.
    """
    out, counts = [], []
    for axis in range(3):
        lo, hi = float(bounds[2 * axis]), float(bounds[2 * axis + 1])
        if not hi > lo:
            out += [lo, hi]
            counts.append(2)
            continue
        raw = (hi - lo) / n
        power = 10.0 ** math.floor(math.log10(raw))
        step = next(m * power for m in (1.0, 2.0, 5.0, 10.0) if m * power >= raw)
        lo_r, hi_r = math.floor(lo / step + 1e-9) * step, math.ceil(hi / step - 1e-9) * step
        out += [lo_r, hi_r]
        counts.append(int(round((hi_r - lo_r) / step)) + 1)
    return tuple(out), tuple(counts)


#: axes drawn in each view's image (the section is seen along y, the back face along z)
VIEW_AXES = {"section": (True, False, True), "back": (True, True, False),
             "oblique": (True, True, True)}


def axes_spec(bounds, view: str = "oblique", fontsize: int = 12) -> dict:
    """Axes of Panel's VTK pane (``pn.pane.VTK(axes=...)``) in mm over ``bounds``.

    Each axis the view shows (:data:`VIEW_AXES`) gets round ticks, the last tick's label naming
    the axis and its unit (``"20 mm (x)"``); an axis seen end-on gets no label.
    """
    shown = VIEW_AXES.get(view, (True, True, True))
    out = {"origin": [bounds[0], bounds[2], bounds[4]], "show_grid": False,
           "axes_opacity": 1.0, "grid_opacity": 0.1, "digits": 0, "fontsize": fontsize}
    for axis, name in enumerate("xyz"):
        lo, hi = bounds[2 * axis], bounds[2 * axis + 1]
        if not shown[axis]:
            out[f"{name}ticker"] = {"ticks": [lo], "labels": [""]}
            continue
        ticks = nice_ticks(lo, hi) or [lo]
        labels = [f"{t:g}" for t in ticks]
        labels[-1] = f"{ticks[-1]:g} mm ({name})"
        if axis > 0 and shown[0] and len(labels) > 2 and ticks[0] == lo:
            labels[0] = ""  # the origin corner is labelled by the x axis already
        out[f"{name}ticker"] = {"ticks": ticks, "labels": labels}
    return out


# ---------------------------------------------------------------------------------- rendering
def offscreen_plotter(window_size=(640, 480), multi_samples: int = 4):
    """An off-screen :class:`pyvista.Plotter` (EGL when no window system is chosen).

    Parameters
    ----------
    window_size : (int, int)
        Pixels.
    multi_samples : int
        Multisample anti-aliasing; 0 turns it off (a software OpenGL renders about ten times
        faster without it, at the price of jagged sphere edges).
    """
    os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")
    import pyvista as pv

    plotter = pv.Plotter(off_screen=True, window_size=list(window_size))
    plotter.ren_win.SetMultiSamples(int(multi_samples))
    plotter.set_background(BACKGROUND)
    return plotter


def lookup_table(style: FieldStyle, clim, categories: dict | None = None):
    """A :class:`pyvista.LookupTable` for a style: continuous, or one colour per category."""
    import pyvista as pv

    if style.categorical:
        top = int(round(clim[1] - 0.5))
        colours = [MATERIAL_COLOURS[i % len(MATERIAL_COLOURS)] for i in range(top + 1)]
        lut = pv.LookupTable(cmap=colours, n_values=top + 1)
        lut.scalar_range = (-0.5, top + 0.5)
        if categories:
            lut.annotations = {int(k): str(v) for k, v in categories.items()}
        return lut
    lut = pv.LookupTable(cmap=style.cmap, n_values=256)
    lut.scalar_range = tuple(clim)
    return lut


class ParticleScene:
    """One plotter showing one particle cloud as spheres, updated in place.

    The cloud, its actor and its scalar bar are built once; a new snapshot replaces the points
    and the scalar array of the same :class:`pyvista.PolyData` (what the vtk.js pane re-sends
    is what changed), a new field replaces the lookup table and the scalar bar, and a new view
    re-aims the camera and the axes.

    Parameters
    ----------
    window_size : (int, int)
        Pixels.
    interactive : bool
        Draw with the glyph mapper (for Panel's vtk.js pane) instead of the splat mapper (for
        images); :meth:`set_interactive` switches.
    multi_samples : int
        Anti-aliasing of the off-screen images (0 for the dashboard's live image, which must
        follow a slider; exports keep the default).

    Attributes
    ----------
    plotter : pyvista.Plotter
        Off-screen; its ``ren_win`` feeds Panel's VTK pane.
    cloud : pyvista.PolyData
        The shown points (mm) with one point array named after the field's title.
    frame : SceneFrame or None
        The frame shown.
    """

    def __init__(self, window_size=(640, 480), interactive: bool = False,
                 multi_samples: int = 4):
        import pyvista as pv

        self.plotter = offscreen_plotter(window_size, multi_samples)
        self.cloud = pv.PolyData()
        self.frame: SceneFrame | None = None
        self.interactive = bool(interactive)
        self._style_key = None
        self._view_key = None
        self._aimed = False
        self._bounds = None
        self._lut = None
        self._array_name = None
        self._actor = None
        self._splat = None
        self._glyph = None
        self._spacing = None
        self._legend_key = None
        self._caption_actor = None

    # ------------------------------------------------------------------ mappers
    def _build_actor(self) -> None:
        import vtk

        self._splat = vtk.vtkPointGaussianMapper()
        self._splat.SetInputData(self.cloud)
        self._splat.SetSplatShaderCode(_SPHERE_SPLAT)
        self._splat.SetBoundScale(1.0)  # the splat's quad just holds its disc (less fill)
        self._splat.EmissiveOff()
        self._glyph = vtk.vtkGlyph3DMapper()
        self._glyph.SetInputData(self.cloud)
        self._glyph.ScalingOff()
        self._glyph.OrientOff()
        for mapper in (self._splat, self._glyph):
            # the active point scalars: vtk.js finds them without an array name
            mapper.SetScalarModeToUsePointData()
            mapper.SetUseLookupTableScalarRange(True)
            mapper.ScalarVisibilityOn()
        self._actor = vtk.vtkActor()
        self._actor.GetProperty().SetAmbient(0.25)
        self._actor.GetProperty().SetDiffuse(0.8)
        self._actor.SetMapper(self._glyph if self.interactive else self._splat)
        self.plotter.renderer.AddActor(self._actor)

    def _set_spacing(self, spacing_mm: float) -> None:
        import pyvista as pv

        if self._spacing == spacing_mm:
            return
        self._spacing = spacing_mm
        self._splat.SetScaleFactor(spacing_mm / 2.0)
        self._glyph.SetSourceData(pv.Sphere(radius=spacing_mm / 2.0,
                                            theta_resolution=GLYPH_RESOLUTION[0],
                                            phi_resolution=GLYPH_RESOLUTION[1]))

    @property
    def sphere_diameter(self) -> float | None:
        """Diameter (mm) of the drawn spheres: the splat's and the glyph's (they agree)."""
        if self._splat is None:
            return None
        return 2.0 * self._splat.GetScaleFactor()

    @property
    def glyph_diameter(self) -> float | None:
        """Diameter (mm) of the interactive pane's sphere glyph (from its source's bounds)."""
        if self._glyph is None or self._glyph.GetSource() is None:
            return None
        b = self._glyph.GetSource().GetBounds()
        return float(b[1] - b[0])

    @property
    def actor(self):
        """The particles' :vtk:`vtkActor` (None before the first frame)."""
        return self._actor

    def set_interactive(self, interactive: bool) -> None:
        """Draw with the glyph mapper (vtk.js pane) or the splat mapper (images)."""
        self.interactive = bool(interactive)
        if self._actor is not None:
            self._actor.SetMapper(self._glyph if self.interactive else self._splat)

    # ------------------------------------------------------------------ showing
    def show(self, frame: SceneFrame) -> bool:
        """Draw ``frame``: points and values in place; style, legend, camera when changed.

        Returns
        -------
        bool
            True when the camera was aimed at the view's preset (a new view, or after
            :meth:`reset_camera`).
        """
        if self._actor is None:
            self._build_actor()
        self.frame = frame
        self._set_spacing(frame.spacing_mm)
        self._set_data(frame.points, frame.values, frame.style.title)
        style_key = (frame.style, tuple(frame.clim), tuple(sorted(frame.categories.items())))
        if style_key != self._style_key:
            self._set_style(frame)
            self._style_key = style_key
        legend_key = tuple(sorted(frame.materials.items()))
        if legend_key != self._legend_key:
            self._set_legend(frame.materials)
            self._legend_key = legend_key
        self._set_caption(frame.caption)
        view_key = (frame.view, frame.quarter)
        bounds = frame.bounds or points_bounds(frame.points, frame.spacing_mm / 2.0)
        aimed = view_key != self._view_key or not self._aimed
        if aimed:
            self._aim(frame, bounds)
            self._view_key = view_key
            self._aimed = True
        if (bounds, frame.view) != self._bounds:
            self._set_axes(bounds, frame.view)
        self.plotter.renderer.ResetCameraClippingRange()
        return aimed

    @property
    def axes_bounds(self) -> tuple | None:
        """The drawn axes' extent (mm), on round ticks; None before the first frame."""
        return None if self._bounds is None else rounded_bounds(self._bounds[0])[0]

    def _set_data(self, points, values, name: str) -> None:
        import vtk
        from vtk.util.numpy_support import numpy_to_vtk

        points = np.ascontiguousarray(points, dtype=np.float32).reshape(-1, 3)
        vtk_points = vtk.vtkPoints()
        vtk_points.SetData(numpy_to_vtk(points, deep=True))
        self.cloud.SetPoints(vtk_points)
        array = numpy_to_vtk(np.ascontiguousarray(values, dtype=np.float32), deep=True)
        array.SetName(name)
        data = self.cloud.GetPointData()
        if self._array_name is not None and self._array_name != name:
            data.RemoveArray(self._array_name)
        data.AddArray(array)
        data.SetActiveScalars(name)
        self._array_name = name
        self.cloud.Modified()

    def _set_style(self, frame: SceneFrame) -> None:
        style = frame.style
        self._lut = lookup_table(style, frame.clim, frame.categories)
        for mapper in (self._splat, self._glyph):
            mapper.SetLookupTable(self._lut)
            mapper.SelectColorArray(style.title)
            mapper.SetScalarRange(*self._lut.scalar_range)
        for title in list(self.plotter.scalar_bars.keys()):
            self.plotter.remove_scalar_bar(title, render=False)
        args = {"title": style.title, "color": FOREGROUND, "vertical": True,
                "position_x": 0.88, "position_y": 0.1, "width": 0.06, "height": 0.66,
                "title_font_size": 14, "label_font_size": 12, "fmt": "%.3g"}
        if style.fixed_range == (0.0, 1.0):
            args["n_labels"] = 6
            args["fmt"] = "%.1f"
        if style.categorical:
            args.update(n_labels=0, width=0.05, position_x=0.80)
        self.plotter.add_scalar_bar(lookup_table=self._lut, **args)

    def _set_legend(self, materials: dict) -> None:
        if self.plotter.legend is not None:
            self.plotter.remove_legend(render=False)
        if not materials:
            return
        entries = [[f"{k}: {name}", MATERIAL_COLOURS[k % len(MATERIAL_COLOURS)]]
                   for k, name in materials.items()]
        legend = self.plotter.add_legend(entries, bcolor="white", border=False,
                                         face="circle", background_opacity=0.0)
        height = 0.035 * len(entries)
        legend.GetPositionCoordinate().SetValue(0.72, 0.985 - height - 0.09)
        legend.GetPosition2Coordinate().SetValue(0.27, height)

    def _set_caption(self, caption: str) -> None:
        if self._caption_actor is None:
            self._caption_actor = self.plotter.add_text(caption, position="upper_left",
                                                        font_size=9, color=FOREGROUND,
                                                        render=False)
        else:
            self._caption_actor.SetText(2, caption)  # 2: the upper-left corner

    def _set_axes(self, bounds, view: str) -> None:
        self._bounds = (bounds, view)
        self.plotter.remove_bounds_axes()
        rounded, counts = rounded_bounds(bounds)
        show_x, show_y, show_z = VIEW_AXES[view]
        rounded = list(rounded)
        for axis, shown in enumerate((show_x, show_y, show_z)):
            if not shown:  # the axis seen end-on: collapse it, so that nothing of it is drawn
                middle = 0.5 * (rounded[2 * axis] + rounded[2 * axis + 1])
                rounded[2 * axis] = rounded[2 * axis + 1] = middle
        self.plotter.show_bounds(bounds=rounded, xtitle="x (mm)", ytitle="y (mm)",
                                 ztitle="z (mm)", color=FOREGROUND, font_size=10, grid=False,
                                 location="outer", ticks="outside", render=False,
                                 n_xlabels=counts[0], n_ylabels=counts[1], n_zlabels=counts[2],
                                 show_xaxis=show_x, show_yaxis=show_y, show_zaxis=show_z,
                                 fmt="%.0f", use_2d=False)

    def _aim(self, frame: SceneFrame, bounds) -> None:
        direction, up = camera_preset(frame.view, frame.quarter)
        b = np.asarray(bounds, dtype=float)
        centre = 0.5 * (b[0::2] + b[1::2])
        size = float(np.max(b[1::2] - b[0::2])) or 1.0
        self.plotter.camera_position = [tuple(centre + size * np.asarray(direction, float)),
                                        tuple(centre), tuple(up)]
        self.plotter.reset_camera(bounds=rounded_bounds(bounds)[0])
        # an image keeps room for its axes' labels; in vtk.js the labels sit in the scene
        zoom = {"oblique": 1.0}.get(frame.view, 0.88) * (1.3 if self.interactive else 1.0)
        self.plotter.camera.zoom(zoom)

    def reset_camera(self) -> None:
        """Aim the camera at the view's preset again at the next :meth:`show`."""
        self._aimed = False

    def camera_state(self) -> dict:
        """Camera position, focal point and view-up (mm), e.g. to copy to another scene."""
        cam = self.plotter.camera
        return {"position": list(cam.position), "focalPoint": list(cam.focal_point),
                "viewUp": list(cam.up), "viewAngle": float(cam.view_angle),
                "clippingRange": list(cam.clipping_range)}

    def set_camera(self, state: dict) -> None:
        """Apply a camera (a :meth:`camera_state`, or Panel's VTK pane ``camera`` dict)."""
        cam = self.plotter.camera
        if state.get("position") is not None:
            cam.position = tuple(state["position"])
        if state.get("focalPoint") is not None:
            cam.focal_point = tuple(state["focalPoint"])
        if state.get("viewUp") is not None:
            cam.up = tuple(state["viewUp"])
        if state.get("viewAngle") is not None:
            cam.view_angle = float(state["viewAngle"])
        self.plotter.renderer.ResetCameraClippingRange()
        self._aimed = True

    # ------------------------------------------------------------------ images
    def image(self) -> np.ndarray:
        """The current view as an RGB array (rows, columns, 3), rendered with spheres splats."""
        switched = self.interactive
        if switched:
            self.set_interactive(False)
        try:
            self.plotter.render()
            return np.asarray(self.plotter.screenshot(return_img=True))
        finally:
            if switched:
                self.set_interactive(True)

    def png(self) -> bytes:
        """The current view as PNG bytes (off-screen render)."""
        from PIL import Image

        out = io.BytesIO()
        Image.fromarray(self.image()).save(out, format="PNG", compress_level=1)
        return out.getvalue()

    def close(self) -> None:
        """Free the render window."""
        self.plotter.close()
