"""The paper's published tables 3-7, shipped as CSV package data for comparison.

Each CSV in ``solver/data/`` starts with ``#`` lines naming the table, its source and units, then
a header with unit-suffixed column names. The paper heads its penetration-time columns "(s)", but
0.03-0.12 s for a 10 mm plate is impossible (the projectile crosses it in tens of microseconds):
the printed values are ABAQUS step times in milliseconds, so the CSVs say ``penetration_time_ms``
and :func:`paper_table` adds ``penetration_time_s`` in SI.
"""

from __future__ import annotations

from importlib import resources

import numpy as np

#: table number -> (ceramic h1 mm, backing h2 mm) of the paper's SiC / Al 6061-T651 target
TABLE_CASES = {4: (3.0, 7.0), 5: (6.0, 4.0), 6: (3.0, 7.0), 7: (6.0, 4.0)}
TABLES = (3, 4, 5, 6, 7)


def _read(number: int) -> tuple[list[str], list[str], np.ndarray]:
    if number not in TABLES:
        raise ValueError(f"the paper's tables shipped here are {TABLES}, not {number!r}")
    text = resources.files("solver").joinpath(f"data/paper_table{number}.csv").read_text()
    lines = text.splitlines()
    comments = [ln[1:].strip() for ln in lines if ln.startswith("#")]
    body = [ln for ln in lines if ln and not ln.startswith("#")]
    header = body[0].split(",")
    values = np.array([[float(x) for x in ln.split(",")] for ln in body[1:]])
    return comments, header, values


def paper_table(number: int) -> dict[str, np.ndarray]:
    """Columns of the paper's table ``number`` (3-7) as arrays, keyed by unit-suffixed names.

    Tables 4-5: ``v0``, ``v_r_florence``, ``v_r_sph``, ``v_r_modified`` (m/s),
    ``penetration_time_ms`` and ``penetration_time_s``. Tables 6-7: ``v0`` and
    ``e_abs_florence_j``, ``e_abs_sph_j``, ``e_abs_modified_j`` (J) and the times.
    Table 3: element sizes (mm) and ``peak_von_mises_mpa``.
    """
    _, header, values = _read(number)
    table = {name: values[:, i].copy() for i, name in enumerate(header)}
    if "penetration_time_ms" in table:
        table["penetration_time_s"] = table["penetration_time_ms"] * 1e-3
    return table


def table_speeds() -> np.ndarray:
    """The impact speeds (m/s) of the paper's tables 4-7 (the ``v0`` column of table 4)."""
    return paper_table(4)["v0"]


def table_notes(number: int) -> list[str]:
    """The ``#`` lines of a table's CSV: title, source and units."""
    return _read(number)[0]
