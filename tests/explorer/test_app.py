"""The served layout, built without a server: tabs, the run directory and its options."""

import panel as pn
import pytest
from _runfiles import write_run

from explorer.app import is_local, parse_args
from explorer.layout import ExplorerApp


@pytest.fixture(autouse=True)
def _reset_panel_state():
    yield
    pn.state.reset()


def test_app_options():
    assert parse_args([]).runs == "runs" and parse_args([]).sample
    args = parse_args(["--runs", "elsewhere", "--no-sample"])
    assert args.runs == "elsewhere" and not args.sample


def test_layout_opens_on_the_papers_case_and_lists_runs(runs_dir):
    write_run(runs_dir / "one.h5", n_snapshots=2)
    app = ExplorerApp(runs_dir=runs_dir)
    assert list(app.tabs._names) == ["Analytical models", "SPH runs", "Compare runs"]
    assert app.tabs.active == 0
    assert (app.analytical.state.h1_mm, app.analytical.state.h2_mm) == (3.0, 7.0)
    assert app.sph.browser.catalogue.names() == ["one"]
    assert app.sph.analytical is app.analytical
    assert app.compare.run_a.options == ["one"]
    assert app.compare.refresh in app.sph.refresh_hooks    # new runs reach the comparison


def test_only_loopback_sessions_by_default():
    assert not parse_args([]).allow_remote and parse_args(["--allow-remote"]).allow_remote
    assert is_local("127.0.0.1") and is_local("::1") and is_local(None)
    assert not is_local("192.168.1.20") and not is_local("10.0.0.1") and not is_local("junk")
