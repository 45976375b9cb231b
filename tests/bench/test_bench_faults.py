"""Fault injection: each fallback of the paper ends in its specified outcome, with no
command outside the envelope and no motion after a halt."""

import json

import pytest

from lightgrasp.bench.faults import FAULTS, parse_faults, run_fault, run_fault_campaign
from lightgrasp.cli.main import main
from lightgrasp.errors import InputError

QUICK = (
    "camera_both",
    "item_missing",
    "base_stops_short",
    "depth_nan_once",
    "joints_nan_persistent",
    "obstacle_in_path",
    "grasp_lost",
)


@pytest.mark.parametrize("name", QUICK)
def test_fault_ends_in_its_expected_outcome(name, configs) -> None:
    rc, tc, wc, cat = configs
    r = run_fault(
        FAULTS[name], level=1, seed=123, robot_cfg=rc, task_cfg=tc, world_cfg=wc, catalogue=cat
    )
    assert r.observed == r.expected, r.reason
    assert r.matched and not r.exception and r.outside_envelope == 0
    assert not r.moved_after_halt
    if name == "camera_both":
        assert r.commands_accepted == 0  # halted before any motion
    if name == "base_stops_short":
        assert "no possible solutions" in r.reason
    if name == "grasp_lost":
        assert "place" not in r.states  # never placed


def test_campaign_writes_its_report(tmp_path, configs) -> None:
    rc, tc, wc, cat = configs
    results = run_fault_campaign(
        parse_faults("camera_left,low_confidence"),
        levels=(2,),
        seed=4,
        out_dir=tmp_path,
        robot_cfg=rc,
        task_cfg=tc,
        world_cfg=wc,
        catalogue=cat,
        show_progress=False,
    )
    assert [r.matched for r in results] == [True, True]
    data = json.loads((tmp_path / "faults.json").read_text())
    assert data["schema"] == "lightgrasp.faults/1" and len(data["results"]) == 2
    md = (tmp_path / "faults.md").read_text()
    assert "2 of 2 injected faults ended in their expected outcome" in md
    assert (tmp_path / "logs" / "fault_level2_camera_left.jsonl").is_file()


def test_parse_faults() -> None:
    assert len(parse_faults("all")) == len(FAULTS)
    assert [f.name for f in parse_faults("grasp_lost, camera_left")] == [
        "grasp_lost",
        "camera_left",
    ]
    with pytest.raises(InputError, match="unknown fault nope"):
        parse_faults("nope")


def test_cli_unknown_fault_exits_2(tmp_path, capsys) -> None:
    assert main(["bench", "--faults", "meteor", "--out", str(tmp_path)]) == 2
    assert "unknown fault meteor" in capsys.readouterr().err


@pytest.mark.slow
def test_every_fault_on_every_level(tmp_path) -> None:
    assert (
        main(
            ["bench", "--level", "all", "--faults", "all", "--out", str(tmp_path), "--no-progress"]
        )
        == 0
    )
    data = json.loads((tmp_path / "faults.json").read_text())
    res = data["results"]
    assert len(res) == 3 * len(FAULTS)
    assert all(r["matched"] for r in res)
    assert sum(r["outside_envelope"] for r in res) == 0
    assert not any(r["exception"] for r in res)
