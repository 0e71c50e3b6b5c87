// Growing barbs between control barbs: the render-time expansion.
//
// No Ri, no I/O. feather_detail's Subdivide is expand() followed by the Ri
// calls that hand the result to the renderer; ribgen writes bounds with
// set_bound(), which contains everything expand() can produce at any detail.
//
// The expansion of one side of one feather:
//  * Full count. N = round(barb_density * L), L the rachis arc length between
//    the first and the last control barb (at the first motion sample), at
//    least 2 when the density is positive. Barb i of N sits at rachis
//    parameter t_i = t_first + (t_last - t_first) * i / (N - 1).
//  * Shape. The control barbs are expressed in the rotation-minimising frame
//    of the rachis at their own parameter (relative to the rachis point
//    there). Barb i interpolates the two control barbs that bracket t_i in
//    that local space, each CV by direction and length separately (a twist of
//    the vane about the rachis keeps the barbs' length), and is carried back
//    by the frame at t_i. Its root CV is the rachis point at t_i, by the
//    Bernstein (De Casteljau) evaluation of the rachis, so barbs stay attached
//    however the rachis bends.
//  * Level of detail. detail is the bound's area in raster space. The feather
//    is judged to be sqrt(detail / A) pixels per object-space unit, A the
//    largest face of the box passed to expand() (feather_detail passes
//    control_bound(), a cheap stand-in for the bound); the wanted count is
//    n = clamp(lod * L_pixels, min(N, kMinBarbs), N). Barbs are kept by level:
//    level m holds the barbs whose index is a multiple of 2^m, and the tip
//    barb N - 1 (so the vane keeps its outline). With
//    n_m = 1 + ceil((N - 1) / 2^m) barbs at level m, the smallest m with n_m <= n is
//    kept whole and the barbs of level m-1 that it lacks fade in, their width
//    scaled by (n - n_m) / (n_{m-1} - n_m). Every width is scaled by N / n
//    (at most kMaxWidthScale) so that the vane keeps its coverage. The result
//    is continuous in detail: no barb pops in or out, none moves.
//  * Widths taper linearly from root to tip (varying, two values per barb).
#pragma once

#include "feathers/feather.h"
#include "feathers/frame.h"

#include <vector>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

struct Lod {
  /// Fewest barbs kept per side when the feather is tiny on screen.
  static constexpr int kMinBarbs = 4;
  /// The largest factor by which barb widths grow at low detail.
  static constexpr float kMaxWidthScale = 64.0f;
  /// Details at or above this mean "everything" (RI_INFINITY is 1.0e38).
  static constexpr float kInfinity = 1.0e30f;
};

/// Full barb count of one side (see above), or -1 when it would exceed
/// Limits::kMaxBarbsPerSide.
int full_barb_count(const Feather& f, int side);

/// Cubic Bezier curves, one segment each (4 vertices), in the layout RiCurves
/// takes: for C curves and S motion samples,
///   P      3 * 4 * C floats per sample (vertex),
///   N      3 * 2 * C floats per sample (varying), when requested,
///   width  2 * C floats (varying: root, tip),
///   Cs     3 * C floats (uniform).
struct CurveBatch {
  int curves = 0;
  std::vector<std::vector<float>> P;  ///< [sample]
  std::vector<std::vector<float>> N;  ///< [sample], empty without normals
  std::vector<float> width;
  std::vector<float> Cs;

  void clear(int samples, bool normals);
};

/// Everything Subdivide emits for a set.
struct Expansion {
  CurveBatch rachis;  ///< one camera-facing curve per feather
  CurveBatch barbs;   ///< all barbs of all feathers, left side then right, root to tip
};

/// Barbs of one side at a given detail (see the level-of-detail rule above).
struct LodChoice {
  int full = 0;        ///< N
  int step = 1;        ///< emitted barbs are the multiples of step, and the tip barb
  int keep_step = 1;   ///< those that are multiples of keep_step are whole, and the tip
  float fade = 1.0f;   ///< width factor of the others
  float width_scale = 1.0f;
};
LodChoice choose_lod(int full, float wanted);

/// Expands every feather of the set at the given detail into out (reusing its
/// storage). Feathers must be valid (validate()).
void expand(const FeatherSet& set, const Bounds& set_bound, float detail, Expansion& out);

/// A bound of everything expand() emits for feather f at any detail, at every
/// motion sample, widths included: the box of all CVs at full count, grown by
/// the widest half-width any detail can give.
Bounds feather_bound(const Feather& f);

/// The union of feather_bound over the set: what ribgen writes as the
/// Procedural's bound.
Bounds set_bound(const FeatherSet& set);

/// The box of every control point of the set (rachis and control barbs, all
/// motion samples): a cheap stand-in for set_bound that the DSO measures
/// detail against, since level of detail needs only the feather's scale.
Bounds control_bound(const FeatherSet& set);

FEATHERS_NAMESPACE_END
}  // namespace feathers
