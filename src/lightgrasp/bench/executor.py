"""One executor for independent jobs: serially, on local worker processes, or on Ray.

A :class:`Job` is a module-level function and its (picklable) argument; the same jobs
give the same results on every backend, so callers order results by job, never by the
time they came back. :func:`run_jobs` yields ``(job, result)`` as jobs finish.

- serial (``workers=1``): in this process, one job after the other;
- local (``workers=N``): N ``spawn`` processes, each its own MuJoCo world / renderer;
  a worker that dies (killed, crashed) loses only the job it held: the job is retried
  on a fresh worker, up to ``retries`` times;
- Ray (``ray=True``, ``address`` None for a local cluster started here, ``"auto"`` or
  ``"host:port"`` for a running one): one Ray task per job with ``max_retries``, so a
  dead worker's job is re-run by Ray. Ray is the optional extra ``cluster``; it is
  imported only here, only when asked for.

Expensive per-process state (perceivers, renderers) goes through :func:`worker_cached`
and lives as long as the worker process (the serial backend clears it at the end).
"""

from __future__ import annotations

import multiprocessing as mp
import os
import pickle
import traceback
from collections import deque
from collections.abc import Callable, Hashable, Iterator, Sequence
from dataclasses import dataclass
from multiprocessing.connection import Connection, wait
from typing import Any

from lightgrasp.errors import InputError, LightgraspError

MAX_WORKERS = 64


class JobError(LightgraspError):
    """A job raised an unexpected exception (the message carries its traceback)."""


class WorkerLostError(LightgraspError):
    """A job's worker died more often than the retries allow."""


@dataclass(frozen=True)
class Job:
    """One unit of work: ``fn(arg)`` with ``fn`` importable by name (module level)."""

    key: tuple[Any, ...]
    fn: Callable[[Any], Any]
    arg: Any


@dataclass(frozen=True)
class ExecutorSpec:
    """Where jobs run: ``workers`` local processes, or Ray at ``address`` when ``ray``."""

    workers: int = 1
    ray: bool = False
    address: str | None = None
    retries: int = 2

    def __post_init__(self) -> None:
        w = self.workers
        if isinstance(w, bool) or not isinstance(w, int) or not 1 <= w <= MAX_WORKERS:
            raise InputError(f"workers must be an integer in [1, {MAX_WORKERS}], got {w!r}")
        if self.ray and w != 1:
            raise InputError("--workers and --ray exclude each other (Ray decides the workers)")
        if isinstance(self.retries, bool) or not 0 <= int(self.retries) <= 10:
            raise InputError(f"retries must be in [0, 10], got {self.retries!r}")

    def describe(self) -> str:
        if self.ray:
            return f"ray ({self.address or 'local cluster'})"
        return "serial" if self.workers == 1 else f"{self.workers} local workers"


# ---------------------------------------------------------------------- per process
_CACHE: dict[Hashable, tuple[Any, Callable[[Any], None] | None]] = {}


def worker_cached(
    key: Hashable, factory: Callable[[], Any], close: Callable[[Any], None] | None = None
) -> Any:
    """The value under ``key`` in this process, made by ``factory()`` the first time."""
    if key not in _CACHE:
        _CACHE[key] = (factory(), close)
    return _CACHE[key][0]


def drop_worker_cached(which: Callable[[Hashable], bool]) -> None:
    """Close and forget this process's cached values whose key ``which`` selects (e.g.
    the renderer of a previous block of frames)."""
    for key in [k for k in _CACHE if which(k)]:
        value, close = _CACHE.pop(key)
        if close is not None:
            close(value)


def clear_worker_cache() -> None:
    """Close and forget every cached value of this process."""
    while _CACHE:
        _, (value, close) = _CACHE.popitem()
        if close is not None:
            close(value)


# ---------------------------------------------------------------------- dispatch
def run_jobs(jobs: Sequence[Job], spec: ExecutorSpec) -> Iterator[tuple[Job, Any]]:
    """Run ``jobs`` on ``spec``'s backend; yields ``(job, result)`` in completion order.

    A job's :class:`~lightgrasp.errors.LightgraspError` is re-raised as is; any other
    exception becomes :class:`JobError`.
    """
    keys = [j.key for j in jobs]
    if len(set(keys)) != len(keys):
        raise InputError("job keys must be unique")
    if not jobs:
        return iter(())
    if spec.ray:
        return _run_ray(jobs, spec)
    if spec.workers == 1 or len(jobs) == 1:
        return _run_serial(jobs)
    return _run_local(jobs, spec)


def _run_serial(jobs: Sequence[Job]) -> Iterator[tuple[Job, Any]]:
    try:
        for job in jobs:
            yield job, _call(job.fn, job.arg)
    finally:
        clear_worker_cache()


def _call(fn: Callable[[Any], Any], arg: Any) -> Any:
    try:
        return fn(arg)
    except LightgraspError:
        raise
    except Exception as exc:
        raise JobError(f"{type(exc).__name__}: {exc}\n{traceback.format_exc()}") from exc


# ---------------------------------------------------------------------- local pool
def _worker_main(conn: Connection) -> None:
    """A local worker: receive ``(index, fn, arg)``, send ``(index, ok, payload)``."""
    try:
        while True:
            msg = conn.recv()
            if msg is None:
                return
            index, fn, arg = msg
            try:
                conn.send((index, True, _call(fn, arg)))
            except LightgraspError as exc:
                conn.send((index, False, _picklable(exc)))
    except (EOFError, KeyboardInterrupt):
        return
    finally:
        clear_worker_cache()


def _picklable(exc: BaseException) -> BaseException:
    try:
        pickle.loads(pickle.dumps(exc))
        return exc
    except Exception:
        return JobError(f"{type(exc).__name__}: {exc}")


class _Worker:
    def __init__(self, ctx: Any) -> None:
        self.conn, child = ctx.Pipe()
        self.proc = ctx.Process(target=_worker_main, args=(child,), daemon=True)
        self.proc.start()
        child.close()
        self.index: int | None = None

    def stop(self) -> None:
        try:
            self.conn.send(None)
        except (OSError, BrokenPipeError):
            pass
        self.proc.join(timeout=10)
        if self.proc.is_alive():
            self.proc.kill()
            self.proc.join()
        self.conn.close()


def _run_local(jobs: Sequence[Job], spec: ExecutorSpec) -> Iterator[tuple[Job, Any]]:
    ctx = mp.get_context("spawn")
    queue: deque[int] = deque(range(len(jobs)))
    deaths = [0] * len(jobs)
    workers = [_Worker(ctx) for _ in range(min(spec.workers, len(jobs)))]
    remaining = len(jobs)
    try:
        while remaining:
            for i, w in enumerate(workers):
                if w.index is None and queue:
                    index = queue.popleft()
                    try:
                        w.conn.send((index, jobs[index].fn, jobs[index].arg))
                        w.index = index
                    except (OSError, BrokenPipeError):  # died while idle: replace it
                        queue.appendleft(index)
                        w.stop()
                        workers[i] = _Worker(ctx)
            busy = [w for w in workers if w.index is not None]
            ready = set(wait([w.conn for w in busy] + [w.proc.sentinel for w in busy]))
            for i, w in enumerate(workers):
                if w.index is None or (w.conn not in ready and w.proc.sentinel not in ready):
                    continue
                try:
                    index, ok, payload = w.conn.recv()
                except (EOFError, OSError):  # the worker died holding its job
                    lost = w.index
                    deaths[lost] += 1
                    if deaths[lost] > spec.retries:
                        raise WorkerLostError(
                            f"job {jobs[lost].key}: its worker died {deaths[lost]} times"
                        ) from None
                    queue.appendleft(lost)
                    w.index = None
                    w.stop()
                    workers[i] = _Worker(ctx)
                    continue
                w.index = None
                if not ok:
                    raise payload
                remaining -= 1
                yield jobs[index], payload
    finally:
        for w in workers:
            w.stop()


# ---------------------------------------------------------------------- Ray
def import_ray() -> Any:
    """``ray``, or an :class:`InputError` naming the extra that installs it."""
    try:
        import ray
    except ImportError:
        raise InputError(
            'Ray is not installed: pip install -e ".[cluster]" (or run without --ray)'
        ) from None
    return ray


def _ray_call(fn: Callable[[Any], Any], arg: Any) -> Any:
    return fn(arg)


def _worker_env() -> dict[str, Any]:
    """The driver's PYTHONPATH, made absolute, for the Ray workers (a source checkout)."""
    entries = [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p]
    if not entries:
        return {}
    return {"env_vars": {"PYTHONPATH": os.pathsep.join(os.path.abspath(p) for p in entries)}}


def _run_ray(jobs: Sequence[Job], spec: ExecutorSpec) -> Iterator[tuple[Job, Any]]:
    ray = import_ray()
    started = not ray.is_initialized()
    if started:
        ray.init(
            address=spec.address or "local",  # "local": always a fresh instance of our own
            runtime_env=_worker_env() or None,
            include_dashboard=False,
            log_to_driver=False,
            configure_logging=False,
        )
    try:
        remote = ray.remote(num_cpus=1, max_retries=spec.retries)(_ray_call)
        pending = {remote.remote(job.fn, job.arg): job for job in jobs}
        while pending:
            (ref,), _ = ray.wait(list(pending), num_returns=1)
            job = pending.pop(ref)
            yield job, _ray_get(ray, ref, job)
    finally:
        if started:
            ray.shutdown()


def _ray_get(ray: Any, ref: Any, job: Job) -> Any:
    try:
        return ray.get(ref)
    except ray.exceptions.RayTaskError as exc:
        cause = exc.as_instanceof_cause()
        if isinstance(cause, LightgraspError):
            raise cause from None
        raise JobError(f"job {job.key}: {exc}") from None
    except ray.exceptions.WorkerCrashedError as exc:
        raise WorkerLostError(f"job {job.key}: its Ray worker died too often: {exc}") from None
