"""`admitgym evaluate` and `admitgym export` end to end."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from admitgym import profile as prof
from admitgym.control import LimiterParams

ROOT = Path(__file__).resolve().parents[1]


def admitgym(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "admitgym", *args], capture_output=True, text=True, timeout=600)


def test_evaluate_json_has_the_contract_layout_and_paper_equals_itself():
    r = admitgym(
        "evaluate", "--profile", str(ROOT / "configs/profiles/paper-table1.yaml"), "--scenario", "contact",
        "--set", "duration=2.5", "--json", "-",
    )  # fmt: skip
    assert r.returncode == 0, r.stderr
    doc = json.loads(r.stdout)
    rows = doc["contact"]
    assert set(rows) == {"profile", "paper", "cN"}
    for who in rows.values():
        assert {"vibration", "responsiveness", "contact_losses", "violations"} <= set(who)
    assert rows["profile"]["vibration"] == rows["paper"]["vibration"]  # same profile, same seed
    assert rows["cN"]["vibration"] != rows["paper"]["vibration"]  # a different controller, a different run
    assert doc["settings"]["code_version"].startswith("0.")


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--set", "servo.bogus=1"], "servo.bogus"),
        (["--set", "servo.dead_time=-1"], "servo.dead_time"),
        (["--profile", "missing.yaml"], "no such profile"),
    ],
)
def test_evaluate_errors_are_one_line(args, message):
    base = ["evaluate", "--profile", str(ROOT / "configs/profiles/paper-table1.yaml"), "--scenario", "contact"]
    if args[0] == "--profile":
        base = ["evaluate", "--scenario", "contact"]
    r = admitgym(*base, *args)
    assert r.returncode == 2 and message in r.stderr and "Traceback" not in r.stderr


def test_export_writes_a_loadable_profile_with_provenance(tmp_path):
    run = tmp_path / "run"
    run.mkdir()
    params = LimiterParams.paper().replace(J=450.0, Js=900.0, Jy=20.0, H=4000.0)
    (run / "best.json").write_text(json.dumps({"params": params.to_dict(), "method": "cmaes", "reward": -1.7}))
    (run / "run.json").write_text(json.dumps({"method": "cmaes", "config": {"seed": 5}, "seed": 5}))
    out = tmp_path / "p.yaml"
    r = admitgym("export", "--run", str(run), "--out", str(out), "--no-evaluate")
    assert r.returncode == 0, r.stderr
    p = prof.load(out)
    assert p.params.joint(0) == params
    assert p.provenance["seed"] == 5 and len(p.provenance["config_hash"]) == 64
    assert p.provenance["code_version"].startswith("0.")
    r = admitgym("export", "--run", str(tmp_path / "nope"), "--out", str(out))
    assert r.returncode == 2 and "no such run directory" in r.stderr
    assert prof.load(out) == p  # the earlier file is intact
