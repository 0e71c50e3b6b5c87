#include "feathers/solvers/interpenetration.h"

#include "feathers/core/expand.h"
#include "feathers/core/scratch.h"

#include "embree_support.h"

#include <glm/common.hpp>
#include <glm/vec2.hpp>
#include <glm/geometric.hpp>
#include <glm/vector_relational.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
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

/// An Embree scene of one grid mesh over caller-owned vertex and grid arrays.
/// A grid of w x h vertices is (w - 1) x (h - 1) quads. Every potential hit
/// of cast() goes to the filter, with the context the caller passes.
class Sheets {
 public:
  Sheets(const std::vector<glm::vec3>& vertices, const std::vector<RTCGrid>& grids,
         RTCFilterFunctionN filter) {
    RTCDevice device = embree::device();
    embree::clear_error();
    scene_ = rtcNewScene(device);
    check(device, "rtcNewScene");
    rtcSetSceneBuildQuality(scene_, RTC_BUILD_QUALITY_MEDIUM);
    RTCGeometry mesh = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_GRID);
    check(device, "rtcNewGeometry");
    // Embree reads 16 bytes per vertex: the caller's array holds one more
    // than the grids use.
    rtcSetSharedGeometryBuffer(mesh, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, vertices.data(),
                               0, sizeof(glm::vec3), vertices.size() - 1);
    rtcSetSharedGeometryBuffer(mesh, RTC_BUFFER_TYPE_GRID, 0, RTC_FORMAT_GRID, grids.data(), 0,
                               sizeof(RTCGrid), grids.size());
    check(device, "rtcSetSharedGeometryBuffer");
    // The filter sees intersect queries only: occluded ones (blocked())
    // stop at the first quad.
    if (filter) rtcSetGeometryIntersectFilterFunction(mesh, filter);
    rtcCommitGeometry(mesh);
    rtcAttachGeometryByID(scene_, mesh, 0);
    rtcReleaseGeometry(mesh);
    check(device, "rtcAttachGeometry");
    rtcCommitScene(scene_);
    check(device, "rtcCommitScene");
  }
  ~Sheets() {
    if (scene_) rtcReleaseScene(scene_);
  }
  Sheets(const Sheets&) = delete;
  Sheets& operator=(const Sheets&) = delete;

  /// Offers every quad the segment crosses to the filter through `context`
  /// (which it must accept, never keep: the ray finds nothing).
  void cast(RTCIntersectContext& context, const glm::vec3& origin, const glm::vec3& dir,
            float tfar) const {
    RTCRayHit rh = segment(origin, dir, tfar, 0);
    rtcIntersect1(scene_, &context, &rh);
  }

  /// Whether the segment origin + t dir, t in [0, tfar], crosses a quad.
  bool blocked(const glm::vec3& origin, const glm::vec3& dir, float tfar) const {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    RTCRayHit rh = segment(origin, dir, tfar, 0);
    rtcOccluded1(scene_, &context, &rh.ray);
    return rh.ray.tfar < 0.0f;
  }

 private:
  RTCScene scene_ = nullptr;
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

/// A probe line meets a sheet only where it is within about 78 degrees of
/// the sheet's skin normal (either way): more oblique, the sheet is too
/// near edge-on to be taken as a height field along it.
constexpr float kMinCos = 0.2f;
/// Cells per side of a raster's tile (see Buffers::tiles).
constexpr int kTile = 4;
/// Probes of a row culled together by the sphere around them: half a row,
/// whose sphere is half as wide as the row's (fewer lines are tried than
/// with whole rows, for twice the tests of spheres).
constexpr int kGroup = 4;
static_assert(kSteps % kGroup == 0, "a row's probes make whole groups");

/// A probe: its side, row and step j, or side -1 on the rachis (j = 1..3
/// at t = j / 3); whether it found a vane too close.
struct Probe {
  std::int8_t side;
  std::uint8_t j;
  std::uint16_t row;
  bool close;
};

/// A sheet (a side of a feather) as seen from its skin: its feather's frame
/// (origin at the root, z the skin normal, x the chord across the skin), the
/// boxes of its vertices in that frame and in the world, and where its
/// raster over (x, y) lies in Buffers::cells.
struct Layer {
  glm::vec3 origin{0.0f}, ex{0.0f}, ey{0.0f}, ez{0.0f};
  float x0 = 0.0f, y0 = 0.0f, inv_cell = 0.0f;
  int w = 0, h = 0;
  float xmin = 0.0f, xmax = 0.0f, ymin = 0.0f, ymax = 0.0f, hmin = 0.0f, hmax = 0.0f;
  glm::vec3 lo{0.0f}, hi{0.0f};  // world box of the vertices
  std::uint32_t first_cell = 0, cell_budget = 0, quads = 0;
  std::uint32_t first_tile = 0;
  int tw = 0;  // tiles across the raster (kTile cells each way)
};

/// A cell of a sheet's raster: the quad over it (quad index + 1; 0 for
/// none) and that quad's plane h = h0 + gx x + gy y in its feather's frame
/// (through the quad's centroid, across its diagonals), side by side so
/// that a lookup reads one cache line.
struct Cell {
  float h0 = 0.0f, gx = 0.0f, gy = 0.0f;
  std::uint32_t quad = 0;
};

/// The solver's large arrays, kept per thread from one call to the next so
/// that a frame after the first reuses the memory of the last.
struct Buffers {
  std::vector<glm::vec3> local;        // kPoints per row, in their feather's Layer frame
  std::vector<glm::vec3> world;        // place_vertices()'s scratch: one feather's, in the world
  std::vector<Cell> cells;             // the layers' rasters
  // Per tile of kTile x kTile cells of a raster: the least and the most
  // height of its cells' planes over their cells ((+inf, -inf) when none
  // names a quad), so that most lines are rejected without a cell.
  std::vector<glm::vec2> tiles;
  std::vector<Cell> planes;            // build_sheet()'s scratch: a sheet's quads' planes
  std::vector<std::uint16_t> raster;   // build_sheet()'s scratch: the quad of each cell
};

/// A probe line's direction in a sheet's frame, its band of heights, and
/// how far the band reaches from the line's point along each of the frame's
/// axes.
struct Line {
  float dx = 0.0f, dy = 0.0f, dz = 0.0f, lo = 0.0f, hi = 0.0f;
  float x_lo = 0.0f, x_hi = 0.0f, y_lo = 0.0f, y_hi = 0.0f, z_lo = 0.0f, z_hi = 0.0f;
};

struct Solver {
  explicit Solver(Buffers& b) : buf(b) {}

  Buffers& buf;
  std::vector<Feather>* feathers = nullptr;
  std::vector<std::uint32_t> order;  // sorted index -> input index
  std::vector<std::uint64_t> ids;
  std::vector<glm::vec3> roots, dirs;
  std::vector<float> layer;          // per sorted feather (InterpenetrationOptions::layers)
  std::vector<Feather> sparse;       // per sorted feather: its copy at the sheets' density
  std::vector<std::array<std::vector<float>, 2>> row_t;  // rachis parameter of each row
  float gap = 0.0f, reach = 0.0f;
  std::size_t pose = 0;

  // The sample being solved.
  std::vector<std::uint8_t> present;  // whether feather i has the pose
  std::vector<glm::vec3> normals;     // skin normal of each feather at the pose
  std::vector<std::uint32_t> first_vertex;  // per feather and side: 2 * i + side
  std::vector<Layer> layers;                // per sheet: 2 * i + side
  // Turns asked per feather, side and control barb ((2i + side) * 8 + k), in
  // radians: up (toward the skin normal) and down.
  std::vector<float> up, down;
  std::vector<float> rachis_up;  // rise asked of each rachis CV: 4 * i + j
  FeatherSet one;  // place_vertices()'s scratch: the sparse copy being expanded
  Expansion ex;

  bool on_top(std::uint32_t a, std::uint32_t b) const {
    if (layer[a] != layer[b]) return layer[a] > layer[b];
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

  std::size_t rows(std::uint32_t i, int side) const { return row_t[i][std::size_t(side)].size(); }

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

  /// Vertex and quad counts of each sheet (fixed over the pose's rounds):
  /// kPoints per row; kSteps quads between neighbouring rows.
  void build_topology() {
    std::uint32_t nv = 0, nc = 0, nt = 0;
    first_vertex.assign(2 * order.size(), 0);
    layers.assign(2 * order.size(), Layer{});
    for (std::uint32_t i = 0; i < order.size(); ++i) {
      if (!present[i]) continue;
      for (int s = 0; s < 2; ++s) {
        const std::uint32_t sheet = 2 * i + std::uint32_t(s);
        first_vertex[sheet] = nv;
        const std::size_t n = rows(i, s);
        nv += std::uint32_t(kPoints * n);
        layers[sheet].first_cell = nc;
        layers[sheet].quads = n >= 2 ? std::uint32_t(kSteps * (n - 1)) : 0u;
        layers[sheet].cell_budget = layers[sheet].quads + 16;
        nc += layers[sheet].cell_budget;
        // w x h <= budget cells make at most (w / 4 + 1) (h / 4 + 1) tiles.
        layers[sheet].first_tile = nt;
        nt += layers[sheet].cell_budget / 16 + (layers[sheet].cell_budget + 1) / 4 + 2;
      }
    }
    // Every vertex, every cell of a raster and every tile is written before
    // it is read.
    buf.local.resize(nv);
    buf.cells.resize(nc);
    buf.tiles.resize(nt);
  }

  /// The sheets' vertices of the current control barbs, and their layers:
  /// each feather flagged in `which`, its sparse copy with the control barbs
  /// of the pose expanded as feather_detail expands it, every barb sampled
  /// at kPoints.
  void place_vertices(const std::vector<std::uint8_t>& which) {
    for (std::uint32_t i = 0; i < order.size(); ++i) {
      if (!which[i] || !present[i]) continue;
      Feather& f = sparse[i];
      f.poses.assign(1, feather(i).poses[pose]);
      one.feathers.resize(1);
      one.feathers[0] = f;
      expand(one, control_bound(one), 1e38f, ex);
      const std::vector<float>& P = ex.barbs.P[0];
      const int curves = int(rows(i, 0) + rows(i, 1));
      buf.world.assign(std::size_t(curves) * kPoints, glm::vec3(0.0f));
      std::size_t v = 0;
      for (int c = 0; c < curves && c < ex.barbs.curves; ++c) {
        Cubic3 cubic;
        for (std::size_t j = 0; j < 4; ++j) {
          const std::size_t o = std::size_t(c) * 12u + j * 3u;
          cubic[j] = glm::vec3(P[o], P[o + 1], P[o + 2]);
        }
        for (int m = 0; m < kPoints; ++m) buf.world[v++] = bezier_eval(cubic, float(m) / float(kSteps));
      }
      build_layers(i);
    }
  }

  /// Feather i's frame (origin at its root, z its skin normal, x its chord
  /// across the skin), and each of its sheets in it: build_sheet().
  void build_layers(std::uint32_t i) {
    const FeatherPose& p = feather(i).poses[pose];
    const glm::vec3 ez = normals[i];
    glm::vec3 x = (p.rachis[3] - p.rachis[0]) - ez * glm::dot(p.rachis[3] - p.rachis[0], ez);
    if (!(glm::dot(x, x) > 1e-20f)) {
      x = std::abs(ez.x) < 0.9f ? glm::vec3(1, 0, 0) : glm::vec3(0, 1, 0);
      x -= ez * glm::dot(x, ez);
    }
    for (int side = 0; side < 2; ++side) {
      Layer& L = layers[2 * i + std::uint32_t(side)];
      L.origin = p.rachis[0];
      L.ez = ez;
      L.ex = glm::normalize(x);
      L.ey = glm::cross(L.ez, L.ex);
      build_sheet(2 * i + std::uint32_t(side));
    }
  }
  /// A sheet's vertices in its frame, its boxes, and its raster: about a
  /// cell per quad over the box of its vertices, each cell naming the first
  /// quad (in order) that covers its centre; a quad that covers no centre
  /// names the cell of its own centre when that is free.
  void build_sheet(std::uint32_t sheet) {
    Layer& L = layers[sheet];
    const std::uint32_t v0 = first_vertex[sheet];
    place_in_frame(sheet);
    L.w = L.h = L.tw = 0;
    const std::uint32_t quads = L.quads;
    const float W = L.xmax - L.xmin, H = L.ymax - L.ymin;
    if (quads == 0 || !(W > 0.0f) || !(H > 0.0f) || !std::isfinite(W * H)) return;
    // About a cell per quad; a sheet seen nearly edge-on (one side of its
    // box far longer than the other) keeps at least a row of cells along
    // its length.
    const float budget = float(L.cell_budget);
    float cell = std::max(std::sqrt(W * H / float(quads)), std::max(W, H) / budget);
    int w = 0, h = 0;
    for (;;) {
      w = std::max(1, int(std::min(std::ceil(W / cell), budget)));
      h = std::max(1, int(std::min(std::ceil(H / cell), budget)));
      if (std::uint32_t(w) * std::uint32_t(h) <= L.cell_budget) break;
      cell *= 1.05f;
    }
    L.w = w;
    L.h = h;
    L.x0 = L.xmin;
    L.y0 = L.ymin;
    L.inv_cell = 1.0f / cell;
    buf.raster.assign(std::size_t(w) * std::size_t(h), 0);
    buf.planes.resize(quads);
    for (std::uint32_t q = 0; q < quads; ++q) raster_quad(L, v0, q, cell);
    cells_and_tiles(L, cell, W, H);
  }

  /// The sheet's vertices in its frame (buf.local) and its boxes, in the
  /// world and in its frame.
  void place_in_frame(std::uint32_t sheet) {
    Layer& L = layers[sheet];
    const std::uint32_t v0 = first_vertex[sheet];
    const std::uint32_t v1 = v0 + std::uint32_t(kPoints * rows(sheet / 2, int(sheet % 2)));
    L.lo = glm::vec3(std::numeric_limits<float>::max());
    L.hi = -L.lo;
    L.xmin = L.ymin = L.hmin = std::numeric_limits<float>::max();
    L.xmax = L.ymax = L.hmax = -std::numeric_limits<float>::max();
    const std::uint32_t base = first_vertex[sheet & ~1u];  // world[] starts at the left side's
    for (std::uint32_t v = v0; v < v1; ++v) {
      const glm::vec3& wv = buf.world[v - base];
      const glm::vec3 d = wv - L.origin;
      const glm::vec3 q(glm::dot(d, L.ex), glm::dot(d, L.ey), glm::dot(d, L.ez));
      buf.local[v] = q;
      L.lo = glm::min(L.lo, wv);
      L.hi = glm::max(L.hi, wv);
      L.xmin = std::min(L.xmin, q.x);
      L.xmax = std::max(L.xmax, q.x);
      L.ymin = std::min(L.ymin, q.y);
      L.ymax = std::max(L.ymax, q.y);
      L.hmin = std::min(L.hmin, q.z);
      L.hmax = std::max(L.hmax, q.z);
    }
  }

  /// Quad q of the sheet whose vertices start at v0: its plane
  /// (buf.planes), and its number in every raster cell whose centre it
  /// covers and that no earlier quad named (or, covering none, in the cell
  /// of its centre).
  void raster_quad(const Layer& L, std::uint32_t v0, std::uint32_t q, float cell) {
    const int w = L.w, h = L.h;
    std::uint16_t* raster = buf.raster.data();
    const std::uint32_t a = v0 + (q / kSteps) * kPoints + q % kSteps;
    const glm::vec2 c[4] = {glm::vec2(buf.local[a]), glm::vec2(buf.local[a + 1]),
                            glm::vec2(buf.local[a + kPoints + 1]), glm::vec2(buf.local[a + kPoints])};
    {
      const glm::vec3 nn = glm::cross(buf.local[a + kPoints + 1] - buf.local[a],
                                      buf.local[a + kPoints] - buf.local[a + 1]);
      const glm::vec3 mid =
          0.25f * (buf.local[a] + buf.local[a + 1] + buf.local[a + kPoints + 1] + buf.local[a + kPoints]);
      Cell& pl = buf.planes[q];
      if (std::abs(nn.z) > 1e-30f) {
        pl.gx = -nn.x / nn.z;
        pl.gy = -nn.y / nn.z;
      } else {
        pl.gx = pl.gy = 0.0f;
      }
      pl.h0 = mid.z - pl.gx * mid.x - pl.gy * mid.y;
    }
    const glm::vec2 lo = glm::min(glm::min(c[0], c[1]), glm::min(c[2], c[3]));
    const glm::vec2 hi = glm::max(glm::max(c[0], c[1]), glm::max(c[2], c[3]));
    // Cells whose centre x0 + (cx + 1/2) cell lies in [lo, hi].
    const int cx0 = ceil_in((lo.x - L.x0) * L.inv_cell - 0.5f, 0, w);
    const int cx1 = floor_in((hi.x - L.x0) * L.inv_cell - 0.5f, -1, w - 1);
    const int cy0 = ceil_in((lo.y - L.y0) * L.inv_cell - 0.5f, 0, h);
    const int cy1 = floor_in((hi.y - L.y0) * L.inv_cell - 0.5f, -1, h - 1);
    bool any = false;
    for (int cy = cy0; cy <= cy1; ++cy)
      for (int cx = cx0; cx <= cx1; ++cx) {
        const glm::vec2 at(L.x0 + (float(cx) + 0.5f) * cell, L.y0 + (float(cy) + 0.5f) * cell);
        if (!in_triangle(at, c[0], c[1], c[2]) && !in_triangle(at, c[0], c[2], c[3])) continue;
        any = true;
        std::uint16_t& slot = raster[std::size_t(cy) * std::size_t(w) + std::size_t(cx)];
        if (slot == 0) slot = std::uint16_t(q + 1);
      }
    if (!any) {
      const glm::vec2 m = 0.25f * (c[0] + c[1] + c[2] + c[3]);
      const int cx = std::clamp(int((m.x - L.x0) * L.inv_cell), 0, w - 1);
      const int cy = std::clamp(int((m.y - L.y0) * L.inv_cell), 0, h - 1);
      std::uint16_t& slot = raster[std::size_t(cy) * std::size_t(w) + std::size_t(cx)];
      if (slot == 0) slot = std::uint16_t(q + 1);
    }
  }

  /// Every cell's plane (a free cell beside a named one taking that quad),
  /// and each tile's lowest and highest height, grown by a margin.
  void cells_and_tiles(Layer& L, float cell, float W, float H) {
    const int w = L.w, h = L.h;
    const std::uint16_t* raster = buf.raster.data();
    L.tw = (w + kTile - 1) / kTile;
    const int th = (h + kTile - 1) / kTile;
    glm::vec2* tiles = &buf.tiles[L.first_tile];
    const float inf = std::numeric_limits<float>::infinity();
    std::fill(tiles, tiles + std::size_t(L.tw) * std::size_t(th), glm::vec2(inf, -inf));
    const float half = 0.5f * cell;
    // A point of the sheet can lie in a cell whose centre is off it (along
    // its edges): every free cell beside a named one names that quad too
    // (the first of left, right, below, above), so that the sheet reaches
    // half a cell past its edges. The tiles, in the same pass: each cell's
    // plane spans its centre's height plus or minus (|gx| + |gy|) half a
    // cell over the cell; grown after by a margin for the rounding of
    // meet().
    Cell* out = &buf.cells[L.first_cell];
    for (int cy = 0; cy < h; ++cy) {
      const float my = L.y0 + (float(cy) + 0.5f) * cell;
      glm::vec2* tile_row = tiles + std::size_t(cy / kTile) * std::size_t(L.tw);
      for (int cx = 0; cx < w; ++cx) {
        const std::size_t c = std::size_t(cy) * std::size_t(w) + std::size_t(cx);
        std::uint16_t q = raster[c];
        if (q == 0) {
          if (cx > 0 && raster[c - 1] != 0) q = raster[c - 1];
          else if (cx + 1 < w && raster[c + 1] != 0) q = raster[c + 1];
          else if (cy > 0 && raster[c - std::size_t(w)] != 0) q = raster[c - std::size_t(w)];
          else if (cy + 1 < h && raster[c + std::size_t(w)] != 0) q = raster[c + std::size_t(w)];
        }
        if (q == 0) {
          out[c] = Cell{};
          continue;
        }
        const Cell& k = buf.planes[q - 1u];
        out[c] = k;
        out[c].quad = q;
        const float mx = L.x0 + (float(cx) + 0.5f) * cell;
        const float centre = k.h0 + k.gx * mx + k.gy * my;
        const float spread = (std::abs(k.gx) + std::abs(k.gy)) * half;
        glm::vec2& t = tile_row[cx / kTile];
        t.x = std::min(t.x, centre - spread);
        t.y = std::max(t.y, centre + spread);
      }
    }
    const float margin = 1e-5f * (W + H + std::abs(L.hmin) + std::abs(L.hmax) + std::abs(L.x0) +
                                  std::abs(L.y0));
    for (std::size_t k = 0; k < std::size_t(L.tw) * std::size_t(th); ++k) {
      tiles[k].x -= margin;
      tiles[k].y += margin;
    }
  }

  /// Whether the line through (x, y, z) of a sheet's frame can meet the
  /// sheet within its band: some tile under the band's footprint reaches
  /// the band's heights.
  bool tiles_may_meet(const Layer& L, const Line& l, float x, float y, float z) const {
    const float fx0 = (x + l.x_lo - L.x0) * L.inv_cell, fx1 = (x + l.x_hi - L.x0) * L.inv_cell;
    const float fy0 = (y + l.y_lo - L.y0) * L.inv_cell, fy1 = (y + l.y_hi - L.y0) * L.inv_cell;
    if (!(fx1 >= 0.0f && fy1 >= 0.0f && fx0 < float(L.w) && fy0 < float(L.h))) return false;
    const int tx0 = int(std::max(fx0, 0.0f)) / kTile;
    const int tx1 = int(std::min(fx1, float(L.w - 1))) / kTile;
    const int ty0 = int(std::max(fy0, 0.0f)) / kTile;
    const int ty1 = int(std::min(fy1, float(L.h - 1))) / kTile;
    const float zlo = z + l.z_lo, zhi = z + l.z_hi;
    const glm::vec2* tiles = &buf.tiles[L.first_tile];
    for (int ty = ty0; ty <= ty1; ++ty)
      for (int tx = tx0; tx <= tx1; ++tx) {
        const glm::vec2& t = tiles[std::size_t(ty) * std::size_t(L.tw) + std::size_t(tx)];
        if (t.x <= zhi && t.y >= zlo) return true;
      }
    return false;
  }

  static float cross2(const glm::vec2& a, const glm::vec2& b) { return a.x * b.y - a.y * b.x; }

  /// floor(v) and ceil(v) clamped to [lo, hi], without a libm call (v
  /// finite or not).
  static int floor_in(float v, int lo, int hi) {
    if (!(v > float(lo))) return lo;
    if (!(v < float(hi))) return hi;
    const int i = int(v);
    return float(i) > v ? i - 1 : i;
  }
  static int ceil_in(float v, int lo, int hi) {
    if (!(v > float(lo))) return lo;
    if (!(v < float(hi))) return hi;
    const int i = int(v);
    return float(i) < v ? i + 1 : i;
  }

  static bool in_triangle(const glm::vec2& p, const glm::vec2& a, const glm::vec2& b,
                          const glm::vec2& c) {
    const float d1 = cross2(b - a, p - a), d2 = cross2(c - b, p - b), d3 = cross2(a - c, p - c);
    const bool neg = d1 < 0.0f || d2 < 0.0f || d3 < 0.0f;
    const bool pos = d1 > 0.0f || d2 > 0.0f || d3 > 0.0f;
    return !(neg && pos);
  }

  /// The index of the cell of a sheet's raster under the point (x, y) of
  /// its frame (-1 off the raster).
  int cell_index(const Layer& L, float x, float y) const {
    const float fx = (x - L.x0) * L.inv_cell, fy = (y - L.y0) * L.inv_cell;
    if (!(fx >= 0.0f && fy >= 0.0f && fx < float(L.w) && fy < float(L.h))) return -1;
    return int(fy) * L.w + int(fx);
  }

  /// The cell under (x, y), when it names a quad (null otherwise).
  const Cell* cell_at(const Layer& L, int index) const {
    if (index < 0) return nullptr;
    const Cell& c = buf.cells[L.first_cell + std::uint32_t(index)];
    return c.quad != 0 ? &c : nullptr;
  }

  /// The rachis and barb parameters of the point (x, y) on quad q of a
  /// sheet: barycentric on the quad's triangle it is least outside of, kept
  /// within the quad.
  void params_at(std::uint32_t sheet, int q, float x, float y, float& t, float& u) const {
    const int side = int(sheet % 2);
    const std::size_t row = std::size_t(q) / kSteps;
    const int m = q % kSteps;
    const std::uint32_t v0 = first_vertex[sheet] + std::uint32_t(row * kPoints) + std::uint32_t(m);
    const glm::vec2 c[4] = {glm::vec2(buf.local[v0]), glm::vec2(buf.local[v0 + 1]),
                            glm::vec2(buf.local[v0 + kPoints + 1]), glm::vec2(buf.local[v0 + kPoints])};
    const glm::vec2 at(x, y);
    // Barycentrics of `at` on triangle (a0, a1, a2); returns the least.
    auto bary = [&](const glm::vec2& a0, const glm::vec2& a1, const glm::vec2& a2, float w[3]) {
      const float area = cross2(a1 - a0, a2 - a0);
      if (!(std::abs(area) > 0.0f)) {
        w[0] = 1.0f;
        w[1] = w[2] = 0.0f;
        return -1e30f;
      }
      w[1] = cross2(at - a0, a2 - a0) / area;
      w[2] = cross2(a1 - a0, at - a0) / area;
      w[0] = 1.0f - w[1] - w[2];
      return std::min(w[0], std::min(w[1], w[2]));
    };
    float wa[3], wb[3];
    const float ma = bary(c[0], c[1], c[2], wa), mb = bary(c[0], c[2], c[3], wb);
    // The fractions across the quad along the barbs (du) and the rows (dr),
    // from corners 0 (0, 0), 1 (1, 0), 2 (1, 1), 3 (0, 1).
    float du, dr;
    if (ma >= mb) {
      du = wa[1] + wa[2];
      dr = wa[2];
    } else {
      du = wb[1];
      dr = wb[1] + wb[2];
    }
    du = std::clamp(du, 0.0f, 1.0f);
    dr = std::clamp(dr, 0.0f, 1.0f);
    const std::vector<float>& ts = row_t[sheet / 2][std::size_t(side)];
    u = (float(m) + du) / float(kSteps);
    t = ts[row] + dr * (ts[row + 1] - ts[row]);
  }

  /// Whether the lines of a sphere (centre (x, y, z) in a sheet's frame,
  /// radius r; 0 for a point), along l over its band, can reach the box of
  /// the sheet's vertices.
  static bool sphere_may_meet(const Layer& L, const Line& l, float x, float y, float z, float r) {
    return !((x + l.x_hi + r < L.xmin) | (x + l.x_lo - r > L.xmax) | (y + l.y_hi + r < L.ymin) |
             (y + l.y_lo - r > L.ymax) | (z + l.z_hi + r < L.hmin) | (z + l.z_lo - r > L.hmax));
  }

  /// Whether a line through a point within `radius` of c (in the world),
  /// along the direction and over the band line_to() gave for the sheet,
  /// can meet it.
  bool may_meet(std::uint32_t sheet, const Line& line, const glm::vec3& c, float radius) const {
    const Layer& L = layers[sheet];
    const glm::vec3 d = c - L.origin;
    return sphere_may_meet(L, line, glm::dot(d, L.ex), glm::dot(d, L.ey), glm::dot(d, L.ez),
                           radius);
  }

  /// may_meet() of a whole feather's groups of probes at once, spheres of
  /// centres (x, y, z) and radii r: pass[g] for each.
  void may_meet_groups(std::uint32_t sheet, const Line& line, const std::vector<float>& x,
                       const std::vector<float>& y, const std::vector<float>& z,
                       const std::vector<float>& r, std::vector<std::uint8_t>& pass) const {
    const Layer& L = layers[sheet];
    const float ox = L.origin.x, oy = L.origin.y, oz = L.origin.z;
    const glm::vec3 u = L.ex, v = L.ey, w = L.ez;
    const std::size_t n = x.size();
    for (std::size_t g = 0; g < n; ++g) {
      const float dx = x[g] - ox, dy = y[g] - oy, dz = z[g] - oz;
      pass[g] = std::uint8_t(sphere_may_meet(L, line, dx * u.x + dy * u.y + dz * u.z,
                                             dx * v.x + dy * v.y + dz * v.z,
                                             dx * w.x + dy * w.y + dz * w.z, r[g]));
    }
  }

  /// The direction n of a feather's probe lines in a sheet's frame, and the
  /// band [lo, hi] of heights along them where a meeting counts; false when
  /// n is too oblique to the sheet for any to.
  bool line_to(std::uint32_t sheet, const glm::vec3& n, float lo, float hi, Line& line) const {
    const Layer& L = layers[sheet];
    if (L.w == 0) return false;
    line.dz = glm::dot(n, L.ez);
    if (!(std::abs(line.dz) >= kMinCos)) return false;
    line.dx = glm::dot(n, L.ex);
    line.dy = glm::dot(n, L.ey);
    line.lo = lo;
    line.hi = hi;
    line.x_lo = std::min(lo * line.dx, hi * line.dx);
    line.x_hi = std::max(lo * line.dx, hi * line.dx);
    line.y_lo = std::min(lo * line.dy, hi * line.dy);
    line.y_hi = std::max(lo * line.dy, hi * line.dy);
    line.z_lo = std::min(lo * line.dz, hi * line.dz);
    line.z_hi = std::max(lo * line.dz, hi * line.dz);
    return true;
  }

  /// Where the line p + h n meets a sheet at h in [lo, hi] (h along the
  /// line from p; n and the band as line_to() gives them): on the plane of
  /// the quad under p in the sheet's frame, then again on the quad under
  /// that meeting, until the quad stays the same (at most 4 steps). False
  /// where it does not. On success, h, the quad (its index in the sheet)
  /// and the meeting (mx, my) in the sheet's frame.
  bool meet(std::uint32_t sheet, const Line& line, const glm::vec3& p, float& h, int& quad,
            float& mx, float& my) const {
    const Layer& L = layers[sheet];
    const float dx = line.dx, dy = line.dy, dz = line.dz, lo = line.lo, hi = line.hi;
    const glm::vec3 d = p - L.origin;
    const float x = glm::dot(d, L.ex), y = glm::dot(d, L.ey), z = glm::dot(d, L.ez);
    // The line over [lo, hi] stays in a box: reject it off the sheet's.
    if (!sphere_may_meet(L, line, x, y, z, 0.0f)) return false;
    if (!tiles_may_meet(L, line, x, y, z)) return false;
    int index = cell_index(L, x, y);
    const Cell* c = cell_at(L, index);
    if (!c) {
      // Off the sheet under p: start from where the line crosses the
      // sheet's middle, lowest or highest height.
      for (const float at : {0.5f * (L.hmin + L.hmax), L.hmin, L.hmax}) {
        const float s = (at - z) / dz;
        index = cell_index(L, x + s * dx, y + s * dy);
        c = cell_at(L, index);
        if (c) break;
      }
      if (!c) return false;
    }
    float s = 0.0f;
    for (int k = 0; k < 4; ++k) {
      const float den = dz - c->gx * dx - c->gy * dy;
      if (!(std::abs(den) > 1e-6f)) return false;
      s = (c->h0 + c->gx * x + c->gy * y - z) / den;
      const int next_index = cell_index(L, x + s * dx, y + s * dy);
      if (next_index == index) break;  // the same cell: the same quad
      const Cell* next = cell_at(L, next_index);
      if (!next) return false;
      if (next->quad == c->quad) break;
      c = next;
      index = next_index;
    }
    if (!(s >= lo && s <= hi)) return false;
    h = s;
    quad = int(c->quad) - 1;
    mx = x + s * dx;
    my = y + s * dy;
    return true;
  }

  /// A meeting of probe `probe` of feather b (at its normal) with a sheet
  /// of feather a, at height h along the probe's line, inside the band
  /// where it is wrong (see the file comment): the moves it asks. `upward`:
  /// the probe's feather belongs on top (or the two face apart); `apart`:
  /// they face apart.
  void crossing(std::uint32_t b, Probe& probe, std::uint32_t a, int side_a, float ta, float ua_in,
                float h, bool upward, bool apart) {
    const float depth = upward ? h + gap : gap - h;
    probe.close = true;
    const float ua = std::clamp(ua_in, 0.0f, 1.0f);
    // The probe's own place: its barb parameter (0 on the rachis).
    const float ub = probe.side < 0 ? 0.0f : float(probe.j) / float(kSteps);
    if (ua + ub <= 0.0f && !apart) return;  // rachis on rachis: neither can give way
    // The one under turns its barbs down by the share ub / (1 + ub) (none on
    // its rachis); the one on top rises by the rest, its barbs turning up by
    // the fraction u of it and its rachis rising by the remainder.
    const float need = depth + 0.1f * gap;
    const float t_probe = probe.side < 0 ? float(probe.j) / 3.0f
                                         : row_t[b][std::size_t(probe.side)][std::size_t(probe.row)];
    if (apart) {
      // Both rise from their own skin, half the way each.
      const float half = 0.5f * need;
      ask(up, a, side_a, ta, ua, half * ua);
      ask_rachis(a, ta, half * (1.0f - ua));
      if (probe.side >= 0) ask(up, b, probe.side, t_probe, ub, half * ub);
      ask_rachis(b, t_probe, half * (1.0f - ub));
      return;
    }
    const float u_top = upward ? ub : ua, u_under = upward ? ua : ub;
    const float under = need * u_under / (1.0f + u_under);
    const float top = need - under;
    const std::uint32_t f_top = upward ? b : a, f_under = upward ? a : b;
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

/// The sheets whose world boxes come near a box: a uniform grid of cells of
/// about the median box's size, each box entered in every cell it overlaps.
class BoxGrid {
 public:
  void build(const std::vector<Layer>& layers) {
    std::vector<float> sizes;
    lo_ = glm::vec3(std::numeric_limits<float>::max());
    glm::vec3 hi = -lo_;
    for (std::size_t i = 0; i < layers.size(); ++i) {
      if (!usable(layers[i])) continue;
      const glm::vec3 e = layers[i].hi - layers[i].lo;
      sizes.push_back(std::max(e.x, std::max(e.y, e.z)));
      lo_ = glm::min(lo_, layers[i].lo);
      hi = glm::max(hi, layers[i].hi);
    }
    start_.assign(1, 0);
    entries_.clear();
    dims_ = glm::ivec3(0);
    if (sizes.empty()) return;
    std::nth_element(sizes.begin(), sizes.begin() + std::ptrdiff_t(sizes.size() / 2), sizes.end());
    cell_ = std::max(sizes[sizes.size() / 2], 1e-30f);
    const glm::vec3 extent = hi - lo_;
    // No more cells than a few per sheet, whatever the spread.
    const double most = 8.0 * double(sizes.size()) + 64.0;
    for (;;) {
      dims_ = glm::ivec3(glm::floor(extent / cell_)) + 1;
      if (double(dims_.x) * double(dims_.y) * double(dims_.z) <= most) break;
      cell_ *= 1.5f;
    }
    inv_ = 1.0f / cell_;
    const std::size_t count = std::size_t(dims_.x) * std::size_t(dims_.y) * std::size_t(dims_.z);
    start_.assign(count + 1, 0);
    for (int pass = 0; pass < 2; ++pass) {
      for (std::size_t i = 0; i < layers.size(); ++i) {
        if (!usable(layers[i])) continue;
        const glm::ivec3 a = cell_of(layers[i].lo), b = cell_of(layers[i].hi);
        for (int z = a.z; z <= b.z; ++z)
          for (int y = a.y; y <= b.y; ++y)
            for (int x = a.x; x <= b.x; ++x) {
              const std::size_t c = index(x, y, z);
              if (pass == 0)
                ++start_[c + 1];
              else
                entries_[fill_[c]++] = std::uint32_t(i);
            }
      }
      if (pass == 0) {
        for (std::size_t c = 0; c < count; ++c) start_[c + 1] += start_[c];
        entries_.assign(start_[count], 0);
        fill_.assign(start_.begin(), start_.end() - 1);
      }
    }
  }

  /// Every sheet whose box meets [lo, hi], in increasing index, into `out`.
  void query(const std::vector<Layer>& layers, const glm::vec3& lo, const glm::vec3& hi,
             std::vector<std::uint32_t>& out) const {
    out.clear();
    if (entries_.empty()) return;
    const glm::ivec3 a = cell_of(lo), b = cell_of(hi);
    for (int z = a.z; z <= b.z; ++z)
      for (int y = a.y; y <= b.y; ++y)
        for (int x = a.x; x <= b.x; ++x) {
          const std::size_t c = index(x, y, z);
          for (std::uint32_t e = start_[c]; e < start_[c + 1]; ++e) {
            const Layer& L = layers[entries_[e]];
            if (L.lo.x <= hi.x && L.lo.y <= hi.y && L.lo.z <= hi.z && L.hi.x >= lo.x &&
                L.hi.y >= lo.y && L.hi.z >= lo.z)
              out.push_back(entries_[e]);
          }
        }
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
  }

 private:
  static bool usable(const Layer& L) {
    return L.w > 0 && glm::all(glm::lessThanEqual(L.lo, L.hi));
  }
  glm::ivec3 cell_of(const glm::vec3& p) const {
    const glm::vec3 f = (p - lo_) * inv_;
    glm::ivec3 c;
    for (int k = 0; k < 3; ++k)
      c[k] = std::clamp(int(std::floor(std::clamp(f[k], -1.0f, float(dims_[k])))), 0, dims_[k] - 1);
    return c;
  }
  std::size_t index(int x, int y, int z) const {
    return (std::size_t(z) * std::size_t(dims_.y) + std::size_t(y)) * std::size_t(dims_.x) +
           std::size_t(x);
  }

  glm::vec3 lo_{0.0f};
  float cell_ = 1.0f, inv_ = 1.0f;
  glm::ivec3 dims_{0};
  std::vector<std::uint32_t> start_, fill_, entries_;
};

/// Bits 0..9 of v spread to every third bit.
std::uint32_t spread_bits(std::uint32_t v) {
  v &= 0x3FFu;
  v = (v | (v << 16)) & 0x030000FFu;
  v = (v | (v << 8)) & 0x0300F00Fu;
  v = (v | (v << 4)) & 0x030C30C3u;
  v = (v | (v << 2)) & 0x09249249u;
  return v;
}

/// Each feather's place on a Morton curve through the box of the roots at
/// their first motion sample (1024 steps a side; 0 without a pose or a
/// finite root).
std::vector<std::uint32_t> morton_keys(const std::vector<Feather>& feathers) {
  glm::vec3 lo(std::numeric_limits<float>::max()), hi(-std::numeric_limits<float>::max());
  auto usable = [](const Feather& f) {
    if (f.poses.empty()) return false;
    const glm::vec3& r = f.poses.front().rachis[0];
    return std::isfinite(r.x) && std::isfinite(r.y) && std::isfinite(r.z);
  };
  for (const Feather& f : feathers)
    if (usable(f)) {
      lo = glm::min(lo, f.poses.front().rachis[0]);
      hi = glm::max(hi, f.poses.front().rachis[0]);
    }
  std::vector<std::uint32_t> keys(feathers.size(), 0u);
  const float extent = std::max(hi.x - lo.x, std::max(hi.y - lo.y, hi.z - lo.z));
  if (!(extent > 0.0f) || !std::isfinite(extent)) return keys;
  const float scale = 1023.0f / extent;
  for (std::size_t i = 0; i < feathers.size(); ++i) {
    if (!usable(feathers[i])) continue;
    const glm::vec3 q = glm::clamp((feathers[i].poses.front().rachis[0] - lo) * scale, 0.0f, 1023.0f);
    keys[i] = spread_bits(std::uint32_t(q.x)) | (spread_bits(std::uint32_t(q.y)) << 1) |
              (spread_bits(std::uint32_t(q.z)) << 2);
  }
  return keys;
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

namespace {

/// The scratch of one feather's probes: the probes and their points, in
/// groups each with the sphere around its points (and the spheres as
/// columns, for the test of a whole feather's groups against a sheet at
/// once, and which of them pass it), and the sheets near them.
struct ProbeScratch {
  struct Group {
    std::uint32_t from, to;
    glm::vec3 centre;
    float radius;
  };
  std::vector<Probe> probes;
  std::vector<glm::vec3> points;
  std::vector<Group> groups;
  std::vector<float> group_x, group_y, group_z, group_r;
  std::vector<std::uint8_t> group_pass;
  std::vector<std::uint32_t> near;
};

/// What all rounds together may lift each rachis CV (scene units) and turn
/// each control barb (radians), and what they have so far.
struct Caps {
  float max_lift = 0.0f, max_turn = 0.0f;  // as options give them (infinite: none)
  std::vector<float> lift_cap, lifted, turned;
};

/// The solver's canonical order of the feathers and, per feather in it, its
/// id, root, layer, chord, sparse copy and sheet rows; the most motion
/// samples of any feather.
std::size_t prepare(Solver& s, const std::vector<Feather>& feathers,
                    const InterpenetrationOptions& options, int sheet_barbs) {
  // A canonical order, so that nothing depends on the input order: along a
  // Morton curve through the roots, then by id. Neighbours come close
  // together, so that the sheets one feather meets are mostly still in
  // cache for the next.
  s.order.resize(feathers.size());
  std::iota(s.order.begin(), s.order.end(), 0u);
  const std::vector<std::uint32_t> keys = morton_keys(feathers);
  std::stable_sort(s.order.begin(), s.order.end(), [&](std::uint32_t a, std::uint32_t b) {
    if (keys[a] != keys[b]) return keys[a] < keys[b];
    return feathers[a].id < feathers[b].id;
  });
  const std::size_t n = s.order.size();
  s.ids.resize(n);
  s.roots.resize(n);
  s.layer.assign(n, 0.0f);
  s.dirs.resize(n);
  s.sparse.resize(n);
  s.row_t.resize(n);
  std::size_t max_poses = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Feather& f = feathers[s.order[i]];
    s.ids[i] = f.id;
    if (s.order[i] < options.layers.size() && !std::isnan(options.layers[s.order[i]]))
      s.layer[i] = options.layers[s.order[i]];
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
  return max_poses;
}

/// The probes of feather i at the solver's sample: its rachis at a third,
/// two thirds and its tip, then each sheet row's samples, in groups (the
/// rachis's, then kGroup at a time along each row) with their spheres.
void gather_probes(const Solver& s, std::uint32_t i, ProbeScratch& ps) {
  const FeatherPose& p = s.feather(i).poses[s.pose];
  const Layer& L0 = s.layers[2 * i];
  const std::size_t count = 3 + std::size_t(kSteps) * (s.rows(i, 0) + s.rows(i, 1));
  ps.probes.resize(count);
  ps.points.resize(count);
  ps.groups.clear();
  std::size_t at = 0;
  auto group = [&](std::size_t from) {
    glm::vec3 lo = ps.points[from], hi = ps.points[from];
    for (std::size_t k = from; k < at; ++k) {
      lo = glm::min(lo, ps.points[k]);
      hi = glm::max(hi, ps.points[k]);
    }
    ps.groups.push_back({std::uint32_t(from), std::uint32_t(at), 0.5f * (lo + hi),
                         0.5f * glm::length(hi - lo)});
  };
  for (int j = 1; j < 4; ++j) {
    ps.probes[at] = {-1, std::uint8_t(j), 0, false};
    ps.points[at++] = bezier_eval(p.rachis, kThirds[j]);
  }
  group(0);
  for (int side = 0; side < 2; ++side) {
    const std::uint32_t first = s.first_vertex[2 * i + std::uint32_t(side)];
    for (std::size_t row = 0; row < s.rows(i, side); ++row) {
      std::size_t from = at;
      for (int j = 1; j < kPoints; ++j) {
        ps.probes[at] = {std::int8_t(side), std::uint8_t(j), std::uint16_t(row), false};
        const glm::vec3& q = s.buf.local[first + row * kPoints + std::size_t(j)];
        ps.points[at++] = L0.origin + q.x * L0.ex + q.y * L0.ey + q.z * L0.ez;
        if (j % kGroup == 0) {
          group(from);
          from = at;
        }
      }
    }
  }
  const std::size_t groups = ps.groups.size();
  ps.group_x.resize(groups);
  ps.group_y.resize(groups);
  ps.group_z.resize(groups);
  ps.group_r.resize(groups);
  ps.group_pass.resize(groups);
  for (std::size_t gi = 0; gi < groups; ++gi) {
    ps.group_x[gi] = ps.groups[gi].centre.x;
    ps.group_y[gi] = ps.groups[gi].centre.y;
    ps.group_z[gi] = ps.groups[gi].centre.z;
    ps.group_r[gi] = ps.groups[gi].radius;
  }
}

/// Probes feather i against every sheet near it, recording each crossing
/// (Solver::crossing); the number of its probes found too close.
std::size_t probe_feather(Solver& s, std::uint32_t i, const BoxGrid& grid, ProbeScratch& ps) {
  const float gap = s.gap, reach = s.reach;
  const float r = gap + reach;  // each probe line runs from p - r n to p + r n
  const glm::vec3 normal = s.feather(i).poses[s.pose].skin_normal;
  gather_probes(s, i, ps);
  // Every probe line lies in the box of the probes grown by r along the
  // normal.
  glm::vec3 lo = ps.points[0], hi = ps.points[0];
  for (const glm::vec3& q : ps.points) {
    lo = glm::min(lo, q);
    hi = glm::max(hi, q);
  }
  const glm::vec3 centre = 0.5f * (lo + hi);
  const float radius = 0.5f * glm::length(hi - lo);
  const glm::vec3 pad = r * glm::abs(normal);
  grid.query(s.layers, lo - pad, hi + pad, ps.near);
  for (const std::uint32_t a : ps.near) {
    const std::uint32_t fa = a / 2;
    if (fa == i || s.ids[fa] == s.ids[i]) continue;
    // Feathers facing apart (skin normals more than 90 degrees apart) grow
    // from different sheets of the skin (the two faces of a wing): each
    // belongs on its own side, and a vane above the probe, on its side, is
    // wrong. Otherwise a sheet on top of the probe's feather below p + gap n
    // is wrong, and so is a sheet under it above p - gap n.
    const bool apart = glm::dot(s.normals[fa], normal) < 0.0f;
    const bool upward = apart || s.on_top(i, fa);
    const float band_lo = upward ? -gap : -reach, band_hi = upward ? reach : gap;
    Line line;
    if (!s.line_to(a, normal, band_lo, band_hi, line)) continue;
    if (!s.may_meet(a, line, centre, radius)) continue;
    s.may_meet_groups(a, line, ps.group_x, ps.group_y, ps.group_z, ps.group_r, ps.group_pass);
    for (std::size_t gi = 0; gi < ps.groups.size(); ++gi) {
      if (!ps.group_pass[gi]) continue;
      const ProbeScratch::Group& g = ps.groups[gi];
      for (std::uint32_t k = g.from; k < g.to; ++k) {
        float h, mx, my, t, u;
        int q;
        if (!s.meet(a, line, ps.points[k], h, q, mx, my)) continue;
        s.params_at(a, q, mx, my, t, u);
        s.crossing(i, ps.probes[k], fa, int(a % 2), t, u, h, upward, apart);
      }
    }
  }
  std::size_t close = 0;
  for (const Probe& pr : ps.probes)
    if (pr.close) ++close;
  return close;
}

/// Applies one round's moves to every feather at once (Jacobi: every move
/// came from the same snapshot), within the caps; marks in `next` the
/// feathers that moved, and calls options.constrain on them.
void apply_moves(Solver& s, std::vector<Feather>& feathers, Caps& caps,
                 const InterpenetrationOptions& options, std::vector<std::uint8_t>& next,
                 InterpenetrationStats& stats) {
  const std::size_t n = s.order.size();
  for (std::uint32_t i = 0; i < n; ++i) {
    if (!s.present[i]) continue;
    Feather& f = feathers[s.order[i]];
    FeatherPose& p = f.poses[s.pose];
    // The rachis rises, carrying every control barb by its root's rise.
    float* rise = &s.rachis_up[4 * std::size_t(i)];
    float* done = &caps.lifted[4 * std::size_t(i)];
    if (std::isfinite(caps.max_lift)) {
      const float cap = caps.lift_cap[i];  // of the rachis as it came in
      for (std::size_t j = 1; j < 4; ++j) {
        rise[j] = std::max(0.0f, std::min(rise[j], cap - done[j]));
        done[j] += rise[j];
      }
    }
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
        float angle = s.up[at] - s.down[at];
        if (std::isfinite(caps.max_turn)) {
          const float total = std::clamp(caps.turned[at] + angle, -caps.max_turn, caps.max_turn);
          angle = total - caps.turned[at];
          caps.turned[at] = total;
        }
        if (angle != 0.0f && Solver::turn_barb(p, side, k, angle)) {
          ++stats.moved;
          next[i] = 1;
        }
      }
    if (next[i] && options.constrain) options.constrain(f, s.pose);
  }
}

/// Solves the solver's motion sample: rounds of probes and moves until no
/// probe is too close or the rounds run out.
void solve_sample(Solver& s, std::vector<Feather>& feathers, const InterpenetrationOptions& options,
                  float max_lift, float max_turn, InterpenetrationStats& stats) {
  const std::size_t n = s.order.size();
  const int iterations = std::max(options.iterations, 0);
  s.build_topology();
  s.up.assign(2 * n * Limits::kMaxControlBarbs, 0.0f);
  s.down.assign(s.up.size(), 0.0f);
  s.rachis_up.assign(4 * n, 0.0f);
  // What every round so far has lifted each rachis CV and turned each
  // control barb, against the caps.
  Caps caps;
  caps.max_lift = max_lift;
  caps.max_turn = max_turn;
  caps.lifted.assign(4 * n, 0.0f);
  caps.turned.assign(s.up.size(), 0.0f);
  caps.lift_cap.assign(n, 0.0f);
  if (std::isfinite(max_lift))
    for (std::uint32_t i = 0; i < n; ++i)
      if (s.present[i])
        caps.lift_cap[i] = max_lift * bezier_arc_length(s.feather(i).poses[s.pose].rachis);
  std::vector<std::uint8_t> active(s.present.begin(), s.present.end()), next(n);
  ProbeScratch ps;
  BoxGrid grid;
  for (int round = 0;; ++round) {
    s.place_vertices(active);  // every feather moved last round is active
    grid.build(s.layers);
    std::fill(s.up.begin(), s.up.end(), 0.0f);
    std::fill(s.down.begin(), s.down.end(), 0.0f);
    std::fill(s.rachis_up.begin(), s.rachis_up.end(), 0.0f);
    std::fill(next.begin(), next.end(), std::uint8_t(0));
    std::size_t close = 0, cast = 0;
    for (std::uint32_t i = 0; i < n; ++i) {
      if (!active[i]) continue;
      const std::size_t c = probe_feather(s, i, grid, ps);
      cast += ps.probes.size();
      close += c;
      if (c > 0) next[i] = 1;
    }
    if (round == 0) {
      stats.probes += cast;
      stats.close_before += close;
    }
    stats.rounds = std::max(stats.rounds, round + 1);
    if (close == 0 || round == iterations) {
      stats.close_after += close;
      return;
    }
    apply_moves(s, feathers, caps, options, next, stats);
    std::swap(active, next);
  }
}

}  // namespace

InterpenetrationStats resolve_interpenetration(std::vector<Feather>& feathers,
                                               const InterpenetrationOptions& options) {
  InterpenetrationStats stats;
  if (feathers.empty()) return stats;
  const float gap = options.gap, reach = options.reach;
  // The caps on what all rounds together may lift a rachis and turn a barb.
  const float max_lift = std::isnan(options.max_lift) ? 0.0f : std::max(options.max_lift, 0.0f);
  const float max_turn = std::isnan(options.max_barb_turn)
                             ? 0.0f
                             : std::max(options.max_barb_turn, 0.0f) * 3.14159265358979f / 180.0f;
  if (!(gap > 0.0f) || !std::isfinite(gap) || !(reach > 0.0f) || !std::isfinite(reach))
    return stats;
  const int sheet_barbs = std::clamp(options.sheet_barbs, 2, kMaxSheetBarbs);

  // This thread's buffers (unless a constrain that solves again is using
  // them).
  ScratchLease<Buffers> lease;
  Solver s(lease.get());
  s.feathers = &feathers;
  s.gap = gap;
  s.reach = reach;
  const std::size_t max_poses = prepare(s, feathers, options, sheet_barbs);
  const std::size_t n = s.order.size();
  for (s.pose = 0; s.pose < max_poses; ++s.pose) {
    s.present.assign(n, 0);
    s.normals.assign(n, glm::vec3(0.0f));
    bool any = false;
    for (std::size_t i = 0; i < n; ++i) {
      const Feather& f = feathers[s.order[i]];
      if (s.pose >= f.poses.size() || s.row_t[i][0].size() + s.row_t[i][1].size() == 0) continue;
      s.present[i] = 1;
      s.normals[i] = f.poses[s.pose].skin_normal;
      any = true;
    }
    if (any) solve_sample(s, feathers, options, max_lift, max_turn, stats);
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

constexpr int kMeasureSegments = 4;
constexpr int kMeasurePoints = kMeasureSegments + 1;

/// Every barb of every feather at one motion sample, as feather_detail grows
/// it at full detail, as polylines of kMeasurePoints; and the sheets of
/// triangles that join each side's neighbouring barbs.
struct ExpandedSample {
  std::vector<glm::vec3> points;  // kMeasurePoints per barb
  std::vector<std::uint32_t> barb_owner;
  std::vector<RTCGrid> grids;        // the sheets: a grid per side
  std::vector<std::uint32_t> owner;  // feather of each grid
};

/// The expanded vanes of every feather, a sample per motion sample (the
/// first alone when `first_only`).
std::vector<ExpandedSample> expanded_vanes(const std::vector<Feather>& feathers, bool first_only) {
  std::size_t max_poses = 0;
  for (const Feather& f : feathers) max_poses = std::max(max_poses, f.poses.size());
  if (first_only) max_poses = std::min<std::size_t>(max_poses, 1);
  std::vector<ExpandedSample> samples(max_poses);
  Expansion ex;
  for (std::uint32_t fi = 0; fi < feathers.size(); ++fi) {
    const Feather& f = feathers[fi];
    if (f.poses.empty()) continue;
    FeatherSet set;
    set.feathers.push_back(f);
    if (first_only) set.feathers[0].poses.resize(1);
    const std::size_t poses = set.feathers[0].poses.size();
    set.times.resize(poses);
    for (std::size_t i = 0; i < poses; ++i) set.times[i] = float(i);
    expand(set, control_bound(set), 1e38f, ex);
    const int left = full_barb_count(f, kLeft), right = full_barb_count(f, kRight);
    const bool sides_known = left >= 0 && right >= 0 && left + right == ex.barbs.curves;
    for (std::size_t pose = 0; pose < ex.barbs.P.size() && pose < samples.size(); ++pose) {
      const std::vector<float>& P = ex.barbs.P[pose];
      ExpandedSample& out = samples[pose];
      const std::uint32_t first = std::uint32_t(out.points.size());
      for (int c = 0; c < ex.barbs.curves; ++c) {
        Cubic3 cubic;
        for (std::size_t j = 0; j < 4; ++j) {
          const std::size_t o = std::size_t(c) * 12u + j * 3u;
          cubic[j] = glm::vec3(P[o], P[o + 1], P[o + 2]);
        }
        for (int k = 0; k < kMeasurePoints; ++k)
          out.points.push_back(bezier_eval(cubic, float(k) / float(kMeasureSegments)));
        out.barb_owner.push_back(fi);
      }
      // A sheet per side, joining its neighbouring barbs (one over all the
      // barbs when the sides are not known).
      auto sheet = [&](int from, int to) {
        if (to - from < 2) return;
        RTCGrid grid;
        grid.startVertexID = first + std::uint32_t(from * kMeasurePoints);
        grid.stride = kMeasurePoints;
        grid.width = kMeasurePoints;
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
  for (ExpandedSample& smp : samples) smp.points.push_back(glm::vec3(0.0f));  // Embree's padding
  return samples;
}

/// The measures on one expansion of the vanes: the close pairs (when
/// `pairs`, over every motion sample) and the covered skin points (when
/// given, at the first sample).
VaneMeasures measure(const std::vector<Feather>& feathers, bool pairs,
                     const std::vector<glm::vec3>& points, const std::vector<glm::vec3>& normals,
                     float reach) {
  VaneMeasures out;
  const bool cover = !points.empty() && points.size() == normals.size() && reach > 0.0f &&
                     std::isfinite(reach);
  if (feathers.empty() || (!pairs && !cover)) return out;
  std::vector<std::uint64_t> ids(feathers.size());
  for (std::size_t i = 0; i < feathers.size(); ++i) ids[i] = feathers[i].id;
  const std::vector<ExpandedSample> samples = expanded_vanes(feathers, !pairs);
  for (std::size_t k = 0; k < samples.size(); ++k) {
    const ExpandedSample& smp = samples[k];
    if (smp.grids.empty()) continue;
    const Sheets sheets(smp.points, smp.grids, pierce_filter);
    if (k == 0 && cover)
      for (std::size_t i = 0; i < points.size(); ++i)
        if (sheets.blocked(points[i], normals[i], reach)) ++out.covered;
    if (!pairs) continue;
    PierceContext c;
    rtcInitIntersectContext(&c.base);
    c.owner = &smp.owner;
    c.ids = &ids;
    for (std::size_t b = 0; b < smp.barb_owner.size(); ++b) {
      c.id = ids[smp.barb_owner[b]];
      for (int j = 0; j < kMeasureSegments; ++j) {
        const glm::vec3& a = smp.points[b * kMeasurePoints + std::size_t(j)];
        const glm::vec3 d = smp.points[b * kMeasurePoints + std::size_t(j) + 1] - a;
        if (d == glm::vec3(0.0f)) continue;
        c.hits.clear();
        sheets.cast(c.base, a, d, 1.0f);
        std::sort(c.hits.begin(), c.hits.end());
        c.hits.erase(std::unique(c.hits.begin(), c.hits.end()), c.hits.end());
        out.close_pairs += c.hits.size();
      }
    }
  }
  return out;
}

}  // namespace

std::size_t count_close_pairs(const std::vector<Feather>& feathers) {
  return measure(feathers, true, {}, {}, 0.0f).close_pairs;
}

std::size_t count_covered(const std::vector<Feather>& feathers,
                          const std::vector<glm::vec3>& points,
                          const std::vector<glm::vec3>& normals, float reach) {
  return measure(feathers, false, points, normals, reach).covered;
}

VaneMeasures measure_vanes(const std::vector<Feather>& feathers,
                           const std::vector<glm::vec3>& points,
                           const std::vector<glm::vec3>& normals, float reach) {
  return measure(feathers, true, points, normals, reach);
}

FEATHERS_NAMESPACE_END
}  // namespace feathers
