"""Speed of the flexible IWT-7.5-164 (no aerodynamics): simulated seconds per wall second for
60 s at 10 rpm (imposed), flexible cms tower, with cms and with 16-element beam blades.

Run: python benchmarks/iwt_speed.py [duration_s]. Not a test: it prints a table (targets from
the issue: >= 20 for cms blades, >= 3 for beam blades, on 2 cores).
"""
import sys
import time

from turbines import load_turbine
from turbines.structure.bodies import BodyOptions
from turbines.structure.drive import Drive
from turbines.structure.hawt import TurbineModel, TurbineOptions

CASES = [("cms blades (8 modes + 3 static)", BodyOptions(model="cms"), 0.02),
         ("beam blades, 16 elements", BodyOptions(model="beam", n_elements=16), 0.02),
         ("beam blades, 32 elements", BodyOptions(model="beam", n_elements=32), 0.02)]


def main(duration=60.0):
    defn = load_turbine("iwt-7.5-164")
    print(f"IWT-7.5-164, 10 rpm imposed, cms tower, gravity, {duration:g} s")
    print(f"{'case':34s} {'h [s]':>6s} {'output':>8s} {'build [s]':>10s} {'run [s]':>8s} "
          f"{'sim s / wall s':>15s}")
    for name, blade, h in CASES:
        for out_dt in (0.05, 0.1, duration):
            t0 = time.perf_counter()
            model = TurbineModel(defn, TurbineOptions(blade=blade,
                                                      rotor=Drive("imposed", 10.0)))
            t1 = time.perf_counter()
            df = model.run(duration, h=h, output_dt=out_dt)
            t2 = time.perf_counter()
            rate = "none" if out_dt == duration else f"{1 / out_dt:g} Hz"
            status = "" if df.attrs["status"] == "completed" else f"  ({df.attrs['status']})"
            print(f"{name:34s} {h:6.3f} {rate:>8s} {t1 - t0:10.1f} {t2 - t1:8.1f} "
                  f"{duration / (t2 - t1):15.1f}{status}")
            if "beam" in name:
                break


if __name__ == "__main__":
    main(float(sys.argv[1]) if len(sys.argv) > 1 else 60.0)
