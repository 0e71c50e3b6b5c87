// Cubic Bezier evaluation, derivative, split, bounds and arc length against
// plain double-precision references.
#include "feathers/core/bezier.h"

#include "fixtures.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

namespace feathers {
namespace {

using test::uniform;

struct D3 {
  double x = 0, y = 0, z = 0;
  double operator[](int i) const { return i == 0 ? x : (i == 1 ? y : z); }
};

D3 to_d3(const glm::vec3& v) { return {double(v.x), double(v.y), double(v.z)}; }

/// Closed-form Bernstein evaluation in double precision.
D3 bernstein(const Cubic3& c, double t) {
  const double s = 1.0 - t;
  const double b[4] = {s * s * s, 3.0 * s * s * t, 3.0 * s * t * t, t * t * t};
  D3 r;
  for (int i = 0; i < 4; ++i) {
    r.x += b[i] * double(c[std::size_t(i)].x);
    r.y += b[i] * double(c[std::size_t(i)].y);
    r.z += b[i] * double(c[std::size_t(i)].z);
  }
  return r;
}

/// The derivative from the power basis P(t) = a t^3 + b t^2 + k t + d.
D3 power_derivative(const Cubic3& c, double t) {
  D3 r;
  double* out[3] = {&r.x, &r.y, &r.z};
  for (int axis = 0; axis < 3; ++axis) {
    const double p0 = c[0][axis], p1 = c[1][axis], p2 = c[2][axis], p3 = c[3][axis];
    const double a = -p0 + 3.0 * p1 - 3.0 * p2 + p3;
    const double b = 3.0 * p0 - 6.0 * p1 + 3.0 * p2;
    const double k = -3.0 * p0 + 3.0 * p1;
    *out[axis] = 3.0 * a * t * t + 2.0 * b * t + k;
  }
  return r;
}

double dist(const glm::vec3& a, const D3& b) {
  const double dx = double(a.x) - b.x, dy = double(a.y) - b.y, dz = double(a.z) - b.z;
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}

double dist(const D3& a, const D3& b) {
  const double dx = a.x - b.x, dy = a.y - b.y, dz = a.z - b.z;
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}

/// The magnitude that float rounding is relative to: the largest |coordinate|.
double scale_of(const Cubic3& c) {
  double m = 0.0;
  for (const auto& p : c)
    m = std::max({m, double(std::fabs(p.x)), double(std::fabs(p.y)), double(std::fabs(p.z))});
  return m;
}

/// A random curve of random size, sometimes far from the origin.
Cubic3 random_curve(std::mt19937& rng) {
  static const float kSizes[] = {1e-3f, 0.1f, 1.0f, 10.0f, 100.0f, 1e4f};
  const float r = kSizes[test::uniform_int(rng, 0, 5)];
  Cubic3 c = test::random_cubic(rng, r);
  if (test::coin(rng)) {
    const glm::vec3 offset = test::random_point(rng, 100.0f * r);
    for (auto& p : c) p += offset;
  }
  return c;
}

constexpr int kCurves = 2000;

TEST(BezierEval, MatchesClosedFormBernstein) {
  std::mt19937 rng(101);
  for (int n = 0; n < kCurves; ++n) {
    const Cubic3 c = random_curve(rng);
    const double tol = 4e-6 * scale_of(c);
    for (int k = 0; k < 16; ++k) {
      const float t = test::uniform01(rng);
      const D3 ref = bernstein(c, double(t));
      ASSERT_LE(dist(bezier_eval(c, t), ref), tol) << "curve " << n << " t " << t;
    }
  }
}

TEST(BezierEval, DeCasteljauMatchesClosedFormBernstein) {
  std::mt19937 rng(102);
  for (int n = 0; n < kCurves; ++n) {
    const Cubic3 c = random_curve(rng);
    const double tol = 4e-6 * scale_of(c);
    for (int k = 0; k < 16; ++k) {
      const float t = test::uniform01(rng);
      ASSERT_LE(dist(bezier_de_casteljau(c, t), bernstein(c, double(t))), tol)
          << "curve " << n << " t " << t;
    }
  }
}

TEST(BezierEval, EndPointsAreExact) {
  std::mt19937 rng(103);
  for (int n = 0; n < kCurves; ++n) {
    const Cubic3 c = random_curve(rng);
    EXPECT_EQ(bezier_eval(c, 0.0f), c[0]);
    EXPECT_EQ(bezier_eval(c, 1.0f), c[3]);
    EXPECT_EQ(bezier_de_casteljau(c, 0.0f), c[0]);
    EXPECT_EQ(bezier_de_casteljau(c, 1.0f), c[3]);
  }
}

TEST(BezierEval, ScalarCurves) {
  const Cubic<float> c{1.0f, 2.0f, -3.0f, 4.0f};
  // Power basis: a = -1 + 6 + 9 + 4 = 18, b = 3 - 12 - 9 = -18, k = 3, d = 1.
  for (float t : {0.0f, 0.125f, 0.25f, 0.5f, 0.75f, 1.0f}) {
    const double ref = 18.0 * t * t * t - 18.0 * t * t + 3.0 * t + 1.0;
    EXPECT_NEAR(bezier_eval(c, t), ref, 1e-5) << t;
    EXPECT_NEAR(bezier_de_casteljau(c, t), ref, 1e-5) << t;
    EXPECT_NEAR(bezier_derivative(c, t), 54.0 * t * t - 36.0 * t + 3.0, 1e-4) << t;
  }
}

TEST(BezierEval, KnownValues) {
  const Cubic3 c{glm::vec3(0, 0, 0), glm::vec3(0, 1, 0), glm::vec3(1, 1, 0), glm::vec3(1, 0, 0)};
  const glm::vec3 mid = bezier_eval(c, 0.5f);
  EXPECT_FLOAT_EQ(mid.x, 0.5f);
  EXPECT_FLOAT_EQ(mid.y, 0.75f);
  EXPECT_FLOAT_EQ(mid.z, 0.0f);
  const glm::vec3 d = bezier_derivative(c, 0.5f);
  EXPECT_FLOAT_EQ(d.x, 1.5f);
  EXPECT_NEAR(d.y, 0.0f, 1e-7);
  EXPECT_EQ(bezier_derivative(c, 0.0f), 3.0f * (c[1] - c[0]));
  EXPECT_EQ(bezier_derivative(c, 1.0f), 3.0f * (c[3] - c[2]));
}

TEST(BezierDerivative, MatchesClosedForm) {
  std::mt19937 rng(104);
  for (int n = 0; n < kCurves; ++n) {
    const Cubic3 c = random_curve(rng);
    const double tol = 3e-5 * scale_of(c);
    for (int k = 0; k < 16; ++k) {
      const float t = test::uniform01(rng);
      ASSERT_LE(dist(bezier_derivative(c, t), power_derivative(c, double(t))), tol)
          << "curve " << n << " t " << t;
    }
  }
}

TEST(BezierDerivative, MatchesCentralDifferences) {
  std::mt19937 rng(105);
  for (int n = 0; n < kCurves; ++n) {
    const Cubic3 c = random_curve(rng);
    const double scale = scale_of(c);
    for (int k = 0; k < 8; ++k) {
      const float t = uniform(rng, 0.01f, 0.99f);
      // In double on the reference curve: the difference error is h^2 |P'''| / 6.
      const double h = 1e-4;
      const D3 a = bernstein(c, double(t) - h), b = bernstein(c, double(t) + h);
      const D3 fd{(b.x - a.x) / (2 * h), (b.y - a.y) / (2 * h), (b.z - a.z) / (2 * h)};
      ASSERT_LE(dist(bezier_derivative(c, t), fd), 3e-5 * scale) << "curve " << n << " t " << t;
      // In float on the curve under test: rounding over the step dominates.
      const float hf = 1.0f / 512.0f;
      const glm::vec3 fdf = (bezier_eval(c, t + hf) - bezier_eval(c, t - hf)) * (0.5f / hf);
      ASSERT_LE(dist(bezier_derivative(c, t), to_d3(fdf)), 5e-3 * scale)
          << "curve " << n << " t " << t;
    }
  }
}

TEST(BezierSplit, HalvesRetraceTheCurve) {
  std::mt19937 rng(106);
  for (int n = 0; n < kCurves; ++n) {
    const Cubic3 c = random_curve(rng);
    const float t = test::uniform01(rng);
    Cubic3 left, right;
    bezier_split(c, t, left, right);
    EXPECT_EQ(left[0], c[0]);
    EXPECT_EQ(right[3], c[3]);
    EXPECT_EQ(left[3], right[0]);
    const double tol = 8e-6 * scale_of(c);
    for (int k = 0; k <= 16; ++k) {
      const double s = double(k) / 16.0;
      ASSERT_LE(dist(bernstein(left, s), bernstein(c, s * double(t))), tol)
          << "curve " << n << " t " << t << " s " << s;
      ASSERT_LE(dist(bernstein(right, s), bernstein(c, double(t) + s * (1.0 - double(t)))), tol)
          << "curve " << n << " t " << t << " s " << s;
    }
  }
}

TEST(BezierSplit, AtTheEnds) {
  std::mt19937 rng(107);
  const Cubic3 c = random_curve(rng);
  Cubic3 left, right;
  bezier_split(c, 0.0f, left, right);
  for (const auto& p : left) EXPECT_EQ(p, c[0]);
  EXPECT_EQ(right, c);
  bezier_split(c, 1.0f, left, right);
  EXPECT_EQ(left, c);
  for (const auto& p : right) EXPECT_EQ(p, c[3]);
}

/// Dense samples of the curve, in double.
std::vector<D3> samples_of(const Cubic3& c, int n) {
  std::vector<D3> out;
  out.reserve(std::size_t(n) + 1);
  for (int i = 0; i <= n; ++i) out.push_back(bernstein(c, double(i) / double(n)));
  return out;
}

bool contains(const Bounds& b, const D3& p, double tol) {
  for (int axis = 0; axis < 3; ++axis)
    if (p[axis] < double(b.lo[axis]) - tol || p[axis] > double(b.hi[axis]) + tol) return false;
  return true;
}

TEST(BezierBounds, HullContainsTheCurve) {
  std::mt19937 rng(108);
  for (int n = 0; n < 500; ++n) {
    const Cubic3 c = random_curve(rng);
    const Bounds hull = bezier_bounds_hull(c);
    ASSERT_FALSE(hull.empty());
    for (const auto& p : c) EXPECT_TRUE(hull.contains(p));
    const double tol = 1e-6 * scale_of(c);
    for (const D3& p : samples_of(c, 1024)) ASSERT_TRUE(contains(hull, p, tol)) << "curve " << n;
  }
}

void check_tight(const Cubic3& c, const std::string& what) {
  const Bounds tight = bezier_bounds_tight(c);
  const Bounds hull = bezier_bounds_hull(c);
  ASSERT_FALSE(tight.empty()) << what;
  const double tol = 2e-6 * scale_of(c) + 1e-30;
  const std::vector<D3> pts = samples_of(c, 4096);
  D3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  for (const D3& p : pts) {
    ASSERT_TRUE(contains(tight, p, tol)) << what;
    lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
    hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
  }
  for (int axis = 0; axis < 3; ++axis) {
    // Inside the hull.
    EXPECT_GE(tight.lo[axis], hull.lo[axis]) << what << " axis " << axis;
    EXPECT_LE(tight.hi[axis], hull.hi[axis]) << what << " axis " << axis;
    // Tight: some sample touches every face.
    EXPECT_LE(lo[axis] - double(tight.lo[axis]), tol) << what << " axis " << axis;
    EXPECT_LE(double(tight.hi[axis]) - hi[axis], tol) << what << " axis " << axis;
  }
}

TEST(BezierBounds, TightContainsTheCurveAndIsTight) {
  std::mt19937 rng(109);
  for (int n = 0; n < 500; ++n) check_tight(random_curve(rng), "curve " + std::to_string(n));
}

TEST(BezierBounds, TightOnDegreeElevatedQuadratics) {
  // A quadratic written as a cubic: the derivative's leading coefficient is
  // zero (up to rounding), the case that takes the linear branch.
  std::mt19937 rng(110);
  for (int n = 0; n < 500; ++n) {
    const glm::vec3 q0 = test::random_point(rng, 10.0f);
    const glm::vec3 q1 = test::random_point(rng, 10.0f);
    const glm::vec3 q2 = test::random_point(rng, 10.0f);
    const Cubic3 c{q0, q0 + (2.0f / 3.0f) * (q1 - q0), q2 + (2.0f / 3.0f) * (q1 - q2), q2};
    check_tight(c, "quadratic " + std::to_string(n));
  }
}

TEST(BezierBounds, TightAtEveryScale) {
  // Bounds are a property of the shape, not of the units: the same curve
  // scaled by a power of two (exact in float) has the scaled bound.
  std::mt19937 rng(116);
  for (int k : {-48, -40, -30, -20, 20, 40, 60}) {
    const float s = std::ldexp(1.0f, k);
    std::mt19937 curves(rng);
    int wrong = 0;
    for (int n = 0; n < 100; ++n) {
      const Cubic3 unit = test::random_cubic(curves, 1.0f);
      const Bounds ref = bezier_bounds_tight(unit);
      Cubic3 c = unit;
      for (auto& p : c) p *= s;
      const Bounds b = bezier_bounds_tight(c);
      for (int axis = 0; axis < 3; ++axis)
        if (std::fabs(double(b.lo[axis]) / double(s) - double(ref.lo[axis])) > 1e-5 ||
            std::fabs(double(b.hi[axis]) / double(s) - double(ref.hi[axis])) > 1e-5)
          ++wrong;
    }
    EXPECT_EQ(wrong, 0) << "scale 2^" << k << ": bounds of " << wrong << " axes of 100 curves differ";
  }
}

TEST(BezierBounds, TightContainsTinyCurves) {
  // y rises to 0.75 s at t = 0.5 and returns to 0.
  for (float s : {1.0f, 1e-6f, 1e-10f, 1e-13f, 1e-20f}) {
    const Cubic3 c{glm::vec3(0, 0, 0), glm::vec3(1, s, 0), glm::vec3(2, s, 0), glm::vec3(3, 0, 0)};
    const Bounds b = bezier_bounds_tight(c);
    EXPECT_FLOAT_EQ(b.hi.y, 0.75f * s) << "scale " << s;
    EXPECT_TRUE(b.contains(bezier_eval(c, 0.5f))) << "scale " << s;
  }
}

TEST(BezierBounds, TightKnownExtremum) {
  const Cubic3 c{glm::vec3(0, 0, 0), glm::vec3(1, 1, -1), glm::vec3(2, 1, -1), glm::vec3(3, 0, 0)};
  const Bounds b = bezier_bounds_tight(c);
  EXPECT_FLOAT_EQ(b.lo.x, 0.0f);
  EXPECT_FLOAT_EQ(b.hi.x, 3.0f);
  EXPECT_FLOAT_EQ(b.lo.y, 0.0f);
  EXPECT_FLOAT_EQ(b.hi.y, 0.75f);
  EXPECT_FLOAT_EQ(b.lo.z, -0.75f);
  EXPECT_FLOAT_EQ(b.hi.z, 0.0f);
}

TEST(BezierBounds, TightOnStraightAndMonotoneCurves) {
  // Monotone in every axis: the tight box is the box of the end points.
  const Cubic3 c{glm::vec3(0, 0, 0), glm::vec3(1, 2, 0.5f), glm::vec3(2, 3, 1), glm::vec3(3, 4, 5)};
  const Bounds b = bezier_bounds_tight(c);
  EXPECT_EQ(b.lo, c[0]);
  EXPECT_EQ(b.hi, c[3]);
  const Cubic3 line{glm::vec3(-1, 2, 3), glm::vec3(0, 2, 3), glm::vec3(1, 2, 3), glm::vec3(2, 2, 3)};
  const Bounds lb = bezier_bounds_tight(line);
  EXPECT_EQ(lb.lo, glm::vec3(-1, 2, 3));
  EXPECT_EQ(lb.hi, glm::vec3(2, 2, 3));
}

TEST(BezierBounds, BoundsHelpers) {
  Bounds b;
  EXPECT_TRUE(b.empty());
  EXPECT_EQ(b.extent(), glm::vec3(0.0f));
  EXPECT_FALSE(b.contains(glm::vec3(0.0f)));
  b.add(glm::vec3(1, 2, 3));
  EXPECT_FALSE(b.empty());
  EXPECT_TRUE(b.contains(glm::vec3(1, 2, 3)));
  EXPECT_EQ(b.extent(), glm::vec3(0.0f));
  b.add(glm::vec3(-1, 4, 3));
  EXPECT_EQ(b.lo, glm::vec3(-1, 2, 3));
  EXPECT_EQ(b.hi, glm::vec3(1, 4, 3));
  b.pad(0.5f);
  EXPECT_EQ(b.lo, glm::vec3(-1.5f, 1.5f, 2.5f));
  EXPECT_EQ(b.hi, glm::vec3(1.5f, 4.5f, 3.5f));
  Bounds other;
  other.add(glm::vec3(10, 0, 0));
  b.add(other);
  EXPECT_EQ(b.hi.x, 10.0f);
  EXPECT_EQ(b.lo.y, 0.0f);
}

/// Length of the polyline through n + 1 uniform samples, in double.
double polyline_length(const Cubic3& c, double t0, double t1, int n) {
  double len = 0.0;
  D3 prev = bernstein(c, t0);
  for (int i = 1; i <= n; ++i) {
    const D3 p = bernstein(c, t0 + (t1 - t0) * double(i) / double(n));
    len += dist(prev, p);
    prev = p;
  }
  return len;
}

TEST(BezierArcLength, MatchesFinePolylineOnRachisLikeCurves) {
  std::mt19937 rng(111);
  for (int n = 0; n < 300; ++n) {
    const Cubic3 c = test::random_rachis(rng);
    const double ref = polyline_length(c, 0.0, 1.0, 20000);
    EXPECT_NEAR(bezier_arc_length(c), ref, 2e-5 * ref) << "curve " << n;
    const float t0 = uniform(rng, 0.0f, 0.5f), t1 = uniform(rng, 0.5f, 1.0f);
    const double sub = polyline_length(c, double(t0), double(t1), 20000);
    EXPECT_NEAR(bezier_arc_length(c, t0, t1), sub, 2e-5 * ref) << "curve " << n;
  }
}

TEST(BezierArcLength, MatchesFinePolylineOnRandomCurves) {
  // Arbitrary cubics may loop or come close to a cusp, where the speed is
  // far from a low-degree polynomial and 8-point quadrature is only good to
  // a few per cent: a loose tolerance that still catches a wrong formula.
  std::mt19937 rng(112);
  for (int n = 0; n < 300; ++n) {
    const Cubic3 c = random_curve(rng);
    const double ref = polyline_length(c, 0.0, 1.0, 20000);
    EXPECT_NEAR(bezier_arc_length(c), ref, 3e-2 * ref + 1e-6 * scale_of(c)) << "curve " << n;
  }
}

TEST(BezierArcLength, IsAdditive) {
  std::mt19937 rng(113);
  for (int n = 0; n < 300; ++n) {
    const Cubic3 c = test::random_rachis(rng);
    const float t = test::uniform01(rng);
    const float whole = bezier_arc_length(c);
    EXPECT_NEAR(bezier_arc_length(c, 0.0f, t) + bezier_arc_length(c, t, 1.0f), whole,
                5e-5 * whole);
    EXPECT_EQ(bezier_arc_length(c, t, t), 0.0f);
  }
}

TEST(BezierArcLength, StraightLines) {
  std::mt19937 rng(114);
  for (int n = 0; n < 200; ++n) {
    const glm::vec3 a = test::random_point(rng, 100.0f);
    const glm::vec3 dir = test::random_unit(rng);
    const float len = uniform(rng, 0.01f, 50.0f);
    // Collinear, monotone but unevenly spaced CVs: the speed is a positive
    // quadratic, which the quadrature integrates exactly.
    const float u1 = uniform(rng, 0.05f, 0.45f), u2 = uniform(rng, 0.55f, 0.95f);
    const Cubic3 c{a, a + u1 * len * dir, a + u2 * len * dir, a + len * dir};
    const double chord = glm::length(c[3] - c[0]);
    EXPECT_NEAR(bezier_arc_length(c), chord, 2e-6 * chord + 1e-6) << "line " << n;
    // Evenly spaced: a uniform parametrisation, eval is linear.
    const Cubic3 e{a, a + (len / 3.0f) * dir, a + (2.0f * len / 3.0f) * dir, a + len * dir};
    for (int k = 0; k <= 8; ++k) {
      const float t = float(k) / 8.0f;
      EXPECT_LE(glm::length(bezier_eval(e, t) - (a + (t * len) * dir)), 2e-5f * (100.0f + len));
    }
  }
}

TEST(BezierDegenerate, AllControlPointsEqual) {
  std::mt19937 rng(115);
  for (int n = 0; n < 100; ++n) {
    const glm::vec3 p = test::random_point(rng, 100.0f);
    const Cubic3 c{p, p, p, p};
    const float tol = 2e-7f * std::max({std::fabs(p.x), std::fabs(p.y), std::fabs(p.z)});
    for (int k = 0; k <= 16; ++k) {
      const float t = float(k) / 16.0f;
      EXPECT_LE(glm::length(bezier_eval(c, t) - p), tol);
      EXPECT_LE(glm::length(bezier_de_casteljau(c, t) - p), tol);
      EXPECT_EQ(bezier_derivative(c, t), glm::vec3(0.0f));
    }
    const Bounds hull = bezier_bounds_hull(c), tight = bezier_bounds_tight(c);
    EXPECT_EQ(hull.lo, p);
    EXPECT_EQ(hull.hi, p);
    EXPECT_EQ(tight.lo, p);
    EXPECT_EQ(tight.hi, p);
    EXPECT_EQ(bezier_arc_length(c), 0.0f);
    Cubic3 left, right;
    bezier_split(c, 0.3f, left, right);
    for (const auto& q : left) EXPECT_LE(glm::length(q - p), tol);
    for (const auto& q : right) EXPECT_LE(glm::length(q - p), tol);
  }
}

TEST(BezierDegenerate, CoincidentEndControlPoints) {
  // Derivative vanishes at the root: eval and bounds are unaffected.
  const Cubic3 c{glm::vec3(0, 0, 0), glm::vec3(0, 0, 0), glm::vec3(1, 1, 0), glm::vec3(2, 0, 0)};
  EXPECT_EQ(bezier_derivative(c, 0.0f), glm::vec3(0.0f));
  check_tight(c, "coincident");
  const double ref = polyline_length(c, 0.0, 1.0, 20000);
  EXPECT_NEAR(bezier_arc_length(c), ref, 1e-3 * ref);
}

}  // namespace
}  // namespace feathers
