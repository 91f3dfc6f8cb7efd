"""The validation suite's result cache: one JSON file per experiment, keyed by what made it.

``python -m solver validate`` is resumable: each finished experiment is stored as
``OUT/NAME.json`` with the key of its inputs (:func:`experiment_key`), and a rerun skips an
experiment whose stored key equals the current one. The key covers the command line, the case
it builds with every SPH parameter resolved (defaults included), the material sets it uses, and
the code of the solver's physics and of the experiment's own command and measures
(:data:`CODE_FILES`, :data:`KIND_CODE_FILES`; without docstrings and comments): a changed default,
material constant, numerics change or measure gives another key, and the experiment runs again;
an edit of the documentation does not.

Examples
--------
>>> import tempfile
>>> out = tempfile.mkdtemp()
>>> path = store(out, "demo", "abc", {"final_length_mm": 22.5})
>>> load(out, "demo", "abc")["result"]
{'final_length_mm': 22.5}
>>> load(out, "demo", "another key") is None
True
"""

from __future__ import annotations

import ast
import dataclasses
import hashlib
import json
import math
import os
from pathlib import Path

#: the source that determines every run's numbers (relative to the ``solver`` package): the SPH
#: core, the materials, the case, the particles, the time loop and what a run means
CODE_FILES = ("sph", "materials", "parallel", "config.py", "geometry.py", "noses.py", "run.py",
              "results.py", "stopping.py", "summary.py", "timeseries.py", "tensors.py",
              "fitting.py", "cli/run.py")
#: the source each kind of experiment adds: its command and its measures (a change of the Taylor
#: rod's measures runs the Taylor experiments again, not the plates)
KIND_CODE_FILES = {"taylor": ("validation/taylor.py", "validation/taylor_run.py", "cli/taylor.py"),
                   "ballistic-limit": ("validation/ballistic.py", "cli/ballistic.py")}
#: the key's length in hex digits
KEY_DIGITS = 16


class _NoDocstrings(ast.NodeTransformer):
    """Drops every statement that is a bare string (docstrings): they change no number."""

    def visit_Expr(self, node):
        if isinstance(node.value, ast.Constant) and isinstance(node.value.value, str):
            return None
        return node


def code_text(source: str) -> str:
    """The code of a Python source without its comments, docstrings and layout.

    ``ast.dump`` of the parsed module with the bare string statements removed: an edit of a
    docstring or a comment, or a reformatting, keeps the text; any change of the code changes
    it (the dump's format is that of the running Python's ``ast`` module).
    """
    return ast.dump(_NoDocstrings().visit(ast.parse(source)))


def code_fingerprint(root: str | Path | None = None, kind: str | None = None) -> str:
    """SHA-256 of the code of :data:`CODE_FILES` and of ``kind``'s :data:`KIND_CODE_FILES`.

    ``kind=None`` takes every kind's files (the code key a report is labelled with). The
    ``.py`` files enter sorted by path within each entry, each as :func:`code_text`, so
    documentation edits keep every cached experiment current, while a change of the code runs
    them again.
    """
    if kind is not None and kind not in KIND_CODE_FILES:
        raise ValueError(f"unknown experiment kind {kind!r}; known: {sorted(KIND_CODE_FILES)}")
    kinds = sorted(KIND_CODE_FILES) if kind is None else [kind]
    root = Path(root) if root is not None else Path(__file__).resolve().parents[1]
    digest = hashlib.sha256()
    for entry in CODE_FILES + tuple(f for k in kinds for f in KIND_CODE_FILES[k]):
        path = root / entry
        files = sorted(path.rglob("*.py")) if path.is_dir() else [path]
        for f in files:
            digest.update(str(f.relative_to(root)).encode())
            digest.update(code_text(f.read_text()).encode())
    return digest.hexdigest()


def case_inputs(case) -> dict:
    """The case's tables, its resolved SPH parameters and its material sets, JSON-ready."""
    from solver.config import sph_parameters
    from solver.materials import get_material, material_as_dict

    names = sorted({case.projectile.material,
                    *(layer.material for layer in case.target.stack)})
    return {"case": case.to_dict(),
            "sph": dataclasses.asdict(sph_parameters(case)),
            "materials": {n: material_as_dict(get_material(n)) for n in names}}


def experiment_key(argv, case, code: str | None = None) -> str:
    """The key of an experiment: a hash of its command, :func:`case_inputs` and the code."""
    payload = {"argv": list(argv), "inputs": case_inputs(case),
               "code": code if code is not None else code_fingerprint()}
    text = json.dumps(jsonable(payload), sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:KEY_DIGITS]


def jsonable(value):
    """JSON-ready values: NaN and infinities as None, tuples as lists, numpy scalars as Python."""
    if isinstance(value, dict):
        return {str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [jsonable(v) for v in value]
    if hasattr(value, "tolist") and not isinstance(value, (str, bytes)):
        return jsonable(value.tolist())
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def path_of(out: str | Path, name: str) -> Path:
    """The cache file of an experiment: ``OUT/NAME.json``."""
    return Path(out) / f"{name}.json"


def store(out: str | Path, name: str, key: str, result: dict | None = None,
          error: str | None = None) -> Path:
    """Write an experiment's result (or the error that ended it) atomically under its key."""
    path = path_of(out, name)
    path.parent.mkdir(parents=True, exist_ok=True)
    record = {"name": name, "key": key, "result": jsonable(result), "error": error}
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(json.dumps(record, indent=1) + "\n")
    os.replace(tmp, path)
    return path


def load(out: str | Path, name: str, key: str) -> dict | None:
    """The stored record of ``name`` if its key is ``key``; None if absent, stale or unreadable."""
    path = path_of(out, name)
    try:
        record = json.loads(path.read_text())
    except (OSError, ValueError):
        return None
    if not isinstance(record, dict) or record.get("key") != key:
        return None
    return record
