// Growing a feather from grooming attributes in a skin frame.
#include "feathers/core/expand.h"
#include "feathers/core/frame.h"
#include "feathers/solvers/grooming.h"

#include <gtest/gtest.h>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include <cmath>
#include <limits>

namespace {

using namespace feathers;

constexpr float kPi = 3.14159265358979323846f;

SkinFrame flat_skin(const glm::vec3& at = glm::vec3(1, 2, 3)) {
  SkinFrame s;
  s.position = at;
  s.normal = {0, 1, 0};
  s.tangent = {1, 0, 0};
  s.bitangent = glm::cross(s.normal, s.tangent);
  return s;
}

float angle_deg(const glm::vec3& a, const glm::vec3& b) {
  const float c = glm::dot(glm::normalize(a), glm::normalize(b));
  return std::acos(std::min(1.0f, std::max(-1.0f, c))) * 180.0f / kPi;
}

TEST(GroomRachis, StraightAlongTheInclination) {
  const SkinFrame s = flat_skin();
  const Cubic3 r = groom_rachis(s, 2.0f, 30.0f, 0.0f, 0.0f);
  EXPECT_EQ(r[0], s.position);
  const glm::vec3 want = s.position + 2.0f * glm::vec3(std::cos(kPi / 6), std::sin(kPi / 6), 0);
  EXPECT_LT(glm::length(r[3] - want), 1e-5f);
  EXPECT_NEAR(bezier_arc_length(r), 2.0f, 1e-5f);
}

TEST(GroomRachis, PolarTurnsAboutTheNormalTowardTheBitangent) {
  const SkinFrame s = flat_skin();
  const Cubic3 r = groom_rachis(s, 1.0f, 0.0f, 90.0f, 0.0f);
  EXPECT_LT(glm::length(glm::normalize(r[3] - r[0]) - s.bitangent), 1e-5f);
  const Cubic3 q = groom_rachis(s, 1.0f, 0.0f, 45.0f, 0.0f);
  EXPECT_NEAR(angle_deg(q[3] - q[0], s.tangent), 45.0f, 1e-3f);
  EXPECT_NEAR(angle_deg(q[3] - q[0], s.bitangent), 45.0f, 1e-3f);
}

TEST(GroomRachis, CurvatureBendsTowardTheSkinKeepingTheLength) {
  const SkinFrame s = flat_skin();
  for (float curvature : {10.0f, 45.0f, 90.0f, 150.0f}) {
    const float L = 3.0f;
    const Cubic3 r = groom_rachis(s, L, 40.0f, 0.0f, curvature);
    // A cubic approximates the circular arc to well within a percent.
    EXPECT_NEAR(bezier_arc_length(r), L, 0.01f * L) << curvature;
    const glm::vec3 t0 = bezier_unit_tangent(r, 0.0f), t1 = bezier_unit_tangent(r, 1.0f);
    EXPECT_NEAR(angle_deg(t0, t1), curvature, 0.5f) << curvature;
    // Toward the skin: the end tangent points lower than the start.
    EXPECT_LT(t1.y, t0.y) << curvature;
    // The arc stays in the plane of the initial direction and the normal.
    for (const auto& p : r) EXPECT_NEAR(p.z, s.position.z, 1e-5f) << curvature;
  }
  // Negative curvature bends away from the skin.
  const Cubic3 up = groom_rachis(s, 1.0f, 10.0f, 0.0f, -30.0f);
  EXPECT_GT(bezier_unit_tangent(up, 1.0f).y, bezier_unit_tangent(up, 0.0f).y);
}

FeatherSystem simple_system() {
  FeatherSystem sys;
  sys.length = 2.0f;
  sys.inclination = 20.0f;
  sys.curvature = 15.0f;
  sys.barbs = 50.0f;
  sys.barb_width_root = 0.01f;
  sys.barb_width_tip = 0.005f;
  sys.rachis_width_root = 0.03f;
  sys.rachis_width_tip = 0.01f;
  sys.color.constant = {0.5f, 0.25f, 0.125f};
  return sys;
}

TEST(GroomFeather, AttributesReachTheFeather) {
  const FeatherSystem sys = simple_system();
  Follicle fol;
  fol.id = 1234;
  const SkinFrame s = flat_skin();
  const Feather f = groom_feather(sys, fol, s);
  EXPECT_EQ(validate(f, 1), "");
  EXPECT_EQ(f.id, 1234u);
  EXPECT_EQ(f.color, glm::vec3(0.5f, 0.25f, 0.125f));
  EXPECT_FLOAT_EQ(f.barb_width_root, 0.02f);  // fractions of the length 2
  EXPECT_FLOAT_EQ(f.rachis_width_tip, 0.02f);
  EXPECT_EQ(full_barb_count(f, kLeft), 50);
  EXPECT_EQ(full_barb_count(f, kRight), 50);
  EXPECT_EQ(f.poses[0].skin_normal, s.normal);
  EXPECT_EQ(f.poses[0].rachis[0], s.position);
  EXPECT_EQ(f.params[kLeft].count, sys.vane.count);
}

TEST(GroomFeather, RollTurnsTheVaneAboutTheRachis) {
  FeatherSystem sys = simple_system();
  Follicle fol;
  const SkinFrame s = flat_skin();
  const Feather flat = groom_feather(sys, fol, s);
  sys.roll = 30.0f;
  const Feather rolled = groom_feather(sys, fol, s);
  EXPECT_EQ(flat.poses[0].rachis, rolled.poses[0].rachis);
  // Each control barb's chord, seen down the rachis, turns by the roll.
  const RachisFrames frames(flat.poses[0].rachis, s.normal);
  for (int k = 0; k < sys.vane.count; ++k) {
    const Frame fr = frames.at(sys.vane.t[std::size_t(k)]);
    const Cubic3& a = flat.poses[0].barbs[kRight][std::size_t(k)];
    const Cubic3& b = rolled.poses[0].barbs[kRight][std::size_t(k)];
    glm::vec3 la = fr.to_local(a[3] - a[0]), lb = fr.to_local(b[3] - b[0]);
    if (std::hypot(la.x, la.y) < 1e-4f) continue;  // a barb along the rachis has no roll to see
    const float ta = std::atan2(la.y, la.x), tb = std::atan2(lb.y, lb.x);
    float d = (tb - ta) * 180.0f / kPi;
    d = std::fabs(d) > 180.0f ? d - std::copysign(360.0f, d) : d;
    EXPECT_NEAR(std::fabs(d), 30.0f, 1.5f) << k;
    EXPECT_NEAR(la.z, lb.z, 1e-4f) << k;
  }
}

TEST(GroomFeather, ZeroLengthIsRefusedByValidation) {
  FeatherSystem sys = simple_system();
  sys.length = 0.0f;
  const Feather f = groom_feather(sys, Follicle{}, flat_skin());
  EXPECT_NE(validate(f, 1), "");
}

TEST(GroomValues, ClampedToTheirRanges) {
  FeatherSystem sys = simple_system();
  sys.inclination = 400.0f;
  sys.stiffness = -3.0f;
  sys.barbs = 1e9f;
  sys.color.constant = {-1.0f, 2.0f, std::nanf("")};
  const GroomValues v = groom_values(sys, glm::vec2(0.5f));
  EXPECT_EQ(v.inclination, 90.0f);
  EXPECT_EQ(v.stiffness, 0.0f);
  EXPECT_EQ(v.barbs, float(Limits::kMaxBarbsPerSide));
  EXPECT_EQ(v.color, glm::vec3(0.0f, 2.0f, 0.0f));
}

}  // namespace

namespace feathers {
namespace {

TEST(SkinPatches, RadiusOrTheNearestFew) {
  std::vector<glm::vec3> pts;
  for (int i = 0; i < 20; ++i) pts.push_back({float(i), 0.0f, 0.0f});
  const auto patches = skin_patches(pts, {{0.0f, 0.0f, 0.0f}, {10.2f, 0.0f, 0.0f}}, {12.5f, 0.5f});
  // Within 12.5 of the origin: points 0 .. 12, in increasing index.
  ASSERT_EQ(patches[0].size(), 13u);
  for (std::uint32_t i = 0; i < 13; ++i) EXPECT_EQ(patches[0][i], i);
  // Within 0.5 of 10.2 lies one point only: the 8 nearest instead, 7 .. 14 minus one end.
  ASSERT_EQ(patches[1].size(), kPatchMinimum);
  EXPECT_EQ(patches[1].front(), 7u);
  EXPECT_EQ(patches[1].back(), 14u);
  EXPECT_THROW(skin_patches(pts, {{0, 0, 0}}, {}), std::invalid_argument);
  EXPECT_THROW(skin_patches({}, {}, {}), std::invalid_argument);
}

TEST(SkinPatches, PatchNormalAndCarriedFrame) {
  const std::vector<glm::vec3> normals = {{0, 1, 0}, {1, 0, 0}, {0, -1, 0}};
  EXPECT_LT(glm::length(patch_normal(normals, {0, 1}) - glm::normalize(glm::vec3(1, 1, 0))), 1e-6f);
  EXPECT_EQ(patch_normal(normals, {0, 2}), glm::vec3(0, 1, 0));  // cancelled
  SkinFrame f;
  f.normal = {0, 1, 0};
  f.tangent = {1, 0, 0};
  f.bitangent = {0, 0, 1};
  f.position = {3, 4, 5};
  // The skin around turned 90 degrees about z: +y to -x.
  const SkinFrame c = carried_frame(f, {0, 1, 0}, {-1, 0, 0});
  EXPECT_EQ(c.position, f.position);
  EXPECT_LT(glm::length(c.normal - glm::vec3(-1, 0, 0)), 1e-6f);
  EXPECT_LT(glm::length(c.tangent - glm::vec3(0, 1, 0)), 1e-6f);
  EXPECT_LT(glm::length(c.bitangent - glm::cross(c.normal, c.tangent)), 1e-6f);
  // Not turned: unchanged.
  const SkinFrame same = carried_frame(f, {0, 1, 0}, {0, 1, 0});
  EXPECT_EQ(same.normal, f.normal);
  EXPECT_EQ(same.tangent, f.tangent);
  EXPECT_LT(glm::length(carried(glm::vec3(0, 0, 1), {0, 1, 0}, {-1, 0, 0}) - glm::vec3(0, 0, 1)), 1e-6f);
}

/// A flat 5 x 5 grid of skin in the xz plane (normals +y), and its points
/// under the linear map m about the origin, with the normals it carries.
struct Patch {
  std::vector<glm::vec3> p0, n0, p1, n1;
  std::vector<std::uint32_t> all;
};
Patch mapped_grid(const glm::mat3& m) {
  Patch g;
  for (int j = 0; j < 5; ++j)
    for (int i = 0; i < 5; ++i) {
      const glm::vec3 p(float(i) * 0.5f - 1.0f, 0.0f, float(j) * 0.5f - 1.0f);
      g.p0.push_back(p);
      g.n0.push_back({0, 1, 0});
      g.p1.push_back(m * p + glm::vec3(3, -2, 7));  // moved away, too
      g.n1.push_back(glm::normalize(glm::transpose(glm::inverse(m)) * glm::vec3(0, 1, 0)));
      g.all.push_back(std::uint32_t(g.all.size()));
    }
  return g;
}

/// The angle of a rotation, in degrees, from its trace.
float rotation_degrees(const glm::mat3& r) {
  const float c = 0.5f * (r[0][0] + r[1][1] + r[2][2] - 1.0f);
  return std::acos(std::min(1.0f, std::max(-1.0f, c))) * 180.0f / kPi;
}

float max_difference(const glm::mat3& a, const glm::mat3& b) {
  float d = 0.0f;
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) d = std::max(d, std::fabs(a[c][r] - b[c][r]));
  return d;
}

TEST(PatchRotation, RecoversARigidTurnEvenAboutTheNormalOfAFlatPatch) {
  // 40 degrees about the patch's own normal (which the flat points alone
  // cannot tell from a mirror), then 25 about x.
  const glm::mat3 r = glm::mat3(glm::rotate(glm::mat4(1.0f), 25.0f * kPi / 180.0f, glm::vec3(1, 0, 0))) *
                      glm::mat3(glm::rotate(glm::mat4(1.0f), 40.0f * kPi / 180.0f, glm::vec3(0, 1, 0)));
  const Patch g = mapped_grid(r);
  const glm::mat3 got = patch_rotation(g.p0, g.n0, g.p1, g.n1, g.all, 0.5f);
  EXPECT_LT(max_difference(got, r), 1e-5f);
  EXPECT_NEAR(rotation_degrees(got), rotation_degrees(r), 1e-3f);
  EXPECT_NEAR(rotation_degrees(glm::mat3(glm::rotate(glm::mat4(1.0f), 1.0f, glm::vec3(0, 0, 1)))),
              180.0f / kPi, 1e-3f);
}

TEST(PatchRotation, AShearTurnsThePatchByItsPolarRotation) {
  // x' = x, z' = z + x: the polar rotation of [[1 0] [1 1]] turns by
  // atan(1 / 2) about the normal, half way between the two lines the shear
  // tilts and keeps.
  glm::mat3 shear(1.0f);
  shear[0][2] = 1.0f;  // column x gains z
  const Patch g = mapped_grid(shear);
  const glm::mat3 got = patch_rotation(g.p0, g.n0, g.p1, g.n1, g.all, 0.5f);
  EXPECT_NEAR(rotation_degrees(got), std::atan(0.5f) * 180.0f / kPi, 0.05f);
  EXPECT_LT(glm::length(got * glm::vec3(0, 1, 0) - glm::vec3(0, 1, 0)), 1e-4f) << "about the normal";
  EXPECT_NEAR(glm::determinant(got), 1.0f, 1e-5f);
}

TEST(PatchRotation, IdentityWhenThereIsNoRotation) {
  const Patch g = mapped_grid(glm::mat3(1.0f));
  const glm::mat3 id(1.0f);
  EXPECT_LT(max_difference(patch_rotation(g.p0, g.n0, g.p1, g.n1, g.all, 0.5f), id), 1e-6f);
  // Empty, out of range, a bad scale, a mirror, a collapse: identity.
  EXPECT_EQ(patch_rotation(g.p0, g.n0, g.p1, g.n1, {}, 0.5f), id);
  EXPECT_EQ(patch_rotation(g.p0, g.n0, g.p1, g.n1, {1000, 2000}, 0.5f), id);
  EXPECT_EQ(patch_rotation(g.p0, g.n0, g.p1, g.n1, g.all, 0.0f), id);
  EXPECT_EQ(patch_rotation(g.p0, g.n0, g.p1, g.n1, g.all, std::nanf("")), id);
  Patch mirrored = mapped_grid(glm::mat3(glm::vec3(-1, 0, 0), glm::vec3(0, 1, 0), glm::vec3(0, 0, 1)));
  for (glm::vec3& n : mirrored.n1) n = {0, 1, 0};
  EXPECT_EQ(patch_rotation(mirrored.p0, mirrored.n0, mirrored.p1, mirrored.n1, mirrored.all, 0.5f), id);
  std::vector<glm::vec3> same(g.p0.size(), glm::vec3(1, 1, 1)), none(g.p0.size(), glm::vec3(0.0f));
  EXPECT_EQ(patch_rotation(g.p0, g.n0, same, none, g.all, 0.5f), id);
  std::vector<glm::vec3> bad = g.p1;
  bad[3].x = std::numeric_limits<float>::infinity();
  EXPECT_EQ(patch_rotation(g.p0, g.n0, bad, g.n1, g.all, 0.5f), id);
}

TEST(SlidFrame, TheTangentFollowsTheRotationOnTheLocalSkin) {
  const SkinFrame rest = flat_skin();
  SkinFrame local = flat_skin(glm::vec3(5, 5, 5));
  local.normal = glm::normalize(glm::vec3(0.1f, 1.0f, 0.0f));
  local.tangent = glm::normalize(glm::cross(local.normal, glm::vec3(0, 0, 1)));
  local.bitangent = glm::cross(local.normal, local.tangent);
  const glm::mat3 r(glm::rotate(glm::mat4(1.0f), 30.0f * kPi / 180.0f, glm::vec3(0, 1, 0)));
  const SkinFrame s = slid_frame(local, rest, r);
  EXPECT_EQ(s.position, local.position);
  EXPECT_EQ(s.normal, local.normal);
  EXPECT_NEAR(glm::dot(s.tangent, s.normal), 0.0f, 1e-6f);
  EXPECT_NEAR(glm::length(s.tangent), 1.0f, 1e-6f);
  EXPECT_LT(glm::length(s.bitangent - glm::cross(s.normal, s.tangent)), 1e-6f);
  EXPECT_NEAR(angle_deg(s.tangent, local.tangent), 30.0f, 1.0f);
  // A rotation that stands the tangent on the normal leaves local's own.
  const glm::mat3 up(glm::rotate(glm::mat4(1.0f), 0.5f * kPi, glm::vec3(0, 0, 1)));
  SkinFrame flat = flat_skin();
  const SkinFrame t = slid_frame(flat, rest, up);
  EXPECT_EQ(t.tangent, flat.tangent);
}

}  // namespace
}  // namespace feathers
