#include "core/io/strand_file.hpp"

#include "core/io/file_error.hpp"
#include "core/io/file_formats.hpp"
#include "core/io/gltf_import.hpp"
#include "core/io/hair_file.hpp"
#include "core/io/obj_polylines.hpp"
#include "core/io/strand_ply.hpp"
#include "core/io/usc_hair_data.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace ss {

namespace {

std::string extension_of(const std::filesystem::path& path) {
  return lower_extension(path);
}

std::string number(double v) {
  return guess_number(v);
}

std::string unknown_extension(bool writing) {
  return std::string(writing ? "cannot write strands as this extension"
                             : "unknown strand file extension") +
         " (expected " + extension_list([writing](const FileFormat& f) {
           return writing ? f.writes_strands : f.reads_strands;
         }) +
         ")";
}

}  // namespace

bool is_strand_file(const std::filesystem::path& path) {
  const FileFormat* format = find_file_format(path);
  return format && format->reads_strands;
}

bool is_strand_write_file(const std::filesystem::path& path) {
  const FileFormat* format = find_file_format(path);
  return format && format->writes_strands;
}

void rotate_z_up_to_y_up(StrandSetData& d) {
  auto rotate = [](PointMatrix& m) {
    for (Eigen::Index i = 0; i < m.rows(); ++i) {
      const float y = m(i, 1), z = m(i, 2);
      m(i, 1) = z;
      m(i, 2) = -y;
    }
  };
  rotate(d.positions);
  rotate(d.root_normals);
}

StrandImportGuess guess_strand_import(const StrandSetData& raw, const std::string& extension,
                                      const StrandImportOptions& options,
                                      const std::string& hair_info) {
  StrandImportGuess g;
  std::string& units_note = g.units_note;
  std::string& up_note = g.up_note;
  const bool ours = extension == ".hair" && hair_info.rfind(kStrandStudioHairInfo, 0) == 0;
  if (options.scale) {
    g.scale = *options.scale;
  } else if (ours) {
    units_note = "units: metres (from the file's info field)";
  } else {
    double diagonal = 0;
    if (raw.point_count() > 0)
      diagonal = (raw.positions.colwise().maxCoeff() - raw.positions.colwise().minCoeff())
                     .cast<double>()
                     .norm();
    guess_units_from_diagonal(diagonal, g);
  }
  if (options.up) {
    g.up = *options.up;
  } else if (ours) {
    up_note = "up axis: y (from the file's info field)";
  } else if (extension == ".gltf" || extension == ".glb") {
    up_note = "up axis: y (the glTF convention)";
  } else if (extension == ".hair") {
    g.up = 'z';
    up_note = "up axis: z (the .hair convention), rotated to y up";
  } else {
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (std::size_t s = 0; s < raw.strand_count(); ++s) {
      if (raw.strand_size(s) < 2) continue;
      const Eigen::Vector3d d =
          (raw.positions.row(raw.offsets[s + 1] - 1) - raw.positions.row(raw.offsets[s]))
              .cast<double>()
              .transpose();
      if (d.norm() > 0) mean += d.normalized();
    }
    const double n = mean.norm();
    if (n > 0) mean /= n;
    const std::string dir = " (mean root-to-tip direction " + number(mean.x()) + ", " +
                            number(mean.y()) + ", " + number(mean.z());
    if (-mean.z() > std::abs(mean.x()) && -mean.z() > std::abs(mean.y())) {
      g.up = 'z';
      up_note = "up axis: z" + dir + " points mostly to -z), rotated to y up";
    } else {
      up_note = "up axis: y" + dir + ")";
    }
  }
  finish_guess_note(g);
  return g;
}

StrandSetData read_strands(const std::filesystem::path& path, const StrandImportOptions& options,
                           std::string* note) {
  StrandImportGuess guess;
  StrandSetData d = read_strands(path, options, &guess);
  if (note) *note = guess.note;
  return d;
}

StrandSetData read_strands(const std::filesystem::path& path, const StrandImportOptions& options,
                           StrandImportGuess* guess) {
  if (options.scale && !(std::isfinite(*options.scale) && *options.scale > 0))
    throw FileError(path, "the scale must be a positive finite number");
  if (options.up && *options.up != 'y' && *options.up != 'z')
    throw FileError(path, "the up axis must be 'y' or 'z'");
  const std::string ext = extension_of(path);
  StrandSetData d;
  std::string info;
  if (ext == ".hair") {
    HairFile h = read_hair_file(path);
    info = h.info_text();
    d = hair_to_strands(std::move(h));
  } else if (ext == ".data") {
    d = read_usc_hair_data(path);
  } else if (ext == ".bin") {
    d = read_ct2hair_bin(path);
  } else if (ext == ".ply") {
    d = read_strand_ply(path);
  } else if (ext == ".obj") {
    d = read_obj_polylines(path);
  } else if (ext == ".gltf" || ext == ".glb") {
    d = read_gltf_strands(path);
  } else {
    throw FileError(path, unknown_extension(false));
  }
  const StrandImportGuess g = guess_strand_import(d, ext, options, info);
  if (g.scale != 1.0f) {
    d.positions *= g.scale;
    if (d.thickness.size() != 0) d.thickness *= g.scale;
  }
  if (g.up == 'z') rotate_z_up_to_y_up(d);
  if (const std::string problem = d.validate(); !problem.empty())
    throw FileError(path, "after conversion: " + problem);
  if (guess) *guess = g;
  return d;
}

void write_strands(const std::filesystem::path& path, const StrandSetData& strands) {
  write_strands(path, strands, kStrandStudioHairInfo);
}

void write_strands(const std::filesystem::path& path, const StrandSetData& strands,
                   const std::string& hair_info) {
  const std::string ext = extension_of(path);
  if (ext == ".hair") {
    HairFile h;
    try {
      h = hair_from_strands(strands, hair_info);
    } catch (const std::invalid_argument& e) {
      throw FileError(path, e.what());
    }
    write_hair_file(path, h);
  } else if (ext == ".data") {
    write_usc_hair_data(path, strands);
  } else if (ext == ".bin") {
    write_ct2hair_bin(path, strands);
  } else if (ext == ".ply") {
    write_strand_ply(path, strands);
  } else if (ext == ".obj") {
    write_obj_polylines(path, strands);
  } else {
    throw FileError(path, unknown_extension(true));
  }
}

}  // namespace ss
