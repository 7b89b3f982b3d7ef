"""Time-step convergence of a controlled turbulent DLC 1.2 case: the case of
`benchmarks/dlc_speed.py` (IWT-7.5-164, cms blades and tower, baseline controller, Mann class
IB, seed 1001) run at several steps; per hub wind the mean power, the standard deviations of
rotor speed, tower-base and flap moments, and the flap, edge (m = 10) and tower-base (m = 4)
DELs at 1 Hz over the run after ``--from`` seconds, as differences against the finest step.
docs/load-cases.md (time step of controlled cases) quotes it.

Run: python benchmarks/dlc_time_step.py [--duration 150] [--winds 8,18]
[--steps 0.01,0.02,0.04] [--json]. Not a test (about 3 minutes per wind on 2 cores).
"""
import argparse
import json
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np
from dlc_speed import case

from loads.build import build
from loads.fatigue import damage_equivalent_load
from turbines import load_turbine

#: column -> (channel, statistic, Woehler exponent for a DEL)
COLUMNS = {
    "mean power": ("electricalPower", "mean", None),
    "rotor-speed std": ("rotorSpeed", "std", None),
    "tower-base My std": ("towerBottom_bendingMoment_My", "std", None),
    "flap My std": ("bladeRootBending_My_1", "std", None),
    "flap DEL": ("bladeRootBending_My_1", "del", 10.0),
    "edge DEL": ("bladeRootBending_Mx_1", "del", 10.0),
    "tower-base DEL": ("towerBottom_bendingMoment_My", "del", 4.0),
}


def measure(wind: float, h: float, duration: float, start: float, defn) -> dict:
    cfg = case(wind, duration)
    model, loop = build(cfg, defn)
    t0 = time.perf_counter()
    df = model.run(duration, h=h, on_step=loop, extra_channels=loop.channels,
                   output_dt=cfg.outputs.dt_s)
    wall = time.perf_counter() - t0
    x = df[df["time"] >= start]
    T = float(x["time"].iloc[-1] - x["time"].iloc[0])
    out = {"wind_m_s": wind, "h": h, "status": df.attrs["status"],
           "sim_per_wall": duration / wall}
    for col, (ch, stat, m) in COLUMNS.items():
        v = x[ch].to_numpy(float)
        out[col] = (float(v.mean()) if stat == "mean" else float(v.std()) if stat == "std"
                    else damage_equivalent_load(v, m, T))
    return out


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--duration", type=float, default=150.0)
    p.add_argument("--from", dest="start", type=float, default=30.0,
                   help="start of the statistics [s] (the transient before is left out)")
    p.add_argument("--winds", default="8,18")
    p.add_argument("--steps", default="0.01,0.02,0.04")
    p.add_argument("--json", action="store_true")
    a = p.parse_args()
    try:
        steps = sorted(float(h) for h in a.steps.split(","))
        winds = [float(w) for w in a.winds.split(",")]
    except ValueError as exc:
        p.error(f"--steps and --winds take comma-separated numbers ({exc})")
    if not all(h > 0 for h in steps) or not all(w > 0 for w in winds):
        p.error(f"--steps and --winds must be > 0 (got {a.steps!r}, {a.winds!r})")
    if not 0 <= a.start < a.duration:
        p.error(f"--from must lie in [0, --duration) (got {a.start:g}, {a.duration:g})")
    defn = load_turbine("iwt-7.5-164")
    rows = [measure(w, h, a.duration, a.start, defn) for w in winds for h in steps]
    if a.json:
        print(json.dumps({"rows": rows}, indent=2))
        return
    print(f"{'wind':>5} {'h':>5} {'sim/wall':>8} " + " ".join(f"{c:>17}" for c in COLUMNS))
    for r in rows:
        ref = next(q for q in rows if q["wind_m_s"] == r["wind_m_s"] and q["h"] == steps[0])
        if r["status"] != "completed" or ref["status"] != "completed":
            # a run that stopped early has no statistics to compare
            print(f"{r['wind_m_s']:5.1f} {r['h']:5.3f} run: {r['status']}; "
                  f"reference: {ref['status']}")
            continue
        diffs = [100 * (r[c] / ref[c] - 1) if ref[c] else np.nan for c in COLUMNS]
        print(f"{r['wind_m_s']:5.1f} {r['h']:5.3f} {r['sim_per_wall']:8.2f} "
              + " ".join(f"{d:+16.2f}%" for d in diffs))


if __name__ == "__main__":
    main()
