"""Speed of the flexible X-Rotor with tabulated loads (target from the issue: >= 30 simulated
s per wall s for cms blades on 2 cores), and what the time step costs in accuracy.

Part 1 times 60 s of the imposed-rotation phase at 0.83 rad/s, 12.5 m/s, gravity, loads from
the streamtube tables in the deformed frames, channels every 0.1 s, for each blade model and
time step (best of ``repeats`` runs; throughput on a shared machine drifts 20-30 %).
Part 2 (``--accuracy``) runs the whole D2.6 procedure with cms blades at h = 0.04, 0.02 and
0.01 s and prints the extracted torque against the finest step.

Run: python benchmarks/xrotor_speed.py [--accuracy] [--repeats N] [--models cms,rigid]
[--json]. Prints tables (JSON: {"rows": [{"blade", "h", "threads", "status",
"coupled_sim_per_wall", "structure_sim_per_wall", "python_ms_per_step"}]}; a run that stops
early is reported with its status and no speed); not a test.
"""
import argparse
import json
import time

from aero.tables import streamtube_tables
from loads.vawt import TabulatedLoads
from turbines import load_turbine
from turbines.structure.bodies import BodyOptions
from turbines.structure.vawt import VawtModel, VawtOptions

DURATION = 60.0


def timed(defn, tables, model, h, threads, repeats):
    best, per_step, status = None, None, "completed"
    for _ in range(repeats):
        m = VawtModel(defn, VawtOptions(blade=BodyOptions(model=model), threads=threads))
        c = TabulatedLoads(m, tables, 12.5, h=h)
        t0 = time.perf_counter()
        df = m.run(DURATION, h=h, on_step=c, output_dt=0.1)
        wall = time.perf_counter() - t0
        if df.attrs["status"] != "completed":     # a run that stopped early times nothing
            return None, None, df.attrs["status"]
        # the Python part of a step: the coupling alone, repeated at the final state
        t1 = time.perf_counter()
        for _ in range(200):
            m._state_version += 1
            c(m, m.time)
        py = (time.perf_counter() - t1) / 200
        if best is None or wall < best:
            best, per_step = wall, py
    return best, per_step, status


ROWS = (("cms", 0.04, 1), ("cms", 0.02, 1), ("cms", 0.02, 2), ("rigid", 0.02, 1),
        ("beam", 0.02, 2))


def structure_only(defn, model, h, threads, repeats):
    """The same run without loads (Exudyn's step and the channels): sim s per wall s."""
    best = None
    for _ in range(repeats):
        m = VawtModel(defn, VawtOptions(blade=BodyOptions(model=model), threads=threads))
        t0 = time.perf_counter()
        m.run(DURATION, h=h, output_dt=0.1)
        wall = time.perf_counter() - t0
        best = wall if best is None else min(best, wall)
    return DURATION / best


def speed(repeats, models=("cms", "rigid", "beam")):
    defn = load_turbine("xrotor")
    tables = streamtube_tables(defn, [12.5], 0.83)
    rows = []
    for model, h, threads in ROWS:
        if model not in models:
            continue
        wall, py, status = timed(defn, tables, model, h, threads,
                                 repeats if model != "beam" else 1)
        rows.append({"blade": model, "h": h, "threads": threads, "output_hz": 10.0,
                     "status": status,
                     "coupled_sim_per_wall": DURATION / wall if wall else None,
                     "python_ms_per_step": 1e3 * py if wall else None,
                     "structure_sim_per_wall": structure_only(defn, model, h, threads, repeats)
                     if model != "beam" and wall else None})
    return rows


def print_speed(rows, repeats):
    print(f"X-Rotor, tabulated loads (deformed frames), 12.5 m/s, 0.83 rad/s imposed, gravity, "
          f"{DURATION:g} s, channels at 10 Hz, best of {repeats}")
    print(f"{'blades':8s} {'h [s]':>6s} {'threads':>7s} {'sim s / wall s':>15s} "
          f"{'structure only':>15s} {'Python per step [ms]':>21s}")
    for r in rows:
        if r["coupled_sim_per_wall"] is None:
            print(f"{r['blade']:8s} {r['h']:6.2f} {r['threads']:7d}  not timed: {r['status']}")
            continue
        so = r["structure_sim_per_wall"]
        print(f"{r['blade']:8s} {r['h']:6.2f} {r['threads']:7d} {r['coupled_sim_per_wall']:15.1f} "
              f"{'' if so is None else f'{so:.1f}':>15s} {r['python_ms_per_step']:21.2f}")


def accuracy():
    from loads.procedures import TorqueCase, imposed_rotation_torque
    print("\ncms blades, whole D2.6 procedure, by time step")
    print(f"{'h [s]':>6s} {'Q [kN m]':>10s} {'vs h=0.01':>10s} {'tip out upper [m]':>18s} "
          f"{'imposed revs':>13s} {'wall [s]':>9s}")
    rows = []
    for h in (0.04, 0.02, 0.01):
        r = imposed_rotation_torque(TorqueCase(blade="cms", h=h))
        rows.append((h, r.mean_torque_nm, r.free["tipOutward_upper1"].mean(),
                     len(r.revolution_means), r.wall_time_s))
    ref = rows[-1][1]
    for h, q, tip, revs, wall in rows:
        print(f"{h:6.2f} {q / 1e3:10.1f} {100 * (q / ref - 1):9.2f}% {tip:18.2f} {revs:13d} "
              f"{wall:9.1f}")


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--accuracy", action="store_true")
    ap.add_argument("--repeats", type=int, default=2)
    ap.add_argument("--models", default="cms,rigid,beam", help="blade models, comma-separated")
    ap.add_argument("--json", action="store_true", help="print JSON (speed rows only)")
    a = ap.parse_args()
    rows = speed(a.repeats, tuple(a.models.split(",")))
    if a.json:
        print(json.dumps({"duration_s": DURATION, "repeats": a.repeats, "rows": rows}, indent=1))
    else:
        print_speed(rows, a.repeats)
    if a.accuracy:
        accuracy()
