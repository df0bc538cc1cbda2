"""Sweeps on a local Ray instance: the table, resume, a killed trial retried, evaluate --ray against local."""

from __future__ import annotations

import copy
import csv
import json
import shutil
from pathlib import Path

import pytest
import yaml

ray = pytest.importorskip("ray")

from admitgym import profile as prof  # noqa: E402
from agents.sweep import columns, expand, load_results, load_sweep_config, run_sweep  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
TINY = ROOT / "configs" / "sweep" / "tiny.yaml"


@pytest.fixture(scope="module")
def local_ray():
    """One local Ray instance for the module (starting Ray takes seconds)."""
    ray.init(address="local", num_cpus=2, include_dashboard=False, log_to_driver=False)
    yield
    ray.shutdown()


@pytest.fixture(scope="module")
def tiny_sweep(local_ray, tmp_path_factory):
    out = tmp_path_factory.mktemp("sweep") / "tiny"
    logs: list[str] = []
    summary = run_sweep(TINY, out, log=logs.append)
    return out, summary, logs


def _tiny(**changes) -> dict:
    cfg = yaml.safe_load(TINY.read_text())
    cfg = copy.deepcopy(cfg)
    cfg.update(changes)
    return cfg


def test_expand_grid_and_samples():
    cfg = _tiny(
        grid=[{"method": ["random"], "seed": {"range": [0, 3]}}, {"method": ["cmaes"], "env.weights.vibration": [2.0]}],
        sample={"n": 2, "seed": 0, "space": {"random.repeats": {"randint": [1, 3]}}},
    )
    specs = expand(load_sweep_config(cfg))
    assert len(specs) == (3 + 1) * 2
    assert len({s["trial_id"] for s in specs}) == len(specs)
    assert [s["index"] for s in specs] == list(range(len(specs)))
    assert all(1 <= s["config"]["random"]["repeats"] <= 3 for s in specs)
    assert specs[-1]["config"]["env"]["weights"] == {"vibration": 2.0}
    # ids depend on the settings only, so a resumed sweep finds its trials again
    assert [s["trial_id"] for s in expand(load_sweep_config(cfg))] == [s["trial_id"] for s in specs]
    assert "env.weights.vibration" in columns(specs) and "random.repeats" in columns(specs)


def test_context_axis_restricts_training_contexts():
    specs = expand(load_sweep_config(_tiny(grid={"method": ["random"], "context.stiffness_class": ["stiff"]})))
    env = yaml.safe_load(specs[0]["env_config"])
    assert list(env["contexts"]["train"]["stiffness_class"]) == ["stiff"]
    assert env["contexts"]["heldout"]["stiffness_class"].keys() >= {"soft", "stiff"}


def test_bad_config_names_the_key():
    from admitgym.errors import ConfigError

    with pytest.raises(ConfigError, match="unknown key 'gird'"):
        load_sweep_config({"gird": {}})
    with pytest.raises(ConfigError, match=r"grid\.method"):
        expand(load_sweep_config(_tiny(grid={"method": ["annealing"]})))
    with pytest.raises(ConfigError, match="nosuch"):
        expand(load_sweep_config(_tiny(grid={"nosuch.key": [1]})))


def test_tiny_sweep_table(tiny_sweep):
    out, summary, logs = tiny_sweep
    specs = expand(load_sweep_config(TINY))
    assert summary["ok"] == len(specs) == 4 and not summary["failed"]
    with (out / "results.csv").open(newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert [r["trial_id"] for r in rows] == [s["trial_id"] for s in specs]  # one row per trial, in order
    assert {r["method"] for r in rows} == {"random", "cmaes"} and {r["seed"] for r in rows} == {"0", "1"}
    for r in rows:
        assert r["status"] == "ok" and r["episodes"] == "4" and r["context_set"] == "train"
        assert float(r["contact_ratio_vibration"]) > 0 and float(r["contact_ratio_responsiveness"]) > 0
        from agents.evaluation import DEFAULT_SEEDS

        assert int(r["eval_episodes"]) == 2 * DEFAULT_SEEDS  # 2 held-out contexts x the evaluation's seeds
        p = prof.load(out / r["profile"])
        assert p.params.J[0] == pytest.approx(float(r["J"]))
        hist = (out / r["run_dir"] / "history.csv").read_text().splitlines()
        best = json.loads((out / r["run_dir"] / "best.json").read_text())
        # the 4 episodes of the budget count Table 1's references and the selection too
        assert len(hist) == 1 + best["budget"]["search"] and best["budget"]["total"] <= 4
        assert best["method"] == r["method"]
    assert sum("ok" in line for line in logs) >= 4


def test_resume_runs_only_the_missing_trial(tiny_sweep, tmp_path):
    out0, _, _ = tiny_sweep
    out = tmp_path / "tiny"
    shutil.copytree(out0, out)
    rows = load_results(out)
    gone = rows[1]["trial_id"]
    with (out / "results.csv").open(newline="") as fh:
        lines = fh.read().splitlines()
    (out / "results.csv").write_text("\n".join(line for line in lines if not line.startswith(gone)) + "\n")
    shutil.rmtree(out / "trials" / gone)
    before = {r["trial_id"]: (out / r["profile"]).stat().st_mtime_ns for r in rows if r["trial_id"] != gone}
    logs: list[str] = []
    summary = run_sweep(TINY, out, resume=True, log=logs.append)
    assert summary["ran"] == 1 and summary["skipped_done"] == 3
    assert next(line for line in logs if ": ok" in line).split()[1].rstrip(":") == gone
    after = load_results(out)
    assert [r["trial_id"] for r in after] == [r["trial_id"] for r in rows]
    assert {t: (out / "trials" / t / "profile.yaml").stat().st_mtime_ns for t in before} == before
    # without --resume an existing sweep is not overwritten
    from admitgym.errors import AdmitgymError

    with pytest.raises(AdmitgymError, match="--resume"):
        run_sweep(TINY, out, log=logs.append)


def test_killed_trial_is_reported_and_retried(local_ray, tmp_path):
    cfg = _tiny(grid={"method": ["random"], "seed": [0, 1]}, testing={"crash_first_attempt": [1]})
    logs: list[str] = []
    summary = run_sweep(cfg, tmp_path / "crash", log=logs.append)
    assert summary["ok"] == 2 and not summary["failed"]
    crashed = expand(load_sweep_config(cfg))[1]["trial_id"]
    assert any(crashed in line and "attempt 1 failed" in line and "died" in line for line in logs), logs
    rows = {r["trial_id"]: r for r in load_results(tmp_path / "crash")}
    assert rows[crashed]["attempts"] == 2 and rows[crashed]["status"] == "ok"


def test_failed_trial_skipped_after_retries(local_ray, tmp_path):
    cfg = _tiny(
        grid={"method": ["random"], "seed": [0]},
        testing={"crash_first_attempt": [0]},
        failures={"max_retries": 0, "on_failure": "skip"},
    )
    logs: list[str] = []
    summary = run_sweep(cfg, tmp_path / "skip", log=logs.append)
    assert summary["ok"] == 0 and summary["failed"][0]["attempts"] == 1
    (row,) = load_results(tmp_path / "skip")
    assert row["status"] == "failed" and "died" in row["error"]


def test_evaluate_on_ray_matches_local(local_ray):
    from admitgym import distributed
    from admitgym.control.params import LimiterParams
    from agents.evaluation import evaluate, plan_episodes

    params = LimiterParams.paper().replace(J=400.0)
    plan = plan_episodes(["contact"], 2, "heldout", 3, {"duration": 1.5})
    local = evaluate(params, plan, progress=False)
    with distributed.ray_map() as map_fn:
        remote = evaluate(params, plan, progress=False, map_fn=map_fn)
    assert remote == local


def test_cli_sweep_without_ray_says_how_to_install(monkeypatch, capsys, tmp_path):
    import builtins

    from admitgym.cli import main

    real = builtins.__import__

    def no_ray(name, *args, **kwargs):
        if name == "ray" or name.startswith("ray."):
            raise ImportError("No module named 'ray'")
        return real(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_ray)
    assert main(["sweep", "--config", str(TINY), "--out", str(tmp_path / "x")]) == 2
    err = capsys.readouterr().err
    assert "pip install 'admitgym[ray]'" in err


def test_cli_evaluate_ray_identical_to_local(local_ray, tmp_path):
    from admitgym.cli import main

    profile = ROOT / "configs" / "profiles" / "paper-table1.yaml"
    common = ["evaluate", "--profile", str(profile), "--scenario", "contact", "--set", "duration=1.5"]
    common += ["--contexts", "heldout", "--episodes", "2", "--seed", "5"]
    assert main([*common, "--json", str(tmp_path / "local.json")]) == 0
    assert main([*common, "--ray", "--json", str(tmp_path / "ray.json")]) == 0
    local = json.loads((tmp_path / "local.json").read_text())
    remote = json.loads((tmp_path / "ray.json").read_text())
    assert remote["contact"] == local["contact"]


def test_report_from_the_tiny_sweep(tiny_sweep, tmp_path):
    from agents.report import write_report

    out, _, _ = tiny_sweep
    path = write_report(out, tmp_path / "report", cn=False, log=lambda s: None)
    md = path.read_text()
    assert "# Tuning map: sweep `tiny`" in md and "## Tuning rules the data support" in md
    assert "do not support" in md  # 16 episodes are too few for a J/A threshold, and the report says so
    for png in ("front_contact.png", "dependence.png", "heldout.png"):
        assert (tmp_path / "report" / png).exists()


def test_unreachable_address_is_one_line_error(tmp_path, capsys):
    from admitgym.cli import main

    assert main(["sweep", "--config", str(TINY), "--out", str(tmp_path / "x"), "--address", "127.0.0.1:1"]) == 2
    assert "no Ray head answers" in capsys.readouterr().err
    assert not (tmp_path / "x").exists()


def test_half_written_row_is_not_a_finished_trial(tiny_sweep, tmp_path):
    from agents.sweep import read_results

    out0, _, _ = tiny_sweep
    out = tmp_path / "cut"
    shutil.copytree(out0, out)
    text = (out / "results.csv").read_text()
    (out / "results.csv").write_text(text[: len(text) - 40])  # the driver died while appending the last row
    rows = read_results(out)
    assert len(rows) == 3 and all(r["status"] == "ok" for r in rows)
