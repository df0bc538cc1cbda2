"""The training config: defaults filled in, the shipped configs valid, a bad key named."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from admitgym.configio import config_hash
from admitgym.errors import ConfigError
from agents.train_config import TRAIN_CONFIG_DIR, load_config, validate_config


def test_defaults_are_filled_and_the_shipped_configs_validate():
    cfg = validate_config({"episodes": 5})
    assert cfg["episodes"] == 5 and cfg["algo"] == "ppo" and cfg["ppo"]["gamma"] == 0.0
    for name in ("quick", "full"):
        c = load_config(f"configs/train/{name}.yaml")
        assert c["n_envs"] == 2 and c["episodes"] >= 600
    shipped = sorted(Path("configs/train").glob("*.yaml"))
    assert len(shipped) >= 6
    for path in shipped:  # every shipped training config loads (compare.yaml is a comparison's own schema)
        if path.name != "compare.yaml":
            load_config(path)
    two = load_config("configs/train/two-mode.yaml")
    assert two["optuna"]["schedule"] == "two_mode" and two["optuna"]["response_bound"] == 1.0
    assert config_hash(cfg) == config_hash(json.loads(json.dumps(cfg)))
    assert config_hash(cfg) != config_hash({**cfg, "seed": 1})


@pytest.mark.parametrize(
    "data, key",
    [
        ({"episodez": 3}, "episodez"),
        ({"ppo": {"n_step": 3}}, "ppo.n_step"),
        ({"env": {"weights": {"vib": 1.0}}}, "env.weights.vib"),
        ({"episodes": 0}, "episodes"),
        ({"algo": "dqn"}, "algo"),
        ({"cmaes": {"popsize": 1}}, "cmaes.popsize"),
        ({"vector": "ray"}, "vector"),
    ],
)
def test_bad_config_names_the_key(data, key):
    with pytest.raises(ConfigError, match=key.replace(".", r"\.")):
        validate_config(data)


def test_a_bare_name_loads_from_the_shipped_train_configs_and_a_bad_file_names_itself(tmp_path):
    assert load_config("quick") == load_config(TRAIN_CONFIG_DIR / "quick.yaml")
    bad = tmp_path / "bad.yaml"
    bad.write_text("episodes: 0\n")
    with pytest.raises(ConfigError, match=r"bad\.yaml: config: episodes"):
        load_config(bad)
