"""Aerodynamic drag of a tower (pure numpy): f = 1/2 rho Cd D |u| u per length, u the wind
relative to the tower section with its component along the tower axis removed (cross-flow
drag of a cylinder, as AeroDyn's tower loads without the potential-flow influence on the
blades). Units SI; vectors in the global frame.
"""
from __future__ import annotations

import numpy as np


def tower_drag(wind_velocity, section_velocity, diameter, drag_coefficient, length,
               air_density: float = 1.225, axis=(0.0, 0.0, 1.0)) -> np.ndarray:
    """Drag forces [N] (n, 3) on n tower strips: ``wind_velocity`` and ``section_velocity``
    (n, 3) [m/s], ``diameter`` [m], ``drag_coefficient`` [-], strip ``length`` [m] (n,),
    ``axis`` the tower's unit axis (global z for an upright tower)."""
    u = np.asarray(wind_velocity, float) - np.asarray(section_velocity, float)
    e = np.asarray(axis, float)
    u = u - (u @ e)[:, None] * e
    speed = np.sqrt((u * u).sum(1))
    q = 0.5 * air_density * np.asarray(drag_coefficient, float) * np.asarray(diameter, float)
    return (q * np.asarray(length, float) * speed)[:, None] * u
