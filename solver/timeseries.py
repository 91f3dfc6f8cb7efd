"""The global time series of a run: one row of diagnostics per step, the same on every rank.

Each row: ``step``, ``time``, ``dt``, ``v_proj`` (mass-weighted axial projectile speed, m/s,
positive in -z), ``z_nose``, ``z_tail`` (m), all three of the projectile's main body: its
largest fragment by mass (:mod:`solver.fragments`). Pieces that the crack rule has set free are
not part of it: a few particles thrown back from the crater, or left behind at the entry face,
would otherwise hold the tail quantile above the back face of a perforated plate and pull the
mean speed off the residual fragment's, which is what a flash X-ray measures; the energies
``e_kinetic``, ``e_internal``, ``e_plastic_work``, ``e_av_work``, ``e_contact_work``,
``e_contact_spring``, ``e_total`` (J, modelled part) and ``vm_max_backing`` (Pa, the largest von
Mises stress of the backing, the target's last layer). Sums and maxima over the ranks go through the
solver's domain (:mod:`solver.sph.domain`: nothing to reduce on one process); the projectile's
positions, masses and momenta are gathered (every rank finds the same fragment).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from solver import fragments, results
from solver.geometry import MAT_BACKING, PROJECTILE
from solver.materials.strength import von_mises


@njit(cache=True)
def _body_rows(x, m, v, body, which):
    """(n, 5) rows x, y, z, m, m v_z of the particles of body ``which``, in row order."""
    n = 0
    for i in range(body.shape[0]):
        if body[i] == which:
            n += 1
    out = np.empty((n, 5))
    k = 0
    for i in range(body.shape[0]):
        if body[i] == which:
            out[k, 0], out[k, 1], out[k, 2] = x[i, 0], x[i, 1], x[i, 2]
            out[k, 3] = m[i]
            out[k, 4] = m[i] * v[i, 2]
            k += 1
    return out


@njit(cache=True)
def _largest_von_mises(S, mat, slot):
    """The largest :func:`solver.tensors.von_mises` of the rows of material ``slot``.

    numpy's max without copying the rows out: 0 for none, NaN if one is NaN.
    """
    best = 0.0
    for i in range(S.shape[0]):
        if mat[i] == slot:
            vm = von_mises(S[i, 0], S[i, 1], S[i, 2], S[i, 3], S[i, 4], S[i, 5])
            if vm > best or vm != vm:
                best = vm
                if vm != vm:
                    break
    return best


class GlobalTracker:
    """The recorded rows, column by column, and the peak backing von Mises stress.

    Parameters
    ----------
    half_plane : float
        Half the projectile's plane spacing (m), for the nose face
        (:func:`solver.geometry.projectile_half_plane`).
    columns : dict of str to sequence, optional
        Rows already recorded (a restart's time series up to its snapshot).
    backing_slot : int
        Material slot of the backing, the last layer (:data:`solver.geometry.MAT_BACKING` for
        the two-layer target; -1: none, 0 is then reported).
    """

    def __init__(self, half_plane: float, columns: dict | None = None,
                 backing_slot: int = MAT_BACKING):
        self.half_plane = half_plane
        # the link of the fragment search: 1.5 of the projectile's plane spacings
        self.link = fragments.LINK_SPACINGS * 2.0 * half_plane
        self.backing_slot = int(backing_slot)
        self.columns: dict[str, list[float]] = {k: list(v) for k, v in (columns or {}).items()}
        vm = self.columns.get("vm_max_backing", [])
        self.peak_vm_backing = float(max(vm)) if vm else 0.0

    @classmethod
    def resumed(cls, half_plane: float, series: dict | None, step: int,
                backing_slot: int = MAT_BACKING) -> GlobalTracker:
        """A tracker holding the rows of ``series`` up to and including ``step``."""
        series = {k: np.asarray(v) for k, v in (series or {}).items()}
        if "step" not in series:
            raise ValueError("a restart needs the time series up to its snapshot")
        keep = series["step"] <= step
        return cls(half_plane, {k: v[keep].tolist() for k, v in series.items()}, backing_slot)

    def row(self, solver, p, dt: float) -> dict:
        """Record (and return) the row of the current state (collective)."""
        domain = solver.domain
        rows = _body_rows(p.x, p.m, p.v, p.body, PROJECTILE)
        rows = domain.allgather(rows.ravel()).reshape(-1, 5)
        main = rows[fragments.largest_fragment(rows[:, :3], rows[:, 3], self.link)]
        vm = domain.global_max(_largest_von_mises(p.S, p.mat, self.backing_slot))
        nose, tail = results.nose_and_tail(main[:, 2], self.half_plane)
        energy = solver.energy_budget(p)
        self.peak_vm_backing = max(self.peak_vm_backing, vm)
        row = {
            "step": int(solver.steps),
            "time": float(solver.time),
            "dt": float(dt),
            "v_proj": float(-main[:, 4].sum() / main[:, 3].sum()),
            "z_nose": nose,
            "z_tail": tail,
            **{f"e_{k}": float(val) for k, val in energy.items()},
            "vm_max_backing": vm,
        }
        for k, val in row.items():
            self.columns.setdefault(k, []).append(val)
        return row

    def array(self, name: str) -> np.ndarray:
        """One recorded column as a float array."""
        return np.asarray(self.columns[name], dtype=float)

