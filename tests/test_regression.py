"""The documented numbers are unchanged by refactoring: X-Rotor rigid and cms torque, the IWT
steady operating curve, modal frequencies and IWT time-domain means, against the values
recorded before the configuration tree and the package layout changed (tests/data/)."""
import json

import pytest
import regression_values as rv


@pytest.mark.slow
def test_documented_numbers_unchanged():
    reference = json.loads(rv.REFERENCE.read_text())
    values = rv.compute()
    assert set(values) == set(reference)
    off = {k: (values[k], reference[k]) for k in reference
           if abs(values[k] - reference[k]) > 1e-7 * max(abs(reference[k]), 1e-3)}
    assert not off, off


def test_recorded_numbers_match_the_docs():
    """The recorded values are the documented ones (docs/aero-hawt.md, docs/xrotor.md)."""
    ref = json.loads(rv.REFERENCE.read_text())
    assert ref["iwt_curve_rated_wind_m_s"] == pytest.approx(11.82, abs=0.005)
    assert ref["iwt_curve_cp_max"] == pytest.approx(0.434, abs=5e-4)
    assert ref["iwt_curve_optimal_tsr"] == pytest.approx(9.16, abs=0.005)
    assert ref["iwt_curve_11ms_aero_power_W"] == pytest.approx(6.829e6, rel=1e-3)
    assert ref["xrotor_rigid_imposed_torque_Nm"] == pytest.approx(7993.9e3, rel=1e-4)
