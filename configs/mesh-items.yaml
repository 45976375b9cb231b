# lightgrasp item catalogue written by `lightgrasp items add` (format: configs/items.yaml;
# mesh paths are relative to this file).
items:

  # added by lightgrasp items add
  juice_carton:
    level: 1
    mass_g: 230
    mass_source: "given to lightgrasp items add"
    friction: 0.6
    poses: ["upright"]
    parts:
      - {shape: "mesh", mesh: "../assets/meshes/carton.obj", scale: 0.001}

  # added by lightgrasp items add
  aqua_bottle:
    level: 1
    mass_g: 520
    mass_source: "given to lightgrasp items add"
    friction: 0.6
    poses: ["upright"]
    parts:
      - {shape: "mesh", mesh: "../assets/meshes/bottle.obj"}

  # added by lightgrasp items add
  small_carton:
    level: 2
    mass_g: 170
    mass_source: "given to lightgrasp items add"
    friction: 0.6
    poses: ["upright", "lying"]
    parts:
      - {shape: "mesh", mesh: "../assets/meshes/carton.obj", scale: 0.0009}

  # added by lightgrasp items add
  small_bottle:
    level: 2
    mass_g: 330
    mass_source: "given to lightgrasp items add"
    friction: 0.6
    poses: ["upright", "lying"]
    parts:
      - {shape: "mesh", mesh: "../assets/meshes/bottle.obj", scale: 0.85}

  # added by lightgrasp items add
  crisps_pouch:
    level: 3
    mass_g: 150
    mass_source: "given to lightgrasp items add"
    friction: 0.6
    poses: ["upright"]
    parts:
      - {shape: "mesh", mesh: "../assets/meshes/pouch.obj"}
