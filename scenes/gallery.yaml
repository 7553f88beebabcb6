# The shading catalogue side by side: the same finely tessellated sphere in every shading model,
# in the spirit of the assignment's "screenshot of each BSDF", under one light rig (a
# directional key light with a shadow map) and the showcase's sky, which the environment models
# reflect.
# Back row, left to right: lambert, phong, phong_hemisphere_texture, phong_environment, unlit,
# blinn_phong, toon (with an inverted-hull outline).
# Front row, left to right: cook_torrance GGX, cook_torrance Beckmann, ward, ashikhmin_shirley,
# pbr metal, pbr dielectric, custom (scenes/shaders/stripes.glsl).
# The colours are alike on purpose (a warm mid-tone) so the models' differences show, not the
# albedos'. docs/images/gallery.png is this scene with each model's name written beside it.
scene:
  name: gallery
  duration: 1
  frame_rate: 30

cameras:
  front:
    position: [0, 6.2, 10.8]
    look_at: [0, 0.35, 0.05]
    fov: 32
    near: 0.5
    far: 60
    default: true

lights:
  key:
    type: directional
    direction: [-0.45, -0.8, -0.55]
    color: [1.0, 0.96, 0.9]
    intensity: 1.0
    shadow: true         # the defaults: no acne or peter-panning at them is part of the point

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
  # Fine enough that a highlight a few degrees wide is round, not faceted.
  sphere:
    primitive: { type: sphere, radius: 0.55, segments: 96, rings: 48 }
  ground:
    primitive: { type: plane, size: 16 }

textures:
  checker:
    file: assets/checker.png
    color_space: srgb
  wood:
    file: assets/wood.png

materials:
  lambert:
    shading: lambert
    diffuse: [0.80, 0.35, 0.25]
  phong:
    shading: phong
    diffuse: [0.80, 0.35, 0.25]
    specular: [0.6, 0.6, 0.6]
    shininess: 48
  phong_hemisphere_texture:
    shading: phong_hemisphere_texture
    diffuse_texture: checker
    specular: [0.3, 0.3, 0.3]
    shininess: 24
  phong_environment:
    shading: phong_environment
    diffuse: [0.08, 0.08, 0.09]
    specular: [0.9, 0.9, 0.9]
    shininess: 96
    reflectivity: 0.85
  unlit:
    shading: unlit
    diffuse: [0.80, 0.35, 0.25]
  blinn_phong:
    shading: blinn_phong
    diffuse: [0.80, 0.35, 0.25]
    specular: [0.6, 0.6, 0.6]
    shininess: 96
  toon:
    shading: toon
    diffuse: [0.80, 0.35, 0.25]
    specular: [0.9, 0.9, 0.9]
    shininess: 48
    bands: 3
    outline: { mode: hull, width: 2, color: [0, 0, 0] }
  cook_torrance_ggx:
    shading: cook_torrance
    distribution: ggx
    diffuse: [0.40, 0.17, 0.12]
    roughness: 0.35
    f0: [0.04, 0.04, 0.04]
  cook_torrance_beckmann:
    shading: cook_torrance
    distribution: beckmann
    diffuse: [0.40, 0.17, 0.12]
    roughness: 0.35
    f0: [0.04, 0.04, 0.04]
  ward:
    shading: ward
    diffuse: [0.40, 0.17, 0.12]
    specular: [0.5, 0.5, 0.5]
    roughness_x: 0.08
    roughness_y: 0.4
  ashikhmin_shirley:
    shading: ashikhmin_shirley
    diffuse: [0.40, 0.17, 0.12]
    specular: [0.3, 0.3, 0.3]
    exponent_u: 10
    exponent_v: 400
  pbr_metal:
    shading: pbr
    diffuse: [0.95, 0.64, 0.54]
    metallic: 1
    roughness: 0.3
  pbr_dielectric:
    shading: pbr
    diffuse: [0.80, 0.35, 0.25]
    metallic: 0
    roughness: 0.4
  custom_stripes:
    shading: custom
    diffuse: [0.80, 0.35, 0.25]
    shader:
      file: shaders/stripes.glsl
      uniforms:
        width: { type: float, value: 0.125 }
        tint: { type: color, value: [0.9, 0.85, 0.7] }
  floor:
    shading: phong_hemisphere_texture
    diffuse_texture: wood
    specular: [0.05, 0.05, 0.05]
    shininess: 8
    uv: { scale: [2, 2] }

entities:
  lambert: { model: sphere, material: lambert, translate: [-5.4, 0.55, -1.4] }
  phong: { model: sphere, material: phong, translate: [-3.6, 0.55, -1.4] }
  phong_hemisphere_texture: { model: sphere, material: phong_hemisphere_texture, translate: [-1.8, 0.55, -1.4] }
  phong_environment: { model: sphere, material: phong_environment, translate: [0.0, 0.55, -1.4] }
  unlit: { model: sphere, material: unlit, translate: [1.8, 0.55, -1.4] }
  blinn_phong: { model: sphere, material: blinn_phong, translate: [3.6, 0.55, -1.4] }
  toon: { model: sphere, material: toon, translate: [5.4, 0.55, -1.4] }
  cook_torrance_ggx: { model: sphere, material: cook_torrance_ggx, translate: [-4.8, 0.55, 1.5] }
  cook_torrance_beckmann: { model: sphere, material: cook_torrance_beckmann, translate: [-3.2, 0.55, 1.5] }
  ward: { model: sphere, material: ward, translate: [-1.6, 0.55, 1.5] }
  ashikhmin_shirley: { model: sphere, material: ashikhmin_shirley, translate: [0.0, 0.55, 1.5] }
  pbr_metal: { model: sphere, material: pbr_metal, translate: [1.6, 0.55, 1.5] }
  pbr_dielectric: { model: sphere, material: pbr_dielectric, translate: [3.2, 0.55, 1.5] }
  custom_stripes: { model: sphere, material: custom_stripes, translate: [4.8, 0.55, 1.5] }
  ground: { model: ground, material: floor }
