#include "player/gpu_scene.h"

#include "pack/pack_streams.h"
#include "player/gl_util.h"

#include <algorithm>
#include <cstddef>
#include <string>
#include <utility>

namespace diorama::play {

namespace {

GLint gl_wrap(std::uint32_t w) {
  switch (static_cast<pack::Wrap>(w)) {
    case pack::Wrap::Repeat: return GL_REPEAT;
    case pack::Wrap::ClampToEdge: return GL_CLAMP_TO_EDGE;
    case pack::Wrap::MirroredRepeat: return GL_MIRRORED_REPEAT;
  }
  return GL_REPEAT;  // unreachable for a verified pack
}

// The pack's minification filter is per texel; between mip levels it is always linear.
GLint gl_min_filter(std::uint32_t f) {
  return static_cast<pack::Filter>(f) == pack::Filter::Nearest ? GL_NEAREST_MIPMAP_LINEAR : GL_LINEAR_MIPMAP_LINEAR;
}
GLint gl_mag_filter(std::uint32_t f) {
  return static_cast<pack::Filter>(f) == pack::Filter::Nearest ? GL_NEAREST : GL_LINEAR;
}

struct GlFormat {
  GLenum type;
  GLboolean normalized;
};
GlFormat gl_format(std::uint32_t format) {
  switch (static_cast<pack::ComponentType>(format)) {
    case pack::ComponentType::Float32: return {GL_FLOAT, GL_FALSE};
    case pack::ComponentType::Unorm8: return {GL_UNSIGNED_BYTE, GL_TRUE};
    case pack::ComponentType::Unorm16: return {GL_UNSIGNED_SHORT, GL_TRUE};
    case pack::ComponentType::Uint8: return {GL_UNSIGNED_BYTE, GL_FALSE};
    case pack::ComponentType::Uint16: return {GL_UNSIGNED_SHORT, GL_FALSE};
  }
  return {GL_FLOAT, GL_FALSE};  // unreachable for a verified pack
}

// Points `location` at the mesh's stream in `slot`, or gives it the constant `fallback` when
// the mesh has no such stream. Streams are tightly packed: the stride is one element. A
// disabled attribute's constant is context state, not vertex-array state; it holds for every
// draw because every mesh without the stream uses the same constant for that location.
void bind_stream(const GladGLContext& gl, const pack::PackView& pack, const GpuMesh& g, std::size_t slot,
                 GLuint location, const std::array<float, 4>& fallback) {
  if (g.stream[slot] == pack::kNone) {
    gl.DisableVertexAttribArray(location);
    gl.VertexAttrib4f(location, fallback[0], fallback[1], fallback[2], fallback[3]);
    return;
  }
  const pack::StreamRecord& s = pack.streams[g.stream[slot]];
  const GlFormat f = gl_format(s.format);
  gl.EnableVertexAttribArray(location);
  gl.VertexAttribPointer(location, static_cast<GLint>(s.components), f.type, f.normalized,
                         static_cast<GLsizei>(pack::stream_stride(s)), reinterpret_cast<const void*>(g.stream_offset[slot]));
}

GLuint upload_texture(const GladGLContext& gl, const pack::TextureRecord& t, const std::uint8_t* texels) {
  const bool cube = static_cast<pack::TextureKind>(t.kind) == pack::TextureKind::Cube;
  const GLenum target = cube ? GL_TEXTURE_CUBE_MAP : GL_TEXTURE_2D;
  const GLint internal = static_cast<pack::ColorSpace>(t.color_space) == pack::ColorSpace::Srgb ? GL_SRGB8_ALPHA8 : GL_RGBA8;
  GLuint id = 0;
  gl.GenTextures(1, &id);
  gl.BindTexture(target, id);
  // Texel data: face-major, then level, tightly packed (pack_format.h).
  std::size_t at = 0;
  for (std::uint32_t face = 0; face < t.faces; ++face) {
    const GLenum image_target = cube ? GL_TEXTURE_CUBE_MAP_POSITIVE_X + face : GL_TEXTURE_2D;
    for (std::uint32_t level = 0; level < t.mip_count; ++level) {
      const std::uint32_t w = std::max(1u, t.width >> level);
      const std::uint32_t h = std::max(1u, t.height >> level);
      gl.TexImage2D(image_target, static_cast<GLint>(level), internal, static_cast<GLsizei>(w), static_cast<GLsizei>(h), 0,
                    GL_RGBA, GL_UNSIGNED_BYTE, texels + at);
      at += std::size_t{w} * h * 4;
    }
  }
  gl.TexParameteri(target, GL_TEXTURE_BASE_LEVEL, 0);
  gl.TexParameteri(target, GL_TEXTURE_MAX_LEVEL, static_cast<GLint>(t.mip_count - 1));
  gl.TexParameteri(target, GL_TEXTURE_MIN_FILTER, gl_min_filter(t.min_filter));
  gl.TexParameteri(target, GL_TEXTURE_MAG_FILTER, gl_mag_filter(t.mag_filter));
  if (cube) {
    // A reflection or sky direction near a cube edge must not show the faces' borders.
    gl.TexParameteri(target, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    gl.TexParameteri(target, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    gl.TexParameteri(target, GL_TEXTURE_WRAP_R, GL_CLAMP_TO_EDGE);
  } else {
    gl.TexParameteri(target, GL_TEXTURE_WRAP_S, gl_wrap(t.wrap_s));
    gl.TexParameteri(target, GL_TEXTURE_WRAP_T, gl_wrap(t.wrap_t));
  }
  gl.BindTexture(target, 0);
  return id;
}

}  // namespace

Result<GpuScene> GpuScene::upload(const GladGLContext& gl, const pack::PackView& pack) {
  GpuScene s(gl);
  while (gl.GetError() != GL_NO_ERROR) {
  }  // start from a clean error flag so what follows is ours

  gl.GenBuffers(1, &s.vertex_buffer_);
  gl.GenBuffers(1, &s.index_buffer_);
  gl.BindBuffer(GL_ARRAY_BUFFER, s.vertex_buffer_);
  gl.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(pack.vertex_data.size()), pack.vertex_data.data(), GL_STATIC_DRAW);
  s.uploaded_bytes_ += pack.vertex_data.size() + pack.index_data.size();

  s.meshes_.reserve(pack.meshes.size());
  for (const pack::MeshRecord& m : pack.meshes) {
    GpuMesh g;
    g.index_count = static_cast<GLsizei>(m.index_count);
    g.index_offset = static_cast<std::uintptr_t>(m.index_offset);
    gl.GenVertexArrays(1, &g.vertex_array);
    gl.BindVertexArray(g.vertex_array);
    gl.BindBuffer(GL_ARRAY_BUFFER, s.vertex_buffer_);
    // The element buffer binding is vertex-array state: bind it inside.
    gl.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, s.index_buffer_);
    g.stream.fill(pack::kNone);
    for (std::uint32_t k = m.first_stream; k < m.first_stream + m.stream_count; ++k) {
      const pack::StreamRecord& st = pack.streams[k];
      const std::size_t slot = stream_slot(static_cast<pack::StreamSemantic>(st.semantic), st.set);
      g.stream[slot] = k;
      g.stream_offset[slot] = static_cast<std::uintptr_t>(st.offset);
    }
    using pack::StreamSemantic;
    bind_stream(gl, pack, g, stream_slot(StreamSemantic::Position), attribute::kPosition, {0, 0, 0, 1});
    bind_stream(gl, pack, g, stream_slot(StreamSemantic::Normal), attribute::kNormal, {0, 0, 1, 1});
    bind_stream(gl, pack, g, stream_slot(StreamSemantic::TexCoord, 0), attribute::kTexCoord0, {0, 0, 0, 1});
    bind_stream(gl, pack, g, stream_slot(StreamSemantic::Color), attribute::kColor, {1, 1, 1, 1});
    s.meshes_.push_back(g);
  }
  gl.BindVertexArray(0);
  // Index data is uploaded once the first vertex array holds the binding (core profile has
  // no default vertex array to bind an element buffer to).
  if (!s.meshes_.empty()) {
    gl.BindVertexArray(s.meshes_.front().vertex_array);
    gl.BufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(pack.index_data.size()), pack.index_data.data(), GL_STATIC_DRAW);
    gl.BindVertexArray(0);
  }

  gl.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
  s.textures_.reserve(pack.textures.size());
  for (const pack::TextureRecord& t : pack.textures) {
    const bool cube = static_cast<pack::TextureKind>(t.kind) == pack::TextureKind::Cube;
    s.textures_.push_back(GpuTexture{upload_texture(gl, t, pack.texel_data.data() + t.data_offset),
                                     static_cast<GLenum>(cube ? GL_TEXTURE_CUBE_MAP : GL_TEXTURE_2D)});
    s.uploaded_bytes_ += t.data_size;
  }

  if (const GLenum e = gl.GetError(); e != GL_NO_ERROR) {
    return PlayError{PlayCode::Gl, "upload",
                     "OpenGL reported " + gl_error_name(e) + " while uploading the pack's meshes and textures"};
  }
  return s;
}

GpuScene::GpuScene(GpuScene&& o) noexcept
    : gl_(o.gl_),
      vertex_buffer_(std::exchange(o.vertex_buffer_, 0)),
      index_buffer_(std::exchange(o.index_buffer_, 0)),
      meshes_(std::move(o.meshes_)),
      textures_(std::move(o.textures_)),
      uploaded_bytes_(o.uploaded_bytes_) {
  o.meshes_.clear();
  o.textures_.clear();
}

void GpuScene::release() {
  for (const GpuMesh& m : meshes_) gl_->DeleteVertexArrays(1, &m.vertex_array);
  for (const GpuTexture& t : textures_) gl_->DeleteTextures(1, &t.id);
  if (vertex_buffer_) gl_->DeleteBuffers(1, &vertex_buffer_);
  if (index_buffer_) gl_->DeleteBuffers(1, &index_buffer_);
  meshes_.clear();
  textures_.clear();
}

GpuScene::~GpuScene() { release(); }

}  // namespace diorama::play
