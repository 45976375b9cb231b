"""bench sweep: grid parsing, the combined table, identity across backends, resume."""

from __future__ import annotations

import argparse
import csv
import functools
import io
import json
import os
import sys
from pathlib import Path

import pytest

from lightgrasp.bench.executor import ExecutorSpec
from lightgrasp.bench.sweep import SweepConfigs, SweepGrid, run_sweep
from lightgrasp.bench.trial import run_trial
from lightgrasp.cli.main import main
from lightgrasp.cli.sweep import grid_from_args, parse_seeds
from lightgrasp.errors import InputError

TIMES = {"exec_time_s", "perception_times_s", "wall_time_s", "cycle_time_s"}
GRID = SweepGrid(seeds=(911, 912), levels=(1,), trials=1, items=("soup_can", "cereal"))


def attempts(doc: dict) -> list[dict]:
    """Every attempt in file order, without the wall-clock timings."""
    return [
        {k: v for k, v in r.items() if k not in TIMES} for c in doc["cells"] for r in c["trials"]
    ]


def sweep_configs(configs) -> SweepConfigs:
    rc, tc, wc, cat = configs
    return SweepConfigs(robot_cfg=rc, task_cfg=tc, world_cfg=wc, catalogues={"default": cat})


def fail_on(seed: int, job):
    """Stop the run (like an interruption) when the job of ``seed`` comes up."""
    if job.seed == seed:
        raise InputError(f"interrupted at seed {seed}")
    return run_trial(job)


@pytest.fixture(scope="module")
def serial(configs, tmp_path_factory) -> dict:
    out = tmp_path_factory.mktemp("serial")
    return run_sweep(GRID, sweep_configs(configs), out, show_progress=False, argv=["x"])


def test_serial_sweep_writes_the_combined_table(serial, tmp_path_factory) -> None:
    assert [c["seed"] for c in serial["cells"]] == [911, 912]
    for c in serial["cells"]:
        assert c["attempts"] == 2 == len(c["trials"])
        lo, hi = c["success_ci95"]
        assert lo <= c["success_rate"] <= hi
        assert set(c["failures_by_item"]) <= {"soup_can", "cereal"}
    (pooled,) = serial["pooled"]
    assert pooled["attempts"] == 4
    assert set(serial["items"]) == {"soup_can", "cereal"}
    assert sum(e["attempts"] for e in serial["items"].values()) == 4


def test_sweep_files(configs, tmp_path) -> None:
    grid = SweepGrid(seeds=(913,), levels=(1,), trials=1, items=("soup_can",))
    doc = run_sweep(grid, sweep_configs(configs), tmp_path, show_progress=False)
    for name in ("sweep.json", "sweep.md", "sweep.csv", "sweep.png"):
        assert (tmp_path / name).is_file(), name
    assert json.loads((tmp_path / "sweep.json").read_text()) == doc
    md = (tmp_path / "sweep.md").read_text()
    assert "95% CI (Wilson)" in md and "## Failures per item" in md and "| soup_can |" in md
    (row,) = list(csv.DictReader(io.StringIO((tmp_path / "sweep.csv").read_text())))
    assert row["seed"] == "913" and float(row["ci95_low"]) <= float(row["success_rate"])
    cell = tmp_path / "cells" / "default_oracle_seed913_level1"
    assert (cell / "logs" / "level1_trial1.jsonl").is_file()


def test_local_workers_give_the_serial_attempts(serial, configs, tmp_path) -> None:
    doc = run_sweep(
        GRID,
        sweep_configs(configs),
        tmp_path,
        executor=ExecutorSpec(workers=2),
        show_progress=False,
    )
    assert attempts(doc) == attempts(serial)
    assert doc["meta"]["executor"] == "2 local workers"


def test_an_interrupted_sweep_resumes_to_the_serial_attempts(serial, configs, tmp_path) -> None:
    cfg = sweep_configs(configs)
    with pytest.raises(InputError, match="interrupted"):
        run_sweep(GRID, cfg, tmp_path, show_progress=False, job_fn=functools.partial(fail_on, 912))
    partial = json.loads((tmp_path / "sweep.json").read_text())
    assert [c["trials_done"] for c in partial["cells"]] == [1, 0]
    doc = run_sweep(GRID, cfg, tmp_path, resume=True, show_progress=False)
    assert attempts(doc) == attempts(serial)
    other = SweepGrid(seeds=(911,), levels=(1,), trials=1, items=("soup_can", "cereal"))
    with pytest.raises(InputError, match="another grid"):
        run_sweep(other, cfg, tmp_path, resume=True, show_progress=False)


def _ns(**kw) -> argparse.Namespace:
    base = dict(
        grid=None,
        seeds=None,
        levels=None,
        pipelines=None,
        catalogues=None,
        sweep_trials=None,
        sweep_items=None,
    )
    return argparse.Namespace(**{**base, **kw})


def test_grid_from_flags_and_yaml(tmp_path) -> None:
    assert parse_seeds("0-3,7") == (0, 1, 2, 3, 7)
    assert parse_seeds([4, 5]) == (4, 5) and parse_seeds(6) == (6,)
    grid_yaml = tmp_path / "grid.yaml"
    grid_yaml.write_text("seeds: 1-2\nlevels: all\npipelines: [oracle, one-stage]\ntrials: 3\n")
    g = grid_from_args(_ns(grid=grid_yaml, sweep_trials=2))
    assert g.seeds == (1, 2) and g.levels == (1, 2, 3) and g.trials == 2
    assert g.pipelines == ("oracle", "one-stage") and g.catalogues == ("default",)
    assert len(g.cells()) == 2 * 3 * 2


@pytest.mark.parametrize(
    ("kw", "message"),
    [
        ({"seeds": "3-1"}, "seeds must be"),
        ({"seeds": "a"}, "seeds must be"),
        ({"seeds": "1,1"}, "duplicates"),
        ({"levels": "4"}, "--level"),
        ({"sweep_trials": 0}, "trials"),
        ({"sweep_items": "soup_can", "levels": "1,2"}, "exactly one level"),
    ],
)
def test_bad_grids_are_refused(kw, message) -> None:
    with pytest.raises(InputError, match=message):
        grid_from_args(_ns(**kw))


def test_unknown_grid_yaml_key(tmp_path) -> None:
    bad = tmp_path / "g.yaml"
    bad.write_text("seed: 3\n")
    with pytest.raises(InputError, match="unknown keys"):
        grid_from_args(_ns(grid=bad))


@pytest.mark.parametrize(
    "argv",
    [
        ["bench", "sweep", "--pipelines", "nope"],
        ["bench", "sweep", "--workers", "0"],
        ["bench", "sweep", "--workers", "2", "--ray"],
        ["bench", "sweep", "--catalogues", "no/such.yaml"],
        ["bench", "--workers", "0", "--perception", "oracle"],
        ["bench", "--faults", "all", "--workers", "2"],
    ],
)
def test_cli_bad_input_exits_2(argv, tmp_path, capsys) -> None:
    assert main([*argv, "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "error" in err[0]


def test_cli_ray_without_ray_names_the_extra(monkeypatch, tmp_path, capsys) -> None:
    monkeypatch.setitem(sys.modules, "ray", None)
    assert main(["bench", "sweep", "--ray", "--out", str(tmp_path)]) == 2
    assert ".[cluster]" in capsys.readouterr().err


def test_cli_sweep_runs(tmp_path, capsys) -> None:
    os.environ.setdefault("MUJOCO_GL", "egl")
    argv = ["bench", "sweep", "--seeds", "914", "--items", "soup_can", "--no-progress"]
    assert main([*argv, "--out", str(tmp_path)]) == 0
    assert "pooled over seeds" in capsys.readouterr().out
    doc = json.loads(Path(tmp_path / "sweep.json").read_text())
    assert doc["meta"]["finished"] and doc["cells"][0]["attempts"] == 1
