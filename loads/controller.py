"""Closed-loop control of a HAWT: generator torque and collective pitch.

The built-in baseline (:class:`BaselineController`) is the classic variable-speed,
pitch-regulated controller (Jonkman et al., NREL/TP-500-38060, ch. 7; the gain scheduling as
ROSCO tunes it): below rated the generator torque follows k omega^2 with region 1.5 and 2.5
transitions, above rated constant power (or torque), and a gain-scheduled PI loop on the
filtered speed drives the collective pitch. Its gains come from the steady BEM
(:func:`tune_baseline`). :class:`loads.discon.DisconController` runs a Bladed-style shared
library through the same interface.

Speeds are on the low-speed (rotor) side [rad/s] unless named generator; the generator torque
[N m] is the drive torque of :mod:`turbines.structure.drive` (positive takes power out);
pitch [deg] is positive towards feather, as the IWT-7.5-164 report and the model use it.
"""
from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import os
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np

from aero.bem import RotorGeometry, solve
from aero.operating import operating_curve
from turbines import load_turbine, resolve
from turbines.channels import Channel, ChannelSet
from turbines.structure.mass import rotor_inertia

from .config import ControllerConfig

#: the pitch step [deg] and relative speed step of the finite-difference sensitivities
PITCH_STEP_DEG, SPEED_STEP = 0.5, 0.01


@dataclass(frozen=True)
class BaselineTuning:
    """Gains and set points of the baseline controller (rotor side, SI units).

    k_opt [N m s^2]: region-2 torque gain, the aerodynamic torque over omega^2 at the optimal
    tip-speed ratio and fine pitch; omega_min, omega_rated [rad/s]; rated_torque [N m] =
    rated power / (efficiency omega_rated); fine_pitch_deg; inertia [kg m^2] of the rotor and
    generator about the shaft; schedule_pitch_deg with kp [s] and ki [-] (pitch rad per rad/s
    of speed error and per rad of its integral) and the sensitivities dq_dpitch [N m/rad] and
    dq_domega [N m s/rad] they came from; operating table (wind [m/s], speed [rad/s], pitch
    [deg]) of the steady curve, for initial conditions.
    """

    k_opt: float
    omega_min: float
    omega_rated: float
    rated_power_w: float
    rated_torque: float
    efficiency: float
    fine_pitch_deg: float
    inertia: float
    gearbox_ratio: float
    schedule_pitch_deg: np.ndarray
    kp: np.ndarray
    ki: np.ndarray
    dq_dpitch: np.ndarray
    dq_domega: np.ndarray
    operating: tuple

    def gains(self, pitch_deg: float) -> tuple[float, float]:
        """(kp [s], ki [-]) at the current pitch [deg] (held beyond the table's ends)."""
        p = self.schedule_pitch_deg
        return float(np.interp(pitch_deg, p, self.kp)), float(np.interp(pitch_deg, p, self.ki))

    def initial(self, wind: float) -> tuple[float, float]:
        """(rotor speed [rad/s], pitch [deg]) of the steady curve at hub ``wind`` [m/s]."""
        v, w, p = self.operating
        return float(np.interp(wind, v, w)), float(np.interp(wind, v, p))


def tune_baseline(defn, control: ControllerConfig = ControllerConfig()) -> BaselineTuning:
    """Gains from the steady BEM of ``defn`` (a HAWT definition).

    The rotor speed obeys J d(omega)/dt = Q_aero - Q_gen. Linearised about an above-rated
    point, d(Q_aero) = dQ/domega d(omega) + dQ/dpitch d(pitch), with constant power
    d(Q_gen) = -(Q_gen / omega) d(omega). The PI law d(pitch) = kp e + ki int(e), e the speed
    error, closes the loop as s^2 + 2 zeta omega_n s + omega_n^2 with
    ki = -J omega_n^2 / (dQ/dpitch) and kp = -(2 zeta omega_n J + A) / (dQ/dpitch),
    A = dQ/domega + Q_gen / omega (constant torque: A = dQ/domega), at every point of the
    steady curve from rated to cut-out (the schedule's pitch axis)."""
    op = defn.operation
    rotor = RotorGeometry.from_turbine(defn)
    winds = np.arange(op.cut_in_wind_m_s, op.cut_out_wind_m_s + 1e-9, 1.0)
    points, summary = operating_curve(defn, winds, rotor)
    fine = summary["fine_pitch_deg"]
    w_r, eta = op.rated_rotor_speed_rpm * np.pi / 30, op.efficiency
    q_rated = op.rated_power_w / (eta * w_r)
    lam, R = summary["optimal_tsr"], summary["tip_radius_m"]
    v8 = 8.0
    w8 = lam * v8 / R
    k_opt = solve(rotor, v8, w8, np.radians(fine)).torque / w8**2
    J = rotor_inertia(defn)
    dt = defn.drivetrain
    if dt is not None and dt.flexible:
        J += dt.rotor_side_generator_inertia_kgm2
    v_rated = summary["rated_wind_m_s"]
    sched = [(v_rated, fine)] + [(p["wind_speed_m_s"], p["pitch_deg"]) for p in points
                                 if p["wind_speed_m_s"] > v_rated]
    pitch, dqp, dqw = [], [], []
    dp = np.radians(PITCH_STEP_DEG)
    for v, p_deg in sched:
        p = np.radians(p_deg)
        dqp.append((solve(rotor, v, w_r, p + dp).torque - solve(rotor, v, w_r, p - dp).torque)
                   / (2 * dp))
        dqw.append((solve(rotor, v, w_r * (1 + SPEED_STEP), p).torque
                    - solve(rotor, v, w_r * (1 - SPEED_STEP), p).torque) / (2 * SPEED_STEP * w_r))
        pitch.append(p_deg)
    dqp, dqw = np.array(dqp), np.array(dqw)
    wn, zeta = control.pitch_frequency_rad_s, control.pitch_damping
    A = dqw + (q_rated / w_r if control.above_rated == "power" else 0.0)
    ki = -J * wn**2 / dqp
    kp = -(2 * zeta * wn * J + A) / dqp
    table = (np.array([p["wind_speed_m_s"] for p in points]),
             np.array([p["rotor_speed_rpm"] for p in points]) * np.pi / 30,
             np.array([p["pitch_deg"] for p in points]))
    return BaselineTuning(
        k_opt=float(k_opt), omega_min=op.min_rotor_speed_rpm * np.pi / 30, omega_rated=w_r,
        rated_power_w=op.rated_power_w, rated_torque=q_rated, efficiency=eta,
        fine_pitch_deg=float(fine), inertia=J,
        gearbox_ratio=dt.gearbox_ratio if dt is not None else 1.0,
        schedule_pitch_deg=np.array(pitch), kp=kp, ki=ki, dq_dpitch=dqp, dq_domega=dqw,
        operating=table)


#: bump when :func:`tune_baseline` changes what it computes (invalidates the disk cache)
TUNING_VERSION = 1


def _cache_file(turbine: str, variant: str | None, control: ControllerConfig) -> Path:
    """The tuning's cache file: a hash of every file of the definition folder, the variant,
    the settings that enter the gains and :data:`TUNING_VERSION`."""
    folder = resolve(turbine).parent
    h = hashlib.sha256(f"{TUNING_VERSION}|{variant}|{control.pitch_frequency_rad_s!r}|"
                       f"{control.pitch_damping!r}|{control.above_rated}".encode())
    for f in sorted(folder.rglob("*")):
        if f.is_file():
            h.update(f.relative_to(folder).as_posix().encode())
            h.update(f.read_bytes())
    root = Path(os.environ.get("FLEXROTOR_CACHE") or Path.home() / ".cache" / "flexrotor")
    return root / f"tuning-{h.hexdigest()[:20]}.json"


@lru_cache(maxsize=8)
def cached_tuning(turbine: str, variant: str | None, control: ControllerConfig
                  ) -> BaselineTuning:
    """:func:`tune_baseline` once per turbine definition (its files' content), variant and
    gain settings: in memory, and on disk under ``$FLEXROTOR_CACHE`` (default
    ``~/.cache/flexrotor``) so that batch workers and later runs skip the steady BEM sweep
    (about 30 s for the IWT-7.5-164)."""
    path = _cache_file(turbine, variant, control)
    try:
        data = json.loads(path.read_text())
        data["operating"] = tuple(np.array(a) for a in data["operating"])
        return BaselineTuning(**{k: np.array(v) if isinstance(v, list) else v
                                 for k, v in data.items()})
    except (OSError, ValueError, TypeError, KeyError):
        pass
    tuning = tune_baseline(load_turbine(turbine, variant), control)
    data = {k: (v.tolist() if isinstance(v, np.ndarray) else v)
            for k, v in dataclasses.asdict(tuning).items()}
    data["operating"] = [a.tolist() for a in tuning.operating]
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(f".{os.getpid()}.tmp")
        tmp.write_text(json.dumps(data))
        os.replace(tmp, path)                 # atomic: parallel workers never read half
    except OSError:                           # a read-only home: tune again next time
        pass
    return tuning


def _clip(x: float, lo: float, hi: float) -> float:
    """np.clip of one float (a NaN stays NaN), without numpy's per-call cost in the
    controller step."""
    y = lo if float(x) < lo else float(x)       # minimum(maximum(x, lo), hi), as numpy
    return hi if y > hi else y


class PitchActuator:
    """Collective pitch [deg] of a second-order actuator (natural frequency ``omega`` [rad/s],
    damping ratio ``zeta`` < 1) following a command held between controller samples: the
    closed-form response, so the pitch bearings read a smooth pitch (continuous rate) at any
    time within the step. A pitch that kinked at every sample would jolt the blades' pitch
    acceleration, which the mid-step load prediction then amplifies."""

    def __init__(self, pitch_deg: float, omega: float, zeta: float = 0.7):
        self.omega, self.zeta = float(omega), float(zeta)
        self.t0, self.p0, self.v0, self.cmd = 0.0, float(pitch_deg), 0.0, float(pitch_deg)
        self._last = None

    def state(self, t: float) -> tuple[float, float]:
        """(pitch [deg], pitch rate [deg/s]) at ``t`` [s] (held before the last command)."""
        if self._last is not None and self._last[0] == t:   # every blade's bearing asks
            return self._last[1]
        tau = max(t - self.t0, 0.0)
        w, z = self.omega, self.zeta
        wd = w * math.sqrt(1.0 - z * z)
        x0 = self.p0 - self.cmd
        b = (self.v0 + z * w * x0) / wd
        e, c, s = math.exp(-z * w * tau), math.cos(wd * tau), math.sin(wd * tau)
        x = e * (x0 * c + b * s)
        v = e * ((b * wd - z * w * x0) * c - (x0 * wd + z * w * b) * s)
        self._last = (t, (self.cmd + x, v))
        return self._last[1]

    def __call__(self, t: float) -> float:
        return self.state(t)[0]

    def command(self, t: float, pitch_deg: float) -> None:
        self.p0, self.v0 = self.state(t)
        self.t0, self.cmd = float(t), float(pitch_deg)
        self._last = None


class Controller:
    """What every controller shares: sampling, the pitch actuator, measurements and channels.

    Subclasses implement :meth:`compute` (measurements -> (generator torque [N m], pitch
    command [deg])). ``pitch_deg`` is the function of time the model's pitch bearings follow.
    """

    CHANNELS = ChannelSet([
        Channel("generatorTorqueDemand", "N m", "controller's generator torque (rotor side)"),
        Channel("pitchDemand", "rad", "controller's collective pitch command"),
        Channel("electricalPower", "W", "efficiency x generator torque x speed"),
        Channel("controlSpeedFiltered", "rad/s", "the controller's filtered rotor speed"),
        Channel("controlRegion", "-", "1.5, 2, 2.5 or 3 (baseline); 0 for DISCON"),
    ])

    def __init__(self, pitch0_deg: float, omega0: float, efficiency: float,
                 control: ControllerConfig):
        self.sample_time = control.sample_time_s
        self.efficiency = efficiency
        self.actuator = PitchActuator(pitch0_deg, 2 * np.pi * control.actuator_frequency_hz,
                                      control.actuator_damping)
        self.torque, self.pitch_cmd, self.speed_f, self.region = 0.0, pitch0_deg, omega0, 0.0
        self._next = None
        self.wind = None            # hub wind speed [m/s] as a function of time (optional)

    def pitch_deg(self, t: float) -> float:
        return self.actuator(t)

    def update(self, model, t: float) -> None:
        """Sample at the step's start ``t`` [s] when a controller step is due, then command
        the generator torque and the pitch."""
        h = model.step_size
        if self.sample_time is None:
            self.sample_time = h or 0.02
        if self._next is not None and t < self._next - 1e-6 * self.sample_time:
            return
        self._next = t + self.sample_time
        omega = model.drive_speed()
        meas = {"time": t, "rotor_speed": omega, "pitch_deg": self.actuator(t),
                "generator_torque": self.torque,
                "wind": self.wind(t) if self.wind is not None else 0.0}
        q, p = self.compute(meas, self.sample_time)
        self.torque, self.pitch_cmd = float(q), float(p)
        model.drive.command_torque(self.torque)
        self.actuator.command(t, self.pitch_cmd)

    def compute(self, meas: dict, dt: float) -> tuple[float, float]:  # pragma: no cover
        raise NotImplementedError

    def channels(self, model) -> dict:
        omega = model.drive_speed()
        return self.CHANNELS.with_units({
            "generatorTorqueDemand": self.torque, "pitchDemand": np.radians(self.pitch_cmd),
            "electricalPower": self.efficiency * self.torque * omega,
            "controlSpeedFiltered": self.speed_f, "controlRegion": self.region})


class BaselineController(Controller):
    """The baseline controller (module docstring) with ``tuning`` and ``control`` settings,
    starting at rotor speed ``omega0`` [rad/s] and pitch ``pitch0_deg``."""

    def __init__(self, tuning: BaselineTuning, control: ControllerConfig, omega0: float,
                 pitch0_deg: float):
        super().__init__(pitch0_deg, omega0, tuning.efficiency, control)
        self.tuning, self.control = tuning, control
        self.integral = pitch0_deg          # the PI integrator [deg]
        self.torque = self.torque_law(omega0, pitch0_deg)

    def torque_law(self, omega: float, pitch_deg: float) -> float:
        """Generator torque [N m] at filtered speed ``omega`` [rad/s] and pitch [deg]: region
        3 (constant power or torque) once the pitch has left fine by ``region_3_pitch_deg``
        or the speed reaches rated; else max(k omega^2, the 2.5 line), with the 1.5 line
        from zero at the minimum speed."""
        tu, c = self.tuning, self.control
        w_r = tu.omega_rated
        if omega >= w_r or pitch_deg >= tu.fine_pitch_deg + c.region_3_pitch_deg:
            self.region = 3.0
            if c.above_rated == "power":
                return tu.rated_power_w / (tu.efficiency * max(omega, 1e-6))
            return tu.rated_torque
        w15 = tu.omega_min * (1 + c.region_15_margin)
        if omega <= tu.omega_min:
            self.region = 1.0
            return 0.0
        if omega < w15:
            self.region = 1.5
            return tu.k_opt * w15**2 * (omega - tu.omega_min) / (w15 - tu.omega_min)
        sync = w_r / (1 + c.transition_slip)
        line = tu.rated_torque * (omega - sync) / (0.99 * w_r - sync)
        q = tu.k_opt * omega**2
        self.region = 2.5 if line > q else 2.0
        return max(q, line)

    def compute(self, meas: dict, dt: float) -> tuple[float, float]:
        tu, c = self.tuning, self.control
        a = 1.0 - np.exp(-2 * np.pi * c.speed_filter_hz * dt)       # first-order low-pass
        self.speed_f += a * (meas["rotor_speed"] - self.speed_f)
        pitch = meas["pitch_deg"]
        # torque: the law, then the rate and range limits
        q = self.torque_law(self.speed_f, pitch)
        q_max = 1.1 * tu.rated_torque
        step = c.torque_rate * tu.rated_torque * dt
        q = _clip(q, max(0.0, self.torque - step), min(q_max, self.torque + step))
        # pitch: gain-scheduled PI on the speed error with an anti-windup integrator
        e = self.speed_f - tu.omega_rated
        kp, ki = tu.gains(pitch)
        lo, hi = tu.fine_pitch_deg, c.max_pitch_deg
        self.integral = _clip(self.integral + math.degrees(ki * e * dt), lo, hi)
        cmd = _clip(self.integral + math.degrees(kp * e), lo, hi)
        rate = c.max_pitch_rate_deg_s * dt
        cmd = _clip(cmd, self.pitch_cmd - rate, self.pitch_cmd + rate)
        return q, cmd


class ControlLoop:
    """The model's pre-step update with a controller: the controller samples the state at the
    step's start and commands torque and pitch, then the aerodynamic coupling (if any) runs.
    ``channels`` joins both."""

    def __init__(self, controller: Controller, coupling=None):
        self.controller, self.coupling = controller, coupling
        wind = getattr(coupling, "wind", None)
        if wind is not None:
            controller.wind = wind.hub_speed

    def __call__(self, model, t: float) -> None:
        self.controller.update(model, t - model.step_size)
        if self.coupling is not None:
            self.coupling(model, t)

    def channels(self, model) -> dict:
        out = self.coupling.channels(model) if self.coupling is not None else {}
        out.update(self.controller.channels(model))
        return out

    def save_state(self):
        return self.coupling.save_state() if self.coupling is not None else None

    def restore_state(self, saved) -> None:
        if self.coupling is not None:
            self.coupling.restore_state(saved)

