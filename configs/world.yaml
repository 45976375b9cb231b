# yaml-language-server: $schema=../docs/schemas/world.json
# lightgrasp site map: the benchmark world (paper sec. 2.5). Loaded by
# lightgrasp.config.world.load_world_config; the simulator builds the scene from it and
# the task loop reads the same file for its navigation targets. Unknown keys are errors.
# Units: metres and degrees (_deg). World frame: floor, z up; the shelf front faces -x,
# the robot starts in front of it facing +x, the delivery table is behind the robot.

shelf:
  front_x: 2.0            # world x of the boards' front edge
  center_y: 0.0
  width: 1.40             # along y (outside of the side panels)
  depth: 0.40             # along x
  board_thickness: 0.02
  # z of each board's top surface; grasp_board indexes this list. The grasp board is
  # reachable with the TCP level (arm base z 0.31 m, envelope z [-0.15, 0.60]) and has
  # 0.93 m headroom below the next board: a top grasp needs the UR wrist above the item.
  board_tops: [0.10, 0.45, 1.40]
  grasp_board: 1
  height: 1.45            # side and back panels
  color: "#b98a5a"
  # Where the scene generator puts the items (on the grasp board, left to right as the
  # robot sees them, i.e. from +y to -y).
  row:
    setback: 0.12         # item footprint centre behind the front edge
    length: 1.20          # usable length of the board, centred on center_y
    min_gap: 0.05         # the paper's minimum spacing between item footprints
    extra_gap: 0.05       # up to this much random extra spacing per gap
    shift: 0.05           # random shift of the whole row along y
    depth_jitter: 0.015   # random +- offset of each item along x
    yaw_jitter_deg: 8     # random +- yaw of every item
    lying_yaw_deg: 25     # random +- yaw of lying items (Level 2)

table:
  center_x: -1.60
  center_y: 0.0
  size_x: 0.80
  size_y: 1.20
  height: 0.45            # top surface z (level with the grasp board)
  color: "#8c8c8c"
  # Delivery zone on the table top (world x/y intervals), marked green in the scene.
  zone_x: [-1.46, -1.22]
  zone_y: [-0.45, 0.45]
  # Delivery slots: world (x, y) points inside the zone, used in order.
  slots:
    - [-1.34, 0.375]
    - [-1.34, 0.225]
    - [-1.34, 0.075]
    - [-1.34, -0.075]
    - [-1.34, -0.225]
    - [-1.34, -0.375]
  # Base pose that faces the table with the zone inside the arm's reach.
  approach: {x: -0.70, y: 0.0, yaw_deg: 180}

robot:
  start: {x: 0.50, y: 0.0, yaw_deg: 0}   # ~1.5 m in front of the shelf, facing it
  # "Observe" joints (deg): tool z horizontal towards the shelf, tool y up, the left
  # camera sees the whole grasp-board row from the start pose.
  observe_q_deg: [0.0, -90.0, -120.0, 30.0, 90.0, 180.0]

sim:
  timestep: 0.002
  impratio: 10
  contact_force_limit_n: 150   # arm link / gripper body contact force that stops a move
  base_yaw_acc_deg_s2: 60
  settle_timeout_s: 1.5
