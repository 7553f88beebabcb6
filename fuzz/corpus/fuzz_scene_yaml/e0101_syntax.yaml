# E0101: a flow sequence that is never closed.
models:
  ball: {primitive: {type: sphere}}
entities:
  ball: {model: ball, translate: [0, 1, 0}
