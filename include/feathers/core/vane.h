// The shape of a vane: control barbs built from a rachis and a few
// parameters, all lengths relative to the rachis arc length so that one
// shape serves feathers of every size.
//
// Control barb k of a side sits at rachis parameter t[k]. In the rachis
// frame there (tangent toward the tip, up from the skin normal, side), the
// barb leaves the rachis at `angle[k]` degrees from the tangent, toward its
// side (left: -side, right: +side), rises `lift[k]` degrees out of the vane
// plane toward up, and bends by `curl[k]` degrees toward the tip over its
// length `length[k]` x the rachis length. Its four CVs are spaced a third of
// the length apart along that bending path; its root CV is on the rachis.
#pragma once

#include "feathers/core/feather.h"

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

struct VaneShape {
  int count = 4;
  std::array<float, Limits::kMaxControlBarbs> t{0.2f, 0.3f, 0.8f, 1.0f};
  std::array<float, Limits::kMaxControlBarbs> length{0.16f, 0.26f, 0.2f, 0.03f};
  std::array<float, Limits::kMaxControlBarbs> angle{70.0f, 55.0f, 40.0f, 20.0f};
  std::array<float, Limits::kMaxControlBarbs> curl{25.0f, 20.0f, 15.0f, 5.0f};
  std::array<float, Limits::kMaxControlBarbs> lift{4.0f, 3.0f, 2.0f, 0.0f};
  /// Length factor per side (flight feathers are asymmetric): left, right.
  std::array<float, 2> side_scale{1.0f, 1.0f};
};

/// The control-barb parameters of a shape.
ControlParams vane_params(const VaneShape& shape);

/// Builds the control barbs of both sides of pose from its rachis and skin
/// normal (which must already be set).
void build_vane(const VaneShape& shape, FeatherPose& pose);

FEATHERS_NAMESPACE_END
}  // namespace feathers
