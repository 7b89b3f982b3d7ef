"""The output channels of the assembled HAWT (:class:`~turbines.structure.hawt.TurbineModel`):
rotor and drive, blade-root and section loads by force summation (lumped masses' gravity minus
inertia plus the applied loads), tip deflections, tower top and bottom, yaw bearing. Vectors
are evaluated in the simulation frame and returned in the report's global frame (``self.R``);
blade loads in the unpitched (root) or pitched blade axes as each channel says
(:data:`turbines.structure.hawt.CHANNELS`)."""
from __future__ import annotations

import numpy as np

from ..definition import frames
from ..definition.frames import cross_rows
from .load_sums import blade_root_loads, lumped_load, rigid_load, rotary_moments


class HawtChannels:
    """Channel evaluation of :class:`~turbines.structure.hawt.TurbineModel` (a mixin: it reads
    the model's nodes, bodies and applied loads)."""

    _rates = None           # the blades' frame rates of the record (rotary inertia terms)
    _J_rot = None           # per blade, its lumps' own inertias summed (body axes)

    def channels(self, time: float | None = None) -> dict:
        """All output channels at the current state (see :func:`channel_units`); ``time`` is the
        state's time (inside a pre-step hook Exudyn already reports the step's end time)."""
        mbs, R = self.mbs, self.R
        t = mbs.systemData.GetTime() if time is None else time
        omega = self.rotor_speed()
        phi = float(self._out(self.rotor_node, "Coordinates")[3])
        q = self.shaft_torque()
        ch = {"time": t, "rotorSpeed": omega, "rotorAzimuth": phi % (2 * np.pi),
              "driveTorque": q, "generatorTorque": q, "generatorPower": q * omega}
        ch["generatorSpeed"], ch["shaftTwist"] = omega * self.gearbox_ratio, 0.0
        if self.generator_node is not None:
            w_gen = self.drive_speed()
            ch["generatorPower"] = q * w_gen
            ch["generatorSpeed"] = w_gen * self.gearbox_ratio
            gen_angle = np.ravel(self._out(self.generator_node, "Coordinates"))[0]
            ch["shaftTwist"] = phi - float(gen_angle)
        pitch = np.radians(self._pitch(t))
        top_now = self._out(self.nacelle_node, "Position")
        blade_sums = []
        R_rotor = self._rotor_rotation()
        # loads applied for a state ``lead`` ahead are turned back with the rotor (sim frame):
        # at 10 rpm and lead 0.02 s that is 1.2 deg, 2 % of the mean edge root moment
        w_rotor = self._out(self.rotor_node, "AngularVelocity")
        self._load_back = (self.R @ frames.rotation_from_vector(-w_rotor * self._load_lead).T
                           if self._load_lead else self.R)
        kins = self._blade_channel_kinematics()
        self._frame_rates()
        F_all, M0_all = (np.asarray(x) for x in self._root_loads(kins))   # (B, 3), origin
        names = self._blade_names()
        B = len(kins)
        p0 = np.array([k[2] for k in kins])
        # unpitched root axes of each blade (rotor frame times the root's reference frame)
        Ru = R_rotor @ self._root_rotations                                  # (B, 3, 3)
        Fr = np.einsum("bji,bj->bi", Ru, F_all)
        Mr = np.einsum("bji,bj->bi", Ru, M0_all - cross_rows(p0, F_all))
        Rr_all = np.array([k[3] for k in kins])
        tip = np.einsum("bji,bj->bi", Rr_all, np.array([k[1][-1] for k in kins]) - p0) \
            - self._stations.point[-1]
        az = (phi + self._root_azimuths) % (2 * np.pi)
        values = np.column_stack([az, np.full(B, pitch), Mr[:, 1], -Mr[:, 0], Mr[:, 2],
                                  Fr, tip])
        for nm, row in zip(names, values.tolist()):
            ch.update(zip(nm, row))
        M_top = M0_all - cross_rows(top_now, F_all)          # about the tower top
        blade_sums = list(zip(F_all, M_top))
        for k, (pts, pos, _p0, Rr) in enumerate(kins):
            n = k + 1
            for s_arc, (Fs, Ms) in zip(self.section_arcs, self._sections(k, pts, Rr, pos)):
                tag = f"{s_arc:g}m"
                for a, v in zip("xyz", Fs):
                    ch[f"sectionForce_F{a}_{n}_{tag}"] = v
                for a, v in zip("xyz", Ms):
                    ch[f"sectionMoment_M{a}_{n}_{tag}"] = v
        if self.tower is not None:
            tb = self.tower.body
            tkin = tb.kinematics(mbs)
            if tb.model == "cms":            # the top station alone
                top_pos, top_rot = tb.station_pose(-1, tkin)
            else:
                st = tb.states(mbs, kin=tkin)
                top_pos, top_rot = st.position[-1], st.rotation[-1]
            self._top_reference_setup()
            top = self._top_reference
            disp = R @ (top_pos - top)
            rot = _small_rotation(top_rot @ self._top_rotation_ref.T)
            acc = R @ (tb.accelerations(mbs, -1, kin=tkin)[-1] if tb.model == "cms" else
                       tb.accelerations(mbs)[-1])
            for a, v, r_, ac in zip("xyz", disp, R @ rot, acc):
                ch[f"towerTop_displacement_{a}"] = v
                ch[f"towerTop_rotation_{a}"] = r_
                ch[f"towerTopAcc_{a}"] = ac
        # yaw bearing: loads of the RNA (rigid nacelle and rotor, blades) on the tower top
        Fy = sum(b[0] for b in blade_sums)
        My = sum(b[1] for b in blade_sums)
        for node, m, c, J in self._rigid_parts:
            f, mo = self._rigid_load(node, m, c, J, top_now)
            Fy, My = Fy + f, My + mo
        for a, v in zip("xyz", R @ My):
            ch[f"yawBearing_M{a}"] = v
        for a, v in zip("xyz", R @ Fy):
            ch[f"yawBearing_F{a}"] = v
        if self.tower is not None:
            _arc, mass, pos, acc = self.tower.body.mass_points(mbs, kin=tkin)
            base = self.tower.body.root_position_ref
            F_t, M_t = lumped_load(pos, acc, mass, self.gravity, base)
            Fb = Fy + F_t
            Mb = My + cross_rows(top_now - base, Fy) + M_t
            if self._tower_loads is not None:     # tower drag
                tpos = self.tower.body.states(mbs, kin=tkin).position
                f_ext = self._tower_loads @ self.R
                Fb = Fb + f_ext.sum(0)
                Mb = Mb + cross_rows(tpos - base, f_ext).sum(0)
            for a, v in zip("xyz", R @ Mb):
                ch[f"towerBottom_bendingMoment_M{a}"] = v
            for a, v in zip("xyz", R @ Fb):
                ch[f"towerBottom_force_F{a}"] = v
        return ch

    def _blade_names(self):
        """Per blade, the names of its per-blade channels in the order :meth:`channels`
        fills them (built once), and the stacked root azimuths and frames."""
        if getattr(self, "_blade_channel_names", None) is None:
            self._blade_channel_names = [
                [f"azimuth_{n}", f"pitch_{n}", f"bladeRootBending_Mx_{n}",
                 f"bladeRootBending_My_{n}", f"bladeRootTorsion_Mz_{n}",
                 f"bladeRootForce_Fx_{n}", f"bladeRootForce_Fy_{n}", f"bladeRootForce_Fz_{n}",
                 f"tipDeflection_x_{n}", f"tipDeflection_y_{n}", f"tipDeflection_z_{n}"]
                for n in range(1, len(self._root0) + 1)]
            self._root_azimuths = np.array([psi for psi, _ in self._root0])
            self._root_rotations = np.array([R0 for _, R0 in self._root0])
        return self._blade_channel_names

    def _blade_channel_kinematics(self):
        """Per blade: (lumped masses (arc, mass, position, acceleration), station positions
        (load stations, sections, tip), root position, root rotation), simulation frame;
        batched for cms blades."""
        mbs = self.mbs
        if self._batch is not None:
            st, lump_p, lump_a, r, A = self._batch.channel_kinematics(mbs)
            self._kin_arrays = (st, lump_p, lump_a)
            b0 = self.blades[0]
            return [((b0.fe.arc, b0.lump_mass, lump_p[k], lump_a[k]), st[k], r[k], A[k])
                    for k in range(len(self.blades))]
        out = []
        for body in self.blades:
            kin = body.kinematics(mbs)
            out.append((body.mass_points(mbs, kin=kin), body.states(mbs, kin=kin).position,
                        *body.root_frame(mbs)))
        return out

    def _outboard_load(self, k, pts, positions, about=None, arc_min=None):
        """Force and moment about ``about`` (default: the origin) exerted by blade k's lumped
        masses (gravity minus inertia) and its applied loads at the station ``positions``,
        simulation frame. With ``arc_min``, only what lies outboard of that arc."""
        arc, mass, pos, acc = pts
        n = self._n_load
        f_in = mass[:, None] * (self.gravity - acc)
        f_ext = self._blade_loads[k] @ self._load_back     # global -> sim, turned back
        m_ext = self._blade_moments[k] @ self._load_back
        p_ext = positions[:n]
        if arc_min is not None:
            # each lump stands for the strip between the midpoints to its neighbours: take the
            # fraction of that strip outboard of the section
            mid = 0.5 * (arc[1:] + arc[:-1])
            lo = np.concatenate([[arc[0]], mid])
            hi = np.concatenate([mid, [arc[-1]]])
            frac = np.clip((hi - arc_min) / np.maximum(hi - lo, 1e-12), 0.0, 1.0)
            f_in = f_in * frac[:, None]
            sel_e = self.load_stations.arc > arc_min
            f_ext, m_ext, p_ext = f_ext[sel_e], m_ext[sel_e], p_ext[sel_e]
        F = f_in.sum(0) + f_ext.sum(0)
        M = cross_rows(pos, f_in).sum(0) + cross_rows(p_ext, f_ext).sum(0) + m_ext.sum(0)
        if self._rates is not None:        # the lumps' own inertias (a pure moment)
            J = self.blades[k].lump_rotary
            J = (J * frac[:, None, None]).sum(0) if arc_min is not None else J.sum(0)
            M = M + rotary_moments(*(x[k:k + 1] for x in self._rates), J[None])[0]
        return F, (M if about is None else M - cross_rows(about, F))

    def _root_loads(self, kins):
        """:meth:`_outboard_load` of every blade about the origin (whole blades), arrays (B, 3),
        in one evaluation when the blades share their lumped masses."""
        masses = [pts[1] for pts, *_ in kins]
        if any(m is not masses[0] for m in masses):
            loads = [self._outboard_load(k, kin[0], kin[1]) for k, kin in enumerate(kins)]
            return [f for f, _ in loads], [m for _, m in loads]
        if self._batch is not None:          # the stacked arrays the batch gave
            stations, pos, acc = self._kin_arrays
        else:
            stations = np.array([kin[1] for kin in kins])
            pos = np.array([pts[2] for pts, *_ in kins])
            acc = np.array([pts[3] for pts, *_ in kins])
        F, M = blade_root_loads(pos, acc, masses[0], self.gravity, np.array(self._blade_loads),
                                np.array(self._blade_moments), stations, self._load_back)
        if self._rates is not None:
            M = M + rotary_moments(*self._rates, self._J_rot)
        return F, M

    def _frame_rates(self):
        """The blades' frame rotations, angular velocities and accelerations (B, ...) for the
        rotary-inertia moments of their lumps (``self._rates``; None for beam blades, whose
        nodes turn each by itself)."""
        if any(b.lump_rotary is None for b in self.blades):
            self._rates = None
            return
        if self._J_rot is None:
            self._J_rot = np.array([b.lump_rotary.sum(0) for b in self.blades])
        if self._batch is not None:
            self._rates = self._batch.frame_rates(self.mbs)
        else:
            self._rates = tuple(np.array(x) for x in zip(*(b.frame_rates(self.mbs)
                                                          for b in self.blades)))

    def _rigid_load(self, node, m, c, J, about):
        """Gravity minus inertia (d'Alembert) of a rigid part on ``node`` (CG ``c`` and inertia
        ``J`` in node axes): force and moment about ``about``, simulation frame."""
        out = self._out
        return rigid_load(out(node, "RotationMatrix").reshape(3, 3), out(node, "AngularVelocity"),
                          out(node, "AngularAcceleration"), out(node, "Acceleration"),
                          out(node, "Position"), m, c, J, about, self.gravity)

    def _rotor_rotation(self):
        return self._out(self.rotor_node, "RotationMatrix").reshape(3, 3)

    def _sections(self, k, pts, Rr, positions):
        """Sectional force and moment (exerted by the outboard part on the inboard part) at the
        section stations by force summation, blade-root frame (pitched)."""
        out = []
        n = self._n_load
        for j, s in enumerate(self.section_arcs):
            F, M = self._outboard_load(k, pts, positions, positions[n + j], arc_min=s)
            out.append((Rr.T @ F, Rr.T @ M))
        return out

    # ------------------------------------------------------------------ simulation


def _small_rotation(R) -> np.ndarray:
    """Rotation vector of a (small) rotation matrix."""
    return 0.5 * np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
