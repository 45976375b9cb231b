"""The executor options shared by ``bench``, ``bench sweep`` and ``dataset``."""

from __future__ import annotations

import argparse

from lightgrasp.errors import InputError

RAY_LOCAL = "local"


def add_executor_args(p: argparse.ArgumentParser, *, workers: bool = True) -> None:
    """``--workers N`` (unless the parser has its own), ``--ray [ADDRESS]`` and
    ``--retries K`` (see docs/scale.md)."""
    if workers:
        p.add_argument(
            "--workers",
            type=int,
            default=1,
            metavar="N",
            help="local worker processes, one MuJoCo world each (default 1: serial)",
        )
    p.add_argument(
        "--ray",
        nargs="?",
        const=RAY_LOCAL,
        default=None,
        metavar="ADDRESS",
        help="run the jobs on Ray: a running cluster's ADDRESS (host:port or auto) or, "
        "without one, a local cluster started for this run (needs the cluster extra)",
    )
    p.add_argument(
        "--retries",
        type=int,
        default=2,
        metavar="K",
        help="re-runs of a job whose worker died (default 2)",
    )


def executor_from_args(args: argparse.Namespace):  # -> ExecutorSpec
    """The :class:`~lightgrasp.bench.executor.ExecutorSpec` the options ask for; checks
    that Ray is installed before anything starts."""
    from lightgrasp.bench.executor import ExecutorSpec, import_ray

    if args.workers < 1:
        raise InputError(f"--workers must be >= 1, got {args.workers}")
    if args.ray is not None:
        if args.workers != 1:
            raise InputError("--workers and --ray exclude each other (Ray places the jobs)")
        import_ray()
        address = None if args.ray == RAY_LOCAL else args.ray
        return ExecutorSpec(ray=True, address=address, retries=args.retries)
    return ExecutorSpec(workers=args.workers, retries=args.retries)
