"""Execute the notebooks' jupytext sources (``notebooks/*.py``) and write them with outputs.

``make notebooks`` runs this: each ``notebooks/NN_name.py`` (percent format, the file to edit)
is executed in full mode (``ARMOUR_QUICK`` unset; ``--quick`` sets it) without a browser
(``ARMOUR_STATIC=1``: the explorer notebook shows static figures; matplotlib inline), and its
paired ``notebooks/NN_name.ipynb`` is written with the outputs, so a reader of the repository
sees the figures without running anything. Outputs are kept small and clean (stderr, where
libraries warn, is dropped): figures as PNG, text, and
HTML or Markdown up to :data:`MAX_TEXT_BYTES` and without scripts; anything else (widget and
JavaScript bundles) is dropped. ``python tools/execute_notebooks.py
notebooks/02_sph_impact.py`` does one notebook.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import jupytext
from nbclient import NotebookClient

NOTEBOOKS = Path(__file__).resolve().parent.parent / "notebooks"
#: output kinds kept in the committed notebooks
KEPT_MIME = ("image/png", "text/plain", "text/markdown", "text/html")
#: the largest text, HTML or Markdown output kept (bytes); larger ones are cut to text/plain
MAX_TEXT_BYTES = 20_000


def sources(paths: list[str] | None = None) -> list[Path]:
    """The notebook sources: the given ones, or every ``notebooks/*.py``."""
    return [Path(p) for p in paths] if paths else sorted(NOTEBOOKS.glob("[0-9]*.py"))


def _small(output: dict) -> dict | None:
    if output.get("output_type") == "stream" and output.get("name") == "stderr":
        return None  # library warnings (tqdm, VTK's X display), not the notebook's content
    if output.get("output_type") not in ("display_data", "execute_result"):
        return output  # printed text and errors stay
    data = {k: v for k, v in output.get("data", {}).items() if k in KEPT_MIME}
    for key in ("text/html", "text/markdown"):
        text = "".join(data.get(key, ""))
        if key in data and (len(text) > MAX_TEXT_BYTES or "<script" in text):
            del data[key]  # a script does nothing on a static page (Panel's loader, say)
    if not data:
        return None
    output["data"] = data
    output.get("metadata", {}).pop("application/vnd.holoviews_exec.v0+json", None)
    return output


def execute(source: Path, quick: bool = False, timeout_s: int = 1800) -> Path:
    """Execute one source; write its ``.ipynb`` beside it (outputs kept small)."""
    nb = jupytext.read(source)
    env = {"ARMOUR_STATIC": "1", "MPLBACKEND": "module://matplotlib_inline.backend_inline"}
    if quick:
        env["ARMOUR_QUICK"] = "1"
    else:
        os.environ.pop("ARMOUR_QUICK", None)
    os.environ.update(env)
    NotebookClient(nb, timeout=timeout_s, kernel_name="python3",
                   resources={"metadata": {"path": str(source.parent)}}).execute()
    for cell in nb.cells:
        if cell.cell_type == "code":
            cell.outputs = [o for o in map(_small, cell.outputs) if o is not None]
    nb.metadata.pop("widgets", None)
    out = source.with_suffix(".ipynb")
    jupytext.write(nb, out)
    return out


def main(argv: list[str] | None = None) -> int:
    """Execute the sources named (default: all); print each notebook written."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("sources", nargs="*", help="notebook sources (default notebooks/*.py)")
    parser.add_argument("--quick", action="store_true", help="ARMOUR_QUICK=1 (coarse runs)")
    args = parser.parse_args(argv)
    for source in sources(args.sources):
        t0 = time.monotonic()
        out = execute(source, quick=args.quick)
        print(f"{out} ({out.stat().st_size / 1e3:.0f} kB, {time.monotonic() - t0:.0f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
