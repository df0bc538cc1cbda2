"""The tuning map report: Markdown and PNGs from a sweep directory, and its rules on synthetic data."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest

from agents.common import HISTORY_COLUMNS
from agents.report import ja_threshold, pareto, stump, trends, write_report
from agents.sweep import FIGURE_COLUMNS, SETTING_COLUMNS, TAIL_COLUMNS


def _episodes(rng: np.random.Generator, n: int, trial_seed: int) -> list[dict]:
    """Synthetic random-search episodes: contact is lost below J/A = 100; J raises vibration, lowers the error."""
    rows = []
    for e in range(n):
        ja = float(np.exp(rng.uniform(np.log(60), np.log(1000))))
        dt = [0.004, 0.008][e % 2]
        cls, k = [("soft", 30000.0), ("stiff", 300000.0)][(e // 2) % 2]
        rows.append(
            {
                "episode": e + 1, "reward": -2.0, "J": 5 * ja, "Js": 5 * ja * rng.uniform(1.1, 10),
                "Jy": 5 * ja * rng.uniform(0.01, 0.9), "H": float(np.exp(rng.uniform(np.log(100), np.log(30000)))),
                "vibration_ratio": 0.3 * (ja / 60) ** 0.5 * rng.uniform(0.8, 1.2),
                "responsiveness_ratio": (ja / 60) ** -0.3 * rng.uniform(0.9, 1.1),
                "contact_losses": int(ja < 100), "violations": 0, "scenario": "contact", "dead_time": dt,
                "bandwidth_hz": 25.0, "stiffness_class": cls, "pole_stiffness": k, "payload": 0.0,
            }
        )  # fmt: skip
    return rows


@pytest.fixture
def fake_sweep(tmp_path: Path) -> Path:
    rng = np.random.default_rng(0)
    out = tmp_path / "sweep"
    scen = ["contact"]
    per = [f"contact_{f}" for f in ("ratio_vibration", "ratio_responsiveness", "contact_losses", "paper_contact_losses",
                                    "cN_ratio_vibration", "cN_ratio_responsiveness")]  # fmt: skip
    cols = [*SETTING_COLUMNS, *FIGURE_COLUMNS, *per, *TAIL_COLUMNS]
    rows = []
    for i, (method, seed) in enumerate([("random", 0), ("random", 1), ("cmaes", 0)]):
        tid = f"{method}-s{seed}-0000000{i}"
        run = out / "trials" / tid / "run"
        run.mkdir(parents=True)
        with (run / "history.csv").open("w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=HISTORY_COLUMNS)
            w.writeheader()
            w.writerows(_episodes(rng, 60, seed))
        hv, hr = [(0.6, 0.95), (1.3, 0.7), (0.4, 1.05)][i]
        rows.append(
            {
                "trial_id": tid, "index": i, "method": method, "seed": seed, "episodes": 60, "status": "ok",
                "attempts": 1, "J": 500.0, "Js": 800.0, "Jy": 20.0, "H": 4000.0, "J_over_A": 100.0,
                "contact_ratio_vibration": hv, "contact_ratio_responsiveness": hr, "contact_contact_losses": 0,
                "contact_paper_contact_losses": 0, "contact_cN_ratio_vibration": 4.0,
                "contact_cN_ratio_responsiveness": 0.9, "heldout_ratio_vibration": hv,
                "heldout_ratio_responsiveness": hr, "heldout_contact_losses": 0, "eval_episodes": 2,
                "profile": f"trials/{tid}/profile.yaml", "run_dir": f"trials/{tid}/run",
            }
        )  # fmt: skip
    with (out / "results.csv").open("w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=cols)
        w.writeheader()
        w.writerows(rows)
    meta = {
        "config": {
            "name": "fake",
            "train": {"env": {"scenarios": scen, "episode_overrides": {"contact": {"duration": 1.6}}}},
            "evaluation": {"scenarios": scen},
        }
    }
    (out / "sweep.json").write_text(json.dumps(meta))
    return out


def test_report_markdown_and_pngs(fake_sweep: Path, tmp_path: Path):
    path = write_report(fake_sweep, tmp_path / "rep", cn=True, log=lambda s: None)
    md = path.read_text()
    for png in ("front_contact.png", "dependence.png", "heldout.png"):
        assert (tmp_path / "rep" / png).stat().st_size > 10_000
        assert f"]({png})" in md
    assert "Keep J/A above" in md  # the synthetic losses sit below J/A = 100
    assert "Table 1" in md and "cN" in md
    assert "random-s1-00000001" in md and "trials/cmaes-s0-00000002/profile.yaml" in md  # profiles on the front
    assert "dominate Table 1" in md


def test_ja_threshold_found_and_refused():
    rng = np.random.default_rng(1)
    ja = np.exp(rng.uniform(np.log(60), np.log(1000), 400))
    th = ja_threshold(ja, (ja < 120).astype(float))
    assert th["supported"] and th["direction"] == "below"
    assert 100 < th["threshold"] < 145 and th["rate_below"] > 0.9 and th["rate_above"] < 0.05
    noise = (rng.uniform(size=400) < 0.3).astype(float)
    assert not ja_threshold(ja, noise)["supported"]
    few = np.zeros(400)
    few[:3] = 1
    res = stump(ja, few)
    assert not res["supported"] and "only 3" in res["why"]


def test_trends_and_pareto():
    rng = np.random.default_rng(2)
    n = 300
    ep = {k: np.exp(rng.uniform(0, 3, n)) for k in ("J", "Js", "Jy", "H")}
    ep["vibration_ratio"] = ep["J"] * rng.uniform(0.9, 1.1, n)
    ep["responsiveness_ratio"] = 1 / ep["J"]
    ep["loss"] = np.zeros(n)
    t = {(r["param"], r["figure"]): r for r in trends(ep)}
    assert t[("J", "vibration")]["verdict"] == "agrees with the paper"
    assert t[("J", "resp. error")]["verdict"] == "agrees with the paper"
    assert t[("H", "vibration")]["verdict"] == "no clear effect"
    x, y = np.array([1.0, 2.0, 3.0, 2.5]), np.array([3.0, 2.0, 1.0, 2.5])
    assert pareto(x, y).tolist() == [0, 1, 2]


def test_report_cli_bad_dir(tmp_path: Path, capsys):
    from admitgym.cli import main

    assert main(["report", "--sweep", str(tmp_path)]) == 2
    assert "no results.csv" in capsys.readouterr().err
