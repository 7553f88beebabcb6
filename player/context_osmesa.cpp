// OSMesa: Mesa's off-screen library, the fallback where EGL's surfaceless platform is missing.
// It needs neither a window system nor a device, only libOSMesa (llvmpipe inside).
//
// Include order matters: GL/osmesa.h includes GL/gl.h, and glad's gl.h refuses to follow it.
// glad comes first (through context_backends.h) and defines __gl_h_, so osmesa.h's own
// #include <GL/gl.h> is skipped and it uses glad's types and GLAPI/GLAPIENTRY instead.
#include "player/context_backends.h"

#include <GL/osmesa.h>

#include <array>
#include <cstdint>

namespace diorama::play::detail {
namespace {

class OsMesaContext final : public GlContext {
 public:
  ~OsMesaContext() override {
    if (context_) {
      // A null context and buffer release the current one before it is destroyed.
      OSMesaMakeCurrent(nullptr, nullptr, 0, 0, 0);
      OSMesaDestroyContext(context_);
    }
  }

  Backend backend() const override { return Backend::OsMesa; }
  const GladGLContext& gl() const override { return gl_; }
  bool has_window() const override { return false; }

  Status open() {
    const int attribs[] = {
        OSMESA_FORMAT,                OSMESA_RGBA,
        OSMESA_DEPTH_BITS,            24,
        OSMESA_PROFILE,               OSMESA_CORE_PROFILE,
        OSMESA_CONTEXT_MAJOR_VERSION, 3,
        OSMESA_CONTEXT_MINOR_VERSION, 3,
        0,
    };
    context_ = OSMesaCreateContextAttribs(attribs, nullptr);
    if (!context_)
      return context_error(Backend::OsMesa,
                           "OSMesaCreateContextAttribs(RGBA, depth 24, OpenGL 3.3 core) failed; "
                           "the driver may not offer OpenGL 3.3 core");
    // OSMesa cannot make a context current without a colour buffer. The renderer draws into
    // its own framebuffer object, so this default one is a single pixel that nothing reads;
    // the initial viewport is therefore 1x1 and the renderer sets its own.
    if (!OSMesaMakeCurrent(context_, pixel_.data(), GL_UNSIGNED_BYTE, 1, 1))
      return context_error(Backend::OsMesa, "OSMesaMakeCurrent failed");
    return load_gl(Backend::OsMesa, gl_, OSMesaGetProcAddress);
  }

 private:
  OSMesaContext context_ = nullptr;
  std::array<std::uint8_t, 4> pixel_{};  // must outlive the binding: the object never moves
  GladGLContext gl_{};
};

}  // namespace

Result<std::unique_ptr<GlContext>> open_osmesa_context(const ContextOptions&) {
  auto context = std::make_unique<OsMesaContext>();
  Status s = context->open();
  if (!s) return s.error();
  return std::unique_ptr<GlContext>(std::move(context));
}

}  // namespace diorama::play::detail
