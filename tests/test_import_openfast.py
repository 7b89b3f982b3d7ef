"""flexrotor import openfast on the NREL 5 MW deck (tests/data/nrel5mw-openfast): the imported
definition against ElastoDyn's own numbers and the published ones (Jonkman et al. 2009,
NREL/TP-500-38060), the drivetrain degree of freedom against the two-inertia formulas, and the
friction points of bringing a turbine in."""
import math
import shutil

import numpy as np
import pytest
from conftest import REPO

from loads.cli import main
from turbines import DefinitionError, load_turbine
from turbines.definition.turbine import linear_moment

DECK = REPO / "tests" / "data" / "nrel5mw-openfast"
DISCON = DECK / "5MW_Baseline" / "DISCON.IN"


@pytest.fixture(scope="module")
def nrel(tmp_path_factory):
    out = tmp_path_factory.mktemp("nrel5mw")
    assert main(["import", "openfast", str(DECK / "Main_Onshore.fst"), "--out", str(out),
                 "--name", "nrel-5mw", "--discon", str(DISCON), "--quiet"]) == 0
    return load_turbine(out), out



def test_masses_as_elastodyn_sums_them(nrel):
    defn, _ = nrel
    s = defn.blade.structure
    r, m = s["r_m"].to_numpy(), s["mass_kg_m"].to_numpy()
    # ElastoDyn's summary (17,536.6 kg with AdjBlMs 1.04536) is its midpoint rule on 17 nodes
    n = 17
    dr = r[-1] / n
    assert np.interp((np.arange(n) + 0.5) * dr, r, m).sum() * dr == pytest.approx(17536.6,
                                                                                 abs=0.1)
    # the definition integrates the 49 input stations (trapezoid): +0.41 %
    assert defn.blade.mass_kg == pytest.approx(17608.83, abs=0.01)
    assert defn.tower.mass_kg == pytest.approx(347460.2, abs=0.1)      # ElastoDyn summary
    assert defn.rna_mass_kg == pytest.approx(56780 + 240000 + 3 * defn.blade.mass_kg)


def test_layout_and_operation(nrel):
    defn, out = nrel
    lay, op = defn.layout, defn.operation
    assert lay.hub_height_m == pytest.approx(90.0, abs=1e-3)           # report Table 1-1
    assert lay.overhang_m == pytest.approx(5.0191 * math.cos(math.radians(5)), rel=1e-9)
    assert (lay.shaft_tilt_deg, lay.cone_deg, lay.hub_radius_m) == (5.0, 2.5, 1.5)
    assert op.rated_power_w == 5e6 and op.rated_rotor_speed_rpm == pytest.approx(12.1, abs=1e-4)
    assert (op.optimal_tsr, op.fine_pitch_deg) == (7.55, 0.0)
    assert op.efficiency == pytest.approx(0.944)
    dt = defn.drivetrain
    assert (dt.gearbox_ratio, dt.generator_inertia_kgm2) == (97.0, 534.116)
    assert dt.shaft_stiffness_nm_rad == 8.67637e8 and dt.shaft_damping_nms_rad == 6.215e6
    text = (out / "PROVENANCE.md").read_text()
    assert "NRELOffshrBsline5MW_Blade.dat" in text and "assumed" in text


def test_airfoils_are_assigned_per_station(nrel):
    """AeroDyn's BlAFID: each node its polar, exactly, and a linear blend between nodes."""
    from aero.bem import station_polars
    from aero.polars import PolarTable
    defn, _ = nrel
    g = defn.blade.geometry
    assert list(g["airfoil"][:4]) == ["Cylinder1", "Cylinder1", "Cylinder1", "Cylinder2"]
    assert g["airfoil"].iloc[-1] == "NACA64_A17"
    by_name = {p.name: PolarTable.from_definition(p).on_grid() for p in defn.blade.polars}
    z = g["z_m"].to_numpy()
    sp = station_polars(defn.blade, z)
    for i, name in enumerate(g["airfoil"]):
        assert np.array_equal(sp.data[i], by_name[name])
    mid = station_polars(defn.blade, [0.25 * z[2] + 0.75 * z[3]]).data[0]
    assert np.allclose(mid, 0.25 * by_name["Cylinder1"] + 0.75 * by_name["Cylinder2"])
    # the cylinders of different drag keep their own drag (no thickness interpolation)
    assert by_name["Cylinder1"][1].max() != by_name["Cylinder2"][1].max()


def test_steady_against_the_report(nrel):
    """Report section 7: Cp_max 0.482 at TSR 7.55 and pitch 0; rated 11.4 m/s, 12.1 rpm."""
    from aero.operating import cp_lambda, operating_curve
    defn, _ = nrel
    (pt,) = cp_lambda(defn, [7.55], [0.0])
    assert pt["cp"] == pytest.approx(0.482, rel=0.015)
    points, summary = operating_curve(defn, [8.0, 18.0])
    assert summary["rated_wind_m_s"] == pytest.approx(11.4, rel=0.02)
    assert summary["strategy"] == "definition" and summary["warnings"] == []
    assert points[1]["electrical_power_W"] == pytest.approx(5e6, rel=1e-6)


def _rotor_inertia(defn):
    """Rotor inertia about the shaft [kg m^2] from the tables: 3 int m (R_h + s cos c)^2 ds
    (exact for mass linear between stations) plus the hub."""
    s = defn.blade.structure
    r, m = s["r_m"].to_numpy(), s["mass_kg_m"].to_numpy()
    Rh, c = defn.layout.hub_radius_m, math.cos(math.radians(defn.layout.cone_deg))
    blade = (Rh**2 * linear_moment(r, m, 0) + 2 * Rh * c * linear_moment(r, m, 1)
             + c**2 * linear_moment(r, m, 2))
    return 3 * blade + defn.rigid_bodies["hub"].inertia_kgm2[0, 0]


@pytest.mark.parametrize("generator", ["held", "free"])
def test_drivetrain_mode_with_rigid_blades_is_the_two_inertia_formula(nrel, generator):
    from turbines.structure.bodies import BodyOptions
    from turbines.structure.hawt import TurbineOptions
    from turbines.structure.modal import turbine_modes
    defn, _ = nrel
    dt = defn.drivetrain
    K, D = dt.shaft_stiffness_nm_rad, dt.shaft_damping_nms_rad
    Jr, Jg = _rotor_inertia(defn), dt.generator_inertia_kgm2 * dt.gearbox_ratio**2
    J = Jr if generator == "held" else Jr * Jg / (Jr + Jg)
    wn = math.sqrt(K / J)
    modes = turbine_modes(defn, TurbineOptions(blade=BodyOptions(model="rigid"), tower=None),
                          n_modes=2, generator=generator)
    (mode,) = [m for m in modes if m.label.startswith("drivetrain")]
    assert mode.frequency_hz == pytest.approx(wn / (2 * math.pi), rel=3e-3)
    assert mode.damping_ratio == pytest.approx(D / (2 * J * wn), rel=3e-3)


def test_drivetrain_mode_with_flexible_blades_against_fast(nrel):
    """Parked, generator held: the shaft's torsion with the collective edgewise blade motion,
    0.6205 Hz in FAST and 0.6094 Hz in ADAMS (report Table 9-1)."""
    from turbines.structure.modal import turbine_modes
    defn, _ = nrel
    modes = turbine_modes(defn, n_modes=8)
    (mode,) = [m for m in modes if m.label.startswith("drivetrain")]
    assert mode.frequency_hz == pytest.approx(0.6205, rel=0.02)


def test_generator_torque_twists_the_shaft_in_the_time_domain(nrel):
    """A free rotor braked by a constant generator torque Q decelerates at Q / (J_r + J_g);
    the shaft then carries the rotor's share, twist = Q J_r / ((J_r + J_g) K)."""
    from turbines.structure.bodies import BodyOptions
    from turbines.structure.drive import Drive
    from turbines.structure.hawt import TurbineModel, TurbineOptions
    defn, _ = nrel
    dt = defn.drivetrain
    Q, K = 2e6, dt.shaft_stiffness_nm_rad
    Jr, Jg = _rotor_inertia(defn), dt.generator_inertia_kgm2 * dt.gearbox_ratio**2
    model = TurbineModel(defn, TurbineOptions(
        blade=BodyOptions(model="rigid"), tower=None, gravity=False, spectral_radius=1.0,
        rotor=Drive("free", speed_rpm=10.0, torque_nm=Q)))
    df = model.run(8.0, h=0.005, output_dt=0.05)
    last = df.iloc[-1]
    assert last["shaftTwist"] == pytest.approx(Q * Jr / ((Jr + Jg) * K), rel=5e-3)
    slope = np.polyfit(df["time"][40:], df["rotorSpeed"][40:], 1)[0]
    assert slope == pytest.approx(-Q / (Jr + Jg), rel=5e-3)
    assert last["generatorSpeed"] == pytest.approx(last["rotorSpeed"] * 97.0, rel=1e-3)


# ------------------------------------------------------------------ friction points
def test_a_missing_label_names_the_file_and_label(tmp_path, capsys):
    deck = tmp_path / "deck"
    shutil.copytree(DECK, deck)
    ed = deck / "onshore" / "NREL5MW_ED_Onshore.dat"
    ed.write_text(ed.read_text().replace("GBRatio", "GBRatioX"))
    assert main(["import", "openfast", str(deck / "Main_Onshore.fst"), "--out",
                 str(tmp_path / "o"), "--discon", str(DISCON), "--quiet"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "NREL5MW_ED_Onshore.dat" in err[0] and "GBRatio" in err[0]


def test_rigid_bodies_outside_the_assembled_frames_are_refused(nrel, tmp_path):
    _, out = nrel
    folder = tmp_path / "t"
    shutil.copytree(out, folder)
    y = folder / "turbine.yaml"
    y.write_text(y.read_text().replace("frame: tower_top", "frame: global"))
    with pytest.raises(DefinitionError, match=r"rigid_bodies\.nacelle\.frame"):
        load_turbine(folder)


def test_unknown_airfoil_and_flexible_shaft_without_generator_are_refused(nrel, tmp_path):
    _, out = nrel
    folder = tmp_path / "t"
    shutil.copytree(out, folder)
    geo = folder / "blade" / "geometry.csv"
    geo.write_text(geo.read_text().replace("DU21_A17", "DU99"))
    with pytest.raises(DefinitionError, match=r"airfoil\[row .*DU99"):
        load_turbine(folder)
    shutil.rmtree(folder)
    shutil.copytree(out, folder)
    y = folder / "turbine.yaml"
    y.write_text(y.read_text().replace("generator_inertia_kgm2: 534.116",
                                       "generator_inertia_kgm2: 0.0"))
    with pytest.raises(DefinitionError, match=r"drivetrain\.generator_inertia_kgm2"):
        load_turbine(folder)


def test_a_rated_wind_the_bem_does_not_reach_warns():
    """operation.rated_wind_m_s was accepted and ignored; now it is checked."""
    import dataclasses

    from aero.operating import operating_curve
    iwt = load_turbine("iwt-7.5-164")
    # the optimiser's strategy (docs/aero-hawt.md) given, so that it is not searched again
    defn = dataclasses.replace(iwt, operation=dataclasses.replace(
        iwt.operation, optimal_tsr=9.16, fine_pitch_deg=0.96))
    ok = operating_curve(defn, [8.0])[1]
    assert ok["warnings"] == []                       # 11.82 against 11.7: within 3 %
    assert ok["rated_wind_m_s"] == pytest.approx(11.82, abs=0.02)
    bad = dataclasses.replace(defn, operation=dataclasses.replace(defn.operation,
                                                                  rated_wind_m_s=10.5))
    (w,) = operating_curve(bad, [8.0])[1]["warnings"]
    assert "rated_wind_m_s is 10.5" in w


def test_info_on_an_openfast_file_points_to_the_importer(capsys):
    assert main(["info", str(DECK / "onshore" / "NREL5MW_ED_Onshore.dat")]) == 2
    err = capsys.readouterr().err
    assert "flexrotor import openfast" in err and "invalid YAML" not in err


def test_damping_in_the_definition_reaches_the_modes_and_a_run_option_overrides_it(nrel,
                                                                                   tmp_path):
    """ElastoDyn's BldFlDmp 0.477465 % becomes blade.damping.flap; the modes carry it unless
    the run's BodyOptions says otherwise; an unknown family is refused."""
    from turbines.structure.bodies import BodyOptions
    from turbines.structure.modal import blade_modes
    defn, out = nrel
    assert defn.blade.damping == {"flap": 0.00477465, "edge": 0.00477465}
    assert defn.tower.damping == {"fore-aft": 0.01, "side-side": 0.01}
    modes = {m.label: m.damping_ratio for m in blade_modes(defn.blade, BodyOptions(model="cms"),
                                                           n_modes=4)}
    assert modes["flap 1"] == pytest.approx(0.00477465, rel=0.02)
    assert modes["edge 1"] == pytest.approx(0.00477465, rel=0.02)
    own = {m.label: m.damping_ratio for m in blade_modes(
        defn.blade, BodyOptions(model="cms", damping={"flap": 0.02}), n_modes=4)}
    assert own["flap 1"] == pytest.approx(0.02, rel=0.02)
    assert own["edge 1"] == pytest.approx(0.00477465, rel=0.02)
    folder = tmp_path / "t"
    shutil.copytree(out, folder)
    y = folder / "turbine.yaml"
    y.write_text(y.read_text().replace("  damping:\n    flap:", "  damping:\n    flapp:", 1))
    with pytest.raises(DefinitionError, match=r"blade\.damping\.flapp"):
        load_turbine(folder)


def test_euler_bernoulli_option_against_the_reference_beam_without_shear(nrel):
    """BodyOptions(shear_rigid=True): the cms blade against the independent reference beam
    with its shear stiffness made 1e6 times larger (its Euler-Bernoulli limit)."""
    import dataclasses

    from reference_beam import ReferenceBeam, blade_axis, labelled

    from turbines.structure.bodies import BodyOptions
    from turbines.structure.modal import blade_modes
    defn, _ = nrel
    st = defn.blade.structure.copy()
    st[["ga_flap_n", "ga_edge_n"]] *= 1e6
    geo = defn.blade.geometry.copy()            # straight: arc along the pitch axis
    geo["arc_m"] = geo["z_m"] * defn.blade.arc_length_m / geo["z_m"].iloc[-1]
    stiff = dataclasses.replace(defn.blade, structure=st, geometry=geo)
    ref = ReferenceBeam(blade_axis(stiff, 400))
    f, v = ref.frequencies(8)
    ref_l = labelled(f, v, ref)
    eb = {m.label: m.frequency_hz for m in blade_modes(
        defn.blade, BodyOptions(model="cms", shear_rigid=True), n_modes=6)}
    timo = {m.label: m.frequency_hz for m in blade_modes(defn.blade, BodyOptions(model="cms"),
                                                         n_modes=6)}
    for name in ("flap 1", "edge 1", "flap 2"):
        assert eb[name] == pytest.approx(ref_l[name], rel=0.01), name
        assert eb[name] > timo[name]
    with pytest.raises(DefinitionError, match="shear_rigid"):
        BodyOptions(model="beam", shear_rigid=True)


def test_the_drivetrain_torsion_deck_is_the_same_turbine(nrel, tmp_path):
    """Main_Onshore_DriveTrainTorsion.fst switches ElastoDyn's other degrees of freedom off;
    here those are simulation choices (--blade-model rigid, --tower-model none), so the
    imported definition is the same."""
    defn, _ = nrel
    out = tmp_path / "dt"
    assert main(["import", "openfast", str(DECK / "Main_Onshore_DriveTrainTorsion.fst"),
                 "--out", str(out), "--name", "nrel-5mw", "--discon", str(DISCON),
                 "--rated-wind", str(defn.operation.rated_wind_m_s), "--quiet"]) == 0
    dt = load_turbine(out)
    assert dt.drivetrain == defn.drivetrain and dt.blade == defn.blade and dt.tower == defn.tower


def test_servodyn_with_rosco_points_to_its_discon_and_the_library(tmp_path):
    """With ServoDyn's Bladed-style controller, its DLL_InFile (DISCON.IN) gives the operating
    point without --discon, and the library pointer is recorded in PROVENANCE.md."""
    deck = tmp_path / "deck"
    shutil.copytree(DECK, deck)
    fst = deck / "Main_Onshore.fst"
    fst.write_text(fst.read_text().replace("5MW_Baseline/NREL5MW_SvD_Simple.dat",
                                           "5MW_Baseline/NRELOffshrBsline5MW_Onshore_ServoDyn_ROSCO.dat"))
    out = tmp_path / "o"
    assert main(["import", "openfast", str(fst), "--out", str(out), "--rated-wind", "11.4",
                 "--quiet"]) == 0
    defn = load_turbine(out)
    assert defn.operation.rated_power_w == 5e6 and defn.operation.optimal_tsr == 7.55
    text = (out / "PROVENANCE.md").read_text()
    assert "libdiscon.dll" in text and "DISCON.IN" in text


def test_a_polar_short_of_the_full_circle_is_one_line(tmp_path, capsys):
    """AirfoilInfo tables the blade models cannot use (-90..90 deg) are refused at import,
    naming the file, instead of a traceback at the first BEM solve."""
    deck = tmp_path / "deck"
    shutil.copytree(DECK, deck)
    af = deck / "5MW_Baseline" / "Airfoils" / "DU21_A17.dat"
    lines = af.read_text().splitlines()
    i = next(k for k, line in enumerate(lines) if "NumAlf" in line)
    n = int(lines[i].split()[0])
    rows = [r for r in lines[i + 3:i + 3 + n] if -90 <= float(r.split()[0]) <= 90]
    lines[i] = lines[i].replace(str(n), str(len(rows)), 1)
    lines[i + 3:i + 3 + n] = rows
    af.write_text("\n".join(lines) + "\n")
    assert main(["import", "openfast", str(deck / "Main_Onshore.fst"), "--out",
                 str(tmp_path / "o"), "--discon", str(DISCON), "--quiet"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "DU21_A17.dat" in err[0] and "-180..180" in err[0]
