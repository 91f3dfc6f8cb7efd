"""Stopping rules of the run loop: when a run has shown what it is for and may end early.

The time loop of :mod:`solver.run` asks its rule every
:data:`solver.run.SETTLE_CHECK_STEPS` steps (when ``run.stop_when_settled`` is on); a rule
returns None to go on, or the reason it stops, which becomes the run's ``stop_reason``. The end
time still bounds every run: a run that reaches it without its rule firing is unfinished.

- A plate: :func:`solver.run.settled` (the projectile has perforated and its velocity has
  settled), reason ``"settled"``.
- A rod on an anvil (a Taylor test): :class:`RodAtRest`, reason ``"stopped"`` (its kinetic
  energy fell below :data:`REST_KE_FRACTION` of the initial) or ``"rebound"`` (it is leaving
  the wall).

A rule is called on every rank of a decomposed run at the same step (it may reduce over the
ranks) and gives the same answer on each.
"""

from __future__ import annotations

import math

import numpy as np

from solver.geometry import PROJECTILE

#: a rod whose kinetic energy is below this fraction of the initial is at rest
REST_KE_FRACTION = 1e-3


class RodAtRest:
    """The Taylor test's stopping rule: the rod is at rest, or rebounding off the wall.

    Stopped: the kinetic energy (the tracker's ``e_kinetic``) is at most ``ke_fraction`` of
    the initial one. Rebound (only where the rod can leave the wall, the push wall): every rod
    particle moves away from the wall, or the rod has left it (its lowest particle centre is
    beyond the wall's ``reach``) and its mean velocity points away from it. Once either holds
    nothing touches the rod any more, and its deformation is over but for elastic ringing.

    Parameters
    ----------
    reach : float
        How far above the wall z = 0 a particle centre still feels it (m),
        :func:`solver.geometry.wall_reach`.
    can_leave : bool
        Whether the wall lets the rod go (the push wall); a mirror plane holds it, and the rod
        can only come to rest.
    ke_fraction : float
        See above.
    """

    def __init__(self, reach: float, can_leave: bool = True,
                 ke_fraction: float = REST_KE_FRACTION):
        self.reach = float(reach)
        self.can_leave = bool(can_leave)
        self.ke_fraction = float(ke_fraction)

    def __call__(self, tracker, solver, p) -> str | None:
        """The reason to stop now (``"stopped"``, ``"rebound"``), or None (collective)."""
        ke = tracker.columns["e_kinetic"]
        if ke[0] > 0 and ke[-1] <= self.ke_fraction * ke[0]:
            return "stopped"
        if not self.can_leave:
            return None
        rod = p.body == PROJECTILE
        domain = solver.domain
        vz_min = domain.global_min(float(np.min(p.v[rod, 2], initial=math.inf)))
        if vz_min > 0.0:
            return "rebound"
        z_min = domain.global_min(float(np.min(p.x[rod, 2], initial=math.inf)))
        if z_min > self.reach and tracker.columns["v_proj"][-1] < 0.0:
            return "rebound"
        return None
