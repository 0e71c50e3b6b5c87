// The pattern's rest shape and its closed simulation mesh.
#include "feathers/pattern/shape.h"

#include <gtest/gtest.h>

#include <map>
#include <utility>

namespace {

using namespace feathers;

/// A vane whose edges are straight lines parallel to the rachis: every
/// quad is a flat rectangle, so areas are exact.
PatternShape rectangle(float half_width, float t0, float t1) {
  PatternShape s;
  s.t_first = t0;
  s.t_last = t1;
  for (int side = 0; side < 2; ++side) {
    const float x = side == kLeft ? -half_width : half_width;
    for (int k = 0; k < 4; ++k)
      s.boundary[side][k] = glm::vec3(x, t0 + (t1 - t0) * float(k) / 3.0f, 0.0f);
  }
  return s;
}

/// Every directed edge once, and its reverse once.
void expect_closed_and_oriented(const PatternMesh& m) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> directed;
  for (const auto& t : m.triangles)
    for (int e = 0; e < 3; ++e) directed[{t[e], t[(e + 1) % 3]}] += 1;
  int bad = 0;
  for (const auto& [edge, count] : directed) {
    const auto back = directed.find({edge.second, edge.first});
    if (count != 1 || back == directed.end() || back->second != 1) ++bad;
  }
  EXPECT_EQ(bad, 0) << "edges not shared by exactly two oppositely oriented triangles";
}

double upper_area(const PatternMesh& m, const MeshSettings& ms) {
  const std::size_t upper = std::size_t(ms.sections) * 2 * ms.across * 2;
  double a = 0.0;
  for (std::size_t i = 0; i < upper; ++i) {
    const auto& t = m.triangles[i];
    a += 0.5 * double(glm::length(glm::cross(m.vertices[t[1]] - m.vertices[t[0]],
                                             m.vertices[t[2]] - m.vertices[t[0]])));
  }
  return a;
}

double signed_volume(const PatternMesh& m) {
  double v = 0.0;
  for (const auto& t : m.triangles)
    v += double(glm::dot(m.vertices[t[0]], glm::cross(m.vertices[t[1]], m.vertices[t[2]]))) / 6.0;
  return v;
}

TEST(PatternShape, RestPointEndsOnRachisAndEdge) {
  const PatternShape s = pattern_shape(VaneShape{});
  for (int side = 0; side < 2; ++side) {
    for (float t : {0.2f, 0.5f, 1.0f}) {
      const glm::vec3 root = rest_point(s, side, t, 0.0f);
      EXPECT_NEAR(root.x, 0.0f, 1e-6f);
      EXPECT_NEAR(root.y, t, 1e-6f);
      EXPECT_EQ(root.z, 0.0f);
    }
    const glm::vec3 edge = rest_point(s, side, 0.5f, 1.0f);
    EXPECT_EQ(edge.z, 0.0f);
    if (side == kLeft) EXPECT_LT(edge.x, -0.05f);
    else EXPECT_GT(edge.x, 0.05f);
  }
  // Clamped outside the vane's range.
  EXPECT_EQ(rest_point(s, kLeft, 0.0f, 0.5f), rest_point(s, kLeft, s.t_first, 0.5f));
  EXPECT_EQ(rest_point(s, kRight, 0.5f, 2.0f), rest_point(s, kRight, 0.5f, 1.0f));
}

TEST(PatternShape, BoundaryPassesThroughFourControlBarbTips) {
  const VaneShape vane;
  const PatternShape s = pattern_shape(vane);
  FeatherPose pose;
  pose.rachis = s.rachis;
  pose.skin_normal = glm::vec3(0, 0, -1);
  VaneShape flat = vane;
  flat.lift.fill(0.0f);
  build_vane(flat, pose);
  for (int side = 0; side < 2; ++side) {
    for (int k = 0; k < vane.count; ++k) {
      const glm::vec3 tip = pose.barbs[side][k][3];
      const glm::vec3 edge = rest_point(s, side, vane.t[k], 1.0f);
      EXPECT_NEAR(edge.x, tip.x, 2e-3f) << "side " << side << " barb " << k;
      EXPECT_NEAR(edge.y, tip.y, 2e-3f) << "side " << side << " barb " << k;
    }
  }
  // vane.cpp's convention: left at -x, right at +x.
  EXPECT_LT(pose.barbs[kLeft][1][3].x, 0.0f);
  EXPECT_GT(pose.barbs[kRight][1][3].x, 0.0f);
}

TEST(PatternShape, TwoControlBarbsStillGiveACurve) {
  VaneShape vane;
  vane.count = 2;
  vane.t = {0.1f, 0.9f};
  const PatternShape s = pattern_shape(vane);
  for (const auto& b : s.boundary)
    for (const auto& c : b) EXPECT_TRUE(std::isfinite(c.x) && std::isfinite(c.y));
}

TEST(PatternMesh, ClosedAndConsistentlyOriented) {
  for (const MeshSettings ms : {MeshSettings{1, 1, 0.01f}, MeshSettings{7, 3, 0.02f},
                                MeshSettings{48, 12, 0.01f}}) {
    const PatternMesh m = build_pattern_mesh(pattern_shape(VaneShape{}), ms);
    EXPECT_EQ(m.triangles.size(), std::size_t(2 * (2 * ms.sections * 2 * ms.across) +
                                              2 * (2 * ms.sections + 4 * ms.across)));
    expect_closed_and_oriented(m);
    // Outward: the enclosed volume is positive and about area x thickness.
    const double up_area = upper_area(m, ms);
    EXPECT_GT(signed_volume(m), 0.0);
    EXPECT_NEAR(signed_volume(m), up_area * ms.thickness, 0.05 * up_area * ms.thickness + 1e-6);
  }
}

TEST(PatternMesh, UpperFaceFacesAwayFromTheSkin) {
  const MeshSettings ms{8, 4, 0.01f};
  const PatternMesh m = build_pattern_mesh(pattern_shape(VaneShape{}), ms);
  const std::size_t upper = std::size_t(ms.sections) * 2 * ms.across * 2;
  for (std::size_t i = 0; i < upper; ++i) EXPECT_NEAR(m.normal(i).z, kPatternUpZ, 1e-5f);
  for (std::size_t i = upper; i < 2 * upper; ++i) EXPECT_NEAR(m.normal(i).z, -kPatternUpZ, 1e-5f);
}

TEST(PatternMesh, AreaOfARectangularVaneIsExact) {
  const float w = 0.25f, t0 = 0.2f, t1 = 1.0f, thick = 0.02f;
  const PatternMesh m = build_pattern_mesh(rectangle(w, t0, t1), MeshSettings{10, 5, thick});
  const float L = t1 - t0;
  const float expected = 2.0f * (2.0f * w * L) + 2.0f * (2.0f * w + L) * thick;
  EXPECT_NEAR(m.area(), expected, 1e-4f * expected);
  expect_closed_and_oriented(m);
}

TEST(PatternMesh, AreaConvergesToTheIntegralOfTheVane) {
  const PatternShape s = pattern_shape(VaneShape{});
  // The upper face's area by a fine midpoint rule over (t, s) on each side.
  double integral = 0.0;
  const int n = 400;
  for (int side = 0; side < 2; ++side)
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        const float h = 1e-3f;
        const float t = s.t_first + (s.t_last - s.t_first) * (float(i) + 0.5f) / float(n);
        const float u = (float(j) + 0.5f) / float(n);
        const glm::vec3 dt = (rest_point(s, side, t + h, u) - rest_point(s, side, t - h, u)) / (2 * h);
        const glm::vec3 du = (rest_point(s, side, t, u + h) - rest_point(s, side, t, u - h)) / (2 * h);
        integral += double(glm::length(glm::cross(dt, du))) * double(s.t_last - s.t_first) / n / n;
      }
  const float thick = 1e-4f;
  const PatternMesh m = build_pattern_mesh(s, MeshSettings{200, 60, thick});
  EXPECT_NEAR(0.5 * m.area(), integral, 0.01 * integral);
}

TEST(PatternMesh, SegmentMeshesSplitTheVane) {
  const PatternShape s = pattern_shape(VaneShape{});
  const MeshSettings half{16, 4, 0.01f}, whole{32, 4, 0.01f};
  const PatternMesh a = build_pattern_mesh(s, half, 0.0f, 0.6f);
  const PatternMesh b = build_pattern_mesh(s, half, 0.6f, 1.0f);
  const PatternMesh all = build_pattern_mesh(s, whole);
  expect_closed_and_oriented(a);
  expect_closed_and_oriented(b);
  EXPECT_NEAR(upper_area(a, half) + upper_area(b, half), upper_area(all, whole), 1e-5);
}

}  // namespace
