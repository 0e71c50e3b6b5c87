#include "feathers/solvers/skin_query.h"

#include "embree_support.h"

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>
#include <tuple>
#include <utility>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

namespace {

void check(RTCDevice device, const char* what) { embree::check(device, "SkinQuery", what); }

// ------------------------------------------------------------ geometry ---

/// What part of a triangle a closest point lies on.
enum Feature : int {
  kFace = 0,
  kVertex0 = 1, kVertex1 = 2, kVertex2 = 3,  // corner k: kVertex0 + k
  kEdge01 = 4, kEdge12 = 5, kEdge20 = 6,     // edge k (from corner k): kEdge01 + k
};

struct TriangleClosest {
  glm::dvec3 point;
  glm::dvec3 bary;
  int feature;
};

TriangleClosest on_vertex(const glm::dvec3& p, int k) {
  glm::dvec3 b(0.0);
  b[k] = 1.0;
  return {p, b, kVertex0 + k};
}

// A point on edge k (corner k to corner k+1) at parameter t in [0, 1].
TriangleClosest on_edge(const glm::dvec3& a, const glm::dvec3& b, int k, double t) {
  if (!(t > 0.0)) return on_vertex(a, k);
  if (!(t < 1.0)) return on_vertex(b, (k + 1) % 3);
  glm::dvec3 bary(0.0);
  bary[k] = 1.0 - t;
  bary[(k + 1) % 3] = t;
  return {a + t * (b - a), bary, kEdge01 + k};
}

// The closest point of segment ab (edge k) to p.
TriangleClosest closest_on_segment(const glm::dvec3& p, const glm::dvec3& a, const glm::dvec3& b,
                                   int k) {
  const glm::dvec3 ab = b - a;
  const double l2 = glm::dot(ab, ab);
  const double t = l2 > 0.0 ? std::clamp(glm::dot(p - a, ab) / l2, 0.0, 1.0) : 0.0;
  return on_edge(a, b, k, t);
}

// Ericson, Real-Time Collision Detection, 5.1.5: the Voronoi regions of the
// vertices, then the edges, then the face. A degenerate triangle (no face
// region) falls back to the closest of its three edges.
TriangleClosest closest_on_triangle(const glm::dvec3& p, const glm::dvec3& a, const glm::dvec3& b,
                                    const glm::dvec3& c) {
  const glm::dvec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = glm::dot(ab, ap), d2 = glm::dot(ac, ap);
  if (d1 <= 0.0 && d2 <= 0.0) return on_vertex(a, 0);

  const glm::dvec3 bp = p - b;
  const double d3 = glm::dot(ab, bp), d4 = glm::dot(ac, bp);
  if (d3 >= 0.0 && d4 <= d3) return on_vertex(b, 1);

  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 && d1 - d3 > 0.0) return on_edge(a, b, 0, d1 / (d1 - d3));

  const glm::dvec3 cp = p - c;
  const double d5 = glm::dot(ab, cp), d6 = glm::dot(ac, cp);
  if (d6 >= 0.0 && d5 <= d6) return on_vertex(c, 2);

  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 && d2 - d6 > 0.0)
    return on_edge(c, a, 2, 1.0 - d2 / (d2 - d6));  // edge 2 runs c -> a

  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 && (d4 - d3) + (d5 - d6) > 0.0)
    return on_edge(b, c, 1, (d4 - d3) / ((d4 - d3) + (d5 - d6)));

  const double sum = va + vb + vc;
  if (sum > 0.0 && va >= 0.0 && vb >= 0.0 && vc >= 0.0) {
    const double v = vb / sum, w = vc / sum;
    return {a + v * ab + w * ac, glm::dvec3(1.0 - v - w, v, w), kFace};
  }
  // Degenerate (or rounding pushed every region test the wrong way).
  TriangleClosest best = closest_on_segment(p, a, b, 0);
  double best_d2 = glm::dot(p - best.point, p - best.point);
  for (int k = 1; k < 3; ++k) {
    const TriangleClosest e = k == 1 ? closest_on_segment(p, b, c, 1) : closest_on_segment(p, c, a, 2);
    const double d = glm::dot(p - e.point, p - e.point);
    if (d < best_d2) best = e, best_d2 = d;
  }
  return best;
}

glm::dvec3 unit_or_zero(const glm::dvec3& v) {
  const double l = std::sqrt(glm::dot(v, v));
  return l > 0.0 && std::isfinite(l) ? v / l : glm::dvec3(0.0);
}

}  // namespace

// ----------------------------------------------------------------- Impl ---

struct SkinQuery::Impl {
  Build build = Build::kRefittable;

  std::size_t vertex_count = 0;
  std::vector<glm::vec3> points;  // vertex_count + 1: Embree reads 16 bytes per vertex
  std::vector<unsigned> indices;  // 3 per triangle
  std::vector<glm::vec3> normals;

  // Topology, fixed for the life of the query.
  std::vector<std::array<int, 3>> triangle_edges;  // edge k of triangle t: corner k to k+1
  std::vector<std::array<int, 3>> across;          // the other face of edge k of t (-1: none)
  std::vector<unsigned char> edge_manifold;        // two faces, opposite orientations
  std::vector<unsigned char> vertex_manifold;      // every edge at the vertex manifold
  bool closed = true;

  // The shells: the pieces of the mesh whose triangles are connected through
  // shared vertices, numbered in the order of their lowest triangles, each
  // with its own BVH. A skin of one shell keeps no more than this: its
  // geometry reads `indices` and its triangles are numbered as the mesh's.
  // A skin of several has its triangles in shell order (`order`, each
  // shell's run from begin to end), their indices in that order, which the
  // shells' geometries read, and the shell of every triangle and vertex.
  struct Shell {
    RTCScene scene = nullptr;
    RTCGeometry geometry = nullptr;
    int begin = 0, end = 0;  // its run of `order`
    bool closed = true;      // every edge of it manifold
    // The bounds of its vertices, per frame (several shells only): a box,
    // and the slabs across the box's four diagonals (the least and most of
    // dot(diagonal k, vertex) over the vertices, in double precision), which
    // hold a point inside the shell too.
    glm::vec3 lo{0.0f}, hi{0.0f};
    double diagonal_lo[4] = {0.0, 0.0, 0.0, 0.0}, diagonal_hi[4] = {0.0, 0.0, 0.0, 0.0};
    bool may_hold(const glm::vec3& p) const;
  };
  std::vector<Shell> shells;
  std::vector<int> order;               // several shells only
  std::vector<unsigned> shell_indices;  // 3 per triangle, in shell order
  std::vector<int> triangle_shell, vertex_shell;  // -1: a vertex of no triangle

  // Angle-weighted pseudonormals, per frame.
  std::vector<glm::dvec3> face_normal, edge_normal, vertex_normal;
  // Per triangle and frame, for a lower bound of a point's distance to it:
  // its plane (unit normal n, offset) and the lines of its edges in that
  // plane (unit normal m_k pointing out of the triangle, offset). A point p
  // lies |dot(n, p) - offset| from the plane and, projected on it, at least
  // max_k (dot(m_k, p) - offset_k) outside the triangle. All zero for a
  // degenerate triangle (no bound).
  struct Slab {
    glm::vec4 plane{0.0f};
    glm::vec4 edge[3]{glm::vec4(0.0f), glm::vec4(0.0f), glm::vec4(0.0f)};
  };
  std::vector<Slab> slabs;
  double scale = 1.0;  // largest coordinate magnitude, for the traversal slack

  ~Impl() {
    for (Shell& s : shells) {
      if (s.scene) rtcReleaseScene(s.scene);
      if (s.geometry) rtcReleaseGeometry(s.geometry);
    }
  }

  glm::dvec3 vertex(int t, int k) const {
    return glm::dvec3(points[indices[3 * std::size_t(t) + std::size_t(k)]]);
  }

  void build_topology(const Mesh& mesh);
  void build_shells();
  void bound_shells();
  int shell_of(int t) const { return shells.size() > 1 ? triangle_shell[std::size_t(t)] : 0; }
  void set_frame(const std::vector<glm::vec3>& pts, const std::vector<glm::vec3>& vn);
  void build_bvh();
  void pseudonormals();

  struct Result {
    TriangleClosest c{};
    double d2 = std::numeric_limits<double>::infinity();
    int triangle = -1;
  };
  int walk_toward(const glm::vec3& p, int t) const;
  /// The margin farther() allows a query point for the rounding of its
  /// bound: the traversal's slack and 1e-5 of the point's coordinates.
  static float margin(const RTCPointQuery* q, double slack) {
    return float(slack) + 1e-5f * (std::fabs(q->x) + std::fabs(q->y) + std::fabs(q->z));
  }
  /// Whether slab's triangle is surely farther from the query's point than
  /// a distance d: `reach2` is (d + margin())^2, and the bound less the
  /// margin passes d where the bound's square passes reach2.
  static bool farther(const Slab& slab, const RTCPointQuery* q, float reach2) {
    const auto dot = [q](const glm::vec4& a) { return a.x * q->x + a.y * q->y + a.z * q->z - a.w; };
    const float h = dot(slab.plane), h2 = h * h;
    if (h2 > reach2) return true;  // its plane alone is too far
    const float out = std::max({dot(slab.edge[0]), dot(slab.edge[1]), dot(slab.edge[2]), 0.0f});
    return h2 + out * out > reach2;
  }
  /// One query point's search: the best so far and what culls the rest.
  struct QueryState {
    const Impl* impl;
    glm::dvec3 p;
    double slack;
    Result* result;
    float margin;     // farther()'s, for this point
    float reach2;     // farther()'s, for the best so far
    const int* map;   // the mesh's triangle of each of the shell's (null: the same)
    RTCPointQuery q;  // radius: search_radius() of the best so far
  };
  QueryState start(const glm::vec3& p, Result& r) const;
  void consider(QueryState& s, int t) const;
  void search(QueryState& s, int shell) const;
  template <bool kMapped>
  static bool visit(RTCPointQueryFunctionArguments* args);
  Result query(const glm::vec3& p, int hint = -1) const;
  ClosestHit hit(const glm::vec3& p, const Result& r) const;
  bool is_inside(const glm::vec3& p, const Result& r, const ClosestHit& h) const;
  /// closest() with is_inside: p's nearest point, or that of the closed
  /// shells holding p when its nearest shell does not.
  ClosestHit answer(const glm::vec3& p, bool& in, int hint) const;
};

void SkinQuery::Impl::build_topology(const Mesh& mesh) {
  if (mesh.triangles.empty()) throw std::invalid_argument("SkinQuery: the mesh has no triangles");
  vertex_count = mesh.points.size();
  if (mesh.triangles.size() > std::size_t(std::numeric_limits<int>::max() / 3))
    throw std::invalid_argument("SkinQuery: too many triangles");
  indices.resize(3 * mesh.triangles.size());
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k) {
      const int v = mesh.triangles[t][k];
      if (v < 0 || std::size_t(v) >= vertex_count)
        throw std::invalid_argument("SkinQuery: triangle " + std::to_string(t) + " has vertex " +
                                    std::to_string(v) + " of " + std::to_string(vertex_count));
      indices[3 * t + std::size_t(k)] = unsigned(v);
    }

  // Undirected edges by sorting the directed ones: deterministic, no hashing.
  struct Half {
    unsigned lo, hi;
    int triangle, k;
    bool forward;  // lo -> hi in the triangle's winding
  };
  const std::size_t nt = mesh.triangles.size();
  std::vector<Half> halves;
  halves.reserve(3 * nt);
  for (std::size_t t = 0; t < nt; ++t)
    for (int k = 0; k < 3; ++k) {
      const unsigned a = indices[3 * t + std::size_t(k)], b = indices[3 * t + std::size_t((k + 1) % 3)];
      halves.push_back({std::min(a, b), std::max(a, b), int(t), k, a < b});
    }
  std::sort(halves.begin(), halves.end(), [](const Half& x, const Half& y) {
    return std::tie(x.lo, x.hi, x.triangle, x.k) < std::tie(y.lo, y.hi, y.triangle, y.k);
  });
  triangle_edges.assign(nt, {0, 0, 0});
  across.assign(nt, {-1, -1, -1});
  edge_manifold.clear();
  vertex_manifold.assign(vertex_count, 1);
  for (std::size_t i = 0; i < halves.size();) {
    std::size_t j = i;
    while (j < halves.size() && halves[j].lo == halves[i].lo && halves[j].hi == halves[i].hi) ++j;
    const int e = int(edge_manifold.size());
    const bool ok = j - i == 2 && halves[i].forward != halves[i + 1].forward &&
                    halves[i].lo != halves[i].hi;
    edge_manifold.push_back(ok ? 1 : 0);
    if (!ok) {
      closed = false;
      vertex_manifold[halves[i].lo] = 0;
      vertex_manifold[halves[i].hi] = 0;
    }
    for (std::size_t h = i; h < j; ++h)
      triangle_edges[std::size_t(halves[h].triangle)][std::size_t(halves[h].k)] = e;
    if (j - i == 2) {
      across[std::size_t(halves[i].triangle)][std::size_t(halves[i].k)] = halves[i + 1].triangle;
      across[std::size_t(halves[i + 1].triangle)][std::size_t(halves[i + 1].k)] = halves[i].triangle;
    }
    i = j;
  }
}

void SkinQuery::Impl::build_shells() {
  // Union-find over the vertices, joined by the triangles (by the lower
  // root, with paths halved): the shells do not depend on the order of the
  // joins, and are numbered by their lowest triangles.
  std::vector<unsigned> parent(vertex_count);
  for (std::size_t v = 0; v < vertex_count; ++v) parent[v] = unsigned(v);
  auto find = [&parent](unsigned v) {
    while (parent[v] != v) v = parent[v] = parent[parent[v]];
    return v;
  };
  const std::size_t nt = triangle_edges.size();
  for (std::size_t t = 0; t < nt; ++t)
    for (int k = 1; k < 3; ++k) {
      const unsigned a = find(indices[3 * t]), b = find(indices[3 * t + std::size_t(k)]);
      if (a != b) parent[std::max(a, b)] = std::min(a, b);
    }
  std::vector<int> label(vertex_count, -1);  // of each root
  std::vector<int> of(nt);
  int count = 0;
  for (std::size_t t = 0; t < nt; ++t) {
    int& l = label[find(indices[3 * t])];
    if (l < 0) l = count++;
    of[t] = l;
  }
  shells.assign(std::size_t(count), Shell{});
  if (count == 1) {
    shells[0].end = int(nt);
    shells[0].closed = closed;
    return;
  }
  if (!closed)
    for (std::size_t t = 0; t < nt; ++t)
      for (int k = 0; k < 3; ++k)
        if (!edge_manifold[std::size_t(triangle_edges[t][std::size_t(k)])])
          shells[std::size_t(of[t])].closed = false;
  // Each shell's triangles in a run, in their order in the mesh.
  for (std::size_t t = 0; t < nt; ++t) ++shells[std::size_t(of[t])].end;
  int at = 0;
  for (Shell& sh : shells) {
    sh.begin = at;
    at += sh.end;
    sh.end = sh.begin;
  }
  order.resize(nt);
  shell_indices.resize(3 * nt);
  for (std::size_t t = 0; t < nt; ++t) {
    const int i = shells[std::size_t(of[t])].end++;
    order[std::size_t(i)] = int(t);
    for (int k = 0; k < 3; ++k)
      shell_indices[3 * std::size_t(i) + std::size_t(k)] = indices[3 * t + std::size_t(k)];
  }
  vertex_shell.assign(vertex_count, -1);
  for (std::size_t i = 0; i < indices.size(); ++i) vertex_shell[indices[i]] = of[i / 3];
  triangle_shell = std::move(of);
}

namespace {

/// dot((1, +-1, +-1), p) for diagonal k: the signs of y and z by its bits.
double along_diagonal(int k, const glm::dvec3& p) {
  return p.x + ((k & 1) ? -p.y : p.y) + ((k & 2) ? -p.z : p.z);
}

}  // namespace

void SkinQuery::Impl::bound_shells() {
  if (shells.size() < 2) return;
  const double inf = std::numeric_limits<double>::infinity();
  for (Shell& sh : shells) {
    sh.lo = glm::vec3(std::numeric_limits<float>::infinity());
    sh.hi = -sh.lo;
    for (int k = 0; k < 4; ++k) sh.diagonal_lo[k] = inf, sh.diagonal_hi[k] = -inf;
  }
  for (std::size_t v = 0; v < vertex_count; ++v) {
    const int s = vertex_shell[v];
    if (s < 0) continue;
    Shell& sh = shells[std::size_t(s)];
    sh.lo = glm::min(sh.lo, points[v]);
    sh.hi = glm::max(sh.hi, points[v]);
    const glm::dvec3 q(points[v]);
    for (int k = 0; k < 4; ++k) {
      const double d = along_diagonal(k, q);
      sh.diagonal_lo[k] = std::min(sh.diagonal_lo[k], d);
      sh.diagonal_hi[k] = std::max(sh.diagonal_hi[k], d);
    }
  }
  // The slabs a little wider, for the rounding of a projection (a point
  // inside the shell is inside its vertices' convex hull, within them).
  for (Shell& sh : shells)
    for (int k = 0; k < 4; ++k) {
      const double pad = 1e-6 * scale;
      sh.diagonal_lo[k] -= pad;
      sh.diagonal_hi[k] += pad;
    }
}

bool SkinQuery::Impl::Shell::may_hold(const glm::vec3& p) const {
  if (p.x < lo.x || p.y < lo.y || p.z < lo.z || p.x > hi.x || p.y > hi.y || p.z > hi.z) return false;
  const glm::dvec3 q(p);
  for (int k = 0; k < 4; ++k) {
    const double d = along_diagonal(k, q);
    if (d < diagonal_lo[k] || d > diagonal_hi[k]) return false;
  }
  return true;
}

void SkinQuery::Impl::set_frame(const std::vector<glm::vec3>& pts, const std::vector<glm::vec3>& vn) {
  if (pts.size() != vertex_count || vn.size() != vertex_count)
    throw std::invalid_argument("SkinQuery: " + std::to_string(pts.size()) + " points and " +
                                std::to_string(vn.size()) + " normals for a mesh of " +
                                std::to_string(vertex_count) + " vertices");
  double m = 0.0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      if (!std::isfinite(pts[i][k]) || !std::isfinite(vn[i][k]))
        throw std::invalid_argument("SkinQuery: vertex " + std::to_string(i) +
                                    " has a non-finite position or normal");
      m = std::max(m, double(std::fabs(pts[i][k])));
    }
  }
  scale = std::max(m, 1e-30);
  if (points.empty()) points.resize(vertex_count + 1, glm::vec3(0.0f));
  std::copy(pts.begin(), pts.end(), points.begin());
  normals = vn;
  pseudonormals();
  bound_shells();
}

void SkinQuery::Impl::pseudonormals() {
  const std::size_t nt = triangle_edges.size();
  face_normal.assign(nt, glm::dvec3(0.0));
  edge_normal.assign(edge_manifold.size(), glm::dvec3(0.0));
  vertex_normal.assign(vertex_count, glm::dvec3(0.0));
  slabs.resize(nt);
  for (std::size_t t = 0; t < nt; ++t) {
    const glm::dvec3 v[3] = {vertex(int(t), 0), vertex(int(t), 1), vertex(int(t), 2)};
    const glm::dvec3 n = unit_or_zero(glm::cross(v[1] - v[0], v[2] - v[0]));
    face_normal[t] = n;
    Slab& slab = slabs[t];
    slab = Slab{};
    if (glm::dot(n, n) > 0.0) {
      slab.plane = glm::vec4(glm::vec3(n), float(glm::dot(n, v[0])));
      for (int k = 0; k < 3; ++k) {
        const glm::dvec3 m = unit_or_zero(glm::cross(v[(k + 1) % 3] - v[k], n));
        slab.edge[k] = glm::vec4(glm::vec3(m), float(glm::dot(m, v[k])));
      }
    }
    // The corner angles (single precision is plenty for weights; the third
    // is what the other two leave of pi).
    double angle[3];
    for (int k = 0; k < 2; ++k) {
      const glm::dvec3 e1 = v[(k + 1) % 3] - v[k], e2 = v[(k + 2) % 3] - v[k];
      angle[k] = double(std::atan2(float(glm::length(glm::cross(e1, e2))), float(glm::dot(e1, e2))));
    }
    angle[2] = std::max(0.0, 3.14159265358979323846 - angle[0] - angle[1]);
    for (int k = 0; k < 3; ++k) {
      // Each face adds pi x its normal to an edge: the factor cancels.
      edge_normal[std::size_t(triangle_edges[t][std::size_t(k)])] += n;
      vertex_normal[indices[3 * t + std::size_t(k)]] += angle[k] * n;
    }
  }
}

void SkinQuery::Impl::build_bvh() {
  RTCDevice device = embree::device();
  embree::clear_error();
  for (Shell& sh : shells) {
    if (!sh.scene) {
      sh.scene = rtcNewScene(device);
      check(device, "rtcNewScene");
      sh.geometry = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
      check(device, "rtcNewGeometry");
      if (build == Build::kRefittable) {
        rtcSetSceneFlags(sh.scene, RTC_SCENE_FLAG_DYNAMIC);
        rtcSetSceneBuildQuality(sh.scene, RTC_BUILD_QUALITY_LOW);
        rtcSetGeometryBuildQuality(sh.geometry, RTC_BUILD_QUALITY_REFIT);
      } else {
        rtcSetSceneBuildQuality(sh.scene, RTC_BUILD_QUALITY_MEDIUM);
        rtcSetGeometryBuildQuality(sh.geometry, RTC_BUILD_QUALITY_MEDIUM);
      }
      // Every shell's geometry reads all the vertices (only its own
      // triangles' count) and its run of the indices.
      const unsigned* tris = shells.size() > 1 ? shell_indices.data() + 3 * std::size_t(sh.begin)
                                               : indices.data();
      rtcSetSharedGeometryBuffer(sh.geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                 points.data(), 0, sizeof(glm::vec3), vertex_count);
      rtcSetSharedGeometryBuffer(sh.geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, tris, 0,
                                 3 * sizeof(unsigned), std::size_t(sh.end - sh.begin));
      check(device, "rtcSetSharedGeometryBuffer");
      rtcCommitGeometry(sh.geometry);
      rtcAttachGeometryByID(sh.scene, sh.geometry, 0);
      check(device, "rtcAttachGeometry");
    } else {
      rtcUpdateGeometryBuffer(sh.geometry, RTC_BUFFER_TYPE_VERTEX, 0);
      rtcCommitGeometry(sh.geometry);
      check(device, "rtcUpdateGeometryBuffer");
    }
    rtcCommitScene(sh.scene);
    check(device, "rtcCommitScene");
  }
}

namespace {

/// The next float above v, as std::nextafter(v, +infinity) gives it, without
/// the library call: one step of its bits away from zero when positive,
/// toward zero when negative.
float next_up(float v) {
  if (!(v < std::numeric_limits<float>::infinity())) return v;  // +inf, NaN
  if (v == 0.0f) return std::numeric_limits<float>::denorm_min();
  std::uint32_t bits;
  std::memcpy(&bits, &v, sizeof bits);
  bits = v > 0.0f ? bits + 1u : bits - 1u;
  std::memcpy(&v, &bits, sizeof bits);
  return v;
}

/// The radius a point query keeps around a triangle found at squared
/// distance d2: a relative 1e-6 and `slack` more, rounded up to a float, so
/// that no triangle as near is culled.
float search_radius(double d2, double slack) {
  const double radius = std::sqrt(d2) * (1.0 + 1e-6) + slack;
  return next_up(float(radius));
}

/// farther()'s reach2 for a best so far at squared distance d2: (sqrt(d2) +
/// margin)^2, rounded up to a float.
float reach2(double d2, float margin) {
  const double r = std::sqrt(d2) + double(margin);
  return next_up(float(r * r));
}

}  // namespace

/// From triangle t across the edge beyond which p's projection on its plane
/// lies the farthest, while there is one and a face across it (at most a
/// few steps, never straight back): a triangle near the foot of p, whose
/// distance makes a tight first search radius.
int SkinQuery::Impl::walk_toward(const glm::vec3& p, int t) const {
  constexpr int kSteps = 8;
  int previous = -1;
  for (int step = 0; step < kSteps; ++step) {
    // How far outside each edge the projection lies, by the lines of the
    // triangle's slab (all zero for a degenerate triangle: no step).
    const Slab& slab = slabs[std::size_t(t)];
    int out = -1;
    float worst = 0.0f;
    for (int k = 0; k < 3; ++k) {
      const glm::vec4& e = slab.edge[k];
      const float side = e.x * p.x + e.y * p.y + e.z * p.z - e.w;
      if (side > worst) worst = side, out = k;
    }
    if (out < 0) break;
    const int next = across[std::size_t(t)][std::size_t(out)];
    if (next < 0 || next == previous) break;
    previous = t;
    t = next;
  }
  return t;
}

SkinQuery::Impl::QueryState SkinQuery::Impl::start(const glm::vec3& p, Result& r) const {
  if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
    throw std::invalid_argument("SkinQuery: a non-finite query point");
  QueryState state{this, glm::dvec3(p), 0.0, &r, 0.0f, std::numeric_limits<float>::infinity(),
                   nullptr, RTCPointQuery{}};
  // The BVH culls nodes in single precision: the radius keeps a slack of a
  // few ulps of the coordinates (and a relative 1e-6) so that the triangle
  // with the smallest (distance, index) is never culled, whatever the BVH.
  const double pm = std::max({std::fabs(state.p.x), std::fabs(state.p.y), std::fabs(state.p.z)});
  state.slack = 1e-6 * std::max(scale, pm);
  state.q.x = p.x;
  state.q.y = p.y;
  state.q.z = p.z;
  state.q.time = 0.0f;
  state.q.radius = std::numeric_limits<float>::infinity();
  state.margin = margin(&state.q, state.slack);
  if (r.triangle >= 0) {
    state.q.radius = search_radius(r.d2, state.slack);
    state.reach2 = reach2(r.d2, state.margin);
  }
  return state;
}

/// Triangle t as the best so far when it is nearer (or as near and lower).
void SkinQuery::Impl::consider(QueryState& s, int t) const {
  Result& r = *s.result;
  const TriangleClosest c = closest_on_triangle(s.p, vertex(t, 0), vertex(t, 1), vertex(t, 2));
  const glm::dvec3 d = s.p - c.point;
  const double d2 = glm::dot(d, d);
  if (r.triangle >= 0 && !(d2 < r.d2 || (d2 == r.d2 && t < r.triangle))) return;
  r.c = c;
  r.d2 = d2;
  r.triangle = t;
  s.q.radius = search_radius(r.d2, s.slack);
  s.reach2 = reach2(r.d2, s.margin);
}

template <bool kMapped>
bool SkinQuery::Impl::visit(RTCPointQueryFunctionArguments* args) {
  auto* s = static_cast<QueryState*>(args->userPtr);
  Result* res = s->result;
  const Impl& m = *s->impl;
  const int t = kMapped ? s->map[args->primID] : int(args->primID);
  // Farther than the best so far by the triangle's slab (with room for
  // this test's rounding): passed over without its exact closest point.
  // Before any best, reach2 is infinite and nothing is passed over.
  if (m.farther(m.slabs[std::size_t(t)], args->query, s->reach2)) return false;
  const TriangleClosest c = closest_on_triangle(s->p, m.vertex(t, 0), m.vertex(t, 1), m.vertex(t, 2));
  const glm::dvec3 d = s->p - c.point;
  const double d2 = glm::dot(d, d);
  if (d2 < res->d2 || (d2 == res->d2 && t < res->triangle)) {
    res->c = c;
    res->d2 = d2;
    res->triangle = t;
    s->reach2 = reach2(d2, s->margin);
    const float rf = search_radius(d2, s->slack);
    if (rf < args->query->radius) {
      args->query->radius = rf;
      return true;
    }
  }
  return false;
}

/// The best of shell `shell`'s triangles and the best so far (s.q.radius
/// is left as the traversal leaves it).
void SkinQuery::Impl::search(QueryState& s, int shell) const {
  const Shell& sh = shells[std::size_t(shell)];
  RTCPointQueryContext context;
  rtcInitPointQueryContext(&context);
  if (shells.size() == 1) {
    rtcPointQuery(sh.scene, &s.q, &context, visit<false>, &s);
  } else {
    s.map = order.data() + sh.begin;
    rtcPointQuery(sh.scene, &s.q, &context, visit<true>, &s);
  }
}

SkinQuery::Impl::Result SkinQuery::Impl::query(const glm::vec3& p, int hint) const {
  Result r;
  QueryState state = start(p, r);
  // A hint starts the search at its triangle's distance (with the same
  // slack), so that only the triangles at most that far are looked at: the
  // answer is the same, the (distance, index) least of them all.
  const bool hinted = hint >= 0 && std::size_t(hint) < indices.size() / 3;
  if (hinted) consider(state, walk_toward(p, hint));
  if (shells.size() == 1) {
    search(state, 0);
    return r;
  }
  // The hint's shell first, then the others by the distance of their
  // bounds, while that is within the search radius (no triangle of a shell
  // is nearer than its bounds).
  struct Near {
    double d2;
    int shell;
  };
  std::array<Near, 16> few;
  std::vector<Near> many;
  Near* near = few.data();
  if (shells.size() > few.size()) many.resize(shells.size()), near = many.data();
  const int first = hinted ? shell_of(r.triangle) : -1;
  std::size_t n = 0;
  for (std::size_t i = 0; i < shells.size(); ++i) {
    if (int(i) == first) continue;
    const Shell& sh = shells[i];
    const glm::dvec3 lo(sh.lo), hi(sh.hi);
    const glm::dvec3 out = glm::max(glm::max(lo - state.p, state.p - hi), glm::dvec3(0.0));
    near[n++] = {glm::dot(out, out), int(i)};
  }
  std::sort(near, near + n, [](const Near& a, const Near& b) {
    return a.d2 < b.d2 || (a.d2 == b.d2 && a.shell < b.shell);
  });
  if (first >= 0) search(state, first);
  for (std::size_t i = 0; i < n; ++i) {
    if (r.triangle >= 0) state.q.radius = search_radius(r.d2, state.slack);
    const double radius = double(state.q.radius);
    if (near[i].d2 > radius * radius) break;
    search(state, near[i].shell);
  }
  return r;
}

ClosestHit SkinQuery::Impl::hit(const glm::vec3&, const Result& r) const {
  ClosestHit h;
  if (r.triangle < 0) throw std::runtime_error("SkinQuery: Embree found no triangle");
  h.triangle = r.triangle;
  h.point = glm::vec3(r.c.point);
  h.barycentric = glm::vec3(r.c.bary);
  h.distance = float(std::sqrt(r.d2));
  glm::dvec3 n(0.0);
  for (int k = 0; k < 3; ++k)
    n += r.c.bary[k] * glm::dvec3(normals[indices[3 * std::size_t(r.triangle) + std::size_t(k)]]);
  n = unit_or_zero(n);
  if (glm::dot(n, n) == 0.0) n = face_normal[std::size_t(r.triangle)];
  if (glm::dot(n, n) == 0.0) n = glm::dvec3(0.0, 1.0, 0.0);
  h.normal = glm::vec3(n);
  return h;
}

bool SkinQuery::Impl::is_inside(const glm::vec3& p, const Result& r, const ClosestHit& h) const {
  const std::size_t t = std::size_t(r.triangle);
  glm::dvec3 n;
  bool fallback = false;
  const int f = r.c.feature;
  if (f == kFace) {
    n = face_normal[t];
  } else if (f <= kVertex2) {
    const unsigned v = indices[3 * t + std::size_t(f - kVertex0)];
    n = vertex_normal[v];
    fallback = !vertex_manifold[v];
  } else {
    const std::size_t e = std::size_t(triangle_edges[t][std::size_t(f - kEdge01)]);
    n = edge_normal[e];
    fallback = !edge_manifold[e];
  }
  if (fallback || glm::dot(n, n) == 0.0) n = glm::dvec3(h.normal);
  return glm::dot(glm::dvec3(p) - r.c.point, n) < 0.0;
}

ClosestHit SkinQuery::Impl::answer(const glm::vec3& p, bool& in, int hint) const {
  const Result r = query(p, hint);
  ClosestHit h = hit(p, r);
  in = is_inside(p, r, h);
  if (in || shells.size() == 1) return h;
  // Outside the nearest shell, p may still be inside another closed one
  // (whose bounds then hold it): inside the nearest of those, by its own
  // closest point. Each is searched within the nearest of them so far; one
  // with nothing as near could only hold p farther from its surface.
  const int nearest = shell_of(r.triangle);
  const bool hinted = hint >= 0 && std::size_t(hint) < indices.size() / 3;
  Result best;
  for (std::size_t i = 0; i < shells.size(); ++i) {
    const Shell& sh = shells[i];
    if (int(i) == nearest || !sh.closed || !sh.may_hold(p)) continue;
    Result mine = best;
    QueryState state = start(p, mine);
    if (hinted && shell_of(hint) == int(i)) consider(state, walk_toward(p, hint));
    search(state, int(i));
    if (mine.triangle < 0 || shell_of(mine.triangle) != int(i)) continue;
    const ClosestHit g = hit(p, mine);
    if (is_inside(p, mine, g)) best = mine, h = g, in = true;
  }
  return h;
}

// ------------------------------------------------------------ SkinQuery ---

SkinQuery::SkinQuery(const Mesh& mesh, const std::vector<glm::vec3>& points,
                     const std::vector<glm::vec3>& vertex_normals, Build build)
    : impl_(std::make_unique<Impl>()) {
  impl_->build = build;
  impl_->build_topology(mesh);
  impl_->build_shells();
  impl_->set_frame(points, vertex_normals);
  impl_->build_bvh();
}

SkinQuery::~SkinQuery() = default;
SkinQuery::SkinQuery(SkinQuery&&) noexcept = default;
SkinQuery& SkinQuery::operator=(SkinQuery&&) noexcept = default;

void SkinQuery::refit(const std::vector<glm::vec3>& points,
                      const std::vector<glm::vec3>& vertex_normals) {
  impl_->set_frame(points, vertex_normals);
  impl_->build_bvh();
}

ClosestHit SkinQuery::closest(const glm::vec3& p) const { return impl_->hit(p, impl_->query(p)); }

ClosestHit SkinQuery::closest(const glm::vec3& p, bool& is_inside, int hint) const {
  return impl_->answer(p, is_inside, hint);
}

bool SkinQuery::inside(const glm::vec3& p) const {
  bool in = false;
  closest(p, in);
  return in;
}

float SkinQuery::signed_distance(const glm::vec3& p) const {
  bool in = false;
  const ClosestHit h = closest(p, in);
  return in ? -h.distance : h.distance;
}

bool SkinQuery::closed() const { return impl_->closed; }

std::size_t SkinQuery::triangle_count() const { return impl_->triangle_edges.size(); }

std::size_t SkinQuery::shell_count() const { return impl_->shells.size(); }

int SkinQuery::shell(int triangle) const {
  if (triangle < 0 || std::size_t(triangle) >= triangle_count()) return -1;
  return impl_->shell_of(triangle);
}

bool SkinQuery::shell_closed(int shell) const {
  if (shell < 0 || std::size_t(shell) >= impl_->shells.size())
    throw std::out_of_range("SkinQuery: shell " + std::to_string(shell) + " of " +
                            std::to_string(impl_->shells.size()));
  return impl_->shells[std::size_t(shell)].closed;
}

FEATHERS_NAMESPACE_END
}  // namespace feathers
