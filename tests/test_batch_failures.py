"""Batches that survive their failures (issue 20, local processes): a case that kills its
worker, one that exceeds its timeout and one that raises, next to good cases; resume by
content; Ctrl-C."""
import json
import os
import signal
import subprocess
import sys
import time

import pandas as pd
import pytest
import yaml
from conftest import REPO

import loads.batch as batch
from loads.cases import load_cases

GOOD = {"turbine": "xrotor", "aero": {"model": "none"},
        "structure": {"blade": {"model": "rigid"}}, "duration_s": 0.5}


def _cases(tmp_path, names, duration=0.5):
    p = tmp_path / "m.yaml"
    p.write_text(yaml.safe_dump({**GOOD, "name": "c", "duration_s": duration,
                                 "sweep": {"wind.speed_m_s": [8.0 + k for k in
                                                              range(len(names))]}}))
    cases = load_cases(p)
    return [c.replace(name=n) for c, n in zip(cases, names)]


@pytest.fixture
def misbehaving(monkeypatch):
    """Cases named die / hang / raise misbehave inside the worker (the forked process
    inherits the patch); the others run."""
    real = batch.run_case

    def run_case(case, folder, progress=False):
        if case.name == "die":
            os._exit(137)                  # as the out-of-memory killer or a segfault
        if case.name == "hang":
            time.sleep(120)
        if case.name == "raise":
            raise RuntimeError("boom")
        return real(case, folder, progress=progress)
    monkeypatch.setattr(batch, "run_case", run_case)


def test_failures_are_isolated_recorded_and_rerun(tmp_path, misbehaving):
    names = ["ok1", "die", "hang", "raise", "ok2"]
    cases = _cases(tmp_path, names)
    out = tmp_path / "out"
    seen = []
    table = batch.run_batch(cases, out, workers=2, timeout_s=8.0, progress=seen.append)
    status = dict(zip(table["case"], table["status"]))
    assert status["ok1"] == status["ok2"] == "completed"
    assert status["die"] == "failed: worker died (exit code 137)"
    assert status["hang"] == "timed out after 8 s"
    assert status["raise"] == "failed: RuntimeError: boom"
    assert list(pd.read_csv(out / "batch.csv")["case"]) == names       # the table is written
    assert any(m.startswith("[5 of 5]") and "left)" in m for m in seen)
    # again: only what did not complete runs
    again = batch.run_batch(cases, out, workers=2, timeout_s=8.0)
    skipped = dict(zip(again["case"], again["skipped"]))
    assert skipped == {"ok1": True, "die": False, "hang": False, "raise": False, "ok2": True}
    # an edited case runs again, an unedited one is skipped
    edited = [c.replace(duration_s=0.3) if c.name == "ok1" else c for c in cases
              if c.name in ("ok1", "ok2")]
    third = batch.run_batch(edited, out, workers=2)
    assert dict(zip(third["case"], third["skipped"])) == {"ok1": False, "ok2": True}
    assert json.loads((out / "ok1" / "summary.json").read_text())["simulated_s"] == \
        pytest.approx(0.3, abs=0.05)
    forced = batch.run_batch(edited, out, workers=2, force=True)
    assert not forced["skipped"].any()


def test_identity_follows_content_and_version(monkeypatch):
    a = {"name": "x", "duration_s": 1.0}
    assert batch.case_identity(a) == batch.case_identity(dict(a))
    assert batch.case_identity(a) != batch.case_identity({**a, "duration_s": 2.0})
    before = batch.case_identity(a)
    monkeypatch.setattr(batch, "package_version", lambda: "9.9.9")
    assert batch.case_identity(a) != before


def test_cases_run_single_threaded():
    d = batch._single_threaded({"name": "x", "structure": {"threads": None}})
    assert d["structure"]["threads"] == 1
    assert batch._single_threaded({"structure": {"threads": 2}})["structure"]["threads"] == 2


def test_ctrl_c_during_a_batch_writes_the_table(tmp_path):
    """SIGINT: the running cases are recorded as interrupted, the queued ones as not run, the
    table is written, exit code 1."""
    p = tmp_path / "m.yaml"
    p.write_text(yaml.safe_dump({**GOOD, "name": "long", "duration_s": 600.0,
                                 "sweep": {"wind.speed_m_s": [8.0, 9.0, 10.0, 11.0]}}))
    out = tmp_path / "out"
    proc = subprocess.Popen([sys.executable, "-m", "loads.cli", "batch", str(p), "--out",
                             str(out), "--workers", "1"], cwd=REPO, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    time.sleep(8.0)                    # the first case is running
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 1 and "Traceback" not in err
    table = pd.read_csv(out / "batch.csv")
    assert len(table) == 4
    assert table["status"].iloc[0].startswith("interrupted")
    assert set(table["status"].iloc[1:]) == {"not run"}
