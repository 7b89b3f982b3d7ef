"""Compiled station kinematics of stacked ``cms`` blades
(:meth:`~turbines.structure.bodies.cms_set.CmsBladeSet.states`).

One call per step takes the blades' floating-frame coordinates (Euler parameters and their
derivatives, as Exudyn integrates them) and modal coordinates, moves them ``lead`` ahead
(second-order Taylor step, :func:`turbines.definition.frames.advance_frame`) and returns the
load stations' positions, c2 frames, velocities and angular velocities: the same equations as
the numpy code of :class:`~turbines.structure.bodies.cms_set.CmsBladeSet` (which stays the
reference and the fallback), in one loop without temporary arrays.

numba is an optional extra (``pip install flexrotor[fast]``); without it :data:`AVAILABLE` is
False. tests/test_speed_paths.py checks the kernel against the numpy code.
"""
from __future__ import annotations

import math

import numpy as np

from ...compiled import AVAILABLE, compile_loops

# AVAILABLE (from turbines.compiled): the compiled kernels can run (numba is installed)
__all__ = ["AVAILABLE", "loads", "lumps", "points", "stations"]
#: the loop functions replaced by their compiled versions at the first use
_LOOPS = ("_rodrigues", "_ep_rotation", "_ep_rates", "_stations", "_loads", "_lump_points",
          "_lumps")


def _compile() -> None:
    compile_loops(globals(), _LOOPS)


def _rodrigues(t0, t1, t2, out):
    """Rotation matrix of the rotation vector (t0, t1, t2) [rad] into out (3, 3)."""
    a2 = t0 * t0 + t1 * t1 + t2 * t2
    if a2 < 1e-12:                                  # series: sin a / a, (1 - cos a) / a^2
        s = 1.0 - a2 / 6.0
        c = 0.5 - a2 / 24.0
    else:
        a = math.sqrt(a2)
        s = math.sin(a) / a
        c = (1.0 - math.cos(a)) / a2
    out[0, 0] = 1.0 - c * (t1 * t1 + t2 * t2)
    out[1, 1] = 1.0 - c * (t0 * t0 + t2 * t2)
    out[2, 2] = 1.0 - c * (t0 * t0 + t1 * t1)
    out[0, 1] = c * t0 * t1 - s * t2
    out[1, 0] = c * t0 * t1 + s * t2
    out[0, 2] = c * t0 * t2 + s * t1
    out[2, 0] = c * t0 * t2 - s * t1
    out[1, 2] = c * t1 * t2 - s * t0
    out[2, 1] = c * t1 * t2 + s * t0


def _ep_rotation(e0, e1, e2, e3, A):
    """Rotation matrix (3, 3) into A of Euler parameters (e0 the scalar part), as they are
    (not renormalised), as :func:`turbines.definition.frames.euler_parameter_frames`."""
    A[0, 0] = e0 * e0 + e1 * e1 - e2 * e2 - e3 * e3
    A[0, 1] = 2.0 * (e1 * e2 - e0 * e3)
    A[0, 2] = 2.0 * (e1 * e3 + e0 * e2)
    A[1, 0] = 2.0 * (e1 * e2 + e0 * e3)
    A[1, 1] = e0 * e0 - e1 * e1 + e2 * e2 - e3 * e3
    A[1, 2] = 2.0 * (e2 * e3 - e0 * e1)
    A[2, 0] = 2.0 * (e1 * e3 - e0 * e2)
    A[2, 1] = 2.0 * (e2 * e3 + e0 * e1)
    A[2, 2] = e0 * e0 - e1 * e1 - e2 * e2 + e3 * e3


def _ep_rates(e0, e1, e2, e3, d, b, out):
    """G d[b, 3:7] into out (3,): the global angular velocity (d the parameters' rates) or
    acceleration (d their second rates; G_t ep_t vanishes) of Euler parameters e, with
    G = 2 [[-e1, e0, -e3, e2], [-e2, e3, e0, -e1], [-e3, -e2, e1, e0]]."""
    d0, d1, d2, d3 = d[b, 3], d[b, 4], d[b, 5], d[b, 6]
    out[0] = 2.0 * (-e1 * d0 + e0 * d1 - e3 * d2 + e2 * d3)
    out[1] = 2.0 * (-e2 * d0 + e3 * d1 + e0 * d2 - e1 * d3)
    out[2] = 2.0 * (-e3 * d0 - e2 * d1 + e1 * d2 + e0 * d3)


def _stations(c, cd, cdd, q0, qd0, qdd0, lead, point, U, Rs, frames, identity, H, Wt,
              fs_end, has_fs, pos, rot, vel, angvel, A_out, arm_out):
    """Stations of B blades (see the module docstring). c, cd, cdd (B, 7): frame coordinates
    (position, Euler parameters) and derivatives; q0, qd0, qdd0 (B, nm); point (n, 3);
    U, Rs (3 n, nm); frames (n, 3, 3); H (E, nm^2), Wt (3 n, E) the foreshortening (has_fs),
    fs_end (n,) the number of leading columns of station s's rows of Wt that hold its
    non-zeros (the elements inboard of it).
    Fills pos, rot, vel, angvel (B, n, ...), A_out (B, 3, 3) and arm_out (B, n, 3)."""
    nb, nm = q0.shape[0], q0.shape[1]
    n = point.shape[0]
    ne = H.shape[0]
    A = np.empty((3, 3))
    T = np.empty((3, 3))
    Ra = np.empty((3, 3))
    q = np.empty(nm)
    qd = np.empty(nm)
    ce = np.empty(ne)
    cde = np.empty(ne)
    for b in range(nb):
        e0, e1, e2, e3 = c[b, 3], c[b, 4], c[b, 5], c[b, 6]
        _ep_rotation(e0, e1, e2, e3, A)
        w = np.empty(3)
        al = np.empty(3)
        _ep_rates(e0, e1, e2, e3, cd, b, w)
        _ep_rates(e0, e1, e2, e3, cdd, b, al)
        r = np.empty(3)
        v = np.empty(3)
        for i in range(3):
            r[i] = c[b, i] + cd[b, i] * lead + 0.5 * cdd[b, i] * lead * lead
            v[i] = cd[b, i] + cdd[b, i] * lead
        _rodrigues(w[0] * lead + 0.5 * al[0] * lead * lead,
                   w[1] * lead + 0.5 * al[1] * lead * lead,
                   w[2] * lead + 0.5 * al[2] * lead * lead, T)
        for i in range(3):
            for k in range(3):
                A_out[b, i, k] = T[i, 0] * A[0, k] + T[i, 1] * A[1, k] + T[i, 2] * A[2, k]
            w[i] += al[i] * lead
        for m in range(nm):
            q[m] = q0[b, m] + lead * qd0[b, m] + 0.5 * lead * lead * qdd0[b, m]
            qd[m] = qd0[b, m] + lead * qdd0[b, m]
        if has_fs:                 # element shortenings q^T H_e q and their rates 2 q^T H_e qd
            for e in range(ne):
                s1 = 0.0
                s2 = 0.0
                for m1 in range(nm):
                    for m2 in range(nm):
                        h = H[e, m1 * nm + m2]
                        s1 += h * q[m1] * q[m2]
                        s2 += h * q[m1] * qd[m2]
                ce[e] = s1
                cde[e] = 2.0 * s2
        for s in range(n):
            loc = np.empty(3)
            relv = np.empty(3)
            th = np.empty(3)
            thd = np.empty(3)
            for k in range(3):
                row = 3 * s + k
                x = point[s, k]
                y = 0.0
                t = 0.0
                td = 0.0
                for m in range(nm):
                    x += U[row, m] * q[m]
                    y += U[row, m] * qd[m]
                    t += Rs[row, m] * q[m]
                    td += Rs[row, m] * qd[m]
                if has_fs:
                    for e in range(fs_end[s]):     # the elements inboard of the station
                        x += Wt[k * n + s, e] * ce[e]
                        y += Wt[k * n + s, e] * cde[e]
                loc[k], relv[k], th[k], thd[k] = x, y, t, td
            _rodrigues(th[0], th[1], th[2], Ra)
            for i in range(3):
                ai = A_out[b, i, 0] * loc[0] + A_out[b, i, 1] * loc[1] + A_out[b, i, 2] * loc[2]
                arm_out[b, s, i] = ai
                pos[b, s, i] = r[i] + ai
            a0, a1, a2 = arm_out[b, s, 0], arm_out[b, s, 1], arm_out[b, s, 2]
            cx = (w[1] * a2 - w[2] * a1, w[2] * a0 - w[0] * a2, w[0] * a1 - w[1] * a0)
            for i in range(3):
                vi = 0.0
                wi = 0.0
                for k in range(3):
                    vi += A_out[b, i, k] * relv[k]
                    wi += A_out[b, i, k] * thd[k]
                vel[b, s, i] = v[i] + cx[i] + vi
                angvel[b, s, i] = w[i] + wi
            for i in range(3):          # A R(theta) frames[s]
                for k in range(3):
                    acc = 0.0
                    for j in range(3):
                        ar = (A_out[b, i, 0] * Ra[0, j] + A_out[b, i, 1] * Ra[1, j]
                              + A_out[b, i, 2] * Ra[2, j])
                        acc += ar * (frames[s, j, k] if not identity else (1.0 if j == k
                                                                           else 0.0))
                    rot[b, s, i, k] = acc


def stations(c, cd, cdd, q, qd, qdd, lead, point, U, Rs, frames, identity, H, Wt, fs_end,
             has_fs):
    """:func:`_stations` with its output arrays allocated: (pos, rot, vel, angvel, A, arm)."""
    nb, n = q.shape[0], point.shape[0]
    pos = np.empty((nb, n, 3))
    rot = np.empty((nb, n, 3, 3))
    vel = np.empty((nb, n, 3))
    angvel = np.empty((nb, n, 3))
    A = np.empty((nb, 3, 3))
    arm = np.empty((nb, n, 3))
    _compile()
    _stations(c, cd, cdd, q, qd, qdd, float(lead), point, U, Rs, frames, bool(identity), H, Wt,
              fs_end, bool(has_fs), pos, rot, vel, angvel, A, arm)
    return pos, rot, vel, angvel, A, arm


def _loads(force, moment, A, arm, U, Rs, total_f, total_m, gen):
    """Resultant force, moment about the frame origin (global) and generalised modal forces of
    station forces and moments (B, n, 3), global: gen = U^T A^T f + Rs^T A^T m per station."""
    nb, n, nm = force.shape[0], force.shape[1], U.shape[1]
    for b in range(nb):
        for i in range(3):
            total_f[b, i] = 0.0
            total_m[b, i] = 0.0
        for m in range(nm):
            gen[b, m] = 0.0
        for s in range(n):
            f0, f1, f2 = force[b, s, 0], force[b, s, 1], force[b, s, 2]
            m0, m1, m2 = moment[b, s, 0], moment[b, s, 1], moment[b, s, 2]
            a0, a1, a2 = arm[b, s, 0], arm[b, s, 1], arm[b, s, 2]
            total_f[b, 0] += f0
            total_f[b, 1] += f1
            total_f[b, 2] += f2
            total_m[b, 0] += a1 * f2 - a2 * f1 + m0
            total_m[b, 1] += a2 * f0 - a0 * f2 + m1
            total_m[b, 2] += a0 * f1 - a1 * f0 + m2
            for k in range(3):           # body axes: (A^T f)_k, (A^T m)_k
                fk = A[b, 0, k] * f0 + A[b, 1, k] * f1 + A[b, 2, k] * f2
                mk = A[b, 0, k] * m0 + A[b, 1, k] * m1 + A[b, 2, k] * m2
                row = 3 * s + k
                for m in range(nm):
                    gen[b, m] += U[row, m] * fk + Rs[row, m] * mk


def loads(force, moment, A, arm, U, Rs):
    """:func:`_loads` with its outputs allocated: (total_f (B, 3), total_m (B, 3), gen (B, nm))."""
    _compile()
    nb = force.shape[0]
    total_f = np.empty((nb, 3))
    total_m = np.empty((nb, 3))
    gen = np.empty((nb, U.shape[1]))
    _loads(np.ascontiguousarray(force, float), np.ascontiguousarray(moment, float), A, arm, U,
           Rs, total_f, total_m, gen)
    return total_f, total_m, gen


def _lump_points(r, A, w, a0, al, q, qd, qdd, local, S, pos, acc):
    """Positions and accelerations (k, 3), global, of body points ``local`` (k, 3) moving
    with modal shapes S (3 k, nm) on a frame at r with rotation A, angular velocity w and
    acceleration al, origin acceleration a0: arm = A (local + S q),
    acc = a0 + al x arm + w x (w x arm + 2 A S qd) + A S qdd."""
    k, nm = local.shape[0], q.shape[0]
    lo, lv, la = np.empty(3), np.empty(3), np.empty(3)      # body-axes point and its rates
    for p in range(k):
        for i in range(3):
            x, v, a = local[p, i], 0.0, 0.0
            row = 3 * p + i
            for m in range(nm):
                x += S[row, m] * q[m]
                v += S[row, m] * qd[m]
                a += S[row, m] * qdd[m]
            lo[i], lv[i], la[i] = x, v, a
        r0 = A[0, 0] * lo[0] + A[0, 1] * lo[1] + A[0, 2] * lo[2]
        r1 = A[1, 0] * lo[0] + A[1, 1] * lo[1] + A[1, 2] * lo[2]
        r2 = A[2, 0] * lo[0] + A[2, 1] * lo[1] + A[2, 2] * lo[2]
        v0 = A[0, 0] * lv[0] + A[0, 1] * lv[1] + A[0, 2] * lv[2]
        v1 = A[1, 0] * lv[0] + A[1, 1] * lv[1] + A[1, 2] * lv[2]
        v2 = A[2, 0] * lv[0] + A[2, 1] * lv[1] + A[2, 2] * lv[2]
        i0 = w[1] * r2 - w[2] * r1 + 2.0 * v0
        i1 = w[2] * r0 - w[0] * r2 + 2.0 * v1
        i2 = w[0] * r1 - w[1] * r0 + 2.0 * v2
        pos[p, 0], pos[p, 1], pos[p, 2] = r[0] + r0, r[1] + r1, r[2] + r2
        acc[p, 0] = (a0[0] + al[1] * r2 - al[2] * r1 + w[1] * i2 - w[2] * i1
                     + A[0, 0] * la[0] + A[0, 1] * la[1] + A[0, 2] * la[2])
        acc[p, 1] = (a0[1] + al[2] * r0 - al[0] * r2 + w[2] * i0 - w[0] * i2
                     + A[1, 0] * la[0] + A[1, 1] * la[1] + A[1, 2] * la[2])
        acc[p, 2] = (a0[2] + al[0] * r1 - al[1] * r0 + w[0] * i1 - w[1] * i0
                     + A[2, 0] * la[0] + A[2, 1] * la[1] + A[2, 2] * la[2])


def _lumps(c, cd, cdd, q, qd, qdd, local, S, pos, acc):
    """:func:`_lump_points` of B blades (pos, acc (B, k, 3)) whose frames are Euler-parameter
    coordinates c, cd, cdd (B, 7): A, omega, alpha as
    :func:`turbines.definition.frames.euler_parameter_frames`."""
    A = np.empty((3, 3))
    w, al = np.empty(3), np.empty(3)
    for b in range(q.shape[0]):
        e0, e1, e2, e3 = c[b, 3], c[b, 4], c[b, 5], c[b, 6]
        _ep_rotation(e0, e1, e2, e3, A)
        _ep_rates(e0, e1, e2, e3, cd, b, w)
        _ep_rates(e0, e1, e2, e3, cdd, b, al)
        _lump_points(c[b, :3], A, w, cdd[b, :3], al, q[b], qd[b], qdd[b], local, S, pos[b],
                     acc[b])


def lumps(c, cd, cdd, q, qd, qdd, local, S):
    """:func:`_lumps` with its outputs allocated: (positions, accelerations) (B, k, 3)."""
    _compile()
    nb, k = q.shape[0], local.shape[0]
    pos = np.empty((nb, k, 3))
    acc = np.empty((nb, k, 3))
    _lumps(c, cd, cdd, np.ascontiguousarray(q, float), np.ascontiguousarray(qd, float),
           np.ascontiguousarray(qdd, float), local, S, pos, acc)
    return pos, acc


def points(r, A, w, a0, al, q, qd, qdd, local, S):
    """:func:`_lump_points` of one body with its outputs allocated: (positions,
    accelerations) (k, 3)."""
    _compile()
    k = local.shape[0]
    pos, acc = np.empty((k, 3)), np.empty((k, 3))
    c = [np.ascontiguousarray(x, float) for x in (r, A, w, a0, al, q, qd, qdd)]
    _lump_points(*c, local, S, pos, acc)
    return pos, acc
