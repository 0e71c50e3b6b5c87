#include "feathers/solvers/dynamics.h"

#include "feathers/core/frame.h"
#include "feathers/core/hash.h"
#include "feathers/core/input_error.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr char kMagic[8] = {'F', 'T', 'H', 'R', 'D', 'Y', 'N', '1'};
// Uniform parameter intervals of the arc-length table of a target.
constexpr int kArcSegments = 16;
// Newton steps of the segment-length projection per sub-step.
constexpr int kDistanceIterations = 3;

bool finite(const glm::vec3& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
}

/// Uniform in [0, 1) from 53 bits.
double unit(std::uint64_t& state) { return unit_interval(splitmix64(state)); }

std::string validate_settings(const DynamicsSettings& s) {
  if (s.particles < 2 || s.particles > RachisDynamics::kMaxParticles)
    return "particles " + std::to_string(s.particles) + " outside 2.." +
           std::to_string(RachisDynamics::kMaxParticles);
  if (s.substeps < 1 || s.substeps > RachisDynamics::kMaxSubsteps)
    return "substeps " + std::to_string(s.substeps) + " outside 1.." +
           std::to_string(RachisDynamics::kMaxSubsteps);
  if (!(s.damping >= 0.0f && s.damping <= 1.0f)) return "damping outside [0, 1]";
  if (!finite(s.gravity)) return "gravity not finite";
  if (!finite(s.wind_direction)) return "wind_direction not finite";
  if (!(s.wind_strength >= 0.0f) || !std::isfinite(s.wind_strength))
    return "wind_strength negative or not finite";
  if (!(s.wind_turbulence >= 0.0f) || !std::isfinite(s.wind_turbulence))
    return "wind_turbulence negative or not finite";
  if (!(s.frame_rate > 0.0f) || !std::isfinite(s.frame_rate))
    return "frame_rate not positive and finite";
  return {};
}

/// The rotation taking unit a to unit b applied to v (the smallest one;
/// for opposite vectors a half turn about any perpendicular).
glm::vec3 rotate_between(const glm::vec3& a, const glm::vec3& b, const glm::vec3& v) {
  const glm::vec3 axis = glm::cross(a, b);
  const float c = glm::dot(a, b);
  if (c < -0.999999f) {
    const glm::vec3 p = any_perpendicular(a);
    return 2.0f * glm::dot(p, v) * p - v;
  }
  // Rodrigues with sin folded into the unnormalised axis.
  return v * c + glm::cross(axis, v) + axis * (glm::dot(axis, v) / (1.0f + c));
}

// Little-endian encoding of the cache.
class Writer {
 public:
  void u8(std::uint8_t v) { out.push_back(char(v)); }
  void u32(std::uint32_t v) {
    for (int b = 0; b < 4; ++b) out.push_back(char((v >> (8 * b)) & 0xFF));
  }
  void u64(std::uint64_t v) {
    for (int b = 0; b < 8; ++b) out.push_back(char((v >> (8 * b)) & 0xFF));
  }
  void i32(std::int32_t v) { u32(std::uint32_t(v)); }
  void i64(std::int64_t v) { u64(std::uint64_t(v)); }
  void f32(float v) {
    std::uint32_t bits;
    std::memcpy(&bits, &v, 4);
    u32(bits);
  }
  void f64(double v) {
    std::uint64_t bits;
    std::memcpy(&bits, &v, 8);
    u64(bits);
  }
  void vec(const glm::vec3& p) {
    f32(p.x);
    f32(p.y);
    f32(p.z);
  }
  std::string out;
};

class Reader {
 public:
  explicit Reader(const std::string& data) : d_(data) {}
  std::uint8_t u8() { return std::uint8_t(d_[pos_++]); }
  std::uint32_t u32() {
    std::uint32_t v = 0;
    for (int b = 0; b < 4; ++b) v |= std::uint32_t(std::uint8_t(d_[pos_++])) << (8 * b);
    return v;
  }
  std::uint64_t u64() {
    std::uint64_t v = 0;
    for (int b = 0; b < 8; ++b) v |= std::uint64_t(std::uint8_t(d_[pos_++])) << (8 * b);
    return v;
  }
  std::int32_t i32() { return std::int32_t(u32()); }
  std::int64_t i64() { return std::int64_t(u64()); }
  float f32() {
    const std::uint32_t bits = u32();
    float v;
    std::memcpy(&v, &bits, 4);
    return v;
  }
  double f64() {
    const std::uint64_t bits = u64();
    double v;
    std::memcpy(&v, &bits, 8);
    return v;
  }
  glm::vec3 vec() {
    const float x = f32(), y = f32(), z = f32();
    return {x, y, z};
  }
  std::size_t pos() const { return pos_; }

 private:
  const std::string& d_;
  std::size_t pos_ = 0;
};

// Bytes of the header up to the settings' end: magic, version, particles,
// count, frame, time, then the settings.
constexpr std::size_t kSettingsBytes = 1 + 4 + 4 + 12 + 12 + 4 + 4 + 4 + 8;
constexpr std::size_t kHeaderBytes = 8 + 4 + 4 + 8 + 8 + 8 + kSettingsBytes;
constexpr std::size_t kChecksumBytes = 8;

}  // namespace

RachisDynamics::RachisDynamics(const DynamicsSettings& settings) : settings_(settings) {
  const std::string why = validate_settings(settings_);
  if (!why.empty()) throw std::invalid_argument("rachis dynamics: " + why);
  const float wl = glm::length(settings_.wind_direction);
  wind_unit_ = wl > 1e-20f ? settings_.wind_direction / wl : glm::vec3(0.0f);
  // The turbulence's waves from the seed alone: direction uniform on the
  // sphere, wavelength 4..12 units, period 2..6 s, phase uniform.
  std::uint64_t state = settings_.seed;
  for (auto& component : waves_) {
    for (Wave& w : component) {
      const double z = 2.0 * unit(state) - 1.0;
      const double phi = 2.0 * kPi * unit(state);
      const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
      const double wavelength = 4.0 + 8.0 * unit(state);
      const double k = 2.0 * kPi / wavelength;
      w.k = glm::vec3(float(k * r * std::cos(phi)), float(k * r * std::sin(phi)), float(k * z));
      w.omega = 2.0 * kPi / (2.0 + 4.0 * unit(state));
      w.phase = 2.0 * kPi * unit(state);
    }
  }
}

double RachisDynamics::goal_spring(float stiffness) {
  if (stiffness >= 1.0f) return std::numeric_limits<double>::infinity();
  if (!(stiffness > 0.0f)) return 0.0;
  const double f = 2.0 * double(stiffness) / (1.0 - double(stiffness));  // Hz
  const double omega = 2.0 * kPi * f;
  return omega * omega;
}

glm::vec3 RachisDynamics::turbulence(const glm::vec3& p, double t) const {
  glm::vec3 n(0.0f);
  for (int c = 0; c < 3; ++c) {
    double sum = 0.0;
    for (const Wave& w : waves_[c])
      sum += std::sin(double(glm::dot(w.k, p)) + w.omega * t + w.phase);
    n[c] = float(sum / kWaves);
  }
  return n;
}

glm::vec3 RachisDynamics::wind(const glm::vec3& p, double t) const {
  if (!(settings_.wind_strength > 0.0f)) return glm::vec3(0.0f);
  glm::vec3 w = wind_unit_;
  if (settings_.wind_turbulence > 0.0f) w += settings_.wind_turbulence * turbulence(p, t);
  return settings_.wind_strength * w;
}

std::size_t RachisDynamics::find(std::uint64_t id) const {
  const auto it = index_.find(id);
  return it == index_.end() ? npos : it->second;
}

// Goals of chain i from its target: points at equal arc length, their
// parameters on the target, and the distances between consecutive goals.
void RachisDynamics::derive_goals(std::size_t i) {
  const Cubic3& c = targets_[i];
  const int n = settings_.particles;
  float cum[kArcSegments + 1];
  cum[0] = 0.0f;
  for (int j = 0; j < kArcSegments; ++j)
    cum[j + 1] = cum[j] + bezier_arc_length(c, float(j) / kArcSegments,
                                            float(j + 1) / kArcSegments);
  const float total = cum[kArcSegments];
  int j = 0;
  for (int k = 0; k < n; ++k) {
    float t;
    if (k == 0) {
      t = 0.0f;
    } else if (k == n - 1 || !(total > 0.0f)) {
      t = float(k) / float(n - 1);
      if (k == n - 1) t = 1.0f;
    } else {
      const float s = total * float(k) / float(n - 1);
      while (j < kArcSegments - 1 && cum[j + 1] < s) ++j;
      const float span = cum[j + 1] - cum[j];
      const float f = span > 0.0f ? std::min(1.0f, std::max(0.0f, (s - cum[j]) / span)) : 0.0f;
      t = (float(j) + f) / kArcSegments;
    }
    param_[at(i, k)] = t;
    goal_[at(i, k)] = k == 0 ? c[0] : (k == n - 1 ? c[3] : bezier_eval(c, t));
    seg_[at(i, k)] = k == 0 ? 0.0f : glm::length(goal_[at(i, k)] - goal_[at(i, k - 1)]);
  }
}

namespace {

/// One chain's constants over a step: particles, how many the follicle
/// holds, sub-steps and their length, the goal spring's share, the damping
/// per sub-step; the goals and segment lengths at the step's start (g0, s0)
/// and end (g1, s1), and each particle's acceleration.
struct ChainStep {
  int n = 0, held = 1, substeps = 1;
  float h = 0.0f, alpha = 0.0f, damp = 1.0f;
  const glm::vec3 *g0 = nullptr, *g1 = nullptr;
  const float *s0 = nullptr, *s1 = nullptr;
  const glm::vec3* accel = nullptr;

  /// Goal k and segment length k at fraction u of the step (exactly the
  /// step's end at its last sub-step).
  glm::vec3 goal(int k, float u, bool last) const { return last ? g1[k] : g0[k] + u * (g1[k] - g0[k]); }
  float seg(int k, float u, bool last) const { return last ? s1[k] : s0[k] + u * (s1[k] - s0[k]); }
};

/// Inextensible: the segment lengths C_k = |x_k - x_k-1| - L_k projected
/// together, the root immovable and the other particles of equal mass, by
/// Newton steps on the chain's tridiagonal system (J W J^T) lambda = -C,
/// then dx = W J^T lambda.
void project_lengths(glm::vec3* xi, const float* seg_now, const ChainStep& c, bool last) {
  const int n = c.n, held = c.held;
  glm::vec3 dir[RachisDynamics::kMaxParticles];
  double lambda[RachisDynamics::kMaxParticles], upper[RachisDynamics::kMaxParticles];
  upper[0] = 0.0;
  for (int iteration = 0; iteration < kDistanceIterations; ++iteration) {
    for (int k = held; k < n; ++k) {
      glm::vec3 e = xi[k] - xi[k - 1];
      float el = glm::length(e);
      if (el > 1e-30f) {
        dir[k] = e / el;
      } else {
        e = last ? c.g1[k] - c.g1[k - 1] : c.g0[k] - c.g0[k - 1];
        const float gl = glm::length(e);
        dir[k] = gl > 1e-30f ? e / gl : glm::vec3(0, 0, 1);
        el = 0.0f;
      }
      lambda[k] = double(seg_now[k]) - double(el);
    }
    // Thomas algorithm over the free particles. Diagonal: 1 for the
    // segment from the last held particle, else 2; off-diagonal
    // (k, k+1): -dir[k] . dir[k+1].
    for (int k = held; k < n; ++k) {
      const double off = k > held ? -double(glm::dot(dir[k - 1], dir[k])) : 0.0;
      const double pivot = k == held ? 1.0 : 2.0 - off * upper[k - 1];
      upper[k] = k + 1 < n ? -double(glm::dot(dir[k], dir[k + 1])) / pivot : 0.0;
      lambda[k] = (lambda[k] - (k > held ? off * lambda[k - 1] : 0.0)) / pivot;
    }
    for (int k = n - 2; k >= held; --k) lambda[k] -= upper[k] * lambda[k + 1];
    for (int k = held; k < n; ++k) {
      xi[k] += float(lambda[k]) * dir[k];
      if (k + 1 < n) xi[k] -= float(lambda[k + 1]) * dir[k + 1];
    }
  }
}

/// Sub-step `sub` of one chain: the root onto the skin, the held particles
/// onto their goals, the others predicted and pulled toward theirs, the
/// lengths projected, then the velocities.
void substep(glm::vec3* xi, glm::vec3* vi, const ChainStep& c, int sub) {
  const int n = c.n, held = c.held;
  const float h = c.h;
  const bool last = sub == c.substeps - 1;
  const float u = float(sub + 1) / float(c.substeps);
  glm::vec3 x_prev[RachisDynamics::kMaxParticles];
  float seg_now[RachisDynamics::kMaxParticles];
  // The root follows the skin exactly.
  const glm::vec3 root = c.goal(0, u, last);
  const glm::vec3 droot = root - xi[0];
  const glm::vec3 vroot = droot / h;
  xi[0] = root;
  vi[0] = vroot;
  // The follicle holds the first segment: its particle follows the goal
  // exactly, so the rachis leaves the skin as groomed and inertia bends
  // only the rest of it.
  for (int k = 1; k < held; ++k) {
    x_prev[k] = xi[k];
    xi[k] = c.goal(k, u, last);
  }
  // Predict, with the displacement relative to the root's clamped.
  for (int k = held; k < n; ++k) {
    const float len = c.seg(k, u, last);
    glm::vec3 d = h * vi[k] + (h * h) * c.accel[k] - droot;
    const float dl = glm::length(d), dmax = RachisDynamics::kMaxStepFraction * len;
    if (dl > dmax) d *= dmax / dl;
    x_prev[k] = xi[k];
    xi[k] += droot + d;
    // Goal constraint: one implicit step of the goal spring.
    xi[k] += c.alpha * (c.goal(k, u, last) - xi[k]);
  }
  for (int k = 1; k < n; ++k) seg_now[k] = c.seg(k, u, last);
  project_lengths(xi, seg_now, c, last);
  // Then exact lengths, each particle moved onto its parent's sphere.
  for (int k = held; k < n; ++k) {
    const float len = c.seg(k, u, last);
    const glm::vec3 e = xi[k] - xi[k - 1];
    const float el = glm::length(e);
    if (el > 1e-30f) xi[k] = xi[k - 1] + e * (len / el);
  }
  // Velocities: the held particles move with the skin; the others, damped
  // and bounded relative to the root.
  for (int k = 1; k < held; ++k) vi[k] = (xi[k] - x_prev[k]) / h;
  for (int k = held; k < n; ++k) {
    const float len = c.seg(k, u, last);
    glm::vec3 rel = (xi[k] - x_prev[k]) / h - vroot;
    rel *= c.damp;
    const float rl = glm::length(rel), rmax = RachisDynamics::kMaxStepFraction * len / h;
    if (rl > rmax) rel *= rmax / rl;
    vi[k] = vroot + rel;
  }
}

/// The index of each id; throws std::invalid_argument for mismatched
/// sizes, a bad dt, a duplicate id, a non-finite target or a stiffness
/// outside [0, 1].
std::unordered_map<std::uint64_t, std::size_t> checked_index(
    const std::vector<std::uint64_t>& ids, const std::vector<Cubic3>& target_rachises,
    const std::vector<float>& stiffness, float dt) {
  const std::size_t count = ids.size();
  if (target_rachises.size() != count || stiffness.size() != count)
    throw std::invalid_argument("rachis dynamics: " + std::to_string(count) + " ids, " +
                                std::to_string(target_rachises.size()) + " targets, " +
                                std::to_string(stiffness.size()) + " stiffnesses");
  if (!(dt > 0.0f) || !std::isfinite(dt))
    throw std::invalid_argument("rachis dynamics: dt must be positive and finite");
  std::unordered_map<std::uint64_t, std::size_t> index;
  index.reserve(count);
  const auto which = [&](std::size_t i) {
    return "follicle " + std::to_string(i) + " (id " + std::to_string(ids[i]) + ")";
  };
  for (std::size_t i = 0; i < count; ++i) {
    if (!index.emplace(ids[i], i).second)
      throw std::invalid_argument("rachis dynamics: duplicate id at " + which(i));
    for (const glm::vec3& p : target_rachises[i])
      if (!finite(p))
        throw std::invalid_argument("rachis dynamics: non-finite target at " + which(i));
    if (!(stiffness[i] >= 0.0f && stiffness[i] <= 1.0f))
      throw std::invalid_argument("rachis dynamics: stiffness outside [0, 1] at " + which(i));
  }
  return index;
}

}  // namespace

void RachisDynamics::step(const std::vector<std::uint64_t>& ids,
                          const std::vector<Cubic3>& target_rachises,
                          const std::vector<float>& stiffness, float dt) {
  std::unordered_map<std::uint64_t, std::size_t> index =
      checked_index(ids, target_rachises, stiffness, dt);
  const std::size_t count = ids.size();
  const int n = settings_.particles;
  const std::size_t np = std::size_t(n);
  // The previous state of each follicle, reordered to the new ids.
  std::vector<glm::vec3> x(count * np), v(count * np, glm::vec3(0.0f));
  std::vector<glm::vec3> prev_goal(count * np);
  std::vector<float> prev_seg(count * np);
  std::vector<char> fresh(count, 1);
  const bool same_order = ids == ids_;
  for (std::size_t i = 0; i < count; ++i) {
    const std::size_t old = same_order ? i : find(ids[i]);
    if (old == npos) continue;
    fresh[i] = 0;
    std::copy_n(x_.begin() + std::ptrdiff_t(old * np), np, x.begin() + std::ptrdiff_t(i * np));
    std::copy_n(v_.begin() + std::ptrdiff_t(old * np), np, v.begin() + std::ptrdiff_t(i * np));
    std::copy_n(goal_.begin() + std::ptrdiff_t(old * np), np,
                prev_goal.begin() + std::ptrdiff_t(i * np));
    std::copy_n(seg_.begin() + std::ptrdiff_t(old * np), np,
                prev_seg.begin() + std::ptrdiff_t(i * np));
  }
  ids_ = ids;
  index_ = std::move(index);
  targets_ = target_rachises;
  x_ = std::move(x);
  v_ = std::move(v);
  goal_.assign(count * np, glm::vec3(0.0f));
  param_.assign(count * np, 0.0f);
  seg_.assign(count * np, 0.0f);

  ChainStep c;
  c.n = n;
  c.held = n > 2 ? 2 : 1;
  c.substeps = settings_.substeps;
  c.h = dt / float(c.substeps);
  const double hd = double(dt) / double(c.substeps);
  c.damp = float(std::pow(1.0 - double(settings_.damping), hd * double(settings_.frame_rate)));
  const bool has_wind = settings_.wind_strength > 0.0f;

  for (std::size_t i = 0; i < count; ++i) {
    derive_goals(i);
    glm::vec3* xi = &x_[i * np];
    glm::vec3* vi = &v_[i * np];
    const glm::vec3* g1 = &goal_[i * np];
    if (fresh[i] || !settings_.enabled) {
      for (int k = 0; k < n; ++k) {
        xi[k] = g1[k];
        vi[k] = glm::vec3(0.0f);
      }
      continue;
    }
    c.g0 = &prev_goal[i * np];
    c.g1 = g1;
    c.s0 = &prev_seg[i * np];
    c.s1 = &seg_[i * np];
    const double spring = goal_spring(stiffness[i]);
    c.alpha = std::isinf(spring) ? 1.0f : float(spring * hd * hd / (1.0 + spring * hd * hd));
    // The wind varies over seconds and scene units: sampled once per
    // particle per step, where it starts, at the middle of the step.
    glm::vec3 accel[kMaxParticles];
    for (int k = 1; k < n; ++k)
      accel[k] = has_wind ? settings_.gravity + wind(xi[k], time_ + 0.5 * double(dt))
                          : settings_.gravity;
    c.accel = accel;
    for (int sub = 0; sub < c.substeps; ++sub) substep(xi, vi, c, sub);
    // Never let round-off beyond single precision poison a chain.
    bool ok = true;
    for (int k = 0; k < n; ++k) ok = ok && finite(xi[k]) && finite(vi[k]);
    if (!ok) {
      for (int k = 0; k < n; ++k) {
        xi[k] = g1[k];
        vi[k] = glm::vec3(0.0f);
      }
    }
  }
  time_ += double(dt);
  ++frame_;
}

Cubic3 RachisDynamics::rachis(std::size_t i) const {
  if (i >= size()) throw std::out_of_range("rachis dynamics: chain index out of range");
  const int n = settings_.particles;
  const glm::vec3* xi = &x_[at(i, 0)];
  const float* ti = &param_[at(i, 0)];
  const Cubic3& target = targets_[i];
  const glm::vec3 p0 = xi[0], p3 = xi[n - 1];
  // The target's handles carried by the rotation of its chord onto the
  // chain's, scaled: the shape the fit leans on where the particles leave
  // it free (2 or 3 particles), and what it is exactly at rest.
  const glm::vec3 tc = target[3] - target[0], cc = p3 - p0;
  const float tl = glm::length(tc), cl = glm::length(cc);
  glm::vec3 h1 = target[1] - target[0], h2 = target[2] - target[3];
  if (tl > 1e-30f && cl > 1e-30f) {
    const float scale = cl / tl;
    h1 = scale * rotate_between(tc / tl, cc / cl, h1);
    h2 = scale * rotate_between(tc / tl, cc / cl, h2);
  }
  const glm::vec3 c1 = p0 + h1, c2 = p3 + h2;
  if (n == 2) return {p0, c1, c2, p3};
  // Least squares for the inner control points, fixed ends, the first
  // handle along the target's root direction d (the follicle holds the
  // rachis's root direction; see step()), with a small pull toward
  // (c1, c2): minimise sum_k |B(t_k) - x_k|^2 + lambda (|a d - h1|^2 + |C - c2|^2)
  // over the handle length a and the second inner point C.
  glm::dvec3 d(target[1] - target[0]);
  const double dl = glm::length(d);
  d = dl > 1e-30 ? d / dl : glm::dvec3(glm::normalize(h1 + glm::vec3(1e-30f)));
  double a11 = 0, a12 = 0, a22 = 0;
  glm::dvec3 r1(0.0), r2(0.0);
  for (int k = 1; k < n - 1; ++k) {
    const double t = ti[k], s = 1.0 - t;
    const double b0 = s * s * s, b1 = 3 * s * s * t, b2 = 3 * s * t * t, b3 = t * t * t;
    a11 += b1 * b1;
    a12 += b1 * b2;
    a22 += b2 * b2;
    const glm::dvec3 r = glm::dvec3(xi[k]) - (b0 + b1) * glm::dvec3(p0) - b3 * glm::dvec3(p3);
    r1 += b1 * r;
    r2 += b2 * r;
  }
  const double lambda = 1e-4 * (a11 + a22) + 1e-30;
  a11 += lambda;
  a22 += lambda;
  const glm::dvec3 q2 = r2 + lambda * glm::dvec3(c2);
  const double q1 = glm::dot(r1, d) + lambda * glm::dot(glm::dvec3(h1), d);
  const double a = (q1 - a12 * glm::dot(d, q2) / a22) / (a11 - a12 * a12 / a22);
  const glm::dvec3 C = (q2 - a12 * a * d) / a22;
  Cubic3 out{p0, glm::vec3(glm::dvec3(p0) + a * d), glm::vec3(C), p3};
  if (!finite(out[1]) || !finite(out[2])) {
    out[1] = c1;
    out[2] = c2;
  }
  return out;
}

std::string RachisDynamics::serialize() const {
  const int n = settings_.particles;
  Writer w;
  w.out.reserve(kHeaderBytes + size() * (8 + 12 * 4 + std::size_t(n) * 24) + kChecksumBytes);
  w.out.append(kMagic, sizeof kMagic);
  w.u32(kCacheVersion);
  w.u32(std::uint32_t(n));
  w.u64(std::uint64_t(size()));
  w.i64(frame_);
  w.f64(time_);
  w.u8(settings_.enabled ? 1 : 0);
  w.i32(settings_.substeps);
  w.f32(settings_.damping);
  w.vec(settings_.gravity);
  w.vec(settings_.wind_direction);
  w.f32(settings_.wind_strength);
  w.f32(settings_.wind_turbulence);
  w.f32(settings_.frame_rate);
  w.u64(settings_.seed);
  for (std::size_t i = 0; i < size(); ++i) {
    w.u64(ids_[i]);
    for (const glm::vec3& p : targets_[i]) w.vec(p);
    for (int k = 0; k < n; ++k) w.vec(x_[at(i, k)]);
    for (int k = 0; k < n; ++k) w.vec(v_[at(i, k)]);
  }
  w.u64(fnv1a(w.out.data(), w.out.size()));
  return std::move(w.out);
}

RachisDynamics RachisDynamics::deserialize(const std::string& data, const std::string& name) {
  const auto fail = [&](const std::string& what) -> InputError {
    return InputError(name + ": rachis dynamics cache: " + what);
  };
  if (data.size() < sizeof kMagic || std::memcmp(data.data(), kMagic, sizeof kMagic) != 0)
    throw fail("bad magic (not a rachis dynamics cache)");
  if (data.size() < kHeaderBytes + kChecksumBytes)
    throw fail("truncated header: " + std::to_string(data.size()) + " bytes, expected at least " +
               std::to_string(kHeaderBytes + kChecksumBytes));
  Reader r(data);
  for (std::size_t b = 0; b < sizeof kMagic; ++b) r.u8();
  const std::uint32_t version = r.u32();
  if (version != kCacheVersion)
    throw fail("version " + std::to_string(version) + ", expected " +
               std::to_string(kCacheVersion));
  const std::uint32_t particles = r.u32();
  const std::uint64_t count = r.u64();
  const std::int64_t frame = r.i64();
  const double time = r.f64();
  DynamicsSettings s;
  s.enabled = r.u8() != 0;
  s.substeps = r.i32();
  s.damping = r.f32();
  s.gravity = r.vec();
  s.wind_direction = r.vec();
  s.wind_strength = r.f32();
  s.wind_turbulence = r.f32();
  s.frame_rate = r.f32();
  s.seed = r.u64();
  if (particles < 2 || particles > std::uint32_t(kMaxParticles))
    throw fail("particles " + std::to_string(particles) + " outside 2.." +
               std::to_string(kMaxParticles));
  s.particles = int(particles);
  const std::string why = validate_settings(s);
  if (!why.empty()) throw fail("invalid settings: " + why);
  if (!std::isfinite(time) || time < 0.0) throw fail("invalid time");
  const std::size_t chain_bytes = 8 + 12 * 4 + std::size_t(particles) * 24;
  const std::size_t room = data.size() - kHeaderBytes - kChecksumBytes;
  if (count > room / chain_bytes)
    throw fail("truncated: " + std::to_string(count) + " chains need " +
               std::to_string(double(count) * double(chain_bytes) +
                              double(kHeaderBytes + kChecksumBytes)) +
               " bytes, file has " + std::to_string(data.size()));
  const std::size_t expected = kHeaderBytes + std::size_t(count) * chain_bytes + kChecksumBytes;
  if (data.size() != expected)
    throw fail(std::to_string(data.size() - expected) + " trailing bytes after " +
               std::to_string(count) + " chains");
  const std::uint64_t stored = [&] {
    std::uint64_t v = 0;
    for (int b = 0; b < 8; ++b)
      v |= std::uint64_t(std::uint8_t(data[expected - kChecksumBytes + std::size_t(b)])) << (8 * b);
    return v;
  }();
  if (stored != fnv1a(data.data(), expected - kChecksumBytes))
    throw fail("checksum mismatch (corrupt data)");

  RachisDynamics d(s);
  d.frame_ = frame;
  d.time_ = time;
  const std::size_t nc = std::size_t(count), np = std::size_t(particles);
  d.ids_.resize(nc);
  d.targets_.resize(nc);
  d.x_.resize(nc * np);
  d.v_.resize(nc * np);
  d.goal_.assign(nc * np, glm::vec3(0.0f));
  d.param_.assign(nc * np, 0.0f);
  d.seg_.assign(nc * np, 0.0f);
  d.index_.reserve(nc);
  for (std::size_t i = 0; i < nc; ++i) {
    d.ids_[i] = r.u64();
    if (!d.index_.emplace(d.ids_[i], i).second)
      throw fail("duplicate id " + std::to_string(d.ids_[i]) + " at chain " + std::to_string(i));
    bool ok = true;
    for (glm::vec3& p : d.targets_[i]) ok = ok && finite(p = r.vec());
    for (std::size_t k = 0; k < np; ++k) ok = ok && finite(d.x_[i * np + k] = r.vec());
    for (std::size_t k = 0; k < np; ++k) ok = ok && finite(d.v_[i * np + k] = r.vec());
    if (!ok)
      throw fail("non-finite value in chain " + std::to_string(i) + " (id " +
                 std::to_string(d.ids_[i]) + ")");
    d.derive_goals(i);
  }
  return d;
}

glm::vec3 coherent_tangent(const glm::vec3& previous_tangent, const glm::vec3& tangent,
                           const glm::vec3& normal, float max_turn_degrees) {
  if (!(max_turn_degrees >= 0.0f))
    throw std::invalid_argument("coherent_tangent: max_turn_degrees negative or NaN");
  const auto project = [&](const glm::vec3& v, glm::vec3& out) {
    if (!finite(v)) return false;
    const glm::vec3 p = v - glm::dot(v, normal) * normal;
    const float l2 = glm::dot(p, p);
    if (!(l2 > 1e-24f) || !std::isfinite(l2)) return false;
    out = p / std::sqrt(l2);
    return true;
  };
  glm::vec3 cur, prev;
  const bool has_cur = project(tangent, cur);
  const bool has_prev = project(previous_tangent, prev);
  if (!has_prev) return has_cur ? cur : tangent;
  if (!has_cur) return prev;
  if (max_turn_degrees >= 180.0f) return cur;
  // Signed angle from prev to cur about the normal.
  const float sin_a = glm::dot(glm::cross(prev, cur), normal);
  const float cos_a = glm::dot(prev, cur);
  const double angle = std::atan2(double(sin_a), double(cos_a));
  const double limit = double(max_turn_degrees) * kPi / 180.0;
  if (std::fabs(angle) <= limit) return cur;
  const double a = angle < 0.0 ? -limit : limit;
  // prev and cross(normal, prev) span the tangent plane.
  const glm::vec3 side = glm::cross(normal, prev);
  const glm::vec3 out = float(std::cos(a)) * prev + float(std::sin(a)) * side;
  return glm::normalize(out - glm::dot(out, normal) * normal);
}

float degrees_between(const glm::vec3& a, const glm::vec3& b) {
  const double s = double(glm::length(glm::cross(a, b)));
  const double c = double(glm::dot(a, b));
  return float(std::atan2(s, c) * 180.0 / kPi);
}

float max_turn_degrees_between(const std::vector<Cubic3>& a, const std::vector<Cubic3>& b) {
  if (a.size() != b.size())
    throw std::invalid_argument("max_turn_degrees_between: " + std::to_string(a.size()) +
                                " and " + std::to_string(b.size()) + " rachises");
  float worst = 0.0f;
  for (std::size_t i = 0; i < a.size(); ++i)
    worst = std::max(worst, degrees_between(bezier_unit_tangent(a[i], 0.0f), bezier_unit_tangent(b[i], 0.0f)));
  return worst;
}

float max_twist_degrees_between(const std::vector<Cubic3>& a, const std::vector<glm::vec3>& na,
                                const std::vector<Cubic3>& b, const std::vector<glm::vec3>& nb) {
  if (a.size() != b.size() || na.size() != a.size() || nb.size() != b.size())
    throw std::invalid_argument("max_twist_degrees_between: " + std::to_string(a.size()) + ", " +
                                std::to_string(na.size()) + ", " + std::to_string(b.size()) +
                                " and " + std::to_string(nb.size()) + " entries");
  double worst = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const glm::dvec3 ta(bezier_unit_tangent(a[i], 0.0f)), tb(bezier_unit_tangent(b[i], 0.0f));
    // The least rotation from ta to tb (Rodrigues), applied to na.
    glm::dvec3 u(na[i]);
    const glm::dvec3 axis = glm::cross(ta, tb);
    const double s = glm::length(axis), c = glm::dot(ta, tb);
    if (s > 1e-12) {
      const glm::dvec3 k = axis / s;
      u = u * c + glm::cross(k, u) * s + k * (glm::dot(k, u) * (1.0 - c));
    } else if (c < 0.0) {
      continue;  // turned right round: no least rotation
    }
    glm::dvec3 p = u - tb * glm::dot(u, tb);
    glm::dvec3 q = glm::dvec3(nb[i]) - tb * glm::dot(glm::dvec3(nb[i]), tb);
    const double lp = glm::length(p), lq = glm::length(q);
    if (!(lp > 1e-9) || !(lq > 1e-9)) continue;
    p /= lp;
    q /= lq;
    worst = std::max(worst, std::atan2(glm::length(glm::cross(p, q)), glm::dot(p, q)) * 180.0 / kPi);
  }
  return float(worst);
}

FEATHERS_NAMESPACE_END
}  // namespace feathers
