# Posed models: a Quake 2 character running a Catmull-Rom loop, a skinned glTF figure bending
# to its clip, a morph-target cube breathing between its two targets, a ball bouncing in closed
# form (ballistic), and a lantern bobbing by a formula of t (expression).
scene:
  name: characters
  duration: 8
  frame_rate: 30

cameras:
  overview:
    position: [0, 2.6, 5.4]
    look_at: [0, 0.7, 0]
    fov: 42
    near: 0.1
    far: 100

lights:
  key:
    type: directional
    direction: [-0.4, -1, -0.6]
    color: [1, 0.97, 0.9]
    intensity: 1.1
  fill:
    type: point
    position: [2, 3, 4]
    color: [0.75, 0.8, 0.95]
    intensity: 1.2
    attenuation: { constant: 1, linear: 0.0, quadratic: 0.02 }

ambient:
  top: [0.32, 0.34, 0.4]
  bottom: [0.06, 0.05, 0.05]

sky:
  gradient:
    top: [0.25, 0.38, 0.62]
    bottom: [0.75, 0.72, 0.66]

models:
  sydney:
    file: characters/sydney.md2
    import: { scale: 0.03 }
  figure:
    file: characters/simple_skin.gltf
  morph_cube:
    file: characters/AnimatedMorphCube.gltf
  ball:
    primitive: { type: sphere, radius: 0.25, segments: 32, rings: 16 }
  lantern:
    primitive: { type: torus, major_radius: 0.25, minor_radius: 0.08, segments: 48, rings: 12 }
  ground:
    primitive: { type: plane, size: 10 }

textures:
  checker:
    file: assets/checker.png

materials:
  floor:
    shading: phong_hemisphere_texture
    diffuse_texture: checker
    uv: { scale: [5, 5] }
    specular: [0.1, 0.1, 0.1]
    shininess: 16
  rubber:
    shading: phong
    diffuse: [0.85, 0.2, 0.15]
    specular: [0.6, 0.6, 0.6]
    shininess: 48
  brass:
    shading: phong
    diffuse: [0.8, 0.6, 0.2]
    specular: [0.9, 0.8, 0.5]
    shininess: 64
  skin_figure:
    shading: phong
    diffuse: [0.3, 0.6, 0.9]
    specular: [0.3, 0.3, 0.3]
    shininess: 24

entities:
  ground:
    model: ground
    material: floor
  runner:
    model: sydney
    animation: run
    animators:
      - path:
          interpolation: catmull_rom
          orient: along_path
          mode: loop
          keys:
            - { time: 0, translate: [-1.8, 0.72, 0.2] }
            - { time: 2, translate: [0, 0.72, -1.4] }
            - { time: 4, translate: [1.8, 0.72, 0.2] }
            - { time: 6, translate: [0, 0.72, 1.6] }
            - { time: 8, translate: [-1.8, 0.72, 0.2] }
  figure:
    model: figure
    material: skin_figure
    translate: [-2.4, 0, -1.2]
    scale: 0.7
    animation: { clip: "animation 0", speed: 1 }
  morph:
    model: morph_cube
    translate: [2.4, 0.5, -1.2]
    scale: 0.5
    animation: { clip: "Square", mode: pingpong }
  ball:
    model: ball
    material: rubber
    translate: [-1.0, 2.5, 0.8]
    animators:
      - ballistic: { velocity: [0.6, 0, 0], acceleration: [0, -9.81, 0], ground: 0.25, restitution: 0.7 }
  lantern:
    model: lantern
    material: brass
    translate: [0, 1.3, 0.1]
    rotate: [60, 0, 0]
    animators:
      - expression: { target: translate.y, value: "0.5 * abs(cos(2 * t)) + 1" }
      - expression: { target: rotate.y, value: "45 * t" }
