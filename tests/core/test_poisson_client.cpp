#include "core/scan/poisson_client.hpp"

#include "support/test_paths.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <stdexcept>
#include <thread>

#include <sys/stat.h>

namespace {

using ss::scan::PoissonOptions;

PoissonOptions helper_options(int depth) {
  PoissonOptions options;
  options.helper = SS_POISSON_HELPER;
  options.depth = depth;
  options.threads = 1;
  return options;
}

// Fibonacci samples of a sphere of `radius` about `centre`, normals outwards.
void sphere(int n, float radius, const Eigen::Vector3f& centre, std::vector<Eigen::Vector3f>& p,
            std::vector<Eigen::Vector3f>& nrm) {
  p.clear();
  nrm.clear();
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    const double y = 1.0 - 2.0 * (i + 0.5) / n;
    const double r = std::sqrt(1.0 - y * y);
    const Eigen::Vector3f d(float(r * std::cos(golden * i)), float(y),
                            float(r * std::sin(golden * i)));
    nrm.push_back(d);
    p.push_back(centre + radius * d);
  }
}

std::filesystem::path write_script(const std::string& name, const std::string& body) {
  const auto path = ss::test::output_dir("poisson_client") / name;
  {
    std::ofstream out(path);
    out << "#!/bin/sh\n" << body;
  }
  chmod(path.c_str(), 0755);
  return path;
}

TEST(PoissonClient, SphereBecomesClosedMeshOnTheSphere) {
  std::vector<Eigen::Vector3f> p, n;
  const float radius = 0.1f;
  const Eigen::Vector3f centre(0.2f, 1.5f, -0.3f);
  sphere(6000, radius, centre, p, n);
  const ss::MeshData mesh = ss::scan::poisson_reconstruct(p, n, helper_options(7));
  ASSERT_GT(mesh.mesh.n_faces(), 500u);
  for (const auto eh : mesh.mesh.edges()) ASSERT_FALSE(mesh.mesh.is_boundary(eh)) << "open edge";
  double worst = 0, mean = 0;
  for (const auto vh : mesh.mesh.vertices()) {
    const auto& q = mesh.mesh.point(vh);
    const double r = (Eigen::Vector3f(q[0], q[1], q[2]) - centre).norm();
    worst = std::max(worst, std::abs(r - radius) / radius);
    mean += std::abs(r - radius) / radius;
  }
  mean /= double(mesh.mesh.n_vertices());
  RecordProperty("worst_radius_error", std::to_string(worst));
  RecordProperty("mean_radius_error", std::to_string(mean));
  EXPECT_LT(worst, 0.01);
  EXPECT_LT(mean, 0.004);
  std::printf("sphere r = 0.1 m, depth 7: worst radius error %.4f %%, mean %.4f %%\n", 100 * worst,
              100 * mean);
  // Euler characteristic of a sphere.
  EXPECT_EQ(int(mesh.mesh.n_vertices()) - int(mesh.mesh.n_edges()) + int(mesh.mesh.n_faces()), 2);
  EXPECT_FALSE(mesh.has_labels());
}

TEST(PoissonClient, LabelsFollowTheNearestPoint) {
  std::vector<Eigen::Vector3f> p, n;
  sphere(4000, 0.1f, Eigen::Vector3f::Zero(), p, n);
  std::vector<std::uint8_t> labels;
  for (const auto& q : p)
    labels.push_back(
        static_cast<std::uint8_t>(q.y() > 0.03f ? ss::RegionLabel::Hair : ss::RegionLabel::Body));
  ss::MeshData mesh = ss::scan::poisson_reconstruct(p, n, helper_options(6));
  ss::scan::transfer_labels(mesh, p, labels);
  ASSERT_TRUE(mesh.has_labels());
  std::size_t checked = 0;
  for (const auto vh : mesh.mesh.vertices()) {
    const float y = mesh.mesh.point(vh)[1];
    const auto label = static_cast<ss::RegionLabel>(mesh.labels[vh.idx()]);
    if (y > 0.036f) {
      EXPECT_EQ(label, ss::RegionLabel::Hair);
      ++checked;
    }
    if (y < 0.024f) {
      EXPECT_EQ(label, ss::RegionLabel::Body);
      ++checked;
    }
  }
  EXPECT_GT(checked, mesh.mesh.n_vertices() * 9 / 10);
  EXPECT_GT(mesh.count_label(ss::RegionLabel::Hair), 0u);
  EXPECT_GT(mesh.count_label(ss::RegionLabel::Body), mesh.count_label(ss::RegionLabel::Hair));

  EXPECT_THROW(ss::scan::transfer_labels(mesh, p, {}), std::invalid_argument);
  labels[7] = 200;
  EXPECT_THROW(ss::scan::transfer_labels(mesh, p, labels), std::invalid_argument);
}

TEST(PoissonClient, MissingHelperIsAClearError) {
  std::vector<Eigen::Vector3f> p, n;
  sphere(100, 0.1f, Eigen::Vector3f::Zero(), p, n);
  PoissonOptions options = helper_options(6);
  options.helper = "/nonexistent/strand-studio-poisson";
  try {
    ss::scan::poisson_reconstruct(p, n, options);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/strand-studio-poisson"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("not found"), std::string::npos);
  }
}

TEST(PoissonClient, FailingOrLyingHelperIsAClearError) {
  std::vector<Eigen::Vector3f> p, n;
  sphere(100, 0.1f, Eigen::Vector3f::Zero(), p, n);
  PoissonOptions options = helper_options(6);
  options.helper = write_script("failing.sh", "echo 'starting'\necho 'bad octree' >&2\nexit 1\n");
  try {
    ss::scan::poisson_reconstruct(p, n, options);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("exit 1"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("bad octree"), std::string::npos) << e.what();
  }
  options.helper = write_script(
      "garbage.sh",
      "while [ $# -gt 0 ]; do [ \"$1\" = --output ] && printf 'ply\\ngarbage' > \"$2\"; shift; "
      "done\nexit 0\n");
  try {
    ss::scan::poisson_reconstruct(p, n, options);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("unreadable mesh"), std::string::npos) << e.what();
  }
}

TEST(PoissonClient, HelperRejectsBadFilesWithOneLine) {
  const auto dir = ss::test::output_dir("poisson_client");
  std::vector<Eigen::Vector3f> p, n;
  sphere(100, 0.1f, Eigen::Vector3f::Zero(), p, n);
  const auto good = dir / "points.bin";
  ss::scan::write_poisson_points(good, p, n);
  const auto truncated = dir / "truncated.bin";
  std::filesystem::copy_file(good, truncated, std::filesystem::copy_options::overwrite_existing);
  std::filesystem::resize_file(truncated, std::filesystem::file_size(good) - 5);
  const auto run = ss::test::run_command(ss::test::shell_quote(SS_POISSON_HELPER) + " --input " +
                                         ss::test::shell_quote(truncated.string()) + " --output " +
                                         ss::test::shell_quote((dir / "out.ply").string()));
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.output.find("truncated.bin@8"), std::string::npos) << run.output;
  EXPECT_EQ(std::count(run.output.begin(), run.output.end(), '\n'), 1) << run.output;
  const auto depth = ss::test::run_command(ss::test::shell_quote(SS_POISSON_HELPER) +
                                           " --input x --output y --depth 40");
  EXPECT_EQ(depth.exit_code, 1);
  EXPECT_NE(depth.output.find("--depth"), std::string::npos) << depth.output;
}

TEST(PoissonClient, BadPointsAreRejected) {
  std::vector<Eigen::Vector3f> p, n;
  sphere(100, 0.1f, Eigen::Vector3f::Zero(), p, n);
  const PoissonOptions options = helper_options(6);
  EXPECT_THROW(ss::scan::poisson_reconstruct({}, {}, options), std::invalid_argument);
  auto short_normals = n;
  short_normals.pop_back();
  EXPECT_THROW(ss::scan::poisson_reconstruct(p, short_normals, options), std::invalid_argument);
  auto nan_points = p;
  nan_points[3].x() = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(ss::scan::poisson_reconstruct(nan_points, n, options), std::invalid_argument);
  auto zero_normals = n;
  zero_normals[4].setZero();
  EXPECT_THROW(ss::scan::poisson_reconstruct(p, zero_normals, options), std::invalid_argument);
  PoissonOptions deep = options;
  deep.depth = 13;
  EXPECT_THROW(ss::scan::poisson_reconstruct(p, n, deep), std::invalid_argument);
}

TEST(PoissonClient, CancelStopsQuickly) {
  std::vector<Eigen::Vector3f> p, n;
  sphere(200000, 0.1f, Eigen::Vector3f::Zero(), p, n);
  PoissonOptions options = helper_options(10);
  std::atomic<bool> cancel{false};
  std::chrono::steady_clock::time_point cancelled_at;
  std::thread canceller([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    cancelled_at = std::chrono::steady_clock::now();
    cancel = true;
  });
  EXPECT_THROW(ss::scan::poisson_reconstruct(p, n, options, &cancel), ss::scan::PoissonCancelled);
  const auto returned = std::chrono::steady_clock::now();
  canceller.join();
  EXPECT_LT(std::chrono::duration<double>(returned - cancelled_at).count(), 0.5);
}

}  // namespace
