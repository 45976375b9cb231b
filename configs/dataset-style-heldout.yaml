# yaml-language-server: $schema=../docs/schemas/dataset.json
# lightgrasp dataset generator: the HELD-OUT STYLE split (test frames only; never train on it).
# Scenes, views and labels as configs/dataset.yaml; appearance and sensor outside the
# training ranges of configs/dataset.yaml and configs/dataset-dr.yaml (see the comments).
# Loaded by lightgrasp.data.config.load_dataset_config; unknown keys are errors.
# Units: metres and degrees (_deg); probabilities in [0, 1]. See docs/dataset.md.

image:
  format: png              # png (lossless) | jpg
  jpeg_quality: 95

scene:
  # Items on the grasp board: a random subset of the 16 catalogue items in a random
  # order, or (with level_prob) one benchmark level's full set in catalogue order.
  row_items: [3, 7]         # [min, max] items in the grasp-board row
  level_prob: 0.35          # probability that the row is exactly one level's item set
  lying_prob: 0.4           # each item that allows "lying" lies with this probability
  lower_board_prob: 0.4     # probability of more (labelled) items on the board below
  lower_board_items: [1, 3]
  distractor_prob: 0.35     # probability of unlabelled distractor shapes in the row
  distractors: [1, 2]

views:
  far_prob: 0.5             # far view (start pose); otherwise the aligned near view
  right_prob: 0.3           # right sensor instead of the left one
  far:
    base_xy_m: [0.15, 0.30]   # +- uniform jitter of the start pose (x, y)
    base_yaw_deg: 6
    joint_deg: 2.0            # +- uniform jitter of every observe joint
  near:
    base_xy_m: [0.03, 0.03]   # +- base landing error after the alignment
    base_yaw_deg: 3
    target_m: 0.02            # +- error of the far estimate of the item centre
    distance_m: 0.05          # +- along x: nearer / further than the designed distance
    joint_deg: 1.0

appearance:
  # Held-out STYLE split: every range below lies outside (or at the far end of) the
  # training ranges of configs/dataset.yaml AND configs/dataset-dr.yaml, so the split
  # measures generalisation to an unseen camera / shop, not interpolation.
  light_diffuse: [0.5, 1.6]   # same as dataset-dr (intensity is covered by exposure below)
  light_dir: 0.6              # > 0.35 (dr) / 0.25 (default): light from steeper sides
  headlight: [0.5, 0.6]       # <= 0.6 (dr) / < 0.7 (default): a darker room
  item_tint: 0.07             # same (item identity: the classes must stay recognisable)
  scene_tint: 0.25            # > 0.15 (dr) / 0.10: stronger scene colour shifts
  shadow_prob: 1.0            # shadows always on (training: 0 / 50 %)
  light_kelvin: [2500, 3400]  # warm tungsten light: below the training 4000-8000 K
  gloss_prob: 1.0             # every label glossy (training: 0 / 50 %)
  specular: [0.7, 1.0]        # > 0.6, the training maximum
  shininess: [0.8, 1.0]       # > 0.7, the training maximum
  reflectance: [0.2, 0.35]    # > 0.15, the training maximum
  background_prob: 0.6        # textured floors more often than the training 30 %
  shelf_texture_prob: 0.5   # more often than the training 20 %
  distractor_label_prob: 0.8  # more label-like clutter than the training 40 %

sensor:
  brightness: 0.2             # the paper's augmentation, as in training
  noise_sigma: [4.0, 8.0]     # > 3, the training maximum
  blur_prob: 0.25
  blur_sigma: [0.3, 1.0]
  motion_blur_prob: 1.0       # always (training 0 / 30 %)
  motion_blur_px: [9, 14]     # > 7 px, the training maximum
  exposure_ev: [-1.2, -0.8]   # under-exposed: below the training -0.6 EV
  white_balance: [0.12, 0.2]  # |R, B gain error| above the training 0.08
  jpeg_prob: 1.0
  jpeg_quality: [25, 50]      # below 60, the lowest training quality
  depth_edge_px: 3            # > 1 (training)
  depth_dark_luma: 50
  depth_dark_dropout: 0.6     # > 0.3 (training)
  depth_bright_luma: 240
  depth_bright_dropout: 0.8   # > 0.5 (training)

labels:
  min_visible_fraction: 0.30  # visible / unoccluded pixels of an item
  min_pixels: 40              # visible pixels
  polygon_epsilon_px: 1.0     # cv2.approxPolyDP tolerance

contact_sheet:
  columns: 4
  rows: 3
  thumb_width: 336

# Unlabelled distractor shapes, in the item catalogue's format (configs/items.yaml); the
# generator recolours them at random in every frame. Level 9 keeps them out of the
# benchmark levels; their names must not clash with the catalogue.
distractors:
  distractor_box_tall:
    level: 9
    mass_g: 100
    color: "#808080"
    parts:
      - {shape: box, size_mm: [50, 70, 160], pos_mm: [0, 0, 80]}
  distractor_box_flat:
    level: 9
    mass_g: 100
    color: "#808080"
    parts:
      - {shape: box, size_mm: [60, 110, 45], pos_mm: [0, 0, 22.5]}
  distractor_cylinder:
    level: 9
    mass_g: 100
    color: "#808080"
    parts:
      - {shape: cylinder, size_mm: [75, 130], pos_mm: [0, 0, 65]}
  distractor_jar:
    level: 9
    mass_g: 100
    color: "#808080"
    parts:
      - {shape: cylinder, size_mm: [90, 70], pos_mm: [0, 0, 35]}
      - {shape: cylinder, size_mm: [70, 15], pos_mm: [0, 0, 77.5], color: "#404040"}
  distractor_ball:
    level: 9
    mass_g: 100
    color: "#808080"
    parts:
      - {shape: box, size_mm: [40, 40, 6], pos_mm: [0, 0, 3]}
      - {shape: sphere, size_mm: [70], pos_mm: [0, 0, 41]}
