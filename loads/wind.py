"""Wind fields (global report frame: x downwind, z up; heights above the tower base)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class WindField:
    """Uniform or power-law sheared wind along +x, optionally with a step in time or a hub-speed
    time series.

    speed : hub-height wind speed [m/s]; shear : power-law exponent [-] (0 = uniform);
    hub_height [m]; step_time [s] and step_speed [m/s]: hub speed jumps to ``step_speed`` at
    ``step_time`` (None: no step); direction [rad]: the wind's direction about the vertical
    from +x towards +y (a yaw misalignment of the rotor, as ``yaw`` of :func:`aero.bem.solve`).
    """

    speed: float
    shear: float = 0.0
    hub_height: float = 120.0
    step_time: float | None = None
    step_speed: float | None = None
    series: tuple | None = None       # (times [s], hub speeds [m/s]): linear, held at the ends
    direction: float = 0.0
    field: object = None              # a loads.turbulence.FullField: replaces the above
    #: (times [s], direction [rad], vertical and horizontal linear shear [m/s]): the wind
    #: speed difference across ``diameter`` [m] (IEC gusts, OpenFAST's hub-height file)
    events: tuple | None = None
    diameter: float = 0.0

    def __post_init__(self):
        for name in ("speed", "shear", "hub_height"):
            v = getattr(self, name)
            if not np.isfinite(v) or (name != "shear" and v < 0) or \
                    (name == "hub_height" and v == 0):
                raise ValueError(f"wind field {name} must be finite and positive, got {v!r}")
        if not (np.isfinite(self.direction) and abs(self.direction) < 0.5 * np.pi):
            raise ValueError(f"wind field direction must lie within +-pi/2 rad, got "
                             f"{self.direction!r}")

    def hub_speed(self, t: float) -> float:
        if self.field is not None:
            return self.field.hub_speed(t)
        if self.series is not None:
            return float(np.interp(t, self.series[0], self.series[1]))
        if self.step_time is not None and t >= self.step_time:
            return float(self.step_speed)
        return float(self.speed)

    def velocity(self, position: np.ndarray, t: float) -> np.ndarray:
        """Wind velocity [m/s] at global positions (..., 3) [m]. A full field is turned by
        ``direction`` about the vertical (positions into its frame, velocities back)."""
        if self.field is not None:
            if not self.direction:
                return self.field.at(position, t)
            c, s = np.cos(self.direction), np.sin(self.direction)
            Rz = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
            return self.field.at(np.asarray(position) @ Rz, t) @ Rz.T
        z = np.maximum(position[..., 2], 1e-3)
        v = self.hub_speed(t) * ((z / self.hub_height) ** self.shear if self.shear else 1.0)
        direction = self.direction
        if self.events is not None:
            te, de, ve, he = self.events
            direction = direction + float(np.interp(t, te, de))
            c, s = np.cos(direction), np.sin(direction)
            lateral = -s * position[..., 0] + c * position[..., 1]   # across the wind
            v = v + (float(np.interp(t, te, ve)) * (position[..., 2] - self.hub_height)
                     + float(np.interp(t, te, he)) * lateral) / self.diameter
        out = np.zeros(position.shape)
        out[..., 0] = v * np.cos(direction)
        out[..., 1] = v * np.sin(direction)
        return out
