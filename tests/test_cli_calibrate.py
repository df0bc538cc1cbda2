"""``admitgym calibrate`` end to end on a tiny budget: a calibration file the other verbs load."""

from __future__ import annotations

import yaml

from admitgym.cli import main
from admitgym.hardware.identify import calibration_yaml
from admitgym.sim.calibration import calibration_overrides
from admitgym.sim.fit import FIT_SIGNALS, PREDICT_SIGNALS
from admitgym.sim.scenario import load_scenario


def test_calibrate_writes_a_loadable_calibration_with_its_record(tmp_path, capsys):
    out = tmp_path / "cal.yaml"
    argv = ["calibrate", "--budget", "5", "--seeds", "0", "--workers", "1", "--out", str(out),
            "--set", "duration=1.8"]  # fmt: skip
    assert main(argv) == 0
    assert "fit error" in capsys.readouterr().err
    doc = yaml.safe_load(out.read_text())
    fit = doc["fit"]
    assert fit["evaluations"] == 5 and fit["budget"] == 5 and fit["noise_seeds"] == [0]
    assert set(fit["fit_error"]) == set(FIT_SIGNALS) and set(fit["prediction_error"]) == set(PREDICT_SIGNALS)
    assert fit["run_settings"] == {"duration": 1.8} and "duration" not in doc["overrides"]
    for p in fit["parameters"].values():
        assert p["range"][0] <= p["value"] <= p["range"][1] and p["source"]
    assert {"code_version", "command", "date"} <= set(doc["provenance"])
    ov = calibration_overrides(out)
    assert ov["servo.dead_time"] == fit["parameters"]["servo.dead_time"]["value"]
    assert ov["robot.frictionloss"][0] == fit["parameters"]["robot.frictionloss[0]"]["value"]
    load_scenario("contact", ov)  # valid scenario overrides
    assert main(["reproduce", "--experiment", "contact", "--calibration", str(out), "--set", "duration=1.7",
                 "--json", "-"]) == 0  # fmt: skip


def test_calibrate_fixes_the_values_of_an_identify_file(tmp_path, capsys):
    result = {"dead_time": 0.0071, "bandwidth_hz": 21.5, "accel": 5.0, "dead_time_edges": [0.0071],
              "bandwidth_fit_rms": 0.001, "samples": 100}  # fmt: skip
    ident = tmp_path / "ident.yaml"
    ident.write_text(calibration_yaml(result, joint=0, robot="127.0.0.1"))
    out = tmp_path / "cal.yaml"
    assert main(["calibrate", "--calibration", str(ident), "--budget", "5", "--seeds", "0", "--workers", "1",
                 "--out", str(out), "--set", "duration=1.8"]) == 0  # fmt: skip
    doc = yaml.safe_load(out.read_text())
    assert "servo.dead_time" not in doc["fit"]["parameters"] and "servo.pd_frequency_hz" not in doc["fit"]["parameters"]
    assert doc["fit"]["fixed"] == {"servo.dead_time": 0.007, "servo.bandwidth_hz": 21.5, "servo.accel_limit": 5.0}
    ov = calibration_overrides(out)
    assert ov["servo.dead_time"] == 0.007 and ov["servo.bandwidth_hz"] == 21.5
    assert doc["provenance"]["identify_calibration"] == str(ident)
    assert "world.hand.mass" not in doc["fit"]["parameters"]  # calibrate: false, Fig. 6 and Table 3 do not see it


def test_calibrate_refuses_bad_arguments(tmp_path, capsys):
    assert main(["calibrate", "--budget", "4", "--out", str(tmp_path / "c.yaml")]) == 2
    assert main(["calibrate", "--seeds", "a,b", "--out", str(tmp_path / "c.yaml")]) == 2
    assert main(["calibrate", "--set", "servo.dead_tim=0", "--out", str(tmp_path / "c.yaml")]) == 2
    assert "servo.dead_tim" in capsys.readouterr().err and not (tmp_path / "c.yaml").exists()
