"""Steady blade-element momentum theory for horizontal-axis rotors, vectorised over stations and
azimuth sectors.

Formulation: Ning (2014), "A simple solution method for the blade element momentum equations
with guaranteed convergence", Wind Energy 17: one residual in the inflow angle phi, bracketed
and solved by bisection for every element at once, so the solution always exists where a bracket
exists, never produces NaN, and an element without a bracket is *reported* (``converged``).

Physics flags: Prandtl tip and hub losses, Buhl's high-induction correction (continuous at
a = 0.4), wake rotation, drag in the induction, Pitt-Peters skewed-wake correction (optional).
Geometry: real section frames (cone, tilt, prebend, twist and pitch) at each azimuth sector;
power-law shear and the shaft tilt make the inflow vary with azimuth, each sector is solved and
the rotor loads averaged over them.

Frames: built in the shaft frame S of :mod:`turbines.definition.frames` (x along the tilted shaft,
downwind). Section axes: e_s spanwise (z_c2), e_t in the direction of motion, e_n = e_s x e_t
(downwind). Units SI, angles in radians.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from turbines.definition import frames
from turbines.definition.blade_geometry import sections_at_z, z_of_arc
from turbines.registry import Registry
from turbines.typed import Config, option

from .polars import PolarTable, StationPolars


@dataclass(frozen=True)
class RotorGeometry:
    """Aerodynamic description of a HAWT rotor.

    ``points`` (n,3) are the load points (quarter chord) and ``frames`` (n,3,3) the c2 airfoil
    frames, in the blade-root frame at pitch 0 [m]; ``chord`` (n,) [m]; ``width`` (n,) strip
    widths along the span [m]; ``polars`` the station polars; ``blades``, ``hub_radius`` [m],
    ``cone``, ``tilt`` [rad], ``hub_height`` [m], ``tip_radius`` [m] (rotor radius for CP, CT,
    TSR), ``air_density`` [kg/m^3]. The loss models use the radius of each station from the
    shaft axis.
    """

    points: np.ndarray
    frames: np.ndarray
    chord: np.ndarray
    width: np.ndarray
    polars: StationPolars
    blades: int
    hub_radius: float
    cone: float
    tilt: float
    hub_height: float
    tip_radius: float
    air_density: float = 1.225

    @classmethod
    def from_turbine(cls, defn, n_stations: int = 30, arcs=None) -> RotorGeometry:
        """Stations at the centres of ``n_stations`` equal strips of the blade arc (or at
        ``arcs``), from a :class:`turbines.TurbineDefinition`."""
        blade, lay = defn.blade, defn.layout
        L = blade.arc_length_m
        arcs = L * (np.arange(n_stations) + 0.5) / n_stations if arcs is None else np.asarray(arcs)
        edges = np.concatenate([[0.0], 0.5 * (arcs[1:] + arcs[:-1]), [L]])
        z = z_of_arc(blade, arcs)
        sec = sections_at_z(blade, z)
        quarter = sec.half_chord + (0.25 * sec.chord)[:, None] * sec.r_c2[:, :, 0]
        return cls(points=quarter, frames=sec.r_c2, chord=sec.chord, width=np.diff(edges),
                   polars=station_polars(blade, z), blades=lay.blade_count,
                   hub_radius=lay.hub_radius_m, cone=np.radians(lay.cone_deg),
                   tilt=np.radians(lay.shaft_tilt_deg), hub_height=lay.hub_height_m,
                   tip_radius=defn.rotor_diameter_m / 2,
                   air_density=defn.operation.air_density_kg_m3)

    @classmethod
    def from_stations(cls, span, chord, twist_deg, polars: StationPolars, blades: int,
                      hub_radius: float, cone_deg: float = 0.0, tilt_deg: float = 0.0,
                      hub_height: float = 100.0, tip_radius: float | None = None,
                      air_density: float = 1.225) -> RotorGeometry:
        """A straight blade given as stations, as AeroDyn and welib give it: ``span`` [m] along
        the pitch axis from the root (first and last station at the strip ends, so the strip
        sum is the trapezoidal rule), ``chord`` [m], ``twist_deg`` [deg]; quarter chord on the
        pitch axis. ``tip_radius`` [m] defaults to hub_radius + last span (unconed)."""
        z = np.asarray(span, float)
        if np.any(np.diff(z) <= 0):
            raise ValueError("station span must increase")
        edges = np.concatenate([[z[0]], 0.5 * (z[1:] + z[:-1]), [z[-1]]])
        r_c2 = np.array([frames.section_in_blade_root(t) for t in np.radians(twist_deg)])
        points = np.column_stack([np.zeros_like(z), np.zeros_like(z), z])
        return cls(points=points, frames=r_c2, chord=np.asarray(chord, float),
                   width=np.diff(edges), polars=polars, blades=int(blades),
                   hub_radius=float(hub_radius), cone=np.radians(cone_deg),
                   tilt=np.radians(tilt_deg), hub_height=float(hub_height),
                   tip_radius=float(tip_radius if tip_radius is not None else hub_radius + z[-1]),
                   air_density=float(air_density))

    def section_geometry(self, azimuth: np.ndarray, pitch: float):
        """Positions (m,n,3) and c2 frames (m,n,3,3) in the shaft frame for m azimuths."""
        pos, rot = [], []
        for psi in np.atleast_1d(azimuth):
            r_sb, o_sb = frames.blade_root_in_shaft(psi, self.hub_radius, self.cone, pitch)
            pos.append(o_sb + self.points @ r_sb.T)
            rot.append(np.einsum("ij,njk->nik", r_sb, self.frames))
        return np.array(pos), np.array(rot)


def station_polars(blade, z) -> StationPolars:
    """Polars at pitch-axis stations ``z`` [m] of a definition's blade: with an ``airfoil``
    column in the geometry each station's named polar, blended linearly in z between geometry
    stations (AeroDyn's per-node assignment where the stations coincide); without it the two
    polars of neighbouring relative thickness (the IWT-7.5-164 convention)."""
    tables = [PolarTable.from_definition(p) for p in blade.polars]
    g = blade.geometry
    if "airfoil" not in g.columns:
        thick = np.interp(z, g["z_m"], g["rel_thickness_pct"])
        return StationPolars.blend(tables, thick)
    names = [t.name for t in tables]
    one_hot = np.array([[float(n == a) for n in names] for a in g["airfoil"]])
    weights = np.column_stack([np.interp(z, g["z_m"], one_hot[:, j]) for j in range(len(names))])
    return StationPolars.from_weights(tables, weights)


@dataclass
class BEMResult:
    """Solution at one operating point. Station arrays have shape (n_azimuth, n_stations).

    a, ap: axial and tangential induction; phi, alpha [rad]; cl, cd, cm; W relative speed [m/s];
    Np, Tp: force per length normal (downwind, e_n) and tangential (direction of motion, e_t)
    [N/m]; F: loss factor; converged: bool per element. Rotor: thrust [N] (along the shaft),
    torque [N m], power [W], cp, ct, tsr.
    """

    a: np.ndarray
    ap: np.ndarray
    phi: np.ndarray
    alpha: np.ndarray
    cl: np.ndarray
    cd: np.ndarray
    cm: np.ndarray
    W: np.ndarray
    Np: np.ndarray
    Tp: np.ndarray
    F: np.ndarray
    converged: np.ndarray
    radius: np.ndarray
    thrust: float
    torque: float
    power: float
    cp: float
    ct: float
    tsr: float

    @property
    def all_converged(self) -> bool:
        return bool(self.converged.all())


def buhl_induction(k: np.ndarray, F: np.ndarray) -> np.ndarray:
    """Axial induction from k = sigma' c_n / (4 F sin^2 phi): momentum a = k / (1 + k) up to
    a = 0.4 (k = 2/3), Buhl's empirical relation above (continuous in value and slope)."""
    k = np.asarray(k, float)
    a = k / (1.0 + k)
    high = k > 2.0 / 3.0
    if not high.any():
        return a
    # whole-array formulas selected with where (cheaper than masked indexing on the small
    # arrays of a time step)
    F = np.asarray(F, float)
    two_fk = 2 * F * k
    g1 = two_fk - (10.0 / 9 - F)
    g2 = np.maximum(two_fk - F * (4.0 / 3 - F), 0.0)
    g3 = two_fk - (25.0 / 9 - 2 * F)
    small = np.abs(g3) < 1e-6
    root = np.sqrt(g2)
    ah = np.where(small, 1 - 0.5 / np.maximum(root, 1e-150), (g1 - root) / np.where(small, 1.0, g3))
    return np.where(high, ah, a)


def glauert_induction(k: np.ndarray) -> np.ndarray:
    """Axial induction from k = sigma' c_n / (4 F sin^2 phi) with Glauert's empirical
    thrust curve above a = 0.4 (as quoted by Buhl, NREL/TP-500-36834, 2005):
    C_T = F [0.889 - (0.0203 - (a - 0.143)^2) / 0.6427]; momentum a = k / (1 + k) below.
    With C_T = 4 k F (1 - a)^2 the upper branch is the smaller root of a quadratic in a. The
    fit meets momentum theory at a = 0.4 to 1e-4 (F = 1 gives Buhl's curve; they differ where
    the tip loss F < 1)."""
    k = np.asarray(k, float)
    high = k > 2.0 / 3.0
    kh = np.where(high, k, 1.0)
    s, c = 0.6427, 0.889 - 0.0203 / 0.6427
    A = 4 * kh - 1 / s
    B = -8 * kh + 2 * 0.143 / s
    C = 4 * kh - c - 0.143**2 / s
    root = np.sqrt(np.maximum(B * B - 4 * A * C, 0.0))
    ah = 2 * C / (-B + root)                      # = (-B - root) / (2 A), without cancellation
    return np.where(high, ah, k / (1.0 + k))


def spera_induction(k: np.ndarray, a_c: float = 0.2) -> np.ndarray:
    """Axial induction with Spera's form of the Glauert correction (Hansen, Aerodynamics of
    Wind Turbines, 2nd ed., eq. 6.38): C_T = 4 a F (1 - a) up to a_c = 0.2,
    C_T = 4 F (a_c^2 + (1 - 2 a_c) a) above (continuous in value and slope at a_c). With
    K = 1/k the upper branch is the root below 1 of a^2 - (2 + K (1 - 2 a_c)) a + 1 - K a_c^2.
    Above a_c it gives more thrust than momentum theory for the same induction (C_P up to
    0.64 > 16/27 at a = 1/3): a textbook option, not the default."""
    k = np.asarray(k, float)
    high = k > a_c / (1.0 - a_c)
    K = 1.0 / np.where(high, k, 1.0)
    b = 2.0 + K * (1.0 - 2.0 * a_c)
    ah = 0.5 * (b - np.sqrt(np.maximum(b * b - 4.0 * (1.0 - K * a_c * a_c), 0.0)))
    return np.where(high, ah, k / (1.0 + k))


def glauert03_induction(k: np.ndarray) -> np.ndarray:
    """Axial induction with the Glauert correction of Branlard (Wind Turbine Aerodynamics and
    Vorticity-Based Methods, 2017, ch. 10), as welib's steady BEM applies it: where the
    momentum value a_m = k / (1 + k) exceeds a_c = 0.3, a = C_T / (4 F (1 - a_m (5 - 3 a_m) / 4))
    with the element's C_T = 4 k F (1 - a)^2 (its fixed point, so a is the smaller root of
    k a^2 - (2 k + D) a + k = 0, D = 1 - a_m (5 - 3 a_m) / 4). The switch is not continuous:
    at a_m = 0.3 the induction jumps to 0.3017."""
    k = np.asarray(k, float)
    a_m = k / (1.0 + k)
    high = a_m > 0.3
    if not high.any():
        return a_m
    kh = np.where(high, k, 1.0)
    am = np.where(high, a_m, 0.5)
    b = 2 * kh + 1 - am * (5 - 3 * am) / 4
    ah = 2 * kh / (b + np.sqrt(np.maximum(b * b - 4 * kh * kh, 0.0)))   # smaller root, stable
    return np.where(high, ah, a_m)


#: high-induction corrections of the momentum branch (:func:`axial_induction` dispatches here)
HIGH_INDUCTION = Registry("high-induction model")

#: below this local speed ratio |Vy / Vx| an element counts as not turning: it carries no
#: induction (as in CCBlade and AeroDyn for Vy = 0). Momentum balance has no meaning there, and
#: Ning's residual degenerates (its root tends to phi = pi/2, where the tangential term
#: sigma c_t / (4 F sin phi) is finite but large under the tip loss), so the bracketing lands on
#: spurious propeller-brake roots (a parked IWT-7.5-164 at 30 m/s got 1e11 N m of torque).
PARKED_SPEED_RATIO = 0.01


def turning(Vx, Vy) -> np.ndarray:
    """Elements whose local speed ratio |Vy / Vx| reaches :data:`PARKED_SPEED_RATIO`."""
    return np.abs(Vy) >= PARKED_SPEED_RATIO * np.abs(Vx)


def axial_induction(k: np.ndarray, F: np.ndarray, model: str) -> np.ndarray:
    """Momentum-branch axial induction of k (see :func:`buhl_induction`) for the
    high-induction ``model``: 'buhl', 'glauert' or 'spera'. There is no pure-momentum option:
    without a correction Ning's residual has two roots in 0 < phi < pi/2 for a loaded rotor
    (the second at a > 0.5) and the bracket lands on the propeller-brake branch (for the
    IWT-7.5-164 at its design point: a > 1, C_P < 0)."""
    return HIGH_INDUCTION.get(model)(k, F)


def prandtl(B, r, R, R_hub, sphi, tip=True, hub=True):
    """Prandtl tip and hub loss factor F (floored at 1e-6)."""
    s = np.maximum(np.abs(sphi), 1e-9)
    F = np.ones_like(sphi)
    # exp(-max(f, 0)) lies in (0, 1]: arccos needs no clipping
    if tip:
        f = B / 2.0 * (R - r) / (r * s)
        F = F * (2 / np.pi) * np.arccos(np.exp(-np.maximum(f, 0.0)))
    if hub:
        f = B / 2.0 * (r - R_hub) / (R_hub * s)
        F = F * (2 / np.pi) * np.arccos(np.exp(-np.maximum(f, 0.0)))
    return np.maximum(F, 1e-6)


HIGH_INDUCTION.register("buhl", lambda k, F: buhl_induction(k, F),
                        "Buhl's continuous empirical thrust relation (default)")
HIGH_INDUCTION.register("glauert", lambda k, F: glauert_induction(k),
                        "Glauert's empirical relation")
HIGH_INDUCTION.register("glauert03", lambda k, F: glauert03_induction(k),
                        "Glauert's thrust relation above a = 0.3 (Branlard 2017, welib)")
HIGH_INDUCTION.register("spera", lambda k, F: spera_induction(k),
                        "Spera's linear relation above a_c = 0.2")


@dataclass(frozen=True)
class BEMOptions(Config):
    """Physics switches (keyword options as in CCBlade)."""

    tip_loss: bool = option(True, doc="Prandtl tip loss")
    hub_loss: bool = option(True, doc="Prandtl hub loss")
    wake_rotation: bool = option(True, doc="tangential induction")
    tangential_loss: bool = option(True, doc="loss factor F in the tangential momentum "
                                   "balance (AeroDyn, CCBlade); welib and HAWC2 leave it out")
    drag_in_induction: bool = option(True, doc="drag in the momentum balance")
    moment_in_torque: bool = option(True, doc="airfoil pitching moments in the shaft torque "
                                    "(their component on the shaft axis: cone, prebend)")
    high_induction: str = option("buhl", choices=HIGH_INDUCTION,
                                 doc="high-induction correction")
    skewed_wake: bool = option(False, doc="Pitt-Peters skewed-wake correction")
    n_azimuth: int = option(8, ge=1, doc="steady solver: azimuth sectors")


class Elements:
    """Inflow geometry of all (azimuth, station) elements at an operating point."""

    def __init__(self, rotor: RotorGeometry, wind: float, omega: float, pitch: float,
                 shear: float = 0.0, yaw: float = 0.0, n_azimuth: int = 8):
        self.rotor = rotor
        m = max(int(n_azimuth), 1)
        self.azimuth = 2 * np.pi * np.arange(m) / m
        pos, rot = rotor.section_geometry(self.azimuth, pitch)
        self.pos, self.rot = pos, rot
        R_gs = frames.rot_y(rotor.tilt)
        height = rotor.hub_height + (pos @ R_gs.T)[..., 2]
        speed = wind * (np.maximum(height, 1e-3) / rotor.hub_height) ** shear if shear else \
            np.full(height.shape, float(wind))
        direction = R_gs.T @ np.array([np.cos(yaw), np.sin(yaw), 0.0])
        v_wind = speed[..., None] * direction
        axis = np.array([1.0, 0.0, 0.0])
        p_perp = pos.copy()
        p_perp[..., 0] = 0.0
        self.skew, self.cos_skew_azimuth = skew_geometry(direction, axis, p_perp)
        motion = np.cross(axis, pos)
        v_rel = v_wind - omega * motion                 # air relative to the rigid section
        self.set_frames(pos, rot, v_rel, motion)
        self.omega = omega

    def set_frames(self, pos, rot, v_rel, motion):
        """Derive e_s, e_t, e_n, Vx, Vy from section positions, frames and air velocity."""
        r = self.rotor
        e_s = rot[..., :, 2]
        d = motion - (motion * e_s).sum(-1)[..., None] * e_s
        norm = np.linalg.norm(d, axis=-1)[..., None]
        e_t = d / np.maximum(norm, 1e-12)
        e_n = np.cross(e_s, e_t)
        self.e_s, self.e_t, self.e_n = e_s, e_t, e_n
        self.radius = np.linalg.norm(pos[..., 1:], axis=-1)
        self.Vx = (v_rel * e_n).sum(-1)
        self.Vy = -(v_rel * e_t).sum(-1)
        xc, yc = rot[..., :, 0], rot[..., :, 1]
        self.nx, self.ny = (e_n * xc).sum(-1), (e_n * yc).sum(-1)
        self.tx, self.ty = (e_t * xc).sum(-1), (e_t * yc).sum(-1)
        self.sigma = r.blades * r.chord / (2 * np.pi * np.maximum(self.radius, 1e-6))

    def alpha(self, phi):
        """Angle of attack [rad] of a flow at inflow angle phi (u = sin phi e_n - cos phi e_t)."""
        s, c = np.sin(phi), np.cos(phi)
        uy = s * self.ny - c * self.ty
        ux = s * self.nx - c * self.tx
        return np.arctan2(uy, -ux)


def _state(el: Elements, phi, opt: BEMOptions):
    """Induction, coefficients and Ning's residual at inflow angle phi (all elements)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        res, st = _state_raw(el, phi, opt)
    # elements without relative flow (no wind, no rotation) carry no induction and no residual
    still = (np.abs(el.Vx) < 1e-9) & (np.abs(el.Vy) < 1e-9)
    res = np.where(still, 0.0, np.nan_to_num(res, nan=0.0, posinf=1e30, neginf=-1e30))
    for key in ("a", "ap"):
        st[key] = np.where(still | ~np.isfinite(st[key]), 0.0, st[key])
    return res, st


def momentum_factors(phi, cl, cd, sigma, radius, rotor, opt: BEMOptions,
                     sin_floor: float = 1e-12):
    """The blade-element / momentum kernel shared by the steady solver and the time domain:
    at inflow angle ``phi`` [rad] with lift and drag coefficients ``cl``, ``cd``, local
    solidity ``sigma`` and ``radius`` [m], Ning's k = sigma c_n / (4 F sin^2 phi) and
    k' = sigma c_t / (4 F sin phi cos phi), Prandtl's F and the momentum-branch axial
    induction of the high-induction model. ``sin_floor`` keeps sin(phi) off zero.
    Returns (sin phi, cos phi, F, k, k', a_momentum)."""
    s, c = np.sin(phi), np.cos(phi)
    cdi = cd if opt.drag_in_induction else 0.0
    cn = cl * c + cdi * s
    ct = cl * s - cdi * c
    F = prandtl(rotor.blades, radius, rotor.tip_radius, rotor.hub_radius, s, opt.tip_loss,
                opt.hub_loss)
    s_safe = np.where(np.abs(s) < sin_floor, sin_floor, s)
    k = sigma * cn / (4 * F * s_safe**2)
    kp = sigma * ct / (4 * (F if opt.tangential_loss else 1.0) * s_safe * c)
    if not opt.wake_rotation:
        kp = np.zeros_like(kp)
    return s, c, F, k, kp, axial_induction(k, F, opt.high_induction)


def _state_raw(el: Elements, phi, opt: BEMOptions):
    r = el.rotor
    alpha = el.alpha(phi)
    cl, cd, cm = r.polars(alpha)
    s, c, F, k, kp, a_mom = momentum_factors(phi, cl, cd, el.sigma, el.radius, r, opt)
    a = np.where(phi > 0, a_mom, np.where(k > 1, k / np.where(k == 1, 2.0, k - 1), 0.0))
    ap = kp / np.where(np.abs(1 - kp) < 1e-12, 1e-12, 1 - kp)
    lam = el.Vy / np.where(np.abs(el.Vx) < 1e-12, 1e-12, el.Vx)
    res = np.where(phi > 0, s / (1 - a), s * (1 - k))
    # Ning's residual res - cos(phi) (1 - kp) / lambda; for |lambda| < 1 times lambda (same
    # roots, signs flipped where lambda < 0, which bisection ignores), finite as lambda -> 0
    slow = np.abs(lam) < 1
    res = np.where(slow, lam * res - c * (1 - kp), res - c / np.where(slow, 1.0, lam) * (1 - kp))
    return res, dict(a=a, ap=ap, alpha=alpha, cl=cl, cd=cd, cm=cm, F=F, k=k, kp=kp)


def solve_elements(el: Elements, opt: BEMOptions = BEMOptions(), iterations: int = 60):
    """Bracket and bisect Ning's residual for every element; returns (phi, state, converged)."""
    eps = 1e-6
    shape = el.Vx.shape
    lo = np.full(shape, np.nan)
    hi = np.full(shape, np.nan)
    flo = np.full(shape, np.nan)
    # Ning's regions (0, pi/2], (-pi/4, 0) (propeller brake, a > 1) and (pi/2, pi), tried
    # per element in order of their distance from the no-induction inflow angle
    # atan2(Vx, Vy) (ties: Ning's order). Ning's fixed order lands a slowly turning element
    # whose root lies just above pi/2 (feathered blades in storm wind: tangential induction
    # below -1) on the brake branch (a = 1.26 on an IWT blade at 0.22 rpm and 30 m/s).
    ends = np.array([[eps, np.pi / 2], [-np.pi / 4, -eps], [np.pi / 2, np.pi - eps]])
    phi0 = np.arctan2(el.Vx, el.Vy)
    dist = np.maximum(np.maximum(ends[:, 0, None, None] - phi0, phi0 - ends[:, 1, None, None]),
                      0.0)
    order = np.argsort(dist, axis=0, kind="stable")
    for rank in order:
        a, b = ends[rank, 0], ends[rank, 1]
        fa, _ = _state(el, a, opt)
        fb, _ = _state(el, b, opt)
        take = np.isnan(lo) & (fa * fb <= 0)
        lo[take], hi[take], flo[take] = a[take], b[take], fa[take]
    converged = ~np.isnan(lo)
    still = ~converged          # no bracket: fall back to the no-induction inflow angle
    lo[still] = hi[still] = np.arctan2(el.Vx[still], el.Vy[still])
    flo[still] = 0.0
    for _ in range(iterations):
        mid = 0.5 * (lo + hi)
        fm, _ = _state(el, mid, opt)
        left = (flo * fm) <= 0
        hi = np.where(left, mid, hi)
        lo = np.where(left, lo, mid)
        flo = np.where(left, flo, fm)
    phi = 0.5 * (lo + hi)
    # elements that do not move at all (no wind, no rotation) carry no load; elements that do
    # not turn see the free inflow angle without induction
    still_air = (np.abs(el.Vx) < 1e-9) & (np.abs(el.Vy) < 1e-9)
    parked = ~turning(el.Vx, el.Vy)
    phi = np.where(parked, np.arctan2(el.Vx, el.Vy), phi)
    _, st = _state(el, phi, opt)
    keep = converged & ~parked
    if not np.all(keep):
        st["a"] = np.where(keep, st["a"], 0.0)
        st["ap"] = np.where(keep, st["ap"], 0.0)
    converged = converged | still_air | parked
    return phi, st, converged


def solve(rotor: RotorGeometry, wind: float, omega: float, pitch: float = 0.0,
          shear: float = 0.0, yaw: float = 0.0, options: BEMOptions = BEMOptions()) -> BEMResult:
    """Steady BEM at hub-height ``wind`` [m/s], rotor speed ``omega`` [rad/s], ``pitch`` [rad],
    power-law ``shear`` exponent, ``yaw`` [rad] (wind direction about the vertical)."""
    for name, v in (("wind", wind), ("omega", omega), ("pitch", pitch), ("shear", shear)):
        if not np.isfinite(v):
            raise ValueError(f"BEM input {name} is not finite: {v!r}")
    if wind < 0 or omega < 0:
        raise ValueError(f"BEM needs wind >= 0 and omega >= 0 (got {wind}, {omega})")
    uniform = shear == 0 and yaw == 0 and rotor.tilt == 0
    el = Elements(rotor, wind, omega, pitch, shear, yaw, 1 if uniform else options.n_azimuth)
    phi, st, conv = solve_elements(el, options)
    a, ap = st["a"], st["ap"]
    if options.skewed_wake:
        a = _pitt_peters(el, a, rotor)
    # relative speed from the solved triangle
    ux = el.Vx * (1 - a)
    uy = el.Vy * (1 + ap)
    W = np.hypot(ux, uy)
    if options.skewed_wake:
        phi = np.arctan2(ux, uy)
        st["alpha"] = el.alpha(phi)
        st["cl"], st["cd"], st["cm"] = rotor.polars(st["alpha"])
    s, c = np.sin(phi), np.cos(phi)
    q = 0.5 * rotor.air_density * W**2 * rotor.chord
    Np = q * (st["cl"] * c + st["cd"] * s)
    Tp = q * (st["cl"] * s - st["cd"] * c)
    f = Np[..., None] * el.e_n + Tp[..., None] * el.e_t              # N/m, shaft frame
    dl = rotor.width
    thrust = rotor.blades * np.mean((f[..., 0] * dl).sum(-1))
    # shaft torque: moments of the forces plus the airfoil pitching moments (about the span
    # axes, which lean off the rotor plane with cone and prebend: +0.44 % on the IWT at 11 m/s)
    m_shaft = q * rotor.chord * st["cm"] * el.e_s[..., 0]                # N m/m about the shaft
    if not options.moment_in_torque:
        m_shaft = 0.0 * m_shaft
    torque = rotor.blades * np.mean(((np.cross(el.pos, f)[..., 0] + m_shaft) * dl).sum(-1))
    power = torque * omega
    area = np.pi * rotor.tip_radius**2
    qinf = 0.5 * rotor.air_density * max(wind, 1e-12) ** 2
    return BEMResult(a=a, ap=ap, phi=phi, alpha=st["alpha"], cl=st["cl"], cd=st["cd"],
                     cm=st["cm"], W=W, Np=Np, Tp=Tp, F=st["F"], converged=conv,
                     radius=el.radius, thrust=float(thrust), torque=float(torque),
                     power=float(power), cp=float(power / (qinf * area * max(wind, 1e-12))),
                     ct=float(thrust / (qinf * area)),
                     tsr=float(omega * rotor.tip_radius / max(wind, 1e-12)))


def skew_geometry(direction, axis, p_perp):
    """Skew angle chi_0 [rad] of the inflow ``direction`` (unit vector) to the shaft ``axis``,
    and cos psi of points at ``p_perp`` (..., 3) (in the rotor plane, from the shaft), psi
    measured from the downwind side of the cross-flow (zeros for axial inflow)."""
    direction, axis = np.asarray(direction, float), np.asarray(axis, float)
    along = float(direction @ axis)
    chi0 = float(np.arccos(np.clip(along, -1.0, 1.0)))
    cross = direction - along * axis
    n_cross = float(np.sqrt(cross @ cross))
    if n_cross < 1e-12:
        return chi0, np.zeros(p_perp.shape[:-1])
    r = np.maximum(np.sqrt((p_perp * p_perp).sum(-1)), 1e-9)
    return chi0, (p_perp @ (cross / n_cross)) / r


def pitt_peters_factor(mean_a: float, skew: float, r_cos_psi):
    """Pitt and Peters' skewed-wake factor on the axial induction,
    1 + 15 pi/32 tan(chi/2) (r/R) cos psi, wake skew chi = (0.6 a + 1) chi_0 with the
    rotor-mean induction a (clipped to 0..0.5) and chi_0 = ``skew`` [rad], the inflow angle to
    the shaft; ``r_cos_psi`` = (r/R) cos psi, psi from the downwind side of the cross-flow."""
    chi = (0.6 * min(max(float(mean_a), 0.0), 0.5) + 1) * skew
    return 1 + 15 * np.pi / 32 * np.tan(chi / 2) * r_cos_psi


def _pitt_peters(el: Elements, a, rotor: RotorGeometry):
    """The solved induction a with :func:`pitt_peters_factor` (steady solver)."""
    return a * pitt_peters_factor(np.mean(a), el.skew,
                                  el.radius / rotor.tip_radius * el.cos_skew_azimuth)
