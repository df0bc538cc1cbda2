"""admitgym.distributed: the --address check, the hint when Ray is missing, a local session and its map_fn.

The address checks and the missing-Ray hint need no Ray; the session tests start a local instance of 1 CPU.
"""

from __future__ import annotations

import socket

import pytest

from admitgym import distributed
from admitgym.errors import AdmitgymError


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_an_address_nobody_answers_is_refused_at_once():
    port = _free_port()
    with pytest.raises(AdmitgymError, match=rf"no Ray head answers there.*ray start --head --port {port}"):
        distributed.check_reachable(f"127.0.0.1:{port}", timeout_s=1.0)


@pytest.mark.parametrize("address", ["127.0.0.1", "host:port", "nohost"])
def test_a_malformed_address_names_the_expected_form(address):
    with pytest.raises(AdmitgymError, match="expected auto or HOST:PORT"):
        distributed.check_reachable(address)


def test_an_address_that_answers_passes_and_auto_is_left_to_ray():
    with socket.socket() as server:
        server.bind(("127.0.0.1", 0))
        server.listen(1)
        distributed.check_reachable(f"127.0.0.1:{server.getsockname()[1]}", timeout_s=1.0)
    for address in ("auto", "ray://head:10001", "local"):
        distributed.check_reachable(address)  # no connection attempted: Ray resolves these itself


def test_missing_ray_says_how_to_install(no_ray):
    with pytest.raises(AdmitgymError, match=r"pip install 'admitgym\[ray\]'"):
        distributed.require_ray()
    with pytest.raises(AdmitgymError, match="Ray is not installed"), distributed.ray_map():
        pass


def test_a_local_session_is_sized_and_shut_down_and_maps_in_order():
    ray = pytest.importorskip("ray")
    if ray.is_initialized():
        pytest.skip("Ray is already running in this process")
    with distributed.session(num_cpus=1) as info:
        assert info == {"address": "local", "num_cpus": 1}
        assert ray.is_initialized()
    assert not ray.is_initialized()  # started here, so shut down here
    with distributed.ray_map(num_cpus=1) as map_fn:
        assert map_fn(lambda x: x * x, [3, 1, 2]) == [9, 1, 4]  # the jobs' order, not completion order
    assert not ray.is_initialized()
