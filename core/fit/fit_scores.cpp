#include "core/fit/fit_scores.hpp"

#include "core/capture/capture_composite.hpp"
#include "core/orientation/orientation_error.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace ss::fit {

Image8 orientation_error_image(const FitView& view, const StrandSetData& strands,
                               const MeshData* head, double* mean_degrees) {
  const std::vector<float> direction = strand_direction_image(view.camera, strands, head, 1.4f, 1);
  Image8 out{view.width, view.height, 3,
             std::vector<std::uint8_t>(static_cast<std::size_t>(view.width) * view.height * 3)};
  double sum = 0;
  std::size_t count = 0;
  for (std::size_t i = 0; i < direction.size(); ++i) {
    std::uint8_t* px = &out.pixels[i * 3];
    const bool hair = view.weight[i] > 0.f && std::isfinite(view.angle[i]);
    if (hair && std::isfinite(direction[i])) {
      const double e = orientation_distance(direction[i], view.angle[i]);
      sum += e;
      ++count;
      const Eigen::Vector3f c = heat_color(static_cast<float>(e / (0.5 * std::numbers::pi)));
      for (int k = 0; k < 3; ++k)
        px[k] = static_cast<std::uint8_t>(std::clamp(c[k], 0.f, 1.f) * 255.f + 0.5f);
    } else {
      const std::uint8_t v = hair ? 70 : 24;
      px[0] = px[1] = px[2] = v;
    }
  }
  *mean_degrees = count ? sum / static_cast<double>(count) * 180.0 / std::numbers::pi : 0.0;
  return out;
}

StrandSetScore score_strand_set(const FitSetup& setup, const StrandSetData& strands, int view) {
  const std::vector<FitView>& views = setup.problem.views;
  if (views.empty()) throw std::invalid_argument("score_strand_set: the fit has no views");
  StrandSetScore score;
  score.view = std::clamp(view, 0, static_cast<int>(views.size()) - 1);
  if (setup.truth) score.prf = strand_prf(strands, *setup.truth);
  score.error_image = orientation_error_image(views[static_cast<std::size_t>(score.view)], strands,
                                              setup.head.get(), &score.mean_error_degrees);
  return score;
}

}  // namespace ss::fit
