# yaml-language-server: $schema=../docs/schemas/robot.json
# lightgrasp robot model: the paper's mobile manipulator (UR16e on a MiR100,
# Robotiq 2F-85, ZED 2i eye-in-hand). Units: metres, radians unless the key says _deg,
# _mm or _n. Loaded by lightgrasp.config.load_robot_config; unknown keys are errors.
name: ur16e-mir100-2f85-zed2i

arm:
  model: UR16e
  # Standard DH (Universal Robots' published table; equals the controller's base and
  # flange frames). The paper's Table 1 is the same arm in the modified (Craig) form.
  dh:
    a: [0.0, -0.4784, -0.36, 0.0, 0.0, 0.0]
    alpha: [1.5707963267948966, 0.0, 0.0, 1.5707963267948966, -1.5707963267948966, 0.0]
    d: [0.1807, 0.0, 0.0, 0.17415, 0.11985, 0.11655]
    theta_offset: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
  joint_limits_deg: [[-360, 360], [-360, 360], [-360, 360], [-360, 360], [-360, 360], [-360, 360]]
  link_masses_kg: [7.369, 10.450, 4.321, 2.180, 2.033, 0.907]
  # q-near: a joint solution further than this from the current joints (max abs
  # difference, degrees) is treated as out of range by the task (fallback 4).
  max_joint_jump_deg: 175.0

frames:
  # mobile base frame (on the floor, centre of the MiR) -> arm base frame
  mobile2arm_base: {x: 0.085, y: 0.0, z: 0.310, yaw_deg: 0.0}
  # flange -> tool: identity; d6 = 0.11655 is already in the standard DH table
  # (the paper's T_end-effector^6 is that same d6: do not add it twice).
  # tool (= flange) -> left camera optical frame (OpenCV: x right, y down, z forward).
  # Translation from the paper; the camera sits above the gripper (tool +y) looking
  # along the tool z axis, pitched down by pitch_deg towards the fingers.
  tool2camera: {x: 0.0635, y: 0.130, z: 0.030, pitch_deg: 25.0}
  # flange -> TCP (centre between the 2F-85 fingertip pads)
  flange2tcp: {x: 0.0, y: 0.0, z: 0.160}

envelope:
  # Work envelope of the TCP in the arm base frame. X from the paper (section 2.3);
  # Y and Z chosen for the shelf task: Y keeps the target within +-0.30 m of the arm's
  # forward axis after alignment, Z spans the shelf boards reachable with the TCP level.
  x: [0.40, 0.75]
  y: [-0.30, 0.30]
  z: [-0.15, 0.60]

gripper:
  model: Robotiq 2F-85
  stroke_mm: [0.0, 85.0]
  force_n: [20.0, 235.0]
  default_force_n: 20.0
  speed_mm_s: [20.0, 150.0]
  finger_width_mm: 22.0       # pad extent across the approach, along the closing plane
  finger_thickness_mm: 10.0   # pad thickness along the closing direction
  finger_depth_mm: 38.0       # pad length along the approach direction
  clearance_mm: 5.0           # free space wanted around each finger (enhanced box)
  palm_width_mm: 92.0         # gripper body along the closing direction
  palm_height_mm: 64.0        # gripper body across the closing direction
  palm_setback_mm: 55.0       # TCP -> front face of the gripper body, along the approach

speeds:
  linear_m_s: 0.25
  linear_acc_m_s2: 0.5
  joint_rad_s: 1.05
  joint_acc_rad_s2: 1.4
  base_m_s: 0.6
  base_acc_m_s2: 0.5
  base_yaw_rad_s: 0.6

camera:
  model: ZED 2i
  width: 672
  height: 376
  fovy_deg: 70.0
  baseline_m: 0.12
  depth_range_m: [0.3, 20.0]
  housing_mm: [175.0, 32.0, 30.0]   # the grasp planner keeps it clear of neighbours
  housing_back_mm: 18.0
