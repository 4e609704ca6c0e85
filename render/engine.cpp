#include "render/engine.hpp"

namespace ss {

namespace {
constexpr const char* kStyleNames[] = {"lines", "ribbons", "points", "gaussians"};
constexpr const char* kColorNames[] = {"uniform", "root-to-tip", "direction", "stored"};
}  // namespace

const char* strand_style_name(StrandStyle style) {
  return kStyleNames[static_cast<int>(style)];
}
const char* strand_color_mode_name(StrandColorMode mode) {
  return kColorNames[static_cast<int>(mode)];
}

bool parse_strand_style(const std::string& name, StrandStyle* style) {
  for (int i = 0; i < 4; ++i)
    if (name == kStyleNames[i]) return *style = static_cast<StrandStyle>(i), true;
  return false;
}

bool parse_strand_color_mode(const std::string& name, StrandColorMode* mode) {
  for (int i = 0; i < 4; ++i)
    if (name == kColorNames[i]) return *mode = static_cast<StrandColorMode>(i), true;
  return false;
}

}  // namespace ss
