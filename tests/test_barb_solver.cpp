// The barb solver keeps control barbs out of the skin, checked against brute
// force signed distance over every triangle.
#include "feathers/solvers/barb_solver.h"

#include "feathers/core/expand.h"

#include "fixtures.h"
#include "skin_shapes.h"

#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include <cmath>
#include <cstring>
#include <random>
#include <vector>

namespace {

using namespace feathers;
using feathers::test::reference_signed_distance;
using feathers::test::uv_sphere;

constexpr float kRadius = 1.0f;

// A unit vector perpendicular to n.
glm::vec3 perpendicular(const glm::vec3& n) {
  const glm::vec3 a = std::fabs(n.x) < 0.9f ? glm::vec3(1, 0, 0) : glm::vec3(0, 1, 0);
  return glm::normalize(glm::cross(n, a));
}

// A feather rooted on a sphere of kRadius at the origin, where the outward
// normal is `facing`. `dip` > 0 points the control barbs (and the end of the
// rachis) into the sphere, < 0 away from it. Two poses, the second turned a
// little about the normal.
Feather feather_on_sphere(const glm::vec3& facing, float dip, float rachis_dip) {
  Feather f;
  f.id = 42;
  const glm::vec3 n = glm::normalize(facing);
  const glm::vec3 root = n * kRadius;
  for (int pose = 0; pose < 2; ++pose) {
    glm::vec3 t = perpendicular(n);
    const glm::vec3 b0 = glm::cross(n, t);
    t = glm::normalize(t + 0.2f * float(pose) * b0);
    const glm::vec3 b = glm::cross(n, t);
    FeatherPose p;
    p.skin_normal = n;
    for (int i = 0; i < 4; ++i)
      p.rachis[std::size_t(i)] = root + 0.01f * n + float(i) * (0.2f * t - rachis_dip * n);
    for (int side = 0; side < 2; ++side) {
      f.params[std::size_t(side)].count = 4;
      const glm::vec3 out = side == kLeft ? -b : b;
      for (int k = 0; k < 4; ++k) {
        f.params[std::size_t(side)].t[std::size_t(k)] = kDefaultControlParams[std::size_t(k)];
        const glm::vec3 at = bezier_de_casteljau(p.rachis, kDefaultControlParams[std::size_t(k)]);
        const glm::vec3 dir = glm::normalize(out + 0.3f * t - dip * n);
        for (int i = 0; i < 4; ++i)
          p.barbs[std::size_t(side)][std::size_t(k)][std::size_t(i)] = at + (0.1f * float(i)) * dir;
      }
    }
    f.poses.push_back(p);
  }
  return f;
}

std::size_t brute_inside_barb_cvs(const Mesh& m, const Feather& f) {
  std::size_t n = 0;
  for (const FeatherPose& p : f.poses)
    for (int s = 0; s < 2; ++s)
      for (int k = 0; k < f.params[std::size_t(s)].count; ++k)
        for (std::size_t i = 1; i < 4; ++i)
          if (feathers::test::convex_margin(m, p.barbs[std::size_t(s)][std::size_t(k)][i]) < 0.0) ++n;
  return n;
}

std::size_t brute_inside_rachis_cvs(const Mesh& m, const Feather& f) {
  std::size_t n = 0;
  for (const FeatherPose& p : f.poses)
    for (std::size_t i = 1; i < 4; ++i)
      if (feathers::test::convex_margin(m, p.rachis[i]) < 0.0) ++n;
  return n;
}

// Whether two feathers' poses are the same, bit for bit.
bool same_poses(const Feather& a, const Feather& b) {
  return a.poses.size() == b.poses.size() &&
         std::memcmp(a.poses.data(), b.poses.data(), sizeof(FeatherPose) * a.poses.size()) == 0;
}

class BarbSolverFacing : public ::testing::TestWithParam<glm::vec3> {};

TEST_P(BarbSolverFacing, PushesBarbsGrownIntoTheSkinOut) {
  const Mesh m = uv_sphere(kRadius, 48, 24);
  const SkinQuery skin(m, m.points, vertex_normals(m, m.points));
  const float offset = 0.02f;
  const Feather before = feather_on_sphere(GetParam(), 0.8f, 0.1f);
  const std::size_t inside_before = brute_inside_barb_cvs(m, before);
  const std::size_t rachis_inside = brute_inside_rachis_cvs(m, before);
  ASSERT_GT(inside_before, 20u);
  ASSERT_GT(rachis_inside, 0u);
  EXPECT_EQ(count_cvs_inside(before, skin), inside_before);

  Feather f = before;
  const BarbSolverStats stats = solve_barbs(f, skin, offset);

  std::size_t moved = 0;
  for (std::size_t pose = 0; pose < f.poses.size(); ++pose) {
    const FeatherPose& a = before.poses[pose];
    const FeatherPose& b = f.poses[pose];
    EXPECT_EQ(std::memcmp(&a.rachis, &b.rachis, sizeof(Cubic3)), 0);
    EXPECT_EQ(a.skin_normal, b.skin_normal);
    for (std::size_t s = 0; s < 2; ++s)
      for (std::size_t k = 0; k < 4; ++k) {
        EXPECT_EQ(std::memcmp(&a.barbs[s][k][0], &b.barbs[s][k][0], sizeof(glm::vec3)), 0);
        for (std::size_t i = 1; i < 4; ++i) {
          const double sd = reference_signed_distance(m, b.barbs[s][k][i]);
          EXPECT_GE(sd, offset - 1e-6) << pose << " " << s << " " << k << " " << i;
          if (a.barbs[s][k][i] != b.barbs[s][k][i]) ++moved;
        }
      }
  }
  EXPECT_EQ(stats.cvs, 2u * 2u * 4u * 3u);
  EXPECT_EQ(stats.inside_before, inside_before);
  EXPECT_EQ(stats.inside_after, 0u);
  EXPECT_EQ(count_cvs_inside(f, skin), 0u);
  EXPECT_EQ(stats.moved, moved);
  EXPECT_GE(stats.moved, stats.inside_before);
  EXPECT_EQ(stats.rachis_cvs, 2u * 3u);
  EXPECT_EQ(stats.rachis_inside, rachis_inside);

  // Solved once, a second pass changes nothing.
  Feather again = f;
  const BarbSolverStats second = solve_barbs(again, skin, offset);
  EXPECT_EQ(second.moved, 0u);
  EXPECT_TRUE(same_poses(again, f));
}

TEST_P(BarbSolverFacing, LeavesAFeatherOutsideUntouched) {
  const Mesh m = uv_sphere(kRadius, 48, 24);
  const SkinQuery skin(m, m.points, vertex_normals(m, m.points));
  const Feather before = feather_on_sphere(GetParam(), -0.5f, -0.2f);
  Feather f = before;
  const BarbSolverStats stats = solve_barbs(f, skin, 0.005f);
  EXPECT_TRUE(same_poses(f, before));
  EXPECT_EQ(stats.cvs, 48u);
  EXPECT_EQ(stats.inside_before, 0u);
  EXPECT_EQ(stats.inside_after, 0u);
  EXPECT_EQ(stats.moved, 0u);
  EXPECT_EQ(stats.rachis_inside, 0u);
}

INSTANTIATE_TEST_SUITE_P(Facings, BarbSolverFacing,
                         ::testing::Values(glm::vec3(-1, 0, 0), glm::vec3(0, 1, 0), glm::vec3(0, 0, -1),
                                           glm::vec3(0.6f, -0.48f, 0.64f)));

// A skin of two closed spheres through each other (A at the origin, B at
// (1.2, 0, 0)), and feathers rooted on A beside where they meet, whose
// barbs dip into A where B's surface, inside A, is the nearest: every CV
// ends outside both, at least the offset from the skin.
class BarbSolverShells : public ::testing::TestWithParam<glm::vec3> {};

TEST_P(BarbSolverShells, PushesBarbsOutOfOverlappingShells) {
  const Mesh a = uv_sphere(kRadius, 48, 24), b = uv_sphere(kRadius, 48, 24, glm::vec3(1.2f, 0.0f, 0.0f));
  const Mesh m = feathers::test::merged({a, b});
  const SkinQuery skin(m, m.points, vertex_normals(m, m.points));
  ASSERT_EQ(skin.shell_count(), 2u);
  const float offset = 0.02f;
  const Feather before = feather_on_sphere(GetParam(), 0.8f, 0.1f);
  auto in_either = [&](const glm::vec3& p) {
    return feathers::test::convex_margin(a, p) < 0.0 || feathers::test::convex_margin(b, p) < 0.0;
  };
  std::size_t inside_before = 0, nearest_elsewhere = 0;
  for (const FeatherPose& p : before.poses)
    for (std::size_t s = 0; s < 2; ++s)
      for (std::size_t k = 0; k < 4; ++k)
        for (std::size_t i = 1; i < 4; ++i) {
          const glm::vec3 cv = p.barbs[s][k][i];
          if (!in_either(cv)) continue;
          ++inside_before;
          // Inside A alone, nearest to B's surface.
          if (feathers::test::convex_margin(b, cv) > 0.0 && skin.shell(skin.closest(cv).triangle) == 1)
            ++nearest_elsewhere;
        }
  ASSERT_GT(inside_before, 10u);
  ASSERT_GT(nearest_elsewhere, 0u) << "the case that needs the shells told apart";
  EXPECT_EQ(count_cvs_inside(before, skin), inside_before);

  Feather f = before;
  const BarbSolverStats stats = solve_barbs(f, skin, offset);
  EXPECT_EQ(stats.inside_before, inside_before);
  EXPECT_EQ(stats.inside_after, 0u);
  EXPECT_EQ(count_cvs_inside(f, skin), 0u);
  for (const FeatherPose& p : f.poses)
    for (std::size_t s = 0; s < 2; ++s)
      for (std::size_t k = 0; k < 4; ++k)
        for (std::size_t i = 1; i < 4; ++i) {
          const glm::vec3 cv = p.barbs[s][k][i];
          EXPECT_FALSE(in_either(cv)) << s << " " << k << " " << i;
          EXPECT_GE(feathers::test::reference_closest(m, cv).distance, offset - 1e-6) << s << " " << k << " " << i;
        }
}

INSTANTIATE_TEST_SUITE_P(BesideTheSeam, BarbSolverShells,
                         ::testing::Values(glm::vec3(0.5f, 0.866f, 0.0f), glm::vec3(0.5f, 0.0f, 0.866f),
                                           glm::vec3(0.45f, -0.6f, 0.66f)));

// On a flat face, the part of a barb past a pushed CV moves rigidly with it.
TEST(BarbSolver, CarriesTheOuterBarbWithAPushedCv) {
  const Mesh m = feathers::test::grid_cube(1.0f, 8);
  const SkinQuery skin(m, m.points, vertex_normals(m, m.points));
  Feather f;
  f.params[0].count = 2;
  f.params[0].t = {0.2f, 1.0f};
  f.params[1].count = 2;
  f.params[1].t = {0.2f, 1.0f};
  FeatherPose p;
  p.skin_normal = {0, 0, 1};
  p.rachis = {glm::vec3(0.0f, 0.0f, 1.01f), glm::vec3(0.1f, 0.0f, 1.05f), glm::vec3(0.2f, 0.0f, 1.1f),
              glm::vec3(0.3f, 0.0f, 1.1f)};
  for (auto& side : p.barbs)
    for (auto& barb : side)
      barb = {glm::vec3(0.05f, 0.0f, 1.01f), glm::vec3(0.1f, 0.05f, 0.98f), glm::vec3(0.15f, 0.1f, 1.03f),
              glm::vec3(0.2f, 0.15f, 1.2f)};
  f.poses.push_back(p);
  const Feather before = f;
  const float offset = 0.01f;
  const BarbSolverStats stats = solve_barbs(f, skin, offset);
  EXPECT_EQ(stats.inside_before, 4u);  // CV 1 of each control barb
  EXPECT_EQ(stats.moved, 12u);         // and the CVs past it, carried
  for (std::size_t s = 0; s < 2; ++s)
    for (std::size_t k = 0; k < 2; ++k) {
      const Cubic3& a = before.poses[0].barbs[s][k];
      const Cubic3& b = f.poses[0].barbs[s][k];
      EXPECT_EQ(b[0], a[0]);
      EXPECT_NEAR(b[1].z, 1.0f + offset, 1e-5f);
      EXPECT_NEAR(b[1].x, a[1].x, 1e-6f);
      EXPECT_NEAR(b[1].y, a[1].y, 1e-6f);
      EXPECT_LT(glm::length((b[2] - b[1]) - (a[2] - a[1])), 1e-5f);
      EXPECT_LT(glm::length((b[3] - b[2]) - (a[3] - a[2])), 1e-5f);
    }
}

void expect_same_stats(const BarbSolverStats& a, const BarbSolverStats& b) {
  EXPECT_EQ(a.cvs, b.cvs);
  EXPECT_EQ(a.inside_before, b.inside_before);
  EXPECT_EQ(a.inside_after, b.inside_after);
  EXPECT_EQ(a.moved, b.moved);
  EXPECT_EQ(a.rachis_cvs, b.rachis_cvs);
  EXPECT_EQ(a.rachis_inside, b.rachis_inside);
}

// A memo changes no result: a solve with it gives, bit for bit, what a solve
// without it gives, after some barbs moved into the skin and with another
// offset; and it is read: a CV where it was left is not queried again.
TEST(BarbSolver, MemoOfTheLastSolveChangesNoResult) {
  const Mesh m = uv_sphere(kRadius, 48, 24);
  const SkinQuery skin(m, m.points, vertex_normals(m, m.points));
  const float offset = 0.02f;
  Feather f = feather_on_sphere({0.6f, -0.48f, 0.64f}, 0.8f, 0.1f);
  std::vector<BarbSolverMemo> memo(f.poses.size());

  Feather plain = f;
  const BarbSolverStats first = solve_barbs(f, skin, offset, memo.data());
  expect_same_stats(first, solve_barbs(plain, skin, offset));
  EXPECT_TRUE(same_poses(f, plain));
  ASSERT_GT(first.inside_before, 0u);
  EXPECT_TRUE(memo[0].valid && memo[1].valid);

  // Two barbs of the first pose turned back into the skin, one of the
  // second pose's rachis CVs moved: solved again, with and without.
  const glm::vec3 n = glm::normalize(glm::vec3(0.6f, -0.48f, 0.64f));
  for (int k : {1, 3})
    for (std::size_t i = 2; i < 4; ++i) f.poses[0].barbs[0][std::size_t(k)][i] -= 0.3f * n;
  f.poses[1].rachis[2] += 0.01f * n;
  plain = f;
  const BarbSolverStats second = solve_barbs(f, skin, offset, memo.data());
  expect_same_stats(second, solve_barbs(plain, skin, offset));
  EXPECT_TRUE(same_poses(f, plain));
  EXPECT_GT(second.moved, 0u);

  // Another offset: the memo starts afresh.
  plain = f;
  expect_same_stats(solve_barbs(f, skin, 0.05f, memo.data()), solve_barbs(plain, skin, 0.05f));
  EXPECT_TRUE(same_poses(f, plain));
  EXPECT_EQ(memo[0].offset, 0.05f);

  // It is read: told that a CV where it was left lies inside, settled, a
  // solve of the same offset believes it (and a solve of another does not).
  memo[0].state[1][0][2] = BarbSolverMemo::kInside | BarbSolverMemo::kSettled;
  Feather g = f;
  EXPECT_EQ(solve_barbs(g, skin, 0.05f, memo.data()).inside_before, 1u);
  memo[0].state[1][0][2] = BarbSolverMemo::kInside | BarbSolverMemo::kSettled;
  g = f;
  EXPECT_EQ(solve_barbs(g, skin, 0.04f, memo.data()).inside_before, 0u);
}

TEST(BarbSolver, RefusesANonFiniteOffset) {
  const Mesh m = uv_sphere(kRadius, 8, 4);
  const SkinQuery skin(m, m.points, vertex_normals(m, m.points));
  Feather f = feather_on_sphere({0, 1, 0}, 0.5f, 0.0f);
  EXPECT_THROW(solve_barbs(f, skin, std::nanf("")), std::invalid_argument);
}


// ------------------------------------------------------ solve_emitted ---

// Every CV feather_detail emits for f at full detail (rachis CVs 1..3 and
// every barb CV but its root), inside the convex mesh m, by brute force:
// the reference the solver is held to.
std::size_t brute_emitted_inside(const Mesh& m, const Feather& f, int segments) {
  FeatherSet set;
  set.feathers = {f};
  set.times.resize(f.poses.size());
  for (std::size_t i = 0; i < set.times.size(); ++i) set.times[i] = float(i);
  ExpandOptions o;
  o.barb_segments = segments;
  Expansion ex;
  expand(set, control_bound(set), 1e38f, ex, o);
  std::size_t n = 0;
  const int nv = ex.barbs.vertices_per_curve();
  for (std::size_t k = 0; k < ex.barbs.P.size(); ++k) {
    const std::vector<float>& R = ex.rachis.P[k];
    for (std::size_t i = 1; i < 4; ++i)
      if (feathers::test::convex_margin(m, {R[3 * i], R[3 * i + 1], R[3 * i + 2]}) < 0.0) ++n;
    const std::vector<float>& P = ex.barbs.P[k];
    for (int c = 0; c < ex.barbs.curves; ++c)
      for (int j = 1; j < nv; ++j) {
        const float* q = &P[(std::size_t(c) * std::size_t(nv) + std::size_t(j)) * 3];
        if (feathers::test::convex_margin(m, {q[0], q[1], q[2]}) < 0.0) ++n;
      }
  }
  return n;
}

// A feather on the sphere whose control barbs lie outside, but whose barbs
// between them, swept over the curved skin, dip into it: the long gap
// between control barbs at 0.3 and 0.8 and barbs that hug the sphere.
Feather hugging_feather(const glm::vec3& facing) {
  Feather f = feather_on_sphere(facing, 0.0f, 0.0f);
  f.barb_density = 60.0f;
  const glm::vec3 n = glm::normalize(facing);
  for (FeatherPose& p : f.poses) {
    // The rachis along a great circle, 0.02 above the sphere.
    const glm::vec3 t = glm::normalize(p.rachis[3] - p.rachis[0]);
    for (int i = 0; i < 4; ++i) {
      const float a = 0.25f * float(i);
      p.rachis[std::size_t(i)] = (kRadius + 0.02f) * (std::cos(a) * n + std::sin(a) * t);
    }
    for (int side = 0; side < 2; ++side)
      for (int k = 0; k < 4; ++k) {
        const float tk = f.params[std::size_t(side)].t[std::size_t(k)];
        const glm::vec3 at = bezier_de_casteljau(p.rachis, tk);
        const glm::vec3 up = glm::normalize(at);
        const glm::vec3 across = glm::normalize(glm::cross(up, t)) * (side == kLeft ? -1.0f : 1.0f);
        // A barb along a circle of the sphere, its CVs 0.005 outside.
        for (int i = 0; i < 4; ++i) {
          const float b = 0.12f * float(i);
          p.barbs[std::size_t(side)][std::size_t(k)][std::size_t(i)] =
              i == 0 ? at : (kRadius + 0.005f) * (std::cos(b) * up + std::sin(b) * across);
        }
      }
  }
  return f;
}

TEST(EmittedSolver, KeepsEveryEmittedCvOutsideTheSkin) {
  const Mesh m = uv_sphere(kRadius, 64, 32);
  const SkinQuery skin(m, m.points, vertex_normals(m, m.points));
  const SkinQuery skins[2] = {SkinQuery(m, m.points, vertex_normals(m, m.points)),
                              SkinQuery(m, m.points, vertex_normals(m, m.points))};
  for (const glm::vec3 facing : {glm::vec3(0, 1, 0), glm::vec3(0.3f, -0.5f, 0.8f)}) {
    for (int segments : {1, 4}) {
      // Split into 4 segments, barbs that hug the sphere pass into it between
      // CVs that lie outside; as 4 CVs, barbs grown into the sphere.
      const Feather f =
          segments == 4 ? hugging_feather(facing) : feather_on_sphere(facing, 0.8f, 0.0f);
      if (segments == 4) {
        EXPECT_EQ(brute_inside_barb_cvs(m, f), 0u) << "the control barbs are outside";
      }
      Feather g = f;
      g.barb_density = 60.0f;
      ASSERT_EQ(validate(g, 2), "");
      const std::size_t before = brute_emitted_inside(m, g, segments);
      ASSERT_GT(before, 20u) << "segments " << segments;
      EXPECT_EQ(count_emitted_inside(g, skins, 2, segments == 4), before);
      const EmittedSolverStats st = solve_emitted(g, skins, 2, 0.01f, segments == 4);
      EXPECT_EQ(st.inside_before, before);
      EXPECT_EQ(st.inside_after, 0u);
      EXPECT_GT(st.rounds, 0);
      EXPECT_EQ(brute_emitted_inside(m, g, segments), 0u) << "segments " << segments;
      EXPECT_LT(st.queries, st.cvs * std::size_t(st.rounds + 1)) << "some CVs were certified";
      EXPECT_EQ(validate(g, 2), "");
      // The barbs stay rooted where they were and nothing moves sideways
      // far: the control barbs only rose.
      for (std::size_t k = 0; k < 2; ++k)
        for (int side = 0; side < 2; ++side)
          for (int b = 0; b < 4; ++b) {
            const Cubic3& was = f.poses[k].barbs[std::size_t(side)][std::size_t(b)];
            const Cubic3& now = g.poses[k].barbs[std::size_t(side)][std::size_t(b)];
            EXPECT_EQ(was[0], now[0]);
            if (segments == 4) {  // barbs 0.005 outside, dipping a little between CVs
              for (std::size_t i = 1; i < 4; ++i) EXPECT_LT(glm::distance(was[i], now[i]), 0.05f);
            }
          }
      // Solved once, solved again it stays as it is.
      Feather again = g;
      const EmittedSolverStats second = solve_emitted(again, skins, 2, 0.01f, segments == 4);
      EXPECT_EQ(second.inside_before, 0u);
      EXPECT_EQ(second.rounds, 0);
      EXPECT_TRUE(same_poses(again, g));
    }
  }
}

TEST(EmittedSolver, PushesTheRachisOutAndKeepsBarbsRootedOnIt) {
  const Mesh m = uv_sphere(kRadius, 48, 24);
  const SkinQuery skins[2] = {SkinQuery(m, m.points, vertex_normals(m, m.points)),
                              SkinQuery(m, m.points, vertex_normals(m, m.points))};
  Feather f = feather_on_sphere({0, 1, 0}, -0.5f, 0.1f);  // the rachis dives, the barbs rise
  f.barb_density = 40.0f;
  ASSERT_GT(brute_inside_rachis_cvs(m, f), 0u);
  const EmittedSolverStats st = solve_emitted(f, skins, 2, 0.02f, false);
  EXPECT_GT(st.inside_before, 0u);
  EXPECT_EQ(st.inside_after, 0u);
  EXPECT_EQ(brute_inside_rachis_cvs(m, f), 0u);
  EXPECT_EQ(brute_emitted_inside(m, f, 1), 0u);
  for (const FeatherPose& p : f.poses)
    for (int side = 0; side < 2; ++side)
      for (int k = 0; k < 4; ++k) {
        const float t = f.params[std::size_t(side)].t[std::size_t(k)];
        EXPECT_LT(glm::distance(p.barbs[std::size_t(side)][std::size_t(k)][0],
                                bezier_de_casteljau(p.rachis, t)),
                  1e-5f);
      }
}

TEST(EmittedSolver, ALoneSampleLeavesTheOthersAndAFeatherOutsideIsUntouched) {
  const Mesh m = uv_sphere(kRadius, 48, 24);
  const SkinQuery skins[2] = {SkinQuery(m, m.points, vertex_normals(m, m.points)),
                              SkinQuery(m, m.points, vertex_normals(m, m.points))};
  Feather f = feather_on_sphere({0, 0, 1}, 0.8f, 0.0f);
  f.barb_density = 40.0f;
  const Feather before = f;
  const EmittedSolverStats st = solve_emitted(f, skins, 2, 0.01f, false, 1);
  EXPECT_GT(st.inside_before, 0u);
  EXPECT_EQ(std::memcmp(&f.poses[0], &before.poses[0], sizeof(FeatherPose)), 0);
  EXPECT_NE(std::memcmp(&f.poses[1], &before.poses[1], sizeof(FeatherPose)), 0);
  // A sparse solve examines fewer CVs.
  Feather s = before;
  EXPECT_LT(solve_emitted(s, skins, 2, 0.01f, false, -1, 6).cvs, st.cvs * 2);

  Feather out = feather_on_sphere({1, 0, 0}, -0.5f, -0.2f);
  out.barb_density = 30.0f;
  const Feather kept = out;
  const EmittedSolverStats none = solve_emitted(out, skins, 2, 0.01f, true);
  EXPECT_EQ(none.inside_before, 0u);
  EXPECT_EQ(none.rounds, 0);
  EXPECT_TRUE(same_poses(out, kept));
  EXPECT_THROW(solve_emitted(out, skins, 1, 0.01f, false), std::invalid_argument);
  EXPECT_THROW(solve_emitted(out, skins, 2, std::nanf(""), false), std::invalid_argument);
}

// Random feathers around the sphere: the solver's count is the brute-force
// count, and what it leaves inside is nothing.
TEST(EmittedSolver, RandomFeathersMatchBruteForce) {
  const Mesh m = uv_sphere(kRadius, 48, 24);
  const SkinQuery skins[2] = {SkinQuery(m, m.points, vertex_normals(m, m.points)),
                              SkinQuery(m, m.points, vertex_normals(m, m.points))};
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  for (int n = 0; n < 12; ++n) {
    const glm::vec3 facing(u(rng), u(rng), u(rng));
    if (glm::length(facing) < 0.1f) continue;
    Feather f = feather_on_sphere(facing, 0.5f * u(rng), 0.1f * u(rng));
    f.barb_density = 20.0f + 20.0f * (u(rng) + 1.0f);
    const bool split = n % 2 == 1;
    EXPECT_EQ(count_emitted_inside(f, skins, 2, split), brute_emitted_inside(m, f, split ? 4 : 1))
        << n;
    solve_emitted(f, skins, 2, 0.02f, split);
    EXPECT_EQ(brute_emitted_inside(m, f, split ? 4 : 1), 0u) << n;
  }
}

}  // namespace
