#include "core/fit/fit_init.hpp"

#include "core/fit/fit_terms.hpp"
#include "core/groom/groom.hpp"
#include "core/groom/scalp_sampling.hpp"

#include <tbb/parallel_for.h>
#include <Eigen/Eigenvalues>

#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>

namespace ss::fit {

namespace {

void check(const MeshData& head, const InitOptions& o) {
  if (o.strands < 1 || o.strands > 4'000'000)
    throw std::invalid_argument("fit init: strand count " + std::to_string(o.strands) +
                                " outside [1, 4000000]");
  if (o.points < 2 || o.points > 65535)
    throw std::invalid_argument("fit init: points per strand outside [2, 65535]");
  if (!(o.length > 0) || !std::isfinite(o.length))
    throw std::invalid_argument("fit init: strand length must be positive");
  if (o.guides < 1) throw std::invalid_argument("fit init: need at least one guide");
  if (!head.has_labels())
    throw std::invalid_argument("fit init: the head mesh has no region labels, so no scalp");
  if (!(groom::labelled_area(head, o.scalp_label) > 0))
    throw std::invalid_argument(std::string("fit init: empty scalp (no face labelled ") +
                                region_label_name(o.scalp_label) + ")");
}

// Generic groom fibres and their root frames.
StrandSetData groom_fibres(const MeshData& head, const InitOptions& o,
                           std::vector<Eigen::Matrix3d>* frames) {
  groom::ScalpSamplingOptions sampling;
  sampling.label = o.scalp_label;
  sampling.seed = o.seed + 7919;
  const groom::ScalpSamples guide_roots =
      groom::sample_scalp(head, std::min(o.guides, o.strands), sampling);
  const Eigen::Vector3f down = -o.up.normalized();
  std::vector<std::vector<Eigen::Vector3f>> curves(guide_roots.size());
  for (std::size_t g = 0; g < guide_roots.size(); ++g) {
    const Eigen::Vector3f root = guide_roots.positions.row(static_cast<Eigen::Index>(g));
    const Eigen::Vector3f n = guide_roots.normals.row(static_cast<Eigen::Index>(g));
    Eigen::Vector3f d = n + o.gravity * down;
    d = d.norm() > 1e-3f ? d.normalized() : n;
    for (int k = 0; k < o.points; ++k)
      curves[g].push_back(root + (o.length * k / (o.points - 1)) * d);
  }
  GuideSetData guides;
  guides.curves = StrandSetData::from_polylines(curves);
  guides.curves.root_normals = guide_roots.normals;
  guides.root_faces = guide_roots.faces;
  guides.root_barycentric = guide_roots.barycentric;
  groom::GroomDescription description;
  description.scalp_label = o.scalp_label;
  description.fibre_count = o.strands;
  description.root_seed = o.seed;
  description.fibres.points = static_cast<std::uint32_t>(o.points);
  description.fibres.contain = false;
  description.face_direction = o.face_direction;
  description.up = o.up;
  groom::FibreGenerator generator;
  // The generator keys its cache on the mesh pointer; a copy it owns keeps that valid.
  const auto mesh = std::make_shared<const MeshData>(head);
  StrandSetData fibres = generator.generate(mesh, guides, description);
  frames->resize(generator.binding().frames.size());
  for (std::size_t s = 0; s < frames->size(); ++s)
    (*frames)[s] = generator.binding().frames[s].cast<double>();
  return fibres;
}

}  // namespace

StrandParam init_groom(const MeshData& head, const InitOptions& options) {
  check(head, options);
  std::vector<Eigen::Matrix3d> frames;
  const StrandSetData fibres = groom_fibres(head, options, &frames);
  return param_from_strands(fibres, frames, options.points);
}

StrandParam init_grow(const FitProblem& problem, const MeshData& head, const InitOptions& options) {
  check(head, options);
  std::vector<Eigen::Matrix3d> frames;
  const StrandSetData fibres = groom_fibres(head, options, &frames);
  const std::size_t S = fibres.strand_count();
  const int L = options.points;
  const double step = options.length / (L - 1);
  const Eigen::Vector3d down = -options.up.normalized().cast<double>();
  StrandSetData grown = StrandSetData::uniform(S, static_cast<std::uint32_t>(L));
  grown.root_normals = fibres.root_normals;
  const geom::ScalarGrid& vol = problem.volume;
  const auto phi = [&](const Eigen::Vector3d& p, Eigen::Vector3d* g) {
    Eigen::Vector3f gf;
    const double v = vol.sample(p.cast<float>(), &gf);
    *g = gf.cast<double>();
    return v;
  };
  tbb::parallel_for(std::size_t(0), S, [&](std::size_t s) {
    Eigen::Vector3d p = fibres.root(s).cast<double>();
    Eigen::Vector3d t = frames[s].col(2);
    grown.positions.row(static_cast<Eigen::Index>(s) * L) = p.cast<float>().transpose();
    for (int k = 1; k < L; ++k) {
      Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
      double wsum = 0;
      for (const FitView& view : problem.views) {
        const Eigen::Vector3d u = project_point(view, p);
        if (!(u.z() > 0) ||
            !(u.x() >= 0 && u.y() >= 0 && u.x() < view.width && u.y() < view.height))
          continue;
        if (u.z() > view.depth_at(u.x(), u.y()) + options.visibility_tolerance) continue;
        const std::size_t pix =
            static_cast<std::size_t>(u.y()) * view.width + static_cast<std::size_t>(u.x());
        const double w = view.weight[pix];
        if (!(w > 0)) continue;
        const double a = view.angle[pix];
        const Eigen::Matrix3d rt = view.rotation.transpose();
        const auto ray = [&](double x, double y) {
          return Eigen::Vector3d(rt * Eigen::Vector3d((x - view.camera.cx) / view.camera.fx,
                                                      (y - view.camera.cy) / view.camera.fy, 1));
        };
        const Eigen::Vector3d n =
            ray(u.x(), u.y()).cross(ray(u.x() + std::sin(a), u.y() + std::cos(a)));
        if (!(n.norm() > 0)) continue;
        const Eigen::Vector3d nn = n.normalized();
        M += w * nn * nn.transpose();
        wsum += w;
      }
      if (wsum > 0) {
        // The direction closest to the planes of all views, kept near the current one.
        const Eigen::Matrix3d A =
            M / wsum + 0.05 * (Eigen::Matrix3d::Identity() - t * t.transpose());
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
        eig.computeDirect(A);
        Eigen::Vector3d d = eig.eigenvectors().col(0);
        if (d.dot(t) < 0) d = -d;
        t = ((1 - options.follow) * t + options.follow * d).normalized();
      } else {
        t = (t + options.droop * down).normalized();
      }
      Eigen::Vector3d q = p + step * t;
      // Keep the strand inside the volume, then restore the segment length.
      for (int pass = 0; pass < 4; ++pass) {
        Eigen::Vector3d g;
        const double v = phi(q, &g);
        if (v <= -options.inset || !(g.norm() > 0)) break;
        q -= (v + options.inset) * g.normalized();
      }
      if ((q - p).norm() > 1e-9) t = (q - p).normalized();
      p = p + step * t;
      grown.positions.row(static_cast<Eigen::Index>(s) * L + k) = p.cast<float>().transpose();
    }
  });
  return param_from_strands(grown, frames, L);
}

}  // namespace ss::fit
