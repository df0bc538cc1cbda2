"""`admitgym compare` end to end on a tiny config: 2 tuners x 1 seed, a tiny budget, 2 held-out contexts."""

from __future__ import annotations

import json

import numpy as np
import pytest
import yaml

from admitgym.cli import main as cli
from admitgym.errors import ConfigError
from admitgym.studies.compare import FIGURES, load_compare_config, verdict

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
    for r, res in zip(doc["rows"], doc["results"]):
        b = r["budget_split"]
        assert b["search"] + b["references"] + b["selection"] == r["budget_used"]
        # 2 held-out contexts x 1 replicate is below the rule's evidence: NOT TUNED, whatever the ratios
        assert r["verdict"]["mixed"]["tuned"] is False and "not enough evidence" in r["verdict"]["mixed"]["line"]
        for s, key in (("contact", "contact_vibration"), ("hand", "hand_lag")):
            ev = res["heldout"][s]["evaluation"]["profile"]
            assert ev["contexts_set"] == "heldout" and ev["contexts"] == 2 and ev["replicates"] == 1
            metric = "vibration" if key.endswith("vibration") else "response"
            lr = res["heldout"][s]["log_ratios"][metric]
            assert len(lr) == 2  # exp(mean of the per-context log ratios) is the evaluation's ratio
            assert np.exp(np.mean(list(lr.values()))) == pytest.approx(r[key]["ratio"], rel=1e-9)
    for t in doc["tuners"]:
        assert t["tuned_seeds"] == {"contact": 0, "hand": 0, "mixed": 0}
        assert 0 < t["search_share"] <= 1
    # paired: random - cmaes is minus cmaes - random, on the 2 common contexts, per figure
    assert [p["figure"] for p in doc["paired"]] == [k for k, *_ in FIGURES]
    for p in doc["paired"]:
        ab = {(q["a"], q["b"]): q for q in p["pairs"]}
        assert ab[("random", "cmaes")]["contexts"] == 2
        assert ab[("random", "cmaes")]["mean"] == pytest.approx(-ab[("cmaes", "random")]["mean"])
        below = [t for t in ("random", "cmaes") if all(q["ci_high"] < 0 for q in p["pairs"] if q["a"] == t)]
        assert p["winner"] == (below[0] if below else None)
    md = (out / "comparison.md").read_text()
    assert "| random | 0 | " in md and "| cmaes | 0 | " in md and "Verdict" in md
    assert "search/ref/sel" in md and "verdict (mixed)" in md and "NOT TUNED" in md
    assert "## Paired differences between tuners" in md and "| random - cmaes | 2 |" in md
    assert "Share of the budget spent on search" in md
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
    from admitgym.studies.compare import FIGURES, overall_sentence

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
    from admitgym.studies.compare import EpisodeCache, _heldout_contexts, heldout_plan, score_policy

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
    other = EpisodeCache(1, tmp_path / "cache.pkl", salt="other code version")
    assert other.store == {}  # a cache of other code or settings is not read
    for s in ("contact", "hand"):  # the evaluation's own rows, evidence included, for admitgym.evaluation.verdict
        ev = res[s]["evaluation"]["profile"]
        assert ev["contexts"] == 2 and ev["replicates"] == 1 and ev["contexts_set"] == "heldout"
        assert set(res[s]["log_ratios"]["vibration"].values()) == {0.0}


def test_paired_comparison_finds_a_winner_only_below_zero_against_every_other_tuner():
    from admitgym.studies.compare import paired_comparison

    ctx = [f"c{i}" for i in range(12)]
    rng = np.random.default_rng(0)

    def res(t, seed, shift):
        lr = {c: shift + 0.01 * rng.standard_normal() for c in ctx}
        ho = {s: {"log_ratios": {"vibration": lr, "response": lr}} for s in ("contact", "hand")}
        return {"tuner": t, "seed": seed, "heldout": ho}

    # a is 0.2 (ln) below b and c on every context: below 0 against both
    clear = [res("a", 0, -0.3), res("a", 1, -0.3), res("b", 0, -0.1), res("c", 0, -0.1)]
    p = paired_comparison(clear, ["a", "b", "c"])
    assert all(f["winner"] == "a" for f in p)
    ab = next(q for q in p[0]["pairs"] if q["a"] == "a" and q["b"] == "b")
    assert ab["mean"] == pytest.approx(-0.2, abs=0.02) and ab["ci_high"] < 0
    # a ties with b: no tuner below every other
    tie = [res("a", 0, -0.3), res("b", 0, -0.3), res("c", 0, 0.0)]
    assert all(f["winner"] is None for f in paired_comparison(tie, ["a", "b", "c"]))
