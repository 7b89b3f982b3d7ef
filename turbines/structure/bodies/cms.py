"""``cms`` bodies: floating-frame reduced-order bodies (``ObjectFFRFreducedOrder``) from the
project's beam FE and a Craig-Bampton basis (:mod:`turbines.structure.reduction`)."""
from __future__ import annotations

from typing import NamedTuple

import exudyn as exu
import exudyn.itemInterface as eii
import numpy as np
import scipy.sparse as sp
from exudyn.FEM import ObjectFFRFreducedOrderInterface

from ...definition import frames
from ...definition.frames import cross_rows
from ..beamfe import BeamFE, _shape
from ..mass import lump_rotary_inertias
from . import kernels
from .base import Body, States, _frame_loads, _output


def _point_cloud(fe: BeamFE, lumps):
    """Six mass points per FE node reproducing the node's mass, CG and inertia; returns point
    positions (np,3), masses (np,), and the map points <- node DOFs (3np, 6n)."""
    pts, masses, rows = [], [], []
    n = fe.n_nodes
    for i, (m, d, ix, iy, seg) in enumerate(lumps):
        R = fe.frame[i]
        cg = R @ d
        Jc = R @ (np.diag([ix + seg, iy + seg, ix + iy])) @ R.T - m * (cg @ cg * np.eye(3) -
                                                                       np.outer(cg, cg))
        lam, vec = np.linalg.eigh(0.5 * (Jc + Jc.T))
        second = 0.5 * lam.sum() - lam                       # second moments along principal axes
        a = np.sqrt(np.maximum(second, 0.0) * 3.0 / m)
        for j in range(3):
            for sgn in (1.0, -1.0):
                off = cg + sgn * a[j] * vec[:, j]
                pts.append(fe.position[i] + off)
                masses.append(m / 6.0)
                T = np.zeros((3, 6 * n))
                T[:, 6 * i:6 * i + 3] = np.eye(3)
                T[:, 6 * i + 3:6 * i + 6] = -frames.skew(off)           # u + theta x off
                rows.append(T)
    return np.array(pts), np.array(masses), np.vstack(rows)


class _FEMAdapter:
    """The few FEMinterface methods that ObjectFFRFreducedOrderInterface reads."""

    def __init__(self, points, masses, basis):
        self._points = points
        self.modeBasis = {"matrix": basis}
        self.postProcessingModes = {}
        self._M = sp.diags(np.repeat(masses, 3)).tocsr()

    def GetNodePositionsAsArray(self):
        return self._points

    def GetSurfaceTriangles6(self):
        return []

    def GetSurfaceTriangles(self):
        return []

    def GetMassMatrix(self, sparse=True):
        return self._M

    def GetStiffnessMatrix(self, sparse=True):
        return sp.csr_matrix(self._M.shape)



class CmsBody(Body):
    """Floating-frame reduced-order body (see module docstring)."""

    def __init__(self, mbs, fe: BeamFE, lumps, basis, families, damping, KG_r, origin,
                 rotation, stations, gravity, omega, centre, interface=(), beta=None,
                 foreshortening=False, mode_damping=()):
        self.model = "cms"
        self.use_kernel = kernels.AVAILABLE     # the compiled point kinematics (numba)
        self.fe = fe
        self.basis = basis
        pts, masses, T = _point_cloud(fe, lumps)
        cms = ObjectFFRFreducedOrderInterface(_FEMAdapter(pts, masses, T @ basis))
        self._pts, self._pts_mass = pts, masses
        # load recovery uses one lump per FE node at its mass centre (rotary inertia aside)
        cg = np.array([fe.frame[i] @ l[1] for i, l in enumerate(lumps)])
        self._lump_pos = fe.position + cg
        self.lump_mass = np.array([l[0] for l in lumps])
        self.lump_rotary = lump_rotary_inertias(fe, lumps)
        self._lump_shapes = np.array([basis[6 * i:6 * i + 3]
                                      - frames.skew(cg[i]) @ basis[6 * i + 3:6 * i + 6]
                                      for i in range(fe.n_nodes)])
        M_r = basis.T @ fe.M @ basis
        K_r = basis.T @ fe.K @ basis
        self.K0_r, self.KG_r, self.M_r = K_r, KG_r, M_r
        self.omega_modes, self.modal_vectors, self.families = _reduced_modes(K_r + KG_r, M_r,
                                                                             families)
        if beta is None:      # modal damping: each reduced mode gets its family's ratio
            zeta = np.array([damping.get(f, damping["other"]) for f in self.families])
            k = min(len(mode_damping), len(zeta))
            zeta[:k] = mode_damping[:k]           # per mode, in frequency order
            MV = M_r @ self.modal_vectors
            self.D_r = MV @ np.diag(2 * zeta * self.omega_modes) @ MV.T
        else:                 # stiffness-proportional (towers: calibrated with the top mass)
            self.D_r = beta * K_r
        ep0 = exu.rigidBodyUtilities.RotationMatrix2EulerParameters(rotation)
        self.node = mbs.AddNode(eii.NodeRigidBodyEP(
            referenceCoordinates=list(origin) + list(ep0),
            initialVelocities=list(cross_rows(omega, origin - centre)) + list(
                exu.rigidBodyUtilities.AngularVelocity2EulerParameters_t(omega, ep0))))
        nm = basis.shape[1]
        self.modal_node = mbs.AddNode(eii.NodeGenericODE2(
            numberOfODE2Coordinates=nm, referenceCoordinates=[0.0] * nm,
            initialCoordinates=[0.0] * nm, initialCoordinates_t=[0.0] * nm))

        def mc(A):
            c = exu.MatrixContainer()
            c.SetWithDenseMatrix(np.asarray(A), useDenseMatrix=True)
            return c
        self.body = mbs.AddObject(eii.ObjectFFRFreducedOrder(
            nodeNumbers=[self.node, self.modal_node], massMatrixReduced=mc(M_r),
            stiffnessMatrixReduced=mc(K_r + KG_r), dampingMatrixReduced=mc(self.D_r),
            modeBasis=cms.modeBasis, referencePositions=cms.xRef, mass=cms.totalMass,
            inertia=cms.inertiaLocal, centerOfMass=cms.chiU, mPsiTildePsi=cms.mPsiTildePsi,
            mPsiTildePsiTilde=cms.mPsiTildePsiTilde, mPhitTPsi=cms.mPhitTPsi,
            mPhitTPsiTilde=cms.mPhitTPsiTilde, mXRefTildePsi=cms.mXRefTildePsi,
            mXRefTildePsiTilde=cms.mXRefTildePsiTilde, computeFFRFterms=True))
        self.mass_kg = float(cms.totalMass)
        self.root_marker = mbs.AddMarker(eii.MarkerNodeRigid(nodeNumber=self.node))
        self.root_node = self.node
        self.root_rotation_ref, self.root_position_ref = rotation, origin
        self.interface_markers = []
        for k in interface:
            ids = [6 * k + j for j in range(6)]
            self.interface_markers.append(mbs.AddMarker(eii.MarkerSuperElementRigid(
                bodyNumber=self.body, meshNodeNumbers=ids, weightingFactors=[1 / 6] * 6,
                localHT=exu.HT(rotation=np.eye(3), translation=list(self.interface_offset(k))))))
        if np.any(gravity):
            mm = mbs.AddMarker(eii.MarkerBodyMass(bodyNumber=self.body))
            mbs.AddLoad(eii.LoadMassProportional(markerNumber=mm, loadVector=list(gravity)))
        # station shapes: displacement and rotation of the station point per modal coordinate
        self.stations = stations.arc
        u_sh, r_sh = _fe_interpolate(fe, stations.arc, basis)
        off = stations.point - _fe_axis_points(fe, stations.arc)
        self._point = stations.point
        self._frames = stations.frame
        self._u = u_sh - np.einsum("nij,njm->nim", frames.skew(off), r_sh)    # (n,3,nm)
        self._r = r_sh
        self.foreshortening = Foreshortening(fe, basis, stations.arc) if foreshortening else None
        self._frame_loads = _frame_loads(mbs, self.root_marker)
        # generalised forces on the modal coordinates: the force vector of a matrix-free
        # ObjectGenericODE2 on the modal node (one parameter call per step, not one per mode)
        self._modal_force = mbs.AddObject(eii.ObjectGenericODE2(
            nodeNumbers=[self.modal_node], forceVector=[0.0] * nm,
            visualization=eii.VObjectGenericODE2(show=False)))

    def root_frame(self, mbs):
        return (_output(mbs, self.node, "Position"),
                _output(mbs, self.node, "RotationMatrix").reshape(3, 3))

    def scale_damping(self, mbs, factor: float) -> None:
        c = exu.MatrixContainer()
        c.SetWithDenseMatrix(factor * self.D_r, useDenseMatrix=True)
        mbs.SetObjectParameter(self.body, "dampingMatrixReduced", c)

    def set_reference_speed(self, mbs, omega: float, KG_unit: np.ndarray):
        """Re-evaluate the geometric stiffness for rotor speed ``omega`` [rad/s]."""
        c = exu.MatrixContainer()
        c.SetWithDenseMatrix(self.K0_r + omega**2 * KG_unit, useDenseMatrix=True)
        mbs.SetObjectParameter(self.body, "stiffnessMatrixReduced", c)

    @property
    def layout(self) -> StationLayout:
        """The station and lump shapes (:class:`StationLayout`)."""
        return StationLayout(self._point, self._frames, self._u, self._r, self.foreshortening,
                             self._lump_pos, self._lump_shapes)

    def interface_offset(self, k: int) -> np.ndarray:
        """Offset of FE node k from the average of its six mass points (body frame): a
        MarkerSuperElementRigid sits at that average plus its offset."""
        return self.fe.position[k] - self._pts[6 * k:6 * k + 6].mean(0)

    def _frame_kinematics(self, mbs):
        A = _output(mbs, self.node, "RotationMatrix").reshape(3, 3)
        return (_output(mbs, self.node, "Position"), A, _output(mbs, self.node, "Velocity"),
                _output(mbs, self.node, "AngularVelocity"), _output(mbs, self.node, "Acceleration"),
                _output(mbs, self.node, "AngularAcceleration"))

    def kinematics(self, mbs, lead: float = 0.0):
        """Everything the array methods need, fetched from Exudyn once: pass it as ``kin`` to
        :meth:`states`, :meth:`accelerations`, :meth:`mass_points` within one time step.
        With ``lead`` [s] the frame and the modal coordinates are moved ahead (second-order
        Taylor; accelerations kept)."""
        q, qd = self.modal_coordinates(mbs)
        qdd = np.asarray(mbs.GetNodeOutput(self.modal_node, exu.OutputVariableType.Coordinates_tt))
        kin = Kinematics(*self._frame_kinematics(mbs), q, qd, qdd)
        return advance_kinematics(kin, lead) if lead else kin

    def _point_acc(self, mbs, local0, shapes, kin=None):
        """Accelerations and positions of body points ``local0`` (k,3) with shapes (k,3,nm);
        through the compiled kernel where numba is installed (the numpy code below is its
        reference)."""
        r, A, _v, w, a0, al, q, qd, qdd = kin or self.kinematics(mbs)
        if self.use_kernel:
            S = np.ascontiguousarray(shapes, float).reshape(3 * len(local0), -1)
            pos, acc = kernels.points(r, A, w, a0, al, q, qd, qdd,
                                      np.ascontiguousarray(local0, float), S)
            return acc, pos
        arm = (local0 + shapes @ q) @ A.T
        rel_v = (shapes @ qd) @ A.T
        rel_a = (shapes @ qdd) @ A.T
        acc = frames.point_acceleration(a0, al, w, arm, rel_v, rel_a)
        return acc, r + arm

    def accelerations(self, mbs, index=None, kin=None):
        if index is None:
            return self._point_acc(mbs, self._point, self._u, kin)[0]
        sl = slice(index, index + 1) if index >= 0 else slice(index, None)
        return self._point_acc(mbs, self._point[sl], self._u[sl], kin)[0]

    def mass_points(self, mbs, kin=None):
        acc, pos = self._point_acc(mbs, self._lump_pos, self._lump_shapes, kin)
        return self.fe.arc, self.lump_mass, pos, acc

    def modal_coordinates(self, mbs):
        q = np.asarray(mbs.GetNodeOutput(self.modal_node, exu.OutputVariableType.Coordinates))
        qd = np.asarray(mbs.GetNodeOutput(self.modal_node, exu.OutputVariableType.Coordinates_t))
        return q, qd

    def states(self, mbs, kin=None, lead: float = 0.0) -> States:
        if kin is not None and lead:
            raise ValueError("states: pass either kin (from kinematics(mbs, lead)) or lead")
        r, A, v, w, _, _, q, qd, _ = kin or self.kinematics(mbs, lead)
        local, rel_v = self._local(q, qd)                       # (n,3) in the floating frame
        theta = self._r @ q
        arm = local @ A.T
        rot = np.einsum("ij,njk,nkl->nil", A, frames.rotation_from_vector(theta), self._frames)
        vel = v + cross_rows(w, arm) + rel_v @ A.T
        return States(position=r + arm, rotation=rot, velocity=vel,
                      angular_velocity=w + (self._r @ qd) @ A.T)

    def station_pose(self, index: int, kin) -> tuple[np.ndarray, np.ndarray]:
        """Position and c2 frame of one station (``states(kin=kin)`` at ``index``, without
        evaluating the others' frames)."""
        r, A, _v, _w, _, _, q, qd, _ = kin
        if self.foreshortening is None:      # the one station alone
            local = self._point[index] + self._u[index] @ q
        else:
            local = self._local(q, qd)[0][index]
        rot = A @ frames.rotation_from_vector(self._r[index] @ q) @ self._frames[index]
        return r + local @ A.T, rot

    def _local(self, q, qd):
        """Station positions and velocities (..., n, 3) relative to the floating frame, in its
        axes, for modal coordinates q, qd (..., nm) (one body, or a batch of identical ones)."""
        local = self._point + np.einsum("nim,...m->...ni", self._u, q)
        rel_v = np.einsum("nim,...m->...ni", self._u, qd)
        if self.foreshortening is not None:
            dp, dv = self.foreshortening(q, qd)
            local, rel_v = local + dp, rel_v + dv
        return local, rel_v

    def apply_loads(self, mbs, force, moment=None, lead: float = 0.0):
        force, moment = self._check_loads(force, moment)
        if lead:
            _, A, _, _, _, _, q, qd, _ = self.kinematics(mbs, lead)
        else:
            A = _output(mbs, self.node, "RotationMatrix").reshape(3, 3)
            q, qd = self.modal_coordinates(mbs)
        arm = self._local(q, qd)[0] @ A.T
        mbs.SetLoadParameter(self._frame_loads[0], "loadVector", list(force.sum(0)))
        mbs.SetLoadParameter(self._frame_loads[1], "loadVector",
                             list((cross_rows(arm, force) + moment).sum(0)))
        gen = np.einsum("nim,ni->m", self._u, force @ A) + np.einsum("nim,ni->m", self._r,
                                                                     moment @ A)
        self.set_modal_force(mbs, gen)

    def set_modal_force(self, mbs, gen) -> None:
        """Generalised forces (nm,) on the modal coordinates (held until set again)."""
        mbs.SetObjectParameter(self._modal_force, "forceVector", np.asarray(gen, float))


class StationLayout(NamedTuple):
    """What :class:`~turbines.structure.bodies.cms_set.CmsBladeSet` stacks from each body:
    station ``point`` (n, 3) and ``frames`` (n, 3, 3) in the body frame, translation shapes
    ``u`` (n, 3, modes) and rotation shapes ``r`` (n, 3, modes) at the stations, the
    ``foreshortening`` (or None), lump positions (k, 3) and lump translation shapes (k, 3,
    modes)."""

    point: np.ndarray
    frames: np.ndarray
    u: np.ndarray
    r: np.ndarray
    foreshortening: object
    lump_pos: np.ndarray
    lump_shapes: np.ndarray


class Kinematics(NamedTuple):
    """A ``cms`` body's state, global frame (arrays; stacked over bodies on a leading axis in
    :class:`~turbines.structure.bodies.cms_set.CmsBladeSet`): floating-frame ``position`` [m],
    ``rotation`` (global <- body), ``velocity`` [m/s], ``angular_velocity`` [rad/s],
    ``acceleration`` [m/s^2], ``angular_acceleration`` [rad/s^2]; modal coordinates ``q``
    and their first and second time derivatives ``qd``, ``qdd``."""

    position: np.ndarray
    rotation: np.ndarray
    velocity: np.ndarray
    angular_velocity: np.ndarray
    acceleration: np.ndarray
    angular_acceleration: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray


def advance_kinematics(kin: Kinematics, lead: float) -> Kinematics:
    """A ``cms`` body's kinematics tuple (:meth:`CmsBody.kinematics`; arrays, optionally
    stacked over bodies on a leading axis) moved ``lead`` [s] ahead: the floating frame by
    :func:`turbines.definition.frames.advance_frame`, the modal coordinates by the same second-order
    Taylor step; accelerations kept."""
    r, A, v, w, a0, al, q, qd, qdd = kin
    r, A, v, w = frames.advance_frame(r, A, v, w, a0, al, lead)
    return Kinematics(r, A, v, w, a0, al, q + lead * qd + 0.5 * lead**2 * qdd, qd + lead * qdd,
                      qdd)


class Foreshortening:
    """Second-order axial shortening of a ``cms`` body's stations.

    Linear modal kinematics let a beam stretch as it bends. Each element of the beam FE keeps
    its length instead: a relative displacement du_e of its end nodes (body axes) shortens its
    projection on the undeformed axis t_e by |du_e - (du_e . t_e) t_e|^2 / (2 L_e) [m]. A station
    collects the shortening of every element inboard of it (pro rata for the element it lies
    in). Applied to station positions and velocities (aerodynamics, applied-load arms), not to
    the mass distribution Exudyn integrates, whose centrifugal stiffening comes from K_G.
    """

    def __init__(self, fe: BeamFE, basis, arc):
        shapes = basis.reshape(fe.n_nodes, 6, -1)[:, :3]                    # (N,3,nm)
        D = np.diff(shapes, axis=0)                                         # (E,3,nm)
        nm = D.shape[-1]
        chord = np.diff(fe.position, axis=0)
        self.L = np.linalg.norm(chord, axis=1)
        self.t = chord / self.L[:, None]
        span = np.diff(fe.arc)
        self.W = np.clip((np.asarray(arc)[:, None] - fe.arc[None, :-1]) / span[None], 0.0, 1.0)
        # the shortening of element e is a quadratic form in q: c_e = q^T H_e q with
        # H_e = -D_e^T (I - t t^T) D_e / (2 L_e); stored as (E, nm^2) for one matmul per step
        P = np.eye(3)[None] - self.t[:, :, None] * self.t[:, None, :]
        H = -np.einsum("eim,eij,ejn->emn", D, P, D) / (2 * self.L)[:, None, None]
        self._H = H.reshape(len(self.L), nm * nm)
        # station correction per element shortening: (3 n, E), rows x, y, z of every station
        self._Wt = np.concatenate([self.W * self.t[None, :, k] for k in range(3)])
        self._n = len(self.W)

    def __call__(self, q, qd=None):
        """Position and velocity corrections (..., n, 3) [m, m/s] for modal coordinates
        q, qd (..., nm); the velocity correction is None without ``qd``."""
        q = np.asarray(q, float)
        qq = (q[..., :, None] * q[..., None, :]).reshape((*q.shape[:-1], -1))
        shape = (*q.shape[:-1], 3, self._n)
        dp = np.swapaxes(((qq @ self._H.T) @ self._Wt.T).reshape(shape), -1, -2)
        if qd is None:
            return dp, None
        qv = (q[..., :, None] * np.asarray(qd, float)[..., None, :]).reshape(qq.shape)
        cd = 2 * (qv @ self._H.T)                                           # H_e symmetric
        return dp, np.swapaxes((cd @ self._Wt.T).reshape(shape), -1, -2)


def _reduced_modes(K, M, families):
    """Undamped modes of reduced matrices; families labels each by energy."""
    w2, vec = np.linalg.eigh(np.linalg.inv(np.linalg.cholesky(M)) @ K @
                             np.linalg.inv(np.linalg.cholesky(M)).T)
    L = np.linalg.inv(np.linalg.cholesky(M)).T
    vec = L @ vec
    return np.sqrt(np.maximum(w2, 0.0)), vec, families(vec)


def _fe_locate(fe: BeamFE, arc):
    idx = np.clip(np.searchsorted(fe.arc, arc, side="right") - 1, 0, fe.n_nodes - 2)
    xi = (arc - fe.arc[idx]) / (fe.arc[idx + 1] - fe.arc[idx])
    return idx, xi


def _fe_axis_points(fe: BeamFE, arc):
    idx, xi = _fe_locate(fe, np.asarray(arc))
    return (1 - xi)[:, None] * fe.position[idx] + xi[:, None] * fe.position[idx + 1]


def _fe_interpolate(fe: BeamFE, arc, basis):
    """Displacement (n,3,m) and rotation (n,3,m) shapes at arcs, with the FE's own element
    interpolation (body axes)."""
    idx, xi = _fe_locate(fe, np.asarray(arc))
    U, Rr = [], []
    for e, x in zip(idx, xi):
        el = fe._elements[e]
        N, _ = _shape(x, el["L"])
        q = el["T"] @ basis[6 * e:6 * e + 12]            # element local DOFs per mode
        loc = N @ q                                       # (6, m) local fields
        U.append(el["lam"].T @ loc[:3])
        Rr.append(el["lam"].T @ loc[3:])
    return np.array(U), np.array(Rr)


