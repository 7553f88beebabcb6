# E0109: shadings whose needs are not met (no environment sky, no diffuse_texture).
sky: {color: [0.2, 0.3, 0.5]}
materials:
  chrome: {shading: phong_environment, reflectivity: 0.9}
  tiles: {shading: phong_hemisphere_texture}
