#include "feathers/core/expand.h"

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

Bounds control_bound(const FeatherSet& set) {
  Bounds box;
  for (const Feather& f : set.feathers)
    for (const FeatherPose& pose : f.poses) {
      for (const auto& cv : pose.rachis) box.add(cv);
      for (int s = 0; s < 2; ++s)
        for (int k = 0; k < f.params[s].count; ++k)
          for (const auto& cv : pose.barbs[s][k]) box.add(cv);
    }
  return box;
}

FEATHERS_NAMESPACE_END
}  // namespace feathers
