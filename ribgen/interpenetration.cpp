#include "feathers/interpenetration.h"

#include "feathers/expand.h"

#include <glm/geometric.hpp>
#include <nanoflann.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <utility>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

namespace {

/// nanoflann's view of a vector of points.
struct PointCloud {
  const std::vector<glm::vec3>* points = nullptr;
  std::size_t kdtree_get_point_count() const { return points->size(); }
  float kdtree_get_pt(std::size_t i, std::size_t dim) const { return (*points)[i][int(dim)]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};

using KdTree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, PointCloud>,
                                                   PointCloud, 3, std::uint32_t>;
constexpr std::size_t kLeafSize = 16;

/// A radius search that reports, for one query, whether it meets any point of
/// another feather and whether it meets one of a feather on top of its own;
/// it stops at the first of the latter.
struct CloseQuery {
  float radius2;
  std::uint32_t self;                      ///< the query's feather (sorted index)
  const std::vector<std::uint32_t>* owner;  ///< feather of every point
  const std::vector<std::uint64_t>* ids;   ///< id of every feather
  const std::vector<glm::vec3>* roots;
  const std::vector<glm::vec3>* dirs;
  bool close = false;
  bool under = false;

  std::size_t size() const { return close ? 1u : 0u; }
  bool full() const { return true; }
  float worstDist() const { return radius2; }

  /// Whether feather a lies on top of feather b (see the header).
  bool on_top(std::uint32_t a, std::uint32_t b) const {
    const glm::vec3 d = (*roots)[b] - (*roots)[a];
    const glm::vec3 axis = (*dirs)[a] + (*dirs)[b];
    const float s = d.x * axis.x + d.y * axis.y + d.z * axis.z;
    if (s > 0.0f) return true;
    if (s < 0.0f) return false;
    return (*ids)[a] < (*ids)[b];
  }

  bool addPoint(float dist2, std::uint32_t index) {
    if (!(dist2 < radius2)) return true;
    const std::uint32_t other = (*owner)[index];
    if ((*ids)[other] == (*ids)[self]) return true;
    close = true;
    if (on_top(other, self)) {
      under = true;
      return false;
    }
    return true;
  }
};

glm::vec3 chord_direction(const FeatherPose& p) {
  const glm::vec3 d = p.rachis[3] - p.rachis[0];
  const float l2 = glm::dot(d, d);
  return l2 > 0.0f ? d / std::sqrt(l2) : glm::vec3(0.0f);
}

}  // namespace

float default_distance(const std::vector<Feather>& feathers) {
  std::vector<float> lengths;
  for (const Feather& f : feathers) {
    if (f.poses.empty()) continue;
    const FeatherPose& p = f.poses.front();
    for (int s = 0; s < 2; ++s) {
      const int count = std::clamp(f.params[std::size_t(s)].count, 0, Limits::kMaxControlBarbs);
      for (int k = 0; k < count; ++k) {
        const float l = bezier_arc_length(p.barbs[std::size_t(s)][std::size_t(k)]);
        if (l > 0.0f && std::isfinite(l)) lengths.push_back(l);
      }
    }
  }
  if (lengths.empty()) return 0.0f;
  const std::size_t mid = lengths.size() / 2;
  std::nth_element(lengths.begin(), lengths.begin() + std::ptrdiff_t(mid), lengths.end());
  return kDefaultInterpenetrationFraction * lengths[mid];
}

InterpenetrationStats resolve_interpenetration(std::vector<Feather>& feathers,
                                               const InterpenetrationOptions& options) {
  InterpenetrationStats stats;
  if (feathers.empty()) return stats;
  const float distance = options.distance;
  if (!(distance > 0.0f) || !std::isfinite(distance)) return stats;
  const float radius2 = distance * distance;
  const float step = std::clamp(std::isfinite(options.step) ? options.step : 0.0f, 0.0f, 1.0f);
  const int iterations = std::max(options.iterations, 0);
  const int max_between = std::clamp(options.max_between, 0, kMaxBetweenBarbs);

  // The canonical order, by id. Every decision below is a predicate of one
  // point's neighbourhood, so not even duplicate ids make the result depend
  // on the input order.
  std::vector<std::uint32_t> order(feathers.size());
  std::iota(order.begin(), order.end(), 0u);
  std::stable_sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
    return feathers[a].id < feathers[b].id;
  });

  std::vector<std::uint64_t> ids(order.size());
  std::vector<glm::vec3> roots(order.size()), dirs(order.size());
  std::size_t max_poses = 0;
  for (std::size_t i = 0; i < order.size(); ++i) {
    const Feather& f = feathers[order[i]];
    ids[i] = f.id;
    if (!f.poses.empty()) {
      roots[i] = f.poses.front().rachis[0];
      dirs[i] = chord_direction(f.poses.front());
    }
    max_poses = std::max(max_poses, f.poses.size());
  }

  // One barb of the search: a control barb (u == 0) or one in between
  // control barbs lo and lo + 1 at fraction u; hits on it count against the
  // control barbs `a` and `b` (the nearer of the two, both at u == 1/2).
  struct Row {
    std::uint32_t feather;  ///< index into the sorted order
    std::uint32_t first;    ///< the side's first control barb in `control`
    std::uint8_t lo, a, b;
    float u;
  };
  std::vector<Cubic3> control;         // every control barb of the sample
  std::vector<std::uint32_t> home;     // feather and side of each: 2 * feather + side
  std::vector<std::uint8_t> home_barb; // k of each
  std::vector<Row> rows;
  std::vector<glm::vec3> points;       // rows' CVs, 4 per row
  std::vector<std::uint32_t> owner;    // feather of each point
  std::vector<std::uint8_t> close, move, moved;  // per control CV: 4 per control barb

  for (std::size_t pose = 0; pose < max_poses; ++pose) {
    control.clear();
    home.clear();
    home_barb.clear();
    rows.clear();
    for (std::uint32_t i = 0; i < order.size(); ++i) {
      const Feather& f = feathers[order[i]];
      if (pose >= f.poses.size()) continue;
      const FeatherPose& p = f.poses[pose];
      for (int s = 0; s < 2; ++s) {
        const int count = std::clamp(f.params[std::size_t(s)].count, 0, Limits::kMaxControlBarbs);
        const std::uint32_t first = std::uint32_t(control.size());
        for (int k = 0; k < count; ++k) {
          control.push_back(p.barbs[std::size_t(s)][std::size_t(k)]);
          home.push_back(2u * i + std::uint32_t(s));
          home_barb.push_back(std::uint8_t(k));
        }
        for (int k = 0; k < count; ++k) {
          const std::uint8_t kk = std::uint8_t(k);
          rows.push_back({i, first, kk, kk, kk, 0.0f});
          if (k + 1 == count) break;
          // In-between barbs no further apart than `distance` at any CV.
          float gap = 0.0f;
          for (std::size_t j = 0; j < 4; ++j)
            gap = std::max(gap, glm::length(control[first + kk + 1u][j] - control[first + kk][j]));
          const int between =
              std::min(max_between, std::max(0, int(std::ceil(gap / distance)) - 1));
          for (int m = 1; m <= between; ++m) {
            const float u = float(m) / float(between + 1);
            const std::uint8_t a = u <= 0.5f ? kk : std::uint8_t(kk + 1);
            const std::uint8_t b = u < 0.5f ? kk : std::uint8_t(kk + 1);
            rows.push_back({i, first, kk, a, b, u});
          }
        }
      }
    }
    if (rows.empty()) continue;
    close.assign(4 * control.size(), 0);
    move.assign(4 * control.size(), 0);
    moved.assign(4 * control.size(), 0);
    points.resize(4 * rows.size());
    owner.resize(4 * rows.size());

    PointCloud cloud{&points};
    for (int round = 0;; ++round) {
      for (std::size_t r = 0; r < rows.size(); ++r) {
        const Row& row = rows[r];
        const Cubic3& lo = control[row.first + row.lo];
        for (std::size_t j = 0; j < 4; ++j) {
          glm::vec3 q = lo[j];
          if (row.u != 0.0f) q += row.u * (control[row.first + row.lo + 1u][j] - lo[j]);
          points[4 * r + j] = q;
          owner[4 * r + j] = row.feather;
        }
      }
      KdTree tree(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(kLeafSize));
      std::fill(close.begin(), close.end(), std::uint8_t(0));
      std::fill(move.begin(), move.end(), std::uint8_t(0));
      for (std::size_t r = 0; r < rows.size(); ++r) {
        const Row& row = rows[r];
        for (std::size_t j = 1; j < 4; ++j) {
          CloseQuery q{radius2, row.feather, &owner, &ids, &roots, &dirs};
          const glm::vec3& at = points[4 * r + j];
          const float query[3] = {at.x, at.y, at.z};
          tree.findNeighbors(q, query, nanoflann::SearchParams(32, 0.0f, false));
          if (!q.close) continue;
          const std::size_t ca = 4 * (row.first + row.a) + j, cb = 4 * (row.first + row.b) + j;
          close[ca] = close[cb] = 1;
          if (q.under) move[ca] = move[cb] = 1;
        }
      }
      const std::size_t n_close = std::size_t(std::count(close.begin(), close.end(), 1));
      const std::size_t n_move = std::size_t(std::count(move.begin(), move.end(), 1));
      if (round == 0) stats.close_before += n_close;
      if (round == iterations || n_move == 0 || step == 0.0f) {
        stats.close_after += n_close;
        break;
      }
      // Jacobi: every decision above came from the same snapshot.
      for (std::size_t c = 0; c < move.size(); ++c) {
        if (!move[c]) continue;
        Cubic3& barb = control[c / 4];
        glm::vec3& p = barb[c % 4];
        const glm::vec3 before = p;
        p = before + step * (barb[0] - before);
        if (p != before) moved[c] = 1;
      }
    }

    // Write back.
    for (std::size_t c = 0; c < control.size(); ++c) {
      const std::uint32_t fs = home[c];
      feathers[order[fs / 2]].poses[pose].barbs[fs % 2][home_barb[c]] = control[c];
      for (std::size_t j = 1; j < 4; ++j) stats.moved += moved[4 * c + j];
    }
  }
  return stats;
}

namespace {

/// Closest distance squared between segments [p0, p1] and [q0, q1]
/// (Ericson, Real-Time Collision Detection, 5.1.9), in double precision.
double segment_distance2(const glm::dvec3& p0, const glm::dvec3& p1, const glm::dvec3& q0,
                         const glm::dvec3& q1) {
  const glm::dvec3 d1 = p1 - p0, d2 = q1 - q0, r = p0 - q0;
  const double a = glm::dot(d1, d1), e = glm::dot(d2, d2), f = glm::dot(d2, r);
  constexpr double kEps = 1e-300;
  double s = 0.0, t = 0.0;
  if (a <= kEps && e <= kEps) {
    // Both points.
  } else if (a <= kEps) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = glm::dot(d1, r);
    if (e <= kEps) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = glm::dot(d1, d2);
      const double denom = a * e - b * b;
      s = denom > 0.0 ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0.0) {
        t = 0.0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1.0) {
        t = 1.0;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  const glm::dvec3 delta = (p0 + s * d1) - (q0 + t * d2);
  return glm::dot(delta, delta);
}

}  // namespace

std::size_t count_close_pairs(const std::vector<Feather>& feathers, float distance,
                              float detail) {
  if (!(distance > 0.0f) || !std::isfinite(distance) || feathers.empty()) return 0;
  constexpr int kSegments = 4;

  std::size_t max_poses = 0;
  for (const Feather& f : feathers) max_poses = std::max(max_poses, f.poses.size());

  // Every barb of every feather, per sample, as polyline vertices.
  struct Polylines {
    std::vector<glm::vec3> a, b;        // segment ends
    std::vector<std::uint32_t> owner;   // feather index
  };
  std::vector<Polylines> per_pose(max_poses);
  Expansion ex;
  for (std::uint32_t fi = 0; fi < feathers.size(); ++fi) {
    const Feather& f = feathers[fi];
    if (f.poses.empty()) continue;
    FeatherSet set;
    set.times.resize(f.poses.size());
    for (std::size_t i = 0; i < set.times.size(); ++i) set.times[i] = float(i);
    set.feathers.push_back(f);
    expand(set, control_bound(set), detail, ex);
    for (std::size_t pose = 0; pose < ex.barbs.P.size(); ++pose) {
      const std::vector<float>& P = ex.barbs.P[pose];
      Polylines& out = per_pose[pose];
      for (int c = 0; c < ex.barbs.curves; ++c) {
        Cubic3 cubic;
        for (std::size_t j = 0; j < 4; ++j) {
          const std::size_t o = std::size_t(c) * 12u + j * 3u;
          cubic[j] = glm::vec3(P[o], P[o + 1], P[o + 2]);
        }
        glm::vec3 prev = cubic[0];
        for (int k = 1; k <= kSegments; ++k) {
          const glm::vec3 next = bezier_eval(cubic, float(k) / float(kSegments));
          out.a.push_back(prev);
          out.b.push_back(next);
          out.owner.push_back(fi);
          prev = next;
        }
      }
    }
  }

  const double limit2 = double(distance) * double(distance);
  std::size_t pairs = 0;
  std::vector<glm::vec3> mids;
  std::vector<std::pair<std::uint32_t, float>> hits;
  for (const Polylines& poly : per_pose) {
    const std::size_t n = poly.a.size();
    if (n == 0) continue;
    mids.resize(n);
    float longest = 0.0f;
    for (std::size_t i = 0; i < n; ++i) {
      mids[i] = 0.5f * (poly.a[i] + poly.b[i]);
      longest = std::max(longest, glm::length(poly.b[i] - poly.a[i]));
    }
    PointCloud cloud{&mids};
    KdTree tree(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(kLeafSize));
    // Two segments within `distance` have midpoints at most distance plus
    // half of each segment's length apart; a little slack covers rounding.
    const float radius = (distance + longest) * 1.0001f;
    for (std::size_t i = 0; i < n; ++i) {
      const float query[3] = {mids[i].x, mids[i].y, mids[i].z};
      tree.radiusSearch(query, radius * radius, hits, nanoflann::SearchParams(32, 0.0f, false));
      const std::uint64_t id = feathers[poly.owner[i]].id;
      for (const auto& h : hits) {
        const std::size_t j = h.first;
        if (j <= i || feathers[poly.owner[j]].id == id) continue;
        if (segment_distance2(glm::dvec3(poly.a[i]), glm::dvec3(poly.b[i]), glm::dvec3(poly.a[j]),
                              glm::dvec3(poly.b[j])) < limit2)
          ++pairs;
      }
    }
  }
  return pairs;
}

FEATHERS_NAMESPACE_END
}  // namespace feathers
