#include "feathers/interpenetration.h"

#include "feathers/expand.h"

#include "embree_support.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <utility>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

namespace {

void check(RTCDevice device, const char* what) {
  embree::check(device, "interpenetration", what);
}

/// The ray of the segment origin + t dir, t in [0, tfar], with id `id`.
RTCRayHit segment(const glm::vec3& origin, const glm::vec3& dir, float tfar, unsigned id) {
  RTCRayHit rh;
  rh.ray.org_x = origin.x;
  rh.ray.org_y = origin.y;
  rh.ray.org_z = origin.z;
  rh.ray.tnear = 0.0f;
  rh.ray.dir_x = dir.x;
  rh.ray.dir_y = dir.y;
  rh.ray.dir_z = dir.z;
  rh.ray.time = 0.0f;
  rh.ray.tfar = tfar;
  rh.ray.mask = 0xFFFFFFFFu;
  rh.ray.id = id;
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  return rh;
}

/// The grids of one feather in a Sheets scene: grids [first_grid,
/// first_grid + grid_count) of the caller's array, over vertices
/// [first_vertex, first_vertex + vertex_count) (each grid's startVertexID is
/// local to them).
struct SheetGroup {
  std::uint32_t first_vertex = 0, vertex_count = 0, first_grid = 0, grid_count = 0;
};

/// An Embree scene of grid meshes over caller-owned vertex and grid arrays:
/// a scene per group, holding its grid mesh, instanced once (instance ID =
/// group index) in the top scene. refit() rebuilds the groups whose vertices
/// moved and the top level over them. A grid of w x h vertices is
/// (w - 1) x (h - 1) quads; a hit's u runs 0..1 across its width and v 0..1
/// across its height. Every potential hit goes to the filter, with the
/// context the caller passes.
class Sheets {
 public:
  Sheets(const std::vector<glm::vec3>& vertices, const std::vector<RTCGrid>& grids,
         const std::vector<SheetGroup>& groups, RTCFilterFunctionN filter) {
    RTCDevice device = embree::device();
    embree::clear_error();
    scene_ = rtcNewScene(device);
    check(device, "rtcNewScene");
    rtcSetSceneFlags(scene_, RTC_SCENE_FLAG_DYNAMIC);
    rtcSetSceneBuildQuality(scene_, RTC_BUILD_QUALITY_LOW);
    parts_.assign(groups.size(), Part{});
    static const float identity[12] = {1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0};
    for (std::size_t g = 0; g < groups.size(); ++g) {
      const SheetGroup& sg = groups[g];
      if (sg.grid_count == 0) continue;
      Part& part = parts_[g];
      part.scene = rtcNewScene(device);
      check(device, "rtcNewScene");
      part.mesh = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_GRID);
      check(device, "rtcNewGeometry");
      // Embree reads 16 bytes per vertex: the caller's array holds one more
      // than its last group uses.
      rtcSetSharedGeometryBuffer(part.mesh, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                 vertices.data(), std::size_t(sg.first_vertex) * sizeof(glm::vec3),
                                 sizeof(glm::vec3), sg.vertex_count);
      rtcSetSharedGeometryBuffer(part.mesh, RTC_BUFFER_TYPE_GRID, 0, RTC_FORMAT_GRID, grids.data(),
                                 std::size_t(sg.first_grid) * sizeof(RTCGrid), sizeof(RTCGrid),
                                 sg.grid_count);
      check(device, "rtcSetSharedGeometryBuffer");
      rtcSetGeometryIntersectFilterFunction(part.mesh, filter);
      rtcCommitGeometry(part.mesh);
      rtcAttachGeometryByID(part.scene, part.mesh, 0);
      rtcCommitScene(part.scene);
      check(device, "rtcCommitScene");
      part.instance = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_INSTANCE);
      check(device, "rtcNewGeometry");
      rtcSetGeometryInstancedScene(part.instance, part.scene);
      rtcSetGeometryTransform(part.instance, 0, RTC_FORMAT_FLOAT3X4_COLUMN_MAJOR, identity);
      rtcCommitGeometry(part.instance);
      rtcAttachGeometryByID(scene_, part.instance, unsigned(g));
      check(device, "rtcAttachGeometry");
    }
    rtcCommitScene(scene_);
    check(device, "rtcCommitScene");
  }
  ~Sheets() {
    for (Part& p : parts_) {
      if (p.instance) rtcReleaseGeometry(p.instance);
      if (p.mesh) rtcReleaseGeometry(p.mesh);
      if (p.scene) rtcReleaseScene(p.scene);
    }
    if (scene_) rtcReleaseScene(scene_);
  }
  Sheets(const Sheets&) = delete;
  Sheets& operator=(const Sheets&) = delete;

  /// The vertices of the groups flagged in `moved` changed (same counts).
  void refit(const std::vector<std::uint8_t>& moved) {
    RTCDevice device = embree::device();
    for (std::size_t g = 0; g < parts_.size(); ++g) {
      Part& p = parts_[g];
      if (!moved[g] || !p.mesh) continue;
      rtcUpdateGeometryBuffer(p.mesh, RTC_BUFFER_TYPE_VERTEX, 0);
      rtcCommitGeometry(p.mesh);
      rtcCommitScene(p.scene);
      rtcCommitGeometry(p.instance);
    }
    rtcCommitScene(scene_);
    check(device, "rtcCommitScene");
  }

  /// Offers every quad the segment crosses to the filter through `context`
  /// (which it must accept, never keep: the ray finds nothing).
  void cast(RTCIntersectContext& context, const glm::vec3& origin, const glm::vec3& dir,
            float tfar) const {
    RTCRayHit rh = segment(origin, dir, tfar, 0);
    rtcIntersect1(scene_, &context, &rh);
  }
  /// cast() for every ray of a stream, in one call (packets of coherent rays
  /// when the context says so).
  void cast(RTCIntersectContext& context, std::vector<RTCRayHit>& rays) const {
    if (rays.empty()) return;
    rtcIntersect1M(scene_, &context, rays.data(), unsigned(rays.size()), sizeof(RTCRayHit));
  }

 private:
  struct Part {
    RTCScene scene = nullptr;
    RTCGeometry mesh = nullptr, instance = nullptr;
  };
  RTCScene scene_ = nullptr;
  std::vector<Part> parts_;
};

glm::vec3 chord_direction(const FeatherPose& p) {
  const glm::vec3 d = p.rachis[3] - p.rachis[0];
  const float l2 = glm::dot(d, d);
  return l2 > 0.0f ? d / std::sqrt(l2) : glm::vec3(0.0f);
}

int control_count(const Feather& f, int side) {
  return std::clamp(f.params[std::size_t(side)].count, 0, Limits::kMaxControlBarbs);
}

/// The largest turn of a control barb per round, in radians (about 6
/// degrees), so that deep crossings are undone over several rounds rather
/// than by one big swing.
constexpr float kMaxTurn = 0.25f;

/// The largest rise of a rachis CV per round, in gaps.
constexpr float kMaxMove = 10.0f;

constexpr float kThirds[4] = {0.0f, 1.0f / 3.0f, 2.0f / 3.0f, 1.0f};

// ----------------------------------------------------------- the solver ---

/// Points sampled along each barb of a sheet: u = m / kSteps, m = 0 .. kSteps.
constexpr int kSteps = 8;
constexpr int kPoints = kSteps + 1;

struct Solver;

/// A probe: its side, row and step j, or side -1 on the rachis (j = 1..3
/// at t = j / 3); whether it found a vane too close.
struct Probe {
  std::int8_t side;
  std::uint8_t j;
  std::uint16_t row;
  bool close;
};

/// The probes of one feather, cast as one stream (the ray's id is its
/// probe's index).
struct ProbeContext {
  RTCIntersectContext base;  // first: Embree hands back a pointer to it
  Solver* solver;
  std::uint32_t feather;  // the probes' (sorted index)
  glm::vec3 normal;       // the feather's skin normal
  float reach;            // each segment runs from p - reach n to p + reach n
  std::vector<Probe> probes;
  std::vector<RTCRayHit> rays;
};

struct Solver {
  std::vector<Feather>* feathers;
  std::vector<std::uint32_t> order;  // sorted index -> input index
  std::vector<std::uint64_t> ids;
  std::vector<glm::vec3> roots, dirs;
  std::vector<Feather> sparse;       // per sorted feather: its copy at the sheets' density
  std::vector<std::array<std::vector<float>, 2>> row_t;  // rachis parameter of each row
  float gap = 0.0f, reach = 0.0f;
  std::size_t pose = 0;

  // The sample being solved.
  std::vector<std::uint8_t> present;  // whether feather i has the pose
  std::vector<glm::vec3> normals;     // skin normal of each feather at the pose
  std::vector<glm::vec3> vertices;    // kPoints per row, + 1 for Embree
  std::vector<std::uint32_t> first_vertex;  // per feather and side: 2 * i + side
  std::vector<RTCGrid> grids;               // per feather, a grid per side with 2+ rows
  std::vector<SheetGroup> groups;           // per feather
  std::vector<std::uint8_t> grid_side;      // per grid: its side
  // Turns asked per feather, side and control barb ((2i + side) * 8 + k), in
  // radians: up (toward the skin normal) and down.
  std::vector<float> up, down;
  std::vector<float> rachis_up;  // rise asked of each rachis CV: 4 * i + j
  Expansion ex;

  bool on_top(std::uint32_t a, std::uint32_t b) const {
    const glm::vec3 d = roots[b] - roots[a];
    const glm::vec3 axis = dirs[a] + dirs[b];
    const float s = d.x * axis.x + d.y * axis.y + d.z * axis.z;
    if (s > 0.0f) return true;
    if (s < 0.0f) return false;
    return ids[a] < ids[b];
  }

  std::size_t barb_index(std::uint32_t i, int side, int k) const {
    return (std::size_t(2 * i) + std::size_t(side)) * Limits::kMaxControlBarbs + std::size_t(k);
  }

  Feather& feather(std::uint32_t i) const { return (*feathers)[order[i]]; }

  /// The control barbs k, k + 1 that bracket rachis parameter t on a side
  /// of feather i, and t's fraction w between them.
  std::pair<int, float> bracket(std::uint32_t i, int side, float t) const {
    const ControlParams& c = feather(i).params[std::size_t(side)];
    const int count = control_count(feather(i), side);
    int k = 0;
    while (k + 2 < count && t > c.t[std::size_t(k + 1)]) ++k;
    const float span = c.t[std::size_t(k + 1)] - c.t[std::size_t(k)];
    const float w = span > 0.0f ? (t - c.t[std::size_t(k)]) / span : 0.0f;
    return {k, std::clamp(w, 0.0f, 1.0f)};
  }

  /// The sheets' vertices of the current control barbs: each present
  /// feather's sparse copy, with the control barbs of the pose, expanded as
  /// feather_detail expands it, every barb sampled at kPoints.
  void place_vertices(const std::vector<std::uint8_t>& which) {
    for (std::uint32_t i = 0; i < order.size(); ++i) {
      if (!which[i]) continue;
      Feather& f = sparse[i];
      f.poses.assign(1, feather(i).poses[pose]);
      FeatherSet set;
      set.feathers.assign(1, f);
      expand(set, control_bound(set), 1e38f, ex);
      const std::vector<float>& P = ex.barbs.P[0];
      std::uint32_t v = first_vertex[2 * i];
      const int curves = int(row_t[i][0].size() + row_t[i][1].size());
      for (int c = 0; c < curves && c < ex.barbs.curves; ++c) {
        Cubic3 cubic;
        for (std::size_t j = 0; j < 4; ++j) {
          const std::size_t o = std::size_t(c) * 12u + j * 3u;
          cubic[j] = glm::vec3(P[o], P[o + 1], P[o + 2]);
        }
        for (int m = 0; m < kPoints; ++m) vertices[v++] = bezier_eval(cubic, float(m) / float(kSteps));
      }
    }
  }

  /// Topology of the sheets of the pose (fixed over its rounds): a group
  /// per feather, a grid per side of kPoints x rows vertices.
  void build_topology() {
    std::uint32_t nv = 0;
    first_vertex.assign(2 * order.size(), 0);
    groups.assign(order.size(), SheetGroup{});
    grids.clear();
    grid_side.clear();
    for (std::uint32_t i = 0; i < order.size(); ++i) {
      if (!present[i]) continue;
      SheetGroup& g = groups[i];
      g.first_vertex = nv;
      g.first_grid = std::uint32_t(grids.size());
      for (int s = 0; s < 2; ++s) {
        first_vertex[2 * i + std::uint32_t(s)] = nv;
        const std::size_t n = row_t[i][std::size_t(s)].size();
        if (n >= 2) {
          RTCGrid grid;
          grid.startVertexID = nv - g.first_vertex;
          grid.stride = kPoints;
          grid.width = kPoints;
          grid.height = static_cast<unsigned short>(n);
          grids.push_back(grid);
          grid_side.push_back(std::uint8_t(s));
        }
        nv += std::uint32_t(kPoints * n);
      }
      g.vertex_count = nv - g.first_vertex;
      g.grid_count = std::uint32_t(grids.size()) - g.first_grid;
    }
    vertices.assign(std::size_t(nv) + 1, glm::vec3(0.0f));
  }

  /// A crossing of probe context c's segment with grid `grid` of feather a
  /// at grid coordinates (u along the barbs, v across the rows), at height h
  /// above the probe along its normal.
  void crossing(const ProbeContext& c, Probe& probe, std::uint32_t a, std::uint32_t grid, float u,
                float v, float h) {
    if (a >= groups.size() || grid >= groups[a].grid_count) return;
    if (a == c.feather || ids[a] == ids[c.feather]) return;
    const int side_a = grid_side[groups[a].first_grid + grid];
    // Feathers facing apart (skin normals more than 90 degrees apart) grow
    // from different sheets of the skin (the two faces of a wing): each
    // belongs on its own side, and a vane above the probe, on its side, is
    // wrong. Otherwise a sheet on top of the probe's feather below p + gap n
    // is wrong, and so is a sheet under it above p - gap n.
    const bool apart = glm::dot(normals[a], c.normal) < 0.0f;
    const bool upward = apart || on_top(c.feather, a);
    float depth;
    if (upward) {
      if (!(h >= -gap && h <= reach)) return;
      depth = h + gap;
    } else {
      if (!(h <= gap && h >= -reach)) return;
      depth = gap - h;
    }
    probe.close = true;
    // Where on the sheet: the rows are evenly spaced in t.
    const std::vector<float>& ts = row_t[a][std::size_t(side_a)];
    const float ta = ts.front() + std::clamp(v, 0.0f, 1.0f) * (ts.back() - ts.front());
    const float ua = std::clamp(u, 0.0f, 1.0f);
    // The probe's own place: its barb parameter (0 on the rachis).
    const float ub = probe.side < 0 ? 0.0f : float(probe.j) / float(kSteps);
    if (ua + ub <= 0.0f && !apart) return;  // rachis on rachis: neither can give way
    // The one under turns its barbs down by the share ub / (1 + ub) (none on
    // its rachis); the one on top rises by the rest, its barbs turning up by
    // the fraction u of it and its rachis rising by the remainder.
    const float need = depth + 0.1f * gap;
    const float t_probe =
        probe.side < 0 ? float(probe.j) / 3.0f : row_t[c.feather][std::size_t(probe.side)][std::size_t(probe.row)];
    if (apart) {
      // Both rise from their own skin, half the way each.
      const float half = 0.5f * need;
      ask(up, a, side_a, ta, ua, half * ua);
      ask_rachis(a, ta, half * (1.0f - ua));
      if (probe.side >= 0) ask(up, c.feather, probe.side, t_probe, ub, half * ub);
      ask_rachis(c.feather, t_probe, half * (1.0f - ub));
      return;
    }
    const float u_top = upward ? ub : ua, u_under = upward ? ua : ub;
    const float under = need * u_under / (1.0f + u_under);
    const float top = need - under;
    const std::uint32_t f_top = upward ? c.feather : a, f_under = upward ? a : c.feather;
    const float t_top = upward ? t_probe : ta, t_under = upward ? ta : t_probe;
    const int side_top = upward ? probe.side : side_a, side_under = upward ? side_a : probe.side;
    if (side_top >= 0) ask(up, f_top, side_top, t_top, u_top, top * u_top);
    ask_rachis(f_top, t_top, top * (1.0f - u_top));
    if (side_under >= 0) ask(down, f_under, side_under, t_under, u_under, under);
  }

  /// Asks feather i's rachis CVs 1..3 to rise so that its point at t rises
  /// by `amount`: the minimum-norm change, at most kMaxMove gaps per CV,
  /// each CV keeping the largest rise asked of it.
  void ask_rachis(std::uint32_t i, float t, float amount) {
    if (!(amount > 0.0f)) return;
    const float v = 1.0f - t;
    const float b[4] = {v * v * v, 3.0f * t * v * v, 3.0f * t * t * v, t * t * t};
    // Near the root the rachis hardly moves with its CVs: bound the move by
    // that at t = 0.2.
    const float norm2 = std::max(b[1] * b[1] + b[2] * b[2] + b[3] * b[3], 0.157f);
    for (int j = 1; j < 4; ++j) {
      float& slot = rachis_up[4 * std::size_t(i) + std::size_t(j)];
      slot = std::max(slot, std::min(amount * b[j] / norm2, kMaxMove * gap));
    }
  }

  /// Asks the control barbs that bracket rachis parameter t on feather i's
  /// side to turn so that their vane's point at barb parameter u moves
  /// `amount` along the skin normal: each its least-squares share of the
  /// move (by its weight in the bracket) over the lever max(u, 1/4) x its
  /// chord, at most kMaxTurn; each barb keeps the largest turn asked of it.
  void ask(std::vector<float>& out, std::uint32_t i, int side, float t, float u, float amount) {
    if (!(amount > 0.0f)) return;
    const auto [k, w] = bracket(i, side, t);
    const FeatherPose& p = feather(i).poses[pose];
    auto turn = [&](int kb, float share) {
      if (!(share > 0.0f)) return;
      const Cubic3& barb = p.barbs[std::size_t(side)][std::size_t(kb)];
      const float chord = glm::length(barb[3] - barb[0]);
      if (!(chord > 0.0f)) return;
      const float angle = std::min(amount * share / (std::max(u, 0.25f) * chord), kMaxTurn);
      float& slot = out[barb_index(i, side, kb)];
      slot = std::max(slot, angle);
    };
    const float d = (1.0f - w) * (1.0f - w) + w * w;
    turn(k, (1.0f - w) / d);
    turn(k + 1, w / d);
  }

  /// Turns control barb k of pose p's side by `angle` radians about the axis
  /// through its root perpendicular to its chord and the skin normal,
  /// positive toward the normal. Returns whether a CV changed.
  static bool turn_barb(FeatherPose& p, int side, int k, float angle) {
    Cubic3& barb = p.barbs[std::size_t(side)][std::size_t(k)];
    glm::vec3 axis = glm::cross(barb[3] - barb[0], p.skin_normal);
    const float length = glm::length(axis);
    if (!(length > 0.0f)) return false;
    axis /= length;
    const float c = std::cos(angle), s = std::sin(angle);
    bool changed = false;
    for (std::size_t j = 1; j < 4; ++j) {
      const glm::vec3 v = barb[j] - barb[0];
      const glm::vec3 r = v * c + glm::cross(axis, v) * s + axis * (glm::dot(axis, v) * (1.0f - c));
      const glm::vec3 q = barb[0] + r;
      changed = changed || q != barb[j];
      barb[j] = q;
    }
    return changed;
  }
};

void probe_filter(const RTCFilterFunctionNArguments* args) {
  auto* c = reinterpret_cast<ProbeContext*>(args->context);
  const unsigned n = args->N;
  for (unsigned k = 0; k < n; ++k) {
    if (args->valid[k] == 0) continue;
    args->valid[k] = 0;  // never keep a hit: every crossing is offered
    const unsigned id = RTCRayN_id(args->ray, n, k);
    if (id >= c->probes.size()) continue;
    c->solver->crossing(*c, c->probes[id], RTCHitN_instID(args->hit, n, k, 0),
                        RTCHitN_primID(args->hit, n, k), RTCHitN_u(args->hit, n, k),
                        RTCHitN_v(args->hit, n, k), RTCRayN_tfar(args->ray, n, k) - c->reach);
  }
}

}  // namespace

float median_control_barb_length(const std::vector<Feather>& feathers) {
  std::vector<float> lengths;
  for (const Feather& f : feathers) {
    if (f.poses.empty()) continue;
    const FeatherPose& p = f.poses.front();
    for (int s = 0; s < 2; ++s)
      for (int k = 0; k < control_count(f, s); ++k) {
        const float l = bezier_arc_length(p.barbs[std::size_t(s)][std::size_t(k)]);
        if (l > 0.0f && std::isfinite(l)) lengths.push_back(l);
      }
  }
  if (lengths.empty()) return 0.0f;
  const std::size_t mid = lengths.size() / 2;
  std::nth_element(lengths.begin(), lengths.begin() + std::ptrdiff_t(mid), lengths.end());
  return lengths[mid];
}

InterpenetrationOptions default_options(const std::vector<Feather>& feathers) {
  const float m = median_control_barb_length(feathers);
  InterpenetrationOptions o;
  o.gap = kDefaultGapFraction * m;
  o.reach = kDefaultReachFraction * m;
  return o;
}

InterpenetrationStats resolve_interpenetration(std::vector<Feather>& feathers,
                                               const InterpenetrationOptions& options) {
  InterpenetrationStats stats;
  if (feathers.empty()) return stats;
  const float gap = options.gap, reach = options.reach;
  if (!(gap > 0.0f) || !std::isfinite(gap) || !(reach > 0.0f) || !std::isfinite(reach))
    return stats;
  const int iterations = std::max(options.iterations, 0);
  const int sheet_barbs = std::clamp(options.sheet_barbs, 2, kMaxSheetBarbs);

  Solver s;
  s.feathers = &feathers;
  s.gap = gap;
  s.reach = reach;
  // The canonical order, by id, so that nothing depends on the input order.
  s.order.resize(feathers.size());
  std::iota(s.order.begin(), s.order.end(), 0u);
  std::stable_sort(s.order.begin(), s.order.end(), [&](std::uint32_t a, std::uint32_t b) {
    return feathers[a].id < feathers[b].id;
  });
  const std::size_t n = s.order.size();
  s.ids.resize(n);
  s.roots.resize(n);
  s.dirs.resize(n);
  s.sparse.resize(n);
  s.row_t.resize(n);
  std::size_t max_poses = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Feather& f = feathers[s.order[i]];
    s.ids[i] = f.id;
    if (f.poses.empty()) continue;
    s.roots[i] = f.poses.front().rachis[0];
    s.dirs[i] = chord_direction(f.poses.front());
    max_poses = std::max(max_poses, f.poses.size());
    // The sparse copy: the same feather at a density that grows about
    // sheet_barbs barbs on its longer side.
    const int full = std::max(full_barb_count(f, kLeft), full_barb_count(f, kRight));
    if (full < 2) continue;
    Feather& sp = s.sparse[i];
    sp = f;
    sp.poses.resize(1);
    sp.barb_density = f.barb_density * float(std::min(sheet_barbs, full)) / float(full);
    for (int side = 0; side < 2; ++side) {
      const int m = full_barb_count(sp, side);
      const int count = control_count(f, side);
      if (m < 2 || count < 2) continue;
      const float t0 = f.params[std::size_t(side)].t[0];
      const float t1 = f.params[std::size_t(side)].t[std::size_t(count - 1)];
      auto& ts = s.row_t[i][std::size_t(side)];
      for (int r = 0; r < m; ++r) ts.push_back(t0 + (t1 - t0) * (float(r) / float(m - 1)));
    }
  }

  std::vector<std::uint8_t> active(n), next(n);
  for (s.pose = 0; s.pose < max_poses; ++s.pose) {
    s.present.assign(n, 0);
    s.normals.assign(n, glm::vec3(0.0f));
    for (std::size_t i = 0; i < n; ++i) {
      const Feather& f = feathers[s.order[i]];
      if (s.pose >= f.poses.size() || s.row_t[i][0].size() + s.row_t[i][1].size() == 0) continue;
      s.present[i] = 1;
      s.normals[i] = f.poses[s.pose].skin_normal;
    }
    s.build_topology();
    if (s.grids.empty()) continue;
    s.place_vertices(s.present);
    Sheets sheets(s.vertices, s.grids, s.groups, probe_filter);
    s.up.assign(2 * n * Limits::kMaxControlBarbs, 0.0f);
    s.down.assign(s.up.size(), 0.0f);
    s.rachis_up.assign(4 * n, 0.0f);
    std::copy(s.present.begin(), s.present.end(), active.begin());
    for (int round = 0;; ++round) {
      if (round > 0) {
        s.place_vertices(active);  // every feather moved last round is active
        sheets.refit(active);
      }
      std::fill(s.up.begin(), s.up.end(), 0.0f);
      std::fill(s.down.begin(), s.down.end(), 0.0f);
      std::fill(s.rachis_up.begin(), s.rachis_up.end(), 0.0f);
      std::fill(next.begin(), next.end(), std::uint8_t(0));
      std::size_t close = 0, probes = 0;
      ProbeContext c;
      rtcInitIntersectContext(&c.base);
      c.base.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
      c.solver = &s;
      c.reach = gap + reach;
      for (std::uint32_t i = 0; i < n; ++i) {
        if (!active[i]) continue;
        const FeatherPose& p = s.feather(i).poses[s.pose];
        c.feather = i;
        c.normal = p.skin_normal;
        c.probes.clear();
        c.rays.clear();
        auto probe = [&](const glm::vec3& at, int side, int row, int j) {
          c.probes.push_back({std::int8_t(side), std::uint8_t(j), std::uint16_t(row), false});
          c.rays.push_back(segment(at - c.reach * c.normal, c.normal, 2.0f * c.reach,
                                   unsigned(c.rays.size())));
        };
        for (int j = 1; j < 4; ++j) probe(bezier_eval(p.rachis, kThirds[j]), -1, 0, j);
        for (int side = 0; side < 2; ++side) {
          const std::uint32_t first = s.first_vertex[2 * i + std::uint32_t(side)];
          for (std::size_t r = 0; r < s.row_t[i][std::size_t(side)].size(); ++r)
            for (int j = 1; j < kPoints; ++j)
              probe(s.vertices[first + r * kPoints + std::size_t(j)], side, int(r), j);
        }
        sheets.cast(c.base, c.rays);
        probes += c.probes.size();
        for (const Probe& pr : c.probes)
          if (pr.close) {
            ++close;
            next[i] = 1;
          }
      }
      if (round == 0) {
        stats.probes += probes;
        stats.close_before += close;
      }
      stats.rounds = std::max(stats.rounds, round + 1);
      if (close == 0 || round == iterations) {
        stats.close_after += close;
        break;
      }
      // Jacobi: every turn above came from the same snapshot.
      for (std::uint32_t i = 0; i < n; ++i) {
        if (!s.present[i]) continue;
        Feather& f = feathers[s.order[i]];
        FeatherPose& p = f.poses[s.pose];
        // The rachis rises, carrying every control barb by its root's rise.
        const float* rise = &s.rachis_up[4 * std::size_t(i)];
        if (rise[1] > 0.0f || rise[2] > 0.0f || rise[3] > 0.0f) {
          const Cubic3 before = p.rachis;
          for (std::size_t j = 1; j < 4; ++j) p.rachis[j] += rise[j] * p.skin_normal;
          for (int side = 0; side < 2; ++side)
            for (int k = 0; k < control_count(f, side); ++k) {
              const float t = f.params[std::size_t(side)].t[std::size_t(k)];
              const glm::vec3 carry = bezier_eval(p.rachis, t) - bezier_eval(before, t);
              for (glm::vec3& cv : p.barbs[std::size_t(side)][std::size_t(k)]) cv += carry;
            }
          ++stats.moved;
          next[i] = 1;
        }
        for (int side = 0; side < 2; ++side)
          for (int k = 0; k < control_count(f, side); ++k) {
            const std::size_t at = s.barb_index(i, side, k);
            const float angle = s.up[at] - s.down[at];
            if (angle != 0.0f && Solver::turn_barb(p, side, k, angle)) {
              ++stats.moved;
              next[i] = 1;
            }
          }
        if (next[i] && options.constrain) options.constrain(f, s.pose);
      }
      std::swap(active, next);
    }
  }
  return stats;
}

// ---------------------------------------------------------- the measure ---

namespace {

struct PierceContext {
  RTCIntersectContext base;  // first: Embree hands back a pointer to it
  const std::vector<std::uint32_t>* owner;  // feather of each grid
  const std::vector<std::uint64_t>* ids;    // id of each feather
  std::uint64_t id;                         // the segment's feather's id
  std::vector<std::uint32_t> hits;          // feathers pierced
};

void pierce_filter(const RTCFilterFunctionNArguments* args) {
  args->valid[0] = 0;
  auto* c = reinterpret_cast<PierceContext*>(args->context);
  const std::uint32_t prim = RTCHitN_primID(args->hit, args->N, 0);
  if (prim >= c->owner->size()) return;
  const std::uint32_t f = (*c->owner)[prim];
  if ((*c->ids)[f] != c->id) c->hits.push_back(f);
}

}  // namespace

std::size_t count_close_pairs(const std::vector<Feather>& feathers) {
  if (feathers.empty()) return 0;
  constexpr int kSegments = 4;
  constexpr int kPoints = kSegments + 1;

  std::size_t max_poses = 0;
  std::vector<std::uint64_t> ids(feathers.size());
  for (std::size_t i = 0; i < feathers.size(); ++i) {
    max_poses = std::max(max_poses, feathers[i].poses.size());
    ids[i] = feathers[i].id;
  }

  // Every barb of every feather, per sample, as polylines of kPoints; and
  // per feather and side the range of its barbs.
  struct Sample {
    std::vector<glm::vec3> points;       // kPoints per barb
    std::vector<std::uint32_t> barb_owner;
    std::vector<RTCGrid> grids;          // the sheets: a grid per side
    std::vector<std::uint32_t> owner;    // feather of each grid
  };
  std::vector<Sample> samples(max_poses);
  Expansion ex;
  for (std::uint32_t fi = 0; fi < feathers.size(); ++fi) {
    const Feather& f = feathers[fi];
    if (f.poses.empty()) continue;
    FeatherSet set;
    set.times.resize(f.poses.size());
    for (std::size_t i = 0; i < set.times.size(); ++i) set.times[i] = float(i);
    set.feathers.push_back(f);
    expand(set, control_bound(set), 1e38f, ex);
    const int left = full_barb_count(f, kLeft), right = full_barb_count(f, kRight);
    const bool sides_known = left >= 0 && right >= 0 && left + right == ex.barbs.curves;
    for (std::size_t pose = 0; pose < ex.barbs.P.size(); ++pose) {
      const std::vector<float>& P = ex.barbs.P[pose];
      Sample& out = samples[pose];
      const std::uint32_t first = std::uint32_t(out.points.size());
      for (int c = 0; c < ex.barbs.curves; ++c) {
        Cubic3 cubic;
        for (std::size_t j = 0; j < 4; ++j) {
          const std::size_t o = std::size_t(c) * 12u + j * 3u;
          cubic[j] = glm::vec3(P[o], P[o + 1], P[o + 2]);
        }
        for (int k = 0; k < kPoints; ++k)
          out.points.push_back(bezier_eval(cubic, float(k) / float(kSegments)));
        out.barb_owner.push_back(fi);
      }
      // A sheet per side, joining its neighbouring barbs (one over all the
      // barbs when the sides are not known).
      auto sheet = [&](int from, int to) {
        if (to - from < 2) return;
        RTCGrid grid;
        grid.startVertexID = first + std::uint32_t(from * kPoints);
        grid.stride = kPoints;
        grid.width = kPoints;
        grid.height = static_cast<unsigned short>(to - from);
        out.grids.push_back(grid);
        out.owner.push_back(fi);
      };
      if (ex.barbs.curves > 32767) continue;
      if (sides_known) {
        sheet(0, left);
        sheet(left, ex.barbs.curves);
      } else {
        sheet(0, ex.barbs.curves);
      }
    }
  }

  std::size_t pairs = 0;
  for (Sample& smp : samples) {
    if (smp.grids.empty()) continue;
    smp.points.push_back(glm::vec3(0.0f));  // Embree's padding
    const std::vector<SheetGroup> one = {
        {0, std::uint32_t(smp.points.size() - 1), 0, std::uint32_t(smp.grids.size())}};
    Sheets sheets(smp.points, smp.grids, one, pierce_filter);
    PierceContext c;
    rtcInitIntersectContext(&c.base);
    c.owner = &smp.owner;
    c.ids = &ids;
    for (std::size_t b = 0; b < smp.barb_owner.size(); ++b) {
      c.id = ids[smp.barb_owner[b]];
      for (int k = 0; k < kSegments; ++k) {
        const glm::vec3& a = smp.points[b * kPoints + std::size_t(k)];
        const glm::vec3 d = smp.points[b * kPoints + std::size_t(k) + 1] - a;
        if (d == glm::vec3(0.0f)) continue;
        c.hits.clear();
        sheets.cast(c.base, a, d, 1.0f);
        std::sort(c.hits.begin(), c.hits.end());
        c.hits.erase(std::unique(c.hits.begin(), c.hits.end()), c.hits.end());
        pairs += c.hits.size();
      }
    }
  }
  return pairs;
}

FEATHERS_NAMESPACE_END
}  // namespace feathers
