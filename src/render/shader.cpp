// GLSL compile/link with full logs in the error message (see shader.hpp).
#include "render/shader.hpp"

#include <stdexcept>
#include <vector>

#include "render/gl.hpp"

namespace granflow::render {

namespace {
std::string shader_log(GLuint s) {
    GLint n = 0;
    glGetShaderiv(s, GL_INFO_LOG_LENGTH, &n);
    std::vector<char> log(static_cast<std::size_t>(n > 0 ? n : 1), '\0');
    glGetShaderInfoLog(s, static_cast<GLsizei>(log.size()), nullptr, log.data());
    return log.data();
}

std::string program_log(GLuint p) {
    GLint n = 0;
    glGetProgramiv(p, GL_INFO_LOG_LENGTH, &n);
    std::vector<char> log(static_cast<std::size_t>(n > 0 ? n : 1), '\0');
    glGetProgramInfoLog(p, static_cast<GLsizei>(log.size()), nullptr, log.data());
    return log.data();
}

GLuint compile(const std::string& name, GLenum kind, const char* src) {
    const GLuint s = glCreateShader(kind);
    glShaderSource(s, 1, &src, nullptr);
    glCompileShader(s);
    GLint ok = GL_FALSE;
    glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
    if (!ok) {
        const std::string log = shader_log(s);
        glDeleteShader(s);
        throw std::runtime_error("renderer: shader " + name +
                                 (kind == GL_VERTEX_SHADER ? ".vert" : ".frag") +
                                 " failed to compile:\n" + log);
    }
    return s;
}
}  // namespace

ShaderProgram::ShaderProgram(const std::string& name, const char* vertex_src,
                             const char* fragment_src) {
    if (!OSMesaGetCurrentContext())
        throw std::runtime_error("renderer: shader " + name + ": no current OpenGL context");
    const GLuint vs = compile(name, GL_VERTEX_SHADER, vertex_src);
    GLuint fs = 0;
    try {
        fs = compile(name, GL_FRAGMENT_SHADER, fragment_src);
    } catch (...) {
        glDeleteShader(vs);
        throw;
    }
    id_ = glCreateProgram();
    glAttachShader(id_, vs);
    glAttachShader(id_, fs);
    glLinkProgram(id_);
    glDeleteShader(vs);
    glDeleteShader(fs);
    GLint ok = GL_FALSE;
    glGetProgramiv(id_, GL_LINK_STATUS, &ok);
    if (!ok) {
        const std::string log = program_log(id_);
        glDeleteProgram(id_);
        id_ = 0;
        throw std::runtime_error("renderer: shader program " + name + " failed to link:\n" + log);
    }
}

ShaderProgram::~ShaderProgram() {
    if (id_) glDeleteProgram(id_);
}

int ShaderProgram::uniform(const char* name) const {
    return glGetUniformLocation(id_, name);
}

}  // namespace granflow::render
