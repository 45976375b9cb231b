"""The benchmark: result records and summaries, reports, hardware and power, progress.

Layout: :mod:`~lightgrasp.bench.records` (values and figures),
:mod:`~lightgrasp.bench.report` (results.json/.md/.csv/.png, written atomically with
:mod:`lightgrasp.io`), :mod:`~lightgrasp.bench.hardware` (hardware report, power
meter), :mod:`~lightgrasp.bench.progress` (progress display), the runner
(``lightgrasp.bench.runner``), one trial as a job (``lightgrasp.bench.trial``), the
executor that runs jobs serially, on local workers or on Ray
(``lightgrasp.bench.executor``) and sweeps (``lightgrasp.bench.sweep``,
``lightgrasp.bench.sweep_report``). Importing this package pulls in no optional
dependency (Ray is imported only when ``--ray`` asks for it).
"""

from lightgrasp.bench.hardware import PowerMeter, hardware_report, resolve_power
from lightgrasp.bench.progress import progress_bar
from lightgrasp.bench.records import (
    OUTCOMES,
    AttemptRecord,
    BenchMeta,
    csr,
    now_iso,
    summarize,
    summarize_records,
)
from lightgrasp.bench.report import SCHEMA, load_results, write_results

__all__ = [
    "OUTCOMES",
    "SCHEMA",
    "AttemptRecord",
    "BenchMeta",
    "PowerMeter",
    "csr",
    "hardware_report",
    "load_results",
    "now_iso",
    "progress_bar",
    "resolve_power",
    "summarize",
    "summarize_records",
    "write_results",
]
