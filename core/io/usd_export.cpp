#include "core/io/usd_export.hpp"

#include "core/io/atomic_file.hpp"
#include "core/io/file_error.hpp"
#include "core/io/usd_prims.hpp"
#include "core/io/usda_text.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <optional>
#include <stdexcept>

namespace fs = std::filesystem;

namespace ss {

namespace {

using usd::CurvesPrim;
using usd::FileSpace;

using usda::Writer;

constexpr const char* kRootPrim = "Scene";

// One exported scene node: its prim name, the name the studio shows and its world transform in
// file coordinates (FileSpace::conjugate); the payload is the node's shared snapshot.
struct PrimRecord {
  std::string name, studio_name;
  Eigen::Matrix4d transform;
  Payload payload;
};

// What a layer holds, decided before the first byte is written.
struct LayerPlan {
  ExportPreset preset;
  std::vector<PrimRecord> still;  // at rest under the root
  std::vector<PrimRecord> rigid;  // under the head motion Xform
  // Animation, when `frames` > 0.
  std::size_t frames = 0;
  double frames_per_second = 30;
  std::optional<CurvesPrim> strand_frames;
  std::shared_ptr<const StrandSetData> strand_layout;  // keeps strand_frames->layout alive
  std::string head_prim, head_name;                    // empty: no rigid node
  ExportSummary summary;
};

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

void check_extension(const fs::path& path) {
  if (lower(path.extension().string()) != ".usda")
    throw FileError(path, "USD export needs a .usda file name");
}

bool offsets_valid(const std::vector<std::uint32_t>& offsets) {
  if (offsets.empty() || offsets.front() != 0) return false;
  return std::is_sorted(offsets.begin(), offsets.end());
}

// The curves prim of a set, or nullopt (with a note) when no curve has two points.
std::optional<CurvesPrim> curves_prim(const StrandSetData& set, const std::string& studio_name,
                                      bool guide, ExportSummary& summary) {
  CurvesPrim c;
  c.studio_name = studio_name;
  c.layout = &set;
  c.guide = guide;
  c.curves = usd::select_curves(set.offsets);
  if (c.curves.skipped > 0 && !c.curves.strands.empty())
    summary.notes.push_back(
        studio_name + ": " + std::to_string(c.curves.skipped) +
        " strands with fewer than 2 points left out (USD linear curves need 2)");
  if (c.curves.strands.empty()) {
    summary.notes.push_back(studio_name + ": no strand with 2 or more points; not written");
    return std::nullopt;
  }
  return c;
}

// Whether a node's payload makes a prim under `options`; notes why an enabled one does not.
bool writable(const Node& node, const SceneExportOptions& options, ExportSummary& summary) {
  auto invalid = [&](const std::string& problem) {
    summary.notes.push_back(node.name + ": not written: " + problem);
    return false;
  };
  if (auto mesh = node.as<MeshData>())
    return options.meshes && (mesh->mesh.n_faces() > 0 || invalid("the mesh has no faces"));
  if (auto rig = node.as<CameraRigData>())
    return options.cameras && (usd::usable_cameras(*rig) > 0 || invalid("no usable camera"));
  const StrandSetData* set = nullptr;
  if (auto strands = node.as<StrandSetData>(); strands && options.strands) set = strands.get();
  if (auto guides = node.as<GuideSetData>(); guides && options.guides) set = &guides->curves;
  if (!set) return false;
  if (const std::string problem = set->validate(); !problem.empty()) return invalid(problem);
  ExportSummary probe;
  if (!curves_prim(*set, node.name, false, probe))
    return invalid("no strand with 2 or more points");
  return true;
}

LayerPlan plan_layer(const Scene& scene, const SceneExportOptions& options,
                     const AnimationFileLayout* animation) {
  LayerPlan plan;
  plan.preset = options.preset;
  const FileSpace space(options.preset);
  usda::PrimNames names;
  const bool replaced = animation && animation->strands;
  for (NodeId id : exported_nodes(scene, options)) {
    const Node& node = *scene.find(id);
    if (replaced && id == animation->replaces) continue;
    if (!writable(node, options, plan.summary)) continue;
    PrimRecord r{names.unique(node.name), node.name,
                 space.conjugate(scene.world_matrix(id).cast<double>()), node.payload};
    const bool rigid =
        animation && std::find(animation->rigid_nodes.begin(), animation->rigid_nodes.end(), id) !=
                         animation->rigid_nodes.end();
    (rigid ? plan.rigid : plan.still).push_back(std::move(r));
  }
  if (!animation) return plan;
  plan.frames = animation->frames;
  plan.frames_per_second = animation->frames_per_second;
  if (animation->strands) {
    const Node* replaced_node = scene.find(animation->replaces);
    const bool guide = replaced_node && replaced_node->kind == NodeKind::GuideSet;
    plan.strand_layout = animation->strands;
    plan.strand_frames =
        curves_prim(*animation->strands, animation->strands_name, guide, plan.summary);
    if (plan.strand_frames) plan.strand_frames->name = names.unique(animation->strands_name);
  }
  if (!plan.rigid.empty()) {
    plan.head_name = "Head motion";
    plan.head_prim = names.unique(plan.head_name);
  }
  return plan;
}

bool plan_is_empty(const LayerPlan& plan) {
  return plan.still.empty() && plan.rigid.empty() && !plan.strand_frames;
}

// Writes a layer: begin() the header, the prims at rest and the start of the strand frames;
// frame() one time sample per call; end() the rest.
class LayerWriter {
 public:
  LayerWriter(std::ostream& out, LayerPlan plan)
      : w_(out), plan_(std::move(plan)), space_(plan_.preset) {}

  void begin() {
    write_header();
    w_.open(std::string("def Xform ") + usda::quoted(kRootPrim));
    for (const PrimRecord& r : plan_.still) write_record(r);
    if (plan_.strand_frames) begin_strand_frames();
  }

  void frame(const anim::RigidPose& pose, const StrandSetData& strands) {
    Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
    m.topLeftCorner<3, 3>() = pose.rotation.normalized().toRotationMatrix().cast<double>();
    m.topRightCorner<3, 1>() = pose.translation.cast<double>();
    head_.push_back(space_.conjugate(m));
    if (plan_.strand_frames) write_strand_frame(strands);
    ++written_;
  }

  std::size_t frames_written() const { return written_; }

  ExportSummary end() {
    if (plan_.strand_frames) end_strand_frames();
    if (!plan_.head_prim.empty()) write_head_motion();
    w_.close();
    w_.flush();
    plan_.summary.animated_frames = plan_.frames;
    return plan_.summary;
  }

 private:
  void write_header() {
    w_.line("#usda 1.0");
    w_.line("(");
    w_.indent();
    w_.line("customLayerData = {");
    w_.indent();
    w_.line("string generator = \"Strand Studio\"");
    w_.line("string preset = " + usda::quoted(plan_.preset.name));
    w_.line("string presetDescription = " + usda::quoted(plan_.preset.description));
    w_.outdent();
    w_.line("}");
    w_.line(std::string("defaultPrim = ") + usda::quoted(kRootPrim));
    w_.line("doc = " + usda::quoted("Strand Studio scene for " + plan_.preset.description));
    if (plan_.frames > 0) write_time_metadata();
    w_.start();
    w_.text("metersPerUnit = ");
    w_.number(plan_.preset.metres_per_unit);
    w_.end();
    w_.line(plan_.preset.up == 'z' ? "upAxis = \"Z\"" : "upAxis = \"Y\"");
    w_.outdent();
    w_.line(")");
    w_.line("");
  }

  // Frame f at time code f.
  void write_time_metadata() {
    w_.line("startTimeCode = 0");
    w_.start();
    w_.text("endTimeCode = ");
    w_.number(static_cast<std::int64_t>(plan_.frames - 1));
    w_.end();
    for (const char* key : {"timeCodesPerSecond = ", "framesPerSecond = "}) {
      w_.start();
      w_.text(key);
      w_.number(plan_.frames_per_second);
      w_.end();
    }
  }

  void write_record(const PrimRecord& r) {
    if (auto mesh = std::get_if<std::shared_ptr<const MeshData>>(&r.payload))
      usd::write_mesh(w_, r.name, r.studio_name, r.transform, **mesh, space_, plan_.summary);
    else if (auto rig = std::get_if<std::shared_ptr<const CameraRigData>>(&r.payload))
      usd::write_camera_rig(w_, r.name, r.studio_name, r.transform, **rig, space_, plan_.summary);
    else if (auto strands = std::get_if<std::shared_ptr<const StrandSetData>>(&r.payload))
      write_still_curves(r, **strands, false, nullptr);
    else if (auto guides = std::get_if<std::shared_ptr<const GuideSetData>>(&r.payload))
      write_still_curves(r, (*guides)->curves, true, &(*guides)->guide_colors);
  }

  void write_still_curves(const PrimRecord& r, const StrandSetData& set, bool guide,
                          const PointMatrix* guide_colors) {
    std::optional<CurvesPrim> c = curves_prim(set, r.studio_name, guide, plan_.summary);
    if (!c) return;
    c->name = r.name;
    c->transform = r.transform;
    if (guide_colors && guide_colors->rows() == static_cast<Eigen::Index>(set.strand_count()))
      c->curve_colors = guide_colors;
    usd::open_curves(w_, *c, space_);
    usd::Extent extent;
    w_.start();
    w_.text("point3f[] points = ");
    usd::write_points_value(w_, set.offsets, set.positions, c->curves, space_, extent);
    w_.end();
    w_.start();
    w_.text("float3[] extent = ");
    usd::write_extent_value(w_, extent, usd::max_half_width(*c, space_));
    w_.end();
    w_.close();
    count_curves(*c);
  }

  void count_curves(const CurvesPrim& c) {
    ++plan_.summary.strand_sets;
    plan_.summary.segments += c.curves.points - c.curves.strands.size();
  }

  void begin_strand_frames() {
    usd::open_curves(w_, *plan_.strand_frames, space_);
    w_.line("point3f[] points.timeSamples = {");
    w_.indent();
    count_curves(*plan_.strand_frames);
  }

  void write_strand_frame(const StrandSetData& strands) {
    usd::Extent extent;
    w_.start();
    w_.number(static_cast<std::int64_t>(written_));
    w_.text(": ");
    usd::write_points_value(w_, strands.offsets, strands.positions, plan_.strand_frames->curves,
                            space_, extent);
    w_.text(",");
    w_.end();
    extents_.push_back(extent);
  }

  void end_strand_frames() {
    w_.outdent();
    w_.line("}");
    const float pad = usd::max_half_width(*plan_.strand_frames, space_);
    w_.line("float3[] extent.timeSamples = {");
    w_.indent();
    for (std::size_t f = 0; f < extents_.size(); ++f) {
      w_.start();
      w_.number(static_cast<std::int64_t>(f));
      w_.text(": ");
      usd::write_extent_value(w_, extents_[f], pad);
      w_.text(",");
      w_.end();
    }
    w_.outdent();
    w_.line("}");
    w_.close();
  }

  // The rigid nodes keep their rest transforms under one Xform that carries the head pose.
  void write_head_motion() {
    usd::open_prim(w_, "Xform", plan_.head_prim, plan_.head_name);
    w_.line("matrix4d xformOp:transform.timeSamples = {");
    w_.indent();
    for (std::size_t f = 0; f < head_.size(); ++f) {
      w_.start();
      w_.number(static_cast<std::int64_t>(f));
      w_.text(": ");
      w_.matrix(head_[f]);
      w_.text(",");
      w_.end();
    }
    w_.outdent();
    w_.line("}");
    w_.line("uniform token[] xformOpOrder = [\"xformOp:transform\"]");
    for (const PrimRecord& r : plan_.rigid) write_record(r);
    w_.close();
  }

  Writer w_;
  LayerPlan plan_;
  FileSpace space_;
  std::vector<Eigen::Matrix4d> head_;  // per frame, file coordinates
  std::vector<usd::Extent> extents_;   // of the strand frames
  std::size_t written_ = 0;
};

void check_layout(const AnimationFileLayout& layout) {
  if (layout.frames == 0) throw std::invalid_argument("USD animation: no frames");
  if (!std::isfinite(layout.frames_per_second) || layout.frames_per_second <= 0)
    throw std::invalid_argument("USD animation: the frame rate must be positive");
  if (!layout.strands) return;
  const StrandSetData& s = *layout.strands;
  const std::size_t points = s.offsets.empty() ? 0 : s.offsets.back();
  if (!offsets_valid(s.offsets) ||
      (s.colors.rows() != 0 && static_cast<std::size_t>(s.colors.rows()) != points) ||
      (s.thickness.size() != 0 && static_cast<std::size_t>(s.thickness.size()) != points))
    throw std::invalid_argument("USD animation: the strand layout's arrays disagree");
}

void check_frame(const AnimationFileLayout& layout, std::size_t written,
                 const anim::RigidPose& pose, const StrandSetData& strands) {
  const std::string frame = "USD animation: frame " + std::to_string(written);
  if (written >= layout.frames)
    throw std::invalid_argument(frame + " is beyond the " + std::to_string(layout.frames) +
                                " frames of the layout");
  if (!pose.rotation.coeffs().allFinite() || !pose.translation.allFinite() ||
      !(pose.rotation.norm() > 0))
    throw std::invalid_argument(frame + " has a non-finite pose");
  if (!layout.strands) return;
  if (strands.offsets != layout.strands->offsets ||
      static_cast<std::size_t>(strands.positions.rows()) != layout.strands->offsets.back() ||
      !strands.positions.allFinite())
    throw std::invalid_argument(frame + " has another strand layout or non-finite points");
}

void check_animation(const BakedAnimation& a) {
  const std::size_t frames = a.rotations.size();
  if (frames == 0) throw std::invalid_argument("USD animation: no frames");
  if (a.translations.size() != frames)
    throw std::invalid_argument("USD animation: rotations and translations differ in length");
  if (!a.strand_frames.empty() && a.strand_frames.size() != frames)
    throw std::invalid_argument("USD animation: strand frames and poses differ in length");
  for (std::size_t f = 0; f < frames; ++f)
    if (!a.rotations[f].coeffs().allFinite() || !a.translations[f].allFinite())
      throw std::invalid_argument("USD animation: frame " + std::to_string(f) +
                                  " has a non-finite pose");
  for (std::size_t f = 0; f < a.strand_frames.size(); ++f) {
    const auto& s = a.strand_frames[f];
    if (!s || s->offsets != a.strand_frames[0]->offsets || !s->validate().empty())
      throw std::invalid_argument("USD animation: strand frame " + std::to_string(f) +
                                  " is missing, has another layout or non-finite points");
  }
}

LayerPlan checked_plan(const fs::path& path, const Scene& scene, const SceneExportOptions& options,
                       const AnimationFileLayout* layout) {
  check_extension(path);
  if (layout) check_layout(*layout);
  LayerPlan plan = plan_layer(scene, options, layout);
  if (plan_is_empty(plan))
    throw FileError(path, "nothing to export: no visible mesh, strands or camera");
  return plan;
}

class UsdaAnimationFile final : public AnimationFileWriter {
 public:
  UsdaAnimationFile(const fs::path& path, const AnimationFileLayout& layout, LayerPlan plan)
      : path_(path), layout_(layout), file_(path), layer_(file_.stream(), std::move(plan)) {
    layer_.begin();
  }

  void write_frame(const anim::RigidPose& pose, const StrandSetData& strands) override {
    if (finished_) throw std::logic_error("USD animation: write_frame after finish");
    check_frame(layout_, layer_.frames_written(), pose, strands);
    layer_.frame(pose, strands);
    if (!file_.stream()) throw FileError(path_, "writing frame failed");
  }

  ExportSummary finish() override {
    if (finished_) return summary_;
    if (layer_.frames_written() != layout_.frames)
      throw std::invalid_argument("USD animation: " + std::to_string(layer_.frames_written()) +
                                  " of " + std::to_string(layout_.frames) + " frames written");
    summary_ = layer_.end();
    file_.commit();
    finished_ = true;
    return summary_;
  }

 private:
  fs::path path_;
  AnimationFileLayout layout_;
  AtomicFile file_;
  LayerWriter layer_;  // writes into file_'s stream
  ExportSummary summary_;
  bool finished_ = false;
};

}  // namespace

ExportSummary write_usda(const fs::path& path, const Scene& scene,
                         const SceneExportOptions& options, const BakedAnimation* animation) {
  if (!animation) {
    LayerPlan plan = checked_plan(path, scene, options, nullptr);
    AtomicFile file(path);
    LayerWriter layer(file.stream(), std::move(plan));
    layer.begin();
    const ExportSummary summary = layer.end();
    file.commit();
    return summary;
  }
  // An animation goes through the streaming writer, so both give the same layer.
  check_animation(*animation);
  const AnimationFileLayout layout = animation_layout(*animation);
  UsdaAnimationFile file(path, layout, checked_plan(path, scene, options, &layout));
  for (std::size_t f = 0; f < layout.frames; ++f) {
    anim::RigidPose pose;
    pose.rotation = animation->rotations[f];
    pose.translation = animation->translations[f];
    file.write_frame(pose, layout.strands ? *animation->strand_frames[f] : StrandSetData{});
  }
  return file.finish();
}

std::unique_ptr<AnimationFileWriter> open_usda_animation(const fs::path& path, const Scene& scene,
                                                         const SceneExportOptions& options,
                                                         const AnimationFileLayout& layout) {
  LayerPlan plan = checked_plan(path, scene, options, &layout);
  return std::make_unique<UsdaAnimationFile>(path, layout, std::move(plan));
}

}  // namespace ss
