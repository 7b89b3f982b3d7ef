"""D2.6's imposed-rotation torque extraction for a VAWT rotor, as one call.

1. Imposed rotation: the rotor speed is ramped smoothly to Omega and held by a constraint while
   the aerodynamic loads act. Flexible blades start with their damping raised
   (``settle_damping`` times) for the ramp and one revolution, then lowered geometrically to
   the nominal value over ``settle_revolutions`` revolutions, so that lightly damped modes
   near a rotor harmonic grow into their periodic response instead of beating for minutes.
2. The run goes on revolution by revolution until the response is periodic: the mean
   constraint torque over the last ``average_revolutions`` whole revolutions changes by less
   than ``periodic_tol`` over two more revolutions (:func:`_periodic`). That mean is the
   extracted torque.
3. Release: at the phase of the periodic revolution where the running integral of the torque
   deviation equals its mean (:func:`release_offset`; released elsewhere, the free speed
   oscillates about an offset mean, up to about half the ripple), the constraint is removed and
   the extracted torque applied as a constant resistant torque; the rotor runs free for
   ``free_revolutions``. If its mean speed is not within
   ``speed_tol`` of Omega, the torque is corrected by secant iteration (each trial restarts
   from the same periodic state), the first step from the rotor's polar inertia: a torque
   error dQ changes the mean speed over a free run of length T by dQ T / (2 J).
4. Periodic ripple: the last free run goes on ``ripple_settle_revolutions`` with the blade
   damping graded down from ``ripple_damping`` times to nominal, which removes the release
   transient, then ``ripple_revolutions`` at nominal damping, over which the synchronous
   average's max - min is measured (:mod:`loads.ripple`); the resistant torque follows a
   generator law meanwhile, because under tabulated loads the free speed is unstable
   (:class:`loads.ripple.GeneratorLaw`).

With ``secondary_rotors`` (the X-Rotor's, :mod:`loads.secondary`) there is no virtual
generator: the secondary rotors' thrust at their design thrust coefficient acts from the start,
the constraint takes the rest, and the extracted torque is the constraint's mean plus the
thrusts' mean moment. At release the drive's torque is zero and the thrust coefficient is the
unknown of the same secant iteration: the thrust moment is proportional to it, so the first
trial scales the design value by (extracted torque / thrust moment).

Reported: torque and speed histories (imposed and final free run), the final torque, power
P = Q Omega, mean speed and speed ripple of the free run, the iterations, torque versus azimuth
over the periodic revolutions, tip deflections. The speed ripple (max - min over the free run)
holds the transient the release starts (the free rotor's modes differ from the held one's; a
lightly damped blade mode decays over 7-12 revolutions); the periodic ripple (step 4) is the
number to compare between models.
"""
from __future__ import annotations

import time as _time
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd

from aero.tables import LoadTables, streamtube_tables
from aero.unsteady import UNSTEADY_MODELS
from aero.vawt import STREAMTUBE_MODELS
from turbines import load_turbine
from turbines.errors import DefinitionError
from turbines.structure.bodies import BodyOptions
from turbines.structure.drive import Drive
from turbines.structure.vawt import VawtModel, VawtOptions, rotor_mass_properties
from turbines.typed import Config, option

from .config import XROTOR_DAMPING
from .post import azimuth_bins
from .ripple import RIPPLE_SPEED_TOL, GeneratorLaw, periodic_ripple, ripple_run
from .secondary import SecondaryRotorCoupling
from .vawt import make_coupling


@dataclass(frozen=True)
class TorqueCase(Config):
    """An imposed-rotation torque extraction.

    ``blade`` body model, ``loads`` 'tables' (generated from the streamtube model unless
    ``tables`` is given) or 'streamtube' (live), ``frame`` where tabulated loads act
    ('deformed' or 'undeformed'). Times in seconds, speeds in rad/s, wind in m/s.

    ``damping`` sets modal damping ratios per mode family, ``mode_damping`` per mode (the
    first modes of each blade in frequency order, cms blades).

    Time step ``h`` [s], default: 0.04 for tabulated loads on rigid or cms blades, 0.02 for
    live streamtube loads and for beam blades (the Newton iteration of the geometrically exact
    beam does not converge at 0.04 s when loads change suddenly); the time-step study is in
    docs/xrotor.md.
    """

    turbine: str = option("xrotor", doc="shipped name or definition folder")
    variant: str | None = option(None)
    blade: str = option("cms", choices=("rigid", "cms", "beam"), doc="blade body model")
    tower: str = option("rigid", choices=("rigid", "cms", "beam"),
                        doc="rigid: the bearing on the ground (D2.6); cms/beam: the "
                            "definition's flexible tower under the bearing")
    cross_arm: str = option("rigid", choices=("rigid", "cms", "beam"),
                            doc="rigid: part of D2.6's central body; cms/beam: the "
                                "definition's flexible cross arm")
    wind: float = option(12.5, gt=0.0, unit="m/s")
    omega: float = option(0.83, gt=0.0, unit="rad/s")
    loads: str = option("tables", choices=("tables", "streamtube"))
    tables: Any = option(None, doc="LoadTables (default: generated from the streamtube model)")
    streamtube_model: str = option("dms", choices=STREAMTUBE_MODELS,
                                   doc="streamtube model of generated tables and live loads")
    frame: str = option("deformed", choices=("deformed", "undeformed"))
    unsteady: str = option("none", choices=UNSTEADY_MODELS,
                           doc="unsteady section aerodynamics of live streamtube loads")
    flow_curvature: bool = option(False, doc="unsteady: sections see the rotor's rotation")
    gravity: bool = option(True)
    damping: Mapping[str, float] = option(factory=lambda: dict(XROTOR_DAMPING), ge=0.0, lt=1.0)
    mode_damping: tuple[float, ...] = option((), ge=0.0, lt=1.0)
    static_order: int = option(1, ge=1)
    h: float | None = option(None, gt=0.0, unit="s")
    ramp_revolutions: float = option(1.5, ge=0.0)
    settle_damping: float = option(10.0, ge=1.0)
    settle_revolutions: int = option(6, ge=0)
    min_revolutions: int = option(12, ge=1)
    max_revolutions: int = option(40, ge=1)
    periodic_tol: float = option(0.001, gt=0.0)
    average_revolutions: int = option(6, ge=1)
    free_revolutions: float = option(5.0, gt=0.0)
    speed_tol: float = option(0.002, gt=0.0)
    max_iterations: int = option(6, ge=1)
    ripple_settle_revolutions: int = option(6, ge=0, doc="periodic ripple: free revolutions "
                                            "run on with graded damping first")
    ripple_damping: float = option(10.0, ge=1.0, doc="periodic ripple: blade damping factor "
                                   "at the start of those (1: nominal throughout)")
    ripple_revolutions: int = option(5, ge=0, doc="periodic ripple: the free revolutions "
                                     "then measured (0: not measured)")
    output_dt: float = option(0.05, gt=0.0, unit="s")
    secondary_rotors: bool = option(False, doc="the secondary rotors' thrust is the resistant "
                                    "torque (tuned thrust coefficient), no virtual generator")

    def _check(self):
        if self.h is None:
            fine = self.loads == "streamtube" or self.blade == "beam"
            object.__setattr__(self, "h", 0.02 if fine else 0.04)
        if self.min_revolutions < self.average_revolutions:
            raise DefinitionError("must be >= average_revolutions", None, "min_revolutions",
                                  self.min_revolutions)
        if self.flow_curvature and self.unsteady == "none":
            raise DefinitionError("flow curvature needs an unsteady section model", None,
                                  "flow_curvature", self.flow_curvature)
        if self.unsteady != "none" and self.loads != "streamtube":
            raise DefinitionError("unsteady section aerodynamics need live loads (loads: "
                                  "streamtube)", None, "unsteady", self.unsteady)
        if self.tables is not None and not isinstance(self.tables, LoadTables):
            raise DefinitionError("expected LoadTables", None, "tables", type(self.tables))


@dataclass
class TorqueResult:
    """Outcome of :func:`imposed_rotation_torque` (SI units)."""

    case: TorqueCase
    imposed_torque_nm: float
    mean_torque_nm: float
    power_w: float
    mean_speed_rad_s: float
    speed_ripple_rad_s: float
    revolutions: float
    converged: bool
    iterations: pd.DataFrame
    imposed: pd.DataFrame
    free: pd.DataFrame
    torque_vs_azimuth: pd.DataFrame
    revolution_means: list
    wall_time_s: float
    status: str = "completed"
    speed_drift_rad_s2: float = float("nan")
    #: the imposed revolution means settled (False: ``max_revolutions`` ran out first; the
    #: torque is then a mean of a response that is not periodic, and ``converged`` is False)
    periodic: bool = True
    #: with secondary rotors: the tuned operating point and the final free run's means
    secondary: dict | None = None
    #: max - min of the synchronous average of the free run continued past the release
    #: transient (:func:`loads.ripple.periodic_ripple`, :func:`loads.ripple.ripple_run`) [rad/s]
    periodic_ripple_rad_s: float = float("nan")
    #: records of that continued run, and how it ended ('not run' when not measured)
    ripple_run: pd.DataFrame | None = None
    ripple_status: str = "not run"
    #: the damping factor the graded revolutions started from (``ripple_damping`` unless
    #: the solver needed a smaller step)
    ripple_damping_used: float = float("nan")
    #: the mean speed over those revolutions [rad/s]: under tabulated loads the free speed
    #: drifts away from Omega (docs/xrotor.md), see :meth:`ripple_speed_warning`
    ripple_mean_speed_rad_s: float = float("nan")

    def ripple_speed_warning(self, tol: float = RIPPLE_SPEED_TOL) -> str | None:
        """A sentence if the periodic ripple was measured more than ``tol`` (relative) off
        the procedure's speed, else None."""
        dev = self.ripple_mean_speed_rad_s / self.case.omega - 1
        if not abs(dev) > tol:
            return None
        return (f"the periodic ripple was measured at a mean speed {100 * dev:+.1f} % off "
                f"{self.case.omega:g} rad/s (docs/xrotor.md: the free speed under tabulated "
                f"loads)")

    def summary(self) -> dict:
        tip = [c for c in self.free.columns if c.startswith(("tipOutward_", "tipUp_"))]
        return {"blade_model": self.case.blade, "variant": self.case.variant,
                "loads": self.case.loads, "frame": self.case.frame,
                "wind_m_s": self.case.wind, "omega_rad_s": self.case.omega,
                "imposed_torque_Nm": self.imposed_torque_nm,
                "mean_torque_Nm": self.mean_torque_nm, "power_W": self.power_w,
                "mean_speed_rad_s": self.mean_speed_rad_s,
                "speed_ripple_rad_s": self.speed_ripple_rad_s,
                "periodic_speed_ripple_rad_s": self.periodic_ripple_rad_s,
                "ripple_status": self.ripple_status,
                "ripple_mean_speed_rad_s": self.ripple_mean_speed_rad_s,
                "ripple_damping_used": self.ripple_damping_used,
                "speed_drift_rad_s2": self.speed_drift_rad_s2,
                "revolutions": self.revolutions, "converged": self.converged,
                "periodic": self.periodic,
                "iterations": len(self.iterations),
                "imposed_revolutions": len(self.revolution_means),
                "tip_displacement_mean_m": {c: float(self.free[c].mean()) for c in tip},
                "wall_time_s": self.wall_time_s, "status": self.status,
                **({} if self.secondary is None else {
                    "secondary_power_W": self.secondary["power_W"],
                    "secondary_operating_point": self.secondary})}


class _Integrator:
    """Wraps the load coupling and integrates torque and speed over time every step (exact
    whole-revolution means without recording every step)."""

    def __init__(self, coupling, h):
        self.coupling, self.h = coupling, h
        self.reset()

    def reset(self):
        self.q_int = self.w_int = self.s_int = 0.0
        self.w_min, self.w_max = np.inf, -np.inf
        self.trace = []

    def __call__(self, model, t):
        self.coupling(model, t)
        # the torque taken from the rotor: drive (constraint or resistant) and secondary thrusts
        qs = 0.0 if model.secondary is None else model.secondary.thrust_torque()
        w, q = model.rotor_speed(), model.rotor_torque() + qs
        self.s_int += qs * self.h
        self.q_int += q * self.h
        self.w_int += w * self.h
        self.w_min, self.w_max = min(self.w_min, w), max(self.w_max, w)
        self.trace.append((t - self.h, q, w))


def _periodic(means, case) -> bool:
    """Whole-revolution means have settled: the mean over the last ``average_revolutions``
    moved by less than ``periodic_tol`` (relative) over the last two revolutions. A window of
    several revolutions is used because lightly damped blade modes near a multiple of the
    rotor frequency make single-revolution means beat slowly."""
    k = case.average_revolutions
    if len(means) < max(case.min_revolutions, k + 2):
        return False
    w = [np.mean(means[len(means) - j - k:len(means) - j]) for j in range(3)]
    return all(abs(w[0] - x) <= case.periodic_tol * abs(w[0]) for x in w[1:])


def release_offset(torque: np.ndarray, h: float) -> int:
    """Steps into a periodic revolution of constraint torque samples ``torque`` (one per step
    of ``h`` [s]) at which to release the rotor so that, with the mean as resistant torque, the
    free speed oscillates about Omega: the speed deviation J dw(t) = G(t) - G(t_r), with G the
    running integral of (Q - mean Q), has zero revolution mean when G(t_r) = mean(G)."""
    q = np.asarray(torque, float)
    G = np.concatenate([[0.0], np.cumsum(q - q.mean())[:-1]]) * h
    return int(np.argmin(np.abs(G - G.mean())))


def _build(case: TorqueCase, h: float | None = None):
    defn = load_turbine(case.turbine, case.variant)
    T = 2 * np.pi / case.omega
    bopt = BodyOptions(model=case.blade, damping=case.damping, mode_damping=case.mode_damping,
                       static_order=case.static_order)
    tower = None if case.tower == "rigid" else BodyOptions(model=case.tower)
    arm = None if case.cross_arm == "rigid" else BodyOptions(model=case.cross_arm)
    model = VawtModel(defn, VawtOptions(blade=bopt, gravity=case.gravity, tower=tower,
                                        cross_arm=arm, secondary_rotors=case.secondary_rotors,
                                        drive=Drive("imposed", omega_rad_s=case.omega,
                                                    ramp_s=case.ramp_revolutions * T)))
    tables = case.tables
    if case.loads == "tables" and tables is None:
        tables = streamtube_tables(defn, [case.wind], case.omega,
                                   points={i.group: len(i.arc) for i in model.info},
                                   model=case.streamtube_model)
    coupling = make_coupling(model, case.loads, case.wind, tables, case.frame,
                             case.h if h is None else h, case.unsteady, case.flow_curvature,
                             case.streamtube_model)
    if case.secondary_rotors:
        coupling = SecondaryRotorCoupling(coupling, model, coupling.wind)
    return defn, model, coupling


def imposed_rotation_torque(case: TorqueCase = TorqueCase(), progress=None) -> TorqueResult:
    """Run D2.6's procedure (module docstring) for ``case``. ``progress(message)`` is called
    once per revolution. A run that diverges returns what it computed with ``status`` set."""
    t_wall = _time.time()
    T = 2 * np.pi / case.omega
    n_rev = max(1, int(round(T / case.h)))
    defn, model, coupling = _build(case, T / n_rev)
    # a step that divides the revolution exactly: whole-revolution means then sample the
    # periodic signal over exactly one period (with round(T / h) steps of the requested h the
    # window misses or repeats part of a step, 0.2 % of the torque at h = 0.04 s)
    n_rev = max(1, int(round(T / case.h)))
    h = T / n_rev
    T_run = T
    step = _Integrator(coupling, h)
    say = progress or (lambda msg: None)

    def run(duration, integ=True, on_step=None):
        df = model.run(duration, h=h, on_step=on_step or (step if integ else coupling),
                       output_dt=case.output_dt)
        return df.attrs["status"]

    # 1. ramp with raised damping, then lower it revolution by revolution (geometrically):
    # slowly enough that lightly damped modes near a rotor harmonic build up their periodic
    # response instead of starting a beat that decays at the nominal damping
    flexible = case.blade != "rigid" and case.settle_damping > 1
    if flexible:
        model.scale_blade_damping(case.settle_damping)
    status = run(case.ramp_revolutions * T + T_run)
    if flexible:
        for k in range(1, case.settle_revolutions + 1):
            if status != "completed":
                break
            model.scale_blade_damping(case.settle_damping ** (1 - k / case.settle_revolutions))
            status = run(T_run)
            say(f"{case.blade}: settling revolution {k}/{case.settle_revolutions}")
        model.scale_blade_damping(1.0)
    means, thrust_means = [], []
    # 2. whole revolutions until periodic
    while status == "completed" and len(means) < case.max_revolutions:
        step.reset()
        status = run(T_run)
        means.append(step.q_int / (n_rev * h))
        thrust_means.append(step.s_int / (n_rev * h))
        say(f"{case.blade}: imposed revolution {len(means)}/{case.max_revolutions} (periodicity "
            f"checked from {max(case.min_revolutions, case.average_revolutions + 2)}): mean "
            f"torque {means[-1] / 1e3:.1f} kN m")
        if _periodic(means, case):
            break
    periodic = _periodic(means, case)
    if status == "completed" and not periodic:
        k = case.average_revolutions
        spread = (np.ptp(means[-k:]) / abs(np.mean(means[-k:]))) if len(means) >= k else np.nan
        say(f"{case.blade}: not periodic after {len(means)} imposed revolutions (the last "
            f"{k} revolution means spread by {100 * spread:.1f} %)")
    k = min(case.average_revolutions, len(means))
    Q0 = float(np.mean(means[-k:])) if means else float("nan")
    if status == "completed" and means:
        # continue the periodic imposed run to the release phase (same state, one period on)
        lag = release_offset([q for _, q, _ in step.trace], h)
        if lag:
            status = run(lag * h, integ=False)
    imposed_df = model.results()
    t_end = imposed_df["time"].iloc[-1] if len(imposed_df) else 0.0
    tva = torque_vs_azimuth(imposed_df[imposed_df["time"] >= t_end - k * T_run - 1e-9])
    result = TorqueResult(case, Q0, Q0, Q0 * case.omega, float("nan"), float("nan"), 0.0, False,
                          pd.DataFrame(columns=["torque_Nm", "mean_speed_rad_s"]), imposed_df,
                          imposed_df.iloc[0:0], tva, means, 0.0, status, periodic=periodic)
    if status != "completed":
        result.wall_time_s = _time.time() - t_wall
        return result
    # 3. free runs with a constant resistant torque, secant on the mean speed
    saved = model.save_state()
    saved_aero = coupling.save_state()
    n_rec = len(model._records)
    J = float(rotor_mass_properties(defn).loc["rotor", "Izz_kgm2"])
    n_free = int(np.ceil(1.02 * case.free_revolutions * n_rev))   # at least that many turns
    T_free = n_free * h
    # the unknown x: the resistant torque, or the secondary rotors' thrust coefficient (the
    # thrust moment is proportional to it: dQ/dx = slope)
    if case.secondary_rotors:
        ct0 = coupling.thrust_coefficient
        slope = float(np.mean(thrust_means[-k:])) / ct0
        x = Q0 / slope
    else:
        slope, x = 1.0, Q0
    trials, torques = [], []
    free_df = None
    for it in range(case.max_iterations):
        model.restore_state(saved)
        coupling.restore_state(saved_aero)
        if case.secondary_rotors:
            model.release(0.0)
            try:
                coupling.set_thrust_coefficient(x)
            except ValueError as exc:
                status = f"failed: {exc}"
                break
        else:
            model.release(x)
        step.reset()
        status = run(T_free)
        w_mean = step.w_int / T_free
        err = w_mean - case.omega
        Q = step.q_int / T_free if case.secondary_rotors else x
        trials.append((x, w_mean, step.w_max - step.w_min))
        torques.append(Q)
        say(f"{case.blade}: free run {it + 1}/{case.max_iterations} (at most): torque "
            f"{Q / 1e3:.1f} kN m{_knob(case, x)}, mean speed {w_mean:.5f} rad/s "
            f"({100 * err / case.omega:+.3f} %)")
        free_df = model.results().iloc[n_rec:].reset_index(drop=True)
        if status != "completed" or abs(err) <= case.speed_tol * case.omega:
            break
        if len(trials) == 1:
            x = x + 2 * J * err / T_free / slope
        else:
            (x1, w1, _), (x2, w2, _) = trials[-2], trials[-1]
            x = x2 - (w2 - case.omega) * (x2 - x1) / (w2 - w1) if w2 != w1 else x2
    if not trials:
        result.status = status
        result.wall_time_s = _time.time() - t_wall
        return result
    _, wf, ripple = trials[-1]
    Qf = torques[-1]
    if free_df is not None and len(free_df) > 2:
        result.speed_drift_rad_s2 = float(np.polyfit(free_df["time"], free_df["rotorSpeed"], 1)[0])
    result.mean_torque_nm, result.power_w = Qf, Qf * case.omega
    result.mean_speed_rad_s, result.speed_ripple_rad_s = wf, ripple
    result.revolutions = wf * T_free / (2 * np.pi)
    result.converged = (periodic and status == "completed"
                        and abs(wf - case.omega) <= case.speed_tol * case.omega)
    result.iterations = pd.DataFrame(
        [(q, *t) for q, t in zip(torques, trials)],
        columns=["torque_Nm", "thrust_coefficient" if case.secondary_rotors else "knob",
                 "mean_speed_rad_s", "speed_ripple_rad_s"]).drop(columns="knob",
                                                                 errors="ignore")
    if case.secondary_rotors:
        result.secondary = _secondary_summary(coupling, free_df, Qf)
    result.free = free_df
    result.status = status
    if status == "completed" and case.ripple_revolutions:
        # a failure here leaves the torque result as it is: only the ripple is missing
        law = None if case.secondary_rotors else GeneratorLaw(coupling, Qf, case.omega)
        (result.ripple_status, result.ripple_damping_used,
         result.ripple_run) = ripple_run(case, model, coupling, run, T, say, law)
        if result.ripple_status == "completed":
            result.periodic_ripple_rad_s = periodic_ripple(result.ripple_run)
            result.ripple_mean_speed_rad_s = _mean(result.ripple_run, "rotorSpeed")
        elif result.ripple_status.startswith("interrupted"):
            result.status = result.ripple_status     # the user stopped the run: say so
    result.wall_time_s = _time.time() - t_wall
    return result


def _knob(case, x) -> str:
    return f" (secondary thrust coefficient {x:.4f})" if case.secondary_rotors else ""


def _secondary_summary(coupling, free: pd.DataFrame, thrust_torque: float) -> dict:
    """The tuned operating point and the final free run's means of the secondary rotors: total
    electrical power [W], thrust moment [N m] (``thrust_torque``, integrated every step), per
    rotor spin [rad/s], thrust [N] and gyroscopic moment [N m] (of the records)."""
    names = [r.name for r in coupling.rotors.rotors]
    out = coupling.operating_point()
    out["power_W"] = float(sum(free[f"secondaryPower_{n}"].mean() for n in names))
    out["aero_power_W"] = float(sum(free[f"secondaryAeroPower_{n}"].mean() for n in names))
    out["thrust_torque_Nm"] = float(thrust_torque)
    for key, col in (("spin_rad_s", "secondarySpeed"), ("thrust_N", "secondaryThrust"),
                     ("gyro_moment_Nm", "secondaryGyroMoment")):
        out[key] = {n: float(free[f"{col}_{n}"].mean()) for n in names}
    return out


def _mean(df, col):
    return float(df[col].mean()) if df is not None and col in df else float("nan")


def torque_vs_azimuth(df: pd.DataFrame, bin_deg: float = 5.0) -> pd.DataFrame:
    """Mean rotor torque [N m] (and outward and vertical tip displacements [m]) in azimuth bins
    of D2.6's azimuth (``rotorAzimuth_d26``) over the records of ``df``."""
    if df.empty:
        return pd.DataFrame(columns=["azimuth_d26_deg", "driveTorque"])
    cols = ["driveTorque"] + [c for c in df.columns if c.startswith(("tipOutward_", "tipUp_"))]
    out = azimuth_bins(df, cols, azimuth="rotorAzimuth_d26", bin_deg=bin_deg)
    out = out.rename(columns={"azimuth_deg": "azimuth_d26_deg"}).drop(columns="count")
    out.attrs["units"] = {"azimuth_d26_deg": "deg", "driveTorque": "N m",
                          **{c: "m" for c in cols[1:]}}
    return out


def compare_blade_models(models=("rigid", "cms"), variants=(None,), progress=None,
                         **case_kwargs) -> tuple[pd.DataFrame, dict]:
    """Run the procedure for each blade model and variant; returns (table, results by label)
    as :func:`compare_cases`."""
    return compare_cases([TorqueCase(blade=m, variant=v, **case_kwargs) for v in variants
                          for m in models], progress)


def compare_cases(cases, progress=None) -> tuple[pd.DataFrame, dict]:
    """Run the procedure for each :class:`TorqueCase`; returns (table, results by label
    'model' or 'model (variant)').

    The table has one row per run: torque, power, mean speed, ripple, revolutions, mean
    outward (radial) tip displacement of blades upper1 and lower1 over the final free run, and
    the power change against the first row."""
    rows, results = [], {}
    for case in cases:
        m = case.blade
        label = m if case.variant is None else f"{m} ({case.variant})"
        res = imposed_rotation_torque(case, progress)
        results[label] = res
        stop = res.status.startswith("interrupted")    # Ctrl-C: no further cases
        s = res.summary()
        free = res.free
        rows.append({"model": label, "mean_torque_Nm": s["mean_torque_Nm"],
                     "power_W": s["power_W"], "mean_speed_rad_s": s["mean_speed_rad_s"],
                     "speed_ripple_rad_s": s["speed_ripple_rad_s"],
                     "periodic_ripple_rad_s": s["periodic_speed_ripple_rad_s"],
                     "revolutions": s["revolutions"], "converged": s["converged"],
                     "periodic": s["periodic"], "tip_out_upper_m": _mean(free, "tipOutward_upper1"),
                     "tip_out_lower_m": _mean(free, "tipOutward_lower1"),
                     "wall_time_s": s["wall_time_s"]})
        if stop:
            break
    df = pd.DataFrame(rows)
    df["power_change_pct"] = 100 * (df["power_W"] / df["power_W"].iloc[0] - 1)
    df.attrs["units"] = {"mean_torque_Nm": "N m", "power_W": "W", "mean_speed_rad_s": "rad/s",
                         "speed_ripple_rad_s": "rad/s", "periodic_ripple_rad_s": "rad/s",
                         "tip_out_upper_m": "m",
                         "tip_out_lower_m": "m", "wall_time_s": "s", "power_change_pct": "%"}
    return df, results
