# E0102: a shading that does not exist.
materials:
  shiny: {shading: phonng}
