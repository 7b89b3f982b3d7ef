"""HAWT load cases: the structural model and the aerodynamics wired together in one pre-step
update (states out of the model, loads into it, as arrays)."""
from __future__ import annotations

import numpy as np
import pandas as pd

from aero.bem import BEMOptions
from aero.coupling import UnsteadyBEM
from aero.tower import tower_drag
from turbines.channels import Channel, ChannelSet
from turbines.definition.frames import cross_rows
from turbines.structure.bodies import BodyOptions
from turbines.structure.hawt import TurbineModel

from .config import (
    AeroConfig,
    DriveConfig,
    OutputConfig,
    RunConfig,
    StructureConfig,
    TurbineRef,
    WindConfig,
)
from .coupling import Coupling
from .wind import WindField


class AeroCoupling(Coupling):
    """The BEM pre-step update: read the blade states, compute the loads with
    :class:`aero.coupling.UnsteadyBEM` in the ``wind`` (:class:`WindField`), apply them at the
    load stations (global forces [N] and moments [N m]).

    With ``midstep`` (default) the loads are evaluated at mid-step (:class:`Coupling`): loads
    from the step's start state lag by half a step, which takes damping from the blade modes
    (measured in docs/aero-hawt.md, "mid-step loads"). ``station_blades`` are the blades
    (numbered from 1) with per-station channels.
    """

    CHANNELS = ChannelSet([
        Channel("rotorThrust", "N", "aerodynamic thrust along the shaft"),
        Channel("aeroTorque", "N m", "aerodynamic torque about the shaft: moments of the forces "
                "and the airfoil pitching moments"),
        Channel("aeroPower", "W", "aerodynamic torque times rotor speed"),
        Channel("hubWindSpeed", "m/s", "free wind speed at hub height"),
        Channel("stalledFraction", "-", "share of elements beyond their static stall angle"),
        Channel("towerDrag_*", "N", "aerodynamic drag on the tower along axis a (towers with "
                "a drag_coefficient column)"),
        Channel("alpha_*", "rad", "angle of attack, blade_arc"),
        Channel("axialInduction_*", "-", "axial induction factor, blade_arc"),
        Channel("normalForce_*", "N/m", "force per length normal to the rotor plane, blade_arc"),
        Channel("tangentialForce_*", "N/m", "force per length in the rotor plane, blade_arc"),
    ])

    def __init__(self, model: TurbineModel, aero: UnsteadyBEM, wind: WindField,
                 midstep: bool = True, station_blades: tuple = (1,),
                 flow_curvature: bool = False):
        super().__init__(midstep)
        self.flow_curvature = flow_curvature
        self.model, self.aero, self.wind = model, aero, wind
        bad = [b for b in station_blades if not (isinstance(b, int) and 1 <= b <= model.n_blades)]
        if bad:
            raise ValueError(f"station_blades: blade numbers run from 1 to {model.n_blades} "
                             f"(got {bad[0]!r})")
        self.station_blades = tuple(station_blades)
        self.forces = None
        self.tower_force = None        # total tower drag [N] of the last update
        self._station_names = None     # per-station channel names, built at the first record

    def update(self, model: TurbineModel, t_eval: float, lead: float) -> None:
        st = model.blade_state_arrays(lead)
        pos, rot, vel = st.position, st.rotation, st.velocity
        axis = model.shaft_axis
        hub = model.hub_position()
        # without flow curvature the sections see their rotation relative to the rotor
        omega = st.angular_velocity if self.flow_curvature else \
            st.angular_velocity - model.rotor_speed() * axis
        f, m = self.aero.loads(t_eval, self.wind.velocity(pos, t_eval), pos, rot, vel, hub,
                               axis, self.wind.hub_speed(t_eval), omega)
        model.apply_blade_loads(f, m, lead)
        self.forces, self.moments, self.positions = f, m, pos
        if model.tower_drag_strips is not None:
            ts = model.tower_state_arrays(lead)
            d, cd, length = model.tower_drag_strips
            ft = tower_drag(self.wind.velocity(ts.position, t_eval), ts.velocity, d, cd,
                            length, self.aero.rotor.air_density)
            model.apply_tower_loads(ft, lead)
            self.tower_force = ft.sum(0)
        self.hub, self.axis, self.time = hub, axis, t_eval

    def save_state(self):
        return self.aero.save_state()

    def restore_state(self, saved) -> None:
        self.aero.restore_state(saved)

    def channels(self, model: TurbineModel) -> dict:
        """Aerodynamic channels: rotor thrust and torque (about the shaft: moments of the
        forces and the airfoil pitching moments), power; per-station angle of attack, axial
        induction, normal and tangential force per length of the blades ``station_blades``
        (numbered from 1)."""
        if self.forces is None:
            return {}
        f, p = self.forces, self.positions
        thrust = float((f @ self.axis).sum())
        torque = float(((cross_rows(p - self.hub, f) + self.moments) @ self.axis).sum())
        out = {"rotorThrust": thrust, "aeroTorque": torque,
               "aeroPower": torque * model.rotor_speed(),
               "hubWindSpeed": self.wind.hub_speed(self.time),
               "stalledFraction": self.aero.stalled_fraction}
        if self.tower_force is not None:
            out.update({f"towerDrag_{a}": float(v) for a, v in zip("xyz", self.tower_force)})
        fl = self.aero.flow
        if self._station_names is None:          # the same columns at every record
            self._station_names = [
                f"{q}_{b}_{arc:.1f}m" for b in self.station_blades
                for arc in model.load_stations.arc
                for q in ("alpha", "axialInduction", "normalForce", "tangentialForce")]
            self._station_units = [self.CHANNELS.unit(c) for c in self._station_names]
        rows = [b - 1 for b in self.station_blades]
        values = np.stack([fl.alpha[rows], fl.a[rows], fl.Np[rows], fl.Tp[rows]], -1)
        out = self.CHANNELS.with_units(out)
        out.update(zip(self._station_names, zip(values.ravel().tolist(), self._station_units)))
        return out


def steady_wind(turbine: str = "iwt-7.5-164", variant: str | None = None,
                wind_speed: float = 11.0, shear: float = 0.0, wind_direction_deg: float = 0.0,
                rotor_speed_rpm: float | None = None, pitch_deg: float = 0.0,
                blade: BodyOptions = BodyOptions(model="cms"),
                tower: BodyOptions | None = BodyOptions(model="cms"), gravity: bool = True,
                inflow: str = "oye", dynamic_stall: bool = False, unsteady: str = "none",
                duration: float = 60.0,
                h: float | None = None, ramp_s: float = 0.0, bem: BEMOptions = BEMOptions(),
                output_dt: float | None = None, midstep_loads: bool = True,
                station_channel_blades: tuple = (1,)) -> RunConfig:
    """The run configuration of a HAWT in steady (uniform or sheared, optionally yawed) wind
    at an imposed rotor speed [rpm] (default: the definition's rated speed) and fixed pitch
    [deg] with live BEM: a keyword shortcut to :class:`~loads.config.RunConfig` (``turbine``
    a shipped name or a definition folder, e.g. an imported one; ``tower=None``: rigid tower;
    ``output_dt=None``: 0.05 s rounded to whole steps; ``h=None``: the case kind's default
    step, :func:`loads.config.default_time_step`). Run it with :func:`loads.build.simulate`."""
    return RunConfig(
        name="steady-wind", turbine=TurbineRef(turbine, variant),
        structure=StructureConfig(blade=blade, tower=tower or BodyOptions(model="rigid"),
                                  gravity=gravity),
        drive=DriveConfig(mode="imposed", speed_rpm=rotor_speed_rpm, ramp_s=ramp_s,
                          pitch_deg=pitch_deg),
        wind=WindConfig(kind="shear" if shear else "uniform", speed_m_s=wind_speed,
                        shear_exponent=shear, direction_deg=wind_direction_deg),
        aero=AeroConfig(model="bem", inflow=inflow, dynamic_stall=dynamic_stall,
                        unsteady=unsteady, bem=bem,
                        midstep=midstep_loads, station_channel_blades=station_channel_blades),
        outputs=OutputConfig(dt_s=output_dt), duration_s=duration, time_step_s=h)


#: above this mean share [-] of stalled elements a run counts as stalled (stall_warnings;
#: the measurements behind it: docs/aero-hawt.md, deep-stall rows)
STALLED_SHARE = 0.25
#: the step that stalled runs want for peak loads [s] (docs/aero-hawt.md, deep-stall rows)
STALL_STEP_S = 0.01


def stall_warnings(df: pd.DataFrame, h: float) -> list[str]:
    """Warnings for a run whose blades spent a sizeable share in stall with a step coarser
    than :data:`STALL_STEP_S` [s]: stall-induced vibration makes the edgewise and torsion
    peaks converge only at first order in h (docs/aero-hawt.md)."""
    if "stalledFraction" not in df or not len(df):
        return []
    share = float(df["stalledFraction"].mean())
    if share > STALLED_SHARE and h > STALL_STEP_S + 1e-12:
        return [f"{100 * share:.0f} % of the blade elements were stalled on average at "
                f"h = {h:g} s: edgewise and torsion peak loads in stall need h <= "
                f"{STALL_STEP_S:g} s (means are fine; docs/aero-hawt.md)"]
    return []
