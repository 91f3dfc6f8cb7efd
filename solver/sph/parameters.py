"""Numerical parameters of the SPH solver: one frozen dataclass, every default with its source."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: kernels this solver implements (see :mod:`solver.sph.kernels` for the choice)
KERNELS = ("cubic_spline", "wendland_c2")
#: directions a contact pair can push along (:mod:`solver.sph.contact`)
CONTACT_NORMALS = ("surface", "centres", "colour")
#: artificial-viscosity forms (see :mod:`solver.sph.equations` and docs/numerics.md)
AV_FORMS = ("bulk", "monaghan", "balsara")
#: where ``use_correction`` corrects the kernel gradient (:class:`SPHParameters`)
CORRECTION_SCOPES = ("all", "contact")


@dataclass(frozen=True)
class SPHParameters:
    """Numerical (not material) parameters of the SPH solver.

    Parameters
    ----------
    kernel : str
        Smoothing kernel, ``"cubic_spline"`` (default) or ``"wendland_c2"``, both with support
        radius 2 h (:mod:`solver.sph.kernels` says why the cubic spline at h = 1.3 dx).
    h_factor : float
        Smoothing length over initial particle spacing, h = h_factor dx (default 1.3, the value
        the issue asks for; Liu & Liu 2003 recommend 1.2-1.5). The particles carry h; the solver
        uses h_factor to recover the spacing dx = h / h_factor (artificial stress, contact).
    av : str
        Artificial-viscosity form (:mod:`solver.sph.equations`; docs/numerics.md has the
        measurements behind the choice): ``"bulk"`` (default), the hydrocodes' viscosity on the
        volume change, q = rho h (3/14 beta h d^2 - 3/10 alpha c d) for d = div v < 0 (von
        Neumann & Richtmyer 1950 quadratic and Landshoff 1955 linear term, with the coefficients
        that equal the Monaghan AV's in uniaxial strain), plus the Monaghan pair viscosity on
        the part of a pair's approach that the smooth strain rate does not explain (particle-
        scale motion): no resistance to shear or rotation. ``"monaghan"``: Pi_ij of Monaghan 1992
        on every approaching pair (it also resists shear: 101 MPa at 1e5 1/s, 1 mm spacing, in
        Al 6061). ``"balsara"``: Pi_ij times (f_i + f_j)/2 with Balsara's (1995, J. Comput. Phys.
        121, 357) f = |div v| / (|div v| + |curl v| + eps c/h): off in simple shear, on in
        irrotational shear with any compression.
    alpha, beta : float
        Linear and quadratic coefficients of the artificial viscosity (defaults 1.0 and 2.0:
        Monaghan 1992, "Smoothed particle hydrodynamics", ARA&A 30, 543, the standard shock
        values); the bulk form takes 3/10 alpha and 3/14 beta (in units of h).
    balsara_eps : float
        Balsara's regulariser eps of ``av = "balsara"`` (1e-4, Balsara 1995).
    av_eta2 : float
        Regulariser 0.01 h^2 in the AV mu_ij denominator (Monaghan 1992).
    art_stress_eps : float
        Artificial-stress strength epsilon (0.3: Gray, Monaghan & Swift 2001, CMAME 190, 6641).
    art_stress_n : float
        Exponent n of f_ij = W(r_ij)/W(dx) (4: Gray, Monaghan & Swift 2001).
    cfl : float
        Courant number of dt = cfl min h / (c + |v| + 1.2 (alpha c + beta mu)) (0.3, Monaghan 1992
        uses 0.3 with this signal-speed form; :meth:`~solver.sph.Solver.stable_dt` says which
        terms it keeps for each ``av``).
    use_correction : bool
        Kernel-gradient correction B_i (Bonet & Lok 1999, CMAME 180, 97) in the velocity
        gradient and in the stress term of the momentum equation alike (sigma_i B_i / rho_i^2 +
        sigma_j B_j / rho_j^2), so that the force does the work of the corrected stress power
        pair by pair (energy and momentum exact) and a linear velocity field is differentiated
        exactly also where the kernel is truncated (free surfaces, contact faces). On by
        default, in the metals' contact faces alone (``correct_ceramics = False``,
        ``correction_scope = "contact"``): there the plain gradient misses half the strain rate
        and material fails that does not as one body (docs/numerics_failure.md); with it no
        particle fails at a contact face, and the 3/7 mm case's V_r changes by +3.9 / -3.6 %
        from 0.75 to 0.6 to 0.5 mm (docs/numerics.md, its last sections). Corrected
        everywhere, that V_r follows the parity of the ceramic's lattice planes (+-14 %); the
        metals corrected everywhere scatter by +5.5 / -6.7 %. False: the plain SPH gradient
        everywhere (the numerics before the switch).
    correct_ceramics : bool
        With ``use_correction``, correct the particles of ceramic (JH-2) materials as well
        (True) or those of the metals alone (False, default: B_i = I for a ceramic particle;
        the force and the velocity gradient still pair per particle, so energy and momentum
        stay exact). In the ceramic the corrected force makes the 3/7 mm case's ring fracture
        follow the parity of the ceramic's lattice planes (docs/numerics.md); the metals'
        contact faces are where the correction is needed (docs/numerics_failure.md).
    correction_scope : str
        With ``use_correction``, which particles are corrected: ``"contact"`` (default), those
        within the kernel's reach plus the skin of another body or of a push wall at the last
        neighbour-list rebuild (the faces whose truncated kernel makes the plain velocity
        gradient miss half the strain rate, docs/numerics_failure.md), the rest keeping B = I;
        or ``"all"``. ``correct_ceramics`` applies on top.
    skin : float
        Verlet skin of the neighbour list as a fraction of h; the list is rebuilt when a particle
        may have moved more than half of it. 0 rebuilds every step (see benchmarks/bench_sph.py).
    contact_distance : float
        Penalty contact distance between particles of different bodies, in initial spacings
        dx = h / h_factor (1.0: lattice neighbours across a touching interface just touch).
    contact_stiffness : float
        Dimensionless penalty stiffness kappa: pair stiffness k = kappa m_red (c / r_c)^2, so
        that a contact pair oscillates at sqrt(kappa) c / r_c, which the CFL step resolves. 0.5:
        the energy error of an elastic collision at cfl 0.3 grows as kappa^2 (tests/sph), while
        the overlap that carries a contact pressure P is d / r_c ~ 2 P / (kappa rho c^2), 2 % of
        r_c at 1 GPa in aluminium.
    contact_damping : float
        Fraction of critical damping of a contact pair, applied only while it approaches
        (0.1); the dissipated work heats both particles, so the energy budget stays closed.
    contact_normal : str
        The contact law (:mod:`solver.sph.contact`; docs/numerics.md has the measurements):
        ``"colour"`` (default), a penalty on each particle's colour of the other bodies, a
        function of the positions alone (frictionless, and conservative to the time
        integration's error); ``"surface"``, pair springs along the normal of the two bodies'
        surfaces (frictionless, but its thresholds and turning normals do work that no particle
        books); ``"centres"``, pair springs along the line of centres (the earliest law: its
        particle-scale roughness acts as friction).
    contact_friction : float
        Coulomb friction coefficient mu of the contact (0, frictionless, default): a tangential
        force opposing the tangential slip, at most mu times the normal force (a stated input,
        never a by-product of the discretisation); with the pair-spring laws only.
    crack_opening : bool
        Pairs across failed material carry no force while they open in tension, and drop out of
        the velocity gradient (True, default): cracks open. False: failed particles interact as
        intact ones do (with S = 0 and no tension of their own), the earlier behaviour.
        docs/numerics_failure.md.
    """

    kernel: str = "cubic_spline"
    h_factor: float = 1.3
    av: str = "bulk"
    balsara_eps: float = 1e-4
    alpha: float = 1.0
    beta: float = 2.0
    av_eta2: float = 0.01
    art_stress_eps: float = 0.3
    art_stress_n: float = 4.0
    cfl: float = 0.3
    use_correction: bool = True
    skin: float = 0.2
    contact_distance: float = 1.0
    contact_stiffness: float = 0.5
    contact_damping: float = 0.1
    contact_normal: str = "colour"
    contact_friction: float = 0.0
    crack_opening: bool = True
    correct_ceramics: bool = False
    correction_scope: str = "contact"
    source: str = (
        "Monaghan 1992 ARA&A 30:543 (AV alpha=1, beta=2, CFL 0.3); von Neumann & Richtmyer "
        "1950 J. Appl. Phys. 21:232 and Landshoff 1955 LA-1930 (bulk viscosity); Balsara 1995 "
        "J. Comput. Phys. 121:357 (switch, eps=1e-4); Gray, Monaghan & Swift 2001 "
        "CMAME 190:6641 (artificial stress eps=0.3, n=4, with the cubic spline); Monaghan & "
        "Lattanzio 1985 A&A 149:135 (cubic spline); Wendland 1995 Adv. Comput. Math. 4:389; "
        "Bonet & Lok 1999 CMAME 180:97 (gradient correction); Campbell, Vignjevic & Libersky "
        "2000 CMAME 184:49 (particle contact); Benz & Asphaug 1995 CPC 87:253 (damage in SPH)"
    )

    def __post_init__(self):
        for name, label, known in (("kernel", "kernel", KERNELS),
                                   ("contact_normal", "contact_normal", CONTACT_NORMALS),
                                   ("correction_scope", "correction_scope", CORRECTION_SCOPES),
                                   ("av", "artificial viscosity", AV_FORMS)):
            if getattr(self, name) not in known:
                raise ValueError(f"unknown {label} {getattr(self, name)!r}; known: "
                                 f"{', '.join(known)}")
        for name in ("h_factor", "cfl", "contact_distance"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} must be positive, got {getattr(self, name)}")
        for name in ("alpha", "beta", "av_eta2", "art_stress_eps", "art_stress_n", "skin",
                     "contact_stiffness", "contact_damping", "contact_friction",
                     "balsara_eps"):
            if getattr(self, name) < 0:
                raise ValueError(f"{name} must be non-negative, got {getattr(self, name)}")
        for name in ("use_correction", "correct_ceramics", "crack_opening"):
            if not isinstance(getattr(self, name), (bool, np.bool_)):  # "maybe" is truthy
                raise ValueError(f"{name} must be true or false, got {getattr(self, name)!r}")
        if self.contact_normal == "colour" and self.contact_friction > 0:
            raise ValueError("contact_friction is not offered with contact_normal 'colour' "
                             "(a frictionless law); use 'surface' for a friction coefficient")
        if self.cfl > 1:
            raise ValueError(f"cfl must be at most 1, got {self.cfl}")
