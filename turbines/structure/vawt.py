"""A vertical-axis rotor in Exudyn: the X-Rotor primary rotor of D2.6 (seed 001).

One rigid central body (tower and cross arm) turns about the vertical axis on a revolute joint
to the ground; every blade of every group is clamped at its root to the central body (pitch
fixed per group); point masses (secondary rotors) sit on the blades. Blade models are chosen by
name (:mod:`turbines.structure.bodies`). The rotor degree of freedom is either imposed (a
velocity-level
constraint holds the speed; its reaction is the rotor torque) or free against a resistant
torque, and can be switched between the two during a run (D2.6's procedure).

Frames: :mod:`turbines.definition.frames` (global: z up, wind along +x; rotor azimuth psi from +x,
counter-clockwise seen from above; VAWT blade-root frames). Arrays in and out are global.
"""
from __future__ import annotations

import warnings
from collections.abc import Mapping
from dataclasses import dataclass

import exudyn as exu
import exudyn.itemInterface as eii
import numpy as np
import pandas as pd

from ..channels import Channel, ChannelSet
from ..definition import frames
from ..definition.vawt import VawtDefinition
from ..errors import DefinitionError
from ..typed import Config, option
from .bodies import (
    BodyOptions,
    CmsBladeSet,
    CmsBody,
    States,
    Stations,
    add_blade,
    add_tower,
    blade_stations,
)
from .drive import Drive, DriveElement
from .mass import MassProperties
from .secondary import CHANNELS as SECONDARY_CHANNELS
from .secondary import SecondaryRotors
from .vawt_mass import (
    arm_frame,
    arm_properties,
    arm_top_mass,
    blade_mass_properties,
    central_body_without,
    rotor_mass_properties,
    rotor_top_mass,
)

__all__ = ["VawtModel", "VawtOptions", "blade_mass_properties", "rotor_mass_properties",
           "rotor_top_mass"]
from .simulation import SimulationModel
from .vawt_root import CHANNELS as ROOT_CHANNELS
from .vawt_root import root_channels

_AXIS = np.array([0.0, 0.0, 1.0])          # the rotor's spin axis, global z


@dataclass(frozen=True)
class VawtOptions(Config):
    """How to build the rotor model.

    ``blade`` : body model of every blade (``rigid``, ``cms``, ``beam``).
    ``drive`` : the rotor drive (:class:`~turbines.structure.drive.Drive`: imposed speed,
        free against Q = torque_nm + torque_k_nm_s2 omega^2, or parked; speed default the
        definition's design speed; ``azimuth_deg`` the initial rotor azimuth psi).
    ``load_points`` : per group name, the number of equal strips (load points at their centres
        on the pitch axis, 25 % chord); default the definition's (72 upper, 67 lower).
    """

    blade: BodyOptions = option(BodyOptions(model="cms"), doc="body model of every blade")
    drive: Drive = option(Drive(), doc="rotor drive")
    gravity: bool = option(True)
    load_points: Mapping[str, int] | None = option(None, ge=1,
                                                   doc="load points per blade group")
    threads: int = option(1, ge=1, doc="Exudyn threads")
    tower: BodyOptions | None = option(None, doc="flexible tower under the rotor's bearing "
                                       "(cms or beam, the definition's tower); None: the "
                                       "bearing on the ground, as D2.6")
    cross_arm: BodyOptions | None = option(None, doc="flexible cross arm (cms or beam, the "
                                           "definition's cross_arm): one half from the axis "
                                           "to each blade root; None: rigid, as D2.6")
    secondary_rotors: bool = option(False, doc="spinning secondary rotors at the tips of the "
                                    "groups that define one (turbines/structure/secondary.py);"
                                    " their thrust needs a coupling "
                                    "(loads.secondary.SecondaryRotorCoupling)")

    def _check(self):
        if self.blade.model == "ancf":
            raise DefinitionError("ancf blades cannot be time-integrated (Exudyn 1.13); use "
                                  "rigid, cms or beam", None, "blade.model", "ancf")


@dataclass(frozen=True)
class GroupStates:
    """Station kinematics of one blade group, global: ``indices`` of its blades in
    :attr:`VawtModel.info`, ``position`` (B, n, 3) [m], ``rotation`` (B, n, 3, 3) (global <-
    c2), ``velocity`` (B, n, 3) [m/s] and ``angular_velocity`` (B, n, 3) [rad/s] (None when not
    requested)."""

    indices: list
    position: np.ndarray
    rotation: np.ndarray
    velocity: np.ndarray | None
    angular_velocity: np.ndarray | None


@dataclass(frozen=True)
class BladeInfo:
    """One blade of the model: ``name`` (e.g. ``upper1``), ``group``, index within the group,
    azimuth offset of its plane from the rotor x axis [rad], load-point ``arc`` [m], strip
    ``length`` [m] and ``chord`` [m] at the load points."""

    name: str
    group: str
    index: int
    azimuth_offset: float
    arc: np.ndarray
    length: np.ndarray
    chord: np.ndarray


#: the model's channels (docs/xrotor.md); blade names are upper1, ..., lower2
CHANNELS = ChannelSet([
    Channel("time", "s", "simulation time"),
    Channel("rotorAzimuth", "rad", "rotor azimuth psi, wrapped to 0..2 pi"),
    Channel("rotorAzimuth_d26", "rad", "rotor azimuth in D2.6's convention"),
    Channel("rotorSpeed", "rad/s", "rotor speed about +z"),
    Channel("driveTorque", "N m", "torque the rotor delivers to the drive (+ = power out)"),
    Channel("rotorPower", "W", "drive torque times rotor speed"),
    Channel("aeroTorque", "N m", "torque of the applied aerodynamic loads about the axis"),
    Channel("aeroPower", "W", "aerodynamic torque times rotor speed"),
    Channel("imposed", "-", "1 while the speed is imposed, 0 when free"),
    Channel("tipDeflection_*", "m", "tip displacement of a blade along global axis a"),
    Channel("tipOutward_*", "m", "radial outward tip displacement of a blade"),
    Channel("tipUp_*", "m", "vertical tip displacement of a blade"),
    Channel("tipTwist_*", "rad", "elastic tip twist of a blade"),
    Channel("towerTop_displacement_*", "m", "tower-top displacement along global axis a "
            "(with a flexible tower)"),
]) + ROOT_CHANNELS
CHANNEL_UNITS = CHANNELS.exact_units()
_ALL_CHANNELS = CHANNELS + SECONDARY_CHANNELS


class VawtModel(SimulationModel):
    """The assembled VAWT rotor; :meth:`blade_states` / :meth:`apply_blade_loads` are what an
    aerodynamic model needs, :meth:`release` / :meth:`impose` switch the rotor mode."""

    def __init__(self, defn: VawtDefinition, options: VawtOptions = VawtOptions()):
        if not defn.has_structure:
            raise DefinitionError("the definition has no structure section (central body and "
                                  "blade structure)", None, "structure", defn.name)
        self.defn, self.options = defn, options
        self.threads = options.threads
        self.SC = exu.SystemContainer()
        mbs = self.mbs = self.SC.AddSystem()
        g = defn.gravity_m_s2 if options.gravity else 0.0
        self.gravity = np.array([0.0, 0.0, -g])
        d = options.drive
        #: the drive's speed [rad/s]: imposed target, initial free speed, reference of the cms
        #: geometric stiffness and of the streamtube induction steps
        self.omega_ref = d.speed(defn.rotor_speed_rpm)
        omega0 = d.initial_speed(defn.rotor_speed_rpm)
        psi0 = self._psi0 = np.radians(d.azimuth_deg)
        R0 = frames.rotor_in_global(psi0)
        # ---------------------------------------------------------- central body
        cb = MassProperties(defn.central_body.mass_kg, defn.central_body.cg_m,
                            defn.central_body.inertia_kgm2)
        if options.cross_arm is not None:      # the arm's mass moves into its flexible bodies
            cb = central_body_without(defn, arm_properties(defn, options.cross_arm.fe_elements))
        c = cb.cg
        J0 = cb.inertia_about()
        self.rotor_node = mbs.AddNode(eii.NodeRigidBodyRxyz(
            referenceCoordinates=[0.0] * 5 + [psi0],
            initialVelocities=[0.0] * 5 + [omega0]))
        self.rotor_body = mbs.AddObject(eii.ObjectRigidBody(
            nodeNumber=self.rotor_node, mass=cb.mass, centerOfMass=list(c),
            inertia=[J0[0, 0], J0[1, 1], J0[2, 2], J0[1, 2], J0[0, 2], J0[0, 1]]))
        rotor_marker = mbs.AddMarker(eii.MarkerBodyRigid(bodyNumber=self.rotor_body))
        if g:
            mm = mbs.AddMarker(eii.MarkerBodyMass(bodyNumber=self.rotor_body))
            mbs.AddLoad(eii.LoadMassProportional(markerNumber=mm, loadVector=list(self.gravity)))
        self.tower = None
        if options.tower is None:
            ground = mbs.AddObject(eii.ObjectGround())
            # joint frames coincide in the reference state: the ground side turned by psi0
            gm = mbs.AddMarker(eii.MarkerBodyRigid(bodyNumber=ground, localHT=exu.HT(
                rotation=R0, translation=[0.0, 0.0, 0.0])))
            self.bearing = mbs.AddObject(eii.GenericJoint(
                markerNumbers=[gm, rotor_marker], constrainedAxes=[1, 1, 1, 1, 1, 0]))
        else:
            self.bearing = self._tower_bearing(mbs, defn, options.tower, R0)
        self.drive = DriveElement(mbs, d, defn.rotor_speed_rpm, self.rotor_node, 5, rotor_marker,
                                  None, lambda: _AXIS, switchable=True)
        if not self.drive.imposed:
            self.drive.set_resistant_torque(d.torque_nm)
        # ---------------------------------------------------------- blades
        bopt = options.blade
        if bopt.model == "beam" and omega0 > 0:
            # measured: at 0.83 rad/s the undeformed beam blades swing to 24-40 m at the tip
            # (h = 0.005-0.01 s) or diverge at t = 0.14 s (h = 0.02 s); from a ramp they agree
            # with the cms blades (docs/xrotor.md)
            warnings.warn(f"beam blades started at {omega0:.3g} rad/s without a speed ramp "
                          "swing far from their deflected shape and may diverge: set "
                          "drive.ramp_s (imposed) or start from rest", stacklevel=2)
        if bopt.model == "cms" and bopt.reference_speed_rad_s == 0.0:
            bopt = bopt.replace(reference_speed_rad_s=self.omega_ref)
        counts = options.load_points or {}
        unknown = set(counts) - {gr.name for gr in defn.groups}
        if unknown:
            raise DefinitionError("unknown blade group", None, "load_points", sorted(unknown)[0])
        #: the blades' root clamps (Exudyn joints), in the order of ``blades``
        self.blades, self.info, self._sets, self.root_joints = [], [], [], []
        self._to_root = []       # clamp frame -> blade root axes (vawt_root.root_loads)
        self._ref_point, self._ref_frame, self._tip_ref, self._tip_frame = [], [], [], []
        w0 = np.array([0.0, 0.0, omega0])
        self.arms = [] if options.cross_arm is None else self._cross_arms(defn, R0, w0)
        for gr in defn.groups:
            n = int(counts.get(gr.name, gr.load_points))
            if n < 1:
                raise DefinitionError("must be >= 1", None, f"load_points.{gr.name}", n)
            L = gr.blade.arc_length_m
            arcs = L * (np.arange(n) + 0.5) / n
            load = blade_stations(gr.blade, arcs, chord_fraction=0.25)
            tip = blade_stations(gr.blade, np.array([L]), chord_fraction=0.25)
            st = Stations(arc=np.append(load.arc, tip.arc), point=np.vstack([load.point,
                                                                              tip.point]),
                          frame=np.concatenate([load.frame, tip.frame]))
            chord = np.interp(arcs, gr.blade.geometry["z_m"], gr.blade.geometry["chord_m"])
            pms = [(p.arc_m, p.mass_kg) for p in gr.point_masses]
            group_bodies = []
            for k in range(gr.count):
                off = 2 * np.pi * k / gr.count
                Rb, o = frames.vawt_blade_root_in_rotor(off, gr.root[0], gr.root[1],
                                                        gr.inclination_rad,
                                                        np.radians(gr.pitch_deg))
                body = add_blade(mbs, gr.blade, bopt, root_position=R0 @ o,
                                 root_rotation=R0 @ Rb, stations=st, gravity=self.gravity,
                                 angular_velocity=w0, rotation_centre=np.zeros(3),
                                 rotation_axis_body=Rb.T @ np.array([0.0, 0.0, 1.0]),
                                 rotation_point_body=Rb.T @ (-o), point_masses=pms)
                if self.arms:           # on the arm's tip (a rigid marker there)
                    parent, P = self.arms[k].top_marker, self.arms[k].top_rotation_ref
                else:
                    parent, P = mbs.AddMarker(eii.MarkerBodyRigid(
                        bodyNumber=self.rotor_body, localHT=exu.HT(rotation=Rb,
                                                                   translation=list(o)))), R0 @ Rb
                self.root_joints.append(body.attach(mbs, parent, P))
                self._to_root.append(body.root_rotation_ref.T @ np.asarray(P))
                self.blades.append(body)
                group_bodies.append(body)
                self.info.append(BladeInfo(name=f"{gr.name}{k + 1}", group=gr.name, index=k,
                                           azimuth_offset=off, arc=arcs,
                                           length=np.full(n, L / n), chord=chord))
                self._ref_point.append(o + load.point @ Rb.T)
                self._ref_frame.append(np.einsum("ij,njk->nik", Rb, load.frame))
                self._tip_ref.append((o, Rb, tip.point[0]))
                self._tip_frame.append(Rb @ tip.frame[0])
            # rigid blades stay per body here: batched (RigidBladeSet) they agree to 2e-9 over a
            # run, yet moved the recorded D2.6 rigid torque by 4e-7 (tests/test_regression.py
            # allows 1e-7; cause not traced, docs/speed.md)
            self._sets.append(CmsBladeSet(group_bodies) if all(isinstance(b, CmsBody)
                                                               for b in group_bodies) else None)
        self.secondary = self._secondary_rotors(defn) if options.secondary_rotors else None
        self._n_load = [len(i.arc) for i in self.info]
        self._loads = [np.zeros((n, 3)) for n in self._n_load]
        self._moments = [np.zeros((n, 3)) for n in self._n_load]
        self._init_records()
        self._states_key, self._state_version, self._states_vel = None, 0, False
        self._load_lead = 0.0
        self._group_index, k0 = [], 0
        for gr in defn.groups:
            self._group_index.append(list(range(k0, k0 + gr.count)))
            k0 += gr.count
        # load buffers per group, the tip station included (it carries no load)
        self._load_buf = [(np.zeros((len(ix), self._n_load[ix[0]] + 1, 3)),
                           np.zeros((len(ix), self._n_load[ix[0]] + 1, 3)))
                          for ix in self._group_index]
        mbs.Assemble()

    def _cross_arms(self, defn, R0, w0) -> list:
        """One flexible half arm per blade root (every group's roots must coincide), its base
        clamped to the central body on the axis, the blades of that root on its tip; the
        damping calibrated with those blades as a rigid mass on the tip."""
        gr0 = defn.groups[0]          # the layout is checked by arm_properties (built first)
        arms = []
        for k in range(gr0.count):
            off = 2 * np.pi * k / gr0.count
            A = arm_frame(off)
            base = np.array([0.0, 0.0, gr0.root[1]])
            arm = add_tower(self.mbs, defn.cross_arm, self.options.cross_arm,
                            base_position=R0 @ base, gravity=self.gravity, clamp=False,
                            top_mass=arm_top_mass(defn, off).as_tuple(),
                            base_rotation=R0 @ A, top_only=True, angular_velocity=w0)
            arm.body.attach(self.mbs, self.mbs.AddMarker(eii.MarkerBodyRigid(
                bodyNumber=self.rotor_body, localHT=exu.HT(rotation=A, translation=list(base)))),
                R0 @ A)
            arms.append(arm)
        return arms

    def _secondary_rotors(self, defn) -> SecondaryRotors:
        """A rotor at each tip of every group with a ``secondary_rotor``, its axis the tip's
        flight direction (+ azimuth)."""
        rotors = []
        for gi, gr in enumerate(defn.groups):
            if gr.secondary_rotor is None:
                continue
            for j in range(gr.count):
                k = sum(g.count for g in defn.groups[:gi]) + j
                off = self.info[k].azimuth_offset
                o, Rb, tip = self._tip_ref[k]
                r_tip = float(np.hypot(*(o + Rb @ tip)[:2]))
                rotors.append((k, self.info[k].name, gi, j, gr.secondary_rotor,
                               self._tip_frame[k], np.array([-np.sin(off), np.cos(off), 0.0]),
                               r_tip))
        if not rotors:
            raise DefinitionError("no blade group defines a secondary_rotor", None,
                                  "secondary_rotors", defn.name)
        return SecondaryRotors(self.mbs, rotors, self.omega_ref)

    def _tower_bearing(self, mbs, defn, tower_options, R0) -> int:
        """The definition's tower clamped to the ground, a 1 t bearing housing rigidly on its
        top, and the rotor's bearing (free about z) between the housing and the rotor at the
        tower-top height; the tower's damping calibrated with the whole rotor on top."""
        if defn.tower is None:
            raise DefinitionError("the definition has no tower", None, "tower", defn.name)
        h = defn.tower.height_m
        self.tower = add_tower(mbs, defn.tower, tower_options, gravity=self.gravity,
                               top_mass=rotor_top_mass(defn).as_tuple())
        housing = self._housing = mbs.AddNode(eii.NodeRigidBodyEP(
            referenceCoordinates=[0.0, 0.0, h, 1, 0, 0, 0]))
        body = mbs.AddObject(eii.ObjectRigidBody(nodeNumber=housing, mass=1e3,
                                                 inertia=[1e3, 1e3, 1e3, 0.0, 0.0, 0.0]))
        hm = mbs.AddMarker(eii.MarkerBodyRigid(bodyNumber=body))
        self.tower.attach_top(mbs, hm)
        # the rotor side at the bearing height, turned back by psi0: the frames coincide
        rm = mbs.AddMarker(eii.MarkerBodyRigid(bodyNumber=self.rotor_body, localHT=exu.HT(
            rotation=R0.T, translation=[0.0, 0.0, h])))
        return mbs.AddObject(eii.GenericJoint(markerNumbers=[hm, rm],
                                              constrainedAxes=[1, 1, 1, 1, 1, 0]))

    def settings(self, h: float, end: float, start: float = 0.0) -> exu.SimulationSettings:
        s = super().settings(h, end, start)
        if self.options.blade.model == "rigid":
            # with a stale Jacobian, modified Newton leaves the drive constraint's multiplier
            # alternating step to step (about 2 % of the aerodynamic torque); a fresh
            # Jacobian per step removes it and is cheap for rigid blades (measured: faster)
            s.timeIntegration.newton.modifiedNewtonJacUpdatePerStep = True
        return s

    # ------------------------------------------------------------------ rotor
    def rotor_azimuth(self) -> float:
        """Rotor azimuth psi [rad] (unwrapped): the node's reference angle (the initial
        azimuth) plus its displacement coordinate."""
        return self._psi0 + float(self.mbs.GetNodeOutput(
            self.rotor_node, exu.OutputVariableType.Coordinates)[5])

    def rotor_speed(self) -> float:
        """Rotor speed [rad/s] about +z."""
        return float(self.mbs.GetNodeOutput(self.rotor_node,
                                            exu.OutputVariableType.Coordinates_t)[5])

    def bearing_displacement(self) -> np.ndarray:
        """Displacement (3,) [m] of the rotor's bearing from its reference (global): the
        tower top's with a flexible tower, else zero."""
        if self.tower is None:
            return np.zeros(3)
        return np.asarray(self.mbs.GetNodeOutput(self._housing,
                                                 exu.OutputVariableType.Displacement), float)

    @property
    def imposed(self) -> bool:
        return self.drive.imposed

    def rotor_torque(self) -> float:
        """Torque [N m] the rotor delivers to the drive about +z (power out for positive
        speed): the speed constraint's reaction when imposed, the resistant torque when free."""
        return self.drive.torque()

    def release(self, resistant_torque_nm: float) -> None:
        """Remove the speed constraint and brake the rotor with a constant torque [N m]."""
        self.drive.release(resistant_torque_nm)

    def set_resistant_torque(self, torque_nm: float) -> None:
        self.drive.set_resistant_torque(torque_nm)

    def impose(self, omega_rad_s: float) -> None:
        """Hold the rotor speed at ``omega_rad_s`` [rad/s] from now on."""
        self.drive.impose(omega_rad_s)

    def scale_blade_damping(self, factor: float) -> None:
        """Multiply every blade's structural damping by ``factor`` relative to as built (1
        restores it); takes effect for the next run, continuing from the current state."""
        saved = self.save_state()
        for b in self.blades:
            b.scale_damping(self.mbs, factor)
        self.mbs.Assemble()          # re-initialise the reduced-order bodies' matrices ...
        self.restore_state(saved)    # ... which resets the state to the built one

    def _before_step(self, t, h):
        self.drive.before_step(t, h, self.rotor_speed())

    # ------------------------------------------------------------------ state I/O
    def save_state(self):
        """A copy of the system state (coordinates and velocities) to :meth:`restore_state`."""
        return (self.mbs.systemData.GetSystemState(), self.time, self.drive.imposed,
                self.drive.resistant, len(self._records))

    def restore_state(self, saved, keep_records: bool = False) -> None:
        """Return to a :meth:`save_state` state (and rotor mode); records made since are
        dropped unless ``keep_records``."""
        self._state_version += 1
        state, t, imposed, resistant, n_rec = saved
        self.mbs.systemData.SetSystemState(state, exu.ConfigurationType.Initial)
        self.mbs.systemData.SetSystemState(state, exu.ConfigurationType.Current)
        self.mbs.systemData.SetTime(t, exu.ConfigurationType.Initial)
        self.mbs.systemData.SetTime(t, exu.ConfigurationType.Current)
        if imposed:
            self.impose(self.rotor_speed())
        else:
            self.release(resistant)
        if not keep_records:
            del self._records[n_rec:]

    def group_states(self, velocities: bool = True, lead: float = 0.0) -> list[GroupStates]:
        """States of every blade's stations (load points, then the tip) as arrays per blade
        group (blades, stations, ...), global, now or ``lead`` [s] ahead (second-order Taylor
        step, :meth:`turbines.structure.bodies.Body.states`); batched for cms blades and cached for
        the
        current state, so loads and channels of one step share them. Without ``velocities``
        the velocity fields are None (cheaper; tabulated loads need none)."""
        key = (self.time, self._state_version, float(lead))
        if self._states_key == key and (self._states_vel or not velocities):
            return self._gstates
        out = []
        for (bodies, bset), idx in zip(self._sets_iter(), self._group_index):
            if bset is not None:
                p, rot, v, w = bset.states(self.mbs, velocities, lead=lead)
            else:
                sts = [b.states(self.mbs, lead=lead) for b in bodies]
                p = np.array([x.position for x in sts])
                rot = np.array([x.rotation for x in sts])
                v = np.array([x.velocity for x in sts])
                w = np.array([x.angular_velocity for x in sts])
            out.append(GroupStates(idx, p, rot, v, w))
        self._gstates, self._states_key, self._states_vel = out, key, velocities
        return out

    def _station_states(self, velocities: bool = True, lead: float = 0.0) -> list[States]:
        """Per blade, all stations (load points and tip); velocities None unless asked."""
        out = [None] * len(self.blades)
        for g in self.group_states(velocities, lead):
            for j, k in enumerate(g.indices):
                out[k] = States(position=g.position[j], rotation=g.rotation[j],
                                velocity=None if g.velocity is None else g.velocity[j],
                                angular_velocity=None if g.angular_velocity is None else
                                g.angular_velocity[j])
        return out

    def blade_states(self, lead: float = 0.0) -> list[States]:
        """Kinematics of every blade's load points (25 % chord, c2 frames), global frame, now
        or ``lead`` [s] ahead."""
        return [States(position=s.position[:n], rotation=s.rotation[:n], velocity=s.velocity[:n],
                       angular_velocity=s.angular_velocity[:n])
                for s, n in zip(self._station_states(True, lead), self._n_load)]

    def reference_group_states(self, lead: float = 0.0) -> list[GroupStates]:
        """The load points of the undeformed blades turning with the rotor (the rigid rotating
        frame), per group as in :meth:`group_states`: positions, c2 frames, velocities; ``lead``
        [s] ahead at the present speed."""
        psi, w = self.rotor_azimuth(), self.rotor_speed()
        psi = psi + w * lead
        R = frames.rotor_in_global(psi)
        out = []
        for idx in self._group_index:
            p = np.array([self._ref_point[k] for k in idx]) @ R.T
            fr = R @ np.array([self._ref_frame[k] for k in idx])
            vel = w * np.stack([-p[..., 1], p[..., 0], np.zeros(p.shape[:-1])], -1)
            out.append(GroupStates(idx, p, fr, vel, np.broadcast_to([0.0, 0.0, w], p.shape)))
        return out

    def apply_group_loads(self, forces, moments, lead: float = 0.0) -> None:
        """Set the loads at the load points per group: ``forces``, ``moments`` lists (one per
        group, in definition order) of arrays (blades, load points, 3) [N, N m], global,
        acting at the load points of :meth:`group_states` with the same ``lead`` [s]."""
        # the batched loads use these arms (and the secondary rotors the tips' rates)
        gst = self.group_states(velocities=self.secondary is not None, lead=lead)
        self._load_lead = float(lead)
        tip = None if self.secondary is None else self.secondary.tip_loads(self.mbs, gst)
        for g, ((bodies, bset), idx) in enumerate(zip(self._sets_iter(), self._group_index)):
            n = self._n_load[idx[0]]
            F, M = self._load_buf[g]
            F[:, :n] = forces[g]
            M[:, :n] = 0.0 if moments is None else moments[g]
            for i, r in enumerate(self.secondary.rotors if tip else ()):
                if r.g == g:                  # the tip station: the secondary rotor's loads
                    F[r.j, n], M[r.j, n] = tip[0][i], tip[1][i]
            for j, k in enumerate(idx):
                self._loads[k], self._moments[k] = F[j, :n], M[j, :n]
            if bset is not None:
                bset.apply_loads(self.mbs, F, M)
            else:
                for j, b in enumerate(bodies):
                    b.apply_loads(self.mbs, F[j], M[j], lead=lead)

    def apply_blade_loads(self, forces, moments=None, lead: float = 0.0) -> None:
        """Set forces (n,3) [N] and moments (n,3) [N m] at each blade's load points, global
        (one array per blade, in the order of :attr:`info`), at the points of
        :meth:`blade_states` with the same ``lead`` [s]."""
        fg = [np.array([forces[k] for k in idx], float) for idx in self._group_index]
        mg = None if moments is None else [np.array([moments[k] for k in idx], float)
                                           for idx in self._group_index]
        self.apply_group_loads(fg, mg, lead)

    def _sets_iter(self):
        k0 = 0
        for gr, bset in zip(self.defn.groups, self._sets):
            yield self.blades[k0:k0 + gr.count], bset
            k0 += gr.count

    def aero_torque(self) -> float:
        """Torque [N m] of the applied blade loads about the rotor axis (+z), at the points
        where they were applied."""
        q = 0.0
        for st, f, m in zip(self._station_states(False, self._load_lead), self._loads,
                            self._moments):
            p = st.position[:len(f)]
            q += float(np.sum(p[:, 0] * f[:, 1] - p[:, 1] * f[:, 0]) + m[:, 2].sum())
        return q

    # ------------------------------------------------------------------ outputs
    def tip_deflections(self) -> np.ndarray:
        """(blades, 3) tip displacement of the pitch axis [m] in each blade's (current) root
        frame B (the root is clamped to the rigid central body): x_b along the motion, y_b
        inward, z_b along the blade."""
        R = frames.rotor_in_global(self.rotor_azimuth())
        out = []
        for st, (o, Rb, tip0) in zip(self._station_states(False), self._tip_ref):
            tip = st.position[-1]
            out.append((R @ Rb).T @ (tip - R @ o) - tip0)
        return np.array(out)

    def tip_twists(self) -> np.ndarray:
        """(blades,) elastic twist of each tip section about its span axis [rad], positive
        turning the leading edge towards n = x_b x z_b (outward for the upper blades, like
        positive pitch), relative to the undeformed section turning with the rotor."""
        R = frames.rotor_in_global(self.rotor_azimuth())
        out = []
        for st, F0 in zip(self._station_states(False), self._tip_frame):
            rel = st.rotation[-1] @ (R @ F0).T          # current <- reference, global axes
            theta = 0.5 * np.array([rel[2, 1] - rel[1, 2], rel[0, 2] - rel[2, 0],
                                    rel[1, 0] - rel[0, 1]])
            out.append(-float(theta @ st.rotation[-1][:, 2]))
        return np.array(out)

    def channels(self, time: float | None = None) -> dict:
        t = self.time if time is None else time
        psi, w = self.rotor_azimuth(), self.rotor_speed()
        q = self.rotor_torque()
        ch = {"time": t, "rotorAzimuth": psi % (2 * np.pi),
              "rotorAzimuth_d26": float(frames.d26_azimuth(psi)), "rotorSpeed": w,
              "driveTorque": q, "rotorPower": q * w, "aeroTorque": (qa := self.aero_torque()),
              "aeroPower": qa * w,
              "imposed": float(self.drive.imposed)}
        for info, d, (_o, Rb, _) in zip(self.info, self.tip_deflections(), self._tip_ref):
            for a, v in zip("xyz", d):
                ch[f"tipDeflection_{a}_{info.name}"] = float(v)
            dr = Rb @ d                       # rotor axes: radial outward and vertical parts
            off = info.azimuth_offset
            ch[f"tipOutward_{info.name}"] = float(dr[0] * np.cos(off) + dr[1] * np.sin(off))
            ch[f"tipUp_{info.name}"] = float(dr[2])
        for info, tw in zip(self.info, self.tip_twists()):
            ch[f"tipTwist_{info.name}"] = float(tw)
        ch.update(root_channels([i.name for i in self.info], self.mbs, self.root_joints,
                                self._to_root))
        if self.tower is not None:
            for a, v in zip("xyz", self.bearing_displacement()):
                ch[f"towerTop_displacement_{a}"] = float(v)
        if self.secondary is not None:
            ch.update(self.secondary.channels())
        return ch

    def channel_units(self, columns) -> dict:
        return _ALL_CHANNELS.units(columns)

    # ------------------------------------------------------------------ mass properties
    def mass_properties(self) -> pd.DataFrame:
        """:func:`rotor_mass_properties` of this model's definition and blade options."""
        return rotor_mass_properties(self.defn, self.options.blade)
