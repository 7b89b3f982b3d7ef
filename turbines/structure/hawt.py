"""A complete horizontal-axis turbine in Exudyn (IWT-7.5-164 layout, report frames).

Flexible tower clamped at the ground; rigid nacelle (with the generator stator) on the tower top;
rigid rotor (hub and direct-drive generator rotor) on the shaft bearing, tilted; three blades on
pitch bearings at the hub radius, coned, prebent. Blade and tower models are chosen by name
(:mod:`turbines.structure.bodies`). The rotor degree of freedom is imposed (constant speed, smooth
ramp or
start at speed), free (against a generator torque law) or parked.

Frames. The model is *built* in a simulation frame whose x axis is the tilted shaft axis
(:func:`turbines.definition.frames.simulation_frame`), so that the rotor angle is one Tait-Bryan
coordinate
and the imposed speed a velocity-level coordinate constraint (no Python in the loop). Every
input and output passes through that one rotation here: :class:`TurbineModel` takes and returns
arrays in the report's global frame.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import exudyn as exu
import exudyn.itemInterface as eii
import numpy as np

from ..channels import Channel, ChannelSet
from ..definition import TurbineDefinition, frames
from ..errors import DefinitionError
from ..typed import Config, option
from .bodies import (
    BodyOptions,
    CmsBladeSet,
    CmsBody,
    PointMass,
    RigidBladeSet,
    RigidBody,
    States,
    Stations,
    add_blade,
    add_tower,
    blade_stations,
)
from .drive import Drive, DriveElement
from .hawt_channels import HawtChannels
from .hawt_parts import add_flexible_shaft, tower_strips
from .mass import MassProperties, inertia6, rna_rigid_body
from .simulation import SimulationModel


@dataclass(frozen=True)
class TurbineOptions(Config):
    """How to build the turbine model.

    ``tower=None`` makes the tower rigid (nacelle fixed). ``pitch_deg`` is fixed or a function of
    time [s] -> [deg] (all blades; a controller's actuator, read at any time in the step).
    ``load_stations`` are the arcs [m] of the aerodynamic load points (at the quarter chord, c2
    frames); ``section_stations`` the arcs where sectional loads
    are recovered (force summation, about 1 ms per output; empty by default). ``threads`` is
    Exudyn's thread count (2 helps beam blades on 2 cores). ``spectral_radius`` is the
    generalized-alpha rho_inf: 0.6 damps the lightly damped 2.9 Hz edgewise blade mode enough
    to keep the live-BEM coupling of the flexible IWT stable at h = 0.04 s (the algorithmic
    damping per mode is in docs/aero-hawt.md).
    """

    blade: BodyOptions = option(BodyOptions(model="cms"), doc="blade body")
    tower: BodyOptions | None = option(BodyOptions(model="cms"), doc="tower body; None: rigid")
    rotor: Drive = option(Drive(speed_rpm=10.0), doc="rotor drive")
    pitch_deg: Any = option(0.0, unit="deg", doc="fixed pitch, or a function of time [s]")
    gravity: bool = option(True)
    load_stations: tuple[float, ...] | None = option(None, ge=0.0, unit="m",
                                                     doc="arcs of the aerodynamic load points")
    section_stations: tuple[float, ...] = option((), ge=0.0, unit="m",
                                                 doc="arcs of the sectional-load channels")
    threads: int = option(2, ge=1, doc="Exudyn threads")
    spectral_radius: float = option(0.6, ge=0.0, le=1.0, doc="generalized-alpha rho_inf")
    blade_point_masses: tuple[PointMass, ...] = option((), doc="point masses on every blade")

    def _check(self):
        p = self.pitch_deg
        if not callable(p) and (isinstance(p, bool) or not isinstance(p, (int, float))
                                or not np.isfinite(p)):
            raise DefinitionError("expected a finite number or a function of time", None,
                                  "pitch_deg", p)
        for name, body in (("blade", self.blade), ("tower", self.tower)):
            if body is not None and body.model == "ancf":
                # ObjectANCFBeam's slopes carry no inertia in Exudyn 1.13: singular mass matrix
                raise DefinitionError("ancf bodies cannot be time-integrated (Exudyn 1.13); use "
                                      "rigid, cms or beam (ancf serves modal analysis of a "
                                      "clamped blade: flexrotor modal)", None, f"{name}.model",
                                      "ancf")


#: the model's channels (docs/assembly.md); k is the blade number, a the axis
CHANNELS = ChannelSet([
    Channel("time", "s", "simulation time"),
    Channel("rotorSpeed", "rad/s", "rotor speed about +x_s"),
    Channel("rotorAzimuth", "rad", "azimuth of blade 1 (0 up, clockwise seen from upwind)"),
    Channel("driveTorque", "N m", "torque the rotor delivers to the drive (+ = power out)"),
    Channel("generatorTorque", "N m", "generator torque (the drive torque)"),
    Channel("generatorPower", "W", "drive torque times rotor speed (generator speed, low-speed "
            "side, behind a flexible shaft)"),
    Channel("generatorSpeed", "rad/s", "generator (high-speed-shaft) speed: the gearbox ratio "
            "times the rotor speed, or the generator's own behind a flexible shaft"),
    Channel("shaftTwist", "rad", "rotor minus generator angle, low-speed side (0 without a "
            "flexible drivetrain)"),
    Channel("azimuth_*", "rad", "azimuth of blade k"),
    Channel("pitch_*", "rad", "pitch angle of blade k"),
    Channel("tipDeflection_*", "m", "tip displacement of blade k along axis a (blade root)"),
    Channel("bladeRootForce_*", "N", "blade-root force of blade k (root frame)"),
    Channel("bladeRootBending_*", "N m", "blade-root bending moment of blade k"),
    Channel("bladeRootTorsion_*", "N m", "blade-root torsion moment of blade k"),
    Channel("sectionForce_*", "N", "sectional force at a station of blade k"),
    Channel("sectionMoment_*", "N m", "sectional moment at a station of blade k"),
    Channel("towerTop_displacement_*", "m", "tower-top displacement along axis a"),
    Channel("towerTop_rotation_*", "rad", "tower-top rotation about axis a"),
    Channel("towerTopAcc_*", "m/s^2", "tower-top acceleration along axis a"),
    Channel("yawBearing_F*", "N", "yaw-bearing force along axis a"),
    Channel("yawBearing_M*", "N m", "yaw-bearing moment about axis a"),
    Channel("towerBottom_force_*", "N", "tower-bottom force along axis a"),
    Channel("towerBottom_bendingMoment_*", "N m", "tower-bottom moment about axis a"),
])
CHANNEL_UNITS = CHANNELS.exact_units()


class TurbineModel(HawtChannels, SimulationModel):
    """The assembled turbine. Use :meth:`run` to simulate; :meth:`blade_states` and
    :meth:`apply_blade_loads` (global frame arrays) are what an aerodynamic model needs."""

    def __init__(self, defn: TurbineDefinition, options: TurbineOptions = TurbineOptions()):
        self.defn, self.options = defn, options
        self.spectral_radius = options.spectral_radius
        lay = defn.layout
        self.n_blades = lay.blade_count
        self.R = frames.simulation_frame(np.radians(lay.shaft_tilt_deg))   # global <- sim
        g = options.gravity * defn.operation.gravity_m_s2
        self.gravity = self.R.T @ np.array([0.0, 0.0, -g])
        self.SC = exu.SystemContainer()
        mbs = self.mbs = self.SC.AddSystem()
        self._rigid_parts = []      # (node, mass, CG in node frame, inertia at CG, node axes)
        self._top_reference = None  # tower-top position and frame as built (set before a run)
        rotor = options.rotor
        self._rated_rpm = defn.operation.rated_rotor_speed_rpm
        omega0 = rotor.initial_speed(self._rated_rpm)
        self._omega0 = omega0
        # ---------------------------------------------------------- geometry (simulation frame)
        H = lay.tower_height_m
        top_g = np.array([0.0, 0.0, H])
        r_ts, hub_t = frames.shaft_in_tower_top(np.radians(lay.shaft_tilt_deg), lay.overhang_m,
                                                lay.shaft_height_m)
        self.hub_g = top_g + hub_t
        top, hub = self.R.T @ top_g, self.R.T @ self.hub_g
        # ---------------------------------------------------------- tower and nacelle
        stator = defn.rigid_bodies.get("generator_stator")
        parts = [(b.mass_kg, b.cg_m, b.inertia_kgm2) for b in defn.rigid_bodies.values()
                 if b.frame == "tower_top"]
        if stator is not None:
            parts.append((stator.mass_kg, hub_t + r_ts @ stator.cg_m,
                          r_ts @ stator.inertia_kgm2 @ r_ts.T))
        self.nacelle_node, self.nacelle_body = self._rigid(top, parts, self.R.T)
        nac_marker = mbs.AddMarker(eii.MarkerBodyRigid(bodyNumber=self.nacelle_body))
        sec = defn.tower.sections
        self.tower_drag_strips = None
        if options.tower is not None:
            # a tower with drag carries stations at every FE node (loads), else only the top
            drag = "drag_coefficient" in sec.columns and float(sec["drag_coefficient"].max()) > 0
            self.tower = add_tower(mbs, defn.tower, options.tower, gravity=self.gravity,
                                   base_rotation=self.R.T, top_mass=rna_rigid_body(defn),
                                   top_only=not drag)
            if drag:
                self.tower_drag_strips = tower_strips(
                    sec, np.asarray(self.tower.body.stations, float))
            self.base_joint = self.tower.clamp_joint
            self.yaw_joint = self.tower.attach_top(mbs, nac_marker)
        else:
            self.tower = None
            ground = mbs.AddObject(eii.ObjectGround())
            gm = mbs.AddMarker(eii.MarkerBodyRigid(bodyNumber=ground, localPosition=list(top)))
            self.yaw_joint = mbs.AddObject(eii.GenericJoint(markerNumbers=[gm, nac_marker],
                                                            constrainedAxes=[1] * 6))
            self.base_joint = None
        # ---------------------------------------------------------- rotor (hub + generator rotor)
        rparts = [(b.mass_kg, b.cg_m, b.inertia_kgm2) for k, b in defn.rigid_bodies.items()
                  if b.frame == "shaft" and k != "generator_stator"]
        dt = defn.drivetrain
        if dt is not None and not dt.flexible and dt.generator_inertia_kgm2 > 0:
            # a rigid shaft: the geared generator is rotor inertia J_g N^2 about the shaft
            rparts.append((0.0, np.zeros(3),
                           np.diag([dt.rotor_side_generator_inertia_kgm2, 0.0, 0.0])))
        self.rotor_node = mbs.AddNode(eii.NodeRigidBodyRxyz(
            referenceCoordinates=[*list(hub), 0.0, 0.0, 0.0],
            initialVelocities=[0.0, 0.0, 0.0, omega0, 0.0, 0.0]))
        hub_mass = _combine(rparts)
        m, c, J = hub_mass
        self._rigid_parts.append((self.rotor_node, m, c, J))
        self.rotor_body = mbs.AddObject(eii.ObjectRigidBody(
            nodeNumber=self.rotor_node, mass=m, centerOfMass=list(c),
            inertia=inertia6(hub_mass.inertia_about())))
        rotor_marker = mbs.AddMarker(eii.MarkerBodyRigid(bodyNumber=self.rotor_body))
        bearing = mbs.AddMarker(eii.MarkerBodyRigid(bodyNumber=self.nacelle_body,
                                                    localPosition=list(hub - top)))
        self.shaft_joint = mbs.AddObject(eii.GenericJoint(markerNumbers=[bearing, rotor_marker],
                                                          constrainedAxes=[1, 1, 1, 0, 1, 1]))
        nacelle_node = self.nacelle_node
        self.generator_node = None
        self.gearbox_ratio = 1.0 if dt is None else dt.gearbox_ratio
        drive_node, drive_coordinate, drive_marker = self.rotor_node, 3, rotor_marker
        if dt is not None and dt.flexible:
            drive_node, drive_marker, self.shaft_spring = add_flexible_shaft(
                mbs, self.rotor_node, dt, omega0)
            self.generator_node, drive_coordinate = drive_node, 0
        self.drive_coordinate = (drive_node, drive_coordinate)   # the drive's node coordinate
        self.drive = DriveElement(mbs, rotor, self._rated_rpm, drive_node, drive_coordinate,
                                  drive_marker, nac_marker,
                                  lambda: self._out(nacelle_node, "RotationMatrix")
                                  .reshape(3, 3)[:, 0],
                                  coordinate_load=drive_node != self.rotor_node,
                                  # an imposed speed can be released (the torque loads exist)
                                  switchable=rotor.mode == "imposed")
        # ---------------------------------------------------------- blades on pitch bearings
        blade = defn.blade
        arcs = options.load_stations
        if arcs is None:      # 30 equal strips, stations at their centres
            arcs = blade.arc_length_m * (np.arange(30) + 0.5) / 30
        self.load_stations = blade_stations(blade, np.asarray(arcs, float), chord_fraction=0.25)
        sec = np.asarray(options.section_stations, float)
        self.section_arcs = sec
        self._stations = _merge_stations(self.load_stations,
                                         blade_stations(blade, np.append(sec, blade.arc_length_m)))
        self._n_load = len(self.load_stations.arc)
        bopt = options.blade
        if bopt.model == "cms" and bopt.reference_speed_rad_s == 0.0:
            bopt = bopt.replace(reference_speed_rad_s=rotor.omega(self._rated_rpm))
        self._pitch_built = self._pitch(0.0)      # a controller's pitch moves on from it
        # a pitch that moves turns the bearings' joint frames each step (_before_solve)
        self._pitch_driven = callable(options.pitch_deg)
        self._pitch_set = 0.0                     # the bearings' turn now [rad]
        self._bearing_markers = []                # (hub-side marker, its R0, its origin)
        pitch0 = np.radians(self._pitch_built)
        self.blades, self.pitch_joints, self._root0 = [], [], []
        for k in range(self.n_blades):
            psi = np.radians(rotor.azimuth_deg) + 2 * np.pi * k / self.n_blades
            R0, o = frames.blade_root_in_shaft(psi, lay.hub_radius_m, np.radians(lay.cone_deg), 0.0)
            Rp, _ = frames.blade_root_in_shaft(psi, lay.hub_radius_m, np.radians(lay.cone_deg),
                                               pitch0)
            body = add_blade(mbs, blade, bopt, root_position=hub + o, root_rotation=Rp,
                             stations=self._stations, gravity=self.gravity,
                             point_masses=[p.as_tuple() for p in options.blade_point_masses],
                             angular_velocity=np.array([omega0, 0.0, 0.0]), rotation_centre=hub)
            parent = mbs.AddMarker(eii.MarkerBodyRigid(
                bodyNumber=self.rotor_body, localHT=exu.HT(rotation=R0, translation=list(o))))
            joint = body.attach(mbs, parent, R0)
            self._bearing_markers.append((parent, R0, o))
            self.blades.append(body)
            self.pitch_joints.append(joint)
            self._root0.append((psi, R0))
        self._batch = CmsBladeSet(self.blades) if all(isinstance(b, CmsBody)
                                                      for b in self.blades) else None
        # batched station states and loads: cms blades (also their channels), or rigid ones
        self._state_set = self._batch or (RigidBladeSet(self.blades) if all(
            isinstance(b, RigidBody) for b in self.blades) else None)
        self.threads = options.threads
        self._init_records()
        self._blade_loads = [np.zeros((self._n_load, 3)) for _ in self.blades]
        self._tower_loads = None       # tower drag [N] at the tower stations (global)
        self._load_lead, self._load_back = 0.0, self.R
        self._blade_moments = [np.zeros((self._n_load, 3)) for _ in self.blades]
        mbs.Assemble()
        self.status = "built"

    # ------------------------------------------------------------------ helpers
    def _rigid(self, origin, parts, R_to_sim):
        """A rigid body on an Euler-parameter node at ``origin`` (sim) from parts given in a
        frame rotated by ``R_to_sim`` (sim <- parts frame) relative to the origin."""
        props = _combine(parts).transformed(R_to_sim)
        m, c, J = props
        node = self.mbs.AddNode(eii.NodeRigidBodyEP(
            referenceCoordinates=[*list(origin), 1.0, 0.0, 0.0, 0.0]))
        body = self.mbs.AddObject(eii.ObjectRigidBody(
            nodeNumber=node, mass=m, centerOfMass=list(c), inertia=inertia6(props.inertia_about())))
        self._rigid_parts.append((node, m, c, J))
        return node, body

    def _pitch(self, t: float) -> float:
        p = self.options.pitch_deg
        return float(p(t)) if callable(p) else float(p)

    def _before_solve(self, t: float) -> None:
        """Turn the pitch bearings to the pitch at ``t``, the end of the step Exudyn solves
        next (the time at which an offset user function would be evaluated in every Newton
        iteration): the joints' frame on the hub side is rotated by R_z(-(pitch(t) - built
        pitch)) about z_b. Setting the frame once per step replaces a Python offset function
        that Exudyn called about 50 times a step."""
        if not self._pitch_driven:
            return
        d = math.radians(self._pitch(t) - self._pitch_built)
        if d != self._pitch_set:
            turn = frames.rot_z(-d)
            for marker, R0, o in self._bearing_markers:
                self.mbs.SetMarkerParameter(marker, "localHT",
                                            exu.HT(rotation=R0 @ turn, translation=list(o)))
            self._pitch_set = d

    def _out(self, node, kind):
        """Node output ``kind`` (an OutputVariableType name); within a run's pre-step hook
        read once per step (read-only: the memo hands the same array to every caller)."""
        memo = self._step_outputs
        if memo is None:
            return np.asarray(self.mbs.GetNodeOutput(node, getattr(exu.OutputVariableType,
                                                                   kind)))
        key = (int(node), kind)
        value = memo.get(key)
        if value is None:
            value = np.asarray(self.mbs.GetNodeOutput(node, getattr(exu.OutputVariableType,
                                                                    kind)))
            value.flags.writeable = False
            memo[key] = value
        return value

    # ------------------------------------------------------------------ aero interface
    def blade_states(self, lead: float = 0.0) -> list[States]:
        """Kinematics of every blade's load stations (quarter chord, c2 frames), global frame,
        now or ``lead`` [s] ahead (second-order Taylor step, :meth:`Body.states`)."""
        st = self.blade_state_arrays(lead)
        return [States(position=st.position[k], rotation=st.rotation[k],
                       velocity=st.velocity[k], angular_velocity=st.angular_velocity[k])
                for k in range(len(self.blades))]

    def blade_state_arrays(self, lead: float = 0.0) -> States:
        """:meth:`blade_states` as one :class:`States` of arrays (blades, stations, ...)."""
        n = self._n_load
        if self._state_set is not None:
            p, rot, v, w = self._state_set.states(self.mbs, lead=lead)
            p, rot, v, w = p[:, :n], rot[:, :n], v[:, :n], w[:, :n]
        else:
            sts = [b.states(self.mbs, lead=lead) for b in self.blades]
            p, rot, v, w = (np.array([getattr(s, f)[:n] for s in sts]) for f in
                            ("position", "rotation", "velocity", "angular_velocity"))
        RT = self.R.T
        return States(position=p @ RT, rotation=self.R @ rot, velocity=v @ RT,
                      angular_velocity=w @ RT)

    def apply_blade_loads(self, forces, moments=None, lead: float = 0.0) -> None:
        """Set forces (n,3) [N] and moments (n,3) [N m] at each blade's load stations, global,
        acting at the stations of :meth:`blade_states` with the same ``lead`` [s]."""
        self._load_lead = float(lead)
        if self._state_set is not None and self._state_set.has_states:
            f = np.asarray(forces, float)
            m = np.zeros_like(f) if moments is None else np.asarray(moments, float)
            self._blade_loads, self._blade_moments = list(f), list(m)
            pad = len(self.blades[0].stations) - self._n_load
            z = np.zeros((len(self.blades), pad, 3))
            self._state_set.apply_loads(self.mbs, np.concatenate([f @ self.R, z], axis=1),
                                    np.concatenate([m @ self.R, z], axis=1))
            return
        for k, body in enumerate(self.blades):
            f = np.asarray(forces[k], float)
            m = np.zeros_like(f) if moments is None else np.asarray(moments[k], float)
            self._blade_loads[k], self._blade_moments[k] = f, m
            pad = len(body.stations) - self._n_load
            body.apply_loads(self.mbs, np.vstack([f @ self.R, np.zeros((pad, 3))]),
                             np.vstack([m @ self.R, np.zeros((pad, 3))]), lead=lead)

    # ------------------------------------------------------------------ linearisation
    def _cms_blade(self, k: int) -> CmsBody:
        b = self.blades[k]
        if not isinstance(b, CmsBody):
            raise DefinitionError("the modal linearisation needs cms blades", None,
                                  "blade.model", b.model)
        return b

    def blade_modal_system(self, k: int = 0):
        """Reduced mass, damping and stiffness matrices (nm x nm) of ``cms`` blade k in its
        modal coordinates (stiffness with the geometric stiffness of the reference speed), and
        the family labels of its reduced modes."""
        b = self._cms_blade(k)
        return b.M_r, b.D_r, b.K0_r + b.KG_r, list(b.families)

    def blade_states_perturbed(self, k: int, dq=None, dqd=None) -> States:
        """Load-station states of ``cms`` blade k (global frame, as :meth:`blade_states`)
        with its modal coordinates and velocities changed by ``dq``, ``dqd`` from the current
        state (the floating frame kept)."""
        b = self._cms_blade(k)
        kin = b.kinematics(self.mbs)
        if dq is not None:
            kin = kin._replace(q=kin.q + np.asarray(dq, float))
        if dqd is not None:
            kin = kin._replace(qd=kin.qd + np.asarray(dqd, float))
        st = b.states(self.mbs, kin=tuple(kin))
        n = self._n_load
        return States(position=st.position[:n] @ self.R.T, rotation=self.R @ st.rotation[:n],
                      velocity=st.velocity[:n] @ self.R.T,
                      angular_velocity=st.angular_velocity[:n] @ self.R.T)

    def blade_modal_loads(self, k: int, forces, moments) -> np.ndarray:
        """Generalised forces on ``cms`` blade k's modal coordinates of forces and moments
        (n, 3) at its load stations (global frame), as :meth:`apply_blade_loads` applies them."""
        b = self._cms_blade(k)
        A = b.kinematics(self.mbs).rotation
        n = self._n_load
        fb = np.asarray(forces, float) @ self.R @ A          # global -> simulation -> body
        mb = np.asarray(moments, float) @ self.R @ A
        return np.einsum("nim,ni->m", b._u[:n], fb) + np.einsum("nim,ni->m", b._r[:n], mb)

    def hub_position(self) -> np.ndarray:
        """Current hub centre [m], global frame."""
        return self.R @ self._out(self.rotor_node, "Position")

    @property
    def shaft_axis(self) -> np.ndarray:
        """Current shaft axis (downwind) in the global frame."""
        A = self._out(self.nacelle_node, "RotationMatrix").reshape(3, 3)
        return self.R @ A[:, 0]

    # ------------------------------------------------------------------ channels
    def rotor_speed(self) -> float:
        A = self._out(self.nacelle_node, "RotationMatrix").reshape(3, 3)
        w = self._out(self.rotor_node, "AngularVelocity") - self._out(self.nacelle_node,
                                                                      "AngularVelocity")
        return float(w @ A[:, 0])

    def shaft_torque(self) -> float:
        """Torque [N m] the rotor delivers to the drive about +x_s (power taken out for
        positive speed): the drive constraint's reaction, or the generator torque."""
        return self.drive.torque()

    def _before_run(self):
        self._top_reference_setup()

    def tower_state_arrays(self, lead: float = 0.0) -> States:
        """Positions, frames and velocities of the tower stations (global frame)."""
        st = self.tower.body.states(self.mbs, lead=lead)
        RT = self.R.T
        return States(position=st.position @ RT, rotation=self.R @ st.rotation,
                      velocity=st.velocity @ RT, angular_velocity=st.angular_velocity @ RT)

    def apply_tower_loads(self, forces, lead: float = 0.0) -> None:
        """Set forces (n,3) [N] at the tower stations, global frame."""
        f = np.asarray(forces, float)
        self._tower_loads = f
        self.tower.body.apply_loads(self.mbs, f @ self.R, np.zeros_like(f), lead=lead)

    def release(self, resistant_torque_nm: float) -> None:
        """Remove the imposed speed and brake the drive with a constant torque [N m] (a
        generator of zero torque slope); the drive must have been built ``imposed``."""
        if self.drive.constraint is None:
            raise ValueError("only an imposed rotor speed can be released")
        self.drive.release(resistant_torque_nm)

    def drive_speed(self) -> float:
        """Speed [rad/s] the drive sees: the generator's (low-speed side) behind a flexible
        shaft, else the rotor's."""
        if self.generator_node is None:
            return self.rotor_speed()
        return float(np.ravel(self._out(self.generator_node, "Coordinates_t"))[0])

    def _before_step(self, t, h):
        self.drive.before_step(t, h, self.drive_speed())

    def channel_units(self, columns) -> dict:
        return channel_units(columns)

    def _top_reference_setup(self):
        if self.tower is not None and self._top_reference is None:
            st = self.tower.body.states(self.mbs)
            self._top_reference = st.position[-1].copy()
            self._top_rotation_ref = st.rotation[-1].copy()


def channel_units(columns) -> dict:
    """Units of the channels, by name (:data:`CHANNELS`)."""
    return CHANNELS.units(columns)


def _merge_stations(a, b):
    return Stations(arc=np.concatenate([a.arc, b.arc]), point=np.vstack([a.point, b.point]),
                    frame=np.concatenate([a.frame, b.frame]))


def _combine(parts) -> MassProperties:
    """Total of (mass, cg, inertia at own cg) parts."""
    return MassProperties.total(MassProperties(*p) for p in parts)
