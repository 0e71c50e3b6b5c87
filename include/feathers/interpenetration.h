// Feather-vs-feather interpenetration: control-barb CVs of a feather that lie
// under another feather are pulled back toward their barb's root.
//
// No Ri, no I/O. The solver works on the control barbs that travel in the
// payload (see feather.h); the barbs that feather_detail grows between them
// follow. count_close_pairs() measures the result on the expanded barbs.
//
// The rule (the first seed's featherCollision node, made order-independent):
//  * Candidates. Every control-barb CV except the barb's root (CV 0, on the
//    rachis). Roots and rachis CVs never move.
//  * In-between barbs. feather_detail grows barbs between neighbouring
//    control barbs, often much further apart than `distance`, so the search
//    also holds in-between barbs: between control barbs k and k + 1 of a
//    side, b of them at fractions u = m / (b + 1), m = 1 .. b, each CV the
//    linear interpolation of the two control barbs' CVs (a stand-in for the
//    expansion's interpolation in the rachis frame), with b the smallest
//    number that puts them no more than `distance` apart at every CV, at most
//    InterpenetrationOptions::max_between (fixed per sample before the first
//    round). A hit on an in-between barb's CV j counts against CV j of the
//    nearer control barb (both at u == 1/2). max_between = 0 is the seed's
//    rule: control-barb CVs only.
//  * Too close. A candidate (a non-root CV of a control or in-between barb)
//    is too close when a CV of another feather's control or in-between barb
//    (root CVs included) lies at a distance below
//    InterpenetrationOptions::distance, at the same motion sample. Neighbours
//    are found with a kd-tree over all those CVs, rebuilt every round.
//  * Layering, like shingles or roof tiles. Of two feathers A and B with
//    roots rA, rB and unit rachis chords dA, dB (root to tip, at the first
//    motion sample), let s = dot(rB - rA, dA + dB). When s > 0, B is
//    downstream of A: A's tip lies over B's base, A is on top and B under;
//    s < 0 is the reverse; s == 0 (exactly) puts the feather of smaller id on
//    top. The rule is antisymmetric bit for bit, so it is consistent whatever
//    order the feathers come in. Feathers of equal id never move each other
//    (ids are expected unique, as ribgen's follicle ids are).
//  * Move. A control-barb CV with a candidate (itself or an in-between CV
//    counted against it) too close to a CV of a feather on top of its own
//    moves the fraction `step` of the way back toward its barb's root:
//    p += step * (root - p). A round decides every move from a snapshot of
//    the round's positions, then applies them all (Jacobi style); at most
//    `iterations` rounds, fewer when a round moves nothing.
//  * Motion. Every motion sample (Feather::poses[i]) is solved on its own,
//    against the same sample of the other feathers; the layering is decided
//    once, at the first sample, so that it cannot flip within the shutter.
//
// The result depends only on the feathers' geometry and ids: the same for
// any permutation of the input vector (feathers are processed in order of
// id) and reproducible bit for bit.
//
// Like the seed's method this separates light overlaps, where a CV of the
// lower feather strays just inside the upper one; a CV that lies deep inside
// another vane, further than `distance` from any of its CVs, is not seen.
#pragma once

#include "feathers/feather.h"

#include <cstddef>
#include <vector>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

/// Fraction of the median control-barb length that default_distance() returns.
inline constexpr float kDefaultInterpenetrationFraction = 0.25f;

/// The most in-between barbs per pair of neighbouring control barbs.
inline constexpr int kMaxBetweenBarbs = 64;

struct InterpenetrationOptions {
  /// CVs of different feathers closer than this are too close (scene units;
  /// <= 0 or not finite: nothing is too close). default_distance() gives a
  /// value relative to the feathers' size.
  float distance = 0.0f;
  /// Most rounds of moves (<= 0: none; the statistics are still measured).
  int iterations = 6;
  /// Fraction of the way back to the barb's root a CV moves per round, in
  /// (0, 1]; values outside are clamped to it.
  float step = 0.2f;
  /// Most in-between barbs per pair of neighbouring control barbs (see the
  /// file comment), clamped to [0, kMaxBetweenBarbs]; 0: control-barb CVs only.
  int max_between = 16;
};

struct InterpenetrationStats {
  /// Non-root control-barb CVs (all motion samples) with a candidate counted
  /// against them too close to a CV of another feather, whichever lies on
  /// top, before and after solving.
  std::size_t close_before = 0;
  std::size_t close_after = 0;
  /// Non-root control-barb CVs (all motion samples) that moved.
  std::size_t moved = 0;
};

/// kDefaultInterpenetrationFraction x the median arc length of the control
/// barbs of every feather at its first motion sample (barbs of zero length
/// left out); 0 when there are none.
float default_distance(const std::vector<Feather>& feathers);

/// Resolves interpenetration in place (see the file comment). Feathers must
/// be valid (validate()); feathers with different numbers of motion samples
/// meet only at the samples they share.
InterpenetrationStats resolve_interpenetration(std::vector<Feather>& feathers,
                                               const InterpenetrationOptions& options);

/// A measure of interpenetration on the barbs feather_detail grows.
///
/// Each feather is expanded on its own (feathers::expand on a FeatherSet of
/// that feather alone, lod 1, the set's control_bound(), at `detail`: the
/// default 1e38 is RI_INFINITY, every barb). Every barb (not the rachis) is
/// sampled as a polyline of 4 segments by bezier_eval at t = 0, 1/4, 1/2,
/// 3/4, 1. The result is the number of unordered pairs of segments of
/// DIFFERENT feathers, at the same motion sample, whose closest distance
/// (segment to segment, in double precision) is below `distance`, summed
/// over motion samples. Candidates come from a kd-tree over the segments'
/// midpoints, searched within distance + the longest segment (so no pair is
/// missed). Feathers must be valid; feathers with equal ids are not counted
/// against each other.
std::size_t count_close_pairs(const std::vector<Feather>& feathers, float distance,
                              float detail = 1e38f);

FEATHERS_NAMESPACE_END
}  // namespace feathers
