#include "core/scan/poisson_client.hpp"

#include "core/io/file_error.hpp"
#include "core/io/mesh_file.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>
#include "core/geom/point_kd_tree.hpp"

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>
#include <string>
#include <thread>

extern char** environ;

namespace ss::scan {

namespace {

constexpr char kMagic[8] = {'S', 'S', 'P', 'O', 'I', 'N', 'T', '1'};

[[noreturn]] void bad(const std::string& what) {
  throw std::invalid_argument("poisson: " + what);
}

bool finite(const Eigen::Vector3f& p) {
  return std::isfinite(p.x()) && std::isfinite(p.y()) && std::isfinite(p.z());
}

void check_points(const std::vector<Eigen::Vector3f>& points,
                  const std::vector<Eigen::Vector3f>& normals) {
  if (points.empty()) bad("no points");
  if (normals.size() != points.size())
    bad(std::to_string(points.size()) + " points but " + std::to_string(normals.size()) +
        " normals");
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!finite(points[i])) bad("point " + std::to_string(i) + " is not finite");
    if (!finite(normals[i])) bad("normal " + std::to_string(i) + " is not finite");
    if (!(normals[i].squaredNorm() > 0)) bad("normal " + std::to_string(i) + " is zero");
  }
}

// A private directory for one run's files, removed with everything in it.
class TempDir {
 public:
  TempDir() {
    std::string pattern = (std::filesystem::temp_directory_path() / "ss-poisson-XXXXXX").string();
    if (!mkdtemp(pattern.data()))
      throw std::runtime_error("poisson: cannot create a temporary directory in " +
                               std::filesystem::temp_directory_path().string() + ": " +
                               std::strerror(errno));
    path_ = pattern;
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

// The helper's last non-empty line of output, which is its error message.
std::string last_line(const std::filesystem::path& log) {
  std::ifstream in(log);
  std::string line, last;
  while (std::getline(in, line))
    if (line.find_first_not_of(" \t\r") != std::string::npos) last = line;
  if (last.size() > 400) last = last.substr(0, 400) + "...";
  return last.empty() ? "no message" : last;
}

struct FileActions {
  posix_spawn_file_actions_t actions;
  FileActions() { posix_spawn_file_actions_init(&actions); }
  ~FileActions() { posix_spawn_file_actions_destroy(&actions); }
};

using PointCloud = geom::PointVectorAdaptor;
using KdTree = geom::PointKdTree;

}  // namespace

void write_poisson_points(const std::filesystem::path& path,
                          const std::vector<Eigen::Vector3f>& points,
                          const std::vector<Eigen::Vector3f>& normals) {
  check_points(points, normals);
  std::vector<float> data;
  data.reserve(points.size() * 6);
  for (std::size_t i = 0; i < points.size(); ++i) {
    data.insert(data.end(), points[i].data(), points[i].data() + 3);
    data.insert(data.end(), normals[i].data(), normals[i].data() + 3);
  }
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw FileError(path, std::string("cannot create: ") + std::strerror(errno));
  const std::uint64_t count = points.size();
  out.write(kMagic, sizeof kMagic);
  out.write(reinterpret_cast<const char*>(&count), sizeof count);
  out.write(reinterpret_cast<const char*>(data.data()),
            static_cast<std::streamsize>(data.size() * sizeof(float)));
  out.close();
  if (!out) throw FileError(path, "write failed");
}

MeshData poisson_reconstruct(const std::vector<Eigen::Vector3f>& points,
                             const std::vector<Eigen::Vector3f>& normals,
                             const PoissonOptions& options, const std::atomic<bool>* cancel) {
  check_points(points, normals);
  if (options.depth < 1 || options.depth > 12)
    bad("depth " + std::to_string(options.depth) + " outside 1..12");
  if (options.threads < 1 && options.threads != -1)
    bad("threads must be >= 1 or -1, got " + std::to_string(options.threads));
  if (!std::isfinite(options.scale) || options.scale < 1) bad("scale must be >= 1");
  const std::string helper = options.helper.string();
  if (helper.empty()) throw std::runtime_error("poisson: no helper executable given");
  struct stat st {};
  if (stat(helper.c_str(), &st) != 0 || !S_ISREG(st.st_mode))
    throw std::runtime_error("poisson: helper " + helper +
                             " not found (build the strand-studio-poisson target)");
  if (access(helper.c_str(), X_OK) != 0)
    throw std::runtime_error("poisson: helper " + helper + " is not executable");

  TempDir dir;
  const std::filesystem::path input = dir.path() / "points.bin";
  const std::filesystem::path output = dir.path() / "mesh.ply";
  const std::filesystem::path log = dir.path() / "helper.log";
  write_poisson_points(input, points, normals);

  std::vector<std::string> args = {helper,
                                   "--input",
                                   input.string(),
                                   "--output",
                                   output.string(),
                                   "--depth",
                                   std::to_string(options.depth),
                                   "--scale",
                                   std::to_string(options.scale),
                                   "--threads",
                                   std::to_string(options.threads)};
  if (options.linear_fit) args.push_back("--linear-fit");
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);

  FileActions fa;
  posix_spawn_file_actions_addopen(&fa.actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&fa.actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
  posix_spawn_file_actions_adddup2(&fa.actions, 1, 2);
  // Open3D's OpenMP threads spin while they wait; on a machine busy with the studio's own work
  // that multiplies the run time, so they are told to sleep unless the user chose otherwise.
  std::vector<char*> envp;
  bool wait_policy = false;
  for (char** e = environ; e && *e; ++e) {
    envp.push_back(*e);
    wait_policy = wait_policy || std::strncmp(*e, "OMP_WAIT_POLICY=", 16) == 0;
  }
  std::string passive = "OMP_WAIT_POLICY=PASSIVE";
  if (!wait_policy) envp.push_back(passive.data());
  envp.push_back(nullptr);
  pid_t pid = 0;
  const int spawn_error =
      posix_spawn(&pid, helper.c_str(), &fa.actions, nullptr, argv.data(), envp.data());
  if (spawn_error != 0)
    throw std::runtime_error("poisson: cannot start helper " + helper + ": " +
                             std::strerror(spawn_error));

  int status = 0;
  for (;;) {
    const pid_t done = waitpid(pid, &status, WNOHANG);
    if (done == pid) break;
    if (done < 0 && errno != EINTR)
      throw std::runtime_error("poisson: lost the helper process: " +
                               std::string(std::strerror(errno)));
    if (cancel && cancel->load()) {
      kill(pid, SIGKILL);
      while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
      }
      throw PoissonCancelled();
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  if (WIFSIGNALED(status))
    throw std::runtime_error("poisson: helper " + helper + " died of signal " +
                             std::to_string(WTERMSIG(status)) + ": " + last_line(log));
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw std::runtime_error("poisson: helper " + helper + " failed (exit " +
                             std::to_string(WEXITSTATUS(status)) + "): " + last_line(log));

  MeshData mesh;
  try {
    mesh = read_mesh_file(output);
  } catch (const FileError& e) {
    throw std::runtime_error("poisson: helper " + helper +
                             " wrote an unreadable mesh: " + e.what());
  }
  if (mesh.mesh.n_faces() == 0)
    throw std::runtime_error("poisson: helper " + helper + " wrote a mesh without faces");
  mesh.labels.clear();
  mesh.source_path.clear();
  return mesh;
}

void transfer_labels(MeshData& mesh, const std::vector<Eigen::Vector3f>& points,
                     const std::vector<std::uint8_t>& labels) {
  if (points.empty()) bad("labels: no points");
  if (labels.size() != points.size())
    bad("labels: " + std::to_string(points.size()) + " points but " +
        std::to_string(labels.size()) + " labels");
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!finite(points[i])) bad("labels: point " + std::to_string(i) + " is not finite");
    if (labels[i] > static_cast<std::uint8_t>(RegionLabel::Face))
      bad("labels: label " + std::to_string(labels[i]) + " of point " + std::to_string(i) +
          " is no region label");
  }
  PointCloud cloud{&points};
  KdTree tree(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(16));
  tree.buildIndex();
  mesh.labels.assign(mesh.mesh.n_vertices(), 0);
  for (const auto vh : mesh.mesh.vertices()) {
    const auto& p = mesh.mesh.point(vh);
    const float query[3] = {p[0], p[1], p[2]};
    std::uint32_t index = 0;
    float d2 = 0;
    tree.knnSearch(query, 1, &index, &d2);
    mesh.labels[vh.idx()] = labels[index];
  }
}

}  // namespace ss::scan
