// Shared test fixtures: deterministic random numbers and random feathers.
//
// Everything here is generated from the integers of a seeded std::mt19937
// with our own conversions to floats, so that a seed gives the same feathers
// with every standard library (std::uniform_real_distribution does not).
#pragma once

#include "feathers/core/bezier.h"
#include "feathers/core/expand.h"
#include "feathers/core/feather.h"
#include "feathers/core/vane.h"

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

namespace feathers {
namespace test {

/// Uniform in [0, 1): the top 24 bits of one engine output.
inline float uniform01(std::mt19937& rng) {
  return float(std::uint32_t(rng()) >> 8) * (1.0f / 16777216.0f);
}

/// Uniform in [lo, hi).
inline float uniform(std::mt19937& rng, float lo, float hi) {
  return lo + (hi - lo) * uniform01(rng);
}

/// Uniform in [lo, hi), in double precision (53 bits from two outputs).
inline double uniform_double(std::mt19937& rng, double lo, double hi) {
  const std::uint64_t a = std::uint32_t(rng()) >> 5;  // 27 bits
  const std::uint64_t b = std::uint32_t(rng()) >> 6;  // 26 bits
  const double u = double((a << 26) | b) * (1.0 / 9007199254740992.0);
  return lo + (hi - lo) * u;
}

/// Uniform integer in [lo, hi] (hi - lo < 2^32; a negligible modulo bias).
inline int uniform_int(std::mt19937& rng, int lo, int hi) {
  const std::uint64_t span = std::uint64_t(std::int64_t(hi) - std::int64_t(lo)) + 1u;
  return int(std::int64_t(lo) + std::int64_t(std::uint64_t(std::uint32_t(rng())) % span));
}

/// A 64-bit value from two engine outputs.
inline std::uint64_t uniform_u64(std::mt19937& rng) {
  const std::uint64_t hi = std::uint32_t(rng());
  const std::uint64_t lo = std::uint32_t(rng());
  return (hi << 32) | lo;
}

inline bool coin(std::mt19937& rng) { return (std::uint32_t(rng()) >> 31) != 0u; }

/// A point uniform in the box [-r, r]^3 (components drawn x, y, z in order).
inline glm::vec3 random_point(std::mt19937& rng, float r) {
  const float x = uniform(rng, -r, r);
  const float y = uniform(rng, -r, r);
  const float z = uniform(rng, -r, r);
  return {x, y, z};
}

/// A unit vector, uniform on the sphere (rejection from the cube).
inline glm::vec3 random_unit(std::mt19937& rng) {
  for (;;) {
    const glm::vec3 p = random_point(rng, 1.0f);
    const float l2 = glm::dot(p, p);
    if (l2 > 1e-4f && l2 <= 1.0f) return p * (1.0f / std::sqrt(l2));
  }
}

/// A unit vector perpendicular to the unit vector n.
inline glm::vec3 random_perpendicular(std::mt19937& rng, const glm::vec3& n) {
  for (;;) {
    const glm::vec3 v = random_unit(rng);
    const glm::vec3 p = v - glm::dot(v, n) * n;
    const float l2 = glm::dot(p, p);
    if (l2 > 1e-3f) return p * (1.0f / std::sqrt(l2));
  }
}

/// A random cubic with CVs in [-r, r]^3.
inline Cubic3 random_cubic(std::mt19937& rng, float r) {
  Cubic3 c;
  for (auto& p : c) p = random_point(rng, r);
  return c;
}

/// count strictly increasing parameters in [0, 1], at least `gap` apart.
inline std::array<float, Limits::kMaxControlBarbs> random_params(std::mt19937& rng, int count) {
  std::array<float, Limits::kMaxControlBarbs> t{};
  const float first = coin(rng) ? 0.0f : uniform(rng, 0.0f, 0.4f);
  const float last = coin(rng) ? 1.0f : uniform(rng, 0.6f, 1.0f);
  // Random positive gaps normalised to span [first, last].
  float gaps[Limits::kMaxControlBarbs];
  float total = 0.0f;
  for (int k = 1; k < count; ++k) {
    gaps[k] = uniform(rng, 0.2f, 1.0f);
    total += gaps[k];
  }
  t[0] = first;
  float acc = 0.0f;
  for (int k = 1; k < count; ++k) {
    acc += gaps[k];
    t[std::size_t(k)] = k == count - 1 ? last : first + (last - first) * (acc / total);
  }
  return t;
}

/// A VaneShape perturbed at random from the default, with `count` control
/// barbs at random parameters.
inline VaneShape random_vane_shape(std::mt19937& rng, int count) {
  VaneShape v;
  v.count = count;
  v.t = random_params(rng, count);
  for (int k = 0; k < count; ++k) {
    const std::size_t i = std::size_t(k);
    v.length[i] = uniform(rng, 0.02f, 0.4f);
    v.angle[i] = uniform(rng, 5.0f, 85.0f);
    v.curl[i] = uniform(rng, -10.0f, 35.0f);
    v.lift[i] = uniform(rng, -10.0f, 10.0f);
  }
  v.side_scale[0] = uniform(rng, 0.5f, 1.5f);
  v.side_scale[1] = uniform(rng, 0.5f, 1.5f);
  return v;
}

/// Builds the control barbs of both sides of pose, each side from its own shape.
inline void build_sides(const VaneShape& left, const VaneShape& right, FeatherPose& pose) {
  FeatherPose l = pose, r = pose;
  build_vane(left, l);
  build_vane(right, r);
  pose.barbs[kLeft] = l.barbs[kLeft];
  pose.barbs[kRight] = r.barbs[kRight];
}

/// A random bent and twisted rachis of chord length in [0.5, 10], with its
/// root anywhere in [-100, 100]^3.
inline Cubic3 random_rachis(std::mt19937& rng) {
  const glm::vec3 root = random_point(rng, 100.0f);
  const glm::vec3 dir = random_unit(rng);
  const float length = uniform(rng, 0.5f, 10.0f);
  const glm::vec3 a = random_perpendicular(rng, dir);
  const glm::vec3 b = glm::cross(dir, a);
  Cubic3 c;
  c[0] = root;
  for (int j = 1; j < 4; ++j) {
    const float along = float(j) / 3.0f + uniform(rng, -0.08f, 0.08f);
    const float bend = uniform(rng, -0.3f, 0.3f);
    const float twist = uniform(rng, -0.3f, 0.3f);
    c[std::size_t(j)] = root + length * (along * dir + bend * a + twist * b);
  }
  return c;
}

/// A valid random feather with `samples` motion poses (see the file comment).
inline Feather random_feather(std::mt19937& rng, std::uint64_t id, int samples) {
  Feather f;
  f.id = id;
  FeatherPose base;
  base.rachis = random_rachis(rng);
  {
    // Skin normal roughly perpendicular to the rachis at the root.
    const glm::vec3 t0 = glm::normalize(base.rachis[3] - base.rachis[0]);
    const glm::vec3 n = random_perpendicular(rng, t0);
    const float tilt = uniform(rng, -0.5f, 0.5f);
    base.skin_normal = glm::normalize(n + tilt * t0);
  }
  const VaneShape left = random_vane_shape(rng, uniform_int(rng, 2, Limits::kMaxControlBarbs));
  const VaneShape right = random_vane_shape(rng, uniform_int(rng, 2, Limits::kMaxControlBarbs));
  f.params[kLeft] = vane_params(left);
  f.params[kRight] = vane_params(right);

  const float chord = glm::length(base.rachis[3] - base.rachis[0]);
  f.barb_width_root = chord * uniform(rng, 0.0005f, 0.01f);
  f.barb_width_tip = f.barb_width_root * uniform(rng, 0.0f, 1.0f);
  f.rachis_width_root = chord * uniform(rng, 0.002f, 0.03f);
  f.rachis_width_tip = f.rachis_width_root * uniform(rng, 0.0f, 1.0f);
  {
    const float r = uniform01(rng);
    const float g = uniform01(rng);
    const float b = uniform01(rng);
    f.color = glm::vec3(r, g, b);
  }

  // Density: the longer vane gets 2 .. 300 barbs (the other at least 2).
  float vane = 0.0f;
  for (int s = 0; s < 2; ++s) {
    const ControlParams& p = f.params[std::size_t(s)];
    vane = std::max(vane, bezier_arc_length(base.rachis, p.t[0], p.t[std::size_t(p.count - 1)]));
  }
  const float target = float(uniform_int(rng, 2, 300));
  f.barb_density = target / vane;

  f.poses.reserve(std::size_t(samples));
  for (int i = 0; i < samples; ++i) {
    FeatherPose pose = base;
    if (i > 0) {
      const FeatherPose& prev = f.poses.back();
      const glm::vec3 move = random_point(rng, 0.05f * chord);
      for (std::size_t j = 0; j < 4; ++j)
        pose.rachis[j] = prev.rachis[j] + move + random_point(rng, 0.01f * chord);
      pose.skin_normal = glm::normalize(prev.skin_normal + random_point(rng, 0.05f));
    }
    build_sides(left, right, pose);
    f.poses.push_back(pose);
  }
  return f;
}

/// A valid random set of `feathers` random feathers with `samples` motion
/// samples: increasing times, random ribbons, lod in [0.25, 4].
inline FeatherSet random_set(std::mt19937& rng, int feathers, int samples) {
  FeatherSet s;
  s.times.clear();
  float t = uniform(rng, -1.0f, 1.0f);
  for (int i = 0; i < samples; ++i) {
    s.times.push_back(t);
    t += uniform(rng, 0.01f, 0.5f);
  }
  s.ribbons = coin(rng);
  s.lod = 0.25f * std::exp2(uniform(rng, 0.0f, 4.0f));
  s.feathers.reserve(std::size_t(feathers));
  for (int i = 0; i < feathers; ++i) {
    const std::uint64_t id = uniform_u64(rng);
    s.feathers.push_back(random_feather(rng, id, samples));
  }
  return s;
}

/// Gives s 1 .. 5 random pattern file paths (printable bytes and spaces, 1
/// .. 300 bytes; sometimes one of the longest allowed) and each feather a
/// random pattern index, -1 included.
inline void add_random_patterns(std::mt19937& rng, FeatherSet& s) {
  const int n = uniform_int(rng, 1, 5);
  s.patterns.clear();
  for (int i = 0; i < n; ++i) {
    const int length = i == 0 && coin(rng) ? Limits::kMaxPatternPathLength
                                           : uniform_int(rng, 1, 300);
    std::string path;
    for (int k = 0; k < length; ++k)
      path.push_back(coin(rng) && coin(rng) ? ' ' : char(uniform_int(rng, 0x21, 0x7e)));
    s.patterns.push_back(path);
  }
  for (Feather& f : s.feathers) f.pattern = std::int32_t(uniform_int(rng, -1, n - 1));
}

}  // namespace test
}  // namespace feathers
