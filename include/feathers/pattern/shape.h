// The feather in its flat rest shape, as the pigmentation-pattern simulation
// sees it: a rachis and two vane boundaries (cubic Bezier curves), and the
// closed triangle mesh built from them.
//
// No Ri, no I/O.
//
// Rest space. The rachis is the straight unit segment from (0,0,0) to
// (0,1,0) (tangent +y) and the vane lies in the plane z = 0. With vane.cpp's
// frame (side = cross(up, tangent), left = -side, right = +side) and the skin
// normal up = (0,0,-1), side is +x: the left vane lies at x < 0, the right
// vane at x > 0, and the vane's upper face (away from the skin) faces -z.
// Lengths are relative to the rachis length, as in VaneShape.
//
// Barb coordinates. A barb at rachis parameter t on a side, at barb
// parameter s in [0, 1] (root on the rachis to tip on the vane edge), has the
// rest point
//   rest_point(side, t, s) = R(t) + s * (B_side(u) - R(t)),
//   u = (t - t_first) / (t_last - t_first),
// R the rachis, B_side the side's boundary: the barb is taken straight from
// its root to the vane edge. t is clamped to [t_first, t_last] (the range
// where the DSO grows barbs) and s to [0, 1].
#pragma once

#include "feathers/core/bezier.h"
#include "feathers/core/feather.h"
#include "feathers/core/vane.h"

#include <glm/vec3.hpp>

#include <array>
#include <cstdint>
#include <vector>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

/// The feather in its flat rest shape.
/// Invariants: 0 <= t_first < t_last <= 1; every coordinate finite.
struct PatternShape {
  Cubic3 rachis{glm::vec3(0.0f), glm::vec3(0.0f, 1.0f / 3.0f, 0.0f),
                glm::vec3(0.0f, 2.0f / 3.0f, 0.0f), glm::vec3(0.0f, 1.0f, 0.0f)};
  /// Vane edges, [kLeft] and [kRight], parameter u in [0, 1] from the edge
  /// point of the barb at t_first to that of the barb at t_last.
  std::array<Cubic3, 2> boundary{};
  float t_first = 0.2f;  ///< rachis parameter of the first barb
  float t_last = 1.0f;   ///< rachis parameter of the last barb
};

/// The outward normal of the vane's upper face in rest space.
inline constexpr float kPatternUpZ = -1.0f;

/// The rest shape of a vane: the control barbs that build_vane() lays on the
/// straight unit rachis (skin normal (0,0,-1)), flattened into z = 0 (lift
/// ignored), and per side the cubic through their tips (least squares with
/// the end tips pinned; exact through four control barbs).
/// Requires shape.count >= 2 and strictly increasing t.
PatternShape pattern_shape(const VaneShape& shape);

/// Where a barb point lies on the rest shape (see the header comment).
/// side is kLeft or kRight; t and s are clamped.
glm::vec3 rest_point(const PatternShape& shape, int side, float t, float s);

/// A closed triangle mesh. Triangles are counter-clockwise seen from outside
/// (normal = cross(b - a, c - a) points out).
struct PatternMesh {
  std::vector<glm::vec3> vertices;
  std::vector<std::array<std::uint32_t, 3>> triangles;

  float area() const;
  /// Unit outward normal of triangle i (zero for a degenerate one).
  glm::vec3 normal(std::size_t i) const;
};

/// How finely and how thick the mesh is built.
/// Invariants: sections >= 1, across >= 1, thickness > 0.
struct MeshSettings {
  int sections = 48;         ///< quads along the rachis (n in "Direct texture synthesis of feather pigmentation patterns")
  int across = 12;           ///< quads across each side, root to edge
  float thickness = 0.01f;   ///< in rachis lengths
};

/// The closed mesh of the part of the vane between rachis parameters t0 and
/// t1 (clamped to [t_first, t_last]): the upper face on the rest points
/// (z = 0, both sides, sharing the rachis), the lower face offset by the
/// thickness along the inverted normal (toward +z), and the four borders
/// joining them. Every edge is shared by exactly two triangles that traverse
/// it in opposite directions.
PatternMesh build_pattern_mesh(const PatternShape& shape, const MeshSettings& settings,
                               float t0 = 0.0f, float t1 = 1.0f);

FEATHERS_NAMESPACE_END
}  // namespace feathers
