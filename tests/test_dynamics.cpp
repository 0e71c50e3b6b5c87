// Rachis dynamics: settling, energy, determinism, stiffness, jerks, wind,
// the state cache and its errors, and the temporal-coherence helpers.
#include "feathers/core/frame.h"
#include "feathers/core/input_error.h"
#include "feathers/frames/dynamics_cache.h"
#include "feathers/solvers/dynamics.h"

#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>
#include <vector>

namespace {

using namespace feathers;

constexpr float kDt = 1.0f / 24.0f;
constexpr float kPi = 3.14159265358979323846f;

/// A gently curved rachis of length about 1 leaving `root` along +x.
Cubic3 rachis_at(const glm::vec3& root) {
  return {root, root + glm::vec3(0.33f, 0.06f, 0.0f), root + glm::vec3(0.66f, 0.09f, 0.0f),
          root + glm::vec3(1.0f, 0.06f, 0.0f)};
}

/// Total energy per unit mass of chain i relative to its goals: kinetic,
/// the goal spring's and gravity's.
double energy(const RachisDynamics& d, std::size_t i, float stiffness) {
  const double k = RachisDynamics::goal_spring(stiffness);
  const glm::vec3 g = d.settings().gravity;
  double e = 0.0;
  for (int p = 1; p < d.settings().particles; ++p) {
    const glm::vec3 v = d.velocity(i, p), dx = d.position(i, p) - d.goal(i, p);
    e += 0.5 * double(glm::dot(v, v)) + 0.5 * k * double(glm::dot(dx, dx)) -
         double(glm::dot(g, dx));
  }
  return e;
}

float max_deviation(const RachisDynamics& d, std::size_t i) {
  float m = 0.0f;
  for (int p = 0; p < d.settings().particles; ++p)
    m = std::max(m, glm::length(d.position(i, p) - d.goal(i, p)));
  return m;
}

bool all_finite(const RachisDynamics& d) {
  for (std::size_t i = 0; i < d.size(); ++i)
    for (int p = 0; p < d.settings().particles; ++p)
      for (int c = 0; c < 3; ++c)
        if (!std::isfinite(d.position(i, p)[c]) || !std::isfinite(d.velocity(i, p)[c]))
          return false;
  return true;
}

/// Bitwise equality of two states.
bool identical(const RachisDynamics& a, const RachisDynamics& b) {
  if (a.size() != b.size() || a.ids() != b.ids()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    for (int p = 0; p < a.settings().particles; ++p)
      if (std::memcmp(&a.position(i, p), &b.position(i, p), sizeof(glm::vec3)) != 0 ||
          std::memcmp(&a.velocity(i, p), &b.velocity(i, p), sizeof(glm::vec3)) != 0)
        return false;
  return true;
}

/// The root path of "moves and stops dead": 2 units/s along +z for one
/// second, then still.
glm::vec3 moving_root(int frame) {
  const float t = float(std::min(frame, 24)) * kDt;
  return {0.0f, 0.0f, 2.0f * t};
}

void step_one(RachisDynamics& d, const glm::vec3& root, float stiffness, std::uint64_t id = 7) {
  d.step({id}, {rachis_at(root)}, {stiffness}, kDt);
}

TEST(Dynamics, FirstStepStartsAtRestOnTheTarget) {
  RachisDynamics d;
  const Cubic3 target = rachis_at(glm::vec3(1, 2, 3));
  d.step({42}, {target}, {0.5f}, kDt);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d.find(42), 0u);
  EXPECT_EQ(d.find(43), RachisDynamics::npos);
  for (int p = 0; p < 4; ++p) {
    EXPECT_EQ(d.position(0, p), d.goal(0, p));
    EXPECT_EQ(d.velocity(0, p), glm::vec3(0.0f));
  }
  // Goals at equal arc length, ends exact.
  EXPECT_EQ(d.goal(0, 0), target[0]);
  EXPECT_EQ(d.goal(0, 3), target[3]);
  const float l = bezier_arc_length(target);
  for (int p = 1; p < 4; ++p) {
    const glm::vec3 a = d.goal(0, p - 1), b = d.goal(0, p);
    EXPECT_NEAR(glm::length(b - a), l / 3.0f, 2e-3f);
  }
  const Cubic3 r = d.rachis(0);
  EXPECT_EQ(r[0], target[0]);
  for (int c = 0; c < 4; ++c) EXPECT_LT(glm::length(r[c] - target[c]), 1e-4f) << c;
}

TEST(Dynamics, MovesStopsDeadOvershootsThenSettles) {
  DynamicsSettings s;
  s.gravity = glm::vec3(0.0f);
  RachisDynamics d(s);
  float lag = 0.0f, overshoot = 0.0f;
  for (int f = 0; f <= 24 + 24 * 6; ++f) {
    step_one(d, moving_root(f), 0.5f);
    const float dz = d.position(0, 3).z - d.goal(0, 3).z;
    if (f <= 24) lag = std::min(lag, dz);
    if (f > 24) overshoot = std::max(overshoot, dz);
  }
  EXPECT_LT(lag, -0.01f) << "the tip trails the moving skin";
  EXPECT_GT(overshoot, 0.01f) << "the tip swings past the stopped skin";
  EXPECT_LT(max_deviation(d, 0), 1e-3f) << "settled back on the target";
  EXPECT_LT(glm::length(d.velocity(0, 3)), 1e-2f);
}

TEST(Dynamics, EnergyDoesNotGrowAfterTheSkinStops) {
  for (const float stiffness : {0.0f, 0.2f, 0.5f, 0.9f}) {
    for (const float gravity : {0.0f, -9.8f}) {
     for (const int shape : {0, 1, 2, 3}) {
      DynamicsSettings s;
      s.gravity = glm::vec3(0.0f, gravity, 0.0f);
      s.particles = shape == 1 ? 8 : (shape == 2 ? 2 : (shape == 3 ? 16 : 4));
      s.substeps = shape == 2 ? 2 : 8;
      RachisDynamics d(s);
      // Float noise: a millionth of the energy when the skin stopped.
      double previous = 0.0, noise = 0.0;
      for (int f = 0; f <= 24 + 24 * 4; ++f) {
        step_one(d, moving_root(f), stiffness);
        const double e = energy(d, 0, stiffness);
        if (f == 25) noise = 1e-6 * std::fabs(e) + 1e-9;
        if (f > 25) {
          EXPECT_LE(e, previous + noise)
              << "stiffness " << stiffness << " gravity " << gravity << " shape " << shape
              << " frame " << f;
        }
        previous = e;
      }
     }
    }
  }
}

TEST(Dynamics, RerunIsBitIdentical) {
  DynamicsSettings s;
  s.wind_strength = 3.0f;
  s.wind_turbulence = 0.7f;
  s.wind_direction = {0, 0, 1};
  const auto run = [&] {
    RachisDynamics d(s);
    for (int f = 0; f < 60; ++f) {
      std::vector<std::uint64_t> ids;
      std::vector<Cubic3> targets;
      std::vector<float> stiffness;
      for (int i = 0; i < 20; ++i) {
        ids.push_back(std::uint64_t(100 + i));
        const float a = 0.3f * float(f) + float(i);
        targets.push_back(rachis_at(glm::vec3(float(i), std::sin(a), std::cos(a))));
        stiffness.push_back(float(i) / 19.0f);
      }
      d.step(ids, targets, stiffness, kDt);
    }
    return d;
  };
  const RachisDynamics a = run(), b = run();
  EXPECT_TRUE(identical(a, b));
  for (std::size_t i = 0; i < a.size(); ++i) {
    const Cubic3 ra = a.rachis(i), rb = b.rachis(i);
    EXPECT_EQ(std::memcmp(&ra, &rb, sizeof ra), 0);
  }
}

TEST(Dynamics, StiffnessOneFollowsTheTarget) {
  RachisDynamics d;
  for (int f = 0; f < 60; ++f) {
    const float a = 0.5f * float(f);
    const glm::vec3 root(3.0f * std::sin(a), std::cos(2.0f * a), 0.5f * float(f));
    step_one(d, root, 1.0f);
    for (int p = 0; p < 4; ++p) EXPECT_LT(glm::length(d.position(0, p) - d.goal(0, p)), 1e-4f);
    const Cubic3 r = d.rachis(0), t = rachis_at(root);
    EXPECT_EQ(r[0], t[0]);
    for (int c = 1; c < 4; ++c) EXPECT_LT(glm::length(r[c] - t[c]), 1e-3f);
  }
}

TEST(Dynamics, StiffnessZeroHangsUnderGravity) {
  RachisDynamics d;
  for (int f = 0; f < 24 * 10; ++f) step_one(d, glm::vec3(0.0f), 0.0f);
  // The follicle holds the first segment as groomed; the rest hangs.
  EXPECT_LT(glm::length(d.position(0, 1) - d.goal(0, 1)), 1e-6f);
  for (int p = 2; p < 4; ++p) {
    const glm::vec3 e = d.position(0, p) - d.position(0, p - 1);
    EXPECT_GT(glm::dot(glm::normalize(e), glm::vec3(0, -1, 0)), 0.99f) << p;
    EXPECT_NEAR(glm::length(e), glm::length(d.goal(0, p) - d.goal(0, p - 1)), 1e-4f);
  }
  // The fitted rachis hangs too, rooted at the follicle and leaving it in the
  // groomed direction.
  const Cubic3 r = d.rachis(0);
  EXPECT_EQ(r[0], glm::vec3(0.0f));
  const Cubic3& target = d.target(0);
  EXPECT_GT(glm::dot(glm::normalize(r[1] - r[0]), glm::normalize(target[1] - target[0])), 0.9999f);
  const float free_length = glm::length(d.goal(0, 3) - d.goal(0, 2)) + glm::length(d.goal(0, 2) - d.goal(0, 1));
  EXPECT_LT(r[3].y, d.position(0, 1).y - 0.9f * free_length);
}

TEST(Dynamics, IntermediateStiffnessSagsByGravityOverSpring) {
  RachisDynamics d;
  for (int f = 0; f < 24 * 10; ++f) step_one(d, glm::vec3(0.0f), 0.5f);
  const float sag = d.goal(0, 3).y - d.position(0, 3).y;
  EXPECT_GT(sag, 0.02f);
  EXPECT_LT(sag, float(2 * 9.8 / RachisDynamics::goal_spring(0.5f)));
}

TEST(Dynamics, JerkStaysFiniteAndBounded) {
  const glm::vec3 far(100.0f, -100.0f, 100.0f);
  for (const float stiffness : {0.0f, 0.5f, 0.95f}) {
    RachisDynamics d, still;
    const float h = kDt / float(d.settings().substeps);
    float worst_after = 0.0f;
    for (int f = 0; f < 24 * 4; ++f) {
      const glm::vec3 root = f < 10 ? glm::vec3(0.0f) : far;
      step_one(d, root, stiffness);
      step_one(still, far, stiffness);
      ASSERT_TRUE(all_finite(d)) << f;
      // The root itself moves 100*sqrt(3) units in the one frame.
      const float root_speed = f == 10 ? glm::length(far) / kDt : 0.0f;
      for (int p = 1; p < 4; ++p) {
        const float seg = glm::length(d.goal(0, p) - d.goal(0, p - 1));
        const float speed = glm::length(d.velocity(0, p));
        EXPECT_LE(speed, root_speed + RachisDynamics::kMaxStepFraction * seg / h * 1.001f)
            << "frame " << f << " particle " << p;
        if (f > 10) worst_after = std::max(worst_after, speed);
        EXPECT_NEAR(glm::length(d.position(0, p) - d.position(0, p - 1)), seg, 1e-3f);
      }
      // The chain never leaves the reach of its root.
      EXPECT_LT(glm::length(d.position(0, 3) - d.position(0, 0)), 1.01f);
    }
    EXPECT_LT(worst_after, 40.0f) << stiffness;
    if (stiffness > 0.0f) {
      // Settled where a chain that never jerked rests.
      float gap = 0.0f;
      for (int p = 0; p < 4; ++p)
        gap = std::max(gap, glm::length(d.position(0, p) - still.position(0, p)));
      EXPECT_LT(gap, 1e-2f) << stiffness;
    }
  }
}

TEST(Dynamics, WindDeflectsAndIsDeterministic) {
  const auto run = [](float strength, float turbulence, std::uint64_t seed) {
    DynamicsSettings s;
    s.gravity = glm::vec3(0.0f);
    s.wind_direction = {0, 0, 2};  // normalised internally
    s.wind_strength = strength;
    s.wind_turbulence = turbulence;
    s.seed = seed;
    RachisDynamics d(s);
    std::vector<float> tip_z;
    for (int f = 0; f < 24 * 5; ++f) {
      step_one(d, glm::vec3(0.0f), 0.3f);
      tip_z.push_back(d.position(0, 3).z);
    }
    return tip_z;
  };
  const std::vector<float> calm = run(0.0f, 0.0f, 1), steady = run(5.0f, 0.0f, 1);
  const std::vector<float> gusty = run(5.0f, 1.0f, 1), gusty_again = run(5.0f, 1.0f, 1);
  const std::vector<float> other_seed = run(5.0f, 1.0f, 2);
  EXPECT_EQ(calm.back(), 0.0f);
  EXPECT_GT(steady.back(), 0.05f) << "the wind pushes the tip downwind";
  // Steady wind settles; gusts keep it moving.
  EXPECT_NEAR(steady[steady.size() - 1], steady[steady.size() - 2], 1e-4f);
  EXPECT_EQ(std::memcmp(gusty.data(), gusty_again.data(), gusty.size() * sizeof(float)), 0);
  EXPECT_NE(gusty, steady);
  EXPECT_NE(gusty, other_seed);
  float spread = 0.0f;
  for (std::size_t f = 48; f < gusty.size(); ++f)
    spread = std::max(spread, std::fabs(gusty[f] - steady[f]));
  EXPECT_GT(spread, 1e-3f);
}

TEST(Dynamics, TurbulenceIsSmoothAndBounded) {
  DynamicsSettings s;
  s.wind_strength = 2.0f;
  s.wind_turbulence = 0.5f;
  const RachisDynamics d(s);
  for (int i = 0; i < 100; ++i) {
    const glm::vec3 p(0.37f * float(i), -0.2f * float(i), 1.0f);
    const double t = 0.05 * i;
    const glm::vec3 w = d.wind(p, t);
    EXPECT_LE(glm::length(w - glm::vec3(2, 0, 0)), 2.0f * 0.5f * std::sqrt(3.0f) + 1e-5f);
    // Small moves in space and time change it little.
    EXPECT_LT(glm::length(d.wind(p + glm::vec3(1e-3f), t) - w), 1e-2f);
    EXPECT_LT(glm::length(d.wind(p, t + 1e-3) - w), 1e-2f);
  }
}

TEST(Dynamics, ChainsFollowTheirIds) {
  RachisDynamics d;
  d.step({1, 2}, {rachis_at({0, 0, 0}), rachis_at({5, 0, 0})}, {0.5f, 0.5f}, kDt);
  d.step({1, 2}, {rachis_at({0, 0, 1}), rachis_at({5, 0, 1})}, {0.5f, 0.5f}, kDt);
  const glm::vec3 tip2 = d.position(1, 3), vel2 = d.velocity(1, 3);
  // Reversed order, follicle 1 gone, follicle 3 new.
  RachisDynamics e = d;
  e.step({3, 2}, {rachis_at({9, 0, 0}), rachis_at({5, 0, 1})}, {0.5f, 0.5f}, kDt);
  d.step({2}, {rachis_at({5, 0, 1})}, {0.5f}, kDt);
  EXPECT_EQ(e.size(), 2u);
  EXPECT_EQ(e.find(1), RachisDynamics::npos);
  EXPECT_EQ(e.find(2), 1u);
  EXPECT_EQ(e.position(1, 3), d.position(0, 3));
  EXPECT_NE(e.position(1, 3), tip2);
  EXPECT_NE(vel2, glm::vec3(0.0f));
  EXPECT_EQ(e.position(0, 3), e.goal(0, 3)) << "a new follicle starts at rest";
}

TEST(Dynamics, DisabledPutsChainsOnTheirTargets) {
  DynamicsSettings s;
  s.enabled = false;
  RachisDynamics d(s);
  for (int f = 0; f < 30; ++f) {
    step_one(d, moving_root(f), 0.0f);
    EXPECT_EQ(d.position(0, 3), d.goal(0, 3));
  }
}

TEST(Dynamics, RachisRootIsExactlyTheFollicle) {
  for (const int particles : {2, 3, 4, 7}) {
    DynamicsSettings s;
    s.particles = particles;
    RachisDynamics d(s);
    for (int f = 0; f < 40; ++f) {
      const glm::vec3 root(0.1f * float(f), std::sin(0.4f * float(f)), 0.3f);
      step_one(d, root, 0.3f);
      const Cubic3 r = d.rachis(0);
      EXPECT_EQ(r[0], root);
      EXPECT_EQ(r[3], d.position(0, particles - 1));
      for (const glm::vec3& p : r) EXPECT_TRUE(std::isfinite(p.x + p.y + p.z));
    }
    // At rest the fit gives back the target.
    RachisDynamics rest(s);
    const Cubic3 t = rachis_at(glm::vec3(2, 3, 4));
    rest.step({1}, {t}, {0.5f}, kDt);
    const Cubic3 r = rest.rachis(0);
    for (int c = 0; c < 4; ++c) EXPECT_LT(glm::length(r[c] - t[c]), 1e-4f) << particles;
  }
}

TEST(Dynamics, RefusesBadInput) {
  RachisDynamics d;
  const Cubic3 t = rachis_at(glm::vec3(0.0f));
  EXPECT_THROW(d.step({1, 2}, {t}, {0.5f, 0.5f}, kDt), std::invalid_argument);
  EXPECT_THROW(d.step({1}, {t}, {}, kDt), std::invalid_argument);
  EXPECT_THROW(d.step({1, 1}, {t, t}, {0.5f, 0.5f}, kDt), std::invalid_argument);
  EXPECT_THROW(d.step({1}, {t}, {1.5f}, kDt), std::invalid_argument);
  EXPECT_THROW(d.step({1}, {t}, {std::nanf("")}, kDt), std::invalid_argument);
  EXPECT_THROW(d.step({1}, {t}, {0.5f}, 0.0f), std::invalid_argument);
  Cubic3 bad = t;
  bad[2].y = std::numeric_limits<float>::infinity();
  try {
    d.step({1, 9}, {t, bad}, {0.5f, 0.5f}, kDt);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("id 9"), std::string::npos) << e.what();
  }
  for (const auto& edit : std::vector<void (*)(DynamicsSettings&)>{
           [](DynamicsSettings& s) { s.particles = 1; },
           [](DynamicsSettings& s) { s.particles = 65; },
           [](DynamicsSettings& s) { s.substeps = 0; },
           [](DynamicsSettings& s) { s.damping = -0.1f; },
           [](DynamicsSettings& s) { s.frame_rate = 0.0f; },
           [](DynamicsSettings& s) { s.wind_strength = -1.0f; },
           [](DynamicsSettings& s) { s.gravity.x = std::nanf(""); }}) {
    DynamicsSettings s;
    edit(s);
    EXPECT_THROW(RachisDynamics{s}, std::invalid_argument);
  }
}

// ---- the state cache ----

std::string temp_path(const std::string& name) {
  return std::string(FEATHERS_BINARY_DIR) + "/test_dynamics_" + name + ".bin";
}

std::string read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

void write_all(const std::string& path, const std::string& data) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(data.data(), std::streamsize(data.size()));
}

std::uint64_t fnv1a(const std::string& d, std::size_t n) {
  std::uint64_t h = 0xCBF29CE484222325ull;
  for (std::size_t i = 0; i < n; ++i) {
    h ^= std::uint8_t(d[i]);
    h *= 0x100000001B3ull;
  }
  return h;
}

/// Rewrites the trailing checksum after an edit, so that deeper checks run.
std::string reseal(std::string d) {
  const std::uint64_t h = fnv1a(d, d.size() - 8);
  for (int b = 0; b < 8; ++b) d[d.size() - 8 + std::size_t(b)] = char((h >> (8 * b)) & 0xFF);
  return d;
}

RachisDynamics simulated(int frames) {
  DynamicsSettings s;
  s.wind_strength = 2.0f;
  s.wind_turbulence = 0.5f;
  s.seed = 99;
  RachisDynamics d(s);
  for (int f = 0; f < frames; ++f) {
    const float a = 0.4f * float(f);
    d.step({5, 6, 7},
           {rachis_at({std::sin(a), 0, 0}), rachis_at({2, std::cos(a), 0}), rachis_at({4, 0, a})},
           {0.2f, 0.5f, 0.8f}, kDt);
  }
  return d;
}

// Offsets in the cache format (see dynamics.h).
constexpr std::size_t kVersionOffset = 8, kParticlesOffset = 12, kCountOffset = 16,
                      kSubstepsOffset = 41, kHeaderBytes = 93;

TEST(DynamicsCache, SaveLoadRoundTripAndContinuation) {
  RachisDynamics a = simulated(12);
  a.set_frame(1012);
  const std::string path = temp_path("round_trip");
  save_dynamics(a, path);
  RachisDynamics b = load_dynamics(path);
  EXPECT_EQ(b.frame(), 1012);
  EXPECT_EQ(b.time(), a.time());
  EXPECT_EQ(b.settings().seed, 99u);
  EXPECT_EQ(b.settings().wind_turbulence, 0.5f);
  EXPECT_TRUE(identical(a, b));
  for (std::size_t i = 0; i < a.size(); ++i) {
    const Cubic3 ra = a.rachis(i), rb = b.rachis(i);
    EXPECT_EQ(std::memcmp(&ra, &rb, sizeof ra), 0);
    for (int p = 0; p < 4; ++p) EXPECT_EQ(a.goal(i, p), b.goal(i, p));
  }
  // Stepping the loaded state on matches the uninterrupted run.
  RachisDynamics full = simulated(20);
  for (int f = 12; f < 20; ++f) {
    const float an = 0.4f * float(f);
    b.step({5, 6, 7},
           {rachis_at({std::sin(an), 0, 0}), rachis_at({2, std::cos(an), 0}),
            rachis_at({4, 0, an})},
           {0.2f, 0.5f, 0.8f}, kDt);
  }
  EXPECT_TRUE(identical(full, b));
  EXPECT_EQ(b.frame(), 1020);
  // Saving again writes the same bytes.
  const std::string again = temp_path("round_trip_again");
  save_dynamics(load_dynamics(path), again);
  EXPECT_EQ(read_all(path), read_all(again));
  std::remove(path.c_str());
  std::remove(again.c_str());
}

TEST(DynamicsCache, EmptyStateRoundTrips) {
  const std::string path = temp_path("empty");
  save_dynamics(RachisDynamics(), path);
  const RachisDynamics d = load_dynamics(path);
  EXPECT_EQ(d.size(), 0u);
  EXPECT_EQ(read_all(path).size(), kHeaderBytes + 8);
  std::remove(path.c_str());
}

void expect_load_error(const std::string& path, const std::string& what) {
  try {
    load_dynamics(path);
    ADD_FAILURE() << "no error for " << what;
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(path), std::string::npos) << m;
    EXPECT_NE(m.find(what), std::string::npos) << m;
  }
}

TEST(DynamicsCache, EveryCorruptFileError) {
  const std::string good_path = temp_path("good");
  save_dynamics(simulated(5), good_path);
  const std::string good = read_all(good_path);
  ASSERT_GT(good.size(), kHeaderBytes + 8);
  const std::string path = temp_path("bad");

  expect_load_error(temp_path("does_not_exist"), "cannot open");

  write_all(path, "");
  expect_load_error(path, "bad magic");
  std::string d = good;
  d[0] = 'X';
  write_all(path, d);
  expect_load_error(path, "bad magic");

  write_all(path, good.substr(0, 40));
  expect_load_error(path, "truncated header");

  d = good;
  d[kVersionOffset] = 2;
  write_all(path, d);
  expect_load_error(path, "version 2, expected 1");

  d = good;
  d[kParticlesOffset] = 1;
  write_all(path, d);
  expect_load_error(path, "particles 1");

  d = good;
  d[kCountOffset + 3] = 0x10;  // 268435459 chains
  write_all(path, d);
  expect_load_error(path, "truncated");

  for (const std::size_t cut : {good.size() - 1, good.size() - 9, kHeaderBytes + 20}) {
    write_all(path, good.substr(0, cut));
    expect_load_error(path, "truncated");
  }

  write_all(path, good + "xyz");
  expect_load_error(path, "3 trailing bytes");

  d = good;
  d[kHeaderBytes + 30] ^= 0x01;
  write_all(path, d);
  expect_load_error(path, "checksum mismatch");

  // Invalid settings under a valid checksum: substeps 0.
  d = good;
  for (int b = 0; b < 4; ++b) d[kSubstepsOffset + std::size_t(b)] = 0;
  write_all(path, reseal(d));
  expect_load_error(path, "invalid settings");

  // A NaN position under a valid checksum.
  d = good;
  const float nan = std::nanf("");
  std::memcpy(&d[kHeaderBytes + 8 + 48 + 4], &nan, 4);
  write_all(path, reseal(d));
  expect_load_error(path, "non-finite value in chain 0 (id 5)");

  // Two chains with one id under a valid checksum.
  d = good;
  const std::size_t chain = 8 + 48 + 4 * 24;
  std::memcpy(&d[kHeaderBytes + chain], &d[kHeaderBytes], 8);
  write_all(path, reseal(d));
  expect_load_error(path, "duplicate id 5");

  std::remove(path.c_str());
  std::remove(good_path.c_str());
}

TEST(DynamicsCache, SaveNamesTheFileOnFailure) {
  const std::string path = std::string(FEATHERS_BINARY_DIR) + "/no/such/folder/state.bin";
  try {
    save_dynamics(RachisDynamics(), path);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no/such/folder"), std::string::npos) << e.what();
  }
}

// ---- temporal coherence ----

glm::vec3 rotated_about_y(float degrees) {
  const float a = degrees * kPi / 180.0f;
  // Turning +x toward -z is positive about +y (right-handed).
  return {std::cos(a), 0.0f, -std::sin(a)};
}

float signed_turn_about_y(const glm::vec3& from, const glm::vec3& to) {
  return std::atan2(glm::dot(glm::cross(from, to), glm::vec3(0, 1, 0)), glm::dot(from, to)) *
         180.0f / kPi;
}

TEST(CoherentTangent, LimitsTheTurn) {
  const glm::vec3 n(0, 1, 0), prev(1, 0, 0);
  for (const float turn : {-170.0f, -30.0f, -10.5f, 10.5f, 30.0f, 90.0f, 170.0f}) {
    const glm::vec3 r = coherent_tangent(prev, rotated_about_y(turn), n, 10.0f);
    EXPECT_NEAR(glm::length(r), 1.0f, 1e-6f);
    EXPECT_NEAR(glm::dot(r, n), 0.0f, 1e-6f);
    EXPECT_NEAR(signed_turn_about_y(prev, r), turn > 0 ? 10.0f : -10.0f, 1e-3f) << turn;
  }
}

TEST(CoherentTangent, SmallTurnsPassThrough) {
  const glm::vec3 n(0, 1, 0), prev(1, 0, 0);
  for (const float turn : {0.0f, 3.0f, -9.9f}) {
    const glm::vec3 t = rotated_about_y(turn);
    const glm::vec3 r = coherent_tangent(prev, t, n, 10.0f);
    EXPECT_LT(glm::length(r - t), 1e-6f) << turn;
  }
  // No limit at 180 degrees.
  const glm::vec3 back = rotated_about_y(179.0f);
  EXPECT_LT(glm::length(coherent_tangent(prev, back, n, 180.0f) - back), 1e-6f);
  // Zero limit keeps the previous tangent.
  EXPECT_LT(glm::length(coherent_tangent(prev, rotated_about_y(40.0f), n, 0.0f) - prev), 1e-6f);
}

TEST(CoherentTangent, ProjectsAndHandlesDegenerateInput) {
  const glm::vec3 n(0, 1, 0);
  // Tilted inputs are projected into the tangent plane first.
  const glm::vec3 r = coherent_tangent({2, 0.5f, 0}, {0.3f, 3, -0.3f}, n, 90.0f);
  EXPECT_LT(glm::length(r - glm::normalize(glm::vec3(1, 0, -1))), 1e-5f);
  // Previous along the normal or zero: the projected tangent.
  EXPECT_LT(glm::length(coherent_tangent({0, 1, 0}, {3, 0, 0}, n, 5.0f) - glm::vec3(1, 0, 0)),
            1e-6f);
  EXPECT_LT(glm::length(coherent_tangent({0, 0, 0}, {0, 0, 2}, n, 5.0f) - glm::vec3(0, 0, 1)),
            1e-6f);
  // Tangent degenerate: the projected previous one.
  EXPECT_LT(glm::length(coherent_tangent({0, 0, 2}, {0, 5, 0}, n, 5.0f) - glm::vec3(0, 0, 1)),
            1e-6f);
  EXPECT_THROW(coherent_tangent({1, 0, 0}, {0, 0, 1}, n, -1.0f), std::invalid_argument);
  EXPECT_THROW(coherent_tangent({1, 0, 0}, {0, 0, 1}, n, std::nanf("")), std::invalid_argument);
}

TEST(CoherentTangent, StopsAFlick) {
  // A tangent that flips by 180 degrees for one frame turns at most the
  // limit per frame and comes back.
  const glm::vec3 n(0, 0, 1);
  glm::vec3 t(1, 0, 0);
  const std::vector<glm::vec3> raw = {{1, 0, 0}, {1, 0, 0}, {-1, 0.01f, 0}, {1, 0, 0}, {1, 0, 0}};
  for (const glm::vec3& r : raw) {
    const glm::vec3 next = coherent_tangent(t, r, n, 15.0f);
    EXPECT_LE(std::acos(std::min(1.0f, glm::dot(next, t))) * 180.0f / kPi, 15.0f + 1e-3f);
    t = next;
  }
  EXPECT_LT(glm::length(t - glm::vec3(1, 0, 0)), 1e-5f);
}

TEST(DegreesBetween, AnyLengthsSmallAndLargeAngles) {
  EXPECT_FLOAT_EQ(degrees_between({1, 0, 0}, {0, 3, 0}), 90.0f);
  EXPECT_FLOAT_EQ(degrees_between({2, 0, 0}, {-0.5f, 0, 0}), 180.0f);
  EXPECT_FLOAT_EQ(degrees_between({1, 1, 0}, {5, 5, 0}), 0.0f);
  EXPECT_NEAR(degrees_between({1, 0, 0}, {1, 1e-4f, 0}), 1e-4 * 180.0 / 3.14159265358979, 1e-7);
  EXPECT_EQ(degrees_between({0, 0, 0}, {1, 0, 0}), 0.0f);
}

TEST(MaxTwistDegreesBetween, HandCases) {
  const glm::vec3 o(0.0f);
  const Cubic3 x = {o, {1, 0, 0}, {2, 0, 0}, {3, 0, 0}};
  const Cubic3 y = {o, {0, 1, 0}, {0, 2, 0}, {0, 3, 0}};
  const glm::vec3 up_y(0, 1, 0), up_z(0, 0, 1), up_mx(-1, 0, 0);
  EXPECT_EQ(max_twist_degrees_between(std::vector<Cubic3>{}, std::vector<glm::vec3>{},
                                      std::vector<Cubic3>{}, std::vector<glm::vec3>{}),
            0.0f);
  // The same frame: no twist.
  EXPECT_EQ(max_twist_degrees_between({x}, {up_y}, {x}, {up_y}), 0.0f);
  // A swing of 90 degrees in the plane of the up vector carries the up
  // vector with it (+y becomes -x): no twist.
  EXPECT_NEAR(max_twist_degrees_between({x}, {up_y}, {y}, {up_mx}), 0.0f, 1e-4f);
  // A swing that keeps the up vector (about +y, x to -z... here x to y with
  // up z) is no twist either: z is perpendicular to both.
  EXPECT_NEAR(max_twist_degrees_between({x}, {up_z}, {y}, {up_z}), 0.0f, 1e-4f);
  // A roll about the rachis of 90 degrees (up +y to +z, rachis along x).
  EXPECT_NEAR(max_twist_degrees_between({x}, {up_y}, {x}, {up_z}), 90.0f, 1e-4f);
  // A roll of 30 degrees, the largest of several.
  const float c = std::cos(kPi / 6), s = std::sin(kPi / 6);
  EXPECT_NEAR(max_twist_degrees_between({x, x}, {up_y, up_y}, {x, x}, {up_y, {0, c, s}}), 30.0f,
              1e-3f);
  // Swing and roll together: the swing is taken out.
  EXPECT_NEAR(max_twist_degrees_between({x}, {up_y}, {y}, {up_z}), 90.0f, 1e-3f);
  EXPECT_THROW(max_twist_degrees_between({x}, std::vector<glm::vec3>{}, {x}, {up_y}),
               std::invalid_argument);
}

TEST(MaxTurnDegreesBetween, HandCases) {
  EXPECT_EQ(max_turn_degrees_between({}, {}), 0.0f);
  const Cubic3 a = rachis_at(glm::vec3(0.0f));
  EXPECT_EQ(max_turn_degrees_between({a}, {a}), 0.0f);
  // Translated: the same direction.
  EXPECT_NEAR(max_turn_degrees_between({a}, {rachis_at({5, 5, 5})}), 0.0f, 1e-3f);
  const glm::vec3 o(0.0f);
  const Cubic3 x = {o, {1, 0, 0}, {2, 0, 0}, {3, 0, 0}};
  const Cubic3 y = {o, {0, 1, 0}, {0, 2, 0}, {0, 3, 0}};
  const Cubic3 mx = {o, {-1, 0, 0}, {-2, 0, 0}, {-3, 0, 0}};
  const Cubic3 d45 = {o, {1, 1, 0}, {2, 2, 0}, {3, 3, 0}};
  const Cubic3 d30 = {o, {std::cos(kPi / 6), std::sin(kPi / 6), 0}, {0, 5, 0}, {1, 9, 0}};
  EXPECT_NEAR(max_turn_degrees_between({x}, {y}), 90.0f, 1e-4f);
  EXPECT_NEAR(max_turn_degrees_between({x}, {mx}), 180.0f, 1e-4f);
  EXPECT_NEAR(max_turn_degrees_between({x}, {d30}), 30.0f, 1e-3f);
  EXPECT_NEAR(max_turn_degrees_between({x, x, x}, {x, d45, d30}), 45.0f, 1e-3f);
  EXPECT_NEAR(max_turn_degrees_between({x, y}, {x, d45}), 45.0f, 1e-3f);
  // Only the root direction counts, not the rest of the curve.
  const Cubic3 bent = {o, {1, 0, 0}, {1, 3, 0}, {0, 4, 0}};
  EXPECT_NEAR(max_turn_degrees_between({x}, {bent}), 0.0f, 1e-4f);
  // A root with a coincident first handle uses the next control point.
  const Cubic3 knot = {o, o, {0, 2, 0}, {0, 3, 0}};
  EXPECT_NEAR(max_turn_degrees_between({x}, {knot}), 90.0f, 1e-3f);
  EXPECT_THROW(max_turn_degrees_between({x}, {}), std::invalid_argument);
}

}  // namespace
