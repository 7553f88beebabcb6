// A verified pack's meshes and textures in GL objects, uploaded once. The vertex and index
// blobs go into one buffer each; every mesh gets a vertex array pointing at its slice.
#pragma once

#include <cstdint>
#include <vector>

#include <glad/gl.h>

#include "pack/pack_contents.h"
#include "player/play_error.h"

namespace diorama::play {

struct GpuMesh {
  GLuint vertex_array = 0;
  GLsizei index_count = 0;
  std::uintptr_t index_offset = 0;  // bytes into the index buffer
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
