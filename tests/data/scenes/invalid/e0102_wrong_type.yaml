# E0102: a string where an array of 3 numbers belongs.
models:
  ball: {primitive: {type: sphere}}
entities:
  ball:
    model: ball
    translate: up
