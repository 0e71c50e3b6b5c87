// Golden-RIB tests of feather_detail.so: small feathers built in code from
// explicit CVs, encoded as payloads, handed to the DSO through dlopen as a
// renderer would, and the RIB it emits (captured by the stub Ri layer) diffed
// against tests/golden/<name>.rib. The payload of each case is kept beside
// it as tests/golden/<name>.payload, so that a change of the codec shows too.
// Subdivide2 (Procedural2) must render the same <name>.rib byte for byte, and
// Bound's two boxes are kept as tests/golden/<name>.bound.
//
// Set FEATHERS_UPDATE_GOLDEN=1 to (re)write the golden files; without it
// they are only read.
#include "dso_support.h"
#include "golden_support.h"
#include "pattern_fixture.h"

#include "feathers/core/bezier.h"
#include "feathers/core/expand.h"
#include "feathers/core/feather.h"
#include "feathers/core/frame.h"
#include "feathers/core/payload.h"
#include "feathers/core/rib_writer.h"
#include "feathers/core/vane.h"
#include "feathers/pattern/pattern.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace {

using namespace feathers;
using dsotest::dso;
using golden::check_golden;
using golden::read_file;
using golden::unified_diff;
using golden::update_requested;

// ---------------------------------------------------------------------------
// Golden files

std::string golden_path(const std::string& name, const char* ext) {
  return std::string(FEATHERS_GOLDEN_DIR) + "/" + name + ext;
}

/// Splits RIB into rows for display: one per request, and the values of each
/// array `per_row` to a row, so that a diff points at the curve that changed.
std::vector<std::string> rib_rows(const std::string& text, std::size_t per_row = 12) {
  std::vector<std::string> rows;
  for (const std::string& line : dsotest::lines_of(text)) {
    const std::size_t indent = line.find_first_not_of(' ');
    const std::string pad(indent == std::string::npos ? 0 : indent + 4, ' ');
    std::string row;
    bool fresh = false;  // a continuation row with nothing on it yet
    auto flush = [&] {
      while (!row.empty() && row.back() == ' ') row.pop_back();
      if (!row.empty()) rows.push_back(row);
      row = pad;
      fresh = true;
    };
    row.clear();
    for (std::size_t i = 0; i < line.size();) {
      const char c = line[i];
      if (c == '"') {  // a string literal, escapes included
        std::size_t j = i + 1;
        while (j < line.size() && line[j] != '"') j += line[j] == '\\' ? 2 : 1;
        row += line.substr(i, j + 1 - i);
        fresh = false;
        i = j + 1;
      } else if (c == '[') {
        flush();
        const std::size_t close = std::min(line.find(']', i), line.size());
        std::istringstream values(line.substr(i + 1, close - i - 1));
        std::string v;
        std::size_t n = 0;
        row += "[";
        while (values >> v) {
          if (n && n % per_row == 0) flush();
          row += (n % per_row ? " " : "") + v;
          ++n;
        }
        row += "]";
        flush();
        i = close + 1;
      } else {
        if (c != ' ' || !fresh) row += c;
        fresh = fresh && c == ' ';
        ++i;
      }
    }
    flush();
  }
  return rows;
}

/// Splits a payload into rows for display: a row at each "F" and "P" marker,
/// at most 12 numbers to a row.
std::vector<std::string> payload_rows(const std::string& text) {
  std::vector<std::string> rows;
  std::istringstream in(text);
  std::string tok, row;
  std::size_t n = 0;
  while (in >> tok) {
    if (tok == "F" || tok == "P" || n == 12) {
      if (!row.empty()) rows.push_back(row);
      row.clear();
      n = 0;
    }
    row += (row.empty() ? "" : " ") + tok;
    if (tok != "F" && tok != "P") ++n;
  }
  if (!row.empty()) rows.push_back(row);
  return rows;
}

// ---------------------------------------------------------------------------
// The cases: feathers from explicit CVs

constexpr float kDegrees = 3.14159265358979323846f / 180.0f;

/// A vane with the default shape (control barbs at 0.2, 0.3, 0.8, 1.0).
VaneShape default_shape() { return VaneShape{}; }

/// The pose of a rachis with the skin normal, its control barbs built from shape.
FeatherPose pose_of(const Cubic3& rachis, const glm::vec3& skin_normal, const VaneShape& shape) {
  FeatherPose pose;
  pose.rachis = rachis;
  pose.skin_normal = skin_normal;
  build_vane(shape, pose);
  return pose;
}

/// A feather with the same widths throughout the cases, one pose per entry.
Feather feather_of(std::uint64_t id, float density, const glm::vec3& color, const VaneShape& shape,
                   std::vector<FeatherPose> poses) {
  Feather f;
  f.id = id;
  f.barb_density = density;
  f.barb_width_root = 0.02f;
  f.barb_width_tip = 0.005f;
  f.rachis_width_root = 0.06f;
  f.rachis_width_tip = 0.02f;
  f.color = color;
  f.params[kLeft] = vane_params(shape);
  f.params[kRight] = vane_params(shape);
  f.poses = std::move(poses);
  return f;
}

FeatherSet set_of(std::vector<Feather> feathers, std::vector<float> times = {0.0f},
                  bool ribbons = true) {
  FeatherSet s;
  s.times = std::move(times);
  s.ribbons = ribbons;
  s.lod = 1.0f;
  s.feathers = std::move(feathers);
  return s;
}

const glm::vec3 kUp{0.0f, 1.0f, 0.0f};
const glm::vec3 kBrown{0.8f, 0.6f, 0.4f};

/// A rachis 3 units long along +z from the origin: the vane (0.2 .. 1.0) is
/// 2.4 long, so density 8 gives 19 barbs a side.
const Cubic3 kStraight = {glm::vec3(0, 0, 0), glm::vec3(0, 0, 1), glm::vec3(0, 0, 2),
                          glm::vec3(0, 0, 3)};

Feather straight_feather() {
  return feather_of(1, 8.0f, kBrown, default_shape(),
                    {pose_of(kStraight, kUp, default_shape())});
}

/// Rotates v about the unit axis k by angle a (Rodrigues).
glm::vec3 rotate(const glm::vec3& v, const glm::vec3& k, float a) {
  return v * std::cos(a) + glm::cross(k, v) * std::sin(a) + k * glm::dot(k, v) * (1.0f - std::cos(a));
}

struct Case {
  const char* name;
  FeatherSet set;
  RtFloat detail;
};

std::vector<Case> make_cases() {
  std::vector<Case> cases;

  cases.push_back({"straight", set_of({straight_feather()}), RI_INFINITY});

  {
    // Curls from +z at the root to +y at the tip: up (the skin normal) turns
    // with the rachis, from +y to -z.
    const Cubic3 rachis = {glm::vec3(0, 0, 0), glm::vec3(0, 0, 2), glm::vec3(0, 1.5f, 3),
                           glm::vec3(0, 3, 3)};
    cases.push_back({"bent",
                     set_of({feather_of(2, 5.0f, kBrown, default_shape(),
                                        {pose_of(rachis, kUp, default_shape())})}),
                     RI_INFINITY});
  }

  {
    // Each control barb turned about the rachis tangent by 90 degrees times
    // its rachis parameter: the vane twists from nearly flat to upright.
    FeatherPose pose = pose_of(kStraight, kUp, default_shape());
    const VaneShape shape = default_shape();
    for (int s = 0; s < 2; ++s)
      for (int k = 0; k < shape.count; ++k) {
        const float t = shape.t[std::size_t(k)];
        const glm::vec3 axis = bezier_unit_tangent(kStraight, t);
        Cubic3& barb = pose.barbs[std::size_t(s)][std::size_t(k)];
        for (std::size_t j = 1; j < 4; ++j)
          barb[j] = barb[0] + rotate(barb[j] - barb[0], axis, 90.0f * kDegrees * t);
      }
    cases.push_back({"twisted", set_of({feather_of(3, 8.0f, kBrown, shape, {pose})}), RI_INFINITY});
  }

  // A few pixels: the rachis and the fewest barbs (Lod::kMinBarbs a side).
  cases.push_back({"low_detail", set_of({straight_feather()}), 4.0f});

  // Between: whole barbs of a coarser level, the others fading in.
  cases.push_back({"mid_detail", set_of({straight_feather()}), 30.0f});

  {
    // Far below RI_INFINITY but large: everything, as at RI_INFINITY. An
    // asymmetric flight feather, five control barbs a side, the left vane
    // narrower, on a gently curved rachis.
    VaneShape shape;
    shape.count = 5;
    shape.t = {0.1f, 0.25f, 0.5f, 0.75f, 1.0f};
    shape.length = {0.1f, 0.2f, 0.22f, 0.15f, 0.04f};
    shape.angle = {75.0f, 60.0f, 50.0f, 40.0f, 20.0f};
    shape.curl = {20.0f, 18.0f, 15.0f, 10.0f, 5.0f};
    shape.lift = {3.0f, 3.0f, 2.0f, 1.0f, 0.0f};
    shape.side_scale = {0.55f, 1.0f};
    const Cubic3 rachis = {glm::vec3(0, 0, 0), glm::vec3(0.1f, 0, 1.2f), glm::vec3(0.3f, 0, 2.4f),
                           glm::vec3(0.6f, 0, 3.5f)};
    cases.push_back({"high_detail",
                     set_of({feather_of(4, 6.0f, glm::vec3(0.3f, 0.3f, 0.35f), shape,
                                        {pose_of(rachis, kUp, shape)})}),
                     1.0e6f});
  }

  {
    // Shutter 0 .. 0.5: the feather moves along +x and its tip swings up.
    const Cubic3 later = {glm::vec3(0.2f, 0, 0), glm::vec3(0.3f, 0, 1), glm::vec3(0.5f, 0.1f, 2),
                          glm::vec3(0.8f, 0.3f, 2.9f)};
    cases.push_back(
        {"motion",
         set_of({feather_of(5, 8.0f, kBrown, default_shape(),
                            {pose_of(kStraight, kUp, default_shape()),
                             pose_of(later, kUp, default_shape())})},
                {0.0f, 0.5f}),
         RI_INFINITY});
  }

  {
    // Three feathers side by side in one payload.
    const Cubic3 left = {glm::vec3(-2, 0, 0), glm::vec3(-2, 0, 1), glm::vec3(-2, 0, 2),
                         glm::vec3(-2, 0, 3)};
    const Cubic3 middle = {glm::vec3(0, 0, 0), glm::vec3(0, 0, 1.5f), glm::vec3(0.5f, 0.5f, 2.5f),
                           glm::vec3(1, 1, 3)};
    const Cubic3 right = {glm::vec3(2, 0, 0), glm::vec3(2, 0, 0.5f), glm::vec3(2, 0, 1),
                          glm::vec3(2, 0, 1.5f)};
    VaneShape small;
    small.count = 3;
    small.t = {0.3f, 0.6f, 1.0f};
    small.length = {0.3f, 0.25f, 0.05f};
    small.angle = {60.0f, 45.0f, 20.0f};
    small.curl = {20.0f, 15.0f, 5.0f};
    small.lift = {2.0f, 1.0f, 0.0f};
    cases.push_back(
        {"several",
         set_of({feather_of(101, 6.0f, glm::vec3(0.9f, 0.85f, 0.8f), default_shape(),
                            {pose_of(left, kUp, default_shape())}),
                 feather_of(102, 6.0f, glm::vec3(0.5f, 0.25f, 0.1f), default_shape(),
                            {pose_of(middle, kUp, default_shape())}),
                 feather_of(103, 10.0f, glm::vec3(0.1f, 0.1f, 0.1f), small,
                            {pose_of(right, kUp, small)})}),
         RI_INFINITY});
  }

  // Barbs that face the camera: no N.
  cases.push_back({"camera_facing", set_of({straight_feather()}, {0.0f}, false), RI_INFINITY});

  return cases;
}

const std::vector<Case>& cases() {
  static const std::vector<Case> all = make_cases();
  return all;
}

const Case& find_case(const std::string& name) {
  for (const Case& c : cases())
    if (name == c.name) return c;
  std::abort();
}

std::vector<std::string> case_names() {
  std::vector<std::string> names;
  for (const Case& c : cases()) names.push_back(c.name);
  return names;
}

class DsoGolden : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    ASSERT_TRUE(dso().is_open()) << dso().error();
    ASSERT_EQ(validate(find_case(GetParam()).set), "");
  }
  const Case& the_case() const { return find_case(GetParam()); }
};

TEST_P(DsoGolden, PayloadMatchesGolden) {
  const std::string payload = encode_payload(the_case().set);
  check_golden(golden_path(the_case().name, ".payload"), payload + "\n", payload_rows);
}

TEST_P(DsoGolden, RibMatchesGolden) {
  const dsotest::Emission e = dsotest::render(encode_payload(the_case().set), the_case().detail);
  EXPECT_TRUE(e.errors.empty()) << e.errors.front();
  check_golden(golden_path(the_case().name, ".rib"), e.rib,
               [](const std::string& t) { return rib_rows(t); });
}

// The Procedural2 entry point: Subdivide2, handed the payload as ribgen
// --procedural2 writes it, renders the same golden byte for byte.
TEST_P(DsoGolden, Subdivide2RendersTheSameGolden) {
  const dsotest::Emission e = dsotest::render2(encode_payload(the_case().set), the_case().detail);
  EXPECT_TRUE(e.errors.empty()) << e.errors.front();
  if (update_requested()) GTEST_SKIP() << "golden files are being rewritten by RibMatchesGolden";
  std::string rib;
  ASSERT_TRUE(read_file(golden_path(the_case().name, ".rib"), rib));
  EXPECT_TRUE(e.rib == rib) << unified_diff(rib_rows(rib), rib_rows(e.rib),
                                            golden_path(the_case().name, ".rib"), "Subdivide2");
}

/// The two boxes of Bound as RIB: a Bound request each, open then close.
std::string bound_text(const dsotest::BoundPair& b) {
  std::string text;
  {
    RibWriter rib(text);
    rib.request("Bound").floats(b.open, 6);
    rib.request("Bound").floats(b.close, 6);
  }
  return text;
}

TEST_P(DsoGolden, BoundMatchesGolden) {
  check_golden(golden_path(the_case().name, ".bound"),
               bound_text(dsotest::bound_of(encode_payload(the_case().set))), golden::text_rows);
}

// The stored payload, as a RIB written before any change would carry it,
// still decodes and still renders the golden RIB.
TEST_P(DsoGolden, StoredPayloadRendersGolden) {
  if (update_requested()) GTEST_SKIP() << "golden files are being rewritten";
  std::string stored, rib;
  ASSERT_TRUE(read_file(golden_path(the_case().name, ".payload"), stored));
  ASSERT_TRUE(read_file(golden_path(the_case().name, ".rib"), rib));
  const DecodeResult r = decode_payload(stored);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(encode_payload(r.set) + "\n", stored) << "the codec does not round-trip the payload";
  const dsotest::Emission e = dsotest::render(stored, the_case().detail);
  EXPECT_TRUE(e.rib == rib) << unified_diff(rib_rows(rib), rib_rows(e.rib),
                                            golden_path(the_case().name, ".rib"), "actual");
}

// What a reader of the goldens checks by eye, asserted: one attribute block
// with the Bezier basis; single-segment cubic curves with P, width, Cs (and N
// for ribbons) sized per storage class; motion blocks holding one request per
// shutter time with identical counts; every barb's root on the rachis.
TEST_P(DsoGolden, RibHasTheExpectedStructure) {
  const Case& c = the_case();
  const dsotest::Emission e = dsotest::render(encode_payload(c.set), c.detail);
  EXPECT_TRUE(e.errors.empty());
  EXPECT_EQ(e.open_blocks, 0);
  EXPECT_EQ(e.rib.rfind("AttributeBegin\n  Basis \"bezier\" 3 \"bezier\" 3\n", 0), 0u) << e.rib;
  ASSERT_GE(e.rib.size(), 13u);
  EXPECT_EQ(e.rib.substr(e.rib.size() - 13), "AttributeEnd\n");

  const std::size_t samples = c.set.times.size();
  const bool motion = samples > 1;
  ASSERT_EQ(e.curves.size(), 2 * samples) << "a rachis request and a barb request per sample";
  EXPECT_EQ(std::count(e.rib.begin(), e.rib.end(), '\n'),
            std::ptrdiff_t(3 + 2 * samples + (motion ? 4 : 0)))
      << "one line per request";
  for (std::size_t k = 0; k < e.curves.size(); ++k) {
    const feathers::ri::CapturedCurves& cc = e.curves[k];
    const bool rachis = k < samples;
    const std::size_t n = cc.nvertices.size();
    SCOPED_TRACE(std::string(rachis ? "rachis" : "barbs") + " request " + std::to_string(k));
    EXPECT_EQ(cc.type, "cubic");
    EXPECT_EQ(cc.wrap, "nonperiodic");
    EXPECT_TRUE(std::all_of(cc.nvertices.begin(), cc.nvertices.end(), [](int v) { return v == 4; }));
    const auto* P = cc.find("P");
    const auto* width = cc.find("width");
    const auto* Cs = cc.find("Cs");
    const auto* N = cc.find("N");
    ASSERT_TRUE(P && width && Cs);
    EXPECT_EQ(P->values.size(), 12 * n);
    EXPECT_EQ(width->values.size(), 2 * n);
    EXPECT_EQ(Cs->values.size(), 3 * n);
    EXPECT_EQ(Cs->decl.cls, feathers::ri::StorageClass::kUniform);
    // The shader's primitive variables: Nskin per curve (this sample's), s
    // and t at both ends.
    const auto* Nskin = cc.find("Nskin");
    const auto* s = cc.find("s");
    const auto* t = cc.find("t");
    ASSERT_TRUE(Nskin && s && t);
    EXPECT_EQ(Nskin->decl.cls, feathers::ri::StorageClass::kUniform);
    EXPECT_EQ(Nskin->decl.type, feathers::ri::ValueType::kNormal);
    EXPECT_EQ(Nskin->values.size(), 3 * n);
    EXPECT_EQ(s->decl.cls, feathers::ri::StorageClass::kVarying);
    EXPECT_EQ(t->decl.cls, feathers::ri::StorageClass::kVarying);
    EXPECT_EQ(s->values.size(), 2 * n);
    EXPECT_EQ(t->values.size(), 2 * n);
    for (std::size_t i = 0; i < n; ++i) {
      EXPECT_EQ(s->values[2 * i], 0.0f);
      EXPECT_EQ(s->values[2 * i + 1], rachis ? 0.0f : 1.0f);
      if (rachis) {
        EXPECT_EQ(t->values[2 * i], 0.0f);
        EXPECT_EQ(t->values[2 * i + 1], 1.0f);
      } else {
        EXPECT_EQ(t->values[2 * i], t->values[2 * i + 1]);
      }
    }
    if (!rachis && c.set.ribbons) {
      ASSERT_TRUE(N);
      EXPECT_EQ(N->decl.cls, feathers::ri::StorageClass::kVarying);
      EXPECT_EQ(N->values.size(), 6 * n);
    } else {
      EXPECT_EQ(N, nullptr);
    }
    if (motion) {
      EXPECT_EQ(cc.motion_times, c.set.times);
      EXPECT_EQ(cc.motion_sample, int(k % samples));
      EXPECT_EQ(cc.nvertices, e.curves[k - k % samples].nvertices);
    } else {
      EXPECT_EQ(cc.motion_sample, -1);
    }
    if (rachis) {
      EXPECT_EQ(n, c.set.feathers.size());
    }
  }

  // At full detail every side has its full count.
  std::size_t full = 0;
  for (const Feather& f : c.set.feathers) full += std::size_t(full_barb_count(f, 0) + full_barb_count(f, 1));
  const std::size_t barbs = e.curves[samples].nvertices.size();
  if (c.detail >= Lod::kInfinity || std::string(c.name) == "high_detail") {
    EXPECT_EQ(barbs, full);
  } else {
    EXPECT_LT(barbs, full);
    EXPECT_GE(barbs, 2 * c.set.feathers.size() * std::size_t(Lod::kMinBarbs));
  }

  // Barb roots lie on their feather's rachis (within float rounding), the
  // feathers' barbs in payload order.
  ASSERT_TRUE(c.set.feathers.size() == 1 || barbs == full);
  for (std::size_t s = 0; s < samples; ++s) {
    const auto& values = e.curves[samples + s].find("P")->values;
    std::size_t next = 0;
    for (const Feather& f : c.set.feathers) {
      const Cubic3& rachis = f.poses[s].rachis;
      const std::size_t count = c.set.feathers.size() == 1
                                    ? barbs
                                    : std::size_t(full_barb_count(f, 0) + full_barb_count(f, 1));
      for (std::size_t b = next; b < next + count; ++b) {
        const glm::vec3 root(values[12 * b], values[12 * b + 1], values[12 * b + 2]);
        float best = 1e30f;
        for (int i = 0; i <= 1000; ++i)
          best = std::min(best, glm::length(bezier_eval(rachis, float(i) / 1000.0f) - root));
        EXPECT_LT(best, 0.01f) << "barb " << b << " of sample " << s << " is off its rachis";
      }
      next += count;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Cases, DsoGolden, ::testing::ValuesIn(case_names()),
                         [](const ::testing::TestParamInfo<std::string>& p) { return p.param; });

// ---------------------------------------------------------------------------
// A feather with a pigmentation pattern: barbs split into four segments with
// varying Cs from tests/golden/pattern_small.fpat (test::small_pattern()),
// beside a feather without one in the same payload (varying Cs too, its base
// colour at every segment end). The payload names the file by a path
// relative to tests/golden, where the test runs it, so that the golden does
// not depend on where the tree is.

constexpr const char* kPatternFile = "pattern_small.fpat";

FeatherSet pattern_set() {
  const Cubic3 beside = {glm::vec3(2, 0, 0), glm::vec3(2, 0, 1), glm::vec3(2.2f, 0.2f, 2),
                         glm::vec3(2.5f, 0.5f, 2.8f)};
  Feather a = feather_of(11, 4.0f, kBrown, default_shape(), {pose_of(kStraight, kUp, default_shape())});
  Feather b = feather_of(12, 3.0f, glm::vec3(0.2f, 0.3f, 0.6f), default_shape(),
                         {pose_of(beside, kUp, default_shape())});
  a.pattern = 0;
  FeatherSet set = set_of({a, b});
  set.patterns = {kPatternFile};
  return set;
}

/// Runs the scope in tests/golden, where the payload's relative path points.
class InGoldenDir {
 public:
  InGoldenDir() {
    char buf[4096];
    if (::getcwd(buf, sizeof buf)) saved_ = buf;
    ok_ = ::chdir(FEATHERS_GOLDEN_DIR) == 0;
  }
  ~InGoldenDir() {
    if (!saved_.empty() && ::chdir(saved_.c_str()) != 0) std::abort();
  }
  bool ok() const { return ok_; }

 private:
  std::string saved_;
  bool ok_ = false;
};

/// Bytes as rows of 16 in hex, for a diff of a binary golden.
std::vector<std::string> hex_rows(const std::string& bytes) {
  std::vector<std::string> rows;
  static const char kHex[] = "0123456789abcdef";
  for (std::size_t i = 0; i < bytes.size(); i += 16) {
    std::string row;
    for (std::size_t j = i; j < std::min(bytes.size(), i + 16); ++j) {
      const unsigned char c = static_cast<unsigned char>(bytes[j]);
      row += kHex[c >> 4];
      row += kHex[c & 15];
      row += ' ';
    }
    rows.push_back(row);
  }
  return rows;
}

TEST(DsoPatternGolden, PatternFileMatchesGolden) {
  check_golden(golden_path("pattern_small", ".fpat"), encode_pattern(test::small_pattern()),
               hex_rows);
}

TEST(DsoPatternGolden, PayloadMatchesGolden) {
  ASSERT_EQ(validate(pattern_set()), "");
  const std::string payload = encode_payload(pattern_set());
  check_golden(golden_path("pattern", ".payload"), payload + "\n", payload_rows);
}

TEST(DsoPatternGolden, RibMatchesGolden) {
  ASSERT_TRUE(dso().is_open()) << dso().error();
  const InGoldenDir here;
  ASSERT_TRUE(here.ok());
  dsotest::StderrCapture err;
  const dsotest::Emission e = dsotest::render(encode_payload(pattern_set()), RI_INFINITY);
  EXPECT_EQ(err.finish(), "") << "the pattern file loads";
  EXPECT_TRUE(e.errors.empty()) << e.errors.front();
  ASSERT_EQ(e.curves.size(), 2u);
  EXPECT_NE(e.rib.find("\"varying color Cs\""), std::string::npos);
  EXPECT_EQ(e.curves[1].nvertices, std::vector<int>(e.curves[1].nvertices.size(), 13));
  check_golden(golden_path("pattern", ".rib"), e.rib,
               [](const std::string& t) { return rib_rows(t); });
}

TEST(DsoPatternGolden, Subdivide2RendersTheSameGolden) {
  ASSERT_TRUE(dso().is_open()) << dso().error();
  if (update_requested()) GTEST_SKIP() << "golden files are being rewritten by RibMatchesGolden";
  const InGoldenDir here;
  ASSERT_TRUE(here.ok());
  const dsotest::Emission e = dsotest::render2(encode_payload(pattern_set()), RI_INFINITY);
  std::string rib;
  ASSERT_TRUE(read_file(golden_path("pattern", ".rib"), rib));
  EXPECT_TRUE(e.rib == rib) << unified_diff(rib_rows(rib), rib_rows(e.rib),
                                            golden_path("pattern", ".rib"), "Subdivide2");
}

// The differ itself: a failing golden comparison must point at the change.
std::vector<std::string> numbers(int n) {
  std::vector<std::string> v;
  for (int i = 1; i <= n; ++i) v.push_back(std::to_string(i));
  return v;
}

TEST(UnifiedDiff, ShowsOnlyTheChangedRowsWithContext) {
  const std::vector<std::string> a = numbers(20);
  std::vector<std::string> b = a;
  b[4] = "five";
  b.push_back("21");
  EXPECT_EQ(unified_diff(a, a, "a", "b"), "");
  EXPECT_EQ(unified_diff(a, b, "a", "b"),
            "--- a\n+++ b\n"
            "@@ -2,7 +2,7 @@\n 2\n 3\n 4\n-5\n+five\n 6\n 7\n 8\n"
            "@@ -18,3 +18,4 @@\n 18\n 19\n 20\n+21\n");
}

TEST(UnifiedDiff, MergesChangesWithSharedContext) {
  const std::vector<std::string> a = numbers(10);
  std::vector<std::string> b = a;
  b.erase(b.begin() + 2);  // "3"
  b.insert(b.begin() + 7, "x");
  EXPECT_EQ(unified_diff(a, b, "a", "b"),
            "--- a\n+++ b\n"
            "@@ -1,10 +1,10 @@\n 1\n 2\n-3\n 4\n 5\n 6\n 7\n 8\n+x\n 9\n 10\n");
}

TEST(UnifiedDiff, RibRowsWrapArrays) {
  const std::vector<std::string> rows =
      rib_rows("AttributeBegin\n  Curves \"cubic\" [4 4] \"nonperiodic\" \"P\" [1 2 3 4 5]\n", 2);
  const std::vector<std::string> expected = {"AttributeBegin", "  Curves \"cubic\"", "      [4 4]",
                                             "      \"nonperiodic\" \"P\"", "      [1 2",
                                             "      3 4", "      5]"};
  EXPECT_EQ(rows, expected);
}

}  // namespace
