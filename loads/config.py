"""The run configuration: one typed tree for a simulation, whether it comes from Python, a YAML
case file or the command line.

```yaml
name: iwt-11                        # sweeps append their values
turbine: {name: iwt-7.5-164, variant: null}    # shipped name or definition folder
structure:
  blade: {model: cms, n_modes: 8}   # turbines.structure.bodies.BodyOptions, every field
  tower: {model: cms}               # HAWT; model: rigid holds the nacelle fixed
  gravity: true
drive:                              # the rotor degree of freedom, both turbine kinds
  mode: imposed                     # imposed | free (torque law) | parked
  speed_rpm: 10.0                   # default: the definition's rated (HAWT) / design speed
  ramp_s: 0.0
  torque_nm: 0.0                    # free: Q = torque_nm + torque_k_nm_s2 * omega^2 [N m]
  pitch_deg: 0.0                    # HAWT: fixed pitch, or pitch_file (CSV time_s, pitch_deg)
wind: {kind: uniform, speed_m_s: 11.0}         # uniform | shear | step | file
aero:                               # none | bem (HAWT) | tabulated | streamtube (VAWT)
  model: bem
  inflow: oye
  bem: {high_induction: buhl, skewed_wake: false}   # aero.bem.BEMOptions, every field
outputs: {dt_s: 0.1, channels: []}  # empty: every channel
procedure: {kind: simulate}         # simulate | imposed-rotation-torque | rigid-vs-flexible
duration_s: 60.0
time_step_s: 0.02
```

:func:`turbines.typed.Config.from_dict` rejects unknown keys with their dotted path;
``as_dict`` reads back to an equal object. Rules that need the turbine (kind-specific models)
are checked by :func:`check_for_turbine`, before anything is simulated.
"""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from aero.bem import BEMOptions
from aero.coupling import INFLOW_MODELS
from aero.unsteady import UNSTEADY_MODELS
from aero.vawt import STREAMTUBE_MODELS
from turbines import resolve
from turbines.errors import DefinitionError
from turbines.registry import Registry
from turbines.structure.bodies import BodyOptions, PointMass
from turbines.structure.drive import Drive
from turbines.structure.simulation import is_step_multiple, output_steps
from turbines.typed import Config, option

from .turbulence import iec_class

#: aerodynamic load sources (couplings) by turbine kind; :mod:`loads.build` registers builders
COUPLINGS = Registry("aerodynamic load model")
COUPLINGS.register("none", {"hawt", "vawt"}, "no aerodynamic loads")
COUPLINGS.register("bem", {"hawt"}, "live blade-element momentum loads (HAWT)")
COUPLINGS.register("tabulated", {"vawt"}, "azimuth x wind tables of fn, ft, m (VAWT, D2.6)")
COUPLINGS.register("streamtube", {"vawt"}, "live streamtube loads (VAWT)")
#: closed-loop controllers for the drive (:mod:`loads.controller`)
CONTROLLERS = Registry("controller")
CONTROLLERS.register("baseline", None, "built-in variable-speed, pitch-regulated controller "
                     "tuned from the steady aerodynamics")
CONTROLLERS.register("discon", None, "a Bladed-style DISCON shared library (e.g. ROSCO)")
PROCEDURES = ("simulate", "imposed-rotation-torque", "rigid-vs-flexible")
#: ADAMS' default modal damping for flexible bodies (1 % below 100 Hz), as D2.6 used ADAMS
XROTOR_DAMPING = {k: 0.01 for k in ("flap", "edge", "torsion", "axial", "other")}


@dataclass(frozen=True)
class TurbineRef(Config):
    """Which turbine: a shipped name or a definition folder, and a variant of it."""

    name: str = option("iwt-7.5-164", doc="shipped turbine name or definition folder")
    variant: str | None = option(None, doc="variant of the definition (e.g. stiff)")


@dataclass(frozen=True)
class StructureConfig(Config):
    """Body models of blades and tower and the structural solver settings."""

    blade: BodyOptions = option(BodyOptions(model="cms"), doc="blade body model and options")
    tower: BodyOptions = option(BodyOptions(model="cms"),
                                doc="tower body (HAWT); model rigid holds the nacelle fixed")
    gravity: bool = option(True, doc="gravity on every body")
    spectral_radius: float = option(0.6, ge=0.0, le=1.0,
                                    doc="generalized-alpha rho_inf (HAWT)")
    threads: int | None = option(None, ge=1, doc="Exudyn threads; default 2 HAWT, 1 VAWT")
    point_masses: tuple[PointMass, ...] = option((), doc="HAWT: point masses on every blade "
                                                 "(arc_m, mass_kg, chord_offset_m aft)")
    secondary_rotors: bool = option(False, doc="VAWT: spinning secondary rotors at the tips of "
                                    "the groups that define one (X-Rotor lower blades); their "
                                    "thrust is the rotor's resistant torque")
    cross_arm: BodyOptions | None = option(None, doc="VAWT: the definition's flexible cross "
                                           "arm (cms or beam body); None: rigid (D2.6)")
    vawt_tower: bool = option(False, doc="VAWT: the definition's tower (body model of "
                              "`tower`, cms or beam) under the rotor's bearing; off: the "
                              "bearing on the ground (D2.6)")

    def _check(self):
        for name in ("blade", "tower"):
            if getattr(self, name).model == "ancf":
                raise DefinitionError("ancf bodies cannot be time-integrated (Exudyn 1.13); use "
                                      "rigid, cms or beam", None, f"{name}.model", "ancf")


@dataclass(frozen=True)
class ControllerConfig(Config):
    """Settings of the closed-loop controllers (:mod:`loads.controller`). The baseline's gains
    are tuned from the steady aerodynamics; the DISCON controller reads its own parameter
    file."""

    sample_time_s: float | None = option(None, gt=0.0, unit="s",
                                         doc="controller step; default the time step")
    speed_filter_hz: float = option(0.25, gt=0.0, unit="Hz",
                                    doc="corner of the first-order low-pass on the measured "
                                        "generator speed")
    pitch_frequency_rad_s: float = option(0.3, gt=0.0, unit="rad/s",
                                          doc="natural frequency of the closed speed loop "
                                              "above rated (gain scheduling target; 0.6, "
                                              "Jonkman's 5 MW value, limit-cycled the "
                                              "flexible IWT-7.5-164 at 14-16 m/s)")
    pitch_damping: float = option(0.7, gt=0.0, doc="damping ratio of the closed speed loop")
    max_pitch_rate_deg_s: float = option(8.0, gt=0.0, unit="deg/s", doc="pitch rate limit")
    max_pitch_deg: float = option(90.0, le=90.0, unit="deg", doc="pitch range top")
    actuator_frequency_hz: float = option(1.0, gt=0.0, unit="Hz",
                                          doc="pitch actuator: second-order natural frequency")
    actuator_damping: float = option(0.7, gt=0.0, lt=1.0, doc="pitch actuator damping ratio")
    above_rated: str = option("torque", choices=("torque", "power"),
                              doc="generator torque above rated: constant torque or power "
                                  "(constant power limit-cycled the flexible IWT at 18 m/s, "
                                  "docs/load-cases.md)")
    transition_slip: float = option(0.1, gt=0.0, lt=1.0,
                                    doc="region 2.5: the torque line reaches rated torque at "
                                        "99 % of rated speed from zero at rated / (1 + slip)")
    region_15_margin: float = option(0.1, gt=0.0, lt=1.0,
                                     doc="region 1.5 spans min speed .. (1 + margin) x min")
    region_3_pitch_deg: float = option(1.0, ge=0.0, unit="deg",
                                       doc="pitch above fine that switches the torque to its "
                                           "above-rated law")
    torque_rate: float = option(0.35, gt=0.0, unit="1/s",
                                doc="torque rate limit, fraction of rated torque per second")
    library: str | None = option(None, doc="discon: controller shared library (.so/.dll)")
    parameter_file: str | None = option(None, doc="discon: the library's input file "
                                        "(ROSCO: DISCON.IN)")


@dataclass(frozen=True)
class DriveConfig(Drive):
    """The rotor drive (:class:`turbines.structure.drive.Drive`, both turbine kinds) plus the
    pitch and the controller slot."""

    pitch_deg: float = option(0.0, unit="deg", doc="HAWT: fixed collective pitch")
    pitch_file: str | None = option(None, doc="HAWT: CSV with time_s, pitch_deg (instead)")
    controller: str | None = option(None, choices=CONTROLLERS,
                                    doc="HAWT closed-loop controller of generator torque and "
                                        "collective pitch (drive.mode free)")
    control: ControllerConfig = option(ControllerConfig(), doc="controller settings")

    def _check(self):
        super()._check()
        if self.controller is not None:
            if self.mode != "free":
                raise DefinitionError("a controller drives a free rotor: set drive.mode: free",
                                      None, "mode", self.mode)
            if self.pitch_file is not None:
                raise DefinitionError("the controller sets the pitch; drop the pitch series",
                                      None, "pitch_file", self.pitch_file)
            if self.pitch_deg != 0.0:
                raise DefinitionError("the controller sets the pitch (it starts on the steady "
                                      "curve); drop pitch_deg", None, "pitch_deg",
                                      self.pitch_deg)
        if self.controller == "discon" and not self.control.library:
            raise DefinitionError("the discon controller needs control.library", None,
                                  "control.library", None)


@dataclass(frozen=True)
class WindConfig(Config):
    """Inflow: uniform, power-law shear, a step, a hub-height series from a file (optionally
    with direction and linear-shear columns: the IEC gusts), or turbulent full-field wind from
    a TurbSim .bts file or generated (Mann model, the run's ``seed``)."""

    kind: str = option("uniform", choices=("uniform", "shear", "step", "file", "turbulent",
                                           "gust"))
    speed_m_s: float = option(11.0, ge=0.0, unit="m/s", doc="hub-height wind speed")
    shear_exponent: float = option(0.0, ge=0.0, doc="power-law exponent (kind shear)")
    step_time_s: float | None = option(None, ge=0.0, unit="s", doc="kind step: when")
    step_to_m_s: float | None = option(None, gt=0.0, unit="m/s", doc="kind step: speed after")
    file: str | None = option(None, doc="kind file: CSV with time_s, speed_m_s and optional "
                              "direction_deg, vertical_shear_m_s, horizontal_shear_m_s (linear "
                              "shear: speed difference across the rotor diameter)")
    turbulence_file: str | None = option(None, doc="kind turbulent: TurbSim .bts file (else "
                                         "generated)")
    turbulence_class: str = option("IB", doc="kind turbulent, generated: IEC class, e.g. IB")
    turbulence_model: str = option("NTM", choices=("NTM", "ETM", "EWM"),
                                   doc="generated: normal, extreme turbulence, or the "
                                       "50-year extreme wind's (sigma = 0.11 V_hub)")
    turbulence_grid: int = option(33, ge=5, doc="generated: points per side of the grid "
                                  "(1.15 rotor diameters wide)")
    gust: str = option("EOG", choices=("EOG", "EDC", "ECD", "EWS-V", "EWS-H"),
                       doc="kind gust: the IEC 61400-1 event (loads.iec.gust_series) on the "
                           "power-law profile; sigma and V_ref from turbulence_class")
    gust_sign: int = option(1, ge=-1, le=1, doc="kind gust: +1 or -1, direction of EDC, ECD "
                            "and EWS")
    gust_start_s: float = option(10.0, ge=0.0, unit="s", doc="kind gust: when it starts")
    direction_deg: float = option(0.0, gt=-90.0, lt=90.0, unit="deg",
                                  doc="HAWT yaw misalignment (wind direction about vertical)")

    def _check(self):
        if self.kind == "step" and (self.step_time_s is None or self.step_to_m_s is None):
            raise DefinitionError("a step needs step_time_s and step_to_m_s", None,
                                  "step_to_m_s" if self.step_time_s is not None
                                  else "step_time_s", None)
        if self.kind == "file" and not self.file:
            raise DefinitionError("kind file needs a file", None, "file", self.file)
        if self.kind in ("turbulent", "gust"):
            iec_class(self.turbulence_class, "turbulence_class")
        if self.gust_sign == 0:
            raise DefinitionError("must be +1 or -1", None, "gust_sign", 0)
        if self.kind == "shear" and self.shear_exponent == 0.0:
            raise DefinitionError("kind shear needs shear_exponent > 0", None, "shear_exponent",
                                  self.shear_exponent)


@dataclass(frozen=True)
class AeroConfig(Config):
    """Aerodynamic loads: the model and every option of it."""

    model: str = option("none", choices=COUPLINGS, doc="load source")
    inflow: str = option("oye", choices=INFLOW_MODELS, doc="BEM induction dynamics")
    dynamic_stall: bool = option(False, doc="BEM: Oye dynamic stall")
    unsteady: str = option("none", choices=UNSTEADY_MODELS,
                           doc="unsteady section aerodynamics of the live loads (bem, "
                               "streamtube): none, attached (Wagner lag, apparent mass) or "
                               "dynamic-stall (and separation dynamics)")
    flow_curvature: bool = option(False, doc="unsteady: the sections also see the rotor's "
                                  "rigid rotation (virtual camber of the curved flow; off: "
                                  "only their motion relative to the turning rotor, as the "
                                  "streamtube and BEM induction assume)")
    bem: BEMOptions = option(BEMOptions(), doc="BEM physics switches")
    midstep: bool = option(True, doc="evaluate loads at mid-step (all live couplings)")
    station_channel_blades: tuple[int, ...] = option((1,), ge=1,
                                                     doc="HAWT: blades with per-station channels")
    table: str | None = option(None, doc="tabulated: load-table CSV (default: generated)")
    table_convention: str = option("flexrotor", choices=("flexrotor", "d26"),
                                   doc="azimuth convention of the table")
    frame: str = option("deformed", choices=("deformed", "undeformed"),
                        doc="VAWT: frames tabulated loads act in")
    streamtube_model: str = option("dms", choices=STREAMTUBE_MODELS,
                                   doc="VAWT streamtube model (live loads and tables)")
    n_slices: int = option(40, ge=2, doc="streamtube: slices over the rotor height")
    n_azimuth: int = option(36, ge=4, doc="streamtube: azimuth points per revolution")
    tolerance: float = option(0.005, gt=0.0, lt=1.0,
                              doc="streamtube: relative change that re-solves the induction")

    def _check(self):
        if self.table is not None and self.model != "tabulated":
            raise DefinitionError("a table needs model: tabulated", None, "table", self.table)
        if self.dynamic_stall and self.model != "bem":
            raise DefinitionError("dynamic stall is part of the BEM coupling (model: bem)", None,
                                  "dynamic_stall", self.dynamic_stall)
        if self.unsteady != "none" and self.model not in ("bem", "streamtube"):
            raise DefinitionError("unsteady section aerodynamics need live loads (model: bem "
                                  "or streamtube)", None, "unsteady", self.unsteady)
        if self.flow_curvature and self.unsteady == "none":
            raise DefinitionError("flow curvature is part of the unsteady section model (set "
                                  "unsteady: attached or dynamic-stall)", None,
                                  "flow_curvature", self.flow_curvature)
        if self.unsteady != "none" and self.dynamic_stall:
            raise DefinitionError("Oye's dynamic stall and the unsteady section model are "
                                  "alternatives (unsteady: dynamic-stall contains it)", None,
                                  "unsteady", self.unsteady)


@dataclass(frozen=True)
class OutputConfig(Config):
    """What is recorded."""

    dt_s: float | None = option(None, gt=0.0, unit="s", doc="channel output interval, a "
                                "whole multiple of the time step; null: 0.05 s rounded to "
                                "whole steps")
    channels: tuple[str, ...] = option((), doc="channel names to keep; empty: all")
    stats_from_s: float | None = option(None, ge=0.0, unit="s",
                                        doc="start of the statistics window; default: after "
                                            "the speed ramp and a settling time, over whole "
                                            "revolutions (loads.runner.stats_window)")
    settle_s: float | None = option(None, ge=0.0, unit="s",
                                    doc="settling time after the ramp left out of the "
                                        "statistics; default two rotor revolutions")
    precision: str = option("float32", choices=("float32", "float64"),
                            doc="stored channel values (time always float64; the summary's "
                                "statistics come from the full-precision values)")


@dataclass(frozen=True)
class ProcedureConfig(Config):
    """What is done with the model: a plain simulation or D2.6's torque extraction
    (:mod:`loads.procedures`; its parameters below, VAWT only)."""

    kind: str = option("simulate", choices=PROCEDURES)
    blade_damping: Mapping[str, float] = option(factory=lambda: dict(XROTOR_DAMPING), ge=0.0,
                                                lt=1.0, doc="blade modal damping during the "
                                                "torque procedures (ADAMS' 1 %, as D2.6)")
    ramp_revolutions: float = option(1.5, ge=0.0)
    settle_damping: float = option(10.0, ge=1.0, doc="damping factor during the settling")
    settle_revolutions: int = option(6, ge=0)
    min_revolutions: int = option(12, ge=1)
    max_revolutions: int = option(40, ge=1)
    periodic_tol: float = option(0.001, gt=0.0, doc="relative change of the periodic mean")
    average_revolutions: int = option(6, ge=1)
    free_revolutions: float = option(5.0, gt=0.0)
    speed_tol: float = option(0.002, gt=0.0, doc="relative free-run speed error accepted")
    max_iterations: int = option(6, ge=1)
    ripple_settle_revolutions: int = option(6, ge=0, doc="periodic ripple: free revolutions "
                                            "run on with graded damping first")
    ripple_damping: float = option(10.0, ge=1.0, doc="periodic ripple: blade damping factor "
                                   "at the start of those (1: nominal throughout)")
    ripple_revolutions: int = option(5, ge=0, doc="periodic ripple: the free revolutions "
                                     "then measured (0: not measured)")
    output_dt_s: float = option(0.05, gt=0.0, unit="s", doc="recorded torque and speed histories")
    compare_models: tuple[str, ...] = option(("rigid",), choices=("rigid", "cms", "beam"),
                                             doc="rigid-vs-flexible: the models beside the "
                                                 "blade's")

    def _check(self):
        if self.min_revolutions < self.average_revolutions:
            raise DefinitionError("must be >= average_revolutions", None, "min_revolutions",
                                  self.min_revolutions)
        if self.max_revolutions < self.min_revolutions:
            raise DefinitionError("must be >= min_revolutions", None, "max_revolutions",
                                  self.max_revolutions)


@dataclass(frozen=True)
class RunConfig(Config):
    """One run: turbine, structure, drive, wind, aerodynamics, outputs, procedure (SI units)."""

    name: str = option("case", doc="case name (sweeps append their values)")
    turbine: TurbineRef = option(TurbineRef())
    structure: StructureConfig = option(StructureConfig())
    drive: DriveConfig = option(DriveConfig())
    wind: WindConfig = option(WindConfig())
    aero: AeroConfig = option(AeroConfig())
    outputs: OutputConfig = option(OutputConfig())
    procedure: ProcedureConfig = option(ProcedureConfig())
    duration_s: float = option(60.0, gt=0.0, unit="s", doc="simulated time (simulate)")
    time_step_s: float | None = option(None, gt=0.0, unit="s",
                                       doc="time step; default per turbine kind and model")
    seed: int | None = option(None, doc="random seed (generated turbulence)")
    dlc: str | None = option(None, doc="the IEC 61400-1 load case this run belongs to (set by "
                             "a dlc: section; post-processing reads its safety factor)")

    def _check(self):
        if self.time_step_s is not None and self.time_step_s > self.duration_s:
            raise DefinitionError("longer than duration_s", None, "time_step_s",
                                  self.time_step_s)
        _check_output_interval(self, self.time_step_s)


#: the longest default step [s] of a HAWT case in attached flow, and of one that needs a finer
#: step (docs/aero-hawt.md, "Default time step": h = 0.04 s against 0.01 s keeps means within
#: 0.1 % and scatter within 1 % in attached flow, wind steps and pitched operation; stall,
#: pitch manoeuvres, beam blades and cases without aerodynamic damping keep 0.02 s)
HAWT_STEP_S = {"attached": 0.04, "fine": 0.02}


def hawt_step_kind(config: RunConfig, definition=None) -> str:
    """'attached' or 'fine': which default step a HAWT case gets. Fine: no live BEM (the
    structure alone, unmeasured at 0.04 s), beam blades, a pitch series (manoeuvres), a parked
    or standing rotor, wind above the definition's rated speed at (near) fine pitch (the
    blades stall), or with a controller above 80 % of rated wind or in a gust (the pitch loop
    at work)."""
    d = config.drive
    if (config.aero.model != "bem" or config.structure.blade.model == "beam"
            or d.pitch_file is not None or d.mode == "parked"
            or d.speed_rpm == 0.0 or d.omega_rad_s == 0.0):
        return "fine"
    op = getattr(definition, "operation", None)
    if op is not None:
        w = config.wind
        wind = max(w.speed_m_s, w.step_to_m_s or 0.0) if w.kind != "file" else w.speed_m_s
        fine_pitch = op.fine_pitch_deg if op.fine_pitch_deg is not None else 0.0
        if d.controller is not None:
            # the pitch loop working in turbulence: rotor-speed and tower-base std 3 % apart
            # at 0.04 s against 0.02 s (18 m/s; 0.2 % at 8 m/s, docs/load-cases.md); gusts
            # of 15 m/s and winds within 20 % of rated reach it too
            if w.kind == "gust" or wind > 0.8 * op.rated_wind_m_s:
                return "fine"
        elif wind > op.rated_wind_m_s and d.pitch_deg < fine_pitch + 2.0:
            return "fine"
    return "attached"


def default_time_step(config: RunConfig, kind: str, definition=None) -> float:
    """The step [s] when none is given. HAWT: :data:`HAWT_STEP_S` by :func:`hawt_step_kind`;
    VAWT 0.04 for tabulated loads on rigid or cms blades, 0.02 for live streamtube loads and
    beam blades (docs/xrotor.md). With an output interval that the step does not divide, the
    largest step below it that does (0.1 s output at 0.04 s: 0.0333 s)."""
    if kind == "hawt":
        h = HAWT_STEP_S[hawt_step_kind(config, definition)]
    else:
        fine = config.aero.model == "streamtube" or config.structure.blade.model == "beam"
        h = 0.02 if fine else 0.04
    dt = config.outputs.dt_s
    if dt is not None and not is_step_multiple(dt, h):
        h = dt / np.ceil(dt / h - 1e-9)
    return float(h)


def _check_output_interval(config: RunConfig, h: float | None, source: str | None = None):
    """The output interval is a whole multiple of the step (uniform output times)."""
    dt = config.outputs.dt_s
    if h is not None and dt is not None and not is_step_multiple(dt, h):
        k = output_steps(dt, h)
        raise DefinitionError(f"must be a whole multiple of the time step {h:g} s (e.g. "
                              f"{k * h:g} s); other intervals give unevenly spaced output "
                              "times", source, "outputs.dt_s", dt)


def check_for_turbine(config: RunConfig, kind: str, source: str | None = None) -> None:
    """Rules that depend on the turbine kind ('hawt' or 'vawt'); raises DefinitionError."""
    def bad(msg, field, value):
        raise DefinitionError(msg, source, field, value)
    if config.procedure.kind == "simulate":
        _check_output_interval(config, config.time_step_s or default_time_step(config, kind),
                               source)
    w = config.wind
    if w.kind == "turbulent" and w.turbulence_file is None and config.seed is None:
        bad("generated turbulence needs a seed (reproducible fields)", "seed", None)
    allowed = [m for m in COUPLINGS if kind in COUPLINGS.get(m)]
    if config.aero.model not in allowed:
        bad(f"not available for a {kind.upper()}; choose one of {allowed}", "aero.model",
            config.aero.model)
    if kind == "vawt":
        if config.wind.kind in ("turbulent", "gust"):
            bad("turbulent wind and IEC gusts are for HAWTs (the VAWT couplings take a hub "
                "speed)", "wind.kind", config.wind.kind)
        if config.drive.controller is not None:
            bad("the controllers are for HAWTs (the X-Rotor's drive is imposed or a torque "
                "law)", "drive.controller", config.drive.controller)
        if config.wind.direction_deg != 0.0:
            bad("a yaw misalignment is for HAWTs", "wind.direction_deg",
                config.wind.direction_deg)
        if config.drive.pitch_file is not None or config.drive.pitch_deg != 0.0:
            bad("the X-Rotor's blade pitch is in its definition", "drive.pitch_deg",
                config.drive.pitch_deg)
        if config.structure.blade.model == "beam" and (config.time_step_s or 0.0) > 0.02:
            bad("beam blades need time_step_s <= 0.02 s", "time_step_s", config.time_step_s)
        if config.structure.vawt_tower and config.structure.tower.model not in ("cms", "beam"):
            bad("a VAWT tower is a cms or beam body", "structure.tower.model",
                config.structure.tower.model)
        if config.structure.cross_arm is not None and \
                config.structure.cross_arm.model not in ("cms", "beam"):
            bad("a cross arm is a cms or beam body", "structure.cross_arm.model",
                config.structure.cross_arm.model)
    else:
        for name in ("secondary_rotors", "vawt_tower", "cross_arm"):
            if getattr(config.structure, name):
                bad("a VAWT option", f"structure.{name}", True)
    if config.procedure.kind != "simulate":
        if kind != "vawt":
            bad("the torque procedures are for VAWT rotors", "procedure.kind",
                config.procedure.kind)
        if config.aero.model == "none":
            bad("the torque procedures need aerodynamic loads", "aero.model", "none")
        if config.wind.kind != "uniform":
            bad("the torque procedures run in steady uniform wind", "wind.kind",
                config.wind.kind)


def check_series(path, column: str, field: str, duration_s: float | None = None) -> None:
    """A time series CSV (``time_s`` and ``column``): finite numbers, strictly increasing time,
    covering ``duration_s`` [s] from t = 0 when given; raises DefinitionError naming the file
    and the column."""
    try:
        df = pd.read_csv(path, comment="#")
    except (OSError, ValueError, pd.errors.ParserError) as exc:
        raise DefinitionError(f"unreadable CSV: {exc}", str(path), field) from None
    for c in ("time_s", column):
        if c not in df.columns:
            raise DefinitionError("missing required column", str(path), c)
        v = pd.to_numeric(df[c], errors="coerce").to_numpy(float)
        bad = np.flatnonzero(~np.isfinite(v))
        if len(bad):
            raise DefinitionError("expected finite numbers", str(path), f"{c}[{bad[0]}]",
                                  df[c].iloc[bad[0]])
    t = df["time_s"].to_numpy(float)
    if len(t) < 2 or np.any(np.diff(t) <= 0):
        k = int(np.flatnonzero(np.diff(t) <= 0)[0]) + 1 if len(t) >= 2 else 0
        raise DefinitionError("time must increase strictly (at least two rows)", str(path),
                              f"time_s[{k}]", float(t[k]) if len(t) else None)
    if duration_s is not None and (t[0] > 1e-9 or t[-1] < duration_s - 1e-9):
        raise DefinitionError(f"the series covers {t[0]:g}..{t[-1]:g} s; the run needs "
                              f"0..{duration_s:g} s", str(path), "time_s")


def resolve_paths(config: RunConfig, folder: Path, source: str | None = None) -> RunConfig:
    """Relative file paths (turbine folder, wind and pitch series, load table) made absolute
    against ``folder`` and checked to exist."""

    def existing(value, field):
        p = Path(value) if Path(value).is_absolute() else folder / value
        if not p.is_file():
            raise DefinitionError("file not found", source, field, str(p))
        return str(p)
    try:
        turbine = resolve(config.turbine.name)
    except DefinitionError:
        turbine = resolve(folder / config.turbine.name)
    changes = {"turbine": config.turbine.replace(name=str(turbine.parent))}
    simulate = config.procedure.kind == "simulate"
    if config.wind.file is not None:
        changes["wind"] = config.wind.replace(file=existing(config.wind.file, "wind.file"))
        check_series(changes["wind"].file, "speed_m_s", "wind.file",
                     config.duration_s if simulate else None)
    if config.drive.pitch_file is not None:
        changes["drive"] = config.drive.replace(
            pitch_file=existing(config.drive.pitch_file, "drive.pitch_file"))
        check_series(changes["drive"].pitch_file, "pitch_deg", "drive.pitch_file",
                     config.duration_s if simulate else None)
    if config.wind.turbulence_file is not None:
        changes["wind"] = changes.get("wind", config.wind).replace(
            turbulence_file=existing(config.wind.turbulence_file, "wind.turbulence_file"))
    if config.aero.table is not None:
        changes["aero"] = config.aero.replace(table=existing(config.aero.table, "aero.table"))
    return config.replace(**changes)

