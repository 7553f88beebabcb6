# E0102: one of each kind of schema error; all are reported in one run.
scene: {name: shapes, duration: "long"}
cameras:
  main: {look_at: [0, 0, 0], rotation: [0, 0, 0], position: [0, 1]}
lights:
  sun: {type: directional, position: [0, 5, 0]}
sky:
  color: [0, 0, 0]
  gradient: {top: [1, 1, 1], bottom: [0, 0, 0]}
models:
  nothing: {}
  cube: {primitive: {type: cube, radius: 2}}
entities:
  box:
    model: cube
    rotate: sideways
    animators:
      - {}
      - spin: {axis: [0, 1, 0]}
        path: {keys: [{time: 0}]}
  lost: {material: m}
