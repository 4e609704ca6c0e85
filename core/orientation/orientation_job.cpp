#include "core/orientation/orientation_job.hpp"

#include "core/capture/undistort.hpp"
#include "core/io/file_error.hpp"
#include "core/io/png_image.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>

namespace ss {

namespace {

std::string size_text(int width, int height) {
  return std::to_string(width) + "x" + std::to_string(height);
}

// The photo as the camera sees it through an ideal pinhole.
void undistort(const Camera& camera, RgbImage& photo) {
  Image8 bytes{photo.width, photo.height, 3, std::vector<std::uint8_t>(photo.pixels.size())};
  for (std::size_t i = 0; i < photo.pixels.size(); ++i)
    bytes.pixels[i] =
        static_cast<std::uint8_t>(std::lround(std::clamp(photo.pixels[i], 0.f, 255.f)));
  const Image8 straight = undistort_image(camera, bytes);
  photo.pixels.assign(straight.pixels.begin(), straight.pixels.end());
}

RgbImage read_photo(const OrientationPhoto& photo) {
  RgbImage image = read_rgb_image(photo.image);
  if (!photo.camera) return image;
  const Camera& camera = *photo.camera;
  if (image.width != camera.width || image.height != camera.height)
    throw FileError(photo.image, "is " + size_text(image.width, image.height) + " but camera '" +
                                     camera.name + "' is " +
                                     size_text(camera.width, camera.height));
  if (has_distortion(camera)) undistort(camera, image);
  return image;
}

std::shared_ptr<const MaskImage> read_mask(const OrientationPhoto& photo, const RgbImage& image) {
  if (photo.mask_file.empty()) return photo.mask;
  auto mask = std::make_shared<const MaskImage>(read_mask_image(photo.mask_file));
  if (mask->width != image.width || mask->height != image.height)
    throw FileError(photo.mask_file, "mask is " + size_text(mask->width, mask->height) +
                                         ", but the image " + photo.image.string() + " is " +
                                         size_text(image.width, image.height));
  return mask;
}

}  // namespace

OrientationMap photo_orientation_map(const OrientationPhoto& photo,
                                     const OrientationJobOptions& options,
                                     const std::function<bool(double)>& progress) {
  const RgbImage image = read_photo(photo);
  const std::shared_ptr<const MaskImage> mask = read_mask(photo, image);
  OrientationOptions o;
  o.threads = options.threads;
  o.mask = mask.get();
  o.progress = progress;
  return compute_orientation_map(image, o);
}

std::vector<OrientationPhotoResult> run_orientation_job(const std::vector<OrientationPhoto>& photos,
                                                        const OrientationJobOptions& options,
                                                        JobProgress* progress,
                                                        const OrientationJobEvents& events) {
  std::vector<OrientationPhotoResult> results(photos.size());
  const double n = static_cast<double>(std::max<std::size_t>(photos.size(), 1));
  for (std::size_t i = 0; i < photos.size(); ++i) {
    throw_if_cancelled(progress);
    set_job_status(progress, photos[i].image.filename().string());
    OrientationPhotoResult& r = results[i];
    const auto t0 = std::chrono::steady_clock::now();
    const auto on_fraction = [&, i](double f) {
      set_job_fraction(progress, (static_cast<double>(i) + f) / n);
      if (events.on_progress) events.on_progress(i, f);
      return !job_cancelled(progress);
    };
    try {
      on_fraction(0.0);
      r.map = photo_orientation_map(photos[i], options, on_fraction);
      r.masked = !photos[i].mask_file.empty() || photos[i].mask;
    } catch (const OrientationCancelled&) {
      throw JobCancelled();
    } catch (const std::exception& e) {
      r.error = e.what();
    }
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (events.on_photo) events.on_photo(i, r);
  }
  set_job_fraction(progress, 1.0);
  return results;
}

std::vector<OrientationPhoto> rig_orientation_photos(
    const CameraRigData& rig, const std::vector<std::shared_ptr<const ImageLayerData>>& hair_masks,
    std::vector<int>* camera_of) {
  std::vector<OrientationPhoto> photos;
  for (std::size_t i = 0; i < rig.cameras.size(); ++i) {
    const Camera& camera = rig.cameras[i];
    if (camera.image_path.empty()) continue;
    OrientationPhoto p;
    p.image = camera.image_path;
    p.camera = std::make_shared<const Camera>(camera);
    if (const auto& m = i < hair_masks.size() ? hair_masks[i] : nullptr;
        m && m->width == camera.width && m->height == camera.height) {
      auto mask = std::make_shared<MaskImage>();
      mask->width = m->width;
      mask->height = m->height;
      mask->pixels.resize(m->pixels.size());
      for (std::size_t k = 0; k < m->pixels.size(); ++k)
        mask->pixels[k] = m->pixels[k] > 0.5f ? 255 : 0;
      p.mask = std::move(mask);
    }
    photos.push_back(std::move(p));
    if (camera_of) camera_of->push_back(static_cast<int>(i));
  }
  return photos;
}

std::pair<ImageLayerData, ImageLayerData> orientation_layers(const OrientationMap& map,
                                                             int camera_index,
                                                             const std::string& source_path) {
  ImageLayerData bins, variance;
  for (ImageLayerData* d : {&bins, &variance}) {
    d->camera_index = camera_index;
    d->width = map.width;
    d->height = map.height;
    d->channels = 1;
    d->source_path = source_path;
  }
  bins.semantic = ImageSemantic::Orientation;
  variance.semantic = ImageSemantic::Variance;
  bins.pixels.resize(map.bins.size());
  for (std::size_t p = 0; p < map.bins.size(); ++p)
    bins.pixels[p] = static_cast<float>(map.bins[p]) * std::numbers::pi_v<float> / 180.f;
  variance.pixels = map.variance;
  return {std::move(bins), std::move(variance)};
}

}  // namespace ss
