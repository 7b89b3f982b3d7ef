"""Per-step cost of the live aerodynamic couplings with and without the unsteady section model
(issue 14 target: the unsteady model adds at most 30 % to the coupling's per-step cost).

For each turbine the model is built once (IWT-7.5-164: cms blades, rigid tower, live BEM with
Oye inflow; X-Rotor: cms blades, live double-multiple streamtube), then the coupling's pre-step
update (read the marker states, compute, apply the loads) is called ``steps`` times at
advancing times on the frozen structure: the cost of the coupling alone, without the solver.
Rows: unsteady model, microseconds per update (best of ``repeats``), the ratio to 'none', and
the simulated seconds per wall second the coupling alone would allow at the turbine's default
step.

Run: python benchmarks/unsteady_cost.py [steps] [repeats] [--json]. Prints a table (or JSON);
not a test.
"""
import json
import sys
import time

from loads.build import build
from loads.cases import config_from_dict

TURBINES = {
    "iwt-7.5-164": ({"turbine": "iwt-7.5-164", "structure": {"tower": {"model": "rigid"}},
                     "drive": {"mode": "imposed", "speed_rpm": 10.0},
                     "wind": {"speed_m_s": 11.0}, "aero": {"model": "bem"}}, 0.04),
    "xrotor": ({"turbine": "xrotor", "drive": {"mode": "imposed", "omega_rad_s": 0.83},
                "wind": {"speed_m_s": 12.5}, "aero": {"model": "streamtube"}}, 0.02),
}
MODELS = ("none", "attached", "dynamic-stall")


def costs(case: dict, h: float, steps: int, repeats: int) -> dict:
    """Best wall time per coupling update [s] of every model in :data:`MODELS`; the models
    are timed in turn within each repeat, so that the machine's drifts hit them alike."""
    built = {}
    for u in MODELS:
        model, coupling = build(config_from_dict({**case, "aero": {**case["aero"],
                                                                   "unsteady": u}}))
        model.step_size = h
        built[u] = (model, coupling)
    best = dict.fromkeys(MODELS, float("inf"))
    for r in range(repeats):
        for u, (model, coupling) in built.items():
            t0 = time.perf_counter()
            for i in range(steps):
                coupling(model, (r * steps + i + 1) * h)
            best[u] = min(best[u], (time.perf_counter() - t0) / steps)
    return best


def main(steps: int = 200, repeats: int = 7, as_json: bool = False):
    rows = []
    for name, (case, h) in TURBINES.items():
        best = costs(case, h, steps, repeats)
        base = best["none"]
        for u, c in best.items():
            rows.append({"turbine": name, "unsteady": u, "us_per_update": 1e6 * c,
                         "ratio_to_none": c / base, "coupling_sim_s_per_wall_s": h / c})
    if as_json:
        print(json.dumps(rows, indent=2))
        return
    print(f"coupling update on a frozen structure, {steps} updates, best of {repeats}")
    print(f"{'turbine':12s} {'unsteady':14s} {'us/update':>10s} {'vs none':>8s} "
          f"{'sim s/wall s':>13s}")
    for r in rows:
        print(f"{r['turbine']:12s} {r['unsteady']:14s} {r['us_per_update']:10.0f} "
              f"{r['ratio_to_none']:7.2f}x {r['coupling_sim_s_per_wall_s']:13.1f}")


if __name__ == "__main__":
    args = [a for a in sys.argv[1:] if a != "--json"]
    main(*(int(a) for a in args[:2]), as_json="--json" in sys.argv)
