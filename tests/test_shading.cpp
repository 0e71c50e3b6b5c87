// Unit tests of the feather shading model (feathers::shading), each value
// worked out by hand in the comments beside it.
#include "feathers/core/shading.h"

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include <cmath>
#include <cstdint>

namespace {

using namespace feathers::shading;

constexpr float kTol = 1e-5f;

void expect_vec(glm::vec3 got, glm::vec3 want, float tol = kTol) {
  EXPECT_NEAR(got.x, want.x, tol);
  EXPECT_NEAR(got.y, want.y, tol);
  EXPECT_NEAR(got.z, want.z, tol);
}

TEST(Shading, SmoothstepIsRslSmoothstep) {
  EXPECT_EQ(smoothstep(0.0f, 1.0f, -0.1f), 0.0f);
  EXPECT_EQ(smoothstep(0.0f, 1.0f, 1.0f), 1.0f);
  EXPECT_NEAR(smoothstep(0.0f, 1.0f, 0.5f), 0.5f, kTol);
  // u = 0.25: 0.0625 * (3 - 0.5) = 0.15625
  EXPECT_NEAR(smoothstep(0.0f, 1.0f, 0.25f), 0.15625f, kTol);
  // Between 2 and 4 at 3: halfway.
  EXPECT_NEAR(smoothstep(2.0f, 4.0f, 3.0f), 0.5f, kTol);
  // A zero-width step: 0 below, 1 from the edge on.
  EXPECT_EQ(smoothstep(0.5f, 0.5f, 0.49f), 0.0f);
  EXPECT_EQ(smoothstep(0.5f, 0.5f, 0.5f), 1.0f);
}

TEST(Shading, NormalFacesTheViewerWithoutSkinNormal) {
  // N = (0,0,-2) faces away from V = (0,0,1): flipped and normalised.
  expect_vec(shading_normal({1, 0, 0}, {0, 0, -2}, {0, 0, 0}, {0, 0, 1}), {0, 0, 1});
}

TEST(Shading, FibreInTheSkinPlaneKeepsItsOwnNormal) {
  // T perpendicular to Nskin: w = 0.
  expect_vec(shading_normal({1, 0, 0}, {0, 0, 1}, {0, 1, 0}, {0, 0, 1}), {0, 0, 1});
  // T pointing into the skin: dot < 0 clamps to w = 0.
  expect_vec(shading_normal({0, -1, 0}, {0, 0, 1}, {0, 1, 0}, {0, 0, 1}), {0, 0, 1});
}

TEST(Shading, FibreAlongTheSkinNormalTakesIt) {
  // T = Nskin: w = 1.
  expect_vec(shading_normal({0, 3, 0}, {0, 0, 1}, {0, 2, 0}, {0, 0, 1}), {0, 1, 0});
}

TEST(Shading, FibreAt45DegreesBlendsByTheCosine) {
  // T = (1,1,0)/sqrt2, Nskin = (0,1,0): w = 0.70711.
  // b = 0.29289 (0,0,1) + 0.70711 (0,1,0); |b| = sqrt(0.5 + 0.085786) = 0.765367
  // -> (0, 0.92388, 0.38268): 22.5 degrees from Nskin.
  expect_vec(shading_normal({1, 1, 0}, {0, 0, 1}, {0, 1, 0}, {0, 0, 1}),
             {0.0f, 0.9238795f, 0.3826834f});
}

TEST(Shading, SpecularBandFollowsV) {
  const Params p;  // band 0.25 .. 0.85, soft edges 0.15
  EXPECT_EQ(specular_band(p, 0.1f), 0.0f);
  EXPECT_EQ(specular_band(p, 0.9f), 0.0f);
  EXPECT_NEAR(specular_band(p, 0.5f), 1.0f, kTol);
  // Halfway up the rising edge 0.25 .. 0.40, and down the falling 0.70 .. 0.85.
  EXPECT_NEAR(specular_band(p, 0.325f), 0.5f, kTol);
  EXPECT_NEAR(specular_band(p, 0.775f), 0.5f, kTol);
}

TEST(Shading, BaseColourFadesFromRootToTip) {
  const Params p;  // root white, tip 0.25 grey, fade 0.3 .. 1
  const glm::vec3 Cs(0.5f, 0.4f, 0.2f);
  expect_vec(base_color(p, Cs, 0.0f), Cs);
  expect_vec(base_color(p, Cs, 0.3f), Cs);
  expect_vec(base_color(p, Cs, 1.0f), {0.125f, 0.1f, 0.05f});
  // v = 0.65: halfway, f = 0.5, ramp 1 - 0.75 * 0.5 = 0.625.
  expect_vec(base_color(p, Cs, 0.65f), {0.3125f, 0.25f, 0.125f});
}

TEST(Shading, DiffuseBlendsLambertAndFibre) {
  const Params p;  // fibrediffuse 0.3
  const glm::vec3 T(1, 0, 0), N(0, 0, 1);
  // Light along N: Lambert 1, sin(T,L) 1, attenuation 1.
  EXPECT_NEAR(diffuse(p, T, N, {0, 0, 1}), 1.0f, kTol);
  // Light along the fibre: Lambert 0, sin 0.
  EXPECT_NEAR(diffuse(p, T, N, {1, 0, 0}), 0.0f, kTol);
  // Light straight behind: Lambert 0, attenuation 0.
  EXPECT_NEAR(diffuse(p, T, N, {0, 0, -1}), 0.0f, kTol);
  // L = (0, 0.6, 0.8): 0.7 * 0.8 + 0.3 * 1 * 0.9 = 0.83.
  EXPECT_NEAR(diffuse(p, T, N, {0, 0.6f, 0.8f}), 0.83f, kTol);
  // L = (0.6, 0, 0.8): 0.7 * 0.8 + 0.3 * 0.8 * 0.9 = 0.776.
  EXPECT_NEAR(diffuse(p, T, N, {0.6f, 0, 0.8f}), 0.776f, kTol);
}

TEST(Shading, KajiyaKaySpecular) {
  const Params p;  // roughness 0.2: exponent 5
  const glm::vec3 T(1, 0, 0), N(0, 0, 1), L(0.6f, 0, 0.8f);
  // V on the reflection cone: 0.8 * 0.8 + 0.36 = 1; times attenuation 0.9.
  EXPECT_NEAR(specular(p, T, N, L, {-0.6f, 0, 0.8f}), 0.9f, kTol);
  // V along N: 0.8^5 * 0.9 = 0.294912.
  EXPECT_NEAR(specular(p, T, N, L, {0, 0, 1}), 0.294912f, kTol);
  // V beside L: (0.64 - 0.36)^5 * 0.9 = 0.00154893.
  EXPECT_NEAR(specular(p, T, N, L, {0.6f, 0, 0.8f}), 0.00154893f, 1e-7f);
}

TEST(Shading, ShadeSumsAmbientDiffuseAndBandedSpecular) {
  const Params p;
  CurvePoint x;
  x.T = {2, 0, 0};
  x.N = {0, 0, 1};
  x.V = {0, 0, 1};
  x.Cs = {0.5f, 0.4f, 0.2f};
  x.v = 0.5f;
  const Light light{{0.6f, 0, 0.8f}, {1, 1, 1}};
  // Base: f = smoothstep(0.3, 1, 0.5) = 0.198251, ramp 1 - 0.75 f = 0.851312,
  // base = (0.425656, 0.340525, 0.170262).
  // Diffuse 0.776 (above), specular 0.294912 (above), band(0.5) = 1.
  // Ci = base (1 * 0.1 + 0.8 * 0.776) + 0.12 * 0.294912
  //    = base * 0.7208 + 0.0353894 = (0.342202, 0.280840, 0.158115).
  expect_vec(shade(p, x, &light, 1, glm::vec3(0.1f)), {0.342202f, 0.280840f, 0.158115f}, 2e-5f);
  // Outside the band only the diffuse part is left: at v = 0.1, base = Cs.
  x.v = 0.1f;
  expect_vec(shade(p, x, &light, 1, glm::vec3(0.1f)),
             {0.5f * 0.7208f, 0.4f * 0.7208f, 0.2f * 0.7208f}, 2e-5f);
}

TEST(Shading, SkinNormalLightsAnUprightFibreFromAbove) {
  Params p;
  p.Ks = 0.0f;
  CurvePoint x;
  x.T = {0, 1, 0};
  x.N = {0, 0, 1};
  x.Nskin = {0, 1, 0};
  x.V = {0, 0, 1};
  x.Cs = {1, 1, 1};
  x.v = 0.0f;
  const Light light{{0, 1, 0}, {1, 1, 1}};
  // Shading normal = Nskin: Lambert 1; sin(T, L) = 0: diffuse 0.7; Kd 0.8 -> 0.56.
  expect_vec(shade(p, x, &light, 1, glm::vec3(0.0f)), glm::vec3(0.56f));
  // Without the skin normal the light grazes the ribbon: Lambert 0, sin 0.
  x.Nskin = {0, 0, 0};
  expect_vec(shade(p, x, &light, 1, glm::vec3(0.0f)), glm::vec3(0.0f));
}

TEST(Shading, SkinIsLambertWithCs) {
  const SkinParams p;
  const Light light{{0, 0.6f, 0.8f}, {2, 2, 2}};
  // N faced toward V: (0,0,1); 0.5 * (0.1 + 2 * 0.8) = 0.85.
  expect_vec(shade_skin(p, glm::vec3(0.5f), {0, 0, -1}, {0, 0, 1}, &light, 1, glm::vec3(0.1f)),
             glm::vec3(0.85f));
}

TEST(Shading, TermsStayInTheirRangesForRandomDirections) {
  // Seeded random unit vectors: the shading normal is unit, diffuse and
  // specular lie in [0, 1], the band and the ramp in their bounds.
  std::uint32_t seed = 7u;
  auto rnd = [&seed] {
    seed = seed * 1664525u + 1013904223u;
    return float(seed >> 8) / float(1u << 23) - 1.0f;  // [-1, 1)
  };
  auto dir = [&] {
    for (;;) {
      const glm::vec3 d(rnd(), rnd(), rnd());
      const float l = glm::length(d);
      if (l > 0.1f && l <= 1.0f) return d / l;
    }
  };
  const Params p;
  for (int i = 0; i < 1000; ++i) {
    const glm::vec3 T = dir(), N = dir(), S = dir(), L = dir(), V = dir();
    const glm::vec3 Ns = shading_normal(T, N, i % 3 ? S : glm::vec3(0.0f), V);
    ASSERT_NEAR(glm::length(Ns), 1.0f, 1e-4f);
    const float d = diffuse(p, T, Ns, L), s = specular(p, T, Ns, L, V);
    ASSERT_GE(d, 0.0f);
    ASSERT_LE(d, 1.0f + 1e-5f);
    ASSERT_GE(s, 0.0f);
    ASSERT_LE(s, 1.0f + 1e-5f);
    const float v = 0.5f * (rnd() + 1.0f);
    ASSERT_GE(specular_band(p, v), 0.0f);
    ASSERT_LE(specular_band(p, v), 1.0f);
    const glm::vec3 c = base_color(p, glm::vec3(1.0f), v);
    ASSERT_GE(c.x, p.tipcolor.x - 1e-6f);
    ASSERT_LE(c.x, p.rootcolor.x + 1e-6f);
  }
}

TEST(Shading, SetParamByRslName) {
  Params p;
  const float ks = 0.3f;
  EXPECT_TRUE(set_param(p, "uniform float Ks", &ks, 1));
  EXPECT_EQ(p.Ks, 0.3f);
  const float tip[3] = {0.1f, 0.2f, 0.3f};
  EXPECT_TRUE(set_param(p, "tipcolor", tip, 3));
  expect_vec(p.tipcolor, {0.1f, 0.2f, 0.3f});
  EXPECT_FALSE(set_param(p, "Ks", tip, 3));
  EXPECT_EQ(p.Ks, 0.3f);
  EXPECT_FALSE(set_param(p, "frobnicate", &ks, 1));
}

}  // namespace
