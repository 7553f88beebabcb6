# E0109: camera values out of their meaningful ranges.
cameras:
  wide: {fov: 180, near: 0}
  inverted: {near: 10, far: 1, default: true}
  blind: {position: [1, 2, 3], look_at: [1, 2, 3], default: true}
  tilted: {position: [0, 0, 0], look_at: [0, 5, 0], up: [0, 1, 0]}
