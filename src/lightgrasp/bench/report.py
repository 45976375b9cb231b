"""Benchmark reports: results.json / .md / .csv (+ results.png), all written atomically.

``write_results`` is cheap enough to call after every attempt (the plot is drawn only
when ``plots=True``, normally once at the end); ``load_results`` reads results.json
back into records and metadata to resume a run. The JSON schema is documented in
``docs/results-schema.md``; the Markdown tables follow the paper's tables 2 and 3.
"""

from __future__ import annotations

import csv
import io
import json
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

from lightgrasp.bench.records import (
    AttemptRecord,
    BenchMeta,
    group_records,
    summarize,
    wilson_interval,
)
from lightgrasp.errors import InputError
from lightgrasp.io import atomic_write_bytes, atomic_write_text

SCHEMA = "lightgrasp.bench/1"

CSV_COLUMNS: tuple[str, ...] = (
    "level",
    "trial",
    "item",
    "seed",
    "success",
    "outcome",
    "failure_reason",
    "exec_time_s",
    "n_detections",
    "perception_times_s",
    "motion_time_s",
    "wall_time_s",
    "cycle_time_s",
    "strategy",
    "posture",
    "camera_side",
    "grasp_command",
    "grasp",
    "annotated_image",
    "extra",
)

TABLE_HEADER = (
    "| Grocery item | Weight (g) | Execution times (s) | Average time (s) | Success rate "
    "| Energy consumption (W) | CSR |"
)


# ----------------------------------------------------------------------------- JSON


def results_document(
    records: Iterable[AttemptRecord],
    meta: BenchMeta,
    *,
    item_masses_g: Mapping[str, float],
) -> dict[str, Any]:
    """The results.json content (see docs/results-schema.md)."""
    records = list(records)
    summary = summarize(records, meta)
    grouped = group_records(records, meta.levels)
    levels: dict[str, Any] = {}
    for level, items in grouped.items():
        key = str(level)
        level_summary = summary["levels"][key]
        levels[key] = {
            "items": {
                name: {
                    "weight_g": _mass(item_masses_g, name),
                    "trials": [r.to_dict() for r in attempts],
                    "summary": level_summary["items"][name],
                }
                for name, attempts in items.items()
            },
            "summary": level_summary["summary"],
        }
    document = {
        "schema": SCHEMA,
        "meta": meta.to_dict(),
        "levels": levels,
        "summary": summary["summary"],
    }
    clear = meta.extra.get("clear_shelf")
    if clear is not None:  # bench --clear-shelf: delivered items / items on the shelf
        from lightgrasp.bench.clear_summary import clear_shelf_summary

        document["clear_shelf"] = clear_shelf_summary(records, clear)
    return document


def load_results(path: str | Path) -> tuple[list[AttemptRecord], BenchMeta]:
    """Records (level, item order, trial) and metadata from a results.json (or its dir)."""
    path = Path(path)
    if path.is_dir():
        path = path / "results.json"
    try:
        document = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise InputError(f"no results file at {path}") from None
    except json.JSONDecodeError as exc:
        raise InputError(f"{path} is not valid JSON: {exc}") from None
    if not isinstance(document, dict) or document.get("schema") != SCHEMA:
        found = document.get("schema") if isinstance(document, dict) else type(document).__name__
        raise InputError(f"{path}: expected schema {SCHEMA!r}, got {found!r}")
    meta = BenchMeta.from_dict(document["meta"])
    records = [
        AttemptRecord.from_dict(trial)
        for level in document.get("levels", {}).values()
        for item in level.get("items", {}).values()
        for trial in item.get("trials", [])
    ]
    return records, meta


# ----------------------------------------------------------------------------- Markdown


def _mass(item_masses_g: Mapping[str, float], name: str) -> float | None:
    mass = item_masses_g.get(name)
    return None if mass is None else float(mass)


def _sig(value: float | None, digits: int) -> str:
    """``digits`` significant figures keeping trailing zeros (4.430, 0.0133); '-' if None."""
    if value is None:
        return "-"
    return f"{value:#.{digits}g}".rstrip(".")


def _plain(value: float | None) -> str:
    return "-" if value is None else f"{value:g}"


def format_success(successes: int, attempts: int, *, interval: bool = True) -> str:
    """The paper's form with the Wilson 95 % interval: ``96% (24/25; 95% CI 80-99%)``;
    without ``interval`` the paper's ``96% (24/25)``; '-' without attempts."""
    if attempts == 0:
        return "-"
    text = f"{round(100 * successes / attempts)}% ({successes}/{attempts}"
    ci = wilson_interval(successes, attempts) if interval else None
    if ci is None:
        return text + ")"
    return text + f"; 95% CI {format_interval(ci)})"


def format_interval(ci: Sequence[float] | None) -> str:
    """``[0.805, 0.993]`` -> ``80-99%`` (whole percent); '-' for None."""
    if ci is None:
        return "-"
    return f"{round(100 * ci[0])}-{round(100 * ci[1])}%"


def item_row(
    name: str, attempts: Sequence[AttemptRecord], summary: Mapping[str, Any], mass_g: float | None
) -> str:
    """One table row: item, weight, times per trial ('-' when none), mean, rate, W, CSR."""
    times = ", ".join(_sig(r.exec_time_s, 3) for r in attempts)
    cells = [
        name,
        _plain(mass_g),
        times or "-",
        _sig(summary["exec_time_s"]["mean"], 4),
        format_success(summary["successes"], summary["attempts"]),
        _plain(summary["power_w"]),
        _sig(summary["csr"], 3),
    ]
    return "| " + " | ".join(cells) + " |"


def _summary_line(summary: Mapping[str, Any]) -> str:
    exec_s = summary["exec_time_s"]
    frame_s = summary["perception_time_s"]
    parts = [
        f"success {format_success(summary['successes'], summary['attempts'])}",
        f"execution time mean {_sig(exec_s['mean'], 4)} s, median {_sig(exec_s['median'], 4)} s,"
        f" p90 {_sig(exec_s['p90'], 4)} s",
        f"FPS {_sig(summary['fps'], 3)}",
        f"CSR {_sig(summary['csr'], 3)}",
    ]
    if frame_s["n"]:
        parts.append(
            f"per detection {_sig(frame_s['mean'], 3)} s (n={frame_s['n']}), "
            f"CSR per frame {_sig(summary['csr_frame'], 3)}"
        )
    if summary["cycle_time_s"]["n"]:
        parts.append(
            f"whole cycle {_sig(summary['cycle_time_s']['mean'], 4)} s, "
            f"CSR per cycle {_sig(summary['csr_cycle'], 3)}"
        )
    return "; ".join(parts) + "."


def results_markdown(
    records: Iterable[AttemptRecord],
    meta: BenchMeta,
    *,
    item_masses_g: Mapping[str, float],
    plot_name: str | None = None,
) -> str:
    """results.md: metadata, one paper-style table per level, failures, hardware."""
    records = list(records)
    summary = summarize(records, meta)
    grouped = group_records(records, meta.levels)
    lines = [
        "# lightgrasp benchmark results",
        "",
        f"- Command: `{meta.command}`",
        f"- lightgrasp {meta.version}, perception `{meta.perception}`, seed {meta.seed}, "
        f"levels {', '.join(map(str, meta.levels)) or '-'}, {meta.trials} trial(s)",
        f"- Started {meta.started}, finished {meta.finished or '(running)'}",
        f"- Power: {_plain(meta.power_watts)} W ({meta.power_source})",
        "- Execution time: image capture -> grasp pose generated (robot motion excluded); "
        "CSR = FPS / W = 1 / (average time x W).",
        "",
    ]
    clear = meta.extra.get("clear_shelf")
    if clear is not None:
        from lightgrasp.bench.clear_summary import clear_shelf_markdown, clear_shelf_summary

        lines += clear_shelf_markdown(clear_shelf_summary(records, clear))
        lines += ["The tables below count attempts (the item each one moved).", ""]
    for level, items in grouped.items():
        level_summary = summary["levels"][str(level)]
        lines += [f"## Level {level}", "", TABLE_HEADER, "|" + " --- |" * 7]
        for name, attempts in items.items():
            lines.append(
                item_row(name, attempts, level_summary["items"][name], _mass(item_masses_g, name))
            )
        lines += ["", f"Level {level}: {_summary_line(level_summary['summary'])}", ""]
    lines += [f"**Overall**: {_summary_line(summary['summary']['overall'])}", ""]
    lines += _failures_section(records, summary)
    lines += ["", "## Hardware", ""]
    lines += [f"- {key}: {_hardware_value(value)}" for key, value in meta.hardware.items()]
    if not meta.hardware:
        lines.append("- (not reported)")
    if meta.config_hashes:
        lines += ["", "## Configuration", ""]
        lines += [f"- {name}: sha256 `{digest}`" for name, digest in meta.config_hashes.items()]
    if plot_name:
        lines += ["", "## Plot", "", f"![success rate and execution time]({plot_name})"]
    return "\n".join(lines) + "\n"


def _failures_section(records: list[AttemptRecord], summary: dict[str, Any]) -> list[str]:
    """The failed attempts as a table (by level, then trial) and the reason counts."""
    failures = sorted((r for r in records if not r.success), key=lambda r: (r.level, r.trial))
    lines = ["## Failures", ""]
    if not failures:
        return [*lines, "None."]
    lines += ["| Level | Trial | Item | Outcome | Reason |", "|" + " --- |" * 5]
    lines += [
        f"| {r.level} | {r.trial} | {r.item} | {r.outcome} | {r.failure_reason or '-'} |"
        for r in failures
    ]
    counts = summary["summary"]["overall"]["failure_reasons"]
    lines += ["", "Counts: " + ", ".join(f"{reason} x{count}" for reason, count in counts.items())]
    return lines


def _hardware_value(value: Any) -> str:
    if isinstance(value, Mapping):
        return ", ".join(f"{k} {v}" for k, v in value.items() if v is not None) or "-"
    if isinstance(value, list):
        return "; ".join(map(str, value)) or "-"
    return str(value)


# ----------------------------------------------------------------------------- CSV


def results_csv(records: Iterable[AttemptRecord]) -> str:
    """One row per attempt in the given (chronological) order, columns
    :data:`CSV_COLUMNS`; lists and dicts as JSON, perception times joined by ';'."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(CSV_COLUMNS)
    for r in records:
        writer.writerow(
            [
                r.level,
                r.trial,
                r.item,
                r.seed,
                int(r.success),
                r.outcome,
                r.failure_reason,
                "" if r.exec_time_s is None else repr(r.exec_time_s),
                len(r.perception_times_s),
                ";".join(repr(t) for t in r.perception_times_s),
                repr(r.motion_time_s),
                repr(r.wall_time_s),
                "" if r.cycle_time_s is None else repr(r.cycle_time_s),
                r.strategy,
                r.posture,
                r.camera_side,
                json.dumps(r.grasp.get("command")) if "command" in r.grasp else "",
                json.dumps(r.grasp, sort_keys=True),
                r.annotated_image or "",
                json.dumps(r.extra, sort_keys=True),
            ]
        )
    return buffer.getvalue()


# ----------------------------------------------------------------------------- plot


def results_png(records: Iterable[AttemptRecord], meta: BenchMeta) -> bytes | None:
    """PNG bytes: success rate per item grouped by level (top) and execution time per
    item as box plots with the p90 marked (bottom). None when matplotlib is missing
    (it comes with the ``sim`` extra)."""
    try:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
    except ImportError:
        return None
    records = list(records)
    summary = summarize(records, meta)
    grouped = group_records(records, meta.levels)
    labels, rates, counts, colours, times, p90s, errs = [], [], [], [], [], [], []
    palette = ("tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple")
    for index, (level, items) in enumerate(grouped.items()):
        for name, attempts in items.items():
            item_summary = summary["levels"][str(level)]["items"][name]
            labels.append(f"L{level} {name}")
            rates.append(100.0 * (item_summary["success_rate"] or 0.0))
            low, high = item_summary["success_ci95"] or (0.0, 0.0)
            errs.append((rates[-1] - 100.0 * low, 100.0 * high - rates[-1]))
            counts.append(f"{item_summary['successes']}/{item_summary['attempts']}")
            colours.append(palette[index % len(palette)])
            times.append([r.exec_time_s for r in attempts if r.exec_time_s is not None])
            p90s.append(item_summary["exec_time_s"]["p90"])
    width = max(6.0, 0.55 * len(labels) + 2.0)
    fig = Figure(figsize=(width, 7.0), layout="constrained")
    FigureCanvasAgg(fig)
    ax_rate, ax_time = fig.subplots(2, 1, sharex=True)
    positions = list(range(1, len(labels) + 1))
    yerr = [[e[0] for e in errs], [e[1] for e in errs]] if errs else None
    bars = ax_rate.bar(positions, rates, width=0.6, color=colours, yerr=yerr, capsize=3)
    ax_rate.bar_label(bars, counts, padding=2, label_type="center")
    ax_rate.set_ylim(0, 112)
    ax_rate.set_ylabel("success rate (%, Wilson 95% CI)")
    ax_rate.set_title(f"lightgrasp benchmark ({meta.perception}, seed {meta.seed})")
    boxed = [(p, t) for p, t in zip(positions, times, strict=True) if t]
    if boxed:
        ax_time.boxplot([t for _, t in boxed], positions=[p for p, _ in boxed], widths=0.6)
        marked = [(p, v) for p, v in zip(positions, p90s, strict=True) if v is not None]
        ax_time.scatter(*zip(*marked, strict=True), marker="_", s=300, c="tab:red", label="p90")
        ax_time.legend(loc="upper right")
    ax_time.set_ylabel("execution time (s)")
    ax_time.set_xticks(positions, labels, rotation=45, ha="right")
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=100)
    return buffer.getvalue()


# ----------------------------------------------------------------------------- all


def write_results(
    out_dir: str | Path,
    records: Iterable[AttemptRecord],
    meta: BenchMeta,
    *,
    item_masses_g: Mapping[str, float],
    plots: bool = False,
) -> dict[str, Path]:
    """Write results.json, results.md, results.csv (and results.png when ``plots``) to
    ``out_dir`` atomically; returns ``{"json", "md", "csv"[, "png"]}`` -> path.

    The plot is skipped (no "png" key) when matplotlib is not installed.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    records = list(records)
    paths: dict[str, Path] = {}
    png = results_png(records, meta) if plots else None
    if png is not None:
        paths["png"] = atomic_write_bytes(out / "results.png", png)
    elif (out / "results.png").exists():
        paths["png"] = out / "results.png"  # from an earlier write: keep linking it
    document = results_document(records, meta, item_masses_g=item_masses_g)
    paths["json"] = atomic_write_text(
        out / "results.json", json.dumps(document, indent=2, allow_nan=False) + "\n"
    )
    markdown = results_markdown(
        records,
        meta,
        item_masses_g=item_masses_g,
        plot_name="results.png" if "png" in paths else None,
    )
    paths["md"] = atomic_write_text(out / "results.md", markdown)
    paths["csv"] = atomic_write_text(out / "results.csv", results_csv(records))
    return {key: paths[key] for key in ("json", "md", "csv", "png") if key in paths}
