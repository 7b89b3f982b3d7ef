"""flexrotor import windio on the IEA-15-240-RWT windIO v2 file (tests/data/windio, from the
windio package): the imported definition against the file read independently here, its modes
against the independent reference beam, and info, modal, steady and a short time-domain run."""
import json
import math

import numpy as np
import pytest
import yaml
from conftest import REPO
from reference_beam import ReferenceBeam, blade_axis, labelled

from loads.cli import main
from turbines import load_turbine

FILE = REPO / "tests" / "data" / "windio" / "IEA-15-240-RWT.yaml"


@pytest.fixture(scope="module")
def iea(tmp_path_factory):
    out = tmp_path_factory.mktemp("iea15")
    assert main(["import", "windio", str(FILE), "--out", str(out), "--quiet"]) == 0
    return load_turbine(out), out


@pytest.fixture(scope="module")
def raw():
    return yaml.safe_load(FILE.read_text())


def test_masses_and_layout_from_the_file(iea, raw):
    defn, out = iea
    c = raw["components"]
    b = c["blade"]
    # blade mass: the file's mass per length over the arc of its reference axis, trapezoid
    ra = b["reference_axis"]
    g = np.asarray(ra["z"]["grid"])
    pts = np.column_stack([np.interp(g, ra[k]["grid"], ra[k]["values"]) for k in "xyz"])
    arc = np.concatenate([[0], np.cumsum(np.linalg.norm(np.diff(pts, axis=0), axis=1))])
    im = b["structure"]["elastic_properties"]["inertia_matrix"]
    s = np.interp(im["grid"], g, arc)
    assert defn.blade.mass_kg == pytest.approx(np.trapezoid(im["mass"], s), rel=1e-9)
    tw = c["tower"]
    zt = np.asarray(tw["reference_axis"]["z"]["values"])
    mt = tw["structure"]["elastic_properties"]["inertia_matrix"]["mass"]
    assert defn.tower.mass_kg == pytest.approx(np.trapezoid(mt, zt), rel=1e-9)
    lay = defn.layout
    # hub height 150 m above MSL on a tower from 15 m: 135 m above the (clamped) tower base
    assert lay.hub_height_m == pytest.approx(raw["assembly"]["hub_height"] - zt[0], abs=1e-6)
    assert (lay.shaft_tilt_deg, lay.cone_deg, lay.hub_radius_m) == (6.0, 4.0, 3.97)
    assert defn.operation.optimal_tsr == 9.0
    assert defn.drivetrain.shaft_stiffness_nm_rad == pytest.approx(6.97376e10, rel=1e-5)
    text = (out / "PROVENANCE.md").read_text()
    assert "validated against the windIO turbine schema" in text or "not validated" in text


def test_clamped_blade_modes_against_the_reference_beam(iea):
    """Imported structure -> cms blade, against the independent Timoshenko reference beam on
    the same tables (flap 1, edge 1, flap 2 within 2 %)."""
    from turbines.structure.bodies import BodyOptions
    from turbines.structure.modal import blade_modes
    defn, _ = iea
    ref = ReferenceBeam(blade_axis(defn.blade, 400))
    f, v = ref.frequencies(8)
    ref_l = labelled(f, v, ref)
    modes = {m.label: m.frequency_hz for m in blade_modes(defn.blade, BodyOptions(model="cms"),
                                                          n_modes=8)}
    for name in ("flap 1", "edge 1", "flap 2"):
        assert modes[name] == pytest.approx(ref_l[name], rel=0.02), name


def test_info_modal_steady_and_a_short_run(iea, tmp_path, capsys):
    defn, out = iea
    assert main(["info", str(out), "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["rated_power_w"] == 15e6 and info["blade_count"] == 3
    assert main(["modal", str(out), "--component", "tower", "--json", "--quiet", "-n", "2"]) == 0
    tower = json.loads(capsys.readouterr().out)["modes"]
    assert 0.15 < tower[0]["frequency_hz"] < 0.35
    # steady: Cp at the design TSR 9, pitch 0 (published 0.489, Gaertner et al. 2020)
    assert main(["steady", str(out), "--tsr", "9", "--pitch", "0", "--json", "--quiet"]) == 0
    (pt,) = json.loads(capsys.readouterr().out)["points"]
    assert pt["cp"] == pytest.approx(0.489, rel=0.03)
    case = tmp_path / "case.yaml"
    case.write_text(yaml.safe_dump({
        "name": "iea-short", "turbine": {"name": str(out)},
        "structure": {"blade": {"model": "cms"}, "tower": {"model": "rigid"}},
        "drive": {"mode": "imposed", "speed_rpm": 7.0}, "wind": {"kind": "uniform",
                                                                "speed_m_s": 9.0},
        "aero": {"model": "bem", "inflow": "quasi-steady"}, "duration_s": 3.0,
        "time_step_s": 0.02}))
    assert main(["run", str(case), "--out", str(tmp_path / "run"), "--quiet"]) == 0
    from aero.bem import RotorGeometry, solve
    from loads.runner import read_channels
    df = read_channels(tmp_path / "run" / "channels.parquet")
    steady = solve(RotorGeometry.from_turbine(defn), 9.0, 7.0 * math.pi / 30, 0.0)
    # flexible blades at 3 s of a rigid-tower run: the power within 10 % of the rigid steady BEM
    assert df["aeroPower"].iloc[-10:].mean() == pytest.approx(steady.power, rel=0.10)


def test_a_file_that_breaks_the_schema_is_one_line(tmp_path, capsys, raw):
    pytest.importorskip("windIO", reason="the windio package (optional extra) validates")
    bad = dict(raw)
    bad["assembly"] = {k: v for k, v in raw["assembly"].items() if k != "number_of_blades"}
    f = tmp_path / "bad.yaml"
    f.write_text(yaml.safe_dump(bad))
    assert main(["import", "windio", str(f), "--out", str(tmp_path / "o"), "--quiet"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "number_of_blades" in err[0] and "bad.yaml" in err[0]


def test_a_missing_entry_is_one_line_without_validation(tmp_path, capsys, raw):
    """Without the schema check, an entry the importer needs and the file lacks still ends in
    one line naming the file."""
    bad = dict(raw)
    bad["components"] = dict(raw["components"])
    bad["components"]["hub"] = {k: v for k, v in raw["components"]["hub"].items()
                                if k != "elastic_properties"}
    f = tmp_path / "nohub.yaml"
    f.write_text(yaml.safe_dump(bad))
    assert main(["import", "windio", str(f), "--out", str(tmp_path / "o"), "--no-validate",
                 "--quiet"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "nohub.yaml" in err[0] and "elastic_properties" in err[0]
