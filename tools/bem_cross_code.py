"""The steady BEM against welib 4.2.1 on identical simplified IWT-7.5-164 inputs, and the
gap from there to the full model, one term at a time. Writes into docs/ (docs/aero-hawt.md
shows them):

* bem_cross_code.csv / .png: Cp and Ct against tip-speed ratio at pitch -2, 0, 2 deg, this
  package with welib's switches against the peer table (tests/data/welib_iwt_bem);
* bem_gap_terms.csv: at the peer's optimum (TSR 9.4127 on R = 81.70354 m, pitch 0, 8 m/s) the
  full model's Cp and Ct, then each difference between the two set-ups switched to the peer's
  in turn (cumulative), ending on the peer-equivalent run.

Run: python tools/bem_cross_code.py
"""
import dataclasses
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))
from welib_peer import (
    SUMMARY,
    TIP_RADIUS,
    WELIB_OPTIONS,
    peer_polars,
    peer_rotor,
    reference,
    stations,
)

from aero.bem import BEMOptions, RotorGeometry, solve, station_polars
from loads.results import write_frame
from turbines import load_turbine
from turbines.definition.blade_geometry import sections_at_z

DOCS = ROOT / "docs"
WIND = 8.0


def curves():
    ref = reference()
    rotor = peer_rotor()
    rows = []
    for pitch, lam, cp, ct in ref[["pitch_deg", "tsr", "cp", "ct"]].itertuples(index=False):
        r = solve(rotor, WIND, lam * WIND / TIP_RADIUS, np.radians(pitch), options=WELIB_OPTIONS)
        rows.append({"pitch_deg": pitch, "tsr": lam, "cp_welib": cp, "ct_welib": ct,
                     "cp": r.cp, "ct": r.ct, "cp_diff_pct": 100 * (r.cp / cp - 1),
                     "ct_diff_pct": 100 * (r.ct / ct - 1)})
    return pd.DataFrame(rows)


def gap_terms():
    """Cumulative switches from the full IWT-7.5-164 model to the peer's set-up."""
    defn = load_turbine("iwt-7.5-164")
    omega = SUMMARY["lambda_opt"] * WIND / TIP_RADIUS
    st = stations()
    z = (st["r_m"] - SUMMARY["r_hub_m"]).to_numpy()
    blade = defn.blade
    sec = sections_at_z(blade, z)
    geo = blade.geometry
    twist_ours = np.interp(z, geo["z_m"], geo["twist_deg"])
    full = RotorGeometry.from_turbine(defn)
    R_full = full.tip_radius

    def straight(chord, twist, polars, opt_tilt=0.0):
        return RotorGeometry.from_stations(z, chord, twist, polars, 3, 2.0, 2.0, opt_tilt,
                                           defn.layout.hub_height_m, R_full)
    steps = [
        ("full model: 30 strips, prebend, tilt 5 deg, thickness blend of the 72 sets, Buhl, "
         "F in both balances, cm in the torque, R = coned tip radius", full, BEMOptions()),
        ("tilt 0", dataclasses.replace(full, tilt=0.0), BEMOptions()),
        ("the peer's 84 stations (trapezoidal strips)",
         dataclasses.replace(RotorGeometry.from_turbine(defn, arcs=_arcs(blade, z)), tilt=0.0),
         BEMOptions()),
        ("straight blade: prebend removed (quarter chord kept off the pitch axis)",
         _unbent(straight(sec.chord, twist_ours, station_polars(blade, z)), blade, z),
         BEMOptions()),
        ("quarter chord on the pitch axis",
         straight(sec.chord, twist_ours, station_polars(blade, z)), BEMOptions()),
        ("the peer's chord and twist (Bladed stations)",
         straight(st["chord_m"], st["twist_deg"], station_polars(blade, z)), BEMOptions()),
        ("the peer's polars (each Bladed foil's two-set blend)",
         straight(st["chord_m"], st["twist_deg"], peer_polars(st)), BEMOptions()),
        ("welib's Glauert correction above a = 0.3",
         straight(st["chord_m"], st["twist_deg"], peer_polars(st)),
         BEMOptions(high_induction="glauert03")),
        ("no loss factor in the tangential balance",
         straight(st["chord_m"], st["twist_deg"], peer_polars(st)),
         BEMOptions(high_induction="glauert03", tangential_loss=False)),
        ("pitching moments not in the torque",
         straight(st["chord_m"], st["twist_deg"], peer_polars(st)), WELIB_OPTIONS),
    ]
    rows = []
    for label, rotor, opt in steps:
        r = solve(rotor, WIND, omega, 0.0, options=opt)
        rows.append({"step": label, "cp": r.cp, "ct": r.ct, "tip_radius_m": rotor.tip_radius})
    # Cp, Ct on the peer's R (same power and thrust, area pi R^2)
    scale = (R_full / TIP_RADIUS) ** 2
    last = rows[-1]
    rows.append({"step": "normalised by the peer's R = 81.70354 m (pi R^2)",
                 "cp": last["cp"] * scale, "ct": last["ct"] * scale, "tip_radius_m": TIP_RADIUS})
    rows.append({"step": "welib 4.2.1 (peer table)", "cp": SUMMARY["cp_max"],
                 "ct": SUMMARY["ct_at_lambda_opt"], "tip_radius_m": TIP_RADIUS})
    df = pd.DataFrame(rows)
    df["dcp_pct_of_full"] = 100 * df["cp"].diff() / df["cp"].iloc[0]
    df["dct_pct_of_full"] = 100 * df["ct"].diff() / df["ct"].iloc[0]
    return df


def _unbent(rotor, blade, z):
    """``rotor`` (straight, quarter chord on the pitch axis) with each quarter chord moved to
    where the definition puts it, (x_pa - 0.25) chords ahead of the pitch axis along x_c2."""
    g = blade.geometry
    ahead = (np.interp(z, g["z_m"], g["x_pa"]) - 0.25) * rotor.chord
    return dataclasses.replace(rotor, points=rotor.points + ahead[:, None] * rotor.frames[:, :, 0])


def _arcs(blade, z):
    from turbines.definition.blade_geometry import _arc_of_z
    zt, at = _arc_of_z(blade)
    return np.interp(z, zt, at)


def main():
    cur = curves()
    write_frame(cur, DOCS / "bem_cross_code.csv")
    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    for pitch, g in cur.groupby("pitch_deg"):
        ax[0].plot(g["tsr"], g["cp_welib"], "k:", lw=1)
        ax[0].plot(g["tsr"], g["cp"], label=f"pitch {pitch:g} deg")
        ax[1].plot(g["tsr"], g["cp_diff_pct"], label=f"pitch {pitch:g} deg")
    ax[0].set(xlabel="tip-speed ratio [-]", ylabel="Cp [-]",
              title="flexrotor (lines), welib (dots)")
    ax[1].axhspan(-0.5, 0.5, color="0.9")
    ax[1].set(xlabel="tip-speed ratio [-]", ylabel="Cp difference [%]", ylim=(-1, 1))
    ax[0].legend()
    fig.tight_layout()
    fig.savefig(DOCS / "bem_cross_code.png", dpi=110)
    gap = gap_terms()
    write_frame(gap, DOCS / "bem_gap_terms.csv")
    print(cur.groupby("pitch_deg")[["cp_diff_pct", "ct_diff_pct"]].agg(["min", "max"]))
    print(gap.to_string(float_format=lambda v: f"{v:.5f}"))


if __name__ == "__main__":
    main()
