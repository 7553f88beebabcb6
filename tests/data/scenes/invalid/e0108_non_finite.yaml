# E0108: numbers that are not finite.
cameras:
  main: {fov: .inf}
models:
  cube: {primitive: {type: cube}}
entities:
  box: {model: cube, translate: [0, .nan, 0]}
