"""Post-processing of a results folder (``flexrotor run`` or ``flexrotor batch`` output):
per case and channel the statistics and damage-equivalent loads over each case's statistics
window, the lifetime DELs of the fatigue load cases and the extreme-load table
(:mod:`loads.fatigue`). ``flexrotor post RESULTS_DIR --del --extremes [--json]``.
"""
from __future__ import annotations

import io
import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from turbines.errors import DefinitionError

from .fatigue import (
    damage_equivalent_load,
    damage_rate,
    extremes_table,
    lifetime_del,
    wohler_exponent,
)
from .iec import DLC_SAFETY, DLCS
from .openfast_names import mapping
from .results import atomic_write_bytes
from .runner import CHANNELS_FILE, SUMMARY_FILE, read_channels
from .turbulence import iec_class

#: the load cases whose damage the lifetime sums (IEC 61400-1 Table 2, analysis type F)
FATIGUE_DLCS = tuple(k for k, d in DLCS.items() if d.analysis == "F")


@dataclass
class PostResult:
    """``statistics``: one row per case and channel (case, dlc, wind_m_s, channel, unit,
    mean, std, min, max, del, wohler_m, duration_s); ``lifetime``: per load channel the
    lifetime DEL of the fatigue cases; ``extremes``: :func:`loads.fatigue.extremes_table`;
    ``skipped``: cases left out (not completed) and why."""

    statistics: pd.DataFrame
    lifetime: pd.DataFrame
    extremes: pd.DataFrame
    skipped: dict = field(default_factory=dict)

    def as_json(self) -> dict:
        cases = {}
        for r in self.statistics.itertuples(index=False):
            entry = {"mean": r.mean, "std": r.std, "min": r.min, "max": r.max}
            if not np.isnan(r.del_):
                entry["del"] = r.del_
            cases.setdefault(r.case, {})[r.channel] = entry
        return {"cases": cases,
                "lifetime_del": {r.channel: r.lifetime_del for r in
                                 self.lifetime.itertuples(index=False)},
                "extremes": self.extremes.to_dict("records"), "skipped": self.skipped}


def case_folders(results) -> list[Path]:
    """The case folders under ``results`` (itself, or its sub-folders, with a summary)."""
    root = Path(results)
    if not root.is_dir():
        raise DefinitionError("results folder not found", str(root))
    if (root / SUMMARY_FILE).is_file():
        return [root]
    found = sorted(p.parent for p in root.glob(f"*/{SUMMARY_FILE}"))
    if not found:
        raise DefinitionError(f"no case results ({SUMMARY_FILE} with {CHANNELS_FILE}) in "
                              "the folder or its sub-folders", str(root))
    return found


def post_results(results, f_eq: float = 1.0, wohler: dict | None = None,
                 channels=None, openfast_names: bool = False,
                 weibull: tuple[float, float] | None = None) -> PostResult:
    """Statistics, DELs at ``f_eq`` [Hz] (Woehler exponents :data:`loads.fatigue.WOHLER`,
    ``wohler`` overrides by name or pattern), lifetime DELs and extremes of every completed
    case under ``results``; ``channels`` limits the channels; ``openfast_names`` reports them
    by their OpenFAST names and units; ``weibull`` (k, scale [m/s]) weights the lifetime
    with a site's distribution instead of the class's Rayleigh."""
    if not f_eq > 0:
        raise DefinitionError("must be > 0", None, "--feq", f_eq)
    rows, skipped = [], {}
    for folder in case_folders(results):
        try:
            summary = json.loads((folder / SUMMARY_FILE).read_text())
        except (OSError, ValueError) as exc:
            skipped[folder.name] = f"unreadable {SUMMARY_FILE}: {exc}"
            continue
        case = summary.get("case") or {}
        name = str(case.get("name", folder.name))
        if summary.get("status") != "completed":
            skipped[name] = f"status {summary.get('status')!r}"
            continue
        df = read_channels(folder / CHANNELS_FILE)
        units = df.attrs.get("units", {})
        win = summary.get("statistics_window") or {}
        t = df["time"].to_numpy(float)
        sel = (t >= win.get("start_s", t[0]) - 1e-9) & (t <= win.get("end_s", t[-1]) + 1e-9)
        d = df.loc[sel]
        T = float(d["time"].iloc[-1] - d["time"].iloc[0]) if len(d) > 1 else 0.0
        names = mapping(df.columns) if openfast_names else {}
        wind = case.get("wind") or {}
        for ch in df.columns:
            if ch == "time" or (channels and ch not in channels) or \
                    not np.issubdtype(df[ch].dtype, np.number):
                continue
            if openfast_names and ch not in names:
                continue
            x = d[ch].to_numpy(float)
            m = wohler_exponent(ch, wohler)
            label, f, unit = names.get(ch, (ch, 1.0, units.get(ch, "")))
            x = x * f
            dl = damage_equivalent_load(x, m, T, f_eq) if m is not None and T > 0 else np.nan
            rate = damage_rate(x, m) / T if m is not None and T > 0 else np.nan
            rows.append({"case": name, "dlc": case.get("dlc"),
                         "wind_m_s": wind.get("speed_m_s"),
                         "turbulence_class": wind.get("turbulence_class"),
                         "channel": label, "unit": unit, "mean": float(x.mean()),
                         "std": float(x.std()), "min": float(x.min()), "max": float(x.max()),
                         "del_": dl, "rate": rate, "wohler_m": m, "duration_s": T})
    stats = pd.DataFrame(rows)
    if stats.empty:
        raise DefinitionError("no completed case to post-process", str(results))
    return PostResult(stats, _lifetime(stats, f_eq, weibull), _extremes(stats), skipped)


def _lifetime(stats: pd.DataFrame, f_eq: float, weibull=None) -> pd.DataFrame:
    """Lifetime DELs from the fatigue DLCs (1.2 for the operating bins; 6.4 for the bins above
    the highest operating one); the Rayleigh mean is 0.2 V_ref of the cases' class."""
    fat = stats[stats["dlc"].isin(FATIGUE_DLCS) & stats["wohler_m"].notna()]
    if fat.empty:
        return pd.DataFrame(columns=["channel", "unit", "lifetime_del", "wohler_m", "cases"])
    top = fat.loc[fat["dlc"] == "1.2", "wind_m_s"].max()
    if pd.notna(top):
        fat = fat[(fat["dlc"] == "1.2") | (fat["wind_m_s"] > top)]
    v_ave = 0.2 * iec_class(fat["turbulence_class"].dropna().iloc[0] if
                            fat["turbulence_class"].notna().any() else "IB")[0]
    out = []
    for ch, g in fat.groupby("channel"):
        m = float(g["wohler_m"].iloc[0])
        out.append({"channel": ch, "unit": g["unit"].iloc[0], "wohler_m": m,
                    "lifetime_del": lifetime_del(g,
                                                 v_ave, m, f_eq),
                    "cases": int(len(g))})
    return pd.DataFrame(out)


def _extremes(stats: pd.DataFrame) -> pd.DataFrame:
    s = stats[stats["wohler_m"].notna()].copy()
    s["dlc"] = s["dlc"].fillna("none")
    return extremes_table(s, DLC_SAFETY)


def write_post(result: PostResult, folder) -> list[Path]:
    """``post/statistics.parquet``, ``post/lifetime_del.csv`` and ``post/extremes.csv`` under
    ``folder``, each written atomically."""
    out = Path(folder) / "post"
    buf = io.BytesIO()
    st = result.statistics.drop(columns=["rate"]).rename(columns={"del_": "del"})
    st.astype({c: "string" for c in ("case", "dlc", "channel", "unit", "turbulence_class")}
              ).to_parquet(buf, index=False)
    files = {out / "statistics.parquet": buf.getvalue(),
             out / "lifetime_del.csv": result.lifetime.to_csv(index=False).encode(),
             out / "extremes.csv": result.extremes.to_csv(index=False).encode()}
    for path, data in files.items():
        atomic_write_bytes(path, data)
    return list(files)
