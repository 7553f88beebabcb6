# The authoring basics in one scene: a sun that shines whatever the lights (unlit, with an
# emissive glow), planets carried round it by model-less pivots that spin at their own rates,
# and a wooden floor whose texture is tiled and turned by the material's uv transform.
scene:
  name: sunset
  duration: 12
  frame_rate: 30

cameras:
  overview:
    position: [0, 4.5, 10]
    look_at: [0, 0.8, 0]
    fov: 45

lights:
  # The sun's light, from where the sun is (an unlit material gives off no light itself).
  sunlight:
    type: point
    position: [0, 1.2, 0]
    color: [1, 0.85, 0.6]
    intensity: 1.6
    attenuation: {constant: 1, linear: 0, quadratic: 0.02}

ambient: {top: [0.12, 0.12, 0.18], bottom: [0.05, 0.04, 0.04]}

sky:
  gradient: {top: [0.05, 0.06, 0.2], bottom: [0.55, 0.3, 0.2]}

models:
  ball: {primitive: {type: sphere, radius: 1, segments: 48, rings: 24}}
  floor: {primitive: {type: plane, size: 14}}

textures:
  wood: {file: assets/wood.png, wrap: repeat}

materials:
  sun:
    shading: unlit
    diffuse: [1, 0.7, 0.25]
    emissive: [0.05, 0.03, 0]
  floor:
    shading: phong_hemisphere_texture
    diffuse_texture: wood
    specular: [0.05, 0.05, 0.05]
    uv: {scale: [6, 6], rotation: 30}
  planet:
    shading: phong
    diffuse: [0.2, 0.45, 0.9]
    specular: [0.3, 0.3, 0.3]
    shininess: 48
  moon:
    shading: lambert
    diffuse: [0.75, 0.75, 0.7]

entities:
  floor: {model: floor, material: floor, translate: [0, -0.6, 0]}
  sun: {model: ball, material: sun, translate: [0, 1.2, 0], scale: 0.8}
  # A pivot: no model, it only turns, carrying the planet at its distance.
  planet_orbit:
    translate: [0, 1.2, 0]
    animators:
      - spin: {axis: [0, 1, 0], degrees_per_second: 30}
  planet: {model: ball, material: planet, parent: planet_orbit, translate: [3.2, 0, 0], scale: 0.4}
  # The moon's pivot moves with the planet and turns faster.
  moon_orbit:
    parent: planet
    animators:
      - spin: {axis: [0, 1, 0.2], degrees_per_second: 120}
  moon: {model: ball, material: moon, parent: moon_orbit, translate: [2.2, 0, 0], scale: 0.3}
