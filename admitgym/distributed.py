"""Ray for `admitgym evaluate --ray` and sweeps: a local or joined Ray instance, and a ``map_fn`` over it.

Ray is an optional extra (``pip install 'admitgym[ray]'``); this module imports it only inside its functions,
and :func:`require_ray` turns its absence into a one-line :class:`~admitgym.errors.AdmitgymError`.

    >>> with ray_map() as map_fn:              # a local instance sized to the machine, shut down after
    ...     results = evaluate(params, plan, map_fn=map_fn)

Workers find ``admitgym`` and ``agents`` as installed packages (``pip install -e .``); a local instance's
workers also inherit the driver's ``PYTHONPATH`` and working directory.
"""

from __future__ import annotations

import contextlib
import os
import socket
from collections.abc import Callable, Iterable, Iterator
from typing import Any

from admitgym.errors import AdmitgymError

INSTALL_HINT = "pip install 'admitgym[ray]'  (or: pip install 'ray[tune]')"


def require_ray():
    """The ``ray`` module, or an AdmitgymError saying how to install it."""
    try:
        import ray
    except ImportError:
        raise AdmitgymError(f"Ray is not installed; install the optional extra: {INSTALL_HINT}") from None
    return ray


@contextlib.contextmanager
def session(address: str | None = None, num_cpus: int | None = None) -> Iterator[dict[str, Any]]:
    """A Ray instance for the block: joins ``address`` ("auto" or "HOST:PORT"), or starts a local one.

    A local instance gets ``num_cpus`` (default: every core of the machine), no dashboard, and is shut down on
    exit. If Ray is already initialised in this process (a test fixture, a notebook), it is used and left
    running. Yields ``{"address", "num_cpus"}``.
    """
    ray = require_ray()
    started = not ray.is_initialized()
    if started:
        kwargs: dict[str, Any] = {"include_dashboard": False, "log_to_driver": False}
        if address:
            check_reachable(address)
            try:
                ray.init(address=address, **kwargs)
            except (ConnectionError, RuntimeError, ValueError) as exc:
                msg = (str(exc).strip().splitlines() or [type(exc).__name__])[0]
                raise AdmitgymError(f"--address {address}: cannot join the Ray cluster ({msg})") from None
        else:
            ray.init(address="local", num_cpus=int(num_cpus or os.cpu_count() or 1), **kwargs)
    try:
        yield {"address": address or "local", "num_cpus": int(ray.cluster_resources().get("CPU", 0))}
    finally:
        if started:
            ray.shutdown()


def check_reachable(address: str, timeout_s: float = 5.0) -> None:
    """A HOST:PORT that does not answer is an error at once (Ray itself keeps retrying for minutes)."""
    if address == "auto" or address.startswith(("ray://", "local")):
        return
    host, sep, port = address.rpartition(":")
    if not sep or not port.isdigit():
        raise AdmitgymError(f"--address {address}: expected auto or HOST:PORT")
    try:
        with socket.create_connection((host, int(port)), timeout=timeout_s):
            pass
    except OSError as exc:
        raise AdmitgymError(
            f"--address {address}: no Ray head answers there ({exc.strerror or exc}); start one with "
            f"`ray start --head --port {port}`, or leave out --address for a local instance"
        ) from None


def _apply(fn: Callable[[Any], Any], job: Any) -> Any:
    return fn(job)


@contextlib.contextmanager
def ray_map(address: str | None = None, num_cpus: int | None = None) -> Iterator[Callable]:
    """A ``map_fn(fn, jobs) -> list`` for :func:`admitgym.evaluation.episodes.evaluate` that runs each job as a
    Ray task.

    ``fn`` and the jobs are pickled with Ray's cloudpickle; results come back in the jobs' order, so the
    averages are exactly those of the local run.
    """
    ray = require_ray()
    with session(address, num_cpus):
        remote = ray.remote(num_cpus=1)(_apply)

        def map_fn(fn: Callable[[Any], Any], jobs: Iterable[Any]) -> list[Any]:
            fn_ref = ray.put(fn)
            return ray.get([remote.remote(fn_ref, job) for job in jobs])

        yield map_fn
