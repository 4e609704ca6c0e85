#pragma once
// The render engine interface: scene code asks for pictures, never calls GL. A backend keeps GPU
// copies of node payloads and re-uploads a node only when its payload snapshot changed.
#include "core/io/png_image.hpp"
#include "core/scene/scene.hpp"
#include "render/view_camera.hpp"

#include <cstdint>
#include <filesystem>
#include <memory>

namespace ss {

// Gaussians: one strand-bound 3D Gaussian per segment, splatted (seed 001 eq. 5 and eq. 9;
// render/gaussian_splats.hpp).
enum class StrandStyle { Lines, Ribbons, Points, Gaussians };
enum class StrandColorMode { Uniform, RootToTip, Direction, Stored };
const char* strand_style_name(StrandStyle style);
const char* strand_color_mode_name(StrandColorMode mode);
bool parse_strand_style(const std::string& name, StrandStyle* style);
bool parse_strand_color_mode(const std::string& name, StrandColorMode* mode);

struct ViewSettings {
  StrandStyle strand_style = StrandStyle::Lines;
  StrandColorMode strand_color = StrandColorMode::Stored;
  Eigen::Vector3f uniform_color{0.42f, 0.27f, 0.16f};
  float ribbon_width = 6e-4f;  // metres, full width of a view-facing ribbon (seed 000 eq. 11)
  float point_size = 3.f;      // pixels
  bool mesh_wireframe = false;
  bool mesh_label_colors = true;
  bool show_grid = true;
  bool show_axes = true;
  bool show_cameras = true;
  bool show_guides = true;
  int highlight_camera = -1;  // camera of the first rig drawn highlighted, -1 = none
  // Guide of the first guide set drawn with its control points (and one of them marked).
  int highlight_guide = -1, highlight_point = -1;
  float strand_fraction = 1.f;  // level of detail: fraction of strands drawn, (0, 1]
  // Gaussians style: hair radius r of the strand-bound Gaussians (metres), and the 2D Mip filter
  // (Σ2D + s·I with opacity compensation, s in pixels²); off draws the raw projected Gaussians.
  float gaussian_radius_m = 5e-4f;
  bool mip_filter = true;
  float mip_filter_px2 = 0.1f;
  Eigen::Vector3f background{0.20f, 0.21f, 0.23f};
};

struct FrameStats {
  double cpu_ms = 0;               // time spent in render() including GPU finish when requested
  std::size_t segments_drawn = 0;  // for the Gaussians style: splats drawn
  std::size_t triangles_drawn = 0;
  std::size_t uploads = 0;      // payloads uploaded during this frame
  std::size_t splat_sorts = 0;  // depth sorts of Gaussian splats done during this frame
};

class RenderEngine {
 public:
  virtual ~RenderEngine() = default;
  // Draws the visible nodes into the engine's colour target of camera.width x camera.height.
  virtual void render(const Scene& scene, const ViewCamera& camera,
                      const ViewSettings& settings) = 0;
  // The colour target as a texture handle an ImGui image can show (bottom-up rows).
  virtual std::uintptr_t color_texture() const = 0;
  // The last render as RGBA8, top row first. Waits for the GPU.
  virtual Image8 read_pixels() const = 0;
  virtual const FrameStats& stats() const = 0;
  // Blocks until the GPU has finished every command issued so far (timing, read-back).
  virtual void wait_idle() const = 0;
  // A texture showing `image` (1, 3 or 4 channels, top row first) that an ImGui image can draw,
  // kept under `slot` and uploaded again only when `version` changes. Magnified with nearest
  // filtering so single pixels stay crisp. 0 for an empty image.
  virtual std::uintptr_t image_texture(const std::string& slot, const Image8& image,
                                       std::uint64_t version) = 0;
  // Drops GPU copies of nodes that no longer exist.
  virtual void collect_garbage(const Scene& scene) = 0;
};

// The GL 3.3 core backend. A context must be current and the loader filled (gl::load_gl).
// Shaders come from `shader_dir`. Throws std::runtime_error when a shader fails to build.
std::unique_ptr<RenderEngine> create_gl_engine(const std::filesystem::path& shader_dir);

}  // namespace ss
