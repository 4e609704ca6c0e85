#include "core/synthetic/synth_capture.hpp"

#include "core/io/atomic_file.hpp"
#include "core/io/colmap_model.hpp"
#include "core/io/file_error.hpp"
#include "core/io/hair_file.hpp"
#include "core/io/mesh_file.hpp"
#include "core/io/png_image.hpp"
#include "core/synthetic/head_mesh.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <stdexcept>
#include <string>
#include <system_error>

namespace ss::synthetic {

namespace fs = std::filesystem;

namespace {

[[noreturn]] void fail(const std::string& what) {
  throw std::invalid_argument(what);
}

void check_size(const char* who, int width, int height) {
  if (width < 1 || height < 1 || width > kMaxPngSide || height > kMaxPngSide)
    fail(std::string(who) + ": image size " + std::to_string(width) + " x " +
         std::to_string(height) + " outside [1, " + std::to_string(kMaxPngSide) + "]");
}

void make_folder(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir, ec))
    throw FileError(dir, "cannot create the folder" + (ec ? ": " + ec.message() : std::string()));
}

// Reports progress one call at a time.
class Reporter {
 public:
  explicit Reporter(const SynthCaptureOptions& o) : o_(o) {}
  void operator()(double fraction, const std::string& status) {
    std::lock_guard<std::mutex> lock(mutex_);
    report(fraction, status);
  }
  // Counts a finished view and reports it; the fractions reported never decrease.
  int view_done(double from, int total) {
    std::lock_guard<std::mutex> lock(mutex_);
    const int n = ++views_;
    report(from + (1 - from) * n / total,
           "view " + std::to_string(n) + " of " + std::to_string(total));
    return n;
  }
  bool cancelled() const { return o_.progress && o_.progress->cancelled(); }

 private:
  void report(double fraction, const std::string& status) {
    if (o_.progress) {
      o_.progress->set_fraction(fraction);
      o_.progress->set_status(status);
    }
    if (o_.on_progress) o_.on_progress(fraction, status);
  }

  const SynthCaptureOptions& o_;
  std::mutex mutex_;
  int views_ = 0;
};

// write_synthetic_capture's option checks, and the folder made ready: a stale capture.json
// removed, since it marks a finished capture and must not vouch for a folder this call leaves
// unfinished.
void check_capture_options(const SynthCaptureOptions& o) {
  const char* who = "write_synthetic_capture";
  if (o.out.empty()) fail(std::string(who) + ": no output folder given");
  if (o.views < 1 || o.views > 10000)
    fail(std::string(who) + ": views " + std::to_string(o.views) + " outside [1, 10000]");
  check_size(who, o.width, o.height);
  if (o.strands > 10'000'000) fail(std::string(who) + ": more than 10,000,000 strands");
  if (o.units != "m" && o.units != "cm" && o.units != "mm")
    fail(std::string(who) + ": units must be m, cm or mm");
  if (o.up != 'y' && o.up != 'z') fail(std::string(who) + ": up must be y or z");
  std::error_code ec;
  if (fs::exists(o.out, ec) && !fs::is_directory(o.out, ec))
    throw FileError(o.out, "exists and is not a folder");
  if (fs::exists(o.out / "capture.json", ec) && !fs::remove(o.out / "capture.json", ec))
    throw FileError(o.out / "capture.json",
                    "cannot remove the previous capture's metadata: " + ec.message());
}

// The demo scene's head and hair (as build_demo_scene makes them), from the options' seed,
// style and strand count.
struct CaptureSubject {
  MeshData head;
  StrandSetData hair;
};
CaptureSubject make_subject(const SynthCaptureOptions& o) {
  HeadParams head_params;
  head_params.seed = o.seed;
  CaptureSubject subject;
  subject.head = make_head_bust(head_params);
  HairParams hair_params_ = hair_params(o.style);
  hair_params_.seed = o.seed;
  hair_params_.head = head_params;
  if (o.strands > 0) hair_params_.strands = o.strands;
  subject.hair = grow_hairstyle(subject.head, hair_params_);
  return subject;
}

// The sphere the cameras frame: about the centre of the box of the head (without neck and
// bust) and the hair, through their farthest point.
void framing_sphere(const CaptureSubject& subject, Eigen::Vector3d* target, double* radius) {
  const MeshData& head = subject.head;
  const StrandSetData& hair = subject.hair;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = -lo;
  const auto grow = [&](const Eigen::Vector3d& p) { lo = lo.cwiseMin(p), hi = hi.cwiseMax(p); };
  for (std::size_t v = 0; v < head.mesh.n_vertices(); ++v) {
    const auto label = static_cast<RegionLabel>(head.labels[v]);
    if (label != RegionLabel::Scalp && label != RegionLabel::Face) continue;
    const auto& p = head.mesh.point(TriMesh::VertexHandle(static_cast<int>(v)));
    grow(Eigen::Vector3d(p[0], p[1], p[2]));
  }
  for (Eigen::Index i = 0; i < hair.positions.rows(); ++i)
    grow(hair.positions.row(i).transpose().cast<double>());
  *target = 0.5 * (lo + hi);
  double r = 0;
  for (std::size_t v = 0; v < head.mesh.n_vertices(); ++v) {
    const auto label = static_cast<RegionLabel>(head.labels[v]);
    if (label != RegionLabel::Scalp && label != RegionLabel::Face) continue;
    const auto& p = head.mesh.point(TriMesh::VertexHandle(static_cast<int>(v)));
    r = std::max(r, (Eigen::Vector3d(p[0], p[1], p[2]) - *target).norm());
  }
  for (Eigen::Index i = 0; i < hair.positions.rows(); ++i)
    r = std::max(r, (hair.positions.row(i).transpose().cast<double>() - *target).norm());
  *radius = r;
}

// From the studio's frame (metres, y up) to the folder's: file units per metre and, for z up,
// (x, y, z) -> (x, -z, y), the inverse of what reading applies.
struct FolderFrame {
  double per_metre = 1;
  bool z_up = false;

  explicit FolderFrame(const SynthCaptureOptions& o)
      : per_metre(o.units == "mm"   ? 1000
                  : o.units == "cm" ? 100
                                    : 1),
        z_up(o.up == 'z') {}
  Eigen::Matrix3d axes() const {
    Eigen::Matrix3d m = Eigen::Matrix3d::Identity();
    if (z_up) m << 1, 0, 0, 0, 0, -1, 0, 1, 0;
    return m;
  }
  Eigen::Vector3f point(const Eigen::Vector3f& p) const {
    return (per_metre * (axes() * p.cast<double>())).cast<float>();
  }
  // x_cam = R p + t = R M^-1 (q / s) + t, and scaling camera coordinates leaves the pixels.
  CameraRigData rig(CameraRigData rig) const {
    for (Camera& c : rig.cameras) {
      c.rotation = Eigen::Quaterniond(c.rotation.toRotationMatrix() * axes().transpose());
      c.translation *= per_metre;
    }
    return rig;
  }
  MeshData mesh(MeshData m) const {
    for (const auto v : m.mesh.vertices()) {
      const auto& p = m.mesh.point(v);
      const Eigen::Vector3f q = point(Eigen::Vector3f(p[0], p[1], p[2]));
      m.mesh.set_point(v, {q.x(), q.y(), q.z()});
    }
    m.update_normals();
    return m;
  }
  StrandSetData strands(StrandSetData s) const {
    for (Eigen::Index i = 0; i < s.positions.rows(); ++i)
      s.positions.row(i) = point(s.positions.row(i).transpose()).transpose();
    if (s.root_normals.rows() > 0)
      s.root_normals = (s.root_normals.cast<double>() * axes().transpose()).cast<float>();
    if (s.thickness.size() > 0) s.thickness *= static_cast<float>(per_metre);
    return s;
  }
};

// The capture's folders (docs/capture-folder.md).
struct CaptureFolders {
  fs::path images, hair_masks, body_masks, model;
};

// What render_views did: the views written, and whether it stopped for a cancel.
struct RenderedViews {
  int written = 0;
  bool stopped = false;
};

// Renders every view into its photo and masks, in parallel, until done or cancelled.
RenderedViews render_views(const SynthCaptureOptions& o, const CameraRigData& rig,
                           const CaptureSubject& subject, const CaptureFolders& dirs,
                           Reporter& report) {
  CaptureRenderOptions render = o.render;
  render.seed = o.seed;
  std::atomic<bool> stopped{false};
  std::atomic<int> written{0};
  tbb::parallel_for(tbb::blocked_range<int>(0, o.views, 1), [&](const auto& range) {
    for (int v = range.begin(); v != range.end(); ++v) {
      if (stopped.load() || report.cancelled()) {
        stopped = true;
        return;
      }
      const Camera& cam = rig.cameras[static_cast<std::size_t>(v)];
      // Isolated, so a thread waiting for this view's tiles does not pick up another whole view
      // and hold two sets of buffers.
      CaptureImage image;
      tbb::this_task_arena::isolate(
          [&] { image = render_capture(cam, &subject.head, subject.hair, render); });
      if (o.person_masks)
        for (std::size_t p = 0; p < image.body_mask.size(); ++p)
          image.body_mask[p] = std::max(image.body_mask[p], image.hair_mask[p]);
      write_png(dirs.images / cam.name, Image8{image.width, image.height, 3, std::move(image.rgb)});
      write_png(dirs.hair_masks / cam.name,
                Image8{image.width, image.height, 1, std::move(image.hair_mask)});
      write_png(dirs.body_masks / cam.name,
                Image8{image.width, image.height, 1, std::move(image.body_mask)});
      written.fetch_add(1);
      report.view_done(0.05, o.views);
    }
  });
  return {written.load(), stopped.load()};
}

// capture.json: what the capture is, written last and atomically, as the mark of a finished
// capture.
void write_capture_metadata(const SynthCaptureOptions& o, const SynthCaptureResult& result) {
  const nlohmann::json meta = {{"format", "strand-studio-capture"},
                               {"version", 1},
                               {"units", o.units},
                               {"up", std::string(1, o.up)},
                               {"body_masks", o.person_masks ? "person" : "head and body"},
                               {"source", "synth-capture"},
                               {"style", hair_preset_name(o.style)},
                               {"seed", o.seed},
                               {"views", o.views},
                               {"size", {o.width, o.height}},
                               {"strands", result.strands},
                               {"fov_deg", std::round(o.fov * 180 / M_PI * 1e9) / 1e9}};
  write_file_atomic(o.out / "capture.json", meta.dump(2) + "\n");
}

}  // namespace

CameraRigData make_capture_cameras(int views, int width, int height, const Eigen::Vector3d& target,
                                   double radius, double fov, double fill, double lowest) {
  const char* who = "make_capture_cameras";
  if (views < 1 || views > 10000)
    fail(std::string(who) + ": views " + std::to_string(views) + " outside [1, 10000]");
  check_size(who, width, height);
  if (!target.allFinite()) fail(std::string(who) + ": target must be finite");
  if (!(std::isfinite(radius) && radius > 0)) fail(std::string(who) + ": radius must be > 0");
  if (!(std::isfinite(fov) && fov > 0 && fov < M_PI))
    fail(std::string(who) + ": fov must be in (0, pi) radians");
  if (!(std::isfinite(fill) && fill > 0 && fill <= 1))
    fail(std::string(who) + ": fill must be in (0, 1]");
  if (!(std::isfinite(lowest) && lowest >= -1 && lowest < 1))
    fail(std::string(who) + ": lowest must be in [-1, 1)");

  const double half_side = 0.5 * std::min(width, height);
  const double f = half_side / std::tan(0.5 * fov);
  // A sphere at angular radius a projects to a disc of radius f tan(a) about the image centre.
  const double angle = std::atan(fill * std::tan(0.5 * fov));
  const double distance = radius / std::sin(angle);
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  const int digits = std::max(3, static_cast<int>(std::to_string(views - 1).size()));

  CameraRigData rig;
  rig.cameras.reserve(static_cast<std::size_t>(views));
  for (int i = 0; i < views; ++i) {
    const double y = 1.0 - (1.0 - lowest) * (i + 0.5) / views;
    const double ring = std::sqrt(std::max(0.0, 1.0 - y * y));
    const double phi = golden * i;
    const Eigen::Vector3d dir(ring * std::sin(phi), y, ring * std::cos(phi));
    const Eigen::Vector3d centre = target + distance * dir;
    // Camera axes in world coordinates: z forward, x right, y down in the image.
    const Eigen::Vector3d z = -dir;
    const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitY()).normalized();
    const Eigen::Vector3d yy = z.cross(x);
    Eigen::Matrix3d r;
    r.row(0) = x.transpose();
    r.row(1) = yy.transpose();
    r.row(2) = z.transpose();

    Camera cam;
    std::string number = std::to_string(i);
    number.insert(
        0, static_cast<std::size_t>(digits) - std::min<std::size_t>(digits, number.size()), '0');
    cam.name = "view_" + number + ".png";
    cam.model = CameraModel::Pinhole;
    cam.width = width;
    cam.height = height;
    cam.fx = cam.fy = f;
    cam.cx = 0.5 * width;
    cam.cy = 0.5 * height;
    cam.rotation = Eigen::Quaterniond(r).normalized();
    cam.translation = -(r * centre);
    rig.cameras.push_back(std::move(cam));
  }
  return rig;
}

SynthCaptureResult write_synthetic_capture(const SynthCaptureOptions& o) {
  const auto start = std::chrono::steady_clock::now();
  check_capture_options(o);
  Reporter report(o);
  SynthCaptureResult result;
  report(0.0, "building the head and hairstyle");
  const CaptureSubject subject = make_subject(o);
  result.strands = subject.hair.strand_count();
  result.points = subject.hair.point_count();

  Eigen::Vector3d target = Eigen::Vector3d::Zero();
  double radius = 0;
  framing_sphere(subject, &target, &radius);
  CameraRigData rig =
      make_capture_cameras(o.views, o.width, o.height, target, radius, o.fov, o.fill, o.lowest);
  const CaptureFolders dirs{o.out / "images", o.out / "masks" / "hair", o.out / "masks" / "body",
                            o.out / "sparse" / "0"};
  for (const fs::path& dir : {dirs.images, dirs.hair_masks, dirs.body_masks, dirs.model})
    make_folder(dir);

  report(0.04, "writing cameras, strands and mesh");
  const FolderFrame frame(o);
  write_colmap_text(frame.rig(rig), dirs.model);
  char info[88];
  std::snprintf(info, sizeof info, "strand-studio synth-capture %s seed %llu; %s, %c up",
                hair_preset_name(o.style), static_cast<unsigned long long>(o.seed),
                o.units == "m" ? "metres" : o.units.c_str(), o.up);
  write_hair_file(o.out / "strands.hair", hair_from_strands(frame.strands(subject.hair), info));
  write_mesh_file(o.out / "head.obj", frame.mesh(subject.head));
  write_mesh_file(o.out / "head_truth.ply", subject.head);  // with its region labels
  for (Camera& cam : rig.cameras) {
    cam.image_path = (dirs.images / cam.name).string();
    cam.mask_path = (dirs.hair_masks / cam.name).string();
  }

  report(0.05, "rendering " + std::to_string(o.views) + " views");
  const RenderedViews rendered = render_views(o, rig, subject, dirs, report);
  result.views_written = rendered.written;
  result.rig = std::move(rig);
  if (rendered.stopped || result.views_written < o.views) {
    result.cancelled = true;
    report(0.05 + 0.95 * result.views_written / o.views, "cancelled");
  } else {
    write_capture_metadata(o, result);
    report(1.0, "done");
  }
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace ss::synthetic
