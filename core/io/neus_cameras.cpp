#include "core/io/neus_cameras.hpp"

#include "core/io/file_error.hpp"
#include "core/io/npz_archive.hpp"

#include <Eigen/LU>
#include <Eigen/QR>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
#include <string>
#include <vector>

namespace ss {

namespace fs = std::filesystem;

namespace {

// Index i of a key "<prefix><i>" with i written in plain decimal, else -1.
long long key_index(const std::string& key, const std::string& prefix) {
  if (key.size() <= prefix.size() || key.compare(0, prefix.size(), prefix) != 0) return -1;
  const std::string digits = key.substr(prefix.size());
  if (digits.size() > 9 || (digits.size() > 1 && digits[0] == '0')) return -1;
  for (char c : digits)
    if (c < '0' || c > '9') return -1;
  return std::stoll(digits);
}

// The N consecutive arrays "<prefix>0" .. "<prefix>N-1" of the archive (N may be 0).
std::vector<const NpyArray*> consecutive(const fs::path& npz,
                                         const std::map<std::string, NpyArray>& arrays,
                                         const std::string& prefix) {
  std::map<long long, const NpyArray*> found;
  for (const auto& [key, array] : arrays)
    if (const long long i = key_index(key, prefix); i >= 0) found.emplace(i, &array);
  std::vector<const NpyArray*> out;
  for (const auto& [i, array] : found) {
    if (i != static_cast<long long>(out.size()))
      throw FileError(npz, prefix + std::to_string(i) + " is present but " + prefix +
                               std::to_string(out.size()) + " is missing");
    out.push_back(array);
  }
  return out;
}

// The top three rows of a 4 x 4 (or 3 x 4) array.
Eigen::Matrix<double, 3, 4> projection_rows(const fs::path& npz, const std::string& name,
                                            const NpyArray& a) {
  if (a.shape.size() != 2 || (a.shape[0] != 4 && a.shape[0] != 3) || a.shape[1] != 4)
    throw FileError(npz, name + " must be a 4 x 4 (or 3 x 4) matrix");
  Eigen::Matrix<double, 3, 4> P;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) P(r, c) = a.values[static_cast<std::size_t>(r * 4 + c)];
  for (double v : a.values)
    if (!std::isfinite(v)) throw FileError(npz, name + " holds a non-finite value");
  return P;
}

Eigen::Matrix4d scale_matrix(const fs::path& npz, const std::string& name, const NpyArray& a) {
  if (a.shape.size() != 2 || a.shape[0] != 4 || a.shape[1] != 4)
    throw FileError(npz, name + " must be a 4 x 4 matrix");
  Eigen::Matrix4d S;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) S(r, c) = a.values[static_cast<std::size_t>(r * 4 + c)];
  if (!S.allFinite()) throw FileError(npz, name + " holds a non-finite value");
  // An affine map keeps the normalised space a space a pinhole camera can look at.
  if (std::abs(S(3, 0)) > 1e-12 || std::abs(S(3, 1)) > 1e-12 || std::abs(S(3, 2)) > 1e-12 ||
      std::abs(S(3, 3) - 1) > 1e-12)
    throw FileError(npz, name + " is not affine (its last row must be 0 0 0 1)");
  return S;
}

bool is_image_file(const fs::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  for (const char* e : {".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".exr"})
    if (ext == e) return true;
  return false;
}

std::vector<fs::path> image_files(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw FileError(dir, "images folder does not exist");
  std::vector<fs::path> files;
  fs::directory_iterator it(dir, ec);
  if (ec) throw FileError(dir, "cannot list the images folder: " + ec.message());
  for (; it != fs::directory_iterator(); it.increment(ec)) {
    if (ec) throw FileError(dir, "cannot list the images folder: " + ec.message());
    const fs::path& p = it->path();
    if (p.filename().string().starts_with(".") || !is_image_file(p)) continue;
    if (fs::is_regular_file(p, ec)) files.push_back(p);
  }
  std::sort(files.begin(), files.end(), [](const fs::path& a, const fs::path& b) {
    return a.filename().string() < b.filename().string();
  });
  return files;
}

}  // namespace

std::optional<ProjectionParts> decompose_projection(const Eigen::Matrix<double, 3, 4>& P) {
  if (!P.allFinite()) return std::nullopt;
  const Eigen::Matrix3d M = P.leftCols<3>();
  const double scale = M.norm();
  if (!(std::abs(M.determinant()) > 1e-12 * scale * scale * scale)) return std::nullopt;

  // RQ from QR: with J the exchange matrix, (J M)^T = Q U gives M = (J U^T J)(J Q^T), an upper
  // triangular times an orthogonal matrix.
  Eigen::Matrix3d J = Eigen::Matrix3d::Zero();
  J(0, 2) = J(1, 1) = J(2, 0) = 1;
  const Eigen::HouseholderQR<Eigen::Matrix3d> qr((J * M).transpose());
  const Eigen::Matrix3d Q = qr.householderQ();
  const Eigen::Matrix3d U = qr.matrixQR().triangularView<Eigen::Upper>();
  Eigen::Matrix3d K = J * U.transpose() * J;
  Eigen::Matrix3d R = J * Q.transpose();
  for (int i = 0; i < 3; ++i)
    if (K(i, i) < 0) {
      K.col(i) *= -1;
      R.row(i) *= -1;
    }
  // A negative overall scale of P leaves R a reflection; (-K)(-R) is the same product.
  if (R.determinant() < 0) {
    K = -K;
    R = -R;
  }
  ProjectionParts out;
  out.t = K.triangularView<Eigen::Upper>().solve(P.col(3));
  out.K = K / K(2, 2);
  out.K(1, 0) = out.K(2, 0) = out.K(2, 1) = 0;
  out.R = R;
  return out;
}

CameraRigData read_neus_cameras(const fs::path& npz, int width, int height,
                                const fs::path& images_dir, NeusSpace space) {
  if (width <= 0 || height <= 0)
    throw FileError(npz, "image size " + std::to_string(width) + "x" + std::to_string(height) +
                             " is not positive");
  const std::map<std::string, NpyArray> arrays = read_npz(npz);
  const std::vector<const NpyArray*> world = consecutive(npz, arrays, "world_mat_");
  const std::vector<const NpyArray*> scale = consecutive(npz, arrays, "scale_mat_");
  if (world.empty()) throw FileError(npz, "no world_mat_0 in the archive");
  if (!scale.empty() && scale.size() != world.size())
    throw FileError(npz, std::to_string(world.size()) + " world_mat_i but " +
                             std::to_string(scale.size()) + " scale_mat_i; each image needs one");

  std::vector<fs::path> images;
  if (!images_dir.empty()) {
    images = image_files(images_dir);
    if (images.size() != world.size())
      throw FileError(images_dir, "holds " + std::to_string(images.size()) + " image files but " +
                                      npz.string() + " has " + std::to_string(world.size()) +
                                      " cameras");
  }

  CameraRigData rig;
  for (std::size_t i = 0; i < world.size(); ++i) {
    const std::string name = "world_mat_" + std::to_string(i);
    Eigen::Matrix<double, 3, 4> P = projection_rows(npz, name, *world[i]);
    if (space == NeusSpace::Normalized && !scale.empty())
      P = P * scale_matrix(npz, "scale_mat_" + std::to_string(i), *scale[i]);
    const std::optional<ProjectionParts> parts = decompose_projection(P);
    if (!parts)
      throw FileError(npz, name +
                               (space == NeusSpace::Normalized && !scale.empty()
                                    ? " times scale_mat_" + std::to_string(i)
                                    : std::string()) +
                               " is singular");
    Camera c;
    c.model = CameraModel::Pinhole;
    c.width = width;
    c.height = height;
    c.fx = parts->K(0, 0);
    c.fy = parts->K(1, 1);
    c.cx = parts->K(0, 2) + 0.5;
    c.cy = parts->K(1, 2) + 0.5;
    if (!(c.fx > 0) || !(c.fy > 0) || !std::isfinite(c.fx) || !std::isfinite(c.fy))
      throw FileError(npz, name + " gives a non-positive focal length");
    c.rotation = Eigen::Quaterniond(parts->R).normalized();
    c.translation = parts->t;
    if (images.empty()) {
      c.name = "camera_" + std::to_string(i);
    } else {
      c.name = images[i].filename().string();
      c.image_path = images[i].string();
    }
    rig.cameras.push_back(std::move(c));
  }
  return rig;
}

}  // namespace ss
