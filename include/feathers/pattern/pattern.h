// A pigmentation pattern: the Voronoi diagram of MCLONE cells on the
// feather's rest shape, coloured by cell type, looked up per barb point; its
// file format; and the per-process cache the DSO loads pattern files through.
//
// No Ri. No exception leaves any function here: errors are returned as text.
// Needs nothing but GLM and feathers_core, so feather_detail can link it.
//
// The pattern file (version 1), little-endian, 24-byte header then a body:
//   offset size  field
//   0      8     magic "FPATTERN"
//   8      4     u32 version = 1
//   12     4     u32 body size in bytes (exactly what the counts below imply)
//   16     8     u64 FNV-1a 64 of the body bytes
//   body (offsets from byte 24):
//   0      4     u32 type count T, 1..4
//   4      4     u32 segment count G, 1..8
//   8      4     u32 cell count C, 1..1,000,000
//   12     4     u32 reserved, 0
//   16     144   shape: rachis, left boundary, right boundary (12 x 3 f32)
//   160    4     f32 t_first
//   164    4     f32 t_last  (0 <= t_first < t_last <= 1)
//   168    4     f32 thickness of the simulation mesh (> 0)
//   172    4     u32 reserved, 0
//   176    12 T  colours, 3 f32 linear RGB each
//   .      4 G   segment begins, f32, the first 0, strictly increasing, < 1
//   .      16 C  cells: 3 f32 rest position, u8 type (< T), u8 segment (< G),
//                u16 reserved 0
// Every f32 is finite and of magnitude at most 1e6. Body size =
// 176 + 12 T + 4 G + 16 C.
#pragma once

#include "feathers/core/expand.h"

#include "feathers/pattern/mclone.h"
#include "feathers/pattern/shape.h"

#include <glm/vec3.hpp>

#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <vector>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

inline constexpr std::uint32_t kPatternFileVersion = 1;

/// A static 3-d tree over points: nearest-point queries. Ties (equal squared
/// distance) go to the lowest point index, so it answers exactly as the
/// brute-force scan does.
class PointTree {
 public:
  PointTree() = default;
  /// Indexes points[ids[k]] for every k (ids may be any subset).
  void build(const std::vector<glm::vec3>& points, std::vector<std::uint32_t> ids);
  bool empty() const { return nodes_.empty(); }
  /// The index (into the build's points) of the nearest point, or -1 when empty.
  std::int64_t nearest(const glm::vec3& q) const;

 private:
  struct Node {
    float split = 0.0f;
    std::uint32_t begin = 0, end = 0;  ///< range of ids_ for a leaf
    std::int32_t left = -1, right = -1;
    std::int8_t axis = -1;  ///< -1 for a leaf
  };
  std::int32_t build_node(std::uint32_t begin, std::uint32_t end, int depth);
  std::vector<Node> nodes_;
  std::vector<std::uint32_t> ids_;
  std::vector<glm::vec3> points_;  ///< in ids_ order
};

/// A pattern ready for lookups. After build_index() it is never modified, so
/// any number of threads may call color() at once.
struct Pattern {
  PatternShape shape;
  float thickness = 0.01f;
  std::vector<glm::vec3> colors;     ///< per type
  std::vector<float> segment_begin;  ///< per segment, the first 0
  std::vector<PatternCell> cells;

  /// Builds the lookup trees (per segment, the cells on the upper face,
  /// z < thickness / 2, see shape.h) and the raster. Call once after
  /// filling.
  void build_index();

  /// The segment holding rachis parameter t.
  int segment_of(float t) const;
  /// The cell of t's segment whose rest position is nearest to rest_point(
  /// side, t, s), among the upper-face cells (all the segment's cells if it
  /// has none there, all cells if the segment has none); -1 if no cells.
  std::int64_t cell_at(int side, float t, float s) const;
  /// The colour of cell_at(side, t, s) (black without cells): the exact
  /// Voronoi colour, by the kd-tree.
  glm::vec3 color(int side, float t, float s) const;

  /// Feather-space raster of the pattern, built by build_index(): per side,
  /// kRasterRows rows over [t_first, t_last] by kRasterCols columns over s in
  /// [0, 1], each texel the type of cell_at() at its centre.
  static constexpr int kRasterRows = 512;
  static constexpr int kRasterCols = 128;
  /// The colour of the texel holding (t, s) (clamped; NaN reads as the
  /// range's start): what the DSO calls per barb vertex. It equals color()
  /// except within half a texel of a boundary between two cells of
  /// different types.
  glm::vec3 color_fast(int side, float t, float s) const {
    if (raster_.empty()) return glm::vec3(0.0f);
    float r = (t - shape.t_first) * raster_scale_;
    float c = s * float(kRasterCols);
    r = r > 0.0f ? (r < float(kRasterRows - 1) ? r : float(kRasterRows - 1)) : 0.0f;
    c = c > 0.0f ? (c < float(kRasterCols - 1) ? c : float(kRasterCols - 1)) : 0.0f;
    const std::size_t k = (std::size_t(side == kRight) * kRasterRows + std::size_t(r)) * kRasterCols +
                          std::size_t(c);
    return colors[raster_[k]];
  }
  /// The lookup cell nearest to a rest-space point, in the segment of
  /// rachis parameter t; -1 if no cells.
  std::int64_t nearest_upper(const glm::vec3& q, float t) const;
  /// cell_at() by scanning every cell: the reference for the tree.
  std::int64_t cell_at_brute_force(int side, float t, float s) const;

 private:
  std::int64_t nearest_brute(const glm::vec3& q, int segment) const;
  std::vector<PointTree> trees_;  ///< per segment
  std::vector<std::vector<std::uint32_t>> lookup_ids_;  ///< per segment, what the tree holds
  std::vector<glm::vec3> positions_;
  std::vector<std::uint8_t> raster_;  ///< [side][row][col] type
  float raster_scale_ = 0.0f;         ///< rows per unit of t
};

/// Assembles a pattern from a simulation (and builds its index).
Pattern make_pattern(const SimulationResult& sim, const PatternShape& shape,
                     const std::vector<glm::vec3>& colors, float thickness);

/// Simulates p on shape with seed and assembles the pattern: what ribgen
/// calls once per feather type and variation seed.
Pattern simulate_pattern(const PatternParams& p, const PatternShape& shape, std::uint64_t seed,
                         int threads = 1);

/// The file bytes of a pattern (layout above). Requires a valid pattern
/// (1..4 colours, 1..8 segments, 1..1e6 cells, finite values).
std::string encode_pattern(const Pattern& p);

/// Reads file bytes into p (index built). False, with *error saying what is
/// wrong and at which byte, for anything but a valid version-1 file.
bool decode_pattern(std::string_view bytes, Pattern& p, std::string* error);

/// Reads and decodes a pattern file; false with *error naming the file.
bool read_pattern_file(const std::string& path, Pattern& p, std::string* error);

/// Colours the barbs that expand() grew for `set` with their feathers'
/// patterns, as feather_detail does: `patterns` holds, per entry of
/// set.patterns, the loaded pattern or null (those feathers keep their base
/// colour). Barb i of a side at rachis parameter t_i takes
/// Pattern::color_fast(side, t, s) at each segment end s (0, 1/4, .., 1), t
/// being t_i carried from the side's span [t first, t last] onto the
/// pattern's [t_first, t_last] (the same span when ribgen made the pattern
/// for the feather's type); the pattern's colour replaces the base colour.
/// `ex` must have been expanded with ExpandOptions::varying_color.
void apply_patterns(const FeatherSet& set, const std::vector<const Pattern*>& patterns,
                    Expansion& ex);

/// Pattern files loaded once per process. Thread-safe.
class PatternCache {
 public:
  using Report = void (*)(const char* message);

  /// The pattern of path, loaded on the first call for that path. A missing
  /// or corrupt file gives nullptr, and `report` (if not null) is called with
  /// one line naming the file and the problem, on the first call only. The
  /// pointer stays valid until the cache is destroyed.
  const Pattern* get(const std::string& path, Report report);

  /// How many times a file was read (for tests).
  std::size_t loads() const;

 private:
  mutable std::mutex mutex_;
  std::map<std::string, std::unique_ptr<Pattern>> entries_;  ///< null for a failed path
  std::size_t loads_ = 0;
};

FEATHERS_NAMESPACE_END
}  // namespace feathers
