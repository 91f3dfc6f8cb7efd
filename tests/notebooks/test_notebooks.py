"""The notebooks: their jupytext sources run in quick mode (ARMOUR_QUICK=1) as a user would run
them, and the committed ``.ipynb`` beside each is that source executed, with its figures."""

import json
from pathlib import Path

import jupytext
import pytest
from nbclient import NotebookClient

NOTEBOOKS = Path(__file__).resolve().parents[2] / "notebooks"
SOURCES = sorted(NOTEBOOKS.glob("[0-9]*.py"))
#: the committed notebooks stay small (figures as PNG, no widget bundles)
MAX_NOTEBOOK_BYTES = 1_500_000


def test_every_notebook_has_a_source():
    assert len(SOURCES) >= 5
    assert sorted(p.stem for p in NOTEBOOKS.glob("*.ipynb")) == [p.stem for p in SOURCES]


@pytest.mark.parametrize("source", SOURCES, ids=[p.stem for p in SOURCES])
def test_committed_notebook_is_its_source_executed(source):
    """`make notebooks` regenerates it; a source edited without that fails here."""
    committed = jupytext.read(source.with_suffix(".ipynb"))
    want = jupytext.read(source)
    assert [(c.cell_type, c.source) for c in committed.cells] == [
        (c.cell_type, c.source) for c in want.cells]
    code = [c for c in committed.cells if c.cell_type == "code"]
    assert all(c.get("execution_count") for c in code)          # every cell ran
    outputs = [o for c in code for o in c.get("outputs", [])]
    assert not [o for o in outputs if o.get("output_type") == "error"]
    assert any("image/png" in o.get("data", {}) for o in outputs)  # a reader sees figures
    text = source.with_suffix(".ipynb").read_text()
    assert len(text.encode()) < MAX_NOTEBOOK_BYTES
    assert "application/vnd.jupyter.widget" not in text and "application/javascript" not in text
    assert json.loads(text)["metadata"]["jupytext"]["formats"] == "ipynb,py:percent"


@pytest.mark.notebook
@pytest.mark.parametrize("source", SOURCES, ids=[p.name for p in SOURCES])
def test_notebook_runs_without_error(source, tmp_path, monkeypatch):
    monkeypatch.setenv("ARMOUR_QUICK", "1")
    monkeypatch.setenv("MPLBACKEND", "Agg")
    nb = jupytext.read(source)
    client = NotebookClient(nb, timeout=600, kernel_name="python3",
                            resources={"metadata": {"path": str(tmp_path)}})
    client.execute()
    errors = [o for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", [])
              if o.get("output_type") == "error"]
    assert not errors
    # every code cell ran
    assert all(c.get("execution_count") for c in nb.cells if c.cell_type == "code")
