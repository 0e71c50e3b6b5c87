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
//  * Widths taper linearly from root to tip (varying, two values per barb,
//    or one per segment end).
#pragma once

#include "feathers/core/feather.h"
#include "feathers/core/frame.h"

#include <cstddef>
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

/// Cubic Bezier curves of `segments` segments each (3 * segments + 1
/// vertices), in the layout RiCurves takes. For C curves, S motion samples
/// and V = segments + 1 values per curve:
///   P      3 * (3 * segments + 1) * C floats per sample (vertex),
///   N      3 * V * C floats per sample (varying), when requested,
///   Nskin  3 * C floats per sample (uniform): the feather's skin normal at
///          that sample (FeatherPose::skin_normal),
///   width  V * C floats (varying: root to tip, tapering linearly),
///   s      V * C floats (varying): along a barb 0 at its root to 1 at its
///          tip, evenly per segment end; 0 on a rachis,
///   t      V * C floats (varying): the rachis parameter, t_i all along
///          barb i; 0 to 1 along a rachis,
///   Cs     3 * C floats (uniform), or 3 * V * C (varying) when varying_color.
/// The names and declarations that carry them to the shader are in
/// shading.h.
struct CurveBatch {
  int curves = 0;
  int segments = 1;            ///< cubic Bezier segments per curve
  bool varying_color = false;  ///< Cs per segment end rather than per curve
  std::vector<std::vector<float>> P;      ///< [sample]
  std::vector<std::vector<float>> N;      ///< [sample], empty without normals
  std::vector<std::vector<float>> Nskin;  ///< [sample]
  std::vector<float> width;
  std::vector<float> s;
  std::vector<float> t;
  std::vector<float> Cs;

  /// Vertices per curve: 3 * segments + 1.
  int vertices_per_curve() const { return 3 * segments + 1; }
  /// Varying values per curve: segments + 1.
  int varying_per_curve() const { return segments + 1; }
  void clear(int samples, bool normals);
};

/// Where a feather's barbs are in Expansion::barbs: curves [first, first +
/// left) are its left side and the next `right` its right side, root of the
/// vane first.
struct BarbRange {
  std::size_t first = 0;
  int left = 0;
  int right = 0;
};

/// Everything Subdivide emits for a set.
struct Expansion {
  CurveBatch rachis;  ///< one camera-facing curve per feather, one segment
  CurveBatch barbs;   ///< all barbs of all feathers, left side then right, root to tip
  std::vector<BarbRange> ranges;  ///< per feather of the set
};

/// How expand() lays out the barbs.
struct ExpandOptions {
  /// Segments per barb: 1 (the barb's own 4 CVs) or 4 (split exactly by De
  /// Casteljau at u = 1/4, 1/2, 3/4 into 13 CVs of the same curve, so that
  /// varying values, such as a pattern's colours, have 5 samples per barb).
  int barb_segments = 1;
  /// Barbs' Cs per segment end (varying) rather than per curve; expand()
  /// fills it with the feather's base colour.
  bool varying_color = false;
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
/// storage). Feathers must be valid (validate()); options.barb_segments is 1
/// or 4 (anything else is taken as 1). A split barb's CVs are convex
/// combinations of its 4 CVs, so feather_bound() holds them too.
void expand(const FeatherSet& set, const Bounds& set_bound, float detail, Expansion& out,
            const ExpandOptions& options = {});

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
