"""All cms blades of a rotor advanced in one stacked step (:class:`CmsBladeSet`)."""
from __future__ import annotations

import exudyn as exu
import numpy as np

from ...definition import frames
from ...definition.frames import cross_rows
from . import kernels
from .cms import Kinematics, StationLayout, advance_kinematics


class CmsBladeSet:
    """Vectorised station states and loads of several identical ``cms`` blades (same FE,
    basis and stations): one evaluation per step for all blades instead of one per blade."""

    def __init__(self, bodies: list):
        self.bodies = bodies
        lay = getattr(self, "_layout", None) or bodies[0].layout
        self.point, self.frames, self.u, self.r = lay.point, lay.frames, lay.u, lay.r
        n, _, nm = self.u.shape
        # station shapes as 2D matrices: one matmul per step instead of einsums
        self._U = self.u.reshape(3 * n, nm)
        self._Rs = self.r.reshape(3 * n, nm)
        self._fs = lay.foreshortening
        self._identity_frames = bool(np.allclose(self.frames, np.eye(3), atol=1e-14))
        self._lump_local = lay.lump_pos
        self._lump_S = lay.lump_shapes.reshape(3 * len(lay.lump_pos), nm)   # (3 k, nm)
        self._cache = None        # the stacked states of the step (set by states)
        # the compiled station kernel (numba, optional): contiguous copies of what it reads
        self.use_kernel = kernels.AVAILABLE
        self._k_args = tuple(np.ascontiguousarray(a, float) for a in (
            self.point, self._U, self._Rs, self.frames,
            self._fs._H if self._fs is not None else np.zeros((0, nm * nm)),
            self._fs._Wt if self._fs is not None else np.zeros((3 * n, 0))))
        self._k_lumps = (np.ascontiguousarray(self._lump_local, float),
                         np.ascontiguousarray(self._lump_S, float))
        Wt = self._k_args[5]
        nz = (Wt.reshape(3, n, -1) != 0).any(0)                    # (n, E)
        self._fs_end = np.array([1 + np.flatnonzero(row).max() if row.any() else 0
                                 for row in nz], dtype=np.int64)
        self._index = None        # ODE2 indices (set at the first read, after assembly)

    @property
    def has_states(self) -> bool:
        """States were evaluated this step (loads can then be applied in one batch)."""
        return self._cache is not None

    def _indices(self, mbs):
        """Global ODE2 indices of the blades' frame (B, 7) and modal (B, nm) coordinates and
        the frames' reference coordinates (B, 7), looked up once after assembly."""
        if self._index is None:
            frame = np.array([mbs.systemData.GetNodeLTGODE2(b.node) for b in self.bodies])
            modal = np.array([mbs.systemData.GetNodeLTGODE2(b.modal_node) if self._U.shape[1]
                              else [] for b in self.bodies], dtype=int).reshape(len(frame), -1)
            ref = np.asarray(mbs.systemData.GetODE2Coordinates(exu.ConfigurationType.Reference))
            self._index = (frame, modal, ref[frame])
        return self._index

    def _coordinates(self, mbs):
        """One read of the system's coordinate vectors: the blades' frame coordinates
        (position, Euler parameters; B, 7) and their first and second derivatives, and the
        modal coordinates with theirs (B, nm)."""
        frame, modal, ref = self._indices(mbs)
        sd = mbs.systemData
        x = np.asarray(sd.GetODE2Coordinates())
        xd = np.asarray(sd.GetODE2Coordinates_t())
        xdd = np.asarray(sd.GetODE2Coordinates_tt())
        return ref + x[frame], xd[frame], xdd[frame], x[modal], xd[modal], xdd[modal]

    def _stacked(self, mbs, lead: float = 0.0):
        """:meth:`CmsBody.kinematics` of every blade, stacked into arrays (B, ...) from one
        read of the system's coordinates and moved ``lead`` ahead in one batched step (one
        rotation conversion for all blades)."""
        c, cd, cdd, q, qd, qdd = self._coordinates(mbs)
        A, w, al = frames.euler_parameter_frames(c[:, 3:], cd[:, 3:], cdd[:, 3:])
        kin = Kinematics(c[:, :3], A, cd[:, :3], w, cdd[:, :3], al, q, qd, qdd)
        return advance_kinematics(kin, lead) if lead else kin

    def kinematics(self, mbs, lead: float = 0.0):
        """Frame position, rotation, velocity, angular velocity and modal coordinates and
        velocities of every blade, arrays (B, ...); ``lead`` [s] ahead as
        :meth:`CmsBody.kinematics`."""
        r, A, v, w, _, _, q, qd, _ = self._stacked(mbs, lead)
        return r, A, v, w, q, qd

    def _local(self, q, qd=None):
        """Station positions (B, n, 3) in each blade's floating-frame axes, and the
        foreshortening velocity correction (None without ``qd`` or foreshortening)."""
        local = self.point + (q @ self._U.T).reshape(len(q), len(self.point), 3)
        if self._fs is None:
            return local, None
        dp, dv = self._fs(q, qd)
        return local + dp, dv

    def channel_kinematics(self, mbs):
        """What the output channels need, from one read of the coordinates, arrays per blade
        (B, ...), global: station positions (n,3), lumped-mass positions and accelerations
        (k,3) (as :meth:`CmsBody.mass_points`), root (frame) positions (3,) and rotations.
        Through the compiled kernels where ``use_kernel`` (the numpy code below is their
        reference)."""
        if self.use_kernel:
            c, cd, cdd, q, qd, qdd = self._coordinates(mbs)
            point, U, Rs, fr, H, Wt = self._k_args
            pos, _rot, _vel, _w, A, _arm = kernels.stations(
                c, cd, cdd, q, qd, qdd, 0.0, point, U, Rs, fr, self._identity_frames, H, Wt,
                self._fs_end, self._fs is not None)
            lump_p, lump_a = kernels.lumps(c, cd, cdd, q, qd, qdd, *self._k_lumps)
            return pos, lump_p, lump_a, c[:, :3], A
        r, A, _v, w, a0, al, q, qd, qdd = self._stacked(mbs)
        B, k = len(q), len(self._lump_local)
        AT = A.transpose(0, 2, 1)
        stations = r[:, None] + self._local(q)[0] @ AT
        arm = (self._lump_local + (q @ self._lump_S.T).reshape(B, k, 3)) @ AT
        rel_v = (qd @ self._lump_S.T).reshape(B, k, 3) @ AT
        rel_a = (qdd @ self._lump_S.T).reshape(B, k, 3) @ AT
        acc = frames.point_acceleration(a0[:, None], al[:, None], w[:, None], arm, rel_v, rel_a)
        return stations, r[:, None] + arm, acc, r, A

    def frame_rates(self, mbs):
        """(rotations (B, 3, 3), angular velocities (B, 3) [rad/s], angular accelerations
        (B, 3) [rad/s^2]) of the blades' floating frames, global, from one coordinate read."""
        c, cd, cdd, *_ = self._coordinates(mbs)
        return frames.euler_parameter_frames(c[:, 3:], cd[:, 3:], cdd[:, 3:])

    def _kernel_states(self, mbs, lead):
        """:meth:`states` through :func:`turbines.structure.bodies.kernels.stations`."""
        point, U, Rs, fr, H, Wt = self._k_args
        pos, rot, vel, angvel, A, arm = kernels.stations(
            *self._coordinates(mbs), lead, point, U, Rs, fr, self._identity_frames, H, Wt,
            self._fs_end, self._fs is not None)
        self._cache = (None, A, None, arm)
        return pos, rot, vel, angvel

    def states(self, mbs, velocities: bool = True, lead: float = 0.0):
        """(position, rotation, velocity, angular_velocity) arrays (B, n, ...), global, now or
        ``lead`` [s] ahead (see :meth:`Body.states`); the velocities are None unless
        ``velocities`` (tabulated loads need positions and frames only)."""
        if self.use_kernel:
            pos, rot, vel, angvel = self._kernel_states(mbs, lead)
            return (pos, rot, vel, angvel) if velocities else (pos, rot, None, None)
        r, A, v, w, q, qd = self.kinematics(mbs, lead)
        B, n = len(q), len(self.point)
        local, dv = self._local(q, qd if velocities else None)       # body axes
        AT = A.transpose(0, 2, 1)
        arm = local @ AT
        theta = (q @ self._Rs.T).reshape(B, n, 3)
        rot = frames.rotation_from_vector(theta)
        if not self._identity_frames:
            rot = rot @ self.frames
        rot = A[:, None] @ rot
        self._cache = (r, A, q, arm)
        if not velocities:
            return r[:, None] + arm, rot, None, None
        rel_v = (qd @ self._U.T).reshape(B, n, 3)
        if dv is not None:
            rel_v = rel_v + dv
        vel = v[:, None] + cross_rows(w[:, None], arm) + rel_v @ AT
        angvel = w[:, None] + (qd @ self._Rs.T).reshape(B, n, 3) @ AT
        return r[:, None] + arm, rot, vel, angvel

    def apply_loads(self, mbs, force, moment):
        """force, moment (B, n, 3) global at the stations as the last :meth:`states` gave them
        (same lead)."""
        _r, A, _q, arm = self._cache
        if self.use_kernel:
            total_f, total_m, gen = kernels.loads(force, moment, A, arm, self._k_args[1],
                                                  self._k_args[2])
        else:
            B, n = force.shape[:2]
            F = (force @ A).reshape(B, 3 * n)                       # body axes
            M = (moment @ A).reshape(B, 3 * n)
            gen = F @ self._U + M @ self._Rs
            total_f = force.sum(1)
            total_m = (cross_rows(arm, force) + moment).sum(1)
        for k, b in enumerate(self.bodies):
            mbs.SetLoadParameter(b._frame_loads[0], "loadVector", total_f[k].tolist())
            mbs.SetLoadParameter(b._frame_loads[1], "loadVector", total_m[k].tolist())
            if gen.shape[1]:
                b.set_modal_force(mbs, gen[k])



class RigidBladeSet(CmsBladeSet):
    """:class:`CmsBladeSet`'s batched station states and loads for identical ``rigid`` blades
    (a floating frame without modes): positions r + A p, frames A F, velocities v + w x arm,
    angular velocities w. States and loads only; the channels read the bodies themselves."""

    def __init__(self, bodies: list):
        b0 = bodies[0]
        n = len(b0._local)
        zero = np.zeros((n, 3, 0))
        layout = StationLayout(b0._local, b0._frames, zero, zero, None, b0._lump_pos,
                               np.zeros((len(b0._lump_pos), 3, 0)))
        self._layout = layout
        super().__init__(bodies)

    def channel_kinematics(self, mbs):  # pragma: no cover - not used for rigid blades
        raise NotImplementedError("rigid blades record channels per body")
