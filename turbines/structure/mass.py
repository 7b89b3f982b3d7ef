"""Mass properties, once: the value object :class:`MassProperties` (sum, translate, rotate,
inertia about a point, Exudyn's inertia 6-vector), the named lumped masses of a beam FE
(:class:`Lump`), and the rigid properties of a blade and of the rotor-nacelle assembly.

Pure numpy: no Exudyn. Every parallel-axis shift of the project goes through :func:`steiner`.
"""
from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from ..definition import frames
from .beamfe import BeamFE, SectionTable, blade_fe


def steiner(mass: float, offset) -> np.ndarray:
    """Parallel-axis term m (|d|^2 I - d d^T) [kg m^2] of a mass [kg] at ``offset`` (3,) [m]."""
    d = np.asarray(offset, float)
    return mass * (d @ d * np.eye(3) - np.outer(d, d))


def inertia6(J) -> list[float]:
    """Exudyn's ordering of a symmetric inertia tensor: [Jxx, Jyy, Jzz, Jyz, Jxz, Jxy]."""
    J = np.asarray(J, float)
    return [J[0, 0], J[1, 1], J[2, 2], J[1, 2], J[0, 2], J[0, 1]]


@dataclass(frozen=True)
class MassProperties:
    """A rigid mass in one frame: ``mass`` [kg], centre of mass ``cg`` (3,) [m] and inertia
    tensor about the centre of mass ``inertia`` (3, 3) [kg m^2], all in that frame's axes."""

    mass: float
    cg: np.ndarray
    inertia: np.ndarray

    def __post_init__(self):
        object.__setattr__(self, "mass", float(self.mass))
        object.__setattr__(self, "cg", np.asarray(self.cg, float).reshape(3))
        object.__setattr__(self, "inertia", np.asarray(self.inertia, float).reshape(3, 3))

    @classmethod
    def point(cls, mass: float, position) -> MassProperties:
        return cls(mass, position, np.zeros((3, 3)))

    @classmethod
    def about_point(cls, mass: float, cg, inertia_about, point=(0.0, 0.0, 0.0)):
        """From an inertia tensor about ``point`` (not the centre of mass)."""
        return cls(mass, cg, np.asarray(inertia_about, float) - steiner(mass, np.subtract(cg,
                                                                                     point)))

    @classmethod
    def total(cls, parts: Iterable[MassProperties]) -> MassProperties:
        parts = list(parts)
        m = sum(p.mass for p in parts)
        cg = sum(p.mass * p.cg for p in parts) / m
        J = sum((p.inertia + steiner(p.mass, p.cg - cg) for p in parts), np.zeros((3, 3)))
        return cls(m, cg, J)

    def __add__(self, other: MassProperties) -> MassProperties:
        return MassProperties.total([self, other])

    def inertia_about(self, point=(0.0, 0.0, 0.0)) -> np.ndarray:
        """Inertia tensor about ``point`` [kg m^2] (same axes)."""
        return self.inertia + steiner(self.mass, self.cg - np.asarray(point, float))

    def transformed(self, rotation=np.eye(3), origin=(0.0, 0.0, 0.0)) -> MassProperties:
        """The same mass seen from a frame in which this frame has ``rotation`` (new <- this)
        and ``origin`` [m]."""
        R = np.asarray(rotation, float)
        return MassProperties(self.mass, np.asarray(origin, float) + R @ self.cg,
                              R @ self.inertia @ R.T)

    def as_tuple(self):
        """(mass, cg, inertia at the cg)."""
        return self.mass, self.cg, self.inertia

    def __iter__(self):
        """Unpacks as ``mass, cg, inertia = properties``."""
        return iter(self.as_tuple())


class Lump(NamedTuple):
    """Lumped mass of one beam-FE node: ``mass`` [kg], mass-centre ``offset`` from the elastic
    centre in the node's principal frame (3,) [m], rotary inertias ``inertia_x``,
    ``inertia_y`` per node [kg m^2] and the in-plane inertia ``segment`` = m L^2 / 12 of the
    tributary segment [kg m^2]."""

    mass: float
    offset: np.ndarray
    inertia_x: float
    inertia_y: float
    segment: float

    def properties(self, position, frame) -> MassProperties:
        """As a rigid mass in the body frame, node at ``position`` with principal ``frame``."""
        R = np.asarray(frame, float)
        J_ec = R @ np.diag([self.inertia_x + self.segment, self.inertia_y + self.segment,
                            self.inertia_x + self.inertia_y]) @ R.T
        d = R @ self.offset
        return MassProperties(self.mass, np.asarray(position, float) + d,
                              J_ec - steiner(self.mass, d))


def tributary_lumps(sections: SectionTable, arc: np.ndarray) -> list[Lump]:
    """Lumped node masses of a beam: mass, mass-weighted offset, rotary inertias and the extra
    in-plane inertia m L^2/12 of the tributary segment (8-point Gauss over each segment)."""
    out = []
    x, w0 = np.polynomial.legendre.leggauss(8)
    for i in range(len(arc)):
        lo = arc[0] if i == 0 else 0.5 * (arc[i - 1] + arc[i])
        hi = arc[-1] if i == len(arc) - 1 else 0.5 * (arc[i] + arc[i + 1])
        s = lo + (hi - lo) * 0.5 * (x + 1)
        w = w0 * 0.5 * (hi - lo)
        props = [sections.at(v) for v in s]
        m = sum(wi * p["mass"] for wi, p in zip(w, props))
        d = sum(wi * p["mass"] * p["d"] for wi, p in zip(w, props)) / m
        ix = sum(wi * p["inertia_x"] for wi, p in zip(w, props))
        iy = sum(wi * p["inertia_y"] for wi, p in zip(w, props))
        out.append(Lump(m, d, ix, iy, m * (hi - lo) ** 2 / 12.0))
    return out


def lump_rotary_inertias(fe: BeamFE, lumps: list[Lump]) -> np.ndarray:
    """Each lump's inertia about its own centre of mass (k, 3, 3) [kg m^2], body axes: with
    the lumps as point masses at their centres it completes :func:`lumps_properties` (what a
    force summation over point masses leaves out)."""
    return np.array([lump.properties(fe.position[i], fe.frame[i]).inertia
                     for i, lump in enumerate(lumps)])


def lumps_properties(fe: BeamFE, lumps: list[Lump]) -> MassProperties:
    """The lumped masses of a beam FE as one rigid mass in the body frame (what a ``rigid``
    body carries)."""
    return MassProperties.total(lump.properties(fe.position[i], fe.frame[i])
                                for i, lump in enumerate(lumps))


def nearest(arc: np.ndarray, a: float) -> int:
    """Index of the node nearest to arc ``a`` [m]."""
    return int(np.argmin(np.abs(np.asarray(arc) - a)))


def with_point_masses(lumps: list[Lump], arc, point_masses) -> list[Lump]:
    """Lumps with point masses (arc [m], mass [kg][, offset (3,) [m] from the elastic centre
    in the node's principal frame]) added at the nearest node."""
    lumps = list(lumps)
    for pm in point_masses:
        a, mp = pm[0], pm[1]
        d = np.zeros(3) if len(pm) < 3 else np.asarray(pm[2], float)
        i = nearest(arc, a)
        lump = lumps[i]
        m = lump.mass + mp
        lumps[i] = lump._replace(mass=m, offset=(lump.offset * lump.mass + d * mp) / m,
                                 inertia_x=lump.inertia_x + mp * (d[1] ** 2 + d[2] ** 2),
                                 inertia_y=lump.inertia_y + mp * (d[0] ** 2 + d[2] ** 2))
    return lumps


def blade_rigid_properties(blade, fe_elements: int = 60) -> MassProperties:
    """Blade mass [kg], CG [m] and inertia at the CG [kg m^2] in the blade-root frame."""
    fe = blade_fe(blade, fe_elements)
    return lumps_properties(fe, tributary_lumps(fe.sections, fe.arc))


def rna_rigid_body(defn, azimuth: float = 0.0, pitch: float = 0.0) -> MassProperties:
    """The rotor-nacelle assembly as one rigid mass in the tower-top frame; blades rigid at
    ``azimuth`` [rad] of blade 1 and ``pitch`` [rad]."""
    lay = defn.layout
    r_ts, hub = frames.shaft_in_tower_top(np.radians(lay.shaft_tilt_deg), lay.overhang_m,
                                          lay.shaft_height_m)
    parts = []
    for body in defn.rigid_bodies.values():
        own = MassProperties(body.mass_kg, body.cg_m, body.inertia_kgm2)
        parts.append(own if body.frame == "tower_top" else own.transformed(r_ts, hub))
    blade = blade_rigid_properties(defn.blade)
    for k in range(lay.blade_count):
        psi = azimuth + 2 * np.pi * k / lay.blade_count
        r_sb, o_sb = frames.blade_root_in_shaft(psi, lay.hub_radius_m, np.radians(lay.cone_deg),
                                                pitch)
        parts.append(blade.transformed(r_ts @ r_sb, hub + r_ts @ o_sb))
    return MassProperties.total(parts)


def rotor_inertia(defn) -> float:
    """Inertia [kg m^2] of everything that turns with the rotor about the shaft axis: the
    blades (rigid, at zero pitch), the shaft-frame rigid bodies except the generator stator, and
    a geared generator seen through the gearbox (J_g N^2) unless it sits behind a flexible shaft
    (then it is a separate inertia, :attr:`Drivetrain.rotor_side_generator_inertia_kgm2`)."""
    lay = defn.layout
    blade = blade_rigid_properties(defn.blade)
    total = 0.0
    for k in range(lay.blade_count):
        r_sb, o_sb = frames.blade_root_in_shaft(2 * np.pi * k / lay.blade_count,
                                                lay.hub_radius_m, np.radians(lay.cone_deg), 0.0)
        total += blade.transformed(r_sb, o_sb).inertia_about()[0, 0]
    for name, body in defn.rigid_bodies.items():
        if body.frame == "shaft" and name != "generator_stator":
            total += MassProperties(body.mass_kg, body.cg_m, body.inertia_kgm2
                                    ).inertia_about()[0, 0]
    dt = defn.drivetrain
    if dt is not None and not dt.flexible:
        total += dt.rotor_side_generator_inertia_kgm2
    return float(total)
