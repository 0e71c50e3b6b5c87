// A polygon mesh as an animation cache delivers it: the topology and UVs of
// the rest frame, and per frame the vertex positions.
#pragma once

#include "feathers/core/version.h"

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <string>
#include <vector>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

/// Topology and texture coordinates, shared by every frame of a cache.
/// Polygons are kept as read (for PointsPolygons) and also fanned into
/// triangles (for placement and queries).
struct Mesh {
  std::vector<glm::vec3> points;  ///< positions of the rest frame
  std::vector<glm::vec2> uvs;     ///< texture coordinates; empty when the file has none

  std::vector<int> polygon_sizes;     ///< vertices per polygon (>= 3)
  std::vector<int> polygon_vertices;  ///< vertex indices, polygon after polygon
  std::vector<int> polygon_uvs;       ///< uv indices, parallel to polygon_vertices (or empty)

  std::vector<glm::ivec3> triangles;     ///< vertex indices of the fanned triangles
  std::vector<glm::ivec3> triangle_uvs;  ///< uv indices per corner (empty without uvs)
  std::vector<int> triangle_polygon;     ///< the polygon each triangle came from

  bool has_uvs() const { return !uvs.empty(); }
};

/// Area-weighted unit vertex normals of the mesh's triangles at the given
/// positions (a vertex touching no triangle gets +y).
std::vector<glm::vec3> vertex_normals(const Mesh& mesh, const std::vector<glm::vec3>& points);

/// The triangle's unit tangent along +u of its UV parameterisation, in the
/// plane of the triangle: dP/du made perpendicular to the face normal. Falls
/// back to the first edge when the UVs are degenerate.
glm::vec3 triangle_u_tangent(const Mesh& mesh, const std::vector<glm::vec3>& points, int triangle);

FEATHERS_NAMESPACE_END
}  // namespace feathers
