"""`admitgym compare` end to end on a tiny config: 2 tuners x 1 seed, a tiny budget, 2 held-out contexts."""

from __future__ import annotations

import json

import pytest
import yaml

from admitgym.cli import main as cli
from admitgym.errors import ConfigError
from agents.compare import load_compare_config, verdict

PNG = b"\x89PNG\r\n\x1a\n"


@pytest.fixture
def tiny(tmp_path):
    cfg = {
        "tuners": ["random", "cmaes"],
        "seeds": [0],
        "budget": 30,
        "workers": 2,
        "heldout": {"seeds": 1, "contexts": 2},
        "train": {
            "n_envs": 1,
            "env": {
                "scenarios": ["contact", "hand"],
                "action_space": "wide",
                "episode_overrides": {"contact": {"duration": 1.6}, "hand": {"duration": 2.6}},
            },
            "selection": {"top": 2, "contexts": 2},
            "cmaes": {"popsize": 3, "repeats": 2},
        },
    }
    path = tmp_path / "compare.yaml"
    path.write_text(yaml.safe_dump(cfg))
    return path


def test_compare_runs_scores_on_heldout_contexts_and_resumes(tmp_path, tiny, capsys):
    out = tmp_path / "cmp"
    assert cli(["compare", "--config", str(tiny), "--out", str(out), "--no-progress"]) == 0
    doc = json.loads((out / "comparison.json").read_text())
    assert doc["code_version"] and doc["config"]["budget"] == 30
    assert doc["heldout_episodes"] == 4  # 2 contexts x 2 scenarios x 1 replicate
    assert [(r["tuner"], r["seed"]) for r in doc["rows"]] == [("random", 0), ("cmaes", 0)]
    for r in doc["rows"]:
        assert 0 < r["budget_used"] <= r["budget_limit"] == 30
        for key in ("contact_vibration", "contact_response", "hand_vibration", "hand_lag"):
            iv = r[key]
            assert iv["ci_low"] <= iv["ratio"] <= iv["ci_high"] or iv["ci_low"] != iv["ci_low"]  # NaN: too few
    assert doc["cN"]["contact_vibration"]["ratio"] > 0
    md = (out / "comparison.md").read_text()
    assert "| random | 0 | " in md and "| cmaes | 0 | " in md and "Verdict" in md
    assert (out / "comparison.png").read_bytes()[:8] == PNG
    assert "comparison.md" in capsys.readouterr().out

    # a finished (tuner, seed) is not run again
    stamp = (out / "runs" / "random-0" / "run.json").read_text()
    assert cli(["compare", "--config", str(tiny), "--out", str(out), "--no-progress"]) == 0
    assert (out / "runs" / "random-0" / "run.json").read_text() == stamp


def test_the_verdict_comes_from_the_intervals():
    def row(t, s, lo, hi):
        return {"tuner": t, "seed": s, "v": {"ratio": (lo + hi) / 2, "ci_low": lo, "ci_high": hi}}

    apart = [row("a", 0, 0.7, 0.8), row("a", 1, 0.72, 0.82), row("b", 0, 0.9, 1.1), row("b", 1, 0.85, 1.0)]
    assert verdict(apart, "v")["winner"] == "a"
    assert verdict(apart, "v")["seeds_better_than_table1"] == {"a": 2, "b": 0}
    overlap = [row("a", 0, 0.7, 0.86), row("b", 0, 0.85, 1.0)]
    assert verdict(overlap, "v")["winner"] is None
    from agents.compare import FIGURES, overall_sentence

    assert "a is better" in overall_sentence([{"winner": "a"}] * len(FIGURES))
    mixed = [{"winner": "a"}, {"winner": None}, {"winner": "b"}, {"winner": None}]
    assert overall_sentence(mixed).startswith("**No tuner is better") and "a" in overall_sentence(mixed)


def test_a_bad_compare_config_names_its_key():
    with pytest.raises(ConfigError, match="tuners"):
        load_compare_config({"tuners": ["ppo", "grid"]})
    with pytest.raises(ConfigError, match="budget"):
        load_compare_config({"budget": 0})
    with pytest.raises(ConfigError, match=r"train: .*cmaes\.sigma"):
        load_compare_config({"train": {"cmaes": {"sigma": 1}}})
    cfg = load_compare_config("configs/train/compare.yaml")
    assert cfg["train"]["env"]["action_space"] == "wide" and cfg["seeds"] == [0, 1, 2]
    assert cfg["tuners"] == ["ppo", "sac", "random", "cmaes", "optuna"]


def test_a_policy_is_scored_with_its_own_action_per_heldout_context(tmp_path):
    from admitgym.control.params import LimiterParams
    from agents.compare import EpisodeCache, _heldout_contexts, heldout_plan, score_policy

    cfg = load_compare_config({"heldout": {"seeds": 1, "contexts": 2}})
    plan = heldout_plan(cfg)
    contexts = _heldout_contexts(cfg)
    asked = []

    def policy(ctx):
        asked.append(ctx)
        return LimiterParams.paper()  # Table 1 everywhere: every ratio exactly 1, no extra losses

    cache = EpisodeCache(1, tmp_path / "cache.pkl")
    res = score_policy(policy, plan, contexts, cache)
    assert len(asked) == len({ep.group for ep in plan}) == 4  # one action per held-out context
    assert {c.scenario for c in asked} == {"contact", "hand"}
    for s in ("contact", "hand"):
        iv = res[s]["profile"]
        assert iv["vibration"]["ratio"] == 1.0 and iv["response"]["ratio"] == 1.0
        assert iv["contact_losses"]["diff"] == 0 and iv["violations"]["diff"] == 0
    runs = cache.runs
    assert runs == 2 * len(plan)
    again = EpisodeCache(1, tmp_path / "cache.pkl")
    assert score_policy(policy, plan, contexts, again) == res and again.runs == 0  # from the file: no rollout
