"""An interrupted benchmark leaves valid files; --resume ends with the same results as an
uninterrupted run with the same seed."""

import json
import os
import signal
import subprocess
import sys
import time

ARGS = [
    "bench",
    "--level",
    "1",
    "--items",
    "soup_can,cereal",
    "--trials",
    "2",
    "--seed",
    "5",
    "--perception",
    "oracle",
    "--no-progress",
]


def _cmd(out, *extra):
    return [sys.executable, "-m", "lightgrasp", *ARGS, "--out", str(out), *extra]


def _key(rec):
    return (
        rec["level"],
        rec["trial"],
        rec["item"],
        rec["success"],
        rec["outcome"],
        tuple(round(x, 6) for x in rec["grasp"].get("command", [])),
    )


def _records(path):
    data = json.loads(path.read_text())
    return sorted(
        _key(r)
        for lv in data["levels"].values()
        for it in lv["items"].values()
        for r in it["trials"]
    )


def test_kill_then_resume_matches_an_uninterrupted_run(tmp_path) -> None:
    env = {**os.environ, "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")}
    cut = tmp_path / "cut"
    proc = subprocess.Popen(_cmd(cut), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, env=env)
    results = cut / "results.json"
    deadline = time.monotonic() + 240
    try:
        while time.monotonic() < deadline:
            if results.is_file() and json.loads(results.read_text()).get("levels"):
                n = sum(
                    len(it["trials"])
                    for lv in json.loads(results.read_text())["levels"].values()
                    for it in lv["items"].values()
                )
                if n >= 1:
                    break
            time.sleep(0.2)
        proc.send_signal(signal.SIGKILL)
    finally:
        proc.wait(timeout=30)
    partial = json.loads(results.read_text())  # valid JSON, not half-written
    assert partial["schema"] == "lightgrasp.bench/1"
    r = subprocess.run(_cmd(cut, "--resume"), capture_output=True, text=True, env=env, timeout=600)
    assert r.returncode == 0, r.stderr
    full = tmp_path / "full"
    r2 = subprocess.run(_cmd(full), capture_output=True, text=True, env=env, timeout=600)
    assert r2.returncode == 0, r2.stderr
    assert _records(results) == _records(full / "results.json")
    assert len(_records(results)) == 4
