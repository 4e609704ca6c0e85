#include "core/capture/undistort.hpp"
#include "core/io/text_words.hpp"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <stdexcept>
#include <string>

namespace ss {

bool has_distortion(const Camera& camera) {
  return std::any_of(camera.distortion.begin(), camera.distortion.end(),
                     [](double k) { return k != 0.0; });
}

Camera undistorted_camera(const Camera& camera) {
  Camera out = camera;
  const bool single_focal = camera.model == CameraModel::SimplePinhole ||
                            camera.model == CameraModel::SimpleRadial ||
                            camera.model == CameraModel::Radial;
  out.model = single_focal ? CameraModel::SimplePinhole : CameraModel::Pinhole;
  out.distortion.clear();
  return out;
}

namespace {

// OpenCV's (k1, k2, p1, p2) for the camera's model.
cv::Mat opencv_coefficients(const Camera& camera) {
  cv::Mat d = cv::Mat::zeros(1, 4, CV_64F);
  const auto& k = camera.distortion;
  switch (camera.model) {
    case CameraModel::SimpleRadial:
      if (k.size() >= 1) d.at<double>(0) = k[0];
      break;
    case CameraModel::Radial:
      if (k.size() >= 2) d.at<double>(0) = k[0], d.at<double>(1) = k[1];
      break;
    case CameraModel::OpenCV:
      for (int i = 0; i < 4 && i < static_cast<int>(k.size()); ++i) d.at<double>(i) = k[i];
      break;
    case CameraModel::SimplePinhole:
    case CameraModel::Pinhole:
      break;
  }
  return d;
}

cv::Matx33d opencv_matrix(const Camera& camera) {
  return {camera.fx, 0, camera.cx - 0.5, 0, camera.fy, camera.cy - 0.5, 0, 0, 1};
}

}  // namespace

Eigen::Vector2d distort_normalized(const Camera& camera, const Eigen::Vector2d& normalized) {
  const cv::Mat d = opencv_coefficients(camera);
  const double k1 = d.at<double>(0), k2 = d.at<double>(1), p1 = d.at<double>(2),
               p2 = d.at<double>(3);
  const double u = normalized.x(), v = normalized.y();
  const double r2 = u * u + v * v;
  const double radial = k1 * r2 + k2 * r2 * r2;
  return {u + u * radial + 2 * p1 * u * v + p2 * (r2 + 2 * u * u),
          v + v * radial + 2 * p2 * u * v + p1 * (r2 + 2 * v * v)};
}

namespace {

void remap_with_camera(const Camera& camera, const cv::Mat& source, cv::Mat& target,
                       ResampleFilter filter) {
  const cv::Matx33d k = opencv_matrix(camera);
  cv::Mat map_x, map_y;
  cv::initUndistortRectifyMap(k, opencv_coefficients(camera), cv::noArray(), k, source.size(),
                              CV_32FC1, map_x, map_y);
  cv::remap(source, target, map_x, map_y,
            filter == ResampleFilter::Nearest ? cv::INTER_NEAREST : cv::INTER_LINEAR,
            cv::BORDER_CONSTANT, cv::Scalar::all(0));
}

}  // namespace

std::vector<float> undistort_plane(const Camera& camera, const std::vector<float>& plane,
                                   ResampleFilter filter) {
  if (plane.size() != static_cast<std::size_t>(camera.width) * camera.height)
    throw std::invalid_argument("plane has " + std::to_string(plane.size()) +
                                " values but camera " + quote_token(camera.name) + " is " +
                                std::to_string(camera.width) + "x" + std::to_string(camera.height));
  if (!has_distortion(camera)) return plane;
  std::vector<float> out(plane.size(), 0.f);
  const cv::Mat source(camera.height, camera.width, CV_32FC1, const_cast<float*>(plane.data()));
  cv::Mat target(camera.height, camera.width, CV_32FC1, out.data());
  remap_with_camera(camera, source, target, filter);
  return out;
}

Image8 undistort_image(const Camera& camera, const Image8& image, ResampleFilter filter) {
  if (image.width != camera.width || image.height != camera.height)
    throw std::invalid_argument("image is " + std::to_string(image.width) + "x" +
                                std::to_string(image.height) + " but camera " +
                                quote_token(camera.name) + " is " + std::to_string(camera.width) +
                                "x" + std::to_string(camera.height));
  if (!has_distortion(camera) || image.channels <= 0 || image.channels > 4) return image;
  const cv::Size size(image.width, image.height);
  const cv::Mat source(size, CV_8UC(image.channels),
                       const_cast<std::uint8_t*>(image.pixels.data()));
  Image8 out;
  out.width = image.width;
  out.height = image.height;
  out.channels = image.channels;
  out.pixels.assign(image.expected_size(), 0);
  cv::Mat target(size, CV_8UC(image.channels), out.pixels.data());
  remap_with_camera(camera, source, target, filter);
  return out;
}

}  // namespace ss
