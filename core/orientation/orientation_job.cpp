#include "core/orientation/orientation_job.hpp"

#include "core/capture/undistort.hpp"
#include "core/io/file_error.hpp"
#include "core/io/orientation_map_file.hpp"
#include "core/io/png_image.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <exception>
#include <future>
#include <mutex>
#include <numbers>
#include <optional>
#include <thread>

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

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// A bounded queue between two stages. close() ends the stream after what is queued; abort()
// drops everything and wakes both sides at once (a stage failed or the job was cancelled).
template <class T>
class Channel {
 public:
  explicit Channel(std::size_t capacity) : capacity_(capacity) {}
  // Waits for room; false once aborted.
  bool push(T value) {
    std::unique_lock lock(mutex_);
    changed_.wait(lock, [&] { return aborted_ || items_.size() < capacity_; });
    if (aborted_) return false;
    items_.push_back(std::move(value));
    changed_.notify_all();
    return true;
  }
  // Waits for an item; nothing once closed and empty, or aborted.
  std::optional<T> pop() {
    std::unique_lock lock(mutex_);
    changed_.wait(lock, [&] { return aborted_ || closed_ || !items_.empty(); });
    if (aborted_ || items_.empty()) return std::nullopt;
    T value = std::move(items_.front());
    items_.pop_front();
    changed_.notify_all();
    return value;
  }
  void close() {
    std::lock_guard lock(mutex_);
    closed_ = true;
    changed_.notify_all();
  }
  void abort() {
    std::lock_guard lock(mutex_);
    aborted_ = true;
    items_.clear();
    changed_.notify_all();
  }

 private:
  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<T> items_;
  std::size_t capacity_;
  bool closed_ = false, aborted_ = false;
};

// A photo as the reading stage hands it to the computing one.
struct LoadedPhoto {
  std::size_t index = 0;
  RgbImage image;
  std::shared_ptr<const MaskImage> mask;
  std::string error;  // the photo or its mask could not be read
  double seconds = 0;
};

LoadedPhoto load_photo(const OrientationPhoto& photo, std::size_t index) {
  const auto t0 = std::chrono::steady_clock::now();
  LoadedPhoto loaded;
  loaded.index = index;
  try {
    loaded.image = read_photo(photo);
    loaded.mask = read_mask(photo, loaded.image);
  } catch (const std::exception& e) {
    loaded.error = e.what();
    loaded.image = {};
  }
  loaded.seconds = seconds_since(t0);
  return loaded;
}

OrientationMap map_of(const RgbImage& image, const MaskImage* mask,
                      const OrientationJobOptions& options,
                      const std::function<bool(double)>& progress) {
  OrientationOptions o;
  o.threads = options.threads;
  o.mask = mask;
  o.progress = progress;
  return compute_orientation_map(image, o);
}

bool has_outputs(const OrientationOutputs& o) {
  return !o.orientation_png.empty() || !o.variance_tiff.empty() || !o.preview_png.empty();
}

// The three stages of run_orientation_job and what they share. Stage threads hand photos on by
// index; results[i] is touched by one stage at a time, the channels ordering the hand-overs.
class OrientationPipeline {
 public:
  OrientationPipeline(const std::vector<OrientationPhoto>& photos,
                      const OrientationJobOptions& options, JobProgress* progress,
                      const OrientationJobEvents& events)
      : photos_(photos),
        options_(options),
        progress_(progress),
        events_(events),
        results_(photos.size()) {}

  std::vector<OrientationPhotoResult> run() {
    std::thread reader([this] { read_stage(); });
    std::thread writer([this] { write_stage(); });
    try {
      compute_stage();
    } catch (...) {
      loaded_.abort();
      computed_.abort();
      reader.join();
      writer.join();
      throw;
    }
    computed_.close();
    writer.join();
    loaded_.abort();  // the writer may have stopped early: the reader must not wait for room
    reader.join();
    if (writer_error_) std::rethrow_exception(writer_error_);
    set_job_fraction(progress_, 1.0);
    return std::move(results_);
  }

 private:
  void read_stage() {
    for (std::size_t i = 0; i < photos_.size(); ++i)
      if (!loaded_.push(load_photo(photos_[i], i))) return;
    loaded_.close();
  }

  // On the calling thread: the maps, with progress and cancellation.
  void compute_stage() {
    const double n = static_cast<double>(std::max<std::size_t>(photos_.size(), 1));
    while (std::optional<LoadedPhoto> photo = loaded_.pop()) {
      const std::size_t i = photo->index;
      throw_if_cancelled(progress_);
      set_job_status(progress_, photos_[i].image.filename().string());
      OrientationPhotoResult& r = results_[i];
      r.seconds = photo->seconds;
      const auto t0 = std::chrono::steady_clock::now();
      const auto on_fraction = [&, i](double f) {
        set_job_fraction(progress_, (static_cast<double>(i) + f) / n);
        if (events_.on_progress) events_.on_progress(i, f);
        return !job_cancelled(progress_);
      };
      on_fraction(0.0);
      if (photo->error.empty()) {
        try {
          r.map = map_of(photo->image, photo->mask.get(), options_, on_fraction);
          r.masked = photo->mask != nullptr;
        } catch (const OrientationCancelled&) {
          throw JobCancelled();
        } catch (const std::exception& e) {
          r.error = e.what();
        }
      } else {
        r.error = std::move(photo->error);
      }
      photo.reset();  // the photo's pixels are not needed by the writer
      r.seconds += seconds_since(t0);
      if (!computed_.push(i)) return;
    }
  }

  void write_stage() {
    try {
      while (std::optional<std::size_t> i = computed_.pop()) {
        OrientationPhotoResult& r = results_[*i];
        const auto t0 = std::chrono::steady_clock::now();
        if (r.error.empty() && has_outputs(photos_[*i].outputs)) {
          try {
            write_orientation_outputs(photos_[*i].outputs, r.map);
          } catch (const std::exception& e) {
            r.error = e.what();
          }
        }
        r.seconds += seconds_since(t0);
        if (events_.on_photo) events_.on_photo(*i, r);
        if (!options_.keep_maps) r.map = OrientationMap{};
      }
    } catch (...) {
      writer_error_ = std::current_exception();
      loaded_.abort();
      computed_.abort();
    }
  }

  const std::vector<OrientationPhoto>& photos_;
  const OrientationJobOptions& options_;
  JobProgress* progress_;
  const OrientationJobEvents& events_;
  std::vector<OrientationPhotoResult> results_;
  // One photo read ahead and one written behind: enough to overlap the stages, and at most
  // three photos in memory.
  Channel<LoadedPhoto> loaded_{1};
  Channel<std::size_t> computed_{1};
  std::exception_ptr writer_error_;
};

}  // namespace

OrientationMap photo_orientation_map(const OrientationPhoto& photo,
                                     const OrientationJobOptions& options,
                                     const std::function<bool(double)>& progress) {
  const RgbImage image = read_photo(photo);
  const std::shared_ptr<const MaskImage> mask = read_mask(photo, image);
  return map_of(image, mask.get(), options, progress);
}

void write_orientation_outputs(const OrientationOutputs& outputs, const OrientationMap& map) {
  using Writer = void (*)(const std::filesystem::path&, const OrientationMap&);
  const std::pair<const std::filesystem::path*, Writer> all[] = {
      {&outputs.orientation_png, write_orientation_png},
      {&outputs.variance_tiff, write_variance_tiff},
      {&outputs.preview_png, write_orientation_preview}};
  // Each file on a thread of its own: encoding is serial per file, and when the job has nothing
  // else to compute (the last photo) the files then share the cores.
  std::vector<std::pair<const std::filesystem::path*, std::future<void>>> writes;
  for (const auto& [path, write] : all)
    if (!path->empty())
      writes.emplace_back(path,
                          std::async(std::launch::async, write, std::cref(*path), std::cref(map)));
  std::exception_ptr first;
  std::vector<const std::filesystem::path*> written;
  for (auto& [path, done] : writes) {
    try {
      done.get();
      written.push_back(path);
    } catch (...) {
      if (!first) first = std::current_exception();
    }
  }
  if (!first) return;
  for (const std::filesystem::path* path : written) {
    std::error_code ec;
    std::filesystem::remove(*path, ec);
  }
  std::rethrow_exception(first);
}

std::vector<OrientationPhotoResult> run_orientation_job(const std::vector<OrientationPhoto>& photos,
                                                        const OrientationJobOptions& options,
                                                        JobProgress* progress,
                                                        const OrientationJobEvents& events) {
  throw_if_cancelled(progress);
  return OrientationPipeline(photos, options, progress, events).run();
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
