// The RIB writer's throughput: a Curves-sized float array written by
// RibWriter (shortest round-trip std::to_chars) against the same numbers
// written with snprintf("%g") (6 significant digits, so not even exact), in
// the same run. Reports megabytes of RIB text per second; and the same
// array in each encoding (ASCII, binary, either gzip-compressed), in
// megabytes of the ASCII text's worth per second, so that the four compare.
#include "feathers/core/rib_writer.h"
#include "feathers/io/output_file.h"

#include <benchmark/benchmark.h>

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

namespace {

/// 1M floats of the kind a feather frame holds: positions around a unit
/// body, widths, colours; a fixed seeded sequence.
const std::vector<float>& numbers() {
  static const std::vector<float> v = [] {
    std::vector<float> out(1 << 20);
    std::uint64_t s = 0x9E3779B97F4A7C15ull;
    for (float& x : out) {
      s ^= s << 13;
      s ^= s >> 7;
      s ^= s << 17;
      x = float(double(s >> 11) * (1.0 / 9007199254740992.0) * 2.0 - 1.0) * 1.37f;
    }
    return out;
  }();
  return v;
}

void BM_RibWriterFloats(benchmark::State& state) {
  const std::vector<float>& v = numbers();
  std::string out;
  for (auto _ : state) {
    out.clear();
    feathers::RibWriter rib(out);
    rib.request("Curves").str("cubic").floats(v.data(), v.size());
    rib.finish();
    benchmark::DoNotOptimize(out.data());
  }
  state.SetBytesProcessed(std::int64_t(state.iterations()) * std::int64_t(out.size()));
  state.counters["bytes"] = double(out.size());
}
BENCHMARK(BM_RibWriterFloats)->Unit(benchmark::kMillisecond);

void BM_PrintfFloats(benchmark::State& state) {
  const std::vector<float>& v = numbers();
  std::string out;
  char buf[32];
  for (auto _ : state) {
    out.clear();
    out += "Curves \"cubic\" [";
    for (float x : v) {
      const int n = std::snprintf(buf, sizeof buf, "%g ", double(x));
      out.append(buf, std::size_t(n));
    }
    out += "]\n";
    benchmark::DoNotOptimize(out.data());
  }
  state.SetBytesProcessed(std::int64_t(state.iterations()) * std::int64_t(out.size()));
  state.counters["bytes"] = double(out.size());
}
BENCHMARK(BM_PrintfFloats)->Unit(benchmark::kMillisecond);

// range(0): 0 ASCII, 1 binary; range(1): 0 plain, 1 gzip.
void BM_RibEncodingFloats(benchmark::State& state) {
  const std::vector<float>& v = numbers();
  const auto format = state.range(0) ? feathers::RibFormat::kBinary : feathers::RibFormat::kAscii;
  const bool gzip = state.range(1) != 0;
  std::string ascii;
  {
    feathers::RibWriter rib(ascii);
    rib.request("Curves").str("cubic").floats(v.data(), v.size());
  }
  std::string out, packed;
  for (auto _ : state) {
    out.clear();
    {
      feathers::RibWriter rib(out, format);
      rib.request("Curves").str("cubic").floats(v.data(), v.size());
    }
    if (gzip) {
      packed.clear();
      feathers::gzip_compress(out, packed);
    }
    benchmark::DoNotOptimize(out.data());
  }
  state.SetBytesProcessed(std::int64_t(state.iterations()) * std::int64_t(ascii.size()));
  state.counters["bytes"] = double(gzip ? packed.size() : out.size());
}
BENCHMARK(BM_RibEncodingFloats)
    ->Args({0, 0})
    ->Args({1, 0})
    ->Args({0, 1})
    ->Args({1, 1})
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
