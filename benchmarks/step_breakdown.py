"""Where a coupled time step goes (not a test): the flexible IWT-7.5-164 (cms blades and tower,
live BEM with Oye inflow, gravity, 11 m/s, 10 rpm), each part of the Python side timed inside
a run: blade states (moved half a step ahead), the BEM loads, their application, the rest of
the coupling's update, and the model's and the coupling's channel records. Exudyn's share is
the wall time minus the timed parts. A short warm-up run first (the compiled kernels load).

Run: python benchmarks/step_breakdown.py [--h 0.04] [--duration 10] [--kernel auto|numpy]
[--json]
"""
import argparse
import json
import time
from collections import Counter, defaultdict

from loads.build import build
from loads.hawt import steady_wind


def measure(h=0.04, duration=10.0, kernel="auto"):
    out_dt = 2 * h
    case = steady_wind(wind_speed=11.0, rotor_speed_rpm=10.0, duration=duration,
                       output_dt=out_dt, h=h)
    warm, wc = build(case)
    warm.run(0.2, h=h, on_step=wc, output_dt=out_dt, extra_channels=wc.channels)
    model, coupling = build(case)
    if kernel == "numpy":
        coupling.aero.kernel = "numpy"
        if model._batch is not None:
            model._batch.use_kernel = False
    spent, calls = defaultdict(float), Counter()

    def timed(obj, name, key):
        f = getattr(obj, name)

        def wrapper(*a, **k):
            t0 = time.perf_counter()
            r = f(*a, **k)
            spent[key] += time.perf_counter() - t0
            calls[key] += 1
            return r
        setattr(obj, name, wrapper)
    for obj, name, key in ((model, "blade_state_arrays", "blade states"),
                           (coupling.aero, "loads", "BEM loads"),
                           (model, "apply_blade_loads", "load application"),
                           (coupling, "update", "coupling update (all)"),
                           (model, "channels", "model channels"),
                           (coupling, "channels", "coupling channels")):
        timed(obj, name, key)
    t0 = time.perf_counter()
    model.run(duration, h=h, on_step=coupling, output_dt=out_dt,
              extra_channels=coupling.channels)
    wall = time.perf_counter() - t0
    steps = round(duration / h)
    python = spent["coupling update (all)"] + spent["model channels"] + \
        spent["coupling channels"]
    parts = {k: {"total_s": spent[k], "calls": calls[k],
                 "ms_per_call": 1e3 * spent[k] / max(calls[k], 1)} for k in spent}
    return {"h": h, "duration_s": duration, "kernel": kernel, "steps": steps,
            "wall_s": wall, "sim_per_wall": duration / wall,
            "exudyn_ms_per_step": 1e3 * (wall - python) / steps, "parts": parts}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--h", type=float, default=0.04)
    ap.add_argument("--duration", type=float, default=10.0)
    ap.add_argument("--kernel", choices=["auto", "numpy"], default="auto",
                    help="compiled kernels where installed, or the numpy code")
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args(argv)
    out = measure(a.h, a.duration, a.kernel)
    if a.json:
        print(json.dumps(out, indent=1))
        return
    print(f"IWT-7.5-164 cms, live BEM, h = {a.h:g} s, {a.duration:g} s, kernels {a.kernel}: "
          f"{out['sim_per_wall']:.1f} sim s / wall s; Exudyn {out['exudyn_ms_per_step']:.2f} "
          "ms per step")
    for k, p in out["parts"].items():
        print(f"  {k:24s} {p['ms_per_call']:7.3f} ms per call ({p['calls']} calls)")


if __name__ == "__main__":
    main()
