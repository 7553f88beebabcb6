# E0109: directions of zero length.
lights:
  sun: {type: directional, direction: [0, 0, 0]}
models:
  cube: {primitive: {type: cube}}
entities:
  box:
    model: cube
    animators:
      - spin: {axis: [0, 0, 0]}
