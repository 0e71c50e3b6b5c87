// Cubic Bezier evaluation: De Casteljau's algorithm against the Bernstein
// form, on the same curves and parameters. The DSO's kernel uses the
// Bernstein form; this measures whether that choice still pays.
#include "feathers/core/bezier.h"

#include <benchmark/benchmark.h>

#include <vector>

namespace {

using namespace feathers;

struct Workload {
  std::vector<Cubic3> curves;
  std::vector<float> t;
  Workload() {
    for (int i = 0; i < 64; ++i) {
      const float a = float(i) * 0.1f;
      curves.push_back({glm::vec3(a, 0, 0), glm::vec3(a, 1, 0.5f), glm::vec3(a + 0.5f, 2, 0.2f),
                        glm::vec3(a + 1, 3, -0.4f)});
    }
    for (int i = 0; i < 256; ++i) t.push_back(float(i) / 255.0f);
  }
};

const Workload& workload() {
  static const Workload w;
  return w;
}

template <glm::vec3 (*Eval)(const Cubic3&, float)>
void BM_Evaluate(benchmark::State& state) {
  const Workload& w = workload();
  glm::vec3 sum(0.0f);
  for (auto _ : state) {
    for (const Cubic3& c : w.curves)
      for (float t : w.t) sum += Eval(c, t);
    benchmark::DoNotOptimize(sum);
  }
  state.counters["evaluations/s"] = benchmark::Counter(
      double(state.iterations()) * double(w.curves.size() * w.t.size()),
      benchmark::Counter::kIsRate);
}

glm::vec3 de_casteljau(const Cubic3& c, float t) { return bezier_de_casteljau(c, t); }
glm::vec3 bernstein(const Cubic3& c, float t) { return bezier_eval(c, t); }

BENCHMARK_TEMPLATE(BM_Evaluate, de_casteljau)->Name("BM_Bezier/de_casteljau");
BENCHMARK_TEMPLATE(BM_Evaluate, bernstein)->Name("BM_Bezier/bernstein");

}  // namespace

BENCHMARK_MAIN();
