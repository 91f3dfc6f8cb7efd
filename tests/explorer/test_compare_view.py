"""Two runs side by side: same simulated time, same camera and colour range, both velocities."""

import numpy as np
import panel as pn
import pytest
from _runfiles import write_run

from explorer.compare_view import CompareView


@pytest.fixture(autouse=True)
def _reset_panel_state():
    yield
    pn.state.reset()


@pytest.fixture
def two_runs(runs_dir):
    write_run(runs_dir / "thin.h5", n_snapshots=3, h1=3e-3, h2=7e-3, v0=675.0)
    write_run(runs_dir / "thick.h5", n_snapshots=4, h1=6e-3, h2=4e-3, v0=500.0)
    return runs_dir


@pytest.mark.parametrize("mode", ["static image", "interactive (vtk.js)"])
def test_two_runs_at_the_same_time_with_one_camera(two_runs, mode):
    view = CompareView(two_runs, render_mode=mode)
    assert view.time.value == pytest.approx(4.0)         # the latest time both runs reached
    view.choose("thin", "thick")
    assert view.time.end == pytest.approx(6.0)           # the longer run's last snapshot
    view.set_time(3.1)                                   # nearest: 4 us in both (every 2 us)
    times = [float(label.object.split('data-time-us="')[1].split('"')[0])
             for label in view.labels]
    assert times == [pytest.approx(4.0), pytest.approx(4.0)]
    assert 'data-run="thin"' in view.labels[0].object
    assert 'data-run="thick"' in view.labels[1].object
    a, b = (pane.scene for pane in view.panes)
    for key in ("position", "focalPoint", "viewUp", "viewAngle"):
        assert a.camera_state()[key] == pytest.approx(b.camera_state()[key])
    assert a.axes_bounds == b.axes_bounds                # one extent for both
    view.set_time(6.0)                                   # past the thin run's end: its last
    assert 'snapshot 3 of 3' in view.labels[0].object
    assert 'snapshot 4 of 4' in view.labels[1].object
    # both velocity histories on one plot, named by run
    v = [np.asarray(src.data["v"]) for src in view.velocity_sources]
    assert v[0][0] == pytest.approx(675.0) and v[1][0] == pytest.approx(500.0)
    assert [item.label.value for item in view.velocity_fig.legend.items] == \
        ["A: thin", "B: thick"]
    assert view.time_marker.location == pytest.approx(6.0)


def test_fields_share_one_colour_range_and_cameras_are_linked(two_runs):
    view = CompareView(two_runs, render_mode="interactive (vtk.js)")
    view.choose("thin", "thick")
    view.field.value = "speed (m/s)"
    ranges = [pane.scene.actor.GetMapper().GetScalarRange() for pane in view.panes]
    assert ranges[0] == ranges[1] == pytest.approx((0.0, 675.0))   # union of 0-675 and 0-500
    link = view.camera_link
    assert link.source is view.panes[0].vtk and link.target is view.panes[1].vtk
    assert link.bidirectional and link.properties == {"camera": "camera"}
    assert view.panes[0].vtk.camera == view.panes[1].vtk.camera
    view.view.value = "back"
    assert all(pane.scene.frame.view == "back" for pane in view.panes)
