// A verified pack's meshes and textures in GL objects, uploaded once. The vertex and index
// blobs go into one buffer each; every mesh gets a vertex array pointing at its streams.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <glad/gl.h>

#include "pack/pack_contents.h"
#include "player/play_error.h"

namespace diorama::play {

// Vertex attribute locations, shared with player/shaders/mesh.vert.
namespace attribute {
inline constexpr GLuint kPosition = 0;
inline constexpr GLuint kNormal = 1;
inline constexpr GLuint kTexCoord0 = 2;  // constant (0, 0) when the mesh has no TexCoord set 0
inline constexpr GLuint kColor = 3;      // constant (1, 1, 1, 1) when the mesh has no colours
}  // namespace attribute

// Slot of a (semantic, set) pair in GpuMesh::streams.
constexpr std::size_t stream_slot(pack::StreamSemantic semantic, std::uint32_t set = 0) {
  return static_cast<std::size_t>(semantic) * 2 + set;
}
inline constexpr std::size_t kStreamSlots = pack::kStreamSemanticCount * 2;

struct GpuMesh {
  GLuint vertex_array = 0;
  GLsizei index_count = 0;
  std::uintptr_t index_offset = 0;  // bytes into the index buffer
  // The mesh's own streams by stream_slot(): the StreamRecord index (kNone when the mesh has
  // none) and its byte offset into the vertex buffer, for binding more attributes later.
  std::array<std::uint32_t, kStreamSlots> stream{};
  std::array<std::uintptr_t, kStreamSlots> stream_offset{};
  bool has(pack::StreamSemantic semantic, std::uint32_t set = 0) const {
    return stream[stream_slot(semantic, set)] != pack::kNone;
  }
};

struct GpuTexture {
  GLuint id = 0;
  GLenum target = 0;  // GL_TEXTURE_2D or GL_TEXTURE_CUBE_MAP
};

class GpuScene {
 public:
  // Uploads everything `pack` holds. `pack` must have passed read_pack(); its blobs are only
  // read during the call. A GL error is PlayCode::Gl.
  static Result<GpuScene> upload(const GladGLContext& gl, const pack::PackView& pack);

  GpuScene(GpuScene&& o) noexcept;
  GpuScene& operator=(GpuScene&&) = delete;
  GpuScene(const GpuScene&) = delete;
  ~GpuScene();

  const GpuMesh& mesh(std::uint32_t i) const { return meshes_[i]; }
  GLuint vertex_buffer() const { return vertex_buffer_; }
  const GpuTexture& texture(std::uint32_t i) const { return textures_[i]; }
  std::uint64_t uploaded_bytes() const { return uploaded_bytes_; }

 private:
  explicit GpuScene(const GladGLContext& gl) : gl_(&gl) {}
  void release();

  const GladGLContext* gl_;
  GLuint vertex_buffer_ = 0;
  GLuint index_buffer_ = 0;
  std::vector<GpuMesh> meshes_;
  std::vector<GpuTexture> textures_;
  std::uint64_t uploaded_bytes_ = 0;
};

}  // namespace diorama::play
