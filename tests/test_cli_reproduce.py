"""``admitgym reproduce`` end to end on short runs."""

import json

import pytest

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


def test_reproduce_ensemble_end_to_end(capsys, tmp_path):
    out = tmp_path / "ens.json"
    argv = ["reproduce", "--ensemble", "3", "--seeds-per-twin", "2", "--seed", "5", "--workers", "2",
            "--json", str(out), "--set", "duration=1.0"]  # fmt: skip
    assert main(argv) == 0
    text = capsys.readouterr().out
    assert "95 % bootstrap" in text and "Clopper-Pearson" in text and "(a) cN bounces where cP holds" in text
    doc = json.loads(out.read_text())
    assert doc["kind"] == "twin-ensemble-result" and doc["n"] == 3 and doc["seed"] == 5
    assert doc["seeds_per_twin"] == 2 and len(doc["noise_seeds"]) == 2
    assert doc["settings"]["bounce_min_gap_ticks"] == 5 and "--seeds-per-twin 2" in doc["command"]
    assert "code_version" in doc and doc["unknowns"]["parameters"] and doc["fixed"] == {"duration": 1.0}
    valid = [t for t in doc["twins"] if t["valid"]]
    assert doc["valid_twins"] == len(valid) == 3 - doc["unstable_twins"]
    assert doc["unstable_twins"] == len(doc["diverged_twins"]) + len(doc["physically_unstable_twins"])
    for name, c in doc["claims"].items():
        lo, hi = c["interval95"]
        assert 0 <= lo <= c["fraction"] <= hi <= 1 and c["n"] == len(valid)  # invalid twins: left out
        assert c["holds"] == sum(t["p"][name] >= 0.5 for t in valid)
        assert c["mean_p"] == pytest.approx(sum(t["p"][name] for t in valid) / len(valid))
    for t in doc["twins"]:
        assert t["noise_seeds"] == doc["noise_seeds"]  # common seeds across twins
        assert len(t["outcomes_per_seed"]) == len(t["stats_per_seed"]) == 2
        for name, p in t["p"].items():
            assert p == sum(o[name] for o in t["outcomes_per_seed"]) / 2 and t["outcomes"][name] == (p >= 0.5)
        st = t["stats_per_seed"][0]["contact"]["cN"]
        assert isinstance(st["contact_gaps"], list) and "saturated_fraction" in st
        assert t["stats_per_seed"][0]["circle"]["cP"]["anchor_distance_mean"] is not None
    assert all(t["dead_times"]["contact_zero"] == 0.0 for t in doc["twins"])
    assert {len(t["parameters"]) for t in doc["twins"]} == {len(doc["unknowns"]["parameters"])}
    # the same seed gives the same twins, in one process or two
    again = tmp_path / "again.json"
    assert main([*argv[:7], "--workers", "1", "--json", str(again), "--set", "duration=1.0"]) == 0
    capsys.readouterr()
    keys = ("parameters", "noise_seeds", "outcomes_per_seed", "stats_per_seed", "p")
    strip = lambda d: [{k: t[k] for k in keys} for t in d["twins"]] + [d["claims"]]  # noqa: E731
    assert strip(json.loads(again.read_text())) == strip(doc)


def test_reproduce_ensemble_refuses_what_it_cannot_do(capsys):
    assert main(["reproduce", "--ensemble", "0"]) == 2
    assert main(["reproduce", "--ensemble", "2", "--experiment", "hand"]) == 2
    assert main(["reproduce", "--ensemble", "2", "--seeds-per-twin", "0"]) == 2
    assert main(["reproduce", "--ensemble", "2", "--min-gap", "0"]) == 2
    assert main(["reproduce", "--ensemble", "2", "--set", "servo.dead_tim=0"]) == 2
    assert "servo.dead_tim" in capsys.readouterr().err
