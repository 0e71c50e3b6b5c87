// The interpenetration solver and its measure: layering, lifting only the
// feather on top, invariance under the order of the input, determinism, and
// the fall of piercing barbs on shingled rows and a feathered sphere.
#include "feathers/solvers/interpenetration.h"

#include "fixtures.h"

#include <gtest/gtest.h>

#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <vector>

namespace feathers {
namespace {

/// A straight feather of the default vane shape: root, unit direction,
/// unit skin normal, rachis length. Later motion samples rise along the
/// normal by 1% of the length each.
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

/// Unit direction along +x tilted up (toward +y) by `degrees`.
glm::vec3 tilted(float degrees) {
  const float a = glm::radians(degrees);
  return {std::cos(a), std::sin(a), 0.0f};
}

/// Two feathers along +x: A upstream at the origin, skin normal +y; B
/// rooted under A's vane (along A's rachis by 0.3, to the side by `side`,
/// a little lower), its skin normal rolled 20 degrees about +x, so that its
/// barbs toward A's rachis rise through A's vane.
std::vector<Feather> piercing_pair(float side = 0.15f, int samples = 1) {
  const glm::vec3 y(0, 1, 0);
  const float roll = glm::radians(20.0f);
  const glm::vec3 rolled(0.0f, std::cos(roll), std::sin(roll));
  return {straight_feather(7, glm::vec3(0.0f), tilted(0.0f), y, 1.0f, samples),
          straight_feather(3, glm::vec3(0.3f, -0.005f, side), tilted(0.0f), rolled, 1.0f, samples)};
}

/// n feathers on a unit sphere (a Fibonacci lattice from the north pole down
/// to y = -0.6: the south pole, where every feather would point at the
/// others, is left bare), pointing south and rising `inclination` degrees off
/// the skin, long enough to overlap their neighbours like shingles. With
/// `jitter`, each feather's heading turns up to 25 degrees about its skin
/// normal, its inclination varies by up to half, and its vane rolls up to 15
/// degrees about its rachis (a seeded, platform-independent draw), so that
/// neighbours cross.
std::vector<Feather> sphere_feathers(int n, float inclination, bool jitter = false) {
  const float pi = 3.14159265358979f;
  const float golden = pi * (3.0f - std::sqrt(5.0f));
  const float spacing = std::sqrt(4.0f * pi * 0.79f / float(n));
  const float length = 3.0f * spacing;
  std::mt19937 rng(97);
  auto draw = [&] {  // in [-1, 1), from the raw (specified) engine output
    return jitter ? float(rng() >> 8) * (2.0f / 16777216.0f) - 1.0f : 0.0f;
  };
  std::vector<Feather> v;
  for (int i = 0; i < n; ++i) {
    const float yy = 0.98f - 1.58f * (float(i) + 0.5f) / float(n);
    const float r = std::sqrt(1.0f - yy * yy);
    const float phi = golden * float(i);
    const glm::vec3 normal(r * std::cos(phi), yy, r * std::sin(phi));
    const glm::vec3 south = glm::normalize(glm::vec3(0, -1, 0) - normal * (-normal.y));
    const glm::vec3 east = glm::cross(south, normal);
    const float yaw = glm::radians(25.0f) * draw();
    const glm::vec3 heading = std::cos(yaw) * south + std::sin(yaw) * east;
    const float a = glm::radians(inclination * (1.0f + 0.5f * draw()));
    const glm::vec3 dir = std::cos(a) * heading + std::sin(a) * normal;
    const float roll = glm::radians(15.0f) * draw();
    const glm::vec3 across = glm::cross(heading, normal);
    const glm::vec3 up = std::cos(roll) * normal + std::sin(roll) * across;
    v.push_back(straight_feather(std::uint64_t(i) * 2654435761u, normal, dir, up, length));
  }
  return v;
}

/// `after` is `before` moved only as the solver moves feathers: rachis CVs
/// 1..3 risen along the skin normal (the root fixed), each control barb
/// carried by its root and turned rigidly about it (its root still on the
/// rachis at its parameter, every CV as far from the root as it was).
void expect_solver_moves(const Feather& after, const Feather& before) {
  ASSERT_EQ(after.poses.size(), before.poses.size());
  for (std::size_t i = 0; i < after.poses.size(); ++i) {
    const FeatherPose& a = after.poses[i];
    const FeatherPose& b = before.poses[i];
    EXPECT_EQ(a.rachis[0], b.rachis[0]);
    for (int j = 1; j < 4; ++j) {
      const glm::vec3 d = a.rachis[j] - b.rachis[j];
      const float along = glm::dot(d, b.skin_normal);
      EXPECT_GE(along, 0.0f);
      EXPECT_LE(glm::length(d - along * b.skin_normal), 1e-5f * (1.0f + along));
    }
    for (int s = 0; s < 2; ++s)
      for (int k = 0; k < after.params[s].count; ++k) {
        const float t = after.params[s].t[k];
        const float scale = 1.0f + glm::length(b.barbs[s][k][3] - b.barbs[s][k][0]);
        EXPECT_LE(glm::length((a.barbs[s][k][0] - bezier_eval(a.rachis, t)) -
                              (b.barbs[s][k][0] - bezier_eval(b.rachis, t))),
                  1e-5f * scale);
        for (int j = 1; j < 4; ++j) {
          const float la = glm::length(a.barbs[s][k][j] - a.barbs[s][k][0]);
          const float lb = glm::length(b.barbs[s][k][j] - b.barbs[s][k][0]);
          EXPECT_NEAR(la, lb, 1e-4f * scale);
        }
      }
  }
}

TEST(Interpenetration, DefaultOptionsAreFractionsOfTheMedianBarb) {
  const std::vector<Feather> v = piercing_pair();
  std::vector<float> lengths;
  for (const Feather& f : v)
    for (int s = 0; s < 2; ++s)
      for (int k = 0; k < f.params[s].count; ++k)
        lengths.push_back(bezier_arc_length(f.poses[0].barbs[s][k]));
  std::sort(lengths.begin(), lengths.end());
  const float median = lengths[lengths.size() / 2];
  EXPECT_FLOAT_EQ(median_control_barb_length(v), median);
  const InterpenetrationOptions o = default_options(v);
  EXPECT_FLOAT_EQ(o.gap, kDefaultGapFraction * median);
  EXPECT_FLOAT_EQ(o.reach, kDefaultReachFraction * median);
  EXPECT_EQ(median_control_barb_length({}), 0.0f);
  EXPECT_EQ(default_options({}).gap, 0.0f);
}

TEST(Interpenetration, BothGiveWayAndThePiercingStops) {
  std::vector<Feather> v = piercing_pair();
  const std::vector<Feather> before = v;
  const InterpenetrationOptions o = default_options(v);
  const InterpenetrationStats st = resolve_interpenetration(v, o);
  std::printf("pair: probes %zu close %zu -> %zu moved %zu rounds %d\n", st.probes,
              st.close_before, st.close_after, st.moved, st.rounds);
  ASSERT_GE(st.close_before, 5u);
  EXPECT_EQ(st.close_after, 0u);
  EXPECT_GT(st.moved, 0u);
  // A (on top) rises, B (under) turns barbs down.
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_FALSE(same_bits(v[i], before[i])) << i;
    expect_solver_moves(v[i], before[i]);
  }
  // The expanded barbs no longer pierce.
  const std::size_t pairs_before = count_close_pairs(before);
  const std::size_t pairs_after = count_close_pairs(v);
  std::printf("pair: piercing %zu -> %zu\n", pairs_before, pairs_after);
  EXPECT_GT(pairs_before, 20u);
  EXPECT_EQ(pairs_after, 0u);
}

TEST(Interpenetration, NothingMovesWithoutGapReachOrIterations) {
  std::vector<Feather> v = piercing_pair();
  const std::vector<Feather> before = v;
  InterpenetrationOptions o = default_options(v);
  o.gap = 0.0f;
  EXPECT_EQ(resolve_interpenetration(v, o).moved, 0u);
  o = default_options(v);
  o.reach = std::nanf("");
  EXPECT_EQ(resolve_interpenetration(v, o).moved, 0u);
  o = default_options(v);
  o.iterations = 0;
  const InterpenetrationStats st = resolve_interpenetration(v, o);
  EXPECT_EQ(st.moved, 0u);
  EXPECT_GT(st.close_before, 0u);
  EXPECT_EQ(st.close_after, st.close_before);
  for (std::size_t i = 0; i < v.size(); ++i) EXPECT_TRUE(same_bits(v[i], before[i]));
}

TEST(Interpenetration, LayeringFollowsTheRachisNotTheIds) {
  // The upstream feather lies on top whichever id is smaller: the result is
  // the same geometry.
  std::vector<std::vector<Feather>> results;
  for (std::uint64_t up : {1u, 9u}) {
    std::vector<Feather> v = piercing_pair();
    v[0].id = up;
    v[1].id = 5;
    EXPECT_GT(resolve_interpenetration(v, default_options(v)).moved, 0u);
    results.push_back(v);
  }
  for (std::size_t i = 0; i < 2; ++i)
    EXPECT_EQ(std::memcmp(results[0][i].poses.data(), results[1][i].poses.data(),
                          sizeof(FeatherPose)),
              0)
        << i;
  // Side by side (s == 0 exactly: the roots' offset is perpendicular to
  // both chords), the id decides, so swapping the ids changes the result.
  const glm::vec3 y(0, 1, 0);
  const float roll = glm::radians(20.0f);
  const glm::vec3 rolled(0.0f, std::cos(roll), -std::sin(roll));
  std::vector<Feather> a = {straight_feather(4, glm::vec3(0.0f, 0.0f, 0.15f), tilted(0.0f), y, 1.0f),
                            straight_feather(2, glm::vec3(0.0f), tilted(0.0f), rolled, 1.0f)};
  std::vector<Feather> b = a;
  std::swap(b[0].id, b[1].id);
  resolve_interpenetration(a, default_options(a));
  resolve_interpenetration(b, default_options(b));
  EXPECT_NE(std::memcmp(a[0].poses.data(), b[0].poses.data(), sizeof(FeatherPose)), 0);
}

// A higher layer lies on top whatever the positions: with B's layer above
// A's, B (downstream, under by position) rises over A, and A's barbs turn
// down; the same layers give the result of no layers at all.
TEST(Interpenetration, AHigherLayerLiesOnTop) {
  const std::vector<Feather> before = piercing_pair();
  std::vector<Feather> plain = before, same = before, swapped = before;
  resolve_interpenetration(plain, default_options(plain));
  InterpenetrationOptions o = default_options(same);
  o.layers = {3.0f, 3.0f};
  resolve_interpenetration(same, o);
  for (std::size_t i = 0; i < 2; ++i) EXPECT_TRUE(same_bits(same[i], plain[i])) << i;
  o.layers = {0.0f, 1.0f};
  const InterpenetrationStats st = resolve_interpenetration(swapped, o);
  EXPECT_GT(st.moved, 0u);
  EXPECT_EQ(count_close_pairs(swapped), 0u);
  // B's rachis rose (it is on top now); A's did not.
  const glm::vec3 y(0, 1, 0);
  auto rise = [&](const std::vector<Feather>& v, std::size_t i) {
    return glm::dot(v[i].poses[0].rachis[3] - before[i].poses[0].rachis[3], y);
  };
  EXPECT_GT(rise(swapped, 1), 0.0f);
  EXPECT_LE(rise(swapped, 0), 0.0f);
  EXPECT_GT(rise(plain, 0), 0.0f) << "by position, A is on top";
}

// The caps hold over all rounds: no rachis CV rises more than max_lift of
// its length, no control barb turns more than max_barb_turn.
TEST(Interpenetration, CapsBoundTheLiftAndTheTurn) {
  const std::vector<Feather> before = sphere_feathers(300, 15.0f, true);
  std::vector<Feather> v = before;
  InterpenetrationOptions o = default_options(v);
  o.max_lift = 0.02f;
  o.max_barb_turn = 5.0f;
  resolve_interpenetration(v, o);
  std::vector<Feather> free = before;
  resolve_interpenetration(free, default_options(free));
  float most_lift = 0.0f, free_lift = 0.0f, most_turn = 0.0f;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const FeatherPose& a = before[i].poses[0];
    const FeatherPose& b = v[i].poses[0];
    const float length = bezier_arc_length(a.rachis);
    for (std::size_t j = 1; j < 4; ++j) {
      most_lift = std::max(most_lift, glm::distance(a.rachis[j], b.rachis[j]) / length);
      free_lift = std::max(free_lift, glm::distance(a.rachis[j], free[i].poses[0].rachis[j]) / length);
    }
    for (int side = 0; side < 2; ++side)
      for (int k = 0; k < before[i].params[std::size_t(side)].count; ++k) {
        const Cubic3& p = a.barbs[std::size_t(side)][std::size_t(k)];
        const Cubic3& q = b.barbs[std::size_t(side)][std::size_t(k)];
        // The chord's turn, the rachis's carry taken out.
        const glm::vec3 c0 = p[3] - p[0], c1 = q[3] - q[0];
        const float c = glm::dot(c0, c1) / (glm::length(c0) * glm::length(c1));
        most_turn = std::max(most_turn, glm::degrees(std::acos(std::clamp(c, -1.0f, 1.0f))));
      }
  }
  EXPECT_LE(most_lift, 0.02f * 1.001f + 1e-6f);
  EXPECT_GT(free_lift, 0.02f) << "without the caps the lift is larger";
  EXPECT_LE(most_turn, 5.0f + 0.05f);
}

TEST(Interpenetration, EveryMotionSampleIsSolved) {
  std::vector<Feather> v = piercing_pair(0.15f, 3);
  const std::vector<Feather> before = v;
  const InterpenetrationStats st = resolve_interpenetration(v, default_options(v));
  EXPECT_EQ(st.close_after, 0u);
  for (std::size_t f = 0; f < 2; ++f) {
    for (std::size_t i = 0; i < 3; ++i)
      EXPECT_NE(std::memcmp(&v[f].poses[i], &before[f].poses[i], sizeof(FeatherPose)), 0) << i;
    expect_solver_moves(v[f], before[f]);
  }
  EXPECT_GT(count_close_pairs(before), 0u);
  EXPECT_EQ(count_close_pairs(v), 0u);
}

TEST(Interpenetration, FeatheredSphereStopsPiercing) {
  std::vector<Feather> v = sphere_feathers(600, 15.0f, true);
  const std::vector<Feather> before = v;
  const InterpenetrationStats st = resolve_interpenetration(v, default_options(v));
  const std::size_t pairs_before = count_close_pairs(before);
  const std::size_t pairs_after = count_close_pairs(v);
  std::printf("sphere: probes %zu close %zu -> %zu moved %zu rounds %d; piercing %zu -> %zu\n",
              st.probes, st.close_before, st.close_after, st.moved, st.rounds, pairs_before,
              pairs_after);
  ASSERT_GT(pairs_before, 1000u);
  EXPECT_LE(pairs_after * 20, pairs_before);  // at least 95% fewer
  EXPECT_LT(st.close_after, st.close_before);
  for (std::size_t i = 0; i < v.size(); ++i) expect_solver_moves(v[i], before[i]);
}

TEST(Interpenetration, ConstrainSeesEveryMovedFeatherAfterItsMoves) {
  // The callback runs on moved feathers only, at the sample solved, and what
  // it does stands: here it undoes every move, so nothing ever changes and
  // the rounds run out.
  std::vector<Feather> v = piercing_pair(0.15f, 2);
  const std::vector<Feather> before = v;
  InterpenetrationOptions o = default_options(v);
  o.iterations = 5;
  std::vector<int> calls(2, 0);
  o.constrain = [&](Feather& f, std::size_t sample) {
    ASSERT_LT(sample, 2u);
    ++calls[sample];
    const Feather& original = f.id == before[0].id ? before[0] : before[1];
    f.poses[sample] = original.poses[sample];
  };
  const InterpenetrationStats st = resolve_interpenetration(v, o);
  EXPECT_GT(calls[0], 0);
  EXPECT_GT(calls[1], 0);
  EXPECT_LE(calls[0], 2 * 5);  // at most both feathers, every round
  EXPECT_EQ(st.rounds, 6);
  EXPECT_EQ(st.close_after, st.close_before);  // every round saw the original geometry
  for (std::size_t i = 0; i < v.size(); ++i) EXPECT_TRUE(same_bits(v[i], before[i]));
}

TEST(Interpenetration, CountClosePairsCountsPiercingsOfOtherFeathers) {
  const glm::vec3 y(0, 1, 0), z(0, 0, 1);
  // A feather alone pierces nothing, nor do two lying flat one over the other.
  const std::vector<Feather> one = {straight_feather(1, glm::vec3(0.0f), tilted(0.0f), y, 1.0f)};
  EXPECT_EQ(count_close_pairs(one), 0u);
  std::vector<Feather> layered = {one[0], straight_feather(2, glm::vec3(0.0f, 0.05f, 0.0f),
                                                           tilted(0.0f), y, 1.0f)};
  EXPECT_EQ(count_close_pairs(layered), 0u);
  // A feather standing across another's vane pierces it: its barbs cross
  // the flat one's sheet along a line.
  std::vector<Feather> crossed = {
      one[0], straight_feather(2, glm::vec3(0.5f, -0.3f, -0.1f), glm::vec3(0, 1, 0), z, 0.6f)};
  EXPECT_GT(count_close_pairs(crossed), 10u);
  // The same feathers under one id do not count.
  crossed[1].id = 1;
  EXPECT_EQ(count_close_pairs(crossed), 0u);
  EXPECT_EQ(count_close_pairs({}), 0u);
}

TEST(Interpenetration, CountCoveredCountsSkinPointsUnderAVane) {
  const glm::vec3 y(0, 1, 0);
  const std::vector<Feather> one = {straight_feather(1, glm::vec3(0.0f), tilted(0.0f), y, 1.0f)};
  // Skin points a little under the feather, looking up: along the rachis
  // they see its vane; past its tip and far to its side they do not.
  const std::vector<glm::vec3> under = {{0.3f, -0.1f, 0.0f}, {0.5f, -0.1f, 0.02f},
                                        {0.7f, -0.1f, -0.02f}};
  const std::vector<glm::vec3> bare = {{1.5f, -0.1f, 0.0f}, {0.5f, -0.1f, 2.0f},
                                       {-0.5f, -0.1f, 0.0f}};
  const std::vector<glm::vec3> up(3, y), down(3, -y);
  EXPECT_EQ(count_covered(one, under, up, 0.5f), 3u);
  EXPECT_EQ(count_covered(one, bare, up, 0.5f), 0u);
  // Within reach only, and only looking toward the vane.
  EXPECT_EQ(count_covered(one, under, up, 0.05f), 0u);
  EXPECT_EQ(count_covered(one, under, down, 0.5f), 0u);
  // Nothing to measure.
  EXPECT_EQ(count_covered({}, under, up, 0.5f), 0u);
  EXPECT_EQ(count_covered(one, under, {y}, 0.5f), 0u);
  EXPECT_EQ(count_covered(one, under, up, 0.0f), 0u);
  EXPECT_EQ(count_covered(one, under, up, std::nanf("")), 0u);
}

TEST(Interpenetration, IndependentOfInputOrder) {
  std::vector<Feather> v = sphere_feathers(60, 15.0f, true);
  std::mt19937 rng(11);
  for (int i = 0; i < 10; ++i) v.push_back(test::random_feather(rng, test::uniform_u64(rng), 1));
  std::vector<Feather> a = v;
  const InterpenetrationOptions o = default_options(v);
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
  std::vector<Feather> a = sphere_feathers(300, 15.0f, true), b = a;
  const InterpenetrationOptions o = default_options(a);
  const InterpenetrationStats sa = resolve_interpenetration(a, o);
  const InterpenetrationStats sb = resolve_interpenetration(b, o);
  EXPECT_EQ(sa.close_after, sb.close_after);
  EXPECT_EQ(sa.moved, sb.moved);
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_TRUE(same_bits(a[i], b[i]));
}

TEST(Interpenetration, FarApartFeathersUnchanged) {
  const glm::vec3 y(0, 1, 0);
  std::vector<Feather> v;
  for (int i = 0; i < 20; ++i)
    v.push_back(straight_feather(std::uint64_t(i), glm::vec3(0, 0, 5.0f * float(i)), tilted(10.0f),
                                 y, 1.0f, 2));
  const std::vector<Feather> before = v;
  const InterpenetrationStats st = resolve_interpenetration(v, default_options(v));
  EXPECT_EQ(st.close_before, 0u);
  EXPECT_EQ(st.close_after, 0u);
  EXPECT_EQ(st.moved, 0u);
  // Per feather and sample: 3 on the rachis, 8 on each of the sheet's
  // barbs (sheet_barbs a side: these feathers grow more at full detail).
  const std::size_t barbs = std::size_t(default_options(v).sheet_barbs);
  EXPECT_EQ(st.probes, 20u * 2u * (3u + 2u * barbs * 8u));
  for (std::size_t i = 0; i < v.size(); ++i) EXPECT_TRUE(same_bits(v[i], before[i]));
}

TEST(Interpenetration, FeatherStandingOnItsSkinIsJudgedToo) {
  // A feather standing almost straight up from its skin: its vane, seen along
  // its skin normal, is a sliver (a raster of a row of cells). A flat
  // feather on the same skin lies through it: the crossing is found, and
  // the solve stays valid and reproducible.
  const glm::vec3 y(0, 1, 0);
  const glm::vec3 up = glm::normalize(glm::vec3(0.002f, 1.0f, 0.0f));
  std::vector<Feather> v = {straight_feather(1, glm::vec3(0.0f), tilted(0.0f), y, 1.0f),
                            straight_feather(2, glm::vec3(0.5f, -0.3f, 0.0f), up, y, 0.6f)};
  const std::vector<Feather> before = v;
  const InterpenetrationStats st = resolve_interpenetration(v, default_options(v));
  EXPECT_GT(st.close_before, 0u);
  for (std::size_t i = 0; i < v.size(); ++i) EXPECT_EQ(validate(v[i], 1), "") << i;
  std::vector<Feather> again = before;
  resolve_interpenetration(again, default_options(again));
  for (std::size_t i = 0; i < v.size(); ++i) EXPECT_TRUE(same_bits(v[i], again[i])) << i;
}

TEST(Interpenetration, LargeRandomSetStaysValid) {
  std::mt19937 rng(2024);
  std::vector<Feather> v;
  for (int i = 0; i < 300; ++i) {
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
  InterpenetrationOptions o = default_options(v);
  o.iterations = 8;
  const InterpenetrationStats st = resolve_interpenetration(v, o);
  std::printf("random: probes %zu close %zu -> %zu moved %zu rounds %d\n", st.probes,
              st.close_before, st.close_after, st.moved, st.rounds);
  EXPECT_GT(st.close_before, 0u);
  EXPECT_LT(st.close_after, st.close_before);
  for (std::size_t i = 0; i < v.size(); ++i) {
    EXPECT_EQ(validate(v[i], 2), "") << i;
    expect_solver_moves(v[i], before[i]);
  }
}

}  // namespace
}  // namespace feathers
