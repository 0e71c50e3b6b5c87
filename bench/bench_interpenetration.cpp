// resolve_interpenetration on 10,000 feathers on a unit sphere (a Fibonacci
// lattice from the north pole down to y = -0.6, the sink of the flow left bare, every feather pointing south and rising 15 degrees off the skin,
// long enough to overlap its neighbours like shingles), one motion sample, at
// default_options(). Reports seconds per solve, the close probes before and
// after, and (once, outside the timing) the piercing barb segments before and
// after (count_close_pairs).
#include "feathers/core/vane.h"
#include "feathers/solvers/interpenetration.h"

#include <benchmark/benchmark.h>

#include <glm/geometric.hpp>

#include <cmath>
#include <vector>

namespace {

using namespace feathers;

std::vector<Feather> sphere_feathers(int n) {
  const float pi = 3.14159265358979f;
  const float golden = pi * (3.0f - std::sqrt(5.0f));
  const float spacing = std::sqrt(4.0f * pi * 0.79f / float(n));
  const float length = 3.0f * spacing;
  const float inclination = 15.0f * pi / 180.0f;
  const VaneShape shape;
  std::vector<Feather> v;
  v.reserve(std::size_t(n));
  for (int i = 0; i < n; ++i) {
    const float y = 0.98f - 1.58f * (float(i) + 0.5f) / float(n);
    const float r = std::sqrt(1.0f - y * y);
    const float phi = golden * float(i);
    const glm::vec3 normal(r * std::cos(phi), y, r * std::sin(phi));
    // South: the tangent toward -y.
    const glm::vec3 south = glm::normalize(glm::vec3(0, -1, 0) - normal * (-normal.y));
    const glm::vec3 dir = std::cos(inclination) * south + std::sin(inclination) * normal;
    Feather f;
    f.id = std::uint64_t(i) * 2654435761u;
    f.params[kLeft] = f.params[kRight] = vane_params(shape);
    f.barb_density = 60.0f / length;
    f.barb_width_root = 0.004f * length;
    f.barb_width_tip = 0.001f * length;
    f.rachis_width_root = 0.01f * length;
    f.rachis_width_tip = 0.003f * length;
    FeatherPose p;
    p.rachis = {normal, normal + dir * (length / 3.0f), normal + dir * (2.0f * length / 3.0f),
                normal + dir * length};
    p.skin_normal = normal;
    build_vane(shape, p);
    f.poses.push_back(p);
    v.push_back(f);
  }
  return v;
}

void BM_ResolveSphere(benchmark::State& state) {
  const std::vector<Feather> start = sphere_feathers(int(state.range(0)));
  const InterpenetrationOptions o = default_options(start);
  InterpenetrationStats st;
  for (auto _ : state) {
    state.PauseTiming();
    std::vector<Feather> v = start;
    state.ResumeTiming();
    st = resolve_interpenetration(v, o);
    benchmark::DoNotOptimize(v.data());
  }
  state.counters["feathers"] = double(start.size());
  state.counters["close_before"] = double(st.close_before);
  state.counters["close_after"] = double(st.close_after);
  state.counters["moved"] = double(st.moved);
  state.counters["rounds"] = double(st.rounds);
  if (state.range(0) <= 10000) {
    std::vector<Feather> v = start;
    resolve_interpenetration(v, o);
    state.counters["piercing_before"] = double(count_close_pairs(start));
    state.counters["piercing_after"] = double(count_close_pairs(v));
  }
  state.counters["feathers_per_s"] =
      benchmark::Counter(double(start.size()), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_ResolveSphere)->Arg(10000)->Unit(benchmark::kSecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
