// strand-studio-poisson: screened Poisson surface reconstruction (Kazhdan and Hoppe 2013, through
// Open3D) of an oriented point set, run as its own process so that Open3D's shared library, which
// carries its own Dear ImGui and links GL, never shares an address space with the studio.
//
//   strand-studio-poisson --input points.bin --output mesh.ply [--depth 8] [--width 0]
//                         [--scale 1.1] [--linear-fit] [--threads N]
//
// Input (little endian, docs/poisson.md): char[8] "SSPOINT1", u64 count, then count records of
// float32 x, y, z, nx, ny, nz. Output: binary little-endian PLY, float x, y, z per vertex and a
// uchar/int vertex_indices list per face. Exit 0 on success; on any failure one line on stderr,
// "strand-studio-poisson: <what>", and exit 1.
#include <open3d/geometry/PointCloud.h>
#include <open3d/geometry/TriangleMesh.h>
#include <open3d/utility/Logging.h>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <unordered_set>
#include <vector>

namespace {

constexpr char kMagic[8] = {'S', 'S', 'P', 'O', 'I', 'N', 'T', '1'};
constexpr std::uint64_t kHeaderBytes = 16;
constexpr std::uint64_t kRecordBytes = 24;

struct Options {
  std::string input, output;
  int depth = 8;
  float width = 0.0f;
  float scale = 1.1f;
  bool linear_fit = false;
  int threads = -1;
};

[[noreturn]] void fail(const std::string& what) {
  throw std::runtime_error(what);
}

template <typename T>
T parse_number(std::string_view flag, std::string_view text) {
  T value{};
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || end != text.data() + text.size())
    fail(std::string(flag) + ": not a number: '" + std::string(text) + "'");
  return value;
}

Options parse_options(int argc, char** argv) {
  Options options;
  for (int i = 1; i < argc; ++i) {
    const std::string_view flag = argv[i];
    if (flag == "--linear-fit") {
      options.linear_fit = true;
      continue;
    }
    if (i + 1 >= argc) fail(std::string(flag) + ": missing value");
    const std::string_view value = argv[++i];
    if (flag == "--input") {
      options.input = value;
    } else if (flag == "--output") {
      options.output = value;
    } else if (flag == "--depth") {
      options.depth = parse_number<int>(flag, value);
      // Beyond 12 the octree needs more memory than the machines this runs on have.
      if (options.depth < 1 || options.depth > 12) fail("--depth: must be in 1..12");
    } else if (flag == "--width") {
      options.width = parse_number<float>(flag, value);
      if (!std::isfinite(options.width) || options.width < 0) fail("--width: must be >= 0");
    } else if (flag == "--scale") {
      options.scale = parse_number<float>(flag, value);
      if (!std::isfinite(options.scale) || options.scale < 1) fail("--scale: must be >= 1");
    } else if (flag == "--threads") {
      options.threads = parse_number<int>(flag, value);
      if (options.threads < 1 && options.threads != -1) fail("--threads: must be >= 1 or -1");
    } else {
      fail("unknown option '" + std::string(flag) + "'");
    }
  }
  if (options.input.empty()) fail("--input is required");
  if (options.output.empty()) fail("--output is required");
  return options;
}

open3d::geometry::PointCloud read_points(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path + ": cannot open: " + std::strerror(errno));
  in.seekg(0, std::ios::end);
  const auto size = static_cast<std::uint64_t>(in.tellg());
  in.seekg(0);
  if (size < kHeaderBytes)
    fail(path + "@0: file of " + std::to_string(size) + " bytes has no header");
  char header[kHeaderBytes];
  in.read(header, kHeaderBytes);
  if (std::memcmp(header, kMagic, sizeof kMagic) != 0) fail(path + "@0: not an SSPOINT1 file");
  std::uint64_t count = 0;
  std::memcpy(&count, header + 8, sizeof count);
  if (count == 0) fail(path + "@8: no points");
  if (count > (size - kHeaderBytes) / kRecordBytes || size != kHeaderBytes + count * kRecordBytes)
    fail(path + "@8: count " + std::to_string(count) + " does not match the file size " +
         std::to_string(size));
  std::vector<float> data(count * 6);
  in.read(reinterpret_cast<char*>(data.data()), static_cast<std::streamsize>(count * kRecordBytes));
  if (!in) fail(path + "@16: read failed");

  open3d::geometry::PointCloud cloud;
  cloud.points_.resize(count);
  cloud.normals_.resize(count);
  for (std::uint64_t i = 0; i < count; ++i) {
    const float* r = &data[i * 6];
    for (int k = 0; k < 6; ++k)
      if (!std::isfinite(r[k]))
        fail(path + "@" + std::to_string(kHeaderBytes + i * kRecordBytes + 4 * k) +
             ": non-finite value in point " + std::to_string(i));
    const Eigen::Vector3d n(r[3], r[4], r[5]);
    if (n.norm() < 1e-12)
      fail(path + "@" + std::to_string(kHeaderBytes + i * kRecordBytes + 12) +
           ": zero normal at point " + std::to_string(i));
    cloud.points_[i] = Eigen::Vector3d(r[0], r[1], r[2]);
    cloud.normals_[i] = n.normalized();
  }
  return cloud;
}

// Drops the triangles that would use a directed edge a second time (an edge of three or more
// triangles, or two of opposite orientation), first come first kept. Returns how many.
std::size_t drop_conflicting_triangles(open3d::geometry::TriangleMesh& mesh) {
  std::unordered_set<std::uint64_t> used;
  const auto key = [](int a, int b) {
    return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) |
           static_cast<std::uint32_t>(b);
  };
  std::vector<Eigen::Vector3i> kept;
  kept.reserve(mesh.triangles_.size());
  for (const Eigen::Vector3i& t : mesh.triangles_) {
    bool clash = false;
    for (int k = 0; k < 3 && !clash; ++k) clash = used.count(key(t[k], t[(k + 1) % 3])) != 0;
    if (clash) continue;
    for (int k = 0; k < 3; ++k) used.insert(key(t[k], t[(k + 1) % 3]));
    kept.push_back(t);
  }
  const std::size_t dropped = mesh.triangles_.size() - kept.size();
  mesh.triangles_ = std::move(kept);
  return dropped;
}

// Gives every vertex whose incident triangles form more than one fan (sheets touching at a
// point, which the iso-surface makes where two parts of the surface pass within a cell) one copy
// per extra fan, so every vertex is manifold and the surface stays closed.
void split_pinched_vertices(open3d::geometry::TriangleMesh& mesh) {
  const int nv = static_cast<int>(mesh.vertices_.size());
  std::vector<std::vector<int>> incident(static_cast<std::size_t>(nv));
  for (int t = 0; t < static_cast<int>(mesh.triangles_.size()); ++t)
    for (int k = 0; k < 3; ++k)
      incident[static_cast<std::size_t>(mesh.triangles_[t][k])].push_back(t);
  for (int v = 0; v < nv; ++v) {
    const std::vector<int>& around = incident[static_cast<std::size_t>(v)];
    if (around.size() < 2) continue;
    // Union-find over the triangles around v: two are in one fan when they share an edge at v.
    std::vector<int> parent(around.size());
    for (std::size_t i = 0; i < parent.size(); ++i) parent[i] = static_cast<int>(i);
    const auto find = [&](int i) {
      while (parent[static_cast<std::size_t>(i)] != i)
        i = parent[static_cast<std::size_t>(i)] =
            parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(i)])];
      return i;
    };
    const auto others = [&](int t, int* a, int* b) {
      const Eigen::Vector3i& tri = mesh.triangles_[static_cast<std::size_t>(t)];
      int n = 0, o[2] = {-1, -1};
      for (int k = 0; k < 3; ++k)
        if (tri[k] != v && n < 2) o[n++] = tri[k];
      *a = o[0];
      *b = o[1];
    };
    for (std::size_t i = 0; i < around.size(); ++i) {
      int a0, b0;
      others(around[i], &a0, &b0);
      for (std::size_t j = i + 1; j < around.size(); ++j) {
        int a1, b1;
        others(around[j], &a1, &b1);
        if (a0 == a1 || a0 == b1 || b0 == a1 || b0 == b1)
          parent[static_cast<std::size_t>(find(static_cast<int>(j)))] = find(static_cast<int>(i));
      }
    }
    std::vector<int> copy_of_root(around.size(), -1);
    const int first = find(0);
    for (std::size_t i = 0; i < around.size(); ++i) {
      const int root = find(static_cast<int>(i));
      if (root == first) continue;
      int& copy = copy_of_root[static_cast<std::size_t>(root)];
      if (copy < 0) {
        copy = static_cast<int>(mesh.vertices_.size());
        mesh.vertices_.push_back(mesh.vertices_[static_cast<std::size_t>(v)]);
      }
      Eigen::Vector3i& tri = mesh.triangles_[static_cast<std::size_t>(around[i])];
      for (int k = 0; k < 3; ++k)
        if (tri[k] == v) tri[k] = copy;
    }
  }
}

void write_ply(const std::string& path, const open3d::geometry::TriangleMesh& mesh) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) fail(path + ": cannot create: " + std::strerror(errno));
  out << "ply\nformat binary_little_endian 1.0\ncomment strand-studio-poisson\n"
      << "element vertex " << mesh.vertices_.size()
      << "\nproperty float x\nproperty float y\nproperty float z\n"
      << "element face " << mesh.triangles_.size()
      << "\nproperty list uchar int vertex_indices\nend_header\n";
  for (const Eigen::Vector3d& v : mesh.vertices_) {
    const float xyz[3] = {float(v.x()), float(v.y()), float(v.z())};
    out.write(reinterpret_cast<const char*>(xyz), sizeof xyz);
  }
  for (const Eigen::Vector3i& t : mesh.triangles_) {
    const std::uint8_t n = 3;
    const std::int32_t idx[3] = {t.x(), t.y(), t.z()};
    out.write(reinterpret_cast<const char*>(&n), 1);
    out.write(reinterpret_cast<const char*>(idx), sizeof idx);
  }
  out.close();
  if (!out) fail(path + ": write failed");
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const Options options = parse_options(argc, argv);
    open3d::utility::SetVerbosityLevel(open3d::utility::VerbosityLevel::Error);
    const open3d::geometry::PointCloud cloud = read_points(options.input);
    auto [mesh, densities] = open3d::geometry::TriangleMesh::CreateFromPointCloudPoisson(
        cloud, static_cast<std::size_t>(options.depth), options.width, options.scale,
        options.linear_fit, options.threads);
    if (!mesh || mesh->triangles_.empty()) fail("the reconstruction produced no surface");
    // The studio's mesh type refuses non-manifold faces; the iso-surface rarely has any, but a
    // sliver or a duplicated triangle must not sink the whole reconstruction.
    mesh->RemoveDuplicatedVertices();
    mesh->RemoveDuplicatedTriangles();
    mesh->RemoveDegenerateTriangles();
    mesh->RemoveNonManifoldEdges();
    const std::size_t dropped = drop_conflicting_triangles(*mesh);
    mesh->RemoveUnreferencedVertices();
    const std::size_t before_split = mesh->vertices_.size();
    split_pinched_vertices(*mesh);
    std::printf(
        "%zu triangles, %zu vertices; %zu conflicting triangles dropped, %zu pinched "
        "vertices split\n",
        mesh->triangles_.size(), mesh->vertices_.size(), dropped,
        mesh->vertices_.size() - before_split);
    if (mesh->triangles_.empty()) fail("the reconstruction produced no surface");
    write_ply(options.output, *mesh);
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "strand-studio-poisson: " << e.what() << "\n";
    return 1;
  }
}
