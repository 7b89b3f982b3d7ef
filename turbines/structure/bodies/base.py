"""What every body shares: station kinematics (:class:`States`), stations, the array
interface (:class:`Body`) and small Exudyn helpers."""
from __future__ import annotations

from dataclasses import dataclass

import exudyn as exu
import exudyn.itemInterface as eii
import numpy as np

from ...definition import frames
from ...definition.blade_geometry import sections_at_z, structural_stations, z_of_arc
from ...definition.frames import cross_rows
from ...errors import DefinitionError


@dataclass
class States:
    """Kinematics at the stations, global frame: ``position`` (n,3) [m], ``rotation`` (n,3,3)
    (global <- station frame), ``velocity`` (n,3) [m/s], ``angular_velocity`` (n,3) [rad/s]."""

    position: np.ndarray
    rotation: np.ndarray
    velocity: np.ndarray
    angular_velocity: np.ndarray


# ---------------------------------------------------------------------- helpers
_cross = cross_rows


_skew = _skew_n = frames.skew


def _along_axis(r_ec: np.ndarray, position: np.ndarray) -> np.ndarray:
    """Principal frames turned (minimally) so that their z axis is the tangent of the polyline
    through the node positions: Exudyn's beam reads a node frame's misalignment with the
    element axis as an initial shear, which couples bending into twist."""
    t = np.gradient(position, axis=0)
    t /= np.linalg.norm(t, axis=1)[:, None]
    out = []
    for R, tn in zip(r_ec, t):
        z = R[:, 2]
        v = np.cross(z, tn)
        s, c = np.linalg.norm(v), float(z @ tn)
        if s < 1e-14:
            out.append(R)
            continue
        K = frames.skew(v / s)
        out.append((np.eye(3) + s * K + (1 - c) * (K @ K)) @ R)
    return np.array(out)


def _beam_node_frame(r_ec: np.ndarray) -> np.ndarray:
    """Exudyn beams run along local x: node frame columns (tangent, x_ec, y_ec)."""
    return np.column_stack([r_ec[:, 2], r_ec[:, 0], r_ec[:, 1]])


def _output(mbs, node, kind):
    return np.asarray(mbs.GetNodeOutput(node, getattr(exu.OutputVariableType, kind)))


class Body:
    """Common interface of the bodies; use :func:`add_blade` / :func:`add_tower` to create one.

    Attributes
    ----------
    model : str
    root_marker : int
        Exudyn rigid marker at the body frame origin (blade root / tower base), for joints.
    stations : (n,) float
        Arc positions [m] of the load/measurement stations.
    mass_kg : float
    """

    model: str
    root_marker: int
    stations: np.ndarray
    mass_kg: float
    #: the lumps' own inertias about their centres (k, 3, 3) [kg m^2] in body axes, for bodies
    #: on one floating frame (rigid, cms); None for beams (each node turns by itself)
    lump_rotary: np.ndarray | None = None

    def frame_rates(self, mbs):
        """(rotation (3, 3), angular velocity (3,) [rad/s], angular acceleration (3,)
        [rad/s^2]) of the body's frame node, global."""
        return (_output(mbs, self.node, "RotationMatrix").reshape(3, 3),
                _output(mbs, self.node, "AngularVelocity"),
                _output(mbs, self.node, "AngularAcceleration"))

    def states(self, mbs, kin=None, lead: float = 0.0) -> States:  # pragma: no cover
        """Station kinematics now, or ``lead`` [s] ahead: the body's coordinates (or frames)
        moved on by a second-order Taylor step with their current velocities and accelerations
        (:func:`turbines.definition.frames.advance_frame`). A load held constant over a time step
        acts
        like its value at mid-step, so a coupling evaluates it at ``lead = h / 2``."""
        raise NotImplementedError

    def attach(self, mbs, parent_marker: int, parent_rotation=np.eye(3)) -> int:
        """Clamp the body's root rigidly to ``parent_marker`` whose frame has the global
        orientation ``parent_rotation`` in the reference configuration; returns the joint.

        The joint frames must coincide in the reference state: the child side gets a marker
        rotated by ``C^T P`` (C: root frame, P: parent frame, both global)."""
        rel = self.root_rotation_ref.T @ np.asarray(parent_rotation)
        child = mbs.AddMarker(eii.MarkerNodeRigid(nodeNumber=self.root_node,
                                                  localHT=exu.HT(rotation=rel,
                                                                 translation=[0.0, 0.0, 0.0])))
        return mbs.AddObject(eii.GenericJoint(markerNumbers=[parent_marker, child],
                                              constrainedAxes=[1] * 6))

    def root_frame(self, mbs):
        """Current (position, rotation global <- body frame) of the body's root."""
        raise NotImplementedError  # pragma: no cover

    def clamp(self, mbs) -> int:
        """Clamp the root to the ground where it is."""
        ground = mbs.AddObject(eii.ObjectGround())
        gm = mbs.AddMarker(eii.MarkerBodyRigid(bodyNumber=ground,
                                               localPosition=list(self.root_position_ref)))
        return self.attach(mbs, gm)

    def apply_loads(self, mbs, force: np.ndarray, moment: np.ndarray | None = None,
                    lead: float = 0.0) -> None:
        """Set the loads at the stations: ``force`` (n,3) [N], ``moment`` (n,3) [N m], global,
        acting at the stations as :meth:`states` gave them for the same ``lead`` [s]."""
        raise NotImplementedError  # pragma: no cover

    def accelerations(self, mbs) -> np.ndarray:
        """Global accelerations (n,3) [m/s^2] of the station points."""
        raise NotImplementedError  # pragma: no cover

    def scale_damping(self, mbs, factor: float) -> None:
        """Multiply the body's structural damping by ``factor`` (relative to as built; 1
        restores it). Used to settle start-up transients quickly; no-op for rigid bodies."""

    def kinematics(self, mbs):
        """State fetched once per step for reuse (``kin=`` argument); None where a body has
        nothing to share."""
        return None

    def mass_points(self, mbs):
        """(arc (k,), mass (k,) [kg], position (k,3) [m], acceleration (k,3) [m/s^2]) of the
        lumped masses of the body, global; used to recover sectional loads by force summation
        (the rotary inertia of the sections is left out)."""
        raise NotImplementedError  # pragma: no cover

    def _check_loads(self, force, moment):
        force = np.asarray(force, dtype=float)
        moment = np.zeros_like(force) if moment is None else np.asarray(moment, dtype=float)
        if force.shape != (len(self.stations), 3) or moment.shape != force.shape:
            raise ValueError(f"loads must have shape ({len(self.stations)}, 3); got "
                             f"{force.shape} and {moment.shape}")
        if not (np.isfinite(force).all() and np.isfinite(moment).all()):
            raise ValueError("loads contain NaN or infinite values")
        return force, moment


def _frame_loads(mbs, marker):
    f = mbs.AddLoad(eii.LoadForceVector(markerNumber=marker, loadVector=[0.0, 0.0, 0.0]))
    t = mbs.AddLoad(eii.LoadTorqueVector(markerNumber=marker, loadVector=[0.0, 0.0, 0.0]))
    return f, t



@dataclass(frozen=True)
class Stations:
    """Station arcs (n,) [m], points (n,3) and frames (n,3,3) in the body frame."""

    arc: np.ndarray
    point: np.ndarray
    frame: np.ndarray


def blade_stations(blade, arc=None, chord_fraction: float | None = None) -> Stations:
    """Stations on a blade: by default on the elastic axis with the principal-axis frames; with
    ``chord_fraction`` (e.g. 0.25) the point on the chord at that fraction from the leading edge,
    with the c2 airfoil frame (where aerodynamic loads act)."""
    arc = np.linspace(0, blade.arc_length_m, 11)[1:] if arc is None else np.asarray(arc, float)
    if np.any(arc < 0) or np.any(arc > blade.arc_length_m + 1e-9):
        raise DefinitionError(f"stations must lie in 0..{blade.arc_length_m} m of arc", None,
                              "stations", arc.tolist())
    st = structural_stations(blade, arc)
    if chord_fraction is None:
        return Stations(arc=arc, point=st.position, frame=st.r_ec)
    sec = sections_at_z(blade, z_of_arc(blade, arc))
    point = sec.half_chord + ((0.5 - chord_fraction) * sec.chord)[:, None] * sec.r_c2[:, :, 0]
    return Stations(arc=arc, point=point, frame=sec.r_c2)

