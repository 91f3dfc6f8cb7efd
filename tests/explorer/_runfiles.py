"""Small run files written with the project's own writer (test helpers)."""

from __future__ import annotations

import numpy as np

FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
         "--disable-component-update", "--disable-sync", "--no-first-run"]


def lattice(h1=3e-3, h2=7e-3, dx=1e-3, side=20e-3):
    """Target lattice (ceramic then backing) and a projectile column above it (m)."""
    xs = np.arange(-side / 2 + dx / 2, side / 2, dx)
    zs = -np.arange(dx / 2, h1 + h2, dx)
    X, Y, Z = np.meshgrid(xs, xs, zs, indexing="ij")
    target = np.column_stack([X.ravel(), Y.ravel(), Z.ravel()])
    pr = np.arange(-6e-3 + dx / 2, 6e-3, dx)
    PX, PY, PZ = np.meshgrid(pr, pr, np.arange(dx / 2, 15e-3, dx), indexing="ij")
    proj = np.column_stack([PX.ravel(), PY.ravel(), PZ.ravel()])
    proj = proj[np.hypot(proj[:, 0], proj[:, 1]) <= 6.35e-3]
    x = np.vstack([target, proj])
    mat = np.concatenate([np.where(target[:, 2] > -h1, 1, 2), np.zeros(len(proj), int)])
    body = np.concatenate([np.ones(len(target), int), np.zeros(len(proj), int)])
    return x, mat.astype(np.int32), body.astype(np.int32)


def write_run(path, n_snapshots=3, finish=True, v0=675.0, h1=3e-3, h2=7e-3, summary=None):
    """A run file with ``n_snapshots`` snapshots; the projectile moves at ``v0`` in -z."""
    from solver.config import Case, ProjectileSpec, TargetSpec
    from solver.io import RunWriter

    x0, mat, body = lattice(h1, h2)
    w = RunWriter(path, overwrite=True)
    case = Case(projectile=ProjectileSpec(v0=v0), target=TargetSpec(h1=h1, h2=h2), name="test")
    w.write_metadata(case.to_dict(), {})
    dt = 2e-6
    for i in range(n_snapshots):
        t = i * dt
        x = x0.copy()
        moving = body == 0
        x[moving, 2] -= v0 * t
        v = np.zeros_like(x)
        v[moving, 2] = -v0
        r = np.hypot(x[:, 0], x[:, 1])
        damage = np.where((mat == 1) & (r < 4e-3 + 2e-3 * i), 1.0, 0.0)
        fields = {"x": x, "v": v, "damage": damage, "eps_p": 0.01 * i * (mat == 2),
                  "pressure": 1e8 * np.exp(-r / 3e-3), "von_mises": 2e8 * np.exp(-r / 4e-3),
                  "mat": mat, "body": body, "rho": np.full(len(x), 3000.0),
                  "temperature": np.full(len(x), 293.2)}
        w.write_snapshot(t, 10 * i, fields)
        for k in range(10):
            tk = t + k * dt / 10
            w.append_series({"step": 10 * i + k, "time": tk, "v_proj": v0 - 1e7 * tk,
                             "e_kin": 1.0 - tk, "e_int": tk, "e_total": 1.0})
    if finish:
        w.finish(summary if summary is not None else
                 {"v_r": 612.5, "cone_radius": 9.1e-3, "absorbed_energy": 600.0})
    return path


def write_search(folder, h1=3e-3, h2=7e-3):
    """A ballistic-limit folder as ``python -m solver ballistic-limit --out`` leaves it."""
    from solver.validation.ballistic import Outcome, find_ballistic_limit

    folder.mkdir()
    for v0 in (300.0, 400.0):
        write_run(folder / f"v0-{v0:g}.h5", n_snapshots=1, v0=v0, h1=h1, h2=h2)

    def run_at(v0):  # perforates above 350 m/s
        return Outcome(v0=v0, perforated=v0 > 350.0, v_r=max(v0 - 350.0, 0.0))

    result = find_ballistic_limit(run_at, 300.0, 400.0, 10.0)
    result.write_json(folder / "ballistic_limit.json")
    return result
