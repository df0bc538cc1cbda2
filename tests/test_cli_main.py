"""admitgym.cli.main: expected errors as one line and exit status 2, bugs with their traceback, Ctrl-C as 130.

Each test replaces one verb's ``run`` (main builds its parser afresh, so it picks the replacement up).
"""

from __future__ import annotations

import pytest

from admitgym.cli import describe, main
from admitgym.errors import ConfigError


def _verb_raises(monkeypatch, exc: BaseException) -> None:
    def run(args):
        raise exc

    monkeypatch.setattr(describe, "run", run)


@pytest.mark.parametrize("verb", ["quickstart", "describe", "tune", "evaluate", "export", "run", "sweep", "report"])
def test_every_verb_answers_help(verb, capsys):
    with pytest.raises(SystemExit) as exit_:
        main([verb, "--help"])
    assert exit_.value.code == 0 and f"admitgym {verb}" in capsys.readouterr().out


@pytest.mark.parametrize(
    "exc", [ConfigError("--omegas must be numbers"), FileNotFoundError(2, "No such file", "x.yaml")]
)
def test_an_expected_error_is_one_line_and_exit_status_2(monkeypatch, capsys, exc):
    _verb_raises(monkeypatch, exc)
    assert main(["describe"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("admitgym describe: error: ") and err.count("\n") == 1 and "Traceback" not in err


@pytest.mark.parametrize("exc", [ValueError("operands could not be broadcast"), KeyError("J"), TypeError("None")])
def test_a_bug_is_not_hidden_as_a_usage_error(monkeypatch, exc):
    _verb_raises(monkeypatch, exc)
    with pytest.raises(type(exc)):
        main(["describe"])


def test_interrupt_is_status_130(monkeypatch, capsys):
    _verb_raises(monkeypatch, KeyboardInterrupt())
    assert main(["describe"]) == 130
    assert "interrupted" in capsys.readouterr().err


def test_bad_omegas_is_a_config_error(capsys, tmp_path):
    assert main(["describe", "--omegas", "10,abc", "--out", str(tmp_path)]) == 2
    assert "--omegas must be comma-separated numbers" in capsys.readouterr().err
