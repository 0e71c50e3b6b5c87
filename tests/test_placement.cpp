// Follicle placement: determinism, the spacing rule, coverage, counts,
// painted maps, explicit follicles and errors, on meshes built in code.
#include "feathers/solvers/placement.h"

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <memory>
#include <random>
#include <string>
#include <thread>
#include <vector>

namespace feathers {
namespace {

constexpr float kPi = 3.14159265358979f;

// ---------------------------------------------------------------------------
// Meshes.

/// The square [0, sx] x [0, sy] in the z = 0 plane, nx x ny quads of two
/// triangles each, with uv = (x / sx, y / sy) when uvs is set.
Mesh grid_mesh(int nx, int ny, float sx = 1.0f, float sy = 1.0f, bool uvs = true) {
  Mesh m;
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) {
      const float u = float(i) / float(nx), v = float(j) / float(ny);
      m.points.emplace_back(u * sx, v * sy, 0.0f);
      if (uvs) m.uvs.emplace_back(u, v);
    }
  auto vertex = [&](int i, int j) { return j * (nx + 1) + i; };
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const int a = vertex(i, j), b = vertex(i + 1, j), c = vertex(i + 1, j + 1),
                d = vertex(i, j + 1);
      m.polygon_sizes.push_back(4);
      for (int v : {a, b, c, d}) m.polygon_vertices.push_back(v);
      if (uvs)
        for (int v : {a, b, c, d}) m.polygon_uvs.push_back(v);
      const int polygon = int(m.polygon_sizes.size()) - 1;
      for (const glm::ivec3& t : {glm::ivec3(a, b, c), glm::ivec3(a, c, d)}) {
        m.triangles.push_back(t);
        if (uvs) m.triangle_uvs.push_back(t);
        m.triangle_polygon.push_back(polygon);
      }
    }
  return m;
}

/// A UV sphere of radius 1 about the origin: `stacks` bands of `slices`
/// quads (triangles at the poles), uv = (longitude, latitude) in [0, 1]
/// with a seam of duplicated UVs.
Mesh sphere_mesh(int stacks, int slices) {
  Mesh m;
  for (int j = 0; j <= stacks; ++j) {
    const float v = float(j) / float(stacks);
    const float theta = kPi * (1.0f - v);  // from the north pole (v = 1) down
    for (int i = 0; i <= slices; ++i) {
      const float u = float(i) / float(slices);
      const float phi = 2.0f * kPi * u;
      m.uvs.emplace_back(u, v);
      if (i < slices)
        m.points.emplace_back(std::sin(theta) * std::cos(phi), std::cos(theta),
                              std::sin(theta) * std::sin(phi));
    }
  }
  // Points: one per (j, i < slices); the poles' rings collapse to one point each.
  auto point = [&](int j, int i) { return j * slices + (i % slices); };
  auto uv = [&](int j, int i) { return j * (slices + 1) + i; };
  for (int j = 0; j < stacks; ++j)
    for (int i = 0; i < slices; ++i) {
      const glm::ivec3 p0(point(j, i), point(j, i + 1), point(j + 1, i + 1));
      const glm::ivec3 t0(uv(j, i), uv(j, i + 1), uv(j + 1, i + 1));
      const glm::ivec3 p1(point(j, i), point(j + 1, i + 1), point(j + 1, i));
      const glm::ivec3 t1(uv(j, i), uv(j + 1, i + 1), uv(j + 1, i));
      if (j > 0) {  // (j, i) and (j, i + 1) are one point at the south pole
        m.triangles.push_back(p0);
        m.triangle_uvs.push_back(t0);
      }
      if (j < stacks - 1) {  // and (j + 1, i), (j + 1, i + 1) at the north pole
        m.triangles.push_back(p1);
        m.triangle_uvs.push_back(t1);
      }
    }
  // Collapse each pole ring onto one point so that the surface is closed.
  for (glm::ivec3& t : m.triangles)
    for (int k = 0; k < 3; ++k) {
      if (t[k] < slices) t[k] = 0;
      if (t[k] >= stacks * slices) t[k] = stacks * slices;
    }
  m.triangle_polygon.assign(m.triangles.size(), 0);
  return m;
}

double mesh_area(const Mesh& m) {
  double a = 0.0;
  for (const glm::ivec3& t : m.triangles) {
    const glm::dvec3 p0(m.points[std::size_t(t.x)]), p1(m.points[std::size_t(t.y)]),
        p2(m.points[std::size_t(t.z)]);
    a += 0.5 * glm::length(glm::cross(p1 - p0, p2 - p0));
  }
  return a;
}

// ---------------------------------------------------------------------------
// Systems and maps.

/// A system with constant spacing r (spacing_factor 0.5, length 2 r).
FeatherSystem constant_system(float r, std::uint64_t seed = 1) {
  FeatherSystem s;
  s.name = "body";
  s.seed = seed;
  s.spacing_factor = 0.5f;
  s.length = Attribute{2.0f * r};
  return s;
}

/// A width x height map whose texel (i, j), j = 0 the top row, is f(u, v)
/// at the texel's centre.
std::shared_ptr<const TextureMap> make_map(int width, int height,
                                           const std::function<glm::vec4(float, float)>& f) {
  std::vector<glm::vec4> texels;
  for (int j = 0; j < height; ++j)
    for (int i = 0; i < width; ++i)
      texels.push_back(
          f((float(i) + 0.5f) / float(width), 1.0f - (float(j) + 0.5f) / float(height)));
  return std::make_shared<const TextureMap>(width, height, std::move(texels), "test");
}

Attribute map_attribute(std::shared_ptr<const TextureMap> map) {
  Attribute a;
  a.map = std::move(map);
  return a;
}

/// The spacing rule as documented, evaluated at a follicle's UV; 0 where
/// nothing grows.
double spacing_at(const FeatherSystem& s, const glm::vec2& uv) {
  if (s.region && !(s.region->sample(uv).r >= 0.5f)) return 0.0;
  const double d = s.density.at(uv);
  if (d <= 0.0) return 0.0;
  return double(s.spacing_factor) * double(s.length.at(uv)) / std::sqrt(d);
}

std::vector<glm::dvec3> positions(const Mesh& m, const std::vector<Follicle>& fs) {
  std::vector<glm::dvec3> p;
  for (const Follicle& f : fs) p.emplace_back(follicle_position(m, m.points, f));
  return p;
}

/// Distance from p to the nearest of the points (plain search).
double nearest(const std::vector<glm::dvec3>& points, const glm::dvec3& p) {
  double best = 1e300;
  for (const glm::dvec3& q : points) best = std::min(best, glm::dot(q - p, q - p));
  return std::sqrt(best);
}

std::string describe(const Follicle& f) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "follicle %llu: triangle %d, uv (%g, %g)",
                (unsigned long long)f.id, f.triangle, double(f.uv.x), double(f.uv.y));
  return buf;
}

/// Checks the spacing rule on every pair: no two follicles closer than the
/// larger of their spacings (slack for float positions).
void expect_spacing_rule(const Mesh& m, const FeatherSystem& s, const std::vector<Follicle>& fs) {
  const std::vector<glm::dvec3> p = positions(m, fs);
  std::vector<double> r;
  for (const Follicle& f : fs) r.push_back(spacing_at(s, f.uv));
  int violations = 0;
  for (std::size_t i = 0; i < fs.size(); ++i)
    for (std::size_t j = i + 1; j < fs.size(); ++j) {
      const double d = glm::length(p[i] - p[j]);
      const double rule = std::max(r[i], r[j]) * (1.0 - 1e-4);
      if (d < rule && ++violations <= 5)
        ADD_FAILURE() << describe(fs[i]) << " and " << describe(fs[j]) << " are " << d
                      << " apart, closer than " << rule;
    }
  EXPECT_EQ(violations, 0);
}

void expect_valid_follicles(const Mesh& m, const std::vector<Follicle>& fs) {
  for (const Follicle& f : fs) {
    ASSERT_GE(f.triangle, 0);
    ASSERT_LT(std::size_t(f.triangle), m.triangles.size());
    const glm::vec3 b = f.barycentric;
    EXPECT_GE(b.x, 0.0f) << describe(f);
    EXPECT_GE(b.y, 0.0f) << describe(f);
    EXPECT_GE(b.z, 0.0f) << describe(f);
    EXPECT_NEAR(b.x + b.y + b.z, 1.0f, 1e-6f) << describe(f);
    if (m.has_uvs()) {
      const glm::ivec3 t = m.triangle_uvs[std::size_t(f.triangle)];
      const glm::vec2 uv = m.uvs[std::size_t(t.x)] * b.x + m.uvs[std::size_t(t.y)] * b.y +
                           m.uvs[std::size_t(t.z)] * b.z;
      EXPECT_NEAR(uv.x, f.uv.x, 1e-5f) << describe(f);
      EXPECT_NEAR(uv.y, f.uv.y, 1e-5f) << describe(f);
    } else {
      EXPECT_EQ(f.uv, glm::vec2(0.0f));
    }
  }
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no InputError)";
}

bool same(const std::vector<Follicle>& a, const std::vector<Follicle>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (a[i].triangle != b[i].triangle || a[i].barycentric != b[i].barycentric ||
        a[i].uv != b[i].uv || a[i].id != b[i].id)
      return false;
  return true;
}

// ---------------------------------------------------------------------------
// Determinism and ids.

TEST(Placement, SameSeedSameFollicles) {
  const Mesh m = sphere_mesh(24, 48);
  const FeatherSystem s = constant_system(0.08f, 7);
  const std::vector<Follicle> a = place_follicles(m, s, 0);
  const std::vector<Follicle> b = place_follicles(m, s, 0);
  ASSERT_GT(a.size(), 100u);
  EXPECT_TRUE(same(a, b));
}

TEST(Placement, SameFolliclesFromConcurrentCalls) {
  const Mesh m = sphere_mesh(24, 48);
  FeatherSystem s = constant_system(0.0f, 3);
  s.length = map_attribute(make_map(16, 16, [](float u, float v) {
    return glm::vec4(0.1f + 0.1f * u + 0.05f * v, 0.0f, 0.0f, 1.0f);
  }));
  const std::vector<Follicle> reference = place_follicles(m, s, 1);
  std::vector<std::vector<Follicle>> results(4);
  std::vector<std::thread> threads;
  for (std::size_t i = 0; i < results.size(); ++i)
    threads.emplace_back([&, i] { results[i] = place_follicles(m, s, 1); });
  for (std::thread& t : threads) t.join();
  for (const std::vector<Follicle>& r : results) EXPECT_TRUE(same(r, reference));
}

TEST(Placement, OtherSeedOrSystemIndexOtherFollicles) {
  const Mesh m = sphere_mesh(24, 48);
  const std::vector<Follicle> a = place_follicles(m, constant_system(0.08f, 7), 0);
  const std::vector<Follicle> b = place_follicles(m, constant_system(0.08f, 8), 0);
  const std::vector<Follicle> c = place_follicles(m, constant_system(0.08f, 7), 1);
  ASSERT_FALSE(a.empty());
  ASSERT_FALSE(b.empty());
  ASSERT_FALSE(c.empty());
  // The first follicles are random points: they differ.
  EXPECT_NE(a[0].barycentric, b[0].barycentric);
  EXPECT_NE(a[0].barycentric, c[0].barycentric);
  // Counts agree to a few percent: the same packing, drawn otherwise.
  EXPECT_NEAR(double(b.size()) / double(a.size()), 1.0, 0.05);
}

TEST(Placement, IdsAreSystemIndexAndOrder) {
  const Mesh m = grid_mesh(8, 8);
  FeatherSystem s = constant_system(0.1f);
  s.follicles = {glm::vec2(0.5f, 0.5f)};
  const std::vector<Follicle> fs = place_follicles(m, s, 3);
  ASSERT_GT(fs.size(), 10u);
  for (std::size_t i = 0; i < fs.size(); ++i)
    EXPECT_EQ(fs[i].id, (std::uint64_t(3) << 40) | std::uint64_t(i));
}

TEST(Placement, BarycentricsAndUvsValid) {
  const Mesh sphere = sphere_mesh(16, 32);
  expect_valid_follicles(sphere, place_follicles(sphere, constant_system(0.05f), 0));
  const Mesh no_uvs = grid_mesh(10, 10, 2.0f, 1.0f, false);
  const std::vector<Follicle> fs = place_follicles(no_uvs, constant_system(0.05f), 0);
  ASSERT_FALSE(fs.empty());
  expect_valid_follicles(no_uvs, fs);
}

TEST(Placement, PositionFollowsThePoints) {
  const Mesh m = grid_mesh(4, 4);
  const std::vector<Follicle> fs = place_follicles(m, constant_system(0.1f), 0);
  ASSERT_FALSE(fs.empty());
  // Move every point: the follicle rides its triangle.
  std::vector<glm::vec3> moved;
  for (const glm::vec3& p : m.points) moved.emplace_back(p.x * 2.0f, p.y + 1.0f, p.x * p.y);
  for (const Follicle& f : fs) {
    const glm::vec3 rest = follicle_position(m, m.points, f);
    const glm::ivec3 t = m.triangles[std::size_t(f.triangle)];
    const glm::vec3 expected = moved[std::size_t(t.x)] * f.barycentric.x +
                               moved[std::size_t(t.y)] * f.barycentric.y +
                               moved[std::size_t(t.z)] * f.barycentric.z;
    EXPECT_LE(glm::length(follicle_position(m, moved, f) - expected), 1e-6f);
    EXPECT_NEAR(rest.x, f.uv.x, 1e-5f);  // on this grid, position = uv
    EXPECT_NEAR(rest.y, f.uv.y, 1e-5f);
  }
}

// ---------------------------------------------------------------------------
// The spacing rule, coverage and counts.

TEST(Placement, NoTwoFolliclesCloserThanTheSpacing) {
  const Mesh m = sphere_mesh(24, 48);
  const FeatherSystem s = constant_system(0.07f);
  const std::vector<Follicle> fs = place_follicles(m, s, 0);
  ASSERT_GT(fs.size(), 1000u);
  expect_spacing_rule(m, s, fs);
}

TEST(Placement, NoHoles) {
  // Every point of the surface is within r + r / 4 of a follicle by
  // construction, and a saturated packing has almost every point within r.
  const float r = 0.03f;
  const Mesh m = grid_mesh(13, 9, 1.0f, 0.7f);  // triangles larger than r
  const std::vector<Follicle> fs = place_follicles(m, constant_system(r), 0);
  const std::vector<glm::dvec3> p = positions(m, fs);
  double worst = 0.0;
  int beyond_r = 0, probes = 0;
  for (int j = 0; j <= 140; ++j)
    for (int i = 0; i <= 200; ++i) {
      const double d = nearest(p, glm::dvec3(i / 200.0, 0.7 * j / 140.0, 0.0));
      worst = std::max(worst, d);
      beyond_r += d >= r ? 1 : 0;
      ++probes;
    }
  EXPECT_LE(worst, 1.25 * r);
  EXPECT_LT(double(beyond_r) / probes, 0.002) << beyond_r << " of " << probes;
}

TEST(Placement, NoHolesOnASphere) {
  const float r = 0.06f;
  const Mesh m = sphere_mesh(20, 40);
  const std::vector<Follicle> fs = place_follicles(m, constant_system(r), 0);
  const std::vector<glm::dvec3> p = positions(m, fs);
  // Probes: random points of random triangles, area-weighted by rejection.
  std::mt19937 rng(5);
  auto u01 = [&] { return double(std::uint32_t(rng()) >> 8) / 16777216.0; };
  double worst = 0.0;
  for (int n = 0; n < 20000; ++n) {
    const glm::ivec3 t = m.triangles[std::size_t(rng() % m.triangles.size())];
    const glm::dvec3 a(m.points[std::size_t(t.x)]), b(m.points[std::size_t(t.y)]),
        c(m.points[std::size_t(t.z)]);
    const double s = std::sqrt(u01()), w = u01();
    worst = std::max(worst, nearest(p, a * (1 - s) + b * (s * (1 - w)) + c * (s * w)));
  }
  EXPECT_LE(worst, 1.25 * r);
}

TEST(Placement, CountMatchesASaturatedRandomPacking) {
  // Against the hexagonal packing's area / (0.866 r^2), the densest that a
  // minimum distance of r allows: a maximal set lies between 1/3 of it (the
  // thinnest covering by disks of radius r) and all of it; random sequential
  // packing saturates at 0.547 of the plane covered by disks of radius r / 2,
  // 0.603 of it, and sequential gap filling lands a little below that
  // (0.57 .. 0.58 measured). On a closed sphere (no boundary, which raises
  // the count) of 1,000 .. 4,000 follicles, whose count varies by about
  // 1 %, the band is that with margins of several standard deviations.
  const Mesh m = sphere_mesh(48, 96);
  const double area = mesh_area(m);
  for (float r : {0.05f, 0.1f}) {
    for (std::uint64_t seed : {1u, 2u}) {
      const std::vector<Follicle> fs = place_follicles(m, constant_system(r, seed), 0);
      const double hexagonal = area / (0.866 * double(r) * double(r));
      const double ratio = double(fs.size()) / hexagonal;
      EXPECT_GT(ratio, 0.54) << "r " << r << ": " << fs.size() << " follicles";
      EXPECT_LT(ratio, 0.61) << "r " << r << ": " << fs.size() << " follicles";
    }
  }
}

TEST(Placement, CountScalesWithSpacingFactor) {
  const Mesh m = sphere_mesh(32, 64);
  FeatherSystem s = constant_system(0.1f);
  const std::size_t n1 = place_follicles(m, s, 0).size();
  s.spacing_factor = 0.25f;  // half the spacing: four times the follicles
  const std::size_t n2 = place_follicles(m, s, 0).size();
  EXPECT_NEAR(double(n2) / double(n1), 4.0, 0.25);
}

TEST(Placement, ConstantDensityScalesTheCount) {
  const Mesh m = sphere_mesh(32, 64);
  FeatherSystem s = constant_system(0.05f);
  const std::size_t n1 = place_follicles(m, s, 0).size();
  s.density = Attribute{0.25f};  // spacing doubles: a quarter of the follicles
  const std::size_t n2 = place_follicles(m, s, 0).size();
  EXPECT_NEAR(double(n1) / double(n2), 4.0, 0.25);
  s.density = Attribute{0.0f};
  EXPECT_TRUE(place_follicles(m, s, 0).empty());
}

TEST(Placement, TenThousandFolliclesOnAHundredThousandTriangles) {
  const Mesh m = grid_mesh(250, 200);  // 100,000 triangles
  ASSERT_EQ(m.triangles.size(), 100000u);
  // About 0.66 / r^2 follicles per unit area: r for about 10,000.
  const float r = std::sqrt(0.66f / 10000.0f);
  const auto start = std::chrono::steady_clock::now();
  const std::vector<Follicle> fs = place_follicles(m, constant_system(r), 0);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("placed %zu follicles on %zu triangles in %.3f s\n", fs.size(), m.triangles.size(),
              seconds);
  EXPECT_NEAR(double(fs.size()), 10000.0, 800.0);
  expect_valid_follicles(m, fs);
  // Generous: a sanity bound that holds in instrumented builds too.
  EXPECT_LT(seconds, 10.0);
}

// ---------------------------------------------------------------------------
// Painted maps.

TEST(Placement, HalfTheLengthFourTimesTheDensity) {
  // Length 0.02 for u < 0.5 and 0.04 beyond; spacing_factor 0.5.
  const Mesh m = grid_mesh(20, 20);
  FeatherSystem s = constant_system(0.0f);
  s.length = map_attribute(make_map(
      64, 4, [](float u, float) { return glm::vec4(u < 0.5f ? 0.02f : 0.04f, 0.0f, 0.0f, 1.0f); }));
  const std::vector<Follicle> fs = place_follicles(m, s, 0);
  expect_valid_follicles(m, fs);
  expect_spacing_rule(m, s, fs);
  // Counts away from the boundaries and the step, over equal areas.
  int small = 0, large = 0;
  for (const Follicle& f : fs) {
    if (f.uv.y < 0.1f || f.uv.y > 0.9f) continue;
    if (f.uv.x > 0.1f && f.uv.x < 0.4f) ++small;
    if (f.uv.x > 0.6f && f.uv.x < 0.9f) ++large;
  }
  // About 1,500 and 380: even Poisson counts would give a ratio within
  // 4 +- 0.23 (one standard deviation); blue noise varies far less.
  ASSERT_GT(large, 300);
  EXPECT_NEAR(double(small) / double(large), 4.0, 0.4) << small << " / " << large;
}

TEST(Placement, SmoothLengthMapKeepsTheRuleOnASphere) {
  const Mesh m = sphere_mesh(24, 48);
  FeatherSystem s = constant_system(0.0f);
  Attribute length = map_attribute(make_map(
      32, 32, [](float u, float v) { return glm::vec4(0.06f + 0.2f * u * v, 0.0f, 0.0f, 1.0f); }));
  s.length = length;
  const std::vector<Follicle> fs = place_follicles(m, s, 0);
  ASSERT_GT(fs.size(), 200u);
  expect_valid_follicles(m, fs);
  expect_spacing_rule(m, s, fs);
}

TEST(Placement, SpacingVaryingAHundredfold) {
  // Length from 0.01 to 1 across u: six spacing levels of the neighbour
  // search, checked against the plain all-pairs rule.
  const Mesh m = grid_mesh(100, 100);
  FeatherSystem s = constant_system(0.0f);
  s.length = map_attribute(make_map(64, 64, [](float u, float) {
    return glm::vec4(0.01f * std::pow(100.0f, u), 0.0f, 0.0f, 1.0f);
  }));
  const std::vector<Follicle> fs = place_follicles(m, s, 0);
  ASSERT_GT(fs.size(), 1000u);
  expect_valid_follicles(m, fs);
  expect_spacing_rule(m, s, fs);
  // Maximal: every probe is within reach of a follicle (its spacing, or the
  // probe's, plus a quarter leaf).
  const std::vector<glm::dvec3> p = positions(m, fs);
  int beyond = 0, probes = 0;
  for (int j = 0; j <= 50; ++j)
    for (int i = 0; i <= 50; ++i, ++probes) {
      const glm::dvec3 q(i / 50.0, j / 50.0, 0.0);
      const double r = spacing_at(s, glm::vec2(float(q.x), float(q.y)));
      bool reached = false;
      for (std::size_t k = 0; k < fs.size() && !reached; ++k)
        reached = glm::length(p[k] - q) < 1.25 * std::max(r, spacing_at(s, fs[k].uv));
      beyond += reached ? 0 : 1;
    }
  EXPECT_EQ(beyond, 0) << "of " << probes;
}

TEST(Placement, NothingWhereDensityIsZero) {
  const Mesh m = grid_mesh(10, 10);
  FeatherSystem s = constant_system(0.04f);
  // Density 0 for u < 0.5, 1 beyond; a sharp step between two texels.
  s.density = map_attribute(make_map(
      16, 16, [](float u, float) { return glm::vec4(u < 0.5f ? 0.0f : 1.0f, 0.0f, 0.0f, 1.0f); }));
  const std::vector<Follicle> fs = place_follicles(m, s, 0);
  ASSERT_GT(fs.size(), 50u);
  for (const Follicle& f : fs) {
    EXPECT_GT(s.density.at(f.uv), 0.0f) << describe(f);
    EXPECT_GT(f.uv.x, 0.46f) << describe(f);  // the step is bilinear over one texel
  }
  // And the right half is covered.
  const std::vector<glm::dvec3> p = positions(m, fs);
  for (int j = 0; j <= 20; ++j)
    for (int i = 0; i <= 10; ++i) {
      const glm::dvec3 q(0.55 + 0.045 * i, j / 20.0, 0.0);
      EXPECT_LE(nearest(p, q), 1.25 * 0.04) << q.x << ", " << q.y;
    }
}

TEST(Placement, NothingGrowsOnBareSkin) {
  // The groom's bare map: the left half of the square is bare.
  const Mesh m = grid_mesh(4, 4);
  FeatherSystem s = constant_system(0.03f);
  const std::size_t all = place_follicles(m, s, 0).size();
  s.bare = make_map(64, 64, [](float u, float) {
    return glm::vec4(u < 0.5f ? 1.0f : 0.0f, 0.0f, 0.0f, 1.0f);
  });
  const std::vector<Follicle> fs = place_follicles(m, s, 0);
  expect_valid_follicles(m, fs);
  for (const Follicle& f : fs) EXPECT_LT(s.bare->sample(f.uv).r, 0.5f) << describe(f);
  EXPECT_GT(double(fs.size()), 0.4 * double(all));
  EXPECT_LT(double(fs.size()), 0.6 * double(all));
  // An explicit follicle on bare skin is an error that names it; off it, it grows.
  s.follicles = {{0.75f, 0.5f}};
  EXPECT_EQ(place_follicles(m, s, 0).size(), fs.size() + 1);
  s.follicles = {{0.25f, 0.5f}};
  try {
    place_follicles(m, s, 0);
    FAIL() << "a follicle on bare skin";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("explicit follicle at uv (0.25, 0.5) lies on bare skin"),
              std::string::npos)
        << e.what();
  }
}

TEST(Placement, RegionMaskRespected) {
  // Two triangles, a small painted disc well inside one of them: the
  // sampling must look inside large triangles.
  const Mesh m = grid_mesh(1, 1);
  FeatherSystem s = constant_system(0.02f);
  const glm::vec2 centre(0.2f, 0.8f);  // 0.19 from the nearest centroid
  s.region = make_map(128, 128, [&](float u, float v) {
    const bool inside = glm::length(glm::vec2(u, v) - centre) < 0.08f;
    return glm::vec4(inside ? 1.0f : 0.0f, 0.0f, 0.0f, 1.0f);
  });
  const std::vector<Follicle> fs = place_follicles(m, s, 0);
  ASSERT_GT(fs.size(), 20u);
  expect_valid_follicles(m, fs);
  for (const Follicle& f : fs) {
    EXPECT_GE(s.region->sample(f.uv).r, 0.5f) << describe(f);
    EXPECT_LT(glm::length(f.uv - centre), 0.08f + 1.0f / 128.0f) << describe(f);
  }
  // The disc is covered: about 0.66 follicles per r^2 inside, and more at
  // its rim, where a follicle has fewer neighbours: 10 to 25 % more for a
  // disc of radius 4 r (36 to 41 over ten seeds).
  const double expected = 0.66 * kPi * 0.08 * 0.08 / (0.02 * 0.02);
  EXPECT_GT(double(fs.size()), expected);
  EXPECT_LT(double(fs.size()), 1.4 * expected);
  const std::vector<glm::dvec3> p = positions(m, fs);
  for (int j = -8; j <= 8; ++j)
    for (int i = -8; i <= 8; ++i) {
      const glm::dvec3 q(centre.x + 0.008 * i, centre.y + 0.008 * j, 0.0);
      if (glm::length(glm::dvec2(q) - glm::dvec2(centre)) > 0.065) continue;
      EXPECT_LE(nearest(p, q), 1.25 * 0.02) << q.x << ", " << q.y;
    }
}

TEST(Placement, CoarseRegionMapOnLargeTriangles) {
  // A 4 x 4 map with one texel inside, centred at uv (0.125, 0.625), far
  // from the corners and centroids of the two triangles; bilinear, its
  // red channel is >= 0.5 on a rounded diamond about 0.2 across.
  const Mesh m = grid_mesh(1, 1);
  FeatherSystem s = constant_system(0.01f);
  s.region = make_map(4, 4, [](float u, float v) {
    const bool inside = std::fabs(u - 0.125f) < 0.01f && std::fabs(v - 0.625f) < 0.01f;
    return glm::vec4(inside ? 1.0f : 0.0f, 0.0f, 0.0f, 1.0f);
  });
  const std::vector<Follicle> fs = place_follicles(m, s, 0);
  ASSERT_GT(fs.size(), 50u);
  for (const Follicle& f : fs) EXPECT_GE(s.region->sample(f.uv).r, 0.5f) << describe(f);
  // Inside, away from the rim by a quarter spacing, every point is covered.
  const std::vector<glm::dvec3> p = positions(m, fs);
  int probes = 0;
  for (int j = 0; j <= 60; ++j)
    for (int i = 0; i <= 60; ++i) {
      const glm::vec2 uv(0.125f + (float(i) - 30.0f) * 0.004f,
                         0.625f + (float(j) - 30.0f) * 0.004f);
      bool inside = true;
      for (const glm::vec2 d : {glm::vec2(0.0025f, 0.0f), glm::vec2(-0.0025f, 0.0f),
                                glm::vec2(0.0f, 0.0025f), glm::vec2(0.0f, -0.0025f)})
        inside = inside && s.region->sample(uv + d).r >= 0.5f;
      if (!inside) continue;
      ++probes;
      EXPECT_LE(nearest(p, glm::dvec3(uv.x, uv.y, 0.0)), 1.25 * 0.01) << uv.x << ", " << uv.y;
    }
  EXPECT_GT(probes, 500);
}

TEST(Placement, RegionMapMissingRedIsOutside) {
  const Mesh m = grid_mesh(4, 4);
  FeatherSystem s = constant_system(0.05f);
  s.region = make_map(4, 4, [](float, float) { return glm::vec4(0.49f, 1.0f, 1.0f, 1.0f); });
  EXPECT_TRUE(place_follicles(m, s, 0).empty());
}

// ---------------------------------------------------------------------------
// Explicit follicles.

TEST(Placement, ExplicitFolliclesPlacedExactly) {
  const Mesh m = grid_mesh(7, 5, 2.0f, 1.0f);  // position = (2 u, v, 0)
  FeatherSystem s = constant_system(0.2f);
  // Inside triangles, on a shared edge and corner, and on the outer corners.
  s.follicles = {glm::vec2(0.1f, 0.2f),
                 glm::vec2(0.5f, 0.5f),
                 glm::vec2(0.0f, 0.0f),
                 glm::vec2(1.0f, 1.0f),
                 glm::vec2(3.0f / 7.0f, 0.4f),
                 glm::vec2(0.9f, 0.05f)};
  const std::vector<Follicle> fs = place_follicles(m, s, 2);
  ASSERT_GT(fs.size(), s.follicles.size());
  const std::size_t sampled = fs.size() - s.follicles.size();
  expect_valid_follicles(m, fs);
  for (std::size_t k = 0; k < s.follicles.size(); ++k) {
    const Follicle& f = fs[sampled + k];
    const glm::vec2 uv = s.follicles[k];
    EXPECT_EQ(f.uv, uv);
    EXPECT_EQ(f.id, (std::uint64_t(2) << 40) | (sampled + k));
    const glm::vec3 p = follicle_position(m, m.points, f);
    EXPECT_NEAR(p.x, 2.0f * uv.x, 1e-5f) << k;
    EXPECT_NEAR(p.y, uv.y, 1e-5f) << k;
    EXPECT_EQ(p.z, 0.0f);
  }
  // The sampled follicles do not depend on the explicit ones.
  FeatherSystem without = s;
  without.follicles.clear();
  const std::vector<Follicle> plain = place_follicles(m, without, 2);
  ASSERT_EQ(plain.size(), sampled);
  EXPECT_TRUE(same(plain, std::vector<Follicle>(fs.begin(), fs.begin() + long(sampled))));
}

TEST(Placement, ExplicitFolliclesOnASphereSeamAndPoles) {
  const Mesh m = sphere_mesh(12, 24);
  FeatherSystem s = constant_system(0.3f);
  s.density = Attribute{0.0f};  // only the explicit ones
  // The pole bands have one triangle per UV quad: (0.32, 0.95) and
  // (0.67, 0.01) are on them, (0.3, 0.95) and (0.7, 0.01) are not.
  s.follicles = {glm::vec2(0.0f, 0.5f), glm::vec2(1.0f, 0.5f), glm::vec2(0.32f, 0.95f),
                 glm::vec2(0.67f, 0.01f), glm::vec2(0.125f, 0.25f)};
  const std::vector<Follicle> fs = place_follicles(m, s, 0);
  ASSERT_EQ(fs.size(), s.follicles.size());
  expect_valid_follicles(m, fs);
  for (std::size_t k = 0; k < fs.size(); ++k) {
    EXPECT_EQ(fs[k].id, k);
    const glm::vec3 p = follicle_position(m, m.points, fs[k]);
    EXPECT_NEAR(glm::length(p), 1.0f, 0.02f) << k;  // on the faceted sphere
    const float theta = kPi * (1.0f - s.follicles[k].y);
    EXPECT_NEAR(p.y, std::cos(theta), 0.02f) << k;
  }
  for (const glm::vec2 off : {glm::vec2(0.3f, 0.95f), glm::vec2(0.7f, 0.01f)}) {
    s.follicles = {off};
    const std::string e = error_of([&] { place_follicles(m, s, 0); });
    EXPECT_NE(e.find("lies on no triangle"), std::string::npos) << e;
  }
}

// ---------------------------------------------------------------------------
// Errors.

TEST(Placement, MapWithoutUvsIsAnError) {
  const Mesh m = grid_mesh(4, 4, 1.0f, 1.0f, false);
  const auto map = make_map(2, 2, [](float, float) { return glm::vec4(1.0f); });
  FeatherSystem s = constant_system(0.1f);
  s.length = map_attribute(map);
  std::string e = error_of([&] { place_follicles(m, s, 0); });
  EXPECT_NE(e.find("system 'body'"), std::string::npos) << e;
  EXPECT_NE(e.find("length"), std::string::npos) << e;
  EXPECT_NE(e.find("UVs"), std::string::npos) << e;

  s = constant_system(0.1f);
  s.density = map_attribute(map);
  e = error_of([&] { place_follicles(m, s, 0); });
  EXPECT_NE(e.find("density"), std::string::npos) << e;

  s = constant_system(0.1f);
  s.region = map;
  e = error_of([&] { place_follicles(m, s, 0); });
  EXPECT_NE(e.find("region"), std::string::npos) << e;

  s = constant_system(0.1f);
  s.follicles = {glm::vec2(0.5f)};
  e = error_of([&] { place_follicles(m, s, 0); });
  EXPECT_NE(e.find("UVs"), std::string::npos) << e;
}

TEST(Placement, UvOffTheMeshIsAnError) {
  const Mesh m = grid_mesh(4, 4);
  FeatherSystem s = constant_system(0.1f);
  s.name = "wing";
  s.follicles = {glm::vec2(0.5f, 0.5f), glm::vec2(1.25f, 0.5f)};
  const std::string e = error_of([&] { place_follicles(m, s, 0); });
  EXPECT_NE(e.find("system 'wing'"), std::string::npos) << e;
  EXPECT_NE(e.find("(1.25, 0.5)"), std::string::npos) << e;

  // A hole in the UV layout: drop the triangles of the middle quads.
  Mesh holed = grid_mesh(4, 4);
  std::vector<glm::ivec3> tris, tuvs;
  for (std::size_t t = 0; t < holed.triangles.size(); ++t) {
    const glm::vec2 c = (holed.uvs[std::size_t(holed.triangle_uvs[t].x)] +
                         holed.uvs[std::size_t(holed.triangle_uvs[t].y)] +
                         holed.uvs[std::size_t(holed.triangle_uvs[t].z)]) /
                        3.0f;
    if (c.x > 0.25f && c.x < 0.75f && c.y > 0.25f && c.y < 0.75f) continue;
    tris.push_back(holed.triangles[t]);
    tuvs.push_back(holed.triangle_uvs[t]);
  }
  holed.triangles = tris;
  holed.triangle_uvs = tuvs;
  holed.triangle_polygon.assign(tris.size(), 0);
  s.follicles = {glm::vec2(0.5f, 0.5f)};
  EXPECT_NE(error_of([&] { place_follicles(holed, s, 0); }).find("(0.5, 0.5)"), std::string::npos);
  s.follicles = {glm::vec2(0.1f, 0.1f)};
  EXPECT_EQ(place_follicles(holed, s, 0).back().uv, glm::vec2(0.1f, 0.1f));
}

TEST(Placement, TooManyFolliclesIsRefusedBeforehand) {
  const Mesh m = grid_mesh(2, 2, 100.0f, 100.0f);
  FeatherSystem s = constant_system(0.01f);
  s.max_follicles = 2000000;
  const auto start = std::chrono::steady_clock::now();
  const std::string e = error_of([&] { place_follicles(m, s, 0); });
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  // 0.66 per r^2 over 10,000 square units.
  const std::string head = "system 'body': about ";
  const std::string tail = " follicles would be placed, more than max_follicles 2000000";
  ASSERT_EQ(e.substr(0, head.size()), head) << e;
  ASSERT_GT(e.size(), head.size() + tail.size());
  EXPECT_EQ(e.substr(e.size() - tail.size()), tail) << e;
  const double about = std::stod(e.substr(head.size(), e.size() - head.size() - tail.size()));
  EXPECT_NEAR(about, 6.6e7, 1e5) << e;
  EXPECT_LT(seconds, 0.5);  // refused before generating

  // Just under and just over a small limit.
  const Mesh sq = grid_mesh(4, 4);
  FeatherSystem t = constant_system(0.05f);
  const std::size_t n = place_follicles(sq, t, 0).size();
  t.max_follicles = int(n * 2);
  EXPECT_EQ(place_follicles(sq, t, 0).size(), n);
  t.max_follicles = int(n / 2);
  EXPECT_NE(error_of([&] { place_follicles(sq, t, 0); }).find("max_follicles"), std::string::npos);
}

TEST(Placement, BadLengthDensityOrSpacingIsAnError) {
  const Mesh m = grid_mesh(4, 4);
  FeatherSystem s = constant_system(0.1f);
  s.length = Attribute{0.0f};
  std::string e = error_of([&] { place_follicles(m, s, 0); });
  EXPECT_NE(e.find("system 'body'"), std::string::npos) << e;
  EXPECT_NE(e.find("length"), std::string::npos) << e;

  s.length = Attribute{std::nanf("")};
  EXPECT_NE(error_of([&] { place_follicles(m, s, 0); }).find("length"), std::string::npos);

  // A length map painted to 0 (or below) on the right half grows nothing
  // there, as docs/groom.md says ...
  s.length = map_attribute(make_map(
      8, 8, [](float u, float) { return glm::vec4(u < 0.5f ? 0.1f : -0.1f, 0.0f, 0.0f, 1.0f); }));
  const std::vector<Follicle> left = place_follicles(m, s, 0);
  ASSERT_FALSE(left.empty());
  for (const Follicle& f : left) EXPECT_GT(s.length.at(f.uv), 0.0f) << f.uv.x << " " << f.uv.y;
  // ... and a non-finite length where density > 0 is still an error, naming the uv.
  s.length = map_attribute(make_map(8, 8, [](float u, float) {
    return glm::vec4(u < 0.5f ? 0.1f : std::nanf(""), 0.0f, 0.0f, 1.0f);
  }));
  e = error_of([&] { place_follicles(m, s, 0); });
  EXPECT_NE(e.find("length is "), std::string::npos) << e;
  EXPECT_NE(e.find(" at uv ("), std::string::npos) << e;
  // ... and no error where nothing grows.
  s.density = map_attribute(make_map(
      8, 8, [](float u, float) { return glm::vec4(u < 0.3f ? 1.0f : 0.0f, 0.0f, 0.0f, 1.0f); }));
  s.spacing_factor = 0.5f;
  EXPECT_FALSE(place_follicles(m, s, 0).empty());

  s = constant_system(0.1f);
  s.density = Attribute{std::nanf("")};
  EXPECT_NE(error_of([&] { place_follicles(m, s, 0); }).find("density"), std::string::npos);

  s = constant_system(0.1f);
  s.spacing_factor = -1.0f;
  EXPECT_NE(error_of([&] { place_follicles(m, s, 0); }).find("spacing"), std::string::npos);
}

TEST(Placement, BadTriangleIndicesAreAnError) {
  Mesh m = grid_mesh(2, 2);
  m.triangles[3].y = 99;
  const std::string e = error_of([&] { place_follicles(m, constant_system(0.1f), 0); });
  EXPECT_NE(e.find("system 'body': triangle 3 refers to point 99"), std::string::npos) << e;
}

TEST(Placement, EmptyMeshGivesOnlyNothing) {
  const Mesh m;
  EXPECT_TRUE(place_follicles(m, constant_system(0.1f), 0).empty());
}

}  // namespace
}  // namespace feathers
