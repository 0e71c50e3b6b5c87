// feather_detail.so through dlopen, as a renderer drives it: the procedural
// contract (repeated and concurrent Subdivide, Free at any time, NULL
// arguments), what the stub Ri layer records for random feathers (no misuse,
// bounds that contain every curve, a call count independent of the barb
// count), refusal of bad payloads with one message each, and the Procedural2
// ABI (Subdivide2 byte for byte as Subdivide, Bound holding every CV).
#include "dso_support.h"
#include "fixtures.h"
#include "pattern_fixture.h"

#include "feathers/core/expand.h"
#include "feathers/core/feather.h"
#include "feathers/core/payload.h"
#include "feathers/core/vane.h"
#include "feathers/pattern/pattern.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <future>
#include <limits>
#include <map>
#include <random>
#include <set>
#include <string>
#include <thread>
#include <vector>

namespace {

using namespace feathers;
using dsotest::Converted;
using dsotest::dso;
using dsotest::Emission;
using dsotest::StderrCapture;
using dsotest::subdivide;

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();

/// Details a renderer may pass, from nonsense to "everything".
const std::vector<RtFloat> kDetails = {
    -1.0f, 0.0f, 1e-6f, 0.5f, 2.0f, 10.0f, 100.0f, 1e3f, 1e4f, 1e5f, 1e6f, 1e9f,
    1e20f, 1e30f, RI_INFINITY, kInf, kNaN};

/// A straight feather 3 long along +z with the default vane (2.4 long on
/// each side) and `per_side` barbs on each side at full detail.
Feather straight_feather(std::uint64_t id, int per_side, float x = 0.0f) {
  Feather f;
  f.id = id;
  const VaneShape shape;
  f.params[kLeft] = vane_params(shape);
  f.params[kRight] = vane_params(shape);
  f.barb_width_root = 0.02f;
  f.barb_width_tip = 0.005f;
  f.rachis_width_root = 0.06f;
  f.rachis_width_tip = 0.02f;
  f.color = glm::vec3(0.8f, 0.6f, 0.4f);
  FeatherPose pose;
  pose.rachis = {glm::vec3(x, 0, 0), glm::vec3(x, 0, 1), glm::vec3(x, 0, 2), glm::vec3(x, 0, 3)};
  pose.skin_normal = glm::vec3(0, 1, 0);
  build_vane(shape, pose);
  f.poses = {pose};
  f.barb_density = float(per_side) / bezier_arc_length(pose.rachis, shape.t[0], shape.t[3]);
  return f;
}

/// A set of `feathers` straight feathers with `samples` motion samples (the
/// later poses moved along +x).
FeatherSet straight_set(int feathers, int per_side, int samples = 1) {
  FeatherSet s;
  s.times.clear();
  for (int i = 0; i < samples; ++i) s.times.push_back(0.25f * float(i));
  for (int i = 0; i < feathers; ++i) {
    Feather f = straight_feather(std::uint64_t(i + 1), per_side, 2.0f * float(i));
    for (int k = 1; k < samples; ++k) {
      FeatherPose p = f.poses[0];
      for (auto& cv : p.rachis) cv.x += 0.1f * float(k);
      build_vane(VaneShape{}, p);
      f.poses.push_back(p);
    }
    s.feathers.push_back(f);
  }
  return s;
}

std::string straight_payload() { return encode_payload(straight_set(1, 19)); }

/// A seeded random set (see fixtures.h).
FeatherSet random_set(std::uint32_t seed, int feathers, int samples) {
  std::mt19937 rng(seed);
  return test::random_set(rng, feathers, samples);
}

std::string describe(RtFloat detail) { return "detail " + std::to_string(detail); }

class Dso : public ::testing::Test {
 protected:
  void SetUp() override { ASSERT_TRUE(dso().is_open()) << dso().error(); }
};

// ---------------------------------------------------------------------------
// The procedural contract

TEST_F(Dso, SubdivideTwiceGivesIdenticalRib) {
  const std::string payload = encode_payload(random_set(7, 4, 2));
  const Converted data(payload);
  ASSERT_NE(data.get(), nullptr);
  for (RtFloat detail : {RI_INFINITY, 50.0f, 2.0f}) {
    const Emission a = subdivide(data.get(), detail);
    const Emission b = subdivide(data.get(), detail);
    EXPECT_FALSE(a.rib.empty());
    EXPECT_TRUE(a.rib == b.rib) << describe(detail);
  }
}

TEST_F(Dso, SubdivideDoesNotChangeTheData) {
  // Subdivide at other details in between: the data is never modified.
  const Converted data(encode_payload(random_set(8, 3, 1)));
  ASSERT_NE(data.get(), nullptr);
  const Emission first = subdivide(data.get(), 30.0f);
  for (RtFloat detail : kDetails) subdivide(data.get(), detail);
  EXPECT_TRUE(subdivide(data.get(), 30.0f).rib == first.rib);
}

TEST_F(Dso, SameRibAsAFreshConversion) {
  const std::string payload = encode_payload(random_set(9, 3, 3));
  const Converted a(payload), b(payload);
  ASSERT_NE(a.get(), nullptr);
  ASSERT_NE(b.get(), nullptr);
  EXPECT_NE(a.get(), b.get()) << "each ConvertParameters owns its data";
  EXPECT_TRUE(subdivide(a.get(), 100.0f).rib == subdivide(b.get(), 100.0f).rib);
}

TEST_F(Dso, FreeWithoutSubdivide) {
  StderrCapture err;
  for (int i = 0; i < 10; ++i) {
    RtPointer data = dso().convert(straight_payload().c_str());
    ASSERT_NE(data, nullptr);
    dso().free(data);
  }
  EXPECT_EQ(err.finish(), "");
}

TEST_F(Dso, NullDataIsHarmless) {
  StderrCapture err;
  feathers::ri::CaptureTarget target;
  {
    feathers::ri::TargetScope scope(target);
    dso().free(nullptr);
    dso().subdivide(nullptr, RI_INFINITY);
    dso().subdivide(nullptr, 10.0f);
    dso().subdivide(nullptr, kNaN);
  }
  EXPECT_EQ(target.calls(), 0u);
  EXPECT_TRUE(target.curves().empty());
  EXPECT_EQ(target.text(), "");
  EXPECT_EQ(err.finish(), "");
}

TEST_F(Dso, ConvertParametersOfNullReportsAndReturnsNull) {
  StderrCapture err;
  RtPointer data = dso().convert(nullptr);
  const std::string text = err.finish();
  EXPECT_EQ(data, nullptr);
  const auto lines = dsotest::lines_of(text);
  ASSERT_EQ(lines.size(), 1u) << text;
  EXPECT_EQ(lines[0].rfind("feather_detail:", 0), 0u) << lines[0];
  EXPECT_NE(lines[0].find("NULL"), std::string::npos) << lines[0];
}

TEST_F(Dso, SubdivideWithoutATargetIsIgnored) {
  // No TargetScope: the stub drops the calls; nothing breaks.
  const Converted data(straight_payload());
  ASSERT_NE(data.get(), nullptr);
  ASSERT_EQ(feathers::ri::current(), nullptr);
  dso().subdivide(data.get(), RI_INFINITY);
  EXPECT_FALSE(subdivide(data.get(), RI_INFINITY).curves.empty());
}

TEST_F(Dso, ConcurrentSubdivideMatchesSingleThreaded) {
  const std::string payload = encode_payload(random_set(11, 12, 2));
  const Converted data(payload);
  ASSERT_NE(data.get(), nullptr);
  const std::vector<RtFloat> details = {RI_INFINITY, 300.0f, 5.0f};
  std::vector<std::string> expected;
  for (RtFloat d : details) expected.push_back(subdivide(data.get(), d).rib);

  constexpr int kThreads = 4;
  constexpr int kRounds = 3;
  std::promise<void> go;
  const std::shared_future<void> start = go.get_future().share();
  std::vector<std::vector<Emission>> results(kThreads);
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t)
    threads.emplace_back([&, t] {
      start.wait();
      for (int r = 0; r < kRounds; ++r)
        for (std::size_t k = 0; k < details.size(); ++k)
          // Each thread starts at a different detail so that they differ in step.
          results[std::size_t(t)].push_back(
              subdivide(data.get(), details[(k + std::size_t(t)) % details.size()]));
    });
  go.set_value();
  for (auto& th : threads) th.join();

  for (int t = 0; t < kThreads; ++t) {
    ASSERT_EQ(results[std::size_t(t)].size(), std::size_t(kRounds) * details.size());
    for (std::size_t i = 0; i < results[std::size_t(t)].size(); ++i) {
      const Emission& e = results[std::size_t(t)][i];
      const std::size_t k = (i % details.size() + std::size_t(t)) % details.size();
      EXPECT_TRUE(e.errors.empty()) << "thread " << t;
      EXPECT_TRUE(e.rib == expected[k]) << "thread " << t << " call " << i << " "
                                        << describe(details[k]);
    }
  }
}

// ---------------------------------------------------------------------------
// What the stub records

TEST_F(Dso, NoStubErrorsAndNoOpenBlocksForRandomSets) {
  for (std::uint32_t seed = 1; seed <= 24; ++seed) {
    const int samples = 1 + int(seed % 3);
    const FeatherSet set = random_set(seed, 1 + int(seed % 5), samples);
    ASSERT_EQ(validate(set), "");
    const Converted data(encode_payload(set));
    ASSERT_NE(data.get(), nullptr) << "seed " << seed;
    for (RtFloat detail : kDetails) {
      const Emission e = subdivide(data.get(), detail);
      SCOPED_TRACE("seed " + std::to_string(seed) + ", " + describe(detail));
      EXPECT_TRUE(e.errors.empty()) << e.errors.front();
      EXPECT_EQ(e.open_blocks, 0);
      EXPECT_EQ(e.curves.size(), 2u * std::size_t(samples));
      ASSERT_FALSE(e.curves.empty());
      EXPECT_EQ(e.curves.front().nvertices.size(), set.feathers.size()) << "one rachis each";
    }
  }
}

TEST_F(Dso, RiCallCountDoesNotDependOnTheBarbCount) {
  for (int samples : {1, 2, 3}) {
    for (int feathers : {1, 3}) {
      const FeatherSet few = straight_set(feathers, 5, samples);
      const FeatherSet many = straight_set(feathers, 300, samples);
      for (const Feather& f : few.feathers) ASSERT_EQ(full_barb_count(f, kLeft), 5);
      for (const Feather& f : many.feathers) ASSERT_EQ(full_barb_count(f, kRight), 300);
      const Emission a = dsotest::render(encode_payload(few), RI_INFINITY);
      const Emission b = dsotest::render(encode_payload(many), RI_INFINITY);
      SCOPED_TRACE(std::to_string(samples) + " samples, " + std::to_string(feathers) + " feathers");
      EXPECT_EQ(a.curve_count(), std::size_t(samples * feathers * (1 + 10)));
      EXPECT_EQ(b.curve_count(), std::size_t(samples * feathers * (1 + 600)));
      EXPECT_EQ(a.calls, b.calls);
      // AttributeBegin, Basis, AttributeEnd, and per batch (rachis, barbs)
      // one RiCurves per sample, in a motion block when there are several.
      const std::size_t per_batch = samples == 1 ? 1u : std::size_t(samples) + 2;
      EXPECT_EQ(a.calls, 3 + 2 * per_batch);
      // Nor on the detail.
      EXPECT_EQ(dsotest::render(encode_payload(many), 3.0f).calls, a.calls);
    }
  }
}

/// Checks that every CV of every captured curve, grown by the curve's
/// largest half-width, lies in bound. Returns how many do not.
std::size_t cvs_outside(const Emission& e, const Bounds& bound, std::string& first) {
  std::size_t outside = 0;
  for (const auto& c : e.curves) {
    const auto* P = c.find("P");
    const auto* width = c.find("width");
    if (!P || !width) {
      first = "a curves call without P or width";
      return 1;
    }
    std::size_t vertex = 0, varying = 0;  // first of curve i
    for (std::size_t i = 0; i < c.nvertices.size(); ++i) {
      const std::size_t nv = std::size_t(c.nvertices[i]), nvar = (nv - 4) / 3 + 2;
      float half = 0.0f;
      for (std::size_t k = 0; k < nvar; ++k) half = std::max(half, 0.5f * width->values[varying + k]);
      const std::size_t first_vertex = vertex;
      vertex += nv;
      varying += nvar;
      for (std::size_t j = 0; j < nv; ++j) {
        const float* p = &P->values[3 * (first_vertex + j)];
        const glm::vec3 lo(p[0] - half, p[1] - half, p[2] - half);
        const glm::vec3 hi(p[0] + half, p[1] + half, p[2] + half);
        if (bound.contains(lo) && bound.contains(hi)) continue;
        if (outside++ == 0)
          first = "curve " + std::to_string(i) + " CV " + std::to_string(j) + " (" +
                  std::to_string(p[0]) + " " + std::to_string(p[1]) + " " +
                  std::to_string(p[2]) + ") half-width " + std::to_string(half) +
                  (c.motion_sample >= 0 ? " at motion sample " + std::to_string(c.motion_sample)
                                        : "");
      }
    }
  }
  return outside;
}

TEST_F(Dso, EveryCurveLiesInTheSetBound) {
  for (std::uint32_t seed = 100; seed < 140; ++seed) {
    const int samples = 1 + int(seed % 4);
    const std::string payload = encode_payload(random_set(seed, 1 + int(seed % 4), samples));
    const DecodeResult decoded = decode_payload(payload);
    ASSERT_TRUE(decoded.ok) << decoded.error;
    const Bounds bound = set_bound(decoded.set);
    const Converted data(payload);
    ASSERT_NE(data.get(), nullptr);
    for (RtFloat detail : kDetails) {
      const Emission e = subdivide(data.get(), detail);
      std::string first;
      EXPECT_EQ(cvs_outside(e, bound, first), 0u)
          << "seed " << seed << ", " << describe(detail) << ": first outside: " << first;
    }
  }
}

TEST_F(Dso, BarbCountGrowsWithDetailAndKeptBarbsDoNotMove) {
  for (std::uint32_t seed = 200; seed < 212; ++seed) {
    const Converted data(encode_payload(random_set(seed, 2, 1)));
    ASSERT_NE(data.get(), nullptr);
    std::size_t previous = 0;
    std::set<std::vector<float>> lower;  // barb CVs at the previous detail
    for (RtFloat detail : {0.0f, 1.0f, 4.0f, 16.0f, 64.0f, 256.0f, 1024.0f, 4096.0f, 1e5f,
                           1e7f, RI_INFINITY}) {
      const Emission e = subdivide(data.get(), detail);
      ASSERT_EQ(e.curves.size(), 2u);
      const auto& P = e.curves[1].find("P")->values;
      const std::size_t n = e.curves[1].nvertices.size();
      EXPECT_GE(n, previous) << "seed " << seed << ", " << describe(detail);
      std::set<std::vector<float>> now;
      for (std::size_t i = 0; i < n; ++i) now.emplace(P.begin() + long(12 * i), P.begin() + long(12 * i + 12));
      for (const auto& barb : lower)
        EXPECT_TRUE(now.count(barb)) << "seed " << seed << ": a barb at a lower detail moved or "
                                        "vanished at " << describe(detail);
      previous = n;
      lower = std::move(now);
    }
  }
}

/// The straight feather scaled by `scale` about the origin, then moved by `offset`.
FeatherSet scaled_set(float scale, const glm::vec3& offset, int samples) {
  FeatherSet s = straight_set(2, 19, samples);
  for (Feather& f : s.feathers) {
    for (FeatherPose& p : f.poses) {
      for (auto& cv : p.rachis) cv = cv * scale + offset;
      build_vane(VaneShape{}, p);
    }
    f.barb_density /= scale;
    f.barb_width_root *= scale;
    f.barb_width_tip *= scale;
    f.rachis_width_root *= scale;
    f.rachis_width_tip *= scale;
  }
  return s;
}

/// Root width of every barb of an emission, keyed by its CVs.
std::map<std::vector<float>, float> barb_widths(const Emission& e) {
  std::map<std::vector<float>, float> out;
  const auto& P = e.curves.at(1).find("P")->values;
  const auto& w = e.curves.at(1).find("width")->values;
  for (std::size_t i = 0; i < e.curves[1].nvertices.size(); ++i)
    out[std::vector<float>(P.begin() + long(12 * i), P.begin() + long(12 * i + 12))] = w[2 * i];
  return out;
}

// No popping: as the detail grows by 1%, a barb appears with (nearly) zero
// width, disappears likewise, and no width jumps.
TEST_F(Dso, WidthsChangeContinuouslyWithDetail) {
  constexpr float kStep = 1.02f;
  for (std::uint32_t seed = 600; seed < 604; ++seed) {
    const Converted data(encode_payload(random_set(seed, 1, 1)));
    ASSERT_NE(data.get(), nullptr);
    std::map<std::vector<float>, float> before = barb_widths(subdivide(data.get(), 0.1f));
    for (float detail = 0.1f * kStep; detail < 1e6f; detail *= kStep) {
      const std::map<std::vector<float>, float> now = barb_widths(subdivide(data.get(), detail));
      float jump = 0.0f, widest = 0.0f;
      for (const auto& [cvs, w] : now) {
        const auto it = before.find(cvs);
        jump = std::max(jump, std::fabs(w - (it == before.end() ? 0.0f : it->second)));
        widest = std::max(widest, w);
      }
      for (const auto& [cvs, w] : before) {
        if (!now.count(cvs)) jump = std::max(jump, w);
        widest = std::max(widest, w);
      }
      ASSERT_LE(jump, 0.06f * widest) << "seed " << seed << ": a barb width jumps by " << jump
                                      << " (widest " << widest << ") between details "
                                      << detail / kStep << " and " << detail;
      before = now;
    }
  }
}

TEST_F(Dso, TinyHugeAndFarFeathersStayFiniteAndInTheirBound) {
  struct Scale {
    float scale;
    glm::vec3 offset;
  };
  for (const Scale& k : {Scale{1e-5f, glm::vec3(0)}, Scale{1e-3f, glm::vec3(0)},
                         Scale{1e3f, glm::vec3(0)}, Scale{1e9f, glm::vec3(0)},
                         Scale{1e13f, glm::vec3(0)}, Scale{1.0f, glm::vec3(1e6f, -2e6f, 3e5f)},
                         Scale{1e-3f, glm::vec3(-1e4f, 0, 1e4f)}}) {
    for (int samples : {1, 2}) {
      const FeatherSet set = scaled_set(k.scale, k.offset, samples);
      SCOPED_TRACE("scale " + std::to_string(k.scale) + " offset " + std::to_string(k.offset.x) +
                   ", " + std::to_string(samples) + " samples");
      ASSERT_EQ(validate(set), "");
      const std::string payload = encode_payload(set);
      const DecodeResult decoded = decode_payload(payload);
      ASSERT_TRUE(decoded.ok) << decoded.error;
      const Bounds bound = set_bound(decoded.set);
      const Converted data(payload);
      ASSERT_NE(data.get(), nullptr);
      for (RtFloat detail : kDetails) {
        const Emission e = subdivide(data.get(), detail);
        EXPECT_TRUE(e.errors.empty()) << describe(detail) << ": " << e.errors.front();
        ASSERT_EQ(e.curves.size(), 2u * std::size_t(samples));
        EXPECT_EQ(e.curves[std::size_t(samples)].nvertices.size() >= 16u, true) << describe(detail);
        std::string first;
        EXPECT_EQ(cvs_outside(e, bound, first), 0u) << describe(detail) << ": " << first;
      }
    }
  }
}

/// Valid but awkward feathers: degenerate tangents, normals and barbs.
std::vector<std::pair<std::string, Feather>> awkward_feathers() {
  std::vector<std::pair<std::string, Feather>> out;
  auto with_rachis = [](const Cubic3& rachis, const glm::vec3& normal) {
    Feather f = straight_feather(1, 20);
    f.poses[0].rachis = rachis;
    f.poses[0].skin_normal = normal;
    build_vane(VaneShape{}, f.poses[0]);
    return f;
  };
  const glm::vec3 o(0), z(0, 0, 1), y(0, 1, 0);
  out.emplace_back("coincident root CVs", with_rachis({o, o, o, 3.0f * z}, y));
  out.emplace_back("coincident tip CVs", with_rachis({o, 3.0f * z, 3.0f * z, 3.0f * z}, y));
  out.emplace_back("cusp", with_rachis({o, 2.0f * z, -1.0f * z, z}, y));
  out.emplace_back("loop", with_rachis({o, glm::vec3(3, 0, 3), glm::vec3(-3, 0, 3), glm::vec3(0.1f, 0, 0)}, y));
  out.emplace_back("skin normal along the rachis", with_rachis({o, z, 2.0f * z, 3.0f * z}, z));
  out.emplace_back("zero skin normal", with_rachis({o, z, 2.0f * z, 3.0f * z}, o));
  {
    Feather f = straight_feather(1, 20);
    for (auto& side : f.poses[0].barbs)
      for (auto& barb : side) barb = {barb[0], barb[0], barb[0], barb[0]};
    out.emplace_back("zero-length control barbs", f);
  }
  {
    Feather f = straight_feather(1, 20);
    auto& left = f.poses[0].barbs[kLeft];
    for (auto& cv : left[1]) cv = -cv;  // a control barb pointing back down the rachis
    out.emplace_back("reversed control barb", f);
  }
  {
    Feather f = straight_feather(1, 20);
    f.params[kLeft].t[0] = 0.0f;
    f.params[kLeft].t[1] = 1e-7f;
    out.emplace_back("control barbs a hair apart", f);
  }
  {
    Feather f = straight_feather(1, 20);
    f.barb_width_root = 0.5f;
    f.rachis_width_tip = 2.0f;
    out.emplace_back("wide barbs and rachis", f);
  }
  return out;
}

TEST_F(Dso, AwkwardButValidFeathersRenderFiniteInTheirBound) {
  for (const auto& [name, feather] : awkward_feathers()) {
    for (float lod : {1e-6f, 1.0f, 1e6f}) {
      FeatherSet set;
      set.lod = lod;
      set.feathers = {feather};
      SCOPED_TRACE(name + ", lod " + std::to_string(lod));
      ASSERT_EQ(validate(set), "");
      const std::string payload = encode_payload(set);
      const Bounds bound = set_bound(decode_payload(payload).set);
      const Converted data(payload);
      ASSERT_NE(data.get(), nullptr);
      for (RtFloat detail : kDetails) {
        const Emission e = subdivide(data.get(), detail);
        EXPECT_TRUE(e.errors.empty()) << describe(detail) << ": " << e.errors.front();
        std::string first;
        EXPECT_EQ(cvs_outside(e, bound, first), 0u) << describe(detail) << ": " << first;
      }
    }
  }
}

TEST_F(Dso, SixteenMotionSamplesWithRepeatedTimes) {
  FeatherSet set = straight_set(2, 12, Limits::kMaxMotionSamples);
  for (std::size_t i = 0; i < set.times.size(); ++i) set.times[i] = float(i / 2) * 0.125f;
  ASSERT_EQ(validate(set), "");
  const Emission e = dsotest::render(encode_payload(set), RI_INFINITY);
  EXPECT_TRUE(e.errors.empty()) << e.errors.front();
  EXPECT_EQ(e.open_blocks, 0);
  ASSERT_EQ(e.curves.size(), 2u * 16u);
  for (std::size_t k = 0; k < e.curves.size(); ++k) {
    EXPECT_EQ(e.curves[k].motion_sample, int(k % 16));
    EXPECT_EQ(e.curves[k].motion_times, set.times);
  }
}

TEST_F(Dso, ZeroDensityEmitsOnlyTheRachis) {
  for (int samples : {1, 3}) {
    FeatherSet set = straight_set(3, 10, samples);
    for (Feather& f : set.feathers) f.barb_density = 0.0f;
    ASSERT_EQ(validate(set), "");
    for (RtFloat detail : {RI_INFINITY, 10.0f}) {
      const Emission e = dsotest::render(encode_payload(set), detail);
      EXPECT_TRUE(e.errors.empty()) << e.errors.front();
      EXPECT_EQ(e.open_blocks, 0);
      ASSERT_EQ(e.curves.size(), std::size_t(samples)) << "no barb request when there are no barbs";
      EXPECT_EQ(e.curve_count(), 3u * std::size_t(samples));
    }
  }
}

// ---------------------------------------------------------------------------
// Bad payloads

struct BadPayload {
  const char* what;
  std::string payload;
  const char* names;  ///< a phrase the message must contain
};

/// Replaces the n-th white-space separated token of text.
std::string replace_token(const std::string& text, std::size_t n, const std::string& with) {
  std::size_t pos = 0;
  for (std::size_t k = 0;; ++k) {
    pos = text.find_first_not_of(' ', pos);
    const std::size_t end = std::min(text.find(' ', pos), text.size());
    if (k == n) return text.substr(0, pos) + with + text.substr(end);
    pos = end;
  }
}

std::vector<BadPayload> bad_payloads() {
  const std::string valid = straight_payload();
  // Tokens: FD1 1 1 0 1 1 F id density w w w w r g b 4 t t t t 4 t t t t P x...
  std::vector<BadPayload> bad;
  bad.push_back({"empty", "", "FD1"});
  bad.push_back({"other version", "FD3" + valid.substr(3), "'FD3'"});
  bad.push_back({"version 2 without its pattern list", "FD2" + valid.substr(3),
                 "pattern file count"});
  bad.push_back({"truncated", valid.substr(0, valid.size() / 2), "end of the payload"});
  bad.push_back({"truncated before the last pose", valid.substr(0, valid.find(" P ")), "pose marker"});
  bad.push_back({"NaN CV", replace_token(valid, 29, "nan"), "nan"});
  bad.push_back({"infinite width", replace_token(valid, 9, "inf"), "inf"});
  // density x 2.4 = 2^31 barbs a side
  bad.push_back({"2 to the 31 barbs", replace_token(valid, 8, "894784853.3"), "20000"});
  bad.push_back({"2147483648 feathers", replace_token(valid, 1, "2147483648"), "2147483648"});
  bad.push_back({"100000 feathers claimed", replace_token(valid, 1, "100000"), "100000 feathers"});
  bad.push_back({"one control barb", replace_token(valid, 16, "1"), "control barb count"});
  bad.push_back({"negative width", replace_token(valid, 9, "-0.02"), ">= 0"});
  bad.push_back({"parameters not increasing", replace_token(valid, 18, "0.2"), "increasing"});
  bad.push_back({"lod 0", replace_token(valid, 5, "0"), "lod"});
  bad.push_back({"missing marker", replace_token(valid, 6, "G"), "'F'"});
  bad.push_back({"trailing text", valid + " junk", "'junk'"});
  {
    std::mt19937 rng(1234);
    std::string garbage;
    for (int i = 0; i < 512; ++i) garbage.push_back(char(1 + rng() % 255));
    garbage[0] = char(0xff);
    bad.push_back({"garbage bytes", garbage, "FD1"});
    bad.push_back({"garbage after a header", "FD1 1 1 0 1 1 F 7 " + garbage, "feather 0"});
  }
  {
    std::string digits(std::size_t(1) << 20, '0');
    for (std::size_t i = 0; i < digits.size(); ++i) digits[i] = char('0' + i % 10);
    bad.push_back({"1 MB of digits", digits, "FD1"});
  }
  {
    // Each feather under the per-side limit, together over the payload's.
    FeatherSet s = straight_set(1, 19999);
    const Feather f = s.feathers[0];
    while (2LL * 19999 * (long long)s.feathers.size() <= Limits::kMaxBarbSamplesPerPayload)
      s.feathers.push_back(f);
    bad.push_back({"too many barbs in all", encode_payload(s), "barbs"});
  }
  return bad;
}

const std::vector<BadPayload>& all_bad_payloads() {
  static const std::vector<BadPayload> all = bad_payloads();
  return all;
}

/// "too many barbs in all" -> "too_many_barbs_in_all": a test name.
std::string identifier(const char* what) {
  std::string s;
  for (const char* c = what; *c; ++c) s.push_back(std::isalnum(static_cast<unsigned char>(*c)) ? *c : '_');
  return s;
}

class BadPayloadTest : public ::testing::TestWithParam<std::size_t> {
 protected:
  void SetUp() override { ASSERT_TRUE(dso().is_open()) << dso().error(); }
};

TEST_P(BadPayloadTest, RefusedWithOneMessageAndRendersNothing) {
  const BadPayload& b = all_bad_payloads()[GetParam()];
  ASSERT_FALSE(decode_payload(b.payload).ok) << "the case is not bad";
  StderrCapture err;
  ASSERT_TRUE(err.ok());
  RtPointer data = dso().convert(b.payload.c_str());
  const std::string text = err.finish();
  EXPECT_EQ(data, nullptr);
  const auto lines = dsotest::lines_of(text);
  ASSERT_EQ(lines.size(), 1u) << text.substr(0, 2000);
  EXPECT_EQ(text.back(), '\n');
  EXPECT_EQ(lines[0].rfind("feather_detail:", 0), 0u) << lines[0];
  EXPECT_NE(lines[0].find(b.names), std::string::npos)
      << "the message does not name the problem (" << b.names << "): " << lines[0];
  EXPECT_LT(lines[0].size(), 400u) << "the message repeats the payload";
  const Emission e = subdivide(data, RI_INFINITY);
  EXPECT_EQ(e.curve_count(), 0u);
  EXPECT_EQ(e.calls, 0u);
  dso().free(data);
}

// Through Subdivide2 and Bound too: one message each, nothing rendered, and
// Bound's two boxes empty at the origin.
TEST_P(BadPayloadTest, Procedural2RefusesWithOneMessageEachAndRendersNothing) {
  const BadPayload& b = all_bad_payloads()[GetParam()];
  StderrCapture err;
  ASSERT_TRUE(err.ok());
  const Emission e = dsotest::render2(b.payload, RI_INFINITY);
  const dsotest::BoundPair box = dsotest::bound_of(b.payload);
  const std::string text = err.finish();
  EXPECT_EQ(e.calls, 0u);
  const auto lines = dsotest::lines_of(text);
  ASSERT_EQ(lines.size(), 2u) << text.substr(0, 2000);
  for (const std::string& line : lines) {
    EXPECT_EQ(line.rfind("feather_detail: error: ", 0), 0u) << line;
    EXPECT_NE(line.find(b.names), std::string::npos) << line;
  }
  EXPECT_NE(lines[1].find("Bound"), std::string::npos) << lines[1];
  for (int i = 0; i < 6; ++i) {
    EXPECT_EQ(box.open[i], 0.0f);
    EXPECT_EQ(box.close[i], 0.0f);
  }
}

INSTANTIATE_TEST_SUITE_P(Cases, BadPayloadTest,
                         ::testing::Range(std::size_t(0), all_bad_payloads().size()),
                         [](const ::testing::TestParamInfo<std::size_t>& p) {
                           return identifier(all_bad_payloads()[p.param].what);
                         });

TEST_F(Dso, ValidPayloadsWriteNothingToStderr) {
  StderrCapture err;
  for (std::uint32_t seed = 300; seed < 305; ++seed) {
    const Converted data(encode_payload(random_set(seed, 2, 2)));
    EXPECT_NE(data.get(), nullptr);
    for (RtFloat detail : kDetails) subdivide(data.get(), detail);
  }
  EXPECT_EQ(err.finish(), "");
}

// ---------------------------------------------------------------------------
// Mutations of valid payloads

/// One random edit of a payload: a byte, a token, a span.
void mutate(std::mt19937& rng, std::string& s) {
  static const char* const kTokens[] = {
      "0",     "-0",   "1",    "-1",   "2",     "3",      "8",     "9",      "1e15",
      "1e16",  "-1e15", "3.4e38", "1e39", "nan", "inf",    "-inf",  "0x10",   "+1",
      "1e-45", "4294967295", "18446744073709551615", "18446744073709551616", "2147483648",
      "100000", "F",    "P",    "FD1",  "",      "0.5",    "1e-30", "20000",  "1.0000001"};
  auto random_byte = [&] { return char(1 + rng() % 255); };
  auto token_span = [&](std::size_t& begin, std::size_t& end) {
    // A random token: the one covering a random position.
    std::size_t p = s.empty() ? 0 : rng() % s.size();
    while (p > 0 && s[p - 1] != ' ') --p;
    begin = p;
    end = std::min(s.find(' ', p), s.size());
  };
  if (s.empty()) {
    s.push_back(random_byte());
    return;
  }
  std::size_t b = 0, e = 0;
  switch (rng() % 8) {
    case 0: s[rng() % s.size()] = random_byte(); break;
    case 1: s.insert(s.begin() + long(rng() % (s.size() + 1)), random_byte()); break;
    case 2: {
      const std::size_t at = rng() % s.size();
      s.erase(at, 1 + rng() % 16);
      break;
    }
    case 3: s.resize(rng() % s.size()); break;
    case 4:
    case 5:
      token_span(b, e);
      s.replace(b, e - b, kTokens[rng() % (sizeof kTokens / sizeof kTokens[0])]);
      break;
    case 6: {  // duplicate a token
      token_span(b, e);
      s.insert(e, " " + s.substr(b, e - b));
      break;
    }
    default: {  // swap two tokens
      std::size_t b2 = 0, e2 = 0;
      token_span(b, e);
      token_span(b2, e2);
      if (b2 < b) {
        std::swap(b, b2);
        std::swap(e, e2);
      }
      if (e <= b2) {
        const std::string first = s.substr(b, e - b), second = s.substr(b2, e2 - b2);
        s.replace(b2, e2 - b2, first);
        s.replace(b, e - b, second);
      }
      break;
    }
  }
}

TEST_F(Dso, MutatedPayloadsNeverCrashOrMisuseRi) {
  std::vector<std::string> bases;
  for (std::uint32_t seed = 500; seed < 508; ++seed) {
    FeatherSet set = random_set(seed, 1 + int(seed % 2), 1 + int(seed % 3));
    for (Feather& f : set.feathers) f.barb_density *= 0.3f;  // fewer barbs: more mutations
    ASSERT_EQ(validate(set), "");
    bases.push_back(encode_payload(set));
  }
  std::mt19937 rng(4242);
  constexpr int kMutations = 5000;
  int accepted = 0;
  int refused = 0;
  StderrCapture err;
  for (int i = 0; i < kMutations; ++i) {
    std::string payload = bases[std::size_t(i) % bases.size()];
    const int edits = 1 + int(rng() % 3);
    for (int k = 0; k < edits; ++k) mutate(rng, payload);
    const bool decodes = decode_payload(payload).ok;
    RtPointer data = dso().convert(payload.c_str());
    EXPECT_EQ(data != nullptr, decodes) << "mutation " << i;
    if (!data) {
      ++refused;
      dso().subdivide(data, RI_INFINITY);
      continue;
    }
    ++accepted;
    for (RtFloat detail : {RI_INFINITY, 20.0f}) {
      feathers::ri::Target target;  // checks counts, tokens, blocks and finiteness
      {
        feathers::ri::TargetScope scope(target);
        dso().subdivide(data, detail);
      }
      EXPECT_TRUE(target.errors().empty())
          << "mutation " << i << ", " << describe(detail) << ": " << target.errors().front()
          << "\npayload: " << payload.substr(0, 3000);
      EXPECT_EQ(target.open_blocks(), 0);
    }
    dso().free(data);
  }
  const std::string text = err.finish();
  const auto lines = dsotest::lines_of(text);
  EXPECT_EQ(lines.size(), std::size_t(refused)) << "one message per refused payload, none else";
  for (const std::string& line : lines) {
    EXPECT_EQ(line.rfind("feather_detail:", 0), 0u) << line;
    if (line.rfind("feather_detail:", 0) != 0) break;
  }
  std::printf("[ mutation ] %d accepted, %d refused\n", accepted, refused);
  // Both outcomes were exercised.
  EXPECT_GT(accepted, kMutations / 20);
  EXPECT_GT(refused, kMutations / 2);
}

// ---------------------------------------------------------------------------
// Pigmentation patterns: varying Cs on barbs split into four segments

/// The scratch folder's path, apart from any object with a destructor so
/// that the exit handler can still read it.
char g_scratch[64] = "";
void remove_scratch() {
  std::error_code ec;
  if (*g_scratch) std::filesystem::remove_all(g_scratch, ec);
}

/// A folder of this process's own under /tmp, removed at exit.
const std::string& scratch_dir() {
  static const std::string dir = [] {
    char name[] = "/tmp/feathers_test_dso_XXXXXX";
    const char* made = ::mkdtemp(name);
    if (!made) return std::string("/tmp");
    std::snprintf(g_scratch, sizeof g_scratch, "%s", made);
    std::atexit(remove_scratch);
    return std::string(made);
  }();
  return dir;
}

/// The small pattern, written once to a file of this process.
const std::string& small_pattern_path() {
  static const std::string path = [] {
    const std::string p = scratch_dir() + "/small.fpat";
    return test::write_small_pattern(p) ? p : std::string();
  }();
  return path;
}

/// A random set whose feathers use pattern 0 (the small pattern), except
/// every third one, which keeps its base colour.
FeatherSet patterned_set(std::uint32_t seed, int feathers, int samples,
                         const std::string& path = small_pattern_path()) {
  FeatherSet set = random_set(seed, feathers, samples);
  set.patterns = {path};
  for (std::size_t i = 0; i < set.feathers.size(); ++i)
    set.feathers[i].pattern = i % 3 == 2 ? -1 : 0;
  return set;
}

const feathers::ri::CapturedParam& param(const feathers::ri::CapturedCurves& c, const char* name) {
  static const feathers::ri::CapturedParam none;
  const auto* p = c.find(name);
  return p ? *p : none;
}

TEST_F(Dso, PatternFeathersCarryVaryingColourOnSplitBarbs) {
  ASSERT_FALSE(small_pattern_path().empty());
  const Pattern pattern = test::small_pattern();
  for (std::uint32_t seed = 700; seed < 706; ++seed) {
    const FeatherSet set = patterned_set(seed, 3, 1 + int(seed % 2));
    ASSERT_EQ(validate(set), "");
    const int samples = set.samples();
    for (RtFloat detail : {RI_INFINITY, 40.0f}) {
      StderrCapture err;
      const Emission e = dsotest::render(encode_payload(set), detail);
      EXPECT_EQ(err.finish(), "");
      ASSERT_TRUE(e.errors.empty()) << e.errors.front();
      ASSERT_EQ(e.curves.size(), std::size_t(2 * samples));
      // The rachis: one segment, uniform Cs.
      EXPECT_EQ(param(e.curves[0], "Cs").decl.cls, feathers::ri::StorageClass::kUniform);
      const feathers::ri::CapturedCurves& barbs = e.curves[std::size_t(samples)];
      const std::size_t n = barbs.nvertices.size();
      EXPECT_TRUE(std::all_of(barbs.nvertices.begin(), barbs.nvertices.end(),
                              [](int v) { return v == 13; }));
      const auto& Cs = param(barbs, "Cs");
      EXPECT_EQ(Cs.decl.cls, feathers::ri::StorageClass::kVarying);
      ASSERT_EQ(Cs.values.size(), 15 * n);
      ASSERT_EQ(param(barbs, "s").values.size(), 5 * n);
      ASSERT_EQ(param(barbs, "t").values.size(), 5 * n);
      ASSERT_EQ(param(barbs, "width").values.size(), 5 * n);
      EXPECT_EQ(param(barbs, "Nskin").values.size(), 3 * n);
      if (set.ribbons) {
        EXPECT_EQ(param(barbs, "N").values.size(), 15 * n);
      }
      // Barbs in payload order, left side then right per feather.
      Expansion ex;
      expand(set, control_bound(set), detail, ex, ExpandOptions{4, true});
      ASSERT_EQ(ex.barbs.curves, int(n));
      for (std::size_t fi = 0; fi < set.feathers.size(); ++fi) {
        const Feather& f = set.feathers[fi];
        const BarbRange& r = ex.ranges[fi];
        for (int m = 0; m < r.left + r.right; ++m) {
          const std::size_t b = r.first + std::size_t(m);
          const int side = m < r.left ? kLeft : kRight;
          const ControlParams& p = f.params[std::size_t(side)];
          const float t = param(barbs, "t").values[5 * b];
          const float pt = pattern.shape.t_first + (t - p.t[0]) *
                                                     ((pattern.shape.t_last - pattern.shape.t_first) /
                                                      (p.t[std::size_t(p.count - 1)] - p.t[0]));
          for (int k = 0; k < 5; ++k) {
            EXPECT_EQ(param(barbs, "s").values[5 * b + std::size_t(k)], 0.25f * float(k));
            EXPECT_EQ(param(barbs, "t").values[5 * b + std::size_t(k)], t);
            const glm::vec3 want = f.pattern == 0 ? pattern.color_fast(side, pt, 0.25f * float(k))
                                                  : f.color;
            const float* c = &Cs.values[15 * b + 3 * std::size_t(k)];
            ASSERT_EQ(glm::vec3(c[0], c[1], c[2]), want)
                << "seed " << seed << ", feather " << fi << ", barb " << m << ", end " << k;
          }
        }
      }
    }
  }
}

TEST_F(Dso, SplitBarbsAreTheSameCurves) {
  for (std::uint32_t seed = 710; seed < 716; ++seed) {
    const FeatherSet with = patterned_set(seed, 2, 1 + int(seed % 3));
    FeatherSet without = with;
    without.patterns.clear();
    for (Feather& f : without.feathers) f.pattern = -1;
    for (RtFloat detail : {RI_INFINITY, 25.0f}) {
      const Emission a = dsotest::render(encode_payload(with), detail);
      const Emission b = dsotest::render(encode_payload(without), detail);
      ASSERT_EQ(a.curves.size(), b.curves.size());
      for (std::size_t k = std::size_t(with.samples()); k < a.curves.size(); ++k) {
        const auto& split = a.curves[k];
        const auto& whole = b.curves[k];
        ASSERT_EQ(split.nvertices.size(), whole.nvertices.size());
        const auto& P4 = param(split, "P").values;
        const auto& P1 = param(whole, "P").values;
        for (std::size_t c = 0; c < whole.nvertices.size(); ++c) {
          Cubic3 cubic;
          for (int j = 0; j < 4; ++j)
            cubic[std::size_t(j)] = glm::vec3(P1[12 * c + 3 * std::size_t(j)],
                                              P1[12 * c + 3 * std::size_t(j) + 1],
                                              P1[12 * c + 3 * std::size_t(j) + 2]);
          float scale = 1e-6f;  // the curve's size and its distance from the origin
          for (const glm::vec3& v : cubic)
            scale = std::max({scale, glm::length(v - cubic[0]), glm::length(v)});
          for (int seg = 0; seg < 4; ++seg) {
            Cubic3 piece;
            for (int j = 0; j < 4; ++j) {
              const std::size_t v = 13 * c + std::size_t(3 * seg + j);
              piece[std::size_t(j)] = glm::vec3(P4[3 * v], P4[3 * v + 1], P4[3 * v + 2]);
            }
            for (float u : {0.0f, 0.3f, 0.5f, 1.0f}) {
              const glm::vec3 d = bezier_eval(piece, u) - bezier_eval(cubic, (float(seg) + u) / 4.0f);
              ASSERT_LT(glm::length(d), 4e-6f * scale) << "seed " << seed << ", curve " << c;
            }
          }
          // The ends are the barb's own root and tip CVs, exactly.
          for (int j = 0; j < 3; ++j) {
            EXPECT_EQ(P4[39 * c + std::size_t(j)], P1[12 * c + std::size_t(j)]);
            EXPECT_EQ(P4[39 * c + 36 + std::size_t(j)], P1[12 * c + 9 + std::size_t(j)]);
          }
          // Varying values: the ends as before, linear between.
          const auto& w4 = param(split, "width").values;
          const auto& w1 = param(whole, "width").values;
          EXPECT_EQ(w4[5 * c], w1[2 * c]);
          EXPECT_EQ(w4[5 * c + 4], w1[2 * c + 1]);
          EXPECT_NEAR(w4[5 * c + 2], 0.5f * (w1[2 * c] + w1[2 * c + 1]), 1e-6f * w1[2 * c] + 1e-30f);
          EXPECT_EQ(param(split, "Nskin").values, param(whole, "Nskin").values);
        }
      }
    }
  }
}

TEST_F(Dso, SplitBarbsLieInTheSetBound) {
  for (std::uint32_t seed = 720; seed < 740; ++seed) {
    const int samples = 1 + int(seed % 4);
    const FeatherSet set = patterned_set(seed, 1 + int(seed % 3), samples);
    const std::string payload = encode_payload(set);
    const Bounds bound = set_bound(decode_payload(payload).set);
    const Converted data(payload);
    ASSERT_NE(data.get(), nullptr);
    for (RtFloat detail : kDetails) {
      const Emission e = subdivide(data.get(), detail);
      std::string first;
      EXPECT_EQ(cvs_outside(e, bound, first), 0u)
          << "seed " << seed << ", " << describe(detail) << ": first outside: " << first;
    }
  }
}

/// Renders a set whose pattern file is `path` and checks that the feathers
/// keep their base colour, one segment a barb, uniform Cs.
void expect_base_colour(const FeatherSet& set) {
  const Emission e = dsotest::render(encode_payload(set), RI_INFINITY);
  ASSERT_TRUE(e.errors.empty()) << e.errors.front();
  const auto& barbs = e.curves[std::size_t(set.samples())];
  EXPECT_TRUE(std::all_of(barbs.nvertices.begin(), barbs.nvertices.end(),
                          [](int v) { return v == 4; }));
  EXPECT_EQ(param(barbs, "Cs").decl.cls, feathers::ri::StorageClass::kUniform);
  EXPECT_EQ(param(barbs, "Cs").values.size(), 3 * barbs.nvertices.size());
}

TEST_F(Dso, MissingOrCorruptPatternIsReportedOnceAndRendersTheBaseColour) {
  const std::string missing = scratch_dir() + "/no such pattern.fpat";
  const std::string corrupt = scratch_dir() + "/corrupt.fpat";
  {
    std::FILE* f = std::fopen(corrupt.c_str(), "wb");
    ASSERT_NE(f, nullptr);
    std::fputs("FPATTERN but not really", f);
    std::fclose(f);
  }
  for (const std::string& path : {missing, corrupt}) {
    SCOPED_TRACE(path);
    StderrCapture err;
    for (int k = 0; k < 3; ++k) expect_base_colour(patterned_set(730 + std::uint32_t(k), 2, 1, path));
    const auto lines = dsotest::lines_of(err.finish());
    ASSERT_EQ(lines.size(), 1u) << "one message per file and process";
    EXPECT_EQ(lines[0].rfind("feather_detail: warning: pattern file", 0), 0u) << lines[0];
    EXPECT_NE(lines[0].find(path), std::string::npos) << lines[0];
    EXPECT_NE(lines[0].find("base colour"), std::string::npos) << lines[0];
  }
}

TEST_F(Dso, PatternFilesAreLoadedOncePerProcess) {
  // Converted from many threads at once, the file is read once: the
  // cache's one report for a bad file shows it (a good file reports nothing).
  const std::string missing = scratch_dir() + "/missing_concurrent.fpat";
  const std::string payload = encode_payload(patterned_set(750, 2, 1, missing));
  StderrCapture err;
  std::vector<std::thread> threads;
  for (int i = 0; i < 8; ++i)
    threads.emplace_back([&] {
      for (int k = 0; k < 20; ++k) {
        const Converted data(payload);
        if (data.get()) {
          feathers::ri::Target target;
          feathers::ri::TargetScope scope(target);
          dso().subdivide(data.get(), 100.0f);
        }
      }
    });
  for (auto& t : threads) t.join();
  EXPECT_EQ(dsotest::lines_of(err.finish()).size(), 1u);
}

TEST_F(Dso, MutatedPatternPayloadsNeverCrashOrMisuseRi) {
  ASSERT_FALSE(small_pattern_path().empty());
  std::vector<std::string> bases;
  for (std::uint32_t seed = 760; seed < 766; ++seed) {
    FeatherSet set = patterned_set(seed, 1 + int(seed % 3), 1 + int(seed % 2));
    if (seed % 2) set.patterns.push_back(scratch_dir() + "/absent.fpat");
    for (std::size_t i = 0; i < set.feathers.size(); ++i) {
      set.feathers[i].barb_density *= 0.3f;
      set.feathers[i].pattern = std::int32_t(i % (set.patterns.size() + 1)) - 1;
    }
    ASSERT_EQ(validate(set), "");
    bases.push_back(encode_payload(set));
  }
  std::mt19937 rng(4343);
  constexpr int kMutations = 3000;
  int accepted = 0, refused = 0;
  StderrCapture err;
  for (int i = 0; i < kMutations; ++i) {
    std::string payload = bases[std::size_t(i) % bases.size()];
    const int edits = 1 + int(rng() % 3);
    for (int k = 0; k < edits; ++k) mutate(rng, payload);
    const bool decodes = decode_payload(payload).ok;
    RtPointer data = dso().convert(payload.c_str());
    EXPECT_EQ(data != nullptr, decodes) << "mutation " << i;
    if (!data) {
      ++refused;
      continue;
    }
    ++accepted;
    for (RtFloat detail : {RI_INFINITY, 20.0f}) {
      feathers::ri::Target target;
      {
        feathers::ri::TargetScope scope(target);
        dso().subdivide(data, detail);
      }
      EXPECT_TRUE(target.errors().empty())
          << "mutation " << i << ", " << describe(detail) << ": " << target.errors().front()
          << "\npayload: " << payload.substr(0, 3000);
      EXPECT_EQ(target.open_blocks(), 0);
    }
    dso().free(data);
  }
  int errors = 0;
  for (const std::string& line : dsotest::lines_of(err.finish())) {
    EXPECT_EQ(line.rfind("feather_detail: ", 0), 0u) << line;
    errors += line.rfind("feather_detail: error:", 0) == 0;
  }
  EXPECT_EQ(errors, refused) << "one error per refused payload; other lines are pattern warnings";
  std::printf("[ mutation ] %d accepted, %d refused\n", accepted, refused);
  EXPECT_GT(accepted, kMutations / 20);
  EXPECT_GT(refused, kMutations / 3);
}

// ---------------------------------------------------------------------------
// Procedural2: Subdivide2 and Bound

TEST_F(Dso, Subdivide2EmitsWhatSubdivideEmitsByteForByte) {
  for (std::uint32_t seed = 500; seed < 524; ++seed) {
    const int samples = 1 + int(seed % 4);
    const std::string payload = encode_payload(random_set(seed, 1 + int(seed % 5), samples));
    const Converted data(payload);
    ASSERT_NE(data.get(), nullptr);
    for (RtFloat detail : kDetails) {
      const Emission classic = subdivide(data.get(), detail);
      const Emission e = dsotest::render2(payload, detail);
      SCOPED_TRACE("seed " + std::to_string(seed) + ", " + describe(detail));
      EXPECT_TRUE(e.errors.empty()) << e.errors.front();
      EXPECT_EQ(e.calls, classic.calls);
      EXPECT_TRUE(e.rib == classic.rib) << "Subdivide2 differs from Subdivide";
    }
  }
}

TEST_F(Dso, Subdivide2FindsThePayloadByItsToken) {
  const std::string payload = straight_payload();
  const std::string expected = dsotest::render(payload, 100.0f).rib;
  for (const char* token : {"string payload", "payload", "constant string payload",
                            "  string   payload "}) {
    StderrCapture err;
    const Emission e = dsotest::subdivide2(dsotest::procedural2_params(payload, token), 100.0f);
    EXPECT_EQ(err.finish(), "") << token;
    EXPECT_TRUE(e.rib == expected) << token;
  }
  // The payload alone in the list.
  {
    feathers::ri::Procedural2Params p;
    p.add_strings("payload", {payload});
    EXPECT_TRUE(dsotest::subdivide2(p, 100.0f).rib == expected);
  }
}

TEST_F(Dso, Subdivide2AndBoundWithoutAGoodPayloadParameterRenderNothing) {
  struct Case {
    const char* what;
    feathers::ri::Procedural2Params params;
    const char* names;
  };
  std::vector<Case> cases;
  {
    feathers::ri::Procedural2Params p;
    p.add_strings("string dsoname", {"feather_detail"});
    p.add_floats("float[6] bound", {0, 1, 0, 1, 0, 1});
    cases.push_back({"no payload", p, "no \"string payload\""});
  }
  cases.push_back({"an empty list", {}, "no \"string payload\""});
  {
    feathers::ri::Procedural2Params p;
    p.add_floats("float payload", {1.0f});
    cases.push_back({"a float payload", p, "not a string"});
  }
  {
    feathers::ri::Procedural2Params p;
    p.add_strings("payload", {});  // an array holding only the NULL end
    cases.push_back({"a NULL string", p, "no value"});
  }
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    StderrCapture err;
    const Emission e = dsotest::subdivide2(c.params, RI_INFINITY);
    RtBound result[2];
    for (auto& box : result)
      for (float& v : box) v = 7.0f;
    dso().bound(c.params.size(), c.params.tokens(), c.params.values(), result);
    const std::string text = err.finish();
    EXPECT_EQ(e.calls, 0u);
    const auto lines = dsotest::lines_of(text);
    ASSERT_EQ(lines.size(), 2u) << text;
    EXPECT_EQ(lines[0].rfind("feather_detail: error: Subdivide2: ", 0), 0u) << lines[0];
    EXPECT_EQ(lines[1].rfind("feather_detail: error: Bound: ", 0), 0u) << lines[1];
    for (const std::string& line : lines) EXPECT_NE(line.find(c.names), std::string::npos) << line;
    for (const auto& box : result)
      for (float v : box) EXPECT_EQ(v, 0.0f);
  }
  // NULL arrays.
  StderrCapture err;
  dso().subdivide2(RI_INFINITY, 3, nullptr, nullptr);
  dso().bound(3, nullptr, nullptr, nullptr);
  EXPECT_EQ(dsotest::lines_of(err.finish()).size(), 2u);
}

TEST_F(Dso, BoundIsTheSetBoundForBothBoxes) {
  for (std::uint32_t seed = 600; seed < 612; ++seed) {
    const FeatherSet set = random_set(seed, 1 + int(seed % 3), 1 + int(seed % 4));
    const Bounds b = set_bound(set);
    const dsotest::BoundPair box = dsotest::bound_of(encode_payload(set));
    const float expected[6] = {b.lo.x, b.hi.x, b.lo.y, b.hi.y, b.lo.z, b.hi.z};
    for (int i = 0; i < 6; ++i) {
      EXPECT_EQ(box.open[i], expected[i]) << "seed " << seed << " value " << i;
      EXPECT_EQ(box.close[i], expected[i]) << "seed " << seed << " value " << i;
    }
  }
}

/// A box of Bound as Bounds.
Bounds bounds_of(const RtBound b) {
  Bounds out;
  out.lo = glm::vec3(b[0], b[2], b[4]);
  out.hi = glm::vec3(b[1], b[3], b[5]);
  return out;
}

// Each box holds every CV Subdivide2 emits at every motion sample, grown by
// its half-width: the shutter-open and -close geometry, and any between.
TEST_F(Dso, BoundContainsEveryCvSubdivide2Emits) {
  for (std::uint32_t seed = 700; seed < 740; ++seed) {
    const int samples = 1 + int(seed % 4);
    const std::string payload = encode_payload(random_set(seed, 1 + int(seed % 4), samples));
    const dsotest::BoundPair box = dsotest::bound_of(payload);
    for (RtFloat detail : kDetails) {
      const Emission e = dsotest::render2(payload, detail);
      ASSERT_FALSE(e.curves.empty());
      for (const RtBound* b : {&box.open, &box.close}) {
        std::string first;
        EXPECT_EQ(cvs_outside(e, bounds_of(*b), first), 0u)
            << "seed " << seed << ", " << describe(detail) << ": first outside: " << first;
      }
    }
  }
}

TEST_F(Dso, ConcurrentSubdivide2MatchesSingleThreaded) {
  const std::string payload = encode_payload(random_set(13, 6, 2));
  const std::string expected = dsotest::render2(payload, 300.0f).rib;
  std::vector<std::string> got(4);
  std::vector<std::thread> threads;
  for (std::size_t t = 0; t < got.size(); ++t)
    threads.emplace_back([&, t] {
      for (int r = 0; r < 3; ++r) got[t] = dsotest::render2(payload, 300.0f).rib;
    });
  for (auto& th : threads) th.join();
  for (const std::string& rib : got) EXPECT_TRUE(rib == expected);
}

}  // namespace
