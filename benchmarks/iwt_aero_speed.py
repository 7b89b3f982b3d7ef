"""Speed of the flexible IWT-7.5-164 with live BEM: cms blades, cms tower, Oye dynamic inflow,
11 m/s, 10 rpm, gravity (not a test; the machine's speed varies from run to run).

Rows: blade model, time step, output rate. The first row is the default of this case
(``loads.config.default_time_step``: 0.04 s in attached flow, docs/aero-hawt.md), the second
the former default 0.02 s. Each row is the best of ``--repeats`` runs of the coupled model and
of the same model without aerodynamics ("structure only": Exudyn's step and the model's own
channels), run in interleaved pairs; the ratio (median over the pairs) is the cost of the
coupling and its channels. The last columns are
the mean power and the flap root-moment standard deviation after 20 s, and their change
against the 0.02 s row, to show that the rows compute the same thing.

Run: python benchmarks/iwt_aero_speed.py [--duration 60] [--repeats 3] [--json]
JSON: {"rows": [{"blade", "h", "output_hz", "coupled_sim_per_wall",
"structure_sim_per_wall", "ratio", "mean_power_W", "flap_std_Nm"}], ...}.
"""
import argparse
import json
import time

import numpy as np

from loads.build import build
from loads.config import default_time_step
from loads.hawt import steady_wind
from turbines import load_turbine
from turbines.structure.bodies import BodyOptions


def case(blade, h, out_dt, duration):
    return steady_wind(wind_speed=11.0, rotor_speed_rpm=10.0, blade=BodyOptions(model=blade),
                       duration=duration, output_dt=out_dt, h=h)


def run(blade, h, out_dt, duration, aero=True):
    model, coupling = build(case(blade, h, out_dt, duration))
    t0 = time.perf_counter()
    df = model.run(duration, h=h, on_step=coupling if aero else None, output_dt=out_dt,
                   extra_channels=coupling.channels if aero else None)
    return time.perf_counter() - t0, df


def measure(duration=60.0, repeats=3):
    defn = load_turbine("iwt-7.5-164")
    h_default = default_time_step(case("cms", None, 0.08, duration), "hawt", defn)
    rows_in = [("cms", h_default, 2 * h_default), ("cms", 0.02, 0.1), ("rigid", h_default,
                                                                        2 * h_default)]
    rows, ref = [], None
    for blade, h, out_dt in rows_in:
        # interleaved pairs (structure, then coupled): the machine's speed drifts between
        # runs, a pair sees about the same machine; the ratio is the median of the pairs
        pairs = [(run(blade, h, out_dt, duration, aero=False)[0],
                  run(blade, h, out_dt, duration)) for _ in range(repeats)]
        base = min(p[0] for p in pairs)
        wall, df = min((p[1] for p in pairs), key=lambda r: r[0])
        ratio = float(np.median([p[1][0] / p[0] for p in pairs]))
        d = df[df.time >= min(20.0, duration / 2)]
        row = {"blade": blade, "h": h, "output_hz": 1 / out_dt,
               "coupled_sim_per_wall": duration / wall,
               "structure_sim_per_wall": duration / base, "ratio": ratio,
               "mean_power_W": float(d.aeroPower.mean()),
               "flap_std_Nm": float(d.bladeRootBending_My_1.std()),
               "status": df.attrs["status"]}
        rows.append(row)
        if blade == "cms" and h == 0.02:
            ref = row
    for row in rows:
        if ref is not None and row["blade"] == "cms":
            row["power_change_vs_h0.02"] = row["mean_power_W"] / ref["mean_power_W"] - 1
            row["flap_std_change_vs_h0.02"] = row["flap_std_Nm"] / ref["flap_std_Nm"] - 1
    return {"case": "IWT-7.5-164, 11 m/s, 10 rpm, live BEM (Oye, mid-step loads), gravity, "
                    "cms tower", "duration_s": duration, "repeats": repeats,
            "default_h": h_default, "rows": rows}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=60.0, help="simulated seconds per run")
    ap.add_argument("--repeats", type=int, default=3, help="runs per row (best kept)")
    ap.add_argument("--json", action="store_true", help="print JSON")
    args = ap.parse_args(argv)
    out = measure(args.duration, args.repeats)
    if args.json:
        print(json.dumps(out, indent=1))
        return
    print(f"{out['case']}, {args.duration:g} s, best of {args.repeats}; default step "
          f"{out['default_h']:g} s")
    print(f"{'blades':6s} {'h [s]':>6s} {'output':>8s} {'coupled':>8s} {'structure':>10s} "
          f"{'ratio':>6s}  {'mean power':>10s} {'flap std':>9s}  vs h = 0.02 s")
    for r in out["rows"]:
        change = (f"{100 * r['power_change_vs_h0.02']:+.3f} % / "
                  f"{100 * r['flap_std_change_vs_h0.02']:+.2f} %"
                  if "power_change_vs_h0.02" in r else "")
        print(f"{r['blade']:6s} {r['h']:6.3f} {r['output_hz']:5.1f} Hz "
              f"{r['coupled_sim_per_wall']:8.1f} {r['structure_sim_per_wall']:10.1f} "
              f"{r['ratio']:5.2f}x  {r['mean_power_W'] / 1e6:7.3f} MW "
              f"{r['flap_std_Nm'] / 1e6:6.3f} MN m  {change}  ({r['status']})")
    print("coupled / structure: simulated s per wall s")


if __name__ == "__main__":
    main()
