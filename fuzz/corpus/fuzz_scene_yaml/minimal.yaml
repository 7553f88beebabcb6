# Everything that has a default is left to it. A texture and a material may share a name:
# names are unique per kind only.
cameras:
  only: {}
lights:
  bulb: {type: point}
  sun: {type: directional}
models:
  cube: {primitive: {type: cube}}
textures:
  plain: {file: assets/checker.png}
materials:
  plain: {}
entities:
  box: {model: cube}
  bobbing:
    model: cube
    translate: [0, 2, 0]
    animators:
      - oscillate: {target: translate.y}
      - spin: {}
      - path: {keys: [{time: 0}]}
