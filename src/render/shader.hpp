// A linked GLSL program (vertex + fragment) owned RAII-style. Construction compiles and links
// the given sources and throws std::runtime_error with the GLSL compiler/linker log on failure.
// Requires a current GL context for its whole lifetime. Internal to granflow_render.
#pragma once
#include <string>

namespace granflow::render {

class ShaderProgram {
  public:
    // `name` identifies the program in error messages (e.g. "grain").
    ShaderProgram(const std::string& name, const char* vertex_src, const char* fragment_src);
    ~ShaderProgram();
    ShaderProgram(const ShaderProgram&) = delete;
    ShaderProgram& operator=(const ShaderProgram&) = delete;

    unsigned id() const { return id_; }
    int uniform(const char* name) const;  // -1 when absent (GL ignores such uniforms)

  private:
    unsigned id_ = 0;
};

}  // namespace granflow::render
