"""Shipped NACA 00xx polar sets (from Sandia CACTUS) and their loaders."""
import numpy as np
import pytest
from conftest import REPO, SHARED

from aero.polars import PolarError, PolarTable, ReynoldsPolars, read_cactus
from turbines import load_polar_set

AIRFOILS = REPO / "turbines/data/airfoils"


@pytest.mark.parametrize("name, n_re, t", [("naca0015", 11, 15.0), ("naca0018", 10, 18.0),
                                            ("naca0021", 11, 21.0)])
def test_sets_load_with_reynolds(name, n_re, t):
    polars = load_polar_set(AIRFOILS / name / "index.csv")
    assert len(polars) == n_re
    assert all(p.rel_thickness_pct == pytest.approx(t) for p in polars)
    assert sorted(p.reynolds for p in polars)[0] == 1e4


def test_naca0015_check_value():
    """SOURCES.md: NACA 0015 at Re 3.6e5 has cl_max 0.957 at 11 deg."""
    rp = ReynoldsPolars([PolarTable.from_definition(p)
                         for p in load_polar_set(AIRFOILS / "naca0015" / "index.csv")])
    alpha = np.radians(np.arange(0.0, 30.01, 0.25))
    cl, cd, _ = rp(alpha, 3.6e5)
    i = int(np.argmax(cl))
    assert cl[i] == pytest.approx(0.957, abs=1e-3)
    assert np.degrees(alpha[i]) == pytest.approx(11.0, abs=0.3)
    # symmetric airfoil: cl odd, cd even in alpha
    cl_n, cd_n, _ = rp(-alpha, 3.6e5)
    np.testing.assert_allclose(cl_n, -cl, atol=0.02)
    np.testing.assert_allclose(cd_n, cd, atol=2e-3)


@pytest.mark.skipif(not (SHARED / "data/vawt_polars").is_dir(), reason="../shared not present")
def test_shipped_sets_equal_the_source():
    src = read_cactus(SHARED / "data/vawt_polars/NACA_0018.dat")
    ours = sorted(load_polar_set(AIRFOILS / "naca0018" / "index.csv"), key=lambda p: p.reynolds)
    for a, b in zip(src, ours):
        assert a.reynolds == b.reynolds
        np.testing.assert_allclose(np.degrees(a.alpha), b.table["alpha_deg"], atol=1e-6)
        np.testing.assert_allclose(a.cl, b.table["cl"])


def test_cactus_reader_errors(tmp_path):
    bad = tmp_path / "x.dat"
    bad.write_text("Title: x\nThickness to Chord Ratio: 0.12\n")
    with pytest.raises(PolarError, match="no 'Reynolds Number:'"):
        read_cactus(bad)
    with pytest.raises(PolarError, match="not found"):
        read_cactus(tmp_path / "none.dat")
