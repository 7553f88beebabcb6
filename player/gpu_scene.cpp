#include "player/gpu_scene.h"

#include "player/gl_util.h"

#include "pack/pack_streams.h"

#include <algorithm>
#include <cstring>
#include <span>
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

// How a stream's components reach the shader: floats as they are, unsigned normalised
// integers mapped to [0, 1]; joint indices stay integers (see bind_stream).
GLenum gl_component_type(std::uint32_t format) {
  switch (static_cast<pack::ComponentType>(format)) {
    case pack::ComponentType::Float32: return GL_FLOAT;
    case pack::ComponentType::Unorm8: case pack::ComponentType::Uint8: return GL_UNSIGNED_BYTE;
    case pack::ComponentType::Unorm16: case pack::ComponentType::Uint16: return GL_UNSIGNED_SHORT;
  }
  return GL_FLOAT;  // unreachable for a verified pack
}

// Points `location` of the bound vertex array at stream `s` in the bound array buffer.
void bind_stream(const GladGLContext& gl, GLuint location, const pack::StreamRecord& s) {
  const auto stride = static_cast<GLsizei>(pack::stream_stride(s));
  const auto* offset = reinterpret_cast<const void*>(static_cast<std::uintptr_t>(s.offset));
  const auto type = gl_component_type(s.format);
  gl.EnableVertexAttribArray(location);
  const auto format = static_cast<pack::ComponentType>(s.format);
  if (format == pack::ComponentType::Uint8 || format == pack::ComponentType::Uint16) {
    gl.VertexAttribIPointer(location, static_cast<GLint>(s.components), type, stride, offset);
  } else {
    const GLboolean normalized = format == pack::ComponentType::Float32 ? GL_FALSE : GL_TRUE;
    gl.VertexAttribPointer(location, static_cast<GLint>(s.components), type, normalized, stride, offset);
  }
}

// Appends a Float32 x3 stream as RGBA32F texels (w = 0), or `count` zero texels when the
// stream is kNone.
void append_deltas(std::vector<float>& out, const pack::PackView& pack, std::uint32_t stream, std::uint32_t count) {
  const std::size_t at = out.size();
  out.resize(at + std::size_t{count} * 4, 0.0f);
  if (stream == pack::kNone) return;
  const std::uint8_t* src = pack.vertex_data.data() + pack.streams[stream].offset;
  for (std::uint32_t v = 0; v < count; ++v) std::memcpy(&out[at + std::size_t{v} * 4], src + std::size_t{v} * 12, 12);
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

  std::vector<float> morph_texels;  // RGBA32F
  s.meshes_.reserve(pack.meshes.size());
  for (const pack::MeshRecord& m : pack.meshes) {
    GpuMesh g;
    g.index_count = static_cast<GLsizei>(m.index_count);
    g.index_offset = static_cast<std::uintptr_t>(m.index_offset);
    g.vertex_count = m.vertex_count;
    gl.GenVertexArrays(1, &g.vertex_array);
    gl.BindVertexArray(g.vertex_array);
    gl.BindBuffer(GL_ARRAY_BUFFER, s.vertex_buffer_);
    // The element buffer binding is vertex-array state: bind it inside.
    gl.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, s.index_buffer_);
    const std::span<const pack::StreamRecord> streams(pack.streams);
    const auto bind = [&](pack::StreamSemantic semantic, std::uint32_t set, GLuint location) {
      const std::uint32_t k = pack::find_stream(streams, m.first_stream, m.stream_count, semantic, set);
      if (k != pack::kNone) bind_stream(gl, location, pack.streams[k]);
      return k != pack::kNone;
    };
    bind(pack::StreamSemantic::Position, 0, attribute::kPosition);
    bind(pack::StreamSemantic::Normal, 0, attribute::kNormal);
    bind(pack::StreamSemantic::TexCoord, 0, attribute::kTexCoord);
    g.has_color = bind(pack::StreamSemantic::Color, 0, attribute::kColor);
    g.has_tangents = bind(pack::StreamSemantic::Tangent, 0, attribute::kTangent);
    g.has_joints = bind(pack::StreamSemantic::Joints, 0, attribute::kJoints);
    g.has_joints = bind(pack::StreamSemantic::Weights, 0, attribute::kWeights) && g.has_joints;

    if (m.morph_count > 0) {
      g.morph_base = static_cast<std::uint32_t>(morph_texels.size() / 4);
      g.morph_count = m.morph_count;
      for (std::uint32_t t = 0; t < m.morph_count; ++t) {
        const pack::MorphTargetRecord& target = pack.morphs[m.first_morph + t];
        for (const auto semantic : {pack::StreamSemantic::Position, pack::StreamSemantic::Normal}) {
          append_deltas(morph_texels, pack,
                        pack::find_stream(streams, target.first_stream, target.stream_count, semantic), m.vertex_count);
        }
      }
    }
    if (m.frame_count > 0) {
      for (std::uint32_t f = 0; f < m.frame_count; ++f) {
        const pack::VertexFrameRecord& frame = pack.frames[m.first_frame + f];
        std::array<std::uintptr_t, 2> at{};
        for (int k = 0; k < 2; ++k) {
          const std::uint32_t i = pack::find_stream(streams, frame.first_stream, frame.stream_count,
                                                    k == 0 ? pack::StreamSemantic::Position : pack::StreamSemantic::Normal);
          at[static_cast<std::size_t>(k)] = i != pack::kNone ? static_cast<std::uintptr_t>(pack.streams[i].offset) : 0;
        }
        g.frames.push_back(at);
      }
      gl.EnableVertexAttribArray(attribute::kPositionB);
      gl.EnableVertexAttribArray(attribute::kNormalB);
    }
    s.meshes_.push_back(std::move(g));
  }
  gl.BindVertexArray(0);
  // Index data is uploaded once the first vertex array holds the binding (core profile has
  // no default vertex array to bind an element buffer to).
  if (!s.meshes_.empty()) {
    gl.BindVertexArray(s.meshes_.front().vertex_array);
    gl.BufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(pack.index_data.size()), pack.index_data.data(), GL_STATIC_DRAW);
    gl.BindVertexArray(0);
  }

  if (!morph_texels.empty()) {
    GLint max_texels = 0;
    gl.GetIntegerv(GL_MAX_TEXTURE_BUFFER_SIZE, &max_texels);
    const std::size_t texels = morph_texels.size() / 4;
    if (texels > static_cast<std::size_t>(max_texels)) {
      return PlayError{PlayCode::Unsupported, "morph targets",
                       "the pack's morph targets need " + std::to_string(texels) +
                           " texels of deltas; this OpenGL driver's texture buffers hold at most " +
                           std::to_string(max_texels)};
    }
    gl.GenBuffers(1, &s.morph_buffer_);
    gl.BindBuffer(GL_TEXTURE_BUFFER, s.morph_buffer_);
    gl.BufferData(GL_TEXTURE_BUFFER, static_cast<GLsizeiptr>(morph_texels.size() * sizeof(float)), morph_texels.data(),
                  GL_STATIC_DRAW);
    gl.BindBuffer(GL_TEXTURE_BUFFER, 0);
    gl.GenTextures(1, &s.morph_texture_);
    gl.BindTexture(GL_TEXTURE_BUFFER, s.morph_texture_);
    gl.TexBuffer(GL_TEXTURE_BUFFER, GL_RGBA32F, s.morph_buffer_);
    gl.BindTexture(GL_TEXTURE_BUFFER, 0);
    s.uploaded_bytes_ += morph_texels.size() * sizeof(float);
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

void GpuScene::bind_frames(const GpuMesh& mesh, std::uint32_t a, std::uint32_t b) const {
  const GladGLContext& gl = *gl_;
  gl.BindBuffer(GL_ARRAY_BUFFER, vertex_buffer_);
  constexpr auto stride = static_cast<GLsizei>(3 * sizeof(float));
  const auto ptr = [](std::uintptr_t at) { return reinterpret_cast<const void*>(at); };
  gl.VertexAttribPointer(attribute::kPosition, 3, GL_FLOAT, GL_FALSE, stride, ptr(mesh.frames[a][0]));
  gl.VertexAttribPointer(attribute::kNormal, 3, GL_FLOAT, GL_FALSE, stride, ptr(mesh.frames[a][1]));
  gl.VertexAttribPointer(attribute::kPositionB, 3, GL_FLOAT, GL_FALSE, stride, ptr(mesh.frames[b][0]));
  gl.VertexAttribPointer(attribute::kNormalB, 3, GL_FLOAT, GL_FALSE, stride, ptr(mesh.frames[b][1]));
}

GpuScene::GpuScene(GpuScene&& o) noexcept
    : gl_(o.gl_),
      vertex_buffer_(std::exchange(o.vertex_buffer_, 0)),
      index_buffer_(std::exchange(o.index_buffer_, 0)),
      morph_buffer_(std::exchange(o.morph_buffer_, 0)),
      morph_texture_(std::exchange(o.morph_texture_, 0)),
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
  if (morph_texture_) gl_->DeleteTextures(1, &morph_texture_);
  if (morph_buffer_) gl_->DeleteBuffers(1, &morph_buffer_);
  meshes_.clear();
  textures_.clear();
}

GpuScene::~GpuScene() { release(); }

}  // namespace diorama::play
