// Follicle placement: maximal Poisson-disk sampling of the rest mesh's
// surface with a spacing that varies over the UVs.
//
// The spacing field is r(uv) = spacing_factor * length(uv) / sqrt(density(uv))
// where the region and density let follicles grow, and "nothing" elsewhere.
// Two follicles conflict when their distance (straight, in the rest pose) is
// below the LARGER of their two spacings: no follicle lies within its own
// spacing of another, so a small feather next to a large one keeps clear of
// the large one's disk.
//
// 1. Strata. Every triangle is one stratum; where a map is used, triangles
//    larger than the spacing are bisected down to about the spacing (or a
//    texel, away from the edges of the region), so that a painted detail
//    inside a large triangle is seen. Each stratum gets the smallest spacing
//    found at its corners and centroid.
// 2. Estimate. The count is about kPacking * integral of 1 / r^2 over the
//    area (the density of a saturated random packing); past max_follicles
//    the system is refused before anything is generated.
// 3. Dart throwing. kDraws candidates per r^2 of area are drawn (stratum
//    chosen by area / r^2, point uniform in it) from a std::mt19937_64 seeded
//    with the seed and the system index, converted to numbers with our own
//    integer-to-float mapping. Each candidate is kept when nothing conflicts;
//    the neighbour test uses hash grids, one per power-of-two spacing level,
//    so the test stays local however much the spacing varies.
// 4. Gap filling. Each stratum is bisected (longest edge, in space) into
//    pieces, dropping a piece as soon as one follicle's disk covers it, down
//    to kFillLeaf * r; a leaf still uncovered gets one more candidate. A
//    candidate is refused only within a spacing of a follicle, so with a
//    constant spacing r every point where follicles grow is within
//    (1 + kFillLeaf) * r of one, and almost every point within r: the set is
//    maximal up to the leaves. (About 0.66 / r^2 follicles; the hexagonal
//    packing that a spacing of r would allow at best has 1.15 / r^2.)
//
// Everything runs in one thread in a fixed order, so the same inputs give
// the same follicles in the same order.
#include "feathers/solvers/placement.h"

#include "feathers/core/hash.h"

#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

namespace {

/// Candidates drawn in the dart-throwing pass, per r^2 of area.
constexpr double kDraws = 8.0;
/// Gap-filling leaves are at most this fraction of the local spacing across.
constexpr double kFillLeaf = 0.25;
/// Follicles per r^2 of area that the sampling gives away from boundaries:
/// measured 0.65 .. 0.67. (Random sequential packing saturates at 0.547 of
/// the plane covered by disks of radius r / 2, 0.697 / r^2; a hexagonal
/// packing has 1.155 / r^2.)
constexpr double kPacking = 0.66;
/// Bisection depth limits (a piece halves its area at every level).
constexpr int kMaxMapDepth = 18;
/// Where a map is used, triangles are split into pieces no larger than this
/// many spacings (or than a texel).
constexpr double kPieceSize = 1.0;
constexpr int kMaxFillDepth = 64;
/// Spacing levels are powers of two above the smallest spacing.
constexpr int kMaxLevels = 64;

// ---------------------------------------------------------------------------
// Messages.

std::string number_text(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::string number_text(float v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::string uv_text(const glm::vec2& uv) {
  return "(" + number_text(uv.x) + ", " + number_text(uv.y) + ")";
}

// ---------------------------------------------------------------------------
// Random numbers: std::mt19937_64 is specified bit for bit by the standard;
// the conversions to numbers are ours.

class Random {
 public:
  Random(std::uint64_t seed, int system_index)
      : engine_(mix64(seed ^ mix64(std::uint64_t(system_index) + 0x66656174686572ull))) {}

  /// Uniform in [0, 1): the top 53 bits of one engine output.
  double uniform01() { return double(engine_() >> 11) * 0x1p-53; }

 private:
  std::mt19937_64 engine_;
};

// ---------------------------------------------------------------------------
// The spacing field.

class SpacingField {
 public:
  SpacingField(const FeatherSystem& system, std::string prefix)
      : system_(system), prefix_(std::move(prefix)) {
    uses_maps_ =
        system.region || system.bare || system.density.is_map() || system.length.is_map();
    if (!uses_maps_) constant_ = evaluate(glm::vec2(0.0f));
  }

  bool uses_maps() const { return uses_maps_; }

  /// The spacing at uv, or 0 where nothing grows. Throws InputError for an
  /// unusable density, length or spacing where follicles would grow.
  double at(const glm::vec2& uv) const { return uses_maps_ ? evaluate(uv) : constant_; }

  /// Texels per unit of u and of v of the finest map used (0 without maps).
  glm::dvec2 texels_per_unit() const {
    glm::dvec2 t(0.0);
    auto add = [&](const TextureMap* map) {
      if (!map) return;
      t.x = std::max(t.x, double(map->width()));
      t.y = std::max(t.y, double(map->height()));
    };
    add(system_.region.get());
    add(system_.bare.get());
    add(system_.density.map.get());
    add(system_.length.map.get());
    return t;
  }

 private:
  std::string where(const Attribute& a, const glm::vec2& uv) const {
    return a.is_map() ? " at uv " + uv_text(uv) : std::string();
  }

  double evaluate(const glm::vec2& uv) const {
    if (system_.region && !(system_.region->sample(uv).r >= 0.5f)) return 0.0;
    if (system_.bare && system_.bare->sample(uv).r >= 0.5f) return 0.0;
    const float density = system_.density.at(uv);
    if (!std::isfinite(density))
      throw InputError(prefix_ + "density is " + number_text(density) + where(system_.density, uv) +
                       "; expected a finite number");
    if (density <= 0.0f) return 0.0;
    const float length = system_.length.at(uv);
    // A length map painted to 0 grows nothing there (docs/groom.md).
    if (system_.length.is_map() && length <= 0.0f) return 0.0;
    if (!(std::isfinite(length) && length > 0.0f))
      throw InputError(prefix_ + "length is " + number_text(length) + where(system_.length, uv) +
                       " where density is " + number_text(density) +
                       "; expected a positive finite length where density > 0");
    const double r = double(system_.spacing_factor) * double(length) / std::sqrt(double(density));
    if (!(std::isfinite(r) && r > 0.0)) {
      const bool mapped = system_.density.is_map() || system_.length.is_map();
      throw InputError(prefix_ + "spacing * length / sqrt(density) is " + number_text(r) +
                       (mapped ? " at uv " + uv_text(uv) : std::string()) +
                       "; expected a positive finite distance");
    }
    return r;
  }

  const FeatherSystem& system_;
  std::string prefix_;
  bool uses_maps_ = false;
  double constant_ = 0.0;
};

// ---------------------------------------------------------------------------
// Points on the mesh.

struct SurfacePoint {
  glm::vec3 barycentric;
  glm::vec2 uv;
  glm::dvec3 position;
};

class Surface {
 public:
  explicit Surface(const Mesh& mesh) : mesh_(mesh), has_uvs_(mesh.has_uvs()) {}

  glm::dvec3 corner(int triangle, int i) const {
    return glm::dvec3(mesh_.points[std::size_t(mesh_.triangles[std::size_t(triangle)][i])]);
  }
  glm::vec2 corner_uv(int triangle, int i) const {
    return mesh_.uvs[std::size_t(mesh_.triangle_uvs[std::size_t(triangle)][i])];
  }

  /// The position of (b1, b2) in a triangle, in double precision.
  glm::dvec3 position(int triangle, const glm::dvec2& b) const {
    return corner(triangle, 0) * (1.0 - b.x - b.y) + corner(triangle, 1) * b.x +
           corner(triangle, 2) * b.y;
  }

  /// The point at (b1, b2), with weights rounded to floats that are >= 0
  /// and sum to 1; position and uv are computed from those floats.
  SurfacePoint point(int triangle, const glm::dvec2& b) const {
    float b1 = std::clamp(float(b.x), 0.0f, 1.0f);
    float b2 = std::clamp(float(b.y), 0.0f, 1.0f);
    float b0 = 1.0f - b1 - b2;
    if (b0 < 0.0f) {
      const float s = b1 + b2;
      b1 /= s;
      b2 = 1.0f - b1;
      b0 = 0.0f;
    }
    SurfacePoint p;
    p.barycentric = glm::vec3(b0, b1, b2);
    p.position = corner(triangle, 0) * double(b0) + corner(triangle, 1) * double(b1) +
                 corner(triangle, 2) * double(b2);
    p.uv = has_uvs_ ? corner_uv(triangle, 0) * b0 + corner_uv(triangle, 1) * b1 +
                          corner_uv(triangle, 2) * b2
                    : glm::vec2(0.0f);
    return p;
  }

  double area(int triangle) const {
    const glm::dvec3 p0 = corner(triangle, 0);
    return 0.5 * glm::length(glm::cross(corner(triangle, 1) - p0, corner(triangle, 2) - p0));
  }

 private:
  const Mesh& mesh_;
  bool has_uvs_;
};

/// A piece of a triangle: the (b1, b2) barycentric coordinates of its corners.
struct Piece {
  glm::dvec2 b[3];
};

const Piece kWholeTriangle{{glm::dvec2(0.0, 0.0), glm::dvec2(1.0, 0.0), glm::dvec2(0.0, 1.0)}};

/// The two halves of a piece split at the midpoint of edge (i, i + 1).
void bisect(const Piece& p, int i, Piece& first, Piece& second) {
  const int j = (i + 1) % 3, k = (i + 2) % 3;
  const glm::dvec2 m = 0.5 * (p.b[i] + p.b[j]);
  first = Piece{{p.b[i], m, p.b[k]}};
  second = Piece{{m, p.b[j], p.b[k]}};
}

/// A uniformly distributed point of a piece.
glm::dvec2 random_in(const Piece& p, Random& random) {
  const double s = std::sqrt(random.uniform01());
  const double t = random.uniform01();
  return p.b[0] * (1.0 - s) + p.b[1] * (s * (1.0 - t)) + p.b[2] * (s * t);
}

/// A stratum: a triangle or a piece of one, with the smallest spacing seen on it.
struct Stratum {
  int triangle = 0;
  std::uint32_t piece = 0;  ///< 1 + index of its piece; 0: the whole triangle
  double spacing = 0.0;
};

/// A piece as kept: its corners are dyadic fractions, exact in floats.
struct StoredPiece {
  explicit StoredPiece(const Piece& p) {
    for (int i = 0; i < 3; ++i) b[i] = glm::vec2(p.b[i]);
  }
  Piece piece() const { return Piece{{glm::dvec2(b[0]), glm::dvec2(b[1]), glm::dvec2(b[2])}}; }
  glm::vec2 b[3];
};

/// The strata of a mesh for a spacing field, the weights to draw them by
/// and the integral of 1 / r^2 over where follicles grow.
struct Strata {
  std::vector<Stratum> strata;
  std::vector<StoredPiece> pieces;
  std::vector<double> cdf;  ///< running sum of area / spacing^2
  double expected = 0.0;    ///< integral of 1 / r^2

  Piece piece(const Stratum& s) const {
    return s.piece == 0 ? kWholeTriangle : pieces[s.piece - 1].piece();
  }
  void add(int triangle, const Piece* piece, double spacing, double area) {
    std::uint32_t index = 0;
    if (piece) {
      pieces.emplace_back(*piece);
      index = std::uint32_t(pieces.size());
    }
    strata.push_back(Stratum{triangle, index, spacing});
    cdf.push_back((cdf.empty() ? 0.0 : cdf.back()) + area / (spacing * spacing));
  }
};

/// Splits a triangle where a map is used: a piece is bisected at its longest
/// edge while it spans more than kPieceSize times the spacing there (the
/// smallest at its corners and centroid; where nothing grows at those, the
/// spacing of the nearest enclosing piece that has one, or the smallest
/// spacing at any triangle's corners and centroid) and either more than a
/// texel or across the edge of where follicles grow. A painted detail
/// inside a large triangle is seen, the edge of a region is followed at the
/// scale of the spacing however coarse the map, and a fine map on a fine
/// mesh costs no more than its triangles.
class MapStrata {
 public:
  MapStrata(const Surface& surface, const SpacingField& field, Strata& out)
      : surface_(surface), field_(field), out_(out), texels_(field.texels_per_unit()) {}

  void set_reference(double r) { reference_ = r; }

  void triangle(int t, double area) {
    Node root;
    root.piece = kWholeTriangle;
    for (int i = 0; i < 3; ++i) {
      root.uv[i] = glm::dvec2(surface_.corner_uv(t, i));
      root.p[i] = surface_.corner(t, i);
      root.r[i] = field_.at(glm::vec2(root.uv[i]));
    }
    root.inherited = reference_;
    stack_.assign(1, root);
    while (!stack_.empty()) {
      const Node n = stack_.back();
      stack_.pop_back();
      const glm::dvec2 centre_uv = (n.uv[0] + n.uv[1] + n.uv[2]) / 3.0;
      const double r_centre = field_.at(glm::vec2(centre_uv));
      double r_min = 0.0, inverse_sum = 0.0;
      int growing = 0;
      for (const double r : {n.r[0], n.r[1], n.r[2], r_centre}) {
        if (r <= 0.0) continue;
        r_min = r_min > 0.0 ? std::min(r_min, r) : r;
        inverse_sum += 1.0 / (r * r);
        ++growing;
      }
      const double scale = r_min > 0.0 ? r_min : n.inherited;
      double uv_longest = 0.0, longest = 0.0;
      int edge = 0;
      for (int i = 0; i < 3; ++i) {
        const int j = (i + 1) % 3;
        const glm::dvec2 d = (n.uv[j] - n.uv[i]) * texels_;
        uv_longest = std::max(uv_longest, glm::dot(d, d));
        const double len = glm::dot(n.p[j] - n.p[i], n.p[j] - n.p[i]);
        if (len > longest) {
          longest = len;
          edge = i;
        }
      }
      const bool mixed = growing > 0 && growing < 4;
      const bool split = n.depth < kMaxMapDepth && (uv_longest > 1.0 || mixed) &&
                         !(scale > 0.0 && longest <= kPieceSize * kPieceSize * scale * scale);
      if (!split) {
        if (r_min <= 0.0) continue;
        const double piece_area = area * std::ldexp(1.0, -n.depth);
        out_.add(t, n.depth == 0 ? nullptr : &n.piece, r_min, piece_area);
        out_.expected += piece_area * inverse_sum / 4.0;
        continue;
      }
      // Bisect edge (i, j) at m; k is the opposite corner.
      const int i = edge, j = (edge + 1) % 3, k = (edge + 2) % 3;
      const glm::dvec2 m_uv = 0.5 * (n.uv[i] + n.uv[j]);
      const double r_m = field_.at(glm::vec2(m_uv));
      Node a, b;
      bisect(n.piece, edge, a.piece, b.piece);
      a.uv[0] = n.uv[i], a.uv[1] = m_uv, a.uv[2] = n.uv[k];
      b.uv[0] = m_uv, b.uv[1] = n.uv[j], b.uv[2] = n.uv[k];
      const glm::dvec3 m_p = 0.5 * (n.p[i] + n.p[j]);
      a.p[0] = n.p[i], a.p[1] = m_p, a.p[2] = n.p[k];
      b.p[0] = m_p, b.p[1] = n.p[j], b.p[2] = n.p[k];
      a.r[0] = n.r[i], a.r[1] = r_m, a.r[2] = n.r[k];
      b.r[0] = r_m, b.r[1] = n.r[j], b.r[2] = n.r[k];
      a.inherited = b.inherited = scale;
      a.depth = b.depth = n.depth + 1;
      stack_.push_back(b);
      stack_.push_back(a);
    }
  }

 private:
  struct Node {
    Piece piece;
    glm::dvec2 uv[3];
    glm::dvec3 p[3];
    double r[3];             ///< spacing at the corners; 0: nothing grows
    double inherited = 0.0;  ///< the spacing of an enclosing piece; 0: none known
    int depth = 0;
  };

  const Surface& surface_;
  const SpacingField& field_;
  Strata& out_;
  glm::dvec2 texels_;
  double reference_ = 0.0;
  std::vector<Node> stack_;
};

// ---------------------------------------------------------------------------
// Neighbour search: hash grids of cubic cells.

/// Points in cubic cells of twice a search radius: a ball of that radius
/// lies in the 2 x 2 x 2 cells nearest its centre.
class CellGrid {
 public:
  explicit CellGrid(double radius) : inv_cell_(0.5 / radius) { slots_.resize(64); }

  void insert(const glm::dvec3& p, int sample) {
    const Key key = key_of(p);
    std::size_t s = find(key);
    if (slots_[s].head < 0) {
      if ((used_ + 1) * 2 > slots_.size()) {
        grow();
        s = find(key);
      }
      slots_[s].key = key;
      ++used_;
    }
    samples_.push_back(sample);
    next_.push_back(slots_[s].head);
    slots_[s].head = int(samples_.size()) - 1;
  }

  /// Calls visit(sample) for the samples of the 8 cells around p (all
  /// within the radius of p, and more) until it returns true; returns
  /// whether it did.
  template <class Visit>
  bool any_near(const glm::dvec3& p, Visit&& visit) const {
    const glm::dvec3 q = p * inv_cell_;
    const Key c = key_of(p);
    const std::int64_t x0 = c.x - (q.x - double(c.x) < 0.5 ? 1 : 0);
    const std::int64_t y0 = c.y - (q.y - double(c.y) < 0.5 ? 1 : 0);
    const std::int64_t z0 = c.z - (q.z - double(c.z) < 0.5 ? 1 : 0);
    for (std::int64_t z = z0; z <= z0 + 1; ++z)
      for (std::int64_t y = y0; y <= y0 + 1; ++y)
        for (std::int64_t x = x0; x <= x0 + 1; ++x) {
          const Slot& slot = slots_[find(Key{x, y, z})];
          for (int e = slot.head; e >= 0; e = next_[std::size_t(e)])
            if (visit(samples_[std::size_t(e)])) return true;
        }
    return false;
  }

 private:
  struct Key {
    std::int64_t x = 0, y = 0, z = 0;
    bool operator==(const Key& o) const { return x == o.x && y == o.y && z == o.z; }
  };
  struct Slot {
    Key key;
    int head = -1;  ///< first entry of the cell; -1: the slot is free
  };

  static std::int64_t cell_of(double v) {
    const double limit = 0x1p60;
    const double f = std::floor(v);
    return std::int64_t(f < -limit ? -limit : f > limit ? limit : f);  // NaN -> limit side
  }
  Key key_of(const glm::dvec3& p) const {
    return Key{cell_of(p.x * inv_cell_), cell_of(p.y * inv_cell_), cell_of(p.z * inv_cell_)};
  }
  static std::uint64_t hash(const Key& k) {
    return mix64(std::uint64_t(k.x) * kSplitMixGamma ^
                 std::uint64_t(k.y) * 0xC2B2AE3D27D4EB4Full ^
                 std::uint64_t(k.z) * 0x165667B19E3779F9ull);
  }
  std::size_t find(const Key& k) const {
    const std::size_t mask = slots_.size() - 1;
    std::size_t s = std::size_t(hash(k)) & mask;
    while (slots_[s].head >= 0 && !(slots_[s].key == k)) s = (s + 1) & mask;
    return s;
  }
  void grow() {
    std::vector<Slot> old(slots_.size() * 2);
    old.swap(slots_);
    for (const Slot& o : old)
      if (o.head >= 0) slots_[find(o.key)] = o;
  }

  double inv_cell_;
  std::vector<Slot> slots_;
  std::size_t used_ = 0;
  std::vector<int> samples_, next_;  ///< entries: the sample, the next entry of its cell
};

/// Accepted follicles with a conflict test for spacings that vary. Level k
/// holds spacings in (c0 * 2^(k-1), c0 * 2^k] (level 0: all up to c0) and
/// has two grids searching c0 * 2^k: `own` with the follicles of level k, and
/// `upto` with those of levels <= k. A candidate of level j conflicts with a
/// follicle of level <= j only within c0 * 2^j (its `upto` grid),
/// and with one of level k > j only within c0 * 2^k (the `own` grids).
class PlacedFollicles {
 public:
  explicit PlacedFollicles(double c0) : c0_(c0) {}

  struct Sample {
    glm::dvec3 position;
    double spacing;
  };

  std::size_t size() const { return samples_.size(); }

  int level_of(double r) const {
    int k = 0;
    while (r > std::ldexp(c0_, k)) {
      if (++k >= kMaxLevels) return -1;
    }
    return k;
  }

  /// Whether a follicle at p of spacing r (level k) would conflict with one placed.
  bool conflicts(const glm::dvec3& p, double r, int k) {
    ensure_levels(k);
    auto test = [&](int s) {
      const Sample& q = samples_[std::size_t(s)];
      const glm::dvec3 d = p - q.position;
      const double rr = std::max(r, q.spacing);
      return glm::dot(d, d) < rr * rr;
    };
    if (levels_[std::size_t(k)].upto.any_near(p, test)) return true;
    for (std::size_t l = std::size_t(k) + 1; l < levels_.size(); ++l)
      if (levels_[l].own.any_near(p, test)) return true;
    return false;
  }

  /// Whether one follicle's disk contains the whole ball (c, rho).
  bool covers(const glm::dvec3& c, double rho) const {
    auto test = [&](int s) {
      const Sample& q = samples_[std::size_t(s)];
      if (q.spacing <= rho) return false;
      const glm::dvec3 d = c - q.position;
      const double rr = q.spacing - rho;
      return glm::dot(d, d) < rr * rr;
    };
    for (std::size_t l = 0; l < levels_.size(); ++l)
      if ((l == 0 ? levels_[0].upto : levels_[l].own).any_near(c, test)) return true;
    return false;
  }

  void add(const glm::dvec3& p, double r, int k) {
    ensure_levels(k);
    const int s = int(samples_.size());
    samples_.push_back(Sample{p, r});
    if (k > 0) levels_[std::size_t(k)].own.insert(p, s);
    for (std::size_t l = std::size_t(k); l < levels_.size(); ++l) levels_[l].upto.insert(p, s);
  }

 private:
  struct Level {
    explicit Level(double cell) : own(cell), upto(cell) {}
    CellGrid own, upto;
  };

  void ensure_levels(int k) {
    while (int(levels_.size()) <= k) {
      // Every follicle placed so far is of a lower level.
      Level level(std::ldexp(c0_, int(levels_.size())));
      for (std::size_t s = 0; s < samples_.size(); ++s)
        level.upto.insert(samples_[s].position, int(s));
      levels_.push_back(std::move(level));
    }
  }

  double c0_;
  std::vector<Sample> samples_;
  std::vector<Level> levels_;
};

// ---------------------------------------------------------------------------
// Explicit follicles: triangles found by UV in a uniform grid over the UV
// bounding boxes of the triangles.

class UvLocator {
 public:
  explicit UvLocator(const Mesh& mesh) : mesh_(mesh) {
    const std::size_t n = mesh.triangles.size();
    lo_ = glm::dvec2(std::numeric_limits<double>::infinity());
    hi_ = -lo_;
    for (std::size_t t = 0; t < n; ++t)
      for (int i = 0; i < 3; ++i) {
        const glm::dvec2 uv(mesh.uvs[std::size_t(mesh.triangle_uvs[t][i])]);
        if (!std::isfinite(uv.x) || !std::isfinite(uv.y)) continue;
        lo_ = glm::min(lo_, uv);
        hi_ = glm::max(hi_, uv);
      }
    if (!(lo_.x <= hi_.x)) return;  // no finite UV at all
    const glm::dvec2 extent = hi_ - lo_;
    const double side = std::max(1e-30, std::max(extent.x, extent.y));
    eps_ = 1e-6 * std::max(1.0, side);
    lo_ -= glm::dvec2(eps_);
    hi_ += glm::dvec2(eps_);
    const double cells = std::sqrt(double(std::max<std::size_t>(n, 1)));
    const double ex = std::max(extent.x, side * 1e-3), ey = std::max(extent.y, side * 1e-3);
    nx_ = int(std::clamp(std::round(cells * std::sqrt(ex / ey)), 1.0, 2048.0));
    ny_ = int(std::clamp(std::round(cells * std::sqrt(ey / ex)), 1.0, 2048.0));
    scale_ = glm::dvec2(nx_, ny_) / (hi_ - lo_);

    // Two passes: count the triangles of every cell, then fill them in.
    start_.assign(std::size_t(nx_) * std::size_t(ny_) + 1, 0);
    for (int pass = 0; pass < 2; ++pass) {
      std::vector<int> fill;
      if (pass == 1) {
        for (std::size_t c = 1; c < start_.size(); ++c) start_[c] += start_[c - 1];
        fill.assign(start_.begin(), start_.end() - 1);
        triangles_.resize(std::size_t(start_.back()));
      }
      for (std::size_t t = 0; t < n; ++t) {
        glm::dvec2 a, b;
        if (!bounds(int(t), a, b)) continue;
        const glm::ivec2 c0 = cell(a - glm::dvec2(eps_)), c1 = cell(b + glm::dvec2(eps_));
        for (int y = c0.y; y <= c1.y; ++y)
          for (int x = c0.x; x <= c1.x; ++x) {
            const std::size_t c = std::size_t(y) * std::size_t(nx_) + std::size_t(x);
            if (pass == 0)
              ++start_[c + 1];
            else
              triangles_[std::size_t(fill[c]++)] = int(t);
          }
      }
    }
  }

  /// The triangle holding uv and the weights of its corners there: of the
  /// triangles whose UVs hold it, the one it lies deepest inside (the first
  /// of equals). False when it lies on none.
  bool locate(const glm::vec2& uv_in, int& triangle, glm::vec3& barycentric) const {
    const glm::dvec2 uv(uv_in);
    if (start_.empty() || !(uv.x >= lo_.x && uv.x <= hi_.x && uv.y >= lo_.y && uv.y <= hi_.y))
      return false;
    const glm::ivec2 c = cell(uv);
    const std::size_t ci = std::size_t(c.y) * std::size_t(nx_) + std::size_t(c.x);
    double best = -std::numeric_limits<double>::infinity();
    glm::dvec3 best_b(0.0);
    for (int k = start_[ci]; k < start_[ci + 1]; ++k) {
      const int t = triangles_[std::size_t(k)];
      const glm::dvec2 u0(uv_of(t, 0)), u1(uv_of(t, 1)), u2(uv_of(t, 2));
      const glm::dvec2 e1 = u1 - u0, e2 = u2 - u0, d = uv - u0;
      const double det = e1.x * e2.y - e1.y * e2.x;
      const double b1 = (d.x * e2.y - d.y * e2.x) / det;
      const double b2 = (e1.x * d.y - e1.y * d.x) / det;
      const glm::dvec3 b(1.0 - b1 - b2, b1, b2);
      const double inside = std::min(b.x, std::min(b.y, b.z));
      if (inside > best) {
        best = inside;
        best_b = b;
        triangle = t;
      }
    }
    if (!(best >= -1e-6)) return false;
    glm::dvec3 b = glm::max(best_b, glm::dvec3(0.0));
    b /= b.x + b.y + b.z;
    barycentric = glm::vec3(b);
    barycentric.x = std::max(0.0f, 1.0f - barycentric.y - barycentric.z);
    return true;
  }

 private:
  glm::vec2 uv_of(int t, int i) const {
    return mesh_.uvs[std::size_t(mesh_.triangle_uvs[std::size_t(t)][i])];
  }

  /// The UV bounding box of a triangle with finite, non-degenerate UVs.
  bool bounds(int t, glm::dvec2& a, glm::dvec2& b) const {
    const glm::dvec2 u0(uv_of(t, 0)), u1(uv_of(t, 1)), u2(uv_of(t, 2));
    const glm::dvec2 e1 = u1 - u0, e2 = u2 - u0;
    const double det = e1.x * e2.y - e1.y * e2.x;
    if (!std::isfinite(det) || det == 0.0) return false;
    a = glm::min(u0, glm::min(u1, u2));
    b = glm::max(u0, glm::max(u1, u2));
    return true;
  }

  glm::ivec2 cell(const glm::dvec2& uv) const {
    const glm::dvec2 f = glm::floor((uv - lo_) * scale_);
    return glm::ivec2(int(std::clamp(f.x, 0.0, double(nx_ - 1))),
                      int(std::clamp(f.y, 0.0, double(ny_ - 1))));
  }

  const Mesh& mesh_;
  glm::dvec2 lo_{0.0}, hi_{0.0}, scale_{1.0};
  double eps_ = 0.0;
  int nx_ = 1, ny_ = 1;
  std::vector<int> start_;  ///< cell c holds triangles_[start_[c] .. start_[c + 1])
  std::vector<int> triangles_;
};

void check_mesh(const Mesh& mesh, const std::string& prefix) {
  const std::size_t np = mesh.points.size(), nuv = mesh.uvs.size();
  if (mesh.triangles.size() > std::size_t(std::numeric_limits<int>::max()))
    throw InputError(prefix + "the mesh has too many triangles");
  if (mesh.has_uvs() && mesh.triangle_uvs.size() != mesh.triangles.size())
    throw InputError(prefix + "the mesh has " + std::to_string(mesh.triangles.size()) +
                     " triangles but UV indices for " + std::to_string(mesh.triangle_uvs.size()));
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
    for (int i = 0; i < 3; ++i) {
      const int v = mesh.triangles[t][i];
      if (v < 0 || std::size_t(v) >= np)
        throw InputError(prefix + "triangle " + std::to_string(t) + " refers to point " +
                         std::to_string(v) + " of " + std::to_string(np));
      if (!mesh.has_uvs()) continue;
      const int u = mesh.triangle_uvs[t][i];
      if (u < 0 || std::size_t(u) >= nuv)
        throw InputError(prefix + "triangle " + std::to_string(t) + " refers to UV " +
                         std::to_string(u) + " of " + std::to_string(nuv));
    }
}

}  // namespace

namespace {

/// Refuses a system index outside [0, 2^24), a bad mesh, a bad spacing and
/// maps or explicit follicles on a mesh without UVs (InputError naming the
/// system).
void check_inputs(const Mesh& mesh, const FeatherSystem& system, int system_index,
                  const std::string& prefix) {
  if (system_index < 0 || system_index >= (1 << 24))
    throw std::invalid_argument("place_follicles: system index " + std::to_string(system_index) +
                                " out of range");
  check_mesh(mesh, prefix);
  if (!(std::isfinite(system.spacing_factor) && system.spacing_factor > 0.0f))
    throw InputError(prefix + "spacing is " + number_text(system.spacing_factor) +
                     "; expected a positive finite number");
  if (!mesh.has_uvs()) {
    const char* needs = system.region             ? "region"
                        : system.bare             ? "bare"
                        : system.density.is_map() ? "density"
                        : system.length.is_map()  ? "length"
                                                  : nullptr;
    if (needs) throw InputError(prefix + "the " + needs + " map needs UVs, but the mesh has none");
    if (!system.follicles.empty())
      throw InputError(prefix + "explicit follicle at uv " + uv_text(system.follicles.front()) +
                       " needs UVs, but the mesh has none");
  }
}

/// The strata to throw darts in, and the integral of 1 / r^2 for the
/// estimate of how many follicles there will be.
Strata make_strata(const Mesh& mesh, const Surface& surface, const SpacingField& field) {
  const int triangles = int(mesh.triangles.size());
  Strata strata;
  if (!field.uses_maps()) {
    const double r = field.at(glm::vec2(0.0f));
    if (r > 0.0) {
      strata.strata.reserve(mesh.triangles.size());
      strata.cdf.reserve(mesh.triangles.size());
      for (int t = 0; t < triangles; ++t) {
        const double area = surface.area(t);
        if (!(std::isfinite(area) && area > 0.0)) continue;
        strata.add(t, nullptr, r, area);
        strata.expected += area / (r * r);
      }
    }
    return strata;
  }
  MapStrata split(surface, field, strata);
  // The smallest spacing at any triangle's corners and centroid: the scale
  // of pieces where nothing grows at the corners of a triangle.
  double reference = 0.0;
  for (int t = 0; t < triangles; ++t)
    for (int i = 0; i < 4; ++i) {
      const glm::dvec2 uv =
          i < 3 ? glm::dvec2(surface.corner_uv(t, i))
                : (glm::dvec2(surface.corner_uv(t, 0)) + glm::dvec2(surface.corner_uv(t, 1)) +
                   glm::dvec2(surface.corner_uv(t, 2))) /
                      3.0;
      const double r = field.at(glm::vec2(uv));
      if (r > 0.0) reference = reference > 0.0 ? std::min(reference, r) : r;
    }
  split.set_reference(reference);
  for (int t = 0; t < triangles; ++t) {
    const double area = surface.area(t);
    if (std::isfinite(area) && area > 0.0) split.triangle(t, area);
  }
  return strata;
}

/// The groom's explicit follicles, each located on the mesh; throws
/// InputError for one on no triangle or on bare skin.
std::vector<Follicle> explicit_follicles(const Mesh& mesh, const FeatherSystem& system,
                                         const std::string& prefix) {
  std::vector<Follicle> out;
  if (system.follicles.empty()) return out;
  const UvLocator locator(mesh);
  for (const glm::vec2& uv : system.follicles) {
    Follicle f;
    if (!locator.locate(uv, f.triangle, f.barycentric))
      throw InputError(prefix + "explicit follicle at uv " + uv_text(uv) +
                       " lies on no triangle of the mesh");
    if (system.bare && system.bare->sample(uv).r >= 0.5f)
      throw InputError(prefix + "explicit follicle at uv " + uv_text(uv) +
                       " lies on bare skin (the groom's bare map)");
    f.uv = uv;
    out.push_back(f);
  }
  return out;
}

/// Dart throwing and gap filling over the strata: each candidate point is
/// kept when no follicle placed so far lies within its spacing.
class Darts {
 public:
  Darts(const Surface& surface, const SpacingField& field, const Strata& strata,
        const FeatherSystem& system, int system_index, std::size_t limit,
        const std::string& prefix)
      : surface_(surface), field_(field), strata_(strata), system_(system), prefix_(prefix),
        limit_(limit), c0_(smallest_spacing(strata)), placed_(c0_),
        random_(system.seed, system_index) {}

  /// Darts at random over the strata, in proportion to their weight.
  void throw_darts() {
    const std::vector<Stratum>& all = strata_.strata;
    const std::vector<double>& cdf = strata_.cdf;
    const double draws = std::ceil(kDraws * cdf.back());
    for (double n = 0.0; n < draws; n += 1.0) {
      const double u = random_.uniform01() * cdf.back();
      const std::size_t s = std::size_t(std::upper_bound(cdf.begin(), cdf.end(), u) - cdf.begin());
      const Stratum& stratum = all[std::min(s, all.size() - 1)];
      try_at(stratum.triangle, random_in(strata_.piece(stratum), random_));
    }
  }

  /// Then every piece of a stratum that no follicle covers yet, bisected
  /// down to a leaf, gets a dart of its own.
  void fill_gaps() {
    struct FillPiece {
      Piece piece;
      glm::dvec3 p[3];
      int depth;
    };
    std::vector<FillPiece> fill;
    for (const Stratum& stratum : strata_.strata) {
      const int t = stratum.triangle;
      const double leaf = kFillLeaf * stratum.spacing;
      FillPiece root{strata_.piece(stratum), {}, 0};
      for (int i = 0; i < 3; ++i) root.p[i] = surface_.position(t, root.piece.b[i]);
      fill.assign(1, root);
      while (!fill.empty()) {
        const FillPiece f = fill.back();
        fill.pop_back();
        const glm::dvec3 c = (f.p[0] + f.p[1] + f.p[2]) / 3.0;
        double rho = 0.0, longest = 0.0;
        int edge = 0;
        for (int i = 0; i < 3; ++i) {
          rho = std::max(rho, glm::length(f.p[i] - c));
          const double len = glm::length(f.p[(i + 1) % 3] - f.p[i]);
          if (len > longest) {
            longest = len;
            edge = i;
          }
        }
        if (placed_.covers(c, rho)) continue;
        if (longest <= leaf || f.depth >= kMaxFillDepth) {
          try_at(t, random_in(f.piece, random_));
          continue;
        }
        FillPiece a, b;
        bisect(f.piece, edge, a.piece, b.piece);
        const glm::dvec3 m = 0.5 * (f.p[edge] + f.p[(edge + 1) % 3]);
        const glm::dvec3 k = f.p[(edge + 2) % 3];
        a.p[0] = f.p[edge], a.p[1] = m, a.p[2] = k;
        b.p[0] = m, b.p[1] = f.p[(edge + 1) % 3], b.p[2] = k;
        a.depth = b.depth = f.depth + 1;
        fill.push_back(b);
        fill.push_back(a);
      }
    }
  }

  std::vector<Follicle>& follicles() { return out_; }

 private:
  static double smallest_spacing(const Strata& strata) {
    double c0 = strata.strata.front().spacing;
    for (const Stratum& s : strata.strata) c0 = std::min(c0, s.spacing);
    return c0;
  }

  void try_at(int triangle, const glm::dvec2& b) {
    const SurfacePoint p = surface_.point(triangle, b);
    const double r = field_.at(p.uv);
    if (r <= 0.0) return;
    const int level = placed_.level_of(r);
    if (level < 0)
      throw InputError(prefix_ + "the spacing varies too much (from " + number_text(c0_) + " to " +
                       number_text(r) + ")");
    if (placed_.conflicts(p.position, r, level)) return;
    if (placed_.size() >= limit_)
      throw InputError(prefix_ + "more than max_follicles " +
                       std::to_string(system_.max_follicles) + " follicles would be placed");
    placed_.add(p.position, r, level);
    Follicle f;
    f.triangle = triangle;
    f.barycentric = p.barycentric;
    f.uv = p.uv;
    out_.push_back(f);
  }

  const Surface& surface_;
  const SpacingField& field_;
  const Strata& strata_;
  const FeatherSystem& system_;
  const std::string& prefix_;
  std::size_t limit_;
  double c0_;
  PlacedFollicles placed_;
  Random random_;
  std::vector<Follicle> out_;
};

}  // namespace

std::vector<Follicle> place_follicles(const Mesh& mesh, const FeatherSystem& system,
                                      int system_index) {
  const std::string prefix = "system '" + system.name + "': ";
  check_inputs(mesh, system, system_index, prefix);
  const SpacingField field(system, prefix);
  const Surface surface(mesh);
  // 1. Strata, and the integral of 1 / r^2 for the estimate.
  const Strata strata = make_strata(mesh, surface, field);

  // 2. Refuse before generating when there would be too many.
  const double estimate = kPacking * strata.expected + double(system.follicles.size());
  if (estimate > double(system.max_follicles))
    throw InputError(
        prefix + "about " +
        (estimate < 1e15 ? std::to_string(std::llround(estimate)) : number_text(estimate)) +
        " follicles would be placed, more than max_follicles " +
        std::to_string(system.max_follicles));

  // Explicit follicles are found first, so that a bad one fails fast.
  const std::vector<Follicle> explicit_ones = explicit_follicles(mesh, system, prefix);

  // 3. Dart throwing, 4. gap filling.
  std::vector<Follicle> out;
  if (!strata.strata.empty()) {
    const std::size_t max_total = std::size_t(std::max(0, system.max_follicles));
    const std::size_t limit = max_total - std::min(max_total, explicit_ones.size());
    Darts darts(surface, field, strata, system, system_index, limit, prefix);
    darts.throw_darts();
    darts.fill_gaps();
    out = std::move(darts.follicles());
  }

  out.insert(out.end(), explicit_ones.begin(), explicit_ones.end());
  for (std::size_t i = 0; i < out.size(); ++i)
    out[i].id = (std::uint64_t(system_index) << 40) | std::uint64_t(i);
  return out;
}

glm::vec3 follicle_position(const Mesh& mesh, const std::vector<glm::vec3>& points,
                            const Follicle& f) {
  const glm::ivec3& t = mesh.triangles[std::size_t(f.triangle)];
  return points[std::size_t(t.x)] * f.barycentric.x + points[std::size_t(t.y)] * f.barycentric.y +
         points[std::size_t(t.z)] * f.barycentric.z;
}

FEATHERS_NAMESPACE_END
}  // namespace feathers
