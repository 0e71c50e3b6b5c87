// Closed test skins built in code (a UV sphere, a subdivided cube, voxels,
// several of them in one mesh) and plain reference queries over all their
// triangles, in double precision.
#pragma once

#include "feathers/io/mesh.h"

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <tuple>
#include <vector>

namespace feathers {
namespace test {

/// Orients every triangle of a mesh that is star-shaped about `center`
/// outward (counter-clockwise seen from outside) and fills the polygon lists.
inline void orient_outward(Mesh& m, const glm::vec3& center) {
  m.polygon_sizes.clear();
  m.polygon_vertices.clear();
  m.triangle_polygon.clear();
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    glm::ivec3& tri = m.triangles[t];
    const glm::dvec3 a(m.points[std::size_t(tri.x)]), b(m.points[std::size_t(tri.y)]),
        c(m.points[std::size_t(tri.z)]);
    if (glm::dot(glm::cross(b - a, c - a), (a + b + c) / 3.0 - glm::dvec3(center)) < 0.0)
      std::swap(tri.y, tri.z);
    m.polygon_sizes.push_back(3);
    for (int k = 0; k < 3; ++k) m.polygon_vertices.push_back(tri[k]);
    m.triangle_polygon.push_back(int(t));
  }
}

/// A UV sphere: two poles, stacks - 1 rings of `slices` vertices; 2 x slices
/// x (stacks - 1) triangles, convex, closed and outward.
inline Mesh uv_sphere(float radius, int slices, int stacks, const glm::vec3& center = glm::vec3(0)) {
  Mesh m;
  const double pi = 3.14159265358979323846;
  m.points.push_back(center + glm::vec3(0, radius, 0));
  for (int j = 1; j < stacks; ++j) {
    const double theta = pi * j / stacks;
    for (int i = 0; i < slices; ++i) {
      const double phi = 2.0 * pi * i / slices;
      m.points.push_back(center + glm::vec3(glm::dvec3(std::sin(theta) * std::cos(phi), std::cos(theta),
                                                       std::sin(theta) * std::sin(phi)) *
                                            double(radius)));
    }
  }
  m.points.push_back(center + glm::vec3(0, -radius, 0));
  const int south = int(m.points.size()) - 1;
  auto ring = [&](int j, int i) { return 1 + (j - 1) * slices + (i % slices); };
  for (int i = 0; i < slices; ++i) m.triangles.push_back({0, ring(1, i + 1), ring(1, i)});
  for (int j = 1; j + 1 < stacks; ++j)
    for (int i = 0; i < slices; ++i) {
      m.triangles.push_back({ring(j, i), ring(j, i + 1), ring(j + 1, i + 1)});
      m.triangles.push_back({ring(j, i), ring(j + 1, i + 1), ring(j + 1, i)});
    }
  for (int i = 0; i < slices; ++i) m.triangles.push_back({south, ring(stacks - 1, i), ring(stacks - 1, i + 1)});
  orient_outward(m, center);
  return m;
}

/// The cube [-h, h]^3, each face an n x n grid of quads split in two, with
/// welded vertices: closed and outward.
inline Mesh grid_cube(float h, int n) {
  Mesh m;
  std::map<std::tuple<int, int, int>, int> index;
  auto vertex = [&](int x, int y, int z) {
    const auto key = std::make_tuple(x, y, z);
    auto it = index.find(key);
    if (it != index.end()) return it->second;
    const int v = int(m.points.size());
    m.points.push_back(glm::vec3(float(2 * x - n), float(2 * y - n), float(2 * z - n)) * (h / float(n)));
    index.emplace(key, v);
    return v;
  };
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side)
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
          int q[4];
          const int corner[4][2] = {{i, j}, {i + 1, j}, {i + 1, j + 1}, {i, j + 1}};
          for (int c = 0; c < 4; ++c) {
            int g[3];
            g[axis] = side * n;
            g[(axis + 1) % 3] = corner[c][0];
            g[(axis + 2) % 3] = corner[c][1];
            q[c] = vertex(g[0], g[1], g[2]);
          }
          m.triangles.push_back({q[0], q[1], q[2]});
          m.triangles.push_back({q[0], q[2], q[3]});
        }
  orient_outward(m, glm::vec3(0));
  return m;
}

/// The boundary of a union of unit voxels (lattice cubes [x, x+1] x ...)
/// with welded vertices, each square face split in two, outward. The voxels
/// must not touch along an edge or a corner alone (so the mesh is manifold).
inline Mesh voxel_mesh(const std::vector<glm::ivec3>& voxels) {
  auto filled = [&](const glm::ivec3& v) { return std::find(voxels.begin(), voxels.end(), v) != voxels.end(); };
  Mesh m;
  std::map<std::tuple<int, int, int>, int> index;
  auto vertex = [&](const glm::ivec3& g) {
    const auto key = std::make_tuple(g.x, g.y, g.z);
    auto it = index.find(key);
    if (it != index.end()) return it->second;
    const int v = int(m.points.size());
    m.points.push_back(glm::vec3(g));
    index.emplace(key, v);
    return v;
  };
  for (const glm::ivec3& v : voxels)
    for (int axis = 0; axis < 3; ++axis)
      for (int side = 0; side < 2; ++side) {
        glm::ivec3 nb = v;
        nb[axis] += side ? 1 : -1;
        if (filled(nb)) continue;
        const int u = (axis + 1) % 3, w = (axis + 2) % 3;
        int q[4];
        const int corner[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
        for (int c = 0; c < 4; ++c) {
          glm::ivec3 g = v;
          g[axis] += side;
          g[u] += corner[c][0];
          g[w] += corner[c][1];
          q[c] = vertex(g);
        }
        // (u, w, axis) is right-handed: counter-clockwise in (u, w) faces +axis.
        if (side) {
          m.triangles.push_back({q[0], q[1], q[2]});
          m.triangles.push_back({q[0], q[2], q[3]});
        } else {
          m.triangles.push_back({q[0], q[2], q[1]});
          m.triangles.push_back({q[0], q[3], q[2]});
        }
      }
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    m.polygon_sizes.push_back(3);
    for (int k = 0; k < 3; ++k) m.polygon_vertices.push_back(m.triangles[t][k]);
    m.triangle_polygon.push_back(int(t));
  }
  return m;
}

/// The meshes' triangles and points in one mesh, in order (the triangles of
/// the first, then of the second, ...).
inline Mesh merged(const std::vector<Mesh>& parts) {
  Mesh m;
  for (const Mesh& part : parts) {
    const int base = int(m.points.size());
    m.points.insert(m.points.end(), part.points.begin(), part.points.end());
    for (const glm::ivec3& t : part.triangles) m.triangles.push_back(t + glm::ivec3(base));
  }
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    m.polygon_sizes.push_back(3);
    for (int k = 0; k < 3; ++k) m.polygon_vertices.push_back(m.triangles[t][k]);
    m.triangle_polygon.push_back(int(t));
  }
  return m;
}

/// The mesh translated by `by`.
inline Mesh moved(Mesh m, const glm::vec3& by) {
  for (glm::vec3& p : m.points) p += by;
  return m;
}

/// Closest point of a triangle to p by another route than Ericson's: the
/// projection on the plane when it falls inside, else the nearest edge.
inline glm::dvec3 reference_closest_on_triangle(const glm::dvec3& p, const glm::dvec3& a,
                                                const glm::dvec3& b, const glm::dvec3& c) {
  auto on_segment = [&](const glm::dvec3& u, const glm::dvec3& v) {
    const glm::dvec3 d = v - u;
    const double l2 = glm::dot(d, d);
    const double t = l2 > 0.0 ? std::clamp(glm::dot(p - u, d) / l2, 0.0, 1.0) : 0.0;
    return u + t * d;
  };
  const glm::dvec3 n = glm::cross(b - a, c - a);
  const double n2 = glm::dot(n, n);
  if (n2 > 0.0) {
    const glm::dvec3 q = p - (glm::dot(p - a, n) / n2) * n;
    const double wa = glm::dot(glm::cross(b - q, c - q), n), wb = glm::dot(glm::cross(c - q, a - q), n),
                 wc = glm::dot(glm::cross(a - q, b - q), n);
    if (wa >= 0.0 && wb >= 0.0 && wc >= 0.0) return q;
  }
  glm::dvec3 best = on_segment(a, b);
  for (const glm::dvec3& e : {on_segment(b, c), on_segment(c, a)})
    if (glm::dot(p - e, p - e) < glm::dot(p - best, p - best)) best = e;
  return best;
}

struct Reference {
  double distance = std::numeric_limits<double>::infinity();
  glm::dvec3 point{0.0};
  int triangle = -1;
};

/// Brute force over every triangle.
inline Reference reference_closest(const Mesh& m, const glm::vec3& p) {
  Reference r;
  const glm::dvec3 q(p);
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    const glm::ivec3 tri = m.triangles[t];
    const glm::dvec3 c = reference_closest_on_triangle(q, glm::dvec3(m.points[std::size_t(tri.x)]),
                                                       glm::dvec3(m.points[std::size_t(tri.y)]),
                                                       glm::dvec3(m.points[std::size_t(tri.z)]));
    const double d = glm::length(q - c);
    if (d < r.distance) r = {d, c, int(t)};
  }
  return r;
}

/// For a convex outward mesh: the largest signed distance of p to the planes
/// of the faces, negative exactly when p is inside.
inline double convex_margin(const Mesh& m, const glm::vec3& p) {
  double margin = -std::numeric_limits<double>::infinity();
  for (const glm::ivec3& tri : m.triangles) {
    const glm::dvec3 a(m.points[std::size_t(tri.x)]), b(m.points[std::size_t(tri.y)]),
        c(m.points[std::size_t(tri.z)]);
    const glm::dvec3 n = glm::normalize(glm::cross(b - a, c - a));
    margin = std::max(margin, glm::dot(glm::dvec3(p) - a, n));
  }
  return margin;
}

/// Brute-force signed distance to a convex outward mesh.
inline double reference_signed_distance(const Mesh& m, const glm::vec3& p) {
  const double d = reference_closest(m, p).distance;
  return convex_margin(m, p) < 0.0 ? -d : d;
}

}  // namespace test
}  // namespace feathers
