// Writes the example creature: a small bird (an ellipsoidal body tapering to
// a tail, a neck, a head with a short beak and two folded wings), animated
// over 48 frames, the maps that groom it and the groom that names them.
//
//   feather-example-bird -o examples
//
// writes examples/bird/bird.obj (the rest mesh, frame 1), bird/bird.pc2,
// maps/{length,density,flight,bare,layer,color}.exr, patterns/flight_bars.json,
// bird.groom.json and bird_closeup.groom.json (the same groom, its camera up
// close on the back and the wing). Nothing is random: every run writes the
// same files.
//
// The bird faces +x with +y up and its wings at +z and -z; the body is about
// one unit long. Every part is an ellipse swept along a spline spine and
// closed at both ends; parts overlap where they meet. Faces are wound
// counter-clockwise seen from outside. Each part has its own rectangle of UV
// space, in which u runs along the spine (head toward tail, shoulder toward
// wing tip) and v once around it, so that polar 0 lays feathers back along
// the body. The maps are painted per texel from the point of the rest
// surface that the texel maps to.
//
// The animation is linear-blend skinning of a small skeleton: the body bobs,
// five joints along the neck share a twist of up to 70 degrees (the head
// turns left and right) and a little bend, and each wing swings out and lifts
// at its shoulder, creasing the skin there; at frame 31 the wings flick up 80
// degrees in one frame and settle back over five.
//
// Five feather systems of three kinds share the maps: "contour" (body, neck,
// head and the wings' coverts: density.exr red, length.exr red), "down" (a
// soft layer where the body would show: density green, length blue), and
// the flight feathers, "tail" (density blue) and one system per wing
// ("wing_z+", "wing_z-": flight.exr red and green, length.exr green), whose
// vanes are narrow on the leading edge. The beak and the eyes are bare
// (bare.exr). Each system has a layer (the contour feathers' painted in
// layer.exr), so that where kinds meet the flight feathers lie over the
// body's feathers and the wing's coverts over the flight feathers' roots.
// Every solver is on.
#include "feathers/core/version.h"
#include "feathers/io/cache.h"
#include "feathers/io/groom.h"
#include "feathers/io/mesh.h"
#include "feathers/io/output_file.h"
#include "feathers/io/texture_map.h"
#include "feathers/pattern/tools.h"
#include "feathers/solvers/placement.h"

#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/mat4x4.hpp>
#include <glm/vec4.hpp>
#include <glm/vector_relational.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <functional>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

constexpr float kPi = 3.14159265358979323846f;
constexpr float kTwoPi = 2.0f * kPi;
constexpr int kFrames = 48;
constexpr int kMapSize = 256;

float radians(float degrees) { return degrees * kPi / 180.0f; }

float smoothstep(float e0, float e1, float x) {
  const float t = std::clamp((x - e0) / (e1 - e0), 0.0f, 1.0f);
  return t * t * (3.0f - 2.0f * t);
}

float mix(float a, float b, float t) { return a + (b - a) * t; }
glm::vec3 mix(const glm::vec3& a, const glm::vec3& b, float t) { return a + (b - a) * t; }

/// A narrow band of width w about c: 1 inside w/2, 0 beyond w.
float band(float x, float c, float w) { return 1.0f - smoothstep(0.5f * w, w, std::fabs(x - c)); }

/// Interpolates (s, value) knots, s increasing, with a smoothstep between
/// neighbours (C1, flat at the knots); constant beyond the ends.
float knots(const std::vector<glm::vec2>& k, float s) {
  if (s <= k.front().x) return k.front().y;
  for (std::size_t i = 1; i < k.size(); ++i)
    if (s <= k[i].x) return mix(k[i - 1].y, k[i].y, smoothstep(k[i - 1].x, k[i].x, s));
  return k.back().y;
}

/// Rounds the ends of a profile: a quarter ellipse over the first s0 and the
/// last s1 of the spine, 1 between; 0 at s = 0 and s = 1.
float cap(float s, float s0, float s1) {
  float c = 1.0f;
  if (s < s0) c = std::sqrt(std::max(0.0f, 1.0f - (1.0f - s / s0) * (1.0f - s / s0)));
  if (s > 1.0f - s1) {
    const float x = 1.0f - (1.0f - s) / s1;
    c = std::min(c, std::sqrt(std::max(0.0f, 1.0f - x * x)));
  }
  return c;
}

/// A smooth maximum of non-negative values that stays 0 where both are 0.
float soft_max(float a, float b) {
  return std::pow(std::pow(a, 6.0f) + std::pow(b, 6.0f), 1.0f / 6.0f);
}

/// Value noise in [0, 1] on a unit lattice, smooth and deterministic.
float lattice(int x, int y, int z) {
  std::uint32_t h = std::uint32_t(x) * 0x8da6b343u ^ std::uint32_t(y) * 0xd8163841u ^
                    std::uint32_t(z) * 0xcb1ab31fu;
  h ^= h >> 15;
  h *= 0x2c1b3c6du;
  h ^= h >> 12;
  h *= 0x297a2d39u;
  h ^= h >> 15;
  return float(h & 0xffffffu) / float(0xffffff);
}

float noise(const glm::vec3& p) {
  const glm::vec3 f(std::floor(p.x), std::floor(p.y), std::floor(p.z));
  const int x = int(f.x), y = int(f.y), z = int(f.z);
  glm::vec3 t = p - f;
  t = t * t * (3.0f - 2.0f * t);
  float v[2][2];
  for (int j = 0; j < 2; ++j)
    for (int k = 0; k < 2; ++k)
      v[j][k] = mix(lattice(x, y + j, z + k), lattice(x + 1, y + j, z + k), t.x);
  return mix(mix(v[0][0], v[1][0], t.y), mix(v[0][1], v[1][1], t.y), t.z);
}

// ---------------------------------------------------------------------------
// Spines and swept parts

/// A point of a spine and its rotation-minimising frame: tangent, up, and
/// side = tangent x up.
struct SpineFrame {
  glm::vec3 p{0.0f}, t{1.0f, 0.0f, 0.0f}, u{0.0f, 1.0f, 0.0f}, side{0.0f, 0.0f, 1.0f};
};

/// A Catmull-Rom spline through control points, parameterised by arc-length
/// fraction s in [0, 1], with a rotation-minimising frame that starts with
/// `up` (made perpendicular to the first tangent).
class Spine {
 public:
  static constexpr int kSamples = 1025;

  Spine() = default;
  Spine(const std::vector<glm::vec3>& cvs, const glm::vec3& up) {
    const int n = int(cvs.size());
    auto cv = [&](int i) {
      if (i < 0) return 2.0f * cvs[0] - cvs[1];
      if (i >= n) return 2.0f * cvs[std::size_t(n - 1)] - cvs[std::size_t(n - 2)];
      return cvs[std::size_t(i)];
    };
    std::vector<glm::vec3> dense;
    for (int seg = 0; seg + 1 < n; ++seg) {
      const glm::vec3 p0 = cv(seg - 1), p1 = cv(seg), p2 = cv(seg + 1), p3 = cv(seg + 2);
      for (int k = 0; k < 64; ++k) {
        const float t = float(k) / 64.0f, t2 = t * t, t3 = t2 * t;
        dense.push_back(0.5f * (2.0f * p1 + (p2 - p0) * t + (2.0f * p0 - 5.0f * p1 + 4.0f * p2 - p3) * t2 +
                                (3.0f * p1 - p0 - 3.0f * p2 + p3) * t3));
      }
    }
    dense.push_back(cvs.back());
    std::vector<float> arc(dense.size(), 0.0f);
    for (std::size_t i = 1; i < dense.size(); ++i) arc[i] = arc[i - 1] + glm::distance(dense[i - 1], dense[i]);
    length_ = arc.back();

    frames_.resize(kSamples);
    std::size_t j = 0;
    for (int k = 0; k < kSamples; ++k) {
      const float target = length_ * float(k) / float(kSamples - 1);
      while (j + 2 < dense.size() && arc[j + 1] < target) ++j;
      const float f = std::clamp((target - arc[j]) / (arc[j + 1] - arc[j]), 0.0f, 1.0f);
      frames_[std::size_t(k)].p = mix(dense[j], dense[j + 1], f);
    }
    for (int k = 0; k < kSamples; ++k) {
      const int a = std::max(k - 1, 0), b = std::min(k + 1, kSamples - 1);
      frames_[std::size_t(k)].t = glm::normalize(frames_[std::size_t(b)].p - frames_[std::size_t(a)].p);
    }
    // Double reflection (Wang, Juettler, Zheng and Liu 2008).
    SpineFrame& first = frames_[0];
    first.u = glm::normalize(up - glm::dot(up, first.t) * first.t);
    for (std::size_t k = 0; k + 1 < frames_.size(); ++k) {
      const SpineFrame& a = frames_[k];
      SpineFrame& b = frames_[k + 1];
      const glm::vec3 v1 = b.p - a.p;
      const float c1 = glm::dot(v1, v1);
      const glm::vec3 ul = a.u - (2.0f / c1) * glm::dot(v1, a.u) * v1;
      const glm::vec3 tl = a.t - (2.0f / c1) * glm::dot(v1, a.t) * v1;
      const glm::vec3 v2 = b.t - tl;
      const float c2 = glm::dot(v2, v2);
      glm::vec3 u = c2 > 1e-12f ? ul - (2.0f / c2) * glm::dot(v2, ul) * v2 : ul;
      b.u = glm::normalize(u - glm::dot(u, b.t) * b.t);
    }
    for (SpineFrame& f : frames_) f.side = glm::cross(f.t, f.u);
  }

  float length() const { return length_; }

  SpineFrame at(float s) const {
    const float x = std::clamp(s, 0.0f, 1.0f) * float(kSamples - 1);
    const int i = std::min(int(x), kSamples - 2);
    const float f = x - float(i);
    const SpineFrame& a = frames_[std::size_t(i)];
    const SpineFrame& b = frames_[std::size_t(i + 1)];
    SpineFrame r;
    r.p = mix(a.p, b.p, f);
    r.t = glm::normalize(mix(a.t, b.t, f));
    const glm::vec3 u = mix(a.u, b.u, f);
    r.u = glm::normalize(u - glm::dot(u, r.t) * r.t);
    r.side = glm::cross(r.t, r.u);
    return r;
  }

 private:
  std::vector<SpineFrame> frames_;
  float length_ = 0.0f;
};

/// A closed part: at spine parameter s, an ellipse with semi-axes radii(s)
/// (along side, along up), optionally bent along side ("camber", as a
/// fraction of the up radius) so that a flat wing can hug the body. At angle
/// theta the point is p + (a sin + camber b cos^2) side - b cos up: theta 0
/// is the -up side, where the UV seam is.
struct Part {
  std::string name;
  Spine spine;
  std::function<glm::vec2(float)> radii;  ///< zero at s = 0 and s = 1
  float camber = 0.0f;
  int rings = 8;      ///< rings of vertices between the two poles
  int segments = 8;   ///< vertices per ring
  glm::vec4 chart{0.0f, 0.0f, 1.0f, 1.0f};  ///< u0, v0, u1, v1

  /// Builds the tables: s at uniform fractions of the meridian's length (so
  /// that rings, and u, are evenly spaced over the rounded ends too), and
  /// samples for the inside test.
  void finish() {
    constexpr int kDense = 4096;
    std::vector<float> arc(kDense + 1, 0.0f);
    glm::vec2 prev(0.0f, mean_radius(0.0f));
    for (int k = 1; k <= kDense; ++k) {
      const float s = float(k) / float(kDense);
      const glm::vec2 cur(s * spine.length(), mean_radius(s));
      arc[std::size_t(k)] = arc[std::size_t(k - 1)] + glm::distance(prev, cur);
      prev = cur;
    }
    constexpr int kTable = 1025;
    s_of_m_.resize(kTable);
    std::size_t j = 0;
    for (int k = 0; k < kTable; ++k) {
      const float target = arc.back() * float(k) / float(kTable - 1);
      while (j + 2 < arc.size() && arc[j + 1] < target) ++j;
      const float f = std::clamp((target - arc[j]) / (arc[j + 1] - arc[j]), 0.0f, 1.0f);
      s_of_m_[std::size_t(k)] = (float(j) + f) / float(kDense);
    }
    s_of_m_.front() = 0.0f;
    s_of_m_.back() = 1.0f;

    constexpr int kInside = 384;
    inside_.clear();
    lo_ = glm::vec3(1e9f);
    hi_ = glm::vec3(-1e9f);
    for (int k = 0; k < kInside; ++k) {
      const float s = (float(k) + 0.5f) / float(kInside);
      inside_.push_back({spine.at(s), radii(s)});
    }
    for (int k = 0; k <= 64; ++k)
      for (int m = 0; m < 32; ++m) {
        const glm::vec3 p = point(float(k) / 64.0f, kTwoPi * float(m) / 32.0f);
        lo_ = glm::min(lo_, p);
        hi_ = glm::max(hi_, p);
      }
    slab_ = 0.51f * spine.length() / float(kInside);
  }

  float mean_radius(float s) const {
    const glm::vec2 r = radii(s);
    return 0.5f * (r.x + r.y);
  }

  /// s at meridian fraction m in [0, 1].
  float s_at(float m) const {
    const float x = std::clamp(m, 0.0f, 1.0f) * float(s_of_m_.size() - 1);
    const int i = std::min(int(x), int(s_of_m_.size()) - 2);
    return mix(s_of_m_[std::size_t(i)], s_of_m_[std::size_t(i + 1)], x - float(i));
  }

  glm::vec3 point(float s, float theta) const {
    const SpineFrame f = spine.at(s);
    const glm::vec2 r = radii(s);
    const float c = std::cos(theta), sn = std::sin(theta);
    return f.p + (r.x * sn + camber * r.y * c * c) * f.side - r.y * c * f.u;
  }

  /// Outward unit normal (the rest surface), by central differences.
  glm::vec3 normal(float s, float theta) const {
    const float sc = std::clamp(s, 2e-3f, 1.0f - 2e-3f);
    const float ds = 1e-3f, dt = 1e-3f;
    const glm::vec3 ps = point(sc + ds, theta) - point(sc - ds, theta);
    const glm::vec3 pt = point(sc, theta + dt) - point(sc, theta - dt);
    return glm::normalize(glm::cross(ps, pt));
  }

  /// Whether p lies inside the part (approximately: within one of the
  /// sampled cross-sections' slabs).
  bool contains(const glm::vec3& p) const {
    if (glm::any(glm::lessThan(p, lo_)) || glm::any(glm::greaterThan(p, hi_))) return false;
    for (const Section& c : inside_) {
      const glm::vec3 d = p - c.frame.p;
      if (std::fabs(glm::dot(d, c.frame.t)) > slab_) continue;
      if (c.r.x < 1e-4f || c.r.y < 1e-4f) continue;
      const float du = glm::dot(d, c.frame.u) / c.r.y;  // -cos(theta)
      const float dside = (glm::dot(d, c.frame.side) - camber * c.r.y * du * du) / c.r.x;
      if (du * du + dside * dside < 1.0f) return true;
    }
    return false;
  }

 private:
  struct Section {
    SpineFrame frame;
    glm::vec2 r;
  };
  std::vector<float> s_of_m_;
  std::vector<Section> inside_;
  glm::vec3 lo_{0.0f}, hi_{0.0f};
  float slab_ = 0.0f;
};

// ---------------------------------------------------------------------------
// The bird

enum PartId { kBody, kNeck, kHead, kWingPlusZ, kWingMinusZ, kPartCount };

/// Head profile: a cone (the beak) from the tip and a sphere behind it.
constexpr float kHeadRadius = 0.085f;
constexpr float kBeakRadius = 0.024f;
constexpr float kBeakEnd = 0.34f;  ///< s where the beak's cone reaches full radius

float beak_radius(float s) {
  if (s <= kBeakEnd) return kBeakRadius * std::pow(s / kBeakEnd, 0.8f);
  const float x = (s - kBeakEnd) / 0.5f;
  return kBeakRadius * std::max(0.0f, 1.0f - x * x);
}

float skull_radius(float s, float length) {
  const float centre = 1.0f - kHeadRadius / length;
  const float d = (s - centre) * length;
  return std::sqrt(std::max(0.0f, kHeadRadius * kHeadRadius - d * d));
}

float wing_side(int part) { return part == kWingPlusZ ? 1.0f : -1.0f; }

std::array<Part, kPartCount> make_parts() {
  std::array<Part, kPartCount> parts;

  Part& body = parts[kBody];
  body.name = "body";
  // Tilted a little, breast up, as a perching bird holds itself; the front
  // pole sits low on the neck, so that breast feathers flow down from it.
  body.spine = Spine({{0.38f, 0.29f, 0.0f}, {0.18f, 0.215f, 0.0f}, {-0.10f, 0.125f, 0.0f},
                      {-0.36f, 0.035f, 0.0f}, {-0.64f, -0.06f, 0.0f}},
                     {0.0f, 1.0f, 0.0f});
  body.radii = [](float s) {
    const float c = cap(s, 0.2f, 0.05f);
    const float a = knots({{0.0f, 0.19f}, {0.3f, 0.205f}, {0.55f, 0.17f}, {0.76f, 0.10f}, {0.9f, 0.085f},
                           {1.0f, 0.08f}}, s);
    const float b = knots({{0.0f, 0.20f}, {0.3f, 0.215f}, {0.55f, 0.165f}, {0.76f, 0.07f}, {0.9f, 0.03f},
                           {1.0f, 0.025f}}, s);
    return glm::vec2(a * c, b * c);
  };
  body.rings = 27;
  body.segments = 36;
  body.chart = {0.02f, 0.02f, 0.98f, 0.50f};

  Part& neck = parts[kNeck];
  neck.name = "neck";
  // From the head down into the body, so that +u runs toward the tail.
  neck.spine = Spine({{0.46f, 0.69f, 0.0f}, {0.435f, 0.56f, 0.0f}, {0.37f, 0.42f, 0.0f},
                      {0.30f, 0.31f, 0.0f}, {0.25f, 0.22f, 0.0f}},
                     {1.0f, 0.0f, 0.0f});
  neck.radii = [](float s) {
    const float r = (0.052f + 0.03f * s) * cap(s, 0.1f, 0.12f);
    return glm::vec2(r, r);
  };
  neck.rings = 10;
  neck.segments = 16;
  neck.chart = {0.02f, 0.54f, 0.30f, 0.74f};

  Part& head = parts[kHead];
  head.name = "head";
  // From the beak's tip back and down into the neck, so that the back pole
  // is buried and the crown's feathers flow back to the nape.
  head.spine = Spine({{0.63f, 0.675f, 0.0f}, {0.56f, 0.69f, 0.0f}, {0.48f, 0.685f, 0.0f},
                      {0.41f, 0.64f, 0.0f}},
                     {0.0f, 1.0f, 0.0f});
  const float head_length = head.spine.length();
  head.radii = [head_length](float s) {
    const float beak = beak_radius(s), skull = skull_radius(s, head_length);
    return glm::vec2(soft_max(0.8f * beak, 0.9f * skull), soft_max(beak, skull));
  };
  head.rings = 22;
  head.segments = 24;
  head.chart = {0.34f, 0.54f, 0.70f, 0.74f};

  for (int w = kWingPlusZ; w <= kWingMinusZ; ++w) {
    const float z = wing_side(w);
    Part& wing = parts[std::size_t(w)];
    wing.name = z > 0 ? "wing+z" : "wing-z";
    // From the shoulder (inside the body) back along the flank; the tips
    // cross above the tail.
    wing.spine = Spine({{0.22f, 0.29f, 0.10f * z}, {0.10f, 0.26f, 0.21f * z}, {-0.12f, 0.19f, 0.24f * z},
                        {-0.38f, 0.11f, 0.175f * z}, {-0.66f, 0.03f, 0.07f * z}},
                       glm::normalize(glm::vec3(0.0f, 1.0f, -0.35f * z)));
    wing.radii = [](float s) {
      const float c = cap(s, 0.04f, 0.1f);
      const float thick = knots({{0.0f, 0.035f}, {0.2f, 0.017f}, {0.6f, 0.011f}, {1.0f, 0.006f}}, s);
      const float chord = knots({{0.0f, 0.06f}, {0.25f, 0.125f}, {0.6f, 0.11f}, {0.85f, 0.06f},
                                 {1.0f, 0.025f}}, s);
      return glm::vec2(thick * c, chord * c);
    };
    // The side axis points toward the body on the +z wing and away from it
    // on the -z wing; the chord's edges bend toward the body.
    wing.camber = 0.3f * z;
    wing.rings = 20;
    wing.segments = 16;
    wing.chart = z > 0 ? glm::vec4(0.02f, 0.78f, 0.48f, 0.98f) : glm::vec4(0.52f, 0.78f, 0.98f, 0.98f);
  }
  for (Part& p : parts) p.finish();
  return parts;
}

/// The rest mesh and, per vertex, its part and spine parameter.
struct Creature {
  std::array<Part, kPartCount> parts;
  feathers::Mesh mesh;
  std::vector<int> vertex_part;
  std::vector<float> vertex_s;
};

void add_part(const Part& part, int id, Creature& c) {
  feathers::Mesh& m = c.mesh;
  const int n = part.rings, k = part.segments;
  const int v0 = int(m.points.size()), t0 = int(m.uvs.size());
  const glm::vec4 ch = part.chart;
  auto uv = [&](float mu, float fv) { return glm::vec2(mix(ch.x, ch.z, mu), mix(ch.y, ch.w, fv)); };
  auto add_vertex = [&](const glm::vec3& p, float s) {
    m.points.push_back(p);
    c.vertex_part.push_back(id);
    c.vertex_s.push_back(s);
  };
  add_vertex(part.point(0.0f, 0.0f), 0.0f);
  for (int i = 1; i <= n; ++i) {
    const float mu = float(i) / float(n + 1), s = part.s_at(mu);
    for (int j = 0; j < k; ++j) add_vertex(part.point(s, kTwoPi * float(j) / float(k)), s);
    for (int j = 0; j <= k; ++j) m.uvs.push_back(uv(mu, float(j) / float(k)));
  }
  add_vertex(part.point(1.0f, 0.0f), 1.0f);
  const int pole_uv0 = int(m.uvs.size());
  for (int j = 0; j < k; ++j) m.uvs.push_back(uv(0.0f, (float(j) + 0.5f) / float(k)));
  for (int j = 0; j < k; ++j) m.uvs.push_back(uv(1.0f, (float(j) + 0.5f) / float(k)));

  const int first_pole = v0, last_pole = v0 + 1 + n * k;
  auto vid = [&](int i, int j) { return v0 + 1 + (i - 1) * k + (j % k); };
  auto tid = [&](int i, int j) { return t0 + (i - 1) * (k + 1) + j; };
  auto face = [&](std::initializer_list<std::pair<int, int>> corners) {
    m.polygon_sizes.push_back(int(corners.size()));
    for (const auto& [v, t] : corners) {
      m.polygon_vertices.push_back(v);
      m.polygon_uvs.push_back(t);
    }
  };
  for (int j = 0; j < k; ++j)
    face({{first_pole, pole_uv0 + j}, {vid(1, j), tid(1, j)}, {vid(1, j + 1), tid(1, j + 1)}});
  for (int i = 1; i < n; ++i)
    for (int j = 0; j < k; ++j)
      face({{vid(i, j), tid(i, j)}, {vid(i + 1, j), tid(i + 1, j)}, {vid(i + 1, j + 1), tid(i + 1, j + 1)},
            {vid(i, j + 1), tid(i, j + 1)}});
  for (int j = 0; j < k; ++j)
    face({{vid(n, j), tid(n, j)}, {last_pole, pole_uv0 + k + j}, {vid(n, j + 1), tid(n, j + 1)}});
}

/// Fans the polygons into triangles, as an OBJ reader does.
void triangulate(feathers::Mesh& m) {
  m.triangles.clear();
  m.triangle_uvs.clear();
  m.triangle_polygon.clear();
  std::size_t at = 0;
  for (std::size_t p = 0; p < m.polygon_sizes.size(); ++p) {
    const int size = m.polygon_sizes[p];
    for (int k = 1; k + 1 < size; ++k) {
      m.triangles.emplace_back(m.polygon_vertices[at], m.polygon_vertices[at + std::size_t(k)],
                               m.polygon_vertices[at + std::size_t(k) + 1]);
      m.triangle_uvs.emplace_back(m.polygon_uvs[at], m.polygon_uvs[at + std::size_t(k)],
                                  m.polygon_uvs[at + std::size_t(k) + 1]);
      m.triangle_polygon.push_back(int(p));
    }
    at += std::size_t(size);
  }
}

Creature make_creature() {
  Creature c;
  c.parts = make_parts();
  for (int id = 0; id < kPartCount; ++id) add_part(c.parts[std::size_t(id)], id, c);
  triangulate(c.mesh);
  return c;
}

// ---------------------------------------------------------------------------
// Skeleton and skinning

enum Bone { kRoot, kNeck1, kNeck2, kNeck3, kNeck4, kSkull, kShoulderPlusZ, kShoulderMinusZ, kBoneCount };

/// Neck spine parameters (0 at the head, 1 in the body) of the joints from
/// the body up: kNeck1 .. kNeck4, kSkull.
constexpr std::array<float, 5> kNeckJoints{0.70f, 0.555f, 0.41f, 0.265f, 0.12f};
constexpr float kShoulderS = 0.1f;  ///< wing spine parameter of the shoulder joint

struct Influences {
  std::array<int, 3> bone{kRoot, kRoot, kRoot};
  std::array<float, 3> weight{1.0f, 0.0f, 0.0f};
};

/// Weights that blend smoothly along each spine: across a neck joint between
/// the bones above and below it, across the shoulder between body and wing;
/// the body's skin near a shoulder follows the wing a little.
std::vector<Influences> skin_weights(const Creature& c) {
  std::array<glm::vec3, 2> shoulders;
  for (int w = 0; w < 2; ++w) shoulders[std::size_t(w)] = c.parts[std::size_t(kWingPlusZ + w)].spine.at(kShoulderS).p;
  std::vector<Influences> out(c.mesh.points.size());
  for (std::size_t v = 0; v < out.size(); ++v) {
    Influences& inf = out[v];
    const float s = c.vertex_s[v];
    switch (c.vertex_part[v]) {
      case kBody:
        for (int w = 0; w < 2; ++w) {
          const float d = glm::distance(c.mesh.points[v], shoulders[std::size_t(w)]);
          const float f = 0.25f * (1.0f - smoothstep(0.0f, 0.16f, d));
          if (f > 0.0f) {
            inf.bone = {kRoot, kShoulderPlusZ + w, kRoot};
            inf.weight = {1.0f - f, f, 0.0f};
          }
        }
        break;
      case kNeck: {
        // x: 0 at the body end, k at joint k, 6 at the head end. Bone b's
        // weight peaks mid-way between its joint and the next.
        float x = 0.0f;
        const std::array<float, 7> at{1.0f, kNeckJoints[0], kNeckJoints[1], kNeckJoints[2],
                                      kNeckJoints[3], kNeckJoints[4], 0.0f};
        for (int k = 0; k < 6; ++k)
          if (s <= at[std::size_t(k)] && s >= at[std::size_t(k + 1)])
            x = float(k) + (at[std::size_t(k)] - s) / (at[std::size_t(k)] - at[std::size_t(k + 1)]);
        const float y = std::clamp(x - 0.5f, 0.0f, 5.0f);
        const int lower = std::min(int(y), 4);
        const float f = smoothstep(0.0f, 1.0f, y - float(lower));
        inf.bone = {kRoot + lower, kRoot + lower + 1, kRoot};
        inf.weight = {1.0f - f, f, 0.0f};
        break;
      }
      case kHead:
        inf.bone = {kSkull, kRoot, kRoot};
        break;
      default: {
        const int shoulder = c.vertex_part[v] == kWingPlusZ ? kShoulderPlusZ : kShoulderMinusZ;
        const float f = smoothstep(0.03f, 0.22f, s);
        inf.bone = {kRoot, shoulder, kRoot};
        inf.weight = {1.0f - f, f, 0.0f};
        break;
      }
    }
  }
  return out;
}

/// A rotation by `degrees` about `axis` through `pivot` (rest coordinates).
glm::mat4 rotate_about(const glm::vec3& pivot, const glm::vec3& axis, float degrees) {
  glm::mat4 m = glm::translate(glm::mat4(1.0f), pivot);
  m = glm::rotate(m, radians(degrees), glm::normalize(axis));
  return glm::translate(m, -pivot);
}

/// Bone transforms at a frame, each from rest to posed world space; all are
/// the identity at frame 1.
std::array<glm::mat4, kBoneCount> pose(const Creature& c, int frame) {
  const float t = float(frame - 1) / float(kFrames);
  const float turn = std::sin(kTwoPi * t);               // head left and right once
  const float beat = 0.5f - 0.5f * std::cos(2.0f * kTwoPi * t);  // wings out and in twice
  std::array<glm::mat4, kBoneCount> m;
  m.fill(glm::mat4(1.0f));

  const glm::vec3 centre = c.parts[kBody].spine.at(0.4f).p;
  m[kRoot] = glm::translate(glm::mat4(1.0f), glm::vec3(0.0f, 0.018f * std::sin(2.0f * kTwoPi * t), 0.0f)) *
             rotate_about(centre, {0.0f, 0.0f, 1.0f}, 2.5f * std::sin(2.0f * kTwoPi * t));

  // Up to 70 degrees of twist shared by five joints, with a sideways bend
  // toward the turn and a small nod.
  const Part& neck = c.parts[kNeck];
  const float twist = 70.0f / 5.0f * turn, lean = 3.0f * turn;
  const float nod = 2.5f * std::sin(2.0f * kTwoPi * t);
  for (int k = 0; k < 5; ++k) {
    const SpineFrame f = neck.spine.at(kNeckJoints[std::size_t(k)]);
    const glm::vec3 up = -f.t;  // toward the head
    const glm::vec3 across = glm::normalize(glm::cross(up, glm::vec3(0.0f, 0.0f, 1.0f)));
    const glm::mat4 local = rotate_about(f.p, up, twist) * rotate_about(f.p, across, lean) *
                            rotate_about(f.p, {0.0f, 0.0f, 1.0f}, nod);
    m[std::size_t(kNeck1 + k)] = m[std::size_t(kNeck1 + k - 1)] * local;
  }

  // Each wing swings out about the vertical and lifts about the body's
  // long axis; at frame 31 both flick up 80 degrees in a single frame and
  // settle back over the next five, folding the skin at the shoulders
  // sharply (a crease that turns faster than coherence lets a feather).
  const float flick = frame <= 30 ? 0.0f
                      : frame <= 32 ? 1.0f
                                    : std::max(0.0f, 1.0f - float(frame - 32) / 5.0f);
  for (int w = 0; w < 2; ++w) {
    const int part = kWingPlusZ + w;
    const float z = wing_side(part);
    const SpineFrame f = c.parts[std::size_t(part)].spine.at(kShoulderS);
    const glm::mat4 local = rotate_about(f.p, {0.0f, 1.0f, 0.0f}, 30.0f * z * beat) *
                            rotate_about(f.p, {-1.0f, 0.0f, 0.0f}, (22.0f * beat + 80.0f * flick) * z);
    m[std::size_t(kShoulderPlusZ + w)] = m[kRoot] * local;
  }
  return m;
}

std::vector<glm::vec3> skin(const std::vector<glm::vec3>& rest, const std::vector<Influences>& weights,
                            const std::array<glm::mat4, kBoneCount>& bones) {
  std::vector<glm::vec3> out(rest.size());
  for (std::size_t v = 0; v < rest.size(); ++v) {
    const glm::vec4 p(rest[v], 1.0f);
    glm::vec3 d(0.0f);
    for (int k = 0; k < 3; ++k) {
      const float w = weights[v].weight[std::size_t(k)];
      if (w != 0.0f) d += w * (glm::vec3(bones[std::size_t(weights[v].bone[std::size_t(k)])] * p) - rest[v]);
    }
    out[v] = rest[v] + d;
  }
  return out;
}

// ---------------------------------------------------------------------------
// Maps

/// What the maps hold at one point of the skin.
struct Plumage {
  float contour_length = 0.1f;  ///< rachis length of the contour feathers
  float flight_length = 0.3f;   ///< of the flight feathers (wings and tail)
  float down_length = 0.05f;    ///< of the down
  float contour = 0.0f;         ///< densities of the systems
  float down = 0.0f;
  float tail = 0.0f;
  float wing_plus_z = 0.0f;
  float wing_minus_z = 0.0f;
  float contour_layer = 1.0f;  ///< over the body's down, under the flight feathers
  bool bare = false;  ///< beak and eyes
  glm::vec3 color{0.5f};
};

/// The part whose chart is nearest to uv (texels between charts take the
/// nearest chart's edge), and uv clamped into it.
int chart_at(const std::array<Part, kPartCount>& parts, glm::vec2& uv) {
  int best = 0;
  float best_d = 1e9f;
  for (int i = 0; i < kPartCount; ++i) {
    const glm::vec4 ch = parts[std::size_t(i)].chart;
    const float dx = std::max({ch.x - uv.x, 0.0f, uv.x - ch.z});
    const float dy = std::max({ch.y - uv.y, 0.0f, uv.y - ch.w});
    const float d = dx * dx + dy * dy;
    if (d < best_d) {
      best_d = d;
      best = i;
    }
  }
  const glm::vec4 ch = parts[std::size_t(best)].chart;
  uv = glm::vec2(std::clamp(uv.x, ch.x, ch.z), std::clamp(uv.y, ch.y, ch.w));
  return best;
}

float head_face_s(const Part& head) {
  // Where the skull's radius overtakes the beak's.
  for (int k = 0; k <= 1000; ++k) {
    const float s = float(k) / 1000.0f;
    if (skull_radius(s, head.spine.length()) > beak_radius(s)) return s;
  }
  return 0.5f;
}

Plumage plumage(const std::array<Part, kPartCount>& parts, int id, float s, float theta) {
  const Part& part = parts[std::size_t(id)];
  const glm::vec3 p = part.point(s, theta), n = part.normal(s, theta);
  bool buried = false;
  for (int j = 0; j < kPartCount; ++j)
    if (j != id && parts[std::size_t(j)].contains(p)) buried = true;
  const float mottle = 0.8f + 0.4f * noise(p * 28.0f);

  const glm::vec3 back(0.055f, 0.042f, 0.032f), belly(0.56f, 0.49f, 0.38f), breast(0.42f, 0.15f, 0.05f);
  const glm::vec3 crown(0.03f, 0.03f, 0.035f), cheek(0.62f, 0.6f, 0.54f), stripe(0.025f, 0.022f, 0.02f);
  const glm::vec3 tail(0.035f, 0.03f, 0.028f), tail_tip(0.5f, 0.45f, 0.36f), beak(0.55f, 0.34f, 0.05f);
  const glm::vec3 covert(0.13f, 0.085f, 0.055f), bar(0.62f, 0.57f, 0.47f);
  const glm::vec3 primary(0.022f, 0.022f, 0.026f), primary_bar(0.2f, 0.17f, 0.13f);

  Plumage out;
  switch (id) {
    case kBody: {
      const float dorsal = smoothstep(-0.25f, 0.35f, n.y);
      const float chest = (1.0f - smoothstep(0.22f, 0.5f, s)) * (1.0f - dorsal);
      const float rump = smoothstep(0.72f, 0.86f, s);
      out.color = mix(mix(belly, back * mottle, dorsal), breast, 0.9f * chest);
      out.color = mix(out.color, mix(tail, tail_tip, smoothstep(0.94f, 0.975f, s)), rump);
      out.contour_length = mix(mix(0.1f, 0.14f, smoothstep(0.0f, 0.3f, s)), 0.15f, dorsal);
      // The tail: flight feathers from the rump, under the contour feathers'
      // last rows.
      const float tail_zone = smoothstep(0.8f, 0.86f, s);
      out.tail = tail_zone;
      out.flight_length = mix(0.3f, 0.36f, smoothstep(0.86f, 0.97f, s));
      out.contour = 1.0f - smoothstep(0.88f, 0.94f, s);
      // Under a folded wing, which covers the skin there, nothing grows: the
      // wing lies close over it and leaves its feathers no room.
      bool covered = false;
      for (int k = 1; k <= 8 && !covered; ++k) {
        const glm::vec3 q = p + n * (0.012f * float(k));
        covered = parts[kWingPlusZ].contains(q) || parts[kWingMinusZ].contains(q);
      }
      if (covered) buried = true;
      // Down where the body would show: on the breast and the belly.
      const float belly_side = smoothstep(-0.1f, -0.5f, n.y);
      const float breast_front = 1.0f - smoothstep(0.25f, 0.4f, s);
      out.down = std::max(belly_side, breast_front) * (1.0f - tail_zone);
      out.down_length = 0.5f * out.contour_length;
      break;
    }
    case kNeck: {
      const float nape = smoothstep(-0.2f, 0.4f, glm::dot(n, glm::normalize(glm::vec3(-1.0f, 0.5f, 0.0f))));
      out.color = mix(mix(cheek, breast, smoothstep(0.2f, 0.75f, s)), back * mottle, nape);
      out.contour_length = mix(0.06f, 0.1f, smoothstep(0.1f, 0.8f, s));
      out.contour = 1.0f;
      // Down at the base of the neck, where it meets the body.
      out.down = smoothstep(0.6f, 0.85f, s);
      out.down_length = 0.5f * out.contour_length;
      break;
    }
    case kHead: {
      const float face = head_face_s(part);
      const float cap_top = smoothstep(0.25f, 0.6f, n.y);
      const float eye_band = smoothstep(0.45f, 0.7f, std::fabs(n.z)) * band(n.y, 0.1f, 0.22f) *
                             smoothstep(face, face + 0.1f, s);
      out.color = mix(mix(cheek, crown, cap_top), stripe, eye_band);
      // The eye: a bare ring of skin on each side of the head.
      const glm::vec3 eye_dir = glm::normalize(glm::vec3(0.45f, 0.25f, n.z >= 0.0f ? 0.86f : -0.86f));
      const bool eye = glm::dot(n, eye_dir) > 0.975f;
      if (s < face || eye) {
        out.color = beak;
        out.bare = true;
        break;
      }
      out.contour_length = mix(0.045f, 0.06f, smoothstep(face, 1.0f, s));
      // None at the back of the head, whose feathers would point down into
      // the neck: the neck's first rows cover the nape.
      out.contour = 1.0f - smoothstep(0.8f, 0.9f, s);
      break;
    }
    default: {
      const float z = wing_side(id);
      const float lead = 0.5f - 0.5f * std::cos(theta);  // 0 trailing edge, 1 leading edge
      const float tip = smoothstep(0.55f, 0.66f, s);
      const float barred = smoothstep(0.3f, 0.7f, 0.5f + 0.5f * std::sin(kTwoPi * 9.0f * s));
      out.color = mix(covert * mottle, bar, std::max(band(s, 0.3f, 0.03f), band(s, 0.42f, 0.03f)));
      out.color = mix(out.color, mix(primary, primary_bar, 0.7f * barred), tip);
      // Coverts near the shoulder, over the roots of the flight feathers.
      // (None at the very root, where the wing sinks into the body and its
      // coverts would point into it.)
      out.contour = smoothstep(0.06f, 0.14f, s) * (1.0f - smoothstep(0.3f, 0.42f, s));
      out.contour_layer = 3.0f;
      out.contour_length = mix(0.08f, 0.13f, smoothstep(0.0f, 0.3f, s));
      const float inner = smoothstep(0.0f, 0.4f, -n.z * z);  // facing the body
      const float flight = smoothstep(0.12f, 0.22f, s) * (1.0f - inner);
      (id == kWingPlusZ ? out.wing_plus_z : out.wing_minus_z) = flight;
      out.flight_length = mix(0.16f, 0.42f, smoothstep(0.12f, 0.75f, s)) *
                          (1.0f - 0.1f * smoothstep(0.85f, 1.0f, s)) * mix(1.0f, 0.55f, lead);
      break;
    }
  }
  if (buried) out.contour = out.down = out.tail = out.wing_plus_z = out.wing_minus_z = 0.0f;
  return out;
}

/// Plumage at every texel of a size x size map, row 0 at v = 1.
std::vector<Plumage> paint(const std::array<Part, kPartCount>& parts, int size) {
  std::vector<Plumage> out(std::size_t(size) * std::size_t(size));
  for (int j = 0; j < size; ++j)
    for (int i = 0; i < size; ++i) {
      glm::vec2 uv((float(i) + 0.5f) / float(size), 1.0f - (float(j) + 0.5f) / float(size));
      const int id = chart_at(parts, uv);
      const glm::vec4 ch = parts[std::size_t(id)].chart;
      const float m = (uv.x - ch.x) / (ch.z - ch.x), fv = (uv.y - ch.y) / (ch.w - ch.y);
      out[std::size_t(j) * std::size_t(size) + std::size_t(i)] =
          plumage(parts, id, parts[std::size_t(id)].s_at(m), kTwoPi * fv);
    }
  return out;
}

// ---------------------------------------------------------------------------
// Checks

void check_mesh(const feathers::Mesh& mesh, const std::vector<std::vector<glm::vec3>>& frames) {
  for (const glm::vec2& uv : mesh.uvs)
    if (!(uv.x >= 0.0f && uv.x <= 1.0f && uv.y >= 0.0f && uv.y <= 1.0f))
      throw std::runtime_error("a texture coordinate lies outside [0, 1]");
  for (std::size_t f = 0; f < frames.size(); ++f) {
    const std::vector<glm::vec3>& p = frames[f];
    for (const glm::vec3& q : p)
      if (!std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z))
        throw std::runtime_error("frame " + std::to_string(f + 1) + ": a position is not finite");
    for (const glm::ivec3& t : mesh.triangles) {
      const glm::vec3 e1 = p[std::size_t(t.y)] - p[std::size_t(t.x)], e2 = p[std::size_t(t.z)] - p[std::size_t(t.x)];
      const float area2 = glm::length(glm::cross(e1, e2));
      const float longest = std::max({glm::length(e1), glm::length(e2), glm::distance(e1, e2)});
      if (!(area2 > 0.02f * longest * longest))
        throw std::runtime_error("frame " + std::to_string(f + 1) + ": a triangle is degenerate");
    }
  }
}

/// Signed volume of the triangles of one part: positive when they face out.
double part_volume(const Creature& c, int id) {
  double v = 0.0;
  for (const glm::ivec3& t : c.mesh.triangles) {
    if (c.vertex_part[std::size_t(t.x)] != id) continue;
    const glm::dvec3 a(c.mesh.points[std::size_t(t.x)]), b(c.mesh.points[std::size_t(t.y)]),
        d(c.mesh.points[std::size_t(t.z)]);
    v += glm::dot(a, glm::cross(b, d)) / 6.0;
  }
  return v;
}

// ---------------------------------------------------------------------------
// The groom

/// x rounded to a multiple of step = 1 / per_unit, as the nearest double
/// (so that the JSON prints it short).
double round_to(double x, double step) {
  const double per_unit = std::round(1.0 / step);
  return std::round(x * per_unit) / per_unit;
}

nlohmann::ordered_json vec(const glm::vec3& v, double step = 0.001) {
  return {round_to(v.x, step), round_to(v.y, step), round_to(v.z, step)};
}

nlohmann::ordered_json map(const char* path, const char* channel) {
  nlohmann::ordered_json m;
  m["map"] = path;
  m["channel"] = channel;
  return m;
}

/// Each system's spacing: the distance between neighbouring follicles as a
/// fraction of the local rachis length, where density is 1.
struct Spacings {
  double contour = 0.357, down = 0.9, tail = 0.12, flight = 0.22;
};

/// The groom's scene: cache, frames, image, camera, lights, skin, shading.
void scene_keys(nlohmann::ordered_json& g) {
  using json = nlohmann::ordered_json;
  g["version"] = 1;
  g["name"] = "bird";
  g["cache"] = {{"rest", "bird/bird.obj"}, {"pc2", "bird/bird.pc2"}};
  g["rest_frame"] = 1;
  g["frames"] = "1-" + std::to_string(kFrames);
  g["format"] = {640, 480};
  g["pixel_samples"] = 4;
  g["shading_rate"] = 1;
  // Three-quarter view from the front, on the -z wing's side, a little above.
  const glm::vec3 look_at(0.0f, 0.33f, 0.0f);
  const glm::vec3 from = look_at + 2.25f * glm::normalize(glm::vec3(0.72f, 0.38f, -0.6f));
  g["camera"] = {{"position", vec(from)}, {"look_at", vec(look_at)}, {"up", {0, 1, 0}}, {"fov", 32}};
  auto light = [&](const char* type, const glm::vec3& at, const glm::vec3& color, double intensity) {
    json l;
    l["type"] = type;
    if (std::strcmp(type, "ambient") != 0) {
      l["from"] = vec(at);
      l["to"] = vec(look_at);
    }
    l["color"] = vec(color);
    l["intensity"] = intensity;
    return l;
  };
  g["lights"] = {light("distant", {2.0f, 3.5f, -2.5f}, {1.0f, 0.96f, 0.9f}, 1.1),
                 light("distant", {-2.5f, 1.0f, -1.5f}, {0.8f, 0.87f, 1.0f}, 0.35),
                 light("distant", {-1.5f, 2.5f, 3.0f}, {1.0f, 1.0f, 1.0f}, 0.5),
                 light("ambient", {}, {1.0f, 1.0f, 1.0f}, 0.12)};
  g["skin"] = {{"render", true}, {"color", {0.1, 0.08, 0.06}}, {"surface", "feather_skin"}};
  g["feather_surface"] = "feather";

  g["bare"] = "maps/bare.exr";
}

/// The five feather systems of three kinds.
nlohmann::ordered_json systems(const Spacings& sp) {
  using json = nlohmann::ordered_json;
  using Row = std::vector<double>;
  auto vane = [](Row t, Row length, Row angle, Row curl, Row lift, Row side_scale) {
    json v;
    v["t"] = t;
    v["length"] = length;
    v["angle"] = angle;
    v["curl"] = curl;
    v["lift"] = lift;
    v["side_scale"] = side_scale;
    return v;
  };
  auto system = [&](const char* name, int seed, json density, double spacing, json length) {
    json sys;
    sys["name"] = name;
    sys["seed"] = seed;
    sys["density"] = std::move(density);
    sys["spacing"] = spacing;
    sys["length"] = std::move(length);
    sys["polar"] = 0;
    sys["roll"] = 0;
    sys["color"] = {{"map", "maps/color.exr"}, {"scale", 1}};
    return sys;
  };
  // Contour feathers: body, neck, head and the wing's coverts; short, curved
  // over the body, lying close, with broad rounded vanes whose barbs overlap
  // so that the vane is opaque.
  json contour = system("contour", 1, map("maps/density.exr", "r"), sp.contour,
                        map("maps/length.exr", "r"));
  contour["inclination"] = 8;
  contour["curvature"] = 10;
  contour["stiffness"] = 0.85;
  contour["barbs"] = 40;
  contour["barb_width"] = {0.03, 0.02};
  contour["vane"] = vane({0.15, 0.35, 0.7, 1.0}, {0.28, 0.38, 0.3, 0.08}, {75, 60, 42, 20},
                         {30, 22, 15, 5}, {5, 4, 2, 0}, {1, 1});
  contour["layer"] = map("maps/layer.exr", "r");
  // Down: a soft layer near the skin, under the contour feathers: short,
  // fluffy, its long barbs curling and rising, lighter than the plumage.
  json down = system("down", 3, map("maps/density.exr", "g"), sp.down, map("maps/length.exr", "b"));
  down["inclination"] = 10;
  down["curvature"] = 15;
  down["stiffness"] = 0.6;
  down["barbs"] = 16;
  down["barb_width"] = {0.04, 0.025};
  down["rachis_width"] = {0.015, 0.005};
  down["color"] = {{"map", "maps/color.exr"}, {"scale", 1.3}};
  down["vane"] = vane({0.05, 0.35, 0.7, 1.0}, {0.35, 0.45, 0.4, 0.2}, {65, 52, 40, 28},
                      {30, 25, 20, 15}, {6, 5, 4, 2}, {1, 1});
  down["layer"] = 0;
  // Flight feathers: long and stiff, lying flat along the folded wing and
  // the tail, overlapping in order; barred by the stripes pattern. The
  // wings' vanes are asymmetric, narrow on the leading edge (the right side
  // on the +z wing, the left on the -z wing, looking down the rachis).
  auto flight = [&](const char* name, int seed, json density, Row side_scale) {
    json f = system(name, seed, std::move(density), sp.flight, map("maps/length.exr", "g"));
    f["inclination"] = 4;
    f["curvature"] = 5;
    f["stiffness"] = 0.92;
    f["barbs"] = 70;
    f["barb_width"] = {0.016, 0.01};
    f["rachis_width"] = {0.012, 0.003};
    f["vane"] = vane({0.08, 0.3, 0.65, 0.9, 1.0}, {0.05, 0.11, 0.12, 0.09, 0.03},
                     {55, 34, 25, 18, 10}, {10, 8, 6, 4, 2}, {1, 0.5, 0.5, 0, 0}, side_scale);
    f["pattern"] = "patterns/flight_bars.json";
    f["pattern_variations"] = 1;
    f["layer"] = 2;
    return f;
  };
  json tail = flight("tail", 4, map("maps/density.exr", "b"), {1, 1});
  tail["spacing"] = sp.tail;
  tail["layer"] = 0.5;
  return {contour, down, tail, flight("wing_z+", 2, map("maps/flight.exr", "r"), {1, 0.45}),
          flight("wing_z-", 5, map("maps/flight.exr", "g"), {0.45, 1})};
}

/// The solvers' settings.
nlohmann::ordered_json solvers() {
  using json = nlohmann::ordered_json;
  // Every solver on. The neck twists as the head turns: its feathers follow
  // the skin around them rather than the UV frame under their roots. The
  // wing's shoulder creases as it flicks up 80 degrees at frame 31: the
  // feathers there follow the crease at 10 degrees a frame beyond the skin
  // around them, and dynamics give them inertia, gravity and a light breeze.
  // Interpenetration layers neighbouring feathers like shingles.
  json dynamics;
  dynamics["enabled"] = true;
  dynamics["gravity"] = {0, -9.8, 0};
  dynamics["wind"] = {{"direction", {-1, 0, 0.3}}, {"strength", 2}, {"turbulence", 0.5}};
  return {{"coherence", {{"max_turn", 10}}},
          {"slide", {{"enabled", true}}},
          {"interpenetration",
           {{"enabled", true}, {"iterations", 12}, {"max_lift", 0.3}, {"max_barb_turn", 30}}},
          {"dynamics", dynamics}};
}

nlohmann::ordered_json groom(const Spacings& sp) {
  nlohmann::ordered_json g;
  scene_keys(g);
  g["systems"] = systems(sp);
  g["solvers"] = solvers();
  return g;
}

// ---------------------------------------------------------------------------

void write_groom(const std::string& path, const Spacings& spacing) {
  std::string error;
  if (!feathers::write_file_atomically(path, groom(spacing).dump(2) + "\n", error))
    throw std::runtime_error(error);
  // The same groom seen up close, on the back and the folded wing.
  nlohmann::ordered_json close = groom(spacing);
  close["name"] = "bird_closeup";
  close["camera"]["look_at"] = {-0.2, 0.22, 0.0};
  close["camera"]["fov"] = 10;
  const std::string close_path =
      (std::filesystem::path(path).parent_path() / "bird_closeup.groom.json").string();
  if (!feathers::write_file_atomically(close_path, close.dump(2) + "\n", error))
    throw std::runtime_error(error);
}

int run(const std::filesystem::path& dir) {
  const Creature c = make_creature();
  for (int id = 0; id < kPartCount; ++id)
    if (!(part_volume(c, id) > 0.0))
      throw std::runtime_error("part " + c.parts[std::size_t(id)].name + " faces inward");

  const std::vector<Influences> weights = skin_weights(c);
  std::vector<std::vector<glm::vec3>> frames;
  for (int f = 1; f <= kFrames; ++f) frames.push_back(skin(c.mesh.points, weights, pose(c, f)));
  check_mesh(c.mesh, frames);

  const std::vector<Plumage> painted = paint(c.parts, kMapSize);
  std::vector<glm::vec4> length, density, flight, bare, layer, color;
  for (const Plumage& q : painted) {
    length.emplace_back(q.contour_length, q.flight_length, q.down_length, 1.0f);
    density.emplace_back(q.contour, q.down, q.tail, 1.0f);
    flight.emplace_back(q.wing_plus_z, q.wing_minus_z, 0.0f, 1.0f);
    bare.emplace_back(glm::vec3(q.bare ? 1.0f : 0.0f), 1.0f);
    layer.emplace_back(glm::vec3(q.contour_layer), 1.0f);
    color.emplace_back(q.color, 1.0f);
  }

  const std::string obj = (dir / "bird" / "bird.obj").string(), pc2 = (dir / "bird" / "bird.pc2").string();
  const std::string groom_path = (dir / "bird.groom.json").string();
  std::filesystem::create_directories(dir / "bird");
  std::filesystem::create_directories(dir / "maps");
  feathers::write_obj(obj, c.mesh, c.mesh.points);
  feathers::write_pc2(pc2, frames, 1.0f, 1.0f);
  const auto save = [&](const std::vector<glm::vec4>& texels, const char* name) {
    feathers::TextureMap(kMapSize, kMapSize, texels, name)
        .save((dir / "maps" / (std::string(name) + ".exr")).string());
  };
  save(length, "length");
  save(density, "density");
  save(flight, "flight");
  save(bare, "bare");
  save(layer, "layer");
  save(color, "color");
  // The flight feathers' bars: the stripes preset's cell simulation with
  // fewer cells, in the browns of a bird of prey (docs/patterns.md).
  nlohmann::ordered_json bars =
      nlohmann::ordered_json::parse(feathers::pattern_preset_json("stripes"));
  bars["description"] = "dark bars across the vane of the flight feathers (the stripes preset, in browns)";
  bars["colors"] = {{0.018, 0.015, 0.012}, {0.15, 0.105, 0.07}};
  bars["stages"][0]["initial"] = {100, 1800};
  std::filesystem::create_directories(dir / "patterns");
  std::string error;
  if (!feathers::write_file_atomically((dir / "patterns" / "flight_bars.json").string(),
                                       bars.dump(2) + "\n", error))
    throw std::runtime_error(error);
  const Spacings spacing;
  write_groom(groom_path, spacing);

  // What the placement grows from the files as written.
  feathers::Groom g = feathers::read_groom(groom_path);
  const std::unique_ptr<feathers::AnimationCache> cache = feathers::AnimationCache::pc2(obj, pc2);
  if (cache->first_frame() != 1 || cache->last_frame() != kFrames)
    throw std::runtime_error(pc2 + ": does not hold frames 1-" + std::to_string(kFrames));
  std::cout << "bird: " << c.mesh.points.size() << " vertices, " << c.mesh.polygon_sizes.size() << " polygons, "
            << c.mesh.triangles.size() << " triangles, " << kFrames << " frames\nfeathers:";
  std::size_t total = 0;
  for (std::size_t i = 0; i < g.systems.size(); ++i) {
    const std::size_t n = feathers::place_follicles(cache->rest(), g.systems[i], int(i)).size();
    std::cout << " " << n << " " << g.systems[i].name << (i + 1 < g.systems.size() ? "," : "");
    total += n;
  }
  std::cout << " (" << total << " in all)\n";
  return 0;
}

constexpr const char* kUsage = "usage: feather-example-bird -o DIR\n";

}  // namespace

int main(int argc, char** argv) {
  if (argc == 2 && (!std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h"))) {
    std::cout << kUsage
              << "Writes the example bird: DIR/bird/bird.obj (rest mesh) and DIR/bird/bird.pc2\n"
                 "(48 frames: the head turns, the wings swing out at the shoulders, the body\n"
                 "bobs), the maps DIR/maps/length.exr (feather length, scene units, in r),\n"
                 "density.exr (r: body feathers, g: wing feathers) and color.exr (linear RGB),\n"
                 "and the groom DIR/bird.groom.json. The output is the same on every run.\n";
    return 0;
  }
  if (argc == 2 && !std::strcmp(argv[1], "--version")) {
    std::cout << "feather-example-bird " FEATHERS_VERSION_STRING "\n";
    return 0;
  }
  if (argc != 3 || std::strcmp(argv[1], "-o") != 0) {
    std::cerr << "feather-example-bird: error: " << kUsage;
    return 1;
  }
  try {
    return run(argv[2]);
  } catch (const std::exception& e) {
    std::cerr << "feather-example-bird: error: " << e.what() << "\n";
    return 1;
  }
}
