"""A pool of spawned worker processes that Ctrl-C stops at once and never hangs.

Ctrl-C reaches the whole process group. Two things then hang a plain :class:`multiprocessing.pool.Pool`:

- a worker that dies mid-task leaves the pool waiting forever for its result, so the workers ignore SIGINT
  and the parent stops them (:func:`ignore_sigint`);
- a KeyboardInterrupt raised asynchronously in the parent while it is inside the pool's plumbing (submitting
  tasks, or waiting on a result under the iterator's condition lock) can leave a lock held that the pool's
  handler threads need, and ``terminate()`` then waits forever for those threads. So SIGINT and SIGTERM are
  *deferred* while the parent is inside the pool, and turned into a KeyboardInterrupt at a safe point: the
  poll between two results (every 0.1 s).

``terminate()`` is bounded all the same: if the pool's own shutdown has not finished within a few seconds,
the workers are killed and the pool is abandoned (its exit-time finalizer cancelled, so the process can exit).
"""

from __future__ import annotations

import contextlib
import signal
import threading
from collections.abc import Callable, Iterable, Iterator
from typing import Any

POLL_S = 0.1  # s, how often a wait for a result looks at a deferred Ctrl-C
TERMINATE_S = 10.0  # s, how long terminate() lets the pool shut down before it kills the workers


def ignore_sigint() -> None:
    """A pool worker's initializer: the parent handles Ctrl-C (it terminates the pool)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


class SignalFlag(contextlib.AbstractContextManager):
    """Inside the block, SIGINT and SIGTERM only set ``signum`` (main thread only; elsewhere no handler is
    installed); leaving it restores the previous handlers."""

    def __init__(self) -> None:
        self.signum: int | None = None
        self._old: dict[int, Any] = {}

    def __enter__(self) -> SignalFlag:
        if threading.current_thread() is threading.main_thread():
            for s in (signal.SIGINT, signal.SIGTERM):
                self._old[s] = signal.signal(s, self._handle)
        return self

    def _handle(self, signum: int, frame: Any) -> None:
        self.signum = signum

    def __exit__(self, exc_type: Any, exc: Any, tb: Any) -> None:
        for s, old in self._old.items():
            signal.signal(s, old)
        self._old = {}


class _Deferred(SignalFlag):
    """A :class:`SignalFlag` whose signal is delivered again on leaving the block, to the handler that was there
    before (the default SIGINT handler raises KeyboardInterrupt; SIG_IGN ignores it; a custom handler runs).
    A SIGTERM is always delivered; a SIGINT is dropped when the block raised or with ``reraise=False`` (code
    that is already stopping: a second Ctrl-C changes nothing)."""

    def __init__(self, reraise: bool = True) -> None:
        super().__init__()
        self.reraise = reraise

    def __exit__(self, exc_type: Any, exc: Any, tb: Any) -> None:
        super().__exit__(exc_type, exc, tb)
        if self.signum == signal.SIGTERM or (self.signum is not None and exc_type is None and self.reraise):
            signal.raise_signal(self.signum)


def _apply_chunk(task: tuple[Callable[[Any], Any], list[Any]]) -> list[Any]:
    fn, chunk = task
    return [fn(x) for x in chunk]


def _abandon(pool: Any) -> None:
    """The pool's own shutdown is stuck: no worker respawns, every worker is killed, and the pool's exit-time
    finalizer (which would wait on the same stuck locks) is cancelled, so this process can still exit."""
    from multiprocessing import pool as mpool

    with contextlib.suppress(Exception):
        pool._worker_handler._state = mpool.TERMINATE
    for p in list(getattr(pool, "_pool", [])):
        with contextlib.suppress(Exception):
            p.kill()
    with contextlib.suppress(Exception):
        pool._terminate.cancel()


class WorkerPool:
    """``workers`` spawned processes (spawned, so a parent holding torch threads cannot deadlock them); with
    ``workers <= 1`` every map runs in this process. Use as a context manager: a normal end closes the pool,
    an error or Ctrl-C terminates it without waiting for the queued tasks."""

    def __init__(self, workers: int) -> None:
        self.workers = max(1, int(workers))
        self._pool: Any = None

    def _get(self) -> Any:
        if self._pool is None and self.workers > 1:
            import multiprocessing as mp

            with _Deferred():
                self._pool = mp.get_context("spawn").Pool(self.workers, initializer=ignore_sigint)
        return self._pool

    def imap(
        self, fn: Callable[[Any], Any], items: Iterable[Any], chunksize: int = 1, unordered: bool = False
    ) -> Iterator[Any]:
        """``fn`` over ``items`` (in their order, or as they finish with ``unordered``), lazily."""
        items = list(items)
        pool = self._get() if len(items) > 1 else None
        if pool is None:
            yield from map(fn, items)
            return
        import multiprocessing as mp

        n = max(1, int(chunksize))
        chunks = [(fn, items[i : i + n]) for i in range(0, len(items), n)]
        with _Deferred():  # chunks of our own: the pool's chunked imap is a plain generator, with no timeout
            it = (pool.imap_unordered if unordered else pool.imap)(_apply_chunk, chunks)
        while True:
            with _Deferred():
                try:
                    res = it.next(timeout=POLL_S)
                except StopIteration:
                    return
                except mp.TimeoutError:
                    continue
            yield from res

    def map(self, fn: Callable[[Any], Any], items: Iterable[Any], chunksize: int = 1) -> list[Any]:
        return list(self.imap(fn, items, chunksize))

    def close(self) -> None:
        """Let the workers finish and stop them (after a normal end). Tasks whose results nobody will read (a
        map left early) are not waited for: the pool is terminated instead; a Ctrl-C while the workers finish
        terminates it too."""
        pool = self._pool
        if pool is None:
            return
        if getattr(pool, "_cache", None):
            self.terminate()
            return
        with SignalFlag() as flag:
            pool.close()
            t = threading.Thread(target=pool.join, daemon=True)
            t.start()
            while t.is_alive() and flag.signum is None:
                t.join(POLL_S)
        if flag.signum is not None:
            self.terminate()
            signal.raise_signal(flag.signum)
            return
        self._pool = None

    def terminate(self) -> None:
        """Stop the workers now, queued tasks dropped; bounded by :data:`TERMINATE_S`."""
        pool, self._pool = self._pool, None
        if pool is None:
            return
        with _Deferred(reraise=False):  # already stopping: a second Ctrl-C changes nothing
            t = threading.Thread(target=lambda: (pool.terminate(), pool.join()), daemon=True)
            t.start()
            t.join(TERMINATE_S)
            if t.is_alive() or any(p.is_alive() for p in list(getattr(pool, "_pool", []))):
                _abandon(pool)  # stuck, or its shutdown raised and left workers behind

    def __enter__(self) -> WorkerPool:
        return self

    def __exit__(self, exc_type: Any, exc: Any, tb: Any) -> None:
        if exc_type is None:
            self.close()
        else:
            self.terminate()
