# E0104: a model name with a typo.
models:
  sphere: {primitive: {type: sphere}}
entities:
  ball: {model: sphere1}
