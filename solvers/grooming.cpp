#include "feathers/solvers/grooming.h"

#include "feathers/core/frame.h"

#include <glm/geometric.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/mat3x3.hpp>
#include <glm/matrix.hpp>

#include <nanoflann.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

namespace {

constexpr float kRadians = 3.14159265358979323846f / 180.0f;

float clampf(float v, float lo, float hi) {
  return std::isfinite(v) ? std::min(std::max(v, lo), hi) : lo;
}

/// v rotated by angle (radians) about the unit axis (Rodrigues).
glm::vec3 rotate(const glm::vec3& v, const glm::vec3& axis, float angle) {
  const float c = std::cos(angle), s = std::sin(angle);
  return v * c + glm::cross(axis, v) * s + axis * (glm::dot(axis, v) * (1.0f - c));
}

glm::vec3 normalized_or(const glm::vec3& v, const glm::vec3& fallback) {
  const float l2 = glm::dot(v, v);
  return l2 > 1e-30f ? v / std::sqrt(l2) : fallback;
}

}  // namespace

SkinFrame skin_frame(const Mesh& mesh, const std::vector<glm::vec3>& points,
                     const std::vector<glm::vec3>& normals, const Follicle& f) {
  const glm::ivec3 tri = mesh.triangles[std::size_t(f.triangle)];
  const glm::vec3& b = f.barycentric;
  SkinFrame s;
  s.position = b.x * points[std::size_t(tri.x)] + b.y * points[std::size_t(tri.y)] +
               b.z * points[std::size_t(tri.z)];
  const glm::vec3 face = glm::cross(points[std::size_t(tri.y)] - points[std::size_t(tri.x)],
                                    points[std::size_t(tri.z)] - points[std::size_t(tri.x)]);
  const glm::vec3 n = b.x * normals[std::size_t(tri.x)] + b.y * normals[std::size_t(tri.y)] +
                      b.z * normals[std::size_t(tri.z)];
  s.normal = normalized_or(n, normalized_or(face, glm::vec3(0, 1, 0)));
  glm::vec3 t = triangle_u_tangent(mesh, points, f.triangle);
  t -= glm::dot(t, s.normal) * s.normal;
  s.tangent = normalized_or(t, any_perpendicular(s.normal));
  s.bitangent = glm::cross(s.normal, s.tangent);
  return s;
}

SkinFrame coherent_frame(const SkinFrame& previous, const SkinFrame& current, float max_turn) {
  // Rotations as quaternions of the right-handed bases (tangent, normal, tangent x normal).
  auto rotation = [](const SkinFrame& s) {
    return glm::quat_cast(glm::mat3(s.tangent, s.normal, glm::cross(s.tangent, s.normal)));
  };
  const glm::quat q0 = rotation(previous), q1 = rotation(current);
  const float c = std::min(1.0f, std::fabs(glm::dot(q0, q1)));
  const float angle = 2.0f * std::acos(c) / kRadians;  // degrees between the frames
  if (!(angle > max_turn)) return current;
  const glm::mat3 m = glm::mat3_cast(glm::slerp(q0, q1, max_turn / angle));
  SkinFrame s = current;
  s.tangent = glm::normalize(m[0]);
  s.normal = glm::normalize(m[1]);
  s.bitangent = glm::cross(s.normal, s.tangent);
  return s;
}

namespace {

struct Cloud {
  const std::vector<glm::vec3>* points;
  std::size_t kdtree_get_point_count() const { return points->size(); }
  float kdtree_get_pt(std::size_t i, std::size_t d) const { return (*points)[i][int(d)]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};

}  // namespace

std::vector<std::vector<std::uint32_t>> skin_patches(const std::vector<glm::vec3>& rest_points,
                                                     const std::vector<glm::vec3>& centres,
                                                     const std::vector<float>& radii) {
  if (centres.size() != radii.size())
    throw std::invalid_argument("skin_patches: " + std::to_string(centres.size()) + " centres and " +
                                std::to_string(radii.size()) + " radii");
  if (rest_points.empty()) throw std::invalid_argument("skin_patches: no points");
  using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, Cloud>, Cloud,
                                                   3, std::uint32_t>;
  Cloud cloud{&rest_points};
  Tree tree(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(16));
  std::vector<std::vector<std::uint32_t>> out(centres.size());
  std::vector<std::pair<std::uint32_t, float>> hits;
  const std::size_t k = std::min(kPatchMinimum, rest_points.size());
  std::vector<std::uint32_t> near(k);
  std::vector<float> d2(k);
  for (std::size_t i = 0; i < centres.size(); ++i) {
    const float q[3] = {centres[i].x, centres[i].y, centres[i].z};
    const float r = std::isfinite(radii[i]) ? std::max(radii[i], 0.0f) : 0.0f;
    tree.radiusSearch(q, r * r, hits, nanoflann::SearchParams(32, 0.0f, false));
    std::vector<std::uint32_t>& patch = out[i];
    if (hits.size() >= k) {
      for (const auto& h : hits) patch.push_back(h.first);
    } else {
      const std::size_t found = tree.knnSearch(q, k, near.data(), d2.data());
      patch.assign(near.begin(), near.begin() + std::ptrdiff_t(found));
    }
    std::sort(patch.begin(), patch.end());
  }
  return out;
}

glm::vec3 patch_normal(const std::vector<glm::vec3>& vertex_normals,
                       const std::vector<std::uint32_t>& patch) {
  glm::dvec3 sum(0.0);
  for (std::uint32_t v : patch) sum += glm::dvec3(vertex_normals[v]);
  const double l = glm::length(sum);
  return l > 1e-12 ? glm::vec3(sum / l) : glm::vec3(0.0f, 1.0f, 0.0f);
}

glm::vec3 carried(const glm::vec3& v, const glm::vec3& from, const glm::vec3& to) {
  const glm::vec3 axis = glm::cross(from, to);
  const float s = glm::length(axis), c = glm::dot(from, to);
  if (!(s > 1e-9f)) return v;
  return rotate(v, axis / s, std::atan2(s, c));
}

SkinFrame carried_frame(const SkinFrame& f, const glm::vec3& from, const glm::vec3& to) {
  SkinFrame out = f;
  out.normal = glm::normalize(carried(f.normal, from, to));
  out.tangent = carried(f.tangent, from, to);
  out.tangent = glm::normalize(out.tangent - glm::dot(out.tangent, out.normal) * out.normal);
  out.bitangent = glm::cross(out.normal, out.tangent);
  return out;
}

glm::mat3 patch_rotation(const std::vector<glm::vec3>& from_points,
                         const std::vector<glm::vec3>& from_normals,
                         const std::vector<glm::vec3>& to_points,
                         const std::vector<glm::vec3>& to_normals,
                         const std::vector<std::uint32_t>& patch, float scale) {
  const glm::mat3 identity(1.0f);
  if (patch.empty() || !(scale > 0.0f) || !std::isfinite(scale)) return identity;
  const std::size_t n = std::min({from_points.size(), from_normals.size(), to_points.size(),
                                  to_normals.size()});
  // The centres of both shapes (of points and lifted points alike).
  glm::dvec3 c0(0.0), c1(0.0);
  std::size_t count = 0;
  for (const std::uint32_t v : patch) {
    if (v >= n) continue;
    c0 += 2.0 * glm::dvec3(from_points[v]) + double(scale) * glm::dvec3(from_normals[v]);
    c1 += 2.0 * glm::dvec3(to_points[v]) + double(scale) * glm::dvec3(to_normals[v]);
    count += 2;
  }
  if (count == 0) return identity;
  c0 /= double(count);
  c1 /= double(count);
  // The cross-covariance M = sum (q - c1)(p - c0)^T; R is its polar factor.
  glm::dmat3 m(0.0);
  for (const std::uint32_t v : patch) {
    if (v >= n) continue;
    const glm::dvec3 p = glm::dvec3(from_points[v]) - c0, q = glm::dvec3(to_points[v]) - c1;
    const glm::dvec3 pl = p + double(scale) * glm::dvec3(from_normals[v]);
    const glm::dvec3 ql = q + double(scale) * glm::dvec3(to_normals[v]);
    m += glm::outerProduct(q, p) + glm::outerProduct(ql, pl);
  }
  // Newton's iteration X <- (X + X^-T) / 2 converges to the polar factor of
  // a matrix of positive determinant; a mirrored or flat patch has none.
  const double scale2 = std::sqrt(glm::dot(m[0], m[0]) + glm::dot(m[1], m[1]) + glm::dot(m[2], m[2]));
  if (!(scale2 > 0.0) || !std::isfinite(scale2)) return identity;
  glm::dmat3 x = m / scale2;
  if (!(glm::determinant(x) > 1e-12)) return identity;
  for (int k = 0; k < 32; ++k) {
    const glm::dmat3 next = 0.5 * (x + glm::transpose(glm::inverse(x)));
    double change = 0.0;
    for (int c = 0; c < 3; ++c) change += glm::dot(next[c] - x[c], next[c] - x[c]);
    x = next;
    if (change < 1e-24) break;
  }
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r)
      if (!std::isfinite(x[c][r])) return identity;
  return glm::mat3(x);
}

SkinFrame slid_frame(const SkinFrame& local, const SkinFrame& rest, const glm::mat3& rotation) {
  SkinFrame out = local;
  glm::vec3 t = rotation * rest.tangent;
  t -= glm::dot(t, local.normal) * local.normal;
  const float l = glm::length(t);
  if (!(l > 1e-6f) || !std::isfinite(l)) return out;
  out.tangent = t / l;
  out.bitangent = glm::cross(out.normal, out.tangent);
  return out;
}

Cubic3 groom_rachis(const SkinFrame& skin, float length, float inclination, float polar,
                    float curvature) {
  const float p = polar * kRadians, inc = inclination * kRadians;
  const glm::vec3 along = std::cos(p) * skin.tangent + std::sin(p) * skin.bitangent;
  const glm::vec3 e1 = std::cos(inc) * along + std::sin(inc) * skin.normal;  // initial direction
  // The arc bends in the plane of e1 and the normal, toward the skin.
  glm::vec3 e2 = -skin.normal - glm::dot(-skin.normal, e1) * e1;
  e2 = normalized_or(e2, -along);
  const float theta = curvature * kRadians;
  glm::vec3 end, d1;
  float h;
  if (std::fabs(theta) < 1e-4f) {
    end = e1 * length;
    d1 = e1;
    h = length / 3.0f;
  } else {
    const float r = length / theta;  // signed: a negative curvature bends away from the skin
    end = r * std::sin(theta) * e1 + r * (1.0f - std::cos(theta)) * e2;
    d1 = std::cos(theta) * e1 + std::sin(theta) * e2;
    h = (4.0f / 3.0f) * std::tan(theta / 4.0f) * r;  // the standard cubic arc approximation
  }
  const glm::vec3 p0 = skin.position;
  return {p0, p0 + e1 * h, p0 + end - d1 * h, p0 + end};
}

GroomValues groom_values(const FeatherSystem& s, const glm::vec2& uv) {
  GroomValues v;
  v.length = clampf(s.length.at(uv), 0.0f, Limits::kMaxMagnitude);
  v.inclination = clampf(s.inclination.at(uv), -90.0f, 90.0f);
  v.polar = clampf(s.polar.at(uv), -1e6f, 1e6f);
  v.roll = clampf(s.roll.at(uv), -1e6f, 1e6f);
  v.curvature = clampf(s.curvature.at(uv), -360.0f, 360.0f);
  v.stiffness = clampf(s.stiffness.at(uv), 0.0f, 1.0f);
  v.layer = clampf(s.layer.at(uv), -1e6f, 1e6f);
  v.barbs = clampf(s.barbs.at(uv), 0.0f, float(Limits::kMaxBarbsPerSide));
  v.barb_width_root = clampf(s.barb_width_root.at(uv), 0.0f, 1e3f);
  v.barb_width_tip = clampf(s.barb_width_tip.at(uv), 0.0f, 1e3f);
  v.rachis_width_root = clampf(s.rachis_width_root.at(uv), 0.0f, 1e3f);
  v.rachis_width_tip = clampf(s.rachis_width_tip.at(uv), 0.0f, 1e3f);
  const glm::vec3 c = s.color.at(uv);
  v.color = {clampf(c.r, 0.0f, 1e6f), clampf(c.g, 0.0f, 1e6f), clampf(c.b, 0.0f, 1e6f)};
  return v;
}

Feather groom_feather(const FeatherSystem& system, const Follicle& fol, const SkinFrame& skin,
                      const Cubic3* rachis) {
  const GroomValues v = groom_values(system, fol.uv);
  Feather f;
  f.id = fol.id;
  f.color = v.color;
  f.barb_width_root = v.barb_width_root * v.length;
  f.barb_width_tip = v.barb_width_tip * v.length;
  f.rachis_width_root = v.rachis_width_root * v.length;
  f.rachis_width_tip = v.rachis_width_tip * v.length;
  f.params[kLeft] = f.params[kRight] = vane_params(system.vane);
  FeatherPose pose;
  pose.rachis =
      rachis ? *rachis : groom_rachis(skin, v.length, v.inclination, v.polar, v.curvature);
  // The vane is built with the skin normal rolled about the rachis; the
  // payload carries the true skin normal for shading.
  const glm::vec3 root_dir = bezier_unit_tangent(pose.rachis, 0.0f);
  pose.skin_normal = rotate(skin.normal, root_dir, v.roll * kRadians);
  build_vane(system.vane, pose);
  pose.skin_normal = skin.normal;
  const ControlParams& p = f.params[kLeft];
  const float vane = bezier_arc_length(pose.rachis, p.t[0], p.t[p.count - 1]);
  f.barb_density = vane > 0.0f ? v.barbs / vane : 0.0f;
  f.poses.push_back(pose);
  return f;
}

FEATHERS_NAMESPACE_END
}  // namespace feathers
