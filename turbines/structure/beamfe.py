"""The project's own linear 3D beam finite-element model.

Used to build Craig-Bampton / floating-frame bodies (``cms``) and for fast modal analysis.

* Nodes carry 6 DOFs in the body frame ``[ux, uy, uz, rx, ry, rz]`` (small displacements and
  rotations); elements are straight between nodes on the elastic axis, with the local frame
  (x_ec, y_ec, tangent): bending about x_ec uses EI_flap, about y_ec EI_edge.
* Stiffness: flexibility-based (equilibrium-exact) element. The end flexibility is the integral of
  the section compliance (axial, both shears, both bendings, torsion) along the element, so shear
  deformation and any spanwise variation of the properties are exact for static loads.
* Mass, geometric stiffness and spin softening: cubic Hermite (bending) and linear (axial,
  torsion) interpolation, Gauss-integrated with section properties interpolated from the
  definition's own stations (not linearly between FE nodes); section mass matrix at the elastic
  centre with mass-centre offset, rotary and torsional inertia.
* Rotation about a fixed axis: centrifugal geometric stiffness ``K_G`` and spin softening ``S``
  per unit Omega^2. Top/point masses rigidly attached to nodes.

Shear-centre offset: shear forces act through the shear centre and the section twists about
it (torsion resultant M_z + (r_ec - r_sc) x F in the compliance), which couples bending and
torsion statically.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.linalg

from ..definition.blade_geometry import rotary_inertia, structural_stations
from ..definition.frames import skew as _skew
from ..errors import DefinitionError

_GX, _GW = np.polynomial.legendre.leggauss(6)
_GX, _GW = 0.5 * (_GX + 1.0), 0.5 * _GW

_SCALARS = ("ea", "ei_x", "ei_y", "gj", "ga_x", "ga_y", "mass", "inertia_x", "inertia_y")


@dataclass(frozen=True)
class SectionTable:
    """Section properties along the elastic axis, linear between its stations.

    ``arc`` [m]; stiffness ``ea`` [N], ``ei_x``/``ei_y`` (about x_ec/y_ec) and ``gj`` [N m^2],
    ``ga_x``/``ga_y`` shear along x_ec/y_ec [N]; ``mass`` [kg/m]; ``mass_offset`` (k,3) mass centre
    from the elastic centre in section axes [m]; ``inertia_x``/``inertia_y`` [kg m] rotary inertia
    per length about x_ec/y_ec through the elastic centre (polar = sum, planar section);
    ``shear_offset`` (k,3) shear centre from the elastic centre in section axes [m] (None = 0).
    """

    arc: np.ndarray
    ea: np.ndarray
    ei_x: np.ndarray
    ei_y: np.ndarray
    gj: np.ndarray
    ga_x: np.ndarray
    ga_y: np.ndarray
    mass: np.ndarray
    mass_offset: np.ndarray
    inertia_x: np.ndarray
    inertia_y: np.ndarray
    shear_offset: np.ndarray | None = None
    #: Euler-Bernoulli: no shear flexibility (``ga_x``, ``ga_y`` ignored)
    shear_rigid: bool = False
    #: (k, 6, 6) full section stiffness at the elastic centre in section axes (shear x, shear
    #: y, axial, bending x, bending y, torsion), couplings included; replaces the scalar
    #: stiffness columns in the element flexibility (the shear centre is then inside it)
    stiffness: np.ndarray | None = None

    def at(self, s: float) -> dict:
        """Properties at arc ``s`` [m] (linear between stations)."""
        if not hasattr(self, "_stack"):
            cols = [getattr(self, k) for k in _SCALARS] + [self.mass_offset[:, i] for i in range(3)]
            sc = (self.shear_offset if self.shear_offset is not None
                  else np.zeros((len(self.arc), 3)))
            cols += [sc[:, i] for i in range(3)]
            object.__setattr__(self, "_stack", np.column_stack(cols))
        j = int(np.clip(np.searchsorted(self.arc, s, side="right") - 1, 0, len(self.arc) - 2))
        w = (s - self.arc[j]) / (self.arc[j + 1] - self.arc[j])
        w = min(max(w, 0.0), 1.0)
        row = (1 - w) * self._stack[j] + w * self._stack[j + 1]
        out = dict(zip(_SCALARS, row[:len(_SCALARS)].tolist()))
        n = len(_SCALARS)
        out["d"] = row[n:n + 3]
        out["sc"] = row[n + 3:n + 6]
        if self.stiffness is not None:
            out["K"] = (1 - w) * self.stiffness[j] + w * self.stiffness[j + 1]
        return out


@dataclass
class BeamFE:
    """Assembled beam in its body frame: nodes ``position`` (n,3) [m], ``frame`` (n,3,3)
    (body <- x_ec, y_ec, tangent), node ``arc`` (n,) [m] into ``sections``; optional
    ``point_masses`` as (node, mass [kg], CG offset (3) [m], inertia at CG (3x3) [kg m^2])."""

    position: np.ndarray
    frame: np.ndarray
    arc: np.ndarray
    sections: SectionTable
    point_masses: list = field(default_factory=list)
    K: np.ndarray = field(init=False, repr=False)
    M: np.ndarray = field(init=False, repr=False)

    def __post_init__(self):
        self.n_nodes = len(self.position)
        self._elements = [self._element(e) for e in range(self.n_nodes - 1)]
        self.K, self.M = self._assemble("k"), self._assemble("m")
        for node, m, offset, inertia in self.point_masses:
            i = 6 * node
            self.M[i:i + 6, i:i + 6] += _rigid_mass(m, offset, inertia)

    @property
    def n_dof(self) -> int:
        return 6 * self.n_nodes

    def _element(self, e: int) -> dict:
        x0, x1 = self.position[e], self.position[e + 1]
        L = float(np.linalg.norm(x1 - x0))
        t = (x1 - x0) / L
        ex = 0.5 * (self.frame[e][:, 0] + self.frame[e + 1][:, 0])
        ex = ex - (ex @ t) * t
        ex /= np.linalg.norm(ex)
        lam = np.vstack([ex, np.cross(t, ex), t])          # rows: local axes in body coordinates
        T = scipy.linalg.block_diag(*[lam] * 4)
        a0, a1 = self.arc[e], self.arc[e + 1]
        flex = np.zeros((6, 6))
        m = np.zeros((12, 12))
        gauss = []
        for xi, w in zip(_GX, _GW):
            p = self.sections.at(a0 + xi * (a1 - a0))
            # section resultants at xi from the end load at node 1: force F, moment M + r x F;
            # the torque that twists the section is the one about the shear centre:
            # M_z + (r_ec - r_sc) x F, with r_ec - r_sc = -sc
            H = np.eye(6)
            H[3:, :3] = _skew(np.array([0.0, 0.0, (1 - xi) * L]))
            dx, dy = -p["sc"][0], -p["sc"][1]
            H[5, 0] += -dy
            H[5, 1] += dx
            C = _compliance(p, self.sections.shear_rigid)
            flex += w * L * H.T @ C @ H
            N, G = _shape(xi, L)
            m += w * L * N.T @ _section_mass(p["mass"], p["d"], p["inertia_x"], p["inertia_y"]) @ N
            gauss.append((xi, w, p["mass"], p["d"], N, G))
        # end displacement relative to the rigid motion of node 0: B q, B = [-Gamma, I]
        gamma = np.eye(6)
        gamma[:3, 3:] = -_skew(np.array([0.0, 0.0, L]))
        B = np.hstack([-gamma, np.eye(6)])
        k = B.T @ np.linalg.inv(flex) @ B
        return {"T": T, "lam": lam, "k": T.T @ k @ T, "m": T.T @ m @ T, "L": L, "t": t,
                "gauss": gauss}

    def _assemble(self, key: str) -> np.ndarray:
        A = np.zeros((self.n_dof, self.n_dof))
        for e, el in enumerate(self._elements):
            A[6 * e:6 * e + 12, 6 * e:6 * e + 12] += el[key]
        return A

    # ------------------------------------------------------------------ rotation
    def rotation_matrices(self, axis, axis_point) -> tuple[np.ndarray, np.ndarray]:
        """Geometric stiffness K_G and spin softening S per unit Omega^2 for rotation about the
        line through ``axis_point`` along ``axis`` (body coordinates).

        The axial tension is that of the steady centrifugal load of the distributed mass and the
        point masses; the rotating-frame equations at speed Omega read
        ``M q'' + (K + Omega^2 (K_G - S)) q = 0`` (Coriolis terms aside).
        """
        a = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
        a0 = np.asarray(axis_point, dtype=float)
        P = np.eye(3) - np.outer(a, a)

        def element_force(e, lo):
            """Centrifugal force per Omega^2 of element e's mass between xi = lo and 1."""
            el = self._elements[e]
            total = np.zeros(3)
            for x, w in zip(lo + (1 - lo) * _GX, (1 - lo) * _GW):
                p = self.sections.at(self.arc[e] + x * (self.arc[e + 1] - self.arc[e]))
                cg = self.position[e] + x * el["L"] * el["t"] + el["lam"].T @ p["d"]
                total += w * el["L"] * p["mass"] * P @ (cg - a0)
            return total

        n_el = len(self._elements)
        outboard = np.zeros((n_el + 1, 3))       # force of all elements beyond element e
        for e in range(n_el - 1, -1, -1):
            outboard[e] = outboard[e + 1] + element_force(e, 0.0)
        for node, m, offset, _ in self.point_masses:  # a point mass loads the elements inboard
            outboard[:node + 1] += m * P @ (self.position[node] + np.asarray(offset) - a0)
        KG = np.zeros((self.n_dof, self.n_dof))
        S = np.zeros((self.n_dof, self.n_dof))
        for e, el in enumerate(self._elements):
            kg = np.zeros((12, 12))
            ss = np.zeros((12, 12))
            Pl = el["lam"] @ P @ el["lam"].T
            for xi, w, m, d, N, G in el["gauss"]:
                tension = (element_force(e, xi) + outboard[e + 1]) @ el["t"]
                kg += w * el["L"] * tension * G.T @ G
                Ncg = N[:3] - _skew(d) @ N[3:]          # u_cg = u + theta x d
                ss += w * el["L"] * m * Ncg.T @ Pl @ Ncg
            i = slice(6 * e, 6 * e + 12)
            KG[i, i] += el["T"].T @ kg @ el["T"]
            S[i, i] += el["T"].T @ ss @ el["T"]
        for node, m, offset, _ in self.point_masses:
            Lm = np.hstack([np.eye(3), -_skew(np.asarray(offset, dtype=float))])
            i = slice(6 * node, 6 * node + 6)
            S[i, i] += m * Lm.T @ P @ Lm
        return KG, S

    # ------------------------------------------------------------------ modes
    def modes(self, clamped=(0,), n: int = 10, K_extra: np.ndarray | None = None):
        """Frequencies [Hz] and mass-normalised mode shapes (n_dof, n), ``clamped`` nodes fixed."""
        free = self.free_dofs(clamped)
        K = self.K if K_extra is None else self.K + K_extra
        w2, phi = scipy.linalg.eigh(K[np.ix_(free, free)], self.M[np.ix_(free, free)],
                                    subset_by_index=[0, n - 1])
        shapes = np.zeros((self.n_dof, n))
        shapes[free] = phi
        return np.sqrt(np.maximum(w2, 0.0)) / (2 * np.pi), shapes

    def free_dofs(self, clamped) -> np.ndarray:
        fixed = np.concatenate([np.arange(6 * c, 6 * c + 6) for c in clamped]) if len(clamped) \
            else np.array([], dtype=int)
        return np.setdiff1d(np.arange(self.n_dof), fixed)


def _rigid_mass(m, offset, inertia) -> np.ndarray:
    """6x6 mass matrix at a node of a rigid mass with CG at ``offset`` and inertia at its CG."""
    J = np.zeros((3, 3)) if inertia is None else np.asarray(inertia, dtype=float)
    dx = _skew(np.asarray(offset, dtype=float))
    return np.block([[m * np.eye(3), -m * dx], [m * dx, J - m * dx @ dx]])


def _section_mass(m, d, ix, iy) -> np.ndarray:
    """6x6 section mass per length at the elastic centre, section axes (x_ec, y_ec, tangent);
    ``ix, iy`` about the principal axes through the elastic centre already hold the offset share."""
    dx = _skew(d)
    return np.block([[m * np.eye(3), -m * dx], [m * dx, np.diag([ix, iy, ix + iy])]])


def _shape(xi: float, L: float):
    """Fields [ux uy uz rx ry rz] (N, 6x12) and lateral slopes [ux', uy'] (G, 2x12) at xi."""
    h = np.array([1 - 3 * xi**2 + 2 * xi**3, L * (xi - 2 * xi**2 + xi**3),
                  3 * xi**2 - 2 * xi**3, L * (-xi**2 + xi**3)])
    dh = np.array([-6 * xi + 6 * xi**2, L * (1 - 4 * xi + 3 * xi**2),
                   6 * xi - 6 * xi**2, L * (-2 * xi + 3 * xi**2)]) / L
    N = np.zeros((6, 12))
    G = np.zeros((2, 12))
    for c, k in ((0, 0), (4, 1), (6, 2), (10, 3)):      # ux with ry = +ux'
        N[0, c], N[4, c], G[0, c] = h[k], dh[k], dh[k]
    for c, sgn, k in ((1, 1, 0), (3, -1, 1), (7, 1, 2), (9, -1, 3)):   # uy with rx = -uy'
        N[1, c], N[3, c], G[1, c] = sgn * h[k], -sgn * dh[k], sgn * dh[k]
    for i in (0, 1):
        N[2, 2 + 6 * i] = N[5, 5 + 6 * i] = (1 - xi) if i == 0 else xi
    return N, G


def _compliance(p: dict, shear_rigid: bool) -> np.ndarray:
    """Section compliance (6x6) from the full stiffness ``p['K']`` where given, else from the
    scalar columns; ``shear_rigid`` leaves the shear flexibility out (shear strains zero)."""
    if "K" in p:
        C = np.zeros((6, 6))
        if shear_rigid:
            C[2:, 2:] = np.linalg.inv(p["K"][2:, 2:])
        else:
            C = np.linalg.inv(p["K"])
        return C
    shear = (0.0, 0.0) if shear_rigid else (1 / p["ga_x"], 1 / p["ga_y"])
    return np.diag([*shear, 1 / p["ea"], 1 / p["ei_x"], 1 / p["ei_y"], 1 / p["gj"]])


def section_stiffness_at(K, offset, theta) -> np.ndarray:
    """A section's 6x6 stiffness (shear x, shear y, axial, bending x, bending y, torsion)
    given about a reference point, moved to the point ``offset`` (x, y) [m] from it and
    resolved in axes turned by ``theta`` [rad] about z (as :func:`principal_in_section`).
    Strains at the new point P = O + p: the translational ones at O are those at P minus
    kappa x p, so K_P = A^T K_O A; then K' = R K_P R^T with R the axis rotation."""
    px, py = offset
    A = np.eye(6)
    A[0, 5], A[1, 5], A[2, 3], A[2, 4] = py, -px, -py, px
    c, s = np.cos(theta), np.sin(theta)
    R = np.zeros((6, 6))
    R[2, 2] = R[5, 5] = 1.0
    R[:2, :2] = R[3:5, 3:5] = [[c, s], [-s, c]]
    return R @ (A.T @ np.asarray(K, float) @ A) @ R.T


def blade_stiffness_matrices(blade, arc) -> np.ndarray:
    """(n, 6, 6) stiffness at the elastic centre in principal axes at arcs ``arc`` [m], from the
    definition's half-chord c2 matrices (``blade.matrices``) and the structure table's elastic
    centre and principal-axis angle (both linear between their stations)."""
    m, st = blade.matrices, blade.structure
    r = m["r_m"].to_numpy()
    K = np.zeros((len(arc), 6, 6))
    for i in range(6):
        for j in range(i, 6):
            K[:, i, j] = K[:, j, i] = np.interp(arc, r, m[f"k{i + 1}{j + 1}"].to_numpy())
    rs = st["r_m"].to_numpy()
    xe, ye, th = (np.interp(arc, rs, st[c].to_numpy()) for c in ("x_e_m", "y_e_m",
                                                                 "principal_axis_deg"))
    return np.array([section_stiffness_at(k, (x, y), np.radians(t))
                     for k, x, y, t in zip(K, xe, ye, th)])


# ---------------------------------------------------------------------- builders
def blade_sections(blade, shear_centre: bool = True, shear_rigid: bool = False,
                   section_matrices: bool = False) -> tuple[SectionTable, object]:
    """Section table of a blade at its own structural stations, and the stations' geometry;
    without ``shear_centre`` the shear centre is put at the elastic centre (torsion about the
    elastic axis, as in Exudyn's geometrically exact beam); ``shear_rigid``: Euler-Bernoulli;
    ``section_matrices``: the full 6x6 stiffness of ``blade.matrices`` (its couplings and
    shear centre included) instead of the structure table's stiffness columns."""
    st = structural_stations(blade)
    stiffness = None
    if section_matrices:
        if blade.matrices is None:
            raise DefinitionError("the definition has no blade 6x6 matrices", None,
                                  "blade.matrices", None)
        stiffness = blade_stiffness_matrices(blade, st.arc)
    table = SectionTable(arc=st.arc, ea=st.ea, ei_x=st.ei_flap, ei_y=st.ei_edge, gj=st.gj,
                         ga_x=st.ga_edge, ga_y=st.ga_flap, mass=st.mass,
                         mass_offset=st.mass_offset, inertia_x=st.inertia_x,
                         inertia_y=st.inertia_y,
                         shear_offset=st.shear_offset if shear_centre and not section_matrices
                         else None, shear_rigid=shear_rigid, stiffness=stiffness)
    return table, st


def blade_fe(blade, n_elements: int = 30, spacing: str = "uniform",
             shear_centre: bool = True, shear_rigid: bool = False,
             section_matrices: bool = False) -> BeamFE:
    """Beam FE of a blade in the blade-root frame (pitch 0); node arcs uniform or ``"tip"``
    (refined towards the tip); the options as in :func:`blade_sections`."""
    table, _ = blade_sections(blade, shear_centre, shear_rigid, section_matrices)
    u = np.linspace(0.0, 1.0, n_elements + 1)
    arc = blade.arc_length_m * (np.sin(0.5 * np.pi * u) if spacing == "tip" else u)
    nodes = structural_stations(blade, arc)
    return BeamFE(position=nodes.position, frame=nodes.r_ec, arc=arc, sections=table)


def tower_fe(tower, n_elements: int = 20, top_mass=None, shear_rigid: bool = False) -> BeamFE:
    """Beam FE of a tower in the global frame (base at the origin, z up); nodes at every table
    height plus ``n_elements`` uniform ones.

    ``top_mass`` = (mass [kg], CG offset from the tower top [m], inertia at the CG [kg m^2]).
    Steps (repeated heights) are kept: properties jump there in the section table.
    """
    s = tower.sections
    h = s["height_m"].to_numpy() - s["height_m"].iloc[0]
    # a repeated height is a step: nudge the lower station's arc down by a hair
    arc = h.copy()
    for i in range(1, len(arc)):
        if arc[i] <= arc[i - 1]:
            arc[i - 1] = arc[i] - 1e-6
    pol = s["polar_inertia_kg_m"].to_numpy()
    if np.any(pol <= 0):        # polar = 2 I_x of an axisymmetric section, I_x / A = EI / EA
        pol = np.where(pol > 0, pol, 2 * rotary_inertia(
            s["mass_kg_m"].to_numpy(), np.zeros_like(pol), s["ei_nm2"].to_numpy(),
            s["ea_n"].to_numpy(), "tower polar_inertia_kg_m"))
    # x downwind: bending about x is side-side, about y fore-aft
    ei_ss = s["ei_ss_nm2"] if "ei_ss_nm2" in s.columns else s["ei_nm2"]
    table = SectionTable(arc=arc, ea=s["ea_n"].to_numpy(), ei_x=ei_ss.to_numpy(),
                         ei_y=s["ei_nm2"].to_numpy(), gj=s["gj_nm2"].to_numpy(),
                         ga_x=s["ga_n"].to_numpy(), ga_y=s["ga_n"].to_numpy(),
                         mass=s["mass_kg_m"].to_numpy(), mass_offset=np.zeros((len(h), 3)),
                         inertia_x=0.5 * pol, inertia_y=0.5 * pol, shear_rigid=shear_rigid)
    # nodes at every table height (steps stay element boundaries), plus a uniform fill
    z = np.unique(np.round(np.concatenate([np.linspace(0.0, h[-1], n_elements + 1), h]), 9))
    frame = np.repeat(np.eye(3)[None], len(z), axis=0)
    return BeamFE(position=np.column_stack([np.zeros_like(z), np.zeros_like(z), z]), frame=frame,
                  arc=z, sections=table,
                  point_masses=[] if top_mass is None else [(len(z) - 1, *top_mass)])
