// An off-screen OpenGL 3.3+ core-profile context made with OSMesa (Mesa's llvmpipe software
// rasteriser): no X, GLX or EGL. Invariant: once constructed, the context exists; make_current()
// binds it (with its small private colour buffer; drawing goes to framebuffer objects).
// Internal to granflow_render.
#pragma once
#include <string>
#include <vector>

struct osmesa_context;

namespace granflow::render {

class GlContext {
  public:
    // Throws std::runtime_error saying why when no 3.3 core context can be made.
    GlContext();
    ~GlContext();
    GlContext(const GlContext&) = delete;
    GlContext& operator=(const GlContext&) = delete;

    void make_current();
    const std::string& version() const { return version_; }  // GL_VERSION / GL_RENDERER

  private:
    osmesa_context* ctx_ = nullptr;
    std::vector<unsigned char> buffer_;  // OSMesa's default colour buffer (unused for drawing)
    std::string version_;
};

// Throws std::runtime_error naming `what` if glGetError() reports an error.
void check_gl(const char* what);

}  // namespace granflow::render
