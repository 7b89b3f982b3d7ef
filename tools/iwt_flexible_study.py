"""The IWT-7.5-164 rigid-versus-flexible numbers of docs/aero-hawt.md: live BEM at fixed speed
and pitch on the report's operating points, rigid against cms (and beam) blades.

Table 1: 11 m/s, 10 rpm, pitch 0.96 deg, rigid tower, no gravity, quasi-steady inflow, 16 s,
mean after 12 s. Table 2: flexible cms tower and gravity, Oye inflow, 60 s, mean of the last
three revolutions, at 8 / 11 / 15 m/s.

Run from the repository root: python tools/iwt_flexible_study.py   (about a minute)
"""
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
import numpy as np

from loads.build import build, simulate
from loads.hawt import steady_wind
from turbines.structure.bodies import BodyOptions

POINTS = [(8.0, 8.55, 0.96), (11.0, 10.0, 0.96), (15.0, 10.0, 10.37)]


def mean_last(df, col, start):
    return df.loc[df["time"] >= start - 1e-9, col].mean()


TWIST_ARCS = (41.3, 57.3, 73.3, 78.6)        # load-station arcs [m] for the twist columns
TABLE1 = (("rigid", BodyOptions(model="rigid")),
          ("beam", BodyOptions(model="beam")),
          ("cms", BodyOptions(model="cms")),
          ("cms, torsion about the elastic centre", BodyOptions(model="cms", shear_centre=False)))


def station_twist(states, rigid_states, arcs, want):
    """Elastic twist [deg] of blade 1's stations (about their span axis, nose-up positive)
    against the rigid blade at the same azimuth."""
    R, R0 = states.rotation[0], rigid_states.rotation[0]
    rel = np.einsum("nji,njk->nik", R0, R)
    twist = np.degrees(np.arctan2(rel[:, 1, 0], rel[:, 0, 0]))
    return [float(twist[np.argmin(abs(arcs - a))]) for a in want]


def main():
    print("Table 1: 11 m/s, 10 rpm, pitch 0.96 deg, rigid tower, no gravity, quasi-steady, "
          "mean after 12 s; station twist [deg] at", TWIST_ARCS, "m")
    ref = rigid_states = None
    for name, opts in TABLE1:
        case = steady_wind(wind_speed=11.0, pitch_deg=0.96, blade=opts, tower=None,
                              gravity=False, inflow="quasi-steady", duration=16.0, output_dt=0.1,
                              h=0.02)
        model, coupling = build(case)
        df = model.run(case.duration_s, h=case.time_step_s, on_step=coupling,
                       output_dt=case.outputs.dt_s,
                       extra_channels=coupling.channels)
        states = model.blade_state_arrays()
        rigid_states = rigid_states or states
        arcs = np.asarray(model.load_stations.arc)
        twist = station_twist(states, rigid_states, arcs, TWIST_ARCS)
        p, t = mean_last(df, "aeroPower", 12.0), mean_last(df, "rotorThrust", 12.0)
        tip = mean_last(df, "tipDeflection_y_1", 12.0)
        ref = ref or (p, t)
        print(f"  {name:38s} {p / 1e6:.3f} MW ({100 * (p / ref[0] - 1):+.2f} %)  "
              f"{t / 1e3:.1f} kN ({100 * (t / ref[1] - 1):+.2f} %)  tip flap {tip:.2f} m  "
              f"twist {' '.join(f'{x:+.2f}' for x in twist)}  ({df.attrs['status']})")
    print("Table 2: cms tower, gravity, Oye, 60 s, mean of the last three revolutions")
    for wind, rpm, pitch in POINTS:
        start = 60.0 - 3 * 60.0 / rpm
        row = {}
        for model in ("rigid", "cms"):
            df = simulate(steady_wind(wind_speed=wind, rotor_speed_rpm=rpm,
                                                pitch_deg=pitch, blade=BodyOptions(model=model),
                                                duration=60.0, output_dt=0.1))
            row[model] = (mean_last(df, "aeroPower", start), mean_last(df, "rotorThrust", start),
                          mean_last(df, "tipDeflection_y_1", start))
        (pr, tr, _), (pc, tc, tip) = row["rigid"], row["cms"]
        print(f"  {wind:4.1f} m/s: rigid {pr / 1e6:.3f} MW {tr / 1e3:.1f} kN; cms power "
              f"{100 * (pc / pr - 1):+.2f} %, thrust {100 * (tc / tr - 1):+.2f} %, tip flap "
              f"{tip:.2f} m")


if __name__ == "__main__":
    main()
