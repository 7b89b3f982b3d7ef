"""``rigid`` bodies: one rigid body with the mass, centre of gravity and inertia of the lumps."""
from __future__ import annotations

import exudyn as exu
import exudyn.itemInterface as eii
import numpy as np

from ...definition import frames
from ...definition.frames import cross_rows
from ..beamfe import BeamFE
from ..mass import inertia6, lump_rotary_inertias, lumps_properties
from .base import Body, States, _frame_loads, _output


class RigidBody(Body):
    """A rigid blade: node at the root frame, mass properties of the whole blade."""

    def __init__(self, mbs, fe: BeamFE, lumps, origin, rotation, stations, gravity, omega, centre):
        self.model = "rigid"
        mp = lumps_properties(fe, lumps)
        m, com, J = mp.mass, mp.cg, mp.inertia_about()
        self.mass_kg, self.com, self.inertia = m, com, J
        self._lump_arc = fe.arc.copy()
        self.lump_mass = np.array([l[0] for l in lumps])
        self.lump_rotary = lump_rotary_inertias(fe, lumps)
        self._lump_pos = np.array([p + fe.frame[i] @ l[1] for i, (l, p) in
                                   enumerate(zip(lumps, fe.position))])
        v0 = cross_rows(omega, origin - centre)
        rbu = exu.rigidBodyUtilities
        ep0 = rbu.RotationMatrix2EulerParameters(rotation)
        self.node = mbs.AddNode(eii.NodeRigidBodyEP(
            referenceCoordinates=list(origin) + list(ep0),
            initialVelocities=list(v0) + list(rbu.AngularVelocity2EulerParameters_t(omega, ep0))))
        self.body = mbs.AddObject(eii.ObjectRigidBody(
            nodeNumber=self.node, mass=m, centerOfMass=list(com),
            inertia=inertia6(J)))
        self.root_marker = mbs.AddMarker(eii.MarkerNodeRigid(nodeNumber=self.node))
        self.root_node = self.node
        self.root_rotation_ref, self.root_position_ref = rotation, origin
        if np.any(gravity):
            mm = mbs.AddMarker(eii.MarkerBodyMass(bodyNumber=self.body))
            mbs.AddLoad(eii.LoadMassProportional(markerNumber=mm, loadVector=list(gravity)))
        self.stations = stations.arc
        self._local = stations.point
        self._frames = stations.frame
        self._loads = self._frame_loads = _frame_loads(mbs, self.root_marker)

    def root_frame(self, mbs):
        return (_output(mbs, self.node, "Position"),
                _output(mbs, self.node, "RotationMatrix").reshape(3, 3))

    def _pose(self, mbs, lead=0.0):
        A = _output(mbs, self.node, "RotationMatrix").reshape(3, 3)
        pose = (_output(mbs, self.node, "Position"), A, _output(mbs, self.node, "Velocity"),
                _output(mbs, self.node, "AngularVelocity"))
        if lead:
            pose = frames.advance_frame(*pose, _output(mbs, self.node, "Acceleration"),
                                        _output(mbs, self.node, "AngularAcceleration"), lead)
        return pose

    def states(self, mbs, kin=None, lead: float = 0.0) -> States:
        r, A, v, w = self._pose(mbs, lead)
        arm = self._local @ A.T
        return States(position=r + arm, rotation=A @ self._frames,
                      velocity=v + cross_rows(w, arm),
                      angular_velocity=np.repeat(w[None], len(arm), 0))

    def _rigid_acc(self, mbs, local):
        r, A, _v, w = self._pose(mbs)
        a0 = _output(mbs, self.node, "Acceleration")
        al = _output(mbs, self.node, "AngularAcceleration")
        arm = local @ A.T
        return frames.point_acceleration(a0, al, w, arm), r + arm

    def accelerations(self, mbs):
        return self._rigid_acc(mbs, self._local)[0]

    def mass_points(self, mbs, kin=None):
        acc, pos = self._rigid_acc(mbs, self._lump_pos)
        return self._lump_arc, self.lump_mass, pos, acc

    def apply_loads(self, mbs, force, moment=None, lead: float = 0.0):
        force, moment = self._check_loads(force, moment)
        _r, A, _, _ = self._pose(mbs, lead)
        arm = self._local @ A.T
        mbs.SetLoadParameter(self._loads[0], "loadVector", list(force.sum(0)))
        mbs.SetLoadParameter(self._loads[1], "loadVector",
                             list((cross_rows(arm, force) + moment).sum(0)))


