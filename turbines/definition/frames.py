"""Coordinate systems and the transformations between them, written down once.

Conventions follow the IWT-7.5-164 report (seed 000, section 2). Every rotation here is an
*active* rotation matrix ``R`` whose columns are the child frame's axes expressed in the parent
frame, so that ``v_parent = R @ v_child`` and ``p_parent = origin + R @ p_child``.

Frames (HAWT):

``global`` (G)
    Origin at the tower base on the tower axis; x downwind, y to the side, z up.
``tower_top`` (T)
    Origin on the (undeflected) tower axis at the tower top plane; axes parallel to G.
``shaft`` (S)
    Origin at the hub centre; ``x_s`` along the tilted shaft axis pointing downwind (towards the
    nacelle), ``y_s = y_t``; the rotor end is raised by the tilt: ``R_TS = R_y(tilt)``.
``hub`` (H, rotating)
    ``R_SH = R_x(azimuth)``. The rotor turns clockwise seen from upwind, which is a positive
    rotation about ``+x_s``; azimuth 0 = blade 1 pointing up. Blade k (0-based) sits at
    ``azimuth + k 2 pi / B``.
``blade_root`` (B)
    Origin at the centre of the blade-root plane, ``R_hub`` from the shaft axis. At pitch 0:
    ``x_b`` in the rotor plane towards the direction of rotation, ``y_b`` downwind, ``z_b`` along
    the pitch axis radially out. Cone tilts ``z_b`` upwind: ``R_x(+cone)``; pitch (positive turns
    the leading edge upwind, towards feather): ``R_z(-pitch)``.
``c2`` (local airfoil frame at a station)
    Origin at half chord; ``x_c2`` to the leading edge, ``y_c2`` to the suction side, ``z_c2``
    along the curved centreline to the tip. Aerodynamic twist (positive leading edge upwind) is
    ``R_z(-twist)`` about ``z_b``; the centreline slope from prebend ``dy/dz`` turns ``z_c2`` about
    ``x_b``.
``ec`` (principal elastic axes)
    At the elastic centre, ``R_z(+theta_z)`` from ``c2`` (positive towards the suction side).

Frames (VAWT, the X-Rotor; D2.6 seed 001):

``global`` (G)
    Origin on the rotor axis at ground level, z up, the free wind along +x (it comes from -x).
``rotor`` (R, rotating)
    ``R_GR = R_z(psi)``: the rotor azimuth psi is the angle from +x_G to the azimuth plane of
    blade 1 (the vertical plane through the axis that holds the pitch axes), positive
    counter-clockwise seen from above, which is the sense of rotation. Blade k of a group of
    B sits at psi + k 2 pi / B. D2.6 measures the azimuth with the wind approaching from 90 deg
    (its Figure 1, known from the caption only): ``azimuth_d26 = psi - 90 deg``
    (:func:`d26_azimuth`), so that the upwind position psi = 180 deg is D2.6's 90 deg.
``blade_root`` (B) of a VAWT blade
    Origin at the pitch axis (25 % chord) of the root section; ``z_b`` along the straight pitch
    axis to the tip, inclined by delta from the vertical (outward positive: the X-Rotor's upper
    blades +30 deg, lower blades 135 deg); ``x_b`` along the direction of motion (leading edge
    ahead) at pitch 0; ``y_b = z_b x x_b`` points inward (minus the outward section normal n of
    :mod:`aero.vawt`). Pitch p (leading edge outward positive) is ``R_z(-p)``, as for the HAWT.
    The c2 and ec frames of its sections follow from B exactly as for a HAWT blade.
    D2.6 Table 2 gives blade mass properties in a root frame with Z along the blade and the
    centre of mass at +Y chordwise; we read it as ``(X, Y, Z)_d26 = (y_b, -x_b, z_b)``
    (:data:`D26_ROOT_IN_BLADE_ROOT`), i.e. Y towards the trailing edge.

Shipped-data conversion: the FOCUS blade geometry file uses ``(x, y, z)_focus = (y_b, -x_b, z_b)``
(:data:`FOCUS_TO_BLADE_ROOT`), checked against the report's tip prebend -4.5 m along ``y_b`` and
its root twist of +16.7 deg (leading edge upwind).
"""
from __future__ import annotations

import math

import numpy as np
from scipy.spatial.transform import Rotation as _Rotation


def rot_x(angle: float) -> np.ndarray:
    """Active rotation about x by ``angle`` [rad]."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rot_y(angle: float) -> np.ndarray:
    """Active rotation about y by ``angle`` [rad]."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rot_z(angle: float) -> np.ndarray:
    """Active rotation about z by ``angle`` [rad]."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


#: Columns: blade-root axes x_b, y_b, z_b at azimuth 0, pitch 0, no cone, in the hub frame.
BLADE_AXES_IN_HUB = np.array([[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])

#: ``p_blade_root = FOCUS_TO_BLADE_ROOT @ p_focus``.
FOCUS_TO_BLADE_ROOT = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])


def tower_top_in_global(tower_height: float) -> tuple[np.ndarray, np.ndarray]:
    """(R_GT, origin of T in G) of the undeflected tower top [m]."""
    return np.eye(3), np.array([0.0, 0.0, tower_height])


def shaft_in_tower_top(tilt: float, overhang: float, shaft_height: float):
    """(R_TS, hub centre in T). ``tilt`` [rad]; ``overhang`` [m] horizontal, upwind positive."""
    return rot_y(tilt), np.array([-overhang, 0.0, shaft_height])


def hub_in_shaft(azimuth: float) -> np.ndarray:
    """R_SH for rotor azimuth [rad] (clockwise seen from upwind = positive about +x_s)."""
    return rot_x(azimuth)


def blade_root_in_hub(hub_radius: float, cone: float, pitch: float = 0.0):
    """(R_HB, root centre in H) of the blade at azimuth 0 of the hub frame [rad, m]."""
    r = BLADE_AXES_IN_HUB @ rot_x(cone) @ rot_z(-pitch)
    origin = BLADE_AXES_IN_HUB @ np.array([0.0, 0.0, hub_radius])
    return r, origin


def blade_root_in_shaft(azimuth: float, hub_radius: float, cone: float, pitch: float = 0.0):
    """(R_SB, root centre in S) of a blade whose azimuth is ``azimuth`` [rad]."""
    r_sh = hub_in_shaft(azimuth)
    r_hb, o_hb = blade_root_in_hub(hub_radius, cone, pitch)
    return r_sh @ r_hb, r_sh @ o_hb


def section_in_blade_root(twist: float, prebend_slope: float = 0.0) -> np.ndarray:
    """R_B,c2 of an airfoil section: twist [rad] about z_b, then the prebend slope dy_b/dz_b."""
    return rot_x(-np.arctan(prebend_slope)) @ rot_z(-twist)


def simulation_frame(tilt: float) -> np.ndarray:
    """R_G,sim of the frame the Exudyn assembly is built in: x along the tilted shaft axis
    (downwind), y = y_t, z perpendicular (up-ish); ``tilt`` [rad]. Global gravity (0, 0, -g)
    becomes ``R.T @ (0, 0, -g)`` there; the shaft frame S and the simulation frame coincide in
    orientation, so a rotor angle is one Tait-Bryan coordinate about x."""
    return rot_y(tilt)


def principal_in_section(theta_z: float) -> np.ndarray:
    """R_c2,ec: principal elastic axes from the c2 frame (theta_z [rad], + to suction side)."""
    return rot_z(theta_z)


def skew(v) -> np.ndarray:
    """Skew matrices (..., 3, 3) of vectors v (..., 3): skew(v) @ b = v x b."""
    v = np.asarray(v, dtype=float)
    x, y, z = v[..., 0], v[..., 1], v[..., 2]
    zero = np.zeros_like(x)
    return np.stack([np.stack([zero, -z, y], -1), np.stack([z, zero, -x], -1),
                     np.stack([-y, x, zero], -1)], -2)


def rotation_from_vector(theta) -> np.ndarray:
    """Rotation matrices (..., 3, 3) of rotation vectors theta (..., 3) [rad] (Rodrigues).

    A linear (floating-frame) body's small rotation theta is completed to this orthonormal
    matrix: I + skew(theta) stretches the frame by sqrt(1 + |theta|^2) (5 % at 18 deg of flap
    slope), which would scale every projection made in it. Evaluated by scipy's compiled
    rotation-vector conversion (half the cost of the numpy expression; this runs every step)."""
    theta = np.asarray(theta, dtype=float)
    if theta.shape[-1] != 3:
        raise ValueError(f"rotation vectors need 3 components on the last axis (got shape "
                         f"{theta.shape})")
    if theta.ndim == 1:       # one vector: Rodrigues in scalars (a tenth of scipy's call cost)
        x, y, z = theta.tolist()
        a = math.sqrt(x * x + y * y + z * z)
        if a < 1e-6:          # the series to the round-off of the exact terms
            s, c = 1.0 - a * a / 6.0, 0.5 - a * a / 24.0
        else:                 # (1 - cos a) / a^2 as 2 sin^2(a / 2) / a^2: no cancellation
            s, c = math.sin(a) / a, 2.0 * (math.sin(0.5 * a) / a) ** 2
        return np.array([[1.0 - c * (y * y + z * z), c * x * y - s * z, c * x * z + s * y],
                         [c * x * y + s * z, 1.0 - c * (x * x + z * z), c * y * z - s * x],
                         [c * x * z - s * y, c * y * z + s * x, 1.0 - c * (x * x + y * y)]])
    R = _Rotation.from_rotvec(theta.reshape(-1, 3)).as_matrix()
    return R.reshape((*theta.shape[:-1], 3, 3))


def vector_from_rotation(R) -> np.ndarray:
    """Rotation vectors (..., 3) [rad] of rotation matrices (..., 3, 3): the inverse of
    :func:`rotation_from_vector` (angles up to pi)."""
    R = np.asarray(R, dtype=float)
    v = _Rotation.from_matrix(R.reshape(-1, 3, 3)).as_rotvec()
    return v.reshape((*R.shape[:-2], 3))


def interpolate_rotation(R0, R1, xi) -> np.ndarray:
    """Rotations a fraction ``xi`` (...,) of the way from R0 to R1 (..., 3, 3), about their
    relative rotation axis: R0 exp(xi log(R0^T R1)) (xi = 0 gives R0, 1 gives R1)."""
    R0 = np.asarray(R0, dtype=float)
    rel = vector_from_rotation(np.swapaxes(R0, -1, -2) @ np.asarray(R1, dtype=float))
    return R0 @ rotation_from_vector(np.asarray(xi, dtype=float)[..., None] * rel)


def euler_parameter_frames(ep, ep_t, ep_tt=None):
    """Rotation matrices (..., 3, 3) (global <- body), global angular velocities and
    accelerations (..., 3) [rad/s, rad/s^2] of Euler parameters ep = (e0, e1, e2, e3) (...,
    4) (e0 the scalar part, Exudyn's ``NodeRigidBodyEP``) and their time derivatives.

    omega = G ep_t with G = 2 [[-e1, e0, -e3, e2], [-e2, e3, e0, -e1], [-e3, -e2, e1, e0]];
    alpha = G ep_tt (G_t ep_t vanishes identically). The matrix is evaluated from the
    parameters as they are (not renormalised), as Exudyn evaluates its node outputs."""
    ep = np.asarray(ep, dtype=float)
    e0, e1, e2, e3 = ep[..., 0], ep[..., 1], ep[..., 2], ep[..., 3]
    A = np.empty((*ep.shape[:-1], 3, 3))
    A[..., 0, 0] = e0 * e0 + e1 * e1 - e2 * e2 - e3 * e3
    A[..., 0, 1] = 2 * (e1 * e2 - e0 * e3)
    A[..., 0, 2] = 2 * (e1 * e3 + e0 * e2)
    A[..., 1, 0] = 2 * (e1 * e2 + e0 * e3)
    A[..., 1, 1] = e0 * e0 - e1 * e1 + e2 * e2 - e3 * e3
    A[..., 1, 2] = 2 * (e2 * e3 - e0 * e1)
    A[..., 2, 0] = 2 * (e1 * e3 - e0 * e2)
    A[..., 2, 1] = 2 * (e2 * e3 + e0 * e1)
    A[..., 2, 2] = e0 * e0 - e1 * e1 - e2 * e2 + e3 * e3
    G = np.empty((*ep.shape[:-1], 3, 4))
    G[..., 0, :] = np.stack([-e1, e0, -e3, e2], -1)
    G[..., 1, :] = np.stack([-e2, e3, e0, -e1], -1)
    G[..., 2, :] = np.stack([-e3, -e2, e1, e0], -1)
    G *= 2.0
    omega = (G @ np.asarray(ep_t, dtype=float)[..., None])[..., 0]
    if ep_tt is None:
        return A, omega, None
    return A, omega, (G @ np.asarray(ep_tt, dtype=float)[..., None])[..., 0]


def cross_rows(a, b) -> np.ndarray:
    """Cross product of 3-vectors, or row-wise of (..., 3) arrays broadcast against each other
    (np.cross costs about ten times more for the small arrays of a time step)."""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    if a.ndim == 1 and b.ndim == 1:
        return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                         a[0] * b[1] - a[1] * b[0]])
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    out = np.empty(np.broadcast_shapes(a.shape, b.shape))
    out[..., 0] = a1 * b2 - a2 * b1
    out[..., 1] = a2 * b0 - a0 * b2
    out[..., 2] = a0 * b1 - a1 * b0
    return out


#: Columns: D2.6's blade-root axes X, Y, Z expressed in the VAWT blade-root frame B.
D26_ROOT_IN_BLADE_ROOT = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])


def rotor_in_global(azimuth: float) -> np.ndarray:
    """R_GR of a VAWT rotor at azimuth psi [rad] (rotation about the vertical z)."""
    return rot_z(azimuth)


def d26_azimuth(azimuth):
    """D2.6's azimuth [rad] (wind from 90 deg) of our azimuth psi [rad], wrapped to 0..2 pi."""
    return np.mod(np.asarray(azimuth) - 0.5 * np.pi, 2 * np.pi)


def vawt_blade_root_in_rotor(azimuth_offset: float, root_radius: float, root_height: float,
                             inclination: float, pitch: float = 0.0):
    """(R_RB, root origin in R) of a VAWT blade whose azimuth plane is ``azimuth_offset`` [rad]
    from the rotor's x axis, root pitch point at ``root_radius`` / ``root_height`` [m],
    inclination delta [rad] from the vertical (outward positive) and pitch [rad]."""
    e_r = np.array([np.cos(azimuth_offset), np.sin(azimuth_offset), 0.0])
    e_psi = np.array([-np.sin(azimuth_offset), np.cos(azimuth_offset), 0.0])
    e_z = np.array([0.0, 0.0, 1.0])
    z_b = np.sin(inclination) * e_r + np.cos(inclination) * e_z
    x_b = e_psi
    y_b = np.cross(z_b, x_b)
    R = np.column_stack([x_b, y_b, z_b]) @ rot_z(-pitch)
    return R, root_radius * e_r + root_height * e_z


def advance_frame(position, rotation, velocity, angular_velocity, acceleration,
                  angular_acceleration, lead: float):
    """Rigid frames moved ``lead`` [s] ahead with their current velocities and accelerations.

    Second-order Taylor step: ``p + v lead + a lead^2 / 2``, ``v + a lead``, ``w + alpha lead``,
    and the rotation turned by the (global) rotation vector ``w lead + alpha lead^2 / 2``
    (exact for a constant angular velocity, and orthonormal). Arrays (..., 3) and (..., 3, 3),
    global frame; returns (position, rotation, velocity, angular velocity) at t + lead.
    """
    d = float(lead)
    turn = rotation_from_vector(angular_velocity * d + 0.5 * angular_acceleration * d * d)
    return (position + velocity * d + 0.5 * acceleration * d * d, turn @ rotation,
            velocity + acceleration * d, angular_velocity + angular_acceleration * d)


def point_acceleration(acceleration, angular_acceleration, angular_velocity, arm,
                       relative_velocity=None, relative_acceleration=None) -> np.ndarray:
    """Acceleration [m/s^2] of points at ``arm`` [m] from a moving frame's origin, global
    vectors (..., 3), broadcast against each other:
    ``a0 + alpha x r + w x (w x r)``, plus ``2 w x v_rel + a_rel`` for points that move in
    the frame with ``relative_velocity`` and ``relative_acceleration`` (global axes)."""
    w = angular_velocity
    inner = cross_rows(w, arm)
    if relative_velocity is not None:
        inner = inner + 2.0 * relative_velocity
    acc = acceleration + cross_rows(angular_acceleration, arm) + cross_rows(w, inner)
    return acc if relative_acceleration is None else acc + relative_acceleration
