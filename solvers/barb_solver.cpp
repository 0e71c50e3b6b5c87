#include "feathers/solvers/barb_solver.h"

#include "feathers/core/expand.h"
#include "feathers/core/scratch.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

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

namespace {

constexpr int kEmittedRounds = 24;
constexpr float kMaxMoveFraction = 0.5f;

/// The largest rise asked of each control-barb CV (1..3) of one pose, and
/// the move of each rachis CV (1..3).
struct PoseMoves {
  std::array<std::array<std::array<glm::vec3, 3>, Limits::kMaxControlBarbs>, 2> rise{};
  std::array<glm::vec3, 3> rachis{};
  bool any = false;
};

void ask(glm::vec3& at, const glm::vec3& v) {
  if (glm::dot(v, v) > glm::dot(at, at)) at = v;
}

/// A CV known to lie at least `outside` outside the skin (0: nothing
/// known), which certifies the CVs near it: the distance to the boundary of
/// a union of closed shells falls by at most the distance moved, so a point
/// q is outside by at least outside - |q - point|. Each certificate passed on
/// keeps 90% of what it knew, so that a chain of them ends in a query.
struct Certifier {
  glm::vec3 point{0.0f};
  float outside = 0.0f;
  int hint = -1;
  float at(const glm::vec3& q) const {
    return outside > 0.0f ? 0.9f * outside - glm::distance(q, point) : 0.0f;
  }
};

struct ScanCounts {
  std::size_t cvs = 0, inside = 0, queries = 0;
};

/// The move that takes a CV inside, whose closest point is h, `amount`
/// beyond the skin: along the normal there, or, where that normal leads
/// under the feather (out of a thin part's far face, or down from a part
/// lying over the feather toward the skin it grows from, where there is no
/// room), along the feather's skin normal `up`, the way it grows.
glm::vec3 way_out(const ClosestHit& h, const glm::vec3& up, float amount) {
  return amount * (glm::dot(h.normal, up) < 0.0f ? up : h.normal);
}

/// One pass over the CVs of an expansion of f alone: finds those inside the
/// skin of their pose and, when `moves` is given, what they ask of the
/// rachis and the control barbs to rise `target` outside (times `boost`).
void scan(const Feather& f, const Expansion& ex, const SkinQuery* skins, float target, float boost,
          ScanCounts& counts, std::vector<PoseMoves>* moves, int only) {
  const int nv = ex.barbs.vertices_per_curve(), nvar = ex.barbs.varying_per_curve();
  const int segments = ex.barbs.segments;
  const BarbRange& range = ex.ranges.at(0);
  std::vector<Certifier> column(static_cast<std::size_t>(nv));
  for (std::size_t k = 0; k < ex.barbs.P.size() && k < f.poses.size(); ++k) {
    if (only >= 0 && k != std::size_t(only)) continue;
    const SkinQuery& skin = skins[k];
    PoseMoves* pm = moves ? &(*moves)[k] : nullptr;
    int hint = -1;
    const std::vector<float>& R = ex.rachis.P[k];
    for (std::size_t i = 1; i < 4; ++i) {
      const glm::vec3 p(R[3 * i], R[3 * i + 1], R[3 * i + 2]);
      bool in = false;
      const ClosestHit h = skin.closest(p, in, hint);
      hint = h.triangle;
      ++counts.queries;
      ++counts.cvs;
      if (!in) continue;
      ++counts.inside;
      if (pm) {
        ask(pm->rachis[i - 1], way_out(h, f.poses[k].skin_normal, boost * (target + h.distance)));
        pm->any = true;
      }
    }
    const std::vector<float>& P = ex.barbs.P[k];
    const std::size_t first = range.first, end = first + std::size_t(range.left + range.right);
    for (std::size_t c = first; c < end; ++c) {
      const int side = c - first < std::size_t(range.left) ? kLeft : kRight;
      if (c == first || c == first + std::size_t(range.left))
        std::fill(column.begin(), column.end(), Certifier{});
      // The control barbs around the barb's rachis parameter.
      const ControlParams& cp = f.params[std::size_t(side)];
      const float t = ex.barbs.t[c * std::size_t(nvar)];
      int m = 0;
      while (m + 2 < cp.count && cp.t[std::size_t(m + 1)] <= t) ++m;
      const float span = cp.t[std::size_t(m + 1)] - cp.t[std::size_t(m)];
      const float w =
          span > 0.0f ? std::clamp((t - cp.t[std::size_t(m)]) / span, 0.0f, 1.0f) : 0.0f;
      const float norm = (1.0f - w) * (1.0f - w) + w * w;
      Certifier along;  // the barb's last CV
      for (int j = 1; j < nv; ++j) {
        const float* q = &P[(c * std::size_t(nv) + std::size_t(j)) * 3];
        const glm::vec3 p(q[0], q[1], q[2]);
        ++counts.cvs;
        // Certified by the CV of the same rank on the last barb of the side,
        // or by the last CV of this barb.
        Certifier& cert = column[std::size_t(j)];
        const float known = std::max(cert.at(p), along.at(p));
        if (known > 0.0f) {
          const int h = cert.hint;
          cert = along = {p, known, h};
          continue;
        }
        bool in = false;
        const ClosestHit h = skin.closest(p, in, cert.hint >= 0 ? cert.hint : hint);
        ++counts.queries;
        hint = h.triangle;
        cert = along = {p, in ? 0.0f : h.distance, h.triangle};
        if (!in) continue;
        ++counts.inside;
        if (!pm) continue;
        // The control CV of the same rank (of the 4), which carries those beyond it.
        const int rank = segments == 1 ? j : std::clamp((j + 2) / 4, 1, 3);
        const glm::vec3 need = way_out(h, f.poses[k].skin_normal, boost * (target + h.distance));
        auto& rise = pm->rise[std::size_t(side)];
        ask(rise[std::size_t(m)][std::size_t(rank - 1)], ((1.0f - w) / norm) * need);
        ask(rise[std::size_t(m + 1)][std::size_t(rank - 1)], (w / norm) * need);
        pm->any = true;
      }
    }
  }
}

/// How far each CV has moved in one solve, per pose: the rachis's 1..3 and
/// every control barb's 1..3.
struct Moved {
  std::array<float, 3> rachis{};
  std::array<std::array<std::array<float, 3>, Limits::kMaxControlBarbs>, 2> barbs{};
};

/// v shortened so that `moved` plus its length stays within `budget`;
/// `moved` grows by what is taken.
glm::vec3 within(const glm::vec3& v, float& moved, float budget) {
  const float length = glm::length(v);
  const float room = std::max(budget - moved, 0.0f);
  const glm::vec3 out = length > room ? v * (room / length) : v;
  moved += std::min(length, room);
  return out;
}

/// Applies one round's moves: the rachis CVs, every control barb carried by
/// its root's move on the rachis, then the rises of the control barbs' CVs
/// (each carrying those beyond it on its barb); no CV's own moves in all
/// rounds together go past `budget`.
void apply_moves(Feather& f, const std::vector<PoseMoves>& moves, std::vector<Moved>& moved,
                 float budget) {
  for (std::size_t k = 0; k < moves.size() && k < f.poses.size(); ++k) {
    const PoseMoves& pm = moves[k];
    if (!pm.any) continue;
    FeatherPose& pose = f.poses[k];
    const bool rachis_moves = pm.rachis[0] != glm::vec3(0.0f) || pm.rachis[1] != glm::vec3(0.0f) ||
                              pm.rachis[2] != glm::vec3(0.0f);
    std::array<glm::vec3, 3> rachis_move;
    for (std::size_t i = 0; i < 3; ++i) {
      rachis_move[i] = within(pm.rachis[i], moved[k].rachis[i], budget);
      pose.rachis[i + 1] += rachis_move[i];
    }
    for (int side = 0; side < 2; ++side) {
      for (int m = 0; m < barb_count(f, side); ++m) {
        Cubic3& barb = pose.barbs[std::size_t(side)][std::size_t(m)];
        if (rachis_moves) {
          const float t = f.params[std::size_t(side)].t[std::size_t(m)], u = 1.0f - t;
          const glm::vec3 root = 3.0f * u * u * t * rachis_move[0] +
                                 3.0f * u * t * t * rachis_move[1] + t * t * t * rachis_move[2];
          for (glm::vec3& cv : barb) cv += root;
        }
        glm::vec3 carry(0.0f);
        for (std::size_t i = 0; i < 3; ++i) {
          ask(carry, within(pm.rise[std::size_t(side)][std::size_t(m)][i],
                            moved[k].barbs[std::size_t(side)][std::size_t(m)][i], budget));
          barb[i + 1] += carry;
        }
      }
    }
  }
}

/// An expansion and the one-feather set it expands, kept per thread so
/// that the solves of a frame reuse their memory.
struct AloneScratch {
  FeatherSet set;
  Expansion ex;
};

/// f alone as a set, every pose at its own time, expanded at full detail
/// (at most `sparse` barbs on its longer side, when positive). `set` is
/// scratch: whatever it held is replaced.
void expand_alone(const Feather& f, int segments, FeatherSet& set, Expansion& ex, int sparse = 0) {
  set.feathers.resize(1);
  set.feathers[0] = f;
  if (sparse > 0) {
    const int full = std::max(full_barb_count(f, kLeft), full_barb_count(f, kRight));
    if (full > sparse) set.feathers[0].barb_density *= float(sparse) / float(full);
  }
  set.times.resize(f.poses.size());
  for (std::size_t i = 0; i < set.times.size(); ++i) set.times[i] = float(i);
  ExpandOptions o;
  o.barb_segments = segments;
  expand(set, control_bound(set), 1e38f, ex, o);
}

void check_poses(const Feather& f, std::size_t poses) {
  if (poses != f.poses.size())
    throw std::invalid_argument("solve_emitted: " + std::to_string(poses) + " skins for " +
                                std::to_string(f.poses.size()) + " poses");
}

}  // namespace

EmittedSolverStats solve_emitted(Feather& f, const SkinQuery* skins, std::size_t poses,
                                 float offset, bool split_barbs, int only, int sparse) {
  if (!std::isfinite(offset)) throw std::invalid_argument("solve_emitted: a non-finite offset");
  check_poses(f, poses);
  EmittedSolverStats stats;
  const float target = 0.5f * std::max(offset, 0.0f);
  ScratchLease<AloneScratch> scratch;
  FeatherSet& set = scratch.get().set;
  Expansion& ex = scratch.get().ex;
  std::vector<PoseMoves> moves;
  // No CV moves farther, over all rounds, than half the rachis: a
  // barb deep inside another part stays counted rather than stretched.
  std::vector<Moved> moved(poses);
  const float budget = kMaxMoveFraction * bezier_arc_length(f.poses.at(0).rachis);
  for (int round = 0;; ++round) {
    ScanCounts counts;
    moves.assign(poses, PoseMoves{});
    std::vector<PoseMoves>* want = round < kEmittedRounds ? &moves : nullptr;
    // Later rounds ask more, for the barbs that the first rises left inside.
    const float boost = std::min(1.0f + 0.5f * float(round), 3.0f);
    expand_alone(f, split_barbs ? 4 : 1, set, ex, sparse);
    scan(f, ex, skins, target, boost, counts, want, only);
    stats.queries += counts.queries;
    if (round == 0) {
      stats.cvs = counts.cvs;
      stats.inside_before = counts.inside;
    }
    stats.inside_after = counts.inside;
    bool any = false;
    for (const PoseMoves& pm : moves) any = any || pm.any;
    if (!any || !want) break;
    apply_moves(f, moves, moved, budget);
    stats.rounds = round + 1;
  }
  return stats;
}

std::size_t count_emitted_inside(const Feather& f, const SkinQuery* skins, std::size_t poses,
                                 bool split_barbs) {
  check_poses(f, poses);
  ScratchLease<AloneScratch> scratch;
  ScanCounts counts;
  Expansion& ex = scratch.get().ex;
  expand_alone(f, split_barbs ? 4 : 1, scratch.get().set, ex);
  scan(f, ex, skins, 0.0f, 1.0f, counts, nullptr, -1);
  return counts.inside;
}

FEATHERS_NAMESPACE_END
}  // namespace feathers
