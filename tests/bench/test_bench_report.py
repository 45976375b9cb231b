"""Benchmark records, summaries and reports (results.json / .md / .csv / .png)."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest

from lightgrasp.bench.records import (
    OUTCOMES,
    AttemptRecord,
    BenchMeta,
    csr,
    summarize,
    wilson_interval,
)
from lightgrasp.bench.report import (
    SCHEMA,
    format_success,
    load_results,
    results_markdown,
    write_results,
)
from lightgrasp.errors import InputError
from lightgrasp.io import atomic_write_text, atomic_writer, sha256_file

# The paper's Table 3, toothpaste: one missed detection in trial 4 ("-").
TOOTHPASTE_TIMES = (4.24, 4.45, 5.55, None, 4.78)
MASSES = {"toothpaste": 130.0, "glass": 17.0}


def make_record(item: str, trial: int, exec_time: float | None, **kwargs) -> AttemptRecord:
    delivered = exec_time is not None
    defaults = dict(
        level=2,
        trial=trial,
        item=item,
        seed=1000 + trial,
        success=delivered,
        outcome="delivered" if delivered else "detection_failed",
        failure_reason="" if delivered else "no detection above conf 0.7",
        exec_time_s=exec_time,
        perception_times_s=(0.05, 0.04) if delivered else (0.05,),
        motion_time_s=12.5,
        wall_time_s=3.0,
        strategy="centroid",
        posture="upright",
        grasp={"command": np.array([0.6, 0.0, 0.3, 1.2, 1.2, 1.2]), "planned_width_mm": 40.0},
        annotated_image=f"images/l2_t{trial}_{item}.png",
    )
    defaults.update(kwargs)
    return AttemptRecord(**defaults)


def make_meta(**kwargs) -> BenchMeta:
    defaults = dict(
        command="lightgrasp bench --level 2 --trials 5",
        perception="oracle",
        seed=1,
        levels=(2,),
        trials=5,
        started="2025-01-01T00:00:00+00:00",
        hardware={"cpu_model": "test CPU", "gpu": "none"},
        power_watts=17.0,
        power_source="declared",
        config_hashes={"robot.yaml": "ab" * 32},
    )
    defaults.update(kwargs)
    return BenchMeta(**defaults)


@pytest.fixture
def records() -> list[AttemptRecord]:
    toothpaste = [make_record("toothpaste", i + 1, t) for i, t in enumerate(TOOTHPASTE_TIMES)]
    glass = [make_record("glass", i + 1, t) for i, t in enumerate((4.75, 4.36, 4.60, 4.38, 4.58))]
    return toothpaste + glass


# ----------------------------------------------------------------------------- records


def test_record_round_trip(records):
    for record in records:
        data = json.loads(json.dumps(record.to_dict()))
        assert AttemptRecord.from_dict(data) == record
    assert records[0].grasp["command"] == [0.6, 0.0, 0.3, 1.2, 1.2, 1.2]  # numpy -> list


def test_meta_round_trip():
    meta = make_meta(extra={"levels_cfg": (1, 2)})
    assert BenchMeta.from_dict(json.loads(json.dumps(meta.to_dict()))) == meta


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"outcome": "teleported"}, "outcome: expected one of .*got 'teleported'"),
        ({"success": False}, "contradicts outcome"),
        ({"exec_time_s": float("nan")}, "exec_time_s: must be finite"),
        ({"exec_time_s": -1.0}, "exec_time_s: must be finite"),
        ({"trial": 0}, "trial: value 0 is below the minimum 1"),
        ({"item": ""}, "non-empty"),
        ({"grasp": {"command": [1, 2, 3]}}, "grasp\\['command'\\]"),
        ({"extra": {"x": object()}}, "not JSON-serialisable"),
    ],
)
def test_record_rejects_bad_values(change, message):
    data = make_record("glass", 1, 4.0).to_dict() | change
    with pytest.raises(InputError, match=message):
        AttemptRecord(**data)


def test_from_dict_rejects_unknown_keys(records):
    data = records[0].to_dict() | {"colour": "red"}
    with pytest.raises(InputError, match="colour: unknown key"):
        AttemptRecord.from_dict(data)


def test_every_outcome_is_accepted():
    for outcome in OUTCOMES:
        make_record("glass", 1, 4.0, outcome=outcome, success=outcome == "delivered")


# ----------------------------------------------------------------------------- summaries


def test_csr_matches_paper():
    # The paper's average CSR 0.0130 = 1 / (4.52 s x 17 W).
    assert csr(4.52, 17.0) == pytest.approx(0.0130, abs=5e-5)
    assert csr(None, 17.0) is None and csr(4.52, None) is None


def test_summary_figures(records):
    summary = summarize(records, make_meta())
    toothpaste = summary["levels"]["2"]["items"]["toothpaste"]
    assert (toothpaste["successes"], toothpaste["attempts"]) == (4, 5)
    assert toothpaste["success_rate"] == pytest.approx(0.8)
    # Mean over the attempts that generated a grasp pose, like the paper's 4.755 s.
    assert toothpaste["exec_time_s"]["mean"] == pytest.approx(4.755)
    assert toothpaste["exec_time_s"]["median"] == pytest.approx((4.45 + 4.78) / 2)
    assert toothpaste["exec_time_s"]["p90"] == pytest.approx(
        np.percentile([4.24, 4.45, 5.55, 4.78], 90)
    )
    assert toothpaste["fps"] == pytest.approx(1 / 4.755)
    assert toothpaste["csr"] == pytest.approx(1 / (4.755 * 17))
    assert round(toothpaste["csr"], 4) == 0.0124  # the paper's Table 3 figure
    assert toothpaste["failure_reasons"] == {"detection_failed: no detection above conf 0.7": 1}
    assert toothpaste["outcomes"] == {"delivered": 4, "detection_failed": 1}
    assert toothpaste["perception_time_s"]["n"] == 9
    assert toothpaste["csr_frame"] == pytest.approx(17.0**-1 / np.mean([0.05, 0.04] * 4 + [0.05]))
    assert toothpaste["csr_cycle"] is None  # no cycle times recorded
    glass = summary["levels"]["2"]["items"]["glass"]
    assert round(glass["csr"], 4) == 0.0130  # Table 3: glass 4.534 s -> 0.0130
    level = summary["levels"]["2"]["summary"]
    assert level["success_rate"] == pytest.approx(0.9)
    assert summary["summary"]["success_rate_per_level"] == {"2": pytest.approx(0.9)}
    assert summary["summary"]["overall"]["attempts"] == 10


def test_summary_cycle_variant_and_empty_level():
    rec = make_record("glass", 1, 0.05, cycle_time_s=4.52, level=1)
    summary = summarize([rec], make_meta(levels=(1, 3)))
    assert summary["levels"]["1"]["summary"]["csr_cycle"] == pytest.approx(1 / (4.52 * 17))
    assert summary["levels"]["3"]["summary"]["attempts"] == 0
    assert summary["levels"]["3"]["summary"]["success_rate"] is None


def test_summary_without_power_has_no_csr(records):
    summary = summarize(records, make_meta(power_watts=None))
    assert summary["summary"]["overall"]["csr"] is None


# ----------------------------------------------------------------------------- reports


def test_markdown_row_like_the_paper(records):
    text = results_markdown(records, make_meta(), item_masses_g=MASSES)
    assert (
        "| Grocery item | Weight (g) | Execution times (s) | Average time (s) | Success rate "
        "| Energy consumption (W) | CSR |"
    ) in text
    assert (
        "| toothpaste | 130 | 4.24, 4.45, 5.55, -, 4.78 | 4.755 | 80% (4/5; 95% CI 38-96%) "
        "| 17 | 0.0124 |" in text
    )
    assert (
        "| glass | 17 | 4.75, 4.36, 4.60, 4.38, 4.58 | 4.534 | 100% (5/5; 95% CI 57-100%) "
        "| 17 | 0.0130 |" in text
    )
    assert "## Level 2" in text and "## Hardware" in text and "test CPU" in text
    assert "no detection above conf 0.7" in text


def test_format_success():
    assert format_success(5, 5) == "100% (5/5; 95% CI 57-100%)"
    assert format_success(24, 25) == "96% (24/25; 95% CI 80-99%)"
    assert format_success(24, 25, interval=False) == "96% (24/25)"
    assert format_success(0, 0) == "-"


def _score_bound(k: int, n: int, upper: bool) -> float:
    """Independent reference: the Wilson bound solves |k/n - p| = z sqrt(p (1 - p) / n)."""
    from scipy.optimize import brentq
    from scipy.stats import norm

    z, p_hat = norm.ppf(0.975), k / n

    def f(p):
        return (p_hat - p) ** 2 - z * z * p * (1 - p) / n

    inside = min(max(p_hat, 1e-12), 1.0 - 1e-12)  # f < 0 strictly between the bounds
    if upper:
        return 1.0 if k == n else brentq(f, inside, 1.0)
    return 0.0 if k == 0 else brentq(f, 0.0, inside)


@pytest.mark.parametrize(("k", "n"), [(24, 25), (5, 5), (0, 5), (4, 5), (50, 100), (1, 1)])
def test_wilson_interval_matches_the_score_equation(k, n):
    lo, hi = wilson_interval(k, n)
    assert lo == pytest.approx(_score_bound(k, n, False), abs=1e-9)
    assert hi == pytest.approx(_score_bound(k, n, True), abs=1e-9)


def test_wilson_interval_of_the_papers_level_2():
    lo, hi = wilson_interval(24, 25)  # the issue: 96 % has an interval of about 80-99 %
    assert round(lo, 3) == 0.805 and round(hi, 3) == 0.993


def test_wilson_interval_is_symmetric_and_covers_the_rate():
    for n in range(1, 40):
        for k in range(n + 1):
            lo, hi = wilson_interval(k, n)
            assert 0.0 <= lo <= k / n <= hi <= 1.0
            mlo, mhi = wilson_interval(n - k, n)
            assert lo == pytest.approx(1.0 - mhi) and hi == pytest.approx(1.0 - mlo)


@pytest.mark.parametrize(("k", "n"), [(3, 2), (-1, 4), (1, -1), (True, 2)])
def test_wilson_interval_rejects_bad_counts(k, n):
    with pytest.raises(InputError):
        wilson_interval(k, n)


def test_every_summary_carries_its_interval(records):
    summary = summarize(records, make_meta())
    level = summary["levels"]["2"]
    for item in level["items"].values():
        lo, hi = item["success_ci95"]
        assert lo <= item["success_rate"] <= hi
    assert summary["summary"]["success_ci95_per_level"]["2"] == level["summary"]["success_ci95"]
    assert wilson_interval(0, 0) is None


def test_write_and_load_results(tmp_path: Path, records):
    paths = write_results(tmp_path / "run", records, make_meta(), item_masses_g=MASSES)
    assert set(paths) == {"json", "md", "csv"}
    document = json.loads(paths["json"].read_text())
    assert document["schema"] == SCHEMA
    item = document["levels"]["2"]["items"]["toothpaste"]
    assert item["weight_g"] == 130.0 and len(item["trials"]) == 5
    assert item["summary"]["success_rate"] == pytest.approx(0.8)
    assert document["summary"]["success_rate_per_level"]["2"] == pytest.approx(0.9)
    with paths["csv"].open(newline="") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == len(records)
    assert rows[3]["exec_time_s"] == "" and rows[3]["outcome"] == "detection_failed"
    assert json.loads(rows[0]["grasp_command"]) == [0.6, 0.0, 0.3, 1.2, 1.2, 1.2]
    loaded, meta = load_results(paths["json"])
    assert loaded == records and meta == make_meta()
    assert load_results(tmp_path / "run")[0] == records
    # Re-writable after every attempt: a later write with more records replaces all.
    more = [*records, make_record("glass", 6, 4.4)]
    write_results(tmp_path / "run", more, make_meta(), item_masses_g=MASSES)
    assert load_results(tmp_path / "run")[0] == more
    assert not [p for p in (tmp_path / "run").iterdir() if p.name.startswith(".")]


def test_load_results_rejects_other_files(tmp_path: Path):
    (tmp_path / "results.json").write_text(json.dumps({"schema": "other/9"}))
    with pytest.raises(InputError, match="expected schema"):
        load_results(tmp_path)
    with pytest.raises(InputError, match="no results file"):
        load_results(tmp_path / "missing.json")


def test_write_results_plot(tmp_path: Path, records):
    pytest.importorskip("matplotlib")
    paths = write_results(tmp_path, records, make_meta(), item_masses_g=MASSES, plots=True)
    assert paths["png"].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "results.png" in paths["md"].read_text()


# ----------------------------------------------------------------------------- atomic


def test_atomic_write_leaves_no_partial_file(tmp_path: Path):
    target = tmp_path / "results.json"
    atomic_write_text(target, "old complete content\n")
    with pytest.raises(RuntimeError, match="mid-way"):
        with atomic_writer(target) as f:
            f.write("new half")
            f.flush()
            raise RuntimeError("writer died mid-way")
    assert target.read_text() == "old complete content\n"
    assert [p.name for p in tmp_path.iterdir()] == ["results.json"]
    fresh = tmp_path / "sub" / "fresh.txt"
    with pytest.raises(RuntimeError):
        with atomic_writer(fresh) as f:
            f.write("x")
            raise RuntimeError
    assert not fresh.exists() and list(fresh.parent.iterdir()) == []


def test_atomic_write_keeps_permissions_and_bytes(tmp_path: Path):
    target = tmp_path / "a.bin"
    with atomic_writer(target, "wb") as f:
        f.write(b"\x00\x01")
    assert target.read_bytes() == b"\x00\x01"
    assert target.stat().st_mode & 0o777 == 0o644
    target.chmod(0o600)
    atomic_write_text(target, "text")
    assert target.stat().st_mode & 0o777 == 0o600
    assert len(sha256_file(target)) == 64
    with pytest.raises(InputError, match="mode"):
        with atomic_writer(target, "a"):
            pass


# ----------------------------------------------------------------------------- progress


def test_progress_plain_lines_when_not_a_tty():
    import io

    from lightgrasp.bench.progress import progress_bar

    stream = io.StringIO()
    with progress_bar(4, "level 1", stream=stream) as bar:
        bar.advance(status="glass trial 1: delivered")
        bar.advance()
        bar.update("soap trial 1: dropped")
        bar.advance()
    assert stream.getvalue().splitlines() == [
        "level 1: 1/4 (25%) glass trial 1: delivered",
        "level 1: 2/4 (50%)",
        "level 1: 3/4 (75%) soap trial 1: dropped",
    ]
    assert bar.completed == 3
    with progress_bar(4, "quiet", stream=stream, enabled=False) as quiet:
        quiet.update("x")
        quiet.advance(4)
    assert quiet.completed == 4 and "quiet" not in stream.getvalue()


def test_progress_rich_bar_on_a_tty():
    import io

    from lightgrasp.bench.progress import progress_bar

    class FakeTTY(io.StringIO):
        def isatty(self) -> bool:
            return True

    stream = FakeTTY()
    with progress_bar(2, "level 2", stream=stream) as bar:
        bar.update("working")
        bar.advance()
        bar.advance(status="done")
    assert bar.completed == 2 and "level 2" in stream.getvalue()
