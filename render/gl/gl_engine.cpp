// GL 3.3 core implementation of RenderEngine.
#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <unordered_map>

#include "core/io/image_file.hpp"
#include "render/engine.hpp"
#include "render/gaussian_splats.hpp"
#include "render/gl/gl_loader.hpp"
#include "render/gl/gl_program.hpp"
#include "render/scene_bounds.hpp"
#include "render/strand_geometry.hpp"

namespace ss {

namespace {

struct LineVertex {
  float position[3];
  float color[4];
};

// GPU copies are keyed by payload identity: a node's payload is an immutable snapshot, so the
// same pointer means the same data. Renames, selection or transform edits bump the node's
// revision but keep the payload, and cost no upload. The weak pointer makes a freed payload
// whose address is reused by a new one count as changed.
struct PayloadKey {
  std::weak_ptr<const void> source;
  const void* address = nullptr;
  bool matches(const std::shared_ptr<const void>& p) const {
    return address == p.get() && !source.expired();
  }
  void set(const std::shared_ptr<const void>& p) {
    source = p;
    address = p.get();
  }
};

struct GpuBuffers {
  PayloadKey key;
  GLuint vao = 0, vbo = 0, ibo = 0;
  GLsizei index_count = 0;
  void release() {
    if (ibo) glDeleteBuffers(1, &ibo);
    if (vbo) glDeleteBuffers(1, &vbo);
    if (vao) glDeleteVertexArrays(1, &vao);
    vao = vbo = ibo = 0;
  }
};

struct GpuStrands {
  GpuBuffers buffers;
  StrandGeometry geometry;  // keeps the LOD prefix table; vertex data is dropped after upload
};

// Strands as splats: the segment data in a buffer texture (two RGBA32UI texels per Gaussian) and
// the back-to-front order in another (one R32UI texel per splat). The centres stay on the CPU for
// sorting, which is redone only when the payload, the model-view matrix or the level of detail
// changes.
struct GpuGaussians {
  PayloadKey key;
  GLuint data_buffer = 0, data_texture = 0, order_buffer = 0, order_texture = 0;
  StrandGaussians kept;      // centres and strand_prefix only
  std::size_t capacity = 0;  // Gaussians the buffer texture holds
  Eigen::Vector3f centroid = Eigen::Vector3f::Zero();
  bool sorted = false;
  Eigen::Matrix4f sorted_model_view = Eigen::Matrix4f::Zero();
  std::size_t sorted_count = 0;

  std::size_t count_for(float fraction) const {
    return std::min(kept.count_for(fraction), capacity);
  }
  void release() {
    if (data_texture) glDeleteTextures(1, &data_texture);
    if (order_texture) glDeleteTextures(1, &order_texture);
    if (data_buffer) glDeleteBuffers(1, &data_buffer);
    if (order_buffer) glDeleteBuffers(1, &order_buffer);
    data_buffer = data_texture = order_buffer = order_texture = 0;
    sorted = false;
  }
};

struct PendingSplats {
  NodeId id;
  std::shared_ptr<const StrandSetData> data;
  Eigen::Matrix4f model;
};

struct GpuTexture {
  GLuint id = 0;
  int width = 0, height = 0;
};

void set_matrix(gl::Program& p, const char* name, const Eigen::Matrix4f& m) {
  glUniformMatrix4fv(p.uniform(name), 1, GL_FALSE, m.data());
}

class GlEngine final : public RenderEngine {
 public:
  explicit GlEngine(const std::filesystem::path& dir)
      : mesh_(dir / "mesh.vert", dir / "mesh.frag"),
        strand_lines_(dir / "strand.vert", dir / "strand.frag"),
        strand_ribbons_(dir / "strand.vert", dir / "strand.frag", dir / "strand_ribbon.geom",
                        "#define RIBBON 1"),
        lines_(dir / "lines.vert", dir / "lines.frag"),
        textured_(dir / "textured.vert", dir / "textured.frag"),
        gaussians_(dir / "gaussian.vert", dir / "gaussian.frag") {
    glGenVertexArrays(1, &line_vao_);
    glGenBuffers(1, &line_vbo_);
    glBindVertexArray(line_vao_);
    glBindBuffer(GL_ARRAY_BUFFER, line_vbo_);
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(LineVertex), nullptr);
    glEnableVertexAttribArray(1);
    glVertexAttribPointer(1, 4, GL_FLOAT, GL_FALSE, sizeof(LineVertex),
                          reinterpret_cast<void*>(offsetof(LineVertex, color)));
    glGenVertexArrays(1, &quad_vao_);
    glGenBuffers(1, &quad_vbo_);
    glBindVertexArray(quad_vao_);
    glBindBuffer(GL_ARRAY_BUFFER, quad_vbo_);
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 5 * sizeof(float), nullptr);
    glEnableVertexAttribArray(1);
    glVertexAttribPointer(1, 2, GL_FLOAT, GL_FALSE, 5 * sizeof(float),
                          reinterpret_cast<void*>(3 * sizeof(float)));
    // Splats read everything from buffer textures: a vertex array with only the quad indices.
    glGenVertexArrays(1, &splat_vao_);
    glGenBuffers(1, &quad_ibo_);
    glBindVertexArray(0);
  }

  ~GlEngine() override {
    for (auto& [id, m] : meshes_) m.release();
    for (auto& [id, s] : strands_) s.buffers.release();
    for (auto& [id, g] : splats_) g.release();
    for (auto& [key, t] : thumbnails_)
      if (t.id) glDeleteTextures(1, &t.id);
    for (auto& [key, t] : images_)
      if (t.texture.id) glDeleteTextures(1, &t.texture.id);
    release_target();
    glDeleteBuffers(1, &line_vbo_);
    glDeleteVertexArrays(1, &line_vao_);
    glDeleteBuffers(1, &quad_vbo_);
    glDeleteVertexArrays(1, &quad_vao_);
    glDeleteBuffers(1, &quad_ibo_);
    glDeleteVertexArrays(1, &splat_vao_);
  }

  void render(const Scene& scene, const ViewCamera& camera, const ViewSettings& settings) override {
    const auto start = std::chrono::steady_clock::now();
    stats_ = {};
    ensure_target(camera.width, camera.height);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
    glViewport(0, 0, width_, height_);
    glDisable(GL_SCISSOR_TEST);
    glDisable(GL_BLEND);
    glDisable(GL_CULL_FACE);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glDepthMask(GL_TRUE);
    glClearColor(settings.background.x(), settings.background.y(), settings.background.z(), 1.f);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    const Eigen::Matrix4f view_proj = camera.projection * camera.view;

    line_batch_.clear();
    pending_splats_.clear();
    const Bounds bounds = scene_bounds(scene, /*visible_only=*/true);
    if (settings.show_grid || settings.show_axes) add_grid(bounds, settings);

    bool first_rig = true, first_guides = true;
    for (NodeId id : scene.order()) {
      const Node& node = *scene.find(id);
      if (!effectively_visible(scene, node)) continue;
      const Eigen::Matrix4f model = scene.world_matrix(id);
      if (auto mesh = node.as<MeshData>()) {
        draw_mesh(node, mesh, model, view_proj, camera, settings);
      } else if (auto set = node.as<StrandSetData>();
                 set && settings.strand_style == StrandStyle::Gaussians) {
        // Blended without depth writes, so they go after everything opaque.
        pending_splats_.push_back({node.id, set, model});
      } else if (set) {
        draw_strands(node.id, set, set, model, camera, settings, settings.strand_color,
                     settings.strand_fraction, settings.strand_style);
      } else if (auto guides = node.as<GuideSetData>()) {
        highlight_guide_ = first_guides ? settings.highlight_guide : -1;
        first_guides = false;
        if (settings.show_guides) draw_guides(node, guides, model, camera, settings);
      } else if (auto rig = node.as<CameraRigData>()) {
        highlight_camera_ = first_rig ? settings.highlight_camera : -1;
        first_rig = false;
        if (settings.show_cameras) draw_rig(node, *rig, model, bounds, view_proj);
      }
    }
    flush_lines(view_proj);
    draw_pending_splats(camera, settings);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    stats_.cpu_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  }

  std::uintptr_t color_texture() const override { return color_; }

  std::uintptr_t image_texture(const std::string& slot, const Image8& image,
                               std::uint64_t version) override {
    SlotTexture& entry = images_[slot];
    if (entry.texture.id && entry.version == version) return entry.texture.id;
    if (entry.texture.id) glDeleteTextures(1, &entry.texture.id);
    entry = {};
    entry.version = version;
    if (image.width <= 0 || image.height <= 0 || image.pixels.size() != image.expected_size())
      return 0;
    const GLenum format = image.channels == 1   ? GL_RED
                          : image.channels == 3 ? GL_RGB
                          : image.channels == 4 ? GL_RGBA
                                                : 0;
    if (!format) return 0;
    glGenTextures(1, &entry.texture.id);
    glBindTexture(GL_TEXTURE_2D, entry.texture.id);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, image.width, image.height, 0, format, GL_UNSIGNED_BYTE,
                 image.pixels.data());
    if (image.channels == 1) {
      const GLint grey[4] = {GL_RED, GL_RED, GL_RED, GL_ONE};
      glTexParameteriv(GL_TEXTURE_2D, GL_TEXTURE_SWIZZLE_RGBA, grey);
    }
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    entry.texture.width = image.width;
    entry.texture.height = image.height;
    return entry.texture.id;
  }

  Image8 read_pixels() const override {
    Image8 image;
    image.width = width_;
    image.height = height_;
    image.channels = 4;
    image.pixels.resize(static_cast<std::size_t>(width_) * height_ * 4);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(0, 0, width_, height_, GL_RGBA, GL_UNSIGNED_BYTE, image.pixels.data());
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    flip_rows(image);
    return image;
  }

  const FrameStats& stats() const override { return stats_; }
  void wait_idle() const override { glFinish(); }

  void collect_garbage(const Scene& scene) override {
    for (auto it = meshes_.begin(); it != meshes_.end();)
      if (!scene.contains(it->first)) {
        it->second.release();
        it = meshes_.erase(it);
      } else {
        ++it;
      }
    for (auto it = strands_.begin(); it != strands_.end();)
      if (!scene.contains(it->first)) {
        it->second.buffers.release();
        it = strands_.erase(it);
      } else {
        ++it;
      }
    for (auto it = splats_.begin(); it != splats_.end();)
      if (!scene.contains(it->first)) {
        it->second.release();
        it = splats_.erase(it);
      } else {
        ++it;
      }
  }

 private:
  static void flip_rows(Image8& image) {
    const std::size_t row = static_cast<std::size_t>(image.width) * image.channels;
    for (int y = 0; y < image.height / 2; ++y)
      std::swap_ranges(image.pixels.begin() + y * row, image.pixels.begin() + (y + 1) * row,
                       image.pixels.begin() + (image.height - 1 - y) * row);
  }

  static bool effectively_visible(const Scene& scene, const Node& node) {
    for (const Node* n = &node; n; n = n->parent ? scene.find(n->parent) : nullptr)
      if (!n->visible) return false;
    return true;
  }

  void release_target() {
    if (fbo_) glDeleteFramebuffers(1, &fbo_);
    if (color_) glDeleteTextures(1, &color_);
    if (depth_) glDeleteRenderbuffers(1, &depth_);
    fbo_ = color_ = depth_ = 0;
  }

  void ensure_target(int width, int height) {
    if (fbo_ && width == width_ && height == height_) return;
    release_target();
    width_ = std::max(1, width);
    height_ = std::max(1, height);
    glGenTextures(1, &color_);
    glBindTexture(GL_TEXTURE_2D, color_);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, width_, height_, 0, GL_RGBA, GL_UNSIGNED_BYTE,
                 nullptr);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glGenRenderbuffers(1, &depth_);
    glBindRenderbuffer(GL_RENDERBUFFER, depth_);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH24_STENCIL8, width_, height_);
    glGenFramebuffers(1, &fbo_);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, color_, 0);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_STENCIL_ATTACHMENT, GL_RENDERBUFFER, depth_);
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
      throw std::runtime_error("the viewport framebuffer is incomplete");
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
  }

  // ---- meshes ----
  GpuBuffers& upload_mesh(NodeId id, const std::shared_ptr<const MeshData>& payload) {
    GpuBuffers& gpu = meshes_[id];
    if (gpu.vao && gpu.key.matches(payload)) return gpu;
    const MeshData& data = *payload;
    gpu.release();
    const TriMesh& m = data.mesh;
    const bool has_normals = m.has_vertex_normals();
    std::vector<float> vertices;
    vertices.reserve(m.n_vertices() * 7);
    for (const auto vh : m.vertices()) {
      const auto& p = m.point(vh);
      const auto n = has_normals ? m.normal(vh) : OpenMesh::Vec3f(0, 1, 0);
      const float label = data.has_labels() ? data.labels[vh.idx()] : 0.f;
      vertices.insert(vertices.end(), {p[0], p[1], p[2], n[0], n[1], n[2], label});
    }
    std::vector<std::uint32_t> indices;
    indices.reserve(m.n_faces() * 3);
    for (const auto fh : m.faces())
      for (const auto vh : m.fv_range(fh)) indices.push_back(static_cast<std::uint32_t>(vh.idx()));
    glGenVertexArrays(1, &gpu.vao);
    glGenBuffers(1, &gpu.vbo);
    glGenBuffers(1, &gpu.ibo);
    glBindVertexArray(gpu.vao);
    glBindBuffer(GL_ARRAY_BUFFER, gpu.vbo);
    glBufferData(GL_ARRAY_BUFFER, vertices.size() * sizeof(float), vertices.data(), GL_STATIC_DRAW);
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 7 * sizeof(float), nullptr);
    glEnableVertexAttribArray(1);
    glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 7 * sizeof(float),
                          reinterpret_cast<void*>(3 * sizeof(float)));
    glEnableVertexAttribArray(2);
    glVertexAttribPointer(2, 1, GL_FLOAT, GL_FALSE, 7 * sizeof(float),
                          reinterpret_cast<void*>(6 * sizeof(float)));
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, gpu.ibo);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, indices.size() * sizeof(std::uint32_t), indices.data(),
                 GL_STATIC_DRAW);
    glBindVertexArray(0);
    gpu.index_count = static_cast<GLsizei>(indices.size());
    gpu.key.set(payload);
    ++stats_.uploads;
    return gpu;
  }

  void draw_mesh(const Node& node, const std::shared_ptr<const MeshData>& data,
                 const Eigen::Matrix4f& model, const Eigen::Matrix4f& view_proj,
                 const ViewCamera& camera, const ViewSettings& settings) {
    GpuBuffers& gpu = upload_mesh(node.id, data);
    if (gpu.index_count == 0) return;
    mesh_.use();
    set_matrix(mesh_, "u_model", model);
    set_matrix(mesh_, "u_view_proj", view_proj);
    const Eigen::Matrix3f normal_matrix = model.topLeftCorner<3, 3>().inverse().transpose();
    glUniformMatrix3fv(mesh_.uniform("u_normal_matrix"), 1, GL_FALSE, normal_matrix.data());
    glUniform3f(mesh_.uniform("u_eye"), camera.eye.x(), camera.eye.y(), camera.eye.z());
    if (data->display_color) {
      const auto& c = *data->display_color;
      glUniform3f(mesh_.uniform("u_base_color"), c[0], c[1], c[2]);
    } else {
      glUniform3f(mesh_.uniform("u_base_color"), 0.72f, 0.72f, 0.74f);
    }
    glUniform1i(mesh_.uniform("u_tinted"), data->display_color ? 1 : 0);
    glUniform1i(mesh_.uniform("u_label_colors"), settings.mesh_label_colors ? 1 : 0);
    glUniform1f(mesh_.uniform("u_selected"), node.selected ? 1.f : 0.f);
    glUniform1i(mesh_.uniform("u_wire"), 0);
    glBindVertexArray(gpu.vao);
    if (settings.mesh_wireframe) {
      glEnable(GL_POLYGON_OFFSET_FILL);
      glPolygonOffset(1.f, 1.f);
    }
    glDrawElements(GL_TRIANGLES, gpu.index_count, GL_UNSIGNED_INT, nullptr);
    stats_.triangles_drawn += static_cast<std::size_t>(gpu.index_count / 3);
    if (settings.mesh_wireframe) {
      glDisable(GL_POLYGON_OFFSET_FILL);
      glUniform1i(mesh_.uniform("u_wire"), 1);
      glUniform3f(mesh_.uniform("u_wire_color"), 0.12f, 0.12f, 0.14f);
      glPolygonMode(GL_FRONT_AND_BACK, GL_LINE);
      glDrawElements(GL_TRIANGLES, gpu.index_count, GL_UNSIGNED_INT, nullptr);
      glPolygonMode(GL_FRONT_AND_BACK, GL_FILL);
    }
    glBindVertexArray(0);
  }

  // ---- strands ----
  // `source` identifies the data (the node's payload); `data` is what gets drawn from it.
  GpuStrands& upload_strands(NodeId id, const std::shared_ptr<const void>& source,
                             const StrandSetData& data, const float default_color[3]) {
    GpuStrands& gpu = strands_[id];
    if (gpu.buffers.vao && gpu.buffers.key.matches(source)) return gpu;
    gpu.buffers.release();
    gpu.geometry = build_strand_geometry(data, default_color);
    GpuBuffers& b = gpu.buffers;
    glGenVertexArrays(1, &b.vao);
    glGenBuffers(1, &b.vbo);
    glGenBuffers(1, &b.ibo);
    glBindVertexArray(b.vao);
    glBindBuffer(GL_ARRAY_BUFFER, b.vbo);
    glBufferData(GL_ARRAY_BUFFER, gpu.geometry.vertices.size() * sizeof(StrandVertex),
                 gpu.geometry.vertices.data(), GL_STATIC_DRAW);
    const GLsizei stride = sizeof(StrandVertex);
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, stride,
                          reinterpret_cast<void*>(offsetof(StrandVertex, position)));
    glEnableVertexAttribArray(1);
    glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, stride,
                          reinterpret_cast<void*>(offsetof(StrandVertex, tangent)));
    glEnableVertexAttribArray(2);
    glVertexAttribPointer(2, 1, GL_FLOAT, GL_FALSE, stride,
                          reinterpret_cast<void*>(offsetof(StrandVertex, param)));
    glEnableVertexAttribArray(3);
    glVertexAttribPointer(3, 3, GL_FLOAT, GL_FALSE, stride,
                          reinterpret_cast<void*>(offsetof(StrandVertex, color)));
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, b.ibo);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, gpu.geometry.strip_indices.size() * sizeof(std::uint32_t),
                 gpu.geometry.strip_indices.data(), GL_STATIC_DRAW);
    glBindVertexArray(0);
    b.index_count = static_cast<GLsizei>(gpu.geometry.strip_indices.size());
    b.key.set(source);
    // The GPU owns the bulk data now; keep only the LOD prefix table.
    gpu.geometry.vertices = {};
    gpu.geometry.strip_indices = {};
    ++stats_.uploads;
    return gpu;
  }

  void draw_strands(NodeId id, const std::shared_ptr<const void>& source,
                    const std::shared_ptr<const StrandSetData>& data, const Eigen::Matrix4f& model,
                    const ViewCamera& camera, const ViewSettings& settings,
                    StrandColorMode color_mode, float fraction, StrandStyle style) {
    const float default_color[3] = {settings.uniform_color.x(), settings.uniform_color.y(),
                                    settings.uniform_color.z()};
    GpuStrands& gpu = upload_strands(id, source, *data, default_color);
    const GLsizei count = static_cast<GLsizei>(gpu.geometry.index_count_for(fraction));
    if (count == 0) return;
    gl::Program& p = style == StrandStyle::Ribbons ? strand_ribbons_ : strand_lines_;
    p.use();
    set_matrix(p, "u_model", model);
    set_matrix(p, "u_view", camera.view);
    set_matrix(p, "u_view_proj", camera.projection * camera.view);
    set_matrix(p, "u_projection", camera.projection);
    glUniform1i(p.uniform("u_color_mode"), static_cast<int>(color_mode));
    glUniform3f(p.uniform("u_uniform_color"), default_color[0], default_color[1], default_color[2]);
    glUniform2f(p.uniform("u_viewport"), static_cast<float>(width_), static_cast<float>(height_));
    glUniform1f(p.uniform("u_point_size"), settings.point_size);
    glUniform1f(p.uniform("u_half_width"), 0.5f * settings.ribbon_width);
    glUniform3f(p.uniform("u_eye"), camera.eye.x(), camera.eye.y(), camera.eye.z());
    glUniform1i(p.uniform("u_lit"), color_mode == StrandColorMode::Direction ? 0 : 1);
    glBindVertexArray(gpu.buffers.vao);
    glEnable(GL_PRIMITIVE_RESTART);
    glPrimitiveRestartIndex(kStripRestart);
    if (style == StrandStyle::Points) {
      glEnable(GL_PROGRAM_POINT_SIZE);
      glDrawElements(GL_POINTS, count, GL_UNSIGNED_INT, nullptr);
      glDisable(GL_PROGRAM_POINT_SIZE);
    } else {
      // Ribbons too: the geometry shader takes `lines`, which a line strip feeds segment by
      // segment.
      glDrawElements(GL_LINE_STRIP, count, GL_UNSIGNED_INT, nullptr);
    }
    glDisable(GL_PRIMITIVE_RESTART);
    glBindVertexArray(0);
    stats_.segments_drawn += gpu.geometry.segment_count_for(fraction);
  }

  // ---- strands as Gaussians ----
  GpuGaussians& upload_splats(NodeId id, const std::shared_ptr<const StrandSetData>& data,
                              const Eigen::Vector3f& default_color) {
    GpuGaussians& gpu = splats_[id];
    if (gpu.key.matches(data)) return gpu;
    gpu.release();
    gpu.key.set(data);
    ++stats_.uploads;
    StrandGaussians g;
    try {
      g = strand_gaussians(*data, kUnitRadius, default_color, strand_draw_order(*data));
    } catch (const std::invalid_argument&) {
      // A malformed set (the importers reject these) draws nothing rather than reading out of
      // bounds; the key is set, so it is not retried every frame.
      gpu.kept = {};
      gpu.capacity = 0;
      return gpu;
    }
    GLint max_texels = 0;
    glGetIntegerv(GL_MAX_TEXTURE_BUFFER_SIZE, &max_texels);
    // Six indices per splat must stay within a GLsizei draw count too.
    gpu.capacity = std::min({g.size(), static_cast<std::size_t>(std::max(max_texels, 0)) / 2,
                             static_cast<std::size_t>(std::numeric_limits<GLsizei>::max() / 6)});
    std::vector<std::uint32_t> packed(gpu.capacity * 8);
    for (std::size_t i = 0; i < gpu.capacity; ++i) {
      const auto row = static_cast<Eigen::Index>(i);
      const Eigen::Vector3f axis = g.half_axis(i);
      std::uint32_t* t = &packed[i * 8];
      for (int c = 0; c < 3; ++c) {
        t[c] = std::bit_cast<std::uint32_t>(g.centres(row, c));
        t[4 + c] = std::bit_cast<std::uint32_t>(axis[c]);
      }
      t[3] = std::bit_cast<std::uint32_t>(g.params(row));
      std::uint32_t rgba = 0;
      if (g.has_colours) {
        for (int c = 0; c < 3; ++c)
          rgba |= static_cast<std::uint32_t>(
                      std::lround(std::clamp(g.colours(row, c), 0.f, 1.f) * 255.f))
                  << (8 * c);
        rgba |= 0xFF000000u;
      }
      t[7] = rgba;
    }
    glGenBuffers(1, &gpu.data_buffer);
    glBindBuffer(GL_TEXTURE_BUFFER, gpu.data_buffer);
    glBufferData(GL_TEXTURE_BUFFER, packed.size() * sizeof(std::uint32_t), packed.data(),
                 GL_STATIC_DRAW);
    glGenTextures(1, &gpu.data_texture);
    glBindTexture(GL_TEXTURE_BUFFER, gpu.data_texture);
    glTexBuffer(GL_TEXTURE_BUFFER, GL_RGBA32UI, gpu.data_buffer);
    glBindTexture(GL_TEXTURE_BUFFER, 0);
    glBindBuffer(GL_TEXTURE_BUFFER, 0);
    glGenBuffers(1, &gpu.order_buffer);
    glGenTextures(1, &gpu.order_texture);
    gpu.kept.centres = std::move(g.centres);
    gpu.kept.strand_prefix = std::move(g.strand_prefix);
    if (gpu.capacity > 0)
      gpu.centroid = gpu.kept.centres.topRows(static_cast<Eigen::Index>(gpu.capacity))
                         .colwise()
                         .mean()
                         .transpose();
    return gpu;
  }

  void draw_pending_splats(const ViewCamera& camera, const ViewSettings& settings) {
    if (pending_splats_.empty()) return;
    const Eigen::Vector3f default_color = settings.uniform_color;
    std::vector<std::pair<float, std::size_t>> sets;
    for (std::size_t k = 0; k < pending_splats_.size(); ++k) {
      const PendingSplats& p = pending_splats_[k];
      const GpuGaussians& gpu = upload_splats(p.id, p.data, default_color);
      const Eigen::Vector4f c = camera.view * p.model * gpu.centroid.homogeneous();
      sets.emplace_back(c.z(), k);  // eye-space z: most negative is farthest
    }
    // Each set is sorted within itself; sets go back to front by their centroids.
    std::stable_sort(sets.begin(), sets.end());
    glEnable(GL_BLEND);
    glBlendFuncSeparate(GL_ONE, GL_ONE_MINUS_SRC_ALPHA, GL_ZERO, GL_ONE);
    glDepthMask(GL_FALSE);
    gl::Program& p = gaussians_;
    p.use();
    set_matrix(p, "u_view_proj", camera.projection * camera.view);
    glUniform2f(p.uniform("u_viewport"), static_cast<float>(width_), static_cast<float>(height_));
    glUniform1f(p.uniform("u_radius"), settings.gaussian_radius_m);
    glUniform1i(p.uniform("u_mip"), settings.mip_filter ? 1 : 0);
    glUniform1f(p.uniform("u_mip_s"), settings.mip_filter_px2);
    glUniform1i(p.uniform("u_color_mode"), static_cast<int>(settings.strand_color));
    glUniform3f(p.uniform("u_uniform_color"), default_color.x(), default_color.y(),
                default_color.z());
    glUniform3f(p.uniform("u_eye"), camera.eye.x(), camera.eye.y(), camera.eye.z());
    glUniform1i(p.uniform("u_lit"), settings.strand_color == StrandColorMode::Direction ? 0 : 1);
    glUniform1i(p.uniform("u_segments"), 0);
    glUniform1i(p.uniform("u_order"), 1);
    for (const auto& [z, k] : sets) {
      const PendingSplats& pending = pending_splats_[k];
      GpuGaussians& gpu = splats_[pending.id];
      const std::size_t count = gpu.count_for(settings.strand_fraction);
      if (count == 0) continue;
      const Eigen::Matrix4f model_view = camera.view * pending.model;
      if (!gpu.sorted || gpu.sorted_count != count || gpu.sorted_model_view != model_view) {
        const std::vector<std::uint32_t> order =
            back_to_front_order(view_depths(gpu.kept.centres, count, model_view));
        glBindBuffer(GL_TEXTURE_BUFFER, gpu.order_buffer);
        glBufferData(GL_TEXTURE_BUFFER, order.size() * sizeof(std::uint32_t), order.data(),
                     GL_STREAM_DRAW);
        glBindBuffer(GL_TEXTURE_BUFFER, 0);
        // Re-attach: the buffer's storage was re-specified.
        glBindTexture(GL_TEXTURE_BUFFER, gpu.order_texture);
        glTexBuffer(GL_TEXTURE_BUFFER, GL_R32UI, gpu.order_buffer);
        gpu.sorted = true;
        gpu.sorted_count = count;
        gpu.sorted_model_view = model_view;
        ++stats_.splat_sorts;
      }
      set_matrix(p, "u_model", pending.model);
      glActiveTexture(GL_TEXTURE1);
      glBindTexture(GL_TEXTURE_BUFFER, gpu.order_texture);
      glActiveTexture(GL_TEXTURE0);
      glBindTexture(GL_TEXTURE_BUFFER, gpu.data_texture);
      ensure_quad_indices(count);
      glBindVertexArray(splat_vao_);
      glDrawElements(GL_TRIANGLES, static_cast<GLsizei>(count * 6), GL_UNSIGNED_INT, nullptr);
      stats_.segments_drawn += count;
    }
    glBindVertexArray(0);
    glActiveTexture(GL_TEXTURE1);
    glBindTexture(GL_TEXTURE_BUFFER, 0);
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_BUFFER, 0);
    glDepthMask(GL_TRUE);
    glDisable(GL_BLEND);
  }

  // Two triangles per splat over vertices 4k .. 4k+3 (corners (-1,-1), (1,-1), (-1,1), (1,1)),
  // shared by every strand set; indexed so each corner is shaded once.
  void ensure_quad_indices(std::size_t quads) {
    if (quads <= quad_index_quads_) return;
    std::vector<std::uint32_t> indices(quads * 6);
    for (std::size_t k = 0; k < quads; ++k) {
      const auto v = static_cast<std::uint32_t>(4 * k);
      const std::uint32_t quad[6] = {v, v + 1, v + 2, v + 2, v + 1, v + 3};
      std::copy(quad, quad + 6, &indices[6 * k]);
    }
    glBindVertexArray(splat_vao_);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, quad_ibo_);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, indices.size() * sizeof(std::uint32_t), indices.data(),
                 GL_STATIC_DRAW);
    glBindVertexArray(0);
    quad_index_quads_ = quads;
  }

  void draw_guides(const Node& node, const std::shared_ptr<const GuideSetData>& guides,
                   const Eigen::Matrix4f& model, const ViewCamera& camera,
                   const ViewSettings& settings) {
    // Guides draw in their own colours when they have them, otherwise in one bright colour that
    // stands out of the fibres they drive.
    auto curves = std::shared_ptr<const StrandSetData>(guides, &guides->curves);
    const bool per_guide =
        guides->guide_colors.rows() == static_cast<Eigen::Index>(curves->strand_count());
    if (per_guide && !strands_[node.id].buffers.key.matches(guides)) {
      auto colored = std::make_shared<StrandSetData>(*curves);
      colored->colors.resize(colored->positions.rows(), 3);
      for (std::size_t s = 0; s < colored->strand_count(); ++s)
        for (std::uint32_t i = colored->offsets[s]; i < colored->offsets[s + 1]; ++i)
          colored->colors.row(i) = guides->guide_colors.row(static_cast<Eigen::Index>(s));
      curves = colored;
    }
    ViewSettings guide_settings = settings;
    guide_settings.uniform_color = {1.0f, 0.78f, 0.15f};
    // Guides usually coincide with fibres: win depth ties against them.
    glDepthFunc(GL_LEQUAL);
    draw_strands(node.id, guides, curves, model, camera, guide_settings,
                 per_guide ? StrandColorMode::Stored : StrandColorMode::Uniform, 1.f,
                 StrandStyle::Lines);
    glDepthFunc(GL_LESS);
    // Root markers.
    for (std::size_t s = 0; s < curves->strand_count(); ++s) {
      const Eigen::Vector3f r = (model * curves->root(s).homogeneous()).head<3>();
      add_cross(r, 0.004f, {1.f, 0.9f, 0.3f, 1.f});
    }
    const int h = highlight_guide_;
    if (h >= 0 && h < static_cast<int>(curves->strand_count())) {
      const auto first = curves->offsets[static_cast<std::size_t>(h)];
      const auto last = curves->offsets[static_cast<std::size_t>(h) + 1];
      for (auto i = first; i < last; ++i) {
        const Eigen::Vector3f p =
            (model * curves->positions.row(i).transpose().homogeneous()).head<3>();
        if (i + 1 < last)
          add_line(p, (model * curves->positions.row(i + 1).transpose().homogeneous()).head<3>(),
                   {1.f, 1.f, 1.f, 1.f});
        const bool marked = static_cast<int>(i - first) == settings.highlight_point;
        add_cross(
            p, marked ? 0.004f : 0.0018f,
            marked ? Eigen::Vector4f(1.f, 0.2f, 0.2f, 1.f) : Eigen::Vector4f(1.f, 1.f, 1.f, 1.f));
      }
    }
  }

  // ---- overlays ----
  void add_line(const Eigen::Vector3f& a, const Eigen::Vector3f& b, const Eigen::Vector4f& c) {
    line_batch_.push_back({{a.x(), a.y(), a.z()}, {c.x(), c.y(), c.z(), c.w()}});
    line_batch_.push_back({{b.x(), b.y(), b.z()}, {c.x(), c.y(), c.z(), c.w()}});
  }
  void add_cross(const Eigen::Vector3f& p, float r, const Eigen::Vector4f& c) {
    for (int axis = 0; axis < 3; ++axis) {
      Eigen::Vector3f d = Eigen::Vector3f::Zero();
      d[axis] = r;
      add_line(p - d, p + d, c);
    }
  }

  void add_grid(const Bounds& bounds, const ViewSettings& settings) {
    const float ground = bounds.empty() ? 0.f : bounds.min.y();
    const Eigen::Vector3f c = bounds.empty() ? Eigen::Vector3f::Zero() : bounds.center();
    if (settings.show_grid) {
      constexpr int kHalf = 10;
      constexpr float kStep = 0.1f;
      const float cx = std::round(c.x() / kStep) * kStep, cz = std::round(c.z() / kStep) * kStep;
      for (int i = -kHalf; i <= kHalf; ++i) {
        const float alpha = (i % 5 == 0) ? 0.55f : 0.25f;
        const Eigen::Vector4f col(0.55f, 0.56f, 0.58f, alpha);
        add_line({cx + i * kStep, ground, cz - kHalf * kStep},
                 {cx + i * kStep, ground, cz + kHalf * kStep}, col);
        add_line({cx - kHalf * kStep, ground, cz + i * kStep},
                 {cx + kHalf * kStep, ground, cz + i * kStep}, col);
      }
    }
    if (settings.show_axes) {
      const Eigen::Vector3f o(0.f, ground + 1e-3f, 0.f);
      add_line(o, o + Eigen::Vector3f(0.15f, 0, 0), {0.90f, 0.25f, 0.25f, 1.f});
      add_line(o, o + Eigen::Vector3f(0, 0.15f, 0), {0.35f, 0.85f, 0.30f, 1.f});
      add_line(o, o + Eigen::Vector3f(0, 0, 0.15f), {0.30f, 0.50f, 0.95f, 1.f});
    }
  }

  void draw_rig(const Node& node, const CameraRigData& rig, const Eigen::Matrix4f& model,
                const Bounds& bounds, const Eigen::Matrix4f& view_proj) {
    const float depth = std::clamp(bounds.radius() * 0.25f, 0.03f, 0.5f);
    const Eigen::Vector4f normal = node.selected ? Eigen::Vector4f(1.f, 0.6f, 0.2f, 1.f)
                                                 : Eigen::Vector4f(0.95f, 0.80f, 0.30f, 1.f);
    for (std::size_t i = 0; i < rig.cameras.size(); ++i) {
      const Camera& cam = rig.cameras[i];
      const Eigen::Vector4f color = static_cast<int>(i) == highlight_camera_
                                        ? Eigen::Vector4f(0.25f, 0.95f, 1.f, 1.f)
                                        : normal;
      if (cam.fx <= 0 || cam.fy <= 0 || cam.width <= 0 || cam.height <= 0) continue;
      const Eigen::Matrix3f rt =
          cam.rotation.normalized().toRotationMatrix().transpose().cast<float>();
      const Eigen::Vector3f centre = cam.center().cast<float>();
      auto corner = [&](double u, double v) {
        const Eigen::Vector3f dir(static_cast<float>((u - cam.cx) / cam.fx),
                                  static_cast<float>((v - cam.cy) / cam.fy), 1.f);
        const Eigen::Vector3f w = centre + rt * (dir * depth);
        return Eigen::Vector3f((model * w.homogeneous()).head<3>());
      };
      const Eigen::Vector3f c = (model * centre.homogeneous()).head<3>();
      const Eigen::Vector3f k[4] = {corner(0, 0), corner(cam.width, 0),
                                    corner(cam.width, cam.height), corner(0, cam.height)};
      for (int j = 0; j < 4; ++j) {
        add_line(c, k[j], color);
        add_line(k[j], k[(j + 1) % 4], color);
      }
      // "Up" tick on the top edge so image orientation is visible.
      add_line(0.5f * (k[0] + k[1]), 0.5f * (k[0] + k[1]) + 0.15f * (k[0] - k[3]), color);
      if (!cam.image_path.empty()) draw_thumbnail(cam.image_path, k, view_proj);
    }
  }

  void draw_thumbnail(const std::string& path, const Eigen::Vector3f k[4],
                      const Eigen::Matrix4f& view_proj) {
    auto it = thumbnails_.find(path);
    if (it == thumbnails_.end()) {
      GpuTexture tex;
      try {
        // Any photo format the capture reads (JPEG, TIFF, 16-bit PNG), as 8-bit RGB.
        const RgbImage photo = read_rgb_image(path);
        Image8 image{photo.width, photo.height, 3, std::vector<std::uint8_t>(photo.pixels.size())};
        for (std::size_t i = 0; i < photo.pixels.size(); ++i)
          image.pixels[i] =
              static_cast<std::uint8_t>(std::clamp(photo.pixels[i], 0.f, 255.f) + 0.5f);
        tex = upload_thumbnail(image);
      } catch (const std::exception&) {
        // A missing or unreadable image leaves the frustum without a thumbnail; the capture view
        // reports file problems.
      }
      it = thumbnails_.emplace(path, tex).first;
    }
    if (!it->second.id) return;
    const float quad[] = {k[0].x(), k[0].y(), k[0].z(), 0.f,      0.f,      k[1].x(), k[1].y(),
                          k[1].z(), 1.f,      0.f,      k[3].x(), k[3].y(), k[3].z(), 0.f,
                          1.f,      k[2].x(), k[2].y(), k[2].z(), 1.f,      1.f};
    textured_.use();
    set_matrix(textured_, "u_view_proj", view_proj);
    glUniform1i(textured_.uniform("u_texture"), 0);
    glUniform1f(textured_.uniform("u_opacity"), 1.f);
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_2D, it->second.id);
    glBindVertexArray(quad_vao_);
    glBindBuffer(GL_ARRAY_BUFFER, quad_vbo_);
    glBufferData(GL_ARRAY_BUFFER, sizeof(quad), quad, GL_STREAM_DRAW);
    glDrawArrays(GL_TRIANGLE_STRIP, 0, 4);
    glBindVertexArray(0);
  }

  GpuTexture upload_thumbnail(const Image8& image) {
    // Downsample to at most 256 px wide so a rig of many photos stays light on memory.
    const int step = std::max(1, (image.width + 255) / 256);
    GpuTexture tex;
    tex.width = image.width / step;
    tex.height = image.height / step;
    if (tex.width <= 0 || tex.height <= 0) return {};
    std::vector<std::uint8_t> rgba(static_cast<std::size_t>(tex.width) * tex.height * 4);
    for (int y = 0; y < tex.height; ++y)
      for (int x = 0; x < tex.width; ++x) {
        const std::uint8_t* src =
            &image.pixels[(static_cast<std::size_t>(y * step) * image.width + x * step) *
                          image.channels];
        std::uint8_t* dst = &rgba[(static_cast<std::size_t>(y) * tex.width + x) * 4];
        for (int c = 0; c < 3; ++c) dst[c] = src[image.channels >= 3 ? c : 0];
        dst[3] = 255;
      }
    glGenTextures(1, &tex.id);
    glBindTexture(GL_TEXTURE_2D, tex.id);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, tex.width, tex.height, 0, GL_RGBA, GL_UNSIGNED_BYTE,
                 rgba.data());
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    return tex;
  }

  void flush_lines(const Eigen::Matrix4f& view_proj) {
    if (line_batch_.empty()) return;
    glEnable(GL_BLEND);
    glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
    lines_.use();
    set_matrix(lines_, "u_view_proj", view_proj);
    glBindVertexArray(line_vao_);
    glBindBuffer(GL_ARRAY_BUFFER, line_vbo_);
    glBufferData(GL_ARRAY_BUFFER, line_batch_.size() * sizeof(LineVertex), line_batch_.data(),
                 GL_STREAM_DRAW);
    glDrawArrays(GL_LINES, 0, static_cast<GLsizei>(line_batch_.size()));
    glBindVertexArray(0);
    glDisable(GL_BLEND);
  }

  // The radius is a uniform, so the uploaded Gaussians are built with a placeholder one.
  static constexpr float kUnitRadius = 1.f;

  gl::Program mesh_, strand_lines_, strand_ribbons_, lines_, textured_, gaussians_;
  GLuint fbo_ = 0, color_ = 0, depth_ = 0;
  int width_ = 0, height_ = 0;
  GLuint line_vao_ = 0, line_vbo_ = 0, quad_vao_ = 0, quad_vbo_ = 0;
  GLuint splat_vao_ = 0, quad_ibo_ = 0;
  std::size_t quad_index_quads_ = 0;
  std::vector<LineVertex> line_batch_;
  std::unordered_map<NodeId, GpuBuffers> meshes_;
  std::unordered_map<NodeId, GpuStrands> strands_;
  std::unordered_map<NodeId, GpuGaussians> splats_;
  std::vector<PendingSplats> pending_splats_;
  std::unordered_map<std::string, GpuTexture> thumbnails_;
  struct SlotTexture {
    GpuTexture texture;
    std::uint64_t version = 0;
  };
  std::unordered_map<std::string, SlotTexture> images_;
  int highlight_camera_ = -1, highlight_guide_ = -1;
  FrameStats stats_;
};

}  // namespace

std::unique_ptr<RenderEngine> create_gl_engine(const std::filesystem::path& shader_dir) {
  return std::make_unique<GlEngine>(shader_dir);
}

}  // namespace ss
