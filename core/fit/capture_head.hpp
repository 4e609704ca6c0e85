#pragma once
// A scalp-labelled head in a capture's frame, for any capture: a given head mesh aligned to the
// capture's visual hull (rigid + uniform scale), or the template bust fitted to it (the same
// alignment, then, when the body masks leave the hair out, a Laplacian deformation onto the
// hull), and in both cases the scalp labelled
// from the capture's hair masks (core/fit/scalp_labels.hpp). Metres, y up.
#include "core/fit/fit_problem.hpp"
#include "core/jobs/job_progress.hpp"
#include "core/scene/mesh.hpp"

#include <memory>
#include <string>
#include <vector>

namespace ss::fit {

// What the body masks of a capture cover.
enum class BodyMaskKind : std::uint8_t {
  None,    // no view has a body mask
  Head,    // the head and body, whether or not hair lies in front (the synthetic captures)
  Person,  // the whole person, hair included (Neural Haircut's mask/, most segmenters)
};
const char* body_mask_kind_name(BodyMaskKind kind);

// Person when nearly every hair pixel (97 %) is also a body pixel, Head otherwise, None without
// body masks.
BodyMaskKind classify_body_masks(const std::vector<FitViewInput>& views);

struct CaptureHeadOptions {
  // The head to align: metres, y up, any labels (they are replaced). When it is not already in
  // the capture's frame it is placed with its face towards +z. Null: fit the template bust.
  std::shared_ptr<const MeshData> mesh;
  std::string mesh_name = "the head mesh";  // for messages and the method line
  int hull_resolution = 160;                // visual hull grid nodes along its longest side
  // An alignment whose rms residual (hull points to the head) exceeds this fails, metres.
  double max_residual = 0.012;
  JobProgress* progress = nullptr;  // fraction, status and cancel (JobCancelled); may be null
};

struct CaptureHead {
  std::shared_ptr<MeshData> head;  // closed, labelled Scalp / Face / Body, metres, y up
  std::string method;              // one line: which path was taken and how well it fitted
  BodyMaskKind masks = BodyMaskKind::None;
  double residual = 0;  // rms distance of the kept hull points to the head, metres
  double scale = 1;     // uniform scale the alignment applied to the mesh or template
  std::size_t scalp_vertices = 0;
  std::vector<std::string> notes;  // what was decided, one line each
};

// The head for `views` (pinhole cameras with hair and body masks, metres, y up). Throws
// std::invalid_argument naming the problem for captures without body masks (the head cannot be
// told from the hair), masks of the wrong size or nearly empty (the visual hull has no solid), a
// mesh without faces or with non-finite vertices, an alignment that would scale the mesh by
// more than 3 or less than 1/3 (other units) or whose residual exceeds max_residual (the
// message gives it); JobCancelled when cancelled.
CaptureHead head_for_capture(const std::vector<FitViewInput>& views,
                             const CaptureHeadOptions& options = {});

}  // namespace ss::fit
