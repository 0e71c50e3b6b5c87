// ribgen's time and bytes per frame: the example creature, and 10,000
// feathers on a 100,000-triangle mesh (a UV sphere made here), without the
// solvers, with the default ones and with all of them, and with all of them
// and the measures (RibgenOptions::measure); and the example without
// solvers in each RIB encoding (ASCII, binary, either gzipped).
// Generator::write_frame is timed, files and all, into a temporary
// folder; follicle placement and a first frame happen once, outside the
// timing.
//
//   bench_ribgen --write-sphere DIR FRAMES
//
// writes the 10,000-feather workload instead (sphere.obj, sphere.pc2 of
// FRAMES frames and sphere.groom.json, every solver on) into DIR, for runs
// of ribgen itself over a range (bench/run.sh: frames per second by thread
// count, peak memory by range length).
#include "feathers/frames/generator.h"
#include "feathers/io/cache.h"
#include "feathers/io/groom.h"

#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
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

/// A UV sphere of `rings` x `segments` quads (two triangles each), and
/// `frames` frames of a gentle squash (frame 1 the sphere itself); its groom
/// with the default solvers, or with every one on.
void write_sphere(const fs::path& dir, int rings, int segments, int frames = 2,
                  bool every_solver = false) {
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
  std::vector<std::vector<glm::vec3>> cache(std::size_t(frames), m.points);
  // Frame 2 (the timed one) squashed by 3%; the later ones breathe between
  // the two.
  for (int f = 1; f < frames; ++f) {
    const float squash = f == 1 ? 0.97f : 0.985f - 0.015f * std::cos(0.5f * float(f - 1));
    for (auto& p : cache[std::size_t(f)]) p.y *= squash;
  }
  write_pc2((dir / "sphere.pc2").string(), cache, 1.0f, 1.0f);
  std::ofstream g(dir / "sphere.groom.json");
  g << R"({"cache": {"rest": "sphere.obj", "pc2": "sphere.pc2"}, "frames": "1-)" << frames
    << R"(", "name": "sphere",
  "systems": [{"name": "body", "length": 0.1, "spacing": 0.288, "barbs": 60, "inclination": 20}])";
  if (every_solver)
    g << R"(,
  "solvers": {"slide": {"enabled": true}, "interpenetration": {"enabled": true},
              "dynamics": {"enabled": true}})";
  g << "}";
}

/// Times write_frame with the groom's solvers (the barb solver and coherent
/// frames by default), with every solver switched off, or with every one on
/// (barbs, coherence, slide, interpenetration and dynamics).
void run(benchmark::State& state, const std::string& groom_path, int frame, long solvers,
         RibFormat format = RibFormat::kAscii, RibCompression compression = RibCompression::kNone,
         bool measure = false) {
  TempDir out;
  RibgenOptions options;
  options.out_dir = out.path.string();
  options.measure = measure;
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

// The example with every solver on and the measures (RibgenOptions::
// measure), against BM_RibgenExample/2 without them.
void BM_RibgenExampleMeasure(benchmark::State& state) {
  run(state, std::string(FEATHERS_SOURCE_DIR) + "/examples/bird.groom.json", 12, 2,
      RibFormat::kAscii, RibCompression::kNone, true);
}

const fs::path& sphere_dir() {
  static TempDir dir;
  static const bool made = (write_sphere(dir.path, 224, 224), true);
  (void)made;
  return dir.path;
}

void BM_Ribgen10kFeathersOn100kTriangles(benchmark::State& state) {
  run(state, (sphere_dir() / "sphere.groom.json").string(), 2, state.range(0));
}

// Likewise with every solver on and the measures, against
// BM_Ribgen10kFeathersOn100kTriangles/2.
void BM_Ribgen10kMeasure(benchmark::State& state) {
  run(state, (sphere_dir() / "sphere.groom.json").string(), 2, 2, RibFormat::kAscii,
      RibCompression::kNone, true);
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
BENCHMARK(BM_RibgenExampleMeasure)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Ribgen10kFeathersOn100kTriangles)
    ->Arg(0)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_Ribgen10kMeasure)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
  if (argc == 4 && std::string(argv[1]) == "--write-sphere") {
    const int frames = std::atoi(argv[3]);
    if (frames < 2) {
      std::fprintf(stderr, "bench_ribgen: --write-sphere DIR FRAMES: at least 2 frames\n");
      return 1;
    }
    fs::create_directories(argv[2]);
    write_sphere(argv[2], 224, 224, frames, true);
    return 0;
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
