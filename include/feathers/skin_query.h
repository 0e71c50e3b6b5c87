// Closest-point and inside/outside queries against the skin of one frame.
//
// A SkinQuery holds a copy of the frame's triangles, an Embree BVH over them
// and the angle-weighted pseudonormals of their faces, edges and vertices.
// Queries are const and thread-safe: any number of threads may query one
// SkinQuery at once. Results are deterministic: they do not depend on the
// BVH, the thread count or the order of queries (ties between triangles at
// the same distance go to the lowest triangle index).
#pragma once

#include "feathers/mesh.h"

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

  /// The exact closest point of the skin to p (Ericson's closest point on a
  /// triangle, computed in double precision, over the triangles that neither
  /// the BVH nor a lower bound of the distance, from each triangle's plane
  /// and edges, rules out). Throws std::invalid_argument for a non-finite p.
  ClosestHit closest(const glm::vec3& p) const;

  /// Whether p is strictly inside the closed skin: the sign of
  /// dot(p - closest point, angle-weighted pseudonormal of the closest
  /// feature), the face, edge or vertex of the closest point (Baerentzen and
  /// Aanaes 2005). Exact up to rounding for closed, consistently oriented,
  /// manifold meshes (normals outward). Where the closest feature touches a
  /// boundary or non-manifold edge (an open mesh) the interpolated smooth
  /// normal stands in for the pseudonormal; a self-intersecting mesh is not
  /// detected, and where sheets overlap the answer is that of the nearest
  /// sheet. A point on the surface is not inside.
  bool inside(const glm::vec3& p) const;

  /// Distance to the skin, negative inside (see inside()).
  float signed_distance(const glm::vec3& p) const;

  /// closest() and inside() of one query. `hint`, when a triangle index
  /// (-1: none), is a triangle near p, such as the last query's nearby: the
  /// search walks from it across edges toward p's foot and starts at that
  /// triangle's distance. The answer is the same, found faster the closer
  /// the hint is.
  ClosestHit closest(const glm::vec3& p, bool& is_inside, int hint = -1) const;

  /// Whether every edge has exactly two faces of opposite orientation (then
  /// inside() uses pseudonormals everywhere).
  bool closed() const;

  std::size_t triangle_count() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

FEATHERS_NAMESPACE_END
}  // namespace feathers
