"""Compiled station kernel of the time-domain BEM (:class:`aero.coupling.UnsteadyBEM`).

One call per step evaluates, for every blade and station, the relative inflow, angle of
attack, polar lookup, section forces and the induction update (quasi-steady or Oye), in a
single loop with no temporary arrays: the same equations as the numpy code of
:mod:`aero.coupling` and :mod:`aero.bem` (Ning's k, Prandtl's tip and hub loss, Buhl's
high-induction branch), which stays the reference and the fallback. The kernel covers the
default physics (no unsteady section model, no Oye dynamic stall, no skewed-wake correction,
Buhl's correction); other options run the numpy code.

numba is an optional extra (``pip install flexrotor[fast]``); without it :data:`AVAILABLE` is
False and the numpy code runs. tests/test_kernels.py checks the kernel against the numpy code
to 1e-10.
"""
from __future__ import annotations

import math

import numpy as np

from turbines.compiled import AVAILABLE, compile_loops

# AVAILABLE (from turbines.compiled): the compiled kernels can run (numba is installed)
__all__ = ["AVAILABLE", "bem_step"]
#: the loop functions replaced by their compiled versions at the first use
_LOOPS = ("_buhl", "_bem_step")


def _compile() -> None:
    compile_loops(globals(), _LOOPS)


def _buhl(k, F):
    if k <= 2.0 / 3.0:
        return k / (1.0 + k)
    two_fk = 2.0 * F * k
    g1 = two_fk - (10.0 / 9.0 - F)
    g2 = max(two_fk - F * (4.0 / 3.0 - F), 0.0)
    g3 = two_fk - (25.0 / 9.0 - 2.0 * F)
    root = math.sqrt(g2)
    if abs(g3) < 1e-6:
        return 1.0 - 0.5 / max(root, 1e-150)
    return (g1 - root) / g3


def _bem_step(wind, position, rotation, velocity, hub, axis, W, W_int, W_qs_old, polar, a0,
              da, chord, width, rho, blades, R, R_hub, flags, dt, relax_s, v0, oye,
              force, moment, flow):
    """One step for arrays (B, n, ...); updates W, W_int, W_qs_old in place (dt > 0), fills
    force, moment (B, n, 3) and flow (B, n, 7): alpha, Vx, Vy, speed, Np, Tp, phi.
    flags: tip loss, hub loss, wake rotation, tangential loss, drag in induction."""
    nb, n = position.shape[0], position.shape[1]
    ng = polar.shape[2]
    tip, hubl, wake, tang, drag = flags[0], flags[1], flags[2], flags[3], flags[4]
    W_qs = np.empty((nb, n, 2))
    radius = np.empty((nb, n))
    a_sum = 0.0
    for b in range(nb):
        for j in range(n):
            pr0 = position[b, j, 0] - hub[0]
            pr1 = position[b, j, 1] - hub[1]
            pr2 = position[b, j, 2] - hub[2]
            d = pr0 * axis[0] + pr1 * axis[1] + pr2 * axis[2]
            pp0, pp1, pp2 = pr0 - d * axis[0], pr1 - d * axis[1], pr2 - d * axis[2]
            r = math.sqrt(pp0 * pp0 + pp1 * pp1 + pp2 * pp2)
            radius[b, j] = r
            xc0, xc1, xc2 = rotation[b, j, 0, 0], rotation[b, j, 1, 0], rotation[b, j, 2, 0]
            yc0, yc1, yc2 = rotation[b, j, 0, 1], rotation[b, j, 1, 1], rotation[b, j, 2, 1]
            es0, es1, es2 = rotation[b, j, 0, 2], rotation[b, j, 1, 2], rotation[b, j, 2, 2]
            m0 = axis[1] * pp2 - axis[2] * pp1
            m1 = axis[2] * pp0 - axis[0] * pp2
            m2 = axis[0] * pp1 - axis[1] * pp0
            me = m0 * es0 + m1 * es1 + m2 * es2
            t0, t1, t2 = m0 - me * es0, m1 - me * es1, m2 - me * es2
            nt = max(math.sqrt(t0 * t0 + t1 * t1 + t2 * t2), 1e-12)
            t0, t1, t2 = t0 / nt, t1 / nt, t2 / nt
            n0 = es1 * t2 - es2 * t1
            n1 = es2 * t0 - es0 * t2
            n2 = es0 * t1 - es1 * t0
            v0r = wind[b, j, 0] - velocity[b, j, 0]
            v1r = wind[b, j, 1] - velocity[b, j, 1]
            v2r = wind[b, j, 2] - velocity[b, j, 2]
            Vx = v0r * n0 + v1r * n1 + v2r * n2
            Vy = -(v0r * t0 + v1r * t1 + v2r * t2)
            un = Vx - W[b, j, 0]
            ut = Vy + W[b, j, 1]
            ux = un * (n0 * xc0 + n1 * xc1 + n2 * xc2) - ut * (t0 * xc0 + t1 * xc1 + t2 * xc2)
            uy = un * (n0 * yc0 + n1 * yc1 + n2 * yc2) - ut * (t0 * yc0 + t1 * yc1 + t2 * yc2)
            alpha = math.atan2(uy, -ux)
            speed = math.hypot(un, ut)
            # polar lookup on the uniform angle grid (aero.polars.StationPolars.__call__)
            wrapped = (alpha + math.pi) % (2.0 * math.pi) - math.pi
            x = (wrapped - a0) / da
            i = min(max(int(math.floor(x)), 0), ng - 2)
            w = x - i
            cl = polar[j, 0, i] + (polar[j, 0, i + 1] - polar[j, 0, i]) * w
            cd = polar[j, 1, i] + (polar[j, 1, i + 1] - polar[j, 1, i]) * w
            cm = polar[j, 2, i] + (polar[j, 2, i + 1] - polar[j, 2, i]) * w
            q = 0.5 * rho * chord[j] * speed
            Np = q * (cl * ut + cd * un)
            Tp = q * (cl * un - cd * ut)
            fn, ft = Np * width[j], Tp * width[j]
            force[b, j, 0] = fn * n0 + ft * t0
            force[b, j, 1] = fn * n1 + ft * t1
            force[b, j, 2] = fn * n2 + ft * t2
            mz = q * speed * chord[j] * cm * width[j]
            moment[b, j, 0], moment[b, j, 1], moment[b, j, 2] = mz * es0, mz * es1, mz * es2
            phi = math.atan2(un, ut)
            flow[b, j, 0], flow[b, j, 1], flow[b, j, 2] = alpha, Vx, Vy
            flow[b, j, 3], flow[b, j, 4], flow[b, j, 5], flow[b, j, 6] = speed, Np, Tp, phi
            # quasi-steady induction target (UnsteadyBEM._target, aero.bem.momentum_factors)
            sigma = (blades / (2.0 * math.pi)) * chord[j] / max(r, 1e-6)
            s, c = math.sin(phi), math.cos(phi)
            cdi = cd if drag else 0.0
            cn = cl * c + cdi * s
            ct = cl * s - cdi * c
            sa = max(abs(s), 1e-9)
            F = 1.0
            if tip:
                f = blades / 2.0 * (R - r) / (r * sa)
                F = F * (2.0 / math.pi) * math.acos(math.exp(-max(f, 0.0)))
            if hubl:
                f = blades / 2.0 * (r - R_hub) / (R_hub * sa)
                F = F * (2.0 / math.pi) * math.acos(math.exp(-max(f, 0.0)))
            F = max(F, 1e-6)
            ss = 1e-6 if abs(s) < 1e-6 else s
            k = sigma * cn / (4.0 * F * ss * ss)
            kp = sigma * ct / (4.0 * (F if tang else 1.0) * ss * c) if wake else 0.0
            a = _buhl(k, F) if phi > 0 else 0.0
            ap = kp / (1.0 - kp) if abs(1.0 - kp) > 1e-6 else 0.0
            a = min(max(a if a == a else 0.0, -0.5), 1.5)
            ap = min(max(ap if ap == ap else 0.0, -0.5), 0.5)
            if not abs(Vy) >= 0.01 * abs(Vx):          # not turning: no induction
                a, ap = 0.0, 0.0
            W_qs[b, j, 0] = a * Vx
            W_qs[b, j, 1] = ap * Vy
            a_sum += W[b, j, 0] / max(Vx, 1e-3)
    if dt == 0.0:
        W_qs_old[:] = W_qs
        return
    if not oye:
        g = 1.0 - math.exp(-dt / relax_s)
        for b in range(nb):
            for j in range(n):
                for m in range(2):
                    W[b, j, m] += (W_qs[b, j, m] - W[b, j, m]) * g
    else:
        V0 = max(v0, 0.5)
        a_mean = min(max(a_sum / (nb * n), 0.0), 0.5)
        tau1 = 1.1 / (1.0 - 1.3 * a_mean) * R / V0
        e1 = math.exp(-dt / tau1)
        for b in range(nb):
            for j in range(n):
                rr = radius[b, j] / R
                e2 = math.exp(-dt / ((0.39 - 0.26 * rr * rr) * tau1))
                for m in range(2):
                    rhs = W_qs[b, j, m] + (0.6 * tau1 / dt) * (W_qs[b, j, m] - W_qs_old[b, j, m])
                    W_int[b, j, m] = rhs + (W_int[b, j, m] - rhs) * e1
                    W[b, j, m] = W_int[b, j, m] + (W[b, j, m] - W_int[b, j, m]) * e2
    W_qs_old[:] = W_qs


def bem_step(wind, position, rotation, velocity, hub, axis, W, W_int, W_qs_old, polar, a0, da,
             chord, width, rho, blades, R, R_hub, flags, dt, relax_s, v0, oye):
    """:func:`_bem_step` with its output arrays allocated: (force, moment, flow)."""
    shape = position.shape[:2]
    force = np.empty((*shape, 3))
    moment = np.empty((*shape, 3))
    flow = np.empty((*shape, 7))
    _compile()
    _bem_step(np.ascontiguousarray(wind, float), np.ascontiguousarray(position, float),
              np.ascontiguousarray(rotation, float), np.ascontiguousarray(velocity, float),
              np.asarray(hub, float), np.asarray(axis, float), W, W_int, W_qs_old, polar,
              float(a0), float(da), chord, width, float(rho), float(blades), float(R),
              float(R_hub), flags, float(dt), float(relax_s), float(v0), bool(oye),
              force, moment, flow)
    return force, moment, flow
