"""The X-Rotor rigid-versus-flexible study behind docs/xrotor.md: D2.6's procedure at 12.5 m/s
and 0.83 rad/s for rigid, cms and beam blades, the `stiff` variant, and cms blades with the
tabulated loads in the undeformed frames. Writes the table (CSV), the torque-versus-azimuth
figure (D2.6 Figure 20) and the torque/speed histories into docs/ (or OUT_DIR).

Run from the repository root: python tools/xrotor_study.py [OUT_DIR]   (about 10 minutes)
"""
import sys
from pathlib import Path

import pandas as pd

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
from loads.plots import speed_torque_plot, torque_azimuth_plot
from loads.procedures import compare_blade_models
from loads.results import write_frame

OUT = Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "docs"


def main():
    say = lambda msg: print(msg, file=sys.stderr, flush=True)  # noqa: E731
    table, results = compare_blade_models(("rigid", "cms", "beam"), (None,), progress=say)
    t2, r2 = compare_blade_models(("cms",), ("stiff",), progress=say)
    t3, r3 = compare_blade_models(("cms",), (None,), progress=say, frame="undeformed")
    t3["model"] = "cms, undeformed frames"
    results.update(r2)
    results["cms, undeformed frames"] = r3["cms"]
    table = pd.concat([table, t2, t3], ignore_index=True)
    table["power_change_pct"] = 100 * (table["power_W"] / table["power_W"].iloc[0] - 1)
    twist = {label: r.free[[c for c in r.free.columns if c.startswith("tipTwist_")
                            and c.endswith(("upper1", "lower1"))]].mean()
             for label, r in results.items()}
    table["tip_twist_upper_deg"] = [57.29578 * twist[m]["tipTwist_upper1"] for m in table["model"]]
    table["tip_twist_lower_deg"] = [57.29578 * twist[m]["tipTwist_lower1"] for m in table["model"]]
    table["imposed_torque_Nm"] = [results[m].imposed_torque_nm for m in table["model"]]
    table.attrs["units"] = {**table.attrs.get("units", {}), "tip_twist_upper_deg": "deg",
                            "tip_twist_lower_deg": "deg", "imposed_torque_Nm": "N m"}
    OUT.mkdir(parents=True, exist_ok=True)
    write_frame(table, OUT / "xrotor_rigid_vs_flexible.csv")
    torque_azimuth_plot({k: (r.torque_vs_azimuth, r.mean_torque_nm) for k, r in results.items()},
                        OUT / "xrotor_torque_vs_azimuth.png",
                        title="X-Rotor (assumed design), 12.5 m/s, 0.83 rad/s")
    speed_torque_plot({k: results[k] for k in ("rigid", "cms")},
                      OUT / "xrotor_torque_speed_history.png")
    with pd.option_context("display.width", 200, "display.max_columns", 30):
        print(table.to_string(index=False))


if __name__ == "__main__":
    main()
