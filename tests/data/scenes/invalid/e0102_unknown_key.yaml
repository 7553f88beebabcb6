# E0102: a misspelt key.
models:
  ball: {primitive: {type: sphere}}
entities:
  ball:
    model: ball
    trnaslate: [0, 1, 0]
