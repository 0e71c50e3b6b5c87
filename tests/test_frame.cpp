// Rotation-minimising frames along a rachis.
#include "feathers/core/frame.h"

#include "fixtures.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

namespace feathers {
namespace {

using test::uniform;

/// A random rachis and a skin normal roughly perpendicular to it at the root.
struct Case {
  Cubic3 rachis;
  glm::vec3 normal;
};

Case random_case(std::mt19937& rng) {
  Case c;
  c.rachis = test::random_rachis(rng);
  const glm::vec3 t0 = bezier_unit_tangent(c.rachis, 0.0f);
  c.normal = glm::normalize(test::random_perpendicular(rng, t0) + uniform(rng, -0.7f, 0.7f) * t0);
  return c;
}

void expect_frame(const Frame& f, const std::string& what) {
  const float tol = 2e-6f;
  EXPECT_NEAR(glm::length(f.side), 1.0f, tol) << what;
  EXPECT_NEAR(glm::length(f.up), 1.0f, tol) << what;
  EXPECT_NEAR(glm::length(f.tangent), 1.0f, tol) << what;
  EXPECT_NEAR(glm::dot(f.side, f.up), 0.0f, tol) << what;
  EXPECT_NEAR(glm::dot(f.side, f.tangent), 0.0f, tol) << what;
  EXPECT_NEAR(glm::dot(f.up, f.tangent), 0.0f, tol) << what;
  EXPECT_LE(glm::length(f.side - glm::cross(f.up, f.tangent)), tol) << what;
  // Right-handed: det [side up tangent] = +1.
  EXPECT_NEAR(glm::dot(glm::cross(f.side, f.up), f.tangent), 1.0f, 4e-6f) << what;
}

TEST(Frame, OrthonormalRightHandedAlongRandomRachises) {
  std::mt19937 rng(201);
  for (int n = 0; n < 300; ++n) {
    const Case c = random_case(rng);
    const RachisFrames frames(c.rachis, c.normal);
    for (int i = 0; i <= 64; ++i) {
      const float t = i < 64 ? float(i) / 64.0f + uniform(rng, 0.0f, 1.0f / 64.0f) : 1.0f;
      const Frame f = frames.at(t);
      expect_frame(f, "rachis " + std::to_string(n) + " t " + std::to_string(t));
      EXPECT_LE(glm::length(f.tangent - bezier_unit_tangent(c.rachis, t)), 1e-6f);
      if (::testing::Test::HasFailure()) return;
    }
  }
}

TEST(Frame, OrthonormalAlongArbitraryCubics) {
  std::mt19937 rng(202);
  for (int n = 0; n < 300; ++n) {
    const Cubic3 r = test::random_cubic(rng, 10.0f);
    const RachisFrames frames(r, test::random_unit(rng));
    for (int i = 0; i <= 100; ++i) {
      expect_frame(frames.at(float(i) / 100.0f), "cubic " + std::to_string(n) + " i " +
                                                     std::to_string(i));
      if (::testing::Test::HasFailure()) return;
    }
  }
}

TEST(Frame, LocalWorldRoundTrip) {
  std::mt19937 rng(203);
  const Case c = random_case(rng);
  const RachisFrames frames(c.rachis, c.normal);
  for (int i = 0; i < 100; ++i) {
    const Frame f = frames.at(test::uniform01(rng));
    const glm::vec3 d = test::random_point(rng, 10.0f);
    EXPECT_LE(glm::length(f.to_world(f.to_local(d)) - d), 1e-5f);
    EXPECT_LE(glm::length(f.to_local(f.to_world(d)) - d), 1e-5f);
    EXPECT_LE(glm::length(f.to_world(glm::vec3(1, 0, 0)) - f.side), 1e-7f);
    EXPECT_LE(glm::length(f.to_world(glm::vec3(0, 1, 0)) - f.up), 1e-7f);
    EXPECT_LE(glm::length(f.to_world(glm::vec3(0, 0, 1)) - f.tangent), 1e-7f);
  }
}

TEST(Frame, RootUpIsSkinNormalProjectedPerpendicularToRootTangent) {
  std::mt19937 rng(204);
  for (int n = 0; n < 500; ++n) {
    Case c = random_case(rng);
    // Also skin normals far from perpendicular and of any length.
    if (n % 3 == 0) c.normal = test::random_unit(rng) * uniform(rng, 0.1f, 10.0f);
    const RachisFrames frames(c.rachis, c.normal);
    const glm::vec3 t0 = bezier_unit_tangent(c.rachis, 0.0f);
    const glm::vec3 want = glm::normalize(c.normal - glm::dot(c.normal, t0) * t0);
    if (glm::length(c.normal - glm::dot(c.normal, t0) * t0) < 1e-3f * glm::length(c.normal))
      continue;  // nearly parallel: covered by its own test
    EXPECT_LE(glm::length(frames.at(0.0f).up - want), 1e-5f) << n;
    EXPECT_LE(glm::length(frames.sample_up(0) - want), 1e-5f) << n;
    EXPECT_LE(glm::length(frames.at(0.0f).tangent - t0), 1e-7f) << n;
  }
}

TEST(Frame, ContinuousInT) {
  std::mt19937 rng(205);
  for (int n = 0; n < 200; ++n) {
    const Case c = random_case(rng);
    const RachisFrames frames(c.rachis, c.normal);
    const float dt = 1.0f / 8192.0f;
    Frame prev = frames.at(0.0f);
    for (int i = 1; i <= 8192; ++i) {
      const Frame f = frames.at(float(i) * dt);
      const float dtan = glm::length(f.tangent - prev.tangent);
      // Between samples up is an interpolation of unit vectors (rate at most
      // 2 per sample interval) re-projected against the tangent.
      const float bound = 4.0f * float(RachisFrames::kSamples) * dt + 4.0f * dtan + 1e-5f;
      ASSERT_LE(glm::length(f.up - prev.up), bound) << "rachis " << n << " t " << float(i) * dt;
      ASSERT_LE(glm::length(f.side - prev.side), bound + dtan)
          << "rachis " << n << " t " << float(i) * dt;
      prev = f;
    }
  }
}

TEST(Frame, ContinuousAcrossSampleBoundaries) {
  std::mt19937 rng(206);
  for (int n = 0; n < 200; ++n) {
    const Case c = random_case(rng);
    const RachisFrames frames(c.rachis, c.normal);
    for (int k = 1; k < RachisFrames::kSamples; ++k) {
      const float t = float(k) / float(RachisFrames::kSamples);
      const float below = std::nextafter(t, 0.0f), above = std::nextafter(t, 1.0f);
      EXPECT_LE(glm::length(frames.at(below).up - frames.at(t).up), 1e-5f) << n << " " << k;
      EXPECT_LE(glm::length(frames.at(above).up - frames.at(t).up), 1e-5f) << n << " " << k;
      // At a sample parameter the frame is the sample itself.
      EXPECT_LE(glm::length(frames.at(t).up - frames.sample_up(k)), 1e-5f) << n << " " << k;
    }
  }
}

/// Whether the curve's speed stays away from zero: near a cusp the tangent
/// turns round within a sample interval and no sampled frame can follow it.
bool far_from_cusp(const Cubic3& r) {
  float slowest = 1e30f;
  for (int i = 0; i <= 64; ++i)
    slowest = std::min(slowest, glm::length(bezier_derivative(r, float(i) / 64.0f)));
  return slowest >= 1.0f;
}

void expect_keeps_normal(const Cubic3& r, const glm::vec3& hint, float tol,
                         const std::string& what) {
  const RachisFrames frames(r, hint);
  for (int i = 0; i <= RachisFrames::kSamples; ++i)
    EXPECT_LE(glm::length(frames.sample_up(i) - hint), tol) << what << " sample " << i;
  for (int i = 0; i <= 200; ++i) {
    const float t = float(i) / 200.0f;
    ASSERT_LE(glm::length(frames.at(t).up - hint), tol) << what << " t " << t;
  }
}

TEST(Frame, PlanarRachisKeepsThePlaneNormal) {
  // Planes of constant x, y or z: the CVs are exactly coplanar in float
  // (curve points are not quite: Bernstein weights do not sum to exactly 1).
  std::mt19937 rng(207);
  int tested = 0;
  for (int n = 0; n < 300; ++n) {
    const int axis = n % 3;
    const float level = uniform(rng, -100.0f, 100.0f);
    Cubic3 r;
    for (auto& p : r) {
      p = test::random_point(rng, 5.0f) + test::random_point(rng, 1.0f) * 90.0f;
      p[axis] = level;
    }
    if (!far_from_cusp(r)) continue;
    ++tested;
    glm::vec3 hint(0.0f);
    hint[axis] = n % 2 ? 1.0f : -1.0f;
    expect_keeps_normal(r, hint, 1e-4f, "plane " + std::to_string(n));
  }
  EXPECT_GT(tested, 100);
}

TEST(Frame, PlanarRachisInAnyPlaneKeepsThePlaneNormal) {
  // Planes of any orientation: the CVs are coplanar up to their rounding.
  std::mt19937 rng(214);
  int tested = 0;
  for (int n = 0; n < 300; ++n) {
    const glm::vec3 normal = test::random_unit(rng);
    const glm::vec3 u = test::random_perpendicular(rng, normal);
    const glm::vec3 v = glm::cross(normal, u);
    Cubic3 r;
    for (auto& p : r) p = uniform(rng, -5.0f, 5.0f) * u + uniform(rng, -5.0f, 5.0f) * v;
    if (!far_from_cusp(r)) continue;
    ++tested;
    expect_keeps_normal(r, n % 2 ? normal : -normal, 1e-4f, "plane " + std::to_string(n));
  }
  EXPECT_GT(tested, 100);
}

TEST(Frame, StraightRachisKeepsUpConstant) {
  std::mt19937 rng(208);
  for (int n = 0; n < 300; ++n) {
    const glm::vec3 dir = test::random_unit(rng);
    const glm::vec3 o = test::random_point(rng, 100.0f);
    const float len = uniform(rng, 0.5f, 10.0f);
    const float u1 = uniform(rng, 0.1f, 0.45f), u2 = uniform(rng, 0.55f, 0.9f);
    const Cubic3 r{o, o + u1 * len * dir, o + u2 * len * dir, o + len * dir};
    const glm::vec3 hint = test::random_unit(rng);
    const glm::vec3 proj = hint - glm::dot(hint, dir) * dir;
    if (glm::length(proj) < 0.1f) continue;
    const glm::vec3 want = glm::normalize(proj);
    const glm::vec3 side = glm::cross(want, dir);
    for (int i = 0; i <= 100; ++i) {
      const Frame f = RachisFrames(r, hint).at(float(i) / 100.0f);
      ASSERT_LE(glm::length(f.up - want), 1e-4f) << n << " i " << i;
      ASSERT_LE(glm::length(f.side - side), 1e-4f) << n << " i " << i;
      ASSERT_LE(glm::length(f.tangent - dir), 1e-4f) << n << " i " << i;
    }
  }
}

/// The rotation-minimising frame by many small double-reflection steps in
/// double precision: the reference.
std::vector<glm::dvec3> reference_rmf(const Cubic3& c, const glm::vec3& hint, int steps) {
  auto eval = [&](double t) {
    const double s = 1.0 - t;
    return glm::dvec3(c[0]) * (s * s * s) + glm::dvec3(c[1]) * (3 * s * s * t) +
           glm::dvec3(c[2]) * (3 * s * t * t) + glm::dvec3(c[3]) * (t * t * t);
  };
  auto tangent = [&](double t) {
    const double s = 1.0 - t;
    const glm::dvec3 d = (glm::dvec3(c[1]) - glm::dvec3(c[0])) * (3 * s * s) +
                         (glm::dvec3(c[2]) - glm::dvec3(c[1])) * (6 * s * t) +
                         (glm::dvec3(c[3]) - glm::dvec3(c[2])) * (3 * t * t);
    return glm::normalize(d);
  };
  std::vector<glm::dvec3> up(std::size_t(steps) + 1);
  glm::dvec3 t0 = tangent(0.0), x0 = eval(0.0);
  glm::dvec3 r = glm::dvec3(hint) - glm::dot(glm::dvec3(hint), t0) * t0;
  r = glm::normalize(r);
  up[0] = r;
  for (int i = 1; i <= steps; ++i) {
    const double t = double(i) / double(steps);
    const glm::dvec3 x1 = eval(t), t1 = tangent(t);
    const glm::dvec3 v1 = x1 - x0;
    const double c1 = glm::dot(v1, v1);
    const glm::dvec3 rl = r - (2.0 / c1) * glm::dot(v1, r) * v1;
    const glm::dvec3 tl = t0 - (2.0 / c1) * glm::dot(v1, t0) * v1;
    const glm::dvec3 v2 = t1 - tl;
    const double c2 = glm::dot(v2, v2);
    r = c2 > 1e-300 ? rl - (2.0 / c2) * glm::dot(v2, rl) * v2 : rl;
    r = glm::normalize(r - glm::dot(r, t1) * t1);
    up[std::size_t(i)] = r;
    x0 = x1;
    t0 = t1;
  }
  return up;
}

TEST(Frame, RotationMinimisingAgainstFineReference) {
  std::mt19937 rng(209);
  const int steps = 4096;
  for (int n = 0; n < 100; ++n) {
    const Case c = random_case(rng);
    const RachisFrames frames(c.rachis, c.normal);
    const std::vector<glm::dvec3> ref = reference_rmf(c.rachis, c.normal, steps);
    for (int i = 0; i <= 256; ++i) {
      const float t = float(i) / 256.0f;
      const glm::dvec3 want = ref[std::size_t(i * (steps / 256))];
      // 16 samples and interpolation between them: good to a fraction of a
      // degree; a frame that is not rotation minimising is off by far more.
      EXPECT_LE(glm::length(glm::dvec3(frames.at(t).up) - want), 1e-2) << n << " t " << t;
    }
  }
}

TEST(Frame, SkinNormalParallelToTangentGivesValidFrames) {
  std::mt19937 rng(210);
  for (int n = 0; n < 200; ++n) {
    const Cubic3 r = test::random_rachis(rng);
    const glm::vec3 t0 = bezier_unit_tangent(r, 0.0f);
    for (const glm::vec3 hint : {t0, -t0, 3.0f * t0, glm::vec3(0.0f)}) {
      const RachisFrames frames(r, hint);
      for (int i = 0; i <= 32; ++i) {
        const float t = float(i) / 32.0f;
        expect_frame(frames.at(t), "rachis " + std::to_string(n) + " t " + std::to_string(t));
      }
      if (::testing::Test::HasFailure()) return;
    }
  }
}

TEST(Frame, DegenerateRachisEnds) {
  // Coincident CVs at the root and at the tip: the derivative vanishes there.
  const Cubic3 r{glm::vec3(0, 0, 0), glm::vec3(0, 0, 0), glm::vec3(1, 2, 0), glm::vec3(1, 2, 0)};
  const RachisFrames frames(r, glm::vec3(0, 0, 1));
  for (int i = 0; i <= 32; ++i) expect_frame(frames.at(float(i) / 32.0f), std::to_string(i));
  // The tangent at a vanishing derivative falls back to the next difference.
  EXPECT_LE(glm::length(bezier_unit_tangent(r, 0.0f) - glm::normalize(glm::vec3(1, 2, 0))), 1e-6f);
  EXPECT_LE(glm::length(bezier_unit_tangent(r, 1.0f) - glm::normalize(glm::vec3(1, 2, 0))), 1e-6f);
  EXPECT_LE(glm::length(frames.at(0.0f).up - glm::vec3(0, 0, 1)), 1e-6f);
}

TEST(Frame, UnitTangentFallbacks) {
  const glm::vec3 p(1, 2, 3);
  EXPECT_EQ(bezier_unit_tangent(Cubic3{p, p, p, p}, 0.5f), glm::vec3(0, 0, 1));
  // Only the end points differ from the inner ones.
  const Cubic3 c{glm::vec3(0, 0, 0), glm::vec3(0, 0, 0), glm::vec3(0, 0, 0), glm::vec3(0, 3, 0)};
  EXPECT_LE(glm::length(bezier_unit_tangent(c, 0.0f) - glm::vec3(0, 1, 0)), 1e-6f);
  std::mt19937 rng(211);
  for (int n = 0; n < 200; ++n) {
    const Cubic3 r = test::random_cubic(rng, 10.0f);
    const float t = test::uniform01(rng);
    const glm::vec3 d = bezier_derivative(r, t);
    if (glm::length(d) < 1e-3f) continue;
    EXPECT_LE(glm::length(bezier_unit_tangent(r, t) - glm::normalize(d)), 1e-6f);
  }
}

TEST(Frame, UnitTangentOfTinyCurves) {
  // Small curves have a tangent, down to well below the shortest rachis a
  // feather may have; the fallbacks are for a vanishing derivative.
  for (float len : {1e-3f, 1e-6f, 1e-7f, 1e-8f}) {
    const Cubic3 c{glm::vec3(0, 0, 0), glm::vec3(len, 0, 0), glm::vec3(2 * len, 0, 0),
                   glm::vec3(3 * len, 0, 0)};
    for (float t : {0.0f, 0.5f, 1.0f})
      EXPECT_LE(glm::length(bezier_unit_tangent(c, t) - glm::vec3(1, 0, 0)), 1e-6f)
          << "length " << 3 * len << " t " << t;
    const RachisFrames frames(c, glm::vec3(0, 1, 0));
    EXPECT_LE(glm::length(frames.at(0.5f).up - glm::vec3(0, 1, 0)), 1e-6f) << 3 * len;
  }
}

TEST(Frame, AnyPerpendicular) {
  std::mt19937 rng(212);
  const glm::vec3 axes[6] = {glm::vec3(1, 0, 0),  glm::vec3(0, 1, 0),  glm::vec3(0, 0, 1),
                             glm::vec3(-1, 0, 0), glm::vec3(0, -1, 0), glm::vec3(0, 0, -1)};
  for (int n = 0; n < 1000; ++n) {
    const glm::vec3 v = n < 6 ? axes[n] : test::random_unit(rng);
    const glm::vec3 p = any_perpendicular(v);
    EXPECT_NEAR(glm::length(p), 1.0f, 1e-6f) << n;
    EXPECT_NEAR(glm::dot(p, v), 0.0f, 1e-6f) << n;
  }
}

TEST(Frame, Deterministic) {
  std::mt19937 rng(213);
  for (int n = 0; n < 100; ++n) {
    const Case c = random_case(rng);
    const RachisFrames a(c.rachis, c.normal), b(c.rachis, c.normal);
    for (int i = 0; i <= RachisFrames::kSamples; ++i) ASSERT_EQ(a.sample_up(i), b.sample_up(i));
    for (int i = 0; i <= 100; ++i) {
      const float t = float(i) / 100.0f;
      const Frame fa = a.at(t), fb = b.at(t);
      ASSERT_EQ(fa.side, fb.side);
      ASSERT_EQ(fa.up, fb.up);
      ASSERT_EQ(fa.tangent, fb.tangent);
      // The two overloads agree.
      const Frame fc = a.at(t, bezier_unit_tangent(c.rachis, t));
      ASSERT_EQ(fa.up, fc.up);
    }
    EXPECT_EQ(a.rachis(), c.rachis);
  }
}

}  // namespace
}  // namespace feathers
