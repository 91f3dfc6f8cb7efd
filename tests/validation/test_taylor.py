"""Taylor rod measures on synthetic rods whose answer is known in closed form."""

import json
import math

import numpy as np
import pytest

from solver.validation.taylor import measure_taylor_rod

MM = 1e-3
R0 = 3.81e-3  # the 7.62 mm rods of the data


def cartesian_rod(radius, length, dx, quarter=False):
    """Square-lattice rod: columns at (i + 1/2) dx with x^2 + y^2 <= radius^2, planes at
    (k + 1/2) dx for k < length/dx (the project's lattice convention, solver.geometry)."""
    n = int(math.ceil(radius / dx)) + 1
    g = (np.arange(0 if quarter else -n, n) + 0.5) * dx
    nz = int(round(length / dx))
    X, Y, Z = np.meshgrid(g, g, (np.arange(nz) + 0.5) * dx, indexing="ij")
    keep = np.hypot(X, Y) <= radius
    return np.column_stack([X[keep], Y[keep], Z[keep]])


def ring_rod(radius, length, dx, quarter=False):
    """Polar-lattice rod: rings at r_j = (j + 1/2) dx, j < radius/dx, each with a multiple of 4
    particles (about one per dx of arc) at angles (i + 1/2) 2 pi / N_j, so that every outer-ring
    particle lies exactly at radius - dx/2 and the lattice is mirror-symmetric about x, y = 0."""
    n_rings = int(round(radius / dx))
    assert math.isclose(n_rings * dx, radius), "the ring lattice needs radius = n dx"
    pts = []
    for j in range(n_rings):
        r = (j + 0.5) * dx
        n = 4 * max(1, int(round(2 * math.pi * r / dx / 4)))
        th = (np.arange(n) + 0.5) * 2 * math.pi / n
        pts.append(np.column_stack([r * np.cos(th), r * np.sin(th)]))
    xy = np.vstack(pts)
    if quarter:
        xy = xy[(xy[:, 0] > 0) & (xy[:, 1] > 0)]
    nz = int(round(length / dx))
    z = np.repeat((np.arange(nz) + 0.5) * dx, len(xy))
    return np.column_stack([np.tile(xy, (nz, 1)), z])


def mushroom(points, k, lam):
    """Map a rod through r(z) = R0 (1 + k exp(-z/lambda)): radii scale by f(z), z unchanged."""
    out = points.copy()
    out[:, :2] *= (1.0 + k * np.exp(-out[:, 2] / lam))[:, None]
    return out


def f(z, k, lam):
    return 1.0 + k * math.exp(-z / lam)


# --- cylinders -----------------------------------------------------------------------------------


@pytest.mark.parametrize("dx", [0.762e-3, 0.5e-3, 0.381e-3, 0.25e-3])
@pytest.mark.parametrize("quarter", [False, True])
def test_cylinder_lattice_measures_its_cylinder(dx, quarter):
    length = round(25.4e-3 / dx) * dx  # a whole number of planes
    m = measure_taylor_rod(cartesian_rod(R0, length, dx, quarter), dx, l0=length)
    half = 0.5 * dx / MM
    # planes at (k + 1/2) dx: the top plane + dx/2 is the length exactly
    assert m.final_length_mm == pytest.approx(length / MM, abs=1e-9)
    assert abs(m.mushroom_diameter_mm / 2 - R0 / MM) <= half
    assert abs(m.mushroom_diameter_max_mm / 2 - R0 / MM) <= half
    assert abs(m.w_mm / 2 - R0 / MM) <= half
    assert m.w_height_mm == pytest.approx(0.2 * length / MM)
    # the profile: one point per plane, at the plane's height, every radius within dx/2 of R0
    nz = int(round(length / dx))
    assert m.profile_z_mm == pytest.approx((np.arange(nz) + 0.5) * dx / MM)
    assert np.all(np.abs(m.profile_radius_mm - R0 / MM) <= half)
    assert m.quarter is quarter and m.face_offset_mm == pytest.approx(0.0, abs=1e-12)
    assert m.spacing_mm == pytest.approx(dx / MM)


def test_ring_lattice_cylinder_is_exact():
    # every outer-ring centre at R0 - dx/2, so each sector's outline is R0 exactly
    dx = 0.381e-3
    m = measure_taylor_rod(ring_rod(R0, 20 * dx, dx), dx, l0=20 * dx)
    assert m.mushroom_diameter_mm == pytest.approx(2 * R0 / MM, rel=1e-12)
    assert m.mushroom_diameter_max_mm == pytest.approx(2 * R0 / MM, rel=1e-12)
    assert m.w_mm == pytest.approx(2 * R0 / MM, rel=1e-12)
    assert m.final_length_mm == pytest.approx(20 * dx / MM, rel=1e-12)


@pytest.mark.parametrize("make", [cartesian_rod, ring_rod])
def test_quarter_model_gives_the_full_models_answer(make):
    dx = R0 / 12  # a whole number of rings for ring_rod
    length = 48 * dx
    full = mushroom(make(R0, length, dx), 0.5, 2e-3)
    quarter = mushroom(make(R0, length, dx, quarter=True), 0.5, 2e-3)
    a = measure_taylor_rod(full, dx, l0=length)
    b = measure_taylor_rod(quarter, dx, l0=length)
    assert not a.quarter and b.quarter
    assert a.n_particles == 4 * b.n_particles
    for name in ("final_length_mm", "mushroom_diameter_mm", "mushroom_diameter_max_mm", "w_mm"):
        assert getattr(a, name) == pytest.approx(getattr(b, name), rel=1e-12), name
    assert a.profile_radius_mm == pytest.approx(b.profile_radius_mm, rel=1e-12)
    assert a.profile_z_mm == pytest.approx(b.profile_z_mm, rel=1e-12)
    assert np.array_equal(a.profile_count, 4 * b.profile_count)


# --- mushrooms -----------------------------------------------------------------------------------


def test_ring_lattice_mushroom_matches_the_hand_calculation():
    """On the ring lattice the measures have an exact discrete value, written out here."""
    dx, k, lam = 0.381e-3, 0.5, 2e-3  # R0 = 10 dx
    length = 50 * dx
    m = measure_taylor_rod(mushroom(ring_rod(R0, length, dx), k, lam), dx, l0=length)
    # footprint: the lowest plane (z = dx/2) with its outer ring at (R0 - dx/2) f(dx/2), + dx/2
    r_foot = (R0 - dx / 2) * f(dx / 2, k, lam) + dx / 2
    assert m.mushroom_diameter_mm == pytest.approx(2 * r_foot / MM, rel=1e-12)
    # W at 0.2 L0 = 10 dx: midway between the planes at 9.5 dx and 10.5 dx
    r_w = (R0 - dx / 2) * 0.5 * (f(9.5 * dx, k, lam) + f(10.5 * dx, k, lam)) + dx / 2
    assert m.w_mm == pytest.approx(2 * r_w / MM, rel=1e-12)
    assert m.final_length_mm == pytest.approx(length / MM, rel=1e-12)
    # and against the continuum values 2 R0 f(0), 2 R0 f(0.2 L0): the layer sits dx/2 above
    # the face (R0 (f(0) - f(dx/2))) and the dx/2 added is not stretched ((f - 1) dx/2)
    tol = R0 * (f(0, k, lam) - f(dx / 2, k, lam)) + (f(0, k, lam) - 1) * dx / 2
    assert abs(m.mushroom_diameter_mm / 2 - R0 * f(0, k, lam) / MM) <= tol / MM
    assert m.mushroom_diameter_mm / 2 < R0 * f(0, k, lam) / MM  # both errors are deficits


@pytest.mark.parametrize("k, lam", [(0.5, 2e-3), (0.4, 3e-3), (0.8, 1.5e-3)])
@pytest.mark.parametrize("dx", [0.762e-3, 0.381e-3, 0.25e-3])
def test_cartesian_mushroom_within_the_spacing_tolerance(k, lam, dx):
    """Footprint and W of a square-lattice rod mapped through r(z) = R0 (1 + k exp(-z/lambda)).

    The closed forms are D_m = 2 R0 f(0) and W = 2 R0 f(0.2 L0). A sector's outline of the
    unmapped lattice lies within dx/2 of R0 (the cylinder test); mapping stretches that error by
    f and leaves the added dx/2 unstretched, an error of at most (2 f - 1) dx/2. The footprint
    layer sits at dx/2 above the face: a further R0 (f(0) - f(dx/2)). W is interpolated between
    planes dx apart: at most dx^2/8 max|r''| = R0 k dx^2 / (8 lambda^2) more.
    """
    length = round(25.4e-3 / dx) * dx
    m = measure_taylor_rod(mushroom(cartesian_rod(R0, length, dx), k, lam), dx, l0=length)
    f0, zw = f(0, k, lam), 0.2 * length
    tol_foot = (2 * f0 - 1) * dx / 2 + R0 * (f0 - f(dx / 2, k, lam))
    tol_w = (2 * f(zw - dx, k, lam) - 1) * dx / 2 + R0 * k * dx**2 / (8 * lam**2)
    assert abs(m.mushroom_diameter_mm / 2 - R0 * f0 / MM) <= tol_foot / MM
    assert abs(m.w_mm / 2 - R0 * f(zw, k, lam) / MM) <= tol_w / MM
    assert m.final_length_mm == pytest.approx(length / MM, abs=1e-9)


# --- conventions and robustness ------------------------------------------------------------------


def test_axis_anvil_and_direction_are_parameters():
    dx, length = 0.381e-3, 12e-3
    rod = mushroom(cartesian_rod(R0, length, dx), 0.5, 2e-3)
    ref = measure_taylor_rod(rod, dx, l0=length)
    # the same rod lying along -x below an anvil face at x = 0.01 m, its axis at (y, z) = (2, -3) mm
    turned = np.column_stack([0.01 - rod[:, 2], rod[:, 0] + 2e-3, rod[:, 1] - 3e-3])
    m = measure_taylor_rod(turned, dx, l0=length, axis=0, anvil=0.01, direction=-1,
                           centre=(2e-3, -3e-3))
    for name in ("final_length_mm", "mushroom_diameter_mm", "w_mm"):
        assert getattr(m, name) == pytest.approx(getattr(ref, name), rel=1e-9), name


def test_a_rod_that_bounced_off_is_measured_from_its_face():
    dx, length = 0.5e-3, 10e-3
    rod = mushroom(cartesian_rod(R0, length, dx), 0.4, 3e-3)
    ref = measure_taylor_rod(rod, dx, l0=length)
    up = rod + np.array([0.0, 0.0, 1e-3])
    m = measure_taylor_rod(up, dx, l0=length)
    assert m.face_offset_mm == pytest.approx(1.0, rel=1e-9)
    assert m.final_length_mm == pytest.approx(ref.final_length_mm, rel=1e-9)
    assert m.mushroom_diameter_mm == pytest.approx(ref.mushroom_diameter_mm, rel=1e-9)
    assert m.w_mm == pytest.approx(ref.w_mm, rel=1e-9)


def test_stray_particles_do_not_set_the_measures():
    """Particles apart from the rod are not of its main piece: no measure moves."""
    dx, length = 0.25e-3, 10e-3
    rod = cartesian_rod(R0, length, dx)
    ref = measure_taylor_rod(rod, dx, l0=length)
    r_stray = 2 * R0
    strays = np.array([[0.1e-3, 0.1e-3, length + 3e-3],  # far above the top
                       [r_stray, 0.0, dx / 2]])          # far out on the anvil
    m = measure_taylor_rod(np.vstack([rod, strays]), dx, l0=length)
    for name in ("final_length_mm", "mushroom_diameter_mm", "mushroom_diameter_max_mm", "w_mm"):
        assert getattr(m, name) == pytest.approx(getattr(ref, name), abs=1e-12), name
    assert m.n_particles == len(rod)
    assert m.main_piece_fraction == pytest.approx(len(rod) / (len(rod) + 2))
    # measured whole, the outermost-particle diameter follows the stray on the anvil, the
    # equal-area outline by one sector's share only, and L_f ignores the lone one above
    whole = measure_taylor_rod(np.vstack([rod, strays]), dx, l0=length, main_piece=False)
    assert whole.mushroom_diameter_max_mm == pytest.approx(2 * (r_stray + dx / 2) / MM,
                                                           rel=1e-9)
    grow = whole.mushroom_diameter_mm / 2 - ref.mushroom_diameter_mm / 2
    assert 0 < grow < 0.1 * (r_stray - R0) / MM
    assert whole.final_length_mm == pytest.approx(ref.final_length_mm, abs=1e-9)


def test_debris_above_a_fractured_rod_is_not_its_top():
    """A fractured foot throws debris out and up (the 6061-T6 rods at 478-603 m/s with
    failure): clusters of a few particles per plane far out, above the rod's top. Of the
    whole particle set they hold planes of more than a tenth of the rod's cross-section, so
    they would be read as the top; the main piece is the rod."""
    dx, length = 0.5e-3, 8e-3
    rod = cartesian_rod(R0, length, dx, quarter=True)
    plane = len(cartesian_rod(R0, dx, dx, quarter=True))
    ring = np.linspace(0.1, 1.4, 8)                     # 8 debris particles per plane
    debris = np.vstack([np.column_stack([40e-3 * np.cos(ring), 40e-3 * np.sin(ring),
                                         np.full(8, length + (k + 0.5) * dx)])
                        for k in range(4)])             # 4 planes above the top
    assert 8 > 0.1 * plane
    l0 = (len(rod) + len(debris)) * dx / plane
    m = measure_taylor_rod(np.vstack([rod, debris]), dx, l0=l0)
    assert m.final_length_mm == pytest.approx(length / MM, abs=1e-9)
    whole = measure_taylor_rod(np.vstack([rod, debris]), dx, l0=l0, main_piece=False)
    assert whole.final_length_mm == pytest.approx((length + 4 * dx) / MM, abs=1e-9)


def test_a_thin_tail_on_a_wide_sheet_is_measured_to_its_top():
    """A rod flattened into a sheet holding most of its particles, with its rear part still
    standing on it (the strength-only 6061-T6 rods at 580 m/s): L_f is the tail's top. The
    reference population is one plane of the undeformed rod, N dx / L0, not the median slab,
    which lies in the sheet (there ten times the tail's plane)."""
    dx = 0.5e-3
    n_sheet, n_tail = 4, 40                      # planes
    sheet = cartesian_rod(4 * R0, n_sheet * dx, dx, quarter=True)
    tail = cartesian_rod(R0, n_tail * dx, dx, quarter=True)
    tail[:, 2] += n_sheet * dx
    plane = len(cartesian_rod(R0, dx, dx, quarter=True))
    rod = np.vstack([sheet, tail])
    assert len(sheet) / n_sheet > 10 * plane and len(sheet) > len(tail)
    l0 = len(rod) * dx / plane                    # the undeformed rod of the same particles
    m = measure_taylor_rod(rod, dx, l0=l0)
    assert m.final_length_mm == pytest.approx((n_sheet + n_tail) * dx / MM, abs=1e-9)
    assert m.mushroom_diameter_mm / 2 == pytest.approx(4 * R0 / MM, abs=0.5 * dx / MM)


def test_mask_and_estimated_spacing():
    dx, length = 0.5e-3, 10e-3
    rod = mushroom(cartesian_rod(R0, length, dx), 0.5, 2e-3)
    # an anvil block of particles below z = 0 that the mask leaves out
    g = (np.arange(-20, 20) + 0.5) * dx
    X, Y, Z = np.meshgrid(g, g, -(np.arange(4) + 0.5) * dx, indexing="ij")
    anvil = np.column_stack([X.ravel(), Y.ravel(), Z.ravel()])
    both = np.vstack([rod, anvil])
    is_rod = np.arange(len(both)) < len(rod)
    ref = measure_taylor_rod(rod, dx, l0=length)
    m = measure_taylor_rod(both, dx, l0=length, mask=is_rod)
    assert m.mushroom_diameter_mm == ref.mushroom_diameter_mm and m.n_particles == len(rod)
    # no spacing given: the median nearest-neighbour distance of the lattice, dx
    est = measure_taylor_rod(cartesian_rod(R0, length, dx), l0=length)
    assert est.spacing_mm == pytest.approx(dx / MM, rel=1e-12)


def test_w_needs_l0_and_the_result_serialises():
    dx = 0.5e-3
    m = measure_taylor_rod(cartesian_rod(R0, 10e-3, dx), dx)
    assert math.isnan(m.w_mm) and math.isnan(m.w_height_mm)
    d = m.to_dict()
    assert isinstance(d["profile_radius_mm"], list) and len(d["profile_radius_mm"]) == 20
    json.dumps({k: v for k, v in d.items() if not (isinstance(v, float) and math.isnan(v))})


def test_bad_input_is_refused():
    dx = 0.5e-3
    rod = cartesian_rod(R0, 5e-3, dx)
    with pytest.raises(ValueError, match=r"\(N, 3\)"):
        measure_taylor_rod(rod[:, :2], dx)
    with pytest.raises(ValueError, match="no particles"):
        measure_taylor_rod(rod, dx, mask=np.zeros(len(rod), bool))
    with pytest.raises(ValueError, match="outside the first quadrant"):
        measure_taylor_rod(rod, dx, quarter=True)
    with pytest.raises(ValueError, match="axis"):
        measure_taylor_rod(rod, dx, axis=3)
    with pytest.raises(ValueError, match="direction"):
        measure_taylor_rod(rod, dx, direction=0)
    with pytest.raises(ValueError, match="spacing"):
        measure_taylor_rod(rod, -dx)
    with pytest.raises(ValueError, match="l0"):
        measure_taylor_rod(rod, dx, l0=0.0)


def test_undeformed_length_is_the_rod_behind_the_plastic_front():
    """A 20-plane rod whose lowest 7 planes yielded (mean eps_p >= 0.2 %) and whose two
    top planes yielded a little at the free end: X = L_f - 7 dx = 13 dx exactly (the rear
    planes are behind the front, as on a recovered rod they keep their diameter)."""
    dx, length = 0.5e-3, 10e-3
    rod = cartesian_rod(R0, length, dx)
    plane = np.floor(rod[:, 2] / dx).astype(int)
    eps = np.where(plane < 7, 0.3 / (plane + 1.0), 0.0)   # 0.3 ... 0.0375: all above 0.2 %
    eps[plane >= 18] = 0.003                              # the rear end's small yielding
    m = measure_taylor_rod(rod, dx, l0=length, plastic_strain=eps)
    assert m.final_length_mm == pytest.approx(10.0, abs=1e-9)
    assert m.undeformed_length_mm == pytest.approx(13 * dx / MM, abs=1e-9)
    # the threshold is the bin's mean: a plane at a mean just below 0.2 % ends the front
    eps[plane == 4] = np.where(np.arange((plane == 4).sum()) % 2 == 0, 0.0039, 0.0)
    m = measure_taylor_rod(rod, dx, l0=length, plastic_strain=eps)
    assert m.undeformed_length_mm == pytest.approx(16 * dx / MM, abs=1e-9)
    # no plastic strain given: X unknown; an unyielded rod: X = L_f; a fully yielded one: 0
    assert math.isnan(measure_taylor_rod(rod, dx).undeformed_length_mm)
    zero = measure_taylor_rod(rod, dx, plastic_strain=np.zeros(len(rod)))
    assert zero.undeformed_length_mm == pytest.approx(zero.final_length_mm)
    full = measure_taylor_rod(rod, dx, plastic_strain=np.full(len(rod), 0.01))
    assert full.undeformed_length_mm == 0.0
    # every plane yielded and the top one stretched 0.3 dx up: L_f = 20.3 dx, the front at
    # 20 dx, so 0.3 dx lies behind it: below half a spacing, not resolved, X = 0
    high = rod.copy()
    high[plane == 19, 2] += 0.3 * dx
    m = measure_taylor_rod(high, dx, plastic_strain=np.full(len(rod), 0.01))
    assert m.final_length_mm == pytest.approx(10.0 + 0.3 * dx / MM, abs=1e-9)
    assert m.undeformed_length_mm == 0.0
    with pytest.raises(ValueError, match="plastic_strain must have shape"):
        measure_taylor_rod(rod, dx, plastic_strain=eps[:-1])


def test_plastic_strain_follows_the_mask():
    dx, length = 0.5e-3, 10e-3
    rod = cartesian_rod(R0, length, dx)
    eps = np.where(rod[:, 2] < 3e-3, 0.05, 0.0)   # 6 planes yielded: X = 10 - 3 = 7 mm
    extra = np.column_stack([np.zeros(5), np.zeros(5), np.full(5, 20e-3)])  # masked away
    both = np.vstack([rod, extra])
    m = measure_taylor_rod(both, dx, mask=np.arange(len(both)) < len(rod),
                           plastic_strain=np.concatenate([eps, np.ones(5)]))
    assert m.undeformed_length_mm == pytest.approx(7.0, abs=1e-9)
