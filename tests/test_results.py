"""Failure handling of runs and the results files."""
import numpy as np
import pytest

from loads.results import read_frame, write_frame
from turbines.structure.bodies import BodyOptions
from turbines.structure.drive import Drive
from turbines.structure.hawt import TurbineModel, TurbineOptions


def test_diverging_run_keeps_what_it_computed(iwt):
    """Absurd blade loads from t = 0.5 s make the solver fail: the run returns the channels up
    to that point and says where and why it stopped."""
    model = TurbineModel(iwt, TurbineOptions(blade=BodyOptions(model="cms"), tower=None,
                                             gravity=False, rotor=Drive("imposed", 10.0)))
    n = len(model.load_stations.arc)

    def blow_up(m, t):
        m.blade_states()
        scale = 0.0 if t < 0.5 else 1e13 * (t - 0.45)
        m.apply_blade_loads([np.full((n, 3), scale)] * 3)
    df = model.run(3.0, h=0.02, on_step=blow_up, output_dt=0.1)
    assert df.attrs["status"].startswith("diverged at t = ")
    t_stop = float(df.attrs["status"].split("=")[1].split("s")[0])
    assert 0.5 <= t_stop < 3.0
    assert len(df) >= 5 and df["time"].iloc[0] == 0.0
    assert np.all(np.isfinite(df.loc[df["time"] < 0.5, "rotorSpeed"]))


def test_frames_round_trip_with_units(tmp_path):
    import pandas as pd
    df = pd.DataFrame({"time": [0.0, 0.1], "rotorSpeed": [1.0, 1.01]})
    df.attrs["units"] = {"time": "s", "rotorSpeed": "rad/s"}
    path = write_frame(df, tmp_path / "sub" / "out.csv")
    back = read_frame(path)
    assert back.equals(df) and back.attrs["units"] == df.attrs["units"]
    assert not list(path.parent.glob(".*.tmp"))          # no temporary left behind


def test_failed_write_leaves_the_old_file(tmp_path, monkeypatch):
    import os

    import pandas as pd
    path = tmp_path / "out.csv"
    path.write_text("old")

    def broken(*a, **k):
        raise OSError("disk full")
    monkeypatch.setattr(os, "replace", broken)
    with pytest.raises(OSError, match="disk full"):
        write_frame(pd.DataFrame({"a": [1]}), path)
    assert path.read_text() == "old"
    assert not list(tmp_path.glob(".*.tmp"))
