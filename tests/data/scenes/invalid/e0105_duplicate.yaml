# E0105: two entities with one name (a duplicate key, which YAML parsers may silently drop).
models:
  cube: {primitive: {type: cube}}
entities:
  box: {model: cube}
  box: {model: cube, translate: [1, 0, 0]}
