"""Speed of a turbulent DLC 1.2 case: IWT-7.5-164, cms blades and flexible tower, the baseline
controller, Mann turbulence (class IB), one Exudyn thread (one case per core, as a batch runs
them). The issue's target: 600 s at 10 or more simulated seconds per wall second on one core.

For each hub wind (default 8 m/s, below rated: h = 0.04 s; 18 m/s, above: h = 0.02 s, the
default steps) it times, in one process: the turbulence generation, the coupled run (BEM,
controller, full-field wind at every station) and the same model without aerodynamics and
controller (structure only, the same step and output), and reports simulated seconds per
wall second and their ratio, plus the Python time per step of the wind interpolation and
where the coupled run's time went (the hook per step, one record, Exudyn per step). The
channels are recorded at the interval of the cases `flexrotor dlc` writes (0.08 s, 12.5 Hz).

Run: python benchmarks/dlc_speed.py [--duration 600] [--winds 8,18] [--json]. Not a test.
"""
import argparse
import json
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np

from loads.build import build, turbulent_field
from loads.config import RunConfig, default_time_step
from loads.iec import OUTPUT_DT_S
from turbines import load_turbine


def case(wind: float, duration: float, aero: bool = True) -> RunConfig:
    return RunConfig.from_dict({
        "name": f"dlc12_wsp{wind:g}", "dlc": "1.2", "seed": 1001,
        "turbine": {"name": "iwt-7.5-164"},
        "structure": {"blade": {"model": "cms"}, "tower": {"model": "cms"}, "threads": 1},
        "drive": {"mode": "free", "controller": "baseline"} if aero else
        {"mode": "imposed"},
        "wind": {"kind": "turbulent", "speed_m_s": wind, "shear_exponent": 0.2},
        "aero": {"model": "bem" if aero else "none"}, "duration_s": duration,
        # the output interval of the cases `flexrotor dlc` writes (12.5 Hz)
        "outputs": {"dt_s": OUTPUT_DT_S}})


def _timed(fn, spent: dict, key: str):
    """``fn`` with its wall time added to ``spent[key]``."""
    def timed(*args, **kwargs):
        t0 = time.perf_counter()
        try:
            return fn(*args, **kwargs)
        finally:
            spent[key] += time.perf_counter() - t0
    return timed


def run(wind: float, duration: float) -> dict:
    defn = load_turbine("iwt-7.5-164")
    cfg = case(wind, duration)
    h = default_time_step(cfg, "hawt", defn)
    t0 = time.perf_counter()
    field = turbulent_field(cfg, defn.layout.hub_height_m, defn.rotor_diameter_m)
    gen = time.perf_counter() - t0
    # the coupled case (build generates its own field again, before the clock starts)
    model, loop = build(cfg, defn)
    spent = {"on_step": 0.0, "record": 0.0}
    model._record = _timed(model._record, spent, "record")
    t0 = time.perf_counter()
    df = model.run(duration, h=h, on_step=_timed(loop, spent, "on_step"),
                   extra_channels=loop.channels, output_dt=cfg.outputs.dt_s)
    coupled = time.perf_counter() - t0
    records = len(df)
    steps = duration / h
    wind_field = loop.coupling.wind
    pos = model.blade_state_arrays().position
    t1 = time.perf_counter()
    for k in range(200):
        wind_field.velocity(pos, 10.0 + 0.01 * k)
    wind_ms = (time.perf_counter() - t1) / 200 * 1e3
    # structure only: the same model, step and output, imposed speed, no loads
    s_cfg = cfg.replace(drive=cfg.drive.replace(controller=None, mode="imposed"),
                        aero=cfg.aero.replace(model="none"))
    s_model, _ = build(s_cfg, defn)
    t0 = time.perf_counter()
    s_model.run(duration, h=h, output_dt=cfg.outputs.dt_s)
    structure = time.perf_counter() - t0
    return {"wind_m_s": wind, "h": h, "duration_s": duration,
            "generation_s": gen, "coupled_sim_per_wall": duration / (coupled + gen),
            "coupled_sim_per_wall_without_generation": duration / coupled,
            "structure_sim_per_wall": duration / structure,
            "ratio": (coupled + gen) / structure, "steps": int(steps),
            "wind_interpolation_ms_per_step": wind_ms,
            # where the coupled run's wall time went: the aerodynamics and controller hook
            # per step, one record of all channels, and the rest (Exudyn's step) per step
            "on_step_ms_per_step": spent["on_step"] / steps * 1e3,
            "record_ms": spent["record"] / records * 1e3,
            "exudyn_ms_per_step": (coupled - sum(spent.values())) / steps * 1e3,
            "status": df.attrs["status"], "field_points": int(np.prod(field.velocity.shape[:3]))}


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--duration", type=float, default=600.0)
    p.add_argument("--winds", default="8,18")
    p.add_argument("--json", action="store_true")
    a = p.parse_args()
    try:
        winds = [float(w) for w in a.winds.split(",")]
    except ValueError as exc:
        p.error(f"--winds takes comma-separated numbers ({exc})")
    if not (a.duration > 0 and all(w > 0 for w in winds)):
        p.error(f"--duration and --winds must be > 0 (got {a.duration:g}, {a.winds!r})")
    rows = [run(w, a.duration) for w in winds]
    if a.json:
        print(json.dumps({"rows": rows}, indent=2))
        return
    print(f"{'wind':>5} {'h':>5} {'gen s':>6} {'coupled':>8} {'w/o gen':>8} {'structure':>9} "
          f"{'ratio':>6} {'wind ms':>8} {'hook ms':>8} {'record ms':>9} {'Exudyn ms':>9}")
    for r in rows:
        if r["status"] != "completed":        # the speeds of a run that stopped early mislead
            print(f"{r['wind_m_s']:5.1f} {r['h']:5.2f} the coupled run {r['status']}")
            continue
        no_gen = r["coupled_sim_per_wall_without_generation"]
        print(f"{r['wind_m_s']:5.1f} {r['h']:5.2f} {r['generation_s']:6.1f} "
              f"{r['coupled_sim_per_wall']:8.2f} {no_gen:8.2f} "
              f"{r['structure_sim_per_wall']:9.2f} {r['ratio']:6.2f} "
              f"{r['wind_interpolation_ms_per_step']:8.3f} {r['on_step_ms_per_step']:8.3f} "
              f"{r['record_ms']:9.3f} {r['exudyn_ms_per_step']:9.3f}")


if __name__ == "__main__":
    main()
