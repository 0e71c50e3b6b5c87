// SkinQuery against brute force over all triangles and against analytic
// inside-ness of a sphere and a cube, and skins of several overlapping
// shells against analytic inside-ness and ray parity per shell.
#include "feathers/solvers/skin_query.h"

#include "fixtures.h"
#include "skin_shapes.h"

#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <thread>
#include <vector>

namespace {

using namespace feathers;
using feathers::test::convex_margin;
using feathers::test::grid_cube;
using feathers::test::merged;
using feathers::test::moved;
using feathers::test::reference_closest;
using feathers::test::uv_sphere;

SkinQuery make_query(const Mesh& m, SkinQuery::Build build = SkinQuery::Build::kRefittable) {
  return SkinQuery(m, m.points, vertex_normals(m, m.points), build);
}

// Random points near the surface (within 0.05), far from it and inside.
std::vector<glm::vec3> sample_points(std::mt19937& rng, float size, int count) {
  std::vector<glm::vec3> pts;
  for (int i = 0; i < count; ++i) {
    const glm::vec3 dir = feathers::test::random_unit(rng);
    switch (i % 3) {
      case 0: pts.push_back(dir * (size + feathers::test::uniform(rng, -0.05f, 0.05f))); break;
      case 1: pts.push_back(dir * feathers::test::uniform(rng, 2.0f * size, 10.0f * size)); break;
      default: pts.push_back(dir * feathers::test::uniform(rng, 0.0f, size)); break;
    }
  }
  return pts;
}

void expect_matches_brute_force(const Mesh& m, const SkinQuery& q, const std::vector<glm::vec3>& pts) {
  for (const glm::vec3& p : pts) {
    const ClosestHit h = q.closest(p);
    const feathers::test::Reference r = reference_closest(m, p);
    const double tol = 1e-5 * (1.0 + r.distance);
    ASSERT_NEAR(h.distance, r.distance, tol) << p.x << " " << p.y << " " << p.z;
    EXPECT_NEAR(glm::length(p - h.point), h.distance, tol);
    // The point is on its triangle at its barycentrics.
    ASSERT_GE(h.triangle, 0);
    const glm::ivec3 t = m.triangles[std::size_t(h.triangle)];
    EXPECT_NEAR(h.barycentric.x + h.barycentric.y + h.barycentric.z, 1.0f, 1e-5f);
    EXPECT_GE(std::min({h.barycentric.x, h.barycentric.y, h.barycentric.z}), -1e-6f);
    const glm::vec3 on = h.barycentric.x * m.points[std::size_t(t.x)] +
                         h.barycentric.y * m.points[std::size_t(t.y)] +
                         h.barycentric.z * m.points[std::size_t(t.z)];
    EXPECT_LT(glm::length(on - h.point), 1e-5f);
    EXPECT_NEAR(glm::length(h.normal), 1.0f, 1e-5f);
    // Unless two triangles tie, the closest point is the reference's.
    if (r.distance > 1e-3) {
      EXPECT_LT(glm::length(glm::dvec3(h.point) - r.point), 1e-3 * (1.0 + r.distance));
    }
  }
}

TEST(SkinQueryClosest, SphereMatchesBruteForce) {
  const Mesh m = uv_sphere(1.0f, 24, 12);
  const SkinQuery q = make_query(m);
  EXPECT_TRUE(q.closed());
  EXPECT_EQ(q.triangle_count(), m.triangles.size());
  std::mt19937 rng(7);
  expect_matches_brute_force(m, q, sample_points(rng, 1.0f, 3000));
}

TEST(SkinQueryClosest, CubeMatchesBruteForce) {
  const Mesh m = grid_cube(1.0f, 3);
  const SkinQuery q = make_query(m, SkinQuery::Build::kFresh);
  EXPECT_TRUE(q.closed());
  std::mt19937 rng(11);
  expect_matches_brute_force(m, q, sample_points(rng, 1.2f, 3000));
}

TEST(SkinQueryClosest, SmoothNormalOfASphereIsRadial) {
  const Mesh m = uv_sphere(2.0f, 64, 32);
  const SkinQuery q = make_query(m);
  std::mt19937 rng(3);
  for (int i = 0; i < 500; ++i) {
    const glm::vec3 d = feathers::test::random_unit(rng);
    const ClosestHit h = q.closest(d * feathers::test::uniform(rng, 0.5f, 4.0f));
    EXPECT_GT(glm::dot(h.normal, glm::normalize(h.point)), 0.999f);
  }
}

TEST(SkinQueryInside, SphereAgainstAnalyticAndPolyhedron) {
  const float r = 1.5f;
  const Mesh m = uv_sphere(r, 32, 16);
  const SkinQuery q = make_query(m);
  std::mt19937 rng(5);
  int checked = 0;
  for (int i = 0; i < 4000; ++i) {
    const glm::vec3 p = feathers::test::random_unit(rng) * feathers::test::uniform(rng, 0.0f, 2.0f * r);
    const float len = glm::length(p);
    // Away from the band between the inscribed polyhedron and the sphere,
    // the analytic sphere decides.
    if (len < 0.98f * r) {
      EXPECT_TRUE(q.inside(p)) << len;
    }
    if (len > 1.001f * r) {
      EXPECT_FALSE(q.inside(p)) << len;
    }
    const double margin = convex_margin(m, p);
    if (std::fabs(margin) > 1e-6) {
      EXPECT_EQ(q.inside(p), margin < 0.0);
      EXPECT_NEAR(q.signed_distance(p), margin < 0.0 ? -reference_closest(m, p).distance
                                                     : reference_closest(m, p).distance,
                  1e-5);
      ++checked;
    }
  }
  EXPECT_GT(checked, 3900);
}

// Points a hair off faces, edges and vertices of the polyhedron, in random
// directions: the reference is the half-space test of the convex mesh.
TEST(SkinQueryInside, SphereNearFacesEdgesAndVertices) {
  const Mesh m = uv_sphere(1.0f, 20, 10);
  const SkinQuery q = make_query(m);
  std::mt19937 rng(9);
  int checked = 0;
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    const glm::ivec3 tri = m.triangles[t];
    const glm::vec3 a = m.points[std::size_t(tri.x)], b = m.points[std::size_t(tri.y)],
                    c = m.points[std::size_t(tri.z)];
    const glm::vec3 sites[3] = {(a + b + c) / 3.0f, 0.5f * (a + b), a};
    for (const glm::vec3& s : sites)
      for (float eps : {1e-4f, 1e-3f, 1e-2f})
        for (int k = 0; k < 2; ++k) {
          const glm::vec3 p = s + eps * feathers::test::random_unit(rng);
          const double margin = convex_margin(m, p);
          if (std::fabs(margin) < 1e-6) continue;
          EXPECT_EQ(q.inside(p), margin < 0.0) << t << " " << eps;
          ++checked;
        }
  }
  EXPECT_GT(checked, int(m.triangles.size()) * 15);
}

TEST(SkinQueryInside, CubeAgainstAnalyticNearFacesEdgesAndVertices) {
  const Mesh m = grid_cube(1.0f, 4);
  const SkinQuery q = make_query(m);
  std::mt19937 rng(13);
  auto analytic = [](const glm::vec3& p) {
    return std::max({std::fabs(p.x), std::fabs(p.y), std::fabs(p.z)}) < 1.0f;
  };
  int checked = 0;
  auto check = [&](const glm::vec3& p) {
    EXPECT_EQ(q.inside(p), analytic(p)) << p.x << " " << p.y << " " << p.z;
    ++checked;
  };
  for (int i = 0; i < 3000; ++i) {
    const float e = std::pow(10.0f, feathers::test::uniform(rng, -4.0f, -1.0f));
    auto jitter = [&] { return 1.0f + (feathers::test::coin(rng) ? e : -e) * feathers::test::uniform(rng, 0.1f, 1.0f); };
    auto sign = [&] { return feathers::test::coin(rng) ? 1.0f : -1.0f; };
    const float free_coord = feathers::test::uniform(rng, -0.99f, 0.99f);
    // Near a vertex, an edge, a face; anywhere in and around.
    check({sign() * jitter(), sign() * jitter(), sign() * jitter()});
    check({sign() * jitter(), sign() * jitter(), free_coord});
    check({free_coord, sign() * jitter(), feathers::test::uniform(rng, -0.99f, 0.99f)});
    check(feathers::test::random_point(rng, 2.0f));
  }
  EXPECT_EQ(checked, 12000);
  // Exactly on the surface is not inside; the centre is.
  EXPECT_FALSE(q.inside({1.0f, 0.3f, -0.2f}));
  EXPECT_FALSE(q.inside({1.0f, 1.0f, 1.0f}));
  EXPECT_TRUE(q.inside({0.0f, 0.0f, 0.0f}));
  EXPECT_FLOAT_EQ(q.signed_distance({0.0f, 0.0f, 0.0f}), -1.0f);
  EXPECT_FLOAT_EQ(q.signed_distance({2.0f, 0.0f, 0.0f}), 1.0f);
  EXPECT_NEAR(q.signed_distance({2.0f, 2.0f, 2.0f}), std::sqrt(3.0f), 1e-6f);
}

// A concave solid (an L of three voxels and a step on top), where the smooth
// normal misleads near the inner edges and corners and the pseudonormals do not.
TEST(SkinQueryInside, ConcaveVoxelsAgainstAnalytic) {
  const std::vector<glm::ivec3> voxels = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  const Mesh m = feathers::test::voxel_mesh(voxels);
  const SkinQuery q = make_query(m);
  ASSERT_TRUE(q.closed());
  auto analytic = [&](const glm::vec3& p) {
    for (const glm::ivec3& v : voxels)
      if (p.x > float(v.x) && p.x < float(v.x + 1) && p.y > float(v.y) && p.y < float(v.y + 1) &&
          p.z > float(v.z) && p.z < float(v.z + 1))
        return true;
    // On an inner face between two voxels.
    for (const glm::ivec3& v : voxels)
      if (p.x >= float(v.x) && p.x <= float(v.x + 1) && p.y >= float(v.y) && p.y <= float(v.y + 1) &&
          p.z >= float(v.z) && p.z <= float(v.z + 1)) {
        bool boundary = false;
        for (int k = 0; k < 3; ++k)
          if (p[k] == float(v[k]) || p[k] == float(v[k] + 1)) boundary = true;
        if (!boundary) return true;
      }
    return false;
  };
  std::mt19937 rng(29);
  int checked = 0;
  for (int i = 0; i < 6000; ++i) {
    // Near a lattice point, a lattice edge, or anywhere around.
    const glm::vec3 lattice(float(feathers::test::uniform_int(rng, 0, 2)), float(feathers::test::uniform_int(rng, 0, 2)),
                            float(feathers::test::uniform_int(rng, 0, 2)));
    const float e = std::pow(10.0f, feathers::test::uniform(rng, -4.0f, -1.0f));
    glm::vec3 p;
    switch (i % 3) {
      case 0: p = lattice + e * feathers::test::random_unit(rng); break;
      case 1: {
        p = lattice + e * feathers::test::random_unit(rng);
        p[feathers::test::uniform_int(rng, 0, 2)] += feathers::test::uniform(rng, 0.02f, 0.98f);
        break;
      }
      default: p = feathers::test::random_point(rng, 1.5f) + glm::vec3(1.0f); break;
    }
    // Skip points within rounding of a lattice plane.
    bool on_plane = false;
    for (int k = 0; k < 3; ++k) on_plane |= std::fabs(p[k] - std::round(p[k])) < 1e-6f;
    if (on_plane) continue;
    EXPECT_EQ(q.inside(p), analytic(p)) << p.x << " " << p.y << " " << p.z;
    ++checked;
  }
  EXPECT_GT(checked, 5900);
  std::mt19937 rng2(31);
  std::vector<glm::vec3> pts;
  for (int i = 0; i < 1000; ++i) pts.push_back(feathers::test::random_point(rng2, 1.5f) + glm::vec3(1.0f));
  expect_matches_brute_force(m, q, pts);
}

TEST(SkinQueryInside, OpenMeshFallsBackToTheSmoothNormal) {
  Mesh m = uv_sphere(1.0f, 16, 8);
  m.triangles.resize(m.triangles.size() - 16);  // no south cap
  const SkinQuery q = SkinQuery(m, m.points, vertex_normals(m, m.points));
  EXPECT_FALSE(q.closed());
  EXPECT_TRUE(q.inside({0.0f, 0.5f, 0.0f}));
  EXPECT_FALSE(q.inside({0.0f, 1.5f, 0.0f}));
  EXPECT_FALSE(q.inside({1.2f, -0.8f, 0.0f}));
}

TEST(SkinQuery, SameAnswersFromEveryBvhAndFourThreads) {
  const Mesh m = grid_cube(1.0f, 6);
  const SkinQuery fresh = make_query(m, SkinQuery::Build::kFresh);
  const SkinQuery refit = make_query(m, SkinQuery::Build::kRefittable);
  std::mt19937 rng(17);
  std::vector<glm::vec3> pts = sample_points(rng, 1.0f, 4000);
  pts.push_back(glm::vec3(0.0f));  // six faces tie
  pts.push_back({0.5f, 0.5f, 0.0f});
  struct Answer {
    ClosestHit hit;
    bool in;
  };
  auto answers = [&](const SkinQuery& q) {
    std::vector<Answer> out(pts.size());
    for (std::size_t i = 0; i < pts.size(); ++i) out[i].hit = q.closest(pts[i], out[i].in);
    return out;
  };
  auto same = [](const Answer& a, const Answer& b) {
    return a.in == b.in && a.hit.triangle == b.hit.triangle &&
           std::memcmp(&a.hit.point, &b.hit.point, sizeof(glm::vec3)) == 0 &&
           std::memcmp(&a.hit.normal, &b.hit.normal, sizeof(glm::vec3)) == 0 &&
           std::memcmp(&a.hit.barycentric, &b.hit.barycentric, sizeof(glm::vec3)) == 0 &&
           std::memcmp(&a.hit.distance, &b.hit.distance, sizeof(float)) == 0;
  };
  const std::vector<Answer> serial = answers(fresh);
  const std::vector<Answer> other = answers(refit);
  for (std::size_t i = 0; i < pts.size(); ++i) ASSERT_TRUE(same(serial[i], other[i])) << i;

  std::vector<std::vector<Answer>> threaded(4);
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&, t] { threaded[std::size_t(t)] = answers(t % 2 ? refit : fresh); });
  for (std::thread& t : threads) t.join();
  for (const std::vector<Answer>& a : threaded)
    for (std::size_t i = 0; i < pts.size(); ++i) ASSERT_TRUE(same(serial[i], a[i])) << i;
}

TEST(SkinQuery, AHintChangesNoAnswer) {
  // Whatever the hint (the nearest triangle, a far one, one at a tie, none,
  // or out of range), the answer is the unhinted one, bit for bit.
  const Mesh m = grid_cube(1.0f, 6);
  const SkinQuery q = make_query(m);
  std::mt19937 rng(23);
  std::vector<glm::vec3> pts = sample_points(rng, 1.0f, 2000);
  pts.push_back(glm::vec3(0.0f));  // six faces tie
  pts.push_back({0.5f, 0.5f, 0.0f});
  const int triangles = int(m.triangles.size());
  std::uniform_int_distribution<int> any(0, triangles - 1);
  for (const glm::vec3& p : pts) {
    bool in = false;
    const ClosestHit h = q.closest(p, in);
    for (const int hint : {h.triangle, any(rng), 0, triangles - 1, -1, triangles, -7}) {
      bool hin = !in;
      const ClosestHit g = q.closest(p, hin, hint);
      ASSERT_EQ(hin, in) << hint;
      ASSERT_EQ(g.triangle, h.triangle) << hint;
      ASSERT_EQ(std::memcmp(&g.point, &h.point, sizeof(glm::vec3)), 0) << hint;
      ASSERT_EQ(std::memcmp(&g.normal, &h.normal, sizeof(glm::vec3)), 0) << hint;
      ASSERT_EQ(std::memcmp(&g.distance, &h.distance, sizeof(float)), 0) << hint;
    }
  }
}

TEST(SkinQuery, TiesGoToTheLowestTriangleWhateverTheHint) {
  // Straight above a vertex inside a face of the cube, every triangle at the
  // vertex is exactly as near (its closest point is the vertex itself): the
  // answer is the lowest of them, however the search starts, so no triangle
  // at the best distance is ever passed over.
  const Mesh m = grid_cube(1.0f, 6);
  const SkinQuery q = make_query(m);
  const int triangles = int(m.triangles.size());
  int checked = 0;
  for (std::size_t v = 0; v < m.points.size(); ++v) {
    const glm::vec3 c = m.points[v];
    int axis = -1, on_faces = 0;
    for (int k = 0; k < 3; ++k)
      if (std::fabs(c[k]) == 1.0f) axis = k, ++on_faces;
    if (on_faces != 1) continue;  // on an edge or a corner of the cube
    int lowest = triangles;
    for (int t = 0; t < triangles; ++t)
      for (int k = 0; k < 3; ++k)
        if (m.triangles[std::size_t(t)][k] == int(v)) lowest = std::min(lowest, t);
    for (const float height : {1e-4f, 0.05f, 0.7f}) {
      glm::vec3 p = c;
      p[axis] += std::copysign(height, c[axis]);
      for (const int hint : {-1, 0, triangles - 1, lowest, (lowest + triangles / 2) % triangles}) {
        bool in = true;
        const ClosestHit h = q.closest(p, in, hint);
        ASSERT_EQ(h.triangle, lowest) << v << " " << height << " " << hint;
        EXPECT_EQ(h.point, c);
        EXPECT_FALSE(in);
      }
    }
    ++checked;
  }
  EXPECT_EQ(checked, 6 * 5 * 5);
}

TEST(SkinQuery, RefitMatchesAFreshBuild) {
  const Mesh m = uv_sphere(1.0f, 40, 20);
  SkinQuery q = make_query(m);
  std::vector<glm::vec3> moved = m.points;
  for (glm::vec3& p : moved) p = glm::vec3(1.5f * p.x, 0.7f * p.y, p.z) + glm::vec3(0.3f, -0.2f, 1.0f);
  const std::vector<glm::vec3> normals = vertex_normals(m, moved);
  q.refit(moved, normals);
  Mesh m2 = m;
  m2.points = moved;
  for (SkinQuery::Build b : {SkinQuery::Build::kFresh, SkinQuery::Build::kRefittable}) {
    SkinQuery fresh(m2, moved, normals, b);
    std::mt19937 rng(19);
    for (int i = 0; i < 1000; ++i) {
      const glm::vec3 p = feathers::test::random_point(rng, 3.0f);
      bool a = false, c = false;
      const ClosestHit h1 = q.closest(p, a), h2 = fresh.closest(p, c);
      ASSERT_EQ(h1.triangle, h2.triangle);
      ASSERT_EQ(h1.distance, h2.distance);
      ASSERT_EQ(a, c);
    }
  }
  expect_matches_brute_force(m2, q, {glm::vec3(0.3f, -0.2f, 1.0f), glm::vec3(3, 0, 0), glm::vec3(0, 0, 1.5f)});
}

TEST(SkinQuery, HundredThousandTriangles) {
  const Mesh m = uv_sphere(1.0f, 250, 201);
  ASSERT_EQ(m.triangles.size(), 100000u);
  const SkinQuery q = make_query(m);
  EXPECT_TRUE(q.closed());
  std::mt19937 rng(23);
  for (int i = 0; i < 2000; ++i) {
    const glm::vec3 d = feathers::test::random_unit(rng);
    const float len = feathers::test::uniform(rng, 0.0f, 3.0f);
    const ClosestHit h = q.closest(d * len);
    EXPECT_NEAR(h.distance, std::fabs(len - 1.0f), 2e-4f);
    if (std::fabs(len - 1.0f) > 1e-3f) {
      EXPECT_EQ(q.inside(d * len), len < 1.0f);
    }
  }
  // A few against brute force.
  expect_matches_brute_force(m, q, sample_points(rng, 1.0f, 30));
}

// FNV-1a over the bits of a mesh's answers (closest with and without a hint,
// inside-ness, signed distance) at sample points: the answers of a skin of
// one shell, recorded before skins of several shells were told apart.
std::uint64_t answers_hash(const Mesh& m, float size, unsigned seed) {
  const SkinQuery q = make_query(m);
  std::uint64_t h = 14695981039346656037ull;
  auto add = [&h](const void* data, std::size_t n) {
    const auto* b = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 1099511628211ull;
  };
  std::mt19937 rng(seed);
  int hint = -1;
  for (const glm::vec3& p : sample_points(rng, size, 1500)) {
    for (const int with_hint : {0, 1}) {
      bool in = false;
      const ClosestHit c = q.closest(p, in, with_hint ? hint : -1);
      add(&c.point, sizeof c.point);
      add(&c.normal, sizeof c.normal);
      add(&c.barycentric, sizeof c.barycentric);
      add(&c.triangle, sizeof c.triangle);
      add(&c.distance, sizeof c.distance);
      add(&in, sizeof in);
      if (with_hint) hint = c.triangle;
    }
    const ClosestHit plain = q.closest(p);
    add(&plain.point, sizeof plain.point);
    add(&plain.triangle, sizeof plain.triangle);
    const bool in = q.inside(p);
    const float sd = q.signed_distance(p);
    add(&in, sizeof in);
    add(&sd, sizeof sd);
  }
  return h;
}

TEST(SkinQuery, OneShellAnswersAsRecorded) {
  Mesh open = uv_sphere(1.0f, 16, 8);
  open.triangles.resize(open.triangles.size() - 16);  // no south cap
  const std::vector<glm::ivec3> voxels = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  Mesh concave = feathers::test::voxel_mesh(voxels);
  for (glm::vec3& p : concave.points) p -= glm::vec3(1.0f);
  const std::uint64_t hashes[4] = {answers_hash(uv_sphere(1.0f, 24, 12), 1.0f, 41),
                                   answers_hash(grid_cube(1.0f, 4), 1.2f, 43),
                                   answers_hash(concave, 1.5f, 47), answers_hash(open, 1.0f, 53)};
  const std::uint64_t recorded[4] = {0xae615166d897d293ull, 0xf4511a19dca9da9aull,
                                     0x434102b7aa7fb387ull, 0xa0969b6ef9d802f4ull};
  for (int i = 0; i < 4; ++i) {
    char text[32];
    std::snprintf(text, sizeof text, "0x%016llx", static_cast<unsigned long long>(hashes[i]));
    EXPECT_EQ(hashes[i], recorded[i]) << "mesh " << i << ": " << text;
  }
}

// ------------------------------------------------------------- shells ---

/// Two unit spheres, A at the origin and B at (1.2, 0, 0): each passes
/// through the other's interior.
constexpr float kApart = 1.2f;
Mesh sphere_a() { return uv_sphere(1.0f, 64, 32); }
Mesh sphere_b() { return uv_sphere(1.0f, 64, 32, glm::vec3(kApart, 0.0f, 0.0f)); }

/// Whether a point is inside a unit sphere of the mesh above (1), outside it
/// (0) or in the band between the polyhedron and the sphere (-1).
int in_unit_sphere(const glm::vec3& p, const glm::vec3& center) {
  const float l = glm::length(p - center);
  return l < 0.998f ? 1 : l > 1.0001f ? 0 : -1;
}

/// Crossings of the ray from p along dir with the triangles [begin, end) of
/// m, in double precision; -1 when the ray passes within rounding of an edge
/// (the count is then not to be trusted).
int crossings(const Mesh& m, std::size_t begin, std::size_t end, const glm::dvec3& p,
              const glm::dvec3& dir) {
  int n = 0;
  for (std::size_t t = begin; t < end; ++t) {
    const glm::ivec3 tri = m.triangles[t];
    const glm::dvec3 a(m.points[std::size_t(tri.x)]), b(m.points[std::size_t(tri.y)]),
        c(m.points[std::size_t(tri.z)]);
    // Moller and Trumbore.
    const glm::dvec3 e1 = b - a, e2 = c - a, h = glm::cross(dir, e2);
    const double det = glm::dot(e1, h);
    if (std::fabs(det) < 1e-14) continue;
    const glm::dvec3 s = p - a, q = glm::cross(s, e1);
    const double u = glm::dot(s, h) / det, v = glm::dot(dir, q) / det, d = glm::dot(e2, q) / det;
    if (d <= 0.0) continue;
    const double eps = 1e-9;
    if (u < -eps || v < -eps || u + v > 1.0 + eps) continue;
    if (u < eps || v < eps || u + v > 1.0 - eps) return -1;
    ++n;
  }
  return n;
}

/// Whether p is inside any of the closed shells [ranges[i], ranges[i + 1])
/// of m by the parity of a ray's crossings, the ray along the first of a few
/// directions that passes no edge.
bool inside_by_parity(const Mesh& m, const std::vector<std::size_t>& ranges, const glm::vec3& p) {
  const glm::dvec3 dirs[3] = {glm::normalize(glm::dvec3(0.5377, 0.6124, 0.5792)),
                              glm::normalize(glm::dvec3(-0.7311, 0.2089, 0.6495)),
                              glm::normalize(glm::dvec3(0.1187, -0.9234, 0.3651))};
  for (const glm::dvec3& dir : dirs) {
    bool in = false, trusted = true;
    for (std::size_t i = 0; i + 1 < ranges.size() && trusted; ++i) {
      const int n = crossings(m, ranges[i], ranges[i + 1], glm::dvec3(p), dir);
      trusted = n >= 0;
      in = in || n % 2 == 1;
    }
    if (trusted) return in;
  }
  ADD_FAILURE() << "every ray passes an edge";
  return false;
}

TEST(SkinQueryShells, ShellsAreTheConnectedPiecesNumberedByTheirLowestTriangle) {
  const Mesh a = sphere_a(), b = sphere_b();
  const Mesh m = merged({a, b});
  const SkinQuery q = make_query(m);
  ASSERT_EQ(q.shell_count(), 2u);
  for (int t = 0; t < int(m.triangles.size()); ++t)
    ASSERT_EQ(q.shell(t), std::size_t(t) < a.triangles.size() ? 0 : 1) << t;
  EXPECT_EQ(q.shell(-1), -1);
  EXPECT_EQ(q.shell(int(m.triangles.size())), -1);
  EXPECT_TRUE(q.shell_closed(0));
  EXPECT_TRUE(q.shell_closed(1));
  EXPECT_TRUE(q.closed());
  EXPECT_THROW(q.shell_closed(2), std::out_of_range);
  EXPECT_EQ(make_query(a).shell_count(), 1u);

  // The triangles of B first, then A's and B's taking turns: B is shell 0.
  // A's first triangle (whose vertices no earlier triangle of A shares)
  // joins A's pieces only as later triangles arrive.
  Mesh turns = m;
  turns.triangles.clear();
  const std::size_t na = a.triangles.size(), nb = b.triangles.size();
  for (std::size_t i = 0; i < std::max(na, nb); ++i) {
    if (i < nb) turns.triangles.push_back(m.triangles[na + nb - 1 - i]);
    if (i < na) turns.triangles.push_back(m.triangles[(i * 7) % na]);
  }
  ASSERT_EQ(turns.triangles.size(), m.triangles.size());
  const SkinQuery tq = SkinQuery(turns, turns.points, vertex_normals(turns, turns.points));
  ASSERT_EQ(tq.shell_count(), 2u);
  for (int t = 0; t < int(turns.triangles.size()); ++t)
    ASSERT_EQ(tq.shell(t), turns.triangles[std::size_t(t)].x >= int(a.points.size()) ? 0 : 1) << t;

  // A shell with a boundary is open; the other stays closed.
  Mesh open_b = b;
  open_b.triangles.resize(open_b.triangles.size() - 64);  // no south cap
  const Mesh half = merged({a, open_b});
  const SkinQuery hq = make_query(half);
  EXPECT_TRUE(hq.shell_closed(0));
  EXPECT_FALSE(hq.shell_closed(1));
  EXPECT_FALSE(hq.closed());
}

// Inside only A, only B, both or neither, against the spheres; inside, the
// hit is the nearest point of the shells holding the point.
TEST(SkinQueryShells, TwoOverlappingSpheresAgainstAnalytic) {
  const Mesh a = sphere_a(), b = sphere_b();
  const Mesh m = merged({a, b});
  const SkinQuery q = make_query(m);
  const glm::vec3 ca(0.0f), cb(kApart, 0.0f, 0.0f);
  std::mt19937 rng(61);
  int seen[4] = {0, 0, 0, 0};  // neither, only A, only B, both
  for (int i = 0; i < 4000; ++i) {
    const glm::vec3 p = feathers::test::random_point(rng, 1.4f) + glm::vec3(0.5f * kApart, 0.0f, 0.0f);
    const int ia = in_unit_sphere(p, ca), ib = in_unit_sphere(p, cb);
    if (ia < 0 || ib < 0) continue;
    const int kind = ia + 2 * ib;
    ++seen[kind];
    bool in = !kind;
    const ClosestHit h = q.closest(p, in);
    ASSERT_EQ(in, kind != 0) << kind << ": " << p.x << " " << p.y << " " << p.z;
    EXPECT_EQ(q.inside(p), in);
    const double da = reference_closest(a, p).distance, db = reference_closest(b, p).distance;
    // Outside, the nearest point of the skin; inside, of the shells holding p.
    const double expected = kind == 1 ? da : kind == 2 ? db : std::min(da, db);
    EXPECT_NEAR(h.distance, expected, 1e-5) << kind;
    if (kind == 1) {
      EXPECT_EQ(q.shell(h.triangle), 0);
    } else if (kind == 2) {
      EXPECT_EQ(q.shell(h.triangle), 1);
    }
    const float sd = q.signed_distance(p);
    EXPECT_EQ(sd < 0.0f, in) << sd;
    EXPECT_FLOAT_EQ(std::fabs(sd), h.distance);
  }
  for (int k = 0; k < 4; ++k) EXPECT_GT(seen[k], 100) << k;
}

// Inside A, nearest to B's surface (which passes through A): inside, the hit
// on A, and a push along its normal by its distance leaves A.
TEST(SkinQueryShells, APointInsideOneShellNearAnothersSurfaceLeavesItAlongTheHit) {
  const Mesh a = sphere_a(), b = sphere_b();
  const Mesh m = merged({a, b});
  const SkinQuery q = make_query(m);
  // The point the problem was seen at, then more of its kind.
  std::vector<glm::vec3> pts = {{0.15f, 0.3f, 0.0f}};
  std::mt19937 rng(67);
  while (pts.size() < 400) {
    const glm::vec3 p = feathers::test::random_point(rng, 1.0f);
    if (in_unit_sphere(p, glm::vec3(0.0f)) != 1 || in_unit_sphere(p, {kApart, 0.0f, 0.0f}) != 0) continue;
    if (q.shell(q.closest(p).triangle) != 1) continue;  // nearest to A's own surface
    pts.push_back(p);
  }
  for (const glm::vec3& p : pts) {
    const ClosestHit nearest = q.closest(p);
    ASSERT_EQ(q.shell(nearest.triangle), 1);
    bool in = false;
    const ClosestHit h = q.closest(p, in, nearest.triangle);
    ASSERT_TRUE(in) << p.x << " " << p.y << " " << p.z;
    ASSERT_EQ(q.shell(h.triangle), 0);
    EXPECT_GE(h.distance, nearest.distance);
    EXPECT_NEAR(h.distance, reference_closest(a, p).distance, 1e-5);
    const glm::vec3 out = p + (h.distance + 1e-3f) * h.normal;
    EXPECT_GT(feathers::test::convex_margin(a, out), 0.0) << p.x << " " << p.y << " " << p.z;
    EXPECT_LT(q.signed_distance(p), 0.0f);
  }
}

// Two spheres and a box through both, against ray parity per shell.
TEST(SkinQueryShells, ThreeShellsAgainstRayParity) {
  const Mesh a = sphere_a(), b = sphere_b();
  const Mesh c = moved(grid_cube(0.5f, 3), glm::vec3(0.6f, 0.8f, 0.1f));
  const Mesh m = merged({a, b, c});
  const std::vector<std::size_t> ranges = {0, a.triangles.size(), a.triangles.size() + b.triangles.size(),
                                           m.triangles.size()};
  const SkinQuery q = make_query(m);
  ASSERT_EQ(q.shell_count(), 3u);
  std::mt19937 rng(71);
  int inside = 0, outside = 0;
  for (int i = 0; i < 3000; ++i) {
    const glm::vec3 p = feathers::test::random_point(rng, 1.7f) + glm::vec3(0.6f, 0.2f, 0.0f);
    const feathers::test::Reference r = reference_closest(m, p);
    if (r.distance < 1e-4) continue;
    const bool expected = inside_by_parity(m, ranges, p);
    bool in = !expected;
    const ClosestHit h = q.closest(p, in);
    ASSERT_EQ(in, expected) << p.x << " " << p.y << " " << p.z;
    EXPECT_EQ(q.signed_distance(p) < 0.0f, expected);
    if (expected) {
      EXPECT_GE(h.distance, float(r.distance) * (1.0f - 1e-6f));
    } else {
      EXPECT_NEAR(h.distance, r.distance, 1e-5);
    }
    ++(expected ? inside : outside);
  }
  EXPECT_GT(inside, 500);
  EXPECT_GT(outside, 500);
}

// An open shell (B without its south cap) through a closed one (A): a point
// inside A is inside whatever surface is nearest; the open shell's own
// answer stands where it is nearest.
TEST(SkinQueryShells, AnOpenShellOverlappingAClosedOne) {
  Mesh open_b = sphere_b();
  open_b.triangles.resize(open_b.triangles.size() - 64);  // no south cap
  const Mesh a = sphere_a();
  const Mesh m = merged({a, open_b});
  const SkinQuery q = make_query(m);
  ASSERT_FALSE(q.shell_closed(1));
  bool in = false;
  // Inside A, nearest to the open shell's side, outside it.
  const glm::vec3 p(0.15f, 0.3f, 0.0f);
  ASSERT_EQ(q.shell(q.closest(p).triangle), 1);
  ClosestHit h = q.closest(p, in);
  EXPECT_TRUE(in);
  EXPECT_EQ(q.shell(h.triangle), 0);
  // Within the open shell, nearest to it, outside A: its own answer.
  h = q.closest({1.9f, 0.3f, 0.0f}, in);
  EXPECT_TRUE(in);
  EXPECT_EQ(q.shell(h.triangle), 1);
  // Nearest to A, outside it, within the open shell: an open shell has no
  // inside away from its surface.
  h = q.closest({1.05f, 0.0f, 0.0f}, in);
  EXPECT_FALSE(in);
  EXPECT_EQ(q.shell(h.triangle), 0);
  // Outside both, and inside both.
  EXPECT_FALSE(q.inside({3.0f, 0.0f, 0.0f}));
  EXPECT_FALSE(q.inside({0.0f, 2.0f, 0.0f}));
  EXPECT_FALSE(q.inside({-1.2f, 0.0f, 0.0f}));
  EXPECT_TRUE(q.inside({0.6f, 0.1f, 0.0f}));
  EXPECT_TRUE(q.inside({-0.5f, 0.0f, 0.2f}));
}

TEST(SkinQueryShells, SameAnswersFromEveryBvhHintAndFourThreads) {
  const Mesh m = merged({sphere_a(), sphere_b(), moved(grid_cube(0.5f, 3), glm::vec3(0.6f, 0.8f, 0.1f))});
  const SkinQuery fresh = make_query(m, SkinQuery::Build::kFresh);
  const SkinQuery refit = make_query(m, SkinQuery::Build::kRefittable);
  std::mt19937 rng(73);
  std::vector<glm::vec3> pts;
  for (int i = 0; i < 3000; ++i) pts.push_back(feathers::test::random_point(rng, 1.7f) + glm::vec3(0.6f, 0.2f, 0.0f));
  pts.push_back({0.6f, 0.0f, 0.0f});  // on the circle where the spheres meet
  const int triangles = int(m.triangles.size());
  struct Answer {
    ClosestHit hit;
    bool in;
  };
  auto answers = [&](const SkinQuery& q, int salt) {
    std::vector<Answer> out(pts.size());
    int hint = -1;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      // No hint, the last answer's, and one anywhere.
      const int h = salt == 0 ? -1 : salt == 1 ? hint : int((i * 7919u + std::size_t(salt)) % std::size_t(triangles));
      out[i].hit = q.closest(pts[i], out[i].in, h);
      hint = out[i].hit.triangle;
    }
    return out;
  };
  auto same = [](const Answer& x, const Answer& y) {
    return x.in == y.in && x.hit.triangle == y.hit.triangle &&
           std::memcmp(&x.hit.point, &y.hit.point, sizeof(glm::vec3)) == 0 &&
           std::memcmp(&x.hit.normal, &y.hit.normal, sizeof(glm::vec3)) == 0 &&
           std::memcmp(&x.hit.barycentric, &y.hit.barycentric, sizeof(glm::vec3)) == 0 &&
           std::memcmp(&x.hit.distance, &y.hit.distance, sizeof(float)) == 0;
  };
  const std::vector<Answer> serial = answers(fresh, 0);
  for (int salt : {1, 2, 3}) {
    const std::vector<Answer> other = answers(salt % 2 ? refit : fresh, salt);
    for (std::size_t i = 0; i < pts.size(); ++i) ASSERT_TRUE(same(serial[i], other[i])) << salt << " " << i;
  }
  std::vector<std::vector<Answer>> threaded(4);
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&, t] { threaded[std::size_t(t)] = answers(t % 2 ? refit : fresh, t); });
  for (std::thread& t : threads) t.join();
  for (const std::vector<Answer>& x : threaded)
    for (std::size_t i = 0; i < pts.size(); ++i) ASSERT_TRUE(same(serial[i], x[i])) << i;
}

// Moving the shells apart (and B through where A was) refits their bounds:
// the answers are those of a fresh build.
TEST(SkinQueryShells, RefitMatchesAFreshBuild) {
  const Mesh a = sphere_a(), b = sphere_b();
  const Mesh m = merged({a, b});
  SkinQuery q = make_query(m);
  Mesh m2 = merged({moved(a, {-0.5f, 0.3f, 0.0f}), moved(b, {-1.5f, 0.0f, 0.2f})});
  const std::vector<glm::vec3> normals = vertex_normals(m2, m2.points);
  q.refit(m2.points, normals);
  for (SkinQuery::Build build : {SkinQuery::Build::kFresh, SkinQuery::Build::kRefittable}) {
    const SkinQuery fresh(m2, m2.points, normals, build);
    std::mt19937 rng(79);
    for (int i = 0; i < 2000; ++i) {
      const glm::vec3 p = feathers::test::random_point(rng, 2.0f);
      bool x = false, y = false;
      const ClosestHit h1 = q.closest(p, x), h2 = fresh.closest(p, y);
      ASSERT_EQ(h1.triangle, h2.triangle);
      ASSERT_EQ(h1.distance, h2.distance);
      ASSERT_EQ(x, y);
      const int ia = in_unit_sphere(p, {-0.5f, 0.3f, 0.0f}), ib = in_unit_sphere(p, {-0.3f, 0.0f, 0.2f});
      if (ia >= 0 && ib >= 0) {
        ASSERT_EQ(x, ia == 1 || ib == 1);
      }
    }
  }
}

TEST(SkinQuery, RefusesBadInput) {
  const Mesh m = uv_sphere(1.0f, 8, 4);
  const std::vector<glm::vec3> n = vertex_normals(m, m.points);
  std::vector<glm::vec3> short_points(m.points.begin(), m.points.end() - 1);
  EXPECT_THROW(SkinQuery(m, short_points, n), std::invalid_argument);
  Mesh bad = m;
  bad.triangles[3].y = int(m.points.size());
  EXPECT_THROW(SkinQuery(bad, m.points, n), std::invalid_argument);
  Mesh empty;
  EXPECT_THROW(SkinQuery(empty, {}, {}), std::invalid_argument);
  std::vector<glm::vec3> nan_points = m.points;
  nan_points[2].x = std::nanf("");
  EXPECT_THROW(SkinQuery(m, nan_points, n), std::invalid_argument);
  const SkinQuery q = make_query(m);
  EXPECT_THROW(q.closest(glm::vec3(std::numeric_limits<float>::infinity(), 0, 0)), std::invalid_argument);
}

}  // namespace
