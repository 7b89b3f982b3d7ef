"""Thin-walled section model of a blade cross-section: shell, spar caps, shear webs.

Pure numpy. A section is a set of straight wall segments on the wall midline, each with a
thickness and a laminate (axial modulus E11, in-plane shear modulus G12, density). Classical
thin-wall theory (wall bending stiffness t^3 neglected, walls thin against the section):

* axial stiffness ``EA = sum E t L``, elastic centre at the E-weighted centroid;
* bending ``EI`` about axes through the elastic centre, from the exact second moment of each
  straight segment, ``int y^2 ds = L (y0^2 + y0 y1 + y1^2) / 3``;
* torsion of the multi-cell closed section (Bredt-Batho): cell flexibilities
  ``f_ij = +-sum L / (G t)`` over the walls of cell i (shared with cell j), shear flows
  ``q = theta' f^-1 2A``, hence ``GJ = 4 A^T f^-1 A``; open walls carry no torsion in this
  model;
* shear stiffness per direction as ``sum G t L (d/L)^2`` over the walls (walls aligned with the
  shear direction carry it; shear-flow redistribution between walls neglected);
* mass per length, mass centre and rotary inertias (radii of gyration about the elastic centre).

Coordinates of a section: ``xi`` along the chord from the leading edge towards the trailing
edge [m], ``eta`` normal to the chord (towards the suction side of the c2 frame) [m].
The shear centre is not computed: for the symmetric sections here it lies on the chord line and
is taken at the elastic centre (stated in the X-Rotor provenance).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Laminate:
    """Homogenised laminate: ``e11_pa`` axial modulus, ``g12_pa`` shear modulus [Pa],
    ``density_kg_m3``."""

    e11_pa: float
    g12_pa: float
    density_kg_m3: float


#: D2.6 Table 3 (X-Rotor blade components).
D26_MATERIALS = {
    "triax": Laminate(21.790e9, 9.413e9, 1845.0),        # shell
    "uni_cf": Laminate(115.00e9, 3.96e9, 1578.0),        # spar caps
    "uni_gf": Laminate(41.630e9, 5.047e9, 1915.0),       # leading/trailing-edge reinforcement
    "biax": Laminate(13.920e9, 11.500e9, 1845.0),        # shear webs
}


@dataclass(frozen=True)
class Wall:
    """One straight wall segment: end points (2,2) [m] as (xi, eta), thickness [m], laminate,
    and the cells it bounds (cell indices, -1 = outside; two entries for a closed wall)."""

    p0: tuple
    p1: tuple
    thickness: float
    material: Laminate
    cells: tuple = ()


@dataclass(frozen=True)
class SectionProperties:
    """Stiffness [N, N m^2], mass [kg/m], centres (xi, eta) [m], radii of gyration [m]."""

    ea: float
    ei_chord: float          # about the chordwise axis through the elastic centre (flapwise)
    ei_normal: float         # about the normal axis (edgewise)
    gj: float
    ga_normal: float         # shear along eta
    ga_chord: float          # shear along xi
    mass: float
    elastic_centre: tuple
    mass_centre: tuple
    ri_chord: float          # radius of gyration for rotation about the chordwise axis (EC)
    ri_normal: float


def section_properties(walls: list[Wall],
                       cell_areas: np.ndarray | None = None) -> SectionProperties:
    """Properties of a thin-walled section (see module docstring). ``cell_areas`` [m^2] are the
    enclosed areas of the cells the walls refer to."""
    p0 = np.array([w.p0 for w in walls], float)
    p1 = np.array([w.p1 for w in walls], float)
    t = np.array([w.thickness for w in walls], float)
    if np.any(t <= 0):
        raise ValueError(f"wall thickness must be > 0 (got {t.min()})")
    E = np.array([w.material.e11_pa for w in walls])
    G = np.array([w.material.g12_pa for w in walls])
    rho = np.array([w.material.density_kg_m3 for w in walls])
    d = p1 - p0
    L = np.hypot(d[:, 0], d[:, 1])
    mid = 0.5 * (p0 + p1)
    ea = float(np.sum(E * t * L))
    ec = (E * t * L) @ mid / ea
    a, b = p0 - ec, p1 - ec

    def second(i, j):       # int x_i x_j ds over each segment, exact for straight walls
        return L * (2 * a[:, i] * a[:, j] + a[:, i] * b[:, j] + b[:, i] * a[:, j]
                    + 2 * b[:, i] * b[:, j]) / 6
    ei_chord = float(np.sum(E * t * second(1, 1)))
    ei_normal = float(np.sum(E * t * second(0, 0)))
    m_l = rho * t * L
    mass = float(m_l.sum())
    mc = m_l @ mid / mass
    r_chord = np.sqrt(np.sum(rho * t * second(1, 1)) / mass)
    r_normal = np.sqrt(np.sum(rho * t * second(0, 0)) / mass)
    ga_normal = float(np.sum(G * t * d[:, 1] ** 2 / np.maximum(L, 1e-15)))
    ga_chord = float(np.sum(G * t * d[:, 0] ** 2 / np.maximum(L, 1e-15)))
    gj = 0.0
    if cell_areas is not None and len(cell_areas):
        A = np.asarray(cell_areas, float)
        n = len(A)
        F = np.zeros((n, n))
        for w, Lw, tw, Gw in zip(walls, L, t, G):
            cells = [c for c in w.cells if c >= 0]
            f = Lw / (Gw * tw)
            for c in cells:
                F[c, c] += f
            if len(cells) == 2:
                F[cells[0], cells[1]] -= f
                F[cells[1], cells[0]] -= f
        gj = float(4 * A @ np.linalg.solve(F, A))
    return SectionProperties(ea=ea, ei_chord=ei_chord, ei_normal=ei_normal, gj=gj,
                             ga_normal=ga_normal, ga_chord=ga_chord, mass=mass,
                             elastic_centre=tuple(ec), mass_centre=tuple(mc),
                             ri_chord=float(r_chord), ri_normal=float(r_normal))


def naca_half_thickness(x: np.ndarray, thickness: float) -> np.ndarray:
    """Half thickness y_t/c of a symmetric NACA 4-digit section at chord fraction x (closed
    trailing edge variant, coefficient -0.1036)."""
    x = np.asarray(x, float)
    return 5 * thickness * (0.2969 * np.sqrt(x) - 0.1260 * x - 0.3516 * x**2 + 0.2843 * x**3
                            - 0.1036 * x**4)


@dataclass(frozen=True)
class BladeLayup:
    """Layup of a two-cap, two-web blade section, thicknesses [m] (all may vary along the
    blade; this object holds one station). Caps span chord fractions ``cap`` = (start, end);
    the webs stand at the cap edges; leading/trailing-edge reinforcement covers ``le_extent`` /
    ``te_extent`` chord fractions. Walls lie on the outer contour (midline offset neglected)."""

    shell: float
    cap: float
    web: float
    le_reinforcement: float
    te_reinforcement: float
    cap_extent: tuple = (0.15, 0.45)
    le_extent: float = 0.08
    te_extent: float = 0.10
    materials: dict = None


def blade_section(chord: float, rel_thickness: float, layup: BladeLayup,
                  n: int = 120) -> SectionProperties:
    """Properties of a symmetric NACA 00xx blade section of ``chord`` [m] and relative
    thickness ``rel_thickness`` [-] with ``layup``; three cells (nose, box between the webs,
    tail)."""
    mats = layup.materials or D26_MATERIALS
    x0, x1 = layup.cap_extent
    # chord fractions of the surface points: cosine spacing plus the layup boundaries
    xs = np.unique(np.concatenate([0.5 * (1 - np.cos(np.linspace(0, np.pi, n))),
                                   [x0, x1, layup.le_extent, 1 - layup.te_extent]]))
    yt = naca_half_thickness(xs, rel_thickness) * chord
    walls: list[Wall] = []
    area = np.zeros(3)
    for side in (1.0, -1.0):
        for k in range(len(xs) - 1):
            xa, xb = xs[k], xs[k + 1]
            xm = 0.5 * (xa + xb)
            cell = 0 if xm < x0 else (1 if xm < x1 else 2)
            pa, pb = (xa * chord, side * yt[k]), (xb * chord, side * yt[k + 1])
            walls.append(Wall(pa, pb, layup.shell, mats["triax"], (cell,)))
            if x0 <= xm <= x1:
                walls.append(Wall(pa, pb, layup.cap, mats["uni_cf"]))
            if xm < layup.le_extent:
                walls.append(Wall(pa, pb, layup.le_reinforcement, mats["uni_gf"]))
            if xm > 1 - layup.te_extent:
                walls.append(Wall(pa, pb, layup.te_reinforcement, mats["uni_gf"]))
            area[cell] += (xb - xa) * chord * 0.5 * (yt[k] + yt[k + 1])   # both sides: 2 x half
    for xw, cells in ((x0, (0, 1)), (x1, (1, 2))):
        h = naca_half_thickness(xw, rel_thickness) * chord
        walls.append(Wall((xw * chord, -h), (xw * chord, h), layup.web, mats["biax"], cells))
    # caps and reinforcements are bonded to the shell: they carry torsion shear flow with it.
    # Give them their cell so the cell flexibility uses the combined wall (conservative: the
    # shell's G with the summed thickness would be stiffer; only the shell is counted here).
    return section_properties(walls, area)
