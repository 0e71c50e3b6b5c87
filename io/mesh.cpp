#include "feathers/io/mesh.h"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <glm/vec3.hpp>
#include <stdexcept>
#include <string>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

namespace {

/// Unit vector of v, or false when v is zero or not finite. Scaled by its
/// largest component first so that very short vectors do not underflow.
bool normalise(glm::dvec3 v, glm::dvec3& out) {
  const double m = std::max({std::abs(v.x), std::abs(v.y), std::abs(v.z)});
  if (!(m > 0.0) || !std::isfinite(m)) return false;
  v /= m;
  out = v / std::sqrt(glm::dot(v, v));
  return true;
}

void check_points(const Mesh& mesh, const std::vector<glm::vec3>& points, const char* who) {
  if (points.size() != mesh.points.size())
    throw std::invalid_argument(std::string(who) + ": " + std::to_string(points.size()) +
                                " points for a mesh of " + std::to_string(mesh.points.size()) +
                                " vertices");
}

}  // namespace

std::vector<glm::vec3> vertex_normals(const Mesh& mesh, const std::vector<glm::vec3>& points) {
  check_points(mesh, points, "vertex_normals");
  // The cross product of two edges is twice the triangle's area along its
  // normal: summing them weights each face by its area. The sum of their
  // lengths tells a sum that cancelled out from a real one.
  std::vector<glm::vec3> sum(points.size(), glm::vec3(0.0f));
  std::vector<float> magnitude(points.size(), 0.0f);
  for (const glm::ivec3& t : mesh.triangles) {
    const glm::vec3 p0 = points[std::size_t(t.x)];
    const glm::vec3 n = glm::cross(points[std::size_t(t.y)] - p0, points[std::size_t(t.z)] - p0);
    const float len = glm::length(n);
    for (int k = 0; k < 3; ++k) {
      sum[std::size_t(t[k])] += n;
      magnitude[std::size_t(t[k])] += len;
    }
  }
  std::vector<glm::vec3> normals(points.size(), glm::vec3(0.0f, 1.0f, 0.0f));
  for (std::size_t i = 0; i < points.size(); ++i) {
    const glm::dvec3 s(sum[i]);
    glm::dvec3 n;
    if (std::sqrt(glm::dot(s, s)) > 1e-6 * double(magnitude[i]) && normalise(s, n))
      normals[i] = glm::vec3(n);
  }
  return normals;
}

glm::vec3 triangle_u_tangent(const Mesh& mesh, const std::vector<glm::vec3>& points, int triangle) {
  check_points(mesh, points, "triangle_u_tangent");
  if (triangle < 0 || std::size_t(triangle) >= mesh.triangles.size())
    throw std::out_of_range("triangle_u_tangent: triangle " + std::to_string(triangle) + " of " +
                            std::to_string(mesh.triangles.size()));
  const glm::ivec3 t = mesh.triangles[std::size_t(triangle)];
  const glm::dvec3 p0(points[std::size_t(t.x)]);
  const glm::dvec3 e1 = glm::dvec3(points[std::size_t(t.y)]) - p0;
  const glm::dvec3 e2 = glm::dvec3(points[std::size_t(t.z)]) - p0;
  const glm::dvec3 normal = glm::cross(e1, e2);
  const double normal2 = glm::dot(normal, normal);

  glm::dvec3 tangent;
  if (mesh.has_uvs() && std::size_t(triangle) < mesh.triangle_uvs.size()) {
    const glm::ivec3 ti = mesh.triangle_uvs[std::size_t(triangle)];
    const glm::dvec2 uv0(mesh.uvs[std::size_t(ti.x)]);
    const glm::dvec2 d1 = glm::dvec2(mesh.uvs[std::size_t(ti.y)]) - uv0;
    const glm::dvec2 d2 = glm::dvec2(mesh.uvs[std::size_t(ti.z)]) - uv0;
    // [e1 e2] = [dP/du dP/dv] [d1.x d2.x; d1.y d2.y], so
    // dP/du = (e1 d2.y - e2 d1.y) / det.
    const double det = d1.x * d2.y - d2.x * d1.y;
    const double scale = glm::length(d1) * glm::length(d2);
    if (std::abs(det) > 1e-6 * scale && scale > 0.0) {
      glm::dvec3 dpdu = (e1 * d2.y - e2 * d1.y) / det;
      if (normal2 > 0.0) dpdu -= normal * (glm::dot(dpdu, normal) / normal2);
      if (normalise(dpdu, tangent)) return glm::vec3(tangent);
    }
  }
  if (normalise(e1, tangent)) return glm::vec3(tangent);
  if (normalise(e2, tangent)) return glm::vec3(tangent);
  return glm::vec3(1.0f, 0.0f, 0.0f);  // all three corners coincide
}

FEATHERS_NAMESPACE_END
}  // namespace feathers
