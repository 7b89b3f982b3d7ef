"""The documented numbers the architecture must not move, computed through the public API.

:func:`compute` returns a flat mapping name -> value; ``tests/data/regression.json`` holds the
values recorded before the configuration tree and the package layout changed (``python
tests/regression_values.py --record`` rewrites it, which only a physics change may justify).
"""
from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

REFERENCE = Path(__file__).parent / "data" / "regression.json"


def xrotor_torque() -> dict:
    """D2.6 imposed-rotation torque at 12.5 m/s, 0.83 rad/s, rigid and cms blades [N m]."""
    from loads.procedures import TorqueCase, imposed_rotation_torque
    out = {}
    for blade in ("rigid", "cms"):
        res = imposed_rotation_torque(TorqueCase(blade=blade))
        out[f"xrotor_{blade}_imposed_torque_Nm"] = res.imposed_torque_nm
        out[f"xrotor_{blade}_free_mean_speed_rad_s"] = res.mean_speed_rad_s
    return out


def iwt_operating_curve() -> dict:
    """Steady BEM operating curve of the IWT-7.5-164 at 6, 11 and 18 m/s."""
    from aero.operating import operating_curve
    from turbines import load_turbine
    points, summary = operating_curve(load_turbine("iwt-7.5-164"), [6.0, 11.0, 18.0])
    out = {f"iwt_curve_{k}": float(summary[k]) for k in ("optimal_tsr", "fine_pitch_deg",
                                                          "cp_max", "rated_wind_m_s")}
    for p in points:
        v = int(p["wind_speed_m_s"])
        for k in ("aero_power_W", "thrust_N", "pitch_deg", "rotor_speed_rpm"):
            out[f"iwt_curve_{v}ms_{k}"] = float(p[k])
    return out


def iwt_modes() -> dict:
    """Clamped blade (cms, at rest and at 10 rpm) and tower (cms with RNA) frequencies [Hz]."""
    from turbines import load_turbine
    from turbines.structure.bodies import BodyOptions
    from turbines.structure.modal import blade_modes, tower_modes
    defn = load_turbine("iwt-7.5-164")
    out = {}
    for rpm in (0.0, 10.0):
        for i, m in enumerate(blade_modes(defn.blade, BodyOptions(model="cms"), rpm=rpm,
                                          n_modes=6, layout=defn.layout)):
            out[f"iwt_blade_cms_{rpm:.0f}rpm_mode{i + 1}_Hz"] = m.frequency_hz
    for i, m in enumerate(tower_modes(defn, BodyOptions(model="cms"), n_modes=4)):
        out[f"iwt_tower_cms_mode{i + 1}_Hz"] = m.frequency_hz
    return out


def iwt_time_domain() -> dict:
    """Means over 5-10 s of a cms-blade, cms-tower IWT at 11 m/s, 10 rpm, Oye inflow (every
    step recorded, so the means do not depend on where the output grid falls)."""
    from loads.build import simulate
    from loads.hawt import steady_wind
    df = simulate(steady_wind(wind_speed=11.0, rotor_speed_rpm=10.0, duration=10.0,
                                        h=0.02, output_dt=0.02))
    late = df[df["time"] >= 5.0 - 1e-9]
    return {f"iwt_td_{c}_mean": float(late[c].mean())
            for c in ("aeroPower", "rotorThrust", "tipDeflection_y_1")}


def compute() -> dict:
    out = {}
    for f in (iwt_operating_curve, iwt_modes, iwt_time_domain, xrotor_torque):
        out.update(f())
    return {k: float(np.asarray(v)) for k, v in out.items()}


if __name__ == "__main__":
    values = compute()
    text = json.dumps(values, indent=1, sort_keys=True)
    if "--record" in sys.argv:
        REFERENCE.write_text(text + "\n")
    print(text)
