"""flexrotor modal prints the documented JSON."""
import json
import subprocess
import sys

import pytest
from conftest import REPO


def run(*args):
    out = subprocess.run([sys.executable, "-m", "loads.cli", "modal", *args, "--json"],
                         capture_output=True, text=True, check=True, cwd=REPO).stdout
    return json.loads(out)


def test_modal_blade_cms_json():
    data = run("iwt-7.5-164", "--component", "blade", "--blade-model", "cms")
    modes = data["modes"]
    assert [m["label"] for m in modes[:2]] == ["flap 1", "edge 1"]
    f = [m["frequency_hz"] for m in modes]
    assert f == sorted(f) and f[0] == pytest.approx(0.661, rel=0.01)
    assert all(set(m) == {"label", "frequency_hz", "damping_ratio"} for m in modes)
    assert modes[0]["damping_ratio"] == pytest.approx(0.005, rel=1e-6)


def test_modal_tower_json():
    modes = run("iwt-7.5-164", "--component", "tower")["modes"]
    first = {m["label"]: m["frequency_hz"] for m in modes}
    assert first["fore-aft 1"] == pytest.approx(0.254, rel=0.05)
    assert first["side-side 1"] == pytest.approx(0.254, rel=0.05)


def test_modal_reduced_variant_is_softer():
    a = run("iwt-7.5-164", "--component", "blade")["modes"][0]["frequency_hz"]
    b = run("iwt-7.5-164", "--component", "blade", "--variant", "reduced-stiffness")["modes"]
    assert b[0]["frequency_hz"] == pytest.approx(a * 0.3 ** 0.5, rel=0.1)   # EI_flap x 0.3
