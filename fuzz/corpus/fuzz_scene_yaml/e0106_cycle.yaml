# E0106: a parent cycle of two entities, and an entity that is its own parent.
models:
  cube: {primitive: {type: cube}}
entities:
  root: {model: cube}
  a: {model: cube, parent: b}
  b: {model: cube, parent: a}
  c: {model: cube, parent: c}
  d: {model: cube, parent: root}
