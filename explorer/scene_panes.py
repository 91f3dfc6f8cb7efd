"""A particle scene in the dashboard: Panel's vtk.js pane or a static PNG, and its legend.

:class:`ScenePane` holds one :class:`explorer.scenes.ParticleScene` and shows it either in an
interactive vtk.js pane (the browser renders the sphere glyphs) or as a PNG rendered off-screen.
Beside it an HTML legend repeats the scalar bar (title with unit, range or categories) and the
shown materials, since vtk.js draws no VTK 2D actors; the static image has both drawn in.

The vtk.js pane is :class:`SceneVTK`: Panel's synchronised VTK pane without the off-screen
render that Panel does before each serialisation (the browser renders; a software OpenGL on the
server would spend seconds drawing sphere glyphs nobody sees). Only the arrays whose content
changed are sent again (Panel keeps the browser's array hashes).
"""

from __future__ import annotations

import html

import numpy as np
import panel as pn
from panel.pane.vtk.vtk import VTKRenderWindowSynchronized

from explorer.scenes import MATERIAL_COLOURS, ParticleScene, SceneFrame, axes_spec


class SceneVTK(VTKRenderWindowSynchronized):
    """Panel's synchronised VTK pane that serialises the scene without rendering it first."""

    def _serialize_ren_win(self, ren_win, context, binary=False, compression=True,
                           exclude_arrays=None):
        import panel.pane.vtk.synchronizable_serializer as rws

        exclude_arrays = exclude_arrays or []
        ren_win.OffScreenRenderingOn()
        scene = rws.serializeInstance(None, ren_win, context.getReferenceId(ren_win), context, 0)
        scene["properties"]["numberOfLayers"] = 2  # the browser's orientation-widget layer
        arrays = {name: context.getCachedDataArray(name, binary=True, compression=False)
                  for name in context.dataArrayCache.keys() if name not in exclude_arrays}
        return scene, arrays, context.getAnnotations()


def _hex(rgb) -> str:
    r, g, b = (int(round(255 * float(c))) for c in rgb[:3])
    return f"#{r:02x}{g:02x}{b:02x}"


def colour_stops(cmap: str, n: int = 11) -> list[str]:
    """``n`` evenly spaced colours (hex) of a matplotlib colour map, low to high."""
    from matplotlib import colormaps

    cm = colormaps[cmap]
    return [_hex(cm(i / (n - 1))) for i in range(n)]


def legend_html(frame: SceneFrame, height: int = 300) -> str:
    """The scalar bar and the materials legend of a frame, as HTML.

    The scalar bar's element carries ``data-title``, ``data-min`` and ``data-max`` (and
    ``data-categories`` for a categorical field), so a browser test can read them.
    """
    style = frame.style
    lo, hi = frame.clim
    title = html.escape(style.title)
    if style.categorical:
        rows = "".join(
            f'<div class="category" data-id="{k}"><span style="display:inline-block;width:14px;'
            f'height:14px;border-radius:7px;background:'
            f'{MATERIAL_COLOURS[k % len(MATERIAL_COLOURS)]};margin-right:6px"></span>'
            f"{k}: {html.escape(name)}</div>" for k, name in frame.categories.items())
        bar = (f'<div class="scalar-bar" data-title="{title}" data-min="{lo!r}" '
               f'data-max="{hi!r}" data-categories="{len(frame.categories)}">'
               f"<b>{title}</b>{rows}</div>")
    else:
        stops = ", ".join(colour_stops(style.cmap))
        ticks = np.linspace(lo, hi, 6)
        labels = "".join(
            f'<div style="position:absolute;bottom:{100 * i / 5:.1f}%;'
            f'transform:translateY(50%);left:0">{t:.3g}</div>' for i, t in enumerate(ticks))
        bar = (f'<div class="scalar-bar" data-title="{title}" data-min="{lo!r}" '
               f'data-max="{hi!r}"><b>{title}</b><div style="display:flex;margin-top:8px">'
               f'<div class="scalar-bar-colours" style="width:22px;height:{height}px;'
               f'background:linear-gradient(to top, {stops});border:1px solid #444"></div>'
               f'<div style="position:relative;height:{height}px;width:60px;margin-left:4px;'
               f'font-size:9pt">{labels}</div></div></div>')
    materials = "".join(
        f'<div class="material" data-id="{k}"><span style="display:inline-block;width:10px;'
        f"height:10px;border-radius:5px;background:{MATERIAL_COLOURS[k % len(MATERIAL_COLOURS)]};"
        f'margin-right:5px"></span>{k}: {html.escape(name)}</div>'
        for k, name in frame.materials.items())
    return (f'<div class="scene-legend" style="font-size:10pt">{bar}'
            f'<div class="material-legend" style="margin-top:12px"><b>shown materials</b>'
            f"{materials or '<div><i>none</i></div>'}</div>"
            f'<div style="margin-top:8px;color:#555;font-size:9pt">axes in mm</div></div>')


class ScenePane:
    """One scene, shown as vtk.js (interactive) or PNG (static), with its HTML legend.

    Parameters
    ----------
    width, height : int
        Pixels of the 3D view.
    interactive : bool
        Start with the vtk.js pane (else the PNG).

    Attributes
    ----------
    scene : explorer.scenes.ParticleScene
    vtk : SceneVTK
    png : panel.pane.PNG
    legend : panel.pane.HTML
    """

    def __init__(self, width: int = 640, height: int = 480, interactive: bool = True):
        self.width, self.height = width, height
        self.interactive = bool(interactive)
        # no multisampling: the live image follows the slider (exports are drawn anew, smooth)
        self.scene = ParticleScene(window_size=(width, height), interactive=interactive,
                                   multi_samples=0)
        self.vtk = SceneVTK(self.scene.plotter.ren_win, width=width, height=height,
                            visible=self.interactive, orientation_widget=True)
        self.png = pn.pane.PNG(None, width=width, height=height, visible=not self.interactive)
        self.legend = pn.pane.HTML("", width=170, visible=self.interactive)
        self._axes_bounds = None

    def show(self, frame: SceneFrame) -> bool:
        """Draw a frame into the visible pane; returns True when the camera was re-aimed."""
        aimed = self.scene.show(frame)
        legend = legend_html(frame, height=int(self.height * 0.55))
        if legend != self.legend.object:
            self.legend.object = legend
        if self.interactive:
            with pn.io.hold():
                bounds = (self.scene.axes_bounds, frame.view)
                if bounds != self._axes_bounds:
                    self.vtk.axes = axes_spec(*bounds)
                    self._axes_bounds = bounds
                if aimed:
                    self.vtk.camera = self.scene.camera_state()
                self.vtk.synchronize()
        else:
            self.png.object = self.scene.png()
        return aimed

    def set_interactive(self, interactive: bool) -> None:
        """Switch between the vtk.js pane and the PNG (the next :meth:`show` draws)."""
        self.interactive = bool(interactive)
        self.scene.set_interactive(self.interactive)
        self.vtk.visible = self.interactive
        self.legend.visible = self.interactive
        self.png.visible = not self.interactive
        self.scene.reset_camera()

    def camera(self) -> dict:
        """The camera the user sees: the browser's (vtk.js) or the scene's (PNG)."""
        if self.interactive and self.vtk.camera:
            return dict(self.vtk.camera)
        return self.scene.camera_state()

    def set_camera(self, state: dict) -> None:
        """Show the scene from ``state`` (a camera dict, as :meth:`camera`)."""
        self.scene.set_camera(state)
        if self.interactive:
            self.vtk.camera = self.scene.camera_state()

    def panel(self) -> pn.Row:
        """The pane and its legend."""
        return pn.Row(pn.Column(self.vtk, self.png), self.legend)
