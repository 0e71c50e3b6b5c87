#include "feathers/core/vane.h"

#include "feathers/core/frame.h"

#include <cmath>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

namespace {
constexpr float kRadians = 3.14159265358979323846f / 180.0f;
}

ControlParams vane_params(const VaneShape& shape) {
  ControlParams p;
  p.count = shape.count;
  for (int k = 0; k < shape.count; ++k) p.t[k] = shape.t[k];
  return p;
}

void build_vane(const VaneShape& shape, FeatherPose& pose) {
  const RachisFrames frames(pose.rachis, pose.skin_normal);
  const float rachis_length = bezier_arc_length(pose.rachis);
  for (int s = 0; s < 2; ++s) {
    const float sign = s == kLeft ? -1.0f : 1.0f;
    for (int k = 0; k < shape.count; ++k) {
      const Frame fr = frames.at(shape.t[k]);
      const float len = shape.length[k] * shape.side_scale[s] * rachis_length;
      const float lift = shape.lift[k] * kRadians;
      Cubic3& cb = pose.barbs[s][k];
      cb[0] = bezier_eval(pose.rachis, shape.t[k]);
      for (int j = 1; j < 4; ++j) {
        // Direction of the j-th third: the angle from the tangent closes by
        // the curl as the barb goes out.
        const float a = (shape.angle[k] - shape.curl[k] * (float(j) - 0.5f) / 3.0f) * kRadians;
        const glm::vec3 in_plane = std::cos(a) * fr.tangent + sign * std::sin(a) * fr.side;
        const glm::vec3 d = std::cos(lift) * in_plane + std::sin(lift) * fr.up;
        cb[j] = cb[j - 1] + d * (len / 3.0f);
      }
    }
  }
}

FEATHERS_NAMESPACE_END
}  // namespace feathers
