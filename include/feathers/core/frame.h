// A rotation-minimising frame along a cubic Bezier rachis.
//
// The frame is propagated from the root by the double-reflection method
// (Wang, Juettler, Zheng and Liu, "Computation of rotation minimizing frames",
// ACM TOG 2008) at kSamples + 1 uniform parameters. Between two samples the
// "up" vector is interpolated and re-orthogonalised against the exact tangent,
// so frame_at(t) is a continuous function of t alone: a barb at parameter t
// gets the same frame whatever the level of detail.
#pragma once

#include "feathers/core/bezier.h"

#include <glm/vec3.hpp>
#include <glm/geometric.hpp>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

/// An orthonormal, right-handed frame: side = cross(up, tangent).
struct Frame {
  glm::vec3 side;
  glm::vec3 up;
  glm::vec3 tangent;

  /// Local (side, up, tangent) coordinates to a direction in object space.
  glm::vec3 to_world(const glm::vec3& l) const { return l.x * side + l.y * up + l.z * tangent; }
  /// Object-space direction to local coordinates (the transpose).
  glm::vec3 to_local(const glm::vec3& d) const {
    return {glm::dot(d, side), glm::dot(d, up), glm::dot(d, tangent)};
  }
};

/// Any unit vector perpendicular to the unit vector n.
inline glm::vec3 any_perpendicular(const glm::vec3& n) {
  const glm::vec3 a = std::fabs(n.x) < 0.6f ? glm::vec3(1, 0, 0)
                      : std::fabs(n.y) < 0.6f ? glm::vec3(0, 1, 0)
                                               : glm::vec3(0, 0, 1);
  return glm::normalize(a - glm::dot(a, n) * n);
}

/// The unit tangent of a cubic at t, robust where the derivative vanishes
/// (coincident control points at an end): falls back to the next difference
/// and finally to the chord. Requires a control polygon longer than about
/// 1e-9 (feathers refuse rachises shorter than Limits::kMinRachisLength).
inline glm::vec3 bezier_unit_tangent(const Cubic3& c, float t) {
  glm::vec3 d = bezier_derivative(c, t);
  float len2 = glm::dot(d, d);
  if (len2 > 1e-20f) return d * (1.0f / std::sqrt(len2));
  d = t < 0.5f ? c[2] - c[0] : c[3] - c[1];
  len2 = glm::dot(d, d);
  if (len2 > 1e-20f) return d * (1.0f / std::sqrt(len2));
  d = c[3] - c[0];
  len2 = glm::dot(d, d);
  if (len2 > 1e-20f) return d * (1.0f / std::sqrt(len2));
  return glm::vec3(0, 0, 1);
}

/// Rotation-minimising frames sampled along a rachis.
class RachisFrames {
 public:
  static constexpr int kSamples = 16;

  RachisFrames() = default;

  /// Propagate from the root. `up_hint` (usually the skin normal at the
  /// root) fixes the frame's roll at t = 0; it is projected perpendicular to
  /// the root tangent, with a fallback when the two are parallel.
  RachisFrames(const Cubic3& rachis, const glm::vec3& up_hint) : rachis_(rachis) {
    glm::vec3 t0 = bezier_unit_tangent(rachis, 0.0f);
    glm::vec3 up = up_hint - glm::dot(up_hint, t0) * t0;
    const float l2 = glm::dot(up, up);
    up = l2 > 1e-12f ? up * (1.0f / std::sqrt(l2)) : any_perpendicular(t0);
    glm::vec3 x0 = rachis[0];
    up_[0] = up;
    for (int i = 1; i <= kSamples; ++i) {
      const float t = float(i) / float(kSamples);
      const glm::vec3 x1 = bezier_eval(rachis, t);
      const glm::vec3 t1 = bezier_unit_tangent(rachis, t);
      // First reflection, in the plane bisecting x0 x1.
      const glm::vec3 v1 = x1 - x0;
      const float c1 = glm::dot(v1, v1);
      glm::vec3 rl = up, tl = t0;
      if (c1 > 1e-24f) {
        rl = up - (2.0f / c1) * glm::dot(v1, up) * v1;
        tl = t0 - (2.0f / c1) * glm::dot(v1, t0) * v1;
      }
      // Second reflection maps the reflected tangent onto the new tangent.
      const glm::vec3 v2 = t1 - tl;
      const float c2 = glm::dot(v2, v2);
      glm::vec3 r = c2 > 1e-24f ? rl - (2.0f / c2) * glm::dot(v2, rl) * v2 : rl;
      r -= glm::dot(r, t1) * t1;
      const float r2 = glm::dot(r, r);
      up = r2 > 1e-12f ? r * (1.0f / std::sqrt(r2)) : any_perpendicular(t1);
      up_[i] = up;
      x0 = x1;
      t0 = t1;
    }
  }

  const Cubic3& rachis() const { return rachis_; }

  /// The frame at parameter t in [0, 1].
  Frame at(float t) const { return at(t, bezier_unit_tangent(rachis_, t)); }

  /// The frame at t given the unit tangent there (saves its evaluation).
  Frame at(float t, const glm::vec3& tangent) const {
    const float x = t * float(kSamples);
    int k = int(x);
    k = k < 0 ? 0 : (k > kSamples - 1 ? kSamples - 1 : k);
    const float f = x - float(k);
    glm::vec3 up = (1.0f - f) * up_[k] + f * up_[k + 1];
    up -= glm::dot(up, tangent) * tangent;
    float l2 = glm::dot(up, up);
    if (!(l2 > 1e-12f)) {
      up = up_[k] - glm::dot(up_[k], tangent) * tangent;
      l2 = glm::dot(up, up);
      if (!(l2 > 1e-12f)) {
        up = any_perpendicular(tangent);
        l2 = 1.0f;
      }
    }
    up *= 1.0f / std::sqrt(l2);
    return Frame{glm::cross(up, tangent), up, tangent};
  }

  /// The sampled up vectors, for tests.
  const glm::vec3& sample_up(int i) const { return up_[i]; }

 private:
  Cubic3 rachis_{};
  glm::vec3 up_[kSamples + 1]{};
};

FEATHERS_NAMESPACE_END
}  // namespace feathers
