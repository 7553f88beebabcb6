# An animated scene that uses all three animators and a parent chain: a sun that bobs up and
# down (oscillate) and spins, carrying a planet that spins too, carrying a moon; and a comet
# that follows a keyframed path back and forth.
scene:
  name: orbit
  duration: 12
  frame_rate: 30

cameras:
  overview:
    position: [0, 5, 11]
    look_at: [0, 0.5, 0]
    fov: 45
    near: 0.1
    far: 100

lights:
  key:
    type: point
    position: [4, 6, 5]
    color: [1, 1, 1]
    intensity: 1.2
    attenuation: { constant: 1, linear: 0.0, quadratic: 0.01 }
  fill:
    type: directional
    direction: [0.5, -0.3, -1]
    color: [0.4, 0.45, 0.6]
    intensity: 0.5

ambient:
  top: [0.15, 0.17, 0.22]
  bottom: [0.04, 0.04, 0.05]

sky:
  gradient:
    top: [0.02, 0.03, 0.08]
    bottom: [0.10, 0.08, 0.12]

models:
  ball:
    primitive: { type: sphere, radius: 1, segments: 40, rings: 20 }
  ring:
    primitive: { type: torus, major_radius: 1, minor_radius: 0.08, segments: 64, rings: 12 }
  block:
    primitive: { type: cube, size: 1 }

textures:
  checker:
    file: assets/checker.png

materials:
  sun:
    shading: phong
    diffuse: [1.0, 0.75, 0.2]
    specular: [0.4, 0.4, 0.3]
    shininess: 16
  planet:
    shading: phong_hemisphere_texture
    diffuse_texture: checker
    specular: [0.2, 0.2, 0.2]
    shininess: 32
  moon:
    shading: lambert
    diffuse: [0.7, 0.7, 0.75]
  comet:
    shading: phong
    diffuse: [0.3, 0.9, 0.6]
    specular: [0.8, 0.8, 0.8]
    shininess: 64

entities:
  sun:
    model: ball
    material: sun
    animators:
      - oscillate: { target: translate.y, amplitude: 0.4, frequency: 0.25, phase: 0, offset: 0.5 }
      - spin: { axis: [0, 1, 0], degrees_per_second: 30 }
  sun_ring:
    model: ring
    material: sun
    parent: sun
    scale: 1.6
    rotate: [20, 0, 0]
  planet:
    model: ball
    material: planet
    parent: sun
    translate: [3.5, 0, 0]
    scale: 0.45
    animators:
      - spin: { axis: [0, 1, 0], degrees_per_second: 120 }
  moon:
    model: ball
    material: moon
    parent: planet
    translate: [2.2, 0, 0]
    scale: 0.35
  comet:
    model: block
    material: comet
    scale: 0.3
    animators:
      - path:
          mode: pingpong
          keys:
            - { time: 0, translate: [-4, 2.5, -2], rotate: [0, 0, 0] }
            - { time: 2, translate: [0, 3.2, -3], rotate: [0, 90, 45] }
            - { time: 4, translate: [4, 2.5, -2], rotate: [0, 180, 90], scale: [0.3, 0.3, 0.3] }
            - { time: 6, translate: [4, 1.0, 2], rotate: [90, 270, 0], scale: [0.5, 0.5, 0.5] }
