// Closest-point and inside/outside queries against the skin of one frame.
//
// A SkinQuery holds a copy of the frame's triangles, split into shells (the
// pieces whose triangles are connected through shared vertices), an Embree
// BVH over each shell and the angle-weighted pseudonormals of the faces,
// edges and vertices. A creature's skin is often several closed shells that
// overlap (a body, a head, wings, each closed on its own and passing through
// the others where they meet): a point is inside the skin when it is inside
// any of them, whichever surface is nearest to it.
//
// Queries are const and thread-safe: any number of threads may query one
// SkinQuery at once. Results are deterministic: they do not depend on the
// BVH, the thread count or the order of queries (ties between triangles at
// the same distance go to the lowest triangle index). A skin of one shell
// has a single BVH and one search per query.
#pragma once

#include "feathers/io/mesh.h"

#include <glm/vec3.hpp>

#include <cstdint>
#include <memory>
#include <vector>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

/// The point of the skin closest to a query point.
struct ClosestHit {
  glm::vec3 point{0.0f};  ///< closest point on the skin
  /// Unit smooth normal at `point`: the vertex normals interpolated at
  /// `barycentric` (the face normal where they cancel out).
  glm::vec3 normal{0.0f, 1.0f, 0.0f};
  int triangle = -1;                 ///< index into Mesh::triangles
  glm::vec3 barycentric{1.0f, 0.0f, 0.0f};  ///< of `point` in `triangle`, summing to 1
  float distance = 0.0f;             ///< |query - point| (>= 0)
};

class SkinQuery {
 public:
  /// How the BVH is built. Both give the same query results.
  enum class Build {
    kFresh,       ///< a fresh BVH of medium quality; refit() rebuilds it
    kRefittable,  ///< a BVH whose bounds refit() updates in place (faster per frame)
  };

  /// The skin of one frame: mesh.triangles over `points`, with the frame's
  /// vertex normals (see vertex_normals()). Throws std::invalid_argument for
  /// a mesh without triangles, sizes that differ from mesh.points, a triangle
  /// index out of range or a non-finite point, and std::runtime_error with
  /// Embree's message when Embree fails.
  SkinQuery(const Mesh& mesh, const std::vector<glm::vec3>& points,
            const std::vector<glm::vec3>& vertex_normals, Build build = Build::kRefittable);
  ~SkinQuery();
  SkinQuery(SkinQuery&&) noexcept;
  SkinQuery& operator=(SkinQuery&&) noexcept;
  SkinQuery(const SkinQuery&) = delete;
  SkinQuery& operator=(const SkinQuery&) = delete;

  /// Moves the skin to another frame of the same mesh (same topology): new
  /// positions and vertex normals, pseudonormals recomputed, the BVH refitted
  /// or rebuilt according to Build. Not thread-safe with queries in flight.
  /// Same errors as the constructor.
  void refit(const std::vector<glm::vec3>& points, const std::vector<glm::vec3>& vertex_normals);

  /// The exact closest point of the whole skin to p, of any shell, inside
  /// or out (Ericson's closest point on a triangle, computed in double
  /// precision, over the triangles that neither the BVH, the bounds of the
  /// shells nor a lower bound of the distance, from each triangle's plane and
  /// edges, rules out). Throws std::invalid_argument for a non-finite p.
  ClosestHit closest(const glm::vec3& p) const;

  /// Whether p is strictly inside the skin: inside at least one shell.
  ///
  /// A shell holds p by the sign of dot(p - its closest point, angle-weighted
  /// pseudonormal of the feature of that point), the face, edge or vertex
  /// (Baerentzen and Aanaes 2005): exact up to rounding for a closed,
  /// consistently oriented, manifold shell (normals outward), whatever the
  /// other shells, so a point inside two overlapping shells is inside, and so
  /// is one inside a shell whose nearest surface is another's, passing
  /// through it. An open shell (with a boundary or non-manifold edge) has no
  /// inside of its own away from its surface: it says inside only where it
  /// holds the nearest point of the whole skin, by that test, with the
  /// interpolated smooth normal standing in for the pseudonormal where the
  /// feature touches such an edge. A self-intersecting shell is not
  /// detected. A point on the surface is not inside.
  bool inside(const glm::vec3& p) const;

  /// Distance to the skin, negative inside: minus the distance to the
  /// surface of the shells that hold p (see closest() with is_inside),
  /// else the distance to the nearest point of the skin.
  float signed_distance(const glm::vec3& p) const;

  /// closest() and inside() of one query. Outside (is_inside false): the
  /// nearest point of the whole skin, as closest(p), which for a point
  /// outside every shell is on the surface of their union. Inside: the
  /// nearest point of the shells that hold p (the nearest shell's own when
  /// it holds p, else that of the nearest closed shell that does), so that p
  /// moved along the hit's normal by a little more than its distance leaves
  /// that shell; it may still be in another one, whose answer is then the
  /// next query's.
  ///
  /// `hint`, when a triangle index (-1: none), is a triangle near p, such as
  /// the last query's: the search walks from it across edges toward p's foot
  /// (within its shell) and starts at that triangle's distance. The answer
  /// is the same, found faster the closer the hint is.
  ClosestHit closest(const glm::vec3& p, bool& is_inside, int hint = -1) const;

  /// Whether every edge has exactly two faces of opposite orientation, that
  /// is every shell is closed (then inside() uses pseudonormals everywhere).
  bool closed() const;

  std::size_t triangle_count() const;

  /// The number of shells (at least 1).
  std::size_t shell_count() const;

  /// The shell of a triangle, from 0 to shell_count() - 1: shells are
  /// numbered in the order of their lowest triangles (the first triangle's
  /// is 0). -1 for an index out of range.
  int shell(int triangle) const;

  /// Whether every edge of the shell has exactly two faces of opposite
  /// orientation. Throws std::out_of_range for a shell out of range.
  bool shell_closed(int shell) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

FEATHERS_NAMESPACE_END
}  // namespace feathers
