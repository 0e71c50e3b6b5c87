// The payload codec: round trips, hand-written payloads, errors with their
// context and offsets, truncations and random mutations.
#include "feathers/core/payload.h"

#include "fixtures.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cfloat>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <new>
#include <random>
#include <string>
#include <vector>

// Largest single allocation, for the "allocates in proportion to the
// payload" checks.
namespace {
std::atomic<std::size_t> g_largest_allocation{0};
}  // namespace

[[gnu::noinline]] void* operator new(std::size_t n) {
  std::size_t seen = g_largest_allocation.load(std::memory_order_relaxed);
  while (n > seen && !g_largest_allocation.compare_exchange_weak(seen, n)) {
  }
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
[[gnu::noinline]] void operator delete(void* p) noexcept { std::free(p); }
[[gnu::noinline]] void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace feathers {
namespace {

std::uint32_t bits(float v) {
  std::uint32_t u;
  std::memcpy(&u, &v, sizeof u);
  return u;
}

#define EXPECT_SAME_FLOAT(a, b) EXPECT_EQ(bits(a), bits(b)) << (a) << " vs " << (b)

void expect_same_vec(const glm::vec3& a, const glm::vec3& b) {
  EXPECT_SAME_FLOAT(a.x, b.x);
  EXPECT_SAME_FLOAT(a.y, b.y);
  EXPECT_SAME_FLOAT(a.z, b.z);
}

void expect_same_cubic(const Cubic3& a, const Cubic3& b) {
  for (std::size_t i = 0; i < 4; ++i) expect_same_vec(a[i], b[i]);
}

/// Every field, every float bit for bit.
void expect_same_set(const FeatherSet& a, const FeatherSet& b) {
  ASSERT_EQ(a.times.size(), b.times.size());
  for (std::size_t i = 0; i < a.times.size(); ++i) EXPECT_SAME_FLOAT(a.times[i], b.times[i]);
  EXPECT_EQ(a.ribbons, b.ribbons);
  EXPECT_SAME_FLOAT(a.lod, b.lod);
  EXPECT_EQ(a.patterns, b.patterns);
  ASSERT_EQ(a.feathers.size(), b.feathers.size());
  for (std::size_t fi = 0; fi < a.feathers.size(); ++fi) {
    const Feather& fa = a.feathers[fi];
    const Feather& fb = b.feathers[fi];
    EXPECT_EQ(fa.id, fb.id);
    EXPECT_SAME_FLOAT(fa.barb_density, fb.barb_density);
    EXPECT_SAME_FLOAT(fa.barb_width_root, fb.barb_width_root);
    EXPECT_SAME_FLOAT(fa.barb_width_tip, fb.barb_width_tip);
    EXPECT_SAME_FLOAT(fa.rachis_width_root, fb.rachis_width_root);
    EXPECT_SAME_FLOAT(fa.rachis_width_tip, fb.rachis_width_tip);
    expect_same_vec(fa.color, fb.color);
    EXPECT_EQ(fa.pattern, fb.pattern);
    for (std::size_t s = 0; s < 2; ++s) {
      ASSERT_EQ(fa.params[s].count, fb.params[s].count);
      for (int k = 0; k < fa.params[s].count; ++k)
        EXPECT_SAME_FLOAT(fa.params[s].t[std::size_t(k)], fb.params[s].t[std::size_t(k)]);
    }
    ASSERT_EQ(fa.poses.size(), fb.poses.size());
    for (std::size_t i = 0; i < fa.poses.size(); ++i) {
      expect_same_cubic(fa.poses[i].rachis, fb.poses[i].rachis);
      expect_same_vec(fa.poses[i].skin_normal, fb.poses[i].skin_normal);
      for (std::size_t s = 0; s < 2; ++s)
        for (int k = 0; k < fa.params[s].count; ++k)
          expect_same_cubic(fa.poses[i].barbs[s][std::size_t(k)],
                            fb.poses[i].barbs[s][std::size_t(k)]);
    }
  }
}

struct Token {
  std::size_t offset;
  std::string text;
};

std::vector<Token> tokens_of(const std::string& s) {
  std::vector<Token> out;
  std::size_t i = 0;
  auto space = [](char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; };
  while (i < s.size()) {
    while (i < s.size() && space(s[i])) ++i;
    if (i == s.size()) break;
    const std::size_t start = i;
    while (i < s.size() && !space(s[i])) ++i;
    out.push_back({start, s.substr(start, i - start)});
  }
  return out;
}

std::string replace_token(const std::string& s, std::size_t index, const std::string& text) {
  const std::vector<Token> t = tokens_of(s);
  return s.substr(0, t.at(index).offset) + text + s.substr(t[index].offset + t[index].text.size());
}

// A hand-written payload: one feather, one motion sample. Its rachis runs
// along z from 0 to 3 with evenly spaced CVs (arc length exactly 3).
const std::string kHand =
    "FD1 1 1 0.5 1 2\n"
    "F 42 10 0.02 0.01 0.05 0.025 1 0.5 0.25\n"
    "2 0 1\n"
    "3 0 0.5 1\n"
    "P 0 0 0  0 0 1  0 0 2  0 0 3\n"
    "  0 1 0\n"
    "  0 0 0  -1 0 0.5  -2 0 1  -3 0 1.5\n"
    "  0 0 3  -0.1 0 3.1  -0.2 0 3.2  -0.3 0 3.3\n"
    "  0 0 0  1 0 0.5  2 0 1  3 0 1.5\n"
    "  0 0 1.5  0.5 0 2  1 0 2.5  1.5 0 3\n"
    "  0 0 3  0.1 0 3.1  0.2 0 3.2  0.3 0 3.3\n";

// Token indices in kHand.
constexpr std::size_t kMagic = 0, kFeatherCount = 1, kSampleCount = 2, kTime = 3, kRibbons = 4,
                      kLod = 5, kFeatherMarker = 6, kId = 7, kDensity = 8, kBarbRoot = 9,
                      kBarbTip = 10, kRachisRoot = 11, kRachisTip = 12, kRed = 13, kBlue = 15,
                      kLeftCount = 16, kLeftT0 = 17, kLeftT1 = 18, kRightCount = 19,
                      kRightT1 = 21, kRightT2 = 22, kPoseMarker = 23, kRachis = 24,
                      kSkinNormal = 36, kLeftBarbs = 39, kRightBarbs = 63, kTokens = 99;

std::size_t offset_of(const std::string& s, std::size_t index) {
  return tokens_of(s).at(index).offset;
}

/// Decoding fails at the given byte offset with a message that contains
/// every one of `parts` and starts with the offset.
void expect_error(const std::string& payload, std::size_t offset,
                  std::initializer_list<const char*> parts) {
  DecodeResult r;
  ASSERT_NO_THROW(r = decode_payload(payload));
  ASSERT_FALSE(r.ok) << payload;
  EXPECT_EQ(r.offset, offset) << r.error;
  EXPECT_EQ(r.error.rfind("byte " + std::to_string(r.offset), 0), 0u) << r.error;
  for (const char* p : parts) EXPECT_NE(r.error.find(p), std::string::npos) << r.error << "\n  lacks: " << p;
  EXPECT_TRUE(r.set.feathers.empty());
}

TEST(PayloadHand, TokenIndicesAreRight) {
  const std::vector<Token> t = tokens_of(kHand);
  ASSERT_EQ(t.size(), kTokens);
  EXPECT_EQ(t[kFeatherMarker].text, "F");
  EXPECT_EQ(t[kPoseMarker].text, "P");
  EXPECT_EQ(t[kLeftCount].text, "2");
  EXPECT_EQ(t[kRightCount].text, "3");
}

TEST(PayloadHand, DecodesToKnownValues) {
  const DecodeResult r = decode_payload(kHand);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_TRUE(r.error.empty());
  const FeatherSet& s = r.set;
  EXPECT_EQ(validate(s), "");
  ASSERT_EQ(s.times.size(), 1u);
  EXPECT_EQ(s.times[0], 0.5f);
  EXPECT_TRUE(s.ribbons);
  EXPECT_EQ(s.lod, 2.0f);
  ASSERT_EQ(s.feathers.size(), 1u);
  const Feather& f = s.feathers[0];
  EXPECT_EQ(f.id, 42u);
  EXPECT_EQ(f.barb_density, 10.0f);
  EXPECT_EQ(f.barb_width_root, 0.02f);
  EXPECT_EQ(f.barb_width_tip, 0.01f);
  EXPECT_EQ(f.rachis_width_root, 0.05f);
  EXPECT_EQ(f.rachis_width_tip, 0.025f);
  EXPECT_EQ(f.color, glm::vec3(1.0f, 0.5f, 0.25f));
  EXPECT_EQ(f.params[kLeft].count, 2);
  EXPECT_EQ(f.params[kLeft].t[0], 0.0f);
  EXPECT_EQ(f.params[kLeft].t[1], 1.0f);
  EXPECT_EQ(f.params[kRight].count, 3);
  EXPECT_EQ(f.params[kRight].t[1], 0.5f);
  ASSERT_EQ(f.poses.size(), 1u);
  const FeatherPose& p = f.poses[0];
  for (int i = 0; i < 4; ++i) EXPECT_EQ(p.rachis[std::size_t(i)], glm::vec3(0, 0, float(i)));
  EXPECT_EQ(p.skin_normal, glm::vec3(0, 1, 0));
  EXPECT_EQ(p.barbs[kLeft][0][3], glm::vec3(-3, 0, 1.5f));
  EXPECT_EQ(p.barbs[kLeft][1][1], glm::vec3(-0.1f, 0, 3.1f));
  EXPECT_EQ(p.barbs[kRight][1][0], glm::vec3(0, 0, 1.5f));
  EXPECT_EQ(p.barbs[kRight][2][3], glm::vec3(0.3f, 0, 3.3f));
  EXPECT_EQ(full_barb_count(f, kLeft), 30);
  EXPECT_EQ(full_barb_count(f, kRight), 30);
}

TEST(PayloadHand, WhiteSpaceAndSpellingsDoNotMatter) {
  const DecodeResult ref = decode_payload(kHand);
  ASSERT_TRUE(ref.ok);
  std::string tabs = kHand;
  for (char& c : tabs)
    if (c == ' ') c = '\t';
  std::string crlf;
  for (char c : kHand) {
    if (c == '\n') crlf += '\r';
    crlf += c;
  }
  std::string spelled = replace_token(kHand, kDensity, "1e1");
  spelled = replace_token(spelled, kTime, "5e-1");
  spelled = replace_token(spelled, kLod, "2.000");
  spelled = replace_token(spelled, kBlue, "0.2500");
  for (const std::string& s : {tabs, crlf, "  \n\t" + kHand + " \r\n ", spelled}) {
    const DecodeResult r = decode_payload(s);
    ASSERT_TRUE(r.ok) << r.error;
    expect_same_set(r.set, ref.set);
  }
}

TEST(PayloadHand, EncodeOfHandPayloadIsCanonical) {
  const DecodeResult r = decode_payload(kHand);
  ASSERT_TRUE(r.ok);
  const std::string e = encode_payload(r.set);
  EXPECT_EQ(e.rfind("FD1 1 1 0.5 1 2 F 42 10 0.02 0.01 0.05 0.025 1 0.5 0.25 2 0 1 3 0 0.5 1 P 0 0 0 0 0 1", 0), 0u) << e;
  // Same tokens as the hand-written text.
  const std::vector<Token> a = tokens_of(kHand), b = tokens_of(e);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i].text, b[i].text) << i;
}

TEST(PayloadHand, MaxMagnitudeAndExtremeIntegersAccepted) {
  std::string s = replace_token(kHand, kId, "18446744073709551615");
  s = replace_token(s, kLeftBarbs + 4, "1e15");
  s = replace_token(s, kLeftBarbs + 5, "-1e15");
  const DecodeResult r = decode_payload(s);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(r.set.feathers[0].id, 18446744073709551615u);
  EXPECT_EQ(r.set.feathers[0].poses[0].barbs[kLeft][0][1].y, 1e15f);
  EXPECT_EQ(r.set.feathers[0].poses[0].barbs[kLeft][0][1].z, -1e15f);
}

TEST(PayloadRoundTrip, ThousandsOfRandomSets) {
  std::mt19937 rng(301);
  for (int n = 0; n < 2000; ++n) {
    const FeatherSet s = test::random_set(rng, 1 + n % 4, 1 + (n / 4) % 4);
    ASSERT_EQ(validate(s), "");
    const std::string e = encode_payload(s);
    const DecodeResult r = decode_payload(e);
    ASSERT_TRUE(r.ok) << "set " << n << ": " << r.error;
    expect_same_set(r.set, s);
    ASSERT_EQ(encode_payload(r.set), e) << "set " << n;
    if (::testing::Test::HasFailure()) return;
  }
}

TEST(PayloadRoundTrip, RandomSetsWithPatterns) {
  std::mt19937 rng(305);
  for (int n = 0; n < 500; ++n) {
    FeatherSet s = test::random_set(rng, 1 + n % 4, 1 + (n / 4) % 3);
    test::add_random_patterns(rng, s);
    ASSERT_EQ(validate(s), "");
    const std::string e = encode_payload(s);
    ASSERT_EQ(e.rfind("FD2 ", 0), 0u);
    const DecodeResult r = decode_payload(e);
    ASSERT_TRUE(r.ok) << "set " << n << ": " << r.error;
    expect_same_set(r.set, s);
    ASSERT_EQ(encode_payload(r.set), e) << "set " << n;
    if (::testing::Test::HasFailure()) return;
  }
}

TEST(PayloadVersions, SetsWithoutPatternsAreWrittenAsVersion1) {
  std::mt19937 rng(306);
  const FeatherSet s = test::random_set(rng, 3, 2);
  const std::string e = encode_payload(s);
  ASSERT_EQ(e.rfind("FD1 ", 0), 0u);
  const DecodeResult r = decode_payload(e);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_TRUE(r.set.patterns.empty());
  for (const Feather& f : r.set.feathers) EXPECT_EQ(f.pattern, -1);
}

TEST(PayloadVersions, Version1AndVersion2WithoutPatternsAgree) {
  // kHand (version 1) and the same feather as version 2 with no pattern file.
  const DecodeResult v1 = decode_payload(kHand);
  ASSERT_TRUE(v1.ok) << v1.error;
  std::string v2 = replace_token(kHand, kBlue, "0.25 -1");  // feather: no pattern
  v2 = replace_token(v2, kLod, "2 0");                      // no pattern files
  v2 = replace_token(v2, kMagic, "FD2");
  const DecodeResult r = decode_payload(v2);
  ASSERT_TRUE(r.ok) << r.error;
  expect_same_set(r.set, v1.set);
  EXPECT_EQ(encode_payload(r.set), encode_payload(v1.set));
}

TEST(PayloadVersions, PathsKeepTheirSpacesAndEveryPrintableByte) {
  FeatherSet s = decode_payload(kHand).set;
  s.patterns = {"  a b /c d/ ", "x\\\"%#[]{}'", std::string(Limits::kMaxPatternPathLength, 'p')};
  s.feathers[0].pattern = 1;
  ASSERT_EQ(validate(s), "");
  const DecodeResult r = decode_payload(encode_payload(s));
  ASSERT_TRUE(r.ok) << r.error;
  expect_same_set(r.set, s);
}

TEST(PayloadErrors, PatternListAndIndex) {
  const std::string v2 = replace_token(kHand, kMagic, "FD2");
  const auto with = [&](const std::string& patterns, const std::string& index) {
    return replace_token(replace_token(v2, kBlue, "0.25 " + index), kLod, "2 " + patterns);
  };
  ASSERT_TRUE(decode_payload(with("1 6 /a/b/c", "0")).ok) << decode_payload(with("1 6 /a/b/c", "0")).error;
  const std::size_t list = offset_of(v2, kLod) + 2;  // the pattern file count
  expect_error(with("257", "0"), list, {"pattern file count", "0 .. 256"});
  expect_error(with("-1", "0"), list, {"pattern file count"});
  expect_error(with("200 1 a", "0"), list, {"too short for 200 pattern files"});
  expect_error(with("1 0 a", "0"), list + 2, {"pattern file path length", "1 .. 4096"});
  expect_error(with("1 4097 a", "0"), list + 2, {"pattern file path length", "1 .. 4096"});
  expect_error(with("1 9999999 a", "0"), list + 2, {"pattern file path length"});
  // Too short: the path would run into the next token; too long: past the end.
  expect_error(with("1 3 /a/b/c", "0"), list + 4, {"pattern file path of 3 bytes"});
  expect_error(v2.substr(0, offset_of(v2, kLod)) + "2 1 5", list + 3, {"5 bytes"});
  // A control character inside a path.
  expect_error(with("1 5 /a\tb/", "0"), list + 4, {"pattern file path", "control character at byte 2"});
  expect_error(with(std::string("1 3 a") + char(0x7f) + "b", "0"), list + 4, {"control character"});
  // The index: -1 .. count - 1.
  const std::size_t index = offset_of(with("1 6 /a/b/c", "0"), kBlue + 4);
  expect_error(with("1 6 /a/b/c", "1"), index, {"pattern index", "-1 .. 0"});
  expect_error(with("1 6 /a/b/c", "-2"), index, {"pattern index"});
  expect_error(with("0", "0"), offset_of(with("0", "0"), kBlue + 2), {"pattern index", "-1 .. -1"});
  expect_error(with("1 6 /a/b/c", "x"), index, {"pattern index", "expected an integer"});
  // A version-1 payload has no pattern index: the 0 is read as a count.
  expect_error(replace_token(kHand, kBlue, "0.25 0"), offset_of(kHand, kBlue) + 5,
               {"left control barb count"});
}

TEST(Validate, PatternFilesAndIndices) {
  FeatherSet s = decode_payload(kHand).set;
  s.patterns = {"/a"};
  s.feathers[0].pattern = 1;
  EXPECT_NE(validate(s).find("pattern index 1"), std::string::npos) << validate(s);
  s.feathers[0].pattern = 0;
  EXPECT_EQ(validate(s), "");
  s.patterns = {""};
  EXPECT_NE(validate(s).find("empty"), std::string::npos);
  s.patterns = {std::string(Limits::kMaxPatternPathLength + 1, 'a')};
  EXPECT_NE(validate(s).find("4097 bytes"), std::string::npos);
  s.patterns = {"a\nb"};
  EXPECT_NE(validate(s).find("control character"), std::string::npos);
  s.patterns.assign(std::size_t(Limits::kMaxPatternsPerPayload) + 1, "a");
  EXPECT_NE(validate(s).find("at most 256"), std::string::npos);
}

TEST(PayloadRoundTrip, ManyMotionSamplesAndFeathers) {
  std::mt19937 rng(302);
  const FeatherSet s = test::random_set(rng, 50, Limits::kMaxMotionSamples);
  ASSERT_EQ(validate(s), "");
  const std::string e = encode_payload(s);
  const DecodeResult r = decode_payload(e);
  ASSERT_TRUE(r.ok) << r.error;
  expect_same_set(r.set, s);
  EXPECT_EQ(encode_payload(r.set), e);
}

TEST(PayloadRoundTrip, ExtremeFloats) {
  // Every finite float within the magnitude limit must survive, including
  // subnormals, negative zero and values whose shortest form is long.
  const float values[] = {std::numeric_limits<float>::denorm_min(),
                          -std::numeric_limits<float>::denorm_min(),
                          1.17549421e-38f,  // largest subnormal
                          FLT_MIN,
                          -0.0f,
                          0.1f,
                          1.0f / 3.0f,
                          16777217.0f,
                          Limits::kMaxMagnitude,
                          -Limits::kMaxMagnitude,
                          std::nextafter(Limits::kMaxMagnitude, 0.0f),
                          std::nextafter(1.0f, 2.0f),
                          std::nextafter(1.0f, 0.0f),
                          123456.789f,
                          -9.87654e-20f};
  std::mt19937 rng(303);
  FeatherSet base = test::random_set(rng, 1, 1);
  for (float v : values) {
    FeatherSet s = base;
    FeatherPose& p = s.feathers[0].poses[0];
    p.barbs[kLeft][0][2].x = v;
    p.barbs[kRight][1][3].z = v;
    p.skin_normal.y = v;
    s.times[0] = v;
    if (!(v < 0.0f) && !std::signbit(v)) {
      s.feathers[0].barb_width_tip = v;
      s.feathers[0].color.g = v;
      if (v < s.feathers[0].params[kLeft].t[1]) s.feathers[0].params[kLeft].t[0] = v;
    }
    ASSERT_EQ(validate(s), "") << v;
    const std::string e = encode_payload(s);
    const DecodeResult r = decode_payload(e);
    ASSERT_TRUE(r.ok) << "value " << v << ": " << r.error;
    expect_same_set(r.set, s);
    EXPECT_EQ(encode_payload(r.set), e);
  }
}

TEST(PayloadRoundTrip, FlagsAndIds) {
  std::mt19937 rng(304);
  for (bool ribbons : {false, true}) {
    for (std::uint64_t id : {std::uint64_t(0), std::uint64_t(1), ~std::uint64_t(0),
                             std::uint64_t(1) << 63}) {
      FeatherSet s = test::random_set(rng, 2, 2);
      s.ribbons = ribbons;
      s.feathers[1].id = id;
      const DecodeResult r = decode_payload(encode_payload(s));
      ASSERT_TRUE(r.ok) << r.error;
      EXPECT_EQ(r.set.ribbons, ribbons);
      EXPECT_EQ(r.set.feathers[1].id, id);
      EXPECT_EQ(r.set.feathers[0].id, s.feathers[0].id);
    }
  }
}

TEST(PayloadErrors, EmptyString) {
  expect_error("", 0, {"format version", "the end of the payload"});
  expect_error(" \n\t ", 4, {"format version", "the end of the payload"});
}

TEST(PayloadErrors, WrongMagic) {
  expect_error(replace_token(kHand, kMagic, "FD3"), 0, {"format version", "FD1", "FD2", "'FD3'"});
  expect_error(replace_token(kHand, kMagic, "FD"), 0, {"format version", "'FD'"});
  expect_error("fd1 1 1 0 1 1", 0, {"format version"});
}

TEST(PayloadErrors, TruncatedAtEveryTokenBoundary) {
  const std::vector<Token> t = tokens_of(kHand);
  for (std::size_t k = 0; k + 1 < t.size(); ++k) {
    const std::string prefix = kHand.substr(0, t[k].offset + t[k].text.size());
    expect_error(prefix, prefix.size(), {"the end of the payload"});
    // With the separator after the token too.
    expect_error(kHand.substr(0, t[k + 1].offset), t[k + 1].offset, {"the end of the payload"});
    if (::testing::Test::HasFailure()) {
      ADD_FAILURE() << "prefix of " << k + 1 << " tokens";
      return;
    }
  }
}

TEST(PayloadErrors, TruncatedRandomPayloadsFailCleanly) {
  std::mt19937 rng(305);
  for (int n = 0; n < 20; ++n) {
    const FeatherSet s = test::random_set(rng, 1 + n % 3, 1 + n % 2);
    const std::string e = encode_payload(s);
    const std::vector<Token> t = tokens_of(e);
    for (std::size_t k = 0; k + 1 < t.size(); ++k) {
      const std::string prefix = e.substr(0, t[k].offset + t[k].text.size());
      DecodeResult r;
      ASSERT_NO_THROW(r = decode_payload(prefix));
      ASSERT_FALSE(r.ok) << "set " << n << " prefix of " << k + 1 << " tokens";
      ASSERT_FALSE(r.error.empty());
      ASSERT_LE(r.offset, prefix.size());
      ASSERT_EQ(r.error.rfind("byte " + std::to_string(r.offset), 0), 0u) << r.error;
    }
  }
}

TEST(PayloadErrors, TruncatedMultiFeatherPayloadReportsTheEnd) {
  // A truncation in the second feather's data is an error at the end of
  // the text, in that feather.
  std::mt19937 rng(306);
  const FeatherSet s = test::random_set(rng, 3, 1);
  const std::string e = encode_payload(s);
  const std::size_t second = e.find(" F ", e.find(" F ") + 1);
  ASSERT_NE(second, std::string::npos);
  const std::string prefix = e.substr(0, second + 60);
  const std::vector<Token> t = tokens_of(prefix);
  const std::string cut = prefix.substr(0, t.back().offset);  // a token boundary
  expect_error(cut, cut.size(), {"feather 1", "the end of the payload"});
}

TEST(PayloadErrors, EveryBytePrefixFailsCleanly) {
  std::mt19937 rng(307);
  std::vector<std::string> payloads = {kHand};
  for (int n = 0; n < 3; ++n) payloads.push_back(encode_payload(test::random_set(rng, 2, 2)));
  for (const std::string& e : payloads) {
    const std::vector<Token> t = tokens_of(e);
    const std::size_t last = t.back().offset;
    for (std::size_t len = 0; len < e.size(); ++len) {
      DecodeResult r;
      ASSERT_NO_THROW(r = decode_payload(std::string_view(e).substr(0, len)));
      if (len > last && r.ok) {
        // Cut inside the last number, which may still read as a number.
        EXPECT_EQ(validate(r.set), "");
        continue;
      }
      ASSERT_FALSE(r.ok) << "prefix of " << len << " bytes";
      ASSERT_LE(r.offset, len);
    }
  }
}

TEST(PayloadErrors, NonFiniteAndHugeNumbers) {
  for (const char* bad : {"nan", "-nan", "NaN", "inf", "-inf", "infinity"}) {
    expect_error(replace_token(kHand, kDensity, bad), offset_of(kHand, kDensity),
                 {"feather 0", "id 42", "barb density", "not finite"});
    expect_error(replace_token(kHand, kRachis + 4, bad), offset_of(kHand, kRachis + 4),
                 {"feather 0", "id 42", "rachis CVs"});
    expect_error(replace_token(kHand, kTime, bad), offset_of(kHand, kTime),
                 {"motion sample time"});
    expect_error(replace_token(kHand, kLod, bad), offset_of(kHand, kLod), {"lod"});
  }
  for (const char* big : {"1e39", "-1e39", "3.5e38"}) {
    expect_error(replace_token(kHand, kSkinNormal + 1, big), offset_of(kHand, kSkinNormal + 1),
                 {"feather 0", "skin normal", "out of single-precision range"});
    expect_error(replace_token(kHand, kRightBarbs + 7, big), offset_of(kHand, kRightBarbs + 7),
                 {"feather 0", "right control barb CVs", "out of single-precision range"});
  }
  // Finite in single precision but beyond Limits::kMaxMagnitude.
  for (const char* big : {"1.0000001e15", "2e15", "-3e30"}) {
    expect_error(replace_token(kHand, kLeftBarbs + 3, big), offset_of(kHand, kLeftBarbs + 3),
                 {"feather 0", "left control barb CVs", "exceeds"});
  }
}

TEST(PayloadErrors, MalformedNumbers) {
  for (const char* bad : {"1.0.0", "0x10", "1e", "--1", "1,5", "abc", "+1"})
    expect_error(replace_token(kHand, kBarbTip, bad), offset_of(kHand, kBarbTip),
                 {"feather 0", "barb tip width", "expected a number"});
  for (const char* bad : {"2x", "2.0", "two", "-"})
    expect_error(replace_token(kHand, kLeftCount, bad), offset_of(kHand, kLeftCount),
                 {"feather 0", "left control barb count", "expected an integer"});
}

TEST(PayloadErrors, NegativeWidthsAndColours) {
  expect_error(replace_token(kHand, kBarbRoot, "-0.01"), offset_of(kHand, kBarbRoot),
               {"feather 0", "id 42", "barb root width", ">= 0"});
  expect_error(replace_token(kHand, kBarbTip, "-1e-30"), offset_of(kHand, kBarbTip),
               {"feather 0", "barb tip width", ">= 0"});
  expect_error(replace_token(kHand, kRachisRoot, "-1"), offset_of(kHand, kRachisRoot),
               {"feather 0", "rachis root width", ">= 0"});
  expect_error(replace_token(kHand, kRachisTip, "-2"), offset_of(kHand, kRachisTip),
               {"feather 0", "rachis tip width", ">= 0"});
  expect_error(replace_token(kHand, kRed, "-0.5"), offset_of(kHand, kRed),
               {"feather 0", "colour", ">= 0"});
  expect_error(replace_token(kHand, kDensity, "-10"), offset_of(kHand, kDensity),
               {"feather 0", "barb density", ">= 0"});
}

TEST(PayloadErrors, ControlBarbCounts) {
  for (const char* bad : {"1", "9", "0", "-1", "100", "2147483648", "-2147483649"}) {
    expect_error(replace_token(kHand, kLeftCount, bad), offset_of(kHand, kLeftCount),
                 {"feather 0", "id 42", "left control barb count", "outside 2 .. 8"});
    expect_error(replace_token(kHand, kRightCount, bad), offset_of(kHand, kRightCount),
                 {"feather 0", "right control barb count", "outside 2 .. 8"});
  }
}

TEST(PayloadErrors, NonIncreasingParams) {
  expect_error(replace_token(kHand, kLeftT1, "0"), offset_of(kHand, kLeftT1),
               {"feather 0", "left control barb parameter", "strictly increasing"});
  expect_error(replace_token(kHand, kRightT1, "0"), offset_of(kHand, kRightT1),
               {"feather 0", "right control barb parameter", "strictly increasing"});
  expect_error(replace_token(kHand, kRightT2, "0.25"), offset_of(kHand, kRightT2),
               {"feather 0", "right control barb parameter", "strictly increasing"});
}

TEST(PayloadErrors, ParamsOutsideUnitInterval) {
  expect_error(replace_token(kHand, kLeftT0, "-0.5"), offset_of(kHand, kLeftT0),
               {"feather 0", "left control barb parameter", "[0, 1]"});
  expect_error(replace_token(kHand, kLeftT1, "1.0000001"), offset_of(kHand, kLeftT1),
               {"feather 0", "left control barb parameter", "[0, 1]"});
  expect_error(replace_token(kHand, kRightT2, "2"), offset_of(kHand, kRightT2),
               {"feather 0", "right control barb parameter", "[0, 1]"});
}

TEST(PayloadErrors, FeatherCountOutOfRange) {
  for (const char* bad : {"2147483648", "99999999999999999999", "0", "-1", "100001"})
    expect_error(replace_token(kHand, kFeatherCount, bad), offset_of(kHand, kFeatherCount),
                 {"feather count", "outside 1 .. 100000"});
}

TEST(PayloadErrors, HugeFeatherCountInShortPayloadIsRefusedBeforeAllocating) {
  const std::string s = replace_token(kHand, kFeatherCount, "100000");
  g_largest_allocation = 0;
  const DecodeResult r = decode_payload(s);
  const std::size_t largest = g_largest_allocation;
  ASSERT_FALSE(r.ok);
  // 100000 feathers would take megabytes; the text has room for a few.
  EXPECT_LT(largest, std::size_t(64 * 1024));
  EXPECT_NE(r.error.find("too short"), std::string::npos) << r.error;
  // The error is about the feather count: it names it and points at it.
  expect_error(s, offset_of(kHand, kFeatherCount), {"feather count", "100000"});
}

TEST(PayloadErrors, MotionSampleCount) {
  for (const char* bad : {"17", "0", "-1"})
    expect_error(replace_token(kHand, kSampleCount, bad), offset_of(kHand, kSampleCount),
                 {"motion sample count", "outside 1 .. 16"});
}

TEST(PayloadErrors, DecreasingTimes) {
  std::mt19937 rng(308);
  const FeatherSet s = test::random_set(rng, 1, 3);
  const std::string e = encode_payload(s);
  // Tokens: FD1 feathers samples t0 t1 t2 ...
  expect_error(replace_token(e, 5, "-100"), offset_of(e, 5),
               {"motion sample time", "must not decrease"});
  expect_error(replace_token(e, 4, "-100"), offset_of(e, 4),
               {"motion sample time", "must not decrease"});
  // Equal times are allowed.
  std::string equal = replace_token(e, 4, tokens_of(e)[3].text);
  equal = replace_token(equal, 5, tokens_of(e)[3].text);
  EXPECT_TRUE(decode_payload(equal).ok) << decode_payload(equal).error;
}

TEST(PayloadErrors, TrailingGarbage) {
  expect_error(kHand + "garbage", kHand.size(), {"unexpected text", "'garbage'"});
  expect_error(kHand + "  junk 1 2", kHand.size() + 2, {"unexpected text", "'junk'"});
  expect_error(kHand + "F", kHand.size(), {"unexpected text", "'F'"});
  // Trailing white space is fine.
  EXPECT_TRUE(decode_payload(kHand + " \t\r\n").ok);
}

TEST(PayloadErrors, DensityGivingTooManyBarbs) {
  // Arc length 3 between the control barbs: density 6666 gives 19998 barbs
  // per side, 6667 gives 20001, beyond Limits::kMaxBarbsPerSide.
  EXPECT_TRUE(decode_payload(replace_token(kHand, kDensity, "6666")).ok);
  const std::size_t start = offset_of(kHand, kFeatherMarker);
  for (const char* bad : {"6667", "2147483648", "1e15"}) {
    const DecodeResult r = decode_payload(replace_token(kHand, kDensity, bad));
    ASSERT_FALSE(r.ok) << bad;
    EXPECT_NE(r.error.find("feather 0 (id 42)"), std::string::npos) << r.error;
    EXPECT_NE(r.error.find("more than 20000 barbs"), std::string::npos) << r.error;
    EXPECT_NE(r.error.find("density"), std::string::npos) << r.error;
    // Found within that feather's text.
    EXPECT_GE(r.offset, start) << r.error;
    EXPECT_LT(r.offset, replace_token(kHand, kDensity, bad).size()) << r.error;
  }
}

TEST(PayloadErrors, Markers) {
  expect_error(replace_token(kHand, kFeatherMarker, "G"), offset_of(kHand, kFeatherMarker),
               {"feather 0", "feather marker", "'F'", "'G'"});
  expect_error(replace_token(kHand, kPoseMarker, "Q"), offset_of(kHand, kPoseMarker),
               {"feather 0", "id 42", "pose marker", "'P'"});
  // A missing number shifts everything: the next marker catches it.
  std::string shifted = replace_token(kHand, kRachis, "");
  EXPECT_FALSE(decode_payload(shifted).ok);
}

TEST(PayloadErrors, IdsRibbonsAndLod) {
  expect_error(replace_token(kHand, kId, "18446744073709551616"), offset_of(kHand, kId),
               {"feather 0", "id", "outside"});
  expect_error(replace_token(kHand, kId, "-1"), offset_of(kHand, kId),
               {"feather 0", "id", "expected an integer"});
  expect_error(replace_token(kHand, kRibbons, "2"), offset_of(kHand, kRibbons),
               {"ribbons flag", "outside 0 .. 1"});
  expect_error(replace_token(kHand, kLod, "0"), offset_of(kHand, kLod), {"lod", "> 0"});
  expect_error(replace_token(kHand, kLod, "-1"), offset_of(kHand, kLod), {"lod", "> 0"});
}

TEST(PayloadErrors, ZeroLengthRachis) {
  std::string s = kHand;
  for (std::size_t i = 0; i < 12; ++i) s = replace_token(s, kRachis + i, "7");
  const DecodeResult r = decode_payload(s);
  ASSERT_FALSE(r.ok);
  EXPECT_NE(r.error.find("feather 0 (id 42)"), std::string::npos) << r.error;
  EXPECT_NE(r.error.find("rachis is shorter than 1e-6"), std::string::npos) << r.error;
}

TEST(PayloadErrors, ContextNamesFeatherAndMotionSample) {
  std::mt19937 rng(309);
  FeatherSet s = test::random_set(rng, 3, 2);
  s.feathers[2].id = 777;
  const std::string e = encode_payload(s);
  // The second pose of the third feather: find its "P" marker.
  std::size_t marker = 0;
  const std::vector<Token> t = tokens_of(e);
  int poses = 0;
  for (std::size_t i = 0; i < t.size(); ++i)
    if (t[i].text == "P" && ++poses == 6) marker = i;
  ASSERT_GT(marker, 0u);
  expect_error(replace_token(e, marker + 2, "nan"), t[marker + 2].offset,
               {"feather 2 (id 777)", "motion sample 1", "rachis CVs"});
  // The first pose of the second feather, its skin normal.
  poses = 0;
  for (std::size_t i = 0; i < t.size(); ++i)
    if (t[i].text == "P" && ++poses == 3) marker = i;
  expect_error(replace_token(e, marker + 13, "inf"), t[marker + 13].offset,
               {"feather 1", "motion sample 0", "skin normal"});
}

TEST(PayloadErrors, EmbeddedNulAndBinary) {
  std::string s = kHand;
  s[offset_of(kHand, kDensity)] = '\0';
  expect_error(s, offset_of(kHand, kDensity), {"barb density", "expected a number"});
  std::string binary(200, '\xff');
  expect_error(binary, 0, {"format version"});
}

TEST(Validate, NamesTheProblem) {
  std::mt19937 rng(311);
  const FeatherSet good = test::random_set(rng, 2, 2);
  ASSERT_EQ(validate(good), "");
  auto expect_invalid = [](const FeatherSet& s, const char* part) {
    const std::string e = validate(s);
    EXPECT_NE(e.find(part), std::string::npos) << "'" << e << "' lacks '" << part << "'";
  };
  FeatherSet s = good;
  s.times = {};
  expect_invalid(s, "motion samples");
  s = good;
  s.times = {1.0f, 0.5f};
  expect_invalid(s, "must not decrease");
  s = good;
  s.lod = 0.0f;
  expect_invalid(s, "lod");
  s = good;
  s.feathers.clear();
  expect_invalid(s, "feathers");
  s = good;
  s.feathers[1].poses.pop_back();
  expect_invalid(s, ("feather " + std::to_string(s.feathers[1].id) + ": has 1 motion samples").c_str());
  s = good;
  s.feathers[0].poses[1].rachis[2].y = std::numeric_limits<float>::quiet_NaN();
  expect_invalid(s, "rachis CVs must be finite at motion sample 1");
  s = good;
  s.feathers[0].poses[0].barbs[kRight][0][3].x = 2e15f;
  expect_invalid(s, "right control barb 0 CVs must be finite");
  s = good;
  s.feathers[0].params[kLeft].count = 1;
  expect_invalid(s, "left side needs 2 to 8 control barbs, has 1");
  s = good;
  s.feathers[0].params[kRight].t[1] = s.feathers[0].params[kRight].t[0];
  expect_invalid(s, "right control barb 1: rachis parameters must be strictly increasing");
  s = good;
  s.feathers[0].barb_width_tip = -1.0f;
  expect_invalid(s, "barb widths");
  s = good;
  s.feathers[0].color.b = std::numeric_limits<float>::infinity();
  expect_invalid(s, "colour");
  s = good;
  for (auto& cv : s.feathers[0].poses[0].rachis) cv = glm::vec3(1.0f);
  expect_invalid(s, "rachis is shorter than 1e-6");
}

/// One random edit of a payload.
std::string mutate(std::mt19937& rng, const std::string& s) {
  static const char kChars[] = "0123456789.-+eE FPD \n\tnaif";
  std::string m = s;
  const int edits = test::uniform_int(rng, 1, 3);
  for (int e = 0; e < edits && !m.empty(); ++e) {
    const std::size_t at = std::size_t(test::uniform_int(rng, 0, int(m.size()) - 1));
    const char c = test::coin(rng) ? char(test::uniform_int(rng, 0, 255))
                                   : kChars[test::uniform_int(rng, 0, int(sizeof kChars) - 2)];
    switch (test::uniform_int(rng, 0, 4)) {
      case 0: m[at] = c; break;
      case 1: m.insert(m.begin() + std::ptrdiff_t(at), c); break;
      case 2: m.erase(at, std::size_t(test::uniform_int(rng, 1, 8))); break;
      case 3: {  // flip one bit
        m[at] = char(m[at] ^ char(1 << test::uniform_int(rng, 0, 7)));
        break;
      }
      default: {  // duplicate or drop a token
        const std::vector<Token> t = tokens_of(m);
        if (t.empty()) break;
        const Token& tok = t[std::size_t(test::uniform_int(rng, 0, int(t.size()) - 1))];
        if (test::coin(rng))
          m.insert(tok.offset, tok.text + " ");
        else
          m.erase(tok.offset, tok.text.size());
      }
    }
  }
  return m;
}

TEST(PayloadMutation, RandomEditsDecodeToErrorsOrValidSets) {
  std::mt19937 rng(310);
  std::vector<std::string> bases = {kHand};
  for (int n = 0; n < 8; ++n) bases.push_back(encode_payload(test::random_set(rng, 1 + n % 2, 1 + n % 3)));
  for (int n = 0; n < 4; ++n) {
    FeatherSet s = test::random_set(rng, 1 + n % 2, 1 + n % 2);
    test::add_random_patterns(rng, s);
    for (std::string& path : s.patterns) path.resize(std::min<std::size_t>(path.size(), 40));
    bases.push_back(encode_payload(s));
  }
  int ok = 0, failed = 0;
  for (int n = 0; n < 6000; ++n) {
    const std::string& base = bases[std::size_t(n) % bases.size()];
    const std::string m = mutate(rng, base);
    g_largest_allocation = 0;
    DecodeResult r;
    ASSERT_NO_THROW(r = decode_payload(m));
    const std::size_t largest = g_largest_allocation;
    // Allocation in proportion to the text.
    ASSERT_LE(largest, 64 * m.size() + 65536) << "mutation " << n;
    if (r.ok) {
      ++ok;
      ASSERT_EQ(validate(r.set), "") << "mutation " << n << ": " << m;
      const DecodeResult again = decode_payload(encode_payload(r.set));
      ASSERT_TRUE(again.ok) << again.error;
      expect_same_set(again.set, r.set);
    } else {
      ++failed;
      ASSERT_FALSE(r.error.empty());
      ASSERT_LE(r.offset, m.size());
      ASSERT_EQ(r.error.rfind("byte " + std::to_string(r.offset), 0), 0u) << r.error;
      ASSERT_TRUE(r.set.feathers.empty());
    }
  }
  // Both outcomes are exercised.
  EXPECT_GT(ok, 100);
  EXPECT_GT(failed, 1000);
}

// The decoder reads plain decimal numbers by a fast path of its own and
// hands the rest to std::from_chars: whatever the spelling, it must give
// exactly the float std::from_chars gives, and refuse what it refuses.
TEST(PayloadNumbers, ReadExactlyAsFromChars) {
  std::mt19937_64 rng(307);
  const auto digits = [&](int n) {
    std::string s;
    for (int i = 0; i < n; ++i) s.push_back(char('0' + rng() % 10));
    return s;
  };
  std::vector<std::string> spellings = {"0", "-0", "0.0", "00012.5000", "16777217", "16777219",
                                        "33554435", "0.1", "1e15", "1e16", "1E-5", "1e+5",
                                        "1.17549435e-38", "1.1754942e-38", "1e-45", "3.4028235e38",
                                        "1.", ".5", "-.5", "5e", "1e1000", "1.5.5", "12345678901234567890",
                                        "0.00000000000000000000000123", "999999999999999999999"};
  for (int i = 0; i < 20000; ++i) {
    char buf[64];
    switch (i % 4) {
      case 0: {  // the shortest spelling of a random float, as ribgen writes it
        const std::uint32_t bits = std::uint32_t(rng());
        float f;
        std::memcpy(&f, &bits, sizeof f);
        if (!std::isfinite(f)) continue;
        const auto r = std::to_chars(buf, buf + sizeof buf, f);
        spellings.emplace_back(buf, r.ptr);
        break;
      }
      case 1: {  // a random double with 1 to 20 significant digits
        const double d = std::ldexp(double(rng() >> 11), int(rng() % 120) - 110);
        std::snprintf(buf, sizeof buf, "%.*g", int(1 + rng() % 20), (rng() & 1) ? -d : d);
        spellings.emplace_back(buf);
        break;
      }
      case 2: {  // digits, a fraction and an exponent, each maybe missing
        std::string s = (rng() & 1) ? "-" : "";
        s += digits(int(rng() % 12));
        if (rng() % 3) s += "." + digits(int(rng() % 24));
        if (rng() % 3 == 0) s += std::string("e") + ((rng() & 1) ? "-" : "") + digits(int(1 + rng() % 3));
        spellings.push_back(s);
        break;
      }
      default: {  // near the middle between two floats
        const float f = std::ldexp(1.0f + float(rng() % 8388608) / 8388608.0f, int(rng() % 60) - 30);
        const double mid = 0.5 * (double(f) + double(std::nextafter(f, 2.0f * f + 1.0f)));
        std::snprintf(buf, sizeof buf, "%.*g", int(8 + rng() % 12), mid);
        spellings.emplace_back(buf);
        break;
      }
    }
  }
  for (const std::string& s : spellings) {
    float want = 0.0f;
    const auto r = std::from_chars(s.data(), s.data() + s.size(), want);
    const bool ok = !s.empty() && r.ec == std::errc() && r.ptr == s.data() + s.size() &&
                    std::isfinite(want) && std::fabs(want) <= 1e15f;
    const DecodeResult d = decode_payload(replace_token(kHand, kLeftBarbs + 4, s));
    ASSERT_EQ(d.ok, ok) << s << ": " << d.error;
    if (!ok) continue;
    const float got = d.set.feathers[0].poses[0].barbs[kLeft][0][1].y;
    std::uint32_t a, b;
    std::memcpy(&a, &got, 4);
    std::memcpy(&b, &want, 4);
    ASSERT_EQ(a, b) << s;
  }
}

}  // namespace
}  // namespace feathers
