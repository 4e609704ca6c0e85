#include "app/cli/image_regression.hpp"

#include "core/io/png_image.hpp"

#include <iostream>

namespace ss::cli {

namespace {

std::string percent_text(double fraction) {
  return default_text(100.0 * fraction) + "%";
}

std::string size_text(const Image8& image) {
  return std::to_string(image.width) + "x" + std::to_string(image.height);
}

double parse_area(std::string text) {
  if (!text.empty() && text.back() == '%') text.pop_back();
  return parse_real_in(text, "tolerance", 0.0, 100.0) / 100.0;
}

}  // namespace

OptionSpec tolerance_option() {
  const ImageTolerance& d = kDefaultRegressionTolerance;
  return {"tolerance", "PIXEL[,AREA%]",
          "a pixel differs when a channel differs by more than PIXEL (0-255); fail when more "
          "than AREA percent of the pixels differ",
          std::to_string(d.pixel) + "," + percent_text(d.area)};
}

OptionSpec diff_option(const std::string& help) {
  return {"diff", "OUT.png", help};
}

ImageTolerance parse_tolerance(const std::string& text) {
  ImageTolerance t = kDefaultRegressionTolerance;
  const auto comma = text.find(',');
  t.pixel = static_cast<int>(parse_count_in(text.substr(0, comma), "tolerance", 0, 255));
  if (comma != std::string::npos) t.area = parse_area(text.substr(comma + 1));
  return t;
}

void require_golden_size(const Image8& golden, const std::filesystem::path& golden_path, int width,
                         int height) {
  if (golden.width == width && golden.height == height) return;
  throw CommandFailure(kCheckFailed, golden_path.string() + ": the golden is " + size_text(golden) +
                                         ", the picture " + std::to_string(width) + "x" +
                                         std::to_string(height) +
                                         "; cannot compare pictures of different sizes");
}

int report_regression(const Image8& actual, const Image8& golden, const RegressionOptions& o) {
  require_golden_size(golden, o.golden, actual.width, actual.height);
  const ImageCheck check = check_images(actual, golden, o.tolerance);
  std::cout << o.golden.string() << ": " << check.summary << "\n";
  if (!o.diff.empty() && !(o.diff_on_failure_only && check.passed)) {
    write_png(o.diff, check.diff.diff);
    std::cout << "wrote " << o.diff.string() << "\n";
  }
  return check.passed ? 0 : kImagesDiffer;
}

}  // namespace ss::cli
