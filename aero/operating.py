"""Steady operating curve of a variable-speed, pitch-regulated HAWT (IWT-7.5-164 report,
section 3.1.3): below rated the rotor runs at the optimal tip-speed ratio between the minimum
and rated speed with the fine pitch; above rated the speed is rated and the blades pitch to
feather so that the electrical power (efficiency x aerodynamic power) is rated.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq, minimize_scalar

from .bem import BEMOptions, RotorGeometry, solve

#: relative difference between the definition's rated wind speed and the one the steady BEM
#: finds, above which the operating curve warns
RATED_WIND_TOLERANCE = 0.03


@dataclass(frozen=True)
class Optimum:
    """Optimal tip-speed ratio, pitch [rad] and power coefficient of the rotor."""

    tsr: float
    pitch: float
    cp: float


def optimum(rotor: RotorGeometry, options: BEMOptions = BEMOptions(), wind: float = 8.0,
            tsr_range=(4.0, 14.0), pitch_range_deg=(-4.0, 6.0), progress=None) -> Optimum:
    """Maximum of Cp over tip-speed ratio and pitch (grid, then a 1D refinement of each).
    ``progress(done, total)`` is called after each grid row and after the refinement."""
    R = rotor.tip_radius

    def cp(tsr, pitch):
        return solve(rotor, wind, tsr * wind / R, pitch, options=options).cp
    lams = np.arange(tsr_range[0], tsr_range[1] + 1e-9, 0.5)
    pitches = np.radians(np.arange(pitch_range_deg[0], pitch_range_deg[1] + 1e-9, 1.0))
    report = progress or (lambda done, total: None)
    grid = np.zeros((len(lams), len(pitches)))
    for i, lam in enumerate(lams):
        grid[i] = [cp(lam, p) for p in pitches]
        report(i + 1, len(lams) + 1)
    i, j = np.unravel_index(np.argmax(grid), grid.shape)
    lam, pit = lams[i], pitches[j]
    for _ in range(2):
        lam = minimize_scalar(lambda l, pit=pit: -cp(l, pit), bounds=(lam - 0.5, lam + 0.5),
                              method="bounded", options={"xatol": 1e-3}).x
        pit = minimize_scalar(lambda p, lam=lam: -cp(lam, p), bounds=(pit - np.radians(1.0),
                                                             pit + np.radians(1.0)),
                              method="bounded", options={"xatol": 1e-5}).x
    report(len(lams) + 1, len(lams) + 1)
    return Optimum(float(lam), float(pit), float(cp(lam, pit)))


def cp_lambda(defn, tsrs, pitches, wind: float = 8.0, rotor: RotorGeometry | None = None,
              options: BEMOptions = BEMOptions(), progress=None) -> list[dict]:
    """Power, thrust and torque coefficients at tip-speed ratios ``tsrs`` and pitch angles
    ``pitches`` [rad], uniform hub-height ``wind`` [m/s] (without Reynolds dependence the
    coefficients do not depend on it); the definition's tilt and cone count (azimuth sectors).
    Cq = Q / (q pi R^3), R the coned tip radius.
    Returns points with tsr, pitch_deg, cp, ct, cq, converged; ``progress(done, total)``."""
    rotor = rotor or RotorGeometry.from_turbine(defn)
    R = rotor.tip_radius
    qAR = 0.5 * rotor.air_density * wind**2 * np.pi * R**3
    grid = [(float(p), float(t)) for p in np.atleast_1d(pitches) for t in np.atleast_1d(tsrs)]
    points = []
    for pitch, tsr in grid:
        r = solve(rotor, wind, tsr * wind / R, pitch, options=options)
        points.append({"tsr": tsr, "pitch_deg": float(np.degrees(pitch)), "cp": r.cp,
                       "ct": r.ct, "cq": r.torque / qAR, "converged": r.all_converged})
        if progress:
            progress(len(points), len(grid))
    return points


def operating_curve(defn, winds, rotor: RotorGeometry | None = None,
                    options: BEMOptions = BEMOptions(),
                    progress=None) -> tuple[list[dict], dict]:
    """Operating points for hub-height ``winds`` [m/s]; returns (points, summary).

    ``progress(done, total)``, if given, is called during the optimum search, after the
    rated-speed solve and after each wind speed (the optimum search counts as ten points).

    Each point has wind_speed_m_s, rotor_speed_rpm, pitch_deg, tsr, aero_power_W,
    electrical_power_W, thrust_N, torque_Nm, cp, ct, converged. The summary gives the optimal
    tip-speed ratio, fine pitch, Cp_max, rated wind speed and the high-induction model used.
    The definition's ``operation.optimal_tsr`` and ``fine_pitch_deg``, where given, replace the
    optimiser's values (Cp_max is then Cp at that point); its ``rated_wind_m_s`` is checked
    against the solved rated wind (``warnings`` beyond :data:`RATED_WIND_TOLERANCE`).
    Region 1.5 and 2.5 are the speed limits: below the wind where the optimal tip-speed ratio
    needs the minimum speed the rotor holds it, above the wind where it reaches rated speed the
    rotor holds rated speed (tip-speed ratio falling) until rated power.
    """
    op = defn.operation
    rotor = rotor or RotorGeometry.from_turbine(defn)
    R = rotor.tip_radius
    winds = np.atleast_1d(winds).astype(float)
    report = progress or (lambda done, total: None)
    total = len(winds) + 11
    report(0, total)
    # the definition's operating strategy replaces the optimiser's choice where it is given
    found = None
    if op.optimal_tsr is None or op.fine_pitch_deg is None:
        found = optimum(rotor, options, progress=lambda d, n: report(10 * d / n, total))
    if op.optimal_tsr is None and op.fine_pitch_deg is None:
        best = found
    else:
        tsr = found.tsr if op.optimal_tsr is None else op.optimal_tsr
        pitch = found.pitch if op.fine_pitch_deg is None else np.radians(op.fine_pitch_deg)
        best = Optimum(tsr, pitch, solve(rotor, 8.0, tsr * 8.0 / R, pitch, options=options).cp)
    report(10, total)
    w_min = op.min_rotor_speed_rpm * np.pi / 30
    w_rat = op.rated_rotor_speed_rpm * np.pi / 30
    eta, p_rated = op.efficiency, op.rated_power_w

    def elec(v, w, p):
        return eta * solve(rotor, v, w, p, options=options).power
    v_rated = brentq(lambda v: elec(v, w_rat, best.pitch) - p_rated, op.cut_in_wind_m_s,
                     op.cut_out_wind_m_s, xtol=1e-4)
    report(11, total)
    points = []
    for v in winds:
        if v <= v_rated:
            w = float(np.clip(best.tsr * v / R, w_min, w_rat))
            pitch = best.pitch
        else:
            w = w_rat
            pitch = brentq(lambda p, v=v, w=w: elec(v, w, p) - p_rated, best.pitch,
                           np.radians(45.0), xtol=1e-7)
        r = solve(rotor, v, w, pitch, options=options)
        points.append({"wind_speed_m_s": v, "rotor_speed_rpm": w * 30 / np.pi,
                       "pitch_deg": float(np.degrees(pitch)), "tsr": r.tsr,
                       "aero_power_W": r.power, "electrical_power_W": eta * r.power,
                       "thrust_N": r.thrust, "torque_Nm": r.torque, "cp": r.cp, "ct": r.ct,
                       "converged": r.all_converged})
        report(len(points) + 11, total)
    warnings = []
    if abs(v_rated / op.rated_wind_m_s - 1) > RATED_WIND_TOLERANCE:
        warnings.append(f"the steady BEM reaches rated power at {v_rated:.2f} m/s, the "
                        f"definition's operation.rated_wind_m_s is {op.rated_wind_m_s:g} m/s "
                        f"({100 * (v_rated / op.rated_wind_m_s - 1):+.1f} %)")
    summary = {"optimal_tsr": best.tsr, "fine_pitch_deg": float(np.degrees(best.pitch)),
               "strategy": ("definition" if op.optimal_tsr is not None
                            or op.fine_pitch_deg is not None else "optimised"),
               "warnings": warnings,
               "cp_max": best.cp, "rated_wind_m_s": float(v_rated),
               "rated_tsr": float(w_rat * R / v_rated),
               "high_induction": options.high_induction, "tip_radius_m": R}
    return points, summary
