# yaml-language-server: $schema=../docs/schemas/items.json
# lightgrasp item catalogue: the paper's benchmark items (Mansakul et al. 2025, sec. 2.5
# and 3) as MuJoCo shape primitives. Loaded by lightgrasp.config.items.load_item_catalogue;
# unknown keys are errors. Add an item by adding an entry: no code needed.
#
# Units: millimetres (_mm), grams (_g), degrees (_deg). Sizes are full real dimensions:
#   box [x, y, z]; cylinder [diameter, height]; capsule [diameter, total length];
#   ellipsoid [x, y, z]; sphere [diameter]; ring [outer d, inner d, width] (+ segments).
# Item frame (upright pose): origin at the centre of the item's bottom, z up, x into the
# shelf (away from the robot), y to the robot's left: the camera sees the y-z face.
# pos_mm is a part's centre in the item frame; rpy_deg its rotation (R = Rz Ry Rx).
# poses: the poses the scene generator may use ("upright" = the frame above; "lying" =
# rotated by lying_rpy_deg, default [90, 0, 0]: the item's top points to the robot's
# right). The item's mass is spread over its colliding parts by volume.
# label: a procedural texture (pattern plain | bands | stripes | text | checker | dots,
# drawn in `colors` over the part colour, optional `text`). visual_only parts do not
# collide and carry no mass.
# grasp_hints: known-in-advance grasp metadata ("object metadata stored per class",
# paper sec. 4): point_mm in the item frame, fingers closing along the item's close_axis
# across width_mm, approach front (tool z along item +x) or top (tool z down).
#
# Masses: Level 1 and 2 from the paper's tables 2 and 3. Level 3 masses are not in the
# paper; they are typical retail values chosen here (noted per item).
# Bags and bottles are rigid approximations: MuJoCo rigid bodies cannot deform.

items:
  # ---------------------------------------------------------------- Level 1 (upright)
  water_bottle:
    level: 1
    display_name: Water bottle
    mass_g: 526
    mass_source: paper table 2
    friction: 0.6
    poses: [upright]
    color: "#a9d8f2"
    parts:
      - {shape: cylinder, size_mm: [65, 160], pos_mm: [0, 0, 80],
         label: {pattern: text, colors: ["#1565c0", "#ffffff"], text: "AQUA"}}
      - {shape: ellipsoid, size_mm: [65, 65, 44], pos_mm: [0, 0, 160]}
      - {shape: cylinder, size_mm: [28, 18], pos_mm: [0, 0, 188]}
      - {shape: cylinder, size_mm: [31, 14], pos_mm: [0, 0, 202], color: "#0d47a1"}

  sparkling_can:
    level: 1
    display_name: Sparkling can
    mass_g: 268
    mass_source: paper table 2
    friction: 0.5
    poses: [upright]
    color: "#c8102e"
    parts:
      - {shape: cylinder, size_mm: [66, 115], pos_mm: [0, 0, 57.5],
         label: {pattern: stripes, colors: ["#e6e6e6", "#ffd400"], text: "FIZZ", count: 6}}
      - {shape: cylinder, size_mm: [54, 2], pos_mm: [0, 0, 115.5], color: "#d0d0d0",
         visual_only: true}

  cereal:
    level: 1
    display_name: Cereal box
    mass_g: 32
    mass_source: paper table 2 (a single-serve box)
    friction: 0.5
    poses: [upright]
    color: "#f7c600"
    parts:
      - {shape: box, size_mm: [30, 60, 95], pos_mm: [0, 0, 47.5],
         label: {pattern: checker, colors: ["#d62728", "#f7c600"], text: "CORN", count: 4}}

  egg_toy:
    level: 1
    display_name: Egg-shaped toy
    mass_g: 53
    mass_source: paper table 2
    friction: 0.6
    poses: [upright]
    color: "#ff8c1a"
    notes: stands on a small base disc so that the egg does not roll
    parts:
      - {shape: cylinder, size_mm: [34, 6], pos_mm: [0, 0, 3], color: "#ffffff"}
      - {shape: ellipsoid, size_mm: [50, 50, 64], pos_mm: [0, 0, 37],
         label: {pattern: dots, colors: ["#7e2fd0", "#ffffff"], count: 9}}

  protein_drink:
    level: 1
    display_name: Protein drink
    mass_g: 387
    mass_source: paper table 2
    friction: 0.6
    poses: [upright]
    color: "#f5f5f5"
    parts:
      - {shape: cylinder, size_mm: [66, 150], pos_mm: [0, 0, 75],
         label: {pattern: bands, colors: ["#2ca02c", "#111111"], text: "PROTEIN", count: 2}}
      - {shape: cylinder, size_mm: [42, 24], pos_mm: [0, 0, 162], color: "#1b7a1b"}

  soup_can:
    level: 1
    display_name: Campbell soup can
    mass_g: 337
    mass_source: paper table 2 (Campbell)
    friction: 0.5
    poses: [upright]
    color: "#ffffff"
    parts:
      - {shape: cylinder, size_mm: [66, 101], pos_mm: [0, 0, 50.5],
         label: {pattern: bands, colors: ["#d0021b", "#ffffff"], text: "SOUP", count: 1}}

  # ---------------------------------------------------------- Level 2 (upright, lying)
  glass:
    level: 2
    display_name: Plastic cup
    mass_g: 17
    mass_source: paper table 3
    friction: 0.5
    poses: [upright]
    color: "#9fd3ff"
    notes: a tapered plastic cup, modelled solid (the real one is hollow and clear)
    parts:
      - {shape: cylinder, size_mm: [62, 35], pos_mm: [0, 0, 17.5]}
      - {shape: cylinder, size_mm: [68, 35], pos_mm: [0, 0, 52.5],
         label: {pattern: stripes, colors: ["#ffffff"], count: 10}}
      - {shape: cylinder, size_mm: [74, 30], pos_mm: [0, 0, 85], color: "#c9e7ff"}

  soap:
    level: 2
    display_name: Soap bar
    mass_g: 95
    mass_source: paper table 3
    friction: 0.45
    poses: [upright, lying]
    lying_rpy_deg: [0, -90, 0]   # flat on the board
    color: "#f4a6c6"
    notes: upright = standing on its long edge facing the camera; lying = flat
    parts:
      - {shape: box, size_mm: [30, 90, 60], pos_mm: [0, 0, 30],
         label: {pattern: text, colors: ["#ffffff", "#b0306a"], text: "SOAP"}}

  toothpaste:
    level: 2
    display_name: Toothpaste box
    mass_g: 130
    mass_source: paper table 3
    friction: 0.5
    poses: [upright, lying]
    color: "#ffffff"
    parts:
      - {shape: box, size_mm: [35, 45, 190], pos_mm: [0, 0, 95],
         label: {pattern: stripes, colors: ["#e41a1c", "#1f3fbf"], text: "DENT", count: 3}}

  lotion:
    level: 2
    display_name: Lotion bottle
    mass_g: 167
    mass_source: paper table 3
    friction: 0.55
    poses: [upright, lying]
    lying_rpy_deg: [0, -90, -90]  # flat side down, cap to the robot's left
    color: "#fff1cf"
    parts:
      - {shape: box, size_mm: [34, 24, 140], pos_mm: [0, 0, 70],
         label: {pattern: bands, colors: ["#00897b"], text: "LOTION", count: 2}}
      - {shape: cylinder, size_mm: [34, 140], pos_mm: [0, 12, 70],
         label: {pattern: bands, colors: ["#00897b"], count: 2}}
      - {shape: cylinder, size_mm: [34, 140], pos_mm: [0, -12, 70],
         label: {pattern: bands, colors: ["#00897b"], count: 2}}
      - {shape: cylinder, size_mm: [28, 24], pos_mm: [0, 0, 152], color: "#00897b"}

  honey:
    level: 2
    display_name: Honey bottle
    mass_g: 363
    mass_source: paper table 3
    friction: 0.6
    poses: [upright, lying]
    color: "#d98f00"
    parts:
      - {shape: cylinder, size_mm: [62, 120], pos_mm: [0, 0, 60],
         label: {pattern: text, colors: ["#fff3b0", "#6b3d00"], text: "HONEY"}}
      - {shape: cylinder, size_mm: [36, 28], pos_mm: [0, 0, 134], color: "#c62828"}

  # ---------------------------------------------------------------- Level 3 (upright)
  conditioner:
    level: 3
    display_name: Conditioner bottle
    mass_g: 380
    mass_source: chosen (350 ml bottle); not in the paper
    friction: 0.6
    poses: [upright]
    color: "#7b4fa0"
    notes: 95 mm wide face towards the camera, wider than the 85 mm stroke
    parts:
      - {shape: box, size_mm: [45, 95, 190], pos_mm: [0, 0, 95],
         label: {pattern: text, colors: ["#f3e5ff", "#3a1d5c"], text: "SILK"}}
      - {shape: box, size_mm: [30, 50, 20], pos_mm: [0, 0, 200], color: "#2b2b2b"}
    grasp_hints:
      - {name: top_across_depth, approach: top, point_mm: [0, 0, 170], close_axis: x,
         width_mm: 45, note: pinch the top of the body across its 45 mm depth}

  sweet_bag:
    level: 3
    display_name: Sweet bag
    mass_g: 180
    mass_source: chosen (stand-up pouch of sweets); not in the paper
    friction: 0.7
    poses: [upright]
    color: "#e8336d"
    rigid_approximation: true
    notes: rigid approximation of a stand-up pouch; body tapers to a thin sealed seam
    parts:
      - {shape: box, size_mm: [40, 140, 120], pos_mm: [0, 0, 60],
         label: {pattern: dots, colors: ["#ffe14d", "#ffffff"], text: "SWEETS", count: 14}}
      - {shape: ellipsoid, size_mm: [40, 140, 70], pos_mm: [0, 0, 120]}
      - {shape: box, size_mm: [8, 136, 40], pos_mm: [0, 0, 170], color: "#f7a1bd"}
    grasp_hints:
      - {name: top_seam, approach: top, point_mm: [0, 0, 175], close_axis: x,
         width_mm: 8, note: pinch the sealed top seam from above}

  cleaner_spray:
    level: 3
    display_name: Cleaner spray
    mass_g: 550
    mass_source: chosen (500 ml trigger spray); not in the paper
    friction: 0.6
    poses: [upright]
    color: "#2fbf5f"
    notes: 110 mm trigger head over a 70 x 55 mm body
    parts:
      - {shape: box, size_mm: [55, 70, 180], pos_mm: [0, 0, 90],
         label: {pattern: bands, colors: ["#ffffff", "#0b6e2e"], text: "CLEAN", count: 2}}
      - {shape: cylinder, size_mm: [30, 26], pos_mm: [0, 0, 192], color: "#ffffff"}
      - {shape: box, size_mm: [50, 110, 50], pos_mm: [0, 15, 229], color: "#f0f0f0",
         label: {pattern: stripes, colors: ["#ff6f00"], count: 2}}
      - {shape: box, size_mm: [14, 12, 40], pos_mm: [0, 52, 185], color: "#ff6f00"}
    grasp_hints:
      - {name: body_below_head, approach: front, point_mm: [0, 0, 100], close_axis: y,
         width_mm: 70, note: grasp the body below the trigger head}

  tape:
    level: 3
    display_name: Tape roll
    mass_g: 220
    mass_source: chosen (48 mm packing tape roll); not in the paper
    friction: 0.6
    poses: [upright, lying]
    lying_rpy_deg: [0, 90, 0]   # flat, axis vertical
    color: "#c99a5b"
    notes: hollow ring standing on its edge, the hole facing the camera
    parts:
      - {shape: ring, size_mm: [110, 75, 48], segments: 16, pos_mm: [0, 0, 55],
         rpy_deg: [0, 90, 0],
         label: {pattern: stripes, colors: ["#8a5a2b"], count: 3}}
    grasp_hints:
      - {name: top_rim, approach: top, point_mm: [0, 0, 95], close_axis: x, width_mm: 48,
         note: pinch the top of the rim across the 48 mm tape width}

  canned_meat:
    level: 3
    display_name: Canned meat
    mass_g: 400
    mass_source: chosen (340 g tin); not in the paper
    friction: 0.5
    poses: [upright]
    color: "#1f4e9c"
    notes: 100 mm wide face towards the camera
    parts:
      - {shape: box, size_mm: [58, 100, 85], pos_mm: [0, 0, 42.5],
         label: {pattern: bands, colors: ["#ffd200", "#c00000"], text: "MEAT", count: 1}}
    grasp_hints:
      - {name: top_across_depth, approach: top, point_mm: [0, 0, 64], close_axis: x,
         width_mm: 58, note: pinch the top across the 58 mm depth}
