# The assignment's row of four models, one per seed shading model, left to right:
# Lambertian, Phong, Phong with hemisphere ambient and a diffuse texture, and Phong with an
# environment map, under a sky whose cube map is also what the mirror-like sphere reflects.
scene:
  name: showcase
  duration: 8
  frame_rate: 30

cameras:
  front:
    position: [0, 1.6, 7.5]
    look_at: [0, 0.6, 0]
    fov: 40
    near: 0.1
    far: 100
    default: true

lights:
  sun:
    type: directional
    direction: [-0.4, -1.0, -0.6]
    color: [1.0, 0.96, 0.9]
    intensity: 1.0

ambient:
  top: [0.30, 0.36, 0.45]
  bottom: [0.10, 0.08, 0.06]

sky:
  environment:
    faces:
      px: assets/sky_px.png
      nx: assets/sky_nx.png
      py: assets/sky_py.png
      ny: assets/sky_ny.png
      pz: assets/sky_pz.png
      nz: assets/sky_nz.png

models:
  torus:
    primitive: { type: torus, major_radius: 0.5, minor_radius: 0.22, segments: 48, rings: 24 }
  sphere:
    primitive: { type: sphere, radius: 0.65, segments: 48, rings: 24 }
  cube:
    primitive: { type: cube, size: 1.0 }
  ground:
    primitive: { type: plane, size: 12 }

textures:
  checker:
    file: assets/checker.png
    color_space: srgb
  wood:
    file: assets/wood.png

materials:
  clay:
    shading: lambert
    diffuse: [0.80, 0.35, 0.25]
  plastic:
    shading: phong
    diffuse: [0.15, 0.35, 0.80]
    specular: [0.6, 0.6, 0.6]
    shininess: 48
  checkered:
    shading: phong_hemisphere_texture
    diffuse_texture: checker
    diffuse: [1, 1, 1]
    specular: [0.3, 0.3, 0.3]
    shininess: 24
  chrome:
    shading: phong_environment
    diffuse: [0.08, 0.08, 0.09]
    specular: [0.9, 0.9, 0.9]
    shininess: 96
    reflectivity: 0.85
  floor:
    shading: phong_hemisphere_texture
    diffuse_texture: wood
    specular: [0.05, 0.05, 0.05]
    shininess: 8

entities:
  lambert_torus:
    model: torus
    material: clay
    translate: [-3.0, 0.7, 0]
    rotate: [60, 0, 0]
  phong_sphere:
    model: sphere
    material: plastic
    translate: [-1.0, 0.7, 0]
  textured_cube:
    model: cube
    material: checkered
    translate: [1.0, 0.7, 0]
    rotate: [0, 35, 0]
    scale: 1.1
  mirror_sphere:
    model: sphere
    material: chrome
    translate: [3.0, 0.7, 0]
  ground:
    model: ground
    material: floor
    translate: [0, 0, 0]
