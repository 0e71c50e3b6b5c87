// feather_detail's Subdivide on a fixed workload, beside a naive baseline.
//
// The workload: 64 feathers built in code (deterministically), each with the
// default VaneShape on a gently bent rachis of length 1 to 3, skin normals
// varied, and a barb density giving 200 barbs per side at full detail.
//
// BM_Subdivide loads the real feather_detail.so as a renderer does (this
// build's, or the one named by FEATHERS_BENCH_DSO), converts the payload
// once, and times Subdivide into a counting Ri target.
// BM_Subdivide/static_ribbons_pattern is static_ribbons with every feather
// coloured by a pattern file: barbs split into 4 segments with varying Cs.
// BM_NaiveBaseline does what a per-barb DSO of the old pipeline did: scalar
// De Casteljau per coordinate for the root, control barbs interpolated in
// world space, a heap allocation and one RiCurves call per barb, through the
// same Ri stub. It emits P and width only (no normals, no motion).
// BM_PublishedBaseline is the published procedural written directly
// (published_procedural.h): the honest baseline.
//
// BM_Example/<kind> runs feather_detail on the payloads of the example's
// frame 1 (written at start by ribgen's library into a temporary folder):
// "plain" those without a pattern, "patterned" the others; each payload
// converted, subdivided at RI_INFINITY and freed, as a renderer does
// (_decode: ConvertParameters and Free only; _subdivide: Subdivide alone).
// BM_PublishedExample/<kind> runs the published procedural on the same.
//
// Counters: barbs/s (barbs emitted per second of CPU time), barbs/feather,
// calls/feather (Ri calls per feather), curves/call, and faults/iter (minor
// page faults per iteration: memory the allocator handed back to the system
// and that the next iteration faults in again). After the table, each
// benchmark's barb rate is printed with its ratio to the baseline's.
#include "published_procedural.h"

#include "feathers/core/expand.h"
#include "feathers/core/payload.h"
#include "feathers/core/vane.h"
#include "feathers/frames/generator.h"
#include "feathers/io/groom.h"
#include "feathers/io/rib_reader.h"
#include "feathers/pattern/pattern.h"
#include "feathers/pattern/shape.h"
#include "feathers/ri/procedural_host.h"
#include "feathers/ri/ri_stub.h"

#include <benchmark/benchmark.h>
#include <glm/geometric.hpp>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <ostream>
#include <string>
#include <vector>

namespace {

using namespace feathers;

constexpr int kFeathers = 64;
constexpr int kBarbsPerSide = 200;

/// SplitMix64: the same numbers on every platform and standard library.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  /// Uniform in [lo, hi).
  float uniform(float lo, float hi) { return lo + (hi - lo) * float(next() >> 40) * 0x1p-24f; }

 private:
  std::uint64_t state_;
};

/// A gently bent rachis: straight along dir, its far half bowed toward bend.
Cubic3 bent_rachis(const glm::vec3& root, const glm::vec3& dir, const glm::vec3& bend, float length,
                   float bow) {
  return {root, root + dir * (length / 3.0f),
          root + dir * (2.0f * length / 3.0f) + bend * (0.05f * bow * length),
          root + dir * length + bend * (0.15f * bow * length)};
}

/// The fixed workload: kFeathers feathers on an 8 x 8 patch of skin, with
/// `samples` motion samples (the later ones moved and flexed a little).
FeatherSet make_set(int samples, bool ribbons) {
  Rng rng(0x5EEDF00Dull);
  const VaneShape shape;
  FeatherSet set;
  set.times.clear();
  for (int s = 0; s < samples; ++s)
    set.times.push_back(samples > 1 ? float(s) / float(samples - 1) : 0.0f);
  set.ribbons = ribbons;
  set.lod = 1.0f;
  for (int i = 0; i < kFeathers; ++i) {
    const glm::vec3 root(0.5f * float(i % 8), 0.0f, 0.5f * float(i / 8));
    const glm::vec3 dir =
        glm::normalize(glm::vec3(rng.uniform(-0.3f, 0.3f), rng.uniform(0.1f, 0.5f), 1.0f));
    const glm::vec3 normal =
        glm::normalize(glm::vec3(rng.uniform(-0.4f, 0.4f), 1.0f, rng.uniform(-0.4f, 0.4f)));
    const glm::vec3 bend = glm::normalize(normal - glm::dot(normal, dir) * dir);
    const float length = rng.uniform(1.0f, 3.0f);
    const float bow = rng.uniform(-1.0f, 1.0f);
    const glm::vec3 velocity(rng.uniform(-0.05f, 0.05f), rng.uniform(-0.05f, 0.05f),
                             rng.uniform(-0.05f, 0.05f));
    const float flex = rng.uniform(-0.2f, 0.2f);

    Feather f;
    f.id = std::uint64_t(1000 + i);
    f.barb_width_root = 0.004f * length;
    f.barb_width_tip = 0.001f * length;
    f.rachis_width_root = 0.02f * length;
    f.rachis_width_tip = 0.004f * length;
    f.color = glm::vec3(rng.uniform(0.2f, 0.8f), rng.uniform(0.2f, 0.8f), rng.uniform(0.2f, 0.8f));
    f.params[kLeft] = f.params[kRight] = vane_params(shape);
    for (int s = 0; s < samples; ++s) {
      FeatherPose pose;
      pose.rachis =
          bent_rachis(root + velocity * float(s), dir, bend, length, bow + flex * float(s));
      pose.skin_normal = normal;
      build_vane(shape, pose);
      f.poses.push_back(pose);
    }
    // Both sides span the same parameters, so one density gives both
    // kBarbsPerSide barbs.
    const ControlParams& p = f.params[kLeft];
    f.barb_density =
        float(kBarbsPerSide) / bezier_arc_length(f.poses[0].rachis, p.t[0], p.t[p.count - 1]);
    set.feathers.push_back(std::move(f));
  }
  const std::string why = validate(set);
  if (!why.empty()) {
    std::fprintf(stderr, "bench_subdivide: invalid workload: %s\n", why.c_str());
    std::exit(1);
  }
  return set;
}

/// The workload and its payload, built once per (samples, ribbons).
struct Workload {
  FeatherSet set;
  std::string payload;
};
const Workload& workload(int samples, bool ribbons) {
  static std::map<std::pair<int, bool>, Workload> cache;
  auto it = cache.find({samples, ribbons});
  if (it == cache.end()) {
    Workload w;
    w.set = make_set(samples, ribbons);
    w.payload = encode_payload(w.set);
    it = cache.emplace(std::make_pair(samples, ribbons), std::move(w)).first;
  }
  return it->second;
}

/// A detail at which a feather of average vane length wants 75 barbs per
/// side: most feathers keep their level-2 barbs whole and fade in level 1
/// (about half of the full count is emitted). Detail is measured against the
/// box feather_detail measures it against, control_bound().
float mid_detail() {
  const FeatherSet& set = workload(1, true).set;
  double vane = 0.0;
  for (const Feather& f : set.feathers) {
    const ControlParams& p = f.params[kLeft];
    vane += double(bezier_arc_length(f.poses[0].rachis, p.t[0], p.t[p.count - 1]));
  }
  vane /= double(set.feathers.size());
  const float ppu = float(75.0 / vane) / set.lod;
  const glm::vec3 e = control_bound(set).extent();
  const float area = std::max({e.x * e.y, e.y * e.z, e.x * e.z});
  return ppu * ppu * area;
}

/// Minor page faults of the process so far.
double page_faults() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_minflt);
}

void report(benchmark::State& state, const ri::CountingTarget& target, double barbs,
            double faults) {
  const double iterations = double(state.iterations());
  state.counters["faults/iter"] = faults / iterations;
  state.counters["barbs/s"] = benchmark::Counter(barbs, benchmark::Counter::kIsRate);
  state.counters["barbs/feather"] = barbs / iterations / kFeathers;
  state.counters["calls/feather"] = double(target.calls()) / iterations / kFeathers;
  state.counters["curves/call"] = double(target.curves) / double(target.curves_calls);
  if (!target.errors().empty()) state.SkipWithError(target.errors().front().c_str());
}

struct Variant {
  int samples;
  bool ribbons;
  bool mid;              ///< at mid_detail() rather than RI_INFINITY
  bool pattern = false;  ///< every feather with a pattern: split barbs, varying Cs
};

/// The pattern file's path, kept apart from any object with a destructor so
/// that the exit handler can still read it.
char g_pattern_path[64] = "";
void remove_pattern_file() { std::remove(g_pattern_path); }

/// A pattern file of 48 cells on the default vane (the lookup's cost does
/// not depend on the cell count: it reads a raster), written once under
/// /tmp and removed at exit.
const std::string& pattern_file() {
  static const std::string path = [] {
    std::string p = "/tmp/bench_subdivide_" + std::to_string(::getpid()) + ".fpat";
    std::snprintf(g_pattern_path, sizeof g_pattern_path, "%s", p.c_str());
    SimulationResult sim;
    sim.segment_begin = {0.0f};
    const PatternShape shape = pattern_shape(VaneShape{});
    for (int side = 0; side < 2; ++side)
      for (int i = 0; i < 12; ++i)
        for (int j = 0; j < 2; ++j) {
          PatternCell c;
          c.position = rest_point(shape, side, 0.25f + 0.06f * float(i), 0.25f + 0.5f * float(j));
          c.type = std::uint8_t((i + j) % 2);
          sim.cells.push_back(c);
        }
    const Pattern pattern =
        make_pattern(sim, shape, {glm::vec3(0.1f, 0.08f, 0.05f), glm::vec3(0.9f, 0.8f, 0.6f)}, 0.01f);
    const std::string bytes = encode_pattern(pattern);
    std::FILE* f = std::fopen(p.c_str(), "wb");
    if (!f || std::fwrite(bytes.data(), 1, bytes.size(), f) != bytes.size() || std::fclose(f) != 0) {
      std::fprintf(stderr, "bench_subdivide: cannot write %s\n", p.c_str());
      std::exit(1);
    }
    std::atexit(remove_pattern_file);
    return p;
  }();
  return path;
}

/// The static ribbons workload with every feather using pattern_file().
const std::string& pattern_payload() {
  static const std::string payload = [] {
    FeatherSet set = workload(1, true).set;
    set.patterns = {pattern_file()};
    for (Feather& f : set.feathers) f.pattern = 0;
    return encode_payload(set);
  }();
  return payload;
}

/// The DSO under test: this build's, or FEATHERS_BENCH_DSO to compare another.
std::string dso_path() {
  const char* env = std::getenv("FEATHERS_BENCH_DSO");
  return env && *env ? env : FEATHERS_DSO_PATH;
}

void BM_Subdivide(benchmark::State& state, Variant v) {
  ri::ProceduralDso dso;
  if (!dso.open(dso_path())) {
    state.SkipWithError(dso.error().c_str());
    return;
  }
  const RtPointer data = dso.convert(
      v.pattern ? pattern_payload().c_str() : workload(v.samples, v.ribbons).payload.c_str());
  if (!data) {
    state.SkipWithError("ConvertParameters refused the workload");
    return;
  }
  const float detail = v.mid ? mid_detail() : RI_INFINITY;
  ri::CountingTarget target;
  const double faults = page_faults();
  {
    ri::TargetScope scope(target);
    for (auto _ : state) dso.subdivide(data, detail);
  }
  const double new_faults = page_faults() - faults;
  dso.free(data);
  // Per motion sample: one rachis curve per feather, then the barbs.
  const double curves = double(target.curves) / double(v.samples);
  report(state, target, curves - double(kFeathers) * double(state.iterations()), new_faults);
}

BENCHMARK_CAPTURE(BM_Subdivide, static_ribbons, Variant{1, true, false})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Subdivide, static_curves, Variant{1, false, false})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Subdivide, motion2_ribbons, Variant{2, true, false})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Subdivide, motion2_curves, Variant{2, false, false})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Subdivide, static_ribbons_mid_detail, Variant{1, true, true})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Subdivide, static_ribbons_pattern, Variant{1, true, false, true})
    ->Unit(benchmark::kMicrosecond);

// The baseline, written as the original C DSO was.

RtToken token(const char* s) { return const_cast<RtToken>(s); }

RtBasis kBezierBasis = {{-1, 3, -3, 1}, {3, -6, 3, 0}, {-3, 3, 0, 0}, {1, 0, 0, 0}};

/// One coordinate of a cubic Bezier at t, by De Casteljau.
float PointOnBezier(float t, float cv1, float cv2, float cv3, float cv4) {
  const float s = 1.0f - t;
  const float a = s * cv1 + t * cv2;
  const float b = s * cv2 + t * cv3;
  const float c = s * cv3 + t * cv4;
  const float ab = s * a + t * b;
  const float bc = s * b + t * c;
  return s * ab + t * bc;
}

void naive_feather(const Feather& f) {
  const FeatherPose& pose = f.poses[0];
  const Cubic3& r = pose.rachis;
  for (int side = 0; side < 2; ++side) {
    const ControlParams& p = f.params[side];
    const int n = full_barb_count(f, side);
    const float t0 = p.t[0], t1 = p.t[p.count - 1];
    int k = 0;
    for (int i = 0; i < n; ++i) {
      const float t = t0 + (t1 - t0) * float(i) / float(n - 1);
      while (k < p.count - 2 && t > p.t[k + 1]) ++k;
      const float u = (t - p.t[k]) / (p.t[k + 1] - p.t[k]);
      const Cubic3& a = pose.barbs[side][k];
      const Cubic3& b = pose.barbs[side][k + 1];
      float root[3];
      for (int c = 0; c < 3; ++c) root[c] = PointOnBezier(t, r[0][c], r[1][c], r[2][c], r[3][c]);

      float* P = new float[12];
      float* width = new float[2];
      for (int j = 0; j < 4; ++j)
        for (int c = 0; c < 3; ++c)
          P[3 * j + c] = root[c] + (1.0f - u) * (a[j][c] - a[0][c]) + u * (b[j][c] - b[0][c]);
      width[0] = f.barb_width_root;
      width[1] = f.barb_width_tip;
      RtInt nvertices = 4;
      RtToken tokens[2] = {token("P"), token("width")};
      RtPointer params[2] = {P, width};
      RiCurvesV(token("cubic"), 1, &nvertices, token("nonperiodic"), 2, tokens, params);
      delete[] P;
      delete[] width;
    }
  }
}

void BM_NaiveBaseline(benchmark::State& state) {
  const DecodeResult decoded = decode_payload(workload(1, false).payload);
  if (!decoded.ok) {
    state.SkipWithError(decoded.error.c_str());
    return;
  }
  ri::CountingTarget target;
  const double faults = page_faults();
  {
    ri::TargetScope scope(target);
    for (auto _ : state) {
      RiAttributeBegin();
      RiBasis(kBezierBasis, 3, kBezierBasis, 3);
      for (const Feather& f : decoded.set.feathers) naive_feather(f);
      RiAttributeEnd();
    }
  }
  report(state, target, double(target.curves), page_faults() - faults);
}

BENCHMARK(BM_NaiveBaseline)->Unit(benchmark::kMicrosecond);

// The published procedural written directly (published_procedural.h), on
// the same workload: Subdivide alone, the payload converted once.
void BM_PublishedBaseline(benchmark::State& state) {
  bench::PublishedData* data = bench::published_convert(workload(1, true).payload.c_str());
  if (!data) {
    state.SkipWithError("the published port could not read the workload");
    return;
  }
  ri::CountingTarget target;
  const double faults = page_faults();
  {
    ri::TargetScope scope(target);
    for (auto _ : state) bench::published_subdivide(data);
  }
  report(state, target, double(bench::published_barbs(data)) * double(state.iterations()),
         page_faults() - faults);
  bench::published_free(data);
}

BENCHMARK(BM_PublishedBaseline)->Unit(benchmark::kMicrosecond);

// The example creature's own payloads, as a renderer meets them.

/// Where the example's frame is written, kept apart from any object with a
/// destructor so that the exit handler can still read it.
char g_example_dir[256] = "";
void remove_example_dir() {
  std::error_code ec;
  std::filesystem::remove_all(g_example_dir, ec);
}

/// Frame 1 of the example creature (examples/bird.groom.json with its own
/// solvers, as ribgen writes it) written once into a temporary folder that
/// is removed at exit, and the payloads of its archives: those naming no
/// pattern (contour feathers and down: static ribbons), and those whose
/// feathers are coloured by a pattern file (the flight feathers).
struct ExamplePayloads {
  std::vector<std::string> plain, patterned;
};
const ExamplePayloads& example_payloads() {
  static const ExamplePayloads payloads = [] {
    namespace fs = std::filesystem;
    std::string dir = (fs::temp_directory_path() / "bench-subdivide-XXXXXX").string();
    if (!::mkdtemp(dir.data())) {
      std::fprintf(stderr, "bench_subdivide: cannot make a temporary folder\n");
      std::exit(1);
    }
    std::snprintf(g_example_dir, sizeof g_example_dir, "%s", dir.c_str());
    std::atexit(remove_example_dir);
    RibgenOptions options;
    options.out_dir = dir;
    const Groom groom = read_groom(std::string(FEATHERS_SOURCE_DIR) + "/examples/bird.groom.json");
    const Generator gen(groom, options);
    if (gen.simulated()) gen.simulate(gen.simulation_start(), 1);
    gen.write_frame(1);
    const std::string main_file = fs::path(gen.frame_file(1)).filename().string();
    std::vector<fs::path> archives;
    for (const auto& e : fs::directory_iterator(dir))
      if (e.is_regular_file() && e.path().extension() == ".rib" &&
          e.path().filename().string() != main_file)
        archives.push_back(e.path());
    std::sort(archives.begin(), archives.end());
    ExamplePayloads out;
    for (const fs::path& path : archives) {
      std::ifstream in(path, std::ios::binary);
      std::stringstream text;
      text << in.rdbuf();
      const std::string bytes = text.str();
      RibReader reader(bytes, path.string());
      const bool read = reader.read([&](const RibRequest& r) {
        if (r.name == "Procedural" && r.args.size() >= 2 && r.args[0].text == "DynamicLoad" &&
            r.args[1].strings.size() == 2) {
          const std::string& payload = r.args[1].strings[1];
          const DecodeResult d = decode_payload(payload);
          bool patterned = false;
          for (const Feather& f : d.set.feathers) patterned = patterned || f.pattern >= 0;
          (patterned ? out.patterned : out.plain).push_back(payload);
        }
        return true;
      });
      if (!read) {
        std::fprintf(stderr, "bench_subdivide: %s\n", reader.error().c_str());
        std::exit(1);
      }
    }
    if (out.plain.empty() || out.patterned.empty()) {
      std::fprintf(stderr, "bench_subdivide: the example's frame has no payloads of some kind\n");
      std::exit(1);
    }
    return out;
  }();
  return payloads;
}

enum class Kind { kPlain, kPatterned };
const std::vector<std::string>& example(Kind kind) {
  return kind == Kind::kPlain ? example_payloads().plain : example_payloads().patterned;
}

/// What of a renderer's work on each payload is timed.
enum class Part {
  kWhole,      ///< ConvertParameters, Subdivide at RI_INFINITY, Free
  kDecode,     ///< ConvertParameters and Free
  kSubdivide,  ///< Subdivide alone, every payload converted beforehand
};

/// The barbs feather_detail emits for the payloads at full detail.
double example_barbs(const ri::ProceduralDso& dso, const std::vector<std::string>& payloads) {
  ri::CountingTarget target;
  ri::TargetScope scope(target);
  for (const std::string& p : payloads) {
    const RtPointer data = dso.convert(p.c_str());
    if (data) dso.subdivide(data, RI_INFINITY);
    dso.free(data);
  }
  return double(target.curves) - double(payloads.size());  // one rachis per payload
}

/// feather_detail on every payload of the example's frame of one kind, as a
/// renderer runs it; barbs/s counts the barbs emitted at full detail over
/// the time of the part measured.
void BM_Example(benchmark::State& state, Kind kind, Part part) {
  ri::ProceduralDso dso;
  if (!dso.open(dso_path())) {
    state.SkipWithError(dso.error().c_str());
    return;
  }
  const std::vector<std::string>& payloads = example(kind);
  const double barbs = example_barbs(dso, payloads);
  std::vector<RtPointer> converted;
  if (part == Part::kSubdivide)
    for (const std::string& p : payloads) converted.push_back(dso.convert(p.c_str()));
  ri::CountingTarget target;
  const double faults = page_faults();
  {
    ri::TargetScope scope(target);
    for (auto _ : state) {
      if (part == Part::kSubdivide) {
        for (const RtPointer data : converted) dso.subdivide(data, RI_INFINITY);
        continue;
      }
      for (const std::string& p : payloads) {
        const RtPointer data = dso.convert(p.c_str());
        if (part == Part::kWhole) dso.subdivide(data, RI_INFINITY);
        dso.free(data);
      }
    }
  }
  const double new_faults = page_faults() - faults;
  for (const RtPointer data : converted) dso.free(data);
  state.counters["faults/iter"] = new_faults / double(state.iterations());
  state.counters["barbs/s"] =
      benchmark::Counter(barbs * double(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["payloads"] = double(payloads.size());
  state.counters["barbs/payload"] = barbs / double(payloads.size());
  if (!target.errors().empty()) state.SkipWithError(target.errors().front().c_str());
}

/// The published procedural on the same payloads, converted, subdivided and
/// freed as a renderer would.
void BM_PublishedExample(benchmark::State& state, Kind kind) {
  const std::vector<std::string>& payloads = example(kind);
  double barbs = 0.0;
  for (const std::string& p : payloads) {
    bench::PublishedData* data = bench::published_convert(p.c_str());
    if (!data) {
      state.SkipWithError("the published port could not read an example payload");
      return;
    }
    barbs += double(bench::published_barbs(data));
    bench::published_free(data);
  }
  ri::CountingTarget target;
  const double faults = page_faults();
  {
    ri::TargetScope scope(target);
    for (auto _ : state)
      for (const std::string& p : payloads) {
        bench::PublishedData* data = bench::published_convert(p.c_str());
        bench::published_subdivide(data);
        bench::published_free(data);
      }
  }
  state.counters["faults/iter"] = (page_faults() - faults) / double(state.iterations());
  state.counters["barbs/s"] =
      benchmark::Counter(barbs * double(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["payloads"] = double(payloads.size());
  state.counters["barbs/payload"] = barbs / double(payloads.size());
  if (!target.errors().empty()) state.SkipWithError(target.errors().front().c_str());
}

BENCHMARK_CAPTURE(BM_Example, plain, Kind::kPlain, Part::kWhole)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Example, plain_decode, Kind::kPlain, Part::kDecode)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Example, plain_subdivide, Kind::kPlain, Part::kSubdivide)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_PublishedExample, plain, Kind::kPlain)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Example, patterned, Kind::kPatterned, Part::kWhole)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Example, patterned_decode, Kind::kPatterned, Part::kDecode)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Example, patterned_subdivide, Kind::kPatterned, Part::kSubdivide)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_PublishedExample, patterned, Kind::kPatterned)
    ->Unit(benchmark::kMicrosecond);

/// The console table, then each benchmark's barb rate and its ratio to the
/// baseline's (medians when repeated, else the mean of the runs).
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  using ConsoleReporter::ConsoleReporter;

  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& r : runs) {
      const auto it = r.counters.find("barbs/s");
      if (r.error_occurred || it == r.counters.end()) continue;
      Rate& rate = rates_[r.run_name.str()];
      if (r.run_type == Run::RT_Aggregate) {
        if (r.aggregate_name == "median") rate.median = it->second.value;
      } else {
        rate.sum += it->second.value;
        ++rate.runs;
      }
    }
  }

  void Finalize() override {
    ConsoleReporter::Finalize();
    std::ostream& out = GetOutputStream();
    out << "\nBarbs per second (" << (any_median() ? "median of repetitions" : "mean of runs")
        << ") and ratio to the baseline of the same workload:\n";
    for (const auto& [name, rate] : rates_) {
      char line[200];
      int n = std::snprintf(line, sizeof line, "  %-40s %9.2f M barbs/s", name.c_str(),
                            rate.value() * 1e-6);
      const auto base = rates_.find(baseline_of(name));
      if (base != rates_.end() && base->second.value() > 0.0 && n > 0 && n < int(sizeof line))
        std::snprintf(line + n, sizeof line - std::size_t(n), "   / %-28s = %6.2f",
                      base->first.c_str(), rate.value() / base->second.value());
      out << line << "\n";
    }
    out.flush();
  }

 private:
  /// The baseline a benchmark is read against: the published procedural on
  /// the same payloads (BM_PublishedExample for the example's, else
  /// BM_PublishedBaseline), and the naive one for that.
  static std::string baseline_of(const std::string& name) {
    const std::string example = "BM_Example/";
    if (name.compare(0, example.size(), example) == 0) {
      const std::string kind = name.substr(example.size());
      return "BM_PublishedExample/" + kind.substr(0, kind.find('_'));
    }
    if (name.compare(0, 13, "BM_Subdivide/") == 0) return "BM_PublishedBaseline";
    if (name == "BM_PublishedBaseline") return "BM_NaiveBaseline";
    return "";
  }

  struct Rate {
    double median = -1.0;
    double sum = 0.0;
    int runs = 0;
    double value() const { return median >= 0.0 ? median : (runs ? sum / runs : 0.0); }
  };
  bool any_median() const {
    for (const auto& [name, rate] : rates_)
      if (rate.median >= 0.0) return true;
    return false;
  }
  std::map<std::string, Rate> rates_;
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  RatioReporter reporter(benchmark::ConsoleReporter::OO_Tabular);
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}
