#pragma once
// A groom: fibres grown on the scalp of a mesh from a guide set. GroomDescription is the plain
// data a project stores; FibreGenerator turns it into fibres and keeps what guide edits do not
// change (roots, frame field, binding), so regenerating after an edit costs one interpolation.
#include "core/geom/hair_volume.hpp"
#include "core/groom/fibre_interpolation.hpp"
#include "core/groom/scalp_sampling.hpp"
#include "core/scene/guide_set.hpp"
#include "core/scene/mesh.hpp"
#include "core/scene/scene.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <memory>
#include <optional>

namespace ss::groom {

struct GroomDescription {
  NodeId guides = 0;  // the GuideSet node driving the groom
  NodeId mesh = 0;    // the mesh holding the scalp; 0 = the mesh the guides are bound to
  RegionLabel scalp_label = RegionLabel::Scalp;
  std::size_t fibre_count = 10000;
  std::uint64_t root_seed = 1;  // root sampling
  BindingOptions binding;
  FibreOptions fibres;  // includes the seed of frizz and length variation
  Eigen::Vector3f face_direction = Eigen::Vector3f::UnitZ();  // frame-field pole (hairless)
  Eigen::Vector3f up = Eigen::Vector3f::UnitY();
};

// One unit root normal per guide: the set's stored root normals when present; else the normal
// interpolated (vertex normals, barycentric) on the bound face; else the normal of the closest
// face of `mesh`. Throws std::invalid_argument when a guide is empty or a normal cannot be found
// (no faces).
PointMatrix guide_root_normals(const GuideSetData& guides, const MeshData& mesh);

class FibreGenerator {
 public:
  // Fibres for `guides` on the scalp of `mesh`, as `description` says (its node ids are not
  // used here). Roots and frame field are reused while the mesh pointer, scalp label, fibre
  // count, root seed and frame directions stay the same; the binding while, in addition, the
  // guide roots and binding options do. With a volume, fibres are kept inside it. Throws
  // std::invalid_argument for a null mesh, no guides or whatever the steps reject.
  StrandSetData generate(const std::shared_ptr<const MeshData>& mesh, const GuideSetData& guides,
                         const GroomDescription& description,
                         const geom::HairVolume* volume = nullptr);

  // What the last generate() reused.
  struct Reuse {
    bool roots = false, binding = false;
  };
  Reuse last_reuse() const { return reuse_; }
  const ScalpSamples& roots() const { return roots_; }
  const ScalpFrameField& field() const { return field_; }
  const FibreBinding& binding() const { return binding_; }
  // Drops every cached step.
  void reset();

 private:
  struct RootKey {
    const MeshData* mesh = nullptr;
    RegionLabel label = RegionLabel::Scalp;
    std::size_t count = 0;
    std::uint64_t seed = 0;
    Eigen::Vector3f face_direction = Eigen::Vector3f::Zero(), up = Eigen::Vector3f::Zero();
    bool operator==(const RootKey&) const = default;
  };
  std::shared_ptr<const MeshData> mesh_;  // keeps the key's pointer from being reused
  std::optional<RootKey> root_key_;
  ScalpSamples roots_;
  ScalpFrameField field_;
  FibreBinding binding_;
  bool have_binding_ = false;
  Reuse reuse_;
};

// One-shot generate (nothing cached), for a mesh the caller keeps alive during the call.
StrandSetData generate_fibres(const MeshData& mesh, const GuideSetData& guides,
                              const GroomDescription& description,
                              const geom::HairVolume* volume = nullptr);

// The same from a scene: the description's GuideSet node and its mesh (description.mesh, else
// the guides' bound mesh). Throws std::invalid_argument naming the node that is missing or of
// the wrong kind.
StrandSetData generate_fibres(const Scene& scene, const GroomDescription& description,
                              const geom::HairVolume* volume = nullptr);

}  // namespace ss::groom
