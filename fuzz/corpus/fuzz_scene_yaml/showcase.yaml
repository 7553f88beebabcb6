# Every feature of scene format v1 once; showcase.json is the same scene as JSON.
scene:
  name: Showcase
  duration: 8
  frame_rate: 60

cameras:
  overview:
    position: [0, 3, 8]
    look_at: [0, 0.5, 0]
    fov: 45
    near: 0.05
    far: 200
  closeup:
    position: [1.5, 1, 2]
    rotation: {quaternion: [0, 0.2588190451, 0, 0.9659258263]}
    up: [0, 1, 0]
    default: true

lights:
  sun:
    type: directional
    color: [1, 0.95, 0.9]
    intensity: 2.5
    direction: [-0.5, -1, -0.25]
  lamp:
    type: point
    position: [0, 2.5, 1]
    intensity: 4
    attenuation: {constant: 1, linear: 0.1, quadratic: 0.05}

ambient:
  top: [0.25, 0.3, 0.4]
  bottom: [0.08, 0.06, 0.05]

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
  ball: {primitive: {type: sphere, radius: 0.4, segments: 48, rings: 24}}
  floor: {primitive: {type: plane, size: 12}}
  ring: {primitive: {type: torus, major_radius: 0.6, minor_radius: 0.1}}
  tetra:
    file: assets/tetra.obj
    import: {scale: 0.25, up_axis: z, recompute_normals: true}

textures:
  checker:
    file: assets/checker.png
    wrap_t: clamp
    wrap: mirror
    filter: nearest
    mag_filter: linear
  data:
    file: assets/checker.png
    color_space: linear

materials:
  tiles: {shading: phong_hemisphere_texture, diffuse: [1, 1, 1], diffuse_texture: checker, specular: [0.1, 0.1, 0.1], shininess: 8}
  chrome: {shading: phong_environment, diffuse: [0.1, 0.1, 0.1], specular: [0.9, 0.9, 0.9], shininess: 128, reflectivity: 0.8}
  matte: {diffuse: [0.7, 0.2, 0.1]}

entities:
  ground: {model: floor, material: tiles}
  ball:
    model: ball
    material: chrome
    translate: [0, 1, 0]
    rotate: [0, 30, 0]
    animators:
      - oscillate: {target: translate.y, amplitude: 0.5, frequency: 0.25, phase: 90}
      - oscillate: {target: rotate.z, amplitude: 10, offset: 5}
  ring:
    model: ring
    parent: ball
    scale: 1.5
    animators:
      - spin: {axis: [1, 0, 0], degrees_per_second: 120}
  tetra:
    model: tetra
    material: matte
    translate: [2, 0.25, -1]
    rotate: {quaternion: [0, 0, 0, 2]}
    scale: [1, 2, 1]
    animators:
      - path:
          mode: pingpong
          keys:
            - {time: 0, translate: [2, 0.25, -1]}
            - {time: 2.5, translate: [-2, 0.25, -1], rotate: [0, 180, 0], scale: 2}
            - {time: 4, rotate: {quaternion: [0, 1, 0, 0]}, scale: [1, 1, 3]}
