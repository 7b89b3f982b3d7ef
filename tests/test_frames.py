"""Frame transformations against the report's verbal definitions (seed 000, section 2)."""
import numpy as np
import pytest

from turbines.definition import frames as fr


def test_rotations_are_proper():
    for f in (fr.rot_x, fr.rot_y, fr.rot_z):
        r = f(0.7)
        np.testing.assert_allclose(r @ r.T, np.eye(3), atol=1e-14)
        assert np.linalg.det(r) == pytest.approx(1.0)
    assert np.linalg.det(fr.FOCUS_TO_BLADE_ROOT) == pytest.approx(1.0)
    assert np.linalg.det(fr.BLADE_AXES_IN_HUB) == pytest.approx(1.0)


def test_blade_root_axes_at_pitch_zero_and_ninety():
    r, origin = fr.blade_root_in_shaft(0.0, hub_radius=2.0, cone=0.0)
    np.testing.assert_allclose(origin, [0, 0, 2.0], atol=1e-14)       # blade 1 up at azimuth 0
    np.testing.assert_allclose(r[:, 1], [1, 0, 0], atol=1e-14)        # y_b downwind
    np.testing.assert_allclose(r[:, 2], [0, 0, 1], atol=1e-14)        # z_b radially out
    # x_b points in the direction of rotation: clockwise seen from upwind = omega along +x_s
    omega = np.array([1.0, 0, 0])
    velocity_dir = np.cross(omega, origin)
    assert r[:, 0] @ velocity_dir / np.linalg.norm(velocity_dir) == pytest.approx(1.0)
    r90, _ = fr.blade_root_in_shaft(0.0, 2.0, 0.0, pitch=np.pi / 2)
    np.testing.assert_allclose(r90[:, 0], [-1, 0, 0], atol=1e-14)     # x_b upwind at 90 deg
    np.testing.assert_allclose(r90[:, 1], r[:, 0], atol=1e-14)        # y_b in rotation direction


def test_cone_is_upwind_and_clockwise_from_upwind():
    r, _ = fr.blade_root_in_shaft(0.0, 2.0, np.radians(2.0))
    assert r[0, 2] < 0                       # z_b leans upwind (-x)
    _, o = fr.blade_root_in_shaft(np.pi / 2, 2.0, 0.0)
    # seen from upwind (looking along +x), y points left: a clockwise quarter turn moves the
    # top blade to the viewer's right, i.e. to -y
    np.testing.assert_allclose(o, [0, -2.0, 0], atol=1e-12)


def test_tilt_raises_rotor_end():
    r, hub = fr.shaft_in_tower_top(np.radians(5.0), 6.18, 4.0)
    # going from the hub downwind along x_s the shaft descends
    assert r[2, 0] < 0 and hub[0] < 0


def test_twist_and_prebend_signs():
    r = fr.section_in_blade_root(np.radians(16.7))
    assert r[1, 0] < 0                       # leading edge (x_c2) turned upwind (-y_b)
    r = fr.section_in_blade_root(0.0, prebend_slope=-0.1)
    assert r[1, 2] < 0                       # centreline tangent leans upwind for negative slope
    p = fr.principal_in_section(np.radians(10))
    assert p[1, 0] > 0                       # x_ec turned towards the suction side (+y_c2)


def test_cross_rows_matches_numpy():
    rng = np.random.default_rng(1)
    for sa, sb in [((3,), (3,)), ((5, 3), (5, 3)), ((3,), (4, 3)), ((4, 3), (3,)),
                   ((2, 4, 3), (4, 3)), ((1, 3), (6, 3)), ((2, 1, 3), (2, 5, 3))]:
        a, b = rng.normal(size=sa), rng.normal(size=sb)
        np.testing.assert_allclose(fr.cross_rows(a, b), np.cross(a, b), atol=1e-14)


def test_rotation_from_vector_matches_scipy():
    from scipy.spatial.transform import Rotation
    rng = np.random.default_rng(1)
    theta = np.concatenate([rng.normal(size=(20, 3)), 1e-8 * rng.normal(size=(3, 3)),
                            np.zeros((1, 3))])
    got = fr.rotation_from_vector(theta.reshape(2, 12, 3)).reshape(-1, 3, 3)
    np.testing.assert_allclose(got, Rotation.from_rotvec(theta).as_matrix(), atol=1e-12)
    # one vector takes the scalar Rodrigues path: the same matrices, over the series switch
    one = np.concatenate([theta, [[3.0, -1.0, 0.5], [0.0, 0.0, np.pi]],
                          np.outer([1e-7, 9.9e-7, 1.01e-6, 1e-5, 1e-3], [0.6, -0.8, 0.0])])
    for v in one:
        np.testing.assert_allclose(fr.rotation_from_vector(v),
                                   Rotation.from_rotvec(v).as_matrix(), rtol=0, atol=1e-15)


def test_skew_is_the_cross_product():
    rng = np.random.default_rng(2)
    v, b = rng.normal(size=(4, 5, 3)), rng.normal(size=(4, 5, 3))
    np.testing.assert_allclose(np.einsum("...ij,...j->...i", fr.skew(v), b), np.cross(v, b),
                               atol=1e-14)


def test_advance_frame_is_exact_for_a_spin_up_about_a_fixed_axis():
    """A wheel spun up about a fixed axis n (omega = omega0 + alpha t), carried by a hub in
    uniform acceleration: the second-order step is the exact motion (the angle is quadratic
    in time, the axis fixed)."""
    n = np.array([1.0, 2.0, -0.5]) / np.linalg.norm([1.0, 2.0, -0.5])
    omega0, alpha, lead = 1.3, 0.4, 0.3
    R0 = fr.rotation_from_vector(np.array([0.2, -0.1, 0.7]))
    p0, v0, a0 = np.array([1.0, 2.0, 3.0]), np.array([0.5, -1.0, 0.2]), np.array([0.0, 0.3, -9.81])
    p, R, v, w = fr.advance_frame(p0, R0, v0, omega0 * n, a0, alpha * n, lead)
    angle = omega0 * lead + 0.5 * alpha * lead**2
    assert np.allclose(R, fr.rotation_from_vector(angle * n) @ R0, atol=1e-14)
    assert np.allclose(R.T @ R, np.eye(3), atol=1e-14)
    assert np.allclose(p, p0 + v0 * lead + 0.5 * a0 * lead**2)
    assert np.allclose(v, v0 + a0 * lead) and np.allclose(w, (omega0 + alpha * lead) * n)


def test_advance_frame_is_third_order_accurate_for_a_precessing_frame():
    """R(t) = R_z(Omega t) R_x(b t) (a pitching blade on a turning hub): the global angular
    velocity Omega e_z + b R_z e_x turns, alpha = Omega b e_y. The step's rotation error falls
    as lead^3 (halving the lead divides it by about eight); the explicit first-order rotation
    exp(w lead) only by four."""
    Om, b = 1.1, 0.6
    ez, ex = np.array([0.0, 0.0, 1.0]), np.array([1.0, 0.0, 0.0])

    def exact(t):
        return fr.rotation_from_vector(Om * t * ez) @ fr.rotation_from_vector(b * t * ex)

    w, alpha = Om * ez + b * ex, Om * b * np.array([0.0, 1.0, 0.0])
    err2, err1 = [], []
    for lead in (0.2, 0.1, 0.05):
        _, R, _, _w1 = fr.advance_frame(np.zeros(3), np.eye(3), np.zeros(3), w, np.zeros(3),
                                       alpha, lead)
        err2.append(np.abs(R - exact(lead)).max())
        err1.append(np.abs(fr.rotation_from_vector(w * lead) - exact(lead)).max())
        assert np.allclose(R.T @ R, np.eye(3), atol=1e-14)
    for e in (err2, err1):
        assert e[0] > 0
    assert 6.0 < err2[0] / err2[1] < 10.0 and 6.0 < err2[1] / err2[2] < 10.0
    assert 3.0 < err1[0] / err1[1] < 5.0


def test_point_acceleration_centripetal_euler_and_coriolis():
    """A point on a turntable spinning up about z (omega, alpha) and sliding outward along
    its arm: a = a0 - omega^2 r e_r + alpha r e_t + 2 omega v e_t + a_rel (polar coordinates
    by hand)."""
    om, al, r, v, ar = 1.5, 0.3, 2.0, 0.7, 0.1
    e_r, e_t, e_z = np.array([1.0, 0, 0]), np.array([0, 1.0, 0]), np.array([0, 0, 1.0])
    a0 = np.array([0.2, -0.4, 9.81])
    acc = fr.point_acceleration(a0, al * e_z, om * e_z, r * e_r, v * e_r, ar * e_r)
    hand = a0 + (ar - om**2 * r) * e_r + (al * r + 2 * om * v) * e_t
    assert np.allclose(acc, hand)
    rows = fr.point_acceleration(a0, al * e_z, om * e_z, np.array([r * e_r, -r * e_r]))
    assert np.allclose(rows[1] - a0, -(rows[0] - a0))


def test_interpolated_rotation_turns_about_the_relative_axis():
    """vector_from_rotation inverts rotation_from_vector (angles below pi); the interpolation
    gives R0 and R1 at its ends and, between, R0 turned by xi times their relative angle about
    their relative axis (here a known one)."""
    rng = np.random.default_rng(3)
    theta = rng.normal(size=(7, 3))
    theta *= (np.pi * 0.95 * rng.random(7) / np.linalg.norm(theta, axis=1))[:, None]
    np.testing.assert_allclose(fr.vector_from_rotation(fr.rotation_from_vector(theta)), theta,
                               atol=1e-12)
    R0 = fr.rotation_from_vector(rng.normal(size=3))
    axis = np.array([0.6, 0.0, 0.8])                      # body axes of R0
    R1 = R0 @ fr.rotation_from_vector(1.2 * axis)
    got = fr.interpolate_rotation(np.stack([R0] * 3), np.stack([R1] * 3),
                                  np.array([0.0, 0.25, 1.0]))
    np.testing.assert_allclose(got[0], R0, atol=1e-12)
    np.testing.assert_allclose(got[2], R1, atol=1e-12)
    np.testing.assert_allclose(got[1], R0 @ fr.rotation_from_vector(0.3 * axis), atol=1e-12)
