"""Profiles: round trip, atomic writes, and a bad or hand-edited file rejected with the field named."""

from __future__ import annotations

import os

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
