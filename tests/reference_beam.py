"""Independent reference beam model for the tests, written from first principles.

Deliberately different from ``turbines.structure.beamfe``: two-node *Timoshenko* elements (linear
interpolation of displacements and rotations, one-point shear integration), hundreds of them,
with its own geometry code (pitch axis, prebend, twist, structural twist and centre offsets are
re-derived here from the report's definitions, not taken from
``turbines.definition.blade_geometry``).

Kinematics (small displacement u and rotation theta of each section, body frame):
axial strain t.u', shear strains e_i.(u_sc' - theta x t) of the shear-centre line
(u_sc = u + theta x sc), curvatures e_i.theta', twist t.theta';
kinetic energy of the section mass at its mass centre, u_cg = u + theta x d.
Rotation at Omega about a fixed axis adds the centrifugal tension T(s) (geometric stiffness
T |u'_perp|^2) and the spin softening -Omega^2 m |P u_cg|^2.
"""
from __future__ import annotations

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla


def _interp(df, col, x, key):
    return np.interp(x, df[key].to_numpy(), df[col].to_numpy())


def blade_axis(blade, n: int):
    """Nodes on the elastic axis and principal section axes at n+1 uniform arc stations."""
    s_tab = blade.structure
    geo = blade.geometry
    arc = np.linspace(0.0, s_tab["r_m"].iloc[-1], n + 1)
    z = np.interp(arc, geo["arc_m"], geo["z_m"])
    g = {c: _interp(geo, c, z, "z_m") for c in ("chord_m", "twist_deg", "x_pa", "prebend_m",
                                                 "presweep_m")}
    dz = 1e-3
    slope = (_interp(geo, "prebend_m", z + dz, "z_m") - _interp(geo, "prebend_m", z - dz, "z_m")) \
        / (2 * dz)
    tw = np.radians(g["twist_deg"])
    gam = np.arctan(slope)
    # chord direction (towards the leading edge): in the rotor plane at twist 0, turned upwind
    # (-y_b) by the twist, then the section plane follows the prebend slope about x_b
    xc = np.column_stack([np.cos(tw), -np.sin(tw) * np.cos(gam), -np.sin(tw) * np.sin(gam)])
    zc = np.column_stack([np.zeros_like(z), np.sin(gam), np.cos(gam)])
    yc = np.cross(zc, xc)
    p = {c: _interp(s_tab, c, arc, "r_m") for c in s_tab.columns}
    half = np.column_stack([g["presweep_m"], g["prebend_m"], z]) \
        - ((0.5 - g["x_pa"]) * g["chord_m"])[:, None] * xc
    pos = half + p["x_e_m"][:, None] * xc + p["y_e_m"][:, None] * yc
    th = np.radians(p["principal_axis_deg"])
    e1 = np.cos(th)[:, None] * xc + np.sin(th)[:, None] * yc      # x_ec: + towards suction side
    e2 = np.cross(zc, e1)
    dx, dy = p["x_m_m"] - p["x_e_m"], p["y_m_m"] - p["y_e_m"]
    d = dx[:, None] * xc + dy[:, None] * yc                          # mass centre offset, body
    sx, sy = p["x_s_m"] - p["x_e_m"], p["y_s_m"] - p["y_e_m"]
    sc = sx[:, None] * xc + sy[:, None] * yc                         # shear centre offset, body
    return dict(pos=pos, e1=e1, e2=e2, m=p["mass_kg_m"], d=d, sc=sc, ea=p["ea_n"],
                ei1=p["ei_flap_nm2"], ei2=p["ei_edge_nm2"], gj=p["gj_nm2"],
                ga1=p["ga_edge_n"], ga2=p["ga_flap_n"],
                i1=p["mass_kg_m"] * p["ri_x_m"] ** 2, i2=p["mass_kg_m"] * p["ri_y_m"] ** 2)


def _skew(v):
    return np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])


class ReferenceBeam:
    """Assembled Timoshenko reference; ``frequencies(omega, axis, axis_point)`` in Hz."""

    def __init__(self, ax: dict):
        self.ax = ax
        n = len(ax["pos"]) - 1
        self.n_el = n
        ndof = 6 * (n + 1)
        K, M, _KG_rows, _S = ([] for _ in range(4))
        self._el = []
        for e in range(n):
            mid = {k: 0.5 * (v[e] + v[e + 1]) for k, v in ax.items()}
            dvec = ax["pos"][e + 1] - ax["pos"][e]
            L = np.linalg.norm(dvec)
            t = dvec / L
            e1 = mid["e1"] - (mid["e1"] @ t) * t
            e1 /= np.linalg.norm(e1)
            e2 = np.cross(t, e1)
            # strain operator at the midpoint: q = [u0, th0, u1, th1] (12)
            du = np.hstack([-np.eye(3), np.zeros((3, 3)), np.eye(3), np.zeros((3, 3))]) / L
            thm = np.hstack([np.zeros((3, 3)), 0.5 * np.eye(3), np.zeros((3, 3)), 0.5 * np.eye(3)])
            dth = np.hstack([np.zeros((3, 3)), -np.eye(3), np.zeros((3, 3)), np.eye(3)]) / L
            # transverse shear strain of the shear-centre line: u_sc = u + theta x sc, so
            # gamma = u' + theta' x sc - theta x t (sc constant per element)
            shear = du - _skew(mid["sc"]) @ dth + _skew(t) @ thm
            rows = [t @ du, e1 @ shear, e2 @ shear, e1 @ dth, e2 @ dth, t @ dth]
            D = [mid["ea"], mid["ga1"], mid["ga2"], mid["ei1"], mid["ei2"], mid["gj"]]
            ke = L * sum(Di * np.outer(r, r) for Di, r in zip(D, rows))
            me = np.zeros((12, 12))
            R = np.column_stack([e1, e2, t])
            # the radii of gyration are about the elastic centre: remove the parallel-axis share
            # to get the inertia about the mass centre, whose velocity is u' + theta' x d
            d = mid["d"]
            J = R @ np.diag([mid["i1"], mid["i2"], mid["i1"] + mid["i2"]]) @ R.T \
                - mid["m"] * (d @ d * np.eye(3) - np.outer(d, d))
            for xi in (0.5 - 0.5 / np.sqrt(3), 0.5 + 0.5 / np.sqrt(3)):
                Nu = np.hstack([(1 - xi) * np.eye(3), np.zeros((3, 3)), xi * np.eye(3),
                                np.zeros((3, 3))])
                Nt = np.hstack([np.zeros((3, 3)), (1 - xi) * np.eye(3), np.zeros((3, 3)),
                                xi * np.eye(3)])
                Ncg = Nu - _skew(mid["d"]) @ Nt
                me += 0.5 * L * (mid["m"] * Ncg.T @ Ncg + Nt.T @ J @ Nt)
            self._el.append(dict(L=L, t=t, du=du, mid=mid, e=e))
            K.append(ke)
            M.append(me)
        self.K = self._assemble(K, ndof)
        self.M = self._assemble(M, ndof)
        self.ndof = ndof

    def _assemble(self, blocks, ndof):
        rows, cols, vals = [], [], []
        for e, b in enumerate(blocks):
            idx = np.arange(6 * e, 6 * e + 12)
            rows.append(np.repeat(idx, 12))
            cols.append(np.tile(idx, 12))
            vals.append(b.ravel())
        return sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                             shape=(ndof, ndof))

    def rotation(self, axis, axis_point):
        a = np.asarray(axis, float) / np.linalg.norm(axis)
        P = np.eye(3) - np.outer(a, a)
        ax = self.ax
        cg = ax["pos"] + ax["d"]
        f = ax["m"][:, None] * ((cg - axis_point) @ P)              # force density per Omega^2
        seg = np.array([0.5 * el["L"] * (f[el["e"]] + f[el["e"] + 1]) for el in self._el])
        tail = np.cumsum(seg[::-1], axis=0)[::-1]                    # from each element start
        KG, S = [], []
        for el, tl, sg in zip(self._el, tail, seg):
            tension = (tl - 0.5 * sg) @ el["t"]                       # at the element midpoint
            perp = np.eye(3) - np.outer(el["t"], el["t"])
            KG.append(el["L"] * tension * el["du"].T @ perp @ el["du"])
            s_e = np.zeros((12, 12))
            for xi in (0.5 - 0.5 / np.sqrt(3), 0.5 + 0.5 / np.sqrt(3)):
                Nu = np.hstack([(1 - xi) * np.eye(3), np.zeros((3, 3)), xi * np.eye(3),
                                np.zeros((3, 3))])
                Nt = np.hstack([np.zeros((3, 3)), (1 - xi) * np.eye(3), np.zeros((3, 3)),
                                xi * np.eye(3)])
                Ncg = Nu - _skew(el["mid"]["d"]) @ Nt
                s_e += 0.5 * el["L"] * el["mid"]["m"] * Ncg.T @ P @ Ncg
            S.append(s_e)
        return self._assemble(KG, self.ndof), self._assemble(S, self.ndof)

    def frequencies(self, n_modes=8, omega=0.0, axis=(1, 0, 0), axis_point=(0, 0, 0),
                    softening=True):
        K = self.K
        if omega:
            KG, S = self.rotation(axis, np.asarray(axis_point, float))
            K = K + omega**2 * (KG - (S if softening else 0 * S))
        free = np.arange(6, self.ndof)                                 # root clamped
        Kf, Mf = K[free][:, free], self.M[free][:, free]
        w2, vec = spla.eigsh(Kf.tocsc(), k=n_modes, M=Mf.tocsc(), sigma=0.0, which="LM")
        order = np.argsort(w2)
        full = np.zeros((self.ndof, n_modes))
        full[6:] = vec[:, order]
        return np.sqrt(w2[order]) / (2 * np.pi), full


def labelled(freqs, shapes, ref: ReferenceBeam, tower=False):
    """{'flap 1': f, 'edge 1': f, 'torsion 1': f, ...} by kinetic energy: translation along the
    body x (edge / fore-aft) and y (flap / side-side), axial, and rotation about the tangent."""
    names = ("fore-aft", "side-side", "axial", "torsion") if tower else \
        ("edge", "flap", "axial", "torsion")
    t = np.vstack([ref.ax["pos"][1:] - ref.ax["pos"][:-1]])
    t = np.vstack([t, t[-1:]])
    t /= np.linalg.norm(t, axis=1)[:, None]
    out, count = {}, {}
    for f, v in zip(freqs, shapes.T):
        Mv = (ref.M @ v).reshape(-1, 6)
        v6 = v.reshape(-1, 6)
        e = [np.sum(v6[:, i] * Mv[:, i]) for i in range(3)]
        e.append(np.sum((v6[:, 3:] * t).sum(1) * (Mv[:, 3:] * t).sum(1)))
        fam = names[int(np.argmax(e))]
        count[fam] = count.get(fam, 0) + 1
        out[f"{fam} {count[fam]}"] = f
    return out
