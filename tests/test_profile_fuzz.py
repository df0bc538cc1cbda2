"""Fuzzing the profile loader: random mutations of valid profiles never crash it, and whatever it accepts
lies inside the documented ranges (checked here independently of the loader's own code)."""

from __future__ import annotations

import copy
import math

import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

from admitgym import profile as prof
from admitgym.errors import ProfileError

SPEED = (math.pi,) * 3 + (2 * math.pi,) * 3  # UR3E.md
TORQUE = (56.0, 56.0, 28.0, 12.0, 12.0, 12.0)
KT = (18.0, 18.0, 9.5, 4.0, 4.0, 4.0)

VALUES = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-(10**9), 10**9),
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from(
        [0.0, 0.002, 0.008, -1.0, 1e6, 100.0, 3.2, 6.3, 41.0, 20001.0, 1e-9, 1e-12, 1e300, 10**30, 10**400, -(10**400)]
    ),
    st.text(max_size=5),
    st.lists(st.floats(-1e3, 1e3), max_size=8),
    st.lists(st.lists(st.floats(-10, 10), min_size=2, max_size=2), max_size=7),
    st.dictionaries(st.text(max_size=3), st.integers(), max_size=2),
)
PATHS = [
    (k,) for k in ("schema_version", "robot", "variant", "T", "joints", "dead_zone", "torque_constants",
                   "speedj_acceleration", "safety", "limiter", "units", "provenance", "colour")
] + [("limiter", s) for s in ("M", "B", "K", "V", "A", "J", "P", "H", "Js", "Jy")] + [
    ("safety", s) for s in ("max_overruns", "joint_limits", "tracking_error", "excursion", "max_force_bias", "x")
]  # fmt: skip
BASES = [prof.paper_profile().to_dict(), prof.paper_profile(joints=(0, 3)).to_dict()]


def _accepted_is_in_range(p: prof.Profile) -> None:
    n = len(p.joints)
    assert p.params.T == 0.002
    assert len(p.dead_zone) == n and len(p.torque_constants) == 6 and len(p.joint_limits) == 6
    arr = p.params.arrays(n)
    for i, j in enumerate(p.joints):
        assert 0 <= j <= 5
        assert 0 < arr["V"][i] <= SPEED[j]
        assert 0 < arr["A"][i] <= 40.0
        assert 0 < arr["Jy"][i] < arr["J"][i] <= 20000.0 and arr["J"][i] < arr["Js"][i] <= 400000.0
        assert 0 <= p.dead_zone[i] <= TORQUE[j]
        assert 1e-3 <= arr["M"][i] <= 100 and 0 <= arr["B"][i] <= 1e3 and 0 <= arr["K"][i] <= 1e4
        assert 0 <= arr["P"][i] <= 1
    for k, k0 in zip(p.torque_constants, KT):
        assert 0.5 * k0 <= k <= 2 * k0
    for lo, hi in p.joint_limits:
        assert -2 * math.pi <= lo < hi <= 2 * math.pi
    assert 0.5 <= p.speedj_acceleration <= 40
    assert 0 < p.tracking_error <= 0.5 and 0 < p.excursion <= math.pi and 0 < p.max_force_bias <= 20
    assert isinstance(p.max_overruns, int) and 1 <= p.max_overruns <= 500


@settings(max_examples=1000, deadline=None)
@given(
    base=st.sampled_from(BASES),
    edits=st.lists(st.tuples(st.sampled_from(PATHS), st.one_of(VALUES, st.just("__delete__"))), min_size=1,
                   max_size=4),
)  # fmt: skip
def test_mutated_profiles_never_crash_the_loader_nor_pass_out_of_range(tmp_path_factory, base, edits):
    data = copy.deepcopy(base)
    for path, value in edits:
        node = data
        for key in path[:-1]:
            if not isinstance(node.get(key), dict):
                node[key] = {}
            node = node[key]
        if value == "__delete__":
            node.pop(path[-1], None)
        else:
            node[path[-1]] = value
    f = tmp_path_factory.mktemp("fuzz") / "p.yaml"
    f.write_text(yaml.safe_dump(data))
    try:
        p = prof.load(f)
    except ProfileError:
        return
    _accepted_is_in_range(p)


@settings(max_examples=300, deadline=None)
@given(pos=st.integers(0, 2000), junk=st.binary(min_size=1, max_size=12))
def test_corrupted_bytes_are_a_profile_error_or_a_valid_profile(tmp_path_factory, pos, junk):
    text = prof.dumps(prof.paper_profile()).encode()
    pos = min(pos, len(text))
    f = tmp_path_factory.mktemp("bytes") / "p.yaml"
    f.write_bytes(text[:pos] + junk + text[pos:])
    try:
        p = prof.load(f)
    except ProfileError:
        return
    _accepted_is_in_range(p)


def test_alias_bomb_and_large_files_are_refused_before_parsing(tmp_path):
    bomb = "a: &a [x, x, x, x, x, x, x, x, x]\n" + "".join(
        f"{c}: &{c} [*{p}, *{p}, *{p}, *{p}, *{p}, *{p}, *{p}, *{p}, *{p}]\n" for p, c in zip("abcdefgh", "bcdefghi")
    )
    f = tmp_path / "bomb.yaml"
    f.write_text(bomb)
    assert len(bomb) < 1500
    try:
        prof.load(f)
    except ProfileError as exc:
        assert "anchors are not allowed" in str(exc)
    else:
        raise AssertionError("the alias bomb was accepted")
    big = tmp_path / "big.yaml"
    big.write_text(prof.dumps(prof.paper_profile()) + "#" * (prof.MAX_FILE_BYTES + 1))
    try:
        prof.load(big)
    except ProfileError as exc:
        assert "more than the limit" in str(exc)
    else:
        raise AssertionError("the large file was accepted")


@pytest.mark.parametrize("where", ["V", "A", "T", "dead_zone", "excursion", "joint_limits", "max_overruns"])
def test_a_huge_integer_is_a_profile_error(tmp_path, where):
    """1 followed by 400 zeros does not fit a float: a ProfileError naming the file, never an OverflowError."""
    data = prof.paper_profile().to_dict()
    huge = 10**400
    if where in ("V", "A"):
        data["limiter"][where] = huge
    elif where in ("excursion", "max_overruns"):
        data["safety"][where] = huge
    elif where == "joint_limits":
        data["safety"]["joint_limits"][0] = [-huge, huge]
    elif where == "dead_zone":
        data["dead_zone"] = [huge]
    else:
        data[where] = huge
    f = tmp_path / "p.yaml"
    f.write_text(yaml.safe_dump(data))
    with pytest.raises(ProfileError):
        prof.load(f)


@pytest.mark.parametrize(
    ("path", "value"),
    [(("limiter", "M"), 1e-12), (("limiter", "M"), 1e300), (("limiter", "B"), 1e300), (("limiter", "P"), 1e6),
     (("speedj_acceleration",), 1e-9), (("safety", "max_overruns"), 10**30), (("schema_version",), True)],
)  # fmt: skip
def test_fields_outside_their_documented_range_are_refused(tmp_path, path, value):
    data = prof.paper_profile().to_dict()
    node = data
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value
    f = tmp_path / "p.yaml"
    f.write_text(yaml.safe_dump(data))
    with pytest.raises(ProfileError, match=path[-1]):
        prof.load(f)


def test_k_zero_is_allowed(tmp_path):  # the paper's Experiment III
    data = prof.paper_profile().to_dict()
    data["limiter"]["K"] = 0.0
    f = tmp_path / "p.yaml"
    f.write_text(yaml.safe_dump(data))
    assert prof.load(f).params.arrays(1)["K"][0] == 0.0
