"""``lightgrasp items random`` and ``bench --random-items``: output, and bad input as one
line with exit code 2."""

from __future__ import annotations

import json

import pytest

from lightgrasp.cli.main import main
from lightgrasp.config.items import load_item_catalogue


def test_items_random_writes_a_loadable_catalogue(tmp_path, capsys):
    out = tmp_path / "cat.yaml"
    assert main(["items", "random", "--seed", "3", "--count", "16", "--out", str(out)]) == 0
    assert "16 items (seed 3)" in capsys.readouterr().out
    cat = load_item_catalogue(out)
    assert len(cat.items) == 16 and {i.level for i in cat.items} == {1, 2, 3}
    assert main(["items", "random", "--seed", "3", "--count", "16"]) == 0
    assert capsys.readouterr().out == out.read_text()


def test_items_random_json_names_the_families(capsys):
    assert main(["items", "random", "--seed", "9", "--count", "5", "--level", "3", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["seed"] == 9 and len(data["items"]) == 5
    for row in data["items"]:
        assert row["level"] == 3 and row["name"].startswith(row["family"] + "_")


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["items", "random", "--seed", "-1"], "--seed must be"),
        (["items", "random", "--count", "0"], "count must be"),
        (["items", "random", "--count", "2"], "at least one item per level"),
        (["items", "random", "--level", "5"], "--level must be"),
        (["bench", "--random-items", "0"], "count must be"),
        (["bench", "--random-items", "16", "--items", "honey", "--level", "2"], "--random-items"),
        (["bench", "--random-items", "16", "--faults", "all"], "--faults"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(argv, message, capsys, tmp_path):
    assert main([*argv, "--out", str(tmp_path / "o")] if argv[0] == "bench" else argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0]
