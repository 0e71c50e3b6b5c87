// The Clonal Mosaic simulation: division, switching, relaxation, cascades,
// segments and determinism.
#include "feathers/pattern/mclone.h"
#include "feathers/pattern/pattern.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace {

using namespace feathers;

/// One segment, one stage, the given colours; no relaxation to speak of, so
/// that tests of division run fast.
PatternParams one_stage(int types) {
  PatternParams p;
  for (int k = 0; k < types; ++k) p.colors.push_back(glm::vec3(float(k) / float(types)));
  p.segments.resize(1);
  p.segments[0].stages.resize(1);
  PatternStage& st = p.segments[0].stages[0];
  st.rho = 2.0f;
  st.spread = 0.0f;
  p.relax_steps = 0;
  p.mesh = MeshSettings{16, 4, 0.02f};
  return p;
}

std::array<int, kMaxPatternTypes> count_types(const SimulationResult& r) {
  std::array<int, kMaxPatternTypes> n{};
  for (const PatternCell& c : r.cells) ++n[c.type];
  return n;
}

const PatternShape& shape() {
  static const PatternShape s = pattern_shape(VaneShape{});
  return s;
}

TEST(PatternMclone, CountsDoubleOncePerMitosisTime) {
  PatternParams p = one_stage(2);
  PatternStage& st = p.segments[0].stages[0];
  st.time = 4.5f;
  st.mitosis_time = {1.0f, 2.0f};
  st.initial = {50, 30};
  ASSERT_EQ(validate_params(p), "");
  const auto n = count_types(simulate_mclone(p, shape(), 7));
  EXPECT_EQ(n[0], 50 * 16);  // divisions at 1, 2, 3, 4
  EXPECT_EQ(n[1], 30 * 4);   // at 2, 4
}

TEST(PatternMclone, TypesSlowerThanTheStageDoNotDivide) {
  PatternParams p = one_stage(2);
  PatternStage& st = p.segments[0].stages[0];
  st.time = 40.0f;
  st.spread = 0.1f;
  st.mitosis_time = {0.0f, 150.0f};
  st.initial = {20, 500};
  const auto n = count_types(simulate_mclone(p, shape(), 3));
  EXPECT_EQ(n[0], 20);
  EXPECT_EQ(n[1], 500);
}

TEST(PatternMclone, GaussianSpreadKeepsTheMeanGrowth) {
  PatternParams p = one_stage(1);
  PatternStage& st = p.segments[0].stages[0];
  st.time = 5.5f;
  st.spread = 0.2f;
  st.mitosis_time = {1.0f};
  st.initial = {100};
  const auto n = count_types(simulate_mclone(p, shape(), 11));
  // Five generations (the sixth at about 6 is beyond the stage).
  EXPECT_NEAR(double(n[0]), 100.0 * 32.0, 0.1 * 3200.0);
}

TEST(PatternMclone, ExponentialLawGrowsAsEToTheTime) {
  PatternParams p = one_stage(1);
  PatternStage& st = p.segments[0].stages[0];
  st.law = DivisionLaw::kExponential;
  st.time = 3.0f;
  st.rho = 8.0f;
  st.mitosis_time = {1.0f};
  st.initial = {200};
  const auto n = count_types(simulate_mclone(p, shape(), 5));
  // A Yule process: E[N] = N0 e^(t / mean); sd about sqrt(N0) e^3.
  EXPECT_NEAR(double(n[0]), 200.0 * std::exp(3.0), 0.2 * 200.0 * std::exp(3.0));
}

TEST(PatternMclone, SwitchingIntoAStaticTypeFollowsTheBranchingRate) {
  PatternParams p = one_stage(2);
  PatternStage& st = p.segments[0].stages[0];
  st.time = 6.5f;
  st.mitosis_time = {1.0f, 0.0f};
  st.switching[0][1] = 0.3f;
  st.initial = {200, 0};
  const auto n = count_types(simulate_mclone(p, shape(), 9));
  // Each division keeps the mother and makes a type-0 daughter with
  // probability 0.7: type 0 grows by 1.7 a generation, type 1 gathers 0.3.
  const double a = 200.0 * std::pow(1.7, 6);
  double b = 0.0;
  for (int k = 0; k < 6; ++k) b += 200.0 * std::pow(1.7, k) * 0.3;
  EXPECT_NEAR(double(n[0]), a, 0.08 * a);
  EXPECT_NEAR(double(n[1]), b, 0.08 * b);
}

TEST(PatternMclone, TwoWaySwitchingApproachesItsFixedPoint) {
  PatternParams p = one_stage(2);
  PatternStage& st = p.segments[0].stages[0];
  st.time = 7.5f;
  st.mitosis_time = {1.0f, 1.0f};
  st.switching[0][1] = 0.2f;
  st.switching[1][0] = 0.1f;
  st.initial = {100, 0};
  // f' = (f (2 - q) + (1 - f) p) / 2 from f = 0, seven generations.
  double f = 0.0;
  for (int k = 0; k < 7; ++k) f = (f * (2.0 - 0.1) + (1.0 - f) * 0.2) / 2.0;
  double mean = 0.0;
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    const auto n = count_types(simulate_mclone(p, shape(), seed));
    EXPECT_EQ(n[0] + n[1], 100 * 128);
    const double got = double(n[1]) / double(n[0] + n[1]);
    EXPECT_NEAR(got, f, 0.06);
    mean += got / 8.0;
  }
  EXPECT_NEAR(mean, f, 0.015);
}

TEST(PatternMclone, RelaxationSpreadsCellsApart) {
  PatternParams p = one_stage(1);
  p.mesh = MeshSettings{32, 8, 0.05f};
  p.relax_steps = 40;
  PatternStage& st = p.segments[0].stages[0];
  st.time = 2.0f;
  st.rho = 20.0f;
  st.w_r = 2.4f;
  st.w_d = 0.15f;
  st.mitosis_time = {0.0f};
  st.initial = {800};
  const SimulationResult r = simulate_mclone(p, shape(), 21);
  ASSERT_EQ(r.cells.size(), 800u);
  const float radius = st.w_r * std::sqrt(r.area / 800.0f);
  // Random placement puts some cells almost on top of each other. After
  // relaxation the nearest neighbour of 95% of the cells is at least a fifth
  // of the repulsion radius away, the median one a third, and none closer
  // than a twenty-fifth (a cell that has just flowed over a border of the
  // thin mesh may land near another for a step or two).
  std::vector<float> nn(r.cells.size(), 1e30f);
  for (std::size_t i = 0; i < r.cells.size(); ++i)
    for (std::size_t j = 0; j < r.cells.size(); ++j)
      if (i != j) nn[i] = std::min(nn[i], glm::length(r.cells[i].position - r.cells[j].position));
  std::sort(nn.begin(), nn.end());
  std::printf("nearest neighbour / r: min %.3f, 1%% %.3f, 5%% %.3f, median %.3f\n", nn[0] / radius,
              nn[nn.size() / 100] / radius, nn[nn.size() / 20] / radius, nn[nn.size() / 2] / radius);
  EXPECT_GT(nn[0], 0.04f * radius);
  EXPECT_GT(nn[nn.size() / 20], 0.2f * radius);
  EXPECT_GT(nn[nn.size() / 2], 0.33f * radius);
  const float nearest = nn[0];
  PatternParams raw = p;
  raw.relax_steps = 0;
  raw.segments[0].stages[0].time = 0.0f;
  const SimulationResult r0 = simulate_mclone(raw, shape(), 21);
  float nearest0 = 1e30f;
  for (std::size_t i = 0; i < r0.cells.size(); ++i)
    for (std::size_t j = i + 1; j < r0.cells.size(); ++j)
      nearest0 = std::min(nearest0, glm::length(r0.cells[i].position - r0.cells[j].position));
  EXPECT_LT(nearest0, 0.04f * radius);
  EXPECT_LT(nearest0, nearest);
}

/// The closest point of the segment's mesh is the cell itself.
TEST(PatternMclone, CellsStayOnTheSurface) {
  PatternParams p = one_stage(2);
  p.relax_steps = 10;
  PatternStage& st = p.segments[0].stages[0];
  st.time = 3.0f;
  st.rho = 10.0f;
  st.w_d = 0.3f;
  st.mitosis_time = {1.0f, 0.0f};
  st.initial = {100, 300};
  const SimulationResult r = simulate_mclone(p, shape(), 4);
  const float thick = p.mesh.thickness;
  for (const PatternCell& c : r.cells) {
    // Inside the slab of the flat mesh, on one of its faces or borders.
    EXPECT_GE(c.position.z, -1e-6f);
    EXPECT_LE(c.position.z, thick + 1e-6f);
    const bool on_face = std::fabs(c.position.z) < 1e-6f || std::fabs(c.position.z - thick) < 1e-6f;
    if (!on_face) {
      // A border cell: on the outline, so outside-or-on the upper face's
      // interior; its xy is within the vane's box.
      EXPECT_LT(std::fabs(c.position.x), 0.6f);
    }
  }
}

TEST(PatternMclone, SameSeedSameCellsWhateverTheThreads) {
  PatternParams p = one_stage(2);
  p.relax_steps = 5;
  PatternStage& st = p.segments[0].stages[0];
  st.time = 4.0f;
  st.rho = 6.0f;
  st.spread = 0.1f;
  st.mitosis_time = {1.0f, 3.0f};
  st.switching[0][1] = 0.1f;
  st.initial = {200, 400};
  const Pattern a = simulate_pattern(p, shape(), 99, 1);
  const Pattern b = simulate_pattern(p, shape(), 99, 1);
  const Pattern c = simulate_pattern(p, shape(), 99, 2);
  const Pattern d = simulate_pattern(p, shape(), 100, 1);
  EXPECT_EQ(encode_pattern(a), encode_pattern(b));
  EXPECT_EQ(encode_pattern(a), encode_pattern(c));
  EXPECT_NE(encode_pattern(a), encode_pattern(d));
}

TEST(PatternMclone, CascadeStartsFromThePreviousCellsAndSeedsConvert) {
  PatternParams p = one_stage(3);
  p.segments[0].stages.resize(2);
  PatternStage& s0 = p.segments[0].stages[0];
  s0.time = 2.5f;
  s0.mitosis_time = {1.0f, 0.0f, 0.0f};
  s0.initial = {10, 100, 0};
  PatternStage& s1 = p.segments[0].stages[1];
  s1.rho = 2.0f;
  s1.spread = 0.0f;
  s1.time = 3.5f;
  s1.mitosis_time = {0.0f, 0.0f, 1.0f};
  s1.seeds = {PatternSeed{2, kRight, 0.6f, 0.5f}};
  const auto n = count_types(simulate_mclone(p, shape(), 1));
  EXPECT_EQ(n[0] + n[1], 40 + 100 - 1);  // one cell turned into the seed's type
  EXPECT_EQ(n[2], 8);                     // which divided three times
}

TEST(PatternMclone, SegmentsHaveTheirOwnParameters) {
  PatternParams p = one_stage(2);
  p.segments.resize(2);
  p.segments[1] = p.segments[0];
  p.segments[1].begin = 0.6f;
  p.segments[0].stages[0].initial = {50, 0};
  p.segments[1].stages[0].initial = {0, 70};
  const SimulationResult r = simulate_mclone(p, shape(), 2);
  ASSERT_EQ(r.segment_begin, (std::vector<float>{0.0f, 0.6f}));
  int in0 = 0, in1 = 0;
  for (const PatternCell& c : r.cells) {
    if (c.segment == 0) {
      ++in0;
      EXPECT_EQ(c.type, 0);
    } else {
      ++in1;
      EXPECT_EQ(c.type, 1);
    }
  }
  EXPECT_EQ(in0, 50);
  EXPECT_EQ(in1, 70);
  const Pattern pat = make_pattern(r, shape(), p.colors, p.mesh.thickness);
  EXPECT_EQ(pat.colors[pat.cells[std::size_t(pat.cell_at(kLeft, 0.3f, 0.5f))].type], p.colors[0]);
  EXPECT_EQ(pat.colors[pat.cells[std::size_t(pat.cell_at(kLeft, 0.9f, 0.5f))].type], p.colors[1]);
}

TEST(PatternMclone, ValidationNamesTheField) {
  PatternParams p = one_stage(2);
  p.segments[0].stages[0].initial = {1, 1};
  EXPECT_EQ(validate_params(p), "");
  PatternParams q = p;
  q.segments[0].stages[0].w_r = -1.0f;
  EXPECT_NE(validate_params(q).find("segments[0].stages[0].w_r"), std::string::npos);
  q = p;
  q.segments[0].stages[0].adhesion[0][1] = 0.5f;
  EXPECT_NE(validate_params(q).find("not symmetric"), std::string::npos);
  q = p;
  q.segments[0].stages[0].switching[1][0] = 1.5f;
  EXPECT_NE(validate_params(q).find("switching"), std::string::npos);
  q = p;
  q.segments[0].stages[0].mitosis_time[0] = std::nanf("");
  EXPECT_NE(validate_params(q).find("mitosis_time"), std::string::npos);
  q = p;
  q.colors.clear();
  EXPECT_NE(validate_params(q).find("colors"), std::string::npos);
  q = p;
  q.segments[0].stages[0].initial = {0, 0};
  EXPECT_NE(validate_params(q).find("no cells"), std::string::npos);
}

TEST(PatternRandom, FixedSequence) {
  PatternRandom r(0);
  // splitmix64's published first outputs for seed 0.
  EXPECT_EQ(r.next(), 0xe220a8397b1dcdafULL);
  EXPECT_EQ(r.next(), 0x6e789e6aa1b965f4ULL);
  PatternRandom u(42);
  double mean = 0.0;
  for (int i = 0; i < 10000; ++i) mean += u.normal();
  EXPECT_NEAR(mean / 10000.0, 0.0, 0.05);
}

}  // namespace
