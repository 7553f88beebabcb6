# E0107: the third keyframe comes before the second.
models:
  cube: {primitive: {type: cube}}
entities:
  box:
    model: cube
    animators:
      - path:
          keys:
            - {time: 0, translate: [0, 0, 0]}
            - {time: 2, translate: [1, 0, 0]}
            - {time: 1.5, translate: [2, 0, 0]}
