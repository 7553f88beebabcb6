// Camera matrices from the pack's camera records.
#pragma once

#include <cstdint>
#include <optional>
#include <string_view>

#include <glm/glm.hpp>

#include "pack/pack_contents.h"

namespace diorama::play {

struct CameraMatrices {
  glm::mat4 view{1.0f};        // camera-from-world
  glm::mat4 projection{1.0f};  // OpenGL clip-from-camera, depth -1..1
  glm::vec3 position{0.0f};    // world position of the eye
};

// `aspect` is width / height of the image, > 0 (anything else is taken as 1). The camera's
// quaternion is normalised (a zero one is the identity); the view is its exact rigid inverse.
// Computed in double and rounded once, so a far plane near float's limit stays finite.
CameraMatrices camera_matrices(const pack::CameraRecord& camera, float aspect);

// Index of the first camera called `name`, if there is one (the compiler keeps names unique).
std::optional<std::uint32_t> find_camera(const pack::PackView& pack, std::string_view name);

}  // namespace diorama::play
