"""OpenFAST channel names and units for flexrotor channels, from one table, for users who
post-process with OpenFAST tools (pCrunch, openfast_toolbox, MLife).

Frames: flexrotor's blade-root frame (pitched; x_b towards the rotation, y_b downwind, z_b out
along the pitch axis; :mod:`turbines.definition.frames`) is OpenFAST's b frame turned about z:
x_b(OpenFAST) = y_b, y_b(OpenFAST) = -x_b (towards the trailing edge). flexrotor's root
moments are already named as OpenFAST's (docs/assembly.md): ``bladeRootBending_Mx`` is the
in-plane moment (the component along y_b, OpenFAST's x_b) and ``bladeRootBending_My`` the
out-of-plane one (the component along -x_b, OpenFAST's y_b); the root forces are components
along flexrotor's own x_b and y_b and turn with the axes. The tower channels are in the global
frame (x downwind, y to the left seen from upwind, z up), OpenFAST's t frame.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

#: (flexrotor channel, OpenFAST channel, factor, OpenFAST unit); ``k`` is the blade number.
#: Channels that need two of ours (the coned-frame root moments) are built in to_openfast.
TABLE = (
    ("time", "Time", 1.0, "s"),
    ("rotorSpeed", "RotSpeed", 30.0 / np.pi, "rpm"),
    ("generatorSpeed", "GenSpeed", 30.0 / np.pi, "rpm"),
    ("rotorAzimuth", "Azimuth", 180.0 / np.pi, "deg"),
    ("electricalPower", "GenPwr", 1e-3, "kW"),
    ("driveTorque", "RotTorq", 1e-3, "kN-m"),
    ("aeroPower", "RotPwr", 1e-3, "kW"),
    ("rotorThrust", "RotThrust", 1e-3, "kN"),
    ("hubWindSpeed", "Wind1VelX", 1.0, "m/s"),
    ("pitch_k", "BldPitchk", 180.0 / np.pi, "deg"),
    ("bladeRootBending_Mx_k", "RootMxbk", 1e-3, "kN-m"),
    ("bladeRootBending_My_k", "RootMybk", 1e-3, "kN-m"),
    ("bladeRootTorsion_Mz_k", "RootMzbk", 1e-3, "kN-m"),
    ("bladeRootForce_Fy_k", "RootFxbk", 1e-3, "kN"),
    ("bladeRootForce_Fx_k", "RootFybk", -1e-3, "kN"),
    ("bladeRootForce_Fz_k", "RootFzbk", 1e-3, "kN"),
    ("towerTop_displacement_x", "TTDspFA", 1.0, "m"),
    ("towerTop_displacement_y", "TTDspSS", 1.0, "m"),
    ("towerTopAcc_x", "YawBrTAxp", 1.0, "m/s^2"),
    ("towerTopAcc_y", "YawBrTAyp", 1.0, "m/s^2"),
    ("yawBearing_Mx", "YawBrMxp", 1e-3, "kN-m"),
    ("yawBearing_My", "YawBrMyp", 1e-3, "kN-m"),
    ("yawBearing_Mz", "YawBrMzp", 1e-3, "kN-m"),
    ("towerBottom_bendingMoment_Mx", "TwrBsMxt", 1e-3, "kN-m"),
    ("towerBottom_bendingMoment_My", "TwrBsMyt", 1e-3, "kN-m"),
    ("towerBottom_bendingMoment_Mz", "TwrBsMzt", 1e-3, "kN-m"),
    ("towerBottom_force_Fx", "TwrBsFxt", 1e-3, "kN"),
    ("towerBottom_force_Fy", "TwrBsFyt", 1e-3, "kN"),
    ("towerBottom_force_Fz", "TwrBsFzt", 1e-3, "kN"),
)


def mapping(columns, blades: int = 3) -> dict:
    """flexrotor name -> (OpenFAST name, factor, unit) for the ``columns`` present."""
    out = {}
    for ours, theirs, f, unit in TABLE:
        names = [(ours[:-1] + str(k), theirs[:-1] + str(k)) for k in range(1, blades + 1)] \
            if ours.endswith("_k") else [(ours, theirs)]
        for a, b in names:
            if a in columns:
                out[a] = (b, f, unit)
    return out


def to_openfast(df: pd.DataFrame, blades: int = 3) -> pd.DataFrame:
    """The channels of ``df`` that OpenFAST has, renamed and in its units
    (``attrs['units']``), plus the coned-frame root moments RootMxck and RootMyck (the b-frame
    moments turned back by the pitch angle)."""
    m = mapping(df.columns, blades)
    out = pd.DataFrame({b: df[a].to_numpy(float) * f for a, (b, f, _) in m.items()})
    units = {b: u for _, (b, _, u) in m.items()}
    for k in range(1, blades + 1):
        need = (f"RootMxb{k}", f"RootMyb{k}", f"BldPitch{k}")
        if all(n in out for n in need):
            p = np.radians(out[f"BldPitch{k}"].to_numpy())
            mx, my = out[f"RootMxb{k}"].to_numpy(), out[f"RootMyb{k}"].to_numpy()
            # b = c turned by -pitch about z: M_c = R_z(-pitch) M_b
            out[f"RootMxc{k}"] = np.cos(p) * mx + np.sin(p) * my
            out[f"RootMyc{k}"] = -np.sin(p) * mx + np.cos(p) * my
            units[f"RootMxc{k}"] = units[f"RootMyc{k}"] = "kN-m"
    out.attrs["units"] = units
    return out
