// SkinQuery on a 100,000-triangle UV sphere: building the BVH for a frame
// (fresh, or refittable), refitting it to the next frame (or rebuilding it
// through refit()), and closest-point queries per second, beside a brute
// force over every triangle on the same points.
#include "feathers/solvers/skin_query.h"

#include <benchmark/benchmark.h>

#include <glm/geometric.hpp>

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

namespace {

using namespace feathers;

/// A UV sphere of 250 slices and 201 stacks: 100,000 triangles.
Mesh sphere() {
  Mesh m;
  const int slices = 250, stacks = 201;
  const double pi = 3.14159265358979323846;
  m.points.push_back({0, 1, 0});
  for (int j = 1; j < stacks; ++j)
    for (int i = 0; i < slices; ++i) {
      const double th = pi * j / stacks, ph = 2.0 * pi * i / slices;
      m.points.push_back(glm::vec3(std::sin(th) * std::cos(ph), std::cos(th), std::sin(th) * std::sin(ph)));
    }
  m.points.push_back({0, -1, 0});
  const int south = int(m.points.size()) - 1;
  auto ring = [&](int j, int i) { return 1 + (j - 1) * slices + (i % slices); };
  for (int i = 0; i < slices; ++i) m.triangles.push_back({0, ring(1, i + 1), ring(1, i)});
  for (int j = 1; j + 1 < stacks; ++j)
    for (int i = 0; i < slices; ++i) {
      m.triangles.push_back({ring(j, i), ring(j + 1, i + 1), ring(j, i + 1)});
      m.triangles.push_back({ring(j, i), ring(j + 1, i), ring(j + 1, i + 1)});
    }
  for (int i = 0; i < slices; ++i) m.triangles.push_back({south, ring(stacks - 1, i), ring(stacks - 1, i + 1)});
  return m;
}

/// Frame f of a gentle animation: a squash and a sway.
std::vector<glm::vec3> frame(const Mesh& m, int f) {
  std::vector<glm::vec3> p = m.points;
  const float s = 0.05f * std::sin(0.3f * float(f));
  for (glm::vec3& v : p) v = glm::vec3(v.x * (1.0f + s) + 0.1f * s * v.y, v.y * (1.0f - s), v.z);
  return p;
}

/// Query points near the skin, as feather CVs are: within 0.1 of it.
std::vector<glm::vec3> query_points(std::size_t n) {
  std::mt19937 rng(1);
  std::vector<glm::vec3> out;
  while (out.size() < n) {
    glm::vec3 v(float(rng()) / 4294967296.0f * 2.0f - 1.0f, float(rng()) / 4294967296.0f * 2.0f - 1.0f,
                float(rng()) / 4294967296.0f * 2.0f - 1.0f);
    const float l = glm::length(v);
    if (l < 1e-3f || l > 1.0f) continue;
    out.push_back(v * ((0.9f + 0.2f * float(rng()) / 4294967296.0f) / l));
  }
  return out;
}

const Mesh& mesh() {
  static const Mesh m = sphere();
  return m;
}

SkinQuery::Build build_of(const benchmark::State& state) {
  return state.range(0) ? SkinQuery::Build::kRefittable : SkinQuery::Build::kFresh;
}

void label(benchmark::State& state) {
  state.SetLabel(state.range(0) ? "refittable" : "fresh (medium)");
}

/// A SkinQuery made from nothing for one frame.
void BM_SkinBuild(benchmark::State& state) {
  const Mesh& m = mesh();
  const std::vector<glm::vec3> p = frame(m, 0);
  const std::vector<glm::vec3> n = vertex_normals(m, p);
  for (auto _ : state) {
    SkinQuery q(m, p, n, build_of(state));
    benchmark::DoNotOptimize(q);
  }
  label(state);
  state.counters["triangles"] = double(m.triangles.size());
}
BENCHMARK(BM_SkinBuild)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

/// The next frame of an existing SkinQuery: refit() (rebuilds a fresh BVH,
/// refits a refittable one). Vertex normals are computed outside the timing.
void BM_SkinRefit(benchmark::State& state) {
  const Mesh& m = mesh();
  std::vector<std::vector<glm::vec3>> p, n;
  for (int f = 0; f < 2; ++f) {
    p.push_back(frame(m, f));
    n.push_back(vertex_normals(m, p.back()));
  }
  SkinQuery q(m, p[0], n[0], build_of(state));
  std::size_t f = 0;
  for (auto _ : state) {
    f ^= 1u;
    q.refit(p[f], n[f]);
  }
  label(state);
}
BENCHMARK(BM_SkinRefit)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

/// Closest point and inside-ness per query, one thread, on a BVH built for
/// frame 0 and then moved to frame 1 (as across an animation).
void BM_SkinClosest(benchmark::State& state) {
  const Mesh& m = mesh();
  const std::vector<glm::vec3> p0 = frame(m, 0), p1 = frame(m, 1);
  SkinQuery q(m, p0, vertex_normals(m, p0), build_of(state));
  q.refit(p1, vertex_normals(m, p1));
  const std::vector<glm::vec3> pts = query_points(1u << 14);
  std::size_t i = 0;
  for (auto _ : state) {
    bool in = false;
    benchmark::DoNotOptimize(q.closest(pts[i], in));
    benchmark::DoNotOptimize(in);
    i = (i + 1) & (pts.size() - 1);
  }
  state.SetItemsProcessed(state.iterations());
  label(state);
}
BENCHMARK(BM_SkinClosest)->Arg(0)->Arg(1);

/// The baseline: brute force over every triangle (projection, else edges).
void BM_SkinClosestBruteForce(benchmark::State& state) {
  const Mesh& m = mesh();
  const std::vector<glm::vec3> pts = query_points(64);
  std::size_t i = 0;
  for (auto _ : state) {
    const glm::vec3 q = pts[i];
    float best = 1e30f;
    for (const glm::ivec3& t : m.triangles) {
      const glm::vec3 a = m.points[std::size_t(t.x)], b = m.points[std::size_t(t.y)], c = m.points[std::size_t(t.z)];
      const glm::vec3 n = glm::cross(b - a, c - a);
      const glm::vec3 x = q - (glm::dot(q - a, n) / glm::dot(n, n)) * n;
      float d2;
      if (glm::dot(glm::cross(b - x, c - x), n) >= 0 && glm::dot(glm::cross(c - x, a - x), n) >= 0 &&
          glm::dot(glm::cross(a - x, b - x), n) >= 0) {
        d2 = glm::dot(q - x, q - x);
      } else {
        d2 = 1e30f;
        const glm::vec3 e[3][2] = {{a, b}, {b, c}, {c, a}};
        for (const auto& s : e) {
          const glm::vec3 d = s[1] - s[0];
          const float u = glm::clamp(glm::dot(q - s[0], d) / glm::dot(d, d), 0.0f, 1.0f);
          const glm::vec3 y = s[0] + u * d;
          d2 = std::min(d2, glm::dot(q - y, q - y));
        }
      }
      best = std::min(best, d2);
    }
    benchmark::DoNotOptimize(best);
    i = (i + 1) % pts.size();
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_SkinClosestBruteForce)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
