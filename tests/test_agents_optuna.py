"""The Optuna tuner: its search space gives only valid sets, its study resumes, its front is picked from."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest

from admitgym.control.params import LimiterParams
from admitgym.errors import ConfigError
from agents.optuna_tuner import UNIT_KEYS, params_from_unit, parse_target, unit_from_params


def test_every_point_of_the_unit_space_is_a_valid_set_and_table1_is_inside():
    rng = np.random.default_rng(0)
    corners = [np.array([(k >> b) & 1 for b in range(4)], float) for k in range(16)]
    for u in [*corners, *rng.uniform(0, 1, (500, 4))]:
        p = params_from_unit(dict(zip(UNIT_KEYS, u)))  # LimiterParams validates Jy < J < Js and eq. (32)
        assert p.Jy < p.J < p.Js and p.P >= p.A / p.J - p.T and p.H >= 1 / p.P
    u = unit_from_params(LimiterParams.paper())
    assert all(0 < v < 1 for v in u.values())
    q = params_from_unit(u)
    assert (q.J, q.Js, q.Jy, q.H, q.P) == pytest.approx((300.0, 500.0, 30.0, 3000.0, 0.015))
    low = params_from_unit(dict(zip(UNIT_KEYS, [0.0, 0.5, 0.5, 0.5])))
    assert low.J == pytest.approx(100.0) and low.P > 0.015  # below Table 1's J floor, P grows to keep eq. (32)


def test_targets_parse_or_name_the_bad_part():
    assert parse_target("hand_lag<=1.1, contact_vibration>=0.2") == [
        ("hand_lag", "<=", 1.1), ("contact_vibration", ">=", 0.2)]  # fmt: skip
    for bad, msg in [("hand_lag<1.1", "expected"), ("nope<=1", "unknown column"), ("hand_lag<=x", "not a number")]:
        with pytest.raises(ConfigError, match=msg):
            parse_target(bad)


def _tiny_config(tmp_path):
    return {
        "seed": 0, "episodes": 12, "n_envs": 1,
        "env": {"scenarios": ["contact", "hand"],
                "episode_overrides": {"contact": {"duration": 2.2}, "hand": {"duration": 2.8}}},
        "optuna": {"contexts": 2, "batch": 2, "population": 4}, "selection": {"top": 2, "contexts": 2},
    }  # fmt: skip


def test_a_study_writes_its_front_resumes_and_export_picks_from_it(tmp_path):
    import optuna

    import agents
    from admitgym.cli import main as cli

    out = tmp_path / "opt"
    best = agents.tune("optuna", _tiny_config(tmp_path), out, progress=False)
    for f in ("front.csv", "front.png", "study.db", "history.csv", "best.json", "run.json"):
        assert (out / f).exists(), f
    from agents.selection import reserve

    sel = reserve(agents.load_config({**_tiny_config(tmp_path), "episodes": 12}))
    assert sel == 1 * (2 + 1)  # a quarter of 12 episodes: 1 context x (2 candidates + Table 1)
    assert best["n_trials"] == 1 + (12 - sel - 2) // 2  # references (2) and selection come off the budget
    assert best["budget"]["total"] <= 12
    rows = list(csv.DictReader((out / "front.csv").open()))
    assert rows and all(float(r["vibration_ci_low"]) <= float(r["vibration"]) <= float(r["vibration_ci_high"])
                        for r in rows)  # fmt: skip
    study = optuna.load_study(study_name=best["study"]["name"], storage=f"sqlite:///{out / 'study.db'}")
    assert study.trials[0].user_attrs.get("table1") and study.trials[0].params == pytest.approx(
        unit_from_params(LimiterParams.paper()))  # fmt: skip
    again = agents.tune("optuna", _tiny_config(tmp_path), out, episodes=16, progress=False)  # resumes
    assert again["study"]["name"] == best["study"]["name"]  # the name does not depend on the budget
    sel16 = reserve(agents.load_config({**_tiny_config(tmp_path), "episodes": 16}))
    assert again["n_trials"] == 1 + (16 - sel16 - 2) // 2
    assert sum(bool(t.user_attrs.get("table1")) for t in optuna.load_study(
        study_name=best["study"]["name"], storage=f"sqlite:///{out / 'study.db'}").trials) == 1  # fmt: skip
    prof = tmp_path / "p.yaml"
    assert cli(["export", "--run", str(out), "--out", str(prof), "--front-point", "0", "--no-evaluate"]) == 0
    from admitgym import profile

    p = profile.load(prof)
    assert p.provenance["front_point"]["point"] == 0 and not p.provenance["tuned"]
    assert json.loads((out / "run.json").read_text())["code_version"]
    assert cli(["export", "--run", str(out), "--out", str(prof), "--front-point", "99", "--no-evaluate"]) == 2


def test_front_csv_says_its_intervals_are_on_training_contexts(tmp_path):
    import agents

    out = tmp_path / "opt"
    agents.tune("optuna", _tiny_config(tmp_path), out, progress=False)
    rows = list(csv.DictReader((out / "front.csv").open()))
    assert rows and all("training contexts" in r["evaluated_on"] and "not held out" in r["evaluated_on"] for r in rows)


def test_ctrl_c_stops_a_study_and_its_workers_at_once(tmp_path):
    """Ctrl-C reaches the whole process group; workers die mid-rollout, and the tuner must not wait for them."""
    import os
    import signal
    import subprocess
    import sys
    import time

    import yaml

    cfg = {
        **_tiny_config(tmp_path),
        "n_envs": 2,
        "episodes": 400,
        "optuna": {"contexts": 2, "batch": 4, "population": 4},
    }
    path = tmp_path / "cfg.yaml"
    path.write_text(yaml.safe_dump(cfg))
    out = tmp_path / "opt"
    proc = subprocess.Popen(
        [sys.executable, "-m", "admitgym", "tune", "--method", "optuna", "--config", str(path), "--out", str(out),
         "--no-progress"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, start_new_session=True, env={**os.environ},
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),  # as a terminal's Ctrl-C finds it
    )  # fmt: skip
    t0 = time.perf_counter()
    while not (out / "history.csv").exists() or (out / "history.csv").stat().st_size < 200:
        assert proc.poll() is None, proc.stderr.read().decode()
        assert time.perf_counter() - t0 < 120
        time.sleep(0.5)
    os.killpg(proc.pid, signal.SIGINT)
    try:
        proc.wait(timeout=30)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        pytest.fail("the interrupted study did not stop within 30 s")
    assert proc.returncode == 130, proc.stderr.read().decode()
    time.sleep(1.0)
    ps = subprocess.run(["ps", "-o", "stat=,args=", "-g", str(proc.pid)], capture_output=True, text=True).stdout
    alive = [line for line in ps.splitlines() if line.strip() and not line.strip().startswith("Z")]
    assert not alive, alive  # no worker left running in the group (exited ones may wait to be reaped)


def test_a_two_mode_study_searches_schedules_and_export_writes_a_two_mode_profile(tmp_path):
    """optuna.schedule two_mode: trial 0 is Table 1 in both sets (objectives exactly 1), every trial a valid
    schedule with six constraints, the front in the schedule's columns, and export writes a schema-2 profile."""
    import optuna

    import agents
    from admitgym import profile
    from admitgym.cli import main as cli
    from agents.study_space import TwoMode

    cfg = {**_tiny_config(tmp_path), "episodes": 16}
    cfg["optuna"] = {**cfg["optuna"], "schedule": "two_mode"}
    out = tmp_path / "two"
    best = agents.tune("optuna", cfg, out, progress=False)
    study = optuna.load_study(study_name=best["study"]["name"], storage=f"sqlite:///{out / 'study.db'}")
    assert study.user_attrs["schedule"] == "two_mode"
    assert study.user_attrs["objectives"] == ["contact_vibration_ratio", "hand_lag_ratio"]
    t0 = study.trials[0]
    assert t0.user_attrs["table1"] and t0.values == [1.0, 1.0]  # Table 1 against itself, on each scenario
    for tr in study.trials:
        assert len(tr.user_attrs["constraints"]) == 6
        TwoMode(LimiterParams.paper()).from_record(tr.user_attrs["params"])  # a valid schedule (else raises)
    header = next(csv.reader((out / "front.csv").open()))
    assert {"low_J", "high_J", "threshold_on", "threshold_off", "dwell", "hand_lag_ci_high"} <= set(header)
    assert "schedule" in best and len(best["schedule"]["sets"]) == 2
    path = tmp_path / "two.yaml"
    assert cli(["export", "--run", str(out), "--out", str(path), "--no-evaluate"]) == 0
    p = profile.load(path)
    assert p.version == 2 and p.set_names == ("low_force", "high_force")
    assert p.schedule.to_dict()["dwell"] == best["schedule"]["dwell"]
    assert cli(["export", "--run", str(out), "--out", str(path), "--front-point", "0", "--no-evaluate"]) == 0
    assert profile.load(path).version == 2
