"""Blade-root loads of the VAWT (:class:`~turbines.structure.vawt.VawtModel`): the reactions
of the clamps that hold each blade's root on the cross arm (or on the central body).

A clamp is an Exudyn ``GenericJoint`` with all six axes locked (``Body.attach``). Its Lagrange
multipliers are the force and moment the blade and its support exchange, consistent with the
integrator's equations of motion at the state's time: the blade's consistent mass and its
sections' rotary inertia included, which a force summation over lumped masses leaves out
(for the X-Rotor turning at 0.83 rad/s that is about 0.5 MN m of a root's edgewise moment).

Reported as the load the blade exerts on its support, in the blade's pitched root axes R_RB of
:func:`turbines.definition.frames.vawt_blade_root_in_rotor` (origin at the root's pitch point;
x_b along the chord at zero pitch, in the direction of rotation; z_b along the blade;
y_b = z_b x x_b), moment about the pitch point: M_x bends the blade across its chord
(flatwise), M_y in the chord's plane (edgewise), M_z twists it. D2.6's root axes are
(X, Y, Z) = (y_b, -x_b, z_b) (:data:`turbines.definition.frames.D26_ROOT_IN_BLADE_ROOT`).
"""
from __future__ import annotations

import exudyn as exu
import numpy as np

from ..channels import Channel, ChannelSet

CHANNELS = ChannelSet([
    Channel("bladeRootForce_*", "N", "force the blade exerts on its root clamp along root "
            "axis a (pitched root frame R_RB)"),
    Channel("bladeRootMoment_*", "N m", "moment the blade exerts on its root clamp about root "
            "axis a at the pitch point (x: flatwise bending, y: edgewise, z: torsion)"),
])

# The clamp's rotation constraints (Exudyn's GenericJoint, all rotations locked, default
# equations) are c = (z0 . y1, z0 . x1, x0 . y1) of its two frames' axes. Turning the
# blade's frame by a small angle d about x, y, z changes them by +d, -d, -d: the multipliers
# are the moment components with those signs.
_MOMENT_SIGNS = np.array([1.0, -1.0, -1.0])


def root_loads(mbs, joints, to_root) -> tuple[np.ndarray, np.ndarray]:
    """Force [N] and moment [N m] (B, 3) each blade exerts on its clamp, in its root axes:
    ``joints`` the clamps, ``to_root`` (B, 3, 3) the rotations from each clamp's frame (its
    parent marker's, in which Exudyn reports the reaction) into the blade's root axes."""
    F = np.array([np.asarray(mbs.GetObjectOutput(j, exu.OutputVariableType.ForceLocal))
                  for j in joints])
    M = np.array([np.asarray(mbs.GetObjectOutput(j, exu.OutputVariableType.TorqueLocal))
                  for j in joints]) * _MOMENT_SIGNS
    return np.einsum("bij,bj->bi", to_root, F), np.einsum("bij,bj->bi", to_root, M)


def root_channels(names, mbs, joints, to_root) -> dict:
    """``bladeRootForce_F{x,y,z}_{name}`` and ``bladeRootMoment_M{x,y,z}_{name}`` [N, N m]."""
    F, M = root_loads(mbs, joints, to_root)
    out = {}
    for name, f, m in zip(names, F.tolist(), M.tolist()):
        for a, fv, mv in zip("xyz", f, m):
            out[f"bladeRootForce_F{a}_{name}"] = fv
            out[f"bladeRootMoment_M{a}_{name}"] = mv
    return out
