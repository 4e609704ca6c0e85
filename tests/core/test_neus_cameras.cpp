#include "core/io/file_error.hpp"
#include "core/io/neus_cameras.hpp"
#include "support/deflate.hpp"
#include "support/test_paths.hpp"

#include <gtest/gtest.h>
#include <zlib.h>

#include <Eigen/Geometry>

#include <cmath>
#include <cstring>
#include <fstream>
#include <random>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace ss {
namespace {

using Bytes = std::vector<std::uint8_t>;

void spit(const fs::path& p, const Bytes& bytes) {
  // A new file each time: ext4 flushes a file truncated and rewritten in place on close, which
  // makes thousands of rewrites slow.
  fs::remove(p);
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
}

template <class T>
void put(Bytes& out, T v) {
  std::uint8_t b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  out.insert(out.end(), b, b + sizeof(T));
}

// A .npy of a matrix, in C order, as float64 or float32.
Bytes npy(const Eigen::MatrixXd& m, bool f4 = false) {
  std::string h = std::string("{'descr': '") + (f4 ? "<f4" : "<f8") +
                  "', 'fortran_order': False, 'shape': (" + std::to_string(m.rows()) + ", " +
                  std::to_string(m.cols()) + "), }";
  while ((10 + h.size() + 1) % 64 != 0) h += ' ';
  h += '\n';
  Bytes out = {0x93, 'N', 'U', 'M', 'P', 'Y', 1, 0};
  put<std::uint16_t>(out, static_cast<std::uint16_t>(h.size()));
  out.insert(out.end(), h.begin(), h.end());
  for (Eigen::Index r = 0; r < m.rows(); ++r)
    for (Eigen::Index c = 0; c < m.cols(); ++c) {
      if (f4)
        put<float>(out, static_cast<float>(m(r, c)));
      else
        put<double>(out, m(r, c));
    }
  return out;
}

struct Entry {
  std::string key;  // without ".npy"
  Bytes npy;
};

// A ZIP archive of the entries; every other entry deflated, the rest stored.
Bytes npz(const std::vector<Entry>& entries) {
  Bytes b, central;
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const std::string name = entries[i].key + ".npy";
    const Bytes& raw = entries[i].npy;
    const bool deflated = i % 2 == 1;
    const Bytes data = deflated ? test::deflate_raw(raw) : raw;
    const auto crc =
        static_cast<std::uint32_t>(::crc32(0L, raw.data(), static_cast<uInt>(raw.size())));
    const auto offset = static_cast<std::uint32_t>(b.size());
    for (Bytes* out : {&b, &central}) {
      const bool local = out == &b;
      put<std::uint32_t>(*out, local ? 0x04034b50 : 0x02014b50);
      if (!local) put<std::uint16_t>(*out, 20);
      put<std::uint16_t>(*out, 20);
      put<std::uint16_t>(*out, 0);
      put<std::uint16_t>(*out, deflated ? 8 : 0);
      put<std::uint32_t>(*out, 0);
      put<std::uint32_t>(*out, crc);
      put<std::uint32_t>(*out, static_cast<std::uint32_t>(data.size()));
      put<std::uint32_t>(*out, static_cast<std::uint32_t>(raw.size()));
      put<std::uint16_t>(*out, static_cast<std::uint16_t>(name.size()));
      put<std::uint16_t>(*out, 0);
      if (!local) {
        for (int k = 0; k < 3; ++k) put<std::uint16_t>(*out, 0);
        put<std::uint32_t>(*out, 0);
        put<std::uint32_t>(*out, offset);
      }
      out->insert(out->end(), name.begin(), name.end());
      if (local) out->insert(out->end(), data.begin(), data.end());
    }
  }
  const auto cd_offset = static_cast<std::uint32_t>(b.size());
  b.insert(b.end(), central.begin(), central.end());
  put<std::uint32_t>(b, 0x06054b50);
  put<std::uint32_t>(b, 0);
  put<std::uint16_t>(b, static_cast<std::uint16_t>(entries.size()));
  put<std::uint16_t>(b, static_cast<std::uint16_t>(entries.size()));
  put<std::uint32_t>(b, static_cast<std::uint32_t>(central.size()));
  put<std::uint32_t>(b, cd_offset);
  put<std::uint16_t>(b, 0);
  return b;
}

struct Truth {
  Eigen::Matrix3d K;
  Eigen::Matrix3d R;
  Eigen::Vector3d t;
};

// P = K [R | t] as the 4 x 4 world_mat NeuS stores (last row 0 0 0 1).
Eigen::Matrix4d world_mat(const Truth& c) {
  Eigen::Matrix4d P = Eigen::Matrix4d::Identity();
  P.topLeftCorner<3, 3>() = c.K * c.R;
  P.topRightCorner<3, 1>() = c.K * c.t;
  return P;
}

Eigen::Matrix4d scale_mat(double s, const Eigen::Vector3d& centre) {
  Eigen::Matrix4d S = Eigen::Matrix4d::Identity();
  S.topLeftCorner<3, 3>() *= s;
  S.topRightCorner<3, 1>() = centre;
  return S;
}

// Cameras on a sphere around `target`, looking at it, with varied intrinsics.
std::vector<Truth> ring(int n, const Eigen::Vector3d& target, double distance, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<Truth> out;
  for (int i = 0; i < n; ++i) {
    Truth c;
    c.K << 1100 + 50 * u(rng), 0, 400 + 20 * u(rng), 0, 1080 + 50 * u(rng), 300 + 20 * u(rng), 0, 0,
        1;
    const Eigen::Vector3d centre =
        target + distance * Eigen::Vector3d(u(rng), u(rng), u(rng) + 1.5).normalized();
    const Eigen::Vector3d z = (target - centre).normalized();
    const Eigen::Vector3d x = Eigen::Vector3d(0, 1, 0).cross(z).normalized();
    const Eigen::Vector3d y = z.cross(x);
    c.R.row(0) = x;
    c.R.row(1) = y;
    c.R.row(2) = z;
    // A little roll so rotations are not all alike.
    c.R = Eigen::AngleAxisd(0.3 * u(rng), Eigen::Vector3d::UnitZ()).toRotationMatrix() * c.R;
    c.t = -c.R * centre;
    out.push_back(c);
  }
  return out;
}

Eigen::Vector2d apply(const Eigen::Matrix4d& P, const Eigen::Vector3d& x) {
  const Eigen::Vector4d p = P * x.homogeneous();
  return p.head<2>() / p.z();
}

void expect_near(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, double tol) {
  EXPECT_LT((a - b).cwiseAbs().maxCoeff(), tol) << "\n" << a << "\nvs\n" << b;
}

const Eigen::Vector3d kCentre(0.3, -0.2, 1.1);
constexpr double kScale = 2.5;

TEST(NeusCameras, DecomposesSyntheticProjections) {
  std::mt19937 rng(11);
  const std::vector<Truth> truth = ring(6, kCentre, 4 * kScale, rng);
  const Eigen::Matrix4d S = scale_mat(kScale, kCentre);
  std::vector<Entry> entries;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    const std::string n = std::to_string(i);
    entries.push_back({"world_mat_" + n, npy(world_mat(truth[i]))});
    entries.push_back({"scale_mat_" + n, npy(S)});
    // IDR archives carry these too; they must not be mistaken for cameras.
    entries.push_back({"world_mat_inv_" + n, npy(world_mat(truth[i]).inverse())});
    entries.push_back({"camera_mat_" + n, npy(Eigen::Matrix4d::Identity())});
  }
  const fs::path file = test::fresh_output_dir("neus_cameras", "synthetic") / "cameras_sphere.npz";
  spit(file, npz(entries));

  const CameraRigData norm = read_neus_cameras(file, 800, 600);
  const CameraRigData world = read_neus_cameras(file, 800, 600, {}, NeusSpace::World);
  ASSERT_EQ(norm.cameras.size(), truth.size());
  ASSERT_EQ(world.cameras.size(), truth.size());
  std::uniform_real_distribution<double> u(-1, 1);
  for (std::size_t i = 0; i < truth.size(); ++i) {
    SCOPED_TRACE(i);
    const Truth& T = truth[i];
    for (const Camera* c : {&norm.cameras[i], &world.cameras[i]}) {
      EXPECT_EQ(c->name, "camera_" + std::to_string(i));
      EXPECT_EQ(c->model, CameraModel::Pinhole);
      EXPECT_EQ(c->width, 800);
      EXPECT_EQ(c->height, 600);
      EXPECT_TRUE(c->distortion.empty());
      EXPECT_TRUE(c->image_path.empty());
      EXPECT_NEAR(c->fx, T.K(0, 0), 1e-9);
      EXPECT_NEAR(c->fy, T.K(1, 1), 1e-9);
      EXPECT_NEAR(c->cx, T.K(0, 2) + 0.5, 1e-9);
      EXPECT_NEAR(c->cy, T.K(1, 2) + 0.5, 1e-9);
      expect_near(c->rotation.toRotationMatrix(), T.R, 1e-9);
    }
    // Normalised space: x_world = S x, so t becomes (R c + t) / s and R is unchanged.
    const Camera& n = norm.cameras[i];
    expect_near(n.translation, (T.R * kCentre + T.t) / kScale, 1e-9);
    const Camera& w = world.cameras[i];
    expect_near(w.translation, T.t, 1e-9);

    const Eigen::Matrix4d P = world_mat(T);
    for (int k = 0; k < 20; ++k) {
      const Eigen::Vector3d x = 0.8 * Eigen::Vector3d(u(rng), u(rng), u(rng));  // unit sphere
      const Eigen::Vector2d half(0.5, 0.5);
      expect_near(n.project(x), apply(P * S, x) + half, 1e-9);
      const Eigen::Vector3d xw = (S * x.homogeneous()).head<3>();
      expect_near(w.project(xw), apply(P, xw) + half, 1e-9);
      EXPECT_GT((n.rotation * x + n.translation).z(), 0);
    }
  }
}

TEST(NeusCameras, DecompositionIgnoresScaleAndSignOfP) {
  std::mt19937 rng(3);
  for (const Truth& T : ring(8, Eigen::Vector3d(1, 2, 3), 5, rng)) {
    Truth skewed = T;
    skewed.K(0, 1) = 4.25;
    const Eigen::Matrix<double, 3, 4> P = world_mat(skewed).topRows<3>();
    for (double lambda : {1.0, 3.7, -1.0, -0.02, 1e-6}) {
      SCOPED_TRACE(lambda);
      const std::optional<ProjectionParts> d = decompose_projection(lambda * P);
      ASSERT_TRUE(d.has_value());
      expect_near(d->K, skewed.K, 1e-9);
      expect_near(d->R, T.R, 1e-9);
      expect_near(d->t, T.t, 1e-9);
      EXPECT_NEAR(d->R.determinant(), 1, 1e-12);
      expect_near(d->R * d->R.transpose(), Eigen::Matrix3d::Identity(), 1e-12);
      EXPECT_EQ(d->K(1, 0), 0);
      EXPECT_EQ(d->K(2, 0), 0);
      EXPECT_EQ(d->K(2, 1), 0);
      EXPECT_EQ(d->K(2, 2), 1);
    }
  }
  Eigen::Matrix<double, 3, 4> singular = Eigen::Matrix<double, 3, 4>::Zero();
  singular(0, 0) = singular(1, 1) = 1;
  EXPECT_FALSE(decompose_projection(singular).has_value());
  EXPECT_FALSE(decompose_projection(Eigen::Matrix<double, 3, 4>::Zero()).has_value());
  Eigen::Matrix<double, 3, 4> nan = Eigen::Matrix<double, 3, 4>::Identity();
  nan(2, 3) = std::nan("");
  EXPECT_FALSE(decompose_projection(nan).has_value());
}

TEST(NeusCameras, Float32AndWithoutScaleMats) {
  std::mt19937 rng(8);
  const std::vector<Truth> truth = ring(3, Eigen::Vector3d::Zero(), 3, rng);
  std::vector<Entry> f4, f8;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    f4.push_back({"world_mat_" + std::to_string(i), npy(world_mat(truth[i]), true)});
    f8.push_back({"world_mat_" + std::to_string(i), npy(world_mat(truth[i]))});
  }
  const fs::path dir = test::fresh_output_dir("neus_cameras", "f4");
  spit(dir / "f4.npz", npz(f4));
  spit(dir / "f8.npz", npz(f8));
  const CameraRigData a = read_neus_cameras(dir / "f4.npz", 64, 48);
  const CameraRigData b = read_neus_cameras(dir / "f8.npz", 64, 48);
  const CameraRigData c = read_neus_cameras(dir / "f8.npz", 64, 48, {}, NeusSpace::World);
  for (std::size_t i = 0; i < truth.size(); ++i) {
    // Without scale_mat both spaces are the calibration's own.
    EXPECT_EQ(b.cameras[i].translation, c.cameras[i].translation);
    EXPECT_EQ(b.cameras[i].rotation.coeffs(), c.cameras[i].rotation.coeffs());
    expect_near(b.cameras[i].translation, truth[i].t, 1e-9);
    // float32 keeps about seven digits.
    EXPECT_NEAR(a.cameras[i].fx, truth[i].K(0, 0), 1e-3);
    expect_near(a.cameras[i].rotation.toRotationMatrix(), truth[i].R, 1e-5);
    expect_near(a.cameras[i].translation, truth[i].t, 1e-4);
  }
}

TEST(NeusCameras, ImageFolder) {
  std::mt19937 rng(1);
  const std::vector<Truth> truth = ring(3, Eigen::Vector3d::Zero(), 3, rng);
  std::vector<Entry> entries;
  for (std::size_t i = 0; i < truth.size(); ++i)
    entries.push_back({"world_mat_" + std::to_string(i), npy(world_mat(truth[i]))});
  const fs::path dir = test::fresh_output_dir("neus_cameras", "images");
  spit(dir / "cameras.npz", npz(entries));
  const fs::path images = dir / "image";
  fs::create_directories(images / "d.png");  // a folder, not an image
  for (const char* name : {"b.png", "a.JPG", "c.jpeg", ".hidden.png", "notes.txt"})
    spit(images / name, Bytes{1});
  const CameraRigData rig = read_neus_cameras(dir / "cameras.npz", 640, 480, images);
  ASSERT_EQ(rig.cameras.size(), 3u);
  EXPECT_EQ(rig.cameras[0].name, "a.JPG");
  EXPECT_EQ(rig.cameras[1].name, "b.png");
  EXPECT_EQ(rig.cameras[2].name, "c.jpeg");
  EXPECT_EQ(rig.cameras[1].image_path, (images / "b.png").string());

  spit(images / "e.png", Bytes{1});
  try {
    read_neus_cameras(dir / "cameras.npz", 640, 480, images);
    ADD_FAILURE() << "count mismatch accepted";
  } catch (const FileError& e) {
    EXPECT_EQ(e.path(), images);
    EXPECT_NE(e.message().find("holds 4 image files"), std::string::npos) << e.what();
  }
  EXPECT_THROW(read_neus_cameras(dir / "cameras.npz", 640, 480, dir / "missing"), FileError);
}

TEST(NeusCameras, BadArchives) {
  std::mt19937 rng(2);
  const std::vector<Truth> truth = ring(3, Eigen::Vector3d::Zero(), 3, rng);
  const Eigen::Matrix4d P0 = world_mat(truth[0]), P1 = world_mat(truth[1]);
  const Eigen::Matrix4d S = scale_mat(2, Eigen::Vector3d(1, 0, 0));
  Eigen::Matrix4d with_nan = P1;
  with_nan(1, 2) = std::nan("");
  Eigen::Matrix4d projective = S;
  projective(3, 0) = 0.5;
  struct Case {
    std::vector<Entry> entries;
    const char* what;
  };
  const std::vector<Case> cases = {
      {{{"world_mat_0", npy(P0)}, {"world_mat_2", npy(P1)}},
       "world_mat_2 is present but world_mat_1 is missing"},
      {{{"world_mat_0", npy(P0)}, {"world_mat_1", npy(P1)}, {"scale_mat_0", npy(S)}},
       "each image needs one"},
      {{{"world_mat_0", npy(P0.topLeftCorner<3, 3>())}}, "must be a 4 x 4"},
      {{{"world_mat_0", npy(P0)}, {"world_mat_1", npy(with_nan)}},
       "world_mat_1 holds a non-finite"},
      {{{"world_mat_0", npy(Eigen::Matrix4d::Zero())}}, "world_mat_0 is singular"},
      {{{"world_mat_0", npy(P0)}, {"scale_mat_0", npy(projective)}}, "not affine"},
      {{{"world_mat_0", npy(P0)}, {"scale_mat_0", npy(Eigen::Matrix4d::Zero())}}, "not affine"},
      {{{"world_mat_0", npy(P0)}, {"scale_mat_0", npy(Eigen::Matrix3d::Identity())}},
       "scale_mat_0 must be a 4 x 4"},
      {{{"camera_mat_0", npy(P0)}}, "no world_mat_0"},
      {{{"world_mat_00", npy(P0)}}, "no world_mat_0"},
  };
  const fs::path dir = test::fresh_output_dir("neus_cameras", "bad");
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    const fs::path file = dir / "cameras.npz";
    spit(file, npz(c.entries));
    try {
      read_neus_cameras(file, 640, 480);
      ADD_FAILURE() << "accepted";
    } catch (const FileError& e) {
      EXPECT_EQ(e.path(), file);
      EXPECT_NE(std::string(e.what()).find(c.what), std::string::npos) << e.what();
    }
  }
  // A scale_mat with a zero scale makes P * S singular, but only in the normalised space.
  const fs::path file = dir / "flat.npz";
  Eigen::Matrix4d flat = S;
  flat(2, 2) = 0;
  spit(file, npz({{"world_mat_0", npy(P0)}, {"scale_mat_0", npy(flat)}}));
  EXPECT_THROW(read_neus_cameras(file, 640, 480), FileError);
  EXPECT_EQ(read_neus_cameras(file, 640, 480, {}, NeusSpace::World).cameras.size(), 1u);

  spit(file, npz({{"world_mat_0", npy(P0)}}));
  EXPECT_THROW(read_neus_cameras(file, 0, 480), FileError);
  EXPECT_THROW(read_neus_cameras(file, 640, -1), FileError);
  // Archive damage surfaces as the archive reader's error.
  Bytes bytes = npz({{"world_mat_0", npy(P0)}});
  bytes[100] ^= 1;
  spit(file, bytes);
  EXPECT_THROW(read_neus_cameras(file, 640, 480), FileError);
  EXPECT_THROW(read_neus_cameras(dir / "missing.npz", 640, 480), FileError);
}

}  // namespace
}  // namespace ss
