"""Post-processing of channel DataFrames and batch tables (pure pandas/numpy)."""
from __future__ import annotations

import numpy as np
import pandas as pd

__all__ = ["azimuth_bins", "power_curve", "statistics"]


def azimuth_bins(df: pd.DataFrame, channels, azimuth: str = "rotorAzimuth",
                 bin_deg: float = 5.0) -> pd.DataFrame:
    """Mean of ``channels`` in azimuth bins of width ``bin_deg`` [deg] (column ``azimuth``
    in rad, any range; wrapped to 0..360 deg). Returns ``azimuth_deg`` (bin centres), the
    bin means and ``count``; empty bins are left out."""
    if not 0 < bin_deg <= 360:
        raise ValueError(f"bin_deg must lie in (0, 360] (got {bin_deg})")
    channels = [channels] if isinstance(channels, str) else list(channels)
    missing = [c for c in [azimuth, *channels] if c not in df.columns]
    if missing:
        raise KeyError(f"no channel {missing[0]!r}; channels: {list(df.columns)[:8]}...")
    az = np.mod(np.degrees(df[azimuth].to_numpy(float)), 360.0)
    edges = np.arange(0.0, 360.0 + 1e-9, bin_deg)
    if edges[-1] < 360.0:
        edges = np.append(edges, 360.0)
    idx = np.clip(np.digitize(az, edges) - 1, 0, len(edges) - 2)
    g = df[channels].groupby(idx)
    out = g.mean()
    out.insert(0, "azimuth_deg", 0.5 * (edges[out.index] + edges[out.index + 1]))
    out["count"] = g.size()
    out = out.reset_index(drop=True)
    units = df.attrs.get("units", {})
    out.attrs["units"] = {"azimuth_deg": "deg", "count": "-",
                          **{c: units.get(c, "") for c in channels}}
    return out


def power_curve(table: pd.DataFrame, power: str = "aeroPower_mean",
                wind: str = "wind_m_s", by: str | None = "blade_model") -> pd.DataFrame:
    """Power curve from a batch table of a wind sweep: mean of ``power`` per wind speed (and
    per ``by``, e.g. blade model), completed cases only. ``aeroPower`` exists for both turbine
    kinds; ``rotorPower_mean`` is the VAWT drive power, ``generatorPower_mean`` the HAWT's."""
    t = table[table["status"] == "completed"]
    if power not in t.columns:
        raise KeyError(f"no column {power!r} in the batch table; columns: {list(t.columns)}")
    keys = [wind] + ([by] if by and by in t.columns else [])
    out = t.groupby(keys, dropna=False)[power].mean().reset_index().sort_values(keys)
    out.attrs["units"] = {wind: "m/s", power: "W"}
    return out.reset_index(drop=True)


def statistics(df: pd.DataFrame, window: tuple[float, float] | None = None) -> dict:
    """Mean, std, min, max per numeric channel, with its unit, over the records with time in
    ``window`` = (start, end) [s] (all records when None)."""
    units = df.attrs.get("units", {})
    if window is not None and len(df):
        t = df["time"].to_numpy(float)
        df = df[(t >= window[0] - 1e-9) & (t <= window[1] + 1e-9)]
    out = {}
    for c in df.columns:
        if c == "time" or not pd.api.types.is_numeric_dtype(df[c]):
            continue
        v = df[c].to_numpy(float)
        out[c] = {"mean": float(np.nanmean(v)), "std": float(np.nanstd(v)),
                  "min": float(np.nanmin(v)), "max": float(np.nanmax(v)),
                  "unit": units.get(c, "")}
    return out
