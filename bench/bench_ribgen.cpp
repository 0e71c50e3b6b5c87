// ribgen's time and bytes per frame: the example creature, and 10,000
// feathers on a 100,000-triangle mesh (a UV sphere made here), without the
// solvers, with the default ones and with all of them; and the example
// without solvers in each RIB encoding (ASCII, binary, either gzipped).
// Generator::write_frame is timed, files and all, into a temporary
// folder; follicle placement and a first frame happen once, outside the
// timing.
#include "feathers/frames/generator.h"
#include "feathers/io/cache.h"
#include "feathers/io/groom.h"

#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

namespace {

namespace fs = std::filesystem;
using namespace feathers;

struct TempDir {
  fs::path path;
  TempDir() {
    std::string t = (fs::temp_directory_path() / "feathers-bench-XXXXXX").string();
    path = ::mkdtemp(t.data());
  }
  ~TempDir() { fs::remove_all(path); }
};

/// A UV sphere of `rings` x `segments` quads (two triangles each), and two
/// frames of a gentle squash.
void write_sphere(const fs::path& dir, int rings, int segments) {
  Mesh m;
  const float pi = 3.14159265358979f;
  for (int j = 0; j <= rings; ++j)
    for (int i = 0; i <= segments; ++i) {
      const float th = pi * (0.02f + 0.96f * float(j) / float(rings));
      const float ph = 2.0f * pi * float(i) / float(segments);
      m.points.push_back({std::sin(th) * std::cos(ph), std::cos(th), std::sin(th) * std::sin(ph)});
      m.uvs.push_back({float(i) / float(segments), 1.0f - float(j) / float(rings)});
    }
  const int row = segments + 1;
  for (int j = 0; j < rings; ++j)
    for (int i = 0; i < segments; ++i) {
      const int a = j * row + i, b = a + 1, c = a + row + 1, d = a + row;
      m.polygon_sizes.push_back(4);
      for (int v : {a, d, c, b}) {
        m.polygon_vertices.push_back(v);
        m.polygon_uvs.push_back(v);
      }
    }
  write_obj((dir / "sphere.obj").string(), m, m.points);
  std::vector<std::vector<glm::vec3>> frames(2, m.points);
  for (auto& p : frames[1]) p.y *= 0.97f;
  write_pc2((dir / "sphere.pc2").string(), frames, 1.0f, 1.0f);
  std::ofstream g(dir / "sphere.groom.json");
  g << R"({"cache": {"rest": "sphere.obj", "pc2": "sphere.pc2"}, "frames": "1-2", "name": "sphere",
  "systems": [{"name": "body", "length": 0.1, "spacing": 0.288, "barbs": 60, "inclination": 20}]})";
}

/// Times write_frame with the groom's solvers (the barb solver and coherent
/// frames by default), with every solver switched off, or with every one on
/// (barbs, coherence, slide, interpenetration and dynamics).
void run(benchmark::State& state, const std::string& groom_path, int frame, long solvers,
         RibFormat format = RibFormat::kAscii, RibCompression compression = RibCompression::kNone) {
  TempDir out;
  RibgenOptions options;
  options.out_dir = out.path.string();
  options.rib_format = format;
  options.rib_compression = compression;
  Groom groom = read_groom(groom_path);
  if (solvers == 0) {
    groom.solvers.barbs = groom.solvers.coherence = groom.solvers.interpenetration = false;
    groom.solvers.slide = false;
    groom.solvers.dynamics.enabled = false;
  } else if (solvers == 2) {
    groom.solvers.barbs = groom.solvers.coherence = groom.solvers.interpenetration = true;
    groom.solvers.slide = true;
    groom.solvers.dynamics.enabled = true;
  }
  Generator gen(groom, options);
  if (gen.simulated()) gen.simulate(frame - 1, frame);  // outside the timing
  // One frame outside the timing: a ribgen worker writes many frames, and
  // from its second on reuses the memory its first allocated.
  FrameStats last = gen.write_frame(frame);
  for (auto _ : state) last = gen.write_frame(frame);
  state.counters["feathers"] = double(last.feathers);
  state.counters["bytes/frame"] = double(last.bytes);
  state.counters["s/frame"] = benchmark::Counter(double(state.iterations()),
                                                 benchmark::Counter::kIsRate |
                                                     benchmark::Counter::kInvert);
  state.SetBytesProcessed(std::int64_t(state.iterations()) * std::int64_t(last.bytes));
}

void BM_RibgenExample(benchmark::State& state) {
  run(state, std::string(FEATHERS_SOURCE_DIR) + "/examples/bird.groom.json", 12, state.range(0));
}

// The example without solvers in each encoding: range(0) 0 ASCII, 1 binary;
// range(1) 0 plain, 1 gzip. Reports bytes per frame (every file) and the
// frame's files written per second (bytes_per_second).
void BM_RibgenExampleEncoding(benchmark::State& state) {
  run(state, std::string(FEATHERS_SOURCE_DIR) + "/examples/bird.groom.json", 12, 0,
      state.range(0) ? RibFormat::kBinary : RibFormat::kAscii,
      state.range(1) ? RibCompression::kGzip : RibCompression::kNone);
}

void BM_Ribgen10kFeathersOn100kTriangles(benchmark::State& state) {
  static TempDir dir;
  static const bool made = (write_sphere(dir.path, 224, 224), true);
  (void)made;
  run(state, (dir.path / "sphere.groom.json").string(), 2, state.range(0));
}

// Argument: 0 without solvers, 1 with the groom's default solvers, 2 with
// every solver on (barbs, coherence, slide, interpenetration and dynamics).
BENCHMARK(BM_RibgenExample)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_RibgenExampleEncoding)
    ->Args({0, 0})
    ->Args({1, 0})
    ->Args({0, 1})
    ->Args({1, 1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_Ribgen10kFeathersOn100kTriangles)
    ->Arg(0)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
