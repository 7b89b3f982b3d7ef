"""From a :class:`~loads.config.RunConfig` to a model and its aerodynamic coupling: one
``build(config) -> (model, coupling)`` behind one interface for both turbine kinds (the
builders are registered by kind in :data:`TURBINE_KINDS`), and :func:`simulate` to run it.

The coupling is the model's pre-step update (``coupling(model, t)``; ``None`` without
aerodynamics); its ``channels(model)`` method, where it has one, adds aerodynamic channels.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from aero.bem import RotorGeometry
from aero.coupling import UnsteadyBEM
from aero.tables import read_load_tables, streamtube_tables
from turbines import load_turbine
from turbines.errors import DefinitionError
from turbines.registry import Registry
from turbines.structure.hawt import TurbineModel, TurbineOptions
from turbines.structure.vawt import VawtModel, VawtOptions

from .config import RunConfig, check_for_turbine, default_time_step
from .controller import BaselineController, Controller, ControlLoop, cached_tuning
from .discon import DisconController
from .hawt import AeroCoupling, stall_warnings
from .iec import gust_series
from .procedures import TorqueCase
from .secondary import SecondaryRotorCoupling
from .turbulence import FullField, generate_mann, read_bts, turbulence_sigma
from .vawt import StreamtubeCoupling, TabulatedLoads
from .wind import WindField

#: model builders by turbine kind: builder(config, definition) -> (model, coupling)
TURBINE_KINDS = Registry("turbine kind")


def series(path, column):
    """(time [s], values) of a CSV with ``time_s`` and ``column``."""
    df = pd.read_csv(path, comment="#")
    for c in ("time_s", column):
        if c not in df.columns:
            raise DefinitionError("missing required column", path, c)
    return df["time_s"].to_numpy(float), df[column].to_numpy(float)


def build_controller(config, defn, mean_wind: float | None = None
                     ) -> tuple[Controller, float]:
    """The controller of ``config`` (a :class:`~loads.config.RunConfig` with
    ``drive.controller``) for ``defn``, and the rotor speed [rad/s] to start at: the
    configured one, else the steady curve's at the mean hub wind (``mean_wind`` [m/s], default
    the configured speed; the pitch starts there too)."""
    d = config.drive
    tuning = cached_tuning(config.turbine.name, config.turbine.variant, d.control)
    omega0, pitch0 = tuning.initial(config.wind.speed_m_s if mean_wind is None else mean_wind)
    if d.speed_rpm is not None or d.omega_rad_s is not None:
        omega0 = d.speed(defn.operation.rated_rotor_speed_rpm)
    if d.controller == "discon":
        return DisconController(d.control, defn, omega0, pitch0), omega0
    return BaselineController(tuning, d.control, omega0, pitch0), omega0


@TURBINE_KINDS.decorator("hawt")
def build_hawt(config: RunConfig, defn):
    """The HAWT model (:class:`TurbineModel`) and its BEM coupling."""
    d, s = config.drive, config.structure
    pitch, controller = d.pitch_deg, None
    if d.pitch_file is not None:
        t, p = series(d.pitch_file, "pitch_deg")
        pitch = lambda x: float(np.interp(x, t, p))  # noqa: E731
    a = config.aero
    wind = None
    if a.model != "none":       # the wind first: a controller starts at its mean speed
        wind = wind_field(config, defn.layout.hub_height_m, defn.rotor_diameter_m)
    if d.controller is not None:
        mean = wind.field.mean_speed if wind is not None and wind.field is not None else None
        controller, omega0 = build_controller(config, defn, mean)
        pitch, d = controller.pitch_deg, d.replace(speed_rpm=None, omega_rad_s=omega0)
    model = TurbineModel(defn, TurbineOptions(
        blade=s.blade, tower=None if s.tower.model == "rigid" else s.tower, gravity=s.gravity,
        pitch_deg=pitch, spectral_radius=s.spectral_radius, threads=s.threads or 2,
        rotor=d, blade_point_masses=s.point_masses))
    if a.model == "none":
        return model, None if controller is None else ControlLoop(controller)
    rotor = RotorGeometry.from_turbine(defn, arcs=model.load_stations.arc)
    coupling = AeroCoupling(model, UnsteadyBEM(rotor, a.inflow, a.bem,
                                               dynamic_stall=a.dynamic_stall,
                                               unsteady=a.unsteady), wind,
                            midstep=a.midstep, station_blades=a.station_channel_blades,
                            flow_curvature=a.flow_curvature)
    return model, coupling if controller is None else ControlLoop(controller, coupling)


#: optional columns of a wind file beside time_s and speed_m_s (IEC gusts, as OpenFAST's
#: hub-height file): direction [deg], linear shear across the rotor diameter [m/s]
EVENT_COLUMNS = ("direction_deg", "vertical_shear_m_s", "horizontal_shear_m_s")


def wind_field(config: RunConfig, hub_height: float, diameter: float) -> WindField:
    """The HAWT wind of ``config``: uniform, sheared, a step, a hub-height file (with the
    optional :data:`EVENT_COLUMNS`) or turbulent full-field wind (read or generated)."""
    w = config.wind
    direction = np.radians(w.direction_deg)
    if w.kind == "turbulent":
        field = turbulent_field(config, hub_height, diameter)
        return WindField(field.mean_speed, 0.0, hub_height, direction=direction, field=field)
    ts = events = None
    if w.kind == "gust":
        g = gust_series(w.gust, w.gust_sign, w.speed_m_s, w.turbulence_class, diameter,
                        hub_height, w.gust_start_s, config.duration_s)
        ts = (g["time_s"], g["speed_m_s"])
        events = (g["time_s"], np.radians(g["direction_deg"]), g["vertical_shear_m_s"],
                  g["horizontal_shear_m_s"])
    if w.kind == "file":
        ts = series(w.file, "speed_m_s")
        df = pd.read_csv(w.file, comment="#")
        if any(c in df.columns for c in EVENT_COLUMNS):
            cols = []
            for c in EVENT_COLUMNS:
                v = pd.to_numeric(df[c], errors="coerce").to_numpy(float) if c in df else \
                    np.zeros(len(df))
                bad = np.flatnonzero(~np.isfinite(v))
                if len(bad):
                    raise DefinitionError("expected finite numbers", w.file, f"{c}[{bad[0]}]",
                                          df[c].iloc[bad[0]])
                cols.append(v)
            events = (ts[0], np.radians(cols[0]), cols[1], cols[2])
    return WindField(ts[1][0] if ts else w.speed_m_s, w.shear_exponent, hub_height,
                     w.step_time_s, w.step_to_m_s, ts, direction=direction, events=events,
                     diameter=diameter)


def turbulent_field(config: RunConfig, hub_height: float, diameter: float) -> FullField:
    """The full field of a turbulent case: the .bts file (it must cover the run), or Mann
    turbulence generated for the case's seed, hub speed and IEC class and model, on a square
    grid 1.15 rotor diameters wide."""
    w = config.wind
    if w.turbulence_file is not None:
        field = read_bts(w.turbulence_file)
        if not field.periodic and field.duration < config.duration_s - 1e-9:
            raise DefinitionError(f"the field lasts {field.duration:g} s, the run "
                                  f"{config.duration_s:g} s", w.turbulence_file,
                                  "wind.turbulence_file")
        return field
    if config.seed is None:
        raise DefinitionError("generated turbulence needs a seed (reproducible fields)", None,
                              "seed", None)
    if w.turbulence_model == "EWM":
        sigma = 0.11 * w.speed_m_s            # IEC 61400-1 6.3.3.1, turbulent extreme wind
    else:
        sigma = turbulence_sigma(w.speed_m_s, w.turbulence_class, w.turbulence_model)
    return generate_mann(w.speed_m_s, hub_height, sigma, config.duration_s, config.seed,
                         1.15 * diameter, w.turbulence_grid, shear=w.shear_exponent)


def wind_of(config: RunConfig):
    """Hub wind speed [m/s] as a function of time [s] (VAWT couplings)."""
    w = config.wind
    if w.kind == "file":
        t, v = series(w.file, "speed_m_s")
        return lambda x: float(np.interp(x, t, v))
    if w.kind == "step":
        return lambda x: w.step_to_m_s if x >= w.step_time_s else w.speed_m_s
    return lambda x: w.speed_m_s


def check_table(tables, wind: float, omega: float, source: str | None = None,
                field: str = "aero.table") -> None:
    """A load table covers the run: ``wind`` [m/s] within its wind range, and the rotor speed
    it was computed for at that wind within 0.5 % of ``omega`` [rad/s] (loads scale with the
    speed squared, so a table made for another speed is silently wrong)."""
    for name, g in tables.groups.items():
        lo, hi = float(g.wind.min()), float(g.wind.max())
        if not lo - 1e-9 <= wind <= hi + 1e-9:
            raise DefinitionError(f"the table covers {lo:g}..{hi:g} m/s (group {name}); the run "
                                  f"needs {wind:g} m/s", source, field, wind)
        om = float(np.interp(wind, g.wind, g.omega))
        if abs(om - omega) > 0.005 * omega:
            raise DefinitionError(f"the table was computed for {om:.4g} rad/s at {wind:g} m/s "
                                  f"(group {name}); the run turns at {omega:.4g} rad/s", source,
                                  field, omega)


def load_tables(config: RunConfig, defn, omega: float, points: dict):
    """The configured load table, or tables generated by the streamtube model for the
    configured winds at ``omega`` [rad/s]."""
    a, w = config.aero, config.wind
    if a.table is not None:
        tables = read_load_tables(a.table, a.table_convention)
        for v in _winds(w):
            check_table(tables, v, omega, a.table)
        return tables
    return streamtube_tables(defn, _winds(w), omega, points=points, n_slices=a.n_slices,
                             model=a.streamtube_model)


def _winds(w) -> list:
    """The wind speeds [m/s] a VAWT run meets (tables are generated or checked for them)."""
    if w.kind == "file":
        v = series(w.file, "speed_m_s")[1]
        return list(np.unique(np.round(np.linspace(v.min(), v.max(), 5), 6)))
    if w.kind == "step":
        return list(np.unique([w.speed_m_s, w.step_to_m_s]))
    return [w.speed_m_s]


@TURBINE_KINDS.decorator("vawt")
def build_vawt(config: RunConfig, defn):
    """The VAWT model (:class:`VawtModel`) and its tabulated or streamtube coupling."""
    d, s, a = config.drive, config.structure, config.aero
    if s.point_masses:
        raise DefinitionError("structure.point_masses is a HAWT option (a VAWT definition "
                              "lists its blades' point masses)", None, "structure.point_masses",
                              len(s.point_masses))
    design = d.speed(defn.rotor_speed_rpm)
    model = VawtModel(defn, VawtOptions(blade=s.blade, drive=d, gravity=s.gravity,
                                        threads=s.threads or 1,
                                        tower=s.tower if s.vawt_tower else None,
                                        cross_arm=s.cross_arm,
                                        secondary_rotors=s.secondary_rotors))
    if a.model == "none":
        if s.secondary_rotors:
            raise DefinitionError("secondary rotors need aerodynamic loads (their thrust)",
                                  None, "aero.model", a.model)
        return model, None
    h = config.time_step_s or default_time_step(config, "vawt")
    if a.model == "tabulated":
        tables = load_tables(config, defn, design,
                             points={i.group: len(i.arc) for i in model.info})
        coupling = TabulatedLoads(model, tables, wind_of(config), a.frame, h, a.midstep)
    else:
        coupling = StreamtubeCoupling(model, wind_of(config), a.n_slices, a.n_azimuth,
                                      a.tolerance, a.midstep, a.streamtube_model, a.unsteady,
                                      a.flow_curvature)
    if s.secondary_rotors:
        coupling = SecondaryRotorCoupling(coupling, model, coupling.wind)
    return model, coupling


def build(config: RunConfig, defn=None):
    """(model, coupling) for ``config``; ``defn`` the loaded definition (read when None)."""
    defn = defn or load_turbine(config.turbine.name, config.turbine.variant)
    check_for_turbine(config, defn.kind)
    return TURBINE_KINDS.get(defn.kind)(config, defn)


def simulate(config: RunConfig, progress=None, defn=None) -> pd.DataFrame:
    """Build and run ``config`` (procedure ``simulate``): the model's channels plus the
    coupling's, units in ``df.attrs['units']``, warnings in ``df.attrs['warnings']``."""
    defn = defn or load_turbine(config.turbine.name, config.turbine.variant)
    model, coupling = build(config, defn)
    h = config.time_step_s or default_time_step(config, defn.kind, defn)
    df = model.run(config.duration_s, h=h, on_step=coupling, output_dt=config.outputs.dt_s,
                   progress=progress, extra_channels=getattr(coupling, "channels", None))
    df.attrs["warnings"] = stall_warnings(df, h)
    return df


def torque_case(config: RunConfig, blade_model: str | None = None, tables=None) -> TorqueCase:
    """The parameters of D2.6's torque procedure (:func:`loads.procedures.
    imposed_rotation_torque`) for ``config``, blade model ``blade_model`` (default the
    configured one)."""
    p, b = config.procedure, config.structure.blade
    defn = load_turbine(config.turbine.name, config.turbine.variant)
    return TorqueCase(
        turbine=config.turbine.name, variant=config.turbine.variant,
        blade=blade_model or b.model, wind=config.wind.speed_m_s,
        omega=config.drive.speed(defn.rotor_speed_rpm),
        loads="tables" if config.aero.model == "tabulated" else "streamtube", tables=tables,
        unsteady=config.aero.unsteady, flow_curvature=config.aero.flow_curvature,
        streamtube_model=config.aero.streamtube_model, frame=config.aero.frame,
        gravity=config.structure.gravity, secondary_rotors=config.structure.secondary_rotors,
        tower=config.structure.tower.model if config.structure.vawt_tower else "rigid",
        cross_arm="rigid" if config.structure.cross_arm is None else
        config.structure.cross_arm.model,
        damping=dict(p.blade_damping), mode_damping=b.mode_damping,
        static_order=b.static_order, h=config.time_step_s,
        ramp_revolutions=p.ramp_revolutions, settle_damping=p.settle_damping,
        settle_revolutions=p.settle_revolutions, min_revolutions=p.min_revolutions,
        max_revolutions=p.max_revolutions, periodic_tol=p.periodic_tol,
        average_revolutions=p.average_revolutions, free_revolutions=p.free_revolutions,
        speed_tol=p.speed_tol, max_iterations=p.max_iterations,
        ripple_settle_revolutions=p.ripple_settle_revolutions, ripple_damping=p.ripple_damping,
        ripple_revolutions=p.ripple_revolutions, output_dt=p.output_dt_s)
