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


def test_result_files_get_the_users_umask(tmp_path):
    """Atomic writes used to leave the temporary file's 0600: unreadable for colleagues."""
    import os

    from loads.results import atomic_write_bytes
    old = os.umask(0o022)
    try:
        atomic_write_bytes(tmp_path / "a.bin", b"x")
        assert (tmp_path / "a.bin").stat().st_mode & 0o777 == 0o644
        os.umask(0o002)
        atomic_write_bytes(tmp_path / "b.bin", b"x")
        assert (tmp_path / "b.bin").stat().st_mode & 0o777 == 0o664
    finally:
        os.umask(old)


def test_output_times_lie_on_a_uniform_grid():
    """output_dt = 0.05 s at h = 0.02 s used to alternate 0.04 / 0.06 s spacings; records now
    come every round(0.05 / 0.02) = 2 steps."""
    from turbines import load_turbine
    from turbines.structure.bodies import BodyOptions
    from turbines.structure.vawt import VawtModel, VawtOptions
    m = VawtModel(load_turbine("xrotor"), VawtOptions(blade=BodyOptions(model="rigid"),
                                                      gravity=False))
    df = m.run(1.0, h=0.02, output_dt=0.05)
    dt = np.diff(df["time"].to_numpy())
    assert np.allclose(dt, 0.04, atol=1e-9) and df.attrs["output_dt_s"] == pytest.approx(0.04)


def test_run_configuration_refuses_an_output_interval_off_the_step_grid(tmp_path):
    import yaml

    from loads.cases import load_cases
    from loads.config import RunConfig
    from turbines.errors import DefinitionError
    with pytest.raises(DefinitionError, match="whole multiple") as exc:
        RunConfig.from_dict({"time_step_s": 0.02, "outputs": {"dt_s": 0.05}})
    assert exc.value.field == "outputs.dt_s"
    # an explicit step off the output grid is refused when the turbine is known
    case = tmp_path / "c.yaml"
    case.write_text(yaml.safe_dump({"turbine": "xrotor", "aero": {"model": "tabulated"},
                                    "time_step_s": 0.04, "outputs": {"dt_s": 0.1}}))
    with pytest.raises(DefinitionError, match=r"0\.04 s") as exc:
        load_cases(case)
    assert exc.value.field == "outputs.dt_s" and str(case) in str(exc.value)
    # a default step gives way to the output interval: the largest step below the kind's
    # default that divides it (VAWT tabulated 0.04 s, HAWT attached flow 0.04 s -> 0.1 / 3)
    from loads.config import default_time_step
    from turbines import load_turbine
    vawt = RunConfig.from_dict({"turbine": {"name": "xrotor"}, "aero": {"model": "tabulated"},
                                "outputs": {"dt_s": 0.1}})
    assert default_time_step(vawt, "vawt") == pytest.approx(0.1 / 3, rel=1e-12)
    hawt = RunConfig.from_dict({"aero": {"model": "bem"}, "outputs": {"dt_s": 0.1}})
    assert default_time_step(hawt, "hawt", load_turbine("iwt-7.5-164")) == pytest.approx(0.1 / 3)
    assert default_time_step(RunConfig.from_dict({"aero": {"model": "bem"}}), "hawt") == 0.04


def test_progress_reaches_the_end():
    """The run's progress callback stopped at the last in-loop record (95 % on screen)."""
    from turbines import load_turbine
    from turbines.structure.vawt import VawtModel, VawtOptions
    m = VawtModel(load_turbine("xrotor"), VawtOptions(blade=BodyOptions(model="rigid"),
                                                      gravity=False))
    seen = []
    m.run(0.4, h=0.02, output_dt=0.1, progress=lambda t, end: seen.append(t / end))
    assert seen[-1] == pytest.approx(1.0) and seen[0] < 0.5


def test_long_fine_step_runs_take_exactly_their_steps():
    """With adaptive stepping Exudyn's accumulated time falls short of a 450 s end at 0.02 s by
    round-off and takes one more step of ~1e-9 s (garbage accelerations in the final record);
    the model's settings fix the step count."""
    import types

    import exudyn as exu
    import exudyn.itemInterface as eii

    from turbines.structure.simulation import SimulationModel
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    n = mbs.AddNode(eii.Point(referenceCoordinates=[0.0, 0.0, 0.0]))
    mbs.AddObject(eii.MassPoint(mass=1.0, nodeNumber=n))
    mbs.Assemble()
    owner = types.SimpleNamespace(spectral_radius=0.6, threads=1, solver_options=None)
    settings = SimulationModel.settings(owner, 0.02, 450.0)
    exu.config.printToConsole = False
    try:
        exu.SolveDynamic(mbs, settings)
    finally:
        exu.config.printToConsole = True
    assert mbs.sys["dynamicSolver"].it.currentStepIndex - 1 == 22500
    assert mbs.systemData.GetTime() == pytest.approx(450.0, abs=1e-9)
