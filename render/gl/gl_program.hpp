#pragma once
// A linked GLSL program built from files in the shader directory.
#include "render/gl/gl_loader.hpp"

#include <filesystem>
#include <string>
#include <unordered_map>

namespace ss::gl {

class Program {
 public:
  Program() = default;
  // Compiles and links; `defines` are inserted after the #version line. Throws std::runtime_error
  // naming the file and the compiler log on failure.
  Program(const std::filesystem::path& vertex, const std::filesystem::path& fragment,
          const std::filesystem::path& geometry = {}, const std::string& defines = {});
  ~Program();
  Program(Program&& other) noexcept;
  Program& operator=(Program&& other) noexcept;
  Program(const Program&) = delete;
  Program& operator=(const Program&) = delete;

  void use() const { glUseProgram(id_); }
  GLint uniform(const char* name);
  GLuint id() const { return id_; }

 private:
  GLuint id_ = 0;
  std::unordered_map<std::string, GLint> uniforms_;
};

}  // namespace ss::gl
