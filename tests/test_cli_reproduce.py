"""``admitgym reproduce`` end to end on short runs."""

import json

from admitgym.cli import main


def test_reproduce_json_to_stdout(capsys, tmp_path):
    code = main(["reproduce", "--experiment", "contact", "--json", "-", "--plots", str(tmp_path),
                 "--set", "duration=2.5", "--set", "seed=2"])  # fmt: skip
    assert code == 0
    captured = capsys.readouterr()
    doc = json.loads(captured.out)
    for ctrl in ("cN", "cP"):
        sig = doc["contact"][ctrl]
        for s in ("q", "v", "a", "j", "f_c"):
            assert isinstance(sig[s], float) and sig[s] > 0
        assert len(sig["f_c_hp"]) == 6
        assert isinstance(sig["contact_losses"], int)
    assert doc["settings"]["overrides"] == ["duration=2.5", "seed=2"]
    assert doc["settings"]["scenarios"]["contact"]["servo.dead_time"] == 0.006
    assert "code_version" in doc
    assert "Table 3" in captured.err and "paper cN" in captured.err  # the table goes to stderr with --json -
    assert (tmp_path / "contact.png").stat().st_size > 10_000


def test_reproduce_table_and_json_file(capsys, tmp_path):
    out = tmp_path / "r.json"
    assert main(["reproduce", "--experiment", "hand", "--json", str(out), "--set", "duration=4.0"]) == 0
    text = capsys.readouterr().out
    assert "Table 2" in text and "cP/cN" in text
    assert set(json.loads(out.read_text())["hand"]) == {"cN", "cP"}


def test_bad_set_key_exits_2_naming_the_key(capsys):
    assert main(["reproduce", "--set", "servo.dead_tim=0.006"]) == 2
    err = capsys.readouterr().err
    assert "servo.dead_tim" in err and len(err.strip().splitlines()) == 1


def test_bad_set_value_exits_2_naming_the_key(capsys):
    assert main(["reproduce", "--set", "world.pole_stiffness=stiff"]) == 2
    assert "world.pole_stiffness" in capsys.readouterr().err
