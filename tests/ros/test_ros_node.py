"""The ROS 2 node on PyPI's rclpy, inside a loopback-only network namespace made here.

The test re-runs this file as a script (``--scenario``) under ``unshare -rn`` (or a
throw-away ``ip netns``) with only ``lo`` up: the lightgrasp node over the dry-run
devices and the replay fixture, plus a client node that sets nothing but calls
``/lightgrasp/pick`` and listens to the grasp pose, the annotated image and the status.
Skipped, with the reason, when rclpy or a network namespace is not available.
"""

from __future__ import annotations

import importlib.util
import json
import os
import shutil
import subprocess
import sys
import uuid
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from lightgrasp.geometry import make_transform, rot_x, rot_z
from lightgrasp.ros.messages import image_fields, pose_fields, quaternion_xyzw, status_json

HERE = Path(__file__).resolve()


def test_pose_fields_quaternion_matches_the_rotation() -> None:
    rng = np.random.default_rng(3)
    for _ in range(50):
        R = rot_z(rng.uniform(-np.pi, np.pi)) @ rot_x(rng.uniform(-np.pi, np.pi))
        x, y, z, w = quaternion_xyzw(R)
        # rotation matrix back from the quaternion
        Rq = np.array(
            [
                [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
            ]
        )
        np.testing.assert_allclose(Rq, R, atol=1e-12)
        assert w >= 0
    f = pose_fields(make_transform(rot_z(np.pi), np.array([0.5, 0.0, 0.2])))
    assert f["position"] == (0.5, 0.0, 0.2)
    np.testing.assert_allclose(f["orientation"], (0, 0, 1, 0), atol=1e-12)


def test_image_and_status_fields() -> None:
    img = np.zeros((4, 5, 3), np.uint8)
    f = image_fields(img)
    assert (f["height"], f["width"], f["step"], f["encoding"]) == (4, 5, 15, "rgb8")
    assert len(f["data"]) == 60
    assert json.loads(status_json(event="ready", n=1)) == {"event": "ready", "n": 1}


def _netns_command(inner: list[str]) -> tuple[list[str], list[list[str]]] | str:
    """(command, cleanup commands) running ``inner`` with only loopback, or a skip reason."""
    if shutil.which("ip") is None:
        return "the 'ip' tool (iproute2) is not installed"
    up = "ip link set lo up && exec " + " ".join(f"'{a}'" for a in inner)
    if shutil.which("unshare"):
        probe = subprocess.run(["unshare", "-rn", "true"], capture_output=True, timeout=10)
        if probe.returncode == 0:
            return ["unshare", "-rn", "sh", "-c", up], []
    if os.geteuid() == 0:
        name = f"lgtest{uuid.uuid4().hex[:8]}"
        made = subprocess.run(["ip", "netns", "add", name], capture_output=True, timeout=10)
        if made.returncode == 0:
            return ["ip", "netns", "exec", name, "sh", "-c", up], [["ip", "netns", "del", name]]
    return "no network namespace: 'unshare -rn' and 'ip netns add' both failed"


def test_node_publishes_and_serves_pick_in_a_loopback_namespace() -> None:
    if importlib.util.find_spec("rclpy") is None:
        pytest.skip("rclpy is not installed (pip install 'lightgrasp[ros]': ros-rclpy wheels)")
    made = _netns_command([sys.executable, str(HERE), "--scenario"])
    if isinstance(made, str):
        pytest.skip(made)
    cmd, cleanup = made
    env = dict(os.environ, ROS_DOMAIN_ID=str(os.getpid() % 200), RCUTILS_LOGGING_SEVERITY="WARN")
    try:
        out = subprocess.run(cmd, capture_output=True, text=True, timeout=120, env=env)
    finally:
        for c in cleanup:
            subprocess.run(c, capture_output=True, timeout=10)
    if "librmw" in out.stderr and out.returncode != 0:
        pytest.skip(f"rclpy installed without a working RMW: {out.stderr.strip()[-200:]}")
    assert out.returncode == 0, out.stdout[-2000:] + out.stderr[-3000:]
    res = json.loads(out.stdout.strip().splitlines()[-1])
    assert res["interfaces"] == ["lo"]  # loopback only
    assert res["success"] is True and res["outcome"] == "delivered"
    assert res["pose_frame"] == "base"
    np.testing.assert_allclose(res["pose_xyz"], res["grasp_xyz"], atol=1e-9)
    assert res["image"] == [376, 672, "rgb8"]
    assert {"ready", "state", "grasp", "outcome"} <= set(res["status_events"])
    assert res["refused_before_enable"] and res["refused_quiet"]  # motion only after enable
    assert res["stop"] and res["after_stop"] is False


# ----------------------------------------------------------------------------- scenario


def _scenario() -> int:
    import io
    import socket
    import threading
    import time

    import rclpy
    from geometry_msgs.msg import PoseStamped
    from rclpy.executors import MultiThreadedExecutor
    from rclpy.node import Node
    from sensor_msgs.msg import Image
    from std_msgs.msg import String
    from std_srvs.srv import Trigger

    from lightgrasp.ros.node import make_node
    from lightgrasp.task.real import annotated_image, build_run, enable, halt, prepare, run_item

    rclpy.init()
    run = build_run(None, dry_run=True, perception="mask_files", stream=io.StringIO())
    run.armed = False

    def do_enable() -> None:
        enable(run)
        prepare(run)

    node = make_node(
        lambda it: run_item(run, it),
        annotated_image,
        item="soup_can",
        enable=do_enable,
        stop=lambda: halt(run, "ROS stop service"),
        armed=lambda: run.armed,
    )
    run.log.listeners.append(
        lambda ev: (
            ev["kind"] in ("state", "grasp", "outcome")
            and node.publish_status(ev["kind"], state=ev.get("state", ""))
        )
    )
    got: dict[str, list] = {"pose": [], "image": [], "status": []}
    client = Node("lightgrasp_test_client")
    client.create_subscription(PoseStamped, "/lightgrasp/grasp_pose", got["pose"].append, 10)
    client.create_subscription(Image, "/lightgrasp/annotated_image", got["image"].append, 2)
    client.create_subscription(String, "/lightgrasp/status", got["status"].append, 50)
    srv = client.create_client(Trigger, "/lightgrasp/pick")
    enable_srv = client.create_client(Trigger, "/lightgrasp/enable")
    stop_srv = client.create_client(Trigger, "/lightgrasp/stop")
    ex = MultiThreadedExecutor()
    ex.add_node(node)
    ex.add_node(client)
    spinner = threading.Thread(target=ex.spin, daemon=True)
    spinner.start()
    deadline = time.monotonic() + 60
    if not srv.wait_for_service(timeout_sec=20):
        raise SystemExit("the pick service did not appear")
    while client.count_publishers("/lightgrasp/status") == 0 and time.monotonic() < deadline:
        time.sleep(0.05)
    time.sleep(0.5)  # let the subscriptions match before the pick publishes
    node.publish_status("ready", dry_run=True)

    def call(cli: Any) -> Any:
        fut = cli.call_async(Trigger.Request())
        while not fut.done() and time.monotonic() < deadline:
            time.sleep(0.05)
        return fut.result()

    n_cmds = len(run.printer.lines)
    refused = call(srv)  # before ~/enable: refused, nothing sent
    refused_quiet = len(run.printer.lines) == n_cmds
    if not call(enable_srv).success:
        raise SystemExit("enable failed")
    future = srv.call_async(Trigger.Request())
    while not future.done() and time.monotonic() < deadline:
        time.sleep(0.05)
    while (not got["pose"] or not got["image"]) and time.monotonic() < deadline:
        time.sleep(0.05)
    time.sleep(0.3)
    resp = future.result()
    summary = json.loads(resp.message)
    stopped = call(stop_srv)
    after_stop = call(srv)
    pose = got["pose"][0] if got["pose"] else None
    image = got["image"][0] if got["image"] else None
    result = {
        "interfaces": sorted(name for _, name in socket.if_nameindex()),
        "success": bool(resp.success),
        "outcome": summary["outcome"],
        "grasp_xyz": summary["grasp"]["tcp_pose"][:3],
        "pose_frame": pose.header.frame_id if pose else None,
        "pose_xyz": [
            round(pose.pose.position.x, 5),
            round(pose.pose.position.y, 5),
            round(pose.pose.position.z, 5),
        ]
        if pose
        else None,  # fmt: skip
        "image": [image.height, image.width, image.encoding] if image else None,
        "status_events": sorted({json.loads(m.data)["event"] for m in got["status"]}),
        "refused_before_enable": (not refused.success) and "not enabled" in refused.message,
        "refused_quiet": refused_quiet,
        "stop": bool(stopped.success) and run.task.arm.halted is not None,
        "after_stop": after_stop.success,
    }
    # stop the executor and wait for its thread before tearing rclpy down: a spinner
    # still inside the C++ executor at interpreter exit aborts the process ("terminate
    # called without an active exception", seen once in CI)
    ex.shutdown(timeout_sec=5)
    spinner.join(timeout=5)
    node.destroy_node()
    client.destroy_node()
    run.close()
    rclpy.shutdown()
    print(json.dumps(result), flush=True)
    return 0


if __name__ == "__main__" and "--scenario" in sys.argv:
    sys.exit(_scenario())
