"""Bokeh figures of the analytical view, built once and updated in place.

Each ``*_figure`` function returns ``(figure, sources)``; :func:`update_sources` copies an
:class:`explorer.state.AnalyticalResult` into those sources, so a slider move sends only new
arrays to the browser. Bokeh is Panel's native plotting library and is served locally (no CDN).
"""

from __future__ import annotations

import numpy as np
from bokeh.models import ColumnDataSource, HoverTool, Span, Title, Whisker
from bokeh.plotting import figure

from explorer.state import MOMENTUM_SUFFIX, SHOWN_MODELS, VARIANTS, AnalyticalResult

#: every analytical model a figure can draw, the paper's two first
ALL_MODELS = SHOWN_MODELS + VARIANTS

#: line colours and labels of the models, the paper's tables and SPH runs
COLOURS = {"florence": "#1f77b4", "modified": "#d62728", "florence-eq3": "#9467bd",
           "consistent": "#ff7f0e", "sph-calibrated": "#8c564b", "sph": "#2ca02c",
           "sph_run": "#000000", "sph_sweep": "#2ca02c", "bound": "#555555"}
LABELS = {"florence": "Florence", "modified": "modified model",
          "florence-eq3": "Florence eq. (3)", "consistent": "consistent cone",
          "sph-calibrated": "SPH-calibrated cone"}
DASHES = {"florence": "solid", "modified": "dashed", "florence-eq3": "dotted",
          "consistent": "dashdot", "sph-calibrated": "dotdash"}

#: the momentum bound's curves on the V_r plot: key -> label
BOUNDS = {"backing_plug": "momentum bound, backing plug",
          "stack_plug": "momentum bound, whole-target plug"}

_WIDTH, _HEIGHT = 540, 300


def label(key: str) -> str:
    """The legend label of a curve key (a model, or a model's momentum form)."""
    model = key.removesuffix(MOMENTUM_SUFFIX)
    return LABELS[model] + (", momentum form" if key != model else "")


def _figure(title: str, x_label: str, y_label: str, **kwargs):
    fig = figure(title=title, x_axis_label=x_label, y_axis_label=y_label, width=_WIDTH,
                 height=_HEIGHT, tools="pan,wheel_zoom,box_zoom,reset,save",
                 toolbar_location="above", **kwargs)
    fig.title.text_font_size = "11pt"
    return fig


def _empty(*keys) -> dict:
    return {k: [] for k in keys}


def _model_lines(fig, source, x: str, keys) -> dict:
    """One line per curve key (hidden until shown); key -> renderer."""
    lines = {}
    for key in keys:
        model = key.removesuffix(MOMENTUM_SUFFIX)
        momentum = key != model
        lines[key] = fig.line(x, key, source=source, color=COLOURS[model],
                              line_width=1.2 if momentum else 2, alpha=0.6 if momentum else 1.0,
                              line_dash=DASHES[model], legend_label=label(key),
                              visible=model in SHOWN_MODELS and not momentum)
    return lines


def _show_only(fig, renderers: dict, shown) -> None:
    """Show the renderers of the keys in ``shown`` and their legend items; hide the others."""
    for key, renderer in renderers.items():
        renderer.visible = key in shown
        for item in fig.legend[0].items:
            if renderer in item.renderers:
                item.visible = renderer.visible


def _note(fig) -> Title:
    """A line of small text under the plot, for what it lacks ('' shows nothing)."""
    note = Title(text="", text_font_size="8pt", text_font_style="italic",
                 text_color="#666666")
    fig.add_layout(note, "below")
    return note


def _sph_glyphs(fig, name: str, marker: str, colour: str, legend: str, source_name: str):
    """SPH points with their error bars (drawn where the bar's ends are finite)."""
    source = ColumnDataSource(_empty("v0", "y", "name", "status", "lower", "upper"),
                              name=source_name)
    fig.add_layout(Whisker(base="v0", lower="lower", upper="upper", source=source,
                           line_color=colour))
    fig.scatter("v0", "y", source=source, marker=marker, size=11, color=colour,
                fill_alpha=0.8, legend_label=legend)
    return source


def velocity_figure(y_key: str, title: str, y_label: str, paper_key: str | None,
                    momentum: bool = True, bounds: bool = False):
    """A figure of one quantity vs V0: the models, the paper's points, SPH points.

    Parameters
    ----------
    y_key : str
        Curve quantity in :attr:`AnalyticalResult.curves` ("v_r", "cone_radius_mm", "e_abs_j").
    title, y_label : str
        Figure title and y-axis label (with unit).
    paper_key : str or None
        "table_vr" or "table_e" for the paper's table points, None for none.
    momentum : bool
        Whether the momentum form of Recht-Ipson changes this quantity (then its curves can be
        shown).
    bounds : bool
        Draw the momentum bound on V_r.
    """
    fig = _figure(title, "impact velocity V0 (m/s)", y_label)
    keys = ALL_MODELS + (tuple(m + MOMENTUM_SUFFIX for m in ALL_MODELS) if momentum else ())
    sources = {"curve": ColumnDataSource(_empty("v0", *keys)), "y_key": y_key,
               "paper_key": paper_key}
    sources["lines"] = _model_lines(fig, sources["curve"], "v0", keys)
    sources["current"] = Span(location=0, dimension="height", line_color="#888888",
                              line_dash="dotted")
    fig.add_layout(sources["current"])
    if bounds:
        sources["bounds"] = ColumnDataSource(_empty("v0", *BOUNDS), name="v_r_bounds")
        for key, text in BOUNDS.items():
            fig.line("v0", key, source=sources["bounds"], color=COLOURS["bound"],
                     line_width=1, line_dash="dotted" if key == "stack_plug" else "dashed",
                     legend_label=text)
    if paper_key is not None:
        sources["paper"] = ColumnDataSource(_empty("v0", "florence", "modified", "sph"))
        for key, marker in (("florence", "circle"), ("modified", "square"), ("sph", "triangle")):
            fig.scatter("v0", key, source=sources["paper"], marker=marker, size=7,
                        color=COLOURS[key], fill_alpha=0.3 if key != "sph" else 0.9,
                        legend_label=f"paper: {LABELS.get(key, 'SPH')}")
    sources["sph_sweep"] = _sph_glyphs(fig, "sweep", "diamond", COLOURS["sph_sweep"],
                                       "SPH sweep (docs/data)", f"sph_sweep_{y_key}")
    sources["sph_runs"] = _sph_glyphs(fig, "runs", "star", COLOURS["sph_run"], "SPH runs",
                                      f"sph_runs_{y_key}")
    sources["note"] = _note(fig)
    fig.add_tools(HoverTool(tooltips=[("V0", "@v0{0.0} m/s")] +
                            [(LABELS[m], f"@{m}{{0.00}}") for m in SHOWN_MODELS],
                            renderers=[sources["lines"]["florence"]], mode="vline"))
    fig.add_tools(HoverTool(tooltips=[("SPH", "@name"), ("V0", "@v0{0.0} m/s"),
                                      ("value", "@y{0.00}"), ("status", "@status")],
                            renderers=[r for r in fig.renderers
                                       if getattr(r, "data_source", None)
                                       in (sources["sph_sweep"], sources["sph_runs"])]))
    fig.legend.click_policy = "hide"
    _legend_outside(fig)
    return fig, sources


def sweep_figure():
    """V_bl vs ceramic thickness along the design sweep, optimum and current h1 marked.

    The ballistic limits found by SPH are marked too, their final bisection bracket as the bar.
    """
    fig = _figure("Ballistic limit vs ceramic thickness", "ceramic thickness h1 (mm)",
                  "ballistic limit V_bl (m/s)")
    sources = {"curve": ColumnDataSource(_empty("h1", "h2", *ALL_MODELS)),
               "optimum": ColumnDataSource(_empty("h1", "v_bl", "model", "colour"))}
    sources["lines"] = _model_lines(fig, sources["curve"], "h1", ALL_MODELS)
    fig.scatter("h1", "v_bl", source=sources["optimum"], marker="star", size=14,
                color="colour", legend_label="optimum")
    sources["sph_v_bl"] = ColumnDataSource(_empty("h1", "v_bl", "v_below", "v_above", "name"),
                                           name="sph_v_bl")
    fig.add_layout(Whisker(base="h1", lower="v_below", upper="v_above",
                           source=sources["sph_v_bl"], line_color=COLOURS["sph_run"]))
    fig.scatter("h1", "v_bl", source=sources["sph_v_bl"], marker="diamond", size=12,
                color=COLOURS["sph_run"], legend_label="SPH ballistic limit")
    sources["current"] = Span(location=0, dimension="height", line_color="#888888",
                              line_dash="dotted")
    fig.add_layout(sources["current"])
    sources["note"] = _note(fig)
    fig.add_tools(HoverTool(tooltips=[("h1", "@h1{0.00} mm"), ("h2", "@h2{0.00} mm")] +
                            [(LABELS[m], f"@{m}{{0.0}} m/s") for m in SHOWN_MODELS],
                            renderers=[sources["lines"]["florence"]], mode="vline"))
    _legend_outside(fig)
    return fig, sources


def section_figure():
    """To-scale cross-section (x-z plane, mm): target layers, projectile and the cones.

    The models' cones, and the cone radius an SPH run measured on the ceramic's back face.
    """
    fig = _figure("Cross-section (to scale)", "x (mm)", "z (mm)", match_aspect=True)
    fig.height = 340
    rect = ("left", "right", "bottom", "top")
    sources = {"ceramic": ColumnDataSource(_empty(*rect)),
               "backing": ColumnDataSource(_empty(*rect)),
               "projectile": ColumnDataSource(_empty(*rect))}
    for key, colour, text in (("ceramic", "#e8d9a8", "ceramic"),
                              ("backing", "#b9c6d6", "backing"),
                              ("projectile", "#7f7f7f", "projectile")):
        fig.quad(left="left", right="right", bottom="bottom", top="top", color=colour,
                 source=sources[key], line_color="#555555", legend_label=text)
    sources["lines"] = {}
    for model in ALL_MODELS:
        sources[f"cone_{model}"] = ColumnDataSource(_empty("x", "z"))
        sources["lines"][model] = fig.line(
            "x", "z", source=sources[f"cone_{model}"], color=COLOURS[model], line_width=2.5,
            line_dash=DASHES[model], legend_label=f"cone, {LABELS[model]}",
            visible=model in SHOWN_MODELS)
    sources["cone_sph"] = ColumnDataSource(_empty("x", "z"), name="cone_sph")
    fig.line("x", "z", source=sources["cone_sph"], color=COLOURS["sph_run"], line_width=2,
             legend_label="cone, SPH (measured)")
    fig.scatter("x", "z", source=sources["cone_sph"], marker="diamond", size=9,
                color=COLOURS["sph_run"])
    sources["note"] = _note(fig)
    _legend_outside(fig)
    return fig, sources


def _legend_outside(fig) -> None:
    legend = fig.legend[0]
    legend.label_text_font_size = "8pt"
    legend.spacing = 0
    legend.padding = 4
    legend.glyph_height = 14
    legend.label_height = 14
    fig.add_layout(legend, "right")


def _curve_data(x_name: str, x, keys, values: dict, quantity: str | None = None) -> dict:
    """Columns of every line key: the values of those shown, NaN for the others."""
    data = {x_name: x}
    for key in keys:
        shown = values.get(key)
        if shown is not None and quantity is not None:
            shown = shown[quantity]
        data[key] = shown if shown is not None else np.full(len(x), np.nan)
    return data


def _velocity_update(fig, sources: dict, result: AnalyticalResult, v0: float) -> None:
    lines = sources["lines"]
    sources["curve"].data = _curve_data("v0", result.v0_grid, lines, result.curves,
                                        sources["y_key"])
    _show_only(fig, lines, result.models)
    sources["current"].location = v0
    if "bounds" in sources:
        sources["bounds"].data = {"v0": result.v0_grid, **result.v_r_bounds}
    paper_key = sources["paper_key"]
    if paper_key is None:
        return
    table = result.paper.get(paper_key)
    if table is None:
        sources["paper"].data = _empty("v0", "florence", "modified", "sph")
        return
    prefix = "v_r" if paper_key == "table_vr" else "e_abs"
    suffix = "" if paper_key == "table_vr" else "_j"
    sources["paper"].data = {
        "v0": np.asarray(table["v0"]),
        "florence": np.asarray(table[f"{prefix}_florence{suffix}"]),
        "modified": np.asarray(table[f"{prefix}_modified{suffix}"]),
        "sph": np.asarray(table[f"{prefix}_sph{suffix}"]),
    }


def _sweep_update(fig, sources: dict, result: AnalyticalResult, h1_mm: float) -> None:
    lines = sources["lines"]
    data = _curve_data("h1", result.sweep_h1_mm, lines, result.sweep_v_bl)
    sources["curve"].data = {**data, "h2": result.sweep_h2_mm}
    _show_only(fig, lines, result.sweep_v_bl)
    opt = result.sweep_optimum
    sources["optimum"].data = {
        "h1": [opt[m][0] for m in opt],
        "v_bl": [opt[m][2] for m in opt],
        "model": list(opt),
        "colour": [COLOURS[m] for m in opt],
    }
    sources["current"].location = h1_mm


def cone_outline(radius_mm: float, h1_mm: float, projectile_radius_mm: float) -> dict:
    """A cone's outline in the x-z section (mm), both sides.

    From the projectile's edge on the struck face (z = 0) to ``radius_mm`` on the ceramic's
    back face (z = -h1).
    """
    a, rp = radius_mm, projectile_radius_mm
    return {"x": [-a, -rp, rp, a], "z": [-h1_mm, 0.0, 0.0, -h1_mm]}


def section_data(result: AnalyticalResult) -> dict:
    """Shapes of the cross-section (mm): layer and projectile rectangles, cone outlines.

    The cones run from the projectile's edge on the struck face (z = 0) to the model's cone
    radius on the ceramic's back face (z = -h1); the projectile rests on the struck face. A
    model not shown has an empty outline.
    """
    g = result.geometry
    h1, h2, rp, lp = g["h1_mm"], g["h2_mm"], g["radius_mm"], g["length_mm"]
    cone = {m: result.readouts[m]["cone_radius_mm"] for m in ALL_MODELS if m in result.readouts}
    half_width = max(1.5 * max(cone.values()), 4.0 * rp, 0.6 * (h1 + h2 + lp))
    shapes = {
        "ceramic": {"left": [-half_width], "right": [half_width], "bottom": [-h1], "top": [0.0]},
        "backing": {"left": [-half_width], "right": [half_width], "bottom": [-h1 - h2],
                    "top": [-h1]},
        "projectile": {"left": [-rp], "right": [rp], "bottom": [0.0], "top": [lp]},
    }
    for model in ALL_MODELS:
        shapes[f"cone_{model}"] = (cone_outline(cone[model], h1, rp) if model in cone
                                   else _empty("x", "z"))
    return shapes


def update_sources(figures: dict, result: AnalyticalResult, v0: float, h1_mm: float) -> None:
    """Copy ``result`` into every figure's sources (call inside one document hold)."""
    for name in ("v_r", "cone_radius", "e_abs"):
        _velocity_update(*figures[name], result, v0)
    _sweep_update(*figures["sweep"], result, h1_mm)
    shapes = section_data(result)
    fig, sources = figures["section"]
    for key, data in shapes.items():
        sources[key].data = data
    _show_only(fig, sources["lines"], result.readouts)


#: velocity figure -> the SPH quantity it shows
SPH_QUANTITIES = {"v_r": "v_r", "e_abs": "e_abs_j", "cone_radius": "cone_radius_mm"}


def update_sph(figures: dict, shown: dict) -> None:
    """Copy :func:`explorer.sph_points.overlay`'s columns and notes into the velocity figures."""
    for name, quantity in SPH_QUANTITIES.items():
        sources = figures[name][1]
        sources["sph_sweep"].data = shown[quantity]["sweep"]
        sources["sph_runs"].data = shown[quantity]["runs"]
        sources["note"].text = shown[quantity]["note"]


def update_sph_cone(figures: dict, point: dict | None, result: AnalyticalResult,
                    note: str) -> None:
    """Draw an SPH run's measured cone radius on the section (``point`` None: none)."""
    sources = figures["section"][1]
    g = result.geometry
    sources["cone_sph"].data = (
        _empty("x", "z") if point is None
        else cone_outline(point["cone_radius_mm"], g["h1_mm"], g["radius_mm"]))
    sources["note"].text = note


def update_sph_v_bl(figures: dict, limits: list[dict], note: str) -> None:
    """Mark the ballistic limits found by SPH on the V_bl vs h1 figure."""
    sources = figures["sweep"][1]
    sources["sph_v_bl"].data = {key: [p[key] for p in limits]
                                for key in ("h1", "v_bl", "v_below", "v_above", "name")}
    sources["note"].text = note


def build_figures() -> dict:
    """All analytical figures: name -> (figure, sources)."""
    return {
        "v_r": velocity_figure("v_r", "Residual velocity (Recht-Ipson)",
                               "residual velocity V_r (m/s)", "table_vr", bounds=True),
        "cone_radius": velocity_figure("cone_radius_mm", "Ceramic cone radius",
                                       "cone radius a (mm)", None, momentum=False),
        "e_abs": velocity_figure("e_abs_j", "Absorbed energy", "absorbed energy (J)", "table_e"),
        "sweep": sweep_figure(),
        "section": section_figure(),
    }
