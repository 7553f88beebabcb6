# Developer tools that are not part of the compiler or the player.

# Regenerates the project's own scene textures in scenes/assets (see its README.md).
add_executable(make_scene_assets make_scene_assets.cpp)
target_link_libraries(make_scene_assets PRIVATE diorama_image diorama_warnings PkgConfig::STB)
