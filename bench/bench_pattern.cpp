// Pigmentation patterns: one MCLONE simulation that ends with 5,000 cells
// (Table 2's parameters for Figure 7, without anisotropy), and colour
// lookups per barb point through the feather-space raster and the kd-tree,
// against a brute-force scan of the same pattern on the same points. Run it
// pinned to one core:
//   taskset -c 1 bench/bench_pattern
#include "feathers/pattern/pattern.h"

#include <benchmark/benchmark.h>

#include <vector>

namespace {

using namespace feathers;

/// 4,375 static cells and 78 that divide three times: 5,000 at the end.
PatternParams five_thousand(float w_r) {
  PatternParams p;
  p.colors = {glm::vec3(0.03f), glm::vec3(0.8f)};
  p.segments.resize(1);
  PatternStage st;
  st.time = 30.0f;
  st.rho = 18.0f;
  st.w_r = w_r;
  st.w_d = 0.1f;
  st.spread = 0.0f;
  st.mitosis_time = {10.0f, 150.0f};
  st.adhesion[0][0] = 0.9f;
  st.adhesion[1][1] = 0.6f;
  st.initial = {78, 4376};
  p.segments[0].stages.push_back(st);
  return p;
}

const PatternShape& shape() {
  static const PatternShape s = pattern_shape(VaneShape{});
  return s;
}

void BM_Simulate5000(benchmark::State& state) {
  const PatternParams p = five_thousand(float(state.range(0)) / 10.0f);
  std::size_t cells = 0;
  for (auto _ : state) {
    const SimulationResult r = simulate_mclone(p, shape(), 1, 1);
    cells = r.cells.size();
    benchmark::DoNotOptimize(r.cells.data());
  }
  state.counters["cells"] = double(cells);
  state.counters["s/simulation"] = benchmark::Counter(
      1.0, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_Simulate5000)->Arg(24)->Arg(30)->Unit(benchmark::kMillisecond)->Iterations(2);

struct Lookups {
  Pattern pattern;
  std::vector<int> side;
  std::vector<float> t, s;
  Lookups() {
    pattern = simulate_pattern(five_thousand(2.4f), shape(), 1);
    PatternRandom rng(2);
    for (int i = 0; i < 100000; ++i) {
      side.push_back(int(rng.next() & 1u));
      t.push_back(shape().t_first + float(rng.uniform()) * (shape().t_last - shape().t_first));
      s.push_back(float(rng.uniform()));
    }
  }
};

const Lookups& lookups() {
  static const Lookups l;
  return l;
}

enum class Method { kRaster, kTree, kBruteForce };

template <Method kMethod>
void BM_Lookup(benchmark::State& state) {
  const Lookups& l = lookups();
  glm::vec3 sum(0.0f);
  // The scan is slow: a fiftieth of the points.
  const std::size_t n = kMethod == Method::kBruteForce ? l.t.size() / 50 : l.t.size();
  for (auto _ : state) {
    for (std::size_t i = 0; i < n; ++i) {
      if (kMethod == Method::kRaster) {
        sum += l.pattern.color_fast(l.side[i], l.t[i], l.s[i]);
      } else {
        const std::int64_t k = kMethod == Method::kTree
                                   ? l.pattern.cell_at(l.side[i], l.t[i], l.s[i])
                                   : l.pattern.cell_at_brute_force(l.side[i], l.t[i], l.s[i]);
        sum += l.pattern.colors[l.pattern.cells[std::size_t(k)].type];
      }
    }
    benchmark::DoNotOptimize(sum);
  }
  state.counters["cells"] = double(l.pattern.cells.size());
  state.counters["lookups/s"] =
      benchmark::Counter(double(state.iterations()) * double(n), benchmark::Counter::kIsRate);
}
BENCHMARK_TEMPLATE(BM_Lookup, Method::kRaster)->Name("BM_Lookup/raster")->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_Lookup, Method::kTree)->Name("BM_Lookup/kd_tree")->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_Lookup, Method::kBruteForce)->Name("BM_Lookup/brute_force")->Unit(benchmark::kMillisecond);

/// Decoding a pattern file: what the DSO's cache does once per file (checks,
/// kd-trees and the raster).
void BM_Decode(benchmark::State& state) {
  const std::string bytes = encode_pattern(lookups().pattern);
  for (auto _ : state) {
    Pattern p;
    std::string error;
    benchmark::DoNotOptimize(decode_pattern(bytes, p, &error));
  }
  state.counters["bytes"] = double(bytes.size());
}
BENCHMARK(BM_Decode)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
