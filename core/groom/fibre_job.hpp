#pragma once
// The fibre job: fibres grown on a scalp from guide curves (FibreGenerator) and, unless told
// otherwise, kept inside a hair volume around the head. The groom command and the Groom
// workspace both run it.
#include "core/geom/hair_volume.hpp"
#include "core/groom/groom.hpp"
#include "core/jobs/job_progress.hpp"
#include "core/scene/scene.hpp"
#include "core/synthetic/hairstyle.hpp"

#include <memory>
#include <string>

namespace ss::groom {

// What fibres grow from: the mesh holding the scalp, the guides (root first, metres, y up, in
// the mesh's frame) and the strands a hair volume is built around.
struct FibreSource {
  std::string name;  // for messages: "demo wavy", a project path, a mesh path
  std::shared_ptr<const MeshData> mesh;
  std::shared_ptr<const GuideSetData> guides;
  std::shared_ptr<const StrandSetData> volume_strands;  // null: the fibres themselves
  std::string volume_from;                              // says what volume_strands is
};

// The demo head, its 48 guides and its hairstyle (for the volume), for `preset` and seed 1.
FibreSource demo_fibre_source(synthetic::HairPreset preset);

// The first mesh of `scene` with a scalp-labelled area, the first guide set with guides bound
// to it (else the first with guides) and the first strand set (for the volume). Throws
// std::runtime_error starting with `name` when there is no scalp mesh or no guides.
FibreSource scene_fibre_source(const Scene& scene, const std::string& name);

struct FibreJobOptions {
  // Roots, binding and fibre shape as GroomDescription documents them: 10,000 fibres of 100
  // points, root seed 1, inverse-distance weights of the k = 4 nearest guides, no clump, frizz
  // or length variation; fibres.contain is set by the job.
  GroomDescription description;
  // Keep the fibres inside a hair volume: `volume` when given (one growth, inside it), else one
  // built around the mesh from source.volume_strands (or the fibres themselves) after a first,
  // uncontained growth. An open mesh cannot bound a built volume: the fibres then stay
  // uncontained and FibreJobResult::note says why.
  bool contain = true;
  std::shared_ptr<const geom::HairVolume> volume;
};

struct FibreJobResult {
  StrandSetData fibres;  // in the mesh's frame
  std::size_t roots = 0;
  double scalp_area_m2 = 0;
  double roots_ms = 0;  // the first growth
  // Set when the fibres were contained.
  std::shared_ptr<const geom::HairVolume> volume;
  std::string volume_from;  // "the demo's hairstyle", "the given volume", ...
  double volume_ms = 0;     // building the volume and growing again inside it
  // Share of fibre points inside the volume, [0, 1], before and after containment (the same
  // with a given volume: the fibres grow inside it at once).
  double inside_before = 0, inside_after = 0;
  std::string note;  // why the fibres were not contained, if so
};

// Grows the fibres of `source` as `options` say. `generator` (may be null) keeps roots, frame
// field and binding between calls, so a regrow after a guide edit costs one interpolation.
// `progress` (may be null) gets the status of each step; cancelling between steps throws
// JobCancelled. Throws std::invalid_argument for what FibreGenerator rejects.
FibreJobResult run_fibre_job(const FibreSource& source, const FibreJobOptions& options,
                             JobProgress* progress = nullptr, FibreGenerator* generator = nullptr);

}  // namespace ss::groom
