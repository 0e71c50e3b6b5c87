// Feather-vs-feather interpenetration: feathers layered like shingles, the
// one on top lifted clear of the one under it, whose barbs turn down.
//
// No Ri, no I/O. The solver works on the control barbs that travel in the
// payload (see feather.h); the barbs that feather_detail grows between them
// follow. count_close_pairs() measures the result on the expanded barbs.
//
// Layering: of two feathers, the one whose vane lies over the other's base
// (by root positions and rachis directions at the first motion sample, or
// by InterpenetrationOptions::layers) is on top; it rises and the one under
// turns its barbs down until they are `gap` apart, each move limited per
// round and in all by max_lift and max_barb_turn. Roots never move. The
// result depends only on the feathers' geometry and ids: the same for any
// permutation of the input and any thread count, bit for bit. How the
// layering, the probes, the moves and the sheets' raster work, and what was
// measured, is in docs/solvers.md.
#pragma once

#include "feathers/core/feather.h"
#include "feathers/io/solver_settings.h"

#include <cstddef>
#include <functional>
#include <limits>
#include <vector>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

/// Fractions of the median control-barb length that default_options() sets.
inline constexpr float kDefaultGapFraction = 0.05f;
inline constexpr float kDefaultReachFraction = 1.0f;


struct InterpenetrationOptions {
  /// How far above the feathers under it a feather on top is kept, along the
  /// skin normal (scene units; <= 0 or not finite: nothing is solved).
  float gap = 0.0f;
  /// How far below a probe a vane on top of it is looked for (scene units;
  /// <= 0 or not finite: nothing is solved).
  float reach = 0.0f;
  /// Most rounds of moves (<= 0: none; the statistics are still measured).
  int iterations = 64;
  /// Barbs on the longer side of each feather's sheet (a feather with fewer
  /// at full detail keeps its own), clamped to [2, kMaxSheetBarbs]. The cost
  /// of a solve grows about in proportion.
  int sheet_barbs = kDefaultSheetBarbs;
  /// Called, when set, on every feather a round moved, with the motion
  /// sample solved, after the moves and before the next round looks again:
  /// ribgen passes the barb solver, so that no turn down leaves a barb in
  /// the skin and the feather on top rises instead. It must be
  /// deterministic and may move only that sample's control barbs.
  std::function<void(Feather&, std::size_t sample)> constrain;
  /// The most that all rounds together may lift a feather's rachis CV, as a
  /// fraction of its rachis's arc length (infinity: no cap), and turn one of
  /// its control barbs, in degrees: so that a feather among many that lie
  /// over it rises only so far off its skin and stays a feather lying down.
  float max_lift = std::numeric_limits<float>::infinity();
  float max_barb_turn = std::numeric_limits<float>::infinity();
  /// Per feather (in the order of the vector solved; empty: all 0), its
  /// layer: where feathers of different layers meet, the higher one is on
  /// top, whatever the positions of their roots; feathers of one layer are
  /// layered by position (docs/solvers.md). NaN is taken as 0.
  std::vector<float> layers;
};

struct InterpenetrationStats {
  std::size_t probes = 0;        ///< probes of the first round, all motion samples
  std::size_t close_before = 0;  ///< of them, too close to a feather on top
  std::size_t close_after = 0;   ///< too close after the last round
  std::size_t moved = 0;         ///< control barbs turned and rachises lifted, per round and sample
  int rounds = 0;                ///< rounds run (the largest over motion samples)
};

/// The median arc length of the control barbs of every feather at its first
/// motion sample (barbs of zero length left out); 0 when there are none.
float median_control_barb_length(const std::vector<Feather>& feathers);

/// Options with gap and reach the default fractions of
/// median_control_barb_length().
InterpenetrationOptions default_options(const std::vector<Feather>& feathers);

/// Resolves interpenetration in place (docs/solvers.md). Feathers must
/// be valid (validate()); feathers with different numbers of motion samples
/// meet only at the samples they share.
InterpenetrationStats resolve_interpenetration(std::vector<Feather>& feathers,
                                               const InterpenetrationOptions& options);

/// A measure of interpenetration on the barbs feather_detail grows.
///
/// Each feather is expanded on its own at full detail (feathers::expand on a
/// FeatherSet of that feather alone, lod 1, at RI_INFINITY). Every barb is
/// sampled as a polyline of 4 segments by bezier_eval at u = 0, 1/4, 1/2,
/// 3/4, 1, and each side's vane is the sheet of triangles joining
/// neighbouring barbs' polylines (two per segment). The result is the number
/// of pairs (barb segment, feather) such that the segment passes through the
/// vane of that feather, a different one (by id), at the same motion sample,
/// summed over motion samples: barbs that pierce another feather. Layered
/// feathers, however close, do not count. Feathers must be valid. Throws
/// std::runtime_error when Embree fails.
std::size_t count_close_pairs(const std::vector<Feather>& feathers);

/// A measure of how much of the skin the feathers cover, on the same vanes
/// as count_close_pairs() at the first motion sample: how many of the skin
/// points see a vane along their normal, within `reach` (the segment from
/// points[i] to points[i] + reach normals[i] crosses a vane). 0 when the
/// sizes differ or reach is not positive and finite. Throws
/// std::runtime_error when Embree fails.
std::size_t count_covered(const std::vector<Feather>& feathers,
                          const std::vector<glm::vec3>& points,
                          const std::vector<glm::vec3>& normals, float reach);

struct VaneMeasures {
  std::size_t close_pairs = 0;  ///< count_close_pairs()
  std::size_t covered = 0;      ///< count_covered()
};

/// count_close_pairs() and count_covered() on one expansion of the vanes.
VaneMeasures measure_vanes(const std::vector<Feather>& feathers,
                           const std::vector<glm::vec3>& points,
                           const std::vector<glm::vec3>& normals, float reach);

FEATHERS_NAMESPACE_END
}  // namespace feathers
