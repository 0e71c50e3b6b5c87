#include "feathers/barb_solver.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

namespace {

constexpr int kMaxIterations = 8;

int barb_count(const Feather& f, int side) {
  return std::clamp(f.params[std::size_t(side)].count, 0, Limits::kMaxControlBarbs);
}

// The distance pushed to: the offset and a margin of a few ulps of the point,
// so that rounding does not leave a pushed CV a hair short of it.
float target_distance(float offset, const glm::vec3& p) {
  const float m = std::max({std::fabs(p.x), std::fabs(p.y), std::fabs(p.z), std::fabs(offset)});
  return offset + 4e-6f * m;
}

// Pushes p out to `offset`, starting from its closest hit h and whether it
// is inside (h is left at the last hit); returns whether it is inside the
// skin at the end, and sets `settled` to whether it is at least the offset
// outside there.
bool push_out(glm::vec3& p, const SkinQuery& skin, float offset, ClosestHit& h, bool in,
              bool& settled) {
  settled = false;
  for (int iter = 0;; ++iter) {
    const float sd = in ? -h.distance : h.distance;
    settled = sd >= offset;
    if (settled || iter == kMaxIterations) break;
    // The signed distance grows along g (away from the closest point outside,
    // toward it inside); along the normal n it grows by about dot(n, g) per unit.
    float cosine = 1.0f;
    if (h.distance > 0.0f) {
      const glm::vec3 g = (p - h.point) * ((in ? -1.0f : 1.0f) / h.distance);
      cosine = std::clamp(glm::dot(h.normal, g), 0.25f, 1.0f);
    }
    p += ((target_distance(offset, p) - sd) / cosine) * h.normal;
    h = skin.closest(p, in, h.triangle);
  }
  return in;
}

void check_finite(const glm::vec3& p) {
  if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
    throw std::invalid_argument("solve_barbs: a non-finite CV");
}

}  // namespace

BarbSolverStats solve_barbs(Feather& f, const SkinQuery& skin, float offset,
                            BarbSolverMemo* memo) {
  if (!std::isfinite(offset)) throw std::invalid_argument("solve_barbs: a non-finite offset");
  BarbSolverStats stats;
  for (std::size_t pi = 0; pi < f.poses.size(); ++pi) {
    FeatherPose& pose = f.poses[pi];
    BarbSolverMemo* m = memo ? &memo[pi] : nullptr;
    const bool recall = m && m->valid && m->offset == offset;
    if (m && !recall) {
      m->valid = false;  // until every entry holds this offset's answer
      m->offset = offset;
    }
    // Each query starts from the triangle closest to the last point: the
    // same answers, found faster.
    int hint = -1;
    for (std::size_t i = 0; i < 3; ++i) {
      const glm::vec3& p = pose.rachis[i + 1];
      check_finite(p);
      ++stats.rachis_cvs;
      bool in = false;
      if (recall && p == m->rachis[i])
        in = m->rachis_in[i] != 0;
      else
        hint = skin.closest(p, in, hint).triangle;
      if (m) {
        m->rachis[i] = p;
        m->rachis_in[i] = in ? 1 : 0;
      }
      if (in) ++stats.rachis_inside;
    }
    for (int side = 0; side < 2; ++side) {
      for (int k = 0; k < barb_count(f, side); ++k) {
        Cubic3& barb = pose.barbs[std::size_t(side)][std::size_t(k)];
        glm::vec3 carry(0.0f);
        bool carrying = false;
        for (std::size_t i = 1; i < 4; ++i) {
          const glm::vec3 original = barb[i];
          check_finite(original);
          ++stats.cvs;
          glm::vec3* left = m ? &m->cvs[std::size_t(side)][std::size_t(k)][i - 1] : nullptr;
          std::uint8_t* found = m ? &m->state[std::size_t(side)][std::size_t(k)][i - 1] : nullptr;
          // Where the last solve left it, settled: the same answer again.
          if (recall && !carrying && original == *left && (*found & BarbSolverMemo::kSettled)) {
            if (*found & BarbSolverMemo::kInside) ++stats.inside_before, ++stats.inside_after;
            continue;
          }
          glm::vec3 p = original;
          bool in = false;
          ClosestHit h = skin.closest(p, in, hint);
          if (in) ++stats.inside_before;
          if (carrying) {
            p += carry;
            h = skin.closest(p, in, h.triangle);
          }
          bool settled = false;
          in = push_out(p, skin, offset, h, in, settled);
          hint = h.triangle;
          if (m) {
            *left = p;
            *found = std::uint8_t((in ? BarbSolverMemo::kInside : 0) |
                                  (settled ? BarbSolverMemo::kSettled : 0));
          }
          if (in) ++stats.inside_after;
          if (p != original) {
            ++stats.moved;
            barb[i] = p;
            carry = p - original;
            carrying = true;
          }
        }
      }
    }
    if (m) m->valid = true;
  }
  return stats;
}

std::size_t count_cvs_inside(const Feather& f, const SkinQuery& skin) {
  std::size_t n = 0;
  for (const FeatherPose& pose : f.poses)
    for (int side = 0; side < 2; ++side)
      for (int k = 0; k < barb_count(f, side); ++k)
        for (std::size_t i = 1; i < 4; ++i)
          if (skin.inside(pose.barbs[std::size_t(side)][std::size_t(k)][i])) ++n;
  return n;
}

FEATHERS_NAMESPACE_END
}  // namespace feathers
