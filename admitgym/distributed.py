"""Ray helpers: a local or joined Ray instance, the remote trial and evaluation functions, a retrying scheduler.

Ray is an optional extra (``pip install 'admitgym[ray]'``); this module imports it only inside its functions,
and :func:`require_ray` turns its absence into a one-line :class:`~admitgym.errors.AdmitgymError`.

    >>> with session() as info:                      # a local instance sized to the machine, shut down after
    ...     with ray_map() as map_fn:                # fan evaluation rollouts out over it
    ...         results = evaluate(params, plan, map_fn=map_fn)

On a cluster (``session(address="auto")`` or ``"HOST:PORT"``) every node needs admitgym installed; trials return
their files to the driver, so the nodes need no shared file system.

This module knows nothing of what a trial does: the caller (:func:`agents.sweep.run_sweep`) passes its trial
function, which Ray pickles by reference, so a worker imports it as the driver did. Workers find ``agents``
and ``admitgym`` because both are installed packages (``pip install -e .`` or a wheel), and a local
instance's workers also inherit the driver's environment (``PYTHONPATH``) and its working directory on their
path (Ray's own ``py_driver_sys_path``); nothing here edits ``sys.path``.
"""

from __future__ import annotations

import contextlib
import os
import time
from collections.abc import Callable, Iterable, Iterator
from typing import Any

from admitgym.errors import AdmitgymError

INSTALL_HINT = "pip install 'admitgym[ray]'  (or: pip install 'ray[default]>=2.9')"


def require_ray():
    """The ``ray`` module, or an AdmitgymError saying how to install it."""
    try:
        import ray
    except ImportError:
        raise AdmitgymError(f"Ray is not installed; install the optional extra: {INSTALL_HINT}") from None
    return ray


@contextlib.contextmanager
def session(address: str | None = None, num_cpus: int | None = None, quiet: bool = True) -> Iterator[dict[str, Any]]:
    """A Ray instance for the block: joins ``address`` ("auto" or "HOST:PORT"), or starts a local one.

    A local instance gets ``num_cpus`` (default: every core of the machine), no dashboard, and is shut down on
    exit. If Ray is already initialised in this process (a test fixture, a notebook), it is used and left
    running. Yields ``{"address", "num_cpus", "started"}``.
    """
    ray = require_ray()
    started = False
    if not ray.is_initialized():
        kwargs: dict[str, Any] = {"include_dashboard": False, "log_to_driver": not quiet}
        if address:
            check_reachable(address)
            try:
                ray.init(address=address, **kwargs)
            except (ConnectionError, RuntimeError, ValueError) as exc:
                msg = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
                raise AdmitgymError(f"--address {address}: cannot join the Ray cluster ({msg})") from None
        else:
            ray.init(address="local", num_cpus=int(num_cpus or os.cpu_count() or 1), **kwargs)
        started = True
    try:
        cpus = int(ray.cluster_resources().get("CPU", 0))
        yield {"address": address or "local", "num_cpus": cpus, "started": started}
    finally:
        if started:
            ray.shutdown()


def check_reachable(address: str, timeout_s: float = 5.0) -> None:
    """A HOST:PORT that does not answer is an error at once (Ray itself keeps retrying for minutes)."""
    import socket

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


# -- remote functions ---------------------------------------------------------------------------------
def _apply(fn: Callable[[Any], Any], job: Any) -> Any:
    return fn(job)


@contextlib.contextmanager
def ray_map(address: str | None = None, num_cpus: int | None = None) -> Iterator[Callable]:
    """A ``map_fn(fn, jobs) -> list`` for :func:`agents.evaluation.evaluate` that runs each job as a Ray task.

    ``fn`` and the jobs are pickled with Ray's cloudpickle (a lambda is fine); results come back in the jobs'
    order, so the averages are exactly those of the local run.
    """
    ray = require_ray()
    with session(address, num_cpus):
        remote = ray.remote(num_cpus=1)(_apply)

        def map_fn(fn: Callable[[Any], Any], jobs: Iterable[Any]) -> list[Any]:
            fn_ref = ray.put(fn)
            return ray.get([remote.remote(fn_ref, job) for job in jobs])

        yield map_fn


def _reason(exc: BaseException) -> str:
    """One line saying why a task failed."""
    ray = require_ray()
    if isinstance(exc, ray.exceptions.WorkerCrashedError):
        return "the worker process died (killed or crashed)"
    if isinstance(exc, ray.exceptions.NodeDiedError):
        return "its node died"
    if isinstance(exc, ray.exceptions.TaskCancelledError):
        return "cancelled"
    cause = getattr(exc, "cause", None)
    if isinstance(exc, ray.exceptions.RayTaskError) and cause is not None:
        return f"{type(cause).__name__}: {str(cause).strip().splitlines()[-1] if str(cause).strip() else ''}".strip()
    text = str(exc).strip().splitlines()
    return f"{type(exc).__name__}: {text[0] if text else ''}"


def run_trials(
    specs: list[dict[str, Any]],
    num_cpus: float | None,
    max_retries: int,
    on_result: Callable[[dict[str, Any], dict[str, Any], int], None],
    on_failure: Callable[[dict[str, Any], str, int, bool], bool],
    *,
    trial_fn: Callable[[dict[str, Any], int], dict[str, Any]],
) -> None:
    """Run ``trial_fn(spec, attempt)`` for every trial spec as a Ray task (``num_cpus`` each, or the spec's
    own) in the current Ray session.

    Ray's own retries are off, so every failure is seen here: a task that raises, or whose worker dies, is
    reported through ``on_failure(spec, reason, attempt, final)`` and resubmitted until it has had
    ``1 + max_retries`` attempts (``final`` is True on the last). ``on_failure`` returning False stops the
    sweep (outstanding tasks are cancelled). ``on_result(spec, result, attempt)`` gets each finished trial as
    soon as it completes.
    """
    ray = require_ray()
    task = ray.remote(trial_fn)

    def submit(spec: dict[str, Any], attempt: int) -> None:
        cpus = float(num_cpus if num_cpus is not None else spec.get("num_cpus", 1))
        ref = task.options(num_cpus=cpus, max_retries=0, retry_exceptions=False).remote(spec, attempt)
        pending[ref] = (spec, attempt)

    pending: dict[Any, tuple[dict[str, Any], int]] = {}
    for spec in specs:
        submit(spec, 1)
    try:
        while pending:
            done, _ = ray.wait(list(pending), num_returns=1)
            ref = done[0]
            spec, attempt = pending.pop(ref)
            try:
                result = ray.get(ref)
            except (ray.exceptions.RayError, OSError) as exc:
                final = attempt > max_retries
                if not on_failure(spec, _reason(exc), attempt, final):
                    return
                if not final:
                    submit(spec, attempt + 1)
                continue
            on_result(spec, result, attempt)
    finally:
        for ref in pending:
            with contextlib.suppress(Exception):
                ray.cancel(ref, force=True)


def wait_for_cpus(n: int, timeout_s: float = 30.0) -> int:
    """Block until the Ray cluster reports ``n`` CPUs (nodes joining); return how many it has."""
    ray = require_ray()
    t0 = time.monotonic()
    while True:
        cpus = int(ray.cluster_resources().get("CPU", 0))
        if cpus >= n or time.monotonic() - t0 > timeout_s:
            return cpus
        time.sleep(0.5)
