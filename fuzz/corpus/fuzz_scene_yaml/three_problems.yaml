# Three different problems, all reported in one run.
models:
  cube: {primitive: {type: cube}}
entities:
  a: {model: cub}
  b: {model: cube, parent: b}
  c:
    model: cube
    animators:
      - path: {keys: [{time: 1}, {time: 1}]}
