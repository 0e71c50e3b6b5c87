// The interpenetration solver: separation, layering, invariance under the
// order of the input, determinism, and a large random set.
#include "feathers/interpenetration.h"

#include "fixtures.h"

#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <random>
#include <vector>

namespace feathers {
namespace {

/// A straight feather of the default vane shape: root, unit direction,
/// unit skin normal (perpendicular to it), rachis length.
Feather straight_feather(std::uint64_t id, const glm::vec3& root, const glm::vec3& dir,
                         const glm::vec3& normal, float length, int samples = 1) {
  Feather f;
  f.id = id;
  const VaneShape shape;
  f.params[kLeft] = f.params[kRight] = vane_params(shape);
  f.barb_density = 60.0f / length;
  f.barb_width_root = 0.004f * length;
  f.barb_width_tip = 0.001f * length;
  f.rachis_width_root = 0.01f * length;
  f.rachis_width_tip = 0.003f * length;
  for (int i = 0; i < samples; ++i) {
    FeatherPose p;
    const glm::vec3 r = root + float(i) * 0.01f * length * normal;
    p.rachis = {r, r + dir * (length / 3.0f), r + dir * (2.0f * length / 3.0f), r + dir * length};
    p.skin_normal = normal;
    build_vane(shape, p);
    f.poses.push_back(p);
  }
  EXPECT_EQ(validate(f, samples), "");
  return f;
}

/// Whether two feathers are equal bit for bit in every pose.
bool same_bits(const Feather& a, const Feather& b) {
  if (a.id != b.id || a.poses.size() != b.poses.size()) return false;
  for (std::size_t i = 0; i < a.poses.size(); ++i)
    if (std::memcmp(&a.poses[i], &b.poses[i], sizeof(FeatherPose)) != 0) return false;
  return true;
}

std::vector<Feather> sorted_by_id(std::vector<Feather> v) {
  std::sort(v.begin(), v.end(), [](const Feather& a, const Feather& b) { return a.id < b.id; });
  return v;
}

/// Two feathers along +x, normal +y: A upstream at the origin, B with its
/// root further along A's rachis, a little below A and off to A's right side
/// by `side`, so that B's left vane lies under A's right vane.
std::vector<Feather> overlapping_pair(float side = 0.25f, int samples = 1) {
  const glm::vec3 x(1, 0, 0), y(0, 1, 0);
  return {straight_feather(7, glm::vec3(0.0f), x, y, 1.0f, samples),
          straight_feather(3, glm::vec3(0.45f, -0.02f, side), x, y, 1.0f, samples)};
}

/// A row of n shingled feathers: each root a little along and a little to
/// the side of the one before it, a little lower, so that every vane lies
/// over part of the next.
std::vector<Feather> shingled_row(int n) {
  const glm::vec3 x(1, 0, 0), y(0, 1, 0);
  std::vector<Feather> v;
  for (int i = 0; i < n; ++i)
    v.push_back(straight_feather(std::uint64_t(1000 + 17 * i),
                                 glm::vec3(0.3f * float(i), -0.02f * float(i), 0.15f * float(i)),
                                 x, y, 1.0f));
  return v;
}

TEST(Interpenetration, DefaultDistanceIsAFractionOfTheMedianBarb) {
  const std::vector<Feather> v = overlapping_pair();
  std::vector<float> lengths;
  for (const Feather& f : v)
    for (int s = 0; s < 2; ++s)
      for (int k = 0; k < f.params[s].count; ++k)
        lengths.push_back(bezier_arc_length(f.poses[0].barbs[s][k]));
  std::sort(lengths.begin(), lengths.end());
  EXPECT_FLOAT_EQ(default_distance(v), kDefaultInterpenetrationFraction * lengths[lengths.size() / 2]);
  EXPECT_EQ(default_distance({}), 0.0f);
}

TEST(Interpenetration, SeparatesTwoFeathersAndLeavesTheTopOneAlone) {
  std::vector<Feather> v = overlapping_pair();
  const std::vector<Feather> before = v;
  InterpenetrationOptions o;
  o.distance = default_distance(v);
  const InterpenetrationStats st = resolve_interpenetration(v, o);
  ASSERT_GE(st.close_before, 5u);
  EXPECT_EQ(st.close_after, 0u);
  EXPECT_GT(st.moved, 0u);
  // A (id 7, upstream) lies on top and is untouched.
  EXPECT_TRUE(same_bits(v[0], before[0]));
  // B's rachis and barb roots do not move; its other CVs only come closer to
  // their roots.
  const FeatherPose& b = v[1].poses[0];
  const FeatherPose& b0 = before[1].poses[0];
  EXPECT_EQ(std::memcmp(&b.rachis, &b0.rachis, sizeof(Cubic3)), 0);
  for (int s = 0; s < 2; ++s)
    for (int k = 0; k < v[1].params[s].count; ++k) {
      EXPECT_EQ(b.barbs[s][k][0], b0.barbs[s][k][0]);
      for (int j = 1; j < 4; ++j)
        EXPECT_LE(glm::length(b.barbs[s][k][j] - b.barbs[s][k][0]),
                  glm::length(b0.barbs[s][k][j] - b0.barbs[s][k][0]));
    }
  // The expanded barbs are further apart.
  const float d = 0.5f * o.distance;
  const std::size_t pairs_before = count_close_pairs(before, d);
  const std::size_t pairs_after = count_close_pairs(v, d);
  EXPECT_GT(pairs_before, 50u);
  EXPECT_EQ(pairs_after, 0u);
}

TEST(Interpenetration, DeeperOverlapNeedsMoreRounds) {
  // B further under A: six rounds of 0.2 leave some CVs close, more rounds
  // clear them, and the close CVs never grow with the rounds.
  const std::vector<Feather> start = overlapping_pair(0.2f);
  InterpenetrationOptions o;
  o.distance = default_distance(start);
  std::size_t last = ~std::size_t(0);
  for (int it : {0, 1, 2, 6, 10, 30}) {
    std::vector<Feather> v = start;
    o.iterations = it;
    const InterpenetrationStats st = resolve_interpenetration(v, o);
    EXPECT_LE(st.close_after, last) << it;
    last = st.close_after;
    if (it == 0) {
      EXPECT_GT(st.close_after, 10u);
    } else if (it == 6) {
      EXPECT_GT(st.close_after, 0u);
    } else if (it == 30) {
      EXPECT_EQ(st.close_after, 0u);
    }
    EXPECT_TRUE(same_bits(v[0], start[0]));
  }
}

TEST(Interpenetration, ControlBarbCvsOnlyIsTheSeedRule) {
  // Without in-between barbs only control-barb CVs meet: the vanes' overlap
  // between control barbs goes unseen, so fewer CVs are close.
  std::vector<Feather> a = overlapping_pair(0.2f), b = a;
  InterpenetrationOptions o;
  o.distance = default_distance(a);
  const InterpenetrationStats with = resolve_interpenetration(a, o);
  o.max_between = 0;
  const InterpenetrationStats without = resolve_interpenetration(b, o);
  EXPECT_GT(without.close_before, 0u);
  EXPECT_LT(without.close_before, with.close_before);
  EXPECT_LE(without.moved, with.moved);
}

TEST(Interpenetration, ShingledRowLosesNearlyAllClosePairs) {
  std::vector<Feather> v = shingled_row(30);
  const std::vector<Feather> before = v;
  InterpenetrationOptions o;
  o.distance = default_distance(v);
  const InterpenetrationStats st = resolve_interpenetration(v, o);
  const float d = 0.5f * o.distance;
  const std::size_t pairs_before = count_close_pairs(before, d);
  const std::size_t pairs_after = count_close_pairs(v, d);
  std::printf("row: distance %g CVs %zu -> %zu moved %zu; close pairs %zu -> %zu\n",
              double(o.distance), st.close_before, st.close_after, st.moved, pairs_before,
              pairs_after);
  ASSERT_GT(pairs_before, 10000u);
  EXPECT_LE(pairs_after * 20, pairs_before);  // at least 95% fewer
  EXPECT_LT(st.close_after, st.close_before);
  // The first feather is upstream of all the others: it lies on top and
  // never moves; every other one lies under its predecessor and moves.
  EXPECT_TRUE(same_bits(v.front(), before.front()));
  for (std::size_t i = 1; i < v.size(); ++i) EXPECT_FALSE(same_bits(v[i], before[i])) << i;
}

TEST(Interpenetration, CountClosePairsCountsPairsOfDifferentFeathers) {
  const glm::vec3 x(1, 0, 0), y(0, 1, 0);
  // A feather alone has no pairs, however close its own barbs are.
  const std::vector<Feather> one = {straight_feather(1, glm::vec3(0.0f), x, y, 1.0f)};
  EXPECT_EQ(count_close_pairs(one, 0.1f), 0u);
  // Two identical feathers with different ids: every segment is at distance 0
  // from its twin.
  std::vector<Feather> two = {one[0], one[0]};
  two[1].id = 2;
  const std::size_t n = count_close_pairs(two, 1e-3f);
  EXPECT_GE(n, 2u * 60u * 4u);  // at least every barb segment against its twin
  // Far apart: none; a lower detail grows fewer barbs, so fewer pairs.
  std::vector<Feather> far = two;
  far[1] = straight_feather(2, glm::vec3(0, 100, 0), x, y, 1.0f);
  EXPECT_EQ(count_close_pairs(far, 0.1f), 0u);
  EXPECT_LT(count_close_pairs(two, 1e-3f, 1e-2f), n);
  EXPECT_EQ(count_close_pairs(two, 0.0f), 0u);
}

TEST(Interpenetration, IndependentOfInputOrder) {
  std::vector<Feather> v = shingled_row(30);
  // Motion samples too.
  std::mt19937 rng(11);
  for (int i = 0; i < 10; ++i) {
    Feather f = test::random_feather(rng, test::uniform_u64(rng), 3);
    v.push_back(f);
  }
  std::vector<Feather> a = v;
  InterpenetrationOptions o;
  o.distance = default_distance(v);
  const InterpenetrationStats sa = resolve_interpenetration(a, o);
  const std::vector<Feather> ref = sorted_by_id(a);
  for (int trial = 0; trial < 5; ++trial) {
    std::vector<Feather> b = v;
    std::shuffle(b.begin(), b.end(), rng);
    const InterpenetrationStats sb = resolve_interpenetration(b, o);
    EXPECT_EQ(sa.close_before, sb.close_before);
    EXPECT_EQ(sa.close_after, sb.close_after);
    EXPECT_EQ(sa.moved, sb.moved);
    const std::vector<Feather> got = sorted_by_id(b);
    ASSERT_EQ(got.size(), ref.size());
    for (std::size_t i = 0; i < got.size(); ++i) EXPECT_TRUE(same_bits(got[i], ref[i])) << i;
  }
}

TEST(Interpenetration, Deterministic) {
  std::vector<Feather> a = shingled_row(30), b = shingled_row(30);
  InterpenetrationOptions o;
  o.distance = default_distance(a);
  const InterpenetrationStats sa = resolve_interpenetration(a, o);
  const InterpenetrationStats sb = resolve_interpenetration(b, o);
  EXPECT_EQ(sa.close_after, sb.close_after);
  EXPECT_EQ(sa.moved, sb.moved);
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_TRUE(same_bits(a[i], b[i]));
}

TEST(Interpenetration, FarApartFeathersUnchanged) {
  const glm::vec3 x(1, 0, 0), y(0, 1, 0);
  std::vector<Feather> v;
  for (int i = 0; i < 20; ++i)
    v.push_back(straight_feather(std::uint64_t(i), glm::vec3(0, 0, 5.0f * float(i)), x, y, 1.0f, 2));
  const std::vector<Feather> before = v;
  InterpenetrationOptions o;
  o.distance = default_distance(v);
  const InterpenetrationStats st = resolve_interpenetration(v, o);
  EXPECT_EQ(st.close_before, 0u);
  EXPECT_EQ(st.close_after, 0u);
  EXPECT_EQ(st.moved, 0u);
  for (std::size_t i = 0; i < v.size(); ++i) EXPECT_TRUE(same_bits(v[i], before[i]));
}

TEST(Interpenetration, NothingMovesWithoutDistanceOrIterations) {
  std::vector<Feather> v = overlapping_pair();
  const std::vector<Feather> before = v;
  InterpenetrationOptions o;
  o.distance = 0.0f;
  EXPECT_EQ(resolve_interpenetration(v, o).moved, 0u);
  o.distance = default_distance(v);
  o.iterations = 0;
  const InterpenetrationStats st = resolve_interpenetration(v, o);
  EXPECT_EQ(st.moved, 0u);
  EXPECT_GT(st.close_before, 0u);
  EXPECT_EQ(st.close_after, st.close_before);
  for (std::size_t i = 0; i < v.size(); ++i) EXPECT_TRUE(same_bits(v[i], before[i]));
}

TEST(Interpenetration, LayeringFollowsTheRachisNotTheIds) {
  // The upstream feather lies on top whichever id is smaller.
  for (std::uint64_t up : {1u, 9u}) {
    std::vector<Feather> v = overlapping_pair();
    v[0].id = up;
    v[1].id = 5;
    const std::vector<Feather> before = v;
    InterpenetrationOptions o;
    o.distance = default_distance(v);
    EXPECT_GT(resolve_interpenetration(v, o).moved, 0u);
    EXPECT_TRUE(same_bits(v[0], before[0])) << up;
    EXPECT_FALSE(same_bits(v[1], before[1])) << up;
  }
  // Side by side (neither downstream), the smaller id lies on top.
  const glm::vec3 x(1, 0, 0), y(0, 1, 0);
  std::vector<Feather> v = {straight_feather(4, glm::vec3(0, 0, 0.3f), x, y, 1.0f),
                            straight_feather(2, glm::vec3(0.0f), x, y, 1.0f)};
  const std::vector<Feather> before = v;
  InterpenetrationOptions o;
  o.distance = default_distance(v);
  EXPECT_GT(resolve_interpenetration(v, o).moved, 0u);
  EXPECT_TRUE(same_bits(v[1], before[1]));
  EXPECT_FALSE(same_bits(v[0], before[0]));
}

TEST(Interpenetration, EveryMotionSampleIsSolved) {
  std::vector<Feather> v = overlapping_pair(0.25f, 3);
  const std::vector<Feather> before = v;
  InterpenetrationOptions o;
  o.distance = default_distance(v);
  resolve_interpenetration(v, o);
  EXPECT_TRUE(same_bits(v[0], before[0]));
  for (std::size_t i = 0; i < 3; ++i)
    EXPECT_NE(std::memcmp(&v[1].poses[i], &before[1].poses[i], sizeof(FeatherPose)), 0) << i;
}

TEST(Interpenetration, LargeRandomSetRuns) {
  std::mt19937 rng(2024);
  std::vector<Feather> v;
  for (int i = 0; i < 2000; ++i) {
    Feather f = test::random_feather(rng, test::uniform_u64(rng), 2);
    // Pack them closer than the fixture's [-100, 100]^3.
    const glm::vec3 shift = -0.8f * f.poses[0].rachis[0];
    for (FeatherPose& p : f.poses) {
      for (auto& c : p.rachis) c += shift;
      for (auto& side : p.barbs)
        for (auto& b : side)
          for (auto& c : b) c += shift;
    }
    v.push_back(f);
  }
  const std::vector<Feather> before = v;
  InterpenetrationOptions o;
  o.distance = default_distance(v);
  const InterpenetrationStats st = resolve_interpenetration(v, o);
  std::printf("random: distance %g CVs %zu -> %zu moved %zu\n", double(o.distance),
              st.close_before, st.close_after, st.moved);
  EXPECT_GT(st.close_before, 0u);
  EXPECT_LT(st.close_after, st.close_before);
  for (std::size_t i = 0; i < v.size(); ++i) {
    EXPECT_EQ(validate(v[i], 2), "");
    for (std::size_t p = 0; p < v[i].poses.size(); ++p) {
      EXPECT_EQ(std::memcmp(&v[i].poses[p].rachis, &before[i].poses[p].rachis, sizeof(Cubic3)), 0);
      for (int s = 0; s < 2; ++s)
        for (int k = 0; k < v[i].params[s].count; ++k)
          EXPECT_EQ(v[i].poses[p].barbs[s][k][0], before[i].poses[p].barbs[s][k][0]);
    }
  }
}

}  // namespace
}  // namespace feathers
