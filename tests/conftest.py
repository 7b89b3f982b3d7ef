"""Shared fixtures."""
from pathlib import Path

import pytest

from turbines import load_turbine, save_turbine

REPO = Path(__file__).resolve().parents[1]
SHARED = REPO.parent / "shared"
MINI = REPO / "docs" / "examples" / "mini-hawt"


def cli_error(argv, capsys):
    """(exit code, stderr lines) of ``flexrotor argv``; argparse's usage errors exit
    themselves."""
    from loads.cli import main
    try:
        rc = main(argv)
    except SystemExit as exc:
        rc = exc.code
    return rc, capsys.readouterr().err.strip().splitlines()


@pytest.fixture(scope="session")
def iwt():
    return load_turbine("iwt-7.5-164")


@pytest.fixture(scope="session")
def iwt_reduced():
    return load_turbine("iwt-7.5-164", "reduced-stiffness")


@pytest.fixture
def mini_copy(tmp_path):
    """A writable copy of the worked example (resolved and re-saved)."""
    folder = tmp_path / "mini"
    save_turbine(load_turbine(MINI), folder)
    return folder
