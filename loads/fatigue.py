"""Fatigue and extreme loads of a set of load cases: rainflow counting and damage-equivalent
loads (fatpack), lifetime weighting with the IEC wind distribution, extreme-load tables with
the partial safety factors of each DLC.

A damage-equivalent load [unit of the channel] is the range of a sinusoid at the equivalent
frequency f_eq [Hz] that does the channel's Miner damage over the same time T [s] with a
Woehler (S-N) exponent m: DEL = (sum_i n_i S_i^m / (f_eq T))^(1/m), the ranges S_i and
counts n_i from rainflow counting (full cycles of the hysteresis, the residue counted by
fatpack as the concatenated series).
"""
from __future__ import annotations

import fnmatch

import fatpack
import numpy as np
import pandas as pd

#: Woehler exponents by channel pattern (first match): glass-fibre blades m = 10, welded
#: steel (tower, yaw bearing, shaft) m = 4 - the usual choices of load studies
WOHLER = (("bladeRoot*", 10.0), ("sectionMoment_*", 10.0), ("sectionForce_*", 10.0),
          ("tower*", 4.0), ("yawBearing_*", 4.0), ("driveTorque", 4.0),
          ("generatorTorque", 4.0), ("rotorThrust", 4.0), ("aeroTorque", 4.0))
#: the design life [years] and hours per year of the lifetime weighting
LIFETIME_YEARS, HOURS_PER_YEAR = 20.0, 8766.0


def wohler_exponent(channel: str, overrides: dict | None = None) -> float | None:
    """The Woehler exponent of ``channel`` (``overrides`` name or pattern -> m first), None
    for a channel that is not a load."""
    for pattern, m in [*(overrides or {}).items(), *WOHLER]:
        if fnmatch.fnmatchcase(channel, pattern):
            return float(m)
    return None


def rainflow(x) -> tuple[np.ndarray, np.ndarray]:
    """(ranges, means) of the full rainflow cycles of the series ``x`` (fatpack, its residue
    closed by the concatenation method); empty for a constant or too short series."""
    x = np.asarray(x, float)
    if len(x) < 3 or not np.ptp(x) > 0:
        return np.zeros(0), np.zeros(0)
    try:
        ranges, means = fatpack.find_rainflow_ranges(x, k=256, return_means=True)
    except (ValueError, IndexError):       # fewer than two reversals
        return np.zeros(0), np.zeros(0)
    return np.asarray(ranges, float), np.asarray(means, float)


def damage_rate(x, m: float) -> float:
    """Miner damage sum of ``x`` per unit S-N intercept: sum_i S_i^m over its rainflow cycles."""
    ranges, _ = rainflow(x)
    return float(np.sum(ranges**m))


def damage_equivalent_load(x, m: float, duration: float, f_eq: float = 1.0) -> float:
    """DEL of the series ``x`` over ``duration`` [s] at ``f_eq`` [Hz] (module docstring)."""
    if not duration > 0 or not f_eq > 0:
        raise ValueError(f"duration and f_eq must be > 0 (got {duration}, {f_eq})")
    return (damage_rate(x, m) / (f_eq * duration)) ** (1.0 / m)


def _bin_edges(winds) -> np.ndarray:
    """Edges of bins centred on the sorted ``winds`` [m/s]: the midpoints, the outer bins as
    wide as their neighbours (not below zero)."""
    v = np.sort(np.asarray(winds, float))
    mid = 0.5 * (v[1:] + v[:-1])
    return np.maximum(np.concatenate([[v[0] - (mid[0] - v[0])], mid,
                                      [v[-1] + (v[-1] - mid[-1])]]), 0.0)


def weibull_bin_probabilities(winds, k: float, scale: float) -> np.ndarray:
    """Probability of each hub wind bin (centred on ``winds`` [m/s], :func:`_bin_edges`) for
    the Weibull distribution P(V) = 1 - exp(-(V / scale)^k), shape ``k`` [-], ``scale``
    [m/s]."""
    if len(np.atleast_1d(winds)) == 1:
        return np.array([1.0])
    return np.diff(1 - np.exp(-(_bin_edges(winds) / scale) ** k))


def rayleigh_bin_probabilities(winds, v_ave: float) -> np.ndarray:
    """:func:`weibull_bin_probabilities` of the IEC's Rayleigh distribution of mean ``v_ave``
    [m/s] (6.3.2.1): P(V) = 1 - exp(-pi (V / (2 V_ave))^2), i.e. k = 2, scale 2 V_ave / sqrt(pi)."""
    return weibull_bin_probabilities(winds, 2.0, 2 * v_ave / np.sqrt(np.pi))


def lifetime_del(rates: pd.DataFrame, v_ave: float, m: float, f_eq: float = 1.0,
                 weibull: tuple[float, float] | None = None) -> float:
    """The lifetime DEL [channel unit] at ``f_eq`` from per-case damage rates: ``rates`` has
    columns wind_m_s and rate (sum S^m per second of the case). The seeds of a wind bin are
    averaged; the bins are weighted by their probability (the time the turbine spends there):
    Rayleigh with mean ``v_ave`` [m/s], or ``weibull`` (k, scale [m/s]) for a site; the DEL
    is that of the lifetime's damage over f_eq x lifetime cycles, so it does not depend on the
    lifetime's length."""
    per_bin = rates.groupby("wind_m_s")["rate"].mean()
    v = per_bin.index.to_numpy(float)
    p = weibull_bin_probabilities(v, *weibull) if weibull else \
        rayleigh_bin_probabilities(v, v_ave)
    return float((np.sum(p * per_bin.to_numpy(float)) / f_eq) ** (1.0 / m))


def extremes_table(stats: pd.DataFrame, safety: dict) -> pd.DataFrame:
    """Extreme loads per DLC and channel from the per-case statistics (columns case, dlc,
    channel, min, max): the characteristic maximum and minimum over the DLC's cases (and the
    case each comes from), the mean of the seed maxima, the partial safety factor of the DLC
    (``safety``: DLC -> factor) and the design values (factor x characteristic)."""
    rows = []
    for (dlc, ch), g in stats.groupby(["dlc", "channel"], sort=True):
        imax, imin = g["max"].idxmax(), g["min"].idxmin()
        f = float(safety.get(dlc, 1.35))
        rows.append({"dlc": dlc, "channel": ch, "unit": g["unit"].iloc[0],
                     "max": float(g["max"].max()), "max_case": g.loc[imax, "case"],
                     "min": float(g["min"].min()), "min_case": g.loc[imin, "case"],
                     "mean_of_maxima": float(g["max"].mean()), "safety_factor": f,
                     "design_max": f * float(g["max"].max()),
                     "design_min": f * float(g["min"].min())})
    return pd.DataFrame(rows)
