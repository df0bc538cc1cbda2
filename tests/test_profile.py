"""Profiles: round trip, atomic writes, and a bad or hand-edited file rejected with the field named."""

from __future__ import annotations

import os
import re

import pytest
import yaml

from admitgym import profile as prof
from admitgym.control import LimiterParams
from admitgym.errors import ProfileError


def test_shipped_table1_profile_is_the_paper():
    p = prof.load(prof.Path(__file__).resolve().parents[1] / "configs/profiles/paper-table1.yaml")
    assert p.params.joint(0) == LimiterParams.paper()
    assert p.dead_zone == (6.0,) and p.speedj_acceleration == 5.0 and p.joints == (0,)


def test_save_load_round_trip(tmp_path):
    p = prof.Profile(
        params=LimiterParams.paper().replace(J=(300.0, 310.0), Js=(500.0, 520.0)),
        joints=(0, 1),
        dead_zone=(6.0, 5.0),
        provenance={"seed": 3, "config_hash": "abc"},
        evaluation={"contact": {"vibration": 0.1}},
    )
    path = prof.save(p, tmp_path / "sub" / "p.yaml")
    assert prof.load(path) == p


def test_interrupted_save_keeps_the_old_file(tmp_path, monkeypatch):
    path = prof.save(prof.paper_profile(), tmp_path / "p.yaml")
    before = path.read_text()

    def boom(*a, **k):
        raise KeyboardInterrupt

    monkeypatch.setattr(os, "replace", boom)
    with pytest.raises(KeyboardInterrupt):
        prof.save(prof.paper_profile(joints=(0, 1)), path)
    assert path.read_text() == before
    assert [f.name for f in tmp_path.iterdir()] == ["p.yaml"]  # no temporary file left behind


def edited(tmp_path, change):
    data = yaml.safe_load(prof.dumps(prof.paper_profile()))
    change(data)
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


@pytest.mark.parametrize(
    ("change", "field"),
    [
        (lambda d: d.update(schema_version=3), "schema_version: this admitgym reads versions"),
        (lambda d: d.update(schema_version=2), "schedule: missing"),  # version 2 carries sets, not a limiter
        (lambda d: d.update(schedule={}), "schedule: a scheduled limiter needs schema_version 2"),
        (lambda d: d.pop("limiter"), "limiter: missing"),
        (lambda d: d["limiter"].update(H=[10.0]), "H >= 1/P"),
        (lambda d: d["limiter"].update(Jy=[400.0]), "Jy < J < Js"),
        (lambda d: d["limiter"].update(J=["fast"]), "limiter.J"),
        (lambda d: d["limiter"].update(J=[300.0, 300.0]), "limiter.J: needs 1 value"),
        (lambda d: d["limiter"].update(Q=[1.0]), "limiter.Q"),
        (lambda d: d.update(joints=[0, 7]), "joints"),
        (lambda d: d.update(torque_constants=[18, 18]), "torque_constants"),
        (lambda d: d.update(speedj_acceleration=50.0), "speedj_acceleration"),
        (lambda d: d.update(dead_zone=[-1.0]), "dead_zone"),
        (lambda d: d["units"].update(J="deg/s^3"), "units.J"),
        (lambda d: d.update(variant="cX"), "variant"),
        (lambda d: d.update(colour="red"), "colour: unknown field"),
        (lambda d: d["safety"].update(max_overruns=0), "safety.max_overruns"),
    ],
)
def test_bad_profiles_are_rejected_with_the_field_named(tmp_path, change, field):
    with pytest.raises(ProfileError, match=field.replace("(", r"\(").replace(")", r"\)")):
        prof.load(edited(tmp_path, change))


def test_corrupted_files(tmp_path):
    path = tmp_path / "p.yaml"
    path.write_text("limiter: [unclosed")
    with pytest.raises(ProfileError, match="not valid YAML"):
        prof.load(path)
    path.write_bytes(prof.dumps(prof.paper_profile()).encode()[:200])  # truncated mid-way
    with pytest.raises(ProfileError):
        prof.load(path)
    with pytest.raises(ProfileError, match="no such profile"):
        prof.load(tmp_path / "missing.yaml")


# -- schema version 2: a schedule of parameter sets ------------------------------------------------------------
ROOT = prof.Path(__file__).resolve().parents[1]
TWO_MODE = ROOT / "configs/profiles/paper-table1-two-mode-example.yaml"
FREE = LimiterParams.paper().replace(J=1000.0, Js=2000.0, Jy=100.0, H=200.0)


def two_mode(**kw):
    from admitgym.control.schedule import Schedule

    n = len(kw.get("joints", (0,)))
    sched = Schedule((FREE, LimiterParams.paper()), threshold_on=kw.pop("on", 0.5), threshold_off=0.2, dwell=50)
    return prof.Profile(schedule=sched, set_names=("free_motion", "contact"), dead_zone=(6.0,) * n, **kw)


def test_a_version_1_file_loads_and_writes_exactly_as_before():
    path = ROOT / "configs/profiles/paper-table1.yaml"
    p = prof.load(path)
    assert p.version == 1 and p.schedule is None and p.limiter is p.params and p.sets == (p.params,)
    assert prof.dumps(p) == path.read_text()  # the shipped v1 file, byte for byte
    assert yaml.safe_load(prof.dumps(p))["schema_version"] == 1 and "schedule" not in prof.dumps(p)


def test_the_two_mode_example_is_table1_in_contact_and_a_valid_faster_set_in_free_motion():
    p = prof.load(TWO_MODE)
    assert p.version == 2 and p.set_names == ("free_motion", "contact")
    free, contact = (s.joint(0) for s in p.schedule.sets)
    assert contact == LimiterParams.paper() and free == FREE
    assert free.P >= free.A / free.J - free.T and free.H >= 1 / free.P  # eq. (32), by hand
    assert p.params == p.schedule.sets[0] and p.limiter is p.schedule
    assert "NOT a tuned profile" in TWO_MODE.read_text().splitlines()[0]  # the header says it is an example


@pytest.mark.parametrize("joints", [(0,), (0, 3)])
def test_version_2_save_load_round_trip(tmp_path, joints):
    p = two_mode(joints=joints, provenance={"seed": 1})
    path = prof.save(p, tmp_path / "p.yaml")
    q = prof.load(path)
    assert q == p and q.version == 2
    assert prof.dumps(q) == path.read_text()
    data = yaml.safe_load(path.read_text())
    assert data["schedule"]["threshold_on"] == [[0.5] * len(joints)] and data["schedule"]["dwell"] == 50
    assert [s["name"] for s in data["schedule"]["sets"]] == ["free_motion", "contact"]


def test_a_version_2_profile_of_one_set_is_allowed(tmp_path):
    from admitgym.control.schedule import Schedule

    p = prof.Profile(schedule=Schedule((LimiterParams.paper(),)), dead_zone=(6.0,))
    q = prof.load(prof.save(p, tmp_path / "p.yaml"))
    assert q == p and q.version == 2 and len(q.sets) == 1 and q.schedule.threshold_on == ()
    assert q.set_names == ("set0",)


def edited_v2(tmp_path, change):
    data = yaml.safe_load(prof.dumps(two_mode()))
    change(data)
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def _set1(d):
    return d["schedule"]["sets"][1]["limiter"]


@pytest.mark.parametrize(
    ("change", "field"),
    [
        (lambda d: _set1(d).update(H=[10.0]), "schedule.sets[1].limiter: eq. (32) violated: H >= 1/P"),
        (lambda d: _set1(d).update(J=[200.0]), "schedule.sets[1].limiter: eq. (32) violated: P >= A/J - T"),
        (lambda d: _set1(d).update(J=[30000.0], Js=[60000.0]), "schedule.sets[1].limiter.J: 30000.0 rad/s^3"),
        (lambda d: _set1(d).update(Js=[500000.0]), "schedule.sets[1].limiter.Js: 500000.0"),
        (lambda d: _set1(d).update(B=[0.7]), "schedule: sets[1].B: every set must share"),
        (
            lambda d: [x["limiter"].update(M=[1000.0]) for x in d["schedule"]["sets"]],
            "schedule.sets[0].limiter.M: 1000.0 kg m^2 is outside",
        ),
        (lambda d: _set1(d).pop("Jy"), "schedule.sets[1].limiter.Jy: missing"),
        (lambda d: d["schedule"]["sets"][1].update(colour="red"), "schedule.sets[1].colour: unknown field"),
        (lambda d: d["schedule"]["sets"][1].update(name="free_motion"), "names must differ"),
        (lambda d: d["schedule"].update(threshold_on=[[0.1]]), "threshold_on[0] must exceed threshold_off[0]"),
        (lambda d: d["schedule"].update(threshold_on=[[60.0]]), "schedule.threshold_on[0]: 60.0 Nm for robot joint 0"),
        (lambda d: d["schedule"].update(threshold_on=[]), "schedule.threshold_on: needs 1 level"),
        (lambda d: d["schedule"].update(threshold_off=[[0.2, 0.1]]), "schedule.threshold_off[0]: needs 1 or 1"),
        (lambda d: d["schedule"].update(dwell=-1), "schedule.dwell"),
        (lambda d: d["schedule"].update(dwell=1.5), "schedule.dwell"),
        (lambda d: d["schedule"].update(sets=[]), "schedule.sets: must be a non-empty list"),
        (lambda d: d.update(limiter={}), "limiter: a version 2 profile carries its parameter sets"),
        (lambda d: d.pop("schedule"), "schedule: missing"),
    ],
)
def test_bad_version_2_profiles_are_rejected_with_the_set_named(tmp_path, change, field):
    with pytest.raises(ProfileError, match=re.escape(field)):
        prof.load(edited_v2(tmp_path, change))


def test_the_gate_checks_every_set_itself(tmp_path):
    # a set that slipped past construction (edited in memory) is refused by the run's gate, named
    from admitgym.hardware.gate import RunSettings, check_run

    p = two_mode()
    check_run(p, [0], RunSettings())
    object.__setattr__(p.schedule.sets[1], "H", (10.0,))  # H < 1/P: eq. (32)
    with pytest.raises(ProfileError, match=r"schedule\.sets\[1\]\.limiter: eq\. \(32\) violated: H >= 1/P"):
        check_run(p, [0], RunSettings())
    q = two_mode()
    object.__setattr__(q.schedule.sets[1], "Jy", (25000.0,))
    object.__setattr__(q.schedule.sets[1], "J", (26000.0,))
    object.__setattr__(q.schedule.sets[1], "Js", (27000.0,))
    with pytest.raises(ProfileError, match=r"--joints \[0\]: schedule\.sets\[1\]\.limiter\.J: 26000\.0"):
        check_run(q, [0], RunSettings())


def test_the_gate_refuses_the_variant_without_a_limiter():
    # linear has no jerk limiter: eq. (32) bounds nothing, a 20 Nm push asks for 20x V
    import dataclasses

    from admitgym.hardware.gate import RunSettings, check_run

    p = prof.load("configs/profiles/paper-table1.yaml")
    for variant in ("cP", "cN"):
        check_run(dataclasses.replace(p, variant=variant), [0], RunSettings())
    with pytest.raises(ProfileError, match=r"variant: 'linear' has no limiter"):
        check_run(dataclasses.replace(p, variant="linear"), [0], RunSettings())


def test_the_gate_refuses_a_schedule_whose_params_are_not_its_set_0():
    # the runner's velocity clip and the braking margin come from params; the controller runs the sets
    from admitgym.hardware.gate import RunSettings, check_run

    p = two_mode()
    check_run(p, [0], RunSettings())
    object.__setattr__(p, "params", p.params.replace(V=0.5))
    with pytest.raises(ProfileError, match=r"must be its schedule's set 0"):
        check_run(p, [0], RunSettings())


def test_from_run_reads_the_provenance_of_a_run(tmp_path):
    import json

    from admitgym._version import code_version
    from admitgym.configio import config_hash

    cfg = {"seed": 3, "env": {"scenarios": ["contact"], "context_set": "train"}}
    (tmp_path / "run.json").write_text(json.dumps({"method": "cmaes", "config": cfg, "seed": 3}))
    p = prof.Profile.from_run(tmp_path, params=LimiterParams.paper(), provenance={"context": {"dead_time": 0.006}})
    pv = p.provenance
    assert pv["method"] == "cmaes" and pv["seed"] == 3 and pv["run"] == str(tmp_path)
    assert pv["config_hash"] == config_hash(cfg) and pv["code_version"] == code_version()
    assert pv["scenario_set"] == {"scenarios": ["contact"], "context_set": "train"}
    assert pv["context"] == {"dead_time": 0.006} and pv["date"]
    (tmp_path / "run.json").write_text("{not json")
    with pytest.raises(prof.ProfileError, match=r"run\.json: unreadable"):
        prof.Profile.from_run(tmp_path, params=LimiterParams.paper())
