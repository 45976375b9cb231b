"""The ROS 2 node ``lightgrasp`` (rclpy from the ``ros`` extra).

Interfaces (relative to the node, i.e. ``/lightgrasp/...``):

- service ``~/enable`` (``std_srvs/srv/Trigger``): arms the robot (the node starts
  disarmed: no motion, not even the gripper's activation, before this call), then
  prepares it (gripper activated and opened, arm to the observe joints, base to the
  start pose);
- service ``~/stop`` (Trigger): halts at once, from its own thread even while a pick
  runs: stopJ / stopL, the MiR paused and its queue cleared, every later command
  refused; ``~/reset`` (Trigger) clears the halt and leaves the robot disarmed;
- service ``~/pick`` (``std_srvs/srv/Trigger``): runs one pick of the item named by the
  node parameter ``item`` (``ros2 param set /lightgrasp item soup_can``); the response's
  ``success`` is "delivered", its ``message`` the result as JSON; refused while the
  robot is not enabled;
- ``~/grasp_pose`` (``geometry_msgs/msg/PoseStamped``, ``frame_id`` "base" = the UR
  base frame): the planned TCP grasp pose of each attempt;
- ``~/annotated_image`` (``sensor_msgs/msg/Image``, rgb8): the near view with the mask
  contour, PCA axes and the grasp;
- ``~/status`` (``std_msgs/msg/String``): JSON ``{"event": ..., ...}`` for "ready", each
  state change, "grasp" and each "outcome".

A custom srv with the item in the request would need rosidl code generation, which
PyPI's wheels do not offer; Trigger plus a parameter needs none. Run:
``python -m lightgrasp.ros.node --config configs/robot-real.yaml [--dry-run]``.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable
from typing import Any

from lightgrasp.ros.messages import image_fields, pose_fields, status_json

FRAME_ID = "base"


def make_node(
    pick: Callable[[str], Any],
    annotate: Callable[[Any], Any],
    *,
    item: str = "",
    name: str = "lightgrasp",
    enable: Callable[[], None] | None = None,
    stop: Callable[[], None] | None = None,
    reset: Callable[[], None] | None = None,
    armed: Callable[[], bool] = lambda: True,
) -> Any:
    """The rclpy node around ``pick(item) -> AttemptResult`` (rclpy must be initialised).

    ``enable`` / ``stop`` / ``reset`` back the services of the same names; ``armed()``
    says whether a pick may move the robot. Every service is in a reentrant callback
    group: with a multi-threaded executor ``~/stop`` runs while ``~/pick`` does.
    Returns the node; its ``publish_status(event, **fields)`` method feeds ``~/status``.
    """
    from geometry_msgs.msg import PoseStamped
    from rclpy.callback_groups import ReentrantCallbackGroup
    from rclpy.node import Node
    from sensor_msgs.msg import Image
    from std_msgs.msg import String
    from std_srvs.srv import Trigger

    from lightgrasp.task.real import result_summary

    class GraspNode(Node):  # type: ignore[misc]
        def __init__(self) -> None:
            super().__init__(name)
            self.declare_parameter("item", item)
            self.pose_pub = self.create_publisher(PoseStamped, "~/grasp_pose", 10)
            self.image_pub = self.create_publisher(Image, "~/annotated_image", 2)
            self.status_pub = self.create_publisher(String, "~/status", 50)
            group = ReentrantCallbackGroup()
            self.create_service(Trigger, "~/pick", self._on_pick, callback_group=group)
            for srv, fn in (("enable", enable), ("stop", stop), ("reset", reset)):
                if fn is not None:
                    self.create_service(Trigger, f"~/{srv}", self._action(srv, fn),
                                        callback_group=group)  # fmt: skip

        def publish_status(self, event: str, **fields: Any) -> None:
            self.status_pub.publish(String(data=status_json(event=event, **fields)))

        def _action(self, what: str, fn: Callable[[], None]) -> Callable[[Any, Any], Any]:
            def serve(request: Any, response: Any) -> Any:
                try:
                    fn()
                    response.success, response.message = True, what
                except Exception as exc:  # noqa: BLE001 - answered, never raised into rclpy
                    response.success, response.message = False, f"{what} failed: {exc}"
                self.publish_status(what, success=bool(response.success))
                return response

            return serve

        def _on_pick(self, request: Any, response: Any) -> Any:
            wanted = str(self.get_parameter("item").value or "")
            if not wanted:
                response.success, response.message = False, "set the 'item' parameter first"
                return response
            if not armed():
                response.success = False
                response.message = "the robot is not enabled: call ~/enable first"
                return response
            res = pick(wanted)
            if res.grasp is not None:
                msg = PoseStamped()
                msg.header.frame_id = FRAME_ID
                msg.header.stamp = self.get_clock().now().to_msg()
                f = pose_fields(res.grasp.tcp2base)
                p, q = msg.pose.position, msg.pose.orientation
                p.x, p.y, p.z = f["position"]
                q.x, q.y, q.z, q.w = f["orientation"]
                self.pose_pub.publish(msg)
            img = annotate(res)
            if img is not None:
                im = Image()
                im.header.frame_id = "camera"
                im.header.stamp = self.get_clock().now().to_msg()
                for k, v in image_fields(img).items():
                    setattr(im, k, v)
                self.image_pub.publish(im)
            summary = result_summary(res)
            response.success = res.outcome.value == "delivered"
            response.message = json.dumps(summary, default=str)
            return response

    return GraspNode()


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m lightgrasp.ros.node", description=__doc__)
    p.add_argument("--config", default=None, help="hardware YAML (configs/robot-real.yaml)")
    p.add_argument("--dry-run", action="store_true", help="dry-run devices over a replay")
    p.add_argument("--replay", default=None, help="replay folder")
    p.add_argument("--perception", default=None, choices=("auto", "model", "mask_files"))
    p.add_argument("--item", default="", help="initial value of the 'item' parameter")
    args, ros_args = p.parse_known_args(argv)
    try:
        import rclpy
    except ImportError as exc:
        print(f"rclpy is not installed ({exc}): pip install 'lightgrasp[ros]'", file=sys.stderr)
        return 2
    from rclpy.executors import MultiThreadedExecutor

    from lightgrasp.task import real

    run = real.build_run(
        args.config, dry_run=args.dry_run, replay=args.replay, perception=args.perception
    )
    run.armed = False  # the node starts disarmed, dry run included: ~/enable first
    rclpy.init(args=ros_args)

    def enable() -> None:
        real.enable(run)
        real.prepare(run)

    node = make_node(
        lambda it: real.run_item(run, it),
        real.annotated_image,
        item=args.item,
        enable=enable,
        stop=lambda: real.halt(run, "ROS stop service", source="ros"),
        reset=lambda: real.reset(run),
        armed=lambda: run.armed,
    )

    def on_event(ev: dict[str, Any]) -> None:
        if ev["kind"] in ("state", "grasp", "outcome", "halt"):
            fields = {k: v for k, v in ev.items() if k not in ("kind", "t_wall")}
            node.publish_status(ev["kind"], **fields)

    run.log.listeners.append(on_event)
    executor = MultiThreadedExecutor()
    executor.add_node(node)
    try:
        node.publish_status("ready", dry_run=args.dry_run, armed=False)
        executor.spin()
    except KeyboardInterrupt:
        real.halt(run, "Ctrl-C", source="ros")
    finally:
        run.close()
        node.destroy_node()
        if rclpy.ok():
            rclpy.shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
