"""Unsteady section aerodynamics: circulatory lag (Wagner), apparent mass and dynamic stall.

Pure numpy, vectorised over any array of sections (blades x stations). The model is the
section theory of the bending-torsion flutter study (seed 004, section 4, equations 3-5:
Theodorsen's split into apparent-mass and circulatory parts) written in the time domain and
extended to large angles, reversed flow and stall:

Section axes (the load-station frames of both turbines): ``x_c`` along the chord towards the
leading edge, ``y_c`` the normal on the side of positive-angle lift, ``z_c = x_c x y_c`` (a
rotation about +z_c is nose up). Everything is evaluated from the motion of the quarter-chord
point (where the structural load markers sit) and the section's angular velocity, so the
elastic axis never enters the aerodynamics.

* Three-quarter-chord angle of attack: the air velocity relative to the 3/4-chord point,
  ``u_34 = u_qc + (c/2) omega x x_c``, gives ``alpha_34`` (pitch rate and plunge velocity
  included; in a VAWT the rotor's own rotation about the span gives the flow-curvature
  ("virtual camber") change of angle).
* Circulatory lag (attached flow): the effective angle ``alpha_E = alpha_34 - sum x_i`` with
  deficit states ``dx_i/dt = -b_i (U/b) x_i + A_i d(alpha_34)/dt``, so that a step in
  ``alpha_34`` gives ``alpha_E`` along Wagner's function ``phi(s) = 1 - sum A_i exp(-b_i s)``,
  ``s = U t / b`` (b the half chord). :data:`WAGNER_FIT` is a three-term fit of the exact
  Theodorsen function C(k) (within 0.8 % in magnitude and 0.6 deg in phase for reduced
  frequencies 0.01 to 1; R. T. Jones' two-term values are 2.1 % out at k = 1). The deficit
  form takes the angle increments wrapped to (-pi, pi], so a section passing through reversed
  flow (alpha through 180 deg) sees no jump of 2 pi. The lift, drag and moment coefficients are
  the static polar's at ``alpha_E``; the lift stays perpendicular to the quarter-chord flow and
  the lag tilts it, ``cd += (alpha_34 - alpha_E) cl`` (zero in steady flow).
* Apparent mass (seed 004, eq. 4, l1 and m1): ``l1 = rho pi b^2 dw_mid/dt`` along ``y_c`` at
  mid-chord, with ``w_mid`` the normal component of the air velocity relative to the mid-chord
  point in the section axes (its body-frame rate is ``h'' + U alpha' - a b alpha''`` of the
  linear theory); the couple about mid-chord ``-rho pi b^3 (U alpha'/2 + b alpha''/8)`` with
  ``U`` the chordwise flow speed. The rates are backward differences between calls (the added
  mass of air is 1-3 % of a blade section's mass, so the explicit, half-step-lagged force is
  stable).
* Dynamic stall (``"dynamic-stall"``): the attached-flow part above plus the separation
  dynamics of Hansen, Gaunaa & Madsen (Risoe-R-1354, 2004), a Beddoes-Leishman variant without
  leading-edge vortex lift: ``alpha_F`` lags ``alpha_E`` with ``tau_p b / U`` (pressure lag),
  the separation point ``f`` lags ``f_st(alpha_F)`` with ``tau_f b / U``, and
  ``cl = f cl_inv(alpha_E) + (1 - f) cl_fs(alpha_E)`` (static tables of
  :func:`aero.polars.stall_grid`: beyond +-45 deg of the zero-lift angle, and so through
  reversed flow, f = 0 and cl is the static polar's at the lagged angle). The moment stays
  static at ``alpha_E`` (no vortex passage).

Units SI: velocities [m/s], angles [rad], chord [m], forces per length [N/m], moments per
length [N m/m].
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from turbines.registry import Registry

#: unsteady section models (the run configuration's ``aero.unsteady``)
UNSTEADY_MODELS = Registry("unsteady aerodynamics model")
UNSTEADY_MODELS.register("none", doc="quasi-steady: static polar at the quarter-chord angle")
UNSTEADY_MODELS.register("attached", doc="Wagner lag at the 3/4-chord angle, apparent mass")
UNSTEADY_MODELS.register("dynamic-stall",
                         doc="attached + Hansen-Gaunaa-Madsen separation dynamics")


@dataclass(frozen=True)
class IndicialFit:
    """Wagner-function approximation ``phi(s) = 1 - sum A_i exp(-b_i s)`` (s in half chords)
    and the dynamic-stall time constants ``tau_p`` (pressure lag) and ``tau_f`` (separation
    point), in half-chord times b / U."""

    A: tuple[float, ...]
    b: tuple[float, ...]
    tau_p: float = 1.5
    tau_f: float = 6.0


#: three-term fit of Theodorsen's C(k) over k = 0.005-2 (A sum 1/2: phi(0) = 1/2 exactly)
WAGNER_FIT = IndicialFit(A=(0.1092, 0.2364, 0.1544), b=(0.03227, 0.1696, 0.4777))
#: R. T. Jones' classical two-term approximation (for comparison)
JONES_FIT = IndicialFit(A=(0.165, 0.335), b=(0.0455, 0.3))


def _wrap(x):
    return (x + np.pi) % (2 * np.pi) - np.pi


def _lag_factors(rate, dt):
    """exp(-rate dt) and (1 - exp(-rate dt)) / (rate dt): the exact update of a first-order
    lag over a step with an input that changes linearly (the second factor -> 1 as rate -> 0)."""
    x = rate * dt
    e = np.exp(-x)
    g = np.where(x > 1e-8, (1 - e) / np.where(x > 1e-8, x, 1.0), 1 - 0.5 * x)
    return e, g


@dataclass
class SectionFlow:
    """Diagnostics of the last :meth:`UnsteadySections.loads` call, arrays of the section
    shape: quarter- and three-quarter-chord angles, effective angle, separation point, lift,
    drag and moment coefficients (circulatory), relative speed [m/s], apparent-mass lift per
    length [N/m] and couple about mid-chord [N m/m]."""

    alpha_qc: np.ndarray
    alpha_34: np.ndarray
    alpha_E: np.ndarray
    f: np.ndarray | None
    cl: np.ndarray
    cd: np.ndarray
    cm: np.ndarray
    speed: np.ndarray
    lift_am: np.ndarray
    moment_am: np.ndarray


class UnsteadySections:
    """States and loads of many sections (module docstring).

    Parameters
    ----------
    model : {'attached', 'dynamic-stall'}
    chord : array [m]
        Chord of each section (any shape S; the inputs of :meth:`loads` have shape S (+ (3,)).
    polars : callable
        ``polars(alpha, reynolds) -> array (S, rows)``: the static cl, cd, cm, and for
        'dynamic-stall' also f_st, cl_inv, cl_fs (:func:`aero.polars.stall_grid`), called
        as ``polars(alpha, reynolds, alpha_f) -> (rows, f_st at alpha_f)``: the ``rows``
        method of :meth:`aero.polars.ReynoldsPolars.with_stall` or
        :meth:`aero.polars.StationPolars.with_stall`.
    air_density : float [kg/m^3]
    fit : IndicialFit
    apparent_mass : bool
        Include the apparent-mass lift and couple.
    """

    def __init__(self, model: str, chord, polars, air_density: float = 1.225,
                 fit: IndicialFit = WAGNER_FIT, apparent_mass: bool = True):
        UNSTEADY_MODELS.get(model)
        if model == "none":
            raise ValueError("UnsteadySections models 'attached' or 'dynamic-stall'; 'none' is "
                             "the couplings' quasi-steady path")
        self.model, self.polars, self.stall = model, polars, model == "dynamic-stall"
        self.chord = np.asarray(chord, float)
        self.rho, self.fit, self.apparent_mass = float(air_density), fit, apparent_mass
        self._A = np.asarray(fit.A, float).reshape((-1,) + (1,) * self.chord.ndim)
        self._b = np.asarray(fit.b, float).reshape(self._A.shape)
        self._state = None
        self.flow: SectionFlow | None = None

    # ------------------------------------------------------------------ state handling
    def save_state(self):
        """A copy of the aerodynamic states (with the structure's, before a rerun)."""
        return None if self._state is None else {k: (v.copy() if isinstance(v, np.ndarray)
                                                     else v) for k, v in self._state.items()}

    def restore_state(self, saved) -> None:
        self._state = None if saved is None else {k: (v.copy() if isinstance(v, np.ndarray)
                                                      else v) for k, v in saved.items()}

    # ------------------------------------------------------------------ loads
    def loads(self, t: float, u_qc, frames, omega, reynolds=None):
        """Force and moment per unit span at the quarter chord, in the frame of the inputs.

        ``u_qc`` (S, 3) [m/s] air velocity relative to the quarter-chord point, in the section
        plane (normal to ``z_c``); ``frames`` (S, 3, 3) columns x_c, y_c, z_c; ``omega`` (S, 3)
        [rad/s] the section's angular velocity; ``reynolds`` (S) for the polars (or None).
        States advance from the previous call's time to ``t`` [s]; a call at the same time
        re-evaluates without advancing, an earlier time restarts from the static state.
        Returns force (S, 3) [N/m] and moment (S, 3) [N m/m].
        """
        c = self.chord
        b = 0.5 * c
        x_c, y_c, z_c = frames[..., :, 0], frames[..., :, 1], frames[..., :, 2]
        ux, uy = (u_qc * x_c).sum(-1), (u_qc * y_c).sum(-1)
        # the section's rotation moves a point a distance d behind the quarter chord (towards
        # the trailing edge) by d omega x (-x_c), whose normal component is -d omega_z:
        # the air relative to it gains +d omega_z along y_c, nothing along x_c
        pitch_rate = (omega * z_c).sum(-1)
        alpha_qc = np.arctan2(uy, -ux)
        alpha_34 = np.arctan2(uy + 0.5 * c * pitch_rate, -ux)
        speed = np.sqrt(ux * ux + uy * uy)
        w_mid = uy + 0.25 * c * pitch_rate
        st = self._advance(t, alpha_34, speed, w_mid, pitch_rate, b, reynolds)
        alpha_E = st["alpha_E"]
        if self.stall:
            rows, f_st_F = self.polars(alpha_E, reynolds, st["alpha_F"])
            f = st["f"] if st["new"] else f_st_F + (st["f"] - f_st_F) * st["e_f"]
            st["f"] = f
            cl = f * rows[..., 4] + (1 - f) * rows[..., 5]
        else:
            rows = self.polars(alpha_E, reynolds)
            cl = rows[..., 0]
        cd, cm = rows[..., 1] + _wrap(alpha_34 - alpha_E) * cl, rows[..., 2]
        # lift along e_d x z_c, drag along e_d = u / W: in section axes (x_c, y_c)
        qw = 0.5 * self.rho * speed * c                 # q c / W
        fx = qw * (cl * uy + cd * ux)
        fy = qw * (cd * uy - cl * ux)
        moment = qw * speed * c * cm
        lift_am = moment_am = np.zeros_like(speed)
        if self.apparent_mass:
            lift_am = np.pi * self.rho * b**2 * st["w_rate"]
            # the chordwise flow speed at mid-chord is -ux (rotation adds nothing along x_c)
            moment_am = -np.pi * self.rho * b**3 * (-0.5 * ux * pitch_rate
                                                    + 0.125 * b * st["pitch_acc"])
            fy = fy + lift_am
            moment = moment - 0.25 * c * lift_am + moment_am   # l1 acts at mid-chord
        self.flow = SectionFlow(alpha_qc, alpha_34, alpha_E, st.get("f"), cl, cd, cm, speed,
                                lift_am, moment_am)
        return fx[..., None] * x_c + fy[..., None] * y_c, moment[..., None] * z_c

    def _advance(self, t, alpha_34, speed, w_mid, pitch_rate, b, reynolds):
        """The lag states at ``t``; the separation point's update needs f_st(alpha_F) and is
        finished in :meth:`loads` (``e_f``: its decay factor over the step)."""
        s = self._state
        if s is None or t < s["t"] - 1e-12:
            zero = np.zeros_like(alpha_34)
            s = {"t": float(t), "x": np.zeros((len(self.fit.A), *alpha_34.shape)),
                 "alpha_34": alpha_34, "alpha_E": alpha_34, "alpha_F": alpha_34, "d_F": zero,
                 "speed": speed, "w_mid": w_mid, "pitch_rate": pitch_rate, "w_rate": zero,
                 "pitch_acc": zero, "new": True}
            if self.stall:
                s["f"] = self.polars(alpha_34, reynolds)[..., 3]
            self._state = s
            return s
        dt = float(t) - s["t"]
        if dt <= 0.0:                     # the same time again: no advance
            s["new"] = True               # (f is already the value at t)
            return s
        U = np.maximum(0.5 * (speed + s["speed"]), 1e-6)
        d_alpha = _wrap(alpha_34 - s["alpha_34"])
        e, g = _lag_factors(self._b * U / b, dt)
        x = s["x"] * e + self._A * d_alpha * g
        alpha_E = _wrap(alpha_34 - x.sum(0))
        new = {"t": float(t), "x": x, "alpha_34": alpha_34, "alpha_E": alpha_E,
               "speed": speed, "w_mid": w_mid, "pitch_rate": pitch_rate,
               "w_rate": (w_mid - s["w_mid"]) / dt,
               "pitch_acc": (pitch_rate - s["pitch_rate"]) / dt, "d_F": s["d_F"],
               "alpha_F": alpha_E, "new": False}
        if self.stall:
            e_p, g_p = _lag_factors(U / (self.fit.tau_p * b), dt)
            d_F = s["d_F"] * e_p + _wrap(alpha_E - s["alpha_E"]) * g_p
            new["d_F"], new["alpha_F"] = d_F, _wrap(alpha_E - d_F)
            new["f"], new["e_f"] = s["f"], np.exp(-dt * U / (self.fit.tau_f * b))
        self._state = new
        return new


def fit_transfer(k, fit: IndicialFit = WAGNER_FIT):
    """The C(k) of the indicial approximation ``fit``: 1 - sum A_i i k / (i k + b_i)."""
    k = np.asarray(k, float)[..., None]
    A, bb = np.asarray(fit.A), np.asarray(fit.b)
    return 1 - (A * 1j * k / (1j * k + bb)).sum(-1)


# ---------------------------------------------------------------------- typical section
def _thin_airfoil(alpha, reynolds=None):
    """Flat-plate polar of linear theory (rows cl = 2 pi alpha, cd = cm = 0)."""
    alpha = np.asarray(alpha, float)
    zero = np.zeros_like(alpha)
    return np.stack([2 * np.pi * alpha, zero, zero], -1)


def typical_section_response(speed, mu, a, x_alpha, r2, sigma, periods: float = 40.0,
                             steps_per_period: int = 160, alpha0: float = 0.01,
                             model: str = "attached", fit: IndicialFit = WAGNER_FIT):
    """Free responses of Theodorsen's plunge-pitch typical section at the speeds ``speed``
    U / (b w_a) (a number or an array: one independent section per speed, integrated together).

    Units: half chord b = 1, pitch frequency w_a = 1, section mass 1 (so rho = 1 / (pi mu)).
    The section (plunge h down, pitch alpha nose up about the elastic axis a b aft of
    mid-chord, centre of mass x_alpha b aft of it, r2 = I_a / (m b^2), plunge frequency sigma)
    carries the loads of :class:`UnsteadySections` (flat-plate polar) at its quarter chord,
    evaluated at mid-step (as the couplings do) and held over a Newmark step (average
    acceleration). Starts from pitch ``alpha0`` [rad] at rest; a response beyond 1 rad is
    frozen (diverged). Returns time (n,) and (h, alpha) (n, speeds, 2).
    """
    U = np.atleast_1d(np.asarray(speed, float))
    rho = 1.0 / (np.pi * mu)
    M = np.array([[1.0, x_alpha], [x_alpha, r2]])
    K = np.diag([sigma**2, r2])
    h = 2 * np.pi / steps_per_period
    n = int(round(periods * steps_per_period))
    aero = UnsteadySections(model, np.full(U.shape, 2.0), _thin_airfoil, air_density=rho,
                            fit=fit)
    arm = a + 0.5                                # quarter chord ahead of the elastic axis
    ez = np.broadcast_to([0.0, 0.0, 1.0], (*U.shape, 3))

    def load(t, q, v):
        ca, sa = np.cos(q[:, 1]), np.sin(q[:, 1])
        zero = np.zeros_like(ca)
        x_c = np.stack([ca, sa, zero], -1)
        y_c = np.stack([-sa, ca, zero], -1)
        frames = np.stack([x_c, y_c, ez], axis=-1)
        v_qc = np.stack([zero, -v[:, 0], zero], -1) + (arm * v[:, 1])[:, None] * y_c
        u = np.stack([-U, zero, zero], -1) - v_qc
        f, m = aero.loads(t, u, frames, np.stack([zero, zero, v[:, 1]], -1))
        return np.stack([-f[:, 1], m[:, 2] + arm * (x_c[:, 0] * f[:, 1] - x_c[:, 1] * f[:, 0])],
                        -1)

    q = np.zeros((len(U), 2))
    q[:, 1] = alpha0
    v = np.zeros_like(q)
    acc = np.linalg.solve(M, (load(0.0, q, v) - q @ K).T).T
    S_inv = np.linalg.inv(M + 0.25 * h * h * K)
    out = np.empty((n + 1, len(U), 2))
    out[0] = q
    live = np.ones(len(U), bool)
    for i in range(n):
        t = i * h
        qm = q + 0.5 * h * v + 0.125 * h * h * acc        # mid-step state
        F = load(t + 0.5 * h, qm, v + 0.5 * h * acc)
        acc_new = (F - (q + h * v + 0.25 * h * h * acc) @ K) @ S_inv.T
        q_new = q + h * v + 0.25 * h * h * (acc + acc_new)
        v_new = v + 0.5 * h * (acc + acc_new)
        live &= np.isfinite(q_new).all(1) & (np.abs(q_new[:, 1]) < 1.0)
        q = np.where(live[:, None], q_new, q)
        v = np.where(live[:, None], v_new, 0.0)
        acc = np.where(live[:, None], acc_new, 0.0)
        out[i + 1] = np.where(live[:, None], q, np.inf)
    return np.arange(n + 1) * h, out


def _growth(t, x):
    """Growth rate [1/time] and angular frequency of the oscillation x(t), from its peaks in
    the second half of the record; +inf for a response that diverged (beyond 1 rad), -inf
    for one that decayed to round-off."""
    if not np.isfinite(x[-1]):
        return np.inf, np.nan
    half = t >= 0.5 * t[-1]
    if np.abs(x[half]).max() < 1e-6 * np.abs(x).max():
        return -np.inf, np.nan               # decayed to round-off
    i = np.flatnonzero((x[1:-1] > x[:-2]) & (x[1:-1] >= x[2:]) & (x[1:-1] > 0)) + 1
    i = i[t[i] >= 0.5 * t[-1]]
    if len(i) < 3:
        return np.nan, np.nan
    slope = np.polyfit(t[i], np.log(x[i]), 1)[0]
    return float(slope), float(2 * np.pi / np.mean(np.diff(t[i])))


def typical_section_flutter(mu: float, a: float, x_alpha: float, r2: float, sigma: float,
                            speed_range=(0.2, 10.0), model: str = "attached",
                            tol: float = 1e-3, **response) -> tuple[float, float]:
    """Flutter onset of the plunge-pitch typical section, found in the time domain.

    Parameters
    ----------
    mu : float
        Mass ratio m / (pi rho b^2) [-].
    a : float
        Elastic-axis position aft of mid-chord [half chords].
    x_alpha : float
        Centre of mass aft of the elastic axis [half chords].
    r2 : float
        Squared radius of gyration about the elastic axis, I_a / (m b^2) [-].
    sigma : float
        Plunge-to-pitch frequency ratio w_h / w_a [-].
    speed_range : (float, float)
        Search interval of U / (b w_a): 24 speeds integrated together, then the bracket of the
        first sign change of the growth rate of :func:`typical_section_response` refined by
        8 speeds at a time to the relative width ``tol``.

    Returns
    -------
    (U_F / (b w_a), w_F / w_a) : the flutter speed and frequency (the frequency of the response
    at the last speed below onset). NaN when no onset lies in ``speed_range``.
    """
    def rates(speeds):
        t, q = typical_section_response(speeds, mu, a, x_alpha, r2, sigma, model=model,
                                        **response)
        return [_growth(t, q[:, j, 1]) for j in range(len(speeds))]

    speeds = np.linspace(*speed_range, 24)
    while True:
        g = rates(speeds)
        k = next((j for j in range(1, len(speeds)) if g[j - 1][0] < 0 <= g[j][0]), None)
        if k is None:
            return float("nan"), float("nan")
        lo, hi, w = speeds[k - 1], speeds[k], g[k - 1][1]
        if hi - lo <= tol * hi:
            return float(0.5 * (lo + hi)), float(w)
        speeds = np.linspace(lo, hi, 8)
