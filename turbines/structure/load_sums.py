"""Force summation of the HAWT's load channels (:mod:`turbines.structure.hawt_channels`):
the d'Alembert loads (gravity minus inertia) of lumped masses and rigid parts plus the applied
loads, summed into a force and a moment about a point. Vectors in the simulation frame.

Each function has its numpy form (the reference) and a compiled loop (numba, the optional
``fast`` extra) that gives the same numbers without the temporary arrays of a dozen small
numpy operations; ``kernel=None`` takes the loop where numba is installed.
tests/test_speed_paths.py checks one against the other.
"""
from __future__ import annotations

import numpy as np

from ..compiled import AVAILABLE, compile_loops
from ..definition import frames
from ..definition.frames import cross_rows

__all__ = ["blade_root_loads", "lumped_load", "rigid_load", "rotary_moments"]
_LOOPS = ("_blade_root_loads", "_lumped_load", "_rigid_load")


def _use(kernel) -> bool:
    if kernel is None:
        kernel = AVAILABLE
    if kernel:
        compile_loops(globals(), _LOOPS)
    return bool(kernel)


def _f64(a):
    return np.ascontiguousarray(a, dtype=float)


# ------------------------------------------------------------------ blades at the root
def blade_root_loads(pos, acc, mass, gravity, f_ext, m_ext, p_ext, back, kernel=None):
    """Force and moment about the origin (B, 3) of each of B blades: lumped masses ``mass``
    (k,) [kg] at ``pos`` (B, k, 3) [m] with accelerations ``acc`` [m/s^2] under ``gravity``
    (3,) [m/s^2], and applied forces ``f_ext`` [N] and moments ``m_ext`` [N m] (B, n, 3) at
    the first n of the stations ``p_ext`` (B, >= n, 3), given in a frame that ``@ back``
    (3, 3) turns into the simulation frame."""
    if not _use(kernel):
        n = np.shape(f_ext)[1]
        f_in = np.asarray(mass)[:, None] * (gravity - np.asarray(acc))
        f_e = np.asarray(f_ext) @ back
        m_e = np.asarray(m_ext) @ back
        F = f_in.sum(1) + f_e.sum(1)
        M = (cross_rows(pos, f_in).sum(1) + cross_rows(np.asarray(p_ext)[:, :n], f_e).sum(1)
             + m_e.sum(1))
        return F, M
    B = len(pos)
    F, M = np.empty((B, 3)), np.empty((B, 3))
    _blade_root_loads(_f64(pos), _f64(acc), _f64(mass), _f64(gravity), _f64(f_ext),
                      _f64(m_ext), _f64(p_ext), _f64(back), F, M)
    return F, M


def _blade_root_loads(pos, acc, mass, g, f_ext, m_ext, p_ext, back, F, M):
    for b in range(pos.shape[0]):
        F0 = F1 = F2 = M0 = M1 = M2 = 0.0
        for p in range(pos.shape[1]):
            m = mass[p]
            f0 = m * (g[0] - acc[b, p, 0])
            f1 = m * (g[1] - acc[b, p, 1])
            f2 = m * (g[2] - acc[b, p, 2])
            x0, x1, x2 = pos[b, p, 0], pos[b, p, 1], pos[b, p, 2]
            F0, F1, F2 = F0 + f0, F1 + f1, F2 + f2
            M0 += x1 * f2 - x2 * f1
            M1 += x2 * f0 - x0 * f2
            M2 += x0 * f1 - x1 * f0
        for s in range(f_ext.shape[1]):
            a0, a1, a2 = f_ext[b, s, 0], f_ext[b, s, 1], f_ext[b, s, 2]
            f0 = a0 * back[0, 0] + a1 * back[1, 0] + a2 * back[2, 0]
            f1 = a0 * back[0, 1] + a1 * back[1, 1] + a2 * back[2, 1]
            f2 = a0 * back[0, 2] + a1 * back[1, 2] + a2 * back[2, 2]
            a0, a1, a2 = m_ext[b, s, 0], m_ext[b, s, 1], m_ext[b, s, 2]
            x0, x1, x2 = p_ext[b, s, 0], p_ext[b, s, 1], p_ext[b, s, 2]
            F0, F1, F2 = F0 + f0, F1 + f1, F2 + f2
            M0 += x1 * f2 - x2 * f1 + a0 * back[0, 0] + a1 * back[1, 0] + a2 * back[2, 0]
            M1 += x2 * f0 - x0 * f2 + a0 * back[0, 1] + a1 * back[1, 1] + a2 * back[2, 1]
            M2 += x0 * f1 - x1 * f0 + a0 * back[0, 2] + a1 * back[1, 2] + a2 * back[2, 2]
        F[b, 0], F[b, 1], F[b, 2] = F0, F1, F2
        M[b, 0], M[b, 1], M[b, 2] = M0, M1, M2


# ------------------------------------------------------------------ lumped masses about a point
def lumped_load(pos, acc, mass, gravity, about, kernel=None):
    """Force (3,) [N] and moment (3,) [N m] about ``about`` (3,) [m] of lumped masses
    ``mass`` (k,) [kg] at ``pos`` (k, 3) with accelerations ``acc`` (k, 3) under ``gravity``."""
    if not _use(kernel):
        f_in = np.asarray(mass)[:, None] * (gravity - np.asarray(acc))
        return f_in.sum(0), cross_rows(np.asarray(pos) - about, f_in).sum(0)
    out = np.empty(6)
    _lumped_load(_f64(pos), _f64(acc), _f64(mass), _f64(gravity), _f64(about), out)
    return out[:3], out[3:]


def _lumped_load(pos, acc, mass, g, about, out):
    F0 = F1 = F2 = M0 = M1 = M2 = 0.0
    for p in range(pos.shape[0]):
        m = mass[p]
        f0 = m * (g[0] - acc[p, 0])
        f1 = m * (g[1] - acc[p, 1])
        f2 = m * (g[2] - acc[p, 2])
        x0, x1, x2 = pos[p, 0] - about[0], pos[p, 1] - about[1], pos[p, 2] - about[2]
        F0, F1, F2 = F0 + f0, F1 + f1, F2 + f2
        M0 += x1 * f2 - x2 * f1
        M1 += x2 * f0 - x0 * f2
        M2 += x0 * f1 - x1 * f0
    out[0], out[1], out[2], out[3], out[4], out[5] = F0, F1, F2, M0, M1, M2


# ------------------------------------------------------------------ a rigid part
def rigid_load(A, w, al, a0, p0, mass, cg, J, about, gravity, kernel=None):
    """Gravity minus inertia of a rigid body: node at ``p0`` [m] with rotation ``A`` (3, 3),
    angular velocity ``w`` [rad/s], angular acceleration ``al`` [rad/s^2] and acceleration
    ``a0`` [m/s^2] (global vectors); ``mass`` [kg] with its centre of gravity ``cg`` [m] and
    inertia at the CG ``J`` (3, 3) [kg m^2] in node axes. Force (3,) [N] and moment (3,)
    [N m] about ``about``: f = m (g - a_cg), M = -(J_g al + w x J_g w) + (p_cg - about) x f."""
    if not _use(kernel):
        arm = A @ cg
        f = mass * (gravity - frames.point_acceleration(a0, al, w, arm))
        mo = rotary_moments(np.asarray(A)[None], np.asarray(w)[None], np.asarray(al)[None],
                            np.asarray(J)[None])[0]
        return f, mo + cross_rows(p0 + arm - about, f)
    out = np.empty(6)
    _rigid_load(_f64(A), _f64(w), _f64(al), _f64(a0), _f64(p0), float(mass), _f64(cg),
                _f64(J), _f64(about), _f64(gravity), out)
    return out[:3], out[3:]


def _rigid_load(A, w, al, a0, p0, m, cg, J, about, g, out):
    arm = np.empty(3)
    for i in range(3):
        arm[i] = A[i, 0] * cg[0] + A[i, 1] * cg[1] + A[i, 2] * cg[2]
    # w x arm, then a_cg = a0 + al x arm + w x (w x arm)
    u0 = w[1] * arm[2] - w[2] * arm[1]
    u1 = w[2] * arm[0] - w[0] * arm[2]
    u2 = w[0] * arm[1] - w[1] * arm[0]
    f0 = m * (g[0] - (a0[0] + al[1] * arm[2] - al[2] * arm[1] + w[1] * u2 - w[2] * u1))
    f1 = m * (g[1] - (a0[1] + al[2] * arm[0] - al[0] * arm[2] + w[2] * u0 - w[0] * u2))
    f2 = m * (g[2] - (a0[2] + al[0] * arm[1] - al[1] * arm[0] + w[0] * u1 - w[1] * u0))
    # J_g = A J A^T: J_g al and J_g w through the node axes (A^T v, J, A)
    bl, bw = np.empty(3), np.empty(3)
    for i in range(3):
        bl[i] = A[0, i] * al[0] + A[1, i] * al[1] + A[2, i] * al[2]
        bw[i] = A[0, i] * w[0] + A[1, i] * w[1] + A[2, i] * w[2]
    jl, jw = np.empty(3), np.empty(3)
    for i in range(3):
        jl[i] = J[i, 0] * bl[0] + J[i, 1] * bl[1] + J[i, 2] * bl[2]
        jw[i] = J[i, 0] * bw[0] + J[i, 1] * bw[1] + J[i, 2] * bw[2]
    gl, gw = np.empty(3), np.empty(3)
    for i in range(3):
        gl[i] = A[i, 0] * jl[0] + A[i, 1] * jl[1] + A[i, 2] * jl[2]
        gw[i] = A[i, 0] * jw[0] + A[i, 1] * jw[1] + A[i, 2] * jw[2]
    r0 = p0[0] + arm[0] - about[0]
    r1 = p0[1] + arm[1] - about[1]
    r2 = p0[2] + arm[2] - about[2]
    out[0], out[1], out[2] = f0, f1, f2
    out[3] = -(gl[0] + w[1] * gw[2] - w[2] * gw[1]) + r1 * f2 - r2 * f1
    out[4] = -(gl[1] + w[2] * gw[0] - w[0] * gw[2]) + r2 * f0 - r0 * f2
    out[5] = -(gl[2] + w[0] * gw[1] - w[1] * gw[0]) + r0 * f1 - r1 * f0


# ------------------------------------------------------------------ rotary inertia of lumps
def rotary_moments(A, w, al, J) -> np.ndarray:
    """d'Alembert moment (B, 3) [N m] of bodies' lumps' own inertias ``J`` (B or 1, 3, 3)
    [kg m^2] (body axes, about each lump's centre; summed, as they turn with the body's
    frame) on frames with rotation ``A`` (B, 3, 3), angular velocity ``w`` and acceleration
    ``al`` (B, 3): -(J_g al + w x J_g w), J_g = A J A^T. A pure moment: the same about any
    point. The lumps' elastic rotation relative to the frame is left out."""
    Jg = A @ J @ np.swapaxes(A, -1, -2)
    Jw = np.einsum("bij,bj->bi", Jg, w)
    return -(np.einsum("bij,bj->bi", Jg, al) + cross_rows(w, Jw))
