// A verified pack's meshes and textures in GL objects, uploaded once. The Vertices and Indices
// blobs go into one buffer each; every mesh gets a vertex array whose attributes point at its
// streams in that buffer, by the fixed locations below. Morph target deltas go into one
// texture buffer, which the vertex shader reads by vertex index.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <glad/gl.h>

#include "pack/pack_contents.h"
#include "player/play_error.h"

namespace diorama::play {

// Vertex attribute locations, shared with shading/glsl/mesh.vert. A mesh binds what it has;
// an attribute it lacks reads the current generic value, which the renderer sets once
// (colour: opaque white).
namespace attribute {
inline constexpr GLuint kPosition = 0;   // a vertex-animated mesh: frame a's
inline constexpr GLuint kNormal = 1;
inline constexpr GLuint kTexCoord = 2;   // set 0
inline constexpr GLuint kColor = 3;
inline constexpr GLuint kJoints = 4;     // integer attribute
inline constexpr GLuint kWeights = 5;
inline constexpr GLuint kPositionB = 6;  // frame b's, for frame blending
inline constexpr GLuint kNormalB = 7;
inline constexpr GLuint kInstanceModel = 8;   // mat4: locations 8..11, divisor 1
inline constexpr GLuint kInstanceNormal = 12;  // mat3: locations 12..14, divisor 1
inline constexpr GLuint kTangent = 15;        // xyzw; (0, 0, 0, 0) when the mesh has none
inline constexpr GLuint kCount = 16;          // the renderer needs GL_MAX_VERTEX_ATTRIBS >= this (GL 3.3 guarantees 16)
}  // namespace attribute

struct GpuMesh {
  GLuint vertex_array = 0;
  GLsizei index_count = 0;
  std::uintptr_t index_offset = 0;  // bytes into the index buffer
  std::uint32_t vertex_count = 0;
  bool has_color = false;    // a Color stream is bound at attribute::kColor
  bool has_tangents = false; // a Tangent stream is bound at attribute::kTangent
  bool has_joints = false;   // Joints and Weights streams are bound
  // Morph targets: target k's position deltas are the vertex_count texels from
  // morph_base + 2 * k * vertex_count of morph_deltas(), its normal deltas the next
  // vertex_count (zero when the target has none). morph_count 0: no morph targets.
  std::uint32_t morph_base = 0;
  std::uint32_t morph_count = 0;
  // Vertex frames: frame k's Position and Normal streams, bytes into the vertex buffer.
  std::vector<std::array<std::uintptr_t, 2>> frames;
};

struct GpuTexture {
  GLuint id = 0;
  GLenum target = 0;  // GL_TEXTURE_2D or GL_TEXTURE_CUBE_MAP
};

class GpuScene {
 public:
  // Uploads everything `pack` holds. `pack` must have passed read_pack(); its blobs are only
  // read during the call. A GL error is PlayCode::Gl; morph deltas beyond the driver's
  // texture buffer size are PlayCode::Unsupported.
  static Result<GpuScene> upload(const GladGLContext& gl, const pack::PackView& pack);

  GpuScene(GpuScene&& o) noexcept;
  GpuScene& operator=(GpuScene&&) = delete;
  GpuScene(const GpuScene&) = delete;
  ~GpuScene();

  const GpuMesh& mesh(std::uint32_t i) const { return meshes_[i]; }
  std::size_t mesh_count() const { return meshes_.size(); }
  const GpuTexture& texture(std::uint32_t i) const { return textures_[i]; }
  std::uint64_t uploaded_bytes() const { return uploaded_bytes_; }
  GLuint vertex_buffer() const { return vertex_buffer_; }
  // The texture buffer (RGBA32F) of every mesh's morph deltas, or 0 when no mesh has any.
  GLuint morph_deltas() const { return morph_texture_; }

  // Points a vertex-animated mesh's attributes at frames a and b (kPosition/kNormal and
  // kPositionB/kNormalB). Its vertex array must be bound; a and b below its frame count.
  void bind_frames(const GpuMesh& mesh, std::uint32_t a, std::uint32_t b) const;

 private:
  explicit GpuScene(const GladGLContext& gl) : gl_(&gl) {}
  void release();

  const GladGLContext* gl_;
  GLuint vertex_buffer_ = 0;
  GLuint index_buffer_ = 0;
  GLuint morph_buffer_ = 0;
  GLuint morph_texture_ = 0;
  std::vector<GpuMesh> meshes_;
  std::vector<GpuTexture> textures_;
  std::uint64_t uploaded_bytes_ = 0;
};

}  // namespace diorama::play
