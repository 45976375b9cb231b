"""A sweep's combined results: sweep.json / .md / .csv (+ sweep.png), written atomically.

Per cell (catalogue, pipeline, seed, level): attempts, successes, the success rate with
its Wilson 95 % interval, failures per item; pooled over the seeds per (catalogue,
pipeline, level); and failure counts per item over the whole grid. Schema in
docs/scale.md.
"""

from __future__ import annotations

import csv
import io
import json
from collections import Counter
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

from lightgrasp.bench.records import AttemptRecord, wilson_interval
from lightgrasp.bench.report import format_interval, format_success
from lightgrasp.io import atomic_write_bytes, atomic_write_text

CSV_COLUMNS = (
    "catalogue",
    "pipeline",
    "seed",
    "level",
    "trials_done",
    "attempts",
    "successes",
    "success_rate",
    "ci95_low",
    "ci95_high",
    "mean_exec_time_s",
    "failures_by_item",
)


def _rate(records: Sequence[AttemptRecord]) -> dict[str, Any]:
    n, k = len(records), sum(r.success for r in records)
    ci = wilson_interval(k, n)
    times = [r.exec_time_s for r in records if r.exec_time_s is not None]
    return {
        "attempts": n,
        "successes": k,
        "success_rate": k / n if n else None,
        "success_ci95": None if ci is None else list(ci),
        "mean_exec_time_s": sum(times) / len(times) if times else None,
        "failures_by_item": dict(sorted(Counter(r.item for r in records if not r.success).items())),
        "outcomes": dict(sorted(Counter(r.outcome for r in records).items())),
    }


def sweep_document(
    grid: Any,
    meta: Mapping[str, Any],
    plan: Sequence[tuple[Any, ...]],
    done: Mapping[tuple[Any, ...], Sequence[AttemptRecord]],
) -> dict[str, Any]:
    """The sweep.json content; cells and attempts in grid (plan) order."""
    from lightgrasp.bench.sweep import SCHEMA, cell_id

    cells = []
    for cell in grid.cells():
        keys = [k for k in plan if k[:4] == cell and k in done]
        records = [r for k in keys for r in done[k]]
        cat, pipe, seed, level = cell
        cells.append(
            {
                "id": cell_id(cell),
                "catalogue": cat,
                "pipeline": pipe,
                "seed": seed,
                "level": level,
                "trials_done": len(keys),
                **_rate(records),
                "trials": [r.to_dict() for r in records],
            }
        )
    return {
        "schema": SCHEMA,
        "meta": dict(meta),
        "grid": grid.to_dict(),
        "cells": cells,
        "pooled": _pooled(grid, done),
        "items": _items(r for recs in done.values() for r in recs),
        "overall": _rate([r for recs in done.values() for r in recs]),
    }


def _pooled(grid: Any, done: Mapping[tuple[Any, ...], Sequence[AttemptRecord]]) -> list[dict]:
    """Per (catalogue, pipeline, level), pooled over every seed."""
    rows = []
    for cat in grid.catalogues:
        for pipe in grid.pipelines:
            for level in grid.levels:
                recs = [
                    r
                    for k, v in done.items()
                    if (k[0], k[1], k[3]) == (cat, pipe, level)
                    for r in v
                ]
                rows.append({"catalogue": cat, "pipeline": pipe, "level": level, **_rate(recs)})
    return rows


def _items(records: Iterable[AttemptRecord]) -> dict[str, Any]:
    """Item -> attempts, failures and failure reasons over the whole grid."""
    out: dict[str, Any] = {}
    for r in records:
        entry = out.setdefault(r.item, {"attempts": 0, "failures": 0, "failure_reasons": {}})
        entry["attempts"] += 1
        if not r.success:
            entry["failures"] += 1
            reason = f"{r.outcome}: {r.failure_reason}" if r.failure_reason else r.outcome
            entry["failure_reasons"][reason] = entry["failure_reasons"].get(reason, 0) + 1
    return dict(sorted(out.items()))


def _cell_row(c: Mapping[str, Any], *, with_seed: bool) -> str:
    fails = ", ".join(f"{k} x{v}" for k, v in c["failures_by_item"].items()) or "-"
    t = c["mean_exec_time_s"]
    cells = [c["catalogue"], c["pipeline"], *([str(c["seed"])] if with_seed else [])]
    cells += [
        str(c["level"]),
        format_success(c["successes"], c["attempts"], interval=False),
        format_interval(c["success_ci95"]),
        "-" if t is None else f"{t:.3f}",
        fails,
    ]
    return "| " + " | ".join(cells) + " |"


def sweep_markdown(doc: Mapping[str, Any]) -> str:
    g, m = doc["grid"], doc["meta"]
    head = "| Success | 95% CI (Wilson) | Mean exec. time (s) | Failures by item |"
    lines = [
        "# lightgrasp sweep results",
        "",
        f"- Command: `{m['command']}`",
        f"- Grid: catalogues {', '.join(g['catalogues'])}; pipelines {', '.join(g['pipelines'])};"
        f" seeds {', '.join(map(str, g['seeds']))}; levels {', '.join(map(str, g['levels']))};"
        f" {g['trials']} trial(s) per cell",
        f"- Executor: {m['executor']}; started {m['started']}, finished "
        f"{m['finished'] or '(running)'}",
        f"- Overall: {format_success(doc['overall']['successes'], doc['overall']['attempts'])}",
        "",
        "## Pooled over seeds",
        "",
        "| Catalogue | Pipeline | Level " + head,
        "|" + " --- |" * 7,
        *(_cell_row(c, with_seed=False) for c in doc["pooled"]),
        "",
        "## Cells",
        "",
        "| Catalogue | Pipeline | Seed | Level " + head,
        "|" + " --- |" * 8,
        *(_cell_row(c, with_seed=True) for c in doc["cells"]),
        "",
        "## Failures per item",
        "",
        "| Item | Attempts | Failures | Reasons |",
        "|" + " --- |" * 4,
    ]
    for name, e in doc["items"].items():
        reasons = "; ".join(f"{k} x{v}" for k, v in e["failure_reasons"].items()) or "-"
        lines.append(f"| {name} | {e['attempts']} | {e['failures']} | {reasons} |")
    return "\n".join(lines) + "\n"


def sweep_csv(doc: Mapping[str, Any]) -> str:
    """One row per cell, columns :data:`CSV_COLUMNS`."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(CSV_COLUMNS)
    for c in doc["cells"]:
        ci = c["success_ci95"] or ("", "")
        rate, t = c["success_rate"], c["mean_exec_time_s"]
        writer.writerow(
            [c["catalogue"], c["pipeline"], c["seed"], c["level"], c["trials_done"]]
            + [c["attempts"], c["successes"], "" if rate is None else repr(rate)]
            + [repr(ci[0]) if ci[0] != "" else "", repr(ci[1]) if ci[1] != "" else ""]
            + ["" if t is None else repr(t), json.dumps(c["failures_by_item"], sort_keys=True)]
        )
    return buffer.getvalue()


def sweep_png(doc: Mapping[str, Any]) -> bytes | None:
    """Success rate per cell with Wilson 95 % error bars; None without matplotlib."""
    try:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
    except ImportError:
        return None
    cells = [c for c in doc["cells"] if c["attempts"]]
    labels = [f"{c['pipeline']} s{c['seed']} L{c['level']}" for c in cells]
    if len(doc["grid"]["catalogues"]) > 1:
        labels = [f"{Path(c['catalogue']).stem} {lb}" for c, lb in zip(cells, labels, strict=True)]
    rates = [100.0 * c["success_rate"] for c in cells]
    low = [r - 100.0 * c["success_ci95"][0] for r, c in zip(rates, cells, strict=True)]
    high = [100.0 * c["success_ci95"][1] - r for r, c in zip(rates, cells, strict=True)]
    fig = Figure(figsize=(max(6.0, 0.45 * len(cells) + 2.0), 4.5), layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.subplots()
    positions = list(range(1, len(cells) + 1))
    ax.bar(positions, rates, width=0.6, yerr=[low, high], capsize=3, color="tab:blue")
    ax.set_ylim(0, 105)
    ax.set_ylabel("success rate (%), Wilson 95% CI")
    ax.set_title("lightgrasp sweep")
    ax.set_xticks(positions, labels, rotation=60, ha="right")
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=100)
    return buffer.getvalue()


def write_sweep(out: Path, doc: Mapping[str, Any], *, plot: bool) -> dict[str, Path]:
    """sweep.json, sweep.md, sweep.csv (and sweep.png when ``plot``), each atomically."""
    paths = {
        "json": atomic_write_text(
            out / "sweep.json", json.dumps(doc, indent=1, allow_nan=False) + "\n"
        ),
        "md": atomic_write_text(out / "sweep.md", sweep_markdown(doc)),
        "csv": atomic_write_text(out / "sweep.csv", sweep_csv(doc)),
    }
    png = sweep_png(doc) if plot else None
    if png is not None:
        paths["png"] = atomic_write_bytes(out / "sweep.png", png)
    return paths
