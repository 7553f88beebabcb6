// Camera matrices from the pack's camera records.
#include "player/camera.h"

#include <cmath>

#include <glm/gtc/matrix_transform.hpp>

#include "player/pose.h"

namespace diorama::play {

CameraMatrices camera_matrices(const pack::CameraRecord& camera, float aspect) {
  const glm::dvec3 eye(camera.position[0], camera.position[1], camera.position[2]);
  const glm::dquat rotation = unit_quaternion(camera.rotation);
  // The inverse of the rigid world-from-camera T * R is R^-1 * T^-1: exact, where a general
  // 4x4 inverse would round.
  const glm::dmat4 view = glm::mat4_cast(glm::conjugate(rotation)) * glm::translate(glm::dmat4(1.0), -eye);
  // In double: the compiler's framing camera may have a far plane near float's limit, where
  // 2 * far * near would overflow in float.
  const double a = std::isfinite(aspect) && aspect > 0.0f ? double(aspect) : 1.0;
  const glm::dmat4 projection = glm::perspectiveRH_NO(glm::radians(double(camera.yfov_degrees)), a,
                                                      double(camera.near_plane), double(camera.far_plane));
  return {glm::mat4(view), glm::mat4(projection), glm::vec3(eye)};
}

std::optional<std::uint32_t> find_camera(const pack::PackView& pack, std::string_view name) {
  for (std::size_t i = 0; i < pack.cameras.size(); ++i) {
    if (pack.str(pack.cameras[i].name) == name) return static_cast<std::uint32_t>(i);
  }
  return std::nullopt;
}

}  // namespace diorama::play
