// Feather-vs-feather interpenetration: feathers layered like shingles, the
// one on top lifted clear of the one under it, whose barbs turn down.
//
// No Ri, no I/O. The solver works on the control barbs that travel in the
// payload (see feather.h); the barbs that feather_detail grows between them
// follow. count_close_pairs() measures the result on the expanded barbs.
//
// The rule (the first seed's featherCollision node, turned into layering):
//  * Layering, like shingles or roof tiles. Of two feathers A and B with
//    roots rA, rB and unit rachis chords dA, dB (root to tip, at the first
//    motion sample), let s = dot(rB - rA, dA + dB). When s > 0, B is
//    downstream of A: A's tip lies over B's base, A is on top and B under;
//    s < 0 is the reverse; s == 0 (exactly) puts the feather of smaller id on
//    top. The rule is antisymmetric bit for bit, so it is consistent whatever
//    order the feathers come in. Feathers of equal id never meet (ids are
//    expected unique, as ribgen's follicle ids are).
//  * The vane. Each side of a feather is a sheet: the feather is expanded
//    exactly as feather_detail expands it (feathers::expand, at full
//    detail), at a density lowered so that its longer side grows
//    `sheet_barbs` barbs; each barb is sampled at barb parameters u = 0, 1/8,
//    .., 1, and the samples of a side make one grid of quads (neighbouring
//    barbs joined at each step in u). A point of the sheet at rachis
//    parameter t belongs to the two control barbs that bracket t, with t's
//    linear fraction w between them.
//  * Probes. Of every feather, the sheet's samples at u = 1/8 .. 1 and the
//    rachis at t = 1/3, 2/3, 1.
//  * Too close. A probe p of feather B with skin normal n (FeatherPose::
//    skin_normal) is too close to a feather A that lies on top of B, faces
//    the same way (dot of their skin normals not negative) and whose vane
//    crosses the segment from p + gap n down to p - reach n: A's vane there
//    is below B or less than `gap` above it. The depth is the distance from
//    p + gap n down to the crossing.
//  * Too close, looking up. Likewise a probe p of A is too close to a
//    feather B under A whose vane crosses the segment from p - gap n up to
//    p + reach n, the depth measured from p - gap n.
//  * Facing apart. Feathers whose skin normals point apart (negative dot:
//    the two faces of a wing) each belong on their own side: a vane of the
//    other within the segment above p - gap n is too close, and both rise
//    from their own skin, half the need each.
//  * Move. With u_top and u_under the barb parameters of the crossing on
//    the feather on top and on the one under (of the probe, or of the sheet
//    at the crossing; 0 on a rachis), and need = depth + gap / 10:
//    - the one under turns the control barbs around the crossing down, by
//      need x u_under / (1 + u_under) (nothing when the crossing is on its
//      rachis);
//    - the one on top rises by the rest, top = need - that: its control
//      barbs around the crossing turn up by top x u_top, and its rachis
//      rises by top x (1 - u_top) at the crossing's rachis parameter (CVs
//      1..3 along its skin normal, the minimum-norm change, at most 10 gaps
//      per CV and round), carrying every control barb by its root's rise.
//    A control barb turns rigidly about the axis through its root
//    perpendicular to its chord and the skin normal, so it stays as smooth
//    as it was and its root stays on the rachis; the turn asked of it is its
//    least-squares share of the move (by its weight w in the bracket) over
//    its lever, max(u, 1/4) x its chord, at most 0.25 radian per round. Each
//    barb takes the largest turn up and the largest turn down asked of it,
//    and turns by their difference; each rachis CV takes the largest rise.
//    A round decides every move from one snapshot, then applies them all
//    (Jacobi style), then calls InterpenetrationOptions::constrain on every
//    feather it moved (ribgen's barb solver: a barb turned into the skin
//    comes back out, and the next round lifts the one on top instead). The
//    next round probes again the feathers that were too close or moved, at
//    most `iterations` rounds. Roots never move; nothing moves sideways but
//    by the turn of a barb.
//  * Motion. Every motion sample (Feather::poses[i]) is solved on its own,
//    against the same sample of the other feathers; the layering is decided
//    once, at the first sample, so that it cannot flip within the shutter.
//
//  * Where a segment crosses a vane. Each sheet (a side of a feather) is
//    taken as a height field over the plane across its feather's skin
//    normal at its root: its vertices in that frame (x, y across the skin,
//    h along the normal), each quad's plane h = h0 + gx x + gy y through its
//    centroid and across its diagonals, and a raster of about one cell per
//    quad over the sheet's box, each cell naming the quad over its centre
//    (cells beside the sheet's edge name the edge's quad, so that the sheet
//    reaches half a cell past its last barb and its tips). A probe's line
//    meets a sheet where it meets the plane of the quad the raster names
//    there, found in a few steps from the quad under the probe (the plane
//    of one quad, then of the quad under that meeting, until it stays);
//    lines more than about 78 degrees from the sheet's skin normal, along
//    which it is nearly edge-on, meet nothing. The raster is also cut into
//    tiles of 4 x 4 cells, each holding the lowest and highest height of its
//    cells' planes over their cells: a line meets nothing where no tile
//    under its band (the box of the band's points across the sheet) reaches
//    the band's heights, so that most lines are turned away without reading
//    a cell. Each pair of feathers is judged in its band alone (the one on
//    top below the probe's p + gap n, or the one under above p - gap n), so
//    that most meetings are decided by one raster cell and one plane. The
//    sheets a probe may meet are found in a uniform grid of the sheets'
//    boxes (about the median box in size), never by testing all pairs; a
//    feather's probes are culled half a row at a time by the sphere around
//    them.
//
// The result depends only on the feathers' geometry and ids: the same for
// any permutation of the input vector and any thread count (each lift is a
// maximum over crossings, whatever order they are found in), and
// reproducible bit for bit. The feathers are visited along a Morton curve
// through their roots (then by id), so that the sheets one feather meets are
// mostly still in cache for the next; the lifts, being maxima, do not depend
// on that order. The large arrays (the sheets' vertices, planes and rasters)
// are kept per thread from one call to the next, so that the frames after
// the first reuse their memory.
#pragma once

#include "feathers/feather.h"

#include <cstddef>
#include <functional>
#include <limits>
#include <vector>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

/// Fractions of the median control-barb length that default_options() sets.
inline constexpr float kDefaultGapFraction = 0.05f;
inline constexpr float kDefaultReachFraction = 1.0f;

/// The barbs per side of the sheets the solver sees: the default and the
/// most.
inline constexpr int kDefaultSheetBarbs = 12;
inline constexpr int kMaxSheetBarbs = 64;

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
  /// of a solve grows about in proportion. On the example bird, measured on
  /// the vanes at full detail over its 24 frames, the close pairs fall by
  /// 97.2% at 12 and by 97.1% to 98.0% from 16 to 40, with no steady gain
  /// from more (8 gives 96.5%), at 60% of the cost of 24 and half of 32.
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
  /// layered by position (see the file comment). NaN is taken as 0.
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

/// Resolves interpenetration in place (see the file comment). Feathers must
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
