# E0109: oscillating a rotation component of an entity whose rotation is a quaternion.
models:
  cube: {primitive: {type: cube}}
entities:
  box:
    model: cube
    rotate: {quaternion: [0, 0, 0, 1]}
    animators:
      - oscillate: {target: rotate.y, amplitude: 30}
