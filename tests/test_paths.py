"""admitgym.paths: the shipped configs found through the package, a config argument resolved, a path recorded."""

from __future__ import annotations

from pathlib import Path

import admitgym
from admitgym.paths import CONFIG_DIR, config_dir, display_path, resolve_config


def test_the_shipped_configs_are_inside_the_package():
    assert CONFIG_DIR.parent.resolve() == Path(admitgym.__file__).parent.resolve()
    for kind in ("envs", "profiles", "scenarios", "sweep", "train"):
        assert config_dir(kind).is_dir() and any(config_dir(kind).glob("*.yaml")), kind
    assert config_dir() == CONFIG_DIR


def test_an_existing_path_wins_over_a_shipped_name(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert resolve_config("tiny", "sweep") == config_dir("sweep") / "tiny.yaml"  # a bare name: the shipped one
    (tmp_path / "tiny").write_text("name: mine\n")
    assert resolve_config("tiny", "sweep") == Path("tiny")  # a file of that name here is what the user meant


def test_a_checkout_relative_path_works_from_any_directory(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert resolve_config("configs/sweep/tiny.yaml", "sweep") == CONFIG_DIR / "sweep" / "tiny.yaml"
    assert resolve_config("nosuch", "sweep") == Path("nosuch")  # returned as given: the reader says it is missing
    assert resolve_config("tiny", "train") == Path("tiny")  # not a shipped training config


def test_display_path_records_no_path_of_this_machine(tmp_path):
    assert display_path(config_dir("sweep") / "tiny.yaml") == "configs/sweep/tiny.yaml"
    mine = tmp_path / "mine.yaml"
    assert display_path(mine) == str(mine)
