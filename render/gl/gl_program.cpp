#include "render/gl/gl_program.hpp"

#include <fstream>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace ss::gl {

namespace {

std::string read_source(const std::filesystem::path& path, const std::string& defines) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path.string() + ": shader file missing or unreadable");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  if (!defines.empty()) {
    const auto eol = text.find('\n');
    text.insert(eol == std::string::npos ? text.size() : eol + 1, defines + "\n");
  }
  return text;
}

GLuint compile(GLenum type, const std::filesystem::path& path, const std::string& defines) {
  const std::string text = read_source(path, defines);
  const char* src = text.c_str();
  GLuint shader = glCreateShader(type);
  glShaderSource(shader, 1, &src, nullptr);
  glCompileShader(shader);
  GLint ok = 0;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    GLint len = 0;
    glGetShaderiv(shader, GL_INFO_LOG_LENGTH, &len);
    std::vector<char> log(static_cast<std::size_t>(len) + 1, '\0');
    glGetShaderInfoLog(shader, len, nullptr, log.data());
    glDeleteShader(shader);
    throw std::runtime_error(path.string() + ": shader does not compile: " + log.data());
  }
  return shader;
}

}  // namespace

Program::Program(const std::filesystem::path& vertex, const std::filesystem::path& fragment,
                 const std::filesystem::path& geometry, const std::string& defines) {
  std::vector<GLuint> shaders{compile(GL_VERTEX_SHADER, vertex, defines),
                              compile(GL_FRAGMENT_SHADER, fragment, defines)};
  if (!geometry.empty()) shaders.push_back(compile(GL_GEOMETRY_SHADER, geometry, defines));
  id_ = glCreateProgram();
  for (GLuint s : shaders) glAttachShader(id_, s);
  glLinkProgram(id_);
  for (GLuint s : shaders) {
    glDetachShader(id_, s);
    glDeleteShader(s);
  }
  GLint ok = 0;
  glGetProgramiv(id_, GL_LINK_STATUS, &ok);
  if (!ok) {
    GLint len = 0;
    glGetProgramiv(id_, GL_INFO_LOG_LENGTH, &len);
    std::vector<char> log(static_cast<std::size_t>(len) + 1, '\0');
    glGetProgramInfoLog(id_, len, nullptr, log.data());
    glDeleteProgram(id_);
    id_ = 0;
    throw std::runtime_error(vertex.string() + ": program does not link: " + log.data());
  }
}

Program::~Program() {
  if (id_) glDeleteProgram(id_);
}

Program::Program(Program&& other) noexcept : id_(other.id_), uniforms_(std::move(other.uniforms_)) {
  other.id_ = 0;
}

Program& Program::operator=(Program&& other) noexcept {
  if (this != &other) {
    if (id_) glDeleteProgram(id_);
    id_ = other.id_;
    uniforms_ = std::move(other.uniforms_);
    other.id_ = 0;
  }
  return *this;
}

GLint Program::uniform(const char* name) {
  auto it = uniforms_.find(name);
  if (it != uniforms_.end()) return it->second;
  const GLint loc = glGetUniformLocation(id_, name);
  uniforms_.emplace(name, loc);
  return loc;
}

}  // namespace ss::gl
