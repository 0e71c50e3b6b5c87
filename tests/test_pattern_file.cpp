// The pattern's lookup (kd-tree against brute force), its file format
// (round trip, corrupt input refused with a message) and the cache.
#include "feathers/pattern/pattern.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <string>
#include <thread>

namespace {

using namespace feathers;

/// A small simulated pattern with two segments and three types.
const Pattern& small_pattern() {
  static const Pattern p = [] {
    PatternParams params;
    params.colors = {glm::vec3(1, 0, 0), glm::vec3(0, 1, 0), glm::vec3(0, 0, 1)};
    params.mesh = MeshSettings{16, 4, 0.02f};
    params.relax_steps = 5;
    params.segments.resize(2);
    for (int g = 0; g < 2; ++g) {
      params.segments[std::size_t(g)].begin = g == 0 ? 0.0f : 0.55f;
      PatternStage st;
      st.time = 2.0f;
      st.rho = 4.0f;
      st.mitosis_time = {1.0f, 0.0f, 0.0f, 0.0f};
      st.switching[0][2] = 0.3f;
      st.initial = {60, 150, 0, 0};
      params.segments[std::size_t(g)].stages.push_back(st);
    }
    return simulate_pattern(params, pattern_shape(VaneShape{}), 17);
  }();
  return p;
}

std::uint64_t fnv(std::string_view b) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (const char c : b) {
    h ^= std::uint8_t(c);
    h *= 0x100000001b3ULL;
  }
  return h;
}

/// Rewrites the header's checksum so that a structural change reaches the
/// structural checks.
void reseal(std::string& b) {
  const std::uint64_t h = fnv(std::string_view(b).substr(24));
  for (int k = 0; k < 8; ++k) b[std::size_t(16 + k)] = char((h >> (8 * k)) & 0xffu);
}

void put_u32(std::string& b, std::size_t at, std::uint32_t v) {
  for (int k = 0; k < 4; ++k) b[at + std::size_t(k)] = char((v >> (8 * k)) & 0xffu);
}

TEST(PatternTree, MatchesBruteForceIncludingTies) {
  PatternRandom rng(5);
  std::vector<glm::vec3> pts;
  for (int i = 0; i < 3000; ++i)
    pts.push_back(glm::vec3(float(rng.uniform()), float(rng.uniform()), 0.01f * float(rng.uniform())));
  // Duplicates and points on a lattice make ties.
  for (int i = 0; i < 200; ++i) pts.push_back(pts[std::size_t(i * 7)]);
  for (int i = 0; i < 10; ++i)
    for (int j = 0; j < 10; ++j) pts.push_back(glm::vec3(0.1f * float(i), 0.1f * float(j), 0.0f));
  std::vector<std::uint32_t> ids;
  for (std::uint32_t i = 0; i < pts.size(); i += 1 + (i % 3 == 0)) ids.push_back(i);
  PointTree tree;
  tree.build(pts, ids);
  int mismatches = 0;
  for (int q = 0; q < 20000; ++q) {
    glm::vec3 p(float(rng.uniform()) * 1.2f - 0.1f, float(rng.uniform()) * 1.2f - 0.1f, 0.0f);
    if (q % 4 == 0) p = glm::vec3(0.1f * float(q % 10), 0.1f * float((q / 10) % 10), 0.0f) + 0.05f;
    std::int64_t best = -1;
    float bd = 0.0f;
    for (const std::uint32_t i : ids) {
      const glm::vec3 d = pts[i] - p;
      const float dd = d.x * d.x + d.y * d.y + d.z * d.z;
      if (best < 0 || dd < bd) {
        bd = dd;
        best = i;
      }
    }
    if (tree.nearest(p) != best) ++mismatches;
  }
  EXPECT_EQ(mismatches, 0);
  PointTree empty;
  empty.build(pts, {});
  EXPECT_EQ(empty.nearest(glm::vec3(0.0f)), -1);
}

TEST(PatternLookup, TreeMatchesBruteForceOnBarbs) {
  const Pattern& p = small_pattern();
  PatternRandom rng(8);
  int mismatches = 0;
  for (int q = 0; q < 20000; ++q) {
    const int side = int(rng.next() & 1u);
    const float t = float(rng.uniform()), s = float(rng.uniform());
    if (p.cell_at(side, t, s) != p.cell_at_brute_force(side, t, s)) ++mismatches;
  }
  EXPECT_EQ(mismatches, 0);
}

TEST(PatternLookup, UsesUpperFaceCellsOfTheSegment) {
  const Pattern& p = small_pattern();
  PatternRandom rng(9);
  for (int q = 0; q < 2000; ++q) {
    const float t = p.shape.t_first + float(rng.uniform()) * (p.shape.t_last - p.shape.t_first);
    const std::int64_t i = p.cell_at(kRight, t, float(rng.uniform()));
    ASSERT_GE(i, 0);
    EXPECT_EQ(p.cells[std::size_t(i)].segment, p.segment_of(t));
    EXPECT_LT(p.cells[std::size_t(i)].position.z, 0.5f * p.thickness);
  }
  EXPECT_EQ(p.segment_of(0.2f), 0);
  EXPECT_EQ(p.segment_of(0.55f), 1);
}

TEST(PatternLookup, RasterAgreesWithTheExactLookupBarTexelEdges) {
  const Pattern& p = small_pattern();
  PatternRandom rng(10);
  const float span = p.shape.t_last - p.shape.t_first;
  const float dt = span / float(Pattern::kRasterRows), ds = 1.0f / float(Pattern::kRasterCols);
  int same = 0, near_edge = 0, wrong = 0;
  const int n = 20000;
  for (int q = 0; q < n; ++q) {
    const int side = int(rng.next() & 1u);
    const float t = p.shape.t_first + float(rng.uniform()) * span, s = float(rng.uniform());
    const glm::vec3 fast = p.color_fast(side, t, s);
    if (fast == p.color(side, t, s)) {
      ++same;
      continue;
    }
    // Otherwise the texel straddles a boundary: its centre has that colour.
    const float tc = p.shape.t_first + (std::floor((t - p.shape.t_first) / dt) + 0.5f) * dt;
    const float sc = (std::floor(s / ds) + 0.5f) * ds;
    if (p.color(side, tc, sc) == fast && std::fabs(tc - t) <= dt && std::fabs(sc - s) <= ds) ++near_edge;
    else ++wrong;
  }
  EXPECT_EQ(wrong, 0);
  EXPECT_GT(same, int(0.95 * n));
  // Out of range and NaN are clamped, never read outside the raster.
  EXPECT_EQ(p.color_fast(kLeft, -5.0f, 7.0f), p.color_fast(kLeft, p.shape.t_first, 1.0f));
  const glm::vec3 nan_colour = p.color_fast(kRight, std::nanf(""), std::nanf(""));
  EXPECT_EQ(nan_colour, p.color_fast(kRight, p.shape.t_first, 0.0f));
}

TEST(PatternFile, RoundTripIsBitExact) {
  const Pattern& p = small_pattern();
  const std::string bytes = encode_pattern(p);
  EXPECT_EQ(bytes.size(), 24 + 176 + 12 * 3 + 4 * 2 + 16 * p.cells.size());
  Pattern q;
  std::string error;
  ASSERT_TRUE(decode_pattern(bytes, q, &error)) << error;
  EXPECT_EQ(encode_pattern(q), bytes);
  ASSERT_EQ(q.cells.size(), p.cells.size());
  for (std::size_t i = 0; i < p.cells.size(); ++i) {
    EXPECT_EQ(std::memcmp(&q.cells[i].position, &p.cells[i].position, sizeof(glm::vec3)), 0);
    EXPECT_EQ(q.cells[i].type, p.cells[i].type);
    EXPECT_EQ(q.cells[i].segment, p.cells[i].segment);
  }
  EXPECT_EQ(q.colors, p.colors);
  EXPECT_EQ(q.segment_begin, p.segment_begin);
  PatternRandom rng(3);
  for (int k = 0; k < 500; ++k) {
    const int side = int(rng.next() & 1u);
    const float t = float(rng.uniform()), s = float(rng.uniform());
    EXPECT_EQ(q.color(side, t, s), p.color(side, t, s));
    EXPECT_EQ(q.color_fast(side, t, s), p.color_fast(side, t, s));
  }
  EXPECT_EQ(std::string(bytes, 0, 8), "FPATTERN");
}

TEST(PatternFile, EveryTruncationIsRefused) {
  const std::string bytes = encode_pattern(small_pattern());
  for (std::size_t n = 0; n < bytes.size(); n += (n < 400 ? 1 : 97)) {
    Pattern q;
    std::string error;
    EXPECT_FALSE(decode_pattern(std::string_view(bytes).substr(0, n), q, &error)) << n;
    EXPECT_FALSE(error.empty()) << n;
  }
  Pattern q;
  std::string error;
  EXPECT_FALSE(decode_pattern(bytes + "x", q, &error));
  EXPECT_NE(error.find("trailing"), std::string::npos) << error;
}

TEST(PatternFile, BitFlipsAreRefusedWithAMessage) {
  const std::string bytes = encode_pattern(small_pattern());
  PatternRandom rng(12);
  for (int k = 0; k < 3000; ++k) {
    std::string b = bytes;
    const std::size_t at = std::size_t(rng.next() % b.size());
    b[at] = char(b[at] ^ char(1u << (rng.next() % 8)));
    Pattern q;
    std::string error;
    EXPECT_FALSE(decode_pattern(b, q, &error)) << "flip at byte " << at;
    EXPECT_FALSE(error.empty());
  }
}

TEST(PatternFile, ResealedStructuralDamageIsRefused) {
  const Pattern& p = small_pattern();
  const std::string bytes = encode_pattern(p);
  const std::size_t cells_at = 24 + 176 + 12 * 3 + 4 * 2;
  struct Case {
    const char* what;
    std::function<void(std::string&)> damage;
    const char* message;
  };
  const float nan = std::nanf(""), inf = INFINITY;
  auto put_f = [](std::string& b, std::size_t at, float f) {
    std::uint32_t v;
    std::memcpy(&v, &f, 4);
    put_u32(b, at, v);
  };
  const std::vector<Case> cases = {
      {"type count 0", [](std::string& b) { put_u32(b, 24, 0); }, "type count"},
      {"type count 5", [](std::string& b) { put_u32(b, 24, 5); }, "type count"},
      {"segment count 9", [](std::string& b) { put_u32(b, 28, 9); }, "segment count"},
      {"cell count 0", [](std::string& b) { put_u32(b, 32, 0); }, "cell count"},
      {"cell count huge", [](std::string& b) { put_u32(b, 32, 0xffffffffu); }, "cell count"},
      {"cell count off by one", [](std::string& b) { put_u32(b, 32, 1 + (std::uint32_t(b.size()) - 24 - 176 - 44) / 16); }, "counts need"},
      {"reserved", [](std::string& b) { put_u32(b, 36, 1); }, "reserved"},
      {"NaN rachis", [&](std::string& b) { put_f(b, 24 + 16, nan); }, "not a finite"},
      {"inf colour", [&](std::string& b) { put_f(b, 24 + 176, inf); }, "not a finite"},
      {"huge boundary", [&](std::string& b) { put_f(b, 24 + 64, 1e20f); }, "magnitude"},
      {"NaN cell", [&](std::string& b) { put_f(b, cells_at + 4, nan); }, "cell position"},
      {"t_last below t_first", [&](std::string& b) { put_f(b, 24 + 164, 0.1f); }, "t_first"},
      {"thickness 0", [&](std::string& b) { put_f(b, 24 + 168, 0.0f); }, "thickness"},
      {"first segment not 0", [&](std::string& b) { put_f(b, 24 + 176 + 36, 0.1f); }, "segment begin"},
      {"segments decreasing", [&](std::string& b) { put_f(b, 24 + 176 + 40, -0.5f); }, "segment begin"},
      {"cell type out of range", [&](std::string& b) { b[cells_at + 12] = 3; }, "without a colour"},
      {"cell segment out of range", [&](std::string& b) { b[cells_at + 13] = 2; }, "segment 2"},
      {"cell reserved", [&](std::string& b) { b[cells_at + 14] = 1; }, "reserved"},
      {"negative colour", [&](std::string& b) { put_f(b, 24 + 176 + 4, -1.0f); }, "negative"},
  };
  for (const Case& c : cases) {
    std::string b = bytes;
    c.damage(b);
    reseal(b);
    Pattern q;
    std::string error;
    EXPECT_FALSE(decode_pattern(b, q, &error)) << c.what;
    EXPECT_NE(error.find(c.message), std::string::npos) << c.what << ": " << error;
  }
  // Header damage needs no resealing.
  std::string b = bytes;
  b[0] = 'X';
  Pattern q;
  std::string error;
  EXPECT_FALSE(decode_pattern(b, q, &error));
  EXPECT_NE(error.find("magic"), std::string::npos);
  b = bytes;
  put_u32(b, 8, 2);
  EXPECT_FALSE(decode_pattern(b, q, &error));
  EXPECT_NE(error.find("version 2"), std::string::npos);
  b = bytes;
  b[30] = char(b[30] ^ 4);
  EXPECT_FALSE(decode_pattern(b, q, &error));
  EXPECT_NE(error.find("checksum"), std::string::npos);
}

std::string temp_path(const char* name) {
  return std::string(::testing::TempDir()) + "/" + name + "." + std::to_string(::getpid());
}

std::atomic<int> g_reports{0};
std::string g_last_report;
void count_report(const char* m) {
  ++g_reports;
  g_last_report = m;
}

TEST(PatternCache, LoadsOnceAndReportsAMissingFileOnce) {
  const std::string path = temp_path("cache.fpat");
  {
    std::ofstream out(path, std::ios::binary);
    out << encode_pattern(small_pattern());
  }
  PatternCache cache;
  g_reports = 0;
  const Pattern* a = cache.get(path, count_report);
  ASSERT_NE(a, nullptr);
  std::vector<std::thread> threads;
  std::atomic<int> same{0};
  for (int k = 0; k < 8; ++k)
    threads.emplace_back([&] {
      for (int i = 0; i < 100; ++i) same += cache.get(path, count_report) == a;
    });
  for (auto& t : threads) t.join();
  EXPECT_EQ(same.load(), 800);
  EXPECT_EQ(cache.loads(), 1u);
  EXPECT_EQ(g_reports.load(), 0);
  EXPECT_EQ(a->cells.size(), small_pattern().cells.size());

  const std::string missing = temp_path("missing.fpat");
  for (int k = 0; k < 5; ++k) EXPECT_EQ(cache.get(missing, count_report), nullptr);
  EXPECT_EQ(g_reports.load(), 1);
  EXPECT_NE(g_last_report.find(missing), std::string::npos) << g_last_report;
  EXPECT_EQ(cache.loads(), 2u);
  std::remove(path.c_str());
}

TEST(PatternCache, ReportsACorruptFileOnceAndRendersNothingFromIt) {
  const std::string path = temp_path("corrupt.fpat");
  {
    std::string b = encode_pattern(small_pattern());
    b[b.size() / 2] = char(b[b.size() / 2] ^ 1);
    std::ofstream out(path, std::ios::binary);
    out << b;
  }
  PatternCache cache;
  g_reports = 0;
  EXPECT_EQ(cache.get(path, count_report), nullptr);
  EXPECT_EQ(cache.get(path, count_report), nullptr);
  EXPECT_EQ(cache.get(path, nullptr), nullptr);
  EXPECT_EQ(g_reports.load(), 1);
  EXPECT_NE(g_last_report.find("checksum"), std::string::npos) << g_last_report;
  std::remove(path.c_str());
}

}  // namespace
