// The render-time expansion: bounds contain everything at every detail, the
// level of detail is continuous, barbs are attached and reproduce the
// control barbs, and the output layout is the documented one.
#include "feathers/core/expand.h"

#include "feathers/ri/ri.h"
#include "fixtures.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <thread>
#include <vector>

namespace feathers {
namespace {

using test::uniform;

Expansion run(const FeatherSet& set, float detail) {
  Expansion e;
  expand(set, set_bound(set), detail, e);
  return e;
}

glm::vec3 cv_at(const CurveBatch& b, int sample, int curve, int j) {
  const float* p = b.P[std::size_t(sample)].data() + std::size_t(curve) * 12 + std::size_t(j) * 3;
  return {p[0], p[1], p[2]};
}

glm::vec3 n_at(const CurveBatch& b, int sample, int curve, int j) {
  const float* p = b.N[std::size_t(sample)].data() + std::size_t(curve) * 6 + std::size_t(j) * 3;
  return {p[0], p[1], p[2]};
}

float half_width(const CurveBatch& b, int curve) {
  return 0.5f * std::max(b.width[std::size_t(curve) * 2], b.width[std::size_t(curve) * 2 + 1]);
}

/// Whether the ball of radius r around p (as a box) is inside b, in double.
bool inside(const Bounds& b, const glm::vec3& p, float r) {
  for (int a = 0; a < 3; ++a) {
    if (double(p[a]) - double(r) < double(b.lo[a])) return false;
    if (double(p[a]) + double(r) > double(b.hi[a])) return false;
  }
  return true;
}

/// Every CV of every curve of the batch, grown by its half-width, in b.
::testing::AssertionResult batch_inside(const CurveBatch& batch, const Bounds& b) {
  for (std::size_t s = 0; s < batch.P.size(); ++s)
    for (int c = 0; c < batch.curves; ++c)
      for (int j = 0; j < 4; ++j) {
        const glm::vec3 p = cv_at(batch, int(s), c, j);
        if (!inside(b, p, half_width(batch, c)))
          return ::testing::AssertionFailure()
                 << "curve " << c << " CV " << j << " sample " << s << " at (" << p.x << ", "
                 << p.y << ", " << p.z << ") half-width " << half_width(batch, c)
                 << " outside [(" << b.lo.x << ", " << b.lo.y << ", " << b.lo.z << "), ("
                 << b.hi.x << ", " << b.hi.y << ", " << b.hi.z << ")]";
      }
  return ::testing::AssertionSuccess();
}

/// The one-feather set of feather fi of s.
FeatherSet single(const FeatherSet& s, std::size_t fi) {
  FeatherSet one = s;
  one.feathers = {s.feathers[fi]};
  return one;
}

/// Whether curve a of x and curve b of y have bit-identical CVs at every
/// sample (and normals, when both have them).
bool same_curve(const CurveBatch& x, int a, const CurveBatch& y, int b) {
  for (std::size_t s = 0; s < x.P.size(); ++s) {
    if (std::memcmp(x.P[s].data() + std::size_t(a) * 12, y.P[s].data() + std::size_t(b) * 12,
                    12 * sizeof(float)) != 0)
      return false;
    if (!x.N.empty() && !y.N.empty() &&
        std::memcmp(x.N[s].data() + std::size_t(a) * 6, y.N[s].data() + std::size_t(b) * 6,
                    6 * sizeof(float)) != 0)
      return false;
  }
  return true;
}

/// Which barbs of a side a one-feather expansion emitted.
struct SideLod {
  int first = 0;  ///< its first curve in the batch
  int count = 0;
  int step = 1;   ///< emitted barb j is full barb j * step
};

/// Splits a one-feather expansion into its sides by matching its barbs
/// against the full expansion (detail infinity) of the same feather: the
/// emitted barbs of a side must be barbs 0, step, 2 step, ... of the full
/// count, bit for bit. False when no split explains the output.
/// Barbs a LOD step emits of n: the multiples of step and the tip barb n - 1.
int at_step(int n, int step) { return n > 0 ? 1 + (n - 1 + step - 1) / step : 0; }
/// The index of the j-th of them.
int index_at(int j, int step, int n) { return std::min(j * step, n - 1); }

bool split_sides(const Expansion& at, const Expansion& full, const int n[2], SideLod out[2]) {
  const int total = at.barbs.curves;
  auto matches = [&](int first, int count, int step, int full_first, int side_full) {
    for (int j = 0; j < count; ++j)
      if (!same_curve(at.barbs, first + j, full.barbs,
                      full_first + index_at(j, step, side_full)))
        return false;
    return true;
  };
  for (int sl = 1; sl <= (1 << 16); sl *= 2) {
    const int cl = at_step(n[0], sl);
    const int cr = total - cl;
    for (int sr = 1; sr <= (1 << 16); sr *= 2) {
      if (at_step(n[1], sr) != cr) continue;
      if (matches(0, cl, sl, 0, n[0]) && matches(cl, cr, sr, n[0], n[1])) {
        out[0] = {0, cl, sl};
        out[1] = {cl, cr, sr};
        return true;
      }
      break;
    }
    if (n[0] <= 1) break;
  }
  return false;
}

const float kDetails[] = {0.0f,   -1.0f,   std::numeric_limits<float>::quiet_NaN(),
                          1.0f,   10.0f,   100.0f,
                          1e3f,   1e4f,    1e6f,
                          RI_INFINITY};

TEST(ExpandBounds, EveryCurveInsideSetAndFeatherBoundsAtEveryDetail) {
  std::mt19937 rng(401);
  for (int n = 0; n < 200; ++n) {
    const FeatherSet set = test::random_set(rng, 1 + n % 4, 1 + (n / 4) % 3);
    ASSERT_EQ(validate(set), "");
    const Bounds bound = set_bound(set);
    std::vector<float> details(std::begin(kDetails), std::end(kDetails));
    details.push_back(std::exp2(uniform(rng, -10.0f, 40.0f)));
    details.push_back(std::exp2(uniform(rng, -10.0f, 40.0f)));
    for (float d : details) {
      Expansion e;
      expand(set, bound, d, e);
      ASSERT_TRUE(batch_inside(e.rachis, bound)) << "set " << n << " detail " << d;
      ASSERT_TRUE(batch_inside(e.barbs, bound)) << "set " << n << " detail " << d;
      // Detail measured against the control points' box, as feather_detail does.
      Expansion measured;
      expand(set, control_bound(set), d, measured);
      ASSERT_TRUE(batch_inside(measured.rachis, bound)) << "set " << n << " detail " << d;
      ASSERT_TRUE(batch_inside(measured.barbs, bound)) << "set " << n << " detail " << d;
      // Feather by feather: the one-feather sets, measured against the same
      // bound, make up the whole expansion.
      int first = 0;
      for (std::size_t fi = 0; fi < set.feathers.size(); ++fi) {
        Expansion one;
        expand(single(set, fi), bound, d, one);
        const Bounds fb = feather_bound(set.feathers[fi]);
        ASSERT_TRUE(batch_inside(one.rachis, fb)) << "set " << n << " feather " << fi;
        ASSERT_TRUE(batch_inside(one.barbs, fb)) << "set " << n << " feather " << fi;
        ASSERT_TRUE(same_curve(one.rachis, 0, e.rachis, int(fi)));
        for (int c = 0; c < one.barbs.curves; ++c) {
          ASSERT_TRUE(same_curve(one.barbs, c, e.barbs, first + c))
              << "set " << n << " feather " << fi << " barb " << c;
          ASSERT_EQ(one.barbs.width[std::size_t(c) * 2], e.barbs.width[std::size_t(first + c) * 2]);
        }
        first += one.barbs.curves;
      }
      ASSERT_EQ(first, e.barbs.curves);
    }
  }
}

TEST(ExpandBounds, FeatherBoundsInsideSetBound) {
  std::mt19937 rng(402);
  for (int n = 0; n < 100; ++n) {
    const FeatherSet set = test::random_set(rng, 1 + n % 4, 1 + n % 3);
    const Bounds sb = set_bound(set);
    ASSERT_FALSE(sb.empty());
    for (const Feather& f : set.feathers) {
      const Bounds fb = feather_bound(f);
      ASSERT_FALSE(fb.empty());
      EXPECT_TRUE(sb.contains(fb.lo) && sb.contains(fb.hi));
      // Grown at least by the rachis half-width around the rachis CVs.
      const float half = 0.5f * std::max(f.rachis_width_root, f.rachis_width_tip);
      for (const FeatherPose& p : f.poses)
        for (const auto& cv : p.rachis) EXPECT_TRUE(inside(fb, cv, half));
    }
  }
}

TEST(ExpandBounds, ControlBound) {
  std::mt19937 rng(432);
  for (int n = 0; n < 100; ++n) {
    const FeatherSet set = test::random_set(rng, 1 + n % 4, 1 + n % 3);
    const Bounds cb = control_bound(set);
    ASSERT_FALSE(cb.empty());
    glm::vec3 lo(std::numeric_limits<float>::infinity()), hi(-std::numeric_limits<float>::infinity());
    for (const Feather& f : set.feathers)
      for (const FeatherPose& p : f.poses) {
        for (const auto& cv : p.rachis) {
          lo = glm::min(lo, cv);
          hi = glm::max(hi, cv);
        }
        for (int s = 0; s < 2; ++s)
          for (int k = 0; k < f.params[std::size_t(s)].count; ++k)
            for (const auto& cv : p.barbs[std::size_t(s)][std::size_t(k)]) {
              lo = glm::min(lo, cv);
              hi = glm::max(hi, cv);
            }
      }
    // Exactly the box of the control points.
    EXPECT_EQ(cb.lo, lo);
    EXPECT_EQ(cb.hi, hi);
    // At infinite detail the box measured against does not matter.
    Expansion a, b;
    expand(set, cb, RI_INFINITY, a);
    expand(set, set_bound(set), RI_INFINITY, b);
    EXPECT_EQ(a.barbs.P, b.barbs.P);
    EXPECT_EQ(a.barbs.width, b.barbs.width);
  }
}

TEST(ExpandBounds, WideBarbsAtLowDetailStayInside) {
  // Thick barbs whose widths grow most at low detail (up to kMaxWidthScale).
  std::mt19937 rng(403);
  for (int n = 0; n < 100; ++n) {
    FeatherSet set = test::random_set(rng, 1 + n % 2, 1 + n % 2);
    for (Feather& f : set.feathers) {
      f.barb_width_root *= 20.0f;
      f.barb_width_tip = f.barb_width_root * 2.0f;
      f.rachis_width_tip = f.rachis_width_root * 3.0f;
    }
    const Bounds bound = set_bound(set);
    for (float d : {0.0f, 1e-3f, 0.5f, 50.0f, RI_INFINITY}) {
      Expansion e;
      expand(set, bound, d, e);
      ASSERT_TRUE(batch_inside(e.barbs, bound)) << n << " detail " << d;
      ASSERT_TRUE(batch_inside(e.rachis, bound)) << n << " detail " << d;
    }
  }
}

TEST(ExpandLod, FullCountAtInfiniteDetail) {
  std::mt19937 rng(404);
  for (int n = 0; n < 100; ++n) {
    const FeatherSet set = test::random_set(rng, 1 + n % 4, 1 + n % 3);
    int want = 0;
    for (const Feather& f : set.feathers) want += full_barb_count(f, kLeft) + full_barb_count(f, kRight);
    for (float d : {RI_INFINITY, Lod::kInfinity, std::numeric_limits<float>::infinity(),
                    std::numeric_limits<float>::quiet_NaN()}) {
      EXPECT_EQ(run(set, d).barbs.curves, want) << "set " << n << " detail " << d;
    }
  }
}

TEST(ExpandLod, SidesAreSubsequencesOfTheFullCountAndMonotoneInDetail) {
  std::mt19937 rng(405);
  for (int n = 0; n < 60; ++n) {
    const FeatherSet set = test::random_set(rng, 1 + n % 3, 1 + n % 3);
    const Bounds bound = set_bound(set);
    for (std::size_t fi = 0; fi < set.feathers.size(); ++fi) {
      const FeatherSet one = single(set, fi);
      const Feather& f = set.feathers[fi];
      const int full[2] = {full_barb_count(f, kLeft), full_barb_count(f, kRight)};
      Expansion all;
      expand(one, bound, RI_INFINITY, all);
      ASSERT_EQ(all.barbs.curves, full[0] + full[1]);
      int prev[2] = {0, 0};
      std::vector<float> details = {-1.0f, 0.0f};
      for (float d = 1e-4f; d < 1e13f; d *= 2.5f) details.push_back(d);
      details.push_back(RI_INFINITY);
      for (float d : details) {
        Expansion e;
        expand(one, bound, d, e);
        SideLod sides[2];
        ASSERT_TRUE(split_sides(e, all, full, sides))
            << "set " << n << " feather " << fi << " detail " << d
            << ": the barbs are not every step-th barb of the full count";
        for (int s = 0; s < 2; ++s) {
          ASSERT_GE(sides[s].count, std::min(full[s], Lod::kMinBarbs))
              << "set " << n << " side " << s << " detail " << d;
          ASSERT_LE(sides[s].count, full[s]);
          ASSERT_GE(sides[s].count, prev[s])
              << "set " << n << " side " << s << " detail " << d << ": fewer barbs at more detail";
          prev[s] = sides[s].count;
        }
      }
      EXPECT_EQ(prev[0], full[0]);
      EXPECT_EQ(prev[1], full[1]);
    }
  }
}

/// Sum of the barb widths (root + tip) of curves [first, first + count).
double width_sum(const CurveBatch& b, int first, int count) {
  double sum = 0.0;
  for (int c = first; c < first + count; ++c)
    sum += double(b.width[std::size_t(c) * 2]) + double(b.width[std::size_t(c) * 2 + 1]);
  return sum;
}

TEST(ExpandLod, ContinuousInDetail) {
  std::mt19937 rng(406);
  for (int n = 0; n < 100; ++n) {
    const FeatherSet set = test::random_set(rng, 1 + n % 2, 1 + n % 2);
    const Bounds bound = set_bound(set);
    for (std::size_t fi = 0; fi < set.feathers.size(); ++fi) {
      const FeatherSet one = single(set, fi);
      const Feather& f = set.feathers[fi];
      const int full[2] = {full_barb_count(f, kLeft), full_barb_count(f, kRight)};
      Expansion all;
      expand(one, bound, RI_INFINITY, all);
      for (int k = 0; k < 40; ++k) {
        const float d0 = std::exp2(uniform(rng, -12.0f, 36.0f));
        const float d1 = d0 * (1.0f + 1e-4f);
        Expansion a, b;
        expand(one, bound, d0, a);
        expand(one, bound, d1, b);
        SideLod sa[2], sb[2];
        ASSERT_TRUE(split_sides(a, all, full, sa)) << "set " << n << " detail " << d0;
        ASSERT_TRUE(split_sides(b, all, full, sb)) << "set " << n << " detail " << d1;
        for (int s = 0; s < 2; ++s) {
          const double wa = width_sum(a.barbs, sa[s].first, sa[s].count);
          const double wb = width_sum(b.barbs, sb[s].first, sb[s].count);
          ASSERT_NEAR(wa, wb, 5e-4 * std::max(wa, wb))
              << "set " << n << " side " << s << " details " << d0 << " " << d1 << " counts "
              << sa[s].count << " " << sb[s].count;
          // A barb emitted at both details is the same barb.
          const int step = std::max(sa[s].step, sb[s].step);
          for (int i = 0; i < full[s]; i += step)
            ASSERT_TRUE(same_curve(a.barbs, sa[s].first + i / sa[s].step, b.barbs,
                                   sb[s].first + i / sb[s].step))
                << "set " << n << " side " << s << " barb " << i;
        }
      }
    }
  }
}

TEST(ExpandLod, WidthSumIsPreservedUntilTheScaleClamps) {
  // Sum of widths per side is N (w_root + w_tip) while N / n <= kMaxWidthScale.
  std::mt19937 rng(407);
  for (int n = 0; n < 100; ++n) {
    const FeatherSet set = test::random_set(rng, 1, 1);
    const Feather& f = set.feathers[0];
    const int full[2] = {full_barb_count(f, kLeft), full_barb_count(f, kRight)};
    const Expansion all = run(set, RI_INFINITY);
    for (float d : {1.0f, 30.0f, 1e3f, 1e5f}) {
      const Expansion e = run(set, d);
      SideLod sides[2];
      ASSERT_TRUE(split_sides(e, all, full, sides));
      for (int s = 0; s < 2; ++s) {
        // Below this count the scale cannot reach its clamp.
        if (full[s] > Lod::kMinBarbs * int(Lod::kMaxWidthScale)) continue;
        const double want = double(full[s]) * (double(f.barb_width_root) + double(f.barb_width_tip));
        EXPECT_NEAR(width_sum(e.barbs, sides[s].first, sides[s].count), want, 1e-5 * want)
            << "set " << n << " side " << s << " detail " << d;
      }
    }
  }
}

TEST(ExpandShape, BarbRootsAreOnTheRachis) {
  std::mt19937 rng(408);
  for (int n = 0; n < 100; ++n) {
    const FeatherSet set = test::random_set(rng, 1, 1 + n % 3);
    const Feather& f = set.feathers[0];
    const Expansion e = run(set, RI_INFINITY);
    int c = 0;
    for (int s = 0; s < 2; ++s) {
      const ControlParams& p = f.params[std::size_t(s)];
      const int full = full_barb_count(f, s);
      const double t0 = p.t[0], t1 = p.t[std::size_t(p.count - 1)];
      for (int i = 0; i < full; ++i, ++c) {
        // Barb i sits at t_i = t_first + (t_last - t_first) i / (N - 1); its
        // root is the rachis point there, exactly, for a float t within a
        // few ulps of t_i.
        const float ti = float(t0 + (t1 - t0) * double(i) / double(full - 1));
        for (int si = 0; si < set.samples(); ++si) {
          const Cubic3& rachis = f.poses[std::size_t(si)].rachis;
          const glm::vec3 root = cv_at(e.barbs, si, c, 0);
          bool found = false;
          float t = ti;
          for (int k = 0; k < 8 && !found; ++k) t = std::nextafter(t, -1.0f);
          for (int k = 0; k < 17 && !found; ++k, t = std::nextafter(t, 2.0f))
            found = bezier_eval(rachis, t) == root;
          ASSERT_TRUE(found) << "set " << n << " side " << s << " barb " << i << " of " << full
                             << " sample " << si;
        }
      }
    }
    // The first and last barbs of a side sit exactly at the first and last
    // control barb parameters.
    for (int si = 0; si < set.samples(); ++si) {
      const Cubic3& rachis = f.poses[std::size_t(si)].rachis;
      const int nl = full_barb_count(f, kLeft);
      const ControlParams& l = f.params[kLeft];
      const ControlParams& r = f.params[kRight];
      EXPECT_EQ(cv_at(e.barbs, si, 0, 0), bezier_eval(rachis, l.t[0]));
      EXPECT_EQ(cv_at(e.barbs, si, nl - 1, 0), bezier_eval(rachis, l.t[std::size_t(l.count - 1)]));
      EXPECT_EQ(cv_at(e.barbs, si, nl, 0), bezier_eval(rachis, r.t[0]));
      EXPECT_EQ(cv_at(e.barbs, si, e.barbs.curves - 1, 0),
                bezier_eval(rachis, r.t[std::size_t(r.count - 1)]));
    }
  }
}

/// Max distance between the CVs of barb c of e (sample si) and the control
/// barb cb translated so that its root is at `root`.
float distance_to_control(const Expansion& e, int si, int c, const Cubic3& cb,
                          const glm::vec3& root) {
  float worst = 0.0f;
  for (int j = 0; j < 4; ++j)
    worst = std::max(worst, glm::length(cv_at(e.barbs, si, c, j) - (cb[std::size_t(j)] - cb[0] + root)));
  return worst;
}

float barb_length(const Cubic3& cb) {
  return glm::length(cb[1] - cb[0]) + glm::length(cb[2] - cb[1]) + glm::length(cb[3] - cb[2]);
}

TEST(ExpandShape, EndBarbsReproduceTheControlBarbs) {
  std::mt19937 rng(409);
  for (int n = 0; n < 200; ++n) {
    FeatherSet set = test::random_set(rng, 1, 1 + n % 3);
    Feather& f = set.feathers[0];
    // Control barbs need not start on the rachis: they are translated there.
    if (n % 2)
      for (FeatherPose& p : f.poses)
        for (auto& side : p.barbs)
          for (auto& cb : side) {
            const glm::vec3 off = test::random_point(rng, 0.5f);
            for (auto& cv : cb) cv += off;
          }
    const Expansion e = run(set, RI_INFINITY);
    const int nl = full_barb_count(f, kLeft);
    for (int si = 0; si < set.samples(); ++si) {
      const FeatherPose& p = f.poses[std::size_t(si)];
      // Rounding of the CVs' coordinates: a few ulps of the largest.
      const float scale = 5e-7f * (glm::length(p.rachis[0]) + glm::length(p.rachis[3]) + 1.0f);
      for (int s = 0; s < 2; ++s) {
        const ControlParams& cp = f.params[std::size_t(s)];
        const int last = cp.count - 1;
        const int first_curve = s == kLeft ? 0 : nl;
        const int last_curve = s == kLeft ? nl - 1 : e.barbs.curves - 1;
        const Cubic3& cb0 = p.barbs[std::size_t(s)][0];
        const Cubic3& cbl = p.barbs[std::size_t(s)][std::size_t(last)];
        EXPECT_LE(distance_to_control(e, si, first_curve, cb0, bezier_eval(p.rachis, cp.t[0])),
                  1e-5f * barb_length(cb0) + scale)
            << "set " << n << " side " << s << " sample " << si;
        EXPECT_LE(distance_to_control(e, si, last_curve, cbl,
                                      bezier_eval(p.rachis, cp.t[std::size_t(last)])),
                  1e-5f * barb_length(cbl) + scale)
            << "set " << n << " side " << s << " sample " << si;
      }
    }
  }
}

/// A feather on a bent rachis whose control barb parameters fall exactly on
/// barbs: N = 65 over [0, 1] puts barb 16 k at t = k / 4.
FeatherSet grid_feather(std::mt19937& rng) {
  FeatherSet set;
  set.ribbons = true;
  Feather f = test::random_feather(rng, 7, 1);
  VaneShape left = test::random_vane_shape(rng, 5), right = test::random_vane_shape(rng, 3);
  left.t = {0.0f, 0.25f, 0.5f, 0.75f, 1.0f};
  right.t = {0.0f, 0.5f, 1.0f};
  f.params[kLeft] = vane_params(left);
  f.params[kRight] = vane_params(right);
  test::build_sides(left, right, f.poses[0]);
  const float len = bezier_arc_length(f.poses[0].rachis);
  f.barb_density = 65.0f / len;
  set.feathers = {f};
  return set;
}

TEST(ExpandShape, BarbsAtControlParametersReproduceTheControlBarbs) {
  std::mt19937 rng(410);
  int tested = 0;
  for (int n = 0; n < 200; ++n) {
    FeatherSet set = grid_feather(rng);
    Feather& f = set.feathers[0];
    if (full_barb_count(f, kLeft) != 65 || full_barb_count(f, kRight) != 65) continue;
    ++tested;
    ASSERT_EQ(validate(set), "");
    const Expansion e = run(set, RI_INFINITY);
    const FeatherPose& p = f.poses[0];
    for (int s = 0; s < 2; ++s) {
      const ControlParams& cp = f.params[std::size_t(s)];
      for (int k = 0; k < cp.count; ++k) {
        const int i = 64 * k / (cp.count - 1);
        const Cubic3& cb = p.barbs[std::size_t(s)][std::size_t(k)];
        const int c = (s == kLeft ? 0 : 65) + i;
        EXPECT_LE(distance_to_control(e, 0, c, cb, bezier_eval(p.rachis, cp.t[std::size_t(k)])),
                  1e-5f * barb_length(cb) +
                      5e-7f * (glm::length(p.rachis[0]) + glm::length(p.rachis[3]) + 1.0f))
            << "feather " << n << " side " << s << " control barb " << k;
      }
    }
  }
  EXPECT_GT(tested, 150);
}

TEST(ExpandShape, TwistKeepsBarbLengths) {
  // Straight rachis along z; the left control barbs point along -side at the
  // root and along up at the tip, with the same lengths: every barb between
  // has those lengths (direction and length are interpolated separately).
  FeatherSet set;
  Feather f;
  f.id = 1;
  f.barb_density = 10.0f;
  f.barb_width_root = 0.01f;
  f.barb_width_tip = 0.005f;
  f.rachis_width_root = 0.02f;
  f.rachis_width_tip = 0.01f;
  f.params[kLeft].count = 2;
  f.params[kLeft].t = {0.0f, 1.0f};
  f.params[kRight].count = 2;
  f.params[kRight].t = {0.0f, 1.0f};
  FeatherPose p;
  p.rachis = {glm::vec3(0, 0, 0), glm::vec3(0, 0, 1), glm::vec3(0, 0, 2), glm::vec3(0, 0, 3)};
  p.skin_normal = glm::vec3(0, 1, 0);
  const RachisFrames frames(p.rachis, p.skin_normal);
  const Frame f0 = frames.at(0.0f), f1 = frames.at(1.0f);
  for (int j = 0; j < 4; ++j) {
    p.barbs[kLeft][0][std::size_t(j)] = p.rachis[0] - float(j) * f0.side;
    p.barbs[kLeft][1][std::size_t(j)] = p.rachis[3] + float(j) * f1.up;
    p.barbs[kRight][0][std::size_t(j)] = p.rachis[0] + float(j) * f0.side;
    p.barbs[kRight][1][std::size_t(j)] = p.rachis[3] + float(j) * 2.0f * f1.side;
  }
  f.poses = {p};
  set.feathers = {f};
  ASSERT_EQ(validate(set), "");
  const Expansion e = run(set, RI_INFINITY);
  const int n = full_barb_count(f, kLeft);
  ASSERT_EQ(n, 30);
  for (int i = 0; i < n; ++i) {
    const float u = float(i) / float(n - 1);
    for (int j = 1; j < 4; ++j) {
      EXPECT_NEAR(glm::length(cv_at(e.barbs, 0, i, j) - cv_at(e.barbs, 0, i, 0)), float(j), 1e-5f)
          << "left barb " << i << " CV " << j;
      // Right side: the same direction, lengths from 1 to 2 per segment.
      EXPECT_NEAR(glm::length(cv_at(e.barbs, 0, n + i, j) - cv_at(e.barbs, 0, n + i, 0)),
                  float(j) * (1.0f + u), 1e-4f)
          << "right barb " << i << " CV " << j;
    }
    // The left barbs turn from -side to up: they stay perpendicular to z.
    EXPECT_NEAR(cv_at(e.barbs, 0, i, 3).z, cv_at(e.barbs, 0, i, 0).z, 1e-5f);
  }
}

/// The barbs of one side at full count by the documented rule, plainly: the
/// reference the expansion is compared with.
std::vector<Cubic3> reference_side(const Feather& f, const FeatherPose& pose, int side) {
  const ControlParams& p = f.params[std::size_t(side)];
  const int full = full_barb_count(f, side);
  const RachisFrames frames(pose.rachis, pose.skin_normal);
  glm::vec3 local[Limits::kMaxControlBarbs][3];
  float length[Limits::kMaxControlBarbs][3];
  for (int k = 0; k < p.count; ++k) {
    const Frame fr = frames.at(p.t[std::size_t(k)]);
    const Cubic3& cb = pose.barbs[std::size_t(side)][std::size_t(k)];
    for (int j = 0; j < 3; ++j) {
      local[k][j] = fr.to_local(cb[std::size_t(j) + 1] - cb[0]);
      length[k][j] = glm::length(local[k][j]);
    }
  }
  std::vector<Cubic3> out;
  const float t0 = p.t[0], t1 = p.t[std::size_t(p.count - 1)];
  for (int i = 0; i < full; ++i) {
    const float t = i == full - 1 ? t1 : t0 + (t1 - t0) * (float(i) / float(full - 1));
    int k = 0;
    while (k < p.count - 2 && t > p.t[std::size_t(k) + 1]) ++k;
    const float u =
        std::clamp((t - p.t[std::size_t(k)]) / (p.t[std::size_t(k) + 1] - p.t[std::size_t(k)]),
                   0.0f, 1.0f);
    const Frame fr = frames.at(t);
    Cubic3 c;
    c[0] = bezier_eval(pose.rachis, t);
    for (int j = 0; j < 3; ++j) {
      glm::vec3 l = (1.0f - u) * local[k][j] + u * local[k + 1][j];
      const float want = (1.0f - u) * length[k][j] + u * length[k + 1][j];
      if (glm::length(l) > 1e-15f) l *= want / glm::length(l);
      c[std::size_t(j) + 1] = c[0] + fr.to_world(l);
    }
    out.push_back(c);
  }
  return out;
}

void expect_matches_reference(const FeatherSet& set, const std::string& what) {
  ASSERT_EQ(validate(set), "") << what;
  const Expansion e = run(set, RI_INFINITY);
  int c0 = 0;
  for (const Feather& f : set.feathers) {
    for (int si = 0; si < set.samples(); ++si) {
      const FeatherPose& pose = f.poses[std::size_t(si)];
      int c = c0;
      for (int s = 0; s < 2; ++s) {
        for (const Cubic3& want : reference_side(f, pose, s)) {
          float mag = 1.0f;
          for (const auto& cv : want) mag = std::max(mag, glm::length(cv));
          for (int j = 0; j < 4; ++j) {
            const glm::vec3 got = cv_at(e.barbs, si, c, j);
            ASSERT_LE(glm::length(got - want[std::size_t(j)]), 2e-6f * mag)
                << what << " feather " << f.id << " sample " << si << " side " << s << " curve "
                << c << " CV " << j;
            ASSERT_TRUE(std::isfinite(got.x) && std::isfinite(got.y) && std::isfinite(got.z));
          }
          if (set.ribbons)
            for (int j = 0; j < 2; ++j) {
              const glm::vec3 n = n_at(e.barbs, si, c, j);
              ASSERT_NEAR(glm::length(n), 1.0f, 1e-5f) << what << " curve " << c;
            }
          ++c;
        }
      }
    }
    c0 += full_barb_count(f, kLeft) + full_barb_count(f, kRight);
  }
  ASSERT_EQ(c0, e.barbs.curves);
}

TEST(ExpandReference, RandomSetsMatchThePlainRule) {
  std::mt19937 rng(420);
  for (int n = 0; n < 100; ++n)
    expect_matches_reference(test::random_set(rng, 1 + n % 3, 1 + n % 2), "set " + std::to_string(n));
}

TEST(ExpandReference, DegenerateRachisesAndControlBarbs) {
  std::mt19937 rng(421);
  for (int n = 0; n < 100; ++n) {
    FeatherSet set = test::random_set(rng, 1, 2);
    set.ribbons = true;
    Feather& f = set.feathers[0];
    // Control barbs over the whole rachis, so that barbs sit at its ends.
    VaneShape left = test::random_vane_shape(rng, 2 + n % 7), right = test::random_vane_shape(rng, 3);
    left.t[0] = 0.0f;
    left.t[std::size_t(left.count - 1)] = 1.0f;
    right.t[0] = 0.0f;
    right.t[2] = 1.0f;
    f.params[kLeft] = vane_params(left);
    f.params[kRight] = vane_params(right);
    for (FeatherPose& p : f.poses) {
      switch (n % 5) {
        case 0: p.rachis[1] = p.rachis[0]; break;  // no derivative at the root
        case 1: p.rachis[2] = p.rachis[3]; break;  // nor at the tip
        case 2:  // both: a straight segment with vanishing end derivatives
          p.rachis[1] = p.rachis[0];
          p.rachis[2] = p.rachis[3];
          break;
        case 3: p.skin_normal = glm::normalize(p.rachis[1] - p.rachis[0]); break;  // along the tangent
        default: p.skin_normal = glm::vec3(0.0f); break;
      }
      test::build_sides(left, right, p);
      // A control barb with coincident CVs: zero local lengths.
      for (auto& cv : p.barbs[kLeft][1]) cv = p.barbs[kLeft][1][0];
    }
    expect_matches_reference(set, "degenerate " + std::to_string(n));
  }
}

TEST(ExpandOutput, NormalsAreUnitAndOnlyWithRibbons) {
  std::mt19937 rng(411);
  for (int n = 0; n < 100; ++n) {
    FeatherSet set = test::random_set(rng, 1 + n % 3, 1 + n % 3);
    set.ribbons = true;
    for (float d : {0.0f, 100.0f, RI_INFINITY}) {
      const Expansion e = run(set, d);
      ASSERT_EQ(e.barbs.N.size(), std::size_t(set.samples()));
      for (int si = 0; si < set.samples(); ++si)
        for (int c = 0; c < e.barbs.curves; ++c)
          for (int j = 0; j < 2; ++j)
            ASSERT_NEAR(glm::length(n_at(e.barbs, si, c, j)), 1.0f, 1e-5f)
                << "set " << n << " barb " << c << " sample " << si;
      EXPECT_TRUE(e.rachis.N.empty());
    }
    set.ribbons = false;
    const Expansion e = run(set, RI_INFINITY);
    EXPECT_TRUE(e.barbs.N.empty());
    EXPECT_TRUE(e.rachis.N.empty());
  }
}

TEST(ExpandOutput, NormalsArePerpendicularToRachisAndBarb) {
  // N at the root is the vane normal: perpendicular to the rachis tangent
  // and the barb's first segment, on the side of the frame's up; likewise at
  // the tip with the last segment. Its rounding grows as the barb comes
  // close to parallel to the rachis.
  std::mt19937 rng(412);
  for (int n = 0; n < 50; ++n) {
    FeatherSet set = test::random_set(rng, 1, 1);
    set.ribbons = true;
    const Feather& f = set.feathers[0];
    const FeatherPose& pose = f.poses[0];
    const RachisFrames frames(pose.rachis, pose.skin_normal);
    const Expansion e = run(set, RI_INFINITY);
    int c = 0;
    for (int s = 0; s < 2; ++s) {
      const ControlParams& p = f.params[std::size_t(s)];
      const int full = full_barb_count(f, s);
      const float t0 = p.t[0], t1 = p.t[std::size_t(p.count - 1)];
      for (int i = 0; i < full; ++i, ++c) {
        const float t = i == full - 1 ? t1 : t0 + (t1 - t0) * (float(i) / float(full - 1));
        const Frame fr = frames.at(t);
        for (int end = 0; end < 2; ++end) {
          const glm::vec3 d = end == 0 ? cv_at(e.barbs, 0, c, 1) - cv_at(e.barbs, 0, c, 0)
                                       : cv_at(e.barbs, 0, c, 3) - cv_at(e.barbs, 0, c, 2);
          const glm::vec3 nv = n_at(e.barbs, 0, c, end);
          if (glm::length(d) < 1e-6f) continue;
          const glm::vec3 u = glm::normalize(d);
          const float sine = glm::length(glm::cross(u, fr.tangent));
          if (sine < 1e-3f) continue;  // along the rachis: no plane to speak of
          const float tol = 1e-5f / sine;
          EXPECT_NEAR(glm::dot(u, nv), 0.0f, tol) << "set " << n << " barb " << c << " end " << end;
          EXPECT_NEAR(glm::dot(fr.tangent, nv), 0.0f, tol) << "set " << n << " barb " << c;
          EXPECT_GE(glm::dot(fr.up, nv), 0.0f) << "set " << n << " barb " << c;
        }
        if (::testing::Test::HasFailure()) return;
      }
    }
  }
}

TEST(ExpandOutput, ArraySizesMatchTheLayout) {
  std::mt19937 rng(413);
  for (int n = 0; n < 100; ++n) {
    const FeatherSet set = test::random_set(rng, 1 + n % 4, 1 + n % 4);
    for (float d : {0.0f, 10.0f, 1e4f, RI_INFINITY}) {
      const Expansion e = run(set, d);
      const std::size_t samples = std::size_t(set.samples());
      const std::size_t fc = set.feathers.size(), bc = std::size_t(e.barbs.curves);
      ASSERT_EQ(e.rachis.curves, int(fc));
      ASSERT_EQ(e.rachis.P.size(), samples);
      for (const auto& p : e.rachis.P) ASSERT_EQ(p.size(), 12 * fc);
      ASSERT_EQ(e.rachis.width.size(), 2 * fc);
      ASSERT_EQ(e.rachis.Cs.size(), 3 * fc);
      ASSERT_TRUE(e.rachis.N.empty());
      ASSERT_EQ(e.barbs.P.size(), samples);
      for (const auto& p : e.barbs.P) ASSERT_EQ(p.size(), 12 * bc);
      ASSERT_EQ(e.barbs.N.size(), set.ribbons ? samples : 0u);
      for (const auto& nn : e.barbs.N) ASSERT_EQ(nn.size(), 6 * bc);
      ASSERT_EQ(e.barbs.width.size(), 2 * bc);
      ASSERT_EQ(e.barbs.Cs.size(), 3 * bc);
    }
  }
}

TEST(ExpandOutput, RachisCurvesWidthsAndColours) {
  std::mt19937 rng(414);
  for (int n = 0; n < 50; ++n) {
    const FeatherSet set = test::random_set(rng, 1 + n % 4, 1 + n % 3);
    const Expansion e = run(set, 1e3f);
    int first = 0;
    for (std::size_t fi = 0; fi < set.feathers.size(); ++fi) {
      const Feather& f = set.feathers[fi];
      for (int si = 0; si < set.samples(); ++si)
        for (int j = 0; j < 4; ++j)
          EXPECT_EQ(cv_at(e.rachis, si, int(fi), j), f.poses[std::size_t(si)].rachis[std::size_t(j)]);
      EXPECT_EQ(e.rachis.width[fi * 2], f.rachis_width_root);
      EXPECT_EQ(e.rachis.width[fi * 2 + 1], f.rachis_width_tip);
      EXPECT_EQ(e.rachis.Cs[fi * 3 + 1], f.color.g);
      Expansion one;
      expand(single(set, fi), set_bound(set), 1e3f, one);
      for (int c = first; c < first + one.barbs.curves; ++c) {
        EXPECT_EQ(e.barbs.Cs[std::size_t(c) * 3], f.color.r);
        EXPECT_EQ(e.barbs.Cs[std::size_t(c) * 3 + 2], f.color.b);
        // Tapering: root and tip widths in the feather's ratio.
        const float wr = e.barbs.width[std::size_t(c) * 2], wt = e.barbs.width[std::size_t(c) * 2 + 1];
        EXPECT_GE(wr, 0.0f);
        EXPECT_NEAR(wt * f.barb_width_root, wr * f.barb_width_tip, 1e-6f * wr * f.barb_width_root);
      }
      first += one.barbs.curves;
    }
  }
}

TEST(ExpandOutput, ZeroDensityGivesOnlyTheRachis) {
  std::mt19937 rng(415);
  FeatherSet set = test::random_set(rng, 2, 2);
  set.feathers[0].barb_density = 0.0f;
  EXPECT_EQ(full_barb_count(set.feathers[0], kLeft), 0);
  ASSERT_EQ(validate(set), "");
  const Expansion e = run(set, RI_INFINITY);
  EXPECT_EQ(e.rachis.curves, 2);
  EXPECT_EQ(e.barbs.curves,
            full_barb_count(set.feathers[1], kLeft) + full_barb_count(set.feathers[1], kRight));
  EXPECT_TRUE(batch_inside(e.barbs, set_bound(set)));
}

TEST(ExpandOutput, StorageIsReused) {
  std::mt19937 rng(416);
  const FeatherSet big = test::random_set(rng, 4, 3);
  FeatherSet small = test::random_set(rng, 1, 1);
  small.ribbons = !big.ribbons;
  Expansion e;
  expand(big, set_bound(big), RI_INFINITY, e);
  expand(small, set_bound(small), 100.0f, e);
  const Expansion fresh = run(small, 100.0f);
  EXPECT_EQ(e.barbs.curves, fresh.barbs.curves);
  EXPECT_EQ(e.barbs.P, fresh.barbs.P);
  EXPECT_EQ(e.barbs.N, fresh.barbs.N);
  EXPECT_EQ(e.barbs.width, fresh.barbs.width);
  EXPECT_EQ(e.barbs.Cs, fresh.barbs.Cs);
  EXPECT_EQ(e.rachis.P, fresh.rachis.P);
  EXPECT_EQ(e.rachis.width, fresh.rachis.width);
}

bool same_expansion(const Expansion& a, const Expansion& b) {
  auto same = [](const CurveBatch& x, const CurveBatch& y) {
    return x.curves == y.curves && x.P == y.P && x.N == y.N && x.width == y.width && x.Cs == y.Cs;
  };
  return same(a.rachis, b.rachis) && same(a.barbs, b.barbs);
}

TEST(ExpandDeterminism, SameOutputTwice) {
  std::mt19937 rng(417);
  for (int n = 0; n < 50; ++n) {
    const FeatherSet set = test::random_set(rng, 1 + n % 4, 1 + n % 3);
    for (float d : {0.0f, 37.0f, 1e5f, RI_INFINITY}) EXPECT_TRUE(same_expansion(run(set, d), run(set, d)));
  }
}

TEST(ExpandDeterminism, SameOutputFromTwoThreads) {
  std::mt19937 rng(418);
  std::vector<FeatherSet> sets;
  for (int n = 0; n < 20; ++n) sets.push_back(test::random_set(rng, 1 + n % 4, 1 + n % 3));
  const float details[] = {0.0f, 5.0f, 1234.0f, RI_INFINITY};
  std::vector<Expansion> ref;
  for (const FeatherSet& s : sets)
    for (float d : details) ref.push_back(run(s, d));
  std::vector<Expansion> out[2];
  auto work = [&](int w) {
    for (int rep = 0; rep < 3; ++rep) {
      out[w].clear();
      for (const FeatherSet& s : sets)
        for (float d : details) out[w].push_back(run(s, d));
    }
  };
  std::thread a(work, 0), b(work, 1);
  a.join();
  b.join();
  for (int w = 0; w < 2; ++w) {
    ASSERT_EQ(out[w].size(), ref.size());
    for (std::size_t i = 0; i < ref.size(); ++i) EXPECT_TRUE(same_expansion(out[w][i], ref[i])) << w << " " << i;
  }
}

/// The set scaled by 2^k about the origin: positions, widths and the
/// density (per unit length) with it.
FeatherSet scaled(const FeatherSet& s, int k) {
  const float sc = std::ldexp(1.0f, k);
  FeatherSet t = s;
  for (Feather& f : t.feathers) {
    f.barb_width_root *= sc;
    f.barb_width_tip *= sc;
    f.rachis_width_root *= sc;
    f.rachis_width_tip *= sc;
    f.barb_density /= sc;
    for (FeatherPose& p : f.poses) {
      for (auto& cv : p.rachis) cv *= sc;
      for (auto& side : p.barbs)
        for (auto& cb : side)
          for (auto& cv : cb) cv *= sc;
    }
  }
  return t;
}

/// Expanding a feather scaled by a power of two gives the scaled expansion.
void expect_scales(int k, int sets) {
  std::mt19937 rng(430);
  const float sc = std::ldexp(1.0f, k);
  for (int n = 0; n < sets; ++n) {
    const FeatherSet s = test::random_set(rng, 1, 1 + n % 2);
    const FeatherSet t = scaled(s, k);
    ASSERT_EQ(validate(t), "") << "scale 2^" << k;
    for (float d : {RI_INFINITY, 1e4f}) {
      Expansion a, b;
      expand(s, set_bound(s), d, a);
      // The same raster area: the same feather on screen.
      expand(t, set_bound(t), d, b);
      ASSERT_EQ(a.barbs.curves, b.barbs.curves) << "scale 2^" << k << " set " << n;
      for (std::size_t si = 0; si < a.barbs.P.size(); ++si)
        for (std::size_t i = 0; i < a.barbs.P[si].size(); ++i)
          ASSERT_NEAR(double(b.barbs.P[si][i]) / double(sc), double(a.barbs.P[si][i]), 1e-5 * 200.0)
              << "scale 2^" << k << " set " << n << " value " << i;
      for (std::size_t i = 0; i < a.barbs.width.size(); ++i)
        ASSERT_NEAR(double(b.barbs.width[i]) / double(sc), double(a.barbs.width[i]),
                    1e-5 * double(a.barbs.width[i]));
    }
  }
}

TEST(ExpandScale, FeathersOfEverySizeExpandAlike) {
  // Vane shapes are relative to the rachis length: one shape serves every size.
  for (int k : {-20, -10, -3, 3, 10, 20}) expect_scales(k, 30);
}

TEST(ExpandScale, SmallestValidFeathersExpandAlike) {
  // Down to Limits::kMinRachisLength (random rachises are at least 0.5 long),
  // a scaled feather expands into the scaled barbs.
  expect_scales(-19, 10);
}

TEST(ExpandScale, FeathersBelowTheMinimumLengthAreRefused) {
  std::mt19937 rng(907);
  Feather f = test::random_feather(rng, 1, 1);
  for (auto& cv : f.poses[0].rachis) cv *= 1e-8f;
  const std::string e = validate(f, 1);
  EXPECT_NE(e.find("shorter than 1e-6"), std::string::npos) << e;
}

TEST(Vane, ControlBarbsFollowTheShape) {
  std::mt19937 rng(431);
  for (int n = 0; n < 200; ++n) {
    FeatherPose pose;
    pose.rachis = test::random_rachis(rng);
    const glm::vec3 t0 = bezier_unit_tangent(pose.rachis, 0.0f);
    pose.skin_normal = test::random_perpendicular(rng, t0);
    const VaneShape shape = test::random_vane_shape(rng, test::uniform_int(rng, 2, 8));
    build_vane(shape, pose);
    const ControlParams params = vane_params(shape);
    ASSERT_EQ(params.count, shape.count);
    const RachisFrames frames(pose.rachis, pose.skin_normal);
    const float rachis_length = bezier_arc_length(pose.rachis);
    const float kRad = 3.14159265358979f / 180.0f;
    for (int s = 0; s < 2; ++s) {
      const float sign = s == kLeft ? -1.0f : 1.0f;
      for (int k = 0; k < shape.count; ++k) {
        const std::size_t kk = std::size_t(k);
        EXPECT_EQ(params.t[kk], shape.t[kk]);
        const Cubic3& cb = pose.barbs[std::size_t(s)][kk];
        // Root on the rachis, exactly.
        EXPECT_EQ(cb[0], bezier_eval(pose.rachis, shape.t[kk])) << n;
        const Frame fr = frames.at(shape.t[kk]);
        const float seg = shape.length[kk] * shape.side_scale[std::size_t(s)] * rachis_length / 3.0f;
        for (int j = 1; j < 4; ++j) {
          const glm::vec3 d = cb[std::size_t(j)] - cb[std::size_t(j) - 1];
          EXPECT_NEAR(glm::length(d), seg, 1e-4f * seg + 2e-5f) << n << " side " << s << " k " << k;
          const float a = (shape.angle[kk] - shape.curl[kk] * (float(j) - 0.5f) / 3.0f) * kRad;
          const float lift = shape.lift[kk] * kRad;
          const glm::vec3 want(sign * std::sin(a) * std::cos(lift), std::sin(lift),
                               std::cos(a) * std::cos(lift));
          EXPECT_LE(glm::length(fr.to_local(d) / seg - want), 2e-3f) << n << " side " << s << " k " << k;
        }
      }
    }
  }
}

TEST(Vane, DefaultShape) {
  const VaneShape v;
  const ControlParams p = vane_params(v);
  EXPECT_EQ(p.count, 4);
  for (std::size_t k = 0; k < 4; ++k) EXPECT_EQ(p.t[k], kDefaultControlParams[k]);
  FeatherPose pose;
  pose.rachis = {glm::vec3(0, 0, 0), glm::vec3(0, 0, 1), glm::vec3(0, 0, 2), glm::vec3(0, 0, 3)};
  pose.skin_normal = glm::vec3(0, 1, 0);
  build_vane(v, pose);
  // Frame along z with up y: side = cross(y, z) = x. Left barbs go to -x.
  EXPECT_LT(pose.barbs[kLeft][0][3].x, 0.0f);
  EXPECT_GT(pose.barbs[kRight][0][3].x, 0.0f);
  EXPECT_NEAR(pose.barbs[kLeft][0][3].x, -pose.barbs[kRight][0][3].x, 1e-6f);
  // Lifted toward the skin normal.
  EXPECT_GT(pose.barbs[kLeft][0][3].y, 0.0f);
  // The tip barb has no lift.
  EXPECT_NEAR(pose.barbs[kRight][3][3].y, 0.0f, 1e-6f);
}

TEST(ChooseLod, FullCount) {
  for (int full : {0, 1, 2, 5, 100, 20000}) {
    const LodChoice c = choose_lod(full, float(full));
    EXPECT_EQ(c.full, full);
    EXPECT_EQ(c.step, 1);
    EXPECT_EQ(c.keep_step, 1);
    EXPECT_EQ(c.fade, 1.0f);
    EXPECT_EQ(c.width_scale, 1.0f);
    EXPECT_EQ(choose_lod(full, 1e30f).step, 1);
    EXPECT_EQ(choose_lod(full, std::numeric_limits<float>::infinity()).step, 1);
    EXPECT_EQ(choose_lod(full, std::numeric_limits<float>::quiet_NaN()).step, 1);
  }
  // One barb or none: nothing to choose.
  EXPECT_EQ(choose_lod(1, 0.0f).step, 1);
  EXPECT_EQ(choose_lod(0, 0.0f).width_scale, 1.0f);
}

TEST(ChooseLod, KnownChoices) {
  // N = 100: level m holds 1 + ceil(99 / 2^m) barbs (the multiples of 2^m and
  // the tip barb): 100, 51, 26, 14, 8, 5, 3, 2.
  LodChoice c = choose_lod(100, 51.0f);
  EXPECT_EQ(c.keep_step, 2);
  EXPECT_EQ(c.step, 2);
  EXPECT_EQ(c.fade, 1.0f);
  EXPECT_FLOAT_EQ(c.width_scale, 100.0f / 51.0f);
  c = choose_lod(100, 50.0f);  // level 2 (26) whole, level 1's other 25 at 24/25
  EXPECT_EQ(c.keep_step, 4);
  EXPECT_EQ(c.step, 2);
  EXPECT_FLOAT_EQ(c.fade, 24.0f / 25.0f);
  EXPECT_FLOAT_EQ(c.width_scale, 2.0f);
  c = choose_lod(100, 75.0f);  // between 51 (m = 1) and 100 (m = 0)
  EXPECT_EQ(c.keep_step, 2);
  EXPECT_EQ(c.step, 1);
  EXPECT_FLOAT_EQ(c.fade, 24.0f / 49.0f);
  EXPECT_FLOAT_EQ(c.width_scale, 100.0f / 75.0f);
  c = choose_lod(100, 10.0f);  // between 8 (m = 4) and 14 (m = 3)
  EXPECT_EQ(c.keep_step, 16);
  EXPECT_EQ(c.step, 8);
  EXPECT_FLOAT_EQ(c.fade, 2.0f / 6.0f);
  EXPECT_FLOAT_EQ(c.width_scale, 10.0f);
  // Below the minimum: clamped to Lod::kMinBarbs = 4 barbs, between 3 (m = 6)
  // and 5 (m = 5).
  c = choose_lod(100, 0.0f);
  EXPECT_EQ(c.keep_step, 64);
  EXPECT_EQ(c.step, 32);
  EXPECT_FLOAT_EQ(c.fade, 0.5f);
  EXPECT_FLOAT_EQ(c.width_scale, 25.0f);
  EXPECT_EQ(choose_lod(100, -5.0f).step, 32);
  // The width scale is clamped.
  c = choose_lod(20000, 1.0f);
  EXPECT_EQ(c.width_scale, Lod::kMaxWidthScale);
  // Fewer than kMinBarbs: all of them.
  c = choose_lod(3, 0.0f);
  EXPECT_EQ(c.step, 1);
  EXPECT_EQ(c.width_scale, 1.0f);
}

TEST(ChooseLod, InvariantsOverManyInputs) {
  std::mt19937 rng(419);
  std::vector<int> fulls;
  for (int full = 2; full <= 700; ++full) fulls.push_back(full);
  for (int full : {1023, 1024, 1025, 4097, 12345, Limits::kMaxBarbsPerSide}) fulls.push_back(full);
  for (int full : fulls) {
    for (int k = 0; k < 60; ++k) {
      const float wanted = k < 2 ? float(k) * float(full) : uniform(rng, -2.0f, float(full) * 1.2f);
      const LodChoice c = choose_lod(full, wanted);
      const float n = std::min(std::max(wanted, float(std::min(full, Lod::kMinBarbs))), float(full));
      const std::string what = "full " + std::to_string(full) + " wanted " + std::to_string(wanted);
      ASSERT_EQ(c.full, full) << what;
      ASSERT_GE(c.fade, 0.0f) << what;
      ASSERT_LE(c.fade, 1.0f) << what;
      // Steps are powers of two; step is keep_step or half of it.
      ASSERT_EQ(c.keep_step & (c.keep_step - 1), 0) << what;
      ASSERT_TRUE(c.step == c.keep_step || 2 * c.step == c.keep_step) << what;
      if (c.step == c.keep_step) {
        ASSERT_EQ(c.fade, 1.0f) << what;
      }
      const int kept = at_step(full, c.keep_step);
      const int emitted = at_step(full, c.step);
      ASSERT_LE(float(kept), n) << what;
      ASSERT_GE(float(emitted), n) << what;
      ASSERT_GE(emitted, std::min(full, Lod::kMinBarbs)) << what;
      // The smallest such level: the one below it has more than n barbs.
      if (c.keep_step > 1) {
        ASSERT_GT(float(at_step(full, c.keep_step / 2)), n) << what;
      }
      ASSERT_FLOAT_EQ(c.width_scale, std::min(float(full) / n, Lod::kMaxWidthScale)) << what;
      if (c.step != c.keep_step) {
        const int prev = at_step(full, c.step);
        ASSERT_NEAR(c.fade, (n - float(kept)) / float(prev - kept), 1e-6f) << what;
      }
      // Coverage: whole + faded widths add up to min(N, kMaxWidthScale n).
      const double total =
          double(c.width_scale) * (double(kept) + double(c.fade) * double(emitted - kept));
      ASSERT_NEAR(total, std::min(double(full), double(Lod::kMaxWidthScale) * double(n)),
                  1e-4 * double(full)) << what;
    }
  }
}

TEST(ChooseLod, ContinuousInWanted) {
  for (int full : {2, 5, 17, 100, 1000, 20000}) {
    LodChoice prev = choose_lod(full, 0.0f);
    double prev_total = 0.0;
    for (float w = 0.0f; w <= float(full) * 1.1f; w += float(full) / 5000.0f) {
      const LodChoice c = choose_lod(full, w);
      const int kept = at_step(full, c.keep_step);
      const int emitted = at_step(full, c.step);
      const double total = double(c.width_scale) * (double(kept) + double(c.fade) * double(emitted - kept));
      if (w > 0.0f) {
        ASSERT_NEAR(total, prev_total, 70.0 * double(full) / 5000.0 + 1e-3 * total)
            << full << " " << w;
      }
      ASSERT_GE(emitted, at_step(full, prev.step)) << full << " " << w;
      prev = c;
      prev_total = total;
    }
  }
}

TEST(FullBarbCount, RoundsDensityTimesVaneLength) {
  FeatherSet set;
  Feather f;
  f.params[kLeft].count = 2;
  f.params[kLeft].t = {0.0f, 1.0f};
  f.params[kRight].count = 3;
  f.params[kRight].t = {0.5f, 0.75f, 1.0f};
  FeatherPose p;
  p.rachis = {glm::vec3(0, 0, 0), glm::vec3(0, 0, 1), glm::vec3(0, 0, 2), glm::vec3(0, 0, 3)};
  f.poses = {p};
  f.barb_density = 10.0f;
  EXPECT_EQ(full_barb_count(f, kLeft), 30);
  EXPECT_EQ(full_barb_count(f, kRight), 15);
  f.barb_density = 10.2f;
  EXPECT_EQ(full_barb_count(f, kLeft), 31);  // round(30.6)
  f.barb_density = 0.1f;
  EXPECT_EQ(full_barb_count(f, kLeft), 2);  // at least 2
  f.barb_density = 0.0f;
  EXPECT_EQ(full_barb_count(f, kLeft), 0);
  f.barb_density = 6666.0f;
  EXPECT_EQ(full_barb_count(f, kLeft), 19998);
  f.barb_density = 6667.0f;
  EXPECT_EQ(full_barb_count(f, kLeft), -1);
  f.barb_density = 1e15f;
  EXPECT_EQ(full_barb_count(f, kLeft), -1);
  // Only the first motion sample counts.
  FeatherPose q = p;
  for (auto& cv : q.rachis) cv *= 2.0f;
  f.poses = {p, q};
  f.barb_density = 10.0f;
  EXPECT_EQ(full_barb_count(f, kLeft), 30);
}

// The primitive variables for the shader: Nskin per curve and sample, s and
// t per segment end, and the barbs split into four segments on request.
TEST(ExpandPrimvars, SkinNormalAndBarbAndRachisParameters) {
  std::mt19937 rng(951);
  for (int n = 0; n < 40; ++n) {
    const FeatherSet set = test::random_set(rng, 1 + n % 3, 1 + n % 3);
    const float detail = n % 2 ? 1e38f : 50.0f;
    Expansion e;
    expand(set, control_bound(set), detail, e);
    const std::size_t fc = set.feathers.size(), bc = std::size_t(e.barbs.curves);
    ASSERT_EQ(e.ranges.size(), fc);
    ASSERT_EQ(e.barbs.Nskin.size(), std::size_t(set.samples()));
    ASSERT_EQ(e.rachis.s, std::vector<float>(2 * fc, 0.0f));
    ASSERT_EQ(e.barbs.s.size(), 2 * bc);
    ASSERT_EQ(e.barbs.t.size(), 2 * bc);
    for (std::size_t fi = 0; fi < fc; ++fi) {
      const Feather& f = set.feathers[fi];
      EXPECT_EQ(e.rachis.t[2 * fi], 0.0f);
      EXPECT_EQ(e.rachis.t[2 * fi + 1], 1.0f);
      const BarbRange& r = e.ranges[fi];
      for (int si = 0; si < set.samples(); ++si) {
        const glm::vec3 sn = f.poses[std::size_t(si)].skin_normal;
        const float* rk = e.rachis.Nskin[std::size_t(si)].data() + 3 * fi;
        EXPECT_EQ(glm::vec3(rk[0], rk[1], rk[2]), sn);
        for (std::size_t b = r.first; b < r.first + std::size_t(r.left + r.right); ++b) {
          const float* k = e.barbs.Nskin[std::size_t(si)].data() + 3 * b;
          ASSERT_EQ(glm::vec3(k[0], k[1], k[2]), sn);
        }
      }
      for (int side = 0; side < 2; ++side) {
        const ControlParams& p = f.params[std::size_t(side)];
        const std::size_t b0 = r.first + (side == kLeft ? 0 : std::size_t(r.left));
        const int count = side == kLeft ? r.left : r.right;
        for (int m = 0; m < count; ++m) {
          const std::size_t b = b0 + std::size_t(m);
          EXPECT_EQ(e.barbs.s[2 * b], 0.0f);
          EXPECT_EQ(e.barbs.s[2 * b + 1], 1.0f);
          EXPECT_EQ(e.barbs.t[2 * b], e.barbs.t[2 * b + 1]);
          // t is the rachis parameter of the barb's root: its first CV.
          const float t = e.barbs.t[2 * b];
          ASSERT_GE(t, p.t[0]);
          ASSERT_LE(t, p.t[std::size_t(p.count - 1)]);
          const glm::vec3 root = cv_at(e.barbs, 0, int(b), 0);
          EXPECT_LT(glm::length(root - bezier_eval(f.poses[0].rachis, t)),
                    1e-4f * (1.0f + glm::length(root)));
          if (m > 0) {
            EXPECT_GT(t, e.barbs.t[2 * (b - 1)]);
          }
        }
        if (count > 0) {
          EXPECT_EQ(e.barbs.t[2 * (b0 + std::size_t(count) - 1)], p.t[std::size_t(p.count - 1)]);
        }
      }
    }
  }
}

TEST(ExpandPrimvars, FourSegmentsAreTheSameBarbs) {
  std::mt19937 rng(952);
  for (int n = 0; n < 30; ++n) {
    const FeatherSet set = test::random_set(rng, 1 + n % 2, 1 + n % 2);
    const float detail = n % 2 ? 1e38f : 30.0f;
    Expansion one, four;
    expand(set, control_bound(set), detail, one);
    expand(set, control_bound(set), detail, four, ExpandOptions{4, n % 3 != 0});
    ASSERT_EQ(four.barbs.segments, 4);
    ASSERT_EQ(four.barbs.vertices_per_curve(), 13);
    ASSERT_EQ(one.barbs.curves, four.barbs.curves);
    const std::size_t bc = std::size_t(one.barbs.curves);
    ASSERT_EQ(four.barbs.width.size(), 5 * bc);
    ASSERT_EQ(four.barbs.Cs.size(), (four.barbs.varying_color ? 15 : 3) * bc);
    EXPECT_EQ(four.barbs.Nskin, one.barbs.Nskin);
    EXPECT_EQ(four.rachis.P, one.rachis.P);
    for (std::size_t si = 0; si < one.barbs.P.size(); ++si) {
      ASSERT_EQ(four.barbs.P[si].size(), 39 * bc);
      if (!one.barbs.N.empty()) {
        ASSERT_EQ(four.barbs.N[si].size(), 15 * bc);
      }
      for (std::size_t b = 0; b < bc; ++b) {
        const float* p1 = one.barbs.P[si].data() + 12 * b;
        const float* p4 = four.barbs.P[si].data() + 39 * b;
        // Ends exact; the CV at 6 is the point at u = 1/2.
        for (int j = 0; j < 3; ++j) {
          ASSERT_EQ(p4[j], p1[j]);
          ASSERT_EQ(p4[36 + j], p1[9 + j]);
        }
        Cubic3 c;
        for (int j = 0; j < 4; ++j) c[std::size_t(j)] = glm::vec3(p1[3 * j], p1[3 * j + 1], p1[3 * j + 2]);
        const glm::vec3 half(p4[18], p4[19], p4[20]);
        EXPECT_LT(glm::length(half - bezier_eval(c, 0.5f)), 1e-5f * (1.0f + glm::length(half)));
        // Every CV in the box of the barb's own CVs.
        Bounds box;
        for (const glm::vec3& v : c) box.add(v);
        for (int j = 0; j < 13; ++j)
          ASSERT_TRUE(box.contains(glm::vec3(p4[3 * j], p4[3 * j + 1], p4[3 * j + 2])));
      }
    }
    for (std::size_t b = 0; b < bc; ++b) {
      EXPECT_EQ(four.barbs.width[5 * b], one.barbs.width[2 * b]);
      EXPECT_EQ(four.barbs.width[5 * b + 4], one.barbs.width[2 * b + 1]);
      for (int k = 0; k < 5; ++k) {
        EXPECT_EQ(four.barbs.s[5 * b + std::size_t(k)], 0.25f * float(k));
        EXPECT_EQ(four.barbs.t[5 * b + std::size_t(k)], one.barbs.t[2 * b]);
      }
    }
  }
}

}  // namespace
}  // namespace feathers
