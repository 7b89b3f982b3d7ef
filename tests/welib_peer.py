"""The peer BEM's simplified IWT-7.5-164 rotor (``tests/data/welib_iwt_bem``) as a
:class:`aero.bem.RotorGeometry`, and the BEM options that match welib's formulation.

Same 84 stations (r = 2 m + RJ, a straight blade, trapezoidal strips), each station's polar the
peer's two-set blend of the shipped Bladed sets, cone 2 deg, tilt 0, Cp and Ct normalised by
R = 81.70354 m.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd

from aero.bem import BEMOptions, RotorGeometry
from aero.polars import PolarTable, StationPolars
from turbines import load_turbine

DATA = Path(__file__).parent / "data" / "welib_iwt_bem"
SUMMARY = json.loads((DATA / "summary_rj.json").read_text())["rj"]
TIP_RADIUS = SUMMARY["R_tip_m"]

#: welib 4.2.1's steady BEM in this package's switches: its Glauert correction above a = 0.3,
#: no loss factor in the tangential balance, pitching moments not in the torque
WELIB_OPTIONS = BEMOptions(high_induction="glauert03", tangential_loss=False,
                           moment_in_torque=False)


def stations() -> pd.DataFrame:
    return pd.read_csv(DATA / "rotor_inputs_rj.csv")


def reference() -> pd.DataFrame:
    return pd.read_csv(DATA / "cp_ct_vs_tsr_rj.csv")


def peer_polars(st: pd.DataFrame) -> StationPolars:
    """Each station's polar as the peer blends it: weight_set_a polar_a + (1 - w) polar_b."""
    tables = [PolarTable.from_definition(p) for p in load_turbine("iwt-7.5-164").blade.polars]
    col = {t.name: j for j, t in enumerate(tables)}
    w = np.zeros((len(st), len(tables)))
    rows = np.arange(len(st))
    np.add.at(w, (rows, st["polar_a"].map(col).to_numpy()), st["weight_set_a"].to_numpy())
    np.add.at(w, (rows, st["polar_b"].map(col).to_numpy()), 1 - st["weight_set_a"].to_numpy())
    return StationPolars.from_weights(tables, w)


def peer_rotor() -> RotorGeometry:
    st = stations()
    return RotorGeometry.from_stations(
        st["r_m"] - SUMMARY["r_hub_m"], st["chord_m"], st["twist_deg"], peer_polars(st),
        blades=3, hub_radius=SUMMARY["r_hub_m"], cone_deg=2.0, tilt_deg=0.0,
        hub_height=120.0, tip_radius=TIP_RADIUS)
