"""Parts of the HAWT assembly (:mod:`turbines.structure.hawt`) beyond the rotor and blades:
a flexible drivetrain and the tower's drag strips."""
from __future__ import annotations

import exudyn.itemInterface as eii
import numpy as np


def add_flexible_shaft(mbs, rotor_node: int, drivetrain, omega0: float):
    """The generator as a 1D rotational inertia J_g N^2 (low-speed side) on the rotor node's
    spin coordinate (3, the first Tait-Bryan angle) through the shaft's torsional spring and
    damper (``drivetrain``: :class:`turbines.definition.turbine.Drivetrain`), spinning at
    ``omega0`` [rad/s]. Returns (generator node, its coordinate marker, the spring-damper)."""
    gen = mbs.AddNode(eii.Node1D(referenceCoordinates=[0.0], initialVelocities=[omega0]))
    mbs.AddObject(eii.ObjectRotationalMass1D(
        nodeNumber=gen, inertia=drivetrain.rotor_side_generator_inertia_kgm2))
    gm = mbs.AddMarker(eii.MarkerNodeCoordinate(nodeNumber=gen, coordinate=0))
    rm = mbs.AddMarker(eii.MarkerNodeCoordinate(nodeNumber=rotor_node, coordinate=3))
    spring = mbs.AddObject(eii.CoordinateSpringDamper(
        markerNumbers=[rm, gm], stiffness=drivetrain.shaft_stiffness_nm_rad,
        damping=drivetrain.shaft_damping_nms_rad))
    return gen, gm, spring


def tower_strips(sections, arcs) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(diameter [m], drag coefficient [-], strip length [m]) at tower station ``arcs`` [m]
    (heights above the base) from the tower table ``sections``; the strips end half-way
    between stations and at the base and top."""
    h = sections["height_m"].to_numpy() - sections["height_m"].iloc[0]
    edges = np.concatenate([[arcs[0]], 0.5 * (arcs[1:] + arcs[:-1]), [arcs[-1]]])
    return (np.interp(arcs, h, sections["diameter_m"].to_numpy()),
            np.interp(arcs, h, sections["drag_coefficient"].to_numpy()), np.diff(edges))
