// Parameter files, the presets (and that they look like what they are
// named), the feather-space image and safe output.
#include "feathers/pattern/tools.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <set>

namespace {

using namespace feathers;

const char* kSmall = R"({"version": 1, "colors": [[1, 0, 0], [0, 0, 1]],
  "mesh": {"sections": 16, "across": 4},
  "stages": [{"time": 3, "rho": 4, "mitosis_time": [1, 0], "initial": [20, 300]}]})";

std::string parse_error(const std::string& json) {
  PatternSpec spec;
  std::string error;
  EXPECT_FALSE(parse_pattern_spec(json, "p.json", spec, &error)) << json;
  return error;
}

TEST(PatternSpec, ParsesAParameterFile) {
  PatternSpec spec;
  std::string error;
  ASSERT_TRUE(parse_pattern_spec(kSmall, "p.json", spec, &error)) << error;
  ASSERT_EQ(spec.params.colors.size(), 2u);
  ASSERT_EQ(spec.params.segments.size(), 1u);
  const PatternStage& st = spec.params.segments[0].stages[0];
  EXPECT_EQ(st.time, 3.0f);
  EXPECT_EQ(st.mitosis_time[0], 1.0f);
  EXPECT_EQ(st.initial[1], 300);
  EXPECT_EQ(spec.params.mesh.sections, 16);
}

TEST(PatternSpec, ErrorsNameTheFileAndTheKey) {
  EXPECT_NE(parse_error("{").find("p.json: not valid JSON"), std::string::npos);
  EXPECT_NE(parse_error(R"({"version": 2})").find("p.json: version"), std::string::npos);
  std::string s = kSmall;
  EXPECT_NE(parse_error(std::string(s).replace(s.find("\"rho\""), 5, "\"ro\"")).find("p.json: stages[0].ro: unknown key"),
            std::string::npos);
  EXPECT_NE(parse_error(std::string(s).replace(s.find("3, \"rho\""), 1, "\"x\"")).find("stages[0].time: expected a number"),
            std::string::npos);
  EXPECT_NE(parse_error(std::string(s).replace(s.find("[1, 0]"), 6, "[1]")).find("stages[0].mitosis_time: expected one number per colour"),
            std::string::npos);
  EXPECT_NE(parse_error(std::string(s).replace(s.find("16"), 2, "0")).find("mesh.sections"), std::string::npos);
  EXPECT_NE(parse_error(std::string(s).replace(s.find("[20, 300]"), 9, "[20, -1]")).find("initial[1]"),
            std::string::npos);
  EXPECT_NE(parse_error(R"({"version": 1, "colors": [[1, 0, 0]], "stages": [{"seeds": [{"type": 3}]}]})")
                .find("seeds[0].type"),
            std::string::npos);
  EXPECT_NE(parse_error(R"({"version": 1, "colors": [[1, 0, 0]], "stages": [{"w_r": -2, "initial": [1]}]})")
                .find("w_r"),
            std::string::npos);
  EXPECT_NE(parse_error(R"({"version": 1, "colors": [[1, 0, 0]]})").find("stages"), std::string::npos);
}

TEST(PatternPresets, CarryTheSeedsTables) {
  EXPECT_EQ(pattern_preset_names(), (std::vector<std::string>{"eyespot", "stripes", "spots"}));
  for (const std::string& name : pattern_preset_names()) {
    PatternSpec spec;
    std::string error;
    EXPECT_TRUE(load_pattern_spec(name, spec, &error)) << name << ": " << error;
  }
  PatternSpec eye;
  ASSERT_TRUE(load_pattern_spec("eyespot", eye, nullptr));
  ASSERT_EQ(eye.params.segments[0].stages.size(), 2u);  // a cascade
  const PatternStage& e0 = eye.params.segments[0].stages[0];
  const PatternStage& e1 = eye.params.segments[0].stages[1];
  EXPECT_EQ(e0.rho, 18.0f);
  EXPECT_EQ(e0.w_r, 3.0f);
  EXPECT_EQ(e0.time, 40.0f);
  EXPECT_EQ(e0.w_d, 0.15f);
  EXPECT_EQ(e1.w_d, 0.1f);
  EXPECT_EQ(e0.mitosis_time, (std::array<float, 4>{5, 150, 7, 0}));
  EXPECT_EQ(e1.mitosis_time, (std::array<float, 4>{160, 160, 160, 5}));
  EXPECT_EQ(e0.adhesion[2][2], 0.95f);
  EXPECT_EQ(e1.adhesion[3][3], 0.95f);
  EXPECT_EQ(e0.switching[0][2], 0.3f);
  PatternSpec stripes;
  ASSERT_TRUE(load_pattern_spec("stripes", stripes, nullptr));
  const PatternStage& s0 = stripes.params.segments[0].stages[0];
  EXPECT_EQ(s0.rho, 18.0f);
  EXPECT_EQ(s0.w_r, 2.4f);
  EXPECT_EQ(s0.time, 30.0f);
  EXPECT_EQ(s0.w_d, 0.1f);
  EXPECT_EQ(s0.mitosis_time[0], 10.0f);
  EXPECT_EQ(s0.mitosis_time[1], 150.0f);
  EXPECT_EQ(s0.adhesion[0][0], 0.9f);
  EXPECT_EQ(s0.adhesion[1][1], 0.6f);
  EXPECT_EQ(s0.initial[1], 4664);
  PatternSpec spots;
  ASSERT_TRUE(load_pattern_spec("spots", spots, nullptr));
  EXPECT_EQ(spots.params.segments.size(), 2u);  // split at I_s
  EXPECT_EQ(spots.params.segments[1].stages[0].time, 55.0f);
  EXPECT_EQ(spots.params.segments[1].stages[0].mitosis_time[0], 6.0f);
}

Pattern run(const std::string& preset) {
  PatternSpec spec;
  EXPECT_TRUE(load_pattern_spec(preset, spec, nullptr));
  return simulate_pattern(spec.params, pattern_shape(spec.vane), 1, 2);
}

/// The type at barb coordinates.
int type_at(const Pattern& p, int side, float t, float s) {
  return p.cells[std::size_t(p.cell_at(side, t, s))].type;
}

TEST(PatternPresets, EyespotHasRingsAroundADarkCentre) {
  const Pattern p = run("eyespot");
  EXPECT_EQ(type_at(p, kLeft, 0.72f, 0.0f), 3);  // the I centre
  // Outward from the centre along the rachis: I, then the rings (M, F),
  // then the background B.
  std::vector<int> seen;
  for (float t = 0.72f; t < 0.95f; t += 0.002f) {
    const int k = type_at(p, kLeft, t, 0.0f);
    if (seen.empty() || seen.back() != k) seen.push_back(k);
  }
  ASSERT_GE(seen.size(), 3u);
  EXPECT_EQ(seen.front(), 3);
  EXPECT_EQ(seen.back(), 1);
  EXPECT_EQ(type_at(p, kRight, 0.3f, 0.5f), 1);
}

TEST(PatternPresets, SpotsHaveACentralSpot) {
  const Pattern p = run("spots");
  EXPECT_EQ(type_at(p, kLeft, 0.66f, 0.0f), 0);
  EXPECT_EQ(type_at(p, kRight, 0.66f, 0.1f), 0);
  EXPECT_EQ(type_at(p, kRight, 0.66f, 0.9f), 1);
  EXPECT_EQ(type_at(p, kLeft, 0.95f, 0.5f), 1);
}

TEST(PatternPresets, StripesCrossTheVane) {
  const Pattern p = run("stripes");
  // Along the rachis the colour changes many times (bars), and a bar runs
  // further across the vane than along it.
  int changes = 0;
  for (float t = 0.25f; t < 0.95f; t += 0.002f)
    changes += type_at(p, kLeft, t, 0.5f) != type_at(p, kLeft, t + 0.002f, 0.5f);
  EXPECT_GE(changes, 12);
  double across = 0.0, along = 0.0;
  const std::vector<float> image = render_pattern_rest_image(p, 200, 300);
  for (int y = 1; y < 299; ++y)
    for (int x = 1; x < 199; ++x) {
      const float* c = &image[(std::size_t(y) * 200 + std::size_t(x)) * 4];
      const float* r = c + 4;
      const float* u = c + 200 * 4;
      if (c[3] == 0.0f || r[3] == 0.0f || u[3] == 0.0f) continue;
      across += c[0] != r[0];
      along += c[0] != u[0];
    }
  // Edges of horizontal bars are crossed going up, rarely going sideways.
  EXPECT_GT(along, 1.5 * across);
}

TEST(PatternImage, FeatherSpaceLayout) {
  PatternSpec spec;
  ASSERT_TRUE(parse_pattern_spec(kSmall, "p.json", spec, nullptr));
  const Pattern p = simulate_pattern(spec.params, pattern_shape(spec.vane), 1);
  const int w = 40, h = 50;
  const std::vector<float> img = render_pattern_image(p, w, h);
  ASSERT_EQ(img.size(), std::size_t(w * h * 4));
  // The bottom rows (t < t_first = 0.2) are transparent, the rest opaque.
  EXPECT_EQ(img[(std::size_t(h - 1) * w) * 4 + 3], 0.0f);
  EXPECT_EQ(img[3], 1.0f);
  // Column 0 is the left edge, the last column the right edge.
  const float t = 1.0f - 10.5f / float(h);
  const glm::vec3 left = p.color(kLeft, t, 1.0f - 1.0f / float(w));
  EXPECT_EQ(img[(10 * std::size_t(w)) * 4], left.x);
  const glm::vec3 right = p.color(kRight, t, 1.0f - 1.0f / float(w));
  EXPECT_EQ(img[(10 * std::size_t(w) + w - 1) * 4 + 2], right.z);
}

TEST(PatternOutput, WritesAtomicallyAndReadsBack) {
  PatternSpec spec;
  ASSERT_TRUE(parse_pattern_spec(kSmall, "p.json", spec, nullptr));
  const Pattern p = simulate_pattern(spec.params, pattern_shape(spec.vane), 1);
  const std::string dir = ::testing::TempDir();
  const std::string path = dir + "/out." + std::to_string(::getpid()) + ".fpat";
  std::string error;
  ASSERT_TRUE(write_pattern_file(path, p, &error)) << error;
  Pattern q;
  ASSERT_TRUE(read_pattern_file(path, q, &error)) << error;
  EXPECT_EQ(encode_pattern(q), encode_pattern(p));
  std::remove(path.c_str());
  EXPECT_FALSE(read_pattern_file(path, q, &error));
  EXPECT_NE(error.find(path), std::string::npos);
  const std::string bad = dir + "/no/such/dir/x.exr";
  EXPECT_FALSE(write_pattern_exr(bad, render_pattern_image(p, 4, 4), 4, 4, &error));
  EXPECT_NE(error.find(bad), std::string::npos);
  EXPECT_FALSE(write_pattern_file(dir + "/no/such/dir/x.fpat", p, &error));
}

}  // namespace
