"""SNL 17 m: power coefficient from the double-multiple streamtube model, quasi-steady and with
the unsteady section models (aero.unsteady), over tip-speed ratio. Writes
docs/snl17_unsteady.csv and docs/snl17_unsteady.png (docs/aero-vawt.md).

Run: python tools/snl17_unsteady.py
"""
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from aero.vawt import dms, dms_unsteady, rotors_from_definition
from loads.results import write_frame
from turbines import load_turbine

DOCS = Path(__file__).resolve().parents[1] / "docs"


def main():
    d = load_turbine("snl-17m")
    rotors = rotors_from_definition(d, 30)
    om = d.rotor_speed_rpm * np.pi / 30
    area = sum(r.swept_area for r in rotors)
    rows = []
    for tsr in np.arange(1.5, 8.01, 0.5):
        V = om * d.max_radius_m / tsr
        q = 0.5 * d.air_density_kg_m3 * area * V**3
        row = {"tsr": tsr, "wind_speed_m_s": V,
               "cp_quasi_steady": sum(dms(r, V, om).power for r in rotors) / q}
        for model in ("attached", "dynamic-stall"):
            row[f"cp_{model.replace('-', '_')}"] = sum(
                dms_unsteady(r, V, om, model)["power"] for r in rotors) / q
        rows.append(row)
        print({k: round(v, 4) for k, v in row.items()}, flush=True)
    df = pd.DataFrame(rows)
    df.attrs["units"] = {"tsr": "-", "wind_speed_m_s": "m/s", "cp_quasi_steady": "-",
                         "cp_attached": "-", "cp_dynamic_stall": "-"}
    write_frame(df, DOCS / "snl17_unsteady.csv")
    fig, ax = plt.subplots(figsize=(6, 4))
    for col, label in (("cp_quasi_steady", "quasi-steady"), ("cp_attached", "attached"),
                       ("cp_dynamic_stall", "dynamic stall")):
        ax.plot(df["tsr"], df[col], marker="o", ms=3, label=label)
    ax.set_xlabel("tip-speed ratio [-]")
    ax.set_ylabel("power coefficient [-]")
    ax.set_title(f"SNL 17 m, DMS, {d.rotor_speed_rpm:g} rpm")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(DOCS / "snl17_unsteady.png", dpi=120)


if __name__ == "__main__":
    main()
