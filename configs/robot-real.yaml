# yaml-language-server: $schema=../docs/schemas/robot-real.json
# lightgrasp real hardware: the paper's robot (UR16e on a MiR100, Robotiq 2F-85 on the
# UR's URCap socket, ZED 2i eye-in-hand). Loaded by
# lightgrasp.config.hardware.load_hardware_config; unknown keys are errors. Paths are
# relative to this file. Used by `lightgrasp hw check`, `lightgrasp pick` and
# `lightgrasp pack` (see docs/hardware.md). The addresses below are the MiR's factory
# network (192.168.12.x) with the UR on .30: change them to your robot's.
name: ur16e-mir100-2f85-zed2i-real

robot_config: robot.yaml      # arm model, frames, envelope, gripper, speeds (shared with sim)
task_config: task.yaml
world_config: world.yaml      # the site map; the MiR map frame is the world frame
items_config: items.yaml

arm:
  enabled: true
  host: 192.168.12.30         # UR controller (RTDE port 30004)
  frequency_hz: -1            # RTDE frequency; -1 = ur_rtde's default
  # IK for move_l targets: ours (closed form, default) | controller
  # (getInverseKinematics(x, qnear)) | both (both solved and compared).
  ik: ours
  ik_tolerance_deg: 1.0       # both: largest joint disagreement accepted
  fk_tolerance_mm: 2.0        # both / hw check: our FK vs the controller's flange pose
  stop_deceleration: 2.0      # stopL m/s^2, stopJ rad/s^2

gripper:
  enabled: true
  host: 192.168.12.30         # the Robotiq URCap listens on the UR controller
  port: 63352
  timeout_s: 2.0              # one GET / SET request -> reply
  motion_timeout_s: 5.0       # activate / open / close until the fingers stop
  poll_s: 0.02
  speed_mm_s: 150.0           # default finger speed (SPE 255)
  force_range_n: [20.0, 235.0]      # FOR 0 = 20 N .. FOR 255 = 235 N (linear)
  speed_range_mm_s: [20.0, 150.0]   # SPE 0 .. SPE 255 (linear)
  calibration:                # measured POS at the open and closed stops
    pos_open: 0               # 85 mm
    pos_closed: 228           # 0 mm: a 2F-85 stops near 228; measure with `lightgrasp hw calibrate-gripper`
    stroke_mm: 85.0

base:
  enabled: true
  host: 192.168.12.20         # MiR100 factory address
  port: 80
  user: distributor
  password_env: MIR_PASSWORD  # the password is read from this environment variable
  timeout_s: 5.0
  poll_s: 0.5
  move_timeout_s: 120.0
  goal_tolerance_m: 0.05      # /status position after "Done" must be this close
  goal_tolerance_deg: 3.0
  orientation_units: deg      # MiR reports and takes orientation in degrees
  move_mission:
    # A mission made in the MiR web interface with one "Move to coordinate" action whose
    # X, Y and Orientation are mission variables named as below.
    guid: 00000000-0000-0000-0000-000000000000
    # plus a "Set planner settings" action (maximum speed) using the variable "speed":
    # lightgrasp sends robot.yaml speeds.base_m_s there with every move.
    parameters: {x: x, y: y, yaw: orientation, speed: speed}
    priority: 0

camera:
  type: zed                   # zed | realsense | replay
  cam2flange: robot           # robot = robot.yaml tool2camera; or a UR pose [x, y, z, rx, ry, rz]
  timeout_s: 2.0
  zed: {serial: 0, resolution: VGA, depth_mode: NEURAL, fps: 30}
  realsense: {serial: "", size: [640, 480], fps: 30, bag: ""}
  replay: {folder: ../tests/fixtures/replay}

perception:
  kind: auto                  # auto | model | mask_files (replay frames that ship labels)
  model_dir: ../models        # detector.onnx, segmenter.onnx
  pipeline: two-stage-crop    # perception pipeline name

dry_run:
  replay_folder: ../tests/fixtures/replay
