"""The executor: the same results on every backend, a dead worker loses only its job."""

from __future__ import annotations

import functools
import os
import sys
from pathlib import Path

import pytest

from lightgrasp.bench.executor import (
    ExecutorSpec,
    Job,
    JobError,
    WorkerLostError,
    clear_worker_cache,
    import_ray,
    run_jobs,
    worker_cached,
)
from lightgrasp.errors import InputError


def square(x: int) -> tuple[int, int]:
    return x * x, os.getpid()


def die_once(marker: Path, x: int) -> tuple[int, int]:
    """Kill this worker process the first time job 2 runs (the marker remembers it)."""
    if x == 2 and not marker.exists():
        marker.write_text("died")
        os._exit(17)
    return square(x)


def always_die(x: int) -> int:
    os._exit(3)


def bad_input(x: int) -> int:
    raise InputError(f"job {x}: bad input")


def crash(x: int) -> int:
    raise ZeroDivisionError("boom")


def cached_counter(x: int) -> int:
    box = worker_cached("counter", lambda: [0])
    box[0] += 1
    return box[0]


def _jobs(fn, n: int = 5) -> list[Job]:
    return [Job(key=(i,), fn=fn, arg=i) for i in range(n)]


def _values(pairs) -> dict[tuple, int]:
    return {job.key: result[0] for job, result in pairs}


@pytest.mark.parametrize("workers", [1, 2])
def test_every_backend_gives_the_same_results(workers) -> None:
    got = _values(run_jobs(_jobs(square), ExecutorSpec(workers=workers)))
    assert got == {(i,): i * i for i in range(5)}


def test_local_workers_are_other_processes() -> None:
    pids = {r[1] for _, r in run_jobs(_jobs(square, 6), ExecutorSpec(workers=2))}
    assert os.getpid() not in pids and 1 <= len(pids) <= 2


def test_a_dead_worker_loses_only_its_job(tmp_path) -> None:
    marker = tmp_path / "died"
    fn = functools.partial(die_once, marker)
    got = _values(run_jobs(_jobs(fn), ExecutorSpec(workers=2, retries=1)))
    assert marker.read_text() == "died"  # the worker of job 2 did die once
    assert got == {(i,): i * i for i in range(5)}


def test_a_job_whose_worker_always_dies_fails_after_the_retries() -> None:
    with pytest.raises(WorkerLostError, match="died 2 times"):
        list(run_jobs(_jobs(always_die, 2), ExecutorSpec(workers=2, retries=1)))


@pytest.mark.parametrize("workers", [1, 2])
def test_job_errors_reach_the_caller(workers) -> None:
    with pytest.raises(InputError, match="bad input"):
        list(run_jobs(_jobs(bad_input, 2), ExecutorSpec(workers=workers)))
    with pytest.raises(JobError, match="ZeroDivisionError: boom"):
        list(run_jobs(_jobs(crash, 2), ExecutorSpec(workers=workers)))


def test_serial_backend_clears_the_worker_cache() -> None:
    counts = [r for _, r in run_jobs(_jobs(cached_counter, 3), ExecutorSpec())]
    assert counts == [1, 2, 3]  # one cached value shared by the jobs of this process
    counts = [r for _, r in run_jobs(_jobs(cached_counter, 2), ExecutorSpec())]
    assert counts == [1, 2]  # a new run starts from a fresh cache
    clear_worker_cache()


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"workers": 0}, "workers must be an integer"),
        ({"workers": 65}, "workers must be an integer"),
        ({"workers": True}, "workers must be an integer"),
        ({"workers": 2, "ray": True}, "exclude each other"),
        ({"retries": -1}, "retries"),
    ],
)
def test_bad_specs_are_refused(kwargs, message) -> None:
    with pytest.raises(InputError, match=message):
        ExecutorSpec(**kwargs)


def test_duplicate_keys_are_refused() -> None:
    jobs = [Job(key=(1,), fn=square, arg=1), Job(key=(1,), fn=square, arg=2)]
    with pytest.raises(InputError, match="unique"):
        run_jobs(jobs, ExecutorSpec())


def test_without_ray_the_error_names_the_extra(monkeypatch) -> None:
    monkeypatch.setitem(sys.modules, "ray", None)  # import ray -> ImportError
    with pytest.raises(InputError, match=r"\.\[cluster\]"):
        import_ray()
    with pytest.raises(InputError, match=r"\.\[cluster\]"):
        list(run_jobs(_jobs(square, 1), ExecutorSpec(ray=True)))
