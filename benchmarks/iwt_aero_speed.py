"""Speed of the flexible IWT-7.5-164 with live BEM: cms blades, cms tower, Oye dynamic inflow,
11 m/s, 10 rpm, gravity, 60 s (target from the issue: >= 15 simulated s per wall s on 2 cores).

Rows: blade model, time step, output rate; the aerodynamic loads are evaluated at mid-step
(``AeroCoupling(midstep=True)``, the default), which makes h = 0.04 s as accurate as
h = 0.02 s was with step-start loads (tests/test_coupling.py). Each row is the best of
``repeats`` runs (the machine's speed varies from run to run); the last columns are the mean
power and the flap root-moment standard deviation after 20 s, to show the rows compute the same
thing. The "structure only" row runs the same model without aerodynamics: the ratio to it is
the cost of the coupling and the channels.

Run: python benchmarks/iwt_aero_speed.py [duration_s] [repeats]. Prints a table; not a test.
"""
import sys
import time

from loads.build import build
from loads.hawt import steady_wind
from turbines.structure.bodies import BodyOptions

# output intervals are whole multiples of the step (uniform output times): at h = 0.04 s the
# nearest to 10 and 20 Hz are 12.5 and 25 Hz
CASES = [("cms (8 modes + 3 static)", "cms", 0.04, 0.08),
         ("cms (8 modes + 3 static)", "cms", 0.04, 0.04),
         ("cms (8 modes + 3 static)", "cms", 0.02, 0.1),
         ("rigid", "rigid", 0.04, 0.08)]


def run(blade, h, out_dt, duration, aero=True):
    case = steady_wind(wind_speed=11.0, rotor_speed_rpm=10.0, blade=BodyOptions(model=blade),
                       duration=duration, output_dt=out_dt, h=h)
    model, coupling = build(case)
    t0 = time.perf_counter()
    df = model.run(duration, h=h, on_step=coupling if aero else None, output_dt=out_dt,
                   extra_channels=coupling.channels if aero else None)
    return time.perf_counter() - t0, df


def main(duration=60.0, repeats=3):
    print(f"IWT-7.5-164, 11 m/s, 10 rpm, live BEM (Oye, mid-step loads), gravity, cms tower, "
          f"{duration:g} s, best of {repeats}")
    print(f"{'blades':26s} {'h [s]':>6s} {'output':>7s} {'run [s]':>8s} {'sim s / wall s':>15s} "
          f"{'vs structure only':>18s}  mean power  flap std")
    base = {}
    for name, blade, h, out_dt in CASES:
        key = (blade, h, out_dt)
        if key not in base:
            base[key] = min(run(blade, h, out_dt, duration, aero=False)[0]
                            for _ in range(repeats))
        wall, df = min((run(blade, h, out_dt, duration) for _ in range(repeats)),
                       key=lambda r: r[0])
        d = df[df.time >= min(20.0, duration / 2)]
        print(f"{name:26s} {h:6.3f} {1 / out_dt:4g} Hz {wall:8.1f} {duration / wall:15.1f} "
              f"{wall / base[key]:17.2f}x  {d.aeroPower.mean() / 1e6:.3f} MW "
              f"{d.bladeRootBending_My_1.std() / 1e6:.3f} MN m ({df.attrs['status']})")
    for (blade, h, out_dt), wall in base.items():
        print(f"structure only: {blade} h = {h} s, {1 / out_dt:g} Hz: "
              f"{duration / wall:.1f} sim s / wall s")


if __name__ == "__main__":
    main(float(sys.argv[1]) if len(sys.argv) > 1 else 60.0,
         int(sys.argv[2]) if len(sys.argv) > 2 else 3)
