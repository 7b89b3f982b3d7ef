"""Node-chain bodies: the geometrically exact ``beam`` and the ``ancf`` beam share stations,
state interpolation and load distribution (:class:`_NodeChain`)."""
from __future__ import annotations

import exudyn as exu
import exudyn.itemInterface as eii
import numpy as np
from exudyn.rigidBodyUtilities import RotationMatrix2RotationVector

from ...definition import frames
from ...definition.blade_geometry import structural_stations
from ...definition.frames import cross_rows
from ..mass import tributary_lumps, with_point_masses
from .base import Body, States, Stations, _beam_node_frame, _frame_loads, _output


class _NodeChain(Body):
    """Stations interpolated between the nodes of a beam chain (rigid-body nodes)."""

    _dampers: tuple = ()     # (connector item, damping matrix as built); set per body

    def scale_damping(self, mbs, factor: float) -> None:
        for item, D in self._dampers:
            mbs.SetObjectParameter(item, "damping", factor * D)

    def _bind_stations(self, node_arc, stations):
        self._node_arc = np.asarray(node_arc)
        self.root_node = self.nodes[0]
        self.root_position_ref = self._node_ref[0][0]
        self.root_rotation_ref = self._node_ref[1][0]
        self.stations = stations.arc
        idx = np.clip(np.searchsorted(node_arc, stations.arc, side="right") - 1, 0,
                      len(node_arc) - 2)
        xi = (stations.arc - node_arc[idx]) / (node_arc[idx + 1] - node_arc[idx])
        self._idx, self._xi = idx, xi
        # station point and frame relative to the element's axis point and frame at the
        # station's arc (positions linear, rotations interpolated about the relative axis)
        axis, R = self._element_frames(*self._node_ref)
        self._offset = np.einsum("nji,nj->ni", R, stations.point - axis)
        self._frames = np.einsum("nji,njk->nik", R, stations.frame)

    def _element_frames(self, p, R):
        """Axis points and frames of the element at each station's arc, from node positions
        p (N,3) and rotations R (N,3,3)."""
        i, xi = self._idx, self._xi
        return ((1 - xi)[:, None] * p[i] + xi[:, None] * p[i + 1],
                frames.interpolate_rotation(R[i], R[i + 1], xi))

    def root_frame(self, mbs):
        R0 = _output(mbs, self.nodes[0], "RotationMatrix").reshape(3, 3)
        R = R0 @ self.root_rotation_ref.T @ self.body_rotation_ref
        return _output(mbs, self.nodes[0], "Position"), R

    def node_states(self, mbs, lead: float = 0.0):
        """Node positions, rotations, velocities, angular velocities (global), ``lead`` [s]
        ahead (the rotation then turns with the angular velocity only: see
        :meth:`node_accelerations`)."""
        p = np.array([_output(mbs, n, "Position") for n in self.nodes])
        R = np.array([_output(mbs, n, "RotationMatrix").reshape(3, 3) for n in self.nodes])
        v = np.array([_output(mbs, n, "Velocity") for n in self.nodes])
        w = np.array([_output(mbs, n, "AngularVelocity") for n in self.nodes])
        if lead:
            return frames.advance_frame(p, R, v, w, *self.node_accelerations(mbs), lead)
        return p, R, v, w

    def _positions(self, p, R):
        """Station positions, their arms from the element axis and their frames, for node
        states p, R."""
        axis, Rs = self._element_frames(p, R)
        arm = (Rs @ self._offset[:, :, None])[:, :, 0]
        return axis + arm, arm, Rs

    def _interpolate(self, x):
        i, xi = self._idx, self._xi[:, None]
        return (1 - xi) * x[i] + xi * x[i + 1]

    def states(self, mbs, kin=None, lead: float = 0.0) -> States:
        p, R, v, w = self.node_states(mbs, lead)
        pos, arm, Rs = self._positions(p, R)
        ws = self._interpolate(w)
        return States(position=pos, rotation=Rs @ self._frames,
                      velocity=self._interpolate(v) + cross_rows(ws, arm), angular_velocity=ws)

    def node_accelerations(self, mbs):
        """Node accelerations; Lie-group (beam) and ANCF nodes do not output angular
        accelerations in Exudyn 1.13.6, so those are zero here (it drops alpha x d of the
        mass-centre offset, |d| <= 0.3 m on the IWT blade, in the sectional-load recovery)."""
        a = np.array([_output(mbs, n, "Acceleration") for n in self.nodes])
        return a, np.zeros_like(a)

    def accelerations(self, mbs):
        p, R, _v, w = self.node_states(mbs)
        a, al = self.node_accelerations(mbs)
        _, arm, _ = self._positions(p, R)
        return frames.point_acceleration(self._interpolate(a), self._interpolate(al),
                                         self._interpolate(w), arm)

    def mass_points(self, mbs, kin=None):
        p, R, _v, w = self.node_states(mbs)
        a, al = self.node_accelerations(mbs)
        arm = np.einsum("nij,nj->ni", R, self._com_local)
        acc = frames.point_acceleration(a, al, w, arm)
        return self._node_arc, self._node_mass, p + arm, acc

    def apply_loads(self, mbs, force, moment=None, lead: float = 0.0):
        """Each station load goes to its two neighbouring nodes, split linearly in arc, with
        the moment of the force about each node."""
        force, moment = self._check_loads(force, moment)
        if lead:
            p, R, _, _ = self.node_states(mbs, lead)
        else:
            p = np.array([_output(mbs, n, "Position") for n in self.nodes])
            R = np.array([_output(mbs, n, "RotationMatrix").reshape(3, 3) for n in self.nodes])
        st = self._positions(p, R)[0]
        F = np.zeros((len(self.nodes), 3))
        M = np.zeros_like(F)
        for nodes, wgt in ((self._idx, 1 - self._xi), (self._idx + 1, self._xi)):
            np.add.at(F, nodes, wgt[:, None] * force)
            np.add.at(M, nodes, wgt[:, None] * (moment + cross_rows(st - p[nodes], force)))
        for node, (lf, lt) in enumerate(self._loads):
            mbs.SetLoadParameter(lf, "loadVector", F[node].tolist())
            mbs.SetLoadParameter(lt, "loadVector", M[node].tolist())


class BeamBody(_NodeChain):
    """Geometrically exact beam (see module docstring)."""

    def __init__(self, mbs, node_pos, node_R, node_arc, sections, beta, stations, gravity,
                 omega, centre, ancf=False, point_masses=(), body_rotation=None):
        self.model = "ancf" if ancf else "beam"
        #: global <- body frame of the reference state (blade root or tower base)
        self.body_rotation_ref = np.eye(3) if body_rotation is None else np.asarray(body_rotation)
        self._node_ref = (node_pos, node_R)
        lumps = with_point_masses(tributary_lumps(sections, node_arc), node_arc, point_masses)
        self.nodes = []
        for p, R in zip(node_pos, node_R):
            v0 = cross_rows(omega, p - centre)
            self.nodes.append(mbs.AddNode(eii.NodeRigidBodyRotVecLG(
                referenceCoordinates=list(p) + list(RotationMatrix2RotationVector(R)),
                initialVelocities=list(v0) + list(R.T @ omega))))
        self.mass_kg = 0.0
        self.bodies = []
        self._node_mass = np.array([l[0] for l in lumps])
        self._com_local = np.array([[0.0, l[1][0], l[1][1]] for l in lumps])
        for node, (m, d, ix, iy, seg) in zip(self.nodes, lumps):
            J = np.diag([ix + iy, ix + seg, iy + seg])       # node axes: tangent, x_ec, y_ec
            dn = np.array([0.0, d[0], d[1]])
            self.bodies.append(mbs.AddObject(eii.ObjectRigidBody(
                nodeNumber=node, mass=m, centerOfMass=list(dn),
                inertia=[J[0, 0], J[1, 1], J[2, 2], 0.0, 0.0, 0.0])))
            self.mass_kg += m
        markers = [mbs.AddMarker(eii.MarkerNodeRigid(nodeNumber=n)) for n in self.nodes]
        self._dampers = []
        for e in range(len(self.nodes) - 1):
            s = np.linspace(node_arc[e], node_arc[e + 1], 9)
            avg = {k: np.mean([sections.at(x)[k] for x in s]) for k in
                   ("ea", "ga_x", "ga_y", "gj", "ei_x", "ei_y")}
            L = float(np.linalg.norm(node_pos[e + 1] - node_pos[e]))
            sec = exu.BeamSection()
            sec.stiffnessMatrix = np.diag([avg["ea"], avg["ga_x"], avg["ga_y"], avg["gj"],
                                           avg["ei_x"], avg["ei_y"]])
            # the mass is in the node bodies; a small section mass keeps the element regular
            sec.massPerLength = 1e-6 * sections.at(s[4])["mass"]
            sec.inertia = 1e-6 * np.eye(3) * max(sections.at(s[4])["inertia_x"], 1e-3)
            mbs.AddObject(eii.ObjectBeamGeometricallyExact(nodeNumbers=[self.nodes[e],
                                                                        self.nodes[e + 1]],
                                                           length=L, sectionData=sec))
            # damping on relative stretch and rotation only (local x = tangent)
            D = np.diag([beta["axial"] * avg["ea"], 0.0, 0.0, beta["torsion"] * avg["gj"],
                         beta["flap"] * avg["ei_x"], beta["edge"] * avg["ei_y"]]) / L
            D[1, 1] = D[2, 2] = 0.0
            self._dampers.append((mbs.AddObject(eii.ObjectConnectorRigidBodySpringDamper(
                markerNumbers=[markers[e], markers[e + 1]], stiffness=np.zeros((6, 6)),
                damping=D)), D))
        self.root_marker = markers[0]
        self.node_markers = markers
        if np.any(gravity):
            for b in self.bodies:
                mm = mbs.AddMarker(eii.MarkerBodyMass(bodyNumber=b))
                mbs.AddLoad(eii.LoadMassProportional(markerNumber=mm, loadVector=list(gravity)))
        self._loads = [_frame_loads(mbs, m) for m in markers]
        self._bind_stations(node_arc, stations)


class AncfBody(_NodeChain):
    """``ObjectANCFBeam`` on a straight axis along z_b (prebend dropped, twist kept).

    Exudyn 1.13's ANCF beam has no stress-free curved reference and no mass offset, and its
    torsion is too stiff (see ``docs/bodies.md`` for the measured errors). Section mass and rotary
    inertia sit in the beam sections; damping as for ``beam``.
    """

    def __init__(self, mbs, blade, arc, sections, beta, o, R, stations, gravity, omega, centre):
        self.model = "ancf"
        self.body_rotation_ref = np.asarray(R, float)      # global <- blade root
        st = structural_stations(blade, arc)
        straight = np.column_stack([np.zeros_like(arc), np.zeros_like(arc), arc])
        # frames with the twist only: remove the prebend slope from the principal axes
        frames = []
        for r in st.r_ec:
            x = r[:, 0] - r[2, 0] * np.array([0.0, 0.0, 1.0])
            x /= np.linalg.norm(x)
            frames.append(np.column_stack([x, cross_rows([0.0, 0.0, 1.0], x), [0.0, 0.0, 1.0]]))
        node_R = np.array([R @ _beam_node_frame(f) for f in frames])
        node_pos = o + straight @ R.T
        self._node_ref = (node_pos, node_R)
        self._dampers = []
        self.nodes = []
        for p, Rn in zip(node_pos, node_R):
            v0 = cross_rows(omega, p - centre)
            w_t = cross_rows(omega, Rn[:, 1]), cross_rows(omega, Rn[:, 2])
            self.nodes.append(mbs.AddNode(eii.NodePointSlope23(
                referenceCoordinates=list(p) + list(Rn[:, 1]) + list(Rn[:, 2]),
                initialVelocities=list(v0) + list(w_t[0]) + list(w_t[1]))))
        markers = [mbs.AddMarker(eii.MarkerNodeRigid(nodeNumber=n)) for n in self.nodes]
        self.mass_kg = 0.0
        self.elements = []
        for e in range(len(self.nodes) - 1):
            s = np.linspace(arc[e], arc[e + 1], 9)
            avg = {k: np.mean([sections.at(x)[k] for x in s]) for k in
                   ("ea", "ga_x", "ga_y", "gj", "ei_x", "ei_y", "mass", "inertia_x", "inertia_y")}
            L = float(arc[e + 1] - arc[e])
            sec = exu.BeamSection()
            sec.stiffnessMatrix = np.diag([avg["ea"], avg["ga_x"], avg["ga_y"], avg["gj"],
                                           avg["ei_x"], avg["ei_y"]])
            sec.massPerLength = avg["mass"]
            sec.inertia = np.diag([avg["inertia_x"] + avg["inertia_y"], avg["inertia_x"],
                                   avg["inertia_y"]])
            self.mass_kg += avg["mass"] * L
            self.elements.append(mbs.AddObject(eii.ObjectANCFBeam(
                nodeNumbers=[self.nodes[e], self.nodes[e + 1]], length=L, sectionData=sec,
                crossSectionPenaltyFactor=[1.0, 1.0, 1.0])))
            D = np.diag([beta["axial"] * avg["ea"], 0.0, 0.0, beta["torsion"] * avg["gj"],
                         beta["flap"] * avg["ei_x"], beta["edge"] * avg["ei_y"]]) / L
            self._dampers.append((mbs.AddObject(eii.ObjectConnectorRigidBodySpringDamper(
                markerNumbers=[markers[e], markers[e + 1]], stiffness=np.zeros((6, 6)),
                damping=D)), D))
        self.root_marker = markers[0]
        self.node_markers = markers
        lumps = tributary_lumps(sections, arc)
        self._node_mass = np.array([l[0] for l in lumps])
        self._com_local = np.zeros((len(arc), 3))
        if np.any(gravity):
            for b in self.elements:
                mm = mbs.AddMarker(eii.MarkerBodyMass(bodyNumber=b))
                mbs.AddLoad(eii.LoadMassProportional(markerNumber=mm, loadVector=list(gravity)))
        self._loads = [(mbs.AddLoad(eii.LoadForceVector(markerNumber=mbs.AddMarker(
            eii.MarkerNodePosition(nodeNumber=n)), loadVector=[0.0, 0.0, 0.0])),
            mbs.AddLoad(eii.LoadTorqueVector(markerNumber=m, loadVector=[0.0, 0.0, 0.0])))
            for n, m in zip(self.nodes, markers)]
        # stations move with the straight axis: drop their prebend offset too
        straight_st = Stations(arc=stations.arc,
                               point=o + np.column_stack([np.zeros_like(stations.arc),
                                                          np.zeros_like(stations.arc),
                                                          stations.arc]) @ R.T,
                               frame=stations.frame)
        self._bind_stations(arc, straight_st)


