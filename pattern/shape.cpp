#include "feathers/pattern/shape.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

namespace {

/// The cubic with ends p0, p3 nearest (least squares) to the weighted
/// points q[k] at parameters u[k].
Cubic3 fit_cubic(const glm::vec3& p0, const glm::vec3& p3, const std::vector<float>& u,
                 const std::vector<glm::vec3>& q, const std::vector<float>& w) {
  double a11 = 0, a12 = 0, a22 = 0;
  glm::dvec3 r1(0.0), r2(0.0);
  for (std::size_t k = 0; k < u.size(); ++k) {
    const double t = u[k], s = 1.0 - t;
    const double b0 = s * s * s, b1 = 3 * s * s * t, b2 = 3 * s * t * t, b3 = t * t * t;
    const glm::dvec3 r = glm::dvec3(q[k]) - b0 * glm::dvec3(p0) - b3 * glm::dvec3(p3);
    a11 += w[k] * b1 * b1;
    a12 += w[k] * b1 * b2;
    a22 += w[k] * b2 * b2;
    r1 += w[k] * b1 * r;
    r2 += w[k] * b2 * r;
  }
  const double det = a11 * a22 - a12 * a12;
  if (!(std::fabs(det) > 1e-18)) {
    return {p0, p0 + (p3 - p0) / 3.0f, p0 + 2.0f * (p3 - p0) / 3.0f, p3};
  }
  const glm::dvec3 c1 = (a22 * r1 - a12 * r2) / det;
  const glm::dvec3 c2 = (a11 * r2 - a12 * r1) / det;
  return {p0, glm::vec3(c1), glm::vec3(c2), p3};
}

}  // namespace

PatternShape pattern_shape(const VaneShape& vane) {
  PatternShape shape;
  VaneShape flat = vane;
  flat.lift.fill(0.0f);
  FeatherPose pose;
  pose.rachis = shape.rachis;
  pose.skin_normal = glm::vec3(0.0f, 0.0f, -1.0f);
  build_vane(flat, pose);
  const int n = std::max(2, std::min(vane.count, Limits::kMaxControlBarbs));
  shape.t_first = vane.t[0];
  shape.t_last = vane.t[n - 1];
  const float span = shape.t_last - shape.t_first;
  for (int side = 0; side < 2; ++side) {
    std::vector<glm::vec3> tips(n);
    std::vector<float> tu(n);
    for (int k = 0; k < n; ++k) {
      tips[k] = pose.barbs[side][k][3];
      tips[k].z = 0.0f;
      tu[k] = span > 0.0f ? (vane.t[k] - shape.t_first) / span : 0.0f;
    }
    // The interior tips at full weight, and the polyline through all tips at
    // a small one so that fewer than four control barbs still fix the cubic.
    std::vector<float> u, w;
    std::vector<glm::vec3> q;
    for (int k = 1; k + 1 < n; ++k) {
      u.push_back(tu[k]);
      q.push_back(tips[k]);
      w.push_back(1.0f);
    }
    constexpr int kSamples = 32;
    for (int i = 1; i < kSamples; ++i) {
      const float x = float(i) / float(kSamples);
      int k = 0;
      while (k + 2 < n && tu[k + 1] < x) ++k;
      const float d = tu[k + 1] - tu[k];
      const float f = d > 0.0f ? std::clamp((x - tu[k]) / d, 0.0f, 1.0f) : 0.0f;
      u.push_back(x);
      q.push_back(tips[k] + f * (tips[k + 1] - tips[k]));
      w.push_back(1e-3f);
    }
    shape.boundary[side] = fit_cubic(tips[0], tips[n - 1], u, q, w);
  }
  return shape;
}

glm::vec3 rest_point(const PatternShape& shape, int side, float t, float s) {
  t = std::clamp(t, shape.t_first, shape.t_last);
  s = std::clamp(s, 0.0f, 1.0f);
  const float span = shape.t_last - shape.t_first;
  const float u = span > 0.0f ? (t - shape.t_first) / span : 0.0f;
  const glm::vec3 r = bezier_eval(shape.rachis, t);
  const glm::vec3 b = bezier_eval(shape.boundary[side == kRight ? kRight : kLeft], u);
  return r + s * (b - r);
}

float PatternMesh::area() const {
  double a = 0.0;
  for (std::size_t i = 0; i < triangles.size(); ++i) {
    const auto& t = triangles[i];
    a += 0.5 * double(glm::length(glm::cross(vertices[t[1]] - vertices[t[0]],
                                             vertices[t[2]] - vertices[t[0]])));
  }
  return float(a);
}

glm::vec3 PatternMesh::normal(std::size_t i) const {
  const auto& t = triangles[i];
  const glm::vec3 n =
      glm::cross(vertices[t[1]] - vertices[t[0]], vertices[t[2]] - vertices[t[0]]);
  const float l = glm::length(n);
  return l > 0.0f ? n / l : glm::vec3(0.0f);
}

PatternMesh build_pattern_mesh(const PatternShape& shape, const MeshSettings& settings,
                               float t0, float t1) {
  PatternMesh mesh;
  const int n = std::max(1, settings.sections);
  const int m = std::max(1, settings.across);
  const float a = std::clamp(t0, shape.t_first, shape.t_last);
  const float b = std::clamp(t1, shape.t_first, shape.t_last);
  const int cols = 2 * m + 1;
  const std::uint32_t lower = std::uint32_t((n + 1) * cols);
  const glm::vec3 down(0.0f, 0.0f, -kPatternUpZ * settings.thickness);
  mesh.vertices.resize(2 * std::size_t(lower));
  for (int i = 0; i <= n; ++i) {
    const float t = a + (b - a) * float(i) / float(n);
    for (int j = 0; j < cols; ++j) {
      // Column 0 is the left edge, m the rachis, 2m the right edge.
      const int side = j < m ? kLeft : kRight;
      const float s = float(std::abs(j - m)) / float(m);
      const glm::vec3 p = rest_point(shape, side, t, s);
      mesh.vertices[std::size_t(i * cols + j)] = p;
      mesh.vertices[lower + std::size_t(i * cols + j)] = p + down;
    }
  }
  auto id = [cols](int i, int j) { return std::uint32_t(i * cols + j); };
  // Upper face, facing -z: clockwise in the xy plane seen from +z.
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j + 1 < cols; ++j) {
      mesh.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
      mesh.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
    }
  }
  const std::size_t upper_count = mesh.triangles.size();
  for (std::size_t k = 0; k < upper_count; ++k) {
    const auto& t = mesh.triangles[k];
    mesh.triangles.push_back({t[0] + lower, t[2] + lower, t[1] + lower});
  }
  // Borders: every edge of the upper face that no other upper triangle
  // traverses backwards, joined to its copy on the lower face.
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> edges;
  for (std::size_t k = 0; k < upper_count; ++k) {
    const auto& t = mesh.triangles[k];
    for (int e = 0; e < 3; ++e) edges[{t[e], t[(e + 1) % 3]}] += 1;
  }
  for (std::size_t k = 0; k < upper_count; ++k) {
    const auto t = mesh.triangles[k];
    for (int e = 0; e < 3; ++e) {
      const std::uint32_t p = t[e], q = t[(e + 1) % 3];
      if (edges.count({q, p})) continue;
      mesh.triangles.push_back({q, p, p + lower});
      mesh.triangles.push_back({q, p + lower, q + lower});
    }
  }
  return mesh;
}

FEATHERS_NAMESPACE_END
}  // namespace feathers
