"""Time-domain aerodynamics at the blade load stations of a flexible HAWT (pure numpy).

Each step :meth:`UnsteadyBEM.loads` takes, for every blade and station, the deformed position,
the airfoil (c2) frame, and the structural velocity (global frame), and returns the aerodynamic
force and moment at the stations. The relative inflow is wind (with shear) minus structural
velocity plus the induced velocity; the angle of attack is taken in the deformed airfoil frame;
lift, drag and pitching moment come from the station polars.

Induction per blade and annulus: the quasi-steady target is the blade-element / momentum
relation of :mod:`aero.bem` (Ning's k, Prandtl losses, Buhl's correction) at the current inflow
angle, so that a steady state of the time-domain model satisfies exactly the steady BEM
equations. The induced velocity relaxes to that target quasi-steadily (``inflow='quasi-steady'``,
a short numerical time constant) or through Oye's dynamic-inflow filter (``inflow='oye'``):
W_int + tau1 dW_int/dt = W_qs + k tau1 dW_qs/dt, W + tau2 dW/dt = W_int, k = 0.6,
tau1 = 1.1 / (1 - 1.3 min(a, 0.5)) R / V0, tau2 = (0.39 - 0.26 (r/R)^2) tau1
(Hansen, Aerodynamics of Wind Turbines).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from turbines.definition.frames import cross_rows as _cross
from turbines.registry import Registry

from . import kernels
from .bem import (
    BEMOptions,
    RotorGeometry,
    momentum_factors,
    pitt_peters_factor,
    skew_geometry,
    turning,
)
from .polars import StallTables, StationPolars
from .unsteady import UNSTEADY_MODELS, UnsteadySections

#: induction dynamics of the time-domain BEM
INFLOW_MODELS = Registry("inflow model")
INFLOW_MODELS.register("quasi-steady", doc="induction relaxed to its momentum value in relax_s")
INFLOW_MODELS.register("oye", doc="Oye's two-time-constant dynamic-inflow filter")


def _unit(v):
    return v / np.maximum(np.sqrt((v * v).sum(-1, keepdims=True)), 1e-12)


@dataclass
class StationFlow:
    """Per-step diagnostics, arrays (blades, stations): angle of attack [rad], axial and
    tangential induction, relative speed [m/s], normal (downwind) and tangential (driving) force
    per length [N/m], inflow angle [rad]."""

    alpha: np.ndarray
    a: np.ndarray
    ap: np.ndarray
    W: np.ndarray
    Np: np.ndarray
    Tp: np.ndarray
    phi: np.ndarray


class UnsteadyBEM:
    """Blade-element momentum aerodynamics in the time domain.

    Parameters
    ----------
    rotor : RotorGeometry
        Chord, strip widths, polars, blade count, hub and tip radius of the load stations (the
        same stations, in the same order, as the structural model's load stations).
    inflow : {'quasi-steady', 'oye'}
    options : BEMOptions
        Loss and induction switches, as in the steady solver; ``skewed_wake`` applies Pitt and
        Peters' correction (from the rotor-mean wind's skew to the shaft) to the axial induced
        velocity the sections see, while the induction itself keeps the momentum balance of
        the uncorrected flow, as the steady solver corrects its solved induction.
    relax_s : float
        Time constant [s] of the quasi-steady relaxation.
    dynamic_stall : bool
        Oye's dynamic-stall model on the lift: the separation function lags its static value
        with tau = 4 c / W; drag and moment stay static.
    warm_start : bool
        At the first call, relax the induction to its blade-element/momentum fixed point for
        the initial geometry (so that a run starts near equilibrium instead of spending several
        dynamic-inflow time constants, about 20 s each at 8 m/s, getting there).
    unsteady : {'none', 'attached', 'dynamic-stall'}
        Unsteady section aerodynamics (:mod:`aero.unsteady`): the Wagner lag at the
        three-quarter-chord angle (pitch rate from the stations' angular velocity) and the
        apparent mass, with or without the separation dynamics; the induction sees the
        resulting lift and drag. 'dynamic-stall' replaces ``dynamic_stall`` (Oye), which it
        contains; the two together are refused.
    kernel : {'auto', 'numpy', 'numba'}
        The compiled station kernel (:mod:`aero.kernels`, numba, an optional extra) where it
        covers the options ('auto'), or always the numpy code; 'numba' insists.
    """

    def __init__(self, rotor: RotorGeometry, inflow: str = "oye",
                 options: BEMOptions = BEMOptions(), relax_s: float = 0.05,
                 warm_start: bool = True, dynamic_stall: bool = False, unsteady: str = "none",
                 kernel: str = "auto"):
        UNSTEADY_MODELS.get(unsteady)
        if dynamic_stall and unsteady != "none":
            raise ValueError("Oye's dynamic stall (dynamic_stall) and the unsteady section "
                             f"model {unsteady!r} are alternatives; choose one")
        self.unsteady, self.sections = unsteady, None
        self.warm_start = warm_start
        self.stall = StallTables(rotor.polars) if dynamic_stall else None
        self.f_sep = None
        if inflow not in INFLOW_MODELS:
            raise ValueError(f"unknown inflow model {inflow!r}; choose one of "
                             f"{list(INFLOW_MODELS.names())}")
        self.rotor, self.inflow, self.options, self.relax_s = rotor, inflow, options, relax_s
        self.W = None              # induced velocity (blades, stations, 2): normal, tangential
        self._stall_pos, self._stall_neg = rotor.polars.stall_angles()
        # the stations with a lift peak, and their stall angles (the stalled fraction's set)
        self._lifting = np.isfinite(self._stall_pos)
        self._stall_lifting = (self._stall_pos[..., self._lifting],
                               self._stall_neg[..., self._lifting])
        self._t_stall = None
        self.W_int = None
        self.W_qs_old = None
        self.t_old = None
        self._flow = self._flow_cache = None
        self._skew = None          # (chi_0, r/R cos psi) of the last call with skewed_wake
        if kernel not in ("auto", "numpy", "numba"):
            raise ValueError(f"kernel: 'auto', 'numpy' or 'numba' (got {kernel!r})")
        self.kernel, self._kernel_ok = kernel, None

    def loads(self, t: float, wind_velocity: np.ndarray, position: np.ndarray,
              rotation: np.ndarray, velocity: np.ndarray, hub_centre: np.ndarray,
              shaft_axis: np.ndarray, hub_wind_speed: float,
              angular_velocity: np.ndarray | None = None):
        """Forces (B,n,3) [N] and moments (B,n,3) [N m] at the stations, global frame.

        ``wind_velocity`` (B,n,3) [m/s] is the free wind at the stations, ``position`` (B,n,3)
        [m], ``rotation`` (B,n,3,3) the c2 frames, ``velocity`` (B,n,3) [m/s] the structural
        velocities, ``hub_centre`` [m], ``shaft_axis`` (unit, downwind), ``hub_wind_speed`` the
        reference speed for the dynamic-inflow time constants [m/s], ``angular_velocity``
        (B,n,3) [rad/s] of the station frames (needed by the unsteady section models).
        """
        if self.W is not None and self._use_kernel:
            return self._kernel_loads(t, wind_velocity, position, rotation, velocity,
                                      hub_centre, np.asarray(shaft_axis, float), hub_wind_speed)
        r = self.rotor
        axis = np.asarray(shaft_axis, float)
        p_rel = position - hub_centre
        p_perp = p_rel - (p_rel @ axis)[..., None] * axis
        radius = np.sqrt((p_perp * p_perp).sum(-1))
        x_c, y_c, e_s = rotation[..., :, 0], rotation[..., :, 1], rotation[..., :, 2]
        motion = _cross(axis, p_perp)
        e_t = _unit(motion - (motion * e_s).sum(-1)[..., None] * e_s)
        e_n = _cross(e_s, e_t)
        v_rel0 = wind_velocity - velocity
        Vx = (v_rel0 * e_n).sum(-1)
        Vy = -(v_rel0 * e_t).sum(-1)
        self._skew = (self._skew_geometry(wind_velocity, p_perp, radius, axis)
                      if self.options.skewed_wake else None)
        if self.W is None:
            # once: forces are built on these axes, a stretched frame scales them
            dev = np.abs(np.einsum("...ji,...jk->...ik", rotation, rotation) - np.eye(3)).max()
            if not dev < 1e-6:
                raise ValueError(f"rotation: station frames must be orthonormal (max |R^T R - I| "
                                 f"= {dev:.3g})")
            self.W = np.zeros((*Vx.shape, 2))
            if self.warm_start:
                self._warm_start(rotation, Vx, Vy, e_n, e_t, e_s, radius)
            self.W_int = self.W.copy()
        if self._use_kernel:
            return self._kernel_loads(t, wind_velocity, position, rotation, velocity,
                                      hub_centre, axis, hub_wind_speed)
        # the air relative to the section is u = un e_n - ut e_t (in the plane normal to e_s);
        # a skewed wake redistributes the axial induced velocity over the disc (Pitt and
        # Peters), applied to the loads while W keeps the momentum balance (as the steady
        # solver corrects its solved induction)
        W_n = self.W[..., 0] if self._skew is None else self.W[..., 0] * self._skew_factor(Vx)
        un = Vx - W_n
        ut = Vy + self.W[..., 1]
        alpha = self._alpha(un, ut, e_n, e_t, x_c, y_c)
        speed = np.hypot(un, ut)
        if self.unsteady != "none":
            if angular_velocity is None:
                raise ValueError(f"unsteady={self.unsteady!r} needs the stations' angular "
                                 "velocities")
            force, moment, cl, cd = self._unsteady_loads(t, un, ut, e_n, e_t, rotation,
                                                         angular_velocity)
            Np, Tp = (force * e_n).sum(-1) / r.width, (force * e_t).sum(-1) / r.width
        else:
            cl, cd, cm = r.polars(alpha)
            if self.stall is not None:
                cl = self._dynamic_lift(t, alpha, speed, cl)
            # drag along e_d = u / W, lift along e_l = e_d x e_s = (un e_t + ut e_n) / W
            # (e_n x e_s = e_t, e_t x e_s = -e_n): normal and tangential force per length
            q = 0.5 * r.air_density * r.chord * speed
            Np = q * (cl * ut + cd * un)                                          # N/m
            Tp = q * (cl * un - cd * ut)
            force = (Np * r.width)[..., None] * e_n + (Tp * r.width)[..., None] * e_t
            moment = (q * speed * r.chord * cm * r.width)[..., None] * e_s
        phi = np.arctan2(un, ut)
        if self._skew is None:
            self._update_induction(t, phi, cl, cd, Vx, Vy, radius, hub_wind_speed)
        else:                     # the momentum balance sees the uncorrected induction
            un_b = Vx - self.W[..., 0]
            cl_b, cd_b, _ = r.polars(self._alpha(un_b, ut, e_n, e_t, x_c, y_c))
            self._update_induction(t, np.arctan2(un_b, ut), cl_b, cd_b, Vx, Vy, radius,
                                   hub_wind_speed)
        self._flow = (alpha, Vx, Vy, speed, Np, Tp, phi)
        self._flow_cache = None
        return force, moment

    @property
    def _use_kernel(self) -> bool:
        """The compiled kernel (:mod:`aero.kernels`) covers this configuration."""
        if self._kernel_ok is None:
            o, r = self.options, self.rotor
            self._kernel_ok = bool(
                self.kernel != "numpy" and kernels.AVAILABLE and self.unsteady == "none"
                and self.stall is None and not o.skewed_wake and o.high_induction == "buhl"
                and isinstance(r.polars, StationPolars) and np.ndim(r.chord) == 1
                and np.ndim(r.width) == 1)
            if self.kernel == "numba" and not self._kernel_ok:
                raise ValueError("kernel='numba': numba is not installed or these options "
                                 "(unsteady, dynamic stall, skewed wake, high induction "
                                 "other than buhl) run only in numpy")
        return self._kernel_ok

    def _kernel_loads(self, t, wind, position, rotation, velocity, hub, axis, v0):
        """:meth:`loads` through :func:`aero.kernels.bem_step` (same equations, one loop)."""
        r, o = self.rotor, self.options
        first = self.t_old is None
        dt = 0.0 if first else max(t - self.t_old, 0.0)
        if self.W_qs_old is None or first:
            self.W_qs_old = np.zeros_like(self.W)
        flags = np.array([o.tip_loss, o.hub_loss, o.wake_rotation, o.tangential_loss,
                          o.drag_in_induction])
        p = r.polars
        force, moment, flow = kernels.bem_step(
            wind, position, rotation, velocity, hub, axis, self.W, self.W_int, self.W_qs_old,
            p.data, p._a0, p._da, np.asarray(r.chord, float), np.asarray(r.width, float),
            r.air_density, r.blades, r.tip_radius, r.hub_radius, flags, dt, self.relax_s, v0,
            self.inflow == "oye")
        self.t_old = t
        self._flow = tuple(flow[..., i] for i in range(7))
        self._flow_cache = None
        return force, moment

    def _unsteady_loads(self, t, un, ut, e_n, e_t, rotation, omega):
        """Forces and moments (B,n,3) of :class:`aero.unsteady.UnsteadySections` over the
        strip widths, and the effective lift and drag coefficients the induction sees."""
        r = self.rotor
        if self.sections is None:
            if not np.all(np.linalg.det(rotation) > 0):
                raise ValueError("rotation: station frames must be right-handed")
            table = r.polars.with_stall() if self.unsteady == "dynamic-stall" else r.polars
            self.sections = UnsteadySections(self.unsteady, np.broadcast_to(r.chord, un.shape),
                                             table.rows, r.air_density)
        u = un[..., None] * e_n - ut[..., None] * e_t
        f, m = self.sections.loads(t, u, rotation, omega)
        w = r.width[..., None]
        return f * w, m * w, self.sections.flow.cl, self.sections.flow.cd

    def save_state(self):
        """The induction and unsteady-aerodynamic states (to rerun from a saved structure)."""
        keep = ("W", "W_int", "W_qs_old", "t_old", "f_sep", "_t_stall")
        return ({k: (v.copy() if isinstance(v, np.ndarray) else v)
                 for k, v in ((k, getattr(self, k)) for k in keep)},
                None if self.sections is None else self.sections.save_state())

    def restore_state(self, saved) -> None:
        values, sections = saved
        for k, v in values.items():
            setattr(self, k, v.copy() if isinstance(v, np.ndarray) else v)
        if self.sections is not None:
            self.sections.restore_state(sections)

    @property
    def stalled_fraction(self) -> float:
        """Share of the lifting elements (blades x stations with a lift peak) whose angle of
        attack at the last evaluation lies beyond the static stall angles of their polar."""
        if self._flow is None:
            return 0.0
        if not self._lifting.any():
            return 0.0
        alpha = self._flow[0][..., self._lifting]
        pos, neg = self._stall_lifting
        return float(((alpha > pos) | (alpha < neg)).mean())

    @staticmethod
    def _alpha(un, ut, e_n, e_t, x_c, y_c):
        """Angle of attack [rad] of u = un e_n - ut e_t in the section axes x_c, y_c."""
        ux = un * (e_n * x_c).sum(-1) - ut * (e_t * x_c).sum(-1)
        uy = un * (e_n * y_c).sum(-1) - ut * (e_t * y_c).sum(-1)
        return np.arctan2(uy, -ux)

    @property
    def flow(self) -> StationFlow | None:
        """Diagnostics of the last :meth:`loads` call (built on first access)."""
        if getattr(self, "_flow", None) is None:
            return None
        if self._flow_cache is None:
            alpha, Vx, Vy, speed, Np, Tp, phi = self._flow
            self._flow_cache = StationFlow(
                alpha=alpha, a=self.W[..., 0] / np.where(np.abs(Vx) < 1e-9, 1e-9, Vx),
                ap=self.W[..., 1] / np.where(np.abs(Vy) < 1e-9, 1e-9, Vy), W=speed, Np=Np,
                Tp=Tp, phi=phi)
        return self._flow_cache

    def _dynamic_lift(self, t, alpha, speed, cl_static):
        """Oye: f relaxes to f_st(alpha) with tau = 4 c / W; cl = f cl_inv + (1 - f) cl_fs."""
        f_st, cl_inv, cl_fs = self.stall(alpha)
        if self.f_sep is None or self._t_stall is None:
            self.f_sep = f_st.copy()
        else:
            dt = max(t - self._t_stall, 0.0)
            tau = 4.0 * self.rotor.chord / np.maximum(speed, 0.1)
            self.f_sep = f_st + (self.f_sep - f_st) * np.exp(-dt / tau)
        self._t_stall = t
        return self.f_sep * cl_inv + (1 - self.f_sep) * cl_fs

    def _warm_start(self, rotation, Vx, Vy, e_n, e_t, e_s, radius, iterations=400):
        """Fixed-point iteration of the quasi-steady induction at frozen geometry."""
        x_c, y_c = rotation[..., :, 0], rotation[..., :, 1]
        for _ in range(iterations):
            un = Vx - self.W[..., 0]
            ut = Vy + self.W[..., 1]
            alpha = self._alpha(un, ut, e_n, e_t, x_c, y_c)
            cl, cd, _ = self.rotor.polars(alpha)
            W_qs = self._target(np.arctan2(un, ut), cl, cd, Vx, Vy, radius)
            step = 0.3 * (W_qs - self.W)
            self.W += step
            if np.max(np.abs(step)) < 1e-7:
                break

    def _skew_geometry(self, wind_velocity, p_perp, radius, axis):
        """(skew angle chi_0 of the rotor-mean wind, r/R cos psi per element) for Pitt and
        Peters' correction (:func:`aero.bem.skew_geometry`)."""
        mean = wind_velocity.reshape(-1, 3).mean(0)
        speed = float(np.sqrt(mean @ mean))
        if speed < 1e-9:
            return 0.0, np.zeros(radius.shape)
        chi0, cos_psi = skew_geometry(mean / speed, axis, p_perp)
        return chi0, radius / self.rotor.tip_radius * cos_psi

    def _skew_factor(self, Vx):
        """:func:`aero.bem.pitt_peters_factor` with the rotor-mean axial induction."""
        chi0, r_cos = self._skew
        a = self.W[..., 0] / np.where(np.abs(Vx) < 1e-9, 1e-9, Vx)
        return pitt_peters_factor(a.mean(), chi0, r_cos)

    def _target(self, phi, cl, cd, Vx, Vy, radius):
        """Quasi-steady induced velocities (normal, tangential) from blade element / momentum."""
        r, opt = self.rotor, self.options
        with np.errstate(divide="ignore", invalid="ignore"):
            sigma = (r.blades / (2 * np.pi)) * r.chord / np.maximum(radius, 1e-6)
            # the steady solver's kernel; sin(phi) floored higher here (a moving blade may
            # pass phi = 0), and no propeller-brake branch below phi = 0
            _, _, _, _, kp, a_mom = momentum_factors(phi, cl, cd, sigma, radius, r, opt,
                                                     sin_floor=1e-6)
            a = np.where(phi > 0, a_mom, 0.0)
            ap = np.where(np.abs(1 - kp) > 1e-6, kp / (1 - kp), 0.0)
        # NaN (0/0 where phi or its cosine vanish) -> 0, then bounded (as np.nan_to_num and
        # np.clip, at a third of their cost on these small arrays)
        a = np.minimum(np.maximum(np.where(a == a, a, 0.0), -0.5), 1.5)
        ap = np.minimum(np.maximum(np.where(ap == ap, ap, 0.0), -0.5), 0.5)
        moving = turning(Vx, Vy)                 # no induction where the blade does not turn
        a, ap = a * moving, ap * moving
        out = np.empty((*a.shape, 2))
        out[..., 0] = a * Vx
        out[..., 1] = ap * Vy
        return out

    def _update_induction(self, t, phi, cl, cd, Vx, Vy, radius, v0):
        r = self.rotor
        W_qs = self._target(phi, cl, cd, Vx, Vy, radius)
        dt = 0.0 if self.t_old is None else max(t - self.t_old, 0.0)
        if dt == 0.0:             # first call (or a repeated time): remember the target only
            self.t_old, self.W_qs_old = t, W_qs
            return
        if self.inflow == "quasi-steady":
            self.W += (W_qs - self.W) * (1 - np.exp(-dt / self.relax_s))
        else:
            V0 = max(v0, 0.5)
            a_mean = min(max(float((self.W[..., 0] / np.maximum(Vx, 1e-3)).mean()), 0.0), 0.5)
            tau1 = 1.1 / (1 - 1.3 * a_mean) * r.tip_radius / V0
            tau2 = (0.39 - 0.26 * (radius / r.tip_radius) ** 2) * tau1
            rhs = W_qs + (0.6 * tau1 / dt) * (W_qs - self.W_qs_old)
            self.W_int = rhs + (self.W_int - rhs) * math.exp(-dt / tau1)
            self.W = self.W_int + (self.W - self.W_int) * np.exp(-dt / tau2)[..., None]
        self.t_old, self.W_qs_old = t, W_qs
