"""Sweeps on Ray Tune: the search space, a tiny sweep, a killed trial retried, resume, evaluate --ray.

Failures are injected by the tests' own trainables (wrappers of :func:`admitgym.studies.sweep.run_trial`), never by the
production code. Ray runs as one local instance for the module and is shut down after it.
"""

from __future__ import annotations

import copy
import csv
import json
import os
import signal
from pathlib import Path

import pytest
import yaml

ray = pytest.importorskip("ray")
pytest.importorskip("ray.tune")

from admitgym import profile as prof  # noqa: E402
from admitgym.errors import AdmitgymError, ConfigError  # noqa: E402
from admitgym.studies import sweep as sw  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
TINY = ROOT / "configs" / "sweep" / "tiny.yaml"


@pytest.fixture(scope="module")
def local_ray():
    """One local Ray instance for the module, 1 CPU per trial, shut down afterwards (no process left)."""
    ray.init(address="local", num_cpus=2, include_dashboard=False, log_to_driver=False)
    yield
    ray.shutdown()


def _tiny(**changes) -> dict:
    cfg = copy.deepcopy(yaml.safe_load(TINY.read_text()))
    cfg.update(changes)
    return cfg


def _small(seeds: list[int]) -> dict:
    """Random search only, 4 tuning episodes (Table 1's reference and the selection counted in them) and 1
    held-out episode per trial: a few seconds each."""
    cfg = _tiny(grid={"method": ["random"], "seed": seeds})
    cfg["train"]["episodes"] = 4
    cfg["evaluation"]["episodes"] = 1
    return cfg


@pytest.fixture(scope="module")
def tiny_sweep(local_ray, tmp_path_factory):
    out = tmp_path_factory.mktemp("sweep") / "tiny"
    logs: list[str] = []
    summary = sw.run_sweep(TINY, out, log=logs.append)
    return out, summary, logs


def test_grid_and_samples_become_tunes_search_space():
    cfg = sw.load_sweep_config(
        _tiny(
            grid=[
                {"method": ["random"], "seed": {"range": [0, 3]}},
                {"method": ["cmaes"], "env.weights.vibration": [2.0]},
            ],
            sample={"n": 2, "seed": 0, "space": {"random.repeats": {"randint": [1, 3]}}},
        )
    )
    points = sw.grid_points(cfg)
    assert points == [{"method": "random", "seed": s} for s in range(3)] + [
        {"method": "cmaes", "env.weights.vibration": 2.0}
    ]
    space = sw.param_space(cfg)
    assert space["grid"] == {"grid_search": points}
    assert (space["sample"]["random.repeats"].lower, space["sample"]["random.repeats"].upper) == (1, 4)
    spec = sw.trial_spec(cfg, {"grid": points[3], "sample": {"random.repeats": 3}})
    assert spec["config"]["env"]["weights"] == {"vibration": 2.0} and spec["config"]["random"]["repeats"] == 3
    assert spec["row"]["w_vibration"] == 2.0 and spec["num_cpus"] == 1.0


def test_optuna_search_takes_the_distributions():
    cfg = sw.load_sweep_config(
        _tiny(grid={"method": ["cmaes"]}, search="optuna", num_samples=3,
              sample={"space": {"cmaes.sigma0": {"loguniform": [0.1, 0.5]}}})
    )  # fmt: skip
    space = sw.param_space(cfg)
    assert space["grid"] == {"method": "cmaes"} and (space["sample"]["cmaes.sigma0"].lower == 0.1)
    with pytest.raises(ConfigError, match="one value per grid key"):
        sw.load_sweep_config({**cfg, "grid": {"method": ["cmaes", "random"]}})


def test_context_axis_restricts_training_contexts():
    cfg = sw.load_sweep_config(_tiny(grid={"method": ["random"], "context.stiffness_class": ["stiff"]}))
    env = yaml.safe_load(sw.trial_spec(cfg, {"grid": sw.grid_points(cfg)[0], "sample": {}})["env_config"])
    assert list(env["contexts"]["train"]["stiffness_class"]) == ["stiff"]
    assert env["contexts"]["heldout"]["stiffness_class"].keys() >= {"soft", "stiff"}


def test_bad_config_names_the_key():
    with pytest.raises(ConfigError, match="unknown key 'gird'"):
        sw.load_sweep_config({"gird": {}})
    with pytest.raises(ConfigError, match=r"grid\.method"):
        sw.load_sweep_config(_tiny(grid={"method": ["annealing"]}))
    with pytest.raises(ConfigError, match="nosuch"):
        sw.load_sweep_config(_tiny(grid={"nosuch.key": [1]}))
    with pytest.raises(ConfigError, match="max_retries must be 0"):
        sw.load_sweep_config(_tiny(failures={"max_retries": 1, "on_failure": "stop"}))
    with pytest.raises(ConfigError, match="search must be grid or optuna"):
        sw.load_sweep_config(_tiny(search="hyperband"))


def test_tiny_sweep_table(tiny_sweep):
    out, summary, logs = tiny_sweep
    assert summary["ok"] == summary["trials"] == 4 and not summary["failed"]
    with (out / "results.csv").open(newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert [(r["method"], r["seed"]) for r in rows] == [(m, s) for m in ("random", "cmaes") for s in ("0", "1")]
    from admitgym.evaluation.episodes import DEFAULT_SEEDS

    for r in rows:
        assert r["status"] == "ok" and r["attempts"] == "1" and r["episodes"] == "4" and r["context_set"] == "train"
        assert float(r["contact_ratio_vibration"]) > 0 and float(r["heldout_ratio_responsiveness"]) > 0
        assert int(r["eval_episodes"]) == 2 * DEFAULT_SEEDS  # 2 held-out contexts x the evaluation's seeds
        assert prof.load(out / r["profile"]).params.J[0] == pytest.approx(float(r["J"]))
        hist = (out / r["run_dir"] / "history.csv").read_text().splitlines()
        best = json.loads((out / r["run_dir"] / "best.json").read_text())
        # the 4 episodes of the budget count Table 1's references and the selection too
        assert len(hist) == 1 + best["budget"]["search"] and best["budget"]["total"] <= 4
        assert best["method"] == r["method"]
    assert sum(": ok (" in line for line in logs) == 4


def test_killed_trial_is_retried_and_a_failing_one_recorded(local_ray, tmp_path):
    """Seed 1's worker dies on its first attempt (retried, then ok); seed 2 raises on every attempt (failed)."""
    marker = tmp_path / "seed1-killed"

    def trainable(config, sweep):  # pickled by value: the workers need not import this test module
        seed = config["grid"]["seed"]
        if seed == 1 and not marker.exists():
            marker.write_text("killed once")
            os._exit(17)
        if seed == 2:
            raise RuntimeError("injected failure")
        sw.run_trial(config, sweep)

    logs: list[str] = []
    summary = sw.run_sweep(_small([0, 1, 2]), tmp_path / "crash", log=logs.append, trainable=trainable)
    assert summary["ok"] == 2 and [f["attempts"] for f in summary["failed"]] == [2]
    rows = {r["seed"]: r for r in sw.load_results(tmp_path / "crash")}
    assert rows[1]["status"] == "ok" and rows[1]["attempts"] == 2 and rows[0]["attempts"] == 1
    assert rows[2]["status"] == "failed" and "injected failure" in rows[2]["error"]
    assert any("attempt 1 failed" in line and "died" in line for line in logs), logs


def test_resume_after_interruption_runs_only_the_unfinished_trials(local_ray, tmp_path):
    """The driver gets SIGINT (as from Ctrl-C) while seed 2 runs; --resume completes the sweep."""
    marker, driver = tmp_path / "interrupted", os.getpid()

    def trainable(config, sweep):
        if config["grid"]["seed"] == 2 and not marker.exists():
            marker.write_text("interrupted")
            os.kill(driver, signal.SIGINT)
            import time

            time.sleep(60)  # still running when Tune stops
        sw.run_trial(config, sweep)

    out = tmp_path / "sweep"
    cfg = _small([0, 1, 2])
    cfg["resources"] = {"num_cpus": 2}  # one trial at a time: seeds 0 and 1 finish before seed 2 starts
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)  # Ctrl-C as a terminal delivers it
    try:
        first = sw.run_sweep(cfg, out, log=lambda s: None, trainable=trainable)
    finally:
        signal.signal(signal.SIGINT, previous)
    assert first["ok"] == 2 and marker.exists()
    done = {r["trial_id"]: (out / r["profile"]).stat().st_mtime_ns for r in sw.load_results(out) if r["status"] == "ok"}
    with pytest.raises(AdmitgymError, match="--resume"):
        sw.run_sweep(cfg, out, log=lambda s: None)
    second = sw.run_sweep(cfg, out, resume=True, log=lambda s: None, trainable=trainable)
    assert second["ok"] == 3 and second["ran"] == 1 and second["skipped_done"] == 2
    assert {t: (out / r["profile"]).stat().st_mtime_ns for t, r in ((r["trial_id"], r) for r in sw.load_results(out))
            if t in done} == done  # fmt: skip


def test_optuna_search_proposes_from_the_space(local_ray, tmp_path):
    """search: optuna runs num_samples trials, each drawn from sample.space, with the grid's fixed settings."""

    def trainable(config, sweep):  # no tuning: a figure of the drawn value, reported with a checkpoint
        import tempfile

        from ray import tune

        sigma = config["sample"]["cmaes.sigma0"]
        assert config["grid"] == {"method": "cmaes"} and 0.1 <= sigma <= 0.5
        row = {"train_reward": -((sigma - 0.3) ** 2), "train_vibration_ratio": 1.0, "train_responsiveness_ratio": 1.0}
        tune.report(row, checkpoint=tune.Checkpoint.from_directory(tempfile.mkdtemp()))

    cfg = _tiny(grid={"method": ["cmaes"]}, search="optuna", num_samples=3, sample={"seed": 0, "space": {
        "cmaes.sigma0": {"loguniform": [0.1, 0.5]}}})  # fmt: skip
    summary = sw.run_sweep(cfg, tmp_path / "optuna", log=lambda s: None, trainable=trainable)
    rows = sw.load_results(tmp_path / "optuna")
    assert summary["ok"] == 3 and len({r["cmaes.sigma0"] for r in rows}) == 3
    assert all(r["train_reward"] == pytest.approx(-((r["cmaes.sigma0"] - 0.3) ** 2)) for r in rows)


def test_evaluate_on_ray_matches_local(local_ray):
    from admitgym import distributed
    from admitgym.control.params import LimiterParams
    from admitgym.evaluation.episodes import evaluate, plan_episodes

    params = LimiterParams.paper().replace(J=400.0)
    plan = plan_episodes(["contact"], 2, "heldout", 3, {"duration": 1.5})
    local = evaluate(params, plan, progress=False)
    with distributed.ray_map() as map_fn:
        remote = evaluate(params, plan, progress=False, map_fn=map_fn)
    assert remote == local


def test_cli_sweep_without_ray_says_how_to_install(no_ray, capsys, tmp_path):
    from admitgym.cli import main

    assert main(["sweep", "--config", str(TINY), "--out", str(tmp_path / "x")]) == 2
    assert "pip install 'admitgym[ray]'" in capsys.readouterr().err


def test_unreachable_address_is_one_line_error(tmp_path, capsys):
    from admitgym.cli import main

    assert main(["sweep", "--config", str(TINY), "--out", str(tmp_path / "x"), "--address", "127.0.0.1:1"]) == 2
    assert "no Ray head answers" in capsys.readouterr().err
    assert not (tmp_path / "x").exists()


def test_report_from_the_tiny_sweep(tiny_sweep, tmp_path):
    from admitgym.studies.report import write_report

    out, _, _ = tiny_sweep
    md = write_report(out, tmp_path / "report", cn=False, log=lambda s: None).read_text()
    assert "# Tuning map: sweep `tiny`" in md and "## Tuning rules the data support" in md
    assert "do not support" in md  # 16 episodes are too few for a J/A threshold, and the report says so
    assert "picked by their tuning figures" in md
    for png in ("front_contact.png", "dependence.png", "heldout.png"):
        assert (tmp_path / "report" / png).exists()
